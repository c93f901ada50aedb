"""Free vibration of the undamped Duffing oscillator theta'' + theta - beta theta^3 = 0
(excitation "none", integrator "rk4", override gamma = H = 0) conserves
E = theta'^2/2 + theta^2/2 - beta theta^4/4.

Checks, for a hardening (beta = -500, theta0 = 0.1) and a softening (beta = +50,
theta0 = 0.05, well below the barrier 1/sqrt(beta) = 0.141) case:

* max_k |E(t_k) - E0| / E0 is small at the coarse step;
* convergence order from halving dt:
  - trajectory error max_k |theta(t_k) - theta_ref(t_k)| against an independent
    DOP853 solution (rtol 1e-13): global error of a 4th-order method, ratio ~16 -> in [10, 25];
  - energy error: for classical RK4 on a one-degree-of-freedom conservative oscillator the
    O(h^4) part of the energy error cancels over each period and the secular energy drift
    is O(h^5) (for the linear oscillator exactly: |R(ih)|^2 = 1 - h^6/72 + h^8/576, so
    E(T)/E0 - 1 ~ -T h^5/72).  The ratio is ~32 (a plain RK4 in numpy gives 28.9 and
    28.3 for the two cases below); an RK2/Heun scheme gives ~8, Euler ~2.  Required
    ratio in [20, 45].
"""

import h5py
import numpy as np
import pytest
from scipy.integrate import solve_ivp

import pagoda_physics as pp

CASES = {
    # name: (beta, theta0, (dt, dt/2), duration, max rel. energy error at the coarse dt)
    "hardening": (-500.0, 0.1, (0.01, 0.005), 50.0, 1e-6),
    "softening": (50.0, 0.05, (0.02, 0.01), 50.0, 1e-6),
}


def _energy(th, thd, beta):
    return 0.5 * thd ** 2 + 0.5 * th ** 2 - 0.25 * beta * th ** 4


@pytest.mark.parametrize("case", list(CASES))
def test_energy_conservation(run, case):
    beta, th0, dts, duration, emax = CASES[case]
    res = []
    for dt in dts:
        job = pp.base_job(
            f"energy_{case}", seed=1, realizations=1, dt=dt, duration=duration, output_every=1,
            integrator="rk4", override=dict(gamma=0.0, H=0.0, beta=beta), initial=[th0, 0.0],
            excitation=dict(type="none", units="dimensionless"), output=dict(samples=1))
        out = run(job, f"energy_{case}_{dt:g}")
        with h5py.File(out, "r") as f:
            t = f["/time"][...]
            th = f["/samples/theta"][0, 0, :]
            thd = f["/samples/theta_dot"][0, 0, :]
            assert float(f["/coefficients/gamma"][0]) == 0.0
            assert float(f["/coefficients/H"][0]) == 0.0
            assert float(f["/coefficients/beta"][0]) == beta
        assert len(t) == round(duration / dt) + 1
        assert th[0] == th0 and thd[0] == 0.0
        E0 = _energy(th0, 0.0, beta)
        eerr = np.max(np.abs(_energy(th, thd, beta) - E0)) / E0
        ref = solve_ivp(lambda s, y: [y[1], -y[0] + beta * y[0] ** 3], (0.0, t[-1]), [th0, 0.0],
                        method="DOP853", t_eval=t, rtol=1e-13, atol=1e-16).y
        terr = np.max(np.abs(th - ref[0])) / th0
        res.append((dt, eerr, terr))
    (dt1, e1, x1), (dt2, e2, x2) = res
    re, rx = e1 / e2, x1 / x2
    print(f"\n[energy/{case}] beta={beta} theta0={th0} T={duration}: "
          f"dt={dt1}: max|dE|/E0={e1:.3e}, max|theta-ref|/theta0={x1:.3e}; "
          f"dt={dt2}: {e2:.3e}, {x2:.3e}; energy-error ratio {re:.2f}, trajectory-error ratio {rx:.2f}")
    assert e1 < emax, f"relative energy error {e1:.3e} at dt={dt1}"
    assert 10.0 <= rx <= 25.0, f"trajectory error ratio {rx:.2f} on halving dt: not 4th order"
    assert 20.0 <= re <= 45.0, f"energy error ratio {re:.2f} on halving dt (expected ~32 for RK4)"
