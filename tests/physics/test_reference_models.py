"""Self-checks of the exact reference computations in pagoda_physics (no binary needed):
the Lyapunov covariance against the spectral integral of the Kanai-Tajimi PSD (this fixes
the 2 pi S0 noise-intensity convention), in tau and in SI, and the differential Lyapunov
solution against the algebraic one at long times."""

import math

import numpy as np
from scipy import integrate

import pagoda_physics as pp


def _spectral(c, V, S0, wg, zg, wn=1.0, Lfac=1.0):
    """var theta = int |H(w)|^2 S_a(w) dw over (-inf, inf), S_a two-sided KT PSD."""
    def Sa(w):
        return S0 * (wg ** 4 + 4 * zg ** 2 * wg ** 2 * w ** 2) / \
            ((wg ** 2 - w ** 2) ** 2 + 4 * zg ** 2 * wg ** 2 * w ** 2)

    def H2(w):
        return (V / Lfac) ** 2 / ((wn ** 2 - w ** 2) ** 2 + (c * wn * w) ** 2)

    def q(f, a, b):
        return integrate.quad(f, a, b, epsabs=0.0, epsrel=1e-11, limit=2000)[0]

    # split [0, inf) around the two resonances so quad sees the narrow peaks
    edges = sorted({0.0} | {p * f for p in (wn, wg) for f in (0.9, 1.0, 1.1)}) + [np.inf]
    v0 = sum(q(lambda w: H2(w) * Sa(w), a, b) for a, b in zip(edges[:-1], edges[1:]))
    v1 = sum(q(lambda w: w ** 2 * H2(w) * Sa(w), a, b) for a, b in zip(edges[:-1], edges[1:]))
    # even integrands: (-inf, inf) = 2 x [0, inf)
    return 2 * v0, 2 * v1


def test_lyapunov_matches_spectral_integral_dimensionless():
    for c, V, S0, wg, zg in [(0.06, 0.57, 1e-3, 2.5, 0.4), (0.11, 0.44, 2e-3, 0.7, 0.6)]:
        P = pp.stationary_covariance(c, V, S0, wg, zg)
        v0, v1 = _spectral(c, V, S0, wg, zg)
        assert math.isclose(P[0, 0], v0, rel_tol=1e-7), (P[0, 0], v0)
        assert math.isclose(P[1, 1], v1, rel_tol=1e-7), (P[1, 1], v1)


def test_lyapunov_matches_spectral_integral_si():
    c, V, S0, wg, zg, wn, L = 0.062, 0.5748, 0.3, 5.0, 0.6, 0.8356, 20.78
    P = pp.stationary_covariance(c, V, S0, wg, zg, wn=wn, Lfac=L)
    v0, v1 = _spectral(c, V, S0, wg, zg, wn=wn, Lfac=L)
    assert math.isclose(P[0, 0], v0, rel_tol=1e-7)
    assert math.isclose(P[1, 1], v1, rel_tol=1e-7)
    # the same problem in tau with S0' = S0/(L^2 wn^3), wg' = wg/wn
    Pd = pp.stationary_covariance(c, V, S0 / (L ** 2 * wn ** 3), wg / wn, zg)
    assert math.isclose(Pd[0, 0], P[0, 0], rel_tol=1e-10)
    assert math.isclose(Pd[1, 1], P[1, 1] / wn ** 2, rel_tol=1e-10)


def test_white_noise_limit():
    # omega_g -> infinity: a is white with PSD S0; var theta = pi V^2 S0 / c, var theta' = same
    c, V, S0 = 0.05, 0.6, 1e-3
    P = pp.stationary_covariance(c, V, S0, 2000.0, 0.5)
    assert math.isclose(P[0, 0], math.pi * V ** 2 * S0 / c, rel_tol=1e-4)
    assert math.isclose(P[1, 1], math.pi * V ** 2 * S0 / c, rel_tol=1e-4)


def test_covariance_history_tends_to_stationary():
    c, V, S0, wg, zg = 0.2, 0.57, 1e-3, 2.5, 0.4
    t = np.linspace(0.0, 150.0, 7)
    Ps, _ = pp.covariance_history(t, c, V, S0, wg, zg)
    P = pp.stationary_covariance(c, V, S0, wg, zg)
    np.testing.assert_allclose(Ps[-1], P, rtol=1e-7, atol=1e-12)
    assert np.all(Ps[0] == 0.0)


def test_envelope_normalisation():
    e0, tp = pp.envelope_e0(0.02, 0.1)
    tt = np.linspace(0, 200, 200001)
    e = pp.envelope(tt, 0.02, 0.1)
    assert math.isclose(e.max(), 1.0, rel_tol=1e-9)
    assert abs(tt[np.argmax(e)] - tp) < 2e-3
