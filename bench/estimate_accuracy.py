"""How close `pagoda check`'s wall-time estimate comes to the measured wall time, on every
shipped job (jobs/*.cfg), for BENCHMARKS.md. For each job: the estimate `check` prints for
the ranks x threads given, then the whole `pagoda run` process timed (mpirun included for
more than one rank), and their ratio. Jobs longer than --budget seconds by the estimate are
shrunk with --set (fewer realizations, then a shorter duration) and the table says how.
On a machine others load, the wall time measures them too: the last column adds to the CPU
seconds per worker the start-up's waiting (the least wall less the CPU of a trivial run),
which is what the run would take alone on its cores.
The optimize jobs' candidates are not a sweep: `check` estimates their grid or single point,
and the table shows the measured `pagoda run` of that point set (what `check` describes).

Usage, from the top of the repository after scripts/build and scripts/calibrate-costs:
    /usr/bin/python3 bench/estimate_accuracy.py [--ranks 1] [--threads 1] [--budget 20] [JOB...]"""
import argparse
import glob
import os
import re
import resource
import subprocess
import sys
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
PAGODA = os.environ.get("PAGODA_BIN", os.path.join(ROOT, "build", "pagoda"))
ENV = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1",
           OMPI_MCA_rmaps_base_oversubscribe="1")


def check(job, sets, ranks, threads):
    cmd = [PAGODA, "check", job, "--ranks", str(ranks), "--threads", str(threads)]
    for s in sets:
        cmd += ["--set", s]
    out = subprocess.run(cmd, cwd=ROOT, env=ENV, capture_output=True, text=True)
    if out.returncode != 0:
        return None
    m = re.search(r"about ([0-9.e+-]+) s \(integration", out.stdout)
    r = re.search(r"realizations per point: (\d+)", out.stdout)
    st = re.search(r"steps: (\d+) of ([0-9.e+-]+) (s|tau)", out.stdout)
    measured = "costs measured on this machine" in out.stdout
    return dict(seconds=float(m.group(1)), realizations=int(r.group(1)), n_steps=int(st.group(1)),
                dt=float(st.group(2)), measured=measured)


def measure(job, sets, ranks, threads):
    with tempfile.TemporaryDirectory() as tmp:
        cmd = [PAGODA, "run", job, "-o", os.path.join(tmp, "a.h5"), "-q"]
        for s in sets:
            cmd += ["--set", s]
        if ranks > 1:
            cmd = ["mpirun", "-n", str(ranks)] + cmd
        r0 = resource.getrusage(resource.RUSAGE_CHILDREN)
        start = time.perf_counter()
        out = subprocess.run(cmd, cwd=ROOT, env=dict(ENV, OMP_NUM_THREADS=str(threads)), capture_output=True,
                             text=True)
        wall = time.perf_counter() - start
        r1 = resource.getrusage(resource.RUSAGE_CHILDREN)
    if out.returncode != 0:
        raise RuntimeError(out.stderr.strip()[-300:])
    # CPU seconds of the process tree per worker: the wall time the run would take alone on
    # its ranks x threads cores (on a shared machine the wall time measures the others too)
    cpu = (r1.ru_utime - r0.ru_utime + r1.ru_stime - r0.ru_stime) / (ranks * threads)
    return wall, cpu


def shrink(job, info, budget, ranks, threads):
    """--set overrides that bring the job's estimate under budget seconds."""
    sets = []
    est = info["seconds"]
    if est <= budget:
        return sets, info
    # fewer realizations first (keeps every point and step), not below 32
    factor = budget / est
    r = max(32, int(info["realizations"] * factor))
    if r < info["realizations"]:
        sets.append(f"job.realizations={r}")
        # sample histories cannot outnumber the realizations
        sets.append("output.samples=0")
        info = check(job, sets, ranks, threads) or info
    if info["seconds"] > budget:
        steps = max(50, int(info["n_steps"] * budget / info["seconds"]))
        sets.append(f"job.duration={steps * info['dt']!r}")
        info = check(job, sets, ranks, threads) or info
    return sets, info


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--ranks", type=int, default=1)
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--budget", type=float, default=20.0, help="shrink jobs estimated longer than this (s)")
    ap.add_argument("jobs", nargs="*")
    args = ap.parse_args()
    jobs = args.jobs or sorted(glob.glob(os.path.join("jobs", "*.cfg")))
    # the start-up's waiting (MPI's singleton start, the file system), which CPU time does
    # not see: the least wall less the median CPU of 5 runs of a 1-point job of 20 steps
    starts = [measure(os.path.join("bench", "cost_points.cfg"), [], args.ranks, 1) for _ in range(5)]
    wait = max(0.0, min(w for w, _ in starts) - sorted(c for _, c in starts)[2])
    print(f"{args.ranks} rank(s) x {args.threads} thread(s); load average before: {open('/proc/loadavg').read().split()[0]}\n")
    print(f"start-up wait (least wall - median CPU of 5 runs of bench/cost_points.cfg): {wait:.3g} s\n")
    print("| job | shrunk with | estimate s | measured wall s | CPU s per worker | wall / estimate | CPU / estimate "
          "| (CPU + wait) / estimate |")
    print("|---|---|---:|---:|---:|---:|---:|---:|")
    ratios, wall_ratios, loaded_ratios = [], [], []
    for job in jobs:
        info = check(job, [], args.ranks, args.threads)
        if not info:
            print(f"| {job} | (check failed) | | | |")
            continue
        sets, info = shrink(job, info, args.budget, args.ranks, args.threads)
        try:
            wall, cpu = measure(job, sets, args.ranks, args.threads)
        except RuntimeError as e:
            print(f"| {job} | {' '.join(sets)} | {info['seconds']:.3g} | failed: {e} | | | |")
            continue
        ratios.append(cpu / info["seconds"])
        wall_ratios.append(wall / info["seconds"])
        loaded_ratios.append((cpu + wait) / info["seconds"])
        print(f"| {os.path.basename(job)} | {' '.join('`' + s + '`' for s in sets) or '—'} | {info['seconds']:.3g}"
              f"{'' if info['measured'] else ' (fallback)'} | {wall:.3g} | {cpu:.3g} | {wall_ratios[-1]:.2f} | "
              f"{ratios[-1]:.2f} | {loaded_ratios[-1]:.2f} |", flush=True)
    if ratios:
        inside = sum(1 for r in ratios if 0.7 <= r <= 1.3)
        inside_w = sum(1 for r in wall_ratios if 0.7 <= r <= 1.3)
        inside_l = sum(1 for r in loaded_ratios if 0.7 <= r <= 1.3)
        print(f"\nCPU: {inside} of {len(ratios)} within +-30 % (ratios {min(ratios):.2f} .. {max(ratios):.2f}); "
              f"wall: {inside_w} of {len(wall_ratios)} (ratios {min(wall_ratios):.2f} .. {max(wall_ratios):.2f}); "
              f"CPU + wait: {inside_l} of {len(loaded_ratios)} (ratios {min(loaded_ratios):.2f} .. "
              f"{max(loaded_ratios):.2f}); "
              f"load average after: {open('/proc/loadavg').read().split()[0]}")


if __name__ == "__main__":
    sys.exit(main())
