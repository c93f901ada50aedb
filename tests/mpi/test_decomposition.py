"""Results do not depend on how the work is split (docs/hdf5-schema.md, "Reproducibility").

The same small jobs run as 1 rank x 1 thread, 1 rank x 2 threads, 2 ranks x 1 thread,
3 ranks x 1 thread (oversubscribed) and 2 ranks x 2 threads must give bitwise identical
/results, /samples, /design, /coefficients and /time. Also: the seed keys the noise,
common_random_numbers gives every design point the same noise, and a failed or
interrupted run leaves neither OUT.h5 nor OUT.h5.partial behind.

Run with: /usr/bin/python3 -m pytest -q -p no:cacheprovider tests/mpi
The binary is $PAGODA_BIN, by default <repo>/build/pagoda.
"""
import os
import shutil
import signal
import subprocess
import time
from pathlib import Path

import pytest

h5py = pytest.importorskip("h5py")
np = pytest.importorskip("numpy")

REPO = Path(__file__).resolve().parents[2]
PAGODA = os.environ.get("PAGODA_BIN", str(REPO / "build" / "pagoda"))
MPIRUN = shutil.which("mpirun") or shutil.which("mpiexec")
CORES = os.cpu_count() or 1
COMPARED = ("results", "samples", "design", "coefficients", "time")

# Single-mode form: 2 positions x 2 modes = 4 points. R = 150 with block = 64 gives blocks of
# 64, 64 and 22 (the last one partial). The small divergence bound makes some realizations
# "diverge", so NaNs appear in peak/time_rms (and the counts differ from R).
SINGLE = """\
job: {
  name = "decomp-single";
  model = "eb_outrigger";
  seed = 20191219;
  realizations = 150;
  dt = 0.05;
  duration = 15.0;
  output_every = 10;
  block = 64;
};
model: { form = "single_mode"; modes = 3; };
excitation: {
  type = "kanai_tajimi";
  units = "dimensionless";
  S0 = 1.0e-6;
  omega_g = 9.42;
  zeta_g = 0.4;
  envelope = { type = "shinozuka_sato"; beta1 = 0.05; beta2 = 0.1; };
};
sweep: {
  position = [0.3, 0.7];
  mode = [1, 3];
};
output: { per_realization = true; samples = 3; divergence_bound = 0.3; };
"""

# Coupled form, 3 retained modes; N = 1, 2, 1 outriggers, so /design/position is NaN-padded.
COUPLED = """\
job: {
  name = "decomp-coupled";
  model = "eb_outrigger";
  seed = 20191219;
  realizations = 150;
  dt = 0.02;
  duration = 6.0;
  output_every = 10;
  block = 64;
};
model: { form = "coupled"; modes = 3; };
excitation: {
  type = "kanai_tajimi";
  units = "dimensionless";
  S0 = 1.0e-4;
  omega_g = 9.42;
  zeta_g = 0.4;
  envelope = { type = "shinozuka_sato"; beta1 = 0.05; beta2 = 0.1; };
};
sweep: { positions = ([0.3], [0.3, 0.8], [1.0]); };
output: { per_realization = true; samples = 3; };
"""

JOBS = {"single": SINGLE, "coupled": COUPLED}
POINTS = {"single": 4, "coupled": 3}
R, BLOCK, K = 150, 64, 3

# (id, ranks, threads per rank); ranks = 0 means no mpirun at all
LAYOUTS = [("1x1", 0, 1), ("1x2", 0, 2), ("2x1", 2, 1), ("3x1", 3, 1), ("2x2", 2, 2)]
REFERENCE = "1x1"
# the sanitize stage (tests/CMakeLists.txt, sanitize.mpi) compares 1x1 with 2x1 only: under
# ASan every run is several times slower
if os.environ.get("PAGODA_DECOMPOSITION_LAYOUTS"):
    _wanted = os.environ["PAGODA_DECOMPOSITION_LAYOUTS"].split(",")
    LAYOUTS = [layout for layout in LAYOUTS if layout[0] in _wanted or layout[0] == REFERENCE]


def env(threads=1):
    e = dict(os.environ)
    e["OMP_NUM_THREADS"] = str(threads)
    e["OMPI_ALLOW_RUN_AS_ROOT"] = "1"
    e["OMPI_ALLOW_RUN_AS_ROOT_CONFIRM"] = "1"
    e.pop("OMP_PROC_BIND", None)
    e.pop("OMP_PLACES", None)
    return e


def command(ranks, args):
    if ranks == 0:
        return [PAGODA, *args]
    if MPIRUN is None:
        pytest.skip("mpirun not found")
    cmd = [MPIRUN, "-n", str(ranks), "-x", "OMP_NUM_THREADS", "--bind-to", "none"]
    if ranks > CORES:
        cmd.append("--oversubscribe")
    return [*cmd, PAGODA, *args]


def pagoda(args, cwd, ranks=0, threads=1, timeout=300):
    return subprocess.run(command(ranks, args), cwd=cwd, env=env(threads), capture_output=True,
                          text=True, timeout=timeout)


def run_job(workdir, text, out, ranks=0, threads=1, sets=()):
    workdir.mkdir(parents=True, exist_ok=True)
    (workdir / "job.cfg").write_text(text)
    args = ["run", "job.cfg", "-o", str(out), "--quiet"]
    for s in sets:
        args += ["--set", s]
    proc = pagoda(args, cwd=workdir, ranks=ranks, threads=threads)
    assert proc.returncode == 0, f"{args} on {ranks} rank(s) x {threads}:\n{proc.stderr}"
    assert out.exists() and not Path(str(out) + ".partial").exists()
    return out


def datasets(path, groups=COMPARED):
    """{name: (dtype, shape, raw bytes)} of every dataset under the given groups."""
    found = {}
    with h5py.File(path, "r") as f:
        def visit(name, obj):
            if isinstance(obj, h5py.Dataset):
                a = obj[()]
                a = np.asarray(a)
                found[name] = (a.dtype.str, a.shape, a.tobytes())
        for g in groups:
            if g in f:
                if isinstance(f[g], h5py.Dataset):
                    visit(g, f[g])
                else:
                    f[g].visititems(lambda n, o, g=g: visit(f"{g}/{n}", o))
    return found


def assert_bitwise_equal(a_path, b_path, groups=COMPARED):
    a, b = datasets(a_path, groups), datasets(b_path, groups)
    assert sorted(a) == sorted(b), f"dataset sets differ: {sorted(set(a) ^ set(b))}"
    differ = []
    for name in sorted(a):
        if a[name][:2] != b[name][:2]:
            differ.append(f"{name}: dtype/shape {a[name][:2]} vs {b[name][:2]}")
        elif a[name][2] != b[name][2]:
            differ.append(name)
    assert not differ, f"{a_path} and {b_path} differ in: {differ}"


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    """Every job in every layout, run once for the module: {(job, layout): path}."""
    base = tmp_path_factory.mktemp("decomposition")
    out = {}
    for job, text in JOBS.items():
        for lid, ranks, threads in LAYOUTS:
            wd = base / f"{job}-{lid}"
            out[(job, lid)] = run_job(wd, text, wd / "OUT.h5", ranks=ranks, threads=threads)
    return out


@pytest.mark.parametrize("job", sorted(JOBS))
def test_reference_run_is_complete(runs, job):
    """Sanity of the reference file, so that 'identical' means something."""
    p = POINTS[job]
    with h5py.File(runs[(job, REFERENCE)], "r") as f:
        assert int(f.attrs["realizations"]) == R
        text = f.attrs["job_text"]
        text = text.decode() if isinstance(text, bytes) else str(text)
        form = "coupled" if 'form = "coupled"' in text else "single_mode"
        assert form == ("single_mode" if job == "single" else "coupled")
        assert list(f["design/complete"][()]) == [1] * p
        obs = [k for k in f["results"] if isinstance(f["results"][k], h5py.Group)]
        assert obs
        for o in obs:
            assert f[f"results/{o}/peak"].shape == (p, R)
            # every declared reducer has its per-realization values [P][R] beside its mean
            reducers = [k[len("mean_"):] for k in f[f"results/{o}"] if k.startswith("mean_")
                        and not k.endswith("_se")]
            assert "peak" in reducers
            for red in reducers:
                assert f[f"results/{o}/{red}"].shape == (p, R), (o, red)
            assert f[f"samples/{o}"].shape[:2] == (p, K)
            assert f[f"results/{o}/rms"].shape == (p, f["time"].shape[0])
        n_valid = f["results/n_valid"][()]
        diverged = f["results/diverged"][()]
        assert list(n_valid + diverged) == [R] * p
        assert all(n_valid > 0)
        if job == "single":
            # the low divergence bound must bite, so NaNs are part of the comparison
            assert diverged.sum() > 0
            assert np.isnan(f["results/tip/peak"][()]).any()
        else:
            assert np.isnan(f["design/model.positions"][()]).any()
    assert (R % BLOCK) != 0, "the last block must be partial"


@pytest.mark.parametrize("layout", [lid for lid, _, _ in LAYOUTS if lid != REFERENCE])
@pytest.mark.parametrize("job", sorted(JOBS))
def test_decomposition_is_bitwise_identical(runs, job, layout):
    assert_bitwise_equal(runs[(job, REFERENCE)], runs[(job, layout)])


@pytest.mark.parametrize("layout", [lid for lid, _, _ in LAYOUTS])
def test_ranks_and_threads_attributes(runs, layout):
    _, ranks, threads = next(l for l in LAYOUTS if l[0] == layout)
    with h5py.File(runs[("single", layout)], "r") as f:
        assert int(f.attrs["ranks"]) == max(ranks, 1)
        assert int(f.attrs["threads"]) == threads


@pytest.mark.parametrize("job", sorted(JOBS))
def test_same_seed_twice_is_identical(runs, tmp_path, job):
    again = run_job(tmp_path, JOBS[job], tmp_path / "again.h5", ranks=0, threads=2)
    assert_bitwise_equal(runs[(job, REFERENCE)], again)


@pytest.mark.parametrize("job", sorted(JOBS))
def test_different_seed_differs(runs, tmp_path, job):
    other = run_job(tmp_path, JOBS[job], tmp_path / "other.h5", ranks=0, threads=2,
                    sets=["job.seed=20191220"])
    obs = "theta" if job == "single" else "q1"
    with h5py.File(runs[(job, REFERENCE)], "r") as a, h5py.File(other, "r") as b:
        ra, rb = a[f"results/{obs}/rms"][()], b[f"results/{obs}/rms"][()]
        assert ra.shape == rb.shape
        assert ra.tobytes() != rb.tobytes()
        # every point gets other noise, not just some
        for p in range(ra.shape[0]):
            assert ra[p].tobytes() != rb[p].tobytes(), f"point {p} did not change with the seed"
    # the design and the model do not depend on the seed
    assert_bitwise_equal(runs[(job, REFERENCE)], other, groups=("design", "coefficients", "time"))


# --------------------------------------------------------------------------------------
# common_random_numbers
# --------------------------------------------------------------------------------------
# Two points that differ only in the outrigger position; with C_d = 0 the outrigger does
# nothing, so the points are the same model.
CRN_SETS = {
    "single": ["model.C_d=0", "sweep.position=[0.3, 0.7]", "sweep.mode=[2]"],
    "coupled": ["model.C_d=0", "sweep.positions=([0.3], [0.8])"],
}


def per_point(path, group="results"):
    """{name: [bytes of point 0, bytes of point 1, ...]} for every dataset under group."""
    out = {}
    with h5py.File(path, "r") as f:
        def visit(name, obj):
            if isinstance(obj, h5py.Dataset):
                a = np.asarray(obj[()])
                out[name] = [a[p].tobytes() for p in range(a.shape[0])]
        f[group].visititems(visit)
    return out


@pytest.mark.parametrize("layout", ["1x1", "2x1"])
@pytest.mark.parametrize("job", sorted(JOBS))
def test_common_random_numbers_same_model_same_results(tmp_path, job, layout):
    _, ranks, threads = next(l for l in LAYOUTS if l[0] == layout)
    out = run_job(tmp_path, JOBS[job], tmp_path / "crn.h5", ranks=ranks, threads=threads,
                  sets=CRN_SETS[job])
    with h5py.File(out, "r") as f:
        assert f["design/model.positions"][0, 0] != f["design/model.positions"][1, 0]
    with h5py.File(out, "r") as f:
        names = []
        f["coefficients"].visit(names.append)
        assert names, "no coefficients"
        for name in names:
            c = f["coefficients"][name][()]
            # numerically equal (a zero damping entry may be +0 or -0 depending on position)
            assert np.array_equal(c[0], c[1]), \
                f"C_d = 0 should make the model independent of position: {name}: {c[0]} vs {c[1]}"
    for group in ("results", "samples"):
        for name, pts in per_point(out, group).items():
            assert len(pts) == 2
            assert pts[0] == pts[1], f"/{group}/{name}: points 0 and 1 differ despite the same noise"


@pytest.mark.parametrize("job", sorted(JOBS))
def test_without_common_random_numbers_points_differ(tmp_path, job):
    out = run_job(tmp_path, JOBS[job], tmp_path / "nocrn.h5", ranks=0, threads=2,
                  sets=[*CRN_SETS[job], "job.common_random_numbers=false"])
    obs = "theta" if job == "single" else "q1"
    res = per_point(out, "results")
    assert res[f"{obs}/rms"][0] != res[f"{obs}/rms"][1]
    assert res[f"{obs}/peak"][0] != res[f"{obs}/peak"][1]
    smp = per_point(out, "samples")
    assert smp[obs][0] != smp[obs][1]


@pytest.mark.parametrize("job", sorted(JOBS))
def test_common_random_numbers_with_damper_positions_matter(tmp_path, job):
    """Control: with the damper on (default C_d), the two positions do give different results."""
    sets = [s for s in CRN_SETS[job] if not s.startswith("model.C_d")]
    out = run_job(tmp_path, JOBS[job], tmp_path / "damped.h5", ranks=0, threads=2, sets=sets)
    obs = "theta" if job == "single" else "q1"
    res = per_point(out, "results")
    assert res[f"{obs}/rms"][0] != res[f"{obs}/rms"][1]


def test_crn_false_is_also_decomposition_independent(tmp_path):
    sets = ["job.common_random_numbers=false"]
    a = run_job(tmp_path / "a", COUPLED, tmp_path / "a.h5", ranks=0, threads=1, sets=sets)
    b = run_job(tmp_path / "b", COUPLED, tmp_path / "b.h5", ranks=3, threads=1, sets=sets)
    assert_bitwise_equal(a, b)


# --------------------------------------------------------------------------------------
# Failed and interrupted runs leave no OUT.h5.partial (and no OUT.h5)
# --------------------------------------------------------------------------------------
def error_lines(stderr):
    return [l for l in stderr.splitlines() if l.startswith("pagoda: error:")]


@pytest.mark.parametrize("ranks", [0, 2])
def test_partial_cannot_be_created(tmp_path, ranks):
    (tmp_path / "job.cfg").write_text(SINGLE)
    (tmp_path / "OUT.h5.partial").mkdir()
    proc = pagoda(["run", "job.cfg", "-o", "OUT.h5", "--quiet"], cwd=tmp_path, ranks=ranks)
    assert proc.returncode == 1, proc.stderr
    errs = error_lines(proc.stderr)
    assert len(errs) == 1 and "OUT.h5.partial" in errs[0] and "in the way" in errs[0], proc.stderr
    assert not (tmp_path / "OUT.h5").exists()
    # the directory in the way is left as it was (pagoda must not delete what is not its own)
    assert (tmp_path / "OUT.h5.partial").is_dir()
    assert os.listdir(tmp_path / "OUT.h5.partial") == []
    assert sorted(os.listdir(tmp_path)) == ["OUT.h5.partial", "job.cfg"]


@pytest.mark.quick
@pytest.mark.parametrize("ranks", [0, 2])
def test_output_in_the_way_is_refused_up_front(tmp_path, ranks):
    """OUT.h5 is a non-empty directory: refused as bad input before any integration, and
    nothing is written or removed."""
    (tmp_path / "job.cfg").write_text(SINGLE)
    (tmp_path / "OUT.h5").mkdir()
    (tmp_path / "OUT.h5" / "keep").write_text("x")
    proc = pagoda(["run", "job.cfg", "-o", "OUT.h5", "--quiet"], cwd=tmp_path, ranks=ranks)
    assert proc.returncode == 1, proc.stderr
    errs = error_lines(proc.stderr)
    assert len(errs) == 1 and "OUT.h5" in errs[0], proc.stderr
    assert not (tmp_path / "OUT.h5.partial").exists()
    assert os.listdir(tmp_path / "OUT.h5") == ["keep"]
    assert sorted(os.listdir(tmp_path)) == ["OUT.h5", "job.cfg"]


@pytest.mark.quick
@pytest.mark.parametrize("ranks", [0, 2])
def test_bad_input_under_mpi_reports_once(tmp_path, ranks):
    (tmp_path / "job.cfg").write_text(SINGLE)
    (tmp_path / "out").mkdir()
    proc = pagoda(["run", "job.cfg", "-o", "out/OUT.h5", "--set", "job.dt=0"], cwd=tmp_path,
                  ranks=ranks)
    assert proc.returncode == 1, proc.stderr
    errs = error_lines(proc.stderr)
    assert errs == ["pagoda: error: --set job.dt: must be > 0 (got 0)"], proc.stderr
    assert os.listdir(tmp_path / "out") == []


# 2.4e8 realization-steps: seconds even on the fastest machine, so that a signal sent half a
# second into the integration always finds it running (it stops at once, so a slow machine
# pays no more than the half second)
LONG = ["job.realizations=2000", "job.duration=6000", "sweep.mode=[1]", "job.output_every=1000"]


def interrupt(tmp_path, sig):
    """Start a run of a few seconds, send sig once the integration runs; return the process."""
    (tmp_path / "job.cfg").write_text(SINGLE)
    args = ["run", "job.cfg", "-o", "OUT.h5"]
    for s in LONG:
        args += ["--set", s]
    proc = subprocess.Popen([PAGODA, *args], cwd=tmp_path, env=env(1), stderr=subprocess.PIPE,
                            stdout=subprocess.DEVNULL, text=True)
    first = proc.stderr.readline()  # "pagoda: NAME: ... realization-steps on 1 rank(s)"
    line = first
    while line.startswith("pagoda: warning:"):  # the accuracy guard may speak first
        line = proc.stderr.readline()
        first += line
    assert "realization-steps" in first, first
    time.sleep(0.5)
    assert proc.poll() is None, "the run finished before it could be interrupted; make LONG longer"
    proc.send_signal(sig)
    rest = proc.communicate(timeout=120)[1]
    return proc.returncode, first + rest


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM], ids=["SIGINT", "SIGTERM"])
def test_interrupted_run_keeps_its_points_for_resume(tmp_path, sig):
    """A run stopped during the integration exits 3 (README) with one line saying how to
    resume, leaves no OUT.h5 but OUT.h5.partial (tests/cli/test_resume.py resumes such
    files and compares them bit for bit)."""
    rc, stderr = interrupt(tmp_path, sig)
    assert rc == 3, stderr
    assert "resume with: pagoda run job.cfg -o OUT.h5 --resume" in stderr
    assert not (tmp_path / "OUT.h5").exists(), stderr
    assert sorted(os.listdir(tmp_path)) == ["OUT.h5.partial", "job.cfg"]
