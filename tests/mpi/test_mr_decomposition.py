"""timoshenko_mr's results are bitwise the same on 1x1, 1x2 and 2x1 (ranks x threads) on the
exponential damper path with the stiff order-2 final weights (core/srk_exp.c, lin->phi2) and
the 1-kHz sampled Lyapunov law: the MF sweep's model at MF = 9000 and 30 000, the two-sequence
ground motion (noise from the filter generator, kasdin_srk4), R = 100 in blocks of 64 (the last
one partial), 3 s. The helpers are test_decomposition.py's."""
import h5py
import numpy as np
import pytest

from test_decomposition import assert_bitwise_equal, run_job

JOB = """\
job: {
  name = "decomp-mr";
  model = "timoshenko_mr";
  seed = 20261220;
  realizations = 100;
  dt = 0.001;
  duration = 3.0;
  output_every = 100;
  block = 64;
  integrator = "kasdin_srk4";
  common_random_numbers = true;
};
model: {
  form = "single_mode";
  mode = 1;
  position = 0.9;
  zeta_a = 0.762;
  control = "lyapunov";
  control_period = 0.001;
  damper = { V_max = 10.0; };
};
excitation: { type = "sequence"; units = "SI"; };
sweep: { MF = [9000.0, 30000.0]; };
output: { per_realization = true; samples = 2; divergence_bound = 1.0e6; };
"""

LAYOUTS = [("1x1", 0, 1), ("1x2", 0, 2), ("2x1", 2, 1)]


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    base = tmp_path_factory.mktemp("mr")
    return {lid: run_job(base / lid, JOB, base / lid / "OUT.h5", ranks=ranks, threads=threads)
            for lid, ranks, threads in LAYOUTS}


def test_reference_is_random_and_switching(runs):
    """So that 'identical' means something: realizations differ, and the law switches."""
    with h5py.File(runs["1x1"], "r") as f:
        peak = f["results/y_top/peak"][()]
        volt = f["results/voltage/time_mean"][()]
    assert peak.shape == (2, 100) and np.all(peak > 0)
    assert np.std(peak[0]) > 1e-3 * np.mean(peak[0])
    assert np.all((volt > 0.5) & (volt < 9.5))


@pytest.mark.parametrize("layout", ["1x2", "2x1"])
def test_mr_decomposition_is_bitwise_identical(runs, layout):
    assert_bitwise_equal(runs["1x1"], runs[layout])
