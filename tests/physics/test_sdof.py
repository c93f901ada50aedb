"""Model `sdof` (one source file and one registry line on the general spine) against its
exact stationary covariance, and sweeps over settings that are not design positions:
an sdof frequency, an eb_outrigger damper and an excitation level.

sdof:  x'' + 2 zeta omega x' + omega^2 x = -a_g,  a_g Kanai-Tajimi (2 filter states),
so [x, v, x_f, v_f] is a linear SDE whose stationary covariance solves a Lyapunov
equation. The engine's mean square at the last output time must match it within 4
standard errors (fixed seed)."""
import math

import h5py
import numpy as np
from scipy import linalg

import pagoda_physics as pp

R = 20000
ZMAX = 4.0
S0, WG, ZG = 0.02, 3.0 * math.pi, 0.4   # thesis Fig. 2.4 ground, SI


def sdof_job(name, *, omegas, zeta=0.05, dt=0.005, duration=40.0, realizations=R):
    return dict(
        job=dict(name=name, model="sdof", seed=424242, realizations=realizations, dt=dt,
                 duration=duration, output_every=100),
        model=dict(zeta=zeta),
        excitation=dict(type="kanai_tajimi", units="SI", S0=S0, omega_g=WG, zeta_g=ZG),
        sweep=dict(model=dict(omega=[float(w) for w in omegas])),
        output=dict(per_realization=False, samples=0))


def exact_covariance(omega, zeta):
    A = np.array([[0, 1, 0, 0],
                  [-omega ** 2, -2 * zeta * omega, -WG ** 2, -2 * ZG * WG],
                  [0, 0, 0, 1],
                  [0, 0, -WG ** 2, -2 * ZG * WG]], dtype=float)
    BQB = np.zeros((4, 4))
    BQB[3, 3] = 2 * math.pi * S0
    return linalg.solve_continuous_lyapunov(A, -BQB)


def test_sdof_stationary_covariance(tmp_path):
    omegas = [math.pi, 2 * math.pi, 4 * math.pi]
    zeta = 0.05
    out = pp.run_job(tmp_path, sdof_job("sdof_lyapunov", omegas=omegas, zeta=zeta), "sdof")
    with h5py.File(out, "r") as f:
        design = f["/design/model.omega"][...]
        rms = {o: f[f"/results/{o}/rms"][...] for o in ("x", "v", "a_abs")}
        n_valid = f["/results/n_valid"][...]
    np.testing.assert_array_equal(design, omegas)
    for p, w in enumerate(omegas):
        P = exact_covariance(w, zeta)
        k, c = w * w, 2 * zeta * w
        exact = {"x": P[0, 0], "v": P[1, 1],
                 "a_abs": k * k * P[0, 0] + 2 * k * c * P[0, 1] + c * c * P[1, 1]}
        assert n_valid[p] == R
        for o, var in exact.items():
            z, _ = pp.ms_z(rms[o][p, -1], var, R)
            print(f"omega {w:.4f}: var {o} est {rms[o][p, -1] ** 2:.6e} exact {var:.6e} z = {z:+.2f}")
            assert abs(z) < ZMAX, f"omega {w}: {o} mean square z = {z:.2f}"


def test_sdof_euler_maruyama_fails_the_same_check(tmp_path):
    """The check can fail: Euler-Maruyama at the same step is biased well past 4 SE (it
    gains energy per step of order (h omega)^2 against damping 2 zeta h omega)."""
    job = sdof_job("sdof_em", omegas=[4 * math.pi], dt=0.005, realizations=4000)
    job["job"]["integrator"] = "euler_maruyama"
    out = pp.run_job(tmp_path, job, "sdof_em")
    with h5py.File(out, "r") as f:
        rms_x = f["/results/x/rms"][0, -1]
    z, _ = pp.ms_z(rms_x, exact_covariance(4 * math.pi, 0.05)[0, 0], 4000)
    print(f"Euler-Maruyama dt = 0.005: z = {z:+.1f}")
    assert abs(z) > ZMAX


def test_sweep_damper_and_excitation_level(tmp_path):
    """model.C_d and excitation.S0 of eb_outrigger as sweep axes. With the cubic term off
    the response is linear in the noise amplitude, and every point sees the same noise
    (common random numbers), so quadrupling S0 doubles every rms up to round-off; and the
    outrigger damping H is proportional to C_d."""
    S0s, Cds = [1.0e-6, 4.0e-6], [2000.0, 8000.0]
    job = pp.base_job("sweep_cd_s0", realizations=512, dt=0.05, duration=40.0, positions=(0.9,),
                      override=dict(beta=0.0),
                      excitation=dict(type="kanai_tajimi", units="dimensionless", S0=S0s[0],
                                      omega_g=2.5, zeta_g=0.4),
                      sweep=dict(model=dict(C_d=Cds), excitation=dict(S0=S0s)))
    out = pp.run_job(tmp_path, job, "sweep_cd_s0")
    with h5py.File(out, "r") as f:
        cd = f["/design/model.C_d"][...]
        s0 = f["/design/excitation.S0"][...]
        H = f["/coefficients/H"][...]
        rms = f["/results/theta/rms"][...]
        peak = f["/results/theta/mean_peak"][...]
    np.testing.assert_array_equal(cd, [Cds[0], Cds[0], Cds[1], Cds[1]])
    np.testing.assert_array_equal(s0, [S0s[0], S0s[1], S0s[0], S0s[1]])
    np.testing.assert_allclose(H[2] / H[0], Cds[1] / Cds[0], rtol=1e-13)
    assert H[1] == H[0] and H[3] == H[2]
    for lo, hi in ((0, 1), (2, 3)):
        np.testing.assert_allclose(rms[hi, 1:], 2.0 * rms[lo, 1:], rtol=1e-9)
        np.testing.assert_allclose(peak[hi], 2.0 * peak[lo], rtol=1e-9)
    # more damping, less response (same noise)
    assert peak[2] < peak[0] and peak[3] < peak[1]
