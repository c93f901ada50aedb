"""What the misses of `pagoda check`'s estimate scale with (BENCHMARKS.md, 2026-12-20 session 4):
one setting varied at a time on one or a few design points (--points), the variants of a
group run alternately, CPU seconds of the process tree (user + system, robust to the
machine's other users, unlike wall time), the median of --rounds rounds.

Groups:
  modes    eb_equidistant, 4096 realizations: point 0 (mode 1, 6 steps per output time)
           against point 4 (mode 5, 306 steps per output) at the same 9000 model steps, and
           point 0 with an output time every 6th job.dt: does a step cost the same in every
           mode, and what do the output times add?
  outputs  bench/cost_outputs.cfg (sdof, 4 states, 3 observables), output time at every step
           against every 50th, same steps: the record pass alone.
  building outrigger_building: 8 points of the column study (column_EA 1e12, and 5e10), the
           same count of the sweep, with and without the exceedance reducers, and the column
           study's 8 points at 100 instead of 200 realizations: does a point's cost depend on
           the columns, the damper, the reducers, the lanes?

Usage: /usr/bin/python3 bench/estimate_diagnose.py [--rounds 5] [GROUP...]"""
import argparse
import os
import resource
import statistics
import subprocess
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
PAGODA = os.environ.get("PAGODA_BIN", os.path.join(ROOT, "build", "pagoda"))
ENV = dict(os.environ, OMP_NUM_THREADS="1", OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1")

EB, R4096 = "jobs/eb_equidistant.cfg", ["job.realizations=4096", "output.samples=0"]
OB_COL, OB_SWEEP = "jobs/outrigger_building_column_study.cfg", "jobs/outrigger_building_sweep.cfg"
GROUPS = {
    "modes": [("point 0, mode 1: 9000 steps, 1501 output times", EB, "0:1", R4096),
              ("point 4, mode 5: 9180 steps, 31 output times", EB, "4:5", R4096 + ["job.duration=0.6"]),
              ("point 0, output_every 6: 9000 steps, 251 output times", EB, "0:1", R4096 + ["job.output_every=6"]),
              ("point 0, 270 steps (start-up and set-up)", EB, "0:1", R4096 + ["job.duration=0.6"])],
    "outputs": [("256 x 32, output every step", "bench/cost_outputs.cfg", None,
                 ["job.realizations=8192", "job.output_every=1"]),
                ("256 x 32, output every 50th step", "bench/cost_outputs.cfg", None,
                 ["job.realizations=8192", "job.output_every=50"])],
    "building": [("column study points 0-7 (EA 1e12)", OB_COL, "0:8", []),
                 ("column study points 32-39 (EA 5e10, the sweep's)", OB_COL, "32:40", []),
                 ("sweep points 0-7", OB_SWEEP, "0:8", []),
                 ("sweep points 0-7 without exceedance", None, "0:8", []),
                 ("column study points 0-7, 100 realizations", OB_COL, "0:8", ["job.realizations=100"])],
}


def cpu(job, sets, points):
    with tempfile.TemporaryDirectory() as tmp:
        cmd = [PAGODA, "run", job, "-o", os.path.join(tmp, "d.h5"), "-q"] + [a for s in sets for a in ("--set", s)]
        if points:
            cmd += ["--points", points]
        r0 = resource.getrusage(resource.RUSAGE_CHILDREN)
        subprocess.run(cmd, cwd=ROOT, env=ENV, check=True, capture_output=True)
        r1 = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r1.ru_utime - r0.ru_utime + r1.ru_stime - r0.ru_stime


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--rounds", type=int, default=5)
    ap.add_argument("groups", nargs="*", default=list(GROUPS))
    args = ap.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        # the sweep without its exceedance thresholds (they cannot be unset with --set)
        no_exc = os.path.join(tmp, "sweep_no_exceedance.cfg")
        with open(os.path.join(ROOT, OB_SWEEP)) as f, open(no_exc, "w") as g:
            g.writelines(ln for ln in f if "exceedance" not in ln)
        for name in args.groups:
            variants = [(label, job or no_exc, pts, sets) for label, job, pts, sets in GROUPS[name]]
            times = [[] for _ in variants]
            for _ in range(args.rounds):
                for i, (_, job, pts, sets) in enumerate(variants):
                    times[i].append(cpu(job, sets, pts))
            print(f"\n{name} (load average {open('/proc/loadavg').read().split()[0]}):\n")
            print("| variant | CPU s, median | runs |\n|---|---:|---|")
            for (label, *_), t in zip(variants, times):
                print(f"| {label} | {statistics.median(t):.3f} | {' '.join(f'{x:.2f}' for x in t)} |", flush=True)


if __name__ == "__main__":
    main()
