"""`pagoda check`'s wall-time estimate (issue 20, item 5): its arithmetic against a cost file
written here, its fallbacks (a factor-4 band), and the refusal of bad cost files and options. Not timed: how
close the estimate comes to real runs is a bench/ measurement (bench/estimate_accuracy.py,
BENCHMARKS.md).

The reference is computed here from the documented model (src/run/estimate.h): every work
item (point, block) costs n_steps x (per_step + cost x state dimension x lanes padded to
16), the items go in order to whichever of the ranks x threads workers is free first, and
the start-up plus the per-point writes (ceil(points / ranks) of them) are added.

Run with: /usr/bin/python3 -m pytest -q -p no:cacheprovider tests/cli/test_check_estimate.py
"""
import heapq
import re

import pytest

from cli_support import JOB, env, pagoda, assert_input_error

# sdof (2 states) under Kanai-Tajimi (2 filter states), 5 points, 40 realizations in blocks
# of 16 (16, 16, 8 lanes: padded 16 each), 200 steps
JOB_TEXT = """\
job: { name = "estimate"; model = "sdof"; seed = 3; realizations = 40; block = 16; dt = 0.01;
       duration = 2.0; output_every = 10; };
model: { omega = 6.0; zeta = 0.1; };
excitation: { type = "kanai_tajimi"; units = "SI"; S0 = 0.02; omega_g = 9.42477796076938; zeta_g = 0.4; };
output: { per_realization = false; samples = 0; };
sweep: { model = { omega = [2.0, 3.0, 4.0, 5.0, 6.0]; }; };
"""
POINTS, STEPS, STATES, LANES_PADDED = 5, 200, 4, [16, 16, 16]
COST, PER_STEP, STARTUP, STARTUP_MPI, POINT = 2.0e-6, 5.0e-5, 0.25, 0.75, 0.125


def isa(tmp_path):
    proc = pagoda(["check", JOB], tmp_path)
    assert proc.returncode == 0, proc.stderr
    return re.search(r"ISA path (\S+)", proc.stdout).group(1)


def cost_file(tmp_path, isa_path, extra=""):
    f = tmp_path / "costs.txt"
    f.write_text(f"# test costs\n{isa_path} startup {STARTUP}\n{isa_path} startup_mpirun {STARTUP_MPI}\n"
                 f"{isa_path} point {POINT}   # comment\n{isa_path} sdof/kanai_tajimi {COST}\n"
                 f"{isa_path} sdof/kanai_tajimi/step {PER_STEP}\nother-isa sdof/kanai_tajimi 1.0\n" + extra)
    return f


def reference(ranks, threads):
    items = [STEPS * (PER_STEP + COST * STATES * lanes) for _ in range(POINTS) for lanes in LANES_PADDED]
    workers = [0.0] * min(ranks * threads, len(items))
    for c in items:
        heapq.heapreplace(workers, workers[0] + c)
    startup = STARTUP_MPI if ranks > 1 else STARTUP
    return startup + max(workers) + POINT * -(-POINTS // ranks), max(workers)


def estimate(tmp_path, cost_path, *opts):
    e = dict(env(), PAGODA_COST_FILE=str(cost_path))
    import subprocess
    from cli_support import PAGODA
    proc = subprocess.run([PAGODA, "check", JOB, *opts], cwd=tmp_path, env=e, capture_output=True, text=True,
                          timeout=60)
    return proc


@pytest.mark.quick
@pytest.mark.parametrize("ranks,threads", [(1, 1), (1, 2), (2, 1), (3, 4), (64, 1)])
def test_estimate_follows_the_cost_model(tmp_path, ranks, threads):
    (tmp_path / JOB).write_text(JOB_TEXT)
    f = cost_file(tmp_path, isa(tmp_path))
    proc = estimate(tmp_path, f, "--ranks", str(ranks), "--threads", str(threads))
    assert proc.returncode == 0, proc.stderr
    m = re.search(r"estimated wall time on (\d+) ranks? x (\d+) threads?: about ([0-9.e+-]+) s "
                  r"\(integration ([0-9.e+-]+) s.*expected within \[([0-9.e+-]+), ([0-9.e+-]+)\] s", proc.stdout)
    assert m, proc.stdout
    assert (int(m.group(1)), int(m.group(2))) == (ranks, threads)
    total, integration = reference(ranks, threads)
    assert float(m.group(3)) == pytest.approx(total, rel=5e-3)      # printed to 3 significant digits: +-0.5 %
    assert float(m.group(4)) == pytest.approx(integration, rel=5e-3)
    assert "costs measured on this machine" in proc.stdout
    # measured costs: the band is +-30 %
    assert float(m.group(5)) == pytest.approx(total / 1.3, rel=5e-3)
    assert float(m.group(6)) == pytest.approx(total * 1.3, rel=5e-3)


@pytest.mark.quick
def test_unmeasured_model_falls_back_with_a_stated_uncertainty(tmp_path):
    (tmp_path / JOB).write_text(JOB_TEXT)
    f = tmp_path / "costs.txt"
    f.write_text(f"{isa(tmp_path)} eb_outrigger/kanai_tajimi 1e-9\n")
    proc = estimate(tmp_path, f)
    assert proc.returncode == 0, proc.stderr
    assert "have no sdof/kanai_tajimi: a generic cost, uncertain by a factor of 4" in proc.stdout
    lo, hi = map(float, re.search(r"expected within \[([0-9.e+-]+), ([0-9.e+-]+)\]", proc.stdout).groups())
    assert hi / lo == pytest.approx(16.0, rel=1e-2)


@pytest.mark.quick
def test_model_any_excitation_entry_is_used(tmp_path):
    (tmp_path / JOB).write_text(JOB_TEXT)
    i = isa(tmp_path)
    f = tmp_path / "costs.txt"
    f.write_text(f"{i} startup {STARTUP}\n{i} point {POINT}\n{i} sdof/any {COST}\n{i} sdof/any/step {PER_STEP}\n")
    proc = estimate(tmp_path, f, "--ranks", "1", "--threads", "1")
    assert proc.returncode == 0, proc.stderr
    got = float(re.search(r"about ([0-9.e+-]+) s \(integration", proc.stdout).group(1))
    assert got == pytest.approx(reference(1, 1)[0], rel=5e-3)


@pytest.mark.quick
def test_bad_cost_file_line_names_file_and_line(tmp_path):
    (tmp_path / JOB).write_text(JOB_TEXT)
    f = cost_file(tmp_path, isa(tmp_path), extra="x86-64 sdof/kanai_tajimi fast\n")
    proc = estimate(tmp_path, f)
    assert_input_error(proc, f"{f}:8:", "ISA_PATH KEY SECONDS")


@pytest.mark.quick
def test_missing_cost_file_is_refused(tmp_path):
    (tmp_path / JOB).write_text(JOB_TEXT)
    proc = estimate(tmp_path, tmp_path / "absent.txt")
    assert_input_error(proc, "PAGODA_COST_FILE=", "cannot read it")


@pytest.mark.quick
@pytest.mark.parametrize("opts,message", [(["check", JOB, "--ranks", "0"], "--ranks 0: give a whole number >= 1"),
                                          (["check", JOB, "--threads", "two"], "--threads two"),
                                          (["run", JOB, "--ranks", "2"], "--ranks is one of the options of pagoda check")])
def test_bad_ranks_and_threads(tmp_path, opts, message):
    (tmp_path / JOB).write_text(JOB_TEXT)
    proc = pagoda(opts, tmp_path)
    assert_input_error(proc, message, outdir=None)


@pytest.mark.quick
def test_per_point_cost_of_the_model_replaces_the_generic_one(tmp_path):
    (tmp_path / JOB).write_text(JOB_TEXT)
    f = cost_file(tmp_path, isa(tmp_path), extra=f"{isa(tmp_path)} sdof/kanai_tajimi/point 0.5\n")
    proc = estimate(tmp_path, f, "--ranks", "2", "--threads", "1")
    assert proc.returncode == 0, proc.stderr
    writes = float(re.search(r"writes ([0-9.e+-]+) s\)", proc.stdout).group(1))
    assert writes == pytest.approx(0.5 * 3, rel=5e-3)  # ceil(5 points / 2 ranks) on the busiest rank
    total, integration = reference(2, 1)
    got = float(re.search(r"about ([0-9.e+-]+) s \(integration", proc.stdout).group(1))
    assert got == pytest.approx(total - POINT * 3 + 0.5 * 3, rel=5e-3)


# The pendulum with 0 and 2 branches (docs/models.md 12: angles and rates of the column and
# each branch, the column's and the branches' dissipation and the load's work: 2 (n + 1) + 3
# states, plus the Kanai-Tajimi filter's 2), so the two points have 7 and 11 states.
PENDULUM_JOB = """\
job: { name = "estimate-branches"; model = "pendulum_branch"; seed = 5; realizations = 40; block = 16;
       dt = 0.01; duration = 2.0; output_every = 10; };
model: { branches = 0; branch = { length = 0.4; mass = 0.2; K = 0.1; C = 0.1; }; };
excitation: { type = "kanai_tajimi"; units = "SI"; S0 = 0.02; omega_g = 9.42477796; zeta_g = 0.4; };
output: { per_realization = false; samples = 0; };
sweep: { branches = [0, 2]; };
"""
BRANCHES = [0, 2]
N_REF, MARGINAL, SETUP_STEP = 7, 9.0e-6, 1.0e-3


def pendulum_states(branches):
    return 2 * (branches + 1) + 3 + 2


@pytest.mark.quick
def test_cost_follows_the_state_dimension_and_the_setup_the_steps(tmp_path):
    """A point with more states than n_ref costs COST x n_ref + MARGINAL x (n - n_ref) per
    lane-step, one at or below it COST x n; the plan's set-up costs SETUP_STEP per step of
    every point, on every rank (each builds the whole plan)."""
    (tmp_path / JOB).write_text(PENDULUM_JOB)
    i = isa(tmp_path)
    f = tmp_path / "costs.txt"
    key = "pendulum_branch/kanai_tajimi"
    f.write_text(f"{i} startup {STARTUP}\n{i} startup_mpirun {STARTUP_MPI}\n{i} point {POINT}\n{i} {key} {COST}\n"
                 f"{i} {key}/step {PER_STEP}\n{i} {key}/n_ref {N_REF}\n{i} {key}/marginal {MARGINAL}\n"
                 f"{i} {key}/setup_step {SETUP_STEP}\n")
    for ranks in (1, 2):
        proc = estimate(tmp_path, f, "--ranks", str(ranks), "--threads", "1")
        assert proc.returncode == 0, proc.stderr
        assert "state dimension over the points: 7 (point 0) to 11 (point 1)" in proc.stdout
        items = []
        for b in BRANCHES:
            n = pendulum_states(b)
            lane = COST * n if n <= N_REF else COST * N_REF + MARGINAL * (n - N_REF)
            items += [STEPS * (PER_STEP + lane * lanes) for lanes in LANES_PADDED]
        workers = [0.0] * ranks
        for c in items:
            heapq.heapreplace(workers, workers[0] + c)
        setup = SETUP_STEP * STEPS * len(BRANCHES)
        total = (STARTUP_MPI if ranks > 1 else STARTUP) + setup + max(workers) + POINT * -(-len(BRANCHES) // ranks)
        m = re.search(r"about ([0-9.e+-]+) s \(integration ([0-9.e+-]+) s, start-up [0-9.e+-]+ s, "
                      r"set-up ([0-9.e+-]+) s", proc.stdout)
        assert m, proc.stdout
        assert float(m.group(2)) == pytest.approx(max(workers), rel=5e-3)
        assert float(m.group(3)) == pytest.approx(setup, rel=5e-3)
        assert float(m.group(1)) == pytest.approx(total, rel=5e-3)
    # the 2-branch point alone would cost, with the proportional model, COST x 11 per
    # lane-step: the marginal cost must make a difference the test can see
    assert COST * N_REF + MARGINAL * 4 > 1.5 * COST * 11


# The record pass at output times (src/run/estimate.h "output"): seconds per output time per
# lane (the block's realizations, not padded: the record loop runs over them) per observable.
# The sdof's observables are x, v and a_abs (docs/models.md 4), 3 of them; output times are
# steps / output_every + 1 (t = 0 included).
OUTPUT, SDOF_OBS = 1.0e-5, 3
LANES = [16, 16, 8]


@pytest.mark.quick
@pytest.mark.parametrize("output_every", [10, 5, 1])
def test_output_times_cost_per_lane_and_observable(tmp_path, output_every):
    """The estimate with an "output" line is the reference's items plus OUTPUT x observables x
    output times x lanes each; halving output_every doubles that part and nothing else, so a
    model without the term (or with it per padded lane, or per point) fails."""
    text = JOB_TEXT.replace("output_every = 10", f"output_every = {output_every}")
    assert text != JOB_TEXT or output_every == 10
    (tmp_path / JOB).write_text(text)
    i = isa(tmp_path)
    f = cost_file(tmp_path, i, extra=f"{i} output {OUTPUT}   # s per output time, lane, observable\n")
    proc = estimate(tmp_path, f, "--ranks", "1", "--threads", "1")
    assert proc.returncode == 0, proc.stderr
    n_out = STEPS // output_every + 1
    assert f"{SDOF_OBS} observables at {n_out} output times" in proc.stdout
    items = [STEPS * (PER_STEP + COST * STATES * padded) + OUTPUT * SDOF_OBS * n_out * lanes
             for _ in range(POINTS) for padded, lanes in zip(LANES_PADDED, LANES)]
    integration = sum(items)
    got = re.search(r"about ([0-9.e+-]+) s \(integration ([0-9.e+-]+) s", proc.stdout)
    assert float(got.group(2)) == pytest.approx(integration, rel=5e-3)
    assert float(got.group(1)) == pytest.approx(STARTUP + integration + POINT * POINTS, rel=5e-3)
    # the term is a visible share of the estimate at every output_every tried (10: 19 %)
    recording = OUTPUT * SDOF_OBS * n_out * sum(LANES) * POINTS
    assert recording > 0.15 * integration
