"""Stopping, resuming and splitting a run (exit code 3, --resume, --points, pagoda merge).

A realization's noise depends only on (seed, point, realization), and every point is
written whole as it completes, so however a run is cut -- SIGTERM or SIGINT (one process),
SIGUSR1 through mpirun (which ends the job itself on SIGTERM but forwards SIGUSR1), SIGKILL,
or a split of the design space into parts -- the finished file's /results must equal an
uninterrupted run's bit for bit. The signal is sent once the .partial marks a point complete
(tests/pagoda_wait.py), not after a delay, so that the run has finished some of its 20 equal
points and not all of them on any machine; how many varies, and every assertion holds for any
number."""
import os
import signal
import subprocess
import time

import h5py
import numpy as np
import pytest

from cli_support import PAGODA, env
from pagoda_wait import slowdown, wait_for_complete_point

JOB_TEXT = f"""\
job: {{ name = "resume"; model = "sdof"; seed = 99; realizations = {1500 * slowdown()}; dt = 0.005; duration = 20.0;
       output_every = 20; block = 250; }};
model: {{ zeta = 0.05; }};
excitation: {{ type = "kanai_tajimi"; units = "SI"; S0 = 0.02; omega_g = 9.42477796076938; zeta_g = 0.4; }};
sweep: {{ model: {{ omega = {{ from = 2.0; to = 21.0; step = 1.0; }}; }}; }};
output: {{ per_realization = true; samples = 2; }};
"""
N_POINTS = 20


def run_env():
    e = env()
    e["OMP_NUM_THREADS"] = "1"
    return e


def datasets(f, group):
    out = {}
    f[group].visititems(lambda name, obj: out.__setitem__(f"{group}/{name}", obj[()])
                        if isinstance(obj, h5py.Dataset) else None)
    return out


def assert_same_results(a, b):
    with h5py.File(a, "r") as fa, h5py.File(b, "r") as fb:
        assert fb["design/complete"][()].all()
        for group in ("results", "samples"):
            da, db = datasets(fa, group), datasets(fb, group)
            assert da.keys() == db.keys()
            for k in da:
                assert np.array_equal(da[k], db[k], equal_nan=True), k
        return len(datasets(fa, "results"))


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    d = tmp_path_factory.mktemp("reference")
    (d / "job.cfg").write_text(JOB_TEXT)
    proc = subprocess.run([PAGODA, "run", "job.cfg", "-o", "full.h5", "--quiet"], cwd=d, env=run_env(),
                          capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr
    return d / "full.h5"


def start(cwd, args, mpi=0):
    (cwd / "job.cfg").write_text(JOB_TEXT)
    cmd = [PAGODA, "run", "job.cfg"] + args
    e = run_env()
    if mpi:
        cmd = ["mpirun", "-n", str(mpi), "--oversubscribe"] + cmd
        # every complete point in the .partial at once (not at the batched writer's next
        # flush), so the signal goes out while points remain: two ranks finished the 20
        # points before a late first flush's signal got through mpirun (once, on a clean clone)
        e["PAGODA_FLUSH_SECONDS"] = "0"
    return subprocess.Popen(cmd, cwd=cwd, env=e, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def resume(cwd, out="part.h5", extra=()):
    return subprocess.run([PAGODA, "run", "job.cfg", "-o", out, "--resume", "--quiet", *extra], cwd=cwd,
                          env=run_env(), capture_output=True, text=True, timeout=300)


@pytest.mark.parametrize("sig", [signal.SIGTERM, signal.SIGINT])
def test_signal_stops_with_exit_3_and_resume_is_bitwise(tmp_path, reference, sig):
    proc = start(tmp_path, ["-o", "part.h5", "--quiet"])
    wait_for_complete_point(tmp_path / "part.h5.partial", proc)
    proc.send_signal(sig)
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 3, err
    lines = err.strip().splitlines()
    assert len(lines) == 1 and "resume with: pagoda run job.cfg -o part.h5 --resume" in lines[0], err
    assert (tmp_path / "part.h5.partial").exists() and not (tmp_path / "part.h5").exists()
    with h5py.File(tmp_path / "part.h5.partial", "r") as f:
        done = int(f["design/complete"][()].sum())
    print(f"{signal.Signals(sig).name}: {done} of {N_POINTS} points complete when stopped")
    assert 0 < done < N_POINTS
    r = resume(tmp_path)
    assert r.returncode == 0, r.stderr
    n = assert_same_results(reference, tmp_path / "part.h5")
    print(f"resumed: {n} /results datasets bitwise equal to the uninterrupted run's")
    with h5py.File(tmp_path / "part.h5", "r") as f, h5py.File(reference, "r") as g:
        assert f.attrs["job_text"] == g.attrs["job_text"]
        assert f.attrs["wall_seconds"] > 0


def test_sigusr1_through_mpirun_stops_every_rank_with_exit_3(tmp_path, reference):
    proc = start(tmp_path, ["-o", "part.h5", "--quiet"], mpi=2)
    wait_for_complete_point(tmp_path / "part.h5.partial", proc)
    proc.send_signal(signal.SIGUSR1)
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 3, err
    assert "resume with" in err
    r = subprocess.run(["mpirun", "-n", "2", "--oversubscribe", PAGODA, "run", "job.cfg", "-o", "part.h5", "--resume",
                        "--quiet"], cwd=tmp_path, env=run_env(), capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    assert_same_results(reference, tmp_path / "part.h5")


def test_sigkill_leaves_a_resumable_file(tmp_path, reference):
    proc = start(tmp_path, ["-o", "part.h5", "--quiet"])
    wait_for_complete_point(tmp_path / "part.h5.partial", proc)
    proc.kill()
    proc.communicate(timeout=60)
    assert (tmp_path / "part.h5.partial").exists()
    r = resume(tmp_path)
    assert r.returncode == 0, r.stderr
    assert_same_results(reference, tmp_path / "part.h5")


def handler_installed(pid, sig=signal.SIGTERM):
    """Whether the process catches sig (/proc/PID/status SigCgt): from then on it is pagoda's."""
    try:
        with open(f"/proc/{pid}/status") as f:
            for line in f:
                if line.startswith("SigCgt:"):
                    return (int(line.split()[1], 16) >> (int(sig) - 1)) & 1 == 1
    except FileNotFoundError:
        pass
    return False


def test_signal_at_start_up_is_honoured(tmp_path):
    """A SIGTERM that arrives while the process starts -- as soon as its handler is in
    place (before MPI_Init), inside MPI_Init, while the job loads -- stops it with exit 3,
    never kills it outright. (Before the process has run any code of its own, during
    exec, no program can catch a signal.)"""
    for delay in (0.0, 0.02, 0.1):
        proc = start(tmp_path, ["-o", f"early{delay}.h5", "--quiet"])
        t0 = time.time()
        while not handler_installed(proc.pid):
            assert proc.poll() is None and time.time() - t0 < 300, "pagoda never installed its handler"
            time.sleep(0.0005)
        time.sleep(delay)
        proc.send_signal(signal.SIGTERM)
        _, err = proc.communicate(timeout=120)
        print(f"SIGTERM after {delay} s: exit {proc.returncode}: {err.strip()}")
        assert proc.returncode == 3, err


def test_damaged_or_foreign_partial_files_are_refused(tmp_path):
    (tmp_path / "job.cfg").write_text(JOB_TEXT)
    # a .partial that is no HDF5 file holds no complete point (a run killed while creating
    # it): --resume starts afresh, saying so in one line (issue 15: a requeued job must not die)
    (tmp_path / "bad.h5.partial").write_text("not HDF5")
    r = subprocess.run([PAGODA, "run", "job.cfg", "-o", "bad.h5", "--resume", "--quiet", "--set",
                        "job.realizations=20"], cwd=tmp_path, env=run_env(), capture_output=True, text=True)
    assert r.returncode == 0 and "starting afresh" in r.stderr and len(r.stderr.strip().splitlines()) == 1, r.stderr
    assert (tmp_path / "bad.h5").exists() and not (tmp_path / "bad.h5.partial").exists()
    (tmp_path / "bad.h5").unlink()
    # a stopped run of another seed
    proc = start(tmp_path, ["-o", "other.h5", "--quiet", "--set", "job.seed=5"])
    wait_for_complete_point(tmp_path / "other.h5.partial", proc)
    proc.send_signal(signal.SIGTERM)
    proc.communicate(timeout=120)
    r = resume(tmp_path, "other.h5")
    assert r.returncode == 1 and "job.seed" in r.stderr, r.stderr
    # --overwrite starts again
    r = subprocess.run([PAGODA, "run", "job.cfg", "-o", "bad.h5", "--overwrite", "--quiet", "--set",
                        "job.realizations=20"], cwd=tmp_path, env=run_env(), capture_output=True, text=True)
    assert r.returncode == 0, r.stderr


def test_an_existing_output_is_never_replaced_silently(tmp_path, reference):
    (tmp_path / "job.cfg").write_text(JOB_TEXT)
    target = tmp_path / "full.h5"
    target.write_bytes(reference.read_bytes())
    before = target.read_bytes()
    r = subprocess.run([PAGODA, "run", "job.cfg", "-o", "full.h5", "--quiet"], cwd=tmp_path, env=run_env(),
                       capture_output=True, text=True)
    assert r.returncode == 1 and "--overwrite" in r.stderr, r.stderr
    r = resume(tmp_path, "full.h5")
    assert r.returncode == 0 and target.read_bytes() == before, r.stderr
    r = subprocess.run([PAGODA, "run", "job.cfg", "-o", "full.h5", "--resume", "--overwrite"], cwd=tmp_path,
                       env=run_env(), capture_output=True, text=True)
    assert r.returncode == 1 and "exclude" in r.stderr


def test_points_parts_merge_to_the_single_run(tmp_path, reference):
    (tmp_path / "job.cfg").write_text(JOB_TEXT)
    for name, rng in (("a", "0:7"), ("b", "7:15"), ("c", "15:20")):
        r = subprocess.run([PAGODA, "run", "job.cfg", "--points", rng, "-o", f"{name}.h5", "--quiet"], cwd=tmp_path,
                           env=run_env(), capture_output=True, text=True, timeout=300)
        assert r.returncode == 0, r.stderr
    r = subprocess.run([PAGODA, "merge", "a.h5", "b.h5", "c.h5", "-o", "all.h5"], cwd=tmp_path, env=run_env(),
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert_same_results(reference, tmp_path / "all.h5")
    # a missing part: reported, left partial, completed by --resume
    r = subprocess.run([PAGODA, "merge", "a.h5", "c.h5", "-o", "gap.h5"], cwd=tmp_path, env=run_env(),
                       capture_output=True, text=True)
    assert r.returncode == 0 and "8 of 20 design points are in no part (the first: 7)" in r.stderr, r.stderr
    assert (tmp_path / "gap.h5.partial").exists() and not (tmp_path / "gap.h5").exists()
    r = resume(tmp_path, "gap.h5")
    assert r.returncode == 0, r.stderr
    assert_same_results(reference, tmp_path / "gap.h5")
    # an overlap that agrees is reported; one that does not is refused
    r = subprocess.run([PAGODA, "merge", "all.h5", "b.h5", "-o", "overlap.h5"], cwd=tmp_path, env=run_env(),
                       capture_output=True, text=True)
    assert r.returncode == 0 and "8 point(s) of b.h5 were already in an earlier part" in r.stderr, r.stderr
    with h5py.File(tmp_path / "b.h5", "r+") as f:
        f["results/x/mean_peak"][10] += 1e-9
    r = subprocess.run([PAGODA, "merge", "a.h5", "all.h5", "b.h5", "-o", "conflict.h5"], cwd=tmp_path,
                       env=run_env(), capture_output=True, text=True)
    assert r.returncode == 1 and "design point 10" in r.stderr and not (tmp_path / "conflict.h5").exists(), r.stderr
    assert not (tmp_path / "conflict.h5.partial").exists()
    # a part of another job
    r = subprocess.run([PAGODA, "run", "job.cfg", "--points", "0:2", "-o", "other.h5", "--quiet", "--set",
                        "job.realizations=20"], cwd=tmp_path, env=run_env(), capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    r = subprocess.run([PAGODA, "merge", "a.h5", "other.h5", "-o", "mixed.h5"], cwd=tmp_path, env=run_env(),
                       capture_output=True, text=True)
    assert r.returncode == 1 and "job text" in r.stderr, r.stderr
    r = subprocess.run([PAGODA, "run", "job.cfg", "--points", "5:40", "-o", "x.h5"], cwd=tmp_path, env=run_env(),
                       capture_output=True, text=True)
    assert r.returncode == 1 and "--points 5:40" in r.stderr and "20 design points" in r.stderr, r.stderr
