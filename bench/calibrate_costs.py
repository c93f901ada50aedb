"""Measure, on this machine, the costs `pagoda check` estimates wall time from, and write
them to the cost file (default bench/costs.txt, which `cmake --install` installs as
<prefix>/share/pagoda/costs.txt; PAGODA_COST_FILE chooses another at run time).

First the record pass of an output time (the divergence check and ensemble sums, which run at
output times only): bench/cost_outputs.cfg with an output time at every step and at every
50th (alternating runs, the median of the paired differences), the "output" line, in seconds per output time per lane per observable; every block-step
measured after it has its output times' share of that taken out, since the estimate adds it
per output time (a mode sweep's points step 6 to 306 times per output).
Per (model, excitation) of the shipped jobs, on the job whose points reach the pair's
smallest state dimension (the first such), in CPU seconds of the process tree: (1) the plan's
set-up, as the CPU time of `pagoda check` (which builds every point's plan, as every rank of
a run does, and integrates nothing) less that of a trivial job, per step of every point (the
buffeting records' cross-spectra are factored at a number of frequencies that follows the
duration); (2) at the point of the smallest state dimension, seconds per lane-step per state
dimension (lanes padded to the noise quantum, as the lane loops run them) and seconds per
block-step besides, from blocks of min(realizations, block) lanes and of 16 lanes, each as
the difference of a run of 2m such blocks and one of m (alternating: the median of the
paired differences) (job.block = lanes, job.realizations =
2m or m x lanes) on that point alone (--points), m chosen so that the longer run takes about
--target-seconds and at least the runs' fixed part (grown when it came out smaller): start-up,
the plan's set-up and the write are the same in both runs and cancel (a difference of durations, as before 2026-12-20 session 4, was capped at the job's
duration: runs of 0.1-0.2 s whose difference the load and the set-up drowned); a duration
shorter than the job's only when one block would take more than half of --target-seconds;
(3) when another point of the pair's shipped jobs has a larger state dimension (the
pendulum's or the pagoda's branches, the coupled MR form), the same block at the point of the
largest: the cost per lane-step of each state dimension beyond the first point's (/n_ref,
/marginal). Then the process start-up (a 1-point
run of bench/cost_points.cfg, alone and under `mpirun -n 2`: wall seconds, the least of
5 runs, since it is mostly waiting) and the fixed cost per design point (400 tiny points
of the same job). The other figures are medians of --repeat runs, on 1 rank x 1 thread,
in CPU seconds of the process tree (user + system): on a machine others share, the wall
time measures them too, while a run alone on its cores takes its CPU time.

Lines of the file: ISA_PATH KEY SECONDS. Lines of other ISA paths are kept, so one file
holds the paths a binary with runtime dispatch can take (run it once per path). Usage,
from the top of the repository after scripts/build (scripts/calibrate-costs wraps it):
    /usr/bin/python3 bench/calibrate_costs.py [-o bench/costs.txt] [--repeat 3] [JOB...]"""
import argparse
import glob
import os
import re
import resource
import statistics
import subprocess
import sys
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
PAGODA = os.environ.get("PAGODA_BIN", os.path.join(ROOT, "build", "pagoda"))
ENV = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1",
           OMPI_MCA_rmaps_base_oversubscribe="1", OMP_NUM_THREADS="1", PAGODA_COST_FILE="/dev/null")


def check(job, sets=()):
    """What `pagoda check` says of the job: cost key, state dimension, ISA path, realizations,
    steps and step."""
    cmd = [PAGODA, "check", job] + [a for s in sets for a in ("--set", s)]
    out = subprocess.run(cmd, cwd=ROOT, env=ENV, capture_output=True, text=True)
    if out.returncode != 0:
        return None
    m = re.search(r"cost key (\S+); state dimension (\d+), (\d+) steps per job.dt at point 0; (\d+) observables "
                  r"at (\d+) output times; ISA path (\S+)", out.stdout)
    r = re.search(r"realizations per point: (\d+), in (\d+) blocks of up to (\d+)", out.stdout)
    p = re.search(r"design points: (\d+)", out.stdout)
    s = re.search(r"steps: (\d+) of ([0-9.e+-]+) (s|tau)", out.stdout)
    rng = re.search(r"state dimension over the points: (\d+) \(point (\d+)\) to (\d+) \(point (\d+)\)", out.stdout)
    if not (m and r and s and rng):
        return None
    return dict(key=m.group(1), n_state=int(m.group(2)), substeps=int(m.group(3)), n_obs=int(m.group(4)),
                n_out=int(m.group(5)), isa=m.group(6),
                lo_state=int(rng.group(1)), lo_point=int(rng.group(2)), hi_state=int(rng.group(3)),
                hi_point=int(rng.group(4)),
                realizations=int(r.group(1)), n_points=int(p.group(1)),
                block=int(r.group(3)), n_steps=int(s.group(1)), dt=float(s.group(2)), text=out.stdout,
                records=bool(re.search(r"excitation: [0-9.e+-]+ MB per realization", out.stdout)))


def check_cpu(job, sets):
    """CPU seconds of `pagoda check`: it builds the plan of every point, as every rank of a
    run does before integrating, and integrates nothing."""
    cmd = [PAGODA, "check", job, "--threads", "1"] + [a for s in sets for a in ("--set", s)]
    c0 = children_cpu()
    subprocess.run(cmd, cwd=ROOT, env=ENV, capture_output=True, text=True, check=True)
    return children_cpu() - c0


def children_cpu():
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def wall_of(job, sets, ranks=1, points="0:1"):
    """Wall seconds of the whole process."""
    with tempfile.TemporaryDirectory() as tmp:
        cmd = [PAGODA, "run", job, "-o", os.path.join(tmp, "c.h5"), "-q"] + [a for s in sets for a in ("--set", s)]
        if points:
            cmd += ["--points", points]
        if ranks > 1:
            cmd = ["mpirun", "-n", str(ranks)] + cmd
        start = time.perf_counter()
        subprocess.run(cmd, cwd=ROOT, env=ENV, capture_output=True, text=True, check=True)
        return time.perf_counter() - start


def run(job, sets, ranks=1, points="0:1"):
    """(CPU seconds of the whole process tree, integration seconds, realization-steps/s) of
    the design points `points` (None: all). CPU seconds, not wall: on a shared machine the
    wall time measures the other users; a run alone on its cores takes its CPU time (the
    wait for MPI's start-up aside, which the start-up entries then miss: a few tenths of a
    second)."""
    with tempfile.TemporaryDirectory() as tmp:
        cmd = [PAGODA, "run", job, "-o", os.path.join(tmp, "c.h5")] + [a for s in sets for a in ("--set", s)]
        if points:
            cmd += ["--points", points]
        if ranks > 1:
            cmd = ["mpirun", "-n", str(ranks)] + cmd
        c0 = children_cpu()
        out = subprocess.run(cmd, cwd=ROOT, env=ENV, capture_output=True, text=True)
        cpu = children_cpu() - c0
    if out.returncode != 0:
        raise RuntimeError(f"{' '.join(cmd)}: exit {out.returncode}: {out.stderr.strip()[-400:]}")
    m = re.search(r"pagoda: ([0-9.e+-]+) s on \d+ rank\(s\) x \d+ thread\(s\), ([0-9.e+-]+) realization-steps/s",
                  out.stderr)
    return cpu, float(m.group(1)), float(m.group(2))


QUANTUM = 16  # PG_RNG_LANE_QUANTUM (src/core/rng.h): the lane loops run blocks padded to it


def padded(lanes):
    return (lanes + QUANTUM - 1) // QUANTUM * QUANTUM


def block_step_seconds(job, sets, point, lanes, n_steps, target_seconds, repeat):
    """CPU seconds per step of one block of `lanes` lanes at the point (sets fix the
    duration): the difference of runs of 2m and of m such blocks (job.block = lanes,
    job.realizations = 2m or m x lanes), divided by m blocks x n_steps model steps. Both runs
    build the same plan, start up and write the same point, so start-up, the plan's set-up
    and the write cancel, whatever they cost; m is chosen so that the longer run takes about
    target_seconds, which a shared machine's noise (a few hundredths of a second per run)
    cannot drown. Returns (seconds per block-step, m)."""
    p = f"{point}:{point + 1}"

    def blocks(m):
        return sets + [f"job.block={lanes}", f"job.realizations={m * lanes}", "output.samples=0"]

    _, _, rate = run(job, blocks(1), points=p)  # the integration's rate gives a first m
    block_s = lanes * n_steps / rate
    m = max(1, int(round(target_seconds / (2.0 * block_s))))
    for _ in range(4):
        # the two runs alternate and the median of the paired differences is kept: a machine
        # whose speed drifts between rounds shifts both runs of a pair alike
        pairs = [(run(job, blocks(2 * m), points=p)[0], run(job, blocks(m), points=p)[0]) for _ in range(repeat)]
        d = statistics.median(big - small for big, small in pairs)
        # what both runs pay besides the blocks: start-up, and the plan's set-up of every
        # point of the job (the buffeting sweeps' cross-spectra: seconds), whose noise does
        # not cancel, so the difference is made at least as large as it
        fixed = max(0.0, statistics.median(small for _, small in pairs) - d)
        # the rate is of wall time, which a loaded machine stretches: when the difference
        # (the CPU seconds of m blocks) came out under half of what was aimed at, m grows to it
        goal = max(0.5 * target_seconds, fixed)
        if d >= 0.5 * goal or m >= 4096:
            break
        m = min(4096, m * 16, max(2 * m, int(m * goal / max(d, 1e-3))))
    return max(0.0, d) / (m * n_steps), m


def output_cost(target_seconds, repeat):
    """CPU seconds of recording one output time, per lane and observable (the "output" line):
    bench/cost_outputs.cfg, m blocks of 256 lanes, run with an output time at every step and
    at every 50th (the same steps, plan and write), alternating; the median of the paired
    differences per output time dropped, per lane and per observable."""
    job = os.path.join("bench", "cost_outputs.cfg")
    info = check(job)
    lanes, steps, sparse_every = 256, info["n_steps"], 50

    def sets(every, m):
        return [f"job.output_every={every}", f"job.block={lanes}", f"job.realizations={m * lanes}"]

    # m blocks of about target_seconds of CPU time (the 2 x m - m difference of
    # block_step_seconds, doubled)
    _, m = block_step_seconds(job, ["job.output_every=1"], 0, lanes, steps, target_seconds, 1)
    m *= 2
    diffs = [run(job, sets(1, m))[0] - run(job, sets(sparse_every, m))[0] for _ in range(repeat)]
    dropped = (steps + 1) - (steps // sparse_every + 1)
    return max(0.0, statistics.median(diffs) / (m * lanes * dropped * info["n_obs"]))


def model_cost(job, info, target_seconds, repeat, check_floor, record, hi_job=None, at=None):
    """The pair's costs on the job, as a dict: cost (seconds per lane-step per state
    dimension at the point of the smallest state dimension), per_step (seconds per
    block-step besides), n_ref and marginal (when another point has a larger state
    dimension: the cost per lane-step per state dimension beyond n_ref, measured there),
    setup_step (the plan's set-up per step of each point), point (a point's setup when the
    job integrates next to nothing), and what was measured (lanes, steps).
    record: the "output" cost (seconds per output time per lane per observable), taken out
    of every block-step measured here, since the estimate adds it per output time.
    hi_job: (job, info) of the pair's point of the largest state dimension over the shipped
    jobs (default this job's). at: (point, lanes): only the CPU seconds per step of a block
    of that many lanes at that point, its output times' share taken out."""
    lanes = min(info["realizations"], info["block"])
    if at:
        lanes = at[1]
    elif lanes >= QUANTUM and not info["records"]:
        # a block of at least 128 lanes (or the job's block): the difference from one
        # quantum then stands out of the noise of a shared machine, so the per-block-step
        # cost that a larger block amortises is seen
        lanes = max(lanes, min(info["block"], 128))
    n, lo, k = info["lo_state"], (at[0] if at else info["lo_point"]), info["substeps"]
    P = info["n_points"]
    pts = f"{lo}:{lo + 1}"
    out_every = info["n_steps"] // (info["n_out"] - 1) if info["n_out"] > 1 else info["n_steps"] + 1
    # steps here are the job's (job.duration / job.dt); the point steps substeps times as
    # often (job.steps_per_period), which the rate and the costs count.
    # A first short run gives the rate; then one block is made at most half of
    # target_seconds by a shorter duration, and block_step_seconds repeats blocks up to it
    probe_steps = min(info["n_steps"], max(20, int(2e5 / (lanes * k))))
    shrunk = [f"job.duration={probe_steps * info['dt']!r}"] if probe_steps < info["n_steps"] else []
    # output.samples = 0: a job's sample histories need as many realizations
    sets = [f"job.realizations={lanes}", f"job.block={lanes}", "output.samples=0"]
    try:
        _, _, rate = run(job, sets + shrunk, points=pts)
    except RuntimeError:
        shrunk, probe_steps = [], info["n_steps"]
        _, _, rate = run(job, sets, points=pts)
    steps = min(info["n_steps"], max(probe_steps, int(0.5 * target_seconds * rate / (lanes * k))))
    if info["records"]:
        # an excitation that keeps each realization's records (buffeting: 8 n M bytes per
        # lane, M following the duration): reading them costs more per step the longer they
        # are (289 MB per block of 64 at 300 s), so it is measured at the job's own duration
        steps = info["n_steps"]
    shrunk = [f"job.duration={steps * info['dt']!r}"]
    out = dict(lanes=lanes, steps=steps * k, n_state=n, point_index=lo, cost=0.0, per_step=0.0, setup_step=0.0,
               n_ref=None, marginal=None, point=None, hi=None, blocks=None)

    # the plan's set-up: every run builds every point's plan, whichever points it
    # integrates; `pagoda check` does just that. Below check_floor (noise) it is nothing.
    as_run = sets + (shrunk if info["n_steps"] * k >= 20 else [])
    setup = statistics.median(check_cpu(job, as_run) for _ in range(repeat)) - check_floor
    if setup > 0.05:
        out["setup_step"] = setup / (P * steps * k)

    if info["n_steps"] * k < 20:
        # nothing to integrate to speak of (a damping map): the point's cost is its plan's
        # set-up (the complex modes: setup_step above, from `check`) and what a run adds per
        # point integrated, the difference of 1 and of 1 + m points (the set-up cancels)
        m = min(2000, info["n_points"] - 1)  # all of them: a few ms each, lost in the noise over 40
        one = statistics.median(run(job, sets)[0] for _ in range(repeat))
        more = statistics.median(run(job, sets, points=f"0:{m + 1}")[0] for _ in range(repeat)) if m > 0 else one
        out["point"] = max(0.0, (more - one) / m if m > 0 else 0.0)
        return out

    def seconds_per_step(r, point):
        """CPU seconds per step of a block of r lanes at the point, less its output times'
        record pass (added by the estimate per output time)."""
        t, m = block_step_seconds(job, shrunk, point, r, steps * k, target_seconds, repeat)
        n_out = steps // out_every + 1
        out["blocks"] = out["blocks"] or m
        return max(0.0, t - record * info["n_obs"] * r * n_out / (steps * k))

    t_big = seconds_per_step(lanes, lo)
    if at:
        return t_big
    out["cost"] = t_big / (n * padded(lanes))
    if padded(lanes) > QUANTUM:
        # one noise quantum of lanes (the lane loops run 1 realization as 16 too, but the
        # per-realization work, the buffeting records, follows the realizations)
        t_small = seconds_per_step(QUANTUM, lo)
        c = (t_big - t_small) / (n * (padded(lanes) - QUANTUM))
        st = t_small - c * n * QUANTUM
        if c > 0 and st >= 0:
            out["cost"], out["per_step"] = c, st
    job_h, info_h = hi_job or (job, info)
    if info_h["hi_state"] > n:
        # the point of the largest state dimension, at the same lanes (its own job's steps):
        # its cost per lane-step
        hi = info_h["hi_point"]
        t_hi = model_cost(job_h, info_h, target_seconds, repeat, check_floor, record, at=(hi, lanes))
        lane_hi = (t_hi - out["per_step"]) / padded(lanes)
        out["n_ref"] = n
        out["marginal"] = max(0.0, (lane_hi - out["cost"] * n) / (info_h["hi_state"] - n))
        out["hi"] = (f"{job_h} point {hi}", info_h["hi_state"])
    return out


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("-o", "--output", default=os.path.join(ROOT, "bench", "costs.txt"))
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--target-seconds", type=float, default=0.6)
    ap.add_argument("jobs", nargs="*", help="calibrate on these jobs only (default: jobs/*.cfg)")
    args = ap.parse_args()
    if not os.path.exists(PAGODA):
        sys.exit(f"calibrate_costs: {PAGODA} is missing; run scripts/build first")
    points_job = os.path.join("bench", "cost_points.cfg")
    info = check(points_job)
    if not info:
        sys.exit("calibrate_costs: pagoda check bench/cost_points.cfg failed")
    isa = info["isa"]
    run(points_job, [])  # once first, for the file system's cache
    # the start-up is mostly waiting (MPI's, the HDF5 file's), so it is wall time, the least
    # of the runs (the least disturbed by the machine's other users); 1 point of 2 x 10 steps
    start1, start2, one, many = [], [], [], []
    for _ in range(max(args.repeat, 5)):
        start1.append(wall_of(points_job, []))
        start2.append(wall_of(points_job, [], ranks=2))
    for _ in range(args.repeat):
        one.append(run(points_job, [])[0])
        many.append(run(points_job, [], points=None)[0])
    startup, startup_mpi = min(start1), min(start2)
    # what `pagoda check` costs with next to no plan to build: subtracted from the set-up
    check_floor = statistics.median(check_cpu(points_job, []) for _ in range(args.repeat))
    per_point = max(0.0, (statistics.median(many) - statistics.median(one)) / 399.0)
    # the record pass of an output time, which every pair's block-steps below are measured
    # without (a pair's calibration point may record every step or every 306th)
    record = output_cost(args.target_seconds, args.repeat)
    print(f"start-up {startup:.3g} s, under mpirun -n 2 {startup_mpi:.3g} s, per point {per_point:.3g} s, "
          f"per output time, lane and observable {record:.3g} s", file=sys.stderr)
    lines = []
    seen = set()
    # the sweeps first, then the optimize jobs for pairs no sweep has (sdof/kanai_tajimi)
    jobs = sorted(args.jobs or glob.glob(os.path.join("jobs", "*.cfg")), key=lambda j: (os.path.basename(j).startswith("optimize_"), j))
    infos = {job: check(job) for job in jobs}
    # per pair, the job whose points reach the smallest state dimension and the one whose
    # points reach the largest (the first on a tie): the cost is measured at the first, the
    # marginal cost of a state dimension at the second
    narrowest, widest = {}, {}
    for job, inf in infos.items():
        if inf and (inf["key"] not in narrowest or inf["lo_state"] < narrowest[inf["key"]][1]["lo_state"]):
            narrowest[inf["key"]] = (job, inf)
        if inf and (inf["key"] not in widest or inf["hi_state"] > widest[inf["key"]][1]["hi_state"]):
            widest[inf["key"]] = (job, inf)
    for first in jobs:
        # the one point alone: the pair's cost, not the sweep's
        if not infos[first] or infos[first]["key"] in seen:
            continue
        job, info_j = narrowest[infos[first]["key"]]
        seen.add(info_j["key"])
        try:
            c = model_cost(job, info_j, args.target_seconds, args.repeat, check_floor, record,
                           hi_job=widest[info_j["key"]])
        except RuntimeError as e:
            print(f"calibrate_costs: {job}: {e}", file=sys.stderr)
            continue
        key = info_j["key"]
        where = (f"{job}, point {c['point_index']}, {c['lanes']} x {c['steps']}, {c['n_state']} states"
                 + (f", {2 * c['blocks']} - {c['blocks']} blocks" if c["blocks"] else ""))
        print(f"{key}: {c}", file=sys.stderr)
        lines.append(f"{isa} {key} {c['cost']:.4g}   # {where}")
        lines.append(f"{isa} {key}/step {c['per_step']:.4g}")
        if c["marginal"] is not None:
            lines.append(f"{isa} {key}/n_ref {c['n_ref']}")
            lines.append(f"{isa} {key}/marginal {c['marginal']:.4g}   # {c['hi'][0]}, {c['hi'][1]} states")
        if c["setup_step"] > 0:
            lines.append(f"{isa} {key}/setup_step {c['setup_step']:.4g}   # CPU s of pagoda check per point-step")
        if c["point"] is not None:
            lines.append(f"{isa} {key}/point {c['point']:.4g}   # the point's setup: CPU s, (1 + m points - 1 point) / m")
    lines[:0] = [f"{isa} startup {startup:.4g}   # wall s of a 1-point, 20-realization-step run, 1 rank (least of runs)",
                 f"{isa} startup_mpirun {startup_mpi:.4g}   # the same under mpirun -n 2",
                 f"{isa} point {per_point:.4g}   # CPU s per design point: setup, merge, write (bench/cost_points.cfg)",
                 f"{isa} output {record:.4g}   # CPU s per output time, lane and observable (bench/cost_outputs.cfg)"]
    kept = []
    if os.path.exists(args.output):
        # other ISA paths' lines, and, when only some jobs were measured, this path's lines
        # of the pairs not measured now
        def keep(ln):
            f = ln.split()
            if f[0] != isa:
                return True
            pair = "/".join(f[1].split("/")[:2])
            return bool(args.jobs) and "/" in f[1] and pair not in seen
        with open(args.output) as f:
            kept = [ln.rstrip("\n") for ln in f if ln.strip() and not ln.startswith("#") and keep(ln)]
    with open(args.output, "w") as f:
        f.write("# pagoda's measured costs, per ISA path: ISA_PATH KEY SECONDS (KEY: startup, startup_mpirun,\n"
                "# point, model/excitation in seconds per lane-step per state dimension, model/excitation/step\n"
                "# in seconds per block-step, /n_ref and /marginal: the cost per lane-step per state dimension\n"
                "# beyond n_ref states, /setup_step: the plan's set-up per step of each point, output: the record\n"
                "# pass per output time, lane and observable; src/run/estimate.h).\n"
                f"# Written by bench/calibrate_costs.py on {time.strftime('%Y-%m-%d', time.gmtime())}, "
                f"{cpu_name()}; regenerate with scripts/calibrate-costs.\n")
        for ln in kept + lines:
            f.write(ln + "\n")
    print(f"calibrate_costs: wrote {args.output} ({len(lines)} lines for {isa})", file=sys.stderr)


def cpu_name():
    try:
        with open("/proc/cpuinfo") as f:
            for ln in f:
                if ln.startswith("model name"):
                    return ln.split(":", 1)[1].strip() + f", {os.cpu_count()} cores"
    except OSError:
        pass
    return f"{os.cpu_count()} cores"


if __name__ == "__main__":
    main()
