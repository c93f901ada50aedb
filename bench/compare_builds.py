"""Single-mode throughput of two pagoda builds on the same problem, run alternately from
this one script (so machine noise hits both alike): the ratio new/old is what a change
did to speed. Usage, from the repository top:
    /usr/bin/python3 bench/compare_builds.py OLD_PAGODA [--old-job FILE] [--repeat 5] [--isa avx2,avx512]
OLD_PAGODA may be a build from before the settings schemas (it does not know
model.cubic / model.preset): --old-job then gives the same problem in its syntax.
--isa runs each listed path (PAGODA_ISA) in the same alternating rounds. Besides pagoda's
own integration rate, each run's CPU seconds (user + system of the whole process) are
measured: their ratio old/new is what survives a machine shared with other work; so is the
step's CPU cost, ns per realization-step of the whole run less a run of 256 x 60 steps (the
start-up taken out, as bench/run_normals.py does)."""
import argparse
import os
import re
import resource
import statistics
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
NEW = os.path.join(ROOT, "build", "pagoda")
ENV = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1", OMP_NUM_THREADS="1")
OLD_SYNTAX = """job: { name = "bench-single-mode"; model = "eb_outrigger"; seed = 20191219; realizations = 8192;
       dt = 0.05; duration = 300.0; output_every = 10; integrator = "kasdin_srk4"; };
model: { form = "single_mode"; modes = 5; mode = 1; positions = [0.5]; };
excitation: { type = "kanai_tajimi"; units = "dimensionless"; S0 = 1.0e-6; omega_g = 9.42; zeta_g = 0.4;
              envelope = { type = "shinozuka_sato"; beta1 = 0.0075; beta2 = 0.015; }; };
output: { per_realization = true; samples = 0; };
"""


def children_cpu():
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


WORK = 8192 * 6000 - 256 * 60   # the problem less the tiny run (both at dt = 0.05)


def rate(binary, job, out, isa=None):
    """(pagoda's integration rate, CPU seconds of the whole process, CPU ns per
    realization-step of the whole run less a tiny run's)"""
    env = dict(ENV, PAGODA_ISA=isa) if isa else ENV
    cpu = []
    for sets in ((), ("job.realizations=256", "job.duration=3.0")):
        # every repetition writes the same file, and pagoda refuses to replace one silently
        if os.path.exists(out):
            os.remove(out)
        c0 = children_cpu()
        proc = subprocess.run([binary, "run", job, "-o", out] + [a for st in sets for a in ("--set", st)],
                              cwd=ROOT, env=env, capture_output=True, text=True, check=True)
        cpu.append(children_cpu() - c0)
        if not sets:
            r = float(re.search(r"([0-9.e+]+) realization-steps/s", proc.stderr).group(1))
    return r, cpu[0], 1e9 * (cpu[0] - cpu[1]) / WORK


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("old")
    ap.add_argument("--old-job")
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--isa", default="", help="comma-separated PAGODA_ISA paths (default: the automatic one)")
    args = ap.parse_args()
    isas = [i for i in args.isa.split(",") if i] or [None]
    with tempfile.TemporaryDirectory() as tmp:
        old_job = args.old_job
        if not old_job:
            old_job = os.path.join(tmp, "old.cfg")
            with open(old_job, "w") as f:
                f.write(OLD_SYNTAX)
        new_job = os.path.join(ROOT, "bench", "eb_single_mode.cfg")
        old = {i: [] for i in isas}
        new = {i: [] for i in isas}
        for _ in range(args.repeat):
            for i in isas:
                old[i].append(rate(args.old, old_job, os.path.join(tmp, "o.h5"), i))
                new[i].append(rate(NEW, new_job, os.path.join(tmp, "n.h5"), i))
    for i in isas:
        o = statistics.median(r for r, _, _ in old[i])
        n = statistics.median(r for r, _, _ in new[i])
        oc = statistics.median(c for _, c, _ in old[i])
        nc = statistics.median(c for _, c, _ in new[i])
        os_ = statistics.median(st for _, _, st in old[i])
        ns_ = statistics.median(st for _, _, st in new[i])
        ratios = sorted(a[1] / b[1] for a, b in zip(old[i], new[i]))
        step_ratios = sorted(a[2] / b[2] for a, b in zip(old[i], new[i]))
        print(f"single-mode, 1 core, path {i or 'auto'}, median of {args.repeat} alternating runs: "
              f"old {o:.3g}, new {n:.3g} realization-steps/s, new/old = {n / o:.3f} (old runs "
              f"{min(r for r, _, _ in old[i]):.3g}-{max(r for r, _, _ in old[i]):.3g}, new "
              f"{min(r for r, _, _ in new[i]):.3g}-{max(r for r, _, _ in new[i]):.3g}); CPU s of the whole "
              f"process old {oc:.3f}, new {nc:.3f}, old/new = {oc / nc:.3f} (median of the rounds' "
              f"ratios {statistics.median(ratios):.3f}, range {ratios[0]:.3f}-{ratios[-1]:.3f}); step, CPU ns "
              f"per realization-step (whole run less a 256 x 60 run): old {os_:.1f}, new {ns_:.1f}, "
              f"old/new = {os_ / ns_:.3f} (rounds' ratios: median {statistics.median(step_ratios):.3f}, "
              f"range {step_ratios[0]:.3f}-{step_ratios[-1]:.3f})")


if __name__ == "__main__":
    sys.exit(main())
