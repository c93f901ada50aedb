"""Throughput of pagoda against hand-written baselines, all run from this one script on
the same machine, so only ratios are meaningful. Prints a Markdown table for
BENCHMARKS.md.  Usage (from the repository top, after scripts/build):
    /usr/bin/python3 bench/run_bench.py [--repeat 3]
Every figure is realization-steps per second of wall time of the whole process
(set-up and HDF5 output included), the median of --repeat runs."""
import argparse
import os
import platform
import re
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

SINGLE = ["jobs/eb_position_sweep.cfg", "--set", "sweep.position=[0.5]", "--set", "sweep.mode=[1]",
          "--set", "job.realizations=8192"]              # 8192 x 6000 steps
COUPLED = ["jobs/eb_coupled_position_sweep.cfg", "--set", "sweep.position=[0.5]",
           "--set", "job.realizations=2048", "--set", "job.duration=60"]  # 2048 x 6000 steps


def timed(cmd, env):
    start = time.perf_counter()
    out = subprocess.run(cmd, cwd=ROOT, env=env, capture_output=True, text=True, check=True)
    return time.perf_counter() - start, out.stdout


def engine(job, work, ranks, threads, repeat):
    rates = []
    with tempfile.TemporaryDirectory() as tmp:
        for _ in range(repeat):
            cmd = [PAGODA, "run"] + job + ["-o", os.path.join(tmp, "b.h5"), "--quiet"]
            if ranks > 1:
                cmd = ["mpirun", "-n", str(ranks)] + cmd
            sec, _ = timed(cmd, dict(ENV, OMP_NUM_THREADS=str(threads)))
            rates.append(work / sec)
    return statistics.median(rates)


def baseline(cmd, repeat):
    rates = []
    for _ in range(repeat):
        _, out = timed(cmd, dict(ENV, OMP_NUM_THREADS="1"))
        rates.append(float(re.match(r"([0-9.e+]+) realization-steps/s", out).group(1)))
    return statistics.median(rates)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args()
    for exe in (PAGODA, SCALAR):
        if not os.path.exists(exe):
            sys.exit(f"run_bench: {exe} is missing; run scripts/build first")
    n = 8192 * 6000
    nc = 2048 * 6000
    scalar = baseline([SCALAR, "512", "6000"], args.repeat)
    numpy = baseline(["/usr/bin/python3", "bench/baseline_numpy.py", "8192", "600"], args.repeat)
    rows = [
        ("single-mode, 1 core", engine(SINGLE, n, 1, 1, args.repeat)),
        ("single-mode, 2 cores (1 rank x 2 threads)", engine(SINGLE, n, 1, 2, args.repeat)),
        ("single-mode, 2 cores (2 ranks x 1 thread)", engine(SINGLE, n, 2, 1, args.repeat)),
        ("coupled 5-mode, 1 core", engine(COUPLED, nc, 1, 1, args.repeat)),
        ("coupled 5-mode, 2 cores (1 rank x 2 threads)", engine(COUPLED, nc, 1, 2, args.repeat)),
        ("coupled 5-mode, 2 cores (2 ranks x 1 thread)", engine(COUPLED, nc, 2, 1, args.repeat)),
    ]
    print(f"Machine: {platform.processor() or platform.machine()}, {os.cpu_count()} cores; "
          f"median of {args.repeat} runs.\n")
    print("| run | realization-steps/s | vs scalar C (1 core) | vs NumPy (1 core) |")
    print("|---|---:|---:|---:|")
    print(f"| baseline: scalar C, one realization at a time, 1 core | {scalar:.3g} | 1.0 | {scalar / numpy:.1f} |")
    print(f"| baseline: NumPy vectorised over realizations, 1 core | {numpy:.3g} | {numpy / scalar:.2f} | 1.0 |")
    for name, rate in rows:
        print(f"| pagoda {name} | {rate:.3g} | {rate / scalar:.1f} | {rate / numpy:.1f} |")


if __name__ == "__main__":
    main()
