"""Throughput of pagoda against hand-written baselines, all run from this one script on
the same machine, so only ratios are meaningful. Prints a Markdown table for
BENCHMARKS.md.  Usage (from the repository top, after scripts/build):
    /usr/bin/python3 bench/run_bench.py [--repeat 3] [--skip-parallel]
Figures are realization-steps per second of the integration (what each program reports
for its time-stepping loop; pagoda's includes the merge of statistics but not process
start-up, which is about 0.5 s for a singleton MPI process, nor the HDF5 write), the
median of --repeat runs; pagoda's wall-clock rate of the whole process is given too.
Beside the scalar C and NumPy baselines it runs the Numba one (bench/baseline_numba.py) on
both problems, checks that it computes pagoda's statistics (z-scores of mean peak and mean
time-RMS), gives the ratios pagoda/Numba and pagoda/NumPy also in CPU seconds of the whole
process (what survives a shared machine), the coupled 5-mode rate against the single-mode
one per state dimension, and (without --skip-parallel) the default job's parallel
efficiency on 1 x 2 and 2 x 1.

Per ISA path (--paths, default: the path this CPU takes and avx2; --paths-only runs just
this part) it measures the single-mode problem on 1 core as a machine of that level would run
it, every candidate in the same alternating rounds: pagoda with PAGODA_ISA=<path>; Numba
compiled for that CPU (avx2: NUMBA_CPU_NAME=haswell with Haswell's feature list, since Numba
otherwise keeps the host's features and emits zmm code; the script counts zmm registers in
the kernel's assembly and prints the count); NumPy with its dispatch limited to the level
(avx2: NPY_DISABLE_CPU_FEATURES of every AVX-512 group numpy 1.24 dispatches); the step in
CPU ns per realization-step (the whole run less a run of 256 x 60 steps) against the RNG floor
of that path (bench/bench_normals.c built with the path's flags from CMakeLists.txt)."""
import argparse
import json
import os
import platform
import re
import resource
import shutil
import statistics
import subprocess
import sys
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
PAGODA = os.path.join(ROOT, "build", "pagoda")
SCALAR = os.path.join(ROOT, "build", "bench", "bench_baseline_scalar")
ENV = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1",
           OPENBLAS_NUM_THREADS="1")

SINGLE = ["bench/eb_single_mode.cfg"]   # 8192 x 6000 steps, the baselines' problem
COUPLED = ["bench/eb_coupled.cfg"]      # 2048 x 6000 steps
DEFAULT_JOB = ["jobs/outrigger_building_sweep.cfg"]  # the default study: parallel efficiency
NUMBA = ["/usr/bin/python3", "bench/baseline_numba.py"]


def children_cpu():
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def timed(cmd, env, cpu=None):
    """Wall seconds and stdout; cpu (a list) gets the process tree's CPU seconds (user +
    system: what the run costs one core, whatever else the machine is doing)."""
    start, c0 = time.perf_counter(), children_cpu()
    out = subprocess.run(cmd, cwd=ROOT, env=env, capture_output=True, text=True, check=True)
    if cpu is not None:
        cpu.append(children_cpu() - c0)
    return time.perf_counter() - start, out.stdout


def engine(job, work, ranks, threads, repeat, keep=None):
    """(integration rate reported by pagoda, wall-clock rate of the whole process); keep: a
    path to copy the first run's result file to (for the statistics' comparison)"""
    rates, walls, cpus = [], [], []
    with tempfile.TemporaryDirectory() as tmp:
        for i in range(repeat):
            out_h5 = os.path.join(tmp, "b.h5")
            if os.path.exists(out_h5):  # pagoda refuses to replace an output silently
                os.remove(out_h5)
            cmd = [PAGODA, "run"] + job + ["-o", out_h5]
            if ranks > 1:
                cmd = ["mpirun", "-n", str(ranks)] + cmd
            start, c0 = time.perf_counter(), children_cpu()
            out = subprocess.run(cmd, cwd=ROOT, env=dict(ENV, OMP_NUM_THREADS=str(threads)),
                                 capture_output=True, text=True, check=True)
            walls.append(work / (time.perf_counter() - start))
            cpus.append(work / (children_cpu() - c0))
            rates.append(float(re.search(r"([0-9.e+]+) realization-steps/s", out.stderr).group(1)))
            if keep and i == 0:
                shutil.copyfile(out_h5, keep)
    ENGINE_CPU[(tuple(job), ranks, threads)] = statistics.median(cpus)
    return statistics.median(rates), statistics.median(walls)


ENGINE_CPU = {}  # (job, ranks, threads) -> work / CPU seconds of the whole process tree


def numba_baseline(problem, repeat):
    """(integration rate, whole-process wall seconds incl. import and JIT, statistics,
    integration CPU seconds, whole-process CPU seconds)"""
    rates, walls, stats, cpus, icpus = [], [], None, [], []
    for _ in range(repeat):
        wall, out = timed(NUMBA + [problem], dict(ENV, OMP_NUM_THREADS="1", NUMBA_NUM_THREADS="1"), cpus)
        rates.append(float(re.match(r"([0-9.e+]+) realization-steps/s", out).group(1)))
        icpus.append(float(re.search(r"cpu ([0-9.]+) s", out).group(1)))
        walls.append(wall)
        stats = json.loads(out.splitlines()[1])
    return (statistics.median(rates), statistics.median(walls), stats, statistics.median(icpus),
            statistics.median(cpus))


def agreement(h5_path, stats, observables):
    """z-scores of pagoda's mean peak and mean time-RMS against the Numba peer's (independent
    noise: SFC64 against Philox), per observable."""
    import h5py
    rows = []
    with h5py.File(h5_path, "r") as f:
        for o in observables:
            g = f["results"][o]
            for stat in ("mean_peak", "mean_time_rms"):
                a, sa = float(g[stat][0]), float(g[stat + "_se"][0])
                b, sb = stats[o][stat], stats[o][stat + "_se"]
                rows.append((o, stat, a, b, (a - b) / (sa * sa + sb * sb) ** 0.5))
    return rows


def wall_of(job, ranks, threads, repeat, sets=()):
    """Median wall seconds of the whole process and pagoda's integration seconds."""
    walls, integ = [], []
    with tempfile.TemporaryDirectory() as tmp:
        for _ in range(repeat):
            cmd = [PAGODA, "run"] + job + ["-o", os.path.join(tmp, "w.h5"), "--overwrite"]
            for st in sets:
                cmd += ["--set", st]
            if ranks > 1:
                cmd = ["mpirun", "-n", str(ranks)] + cmd
            start = time.perf_counter()
            out = subprocess.run(cmd, cwd=ROOT, env=dict(ENV, OMP_NUM_THREADS=str(threads)),
                                 capture_output=True, text=True, check=True)
            walls.append(time.perf_counter() - start)
            integ.append(float(re.search(r"pagoda: ([0-9.]+) s on", out.stderr).group(1)))
    return statistics.median(walls), statistics.median(integ)


def baseline(cmd, repeat):
    rates = []
    for _ in range(repeat):
        _, out = timed(cmd, dict(ENV, OMP_NUM_THREADS="1"))
        rates.append(float(re.match(r"([0-9.e+]+) realization-steps/s", out).group(1)))
    return statistics.median(rates)


def baseline_pair(cmd, repeat):
    """Two independent copies of the scalar baseline at once: what the machine's second
    core adds to embarrassingly parallel work, the ceiling for any 2-core figure."""
    rates = []
    for _ in range(repeat):
        procs = [subprocess.Popen(cmd, cwd=ROOT, env=dict(ENV, OMP_NUM_THREADS="1"),
                                  stdout=subprocess.PIPE, text=True) for _ in range(2)]
        outs = [p.communicate()[0] for p in procs]
        rates.append(sum(float(re.match(r"([0-9.e+]+) realization-steps/s", o).group(1)) for o in outs))
    return statistics.median(rates)


# An AVX2 machine as each candidate sees it. Numba: LLVM's haswell with its own features
# (NUMBA_CPU_NAME alone leaves the host's, AVX-512 included); NumPy 1.24: every AVX-512 group
# of its runtime dispatch off (numpy.core._multiarray_umath.__cpu_dispatch__ lists them).
HASWELL_FEATURES = ("+64bit,+avx,+avx2,+bmi,+bmi2,+cmov,+cx16,+cx8,+f16c,+fma,+fsgsbase,+fxsr,+invpcid,"
                    "+lzcnt,+mmx,+movbe,+pclmul,+popcnt,+rdrnd,+sahf,+sse,+sse2,+sse3,+sse4.1,+sse4.2,"
                    "+ssse3,+xsave,+xsaveopt")
NUMPY_AVX512 = "AVX512F AVX512CD AVX512_SKX AVX512_CLX AVX512_CNL AVX512_ICL"
PATH_ENV = {
    "avx2": dict(PAGODA_ISA="avx2", NUMBA_CPU_NAME="haswell", NUMBA_CPU_FEATURES=HASWELL_FEATURES,
                 NPY_DISABLE_CPU_FEATURES=NUMPY_AVX512),
    "avx512": dict(PAGODA_ISA="avx512"),
    "baseline": dict(PAGODA_ISA="baseline", NUMBA_CPU_NAME="x86-64", NUMBA_CPU_FEATURES="+64bit,+sse,+sse2,+cx8,+fxsr,+mmx,+cmov",
                     NPY_DISABLE_CPU_FEATURES="SSSE3 SSE41 POPCNT SSE42 AVX F16C FMA3 AVX2 " + NUMPY_AVX512),
}
ASM_CHECK = """import re, sys
sys.path.insert(0, "bench")
import numpy as np
import baseline_numba as b
b.run("single", 16, 128, 16, 64, np.random.Generator(np.random.SFC64(1)))
asm = "".join(b.single_chunk.inspect_asm().values())
print(len(re.findall(r"%zmm", asm)), len(re.findall(r"%ymm", asm)))
"""


def rng_floor(path, tmp):
    """bench_normals built from the RNG sources with the path's flags (run_normals.py's
    recipe, the engine's flags of CMakeLists.txt): its Box-Muller line is the floor."""
    sys.path.insert(0, os.path.join(ROOT, "bench"))
    import run_normals
    return run_normals.build(path, tmp)


def per_path(paths, repeat):
    """The single-mode problem on 1 core per ISA path, all candidates in alternating rounds."""
    n = 8192 * 6000
    tiny_work = 256 * 60
    res = {p: dict(pagoda=[], step=[], numba=[], numba_cpu=[], numpy=[], numpy_cpu=[], floor=[]) for p in paths}
    zmm = {}
    with tempfile.TemporaryDirectory() as tmp:
        floors = {p: rng_floor(p, tmp) for p in paths}
        for p in paths:
            e = dict(ENV, **PATH_ENV[p])
            out = subprocess.run(["/usr/bin/python3", "-c", ASM_CHECK], cwd=ROOT, env=e, capture_output=True,
                                 text=True, check=True)
            zmm[p] = tuple(int(v) for v in out.stdout.split())
        for _ in range(repeat):
            for p in paths:
                e = dict(ENV, OMP_NUM_THREADS="1", NUMBA_NUM_THREADS="1", **PATH_ENV[p])
                out_h5 = os.path.join(tmp, "p.h5")
                cpu = []
                for sets in ((), ("job.realizations=256", "job.duration=3.0")):
                    if os.path.exists(out_h5):
                        os.remove(out_h5)
                    cmd = [PAGODA, "run"] + SINGLE + ["-o", out_h5] + [a for st in sets for a in ("--set", st)]
                    c0 = children_cpu()
                    proc = subprocess.run(cmd, cwd=ROOT, env=e, capture_output=True, text=True, check=True)
                    cpu.append(children_cpu() - c0)
                    if not sets:
                        res[p]["pagoda"].append(float(re.search(r"([0-9.e+]+) realization-steps/s",
                                                                proc.stderr).group(1)))
                res[p]["step"].append(1e9 * (cpu[0] - cpu[1]) / (n - tiny_work))
                _, out = timed(NUMBA + ["single"], e)
                res[p]["numba"].append(float(re.match(r"([0-9.e+]+) realization-steps/s", out).group(1)))
                res[p]["numba_cpu"].append(1e9 * float(re.search(r"cpu ([0-9.]+) s", out).group(1)) / n)
                ncpu = []
                for steps in ("600", "10"):
                    _, out = timed(["/usr/bin/python3", "bench/baseline_numpy.py", "8192", steps], e, ncpu)
                    if steps == "600":
                        res[p]["numpy"].append(float(re.match(r"([0-9.e+]+) realization-steps/s", out).group(1)))
                res[p]["numpy_cpu"].append(1e9 * (ncpu[0] - ncpu[1]) / (8192 * 590))
                fl = subprocess.run([floors[p], "4000", "3"], capture_output=True, text=True, check=True).stdout
                res[p]["floor"].append(next(float(ln.split()[2]) for ln in fl.splitlines()
                                            if ln.startswith("box_muller ")))
    med = {p: {k: statistics.median(v) for k, v in r.items()} for p, r in res.items()}
    print(f"\nPer ISA path, single-mode (bench/eb_single_mode.cfg), 1 core, median of {repeat} alternating "
          "rounds: each candidate as a machine of that level runs it (pagoda PAGODA_ISA; Numba for that CPU; "
          "NumPy's dispatch limited to it; zmm / ymm registers in the Numba kernel's assembly).\n")
    print("| path | pagoda | Numba | NumPy | pagoda / Numba | pagoda / NumPy | Numba kernel zmm / ymm |")
    print("|---|---:|---:|---:|---:|---:|---:|")
    for p in paths:
        m = med[p]
        print(f"| {p} | {m['pagoda']:.3g} | {m['numba']:.3g} | {m['numpy']:.3g} | {m['pagoda'] / m['numba']:.2f} | "
              f"{m['pagoda'] / m['numpy']:.2f} | {zmm[p][0]} / {zmm[p][1]} |")
    print("\nThe same in CPU ns per realization-step (pagoda: whole run less a 256 x 60 run; Numba: its kernel; "
          "NumPy: 8192 x 600 less 8192 x 10), with the RNG floor (4 Box-Muller normals, bench_normals built "
          "with the path's flags):\n")
    print("| path | pagoda step | RNG floor | step / floor | Numba | NumPy | Numba / pagoda | NumPy / pagoda |")
    print("|---|---:|---:|---:|---:|---:|---:|---:|")
    for p in paths:
        m = med[p]
        print(f"| {p} | {m['step']:.1f} | {m['floor']:.1f} | {m['step'] / m['floor']:.2f} | {m['numba_cpu']:.1f} | "
              f"{m['numpy_cpu']:.1f} | {m['numba_cpu'] / m['step']:.2f} | {m['numpy_cpu'] / m['step']:.2f} |")


def load_average():
    try:
        with open("/proc/loadavg") as f:
            return f.read().split()[0]
    except OSError:
        return "?"


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--skip-parallel", action="store_true", help="leave out the default job's efficiency")
    ap.add_argument("--paths", default="", help="ISA paths of the per-path table (default: this CPU's and avx2)")
    ap.add_argument("--paths-only", action="store_true", help="run the per-path table alone")
    args = ap.parse_args()
    load_before = load_average()
    isa = re.search(r"ISA path (\S+)", subprocess.run([PAGODA, "check"] + SINGLE, cwd=ROOT, env=ENV,
                                                      capture_output=True, text=True).stdout)
    paths = [p for p in args.paths.split(",") if p] or sorted({isa.group(1) if isa else "avx2", "avx2"},
                                                              key=lambda p: p != (isa.group(1) if isa else ""))
    if args.paths_only:
        print(f"Machine: {cpu_name()}, {os.cpu_count()} cores; pagoda's automatic ISA path "
              f"{isa.group(1) if isa else '?'}.")
        per_path(paths, args.repeat)
        print(f"\nLoad average (1 min) before: {load_before}, after: {load_average()}.")
        return
    for exe in (PAGODA, SCALAR):
        if not os.path.exists(exe):
            sys.exit(f"run_bench: {exe} is missing; run scripts/build first")
    n = 8192 * 6000
    nc = 2048 * 6000
    scalar = baseline([SCALAR, "512", "6000"], args.repeat)
    numpy = baseline(["/usr/bin/python3", "bench/baseline_numpy.py", "8192", "600"], args.repeat)
    pair = baseline_pair([SCALAR, "512", "6000"], args.repeat)
    tmpdir = tempfile.mkdtemp()
    single_h5, coupled_h5 = os.path.join(tmpdir, "single.h5"), os.path.join(tmpdir, "coupled.h5")
    nb_single = numba_baseline("single", args.repeat)
    nb_coupled = numba_baseline("coupled", args.repeat)
    numpy_cpu = []
    numpy_wall, _ = timed(["/usr/bin/python3", "bench/baseline_numpy.py", "8192", "6000"], dict(ENV, OMP_NUM_THREADS="1"),
                          numpy_cpu)
    rows = [
        ("single-mode, 1 core", engine(SINGLE, n, 1, 1, args.repeat, keep=single_h5)),
        ("single-mode, 2 cores (1 rank x 2 threads)", engine(SINGLE, n, 1, 2, args.repeat)),
        ("single-mode, 2 cores (2 ranks x 1 thread)", engine(SINGLE, n, 2, 1, args.repeat)),
        ("coupled 5-mode, 1 core", engine(COUPLED, nc, 1, 1, args.repeat, keep=coupled_h5)),
        ("coupled 5-mode, 2 cores (1 rank x 2 threads)", engine(COUPLED, nc, 1, 2, args.repeat)),
        ("coupled 5-mode, 2 cores (2 ranks x 1 thread)", engine(COUPLED, nc, 2, 1, args.repeat)),
    ]
    isa = re.search(r"ISA path (\S+)", subprocess.run([PAGODA, "check"] + SINGLE, cwd=ROOT, env=ENV,
                                                      capture_output=True, text=True).stdout)
    print(f"Machine: {cpu_name()}, {os.cpu_count()} cores; pagoda's ISA path {isa.group(1) if isa else '?'}; "
          f"median of {args.repeat} runs.\n")
    print("| run | realization-steps/s | vs scalar C (1 core) | vs NumPy (1 core) | whole process, wall clock |")
    print("|---|---:|---:|---:|---:|")
    print(f"| baseline: scalar C, one realization at a time, 1 core | {scalar:.3g} | 1.0 | {scalar / numpy:.1f} | |")
    print(f"| baseline: NumPy vectorised over realizations, 1 core | {numpy:.3g} | {numpy / scalar:.2f} | 1.0 | |")
    print(f"| control: two scalar C processes at once, 2 cores | {pair:.3g} | {pair / scalar:.2f} | {pair / numpy:.1f} | |")
    print(f"| baseline: Numba, fused @njit kernel, SFC64 normals, single-mode, 1 core | {nb_single[0]:.3g} | "
          f"{nb_single[0] / scalar:.2f} | {nb_single[0] / numpy:.1f} | {n / nb_single[1]:.3g} |")
    print(f"| baseline: Numba, coupled 5-mode, 1 core | {nb_coupled[0]:.3g} | | | {nc / nb_coupled[1]:.3g} |")
    for name, (rate, wall) in rows:
        print(f"| pagoda {name} | {rate:.3g} | {rate / scalar:.1f} | {rate / numpy:.1f} | {wall:.3g} |")
    (s1, s1w), (c1, c1w) = rows[0][1], rows[3][1]
    print(f"\nNumPy baseline, whole process 8192 x 6000: {n / numpy_wall:.3g} realization-steps/s.")
    print("\n| 1 core, same problem | pagoda / Numba | pagoda / NumPy |")
    print("|---|---:|---:|")
    print(f"| single-mode, integration rates | {s1 / nb_single[0]:.2f} | {s1 / numpy:.2f} |")
    print(f"| single-mode, whole process (Numba: import + JIT; NumPy: 8192 x 6000) | {s1w / (n / nb_single[1]):.2f} "
          f"| {s1w / (n / numpy_wall):.2f} |")
    print(f"| coupled 5-mode, integration rates | {c1 / nb_coupled[0]:.2f} | |")
    print(f"| coupled 5-mode, whole process | {c1w / (nc / nb_coupled[1]):.2f} | |")
    s1c, c1c = ENGINE_CPU[(tuple(SINGLE), 1, 1)], ENGINE_CPU[(tuple(COUPLED), 1, 1)]
    print(f"| single-mode, whole process in CPU seconds (robust to a loaded machine) | "
          f"{s1c / (n / nb_single[4]):.2f} | {s1c / (n / numpy_cpu[0]):.2f} |")
    print(f"| single-mode, pagoda whole process (CPU s) against the Numba kernel alone (CPU s) | "
          f"{s1c / (n / nb_single[3]):.2f} | |")
    print(f"| coupled 5-mode, whole process in CPU seconds | {c1c / (nc / nb_coupled[4]):.2f} | |")
    print(f"| coupled 5-mode, pagoda whole process (CPU s) against the Numba kernel alone (CPU s) | "
          f"{c1c / (nc / nb_coupled[3]):.2f} | |")
    print(f"\nRates in CPU seconds, whole process: pagoda single {s1c:.3g}, coupled {c1c:.3g}; Numba kernel "
          f"single {n / nb_single[3]:.3g}, coupled {nc / nb_coupled[3]:.3g}; NumPy single {n / numpy_cpu[0]:.3g}.")
    print(f"\nCoupled 5-mode against single-mode per state dimension (12 against 4 states), 1 core: "
          f"pagoda {c1 * 12 / (s1 * 4):.2f} (integration rates; whole process in CPU s "
          f"{c1c * 12 / (s1c * 4):.2f}), Numba {nb_coupled[0] * 12 / (nb_single[0] * 4):.2f}.")
    print("\nSame statistics (pagoda's file against the Numba peer, independent noise; z = difference / "
          "combined standard error):\n")
    print("| problem | observable | statistic | pagoda | Numba | z |")
    print("|---|---|---|---:|---:|---:|")
    for prob, path, st, obs in (("single-mode", single_h5, nb_single[2], ["theta", "tip"]),
                                ("coupled", coupled_h5, nb_coupled[2], ["q1", "q3", "tip"])):
        for o, stat, a, b, z in agreement(path, st, obs):
            print(f"| {prob} | {o} | {stat} | {a:.6g} | {b:.6g} | {z:+.2f} |")
    shutil.rmtree(tmpdir)
    if not args.skip_parallel:
        w11, i11 = wall_of(DEFAULT_JOB, 1, 1, args.repeat)
        w12, i12 = wall_of(DEFAULT_JOB, 1, 2, args.repeat)
        w21, i21 = wall_of(DEFAULT_JOB, 2, 1, args.repeat)
        print(f"\nParallel efficiency, {DEFAULT_JOB[0]} (whole process; integration alone in brackets):\n")
        print("| ranks x threads | wall s | efficiency vs 1 x 1 |")
        print("|---|---:|---:|")
        print(f"| 1 x 1 | {w11:.2f} ({i11:.2f}) | 1 |")
        print(f"| 1 x 2 | {w12:.2f} ({i12:.2f}) | {w11 / (2 * w12):.2f} ({i11 / (2 * i12):.2f}) |")
        print(f"| 2 x 1 | {w21:.2f} ({i21:.2f}) | {w11 / (2 * w21):.2f} ({i11 / (2 * i21):.2f}) |")
    per_path(paths, args.repeat)
    print(f"\nLoad average (1 min) before: {load_before}, after: {load_average()}.")


def cpu_name():
    try:
        with open("/proc/cpuinfo") as f:
            name = next((ln.split(":", 1)[1].strip() for ln in f if ln.startswith("model name")), "")
        with open("/proc/cpuinfo") as f:
            flags = next((ln.split(":", 1)[1].split() for ln in f if ln.startswith("flags")), [])
        ext = [x for x in ("avx2", "fma", "avx512f") if x in flags]
        return f"{name or platform.machine()} ({', '.join(ext) or 'no AVX'})"
    except OSError:
        return platform.processor() or platform.machine()


if __name__ == "__main__":
    main()
