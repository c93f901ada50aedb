"""Where a run's time went (PAGODA_REPORT_TIMES=1, src/run/scheduler.h pg_run_info): every
rank prints the work items it integrated and its thread-seconds integrating, between items,
idle after its last item, and waiting for its peers at the end. bench/parallel_efficiency.py
and BENCHMARKS.md read these lines to find where 2 ranks or 2 threads lose time, so they
must add up: the ranks' items are the job's items, exactly once; no share is negative; the
shares of a rank are no more than its threads x the run's wall time.

Run with: /usr/bin/python3 -m pytest -q -p no:cacheprovider tests/mpi/test_time_report.py
The binary is $PAGODA_BIN, by default <repo>/build/pagoda.
"""
import os
import re
import shutil
import subprocess
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
PAGODA = os.environ.get("PAGODA_BIN", str(REPO / "build" / "pagoda"))
MPIRUN = shutil.which("mpirun") or shutil.which("mpiexec")

# 3 points x 3 blocks (64, 64, 22 realizations) = 9 work items, a fraction of a second
JOB = """\
job: { name = "time-report"; model = "eb_outrigger"; seed = 3; realizations = 150; dt = 0.05;
       duration = 10.0; output_every = 10; block = 64; };
model: { form = "single_mode"; modes = 3; mode = 1; };
excitation: { type = "kanai_tajimi"; units = "dimensionless"; S0 = 1.0e-6; omega_g = 9.42; zeta_g = 0.4; };
sweep: { position = [0.3, 0.5, 0.7]; };
output: { per_realization = false; samples = 0; };
"""
ITEMS = 9

LINE = re.compile(r"pagoda: rank (\d+): (\d+) items, ([0-9.]+) s integrating, ([0-9.]+) s between items, "
                  r"(-?[0-9.]+) s idle after the last \(thread-seconds, (\d+) thread\(s\)\), ([0-9.]+) s waiting "
                  r"for the peers at the end")
WALL = re.compile(r"pagoda: ([0-9.]+) s on (\d+) rank\(s\) x (\d+) thread\(s\)")


def run(tmp_path, ranks, threads):
    (tmp_path / "job.cfg").write_text(JOB)
    env = dict(os.environ, OMP_NUM_THREADS=str(threads), PAGODA_REPORT_TIMES="1",
               OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1")
    cmd = [PAGODA, "run", "job.cfg", "-o", "out.h5"]
    if ranks > 1:
        if MPIRUN is None:
            pytest.skip("mpirun not found")
        cmd = [MPIRUN, "-n", str(ranks), "-x", "OMP_NUM_THREADS", "-x", "PAGODA_REPORT_TIMES", "--bind-to",
               "none", "--oversubscribe"] + cmd
    proc = subprocess.run(cmd, cwd=tmp_path, env=env, capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr
    return proc.stderr


@pytest.mark.quick
@pytest.mark.parametrize("ranks, threads", [(1, 1), (1, 2), (2, 1)])
def test_the_time_report_adds_up(tmp_path, ranks, threads):
    err = run(tmp_path, ranks, threads)
    rows = [LINE.search(line) for line in err.splitlines()]
    rows = [m for m in rows if m]
    assert sorted(int(m.group(1)) for m in rows) == list(range(ranks)), err
    assert sum(int(m.group(2)) for m in rows) == ITEMS, err
    wall = WALL.search(err)
    assert wall and int(wall.group(2)) == ranks and int(wall.group(3)) == threads, err
    seconds = float(wall.group(1))
    for m in rows:
        busy, between, idle, n_threads, waiting = (float(m.group(3)), float(m.group(4)), float(m.group(5)),
                                                   int(m.group(6)), float(m.group(7)))
        assert n_threads == threads
        assert busy > 0.0 and between >= 0.0 and waiting >= 0.0, m.group(0)
        # the idle share is threads x the loop's wall time minus the others: printed to the
        # millisecond, so it may round to -0.001 but never below
        assert idle >= -0.002, m.group(0)
        # every share is a part of the run (the printed wall time has one decimal)
        assert busy + between + max(idle, 0.0) <= threads * (seconds + 0.05) + 0.01, (m.group(0), seconds)
        assert waiting <= seconds + 0.05, (m.group(0), seconds)


def test_quiet_runs_print_no_report(tmp_path):
    (tmp_path / "job.cfg").write_text(JOB)
    env = dict(os.environ, OMP_NUM_THREADS="1", PAGODA_REPORT_TIMES="1",
               OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1")
    proc = subprocess.run([PAGODA, "run", "job.cfg", "-o", "out.h5", "--quiet"], cwd=tmp_path, env=env,
                          capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr
    assert "integrating" not in proc.stderr
