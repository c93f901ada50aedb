"""The slurm/ templates on a real one-node Slurm (scripts/slurm-local), against direct runs.

A session fixture starts Slurm (munged, slurmctld, slurmd) in a temporary folder through
scripts/slurm-local and stops it at the end, also when a test fails. Each test submits a
template from a fresh-clone layout (a folder with slurm/ and build/pagoda only, no
results/, logs left at the templates' defaults) and compares the HDF5 /results with a
direct `mpirun -n 2 pagoda run` of the same job, bit for bit:

(a) slurm/pagoda.sbatch, 2 ranks;
(b) slurm/pagoda-array.sbatch, 3 tasks over 8 points, then its dependent merge job;
(c) slurm/pagoda-resumable.sbatch stopped mid-run: `scancel --signal=TERM --batch` (what
    --signal=B:TERM@S does before the time limit) -> exit 3, OUT.h5.partial, self-requeue,
    --resume; `scancel --signal=INT --batch` -> exit 3, not requeued, resubmitted by hand;
    plain `scancel` -> not requeued, OUT.h5.partial kept, resubmitted by hand.

Needs root (slurmd) and the Slurm packages (scripts/slurm-local installs them). Run with
    /usr/bin/python3 -m pytest -q -p no:cacheprovider tests/slurm
or `ctest -R slurm`. PAGODA_SLURM_KEEP=1 keeps the Slurm folder (logs) afterwards.
"""
import os
import re
import shutil
import socket
import subprocess
import tempfile
import time
from pathlib import Path

import pytest

h5py = pytest.importorskip("h5py")
from pagoda_wait import complete_points, slowdown  # noqa: E402
np = pytest.importorskip("numpy")

REPO = Path(__file__).resolve().parents[2]
PAGODA = Path(os.environ.get("PAGODA_BIN", str(REPO / "build" / "pagoda")))
SLURM_LOCAL = REPO / "scripts" / "slurm-local"
MPIRUN = shutil.which("mpirun")

pytestmark = [
    pytest.mark.skipif(os.geteuid() != 0, reason="slurmd of scripts/slurm-local needs root"),
    pytest.mark.skipif(not PAGODA.exists(), reason=f"no pagoda binary at {PAGODA}"),
    pytest.mark.skipif(MPIRUN is None, reason="no mpirun"),
]


def job_text(name, omegas, realizations, duration):
    """A small sdof sweep (tests/physics/test_sdof.py's job, fewer realizations)."""
    om = ", ".join(repr(float(w)) for w in omegas)
    return f"""\
job: {{ name = "{name}"; model = "sdof"; seed = 424242; realizations = {realizations};
       dt = 0.005; duration = {duration}; output_every = 100; }};
model: {{ zeta = 0.05; }};
excitation: {{ type = "kanai_tajimi"; units = "SI"; S0 = 0.02; omega_g = 9.42; zeta_g = 0.4; }};
sweep: {{ model: {{ omega = [{om}]; }}; }};
output: {{ per_realization = false; samples = 0; }};
"""


OMEGAS = [3.0, 5.0, 7.0, 9.0, 11.0, 13.0, 15.0, 17.0]
SMALL = job_text("small", OMEGAS, 1000, 10.0)   # 8e6 realization-steps: well under 1 s
LONG = job_text("long", OMEGAS, 8000 * slowdown(), 20.0)  # 2.6e8: about 6 s on 2 ranks (AVX-512)


# --------------------------------------------------------------------------------------
# Slurm
# --------------------------------------------------------------------------------------

def free_port_pair():
    """A port p with p and p+1 free (slurmctld, slurmd), 6817 if possible."""
    for p in [6817] + list(range(16817, 16917, 2)):
        ok = True
        for q in (p, p + 1):
            with socket.socket() as s:
                s.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
                try:
                    s.bind(("127.0.0.1", q))
                except OSError:
                    ok = False
        if ok:
            return p
    raise RuntimeError("no free port pair for slurmctld/slurmd")


@pytest.fixture(scope="session")
def slurm():
    # munged wants every folder above its socket searchable: not pytest's 0700 tmp_path
    d = Path(tempfile.mkdtemp(prefix="pagoda-slurm-", dir="/tmp"))
    os.chmod(d, 0o755)
    env = dict(os.environ, SLURM_LOCAL_PORT=str(free_port_pair()))
    env.pop("SLURM_CONF", None)
    try:
        start = subprocess.run([str(SLURM_LOCAL), "start", str(d)], env=env, capture_output=True,
                               text=True, timeout=600)
        assert start.returncode == 0, f"slurm-local start failed:\n{start.stderr}"
        m = re.fullmatch(r"export SLURM_CONF=(\S+)\n", start.stdout)
        assert m, f"slurm-local start printed {start.stdout!r}"
        conf = m.group(1)
        assert conf == str(d / "slurm.conf")
        # the job environment: sbatch passes the submitter's environment on
        jenv = dict(os.environ, SLURM_CONF=conf, PAGODA=str(PAGODA),
                    OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1",
                    PYTHONDONTWRITEBYTECODE="1",
                    # a progress line every 2 s in the batch logs (default 30 s), so that a
                    # failing test's log shows how far the run got
                    PAGODA_PROGRESS_SECONDS="2")
        for k in ("PAGODA_OUT", "PAGODA_LAUNCHER", "PAGODA_POINTS", "PAGODA_MERGE", "OMP_NUM_THREADS"):
            jenv.pop(k, None)
        yield dict(dir=d, conf=conf, env=jenv)
    finally:
        stop = subprocess.run([str(SLURM_LOCAL), "stop", str(d)], env=env, capture_output=True,
                              text=True, timeout=120)
        print(stop.stderr)
        if os.environ.get("PAGODA_SLURM_KEEP") != "1":
            shutil.rmtree(d, ignore_errors=True)
        assert stop.returncode == 0, stop.stderr


def run(cmd, env, cwd=None, timeout=60):
    p = subprocess.run(cmd, env=env, cwd=cwd, capture_output=True, text=True, timeout=timeout)
    assert p.returncode == 0, f"{cmd}: rc {p.returncode}\n{p.stdout}\n{p.stderr}"
    return p.stdout


def sbatch(slurm, args, cwd, extra_env=None):
    env = dict(slurm["env"], **(extra_env or {}))
    out = run(["sbatch", "--parsable", *args], env, cwd=cwd)
    return out.strip().split(";")[0]


def job_info(slurm, jid):
    """scontrol's fields of one job (or of an array's tasks, joined by the last one)."""
    out = run(["scontrol", "show", "job", "-o", str(jid)], slurm["env"])
    rows = [dict(re.findall(r"(\w+)=(\S*)", line)) for line in out.splitlines() if line.strip()]
    return rows


def in_queue(slurm, jid):
    out = subprocess.run(["squeue", "-h", "-j", str(jid), "-o", "%T"], env=slurm["env"],
                         capture_output=True, text=True).stdout
    return out.split()


def node_states(slurm):
    out = subprocess.run(["sinfo", "-h", "-o", "%T"], env=slurm["env"], capture_output=True,
                         text=True).stdout
    return out.split()


# Every wait below is for an event (a job gone, a line in a log, a point marked complete);
# its timeout is a generous bound that only turns a hang into a failure, never a verdict
# about the machine's speed.
def wait_gone(slurm, jid, timeout=900):
    t0 = time.time()
    while in_queue(slurm, jid):
        assert time.time() - t0 < timeout, f"job {jid} still queued after {timeout} s: " \
                                           f"{in_queue(slurm, jid)}"
        time.sleep(0.2)
    return job_info(slurm, jid)


def wait_for(pred, what, timeout=900):
    t0 = time.time()
    while not pred():
        assert time.time() - t0 < timeout, f"timed out after {timeout} s waiting for {what}"
        time.sleep(0.1)


# --------------------------------------------------------------------------------------
# pagoda
# --------------------------------------------------------------------------------------

@pytest.fixture
def clone(tmp_path):
    """A fresh-clone layout: slurm/ and build/pagoda, no results/ folder."""
    shutil.copytree(REPO / "slurm", tmp_path / "slurm")
    (tmp_path / "build").mkdir()
    (tmp_path / "build" / "pagoda").symlink_to(PAGODA)
    return tmp_path


_reference = {}


def reference(text, tmp_path_factory):
    """/results of a direct `mpirun -n 2 pagoda run` of the job (cached per job text)."""
    if text not in _reference:
        d = tmp_path_factory.mktemp("reference")
        (d / "job.cfg").write_text(text)
        env = dict(os.environ, OMP_NUM_THREADS="1", OMPI_ALLOW_RUN_AS_ROOT="1",
                   OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1", OMPI_MCA_rmaps_base_oversubscribe="1")
        env.pop("SLURM_CONF", None)
        run([MPIRUN, "-n", "2", str(PAGODA), "run", "job.cfg", "-o", "ref.h5", "--quiet"], env,
            cwd=d, timeout=1800)
        _reference[text] = read_results(d / "ref.h5")
    return _reference[text]


def read_results(path):
    out = {}
    with h5py.File(path, "r") as f:
        def visit(name, obj):
            if isinstance(obj, h5py.Dataset):
                out[name] = obj[...]
        f["results"].visititems(visit)
        out["/design/complete"] = f["design/complete"][...]
    assert len(out) > 2, f"{path}: no /results datasets"
    return out


def assert_same_results(path, ref):
    got = read_results(path)
    assert sorted(got) == sorted(ref)
    for k in ref:
        a, b = got[k], ref[k]
        assert a.dtype == b.dtype and a.shape == b.shape, k
        # bit for bit, NaNs included
        assert a.tobytes() == b.tobytes(), f"/results/{k} differs"


def complete_flags(path):
    with h5py.File(path, "r") as f:
        return f["design/complete"][...].astype(bool)


def log_of(clone, pattern):
    logs = sorted(clone.glob(pattern))
    assert len(logs) == 1, f"{pattern}: {logs}"
    return logs[0].read_text()


# --------------------------------------------------------------------------------------
# (a) one MPI run
# --------------------------------------------------------------------------------------

def test_sbatch_run_equals_direct_mpirun(slurm, clone, tmp_path_factory):
    (clone / "small.cfg").write_text(SMALL)
    jid = sbatch(slurm, ["slurm/pagoda.sbatch", "small.cfg", "--quiet"], clone)
    (info,) = wait_gone(slurm, jid)
    log = log_of(clone, f"pagoda-{jid}.log")  # the default log, in the submit directory
    assert info["JobState"] == "COMPLETED" and info["ExitCode"] == "0:0", log
    assert "2 rank(s) x 1 thread(s): srun --mpi=pmix" in log, log
    # default output, distinct per job id; results/ created by the script
    out = clone / "results" / f"small-{jid}.h5"
    assert out.exists() and not Path(str(out) + ".partial").exists(), log
    info_out = run([str(PAGODA), "info", str(out)], slurm["env"])
    assert "run on 2 rank(s) x 1 thread(s)" in info_out, info_out
    assert_same_results(out, reference(SMALL, tmp_path_factory))


def test_sbatch_mpirun_launcher_and_output_knob(slurm, clone, tmp_path_factory):
    (clone / "small.cfg").write_text(SMALL)
    jid = sbatch(slurm, ["slurm/pagoda.sbatch", "small.cfg", "--quiet"], clone,
                 dict(PAGODA_LAUNCHER="mpirun", PAGODA_OUT="elsewhere/x.h5"))
    (info,) = wait_gone(slurm, jid)
    log = log_of(clone, f"pagoda-{jid}.log")
    assert info["JobState"] == "COMPLETED", log
    assert ": mpirun " in log, log
    assert_same_results(clone / "elsewhere" / "x.h5", reference(SMALL, tmp_path_factory))


@pytest.mark.quick
def test_sbatch_bad_job_file_fails_with_one_line(slurm, clone):
    jid = sbatch(slurm, ["slurm/pagoda.sbatch", "nonexistent.cfg"], clone)
    (info,) = wait_gone(slurm, jid)
    log = log_of(clone, f"pagoda-{jid}.log")
    assert info["JobState"] == "FAILED" and info["ExitCode"] == "1:0", log
    assert log.splitlines() == ["pagoda.sbatch: error: no job file 'nonexistent.cfg' "
                                f"(relative paths are taken from {clone})"], log


# --------------------------------------------------------------------------------------
# (b) job array over point ranges, merged by a dependent job
# --------------------------------------------------------------------------------------

def test_array_then_merge_equals_single_run(slurm, clone, tmp_path_factory):
    (clone / "small.cfg").write_text(SMALL)
    # 8 points in 3 tasks (ids 0-2): ranges 0:2, 2:5, 5:8
    jid = sbatch(slurm, ["--array=0-2", "slurm/pagoda-array.sbatch", "small.cfg", "--quiet"],
                 clone)
    tasks = wait_gone(slurm, jid)
    assert len(tasks) == 3 and all(t["JobState"] == "COMPLETED" for t in tasks), tasks
    logs = {i: log_of(clone, f"pagoda-array-{jid}_{i}.log") for i in range(3)}
    for i, r in enumerate(["0:2", "2:5", "5:8"]):
        assert f"points {r} of 8" in logs[i], logs[i]
        assert f"--points {r} -o results/small-{jid}.part-{i}.h5" in logs[i], logs[i]
        part = clone / "results" / f"small-{jid}.part-{i}.h5"
        a, b = map(int, r.split(":"))
        done = complete_flags(part)
        assert done[a:b].all() and done.sum() == b - a, (i, done)
    m = re.search(r"merge job (\d+) waits for array " + jid, logs[0])
    assert m, logs[0]
    (merge,) = wait_gone(slurm, m.group(1))
    mlog = log_of(clone, f"pagoda-array-merge-{m.group(1)}.log")
    assert merge["JobState"] == "COMPLETED", mlog
    assert_same_results(clone / "results" / f"small-{jid}.h5", reference(SMALL, tmp_path_factory))


def test_array_more_tasks_than_points(slurm, clone, tmp_path_factory):
    """3 points in 4 tasks: task 0's range is empty; PAGODA_POINTS skips pagoda check."""
    text = job_text("three", OMEGAS[:3], 1000, 10.0)
    (clone / "three.cfg").write_text(text)
    jid = sbatch(slurm, ["--array=0-3", "slurm/pagoda-array.sbatch", "three.cfg", "--quiet"],
                 clone, dict(PAGODA_POINTS="3"))
    tasks = wait_gone(slurm, jid)
    assert all(t["JobState"] == "COMPLETED" for t in tasks), tasks
    assert "empty range" in log_of(clone, f"pagoda-array-{jid}_0.log")
    m = re.search(r"merge job (\d+) ", log_of(clone, f"pagoda-array-{jid}_0.log"))
    (merge,) = wait_gone(slurm, m.group(1))
    assert merge["JobState"] == "COMPLETED", log_of(clone, f"pagoda-array-merge-{m.group(1)}.log")
    assert sorted(p.name for p in (clone / "results").iterdir()) == \
        [f"three-{jid}.h5", f"three-{jid}.part-1.h5", f"three-{jid}.part-2.h5",
         f"three-{jid}.part-3.h5"]
    assert_same_results(clone / "results" / f"three-{jid}.h5", reference(text, tmp_path_factory))


# --------------------------------------------------------------------------------------
# (c) stop mid-run, keep OUT.h5.partial, resume
# --------------------------------------------------------------------------------------

def submit_long(slurm, clone):
    """Submit LONG and return once its .partial holds a complete point: the stop tests signal
    a run that has finished some points, however fast or slow the machine. That the run has
    not finished them all by then is a matter of work, not of time: the first of 8 equal
    points completes at about 1/8 of the run, and the signal follows within a poll."""
    (clone / "long.cfg").write_text(LONG)
    # every complete point is flushed at once (PAGODA_FLUSH_SECONDS=0): with the default
    # batching the first one reaches the file only after a second, when a fast path may
    # have finished them all
    jid = sbatch(slurm, ["slurm/pagoda-resumable.sbatch", "long.cfg"], clone,
                 extra_env={"PAGODA_FLUSH_SECONDS": "0"})
    log = clone / f"pagoda-resumable-{jid}.log"
    partial = clone / "results" / "long.h5.partial"
    wait_for(lambda: complete_points(partial) > 0, "a complete point in long.h5.partial")
    return jid, log


def assert_stopped_with_partial(clone, text):
    out = clone / "results" / "long.h5"
    partial = Path(str(out) + ".partial")
    assert "pagoda: stopped by a signal" in text and "--resume" in text, text
    assert not out.exists() and partial.exists(), text
    done = complete_flags(partial)
    assert 0 < done.sum() < len(done), f"complete points at the stop: {done}"
    return done


def test_term_to_batch_shell_requeues_and_resumes(slurm, clone, tmp_path_factory):
    """SIGTERM to the batch shell only, as --signal=B:TERM@S sends it before the limit."""
    jid, log = submit_long(slurm, clone)
    run(["scancel", "--signal=TERM", "--batch", jid], slurm["env"])
    wait_for(lambda: "requeueing job" in log.read_text(), "the requeue")
    # requeued: pending, held by Slurm (BeginTime about 2 minutes); nothing runs now
    wait_for(lambda: in_queue(slurm, jid) == ["PENDING"], "the requeued job to be pending")
    text = log.read_text()
    assert "got SIGTERM" in text and "job state RUNNING" in text, text
    assert "pagoda exited with status 3" in text, text
    done = assert_stopped_with_partial(clone, text)
    # do not wait for Slurm's requeue hold in a test; but slurmd revokes the killed run's
    # credentials at a time in whole seconds and refuses a relaunch whose credential is not
    # newer ("Job N already killed, do not launch batch job"): start it once the node has
    # finished cleaning up (idle) and the clock has passed into a later second
    wait_for(lambda: node_states(slurm) == ["idle"], "the node to be idle after the requeue")
    time.sleep(1.05 - time.time() % 1.0)
    run(["scontrol", "update", f"JobId={jid}", "StartTime=now"], slurm["env"])
    (info,) = wait_gone(slurm, jid)
    text = log.read_text()
    assert info["JobState"] == "COMPLETED" and info["Restarts"] == "1", text
    assert "(restart 1)" in text and "--resume" in text.split("(restart 1)")[1], text
    assert f"{int(done.sum())} of 8 points complete" in text, text
    assert not Path(str(clone / "results" / "long.h5") + ".partial").exists()
    assert_same_results(clone / "results" / "long.h5", reference(LONG, tmp_path_factory))


def test_int_to_batch_shell_stops_then_resubmission_resumes(slurm, clone, tmp_path_factory):
    jid, log = submit_long(slurm, clone)
    run(["scancel", "--signal=INT", "--batch", jid], slurm["env"])
    (info,) = wait_gone(slurm, jid)
    text = log.read_text()
    assert info["ExitCode"] == "3:0" and info["Restarts"] == "0", (info, text)
    assert "got SIGINT" in text and "requeueing" not in text, text
    assert_stopped_with_partial(clone, text)
    assert "resume with: sbatch slurm/pagoda-resumable.sbatch long.cfg" in text, text
    jid2 = sbatch(slurm, ["slurm/pagoda-resumable.sbatch", "long.cfg"], clone)
    (info2,) = wait_gone(slurm, jid2)
    text2 = log_of(clone, f"pagoda-resumable-{jid2}.log")
    assert info2["JobState"] == "COMPLETED", text2
    assert "-o results/long.h5 --resume" in text2 and "resuming results/long.h5.partial" in text2
    assert_same_results(clone / "results" / "long.h5", reference(LONG, tmp_path_factory))


def test_plain_scancel_keeps_partial_and_is_not_requeued(slurm, clone, tmp_path_factory):
    """Plain scancel signals every process of the job (srun included, which then kills
    its ranks): the job is cancelled, not requeued, and OUT.h5.partial resumes."""
    jid, log = submit_long(slurm, clone)
    run(["scancel", jid], slurm["env"])
    (info,) = wait_gone(slurm, jid)
    # the batch shell may be killed before it writes its last lines: give it KillWait
    time.sleep(0.5)
    text = log.read_text()
    assert info["JobState"] == "CANCELLED" and info["Restarts"] == "0", (info, text)
    assert "requeueing job" not in text, text
    out = clone / "results" / "long.h5"
    assert not out.exists() and Path(str(out) + ".partial").exists(), text
    print(f"plain scancel, what reached pagoda:\n{text}")
    jid2 = sbatch(slurm, ["slurm/pagoda-resumable.sbatch", "long.cfg"], clone)
    (info2,) = wait_gone(slurm, jid2)
    text2 = log_of(clone, f"pagoda-resumable-{jid2}.log")
    assert info2["JobState"] == "COMPLETED", text2
    assert "resuming results/long.h5.partial" in text2, text2
    assert_same_results(out, reference(LONG, tmp_path_factory))


# --------------------------------------------------------------------------------------
# (d) slurm-local's own refusals (no daemon is started)
# --------------------------------------------------------------------------------------

def test_slurm_local_names_a_folder_munged_cannot_reach(tmp_path):
    """A DIR below a folder others cannot search (root's 0700 home on Debian) is refused
    with one line naming that folder, before anything starts."""
    locked = tmp_path / "locked"
    (locked / "inner").mkdir(parents=True)
    locked.chmod(0o700)
    p = subprocess.run([str(SLURM_LOCAL), "start", str(locked / "inner" / "slurm")],
                       capture_output=True, text=True, timeout=60)
    assert p.returncode == 1 and p.stdout == "", p
    assert p.stderr.count("\n") == 1, p.stderr
    assert f"{locked} (mode 700) is not searchable by others" in p.stderr, p.stderr
    assert f"chmod o+x {locked}" in p.stderr
    assert not (locked / "inner" / "slurm").exists()
