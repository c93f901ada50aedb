"""Stationary response of the linear (beta = 0) model under stationary Kanai-Tajimi
excitation against the exact covariance of the 4-state linear system

    z = (theta, theta', x_f, v_f),  dz = F z dt + G dW,
    F = [[0, 1, 0, 0], [-1, -c, -V wg^2, -2 V zg wg], [0, 0, 0, 1], [0, 0, -wg^2, -2 zg wg]],
    G Q G^T = diag(0, 0, 0, 2 pi S0),   F P + P F^T + G Q G^T = 0
(scipy.linalg.solve_continuous_lyapunov), c = gamma + H.

Statistic: /results/<obs>/rms[p, -1]^2 = (1/R) sum_r y_r(T)^2.  The y_r(T) are i.i.d.
zero-mean Gaussian with variance s2 (linear system, Gaussian forcing, zero initial state),
so E[y^4] = 3 s2^2, Var(y^2) = 2 s2^2 and the standard error of the mean square is
SE = sqrt(2) s2 / sqrt(R).  z = (rms^2 - s2) / SE, required |z| < 4.

The duration is >= 10 / c_min (transient e^{-c T} < 5e-5, far below the 1 % relative SE).
"""

import math
import time

import h5py
import numpy as np

import pagoda_physics as pp

ZMAX = 4.0
R = 20000


def _check_points(out, exact_fn, label):
    """exact_fn(p, coeffs) -> (var theta, var dtheta/dtau).  Returns the z-scores."""
    zs = []
    with h5py.File(out, "r") as f:
        nvalid = f["/results/n_valid"][...]
        modes, pos, _ = pp.design_axes(f, len(nvalid))
        if modes is None:
            modes = np.ones(len(nvalid), dtype=int)
        if pos is None:
            pos = np.full((len(nvalid), 1), np.nan)
        div = f["/results/diverged"][...]
        rth = f["/results/theta/rms"][...]
        rthd = f["/results/theta_dot/rms"][...]
        rtip = f["/results/tip/rms"][...]
        co = {k: f["/coefficients/" + k][...] for k in
              ("gamma", "H", "beta", "V", "omega", "tip_factor")}
    for p in range(len(modes)):
        assert div[p] == 0 and nvalid[p] == R, f"point {p}: diverged {div[p]}, n_valid {nvalid[p]}"
        assert co["beta"][p] == 0.0, "override beta = 0 not applied"
        cp = {k: float(v[p]) for k, v in co.items()}
        var_th, var_thd = exact_fn(p, cp)
        n = int(nvalid[p])
        z_th, se_th = pp.ms_z(rth[p, -1], var_th, n)
        z_thd, se_thd = pp.ms_z(rthd[p, -1], var_thd, n)
        print(f"[{label}] point {p} mode {modes[p]} x/L {pos[p][0]:.3f} c={cp['gamma'] + cp['H']:.5f} "
              f"V={cp['V']:.5f}: var theta est {rth[p, -1] ** 2:.6e} exact {var_th:.6e} z={z_th:+.2f}; "
              f"var theta' est {rthd[p, -1] ** 2:.6e} exact {var_thd:.6e} z={z_thd:+.2f}")
        zs += [float(z_th), float(z_thd)]
        assert abs(z_th) < ZMAX, f"{label} point {p}: theta mean square z = {z_th:.2f}"
        assert abs(z_thd) < ZMAX, f"{label} point {p}: theta_dot mean square z = {z_thd:.2f}"
        # tip = tip_factor * theta realization by realization, hence for the rms
        np.testing.assert_allclose(rtip[p], abs(cp["tip_factor"]) * rth[p], rtol=1e-12, atol=0)
    return zs


def test_stationary_variance_dimensionless(run):
    S0, wg, zg, dt = 1.0e-3, 2.5, 0.4, 0.05
    positions, modes = [0.7, 0.9], [1, 2]
    cmin = min(pp.BEAM["gamma"] + pp.coefficients(n, [x])["H"] for x in positions for n in modes)
    duration = 50.0 * math.ceil((10.0 / cmin) / 50.0)
    job = pp.base_job(
        "stationary_dimensionless", seed=11, realizations=R, dt=dt, duration=duration,
        output_every=100, override=dict(beta=0.0),
        excitation=dict(type="kanai_tajimi", units="dimensionless", S0=S0, omega_g=wg,
                        zeta_g=zg, envelope=dict(type="none")),
        sweep=dict(position=positions, mode=modes))
    t0 = time.time()
    out = run(job, "stat_dimless")
    print(f"\n[stationary/dimensionless] duration {duration} tau, dt {dt}, R {R}, "
          f"4 points, run time {time.time() - t0:.1f} s")
    with h5py.File(out, "r") as f:
        assert f["/time"][-1] == duration

    def exact(p, cp):
        P = pp.stationary_covariance(cp["gamma"] + cp["H"], cp["V"], S0, wg, zg)
        return P[0, 0], P[1, 1]

    zs = _check_points(out, exact, "stationary/dimensionless")
    assert len(zs) == 8


def test_stationary_variance_si(run):
    """Same in SI: S0 in m^2/s^3, omega_g in 1/s, dt and duration in s.  Exact model in t:
    theta.. + c wn theta. + wn^2 theta = -(V/L) a(t), SI filter, <n n> = 2 pi S0 delta(t-t');
    /results/theta_dot is d theta / d tau = theta. / wn."""
    S0, wg, zg, dt = 0.3, 5.0, 0.6, 0.02
    L = pp.BEAM["L"]
    modes = [1, 2]
    decay = min((pp.BEAM["gamma"] + pp.coefficients(n, [0.9])["H"]) * pp.coefficients(n, [0.9])["omega"]
                for n in modes)  # slowest variance decay rate, 1/s
    duration = 50.0 * math.ceil((10.0 / decay) / 50.0)
    job = pp.base_job(
        "stationary_si", seed=12, realizations=R, dt=dt, duration=duration,
        output_every=250, override=dict(beta=0.0), positions=[0.9],
        excitation=dict(type="kanai_tajimi", units="SI", S0=S0, omega_g=wg, zeta_g=zg,
                        envelope=dict(type="none")),
        sweep=dict(mode=modes))
    t0 = time.time()
    out = run(job, "stat_si")
    print(f"\n[stationary/SI] duration {duration} s, dt {dt} s, R {R}, 2 points, "
          f"run time {time.time() - t0:.1f} s")
    with h5py.File(out, "r") as f:
        assert f["/time"].attrs["units"] in ("s", b"s")
        assert abs(f["/time"][-1] - duration) < 1e-9 * duration

    def exact(p, cp):
        wn = cp["omega"]
        P = pp.stationary_covariance(cp["gamma"] + cp["H"], cp["V"], S0, wg, zg, wn=wn, Lfac=L)
        return P[0, 0], P[1, 1] / wn ** 2

    zs = _check_points(out, exact, "stationary/SI")
    assert len(zs) == 4
