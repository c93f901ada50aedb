"""The stiff MR damper (issue #20 item 3): timoshenko_mr's `damper.integration =
"exponential"` (the default) integrates the damper's viscous coupling exactly over each
stage (core/srk_exp.h) and advances the Bouc-Wen z along each stage's stroke, so that the
step is set by the structure and the filter, not by MF (docs/models.md 10).

Checked against an independent reference: the single-mode modal equation with the modified
Bouc-Wen damper (tests/physics/timoshenko_reference.py: mpmath modes, the Spencer et al.
right-hand side with z as an ODE state) integrated by scipy's Radau at rtol 1e-11 under a
deterministic harmonic ground acceleration, passive-on (u = V_max throughout):

* at MF = 30000 and 9000 (viscous coupling 870 and 260 per unit tau: h x rate = 12 and 3.6
  at dt = 2 ms, where the explicit scheme is refused) the engine's peak y_top, a_top,
  damper force and dissipated energy agree with the reference within 1 %, and with either
  Bouc-Wen preset;
* the error against the reference falls with the step (h -> h/2 -> h/4) at an observed order
  >= 1 in every one of them, and is below 1e-5 at 1.6 ms (order 1 in the stiff limit: the
  stages see the slaved velocity g/D at the table's earlier stages, an error ~ h g'/D that
  vanishes as the coupling D grows; docs/models.md 10);
* at MF = 1 (not stiff) the exponential and explicit schemes agree to 1e-4 relative (the
  exponential stage reduces to the table's own stage as the stiff rate -> 0);
* under the switching 1-kHz Lyapunov law (MF = 1000, 4 s, 31 switches), against a Radau
  reference that takes its own decisions on its own state: every decision equal, and the
  dissipated energy -- the engine's stored part plus integrated loss (mr_damper.h) against the
  reference's plain int 2 f x_d' dt -- equal to 2e-9 of its final value at every instant
  (bound 1e-4; with the loss' alpha' term dropped it is 4.7e-4 and the test fails).
"""
import math

import h5py
import numpy as np
import pytest
from scipy import integrate

import pagoda_physics as pp
import timoshenko_reference as tr

XI, X0, ZETA_A = 0.02, 0.9, 0.762
ACC, OMEGA, DURATION = 2.0, 1.4, 8.0     # m/s^2, rad/s (mode 1 is at 1.398 rad/s), s
OBS = ("y_top", "a_top", "force", "dissipated")


@pytest.fixture(scope="module")
def mode1():
    g, modes = tr.modes(3, model="thesis", X0=X0)
    md = modes[0]
    Phi = tr._mode_funcs(md)[0]
    return dict(T=g["T"], vs=md["Omega2"], sigma=md["sigma"], eta=md["eta"], psi=md["Psi_X0"],
                tip=float(Phi(1.0)), zeta=2.0 * XI * math.sqrt(md["Omega2"]))


def reference(mode1, MF, gamma_beta, dt):
    """Radau integration in SI time; peaks over the engine's grid t = k dt."""
    L, m = 210.0, 62500.0
    T = mode1["T"]
    p = tr.mr_params(MF, gamma_beta=gamma_beta)
    su = 0.5 * ZETA_A * L
    fu = T * T / (m * L * L)

    def parts(t, y):
        chi, w, y1, z, E = y
        xd = su * mode1["psi"] * chi
        xdot = su * mode1["psi"] * w / T
        y1d, zd, _, f = tr.mr_rates(p, xd, xdot, y1, z, tr.V_MAX, tr.V_MAX)
        F = ZETA_A * f * fu
        ag = T * T * ACC * math.sin(OMEGA * t) / L
        acc_tau = -mode1["zeta"] * w - mode1["vs"] * chi - mode1["sigma"] * ag - mode1["eta"] * F
        return xd, xdot, y1d, zd, f, F, acc_tau

    def rhs(t, y):
        xd, xdot, y1d, zd, f, F, acc_tau = parts(t, y)
        # d/dt in SI: chi' = w / T, w' = acc_tau / T
        return [y[1] / T, acc_tau / T, y1d, zd, 2.0 * f * xdot]

    n = int(round(DURATION / dt))
    grid = np.arange(n + 1) * dt
    sol = integrate.solve_ivp(rhs, (0.0, DURATION), [0.0] * 5, method="Radau", rtol=1e-11,
                              atol=[1e-20, 1e-20, 1e-18, 1e-16, 1e-16],   # chi is 1e-8 at MF = 30000
                              t_eval=grid, dense_output=False)
    assert sol.success, sol.message
    out = {o: 0.0 for o in OBS}
    for k, t in enumerate(grid):
        y = sol.y[:, k]
        xd, xdot, y1d, zd, f, F, acc_tau = parts(t, y)
        out["y_top"] = max(out["y_top"], abs(L * mode1["tip"] * y[0]))
        out["a_top"] = max(out["a_top"], abs(L / (T * T) * mode1["tip"] * (acc_tau + mode1["sigma"] * T * T
                                                                             * ACC * math.sin(OMEGA * t) / L)))
        out["force"] = max(out["force"], abs(1e-6 * f))
        out["dissipated"] = max(out["dissipated"], abs(1e-6 * y[4]))
    return out


def engine(tmp_path, name, MF, preset, dt, integration="exponential"):
    job = dict(
        job=dict(name=name, model="timoshenko_mr", seed=1, realizations=1, dt=dt, duration=DURATION,
                 output_every=1, integrator="rk4"),
        model=dict(form="single_mode", modes=3, mode=1, position=X0, zeta_a=ZETA_A, xi=XI, control="passive_on",
                   damper=dict(MF=MF, V_max=tr.V_MAX, preset=preset, integration=integration)),
        excitation=dict(type="harmonic", units="SI", amplitude=ACC, omega=OMEGA),
        output=dict(per_realization=True, samples=0, divergence_bound=1.0e6))
    out = pp.run_job(tmp_path, job, name)
    with h5py.File(out, "r") as f:
        return {o: float(f[f"/results/{o}/peak"][0, 0]) for o in OBS}


PRESETS = {"large_scale": 164.0, "thesis_table_3_4": 164.0e4}


@pytest.mark.parametrize("MF", [30000.0, 9000.0])
@pytest.mark.parametrize("preset", ["large_scale", "thesis_table_3_4"])
def test_stiff_damper_at_a_large_step_matches_radau(tmp_path, mode1, MF, preset):
    dt = 0.0016
    ref = reference(mode1, MF, PRESETS[preset], dt)
    got = engine(tmp_path, f"stiff_{preset}_{int(MF)}", MF, preset, dt)
    for o in OBS:
        rel = got[o] / ref[o] - 1.0
        print(f"{preset}, MF = {MF:g}, dt = {dt}: peak {o} engine {got[o]:.6g}, Radau {ref[o]:.6g}, rel {rel:+.2e}")
        assert abs(rel) < 0.01


def test_error_falls_with_the_step(tmp_path, mode1):
    MF, preset = 30000.0, "large_scale"
    errs = {}
    for dt in (0.0016, 0.0008, 0.0004):
        ref = reference(mode1, MF, PRESETS[preset], dt)
        got = engine(tmp_path, f"order_{int(dt * 1e5)}", MF, preset, dt)
        errs[dt] = {o: abs(got[o] / ref[o] - 1.0) for o in OBS}
    for o in OBS:
        e = [errs[dt][o] for dt in (0.0016, 0.0008, 0.0004)]
        orders = [math.log2(e[0] / e[1]), math.log2(e[1] / e[2])] if min(e) > 0 else [99, 99]
        print(f"MF = {MF:g}: {o} rel. errors {e[0]:.2e}, {e[1]:.2e}, {e[2]:.2e}; observed orders "
              f"{orders[0]:.2f}, {orders[1]:.2f}")
        assert e[2] < e[1] < e[0]
        assert math.log2(e[0] / e[2]) / 2.0 >= 1.0
        assert e[0] < 1e-5


@pytest.mark.quick
def test_exponential_equals_explicit_when_not_stiff(tmp_path):
    a = engine(tmp_path, "mf1_exp", 1.0, "large_scale", 0.002)
    b = engine(tmp_path, "mf1_expl", 1.0, "large_scale", 0.002, integration="explicit")
    for o in OBS:
        rel = a[o] / b[o] - 1.0
        print(f"MF = 1, dt = 2 ms: peak {o} exponential {a[o]:.7g}, explicit {b[o]:.7g}, rel {rel:+.2e}")
        assert abs(rel) < 1e-4


def switching_reference(mode1, MF, duration, period=0.001):
    """Radau (rtol 1e-10) of the single-mode equation under the Lyapunov law sampled every
    `period` s, the command held in between (as model.control_period does): the law decides at
    k period, k >= 1, on the reference's own state, v = 0 before the first instant. E is the
    ODE state int 2 f x_d' dt: no split. Returns (dissipated at every instant, commands)."""
    L, m = 210.0, 62500.0
    T = mode1["T"]
    p = tr.mr_params(MF, gamma_beta=164.0)
    su, fu = 0.5 * ZETA_A * L, T * T / (m * L * L)
    p12 = 1.0 / (2.0 * mode1["vs"])
    p22 = (p12 + 0.5) / mode1["zeta"]

    def rhs(t, y, v):
        chi, w, y1, z, u, E = y
        xd, xdot = su * mode1["psi"] * chi, su * mode1["psi"] * w / T
        y1d, zd, ud, f = tr.mr_rates(p, xd, xdot, y1, z, u, v)
        ag = T * T * ACC * math.sin(OMEGA * t) / L
        acc = -mode1["zeta"] * w - mode1["vs"] * chi - mode1["sigma"] * ag - mode1["eta"] * ZETA_A * f * fu
        return [w / T, acc / T, y1d, zd, ud, 2.0 * f * xdot]

    y, v, E, V = [0.0] * 6, 0.0, [0.0], [0.0]
    n = int(round(duration / period))
    for k in range(n):
        sol = integrate.solve_ivp(rhs, (k * period, (k + 1) * period), y, method="Radau", rtol=1e-10,
                                  atol=[1e-16, 1e-16, 1e-16, 1e-14, 1e-12, 1e-12], args=(v,))
        assert sol.success, sol.message
        y = list(sol.y[:, -1])
        chi, w, y1, z, u, _ = y
        xd, xdot = su * mode1["psi"] * chi, su * mode1["psi"] * w / T
        f = tr.mr_rates(p, xd, xdot, y1, z, u, v)[3]
        v = tr.V_MAX if mode1["eta"] * (p12 * chi + p22 * w) * f > 0.0 else 0.0
        E.append(y[5])
        V.append(v)
    return np.array(E), np.array(V)


def test_dissipated_under_the_switching_law_matches_radau(tmp_path, mode1):
    """The dissipated energy as the engine forms it (the damper's stored energy, a function of
    the state, plus the integrated loss: mr_damper.h) against the reference's plain ODE state
    int 2 f x_d' dt, under the 1-kHz Lyapunov law at MF = 1000 (harmonic ground motion, 4 s):
    the command switches, so the loss' alpha' term and the stored part both act. The
    decisions must be the reference's at every instant, and the dissipated energy agree to
    1e-4 of its final value at every instant at dt = 0.25 ms."""
    MF, duration, dt = 1000.0, 4.0, 0.00025
    ref_E, ref_V = switching_reference(mode1, MF, duration)
    job = dict(
        job=dict(name="switching", model="timoshenko_mr", seed=1, realizations=1, dt=dt, duration=duration,
                 output_every=4, integrator="rk4"),
        model=dict(form="single_mode", modes=3, mode=1, position=X0, zeta_a=ZETA_A, xi=XI, control="lyapunov",
                   control_period=0.001, damper=dict(MF=MF, V_max=tr.V_MAX)),
        excitation=dict(type="harmonic", units="SI", amplitude=ACC, omega=OMEGA),
        output=dict(per_realization=True, samples=1, divergence_bound=1.0e6))
    out = pp.run_job(tmp_path, job, "switching")
    with h5py.File(out, "r") as f:
        E = 1e6 * f["/samples/dissipated"][0, 0, :]
        V = f["/samples/voltage"][0, 0, :]
    assert E.shape == ref_E.shape
    switches = int(np.sum(np.abs(np.diff(ref_V)) > 0))
    differ = int(np.sum(V != ref_V))
    err = np.max(np.abs(E - ref_E)) / ref_E[-1]
    print(f"MF = {MF:g}, 1-kHz Lyapunov law, dt = {dt}: {switches} switches in {len(ref_V) - 1} instants, "
          f"{differ} decisions differ; dissipated {E[-1]:.6g} J (Radau {ref_E[-1]:.6g}), worst |error| "
          f"{err:.2e} of the final value")
    assert switches > 20
    assert differ == 0
    assert err < 1e-4
