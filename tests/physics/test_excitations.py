"""The Clough-Penzien ground motion (thesis Eq. 2.3) against its definition, and the new
envelopes in the engine.

1. The filter realises Eq. 2.3: two realisations built here from the definitions, not from
   the C code -- the cascade of the Kanai-Tajimi filter and the high-pass filter written
   out state by state, and the controllable canonical form scipy.signal.tf2ss gives for
   the transfer function s^2 (2 zg wg s + wg^2) / ((s^2 + 2 zg wg s + wg^2)(s^2 + 2 zf wf
   s + wf^2)) -- each have a stationary output variance (algebraic Lyapunov equation)
   equal to the integral of S(w) over the real line (scipy quad) to 1e-6 relative.

2. Model sdof (x'' + 2 zeta omega x' + omega^2 x = -a_g) under stationary Clough-Penzien
   noise (envelope none): the ensemble mean squares of x, v and a_abs = -(c v + k x) at
   the last output time against the exact covariance of the 6-state linear system
   [x, v, x_g, v_g, x_f, v_f], within 4 standard errors (fixed seed), for the medium and
   the soft soil presets of thesis Table 2.1 and two structural frequencies. The same
   numbers compared with the Kanai-Tajimi covariance (no high-pass) or with a wrong
   omega_f must fail by far more than 4 SE at the low structural frequency: that is where
   the high-pass matters (at omega = 2 pi the two differ by less than 1 SE, by design of
   the spectrum, so that point alone could not tell them apart).

3. SI and dimensionless runs of eb_outrigger under Clough-Penzien with the soil preset and
   the jennings and boore envelopes give the same results (the restatement of every
   frequency, of S0, and of the envelopes' times and rates in the model's time).
"""
import math

import h5py
import numpy as np
import pytest
from scipy import integrate, linalg, signal

import pagoda_physics as pp

ZMAX = 4.0
R = 20000
S0 = 0.02  # m^2/s^3, as the Kanai-Tajimi sdof test
# thesis Table 2.1 (Der Kiureghian & Neuenhofer 1992): omega_g, zeta_g, omega_f, zeta_f
SOILS = dict(hard=(15.0, 0.6, 1.5, 0.6), medium=(10.0, 0.4, 1.0, 0.6), soft=(5.0, 0.2, 0.5, 0.6))


def psd(w, wg, zg, wf, zf, s0=S0):
    """Eq. 2.3, two-sided in w."""
    kt = (wg ** 4 + 4 * zg ** 2 * wg ** 2 * w ** 2) / ((wg ** 2 - w ** 2) ** 2 + 4 * zg ** 2 * wg ** 2 * w ** 2)
    hp = w ** 4 / ((wf ** 2 - w ** 2) ** 2 + 4 * zf ** 2 * wf ** 2 * w ** 2)
    return s0 * kt * hp


def psd_variance(wg, zg, wf, zf):
    """int_{-inf}^{inf} S(w) dw, split around both resonances so quad resolves the peaks."""
    f = lambda w: psd(w, wg, zg, wf, zf)  # noqa: E731
    cuts = sorted({0.0, 0.5 * wf, wf, 2 * wf, 0.5 * wg, wg, 2 * wg, 10 * wg})
    total = sum(integrate.quad(f, a, b, epsabs=0.0, epsrel=1e-12, limit=2000)[0]
                for a, b in zip(cuts[:-1], cuts[1:]))
    total += integrate.quad(f, cuts[-1], np.inf, epsabs=0.0, epsrel=1e-12, limit=2000)[0]
    return 2.0 * total  # S is even


def cascade(wg, zg, wf, zf):
    """(A, B, C) of the filter as defined: x_g'' + 2 zg wg x_g' + wg^2 x_g = -n,
    a_KT = 2 zg wg x_g' + wg^2 x_g, x_f'' + 2 zf wf x_f' + wf^2 x_f = a_KT, a = x_f''."""
    g0, g1, f0, f1 = wg * wg, 2 * zg * wg, wf * wf, 2 * zf * wf
    A = np.array([[0, 1, 0, 0], [-g0, -g1, 0, 0], [0, 0, 0, 1], [g0, g1, -f0, -f1]], dtype=float)
    B = np.array([0.0, -1.0, 0.0, 0.0])
    C = np.array([g0, g1, -f0, -f1])  # x_f'' = a_KT - f1 x_f' - f0 x_f
    return A, B, C


def canonical(wg, zg, wf, zf):
    """(A, B, C) of the transfer function of Eq. 2.3 in controllable canonical form."""
    num = np.polymul([1.0, 0.0, 0.0], [2 * zg * wg, wg * wg])
    den = np.polymul([1.0, 2 * zg * wg, wg * wg], [1.0, 2 * zf * wf, wf * wf])
    A, B, C, D = signal.tf2ss(num, den)
    assert np.all(D == 0.0)
    return A, B[:, 0], C[0]


def filter_variance(A, B, C):
    P = linalg.solve_continuous_lyapunov(A, -2 * math.pi * S0 * np.outer(B, B))
    return C @ P @ C


@pytest.mark.parametrize("soil", sorted(SOILS))
def test_filter_realises_eq_2_3(soil):
    exact = psd_variance(*SOILS[soil])
    for name, build in (("cascade", cascade), ("tf2ss", canonical)):
        var = filter_variance(*build(*SOILS[soil]))
        print(f"{soil} {name}: Lyapunov {var:.12e}  int S {exact:.12e}  rel {var / exact - 1:+.2e}")
        assert abs(var / exact - 1) < 1e-6
    # The check can fail: outputs that are not Eq. 2.3 miss by more than 1000 times the
    # tolerance -- a_KT alone (no high-pass; the acceleration variance of the soft soil
    # then differs by only 0.9 %, the high-pass removes little acceleration energy) and
    # the high-pass terms without a_KT (-(2 zf wf x_f' + wf^2 x_f), a band-pass instead).
    wg, zg, wf, zf = SOILS[soil]
    A, B, C = cascade(wg, zg, wf, zf)
    for label, Cw in (("a_KT", np.array([C[0], C[1], 0.0, 0.0])),
                      ("without a_KT", np.array([0.0, 0.0, C[2], C[3]]))):
        rel = filter_variance(A, B, Cw) / exact - 1
        print(f"{soil} output {label}: rel {rel:+.3e}")
        assert abs(rel) > 1e-3


def sdof_covariance(omega, zeta, wg, zg, wf, zf, highpass=True):
    """Stationary covariance of [x, v, filter states] for x'' + c x' + k x = -a."""
    Af, Bf, Cf = cascade(wg, zg, wf, zf)
    if not highpass:
        Cf = np.array([wg * wg, 2 * zg * wg, 0.0, 0.0])  # Kanai-Tajimi: a = a_KT
    A = np.zeros((6, 6))
    A[0, 1] = 1.0
    A[1, 0], A[1, 1] = -omega ** 2, -2 * zeta * omega
    A[1, 2:] = -Cf
    A[2:, 2:] = Af
    B = np.concatenate([[0.0, 0.0], Bf])
    return linalg.solve_continuous_lyapunov(A, -2 * math.pi * S0 * np.outer(B, B))


def sdof_exact(P, omega, zeta):
    k, c = omega * omega, 2 * zeta * omega
    return {"x": P[0, 0], "v": P[1, 1], "a_abs": k * k * P[0, 0] + 2 * k * c * P[0, 1] + c * c * P[1, 1]}


OMEGAS = [0.5, 2 * math.pi]  # rad/s: below/near the high-pass corner, and well above it
ZETA = 0.2                   # the slowest mode decays as exp(-0.1 t): stationary long before 100 s


@pytest.mark.parametrize("soil", ["medium", "soft"])
def test_sdof_under_clough_penzien(run, soil):
    job = dict(
        job=dict(name=f"sdof_cp_{soil}", model="sdof", seed=77031, realizations=R, dt=0.005,
                 duration=100.0, output_every=1000),
        model=dict(zeta=ZETA),
        excitation=dict(type="clough_penzien", units="SI", S0=S0, soil=soil),
        sweep=dict(model=dict(omega=OMEGAS)),
        output=dict(per_realization=False, samples=0))
    out = run(job, f"sdof_cp_{soil}")
    with h5py.File(out, "r") as f:
        np.testing.assert_array_equal(f["/design/model.omega"][...], OMEGAS)
        rms = {o: f[f"/results/{o}/rms"][...] for o in ("x", "v", "a_abs")}
        n_valid = f["/results/n_valid"][...]
    wg, zg, wf, zf = SOILS[soil]
    for p, w in enumerate(OMEGAS):
        assert n_valid[p] == R
        exact = sdof_exact(sdof_covariance(w, ZETA, wg, zg, wf, zf), w, ZETA)
        for o, var in exact.items():
            z, _ = pp.ms_z(rms[o][p, -1], var, R)
            print(f"{soil} omega {w:.4f}: var {o} est {rms[o][p, -1] ** 2:.6e} exact {var:.6e} z = {z:+.2f}")
            assert abs(z) < ZMAX, f"{soil} omega {w}: {o} mean square z = {z:.2f}"
    # The comparison can fail: at omega = 0.5 the same estimates against the Kanai-Tajimi
    # covariance (the high-pass left out) and against a 1.5x too high omega_f are far out.
    p, w = 0, OMEGAS[0]
    for label, P in (("Kanai-Tajimi", sdof_covariance(w, ZETA, wg, zg, wf, zf, highpass=False)),
                     ("omega_f x 1.5", sdof_covariance(w, ZETA, wg, zg, 1.5 * wf, zf))):
        z, _ = pp.ms_z(rms["x"][p, -1], sdof_exact(P, w, ZETA)["x"], R)
        print(f"{soil} omega {w}: x against {label}: z = {z:+.1f}")
        assert abs(z) > 10 * ZMAX, f"{label}: z = {z:.2f} does not tell the models apart"


@pytest.mark.parametrize("envelope", [
    dict(type="jennings", t1=2.0, t2=4.0, c=0.268),
    dict(type="boore", a=0.117, b=1.825, c=0.277),
    dict(type="boore", b=1.825, c=0.277, normalise=True),
], ids=["jennings", "boore", "boore-normalised"])
def test_si_equals_dimensionless_clough_penzien(run, envelope):
    """eb_outrigger mode 1 (tau = omega_1 t, a read in units L omega_1^2): the SI job with
    the soft-soil preset and an envelope in seconds, and the dimensionless job with every
    value restated by hand (S0 / (L^2 omega_1^3), frequencies / omega_1, times x omega_1,
    rates / omega_1, Boore's a x omega_1^-b) see the same realizations: rms equal to 1e-9."""
    dt, duration, every, Rr = 0.02, 30.0, 10, 256
    common = dict(seed=32, realizations=Rr, output_every=every, positions=[0.9], mode=1)
    si = pp.base_job("cp_si", dt=dt, duration=duration,
                     excitation=dict(type="clough_penzien", units="SI", S0=2.0e-3, soil="soft",
                                     envelope=envelope), **common)
    out_si = run(si, "cp_si")
    with h5py.File(out_si, "r") as f:
        wn = float(f["/coefficients/omega"][0])
        t_si = f["/time"][...]
        rms_si = f["/results/theta/rms"][0]
        assert int(f["/results/n_valid"][0]) == Rr
    L = pp.BEAM["L"]
    wg, zg, wf, zf = SOILS["soft"]
    env = dict(type=envelope["type"])
    if envelope["type"] == "jennings":
        env.update(t1=envelope["t1"] * wn, t2=envelope["t2"] * wn, c=envelope["c"] / wn)
    else:
        env.update(b=envelope["b"], c=envelope["c"] / wn)
        if envelope.get("normalise"):
            env["normalise"] = True
        else:
            env["a"] = envelope["a"] * wn ** -envelope["b"]
    dl = pp.base_job("cp_dl", dt=wn * dt, duration=wn * duration,
                     excitation=dict(type="clough_penzien", units="dimensionless",
                                     S0=2.0e-3 / (L ** 2 * wn ** 3), omega_g=wg / wn, zeta_g=zg,
                                     omega_f=wf / wn, zeta_f=zf, envelope=env), **common)
    out_dl = run(dl, "cp_dl")
    with h5py.File(out_dl, "r") as f:
        np.testing.assert_allclose(f["/time"][...], wn * t_si, rtol=1e-12, atol=1e-12)
        rms_dl = f["/results/theta/rms"][0]
    assert rms_si[0] == 0.0 and np.all(rms_si[1:] > 0.0)
    print(f"{envelope['type']}: max |rms_dl / rms_si - 1| = {np.max(np.abs(rms_dl[1:] / rms_si[1:] - 1)):.2e}")
    np.testing.assert_allclose(rms_dl, rms_si, rtol=1e-9, atol=0.0)
