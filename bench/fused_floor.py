"""The floor of bench/eb_single_mode.cfg's step beyond its normals (issue #20 target 1):
bench/fused_floor.c, the step hand-fused (every stage, the observables and the reducers of a
lane in registers, one loop over the lanes per step), built here for each vector path with
the flags CMakeLists.txt gives that path (its normals from the sources of core/rng.c and
core/normal_*.c built the same way, as bench/run_normals.py builds them), against pagoda's
step on the same path, with its fused stepper (PAGODA_STEPPER=auto) and with the generic one
(PAGODA_STEPPER=generic). Rounds alternate every candidate, CPU time (the machine is shared).
Usage, from the repository top, after scripts/build:
    /usr/bin/python3 bench/fused_floor.py [--rounds 5] [--paths avx2,avx512]
First it checks that the hand-fused step computes pagoda's statistics: the same normals, so
per-realization peak, t_peak, time_rms and the ensemble mean and rms of theta, theta_dot and
tip must be pagoda's to rounding (they are bitwise: the same operations in the same order).
Prints a Markdown table for BENCHMARKS.md: CPU ns per realization-step of
  - the RNG floor: 4 Box-Muller normals per lane per step (pg_rng_normals, 256-lane blocks);
  - the hand-fused step beyond its normals, on normals cycled from a 16-step buffer;
  - the hand-fused step with its normals (the two together, one process);
  - pagoda's whole step (the run of 8192 x 6000 less one of 256 x 60, as bench/run_normals.py),
    fused and generic, and each less the floor: the step's cost beyond its normals."""
import argparse
import os
import resource
import statistics
import subprocess
import sys
import tempfile

import h5py
import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(ROOT, "bench"))
from run_normals import DEFINES, LEVELS, PLAIN_SOURCES, RNG_SOURCES  # noqa: E402

PAGODA = os.path.join(ROOT, "build", "pagoda")
JOB = os.path.join(ROOT, "bench", "eb_single_mode.cfg")
ENV = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1", OMP_NUM_THREADS="1")
OBS = ("theta", "theta_dot", "tip")


def build(level, out_dir):
    flags = LEVELS[level]
    objs = []
    for src in RNG_SOURCES + PLAIN_SOURCES:
        obj = os.path.join(out_dir, f"{level}_{os.path.basename(src)}.o")
        extra = ["-ffast-math", "-fopenmp-simd"] if src in RNG_SOURCES else []
        subprocess.run(["gcc", "-std=c11", "-O3", *flags, *extra, *DEFINES, "-Isrc", "-c", src, "-o", obj],
                       cwd=ROOT, check=True)
        objs.append(obj)
    exe = os.path.join(out_dir, f"bench_fused_floor_{level}")
    subprocess.run(["gcc", "-std=c11", "-O3", "-Wall", "-Wextra", "-Werror", *flags, *DEFINES, "-Isrc",
                    "bench/fused_floor.c", *objs, "-o", exe, "-lm"], cwd=ROOT, check=True)
    return exe


def pagoda(path, stepper, out, realizations, duration=300.0):
    if os.path.exists(out):
        os.remove(out)
    env = dict(ENV, PAGODA_ISA=path, PAGODA_STEPPER=stepper)
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    subprocess.run([PAGODA, "run", JOB, "-o", out, "--quiet", "--set", f"job.realizations={realizations}",
                    "--set", f"job.duration={duration}"], cwd=ROOT, env=env, capture_output=True, check=True)
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    return (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)


def coefficients(h5):
    with h5py.File(h5, "r") as f:
        c = f["coefficients"]
        vals = (c["gamma"][0] + c["H"][0], c["beta"][0], c["V"][0], c["tip_factor"][0])
    return ",".join(float(v).hex() for v in vals)


def check(exe, path, tmp, realizations=512):
    """(identical, compared): how many of pagoda's statistics the hand-fused step
    reproduces bit for bit; raises when one differs by more than rounding."""
    h5 = os.path.join(tmp, f"check_{path}.h5")
    pagoda(path, "generic", h5, realizations)
    txt = os.path.join(tmp, f"check_{path}.txt")
    subprocess.run([exe, coefficients(h5), "check", str(realizations), txt], check=True)
    lanes, sums = {}, {}
    for line in open(txt):
        p = line.split()
        vals = [float.fromhex(v) for v in p[3:]]
        (lanes if p[0] == "lane" else sums)[(int(p[1]), int(p[2]))] = vals
    same = compared = 0
    with h5py.File(h5, "r") as f:
        n = f["results/n_valid"][0]
        for k, name in enumerate(OBS):
            g = f["results"][name]
            T = g["mean"].shape[1]
            mine = {st: np.array([lanes[(r, k)][j] for r in range(realizations)])
                    for j, st in enumerate(("peak", "t_peak", "time_rms"))}
            mine["mean"] = np.array([sums[(k, i)][0] for i in range(T)]) / n
            mine["rms"] = np.sqrt(np.array([sums[(k, i)][1] for i in range(T)]) / n)
            for st, v in mine.items():
                ref = g[st][0]
                compared += 1
                if np.array_equal(v, ref):
                    same += 1
                elif not np.allclose(v, ref, rtol=1e-12, atol=0):
                    raise SystemExit(f"fused_floor: {path} {name} {st} differs from pagoda's beyond rounding")
    return same, compared


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--rounds", type=int, default=5)
    ap.add_argument("--paths", default="avx2,avx512")
    args = ap.parse_args()
    if not os.path.exists(PAGODA):
        sys.exit(f"fused_floor: {PAGODA} is missing; run scripts/build first")
    load0 = os.getloadavg()
    with tempfile.TemporaryDirectory() as tmp:
        exes, checks = {}, {}
        for path in args.paths.split(","):
            exe = build(path, tmp)
            if subprocess.run([exe], capture_output=True).returncode not in (0, 1):  # SIGILL: CPU lacks it
                continue
            exes[path] = exe
            checks[path] = check(exe, path, tmp)
        coeffs = coefficients(os.path.join(tmp, f"check_{next(iter(exes))}.h5"))
        full, tiny = (8192, 300.0), (256, 3.0)
        work = 8192 * 6000 - 256 * 60
        rows = {(p, c): [] for p in exes for c in ("rng", "fused", "rng+fused", "pagoda auto", "pagoda generic")}
        for _ in range(args.rounds):
            for path, exe in exes.items():
                out = subprocess.run([exe, coeffs, "time", "8192", "1"], capture_output=True, text=True,
                                     check=True).stdout
                for line in out.splitlines():
                    w = line.split()
                    if w[0] == "median":
                        rows[path, w[1]].append(float(w[2]))
                for stepper in ("auto", "generic"):
                    h5 = os.path.join(tmp, "t.h5")
                    cpu = pagoda(path, stepper, h5, *full) - pagoda(path, stepper, h5, *tiny)
                    rows[path, f"pagoda {stepper}"].append(cpu / work * 1e9)
    load1 = os.getloadavg()
    med = {k: statistics.median(v) for k, v in rows.items()}
    print(f"load average before: {load0[0]:.2f} {load0[1]:.2f} {load0[2]:.2f}, after: "
          f"{load1[0]:.2f} {load1[1]:.2f} {load1[2]:.2f}; {args.rounds} alternating rounds, medians, "
          "CPU ns per realization-step\n")
    for path, (same, compared) in checks.items():
        print(f"{path}: the hand-fused step reproduces {same} of {compared} of pagoda's statistics bit for bit "
              "(512 realizations)")
    print()
    print("| path | RNG floor | hand-fused beyond the normals | hand-fused with its normals | pagoda fused step "
          "| pagoda generic step | fused step - floor | generic step - floor | generic / fused (beyond floor) "
          "| fused step / floor |")
    print("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|")
    for path in exes:
        fl, hf, hw = med[path, "rng"], med[path, "fused"], med[path, "rng+fused"]
        pa, pg = med[path, "pagoda auto"], med[path, "pagoda generic"]
        print(f"| {path} | {fl:.2f} | {hf:.2f} | {hw:.2f} | {pa:.2f} | {pg:.2f} | {pa - fl:.2f} | {pg - fl:.2f} "
              f"| {(pg - fl) / (pa - fl):.2f} | {pa / fl:.2f} |")


if __name__ == "__main__":
    main()
