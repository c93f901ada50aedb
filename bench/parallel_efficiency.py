"""Parallel efficiency of the default job on 2 cores, measured so that it survives a loaded
machine whose speed drifts: the configurations run in alternating rounds (the order rotated
each round), and each is compared with the 1 x 1 run and with an "ideal" reference of the
same round.  Usage (from the repository top, after scripts/build):
    /usr/bin/python3 bench/parallel_efficiency.py [--rounds 5] [--set job.realizations=100]

Configurations, every one on the whole job (jobs/outrigger_building_sweep.cfg unless --job):
  1x1    one process, one thread
  1x2    one process, OMP_NUM_THREADS=2
  2x1    mpirun -n 2, one thread per rank
  ideal  two independent 1 x 1 processes started at once on the two halves of the points
         (--points 0:P/2 and P/2:P): what two busy cores give embarrassingly parallel work on
         this machine, with no MPI, no threads and no shared file.  Its time is the later
         of the two.
Efficiency = T(1x1) / (2 T(run)), per round (a round's runs see nearly the same machine),
then the median over the rounds; "vs ideal" = T(ideal) / T(run) removes what the machine
itself loses when both cores are busy.  Times: the whole process as the user sees it (wall
clock from the start of the command to its exit, mpirun included) and the integration alone
(what pagoda prints: "pagoda: X s on N rank(s)").  CPU seconds (user + system of the process
tree, os.wait4) show what a configuration spends beyond the work itself (spinning, start-up).
"Integrating share": of the thread-seconds of the scheduler's run (PAGODA_REPORT_TIMES=1 lines,
src/run/scheduler.h), the part spent integrating -- the rest is waiting for an item, servicing
MPI and the sink, idling after the last item and waiting for the peers: what pagoda's
scheduling loses, whatever the machine does to each item (a build before these lines: --).

Fixed costs, outside the integration, measured in the same rounds (--startup):
  mpirun -n 2 true     mpirun's own start-up and tear-down (outside pagoda's control)
  mpirun -n 1 true
  build/bench/bench_mpi_init, alone (singleton) and under mpirun -n 2: MPI_Init_thread and
  MPI_Finalize only, the MPI library's share of a run's fixed cost
  pagoda 1x1 / 2x1 on a job of two points of one step: pagoda's start-up, MPI_Init,
  planning, the parallel HDF5 file's creation and close (what a run costs beyond its items)
"""
import argparse
import os
import re
import statistics
import subprocess
import sys
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
ENV = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1",
           OMPI_MCA_rmaps_base_oversubscribe="1", OPENBLAS_NUM_THREADS="1", PAGODA_REPORT_TIMES="1")


MPI_INIT = os.path.join(ROOT, "build", "bench", "bench_mpi_init")


def load_average():
    with open("/proc/loadavg") as f:
        return " ".join(f.read().split()[:3])


def run_together(cmds, env):
    """Start every command at once; (wall seconds until the last exits, [stderr], CPU
    seconds of all their process trees)."""
    start = time.perf_counter()
    procs = [subprocess.Popen(c, cwd=ROOT, env=e, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                              text=True) for c, e in zip(cmds, env)]
    errs, cpu = [], 0.0
    for p in procs:
        err = p.stderr.read()
        _, status, ru = os.wait4(p.pid, 0)
        p.returncode = os.waitstatus_to_exitcode(status)
        if p.returncode != 0:
            sys.exit(f"parallel_efficiency.py: {' '.join(p.args)} exited {p.returncode}:\n{err}")
        errs.append(err)
        cpu += ru.ru_utime + ru.ru_stime
    return time.perf_counter() - start, errs, cpu


def pagoda_cmd(args, job, out, ranks, extra, binary=None):
    cmd = [binary or args.pagoda, "run", job, "-o", out, "--overwrite"]
    for s in args.set:
        cmd += ["--set", s]
    cmd += extra
    if ranks > 1:
        cmd = ["mpirun", "-n", str(ranks)] + cmd
    return cmd


REPORT = re.compile(r"pagoda: rank \d+: \d+ items, ([0-9.]+) s integrating, ([0-9.]+) s between items, "
                    r"(-?[0-9.]+) s idle after the last \(thread-seconds, (\d+) thread")


def busy_share(stderr):
    """The workers' share of the run's thread-seconds spent integrating (PAGODA_REPORT_TIMES
    lines: integrating / (integrating + between items + idle after the last + waiting at the
    end)), or None for a build that does not print them. Robust to the machine's load: what
    the scheduler itself loses, not what the machine does to each item."""
    rows = [m for m in (REPORT.search(line) for line in stderr.splitlines()) if m]
    if not rows:
        return None
    busy = sum(float(m.group(1)) for m in rows)
    spent = sum(float(m.group(1)) + float(m.group(2)) + max(float(m.group(3)), 0.0) for m in rows)
    waiting = re.findall(r"([0-9.]+) s waiting for the peers at the end", stderr)
    spent += sum(float(w) * int(m.group(4)) for w, m in zip(waiting, rows))
    return busy / spent if spent > 0 else None


def integration_seconds(stderr):
    m = re.search(r"pagoda: ([0-9.]+) s on \d+ rank", stderr)
    if not m:
        sys.exit("parallel_efficiency.py: pagoda did not print its integration time:\n" + stderr)
    return float(m.group(1))


def n_points(args):
    out = subprocess.run([args.pagoda, "check", args.job] + sum((["--set", s] for s in args.set), []),
                         cwd=ROOT, env=ENV, capture_output=True, text=True, check=True)
    m = re.search(r"design points: (\d+)", out.stdout + out.stderr)
    if not m:
        sys.exit("parallel_efficiency.py: cannot read the number of points from pagoda check:\n" + out.stdout)
    return int(m.group(1))


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--rounds", type=int, default=5)
    ap.add_argument("--job", default="jobs/outrigger_building_sweep.cfg")
    ap.add_argument("--set", action="append", default=[], help="a --set passed to every pagoda run")
    ap.add_argument("--pagoda", default=os.path.join(ROOT, "build", "pagoda"))
    ap.add_argument("--before", help="another build of pagoda (the code before a change): its runs in the "
                    "same rounds, as 'before 2x1' etc., with efficiencies against its own 1x1 when that is in "
                    "--before-configs, else against this build's")
    ap.add_argument("--before-configs", default="2x1", help="configurations of --before, comma-separated")
    ap.add_argument("--only", default="1x1,1x2,2x1,ideal", help="configurations, comma-separated")
    ap.add_argument("--no-startup", action="store_true", help="leave out the fixed-cost rows")
    args = ap.parse_args()
    P = n_points(args)
    half = P // 2
    tmp = tempfile.mkdtemp(prefix="pagoda-pareff-")
    out = lambda name: os.path.join(tmp, name + ".h5")
    env1 = dict(ENV, OMP_NUM_THREADS="1")
    env2 = dict(ENV, OMP_NUM_THREADS="2")
    configs = {
        "1x1": ([pagoda_cmd(args, args.job, out("a"), 1, [])], [env1]),
        "1x2": ([pagoda_cmd(args, args.job, out("b"), 1, [])], [env2]),
        "2x1": ([pagoda_cmd(args, args.job, out("c"), 2, [])], [env1]),
        "ideal": ([pagoda_cmd(args, args.job, out("d"), 1, ["--points", f"0:{half}"]),
                   pagoda_cmd(args, args.job, out("e"), 1, ["--points", f"{half}:{P}"])], [env1, env1]),
    }
    names = [n for n in args.only.split(",") if n]
    if args.before:
        for n, (ranks, env) in {"1x1": (1, env1), "1x2": (1, env2), "2x1": (2, env1)}.items():
            if n in args.before_configs.split(","):
                configs["before " + n] = ([pagoda_cmd(args, args.job, out("f" + n), ranks, [], args.before)], [env])
                names.append("before " + n)
    for n in names:
        if n not in configs:
            sys.exit(f"parallel_efficiency.py: --only: unknown configuration {n} (1x1, 1x2, 2x1, ideal)")
    tiny = ["--points", "0:2", "--set", "job.duration=1e-3", "--set", "job.dt=1e-3", "--set", "job.output_every=1"]
    startup = {} if args.no_startup else {
        "mpirun -n 1 true": ([["mpirun", "-n", "1", "true"]], [env1]),
        "mpirun -n 2 true": ([["mpirun", "-n", "2", "true"]], [env1]),
        "MPI_Init_thread + MPI_Finalize, singleton": ([[MPI_INIT]], [env1]),
        "mpirun -n 2: MPI_Init_thread + MPI_Finalize": ([["mpirun", "-n", "2", MPI_INIT]], [env1]),
        "pagoda 1x1, 2 points of 1 step": ([pagoda_cmd(args, args.job, out("s1"), 1, tiny)], [env1]),
        "pagoda 2x1, 2 points of 1 step": ([pagoda_cmd(args, args.job, out("s2"), 2, tiny)], [env1]),
    }
    wall = {n: [] for n in list(configs) + list(startup)}
    integ = {n: [] for n in configs}
    share = {n: [] for n in configs}
    cpu = {n: [] for n in list(configs) + list(startup)}
    print(f"load average before: {load_average()}", flush=True)
    for r in range(args.rounds):
        order = names[r % len(names):] + names[:r % len(names)]
        for n in order + list(startup):
            cmds, envs = configs[n] if n in configs else startup[n]
            w, errs, c = run_together(cmds, envs)
            wall[n].append(w)
            cpu[n].append(c)
            if n in configs:
                integ[n].append(max(integration_seconds(e) for e in errs))
                shares = [busy_share(e) for e in errs]
                if None not in shares:
                    share[n].append(statistics.mean(shares))
        print(f"round {r + 1}: " + ", ".join(f"{n} {wall[n][-1]:.2f} s ({integ[n][-1]:.2f})" for n in names) +
              f"; load {load_average()}", flush=True)
    print(f"load average after: {load_average()}\n")
    med = statistics.median
    print(f"{args.job}{' ' + ' '.join('--set ' + s for s in args.set) if args.set else ''}: {P} points, "
          f"{args.rounds} alternating rounds, medians (integration alone in brackets)\n")
    print("| ranks x threads | wall s | CPU s | efficiency T(1x1) / (2 T) | T(ideal) / T | integrating share |")
    print("|---|---:|---:|---:|---:|---:|")
    for n in names:
        row = f"| {n} | {med(wall[n]):.2f} ({med(integ[n]):.2f}) | {med(cpu[n]):.2f} |"
        ref = "before 1x1" if n.startswith("before ") and "before 1x1" in names else "1x1"
        if ref in names:
            e = [a / (2 * b) for a, b in zip(wall[ref], wall[n])]
            ei = [a / (2 * b) for a, b in zip(integ[ref], integ[n])]
            row += f" {med(e):.2f} ({med(ei):.2f}) [{min(e):.2f}-{max(e):.2f}] |"
        else:
            row += " |"
        if "ideal" in names:
            v = [a / b for a, b in zip(wall["ideal"], wall[n])]
            vi = [a / b for a, b in zip(integ["ideal"], integ[n])]
            row += f" {med(v):.2f} ({med(vi):.2f}) |"
        else:
            row += " |"
        row += f" {med(share[n]):.3f} |" if share[n] else " — |"
        print(row)
    if startup:
        print("\n| fixed cost | wall s | CPU s |")
        print("|---|---:|---:|")
        for n in startup:
            print(f"| {n} | {med(wall[n]):.3f} | {med(cpu[n]):.3f} |")


if __name__ == "__main__":
    main()
