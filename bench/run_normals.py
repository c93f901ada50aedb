"""Cost per normal of each generator of core/rng.c, on each vector path of the engine, each
path one binary built here from the same sources (bench/bench_normals.c) with the flags
CMakeLists.txt gives that path, the generators measured in one process per binary, rounds
alternating. Prints a Markdown table for BENCHMARKS.md.
Usage (from the repository top, after scripts/build):
    /usr/bin/python3 bench/run_normals.py [--steps 4000] [--rounds 7] [--old-src DIR]
        [--engine [--old-pagoda OLD] [--paths avx2,avx512]]
The sources get gcc -O3, the path's -march/-mprefer-vector-width, and -ffast-math
-fopenmp-simd for core/rng.c and core/normal_*.c (glibc's vector log), as in CMakeLists.txt.
A path the CPU lacks is skipped. With --old-src DIR (a checkout of another commit, e.g.
`git archive main | tar -x -C DIR`) the bench is also built from DIR's sources and the two
builds run alternately, and the table gains before/after columns.
With --engine it also runs build/pagoda on bench/eb_single_mode.cfg (1 core) with each
job.normal, rounds alternating, and prints the whole step's CPU cost beside the RNG floor;
--old-pagoda OLD adds OLD's Box-Muller step on each path of --paths (PAGODA_ISA), alternating
with build/pagoda's: the whole step before and after."""
import argparse
import os
import resource
import statistics
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
# the engine's paths (CMakeLists.txt, PAGODA_ISA_*_FLAGS): x86-64-v4's generic tuning would
# otherwise choose 256-bit vectors, not the avx512 path's 512
LEVELS = {"baseline": ["-march=x86-64"],
          "avx2": ["-march=x86-64-v3", "-mprefer-vector-width=256"],
          "avx512": ["-march=x86-64-v4", "-mprefer-vector-width=512"]}
RNG_SOURCES = ["src/core/rng.c", "src/core/normal_box_muller.c", "src/core/normal_inverse_cdf.c",
               "src/core/normal_ziggurat.c"]
PLAIN_SOURCES = ["src/core/philox_lanes.c"]   # integer code: no -ffast-math, as in CMakeLists.txt
DEFINES = ["-D_DEFAULT_SOURCE", "-D_POSIX_C_SOURCE=200809L"]


def build(level, out_dir, src_root=ROOT, tag="new"):
    """The bench for the path LEVEL from the sources under src_root."""
    flags = LEVELS[level]
    exe = os.path.join(out_dir, f"bench_normals_{tag}_{level}")
    objs = []
    for src in RNG_SOURCES:
        obj = os.path.join(out_dir, f"{tag}_{level}_{os.path.basename(src)}.o")
        subprocess.run(["gcc", "-std=c11", "-O3", *flags, "-ffast-math", "-fopenmp-simd",
                        *DEFINES, "-Isrc", "-c", src, "-o", obj], cwd=src_root, check=True)
        objs.append(obj)
    for src in PLAIN_SOURCES:
        obj = os.path.join(out_dir, f"{tag}_{level}_{os.path.basename(src)}.o")
        subprocess.run(["gcc", "-std=c11", "-O3", *flags, *DEFINES, "-Isrc", "-c", src, "-o", obj],
                       cwd=src_root, check=True)
        objs.append(obj)
    subprocess.run(["gcc", "-std=c11", "-O3", *flags, *DEFINES, "-Isrc", "bench/bench_normals.c",
                    *objs, "-o", exe, "-lm"], cwd=src_root, check=True)
    return exe


def run(exe, steps, rounds):
    out = subprocess.run([exe, str(steps), str(rounds)], capture_output=True, text=True)
    if out.returncode != 0:  # SIGILL: the CPU lacks the level
        return None
    return {name: (float(ns), float(step)) for name, ns, step in
            (line.split() for line in out.stdout.splitlines())}


def child_cpu(cmd, env):
    """CPU seconds (user + system) of one child process run to its end."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    subprocess.run(cmd, cwd=ROOT, env=env, capture_output=True, text=True, check=True)
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    return (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)


def engine(rounds, paths, old_pagoda):
    """{(binary tag, path, job.normal): median CPU ns per realization-step of pagoda on 1
    core}: CPU time, not wall time, because the machine is shared; the start-up (MPI, job,
    HDF5) is taken out by subtracting a run of 256 realizations x 60 steps of the same job.
    Every round runs every candidate once, so a change of load hits all alike."""
    full, tiny = (8192, 300.0), (256, 3.0)   # realizations, duration (dt = 0.05)
    work = 8192 * 6000 - 256 * 60
    candidates = [("new", path, n) for path in paths for n in NAMES]
    if old_pagoda:
        candidates += [("old", path, "box_muller") for path in paths]
    binary = {"new": os.path.join(ROOT, "build", "pagoda"), "old": old_pagoda}
    per_step = {c: [] for c in candidates}
    with tempfile.TemporaryDirectory() as tmp:
        for _ in range(rounds):
            for tag, path, n in candidates:
                env = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1",
                           OMP_NUM_THREADS="1", PAGODA_ISA=path)
                cpu = []
                for realizations, duration in (full, tiny):
                    out_h5 = os.path.join(tmp, f"{tag}-{path}-{n}.h5")
                    if os.path.exists(out_h5):
                        os.remove(out_h5)
                    cpu.append(child_cpu([binary[tag], "run", "bench/eb_single_mode.cfg",
                                          "--set", f"job.normal=\"{n}\"", "--set", f"job.realizations={realizations}",
                                          "--set", f"job.duration={duration}", "-o", out_h5, "--quiet"], env))
                per_step[tag, path, n].append(1e9 * (cpu[0] - cpu[1]) / work)
    return {c: statistics.median(v) for c, v in per_step.items()}, per_step


NAMES = ["box_muller", "inverse_cdf", "ziggurat"]


def median_of(runs, name, column):
    return statistics.median(r[name][column] for r in runs)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--steps", type=int, default=4000)
    ap.add_argument("--rounds", type=int, default=7, help="alternating rounds inside one bench process")
    ap.add_argument("--repeat", type=int, default=5, help="bench processes per build and path, alternating")
    ap.add_argument("--old-src", help="a source tree to build the bench from as well (before/after)")
    ap.add_argument("--engine", action="store_true", help="also time pagoda's whole step per job.normal")
    ap.add_argument("--old-pagoda", help="with --engine: an older pagoda binary, its Box-Muller step beside")
    ap.add_argument("--paths", default="avx2,avx512", help="with --engine: the PAGODA_ISA paths to time")
    args = ap.parse_args()
    with open("/proc/loadavg") as f:
        load_before = f.read().split()[:3]
    runs = {}  # (tag, level) -> [bench results]
    with tempfile.TemporaryDirectory() as tmp:
        exes = {}
        for level in LEVELS:
            exes["new", level] = build(level, tmp)
            if args.old_src:
                exes["old", level] = build(level, tmp, os.path.abspath(args.old_src), "old")
        for _ in range(args.repeat):
            for key, exe in exes.items():
                r = run(exe, args.steps, args.rounds)
                if r is not None:  # SIGILL: the CPU lacks the level
                    runs.setdefault(key, []).append(r)
    print(f"256 lanes x 4 normals per step (bench/eb_single_mode.cfg's block), {args.steps} steps; "
          f"median over {args.repeat} alternating processes of each process's median of {args.rounds} "
          f"alternating rounds; CPU ns per normal (RNG floor per realization-step = 4 x). "
          f"Load average before: {' '.join(load_before)}.\n")
    names = NAMES
    print("| path | Philox alone (uniform bits) | " + " | ".join(names) + " | " +
          " | ".join(f"{n} / box_muller" for n in names[1:]) + " | RNG floor per realization-step |")
    print("|---|" + "---:|" * (2 * len(names) + 1))
    for level in LEVELS:
        r = runs.get(("new", level))
        if r is None:
            print(f"| {level} | (CPU lacks it) |" + " |" * (2 * len(names)))
            continue
        ns = [median_of(r, n, 0) for n in names]
        floor = {n: median_of(r, n, 1) for n in names}
        best = min(names, key=lambda n: floor[n])
        print(f"| {level} | {median_of(r, 'philox_uniforms', 0):.2f} | " + " | ".join(f"{v:.2f}" for v in ns) +
              " | " + " | ".join(f"{v / ns[0]:.2f}" for v in ns[1:]) +
              f" | {floor['box_muller']:.1f} ns (box_muller), {floor[best]:.1f} ns ({best}) |")
    if args.old_src:
        print(f"\nBefore ({args.old_src}) and after (this tree), the same bench, processes alternating; "
              f"ratio = median over the {args.repeat} pairs of before / after:\n")
        print("| path | generator | before, ns per normal | after | before / after | RNG floor before -> after |")
        print("|---|---|---:|---:|---:|---:|")
        for level in LEVELS:
            old, new = runs.get(("old", level)), runs.get(("new", level))
            if old is None or new is None:
                continue
            for n in names:
                ratio = statistics.median(o[n][0] / w[n][0] for o, w in zip(old, new))
                print(f"| {level} | {n} | {median_of(old, n, 0):.2f} | {median_of(new, n, 0):.2f} | {ratio:.2f} | "
                      f"{median_of(old, n, 1):.1f} -> {median_of(new, n, 1):.1f} ns |")
    if args.engine:
        paths = args.paths.split(",")
        step, raw = engine(args.rounds, paths, args.old_pagoda)
        with open("/proc/loadavg") as f:
            load_after = f.read().split()[:3]
        print(f"\npagoda on bench/eb_single_mode.cfg, 1 core (CPU time of the whole run less a tiny "
              f"run's, median of {args.rounds} alternating rounds), against the same path's RNG floor; "
              f"load average after: {' '.join(load_after)}:\n")
        print("| path | job.normal | ns per realization-step | RNG floor (4 normals) | step / floor |")
        print("|---|---|---:|---:|---:|")
        for path in paths:
            floor = runs.get(("new", path))
            for n in NAMES:
                f = median_of(floor, n, 1) if floor else float("nan")
                print(f"| {path} | {n} | {step['new', path, n]:.1f} | {f:.1f} | {step['new', path, n] / f:.2f} |")
        if args.old_pagoda:
            print(f"\nThe whole Box-Muller step, {args.old_pagoda} (before) against build/pagoda (after), "
                  f"same rounds; ratio = median of the per-round before / after:\n")
            print("| path | before, ns per realization-step | after | before / after (range) |")
            print("|---|---:|---:|---:|")
            for path in paths:
                ratios = [o / w for o, w in zip(raw["old", path, "box_muller"], raw["new", path, "box_muller"])]
                print(f"| {path} | {step['old', path, 'box_muller']:.1f} | {step['new', path, 'box_muller']:.1f} | "
                      f"{statistics.median(ratios):.2f} ({min(ratios):.2f}-{max(ratios):.2f}) |")


if __name__ == "__main__":
    main()
