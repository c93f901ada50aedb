"""Step halving of the stiff MR damper at the MR jobs' step (issue #20 item 3), paired.

jobs/mr_mf_sweep.cfg steps at dt = 1 ms with the exponential damper integration
(docs/models.md 10). The issue's target: halving the step changes the sweep's statistics by
less than 1 % at every MF. Checked here on common random numbers: the same Kanai-Tajimi
records (spectral generator, deterministic per realization, so they do not depend on the
step; rk4) at dt = 1 ms and 0.5 ms, the MF sweep's model (mode 1, x/L = 0.9, zeta_a = 0.762,
1-kHz controller, V_max = 10 V). For each MF and each statistic (the mean over realizations
of the peak of y_top, a_top, force and dissipated) the paired relative change
    mean(p_1ms - p_0.5ms) / mean(p_0.5ms)
must have its 95 % CI (+- 1.96 paired SE) inside +-1 %.

* passive_on (no switching) meets it at MF = 9000 and 30000 (measured, 32 records of 12 s:
  every change <= 7e-4, dissipated at 30000, CI +- 1.3e-5).
* under the semi-active Lyapunov law y_top, a_top and the force meet it since the stiff
  order-2 final weights (core/srk_exp.c, lin->phi2): <= 0.12 %, CI <= +- 0.64 %. On the
  scheme before (a slaved velocity lagging by h/2 at the controller's instants) y_top changed
  by +3.1 % +- 1.5 % and +4.1 % +- 1.7 %: that test fails on it.
* the dissipated energy under the Lyapunov law still does not (+1.3 % +- 0.1 %, +3.1 % +-
  0.3 %; +3.9 %, +5.2 % before): it integrates the internal stages' slaved velocity, which
  keeps stiff order 1. A strict expected failure: it turns into a failure the day the scheme
  meets the target, and the xfail must then go. docs/models.md 10 (*Its order*, *Which term is
  first order*) says what was measured. The jobs' own table kasdin_srk4 is worse there and is
  not checked here (docs/models.md 10).
"""
import math

import h5py
import numpy as np
import pytest

import pagoda_physics as pp

MFS = [9000.0, 30000.0]
OBS = ("y_top", "a_top", "force", "dissipated")
R, DURATION = 32, 12.0


def run(tmp_path, control, dt, name):
    job = dict(
        job=dict(name=name, model="timoshenko_mr", seed=20170310, realizations=R, dt=dt, duration=DURATION,
                 output_every=1, integrator="rk4", common_random_numbers=True),
        model=dict(form="single_mode", modes=3, mode=1, position=0.9, zeta_a=0.762, control=control,
                   control_period=0.001, damper=dict(V_max=10.0)),
        excitation=dict(type="kanai_tajimi", S0=0.02, omega_g=3 * math.pi, zeta_g=0.4,
                        envelope=dict(type="shinozuka_sato", beta1=0.1, beta2=0.2),
                        generator=dict(type="spectral")),
        sweep=dict(MF=MFS),
        output=dict(per_realization=True, samples=0, divergence_bound=1.0e6))
    out = pp.run_job(tmp_path, job, name)
    with h5py.File(out, "r") as f:
        return {o: np.asarray(f[f"/results/{o}/peak"][:, :]) for o in OBS}


def paired_changes(coarse, fine, observables):
    """{(MF, o): (relative change, 95 % CI half-width)} of the mean peak, 1 ms against 0.5 ms."""
    out = {}
    for k, MF in enumerate(MFS):
        for o in observables:
            a, b = coarse[o][k], fine[o][k]
            assert a.shape == (R,) and np.all(np.isfinite(a)) and np.all(np.isfinite(b))
            d = a - b
            out[MF, o] = (d.mean() / b.mean(), 1.96 * d.std(ddof=1) / math.sqrt(R) / abs(b.mean()))
    return out


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("mr_halving")
    return {(c, dt): run(tmp, c, dt, f"{c}_{int(dt * 1e4)}") for c in ("passive_on", "lyapunov")
            for dt in (0.001, 0.0005)}


def check(runs, control, observables):
    ch = paired_changes(runs[control, 0.001], runs[control, 0.0005], observables)
    for (MF, o), (rel, ci) in ch.items():
        print(f"{control}, MF = {MF:g}: mean peak {o}, 1 ms -> 0.5 ms changes it by {rel:+.2e} +- {ci:.1e}")
    worst = max(abs(rel) + ci for rel, ci in ch.values())
    assert worst < 0.01


def test_passive_damper_step_halving_below_one_percent(runs):
    check(runs, "passive_on", OBS)


def test_bang_bang_response_step_halving_below_one_percent(runs):
    """The Lyapunov law's y_top, a_top and force: fails on the scheme before the stiff
    order-2 final weights (y_top +3.1 % +- 1.5 %, +4.1 % +- 1.7 % at MF = 9000, 30000)."""
    check(runs, "lyapunov", ("y_top", "a_top", "force"))


@pytest.mark.xfail(strict=True, reason="the dissipated energy integrates the internal stages' slaved "
                                       "velocity, still stiff order 1: +1.3 % at MF = 9000, +3.1 % at "
                                       "30000 (docs/models.md 10)")
def test_bang_bang_dissipated_step_halving_below_one_percent(runs):
    check(runs, "lyapunov", ("dissipated",))
