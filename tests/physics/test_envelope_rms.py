"""Non-stationary response (Shinozuka-Sato envelope, beta = 0) against the exact covariance
history: the differential Lyapunov equation

    dP/dtau = F(tau) P + P F(tau)^T + G Q G^T,  P(0) = 0,
    F(tau) = [[0, 1, 0, 0], [-1, -c, -V e(tau) wg^2, -2 V e(tau) zg wg],
              [0, 0, 0, 1], [0, 0, -wg^2, -2 zg wg]],
    e(tau) = e0 (exp(-b1 tau) - exp(-b2 tau)),  max e = 1,

integrated with solve_ivp (DOP853, rtol 1e-10).  The envelope multiplies the filter output
a = 2 zg wg v_f + wg^2 x_f where it enters theta'', i.e. it sits in F, not in G.

At every output time t_k > 0 the ensemble mean square rms[p, k]^2 is compared with
P_theta,theta(t_k):  z_k = (rms^2 - P) / (sqrt(2) P / sqrt(R))  (zero-mean Gaussian, see
test_stationary_variance.py).  With K ~ 150 output times, the family-wise probability that
some |z_k| >= 4 under a correct engine is at most K * 6.3e-5 ~ 1 % (Bonferroni; the z_k are
strongly positively correlated, so it is smaller still).
"""

import math
import time

import h5py
import numpy as np

import pagoda_physics as pp

ZMAX = 4.0
R = 40000


def test_envelope_rms(run):
    S0, wg, zg, dt = 1.0e-3, 2.5, 0.4, 0.05
    b1, b2 = 0.02, 0.1  # envelope peak at ln(b2/b1)/(b2-b1) = 20.1 tau
    duration, every = 150.0, 20
    job = pp.base_job(
        "envelope_rms", seed=21, realizations=R, dt=dt, duration=duration, output_every=every,
        override=dict(beta=0.0), positions=[0.9], mode=1,
        excitation=dict(type="kanai_tajimi", units="dimensionless", S0=S0, omega_g=wg, zeta_g=zg,
                        envelope=dict(type="shinozuka_sato", beta1=b1, beta2=b2)))
    t0 = time.time()
    out = run(job, "envelope")
    elapsed = time.time() - t0
    with h5py.File(out, "r") as f:
        t = f["/time"][...]
        rms = f["/results/theta/rms"][0]
        rms_d = f["/results/theta_dot/rms"][0]
        mean = f["/results/theta/mean"][0]
        peak_rms = float(f["/results/theta/peak_rms"][0])
        t_peak = float(f["/results/theta/t_peak_rms"][0])
        n = int(f["/results/n_valid"][0])
        c = float(f["/coefficients/gamma"][0] + f["/coefficients/H"][0])
        V = float(f["/coefficients/V"][0])
        assert float(f["/coefficients/beta"][0]) == 0.0
    assert n == R
    np.testing.assert_allclose(t, np.arange(len(t)) * every * dt, rtol=1e-12, atol=1e-12)
    assert len(t) == round(duration / dt) // every + 1

    Ps, sol = pp.covariance_history(t, c, V, S0, wg, zg, b1, b2)
    var = Ps[:, 0, 0]
    var_d = Ps[:, 1, 1]
    k = slice(1, None)  # t = 0: rms and P are both exactly 0
    assert rms[0] == 0.0
    z, se = pp.ms_z(rms[k], var[k], n)
    zd, _ = pp.ms_z(rms_d[k], var_d[k], n)
    zm = mean[k] / np.sqrt(var[k] / n)  # ensemble mean, exact value 0
    print(f"\n[envelope] R {R}, {len(t)} output times, run time {elapsed:.1f} s, c={c:.5f} V={V:.5f}")
    for j in range(0, len(t) - 1, 15):
        print(f"   t={t[j + 1]:7.2f}  rms est {rms[j + 1]:.5e} exact {math.sqrt(var[j + 1]):.5e}  "
              f"z={z[j]:+.2f}   theta' z={zd[j]:+.2f}   mean z={zm[j]:+.2f}")
    print(f"   theta rms:  max|z| = {np.max(np.abs(z)):.2f} (at t={t[1 + np.argmax(np.abs(z))]:.1f}), "
          f"mean z = {np.mean(z):+.2f}, rms z = {np.sqrt(np.mean(z ** 2)):.2f}")
    print(f"   theta' rms: max|z| = {np.max(np.abs(zd)):.2f}, mean z = {np.mean(zd):+.2f}")
    print(f"   theta mean: max|z| = {np.max(np.abs(zm)):.2f}")

    # peak of the rms history: exact argmax on the output grid and in continuous time
    kmax = int(np.argmax(var))
    tt = np.linspace(0.0, duration, 30001)
    var_c = sol.sol(tt)[0]
    t_max_c = tt[np.argmax(var_c)]
    assert peak_rms == np.max(rms), "peak_rms is not the max over output times of rms"
    kp = int(np.argmin(np.abs(t - t_peak)))
    assert abs(t[kp] - t_peak) < 1e-9 * max(1.0, t_peak), "t_peak_rms is not an output time"
    z_peak_at, _ = pp.ms_z(peak_rms, var[kp], n)
    z_peak_max, _ = pp.ms_z(peak_rms, var[kmax], n)
    # window of output times whose exact rms is within 2 x 4 relative SE(rms) = 8 / sqrt(2R)
    # of the exact peak: only those can carry the largest noisy estimate
    win = t[np.sqrt(var) >= math.sqrt(var[kmax]) * (1.0 - 8.0 / math.sqrt(2.0 * n))]
    print(f"   peak_rms {peak_rms:.5e} at t={t_peak:.2f}; exact rms there {math.sqrt(var[kp]):.5e} "
          f"(z={z_peak_at:+.2f}); exact max on grid {math.sqrt(var[kmax]):.5e} at t={t[kmax]:.2f} "
          f"(z={z_peak_max:+.2f}); continuous exact max {math.sqrt(var_c.max()):.5e} at "
          f"t={t_max_c:.2f}; admissible t_peak window [{win.min():.1f}, {win.max():.1f}]")

    assert np.max(np.abs(z)) < ZMAX, f"theta rms: max |z| = {np.max(np.abs(z)):.2f}"
    assert np.max(np.abs(zd)) < ZMAX, f"theta_dot rms: max |z| = {np.max(np.abs(zd)):.2f}"
    assert np.max(np.abs(zm)) < ZMAX, f"theta mean: max |z| = {np.max(np.abs(zm)):.2f}"
    assert abs(z_peak_at) < ZMAX
    assert abs(z_peak_max) < ZMAX
    assert win.min() <= t_peak <= win.max(), (
        f"t_peak_rms = {t_peak} outside [{win.min()}, {win.max()}] (exact argmax {t[kmax]})")
    # the response peak must lie well inside the run and after the envelope peak
    assert 0.1 * duration < t[kmax] < 0.8 * duration
