"""The vector paths of one binary (core/isa.h, issue 20 item 1): PAGODA_ISA forces the
baseline, AVX2 (x86-64-v3, 256-bit) or AVX-512 (x86-64-v4, 512-bit) copy of the engine.

On every path this CPU runs:
  (a) decomposition invariance: 1 rank x 1 thread, 1 x 2 threads and 2 ranks x 1 thread give
      bitwise identical /results, /samples, /design, /coefficients and /time;
  (b) the paths agree with the baseline up to rounding: the paths differ only in how the
      compiler vectorises (vector width, FMA contraction where -ffast-math allows it in
      rng.c, libmvec's log variants of each width), so every float dataset agrees to
      PATH_RTOL of its own scale (docs/validation.md gives the measured differences);
  (c) the file records the path that ran (root attribute isa_path) and --version names it;
      --resume and merge refuse to mix paths; ranks on different paths write `mixed (a to b)`.
And on the baseline path, which no other physics test forces on an AVX machine: the sdof
under Kanai-Tajimi ground motion against its exact Lyapunov variance, |z| < 4."""
import math
import os
import shutil
import subprocess
from pathlib import Path

import h5py
import numpy as np
import pytest
from scipy import linalg

import pagoda_physics as pp

PATHS = ("baseline", "avx2", "avx512")
MPIRUN = shutil.which("mpirun") or shutil.which("mpiexec")
LAYOUTS = (("1x1", 0, 1), ("1x2", 0, 2), ("2x1", 2, 1))
# Rounding differences of order 1e-16 per operation, over 300 (200) steps of a stable,
# weakly nonlinear system: measured at most 1.6e-15 of a dataset's scale (docs/validation.md),
# so 1e-12 leaves room for other compilers' libmvec without hiding anything real: a wrong
# lane, stage or coefficient on one path differs at order 1.
PATH_RTOL = 1e-12

# single-mode eb_outrigger with the cubic term (every lane loop of the stepper, the
# envelope, Philox and Box-Muller, the reducers, samples), 2 points x 150 realizations in
# blocks of 64, 64 and 22; and the coupled 3-mode form (its matrix lane loops)
SINGLE = dict(
    job=dict(name="isa-single", model="eb_outrigger", seed=20191219, realizations=150, dt=0.05,
             duration=15.0, output_every=10, block=64),
    model=dict(form="single_mode", modes=3, mode=1, cubic="strong_form", preset="thesis_table_3_1"),
    excitation=dict(type="kanai_tajimi", units="dimensionless", S0=1.0e-6, omega_g=9.42, zeta_g=0.4,
                    envelope=dict(type="shinozuka_sato", beta1=0.05, beta2=0.1)),
    sweep=dict(position=[0.3, 0.7]),
    output=dict(per_realization=True, samples=3))
COUPLED = dict(
    job=dict(name="isa-coupled", model="eb_outrigger", seed=20191219, realizations=100, dt=0.02,
             duration=4.0, output_every=10, block=64),
    model=dict(form="coupled", modes=3, positions=[0.5, 0.9]),
    excitation=dict(type="kanai_tajimi", units="dimensionless", S0=1.0e-4, omega_g=9.42, zeta_g=0.4,
                    envelope=dict(type="shinozuka_sato", beta1=0.05, beta2=0.1)),
    output=dict(per_realization=True, samples=2))
JOBS = {"single": SINGLE, "coupled": COUPLED}


def env(path, threads=1):
    e = dict(os.environ, OMP_NUM_THREADS=str(threads), PAGODA_ISA=path,
             OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1")
    e.pop("OMP_PROC_BIND", None)
    e.pop("OMP_PLACES", None)
    return e


def pagoda(args, path, ranks=0, threads=1, cwd=None):
    cmd = [str(pp.pagoda_bin()), *args]
    if ranks:
        if MPIRUN is None:
            pytest.skip("mpirun not found")
        cmd = [MPIRUN, "-n", str(ranks), "-x", "OMP_NUM_THREADS", "-x", "PAGODA_ISA", "--bind-to", "none", *cmd]
    return subprocess.run(cmd, env=env(path, threads), cwd=cwd, capture_output=True, text=True, timeout=300)


def runnable_paths():
    """The paths this binary and CPU run: a path either runs or is refused in one line, exit 1."""
    reason = pp.binary_missing_reason()
    if reason:
        pytest.skip(reason)
    found = []
    for path in PATHS:
        proc = pagoda(["--version"], path)
        if proc.returncode == 0:
            assert f"vector path: {path} " in proc.stdout, proc.stdout
            found.append(path)
        else:
            lines = proc.stderr.strip().splitlines()
            assert proc.returncode == 1 and len(lines) == 1 and f"PAGODA_ISA={path}" in lines[0], proc.stderr
    assert found[0] == "baseline", found
    return found


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    """{(job, path, layout): result file} for every job, runnable path and layout."""
    base = tmp_path_factory.mktemp("isa")
    files = {}
    for path in runnable_paths():
        for job, spec in JOBS.items():
            cfg = base / f"{job}.cfg"
            cfg.write_text(pp.job_text(spec))
            for lid, ranks, threads in LAYOUTS:
                if job == "coupled" and lid == "1x2":
                    continue  # the coupled form's threads are covered by tests/mpi
                out = base / f"{job}-{path}-{lid}.h5"
                proc = pagoda(["run", str(cfg), "-o", str(out), "--quiet"], path, ranks, threads, cwd=base)
                assert proc.returncode == 0, f"{job} on {path}, {lid}:\n{proc.stderr}"
                files[job, path, lid] = out
    return files


def test_every_path_is_decomposition_invariant(runs):
    keys = sorted({(job, path) for job, path, _ in runs})
    for job, path in keys:
        ref = pp.result_datasets(runs[job, path, "1x1"])
        for lid, _, _ in LAYOUTS:
            if (job, path, lid) not in runs or lid == "1x1":
                continue
            other = pp.result_datasets(runs[job, path, lid])
            assert sorted(other) == sorted(ref)
            differ = [n for n in ref if ref[n].dtype != other[n].dtype or ref[n].shape != other[n].shape
                      or ref[n].tobytes() != other[n].tobytes()]
            assert not differ, f"{job} on {path}: {lid} differs from 1x1 in {differ}"


def test_paths_agree_up_to_rounding(runs):
    paths = sorted({path for _, path, _ in runs}, key=PATHS.index)
    if len(paths) == 1:
        pytest.skip("this CPU runs the baseline path only")
    for job in JOBS:
        ref = pp.result_datasets(runs[job, "baseline", "1x1"])
        for path in paths[1:]:
            other = pp.result_datasets(runs[job, path, "1x1"])
            assert sorted(other) == sorted(ref)
            worst = 0.0
            for name, a in ref.items():
                b = other[name]
                assert a.shape == b.shape and a.dtype == b.dtype, name
                if a.dtype.kind != "f":
                    np.testing.assert_array_equal(a, b, err_msg=f"{job} {path}: {name}")
                    continue
                # the same realizations are finite (none diverges here) on every path
                np.testing.assert_array_equal(np.isfinite(a), np.isfinite(b), err_msg=f"{job} {path}: {name}")
                fin = np.isfinite(a)
                if not fin.any():
                    continue
                scale = np.max(np.abs(a[fin]))
                diff = np.max(np.abs(a[fin] - b[fin]))
                if scale > 0:
                    worst = max(worst, diff / scale)
                assert diff <= PATH_RTOL * scale, f"{job} {path}: {name} differs by {diff:.3g} (scale {scale:.3g})"
            print(f"{job}: {path} vs baseline, largest difference {worst:.3g} of a dataset's scale")


def test_file_records_the_path_that_ran(runs):
    for (job, path, lid), file in runs.items():
        with h5py.File(file, "r") as f:
            isa = f.attrs["isa_path"]
            isa = isa.decode() if isinstance(isa, bytes) else str(isa)
        assert isa == path, f"{job} {lid}: isa_path {isa!r}, forced {path!r}"


@pytest.mark.quick
def test_auto_is_the_widest_runnable_path():
    paths = runnable_paths()
    proc = pagoda(["--version"], "auto")
    assert proc.returncode == 0 and f"vector path: {paths[-1]} (PAGODA_ISA=auto)" in proc.stdout, proc.stdout
    proc = pagoda(["--version"], "sse9")
    assert proc.returncode == 1 and "unknown vector path" in proc.stderr and proc.stdout == ""


# sdof x'' + 2 zeta omega x' + omega^2 x = -a_g under the thesis' Kanai-Tajimi ground (SI), on
# the baseline path: mean square of x, v at 40 s (stationary) against the Lyapunov solution
S0, WG, ZG = 0.02, 3.0 * math.pi, 0.4
OMEGA, ZETA, R_SDOF = 2.0 * math.pi, 0.05, 3000


def sdof_exact_covariance():
    A = np.array([[0, 1, 0, 0],
                  [-OMEGA ** 2, -2 * ZETA * OMEGA, -WG ** 2, -2 * ZG * WG],
                  [0, 0, 0, 1],
                  [0, 0, -WG ** 2, -2 * ZG * WG]], dtype=float)
    BQB = np.zeros((4, 4))
    BQB[3, 3] = 2 * math.pi * S0  # white noise of intensity 2 pi S0 (DESIGN.md, Conventions)
    return linalg.solve_continuous_lyapunov(A, -BQB)


def test_baseline_path_sdof_exact_variance(tmp_path):
    runnable_paths()
    job = dict(job=dict(name="isa-sdof", model="sdof", seed=777001, realizations=R_SDOF, dt=0.005,
                        duration=40.0, output_every=100),
               model=dict(omega=OMEGA, zeta=ZETA),
               excitation=dict(type="kanai_tajimi", units="SI", S0=S0, omega_g=WG, zeta_g=ZG),
               output=dict(per_realization=False, samples=0))
    cfg, out = tmp_path / "sdof.cfg", tmp_path / "sdof.h5"
    cfg.write_text(pp.job_text(job))
    proc = pagoda(["run", str(cfg), "-o", str(out), "--quiet"], "baseline", threads=2)
    assert proc.returncode == 0, proc.stderr
    P = sdof_exact_covariance()
    with h5py.File(out, "r") as f:
        assert f.attrs["isa_path"] in ("baseline", b"baseline")
        assert f["/results/n_valid"][0] == R_SDOF
        for obs, var in (("x", P[0, 0]), ("v", P[1, 1])):
            z, _ = pp.ms_z(f[f"/results/{obs}/rms"][0, -1], var, R_SDOF)
            print(f"baseline sdof: var {obs} exact {var:.6e}, z = {z:+.2f}")
            assert abs(z) < 4.0, f"{obs}: z = {z:.2f}"


def test_resume_and_merge_refuse_to_mix_paths(tmp_path):
    """A file's points come from one path: --resume on another path and a merge of parts run
    on different paths are refused (naming both paths), --allow-mixed-builds accepts them."""
    paths = runnable_paths()
    if len(paths) == 1:
        pytest.skip("this CPU runs the baseline path only")
    other = paths[-1]
    cfg = tmp_path / "job.cfg"
    cfg.write_text(pp.job_text(SINGLE))

    def run(path, *args):
        return pagoda(list(args), path, cwd=tmp_path)
    for name, points, path in (("a", "0:1", "baseline"), ("b", "1:2", other)):
        r = run(path, "run", "job.cfg", "--points", points, "-o", f"{name}.h5", "--quiet")
        assert r.returncode == 0, r.stderr
    r = run("baseline", "merge", "a.h5", "b.h5", "-o", "ab.h5")
    assert r.returncode == 1 and "b.h5 ran on the " + other in r.stderr and "a.h5 on baseline" in r.stderr, r.stderr
    assert not (tmp_path / "ab.h5").exists() and not (tmp_path / "ab.h5.partial").exists()
    # the merging CPU's own path does not matter: parts of one path merge on any
    r = run(other, "merge", "a.h5", "-o", "gap.h5")
    assert r.returncode == 0 and (tmp_path / "gap.h5.partial").exists(), r.stderr
    r = run(other, "run", "job.cfg", "-o", "gap.h5", "--resume", "--quiet")
    assert r.returncode == 1 and f"this pagoda runs {other}" in r.stderr and "PAGODA_ISA=baseline" in r.stderr, r.stderr
    r = run("baseline", "run", "job.cfg", "-o", "gap.h5", "--resume", "--quiet")
    assert r.returncode == 0 and (tmp_path / "gap.h5").exists(), r.stderr
    r = run("baseline", "merge", "a.h5", "b.h5", "-o", "mixed.h5", "--allow-mixed-builds")
    assert r.returncode == 0 and (tmp_path / "mixed.h5").exists(), r.stderr


def test_ranks_on_different_paths_are_recorded_as_mixed(tmp_path):
    """Ranks that chose different paths (nodes with different CPUs; here forced per rank):
    the file says `mixed (a to b)` and rank 0 warns once that the run is not reproducible."""
    paths = runnable_paths()
    if len(paths) == 1:
        pytest.skip("this CPU runs the baseline path only")
    if MPIRUN is None:
        pytest.skip("mpirun not found")
    cfg = tmp_path / "job.cfg"
    cfg.write_text(pp.job_text(SINGLE))
    out = tmp_path / "mixed.h5"
    app = [str(pp.pagoda_bin()), "run", str(cfg), "-o", str(out), "--quiet"]
    cmd = [MPIRUN, "--bind-to", "none", "-n", "1", "-x", "PAGODA_ISA=baseline", *app, ":",
           "-n", "1", "-x", f"PAGODA_ISA={paths[-1]}", *app]
    proc = subprocess.run(cmd, env=env("auto"), cwd=tmp_path, capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr
    with h5py.File(out, "r") as f:
        assert f.attrs["isa_path"] == f"mixed (baseline to {paths[-1]})"
    warnings = [l for l in proc.stderr.splitlines() if "different vector paths" in l]
    assert len(warnings) == 1 and "PAGODA_ISA=baseline" in warnings[0], proc.stderr
