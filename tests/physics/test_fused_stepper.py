"""The fused steppers (run/fused.h, run/fused.def) against the generic table-driven
pg_srk_step: a fused step makes the same operations in the same order (ISO C's
-ffp-contract=off everywhere), so on every vector path its results must equal the generic
stepper's bit for bit, for the fused step alone (model.energy = true: the observables and
their reducers stay with eb_observe and the reducer passes) and for the step with the
observables folded into t_peak / time_rms (the default reducers).

PAGODA_STEPPER=fused makes a run fail unless every point took a fused stepper, so each
comparison knows the fused kernel ran (an `auto` run that silently fell back would compare
the generic stepper with itself); PAGODA_STEPPER=generic forces pg_srk_step.

The jobs: 2 design points x 150 realizations in blocks of 64, 64 and 22 lanes (a block
that is not a multiple of any vector width: the vectorised loop's remainder), the
strong-form and the energy cubic terms, the Shinozuka-Sato envelope and none, per-realization
values and samples; the second pair of run/fused.def, the sdof model (SI) under
Kanai-Tajimi; and the coupled 5-mode form, fused on the avx512 path only (elsewhere
PAGODA_STEPPER=fused must refuse it). On the baseline path (SSE2) the reducers are never folded (run/fused.c), so
there the comparison covers the step alone."""
import os
import subprocess

import numpy as np
import pytest

import pagoda_physics as pp

PATHS = ("baseline", "avx2", "avx512")


def job(name, cubic="strong_form", envelope=True, energy=False):
    exc = dict(type="kanai_tajimi", units="dimensionless", S0=1.0e-6, omega_g=9.42, zeta_g=0.4)
    if envelope:
        exc["envelope"] = dict(type="shinozuka_sato", beta1=0.05, beta2=0.1)
    model = dict(form="single_mode", modes=3, mode=1, cubic=cubic, preset="thesis_table_3_1")
    if energy:
        model["energy"] = True
    return dict(
        job=dict(name=name, model="eb_outrigger", seed=20191219, realizations=150, dt=0.05,
                 duration=15.0, output_every=10, block=64),
        model=model, excitation=exc, sweep=dict(position=[0.3, 0.7]),
        output=dict(per_realization=True, samples=3))


CASES = {
    "strong_form": job("fused-strong"),                                  # step + reducers fused
    "energy_cubic_stationary": job("fused-energy", cubic="energy", envelope=False),
    "energy_observable": job("fused-obs", energy=True),                  # the step alone fused
    # the second pair of run/fused.def: the sdof model (SI) under Kanai-Tajimi, an envelope
    "sdof": dict(
        job=dict(name="fused-sdof", model="sdof", seed=424242, realizations=150, dt=0.005, duration=2.0,
                 output_every=20, block=64),
        model=dict(zeta=0.05),
        excitation=dict(type="kanai_tajimi", units="SI", S0=0.02, omega_g=9.42, zeta_g=0.4,
                        envelope=dict(type="shinozuka_sato", beta1=0.5, beta2=1.0)),
        sweep=dict(model=dict(omega=[6.0, 12.0])),
        output=dict(per_realization=True, samples=3)),
    # the coupled 5-mode form (12 states), fused on the avx512 path only (run/fused.def: wide)
    "coupled5": dict(
        job=dict(name="fused-coupled5", model="eb_outrigger", seed=20191219, realizations=150, dt=0.01,
                 duration=3.0, output_every=10, block=64),
        model=dict(form="coupled", modes=5, cubic="strong_form", preset="thesis_table_3_1"),
        excitation=dict(type="kanai_tajimi", units="dimensionless", S0=1.0e-6, omega_g=9.42, zeta_g=0.4,
                        envelope=dict(type="shinozuka_sato", beta1=0.05, beta2=0.1)),
        sweep=dict(positions=[[0.3], [0.7]]),
        output=dict(per_realization=True, samples=3)),
}
CASES["coupled5_energy"] = {g: dict(v) for g, v in CASES["coupled5"].items()}
CASES["coupled5_energy"]["model"]["energy"] = True   # the step alone fused
FIRST_OBS = {"sdof": "x", "coupled5": "q1", "coupled5_energy": "q1"}
# the pairs fused on some paths only: elsewhere PAGODA_STEPPER=fused must refuse them
ONLY_ON = {"coupled5": ("avx512",), "coupled5_energy": ("avx512",)}
COUPLED = dict(
    job=dict(name="fused-coupled", model="eb_outrigger", seed=1, realizations=16, dt=0.02, duration=0.2,
             output_every=5),
    model=dict(form="coupled", modes=2, positions=[0.5]),
    excitation=dict(type="kanai_tajimi", units="dimensionless", S0=1.0e-4, omega_g=9.42, zeta_g=0.4),
    output=dict(per_realization=False, samples=0))


def run(tmp_path, spec, name, path, stepper):
    reason = pp.binary_missing_reason()
    if reason:
        pytest.skip(reason)
    cfg = tmp_path / f"{name}.cfg"
    cfg.write_text(pp.job_text(spec))
    out = tmp_path / f"{name}-{path}-{stepper}.h5"
    env = dict(os.environ, OMP_NUM_THREADS="1", PAGODA_ISA=path, PAGODA_STEPPER=stepper,
               OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1")
    proc = subprocess.run([str(pp.pagoda_bin()), "run", str(cfg), "-o", str(out), "--quiet"], env=env,
                          cwd=tmp_path, capture_output=True, text=True, timeout=300)
    return proc, out


def runnable_paths(tmp_path):
    reason = pp.binary_missing_reason()
    if reason:
        pytest.skip(reason)
    found = []
    for path in PATHS:
        env = dict(os.environ, PAGODA_ISA=path)
        if subprocess.run([str(pp.pagoda_bin()), "--version"], env=env, capture_output=True).returncode == 0:
            found.append(path)
    return found


@pytest.mark.quick
@pytest.mark.parametrize("case", sorted(CASES))
def test_fused_equals_generic_bit_for_bit(tmp_path, case):
    for path in runnable_paths(tmp_path):
        fused, f_out = run(tmp_path, CASES[case], case, path, "fused")
        if case in ONLY_ON and path not in ONLY_ON[case]:
            assert fused.returncode == 2 and "no fused stepper" in fused.stderr, fused.stderr
            continue
        assert fused.returncode == 0, f"{case} on {path}: no fused stepper ran:\n{fused.stderr}"
        generic, g_out = run(tmp_path, CASES[case], case, path, "generic")
        assert generic.returncode == 0, generic.stderr
        a, b = pp.result_datasets(f_out), pp.result_datasets(g_out)
        assert sorted(a) == sorted(b)
        obs = FIRST_OBS.get(case, "theta")
        assert f"results/{obs}/peak" in a and f"samples/{obs}" in a
        # the runs are not trivial: the response is random, nonzero, and differs between points
        peak = a[f"results/{obs}/peak"]
        assert np.all(np.isfinite(peak)) and np.all(peak > 0) and not np.array_equal(peak[0], peak[1])
        differ = [n for n in a if a[n].dtype != b[n].dtype or a[n].shape != b[n].shape
                  or a[n].tobytes() != b[n].tobytes()]
        assert not differ, f"{case} on {path}: fused and generic steppers differ in {differ}"


def short(spec, **changes):
    """spec with fewer realizations and steps, and the changes {group: {key: value}} made"""
    out = {g: dict(v) for g, v in spec.items()}
    out["job"].update(realizations=16, duration=1.0)
    for group, kv in changes.items():
        out.setdefault(group, {}).update(kv)
    return out


# points the fused stepper must leave to pg_srk_step: another model form, a table with a
# different shape, an inertia term its lane drift lacks, a coloured noise (the source's own
# states and drift)
NOT_FUSED = {
    "coupled": COUPLED,
    "euler_maruyama": short(CASES["strong_form"], job=dict(integrator="euler_maruyama")),
    "rk4_deterministic": short(CASES["strong_form"], job=dict(integrator="rk4"),
                               excitation=dict(S0=0.0)),
    "inextensible": short(CASES["strong_form"], model=dict(cubic="inextensible")),
    "ornstein_uhlenbeck": short(CASES["strong_form"],
                                excitation=dict(noise=dict(type="ornstein_uhlenbeck", tau=0.5))),
}


@pytest.mark.quick
@pytest.mark.parametrize("case", sorted(NOT_FUSED))
def test_a_point_without_fused_stepper(tmp_path, case):
    """auto falls back to pg_srk_step; PAGODA_STEPPER=fused refuses the point in one line
    (exit 2: found while running)."""
    auto, _ = run(tmp_path, NOT_FUSED[case], case, "baseline", "auto")
    assert auto.returncode == 0, auto.stderr
    fused, _ = run(tmp_path, NOT_FUSED[case], case + "2", "baseline", "fused")
    assert fused.returncode == 2, fused.stderr
    errors = [l for l in fused.stderr.splitlines() if "error" in l]
    assert len(errors) == 1 and "PAGODA_STEPPER=fused" in errors[0] and "no fused stepper" in errors[0], fused.stderr


@pytest.mark.quick
def test_an_unknown_stepper_is_bad_input(tmp_path):
    bad, out = run(tmp_path, COUPLED, "coupled3", "baseline", "sometimes")
    assert bad.returncode == 1 and "PAGODA_STEPPER=sometimes" in bad.stderr, bad.stderr
    assert not out.exists()
