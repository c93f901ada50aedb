"""Physics tests of the coupled (Galerkin) form of eb_outrigger, model.form = "coupled",
M = model.modes retained modes, tau = omega_1 t, theta_n = q_n / L:

    theta_n'' + gamma r_n theta_n' + sum_k h_nk theta_k' / M_n + r_n^2 theta_n
        + (kappa / M_n) (theta^T A theta) (A theta)_n = -(P_n / M_n) e(tau) a(tau)
    (model.cubic = "energy"; the thesis' strong form has -(B theta)_n instead of (A theta)_n),
    r_n = (lambda_n / lambda_1)^2,
    h_nk = 2 C_d r^2 sum_i X_n'(xi_i) X_k'(xi_i) / (L lambda_1^2 sqrt(m E I)),
    kappa = S L^2 / (2 I lambda_1^4),
    M_n = int X_n^2, P_n = int X_n, A_nk = int X_n' X_k', B_nk = int X_n X_k''.

Every reference value is computed independently in pagoda_physics (SciPy brentq / quad /
solve_continuous_lyapunov / solve_ivp); nothing is read back from the engine's output to
build a reference, except where a test says so explicitly (test 3 compares two engine runs).

1. /coefficients against the independent computation (two beams, 1- and 3-outrigger points).
2. kappa = 0, stationary Kanai-Tajimi excitation, M = 3 and M = 2, two outriggers: ensemble
   mean squares (SE = sqrt(2) var / sqrt(R)), means, and cross-moments from /samples of all R
   histories (SE = sqrt((S_aa S_bb + S_ab^2) / R)) of q1..qM, tip, tip_dot at the last output
   time against the exact covariance of the (2M+2)-state linear system; the Kasdin step bias
   (discrete Lyapunov) and the remaining transient are shown to be << 1 SE.
3. coupled with modes = 1 equals single_mode with mode = 1 (same seed, same noise), linear
   and nonlinear.
4. energy of the undamped, uncoupled (C_d = 0, gamma = 0, kappa = 0) free vibration under rk4.
5. free decay with outrigger damping (C_d > 0; gamma = 0, and a second case gamma > 0)
   against solve_ivp of the linear coupled system, and the nonlinear (kappa != 0) coupled
   free vibration against solve_ivp of the nonlinear system.
"""

import math
import time

import h5py
import numpy as np
import pytest
from scipy import integrate, linalg

import pagoda_physics as pp

ZMAX = 4.0


def _read(out, names):
    with h5py.File(out, "r") as f:
        return {k: f[k][...] for k in names}


# ----------------------------------------------------------------------------------------
# self-checks of the independent coupled reference (no binary needed)
# ----------------------------------------------------------------------------------------

def test_reference_coupled_coefficients_selfcheck():
    M = 5
    co = pp.coupled_coefficients(M, [0.277, 0.5, 0.9])
    mds = co["modes"]
    # mode shapes are orthogonal: int X_n X_k = 0 for n != k (so a diagonal mass is exact)
    for n in range(M):
        for k in range(n + 1, M):
            o = pp._quad01_abs(lambda x: mds[n].X(x) * mds[k].X(x))
            assert abs(o) < 1e-10 * math.sqrt(co["mass"][n] * co["mass"][k])
    # A symmetric; B_nk = X_n(1) X_k'(1) - A_nk (integration by parts, X_n(0) = 0)
    np.testing.assert_allclose(co["A"], co["A"].T, rtol=1e-11, atol=1e-11)
    Bibp = np.array([[mds[n].X(1.0) * mds[k].dX(1.0) for k in range(M)] for n in range(M)]) - co["A"]
    np.testing.assert_allclose(co["B"], Bibp, rtol=1e-9, atol=1e-9 * np.max(np.abs(co["B"])))
    # h symmetric positive semi-definite (rank <= number of outriggers = 3)
    ev = np.linalg.eigvalsh(co["damping"])
    assert ev.min() > -1e-12 * ev.max()
    assert np.sum(ev > 1e-10 * ev.max()) == 3
    # diagonal entries agree with the single-mode helper (different time scale for h)
    for n in range(1, M + 1):
        c1 = pp.coefficients(n, [0.277, 0.5, 0.9])
        assert math.isclose(co["mass"][n - 1], c1["M"], rel_tol=1e-12)
        assert math.isclose(co["participation"][n - 1], c1["P"], rel_tol=1e-12)
        assert math.isclose(co["A"][n - 1, n - 1], c1["A"], rel_tol=1e-12)
        assert math.isclose(co["B"][n - 1, n - 1], c1["B"], rel_tol=1e-12)
        # h is scaled by lambda_1^2 in the coupled form, by lambda_n^2 in the single-mode H
        r = co["rate"][n - 1]
        assert math.isclose(co["damping"][n - 1, n - 1] / co["mass"][n - 1], r * c1["H"], rel_tol=1e-12)
    # single-mode beta of mode 1: kappa A_11 B_11 / M_1 (strong form), -kappa A_11^2 / M_1 (energy)
    c1 = pp.coefficients(1, [0.9])
    assert math.isclose(-co["kappa"] * co["A"][0, 0] ** 2 / co["mass"][0], c1["beta"], rel_tol=1e-12)
    assert math.isclose(co["kappa"] * co["A"][0, 0] * co["B"][0, 0] / co["mass"][0], c1["beta_strong"],
                        rel_tol=1e-12)


def test_reference_coupled_coefficients_mpmath():
    """The SciPy reference against 30-digit mpmath (direct cosh/sinh formula, no cancellation
    issue at 30 digits) for M = 5: agreement to 1e-13 (measured ~1e-15)."""
    mp = pytest.importorskip("mpmath")
    mp.mp.dps = 30
    M, xs = 5, [0.277, 0.5, 0.9]
    co = pp.coupled_coefficients(M, xs)
    shapes = []
    for n in range(1, M + 1):
        l = mp.findroot(lambda x: mp.cos(x) * mp.cosh(x) + 1, (n - 0.5) * mp.pi + (0.3 if n == 1 else 0))
        assert abs(float(l) - co["lambda_"][n - 1]) < 1e-14 * float(l)
        s = (mp.sin(l) + mp.sinh(l)) / (mp.cos(l) + mp.cosh(l))
        shapes.append((
            lambda x, l=l, s=s: -s * (mp.cos(l * x) - mp.cosh(l * x)) + (mp.sin(l * x) - mp.sinh(l * x)),
            lambda x, l=l, s=s: l * (s * (mp.sin(l * x) + mp.sinh(l * x)) + (mp.cos(l * x) - mp.cosh(l * x))),
            lambda x, l=l, s=s: l ** 2 * (s * (mp.cos(l * x) + mp.cosh(l * x)) - (mp.sin(l * x) + mp.sinh(l * x)))))
    q = lambda f: float(mp.quad(f, [0, 0.5, 1]))
    A = np.array([[q(lambda x: shapes[n][1](x) * shapes[k][1](x)) for k in range(M)] for n in range(M)])
    B = np.array([[q(lambda x: shapes[n][0](x) * shapes[k][2](x)) for k in range(M)] for n in range(M)])
    mass = np.array([q(lambda x: shapes[n][0](x) ** 2) for n in range(M)])
    part = np.array([q(shapes[n][0]) for n in range(M)])
    dX = np.array([[float(shapes[n][1](mp.mpf(x))) for x in xs] for n in range(M)])
    tip = np.array([float(shapes[n][0](1)) for n in range(M)]) * pp.BEAM["L"]
    for name, ref, got in (("A", A, co["A"]), ("B", B, co["B"]), ("mass", mass, co["mass"]),
                           ("participation", part, co["participation"]),
                           ("tip_factor", tip, co["tip_factor"])):
        np.testing.assert_allclose(got, ref, rtol=1e-13, atol=1e-13 * np.max(np.abs(ref)), err_msg=name)
    h = dX @ dX.T
    np.testing.assert_allclose(co["damping"] / co["damping"][0, 0], h / h[0, 0], rtol=1e-13,
                               atol=1e-13 * np.max(np.abs(h / h[0, 0])))


def test_reference_coupled_lyapunov_selfcheck():
    # M = 1: the coupled linear system is the single-mode 4-state system of mode 1
    S0, wg, zg, g = 1e-3, 2.5, 0.4, 0.009
    co = pp.coupled_coefficients(1, [0.9])
    P1, _ = pp.coupled_stationary_covariance(co, g, S0, wg, zg)
    c1 = pp.coefficients(1, [0.9])
    Ps = pp.stationary_covariance(g + c1["H"], c1["V"], S0, wg, zg)
    np.testing.assert_allclose(P1, Ps, rtol=1e-10, atol=1e-14)
    # M = 3: the Lyapunov solution equals the long-time limit of the exact transient covariance
    # P(t) = P_s - e^{Ft} P_s e^{F^T t} (P(0) = 0), and the spectral integral of q1
    co = pp.coupled_coefficients(3, [0.277, 0.9])
    P, F = pp.coupled_stationary_covariance(co, g, S0, wg, zg)
    n = F.shape[0]
    Wn = np.zeros((n, n))
    Wn[-1, -1] = 2 * math.pi * S0
    sol = integrate.solve_ivp(lambda t, p: (F @ p.reshape(n, n) + p.reshape(n, n) @ F.T + Wn).ravel(),
                              (0.0, 40.0), np.zeros(n * n), method="DOP853", rtol=1e-11, atol=1e-16)
    E = linalg.expm(F * 40.0)
    np.testing.assert_allclose(sol.y[:, -1].reshape(n, n), P - E @ P @ E.T, rtol=1e-7,
                               atol=1e-9 * np.max(np.abs(P)))
    # frequency domain: q1 transfer function from ground acceleration, KT PSD
    M = 3
    C = g * np.diag(co["rate"]) + co["damping"] / co["mass"][:, None]
    K = np.diag(co["rate"] ** 2)
    V = co["participation"] / co["mass"]

    def integrand(w, i):
        Hq = np.linalg.solve(-w * w * np.eye(M) + 1j * w * C + K, -V)
        Sa = S0 * (wg ** 4 + 4 * zg ** 2 * wg ** 2 * w ** 2) / ((wg ** 2 - w ** 2) ** 2 + 4 * zg ** 2 * wg ** 2 * w ** 2)
        return abs(Hq[i]) ** 2 * Sa

    peaks = sorted(set([0.0] + [f * p for p in list(np.sqrt(np.diag(K))) + [wg] for f in (0.8, 1.0, 1.2)]))
    for i in range(M):
        v = sum(integrate.quad(integrand, a, b, args=(i,), epsabs=0, epsrel=1e-10, limit=2000)[0]
                for a, b in zip(peaks, peaks[1:] + [np.inf]))
        assert math.isclose(2 * v, P[i, i], rel_tol=1e-6), (i, 2 * v, P[i, i])


# ----------------------------------------------------------------------------------------
# 1. coefficients
# ----------------------------------------------------------------------------------------

COEF_BEAMS = {
    "table_3_1": dict(pp.BEAM),
    "altered": dict(L=31.5, m=1250.0, E=3.1e7, I=1.9, S=4.2, C_d=12000.0, r=3.5, gamma=0.021),
}
COEF_POSITIONS = [[0.277, 0.5, 0.9], [0.75]]
COEF_RTOL = 1e-9


def _cmp(name, got, ref, worst):
    """Relative 1e-9 entry by entry; an entry with |ref| < 1e-3 max|ref| of its dataset is
    compared absolutely, to 1e-9 max|ref| (relative error ill-conditioned near zero)."""
    got = np.atleast_1d(np.asarray(got, dtype=float))
    ref = np.atleast_1d(np.asarray(ref, dtype=float))
    assert got.shape == ref.shape, f"/coefficients/{name}: shape {got.shape}, expected {ref.shape}"
    scale = np.max(np.abs(ref))
    small = np.abs(ref) < 1e-3 * scale
    err = np.where(small, np.abs(got - ref) / scale, np.abs(got - ref) / np.where(small, 1.0, np.abs(ref)))
    worst[name] = max(worst.get(name, 0.0), float(err.max()))
    bad = np.argwhere(err >= COEF_RTOL)
    assert bad.size == 0, (f"/coefficients/{name}: engine {got.tolist()} independent {ref.tolist()}; "
                           f"max error {err.max():.3e} at {bad[0].tolist()}")


@pytest.mark.parametrize("beam_name", list(COEF_BEAMS))
def test_coupled_coefficients(run, beam_name):
    beam = COEF_BEAMS[beam_name]
    M = 5
    job = pp.coupled_job(
        f"coupled_coefficients_{beam_name}", modes=M, positions=None, beam=beam, realizations=1,
        dt=0.01, duration=0.05,
        excitation=dict(type="kanai_tajimi", units="dimensionless", S0=1e-6, omega_g=2.5, zeta_g=0.4),
        sweep=dict(positions=[list(p) for p in COEF_POSITIONS]))
    out = run(job, f"coupled_coef_{beam_name}")
    names = ["lambda", "omega", "mass", "participation", "damping", "A", "B", "gamma", "kappa",
             "tip_factor"]
    d = _read(out, ["/coefficients/" + k for k in names] + ["/design/model.positions"])
    with h5py.File(out, "r") as f:
        job_text = f.attrs["job_text"]
        job_text = job_text.decode() if isinstance(job_text, bytes) else job_text
        assert 'form = "coupled"' in job_text
        modes, _, nout = pp.design_axes(f, len(COEF_POSITIONS))
    assert nout.tolist() == [len(p) for p in COEF_POSITIONS]
    assert modes is None, "the coupled form has no mode axis"
    worst = {}
    for p, xs in enumerate(COEF_POSITIONS):
        np.testing.assert_array_equal(d["/design/model.positions"][p][: len(xs)], xs)
        ref = pp.coupled_coefficients(M, xs, beam)
        refmap = {"lambda": ref["lambda_"], "omega": ref["omega"], "mass": ref["mass"],
                  "participation": ref["participation"], "damping": ref["damping"], "A": ref["A"],
                  "B": ref["B"], "gamma": ref["gamma"], "kappa": ref["kappa"],
                  "tip_factor": ref["tip_factor"]}
        for k, r in refmap.items():
            _cmp(k, d["/coefficients/" + k][p], r, worst)
    print(f"\n[coupled coefficients/{beam_name}] M={M}, points {COEF_POSITIONS}: max error " +
          ", ".join(f"{k} {v:.2e}" for k, v in worst.items()))


# ----------------------------------------------------------------------------------------
# 2. stationary covariance of the linear coupled system
# ----------------------------------------------------------------------------------------

# Kasdin (1995) SRK4 coefficients (thesis Table 3.2), used ONLY to bound the time-step bias of
# the simulated stationary covariance (discrete Lyapunov equation of the one-step map); the
# reference itself is the exact continuous-time covariance.
_KASDIN_A = np.array([[0, 0, 0, 0], [0.66667754298442, 0, 0, 0],
                      [0.63493935027993, 0.00342761715422, 0, 0],
                      [-2.32428921184321, 2.69723745129487, 0.29093673271592, 0]])
_KASDIN_B = np.array([0.25001351164789, 0.67428574806272, -0.00831795169360, 0.08401868181222])
_KASDIN_Q = np.array([3.99956364361748, 1.64524970733585, 1.59330355118722, 0.26330006501868])


def _srk_stationary_covariance(F, W, h):
    """Stationary covariance of x+ = x + sum b_i K_i, K_i = h F (x + sum_j a_ij K_j) + sqrt(q_i h) g z_i."""
    n = F.shape[0]
    g = np.sqrt(np.diag(W))[:, None]  # W diagonal here
    Kx, Kz = [], []
    for i in range(4):
        ax = np.eye(n) + sum(_KASDIN_A[i, j] * Kx[j] for j in range(i))
        Kx.append(h * F @ ax)
        kz = [h * F @ sum((_KASDIN_A[i, j] * Kz[j][s] for j in range(i)), np.zeros((n, 1)))
              for s in range(4)]
        kz[i] = kz[i] + math.sqrt(_KASDIN_Q[i] * h) * g
        Kz.append(kz)
    Phi = np.eye(n) + sum(_KASDIN_B[i] * Kx[i] for i in range(4))
    Psi = np.hstack([sum(_KASDIN_B[i] * Kz[i][s] for i in range(4)) for s in range(4)])
    return linalg.solve_discrete_lyapunov(Phi, Psi @ Psi.T)


STAT_CASES = {
    # name: (M, outrigger positions, dt, seed); R = 20000, S0 = 1e-3, omega_g = 2.5, zeta_g = 0.4
    # dt = 0.01: Kasdin's scheme biases the stationary variance by O(h^3) (the discrete
    # Lyapunov bound below: < 0.06 SE for every observable here; at dt = 0.02 the q3 bias is 0.4 SE)
    "M3": (3, [0.277, 0.9], 0.01, 4242),
    "M2": (2, [0.5, 0.75], 0.01, 4243),
}
STAT = dict(R=20000, S0=1.0e-3, wg=2.5, zg=0.4, every=500)


@pytest.mark.parametrize("case", list(STAT_CASES))
def test_coupled_stationary_covariance(run, case):
    M, xs, dt, seed = STAT_CASES[case]
    R, S0, wg, zg = (STAT[k] for k in ("R", "S0", "wg", "zg"))
    gamma = pp.BEAM["gamma"]
    co = pp.coupled_coefficients(M, xs)
    P, F = pp.coupled_stationary_covariance(co, gamma, S0, wg, zg)
    slow = -np.max(np.linalg.eigvals(F).real)  # slowest amplitude decay rate
    refs = [(co, P, F)]
    # the covariance transient decays as exp(-2 * slow * t); 12/(2 slow) leaves e^-12 = 6e-6
    duration = 50.0 * math.ceil((12.0 / (2.0 * slow)) / 50.0)
    nsteps = round(duration / dt)
    assert nsteps % STAT["every"] == 0
    job = pp.coupled_job(
        f"coupled_stationary_{case}", modes=M, positions=xs, seed=seed, realizations=R, dt=dt,
        duration=duration, output_every=STAT["every"], override=dict(kappa=0.0),
        excitation=dict(type="kanai_tajimi", units="dimensionless", S0=S0, omega_g=wg, zeta_g=zg,
                        envelope=dict(type="none")),
        output=dict(samples=R))  # every history, for the cross-moments
    t0 = time.time()
    out = run(job, f"coupled_stationary_{case}")
    print(f"\n[coupled stationary/{case}] M={M}, x/L={xs}, R={R}, dt={dt}, duration={duration} tau "
          f"(slowest amplitude decay {slow:.4f}), run time {time.time() - t0:.1f} s")
    obs = [f"q{n + 1}" for n in range(M)] + ["tip", "tip_dot"]
    d = _read(out, [f"/results/{o}/rms" for o in obs] + [f"/results/{o}/mean" for o in obs] +
              [f"/samples/{o}" for o in obs] +
              ["/results/n_valid", "/results/diverged", "/coefficients/kappa", "/time"])
    assert d["/time"][-1] == duration
    zs = []
    for p, (co, P, F) in enumerate(refs):
        assert d["/results/diverged"][p] == 0 and d["/results/n_valid"][p] == R
        assert d["/coefficients/kappa"][p] == 0.0
        # exact covariance at T from a zero initial state, and its distance from stationarity
        E = linalg.expm(F * duration)
        PT = P - E @ P @ E.T
        f = co["tip_factor"]
        sel = [np.eye(2 * M + 2)[n] for n in range(M)]
        sel += [np.r_[f, np.zeros(M + 2)], np.r_[np.zeros(M), f, 0.0, 0.0]]
        Wn = np.zeros_like(F)
        Wn[-1, -1] = 2 * math.pi * S0
        Pd = _srk_stationary_covariance(F, Wn, dt)
        for o, c in zip(obs, sel):
            var_s, var_T, var_d = c @ P @ c, c @ PT @ c, c @ Pd @ c
            z, se = pp.ms_z(d[f"/results/{o}/rms"][p, -1], var_T, R)
            trans, bias = (var_s - var_T) / se, (var_d - var_s) / se
            zm = d[f"/results/{o}/mean"][p, -1] / math.sqrt(var_T / R)
            print(f"  {o:7s}: mean square {d[f'/results/{o}/rms'][p, -1] ** 2:.6e} "
                  f"exact {var_s:.6e} z={float(z):+.2f}  (mean z={zm:+.2f}; transient {trans:.1e} SE, "
                  f"SRK dt-bias {bias:+.1e} SE)")
            # the reference is meaningful: transient and step-size bias far below the SE
            assert abs(trans) < 0.01 and abs(bias) < 0.1
            assert abs(z) < ZMAX, f"point {p} {o}: mean-square z = {float(z):.2f}"
            assert abs(zm) < ZMAX, f"point {p} {o}: mean z = {zm:.2f}"
            zs.append(float(z))
        # cross-moments from the histories of all R realizations at the last output time:
        # for zero-mean Gaussian (y_a, y_b), Var(y_a y_b) = S_aa S_bb + S_ab^2, so the mean of
        # y_a y_b over R realizations has SE sqrt((S_aa S_bb + S_ab^2) / R)
        Y = np.array([d[f"/samples/{o}"][p, :, -1] for o in obs])  # [obs][R]
        assert Y.shape == (len(obs), R)
        for a, o in enumerate(obs):  # /samples and /results describe the same realizations
            assert math.isclose(np.mean(Y[a] ** 2), d[f"/results/{o}/rms"][p, -1] ** 2, rel_tol=1e-12)
        S = np.array([[ca @ PT @ cb for cb in sel] for ca in sel])
        for a in range(len(obs)):
            for b in range(a + 1, len(obs)):
                if obs[a] == "tip" and obs[b] == "tip_dot":
                    continue  # E[tip tip_dot] = d/dtau E[tip^2]/2 = 0 exactly (stationary)
                est = float(np.mean(Y[a] * Y[b]))
                se = math.sqrt((S[a, a] * S[b, b] + S[a, b] ** 2) / R)
                z = (est - S[a, b]) / se
                z0 = est / math.sqrt(S[a, a] * S[b, b] / R)  # against "no cross-covariance"
                rho = S[a, b] / math.sqrt(S[a, a] * S[b, b])
                print(f"  E[{obs[a]} {obs[b]}]: {est:+.5e} exact {S[a, b]:+.5e} (rho {rho:+.3f}) "
                      f"z={z:+.2f}  [z vs 0: {z0:+.1f}]")
                assert abs(z) < ZMAX, f"E[{obs[a]} {obs[b]}]: z = {z:.2f}"
                if abs(rho) > 0.3:  # these cross-covariances are resolved: the test has power
                    assert abs(z0) > 10.0
                zs.append(z)
    assert len(zs) == len(refs) * ((M + 2) + (M + 2) * (M + 1) // 2 - 1)


# ----------------------------------------------------------------------------------------
# 3. coupled with one mode == single mode 1
# ----------------------------------------------------------------------------------------

@pytest.mark.parametrize("nonlinear", [False, True], ids=["linear", "nonlinear"])
def test_coupled_one_mode_equals_single_mode(run, nonlinear):
    R, dt, duration, every = 512, 0.05, 200.0, 20
    positions = [0.277, 0.9]
    S0 = 2.0e-6 if nonlinear else 1.0e-3
    exc = dict(type="kanai_tajimi", units="dimensionless", S0=S0, omega_g=2.5, zeta_g=0.4,
               envelope=dict(type="shinozuka_sato", beta1=0.02, beta2=0.1))
    common = dict(seed=777, realizations=R, dt=dt, duration=duration, output_every=every,
                  positions=positions, excitation=exc, output=dict(samples=4, per_realization=True))
    # the independent reference below is the thesis' strong-form projection (B, not -A)
    cp = pp.coupled_job("one_mode_coupled", modes=1, cubic="strong_form",
                        override=None if nonlinear else dict(kappa=0.0), **common)
    sm = pp.base_job("one_mode_single", mode=1, cubic="strong_form",
                     override=None if nonlinear else dict(beta=0.0),
                     **common)
    out_c = run(cp, "one_mode_coupled")
    out_s = run(sm, "one_mode_single")
    c = _read(out_c, ["/results/q1/rms", "/results/tip/rms", "/results/tip_dot/rms", "/results/q1/mean",
                      "/results/q1/peak", "/samples/q1", "/results/n_valid", "/coefficients/kappa",
                      "/coefficients/A", "/coefficients/B", "/coefficients/mass",
                      "/coefficients/damping", "/coefficients/participation", "/time"])
    s = _read(out_s, ["/results/theta/rms", "/results/tip/rms", "/results/theta_dot/rms",
                      "/results/theta/mean", "/results/theta/peak", "/samples/theta",
                      "/results/n_valid", "/coefficients/beta", "/coefficients/H", "/coefficients/V",
                      "/coefficients/tip_factor", "/time"])
    np.testing.assert_array_equal(c["/time"], s["/time"])
    assert c["/results/n_valid"][0] == R and s["/results/n_valid"][0] == R
    # coefficient correspondence
    beta_c = float(c["/coefficients/kappa"][0] * c["/coefficients/A"][0, 0, 0] *
                   c["/coefficients/B"][0, 0, 0] / c["/coefficients/mass"][0, 0])
    assert math.isclose(beta_c, float(s["/coefficients/beta"][0]), rel_tol=1e-13, abs_tol=0.0)
    assert math.isclose(float(c["/coefficients/damping"][0, 0, 0] / c["/coefficients/mass"][0, 0]),
                        float(s["/coefficients/H"][0]), rel_tol=1e-13)
    assert math.isclose(float(c["/coefficients/participation"][0, 0] / c["/coefficients/mass"][0, 0]),
                        float(s["/coefficients/V"][0]), rel_tol=1e-13)
    if nonlinear:
        ref = pp.coefficients(1, positions)
        assert math.isclose(beta_c, ref["beta_strong"], rel_tol=1e-9)
    tipf = abs(float(s["/coefficients/tip_factor"][0]))
    pairs = {  # coupled dataset, single-mode counterpart (rms at t > 0; rms[0] = 0 for both)
        "q1/rms": s["/results/theta/rms"][0, 1:],
        "tip/rms": s["/results/tip/rms"][0, 1:],
        "tip_dot/rms": tipf * s["/results/theta_dot/rms"][0, 1:],  # tip_dot = tip_factor theta'
        "q1/peak": s["/results/theta/peak"][0],
    }
    worst = {}
    for a, yb in pairs.items():
        ya = c["/results/" + a][0, 1:] if a.endswith("rms") else c["/results/" + a][0]
        assert ya.shape == yb.shape
        rel = float(np.max(np.abs(ya - yb) / np.abs(yb)))
        worst[a] = rel
        assert rel < 1e-12, f"coupled /results/{a} vs single mode: max relative difference {rel:.3e}"
    scale = np.max(np.abs(s["/samples/theta"]))
    sd = float(np.max(np.abs(c["/samples/q1"] - s["/samples/theta"])) / scale)
    md = float(np.max(np.abs(c["/results/q1/mean"] - s["/results/theta/mean"])) /
               np.max(s["/results/theta/rms"]))
    assert sd < 1e-12 and md < 1e-12
    print(f"\n[coupled M=1 vs single mode 1, {'nonlinear' if nonlinear else 'linear'}] beta={beta_c:.6g} "
          f"S0={S0}: max rel. differences " + ", ".join(f"{k} {v:.2e}" for k, v in worst.items()) +
          f", samples {sd:.2e}, mean {md:.2e}; peak rms theta {np.max(s['/results/theta/rms']):.4e}")
    if nonlinear:
        # the nonlinearity matters at this level: the kappa = 0 run differs by far more
        lin = pp.coupled_job("one_mode_coupled_lin", modes=1, cubic="strong_form",
                             override=dict(kappa=0.0), **common)
        out_l = run(lin, "one_mode_coupled_lin")
        rl = _read(out_l, ["/results/q1/rms"])["/results/q1/rms"][0, 1:]
        eff = float(np.max(np.abs(rl - c["/results/q1/rms"][0, 1:]) / rl))
        print(f"  kappa = 0 changes q1 rms by up to {eff:.2%}")
        assert eff > 1e-3


# ----------------------------------------------------------------------------------------
# 4. energy of the undamped uncoupled free vibration (rk4)
# ----------------------------------------------------------------------------------------

def _rk4_R(x):
    """Classical RK4 amplification of y' = i w y at x = w h: R(ix) = 1 + ix + (ix)^2/2 + ..."""
    z = 1j * x
    return 1 + z + z ** 2 / 2 + z ** 3 / 6 + z ** 4 / 24


ENERGY = dict(theta0=[0.01, 0.004], vel0=[0.0, 0.02], dts=(0.02, 0.01), duration=50.0)


def test_coupled_energy(run):
    """kappa = 0, gamma = 0, C_d = 0 (h = 0 exactly): the modes are uncoupled oscillators
    theta_n'' + r_n^2 theta_n = 0 and E = sum_n M_n (theta_n'^2/2 + r_n^2 theta_n^2/2) is
    conserved.

    Velocities: /samples holds q_n, tip and tip_dot = sum_n tip_factor_n theta_n' only.  The
    modes are uncoupled (h = 0, kappa = 0: the coupling terms add exact zeros), so a run started
    with only mode n displaced/moving has tip_dot = tip_factor_n theta_n' exactly.  We run
    "mode 1 only", "mode 2 only" and "both", check that the "both" run is their superposition
    (q_n equal to rounding, tip_dot the sum) and take theta_n' = tip_dot / tip_factor_n from the
    single-mode-initialised runs.

    Expected energy error: in scaled coordinates (r theta, theta') the RK4 one-step map of an
    oscillator is |R(i r h)| times a rotation (a polynomial in a skew matrix), so E_n(t_k) =
    E_n(0) |R(i r_n h)|^(2k) exactly, |R(ix)|^2 = 1 - x^6/72 + x^8/576: the drift is O(h^5) over a
    fixed T, ratio ~32 on halving dt.  Checked: measured drift = predicted to 1e-4 relative
    (rounding, ~N eps ~ 1e-12 of E, is far below the predicted drift ~1e-6..1e-4 of E), and the
    ratio in [20, 45] as in test_energy_conservation.  Trajectories: against solve_ivp DOP853
    (rtol 1e-12) and the closed-form solution; RK4 phase error ~ T r^5 h^4 / 120, ratio ~16 ->
    required in [10, 25]."""
    M = 2
    th0, v0 = ENERGY["theta0"], ENERGY["vel0"]
    T = ENERGY["duration"]
    co = pp.coupled_coefficients(M, [0.9], beam=dict(C_d=0.0, gamma=0.0))
    assert np.all(co["damping"] == 0.0)
    rt, Mn, tf = co["rate"], co["mass"], co["tip_factor"]
    res = []
    for dt in ENERGY["dts"]:
        runs = {}
        for label, mask in (("m1", [1, 0]), ("m2", [0, 1]), ("both", [1, 1])):
            init = [th0[n] * mask[n] for n in range(M)] + [v0[n] * mask[n] for n in range(M)]
            job = pp.coupled_job(f"energy_{label}", modes=M, positions=[0.9], beam=dict(C_d=0.0, gamma=0.0),
                                 seed=1, realizations=1, dt=dt, duration=T, output_every=1,
                                 integrator="rk4", override=dict(kappa=0.0, gamma=0.0), initial=init,
                                 excitation=dict(type="none", units="dimensionless"),
                                 output=dict(samples=1))
            out = run(job, f"energy_{label}_{dt:g}")
            runs[label] = _read(out, ["/time", "/samples/q1", "/samples/q2", "/samples/tip_dot",
                                      "/samples/tip", "/coefficients/damping", "/coefficients/gamma",
                                      "/coefficients/kappa"])
        t = runs["both"]["/time"]
        assert len(t) == round(T / dt) + 1
        b = runs["both"]
        assert np.all(b["/coefficients/damping"] == 0.0) and b["/coefficients/gamma"][0] == 0.0
        q = np.array([b["/samples/q1"][0, 0], b["/samples/q2"][0, 0]])
        assert q[0, 0] == th0[0] and q[1, 0] == th0[1]
        # superposition / decoupling
        np.testing.assert_allclose(q[0], runs["m1"]["/samples/q1"][0, 0], rtol=0, atol=1e-15 * max(th0))
        np.testing.assert_allclose(q[1], runs["m2"]["/samples/q2"][0, 0], rtol=0, atol=1e-15 * max(th0))
        assert np.all(runs["m1"]["/samples/q2"] == 0.0) and np.all(runs["m2"]["/samples/q1"] == 0.0)
        td = b["/samples/tip_dot"][0, 0]
        v = np.array([runs["m1"]["/samples/tip_dot"][0, 0] / tf[0], runs["m2"]["/samples/tip_dot"][0, 0] / tf[1]])
        np.testing.assert_allclose(td, tf @ v, rtol=0, atol=1e-13 * np.max(np.abs(td)))
        np.testing.assert_allclose(b["/samples/tip"][0, 0], tf @ q, rtol=0,
                                   atol=1e-13 * np.max(np.abs(b["/samples/tip"])))
        assert np.allclose(v[:, 0], v0, rtol=1e-14, atol=1e-17)
        En = Mn[:, None] * (0.5 * v ** 2 + 0.5 * (rt[:, None] * q) ** 2)
        E0n = Mn * (0.5 * np.array(v0) ** 2 + 0.5 * (rt * np.array(th0)) ** 2)
        E, E0 = En.sum(0), E0n.sum()
        k = np.arange(len(t))
        Epred = (E0n[:, None] * np.abs(_rk4_R(rt[:, None] * dt)) ** (2 * k)).sum(0)
        drift = np.max(np.abs(E - E0)) / E0
        pred_drift = np.max(np.abs(Epred - E0)) / E0
        dev = np.max(np.abs(E - Epred)) / E0
        # trajectories: closed form and solve_ivp
        exact = np.array(th0)[:, None] * np.cos(rt[:, None] * t) + \
            (np.array(v0) / rt)[:, None] * np.sin(rt[:, None] * t)
        F = pp.coupled_drift_matrix(co, 0.0)
        ref = integrate.solve_ivp(lambda s, y: F @ y, (0.0, t[-1]), np.r_[th0, v0], method="DOP853",
                                  t_eval=t, rtol=1e-12, atol=1e-18).y
        assert np.max(np.abs(ref[:M] - exact)) < 1e-9 * max(th0)
        terr = np.max(np.abs(q - exact)) / max(th0)
        terr_ivp = np.max(np.abs(q - ref[:M])) / max(th0)
        verr = np.max(np.abs(v - ref[M:])) / max(v0)
        res.append((dt, drift, pred_drift, dev, terr, terr_ivp, verr))
        print(f"\n[coupled energy] M={M} dt={dt}: max|E-E0|/E0 = {drift:.4e} (RK4 prediction "
              f"{pred_drift:.4e}, |E-E_pred|/E0 <= {dev:.2e}); max|q-exact|/theta0 = {terr:.3e} "
              f"(vs DOP853 {terr_ivp:.3e}); velocities {verr:.3e}")
        assert drift < 1e-3
        assert dev < 1e-4 * pred_drift + 1e-13, "energy drift differs from the classical-RK4 prediction"
    (_, e1, p1, _, x1, _, _), (_, e2, p2, _, x2, _, _) = res
    print(f"  energy-drift ratio on halving dt {e1 / e2:.2f} (predicted {p1 / p2:.2f}); "
          f"trajectory-error ratio {x1 / x2:.2f}")
    assert 20.0 <= e1 / e2 <= 45.0
    assert 10.0 <= x1 / x2 <= 25.0


# ----------------------------------------------------------------------------------------
# 5. free decay with the outrigger damping matrix, and nonlinear coupled free vibration
# ----------------------------------------------------------------------------------------

DECAY_CASES = {
    # name: (M, positions, beam changes, gamma override, kappa override, dt, duration)
    "Cd_only_M3": (3, [0.277, 0.9], dict(C_d=20000.0), 0.0, 0.0, 0.0005, 30.0),
    "Cd_gamma_M2": (2, [0.5, 0.75, 1.0], dict(C_d=8000.0), 0.02, 0.0, 0.002, 60.0),
    "nonlinear_M3": (3, [0.277, 0.9], dict(), None, None, 0.0005, 30.0),
}
DECAY_TOL = 1e-6


@pytest.mark.parametrize("case", list(DECAY_CASES))
def test_coupled_damping_free_decay(run, case):
    """Free decay from an initial displacement/velocity (excitation none, rk4) against an
    independent solve_ivp (DOP853, rtol 1e-12) of the coupled ODE built from the independent
    coefficients; max |q_n - ref_n| and the tip / tip_dot errors relative to the initial
    amplitude must be < 1e-6.  (RK4 global error ~ T r_M^5 h^4 / 120 times the amplitude of mode
    M while it lives: < 1e-8 at these steps.)  With gamma = 0 the energy
    E = sum M_n (theta_n'^2 + r_n^2 theta_n^2)/2 of the reference decays exactly as
    dE/dtau = -theta'^T h theta' (checked on the reference)."""
    M, xs, bch, g_ov, k_ov, dt, T = DECAY_CASES[case]
    beam = dict(pp.BEAM)
    beam.update(bch)
    co = pp.coupled_coefficients(M, xs, beam)
    gamma = beam["gamma"] if g_ov is None else g_ov
    kappa = co["kappa"] if k_ov is None else k_ov
    th0 = [0.01, -0.004, 0.002][:M]
    v0 = [0.0, 0.01, -0.02][:M]
    override = {}
    if g_ov is not None:
        override["gamma"] = g_ov
    if k_ov is not None:
        override["kappa"] = k_ov
    job = pp.coupled_job(f"decay_{case}", modes=M, positions=xs, beam=bch, seed=3, realizations=1,
                         dt=dt, duration=T, output_every=1, integrator="rk4",
                         override=override or None, initial=th0 + v0,
                         excitation=dict(type="none", units="dimensionless"), output=dict(samples=1))
    out = run(job, f"decay_{case}")
    names = [f"/samples/q{n + 1}" for n in range(M)] + ["/samples/tip", "/samples/tip_dot", "/time",
                                                         "/coefficients/gamma", "/coefficients/kappa"]
    d = _read(out, names)
    assert math.isclose(float(d["/coefficients/gamma"][0]), gamma, rel_tol=1e-15)
    assert math.isclose(float(d["/coefficients/kappa"][0]), kappa, rel_tol=1e-9)
    t = d["/time"]
    rt, Mn, A, B = co["rate"], co["mass"], co["A"], co["B"]
    C = gamma * np.diag(rt) + co["damping"] / Mn[:, None]

    def rhs(s, y):
        th, v = y[:M], y[M:]
        # model.cubic = "energy" (the default): the gradient of kappa (theta^T A theta)^2 / 4
        acc = -C @ v - rt ** 2 * th - (kappa / Mn) * (th @ A @ th) * (A @ th)
        return np.r_[v, acc]

    ref = integrate.solve_ivp(rhs, (0.0, t[-1]), np.r_[th0, v0], method="DOP853", t_eval=t,
                              rtol=1e-12, atol=1e-18, dense_output=True)
    assert ref.success
    y = ref.y
    amp = max(abs(x) for x in th0)
    f = co["tip_factor"]
    errs = {f"q{n + 1}": np.max(np.abs(d[f"/samples/q{n + 1}"][0, 0] - y[n])) / amp for n in range(M)}
    errs["tip"] = np.max(np.abs(d["/samples/tip"][0, 0] - f @ y[:M])) / (amp * np.max(np.abs(f)))
    errs["tip_dot"] = np.max(np.abs(d["/samples/tip_dot"][0, 0] - f @ y[M:])) / \
        (max(abs(x) for x in v0 + [amp]) * np.max(np.abs(f)))
    # how much the dynamics actually move: decay of the response, effect of the coupling terms
    E = 0.5 * np.sum(Mn[:, None] * (y[M:] ** 2 + (rt[:, None] * y[:M]) ** 2), axis=0)
    yd = integrate.solve_ivp(lambda s, z: np.r_[z[M:], -np.diag(np.diag(C)) @ z[M:] - rt ** 2 * z[:M]],
                             (0.0, t[-1]), np.r_[th0, v0], method="DOP853", t_eval=t, rtol=1e-12,
                             atol=1e-18).y
    coupling_effect = np.max(np.abs(yd[:M] - y[:M])) / amp
    print(f"\n[coupled free decay/{case}] M={M} x/L={xs} gamma={gamma} kappa={kappa:.4g} dt={dt}: "
          f"E(T)/E(0) = {E[-1] / E[0]:.4e}; effect of off-diagonal/nonlinear terms {coupling_effect:.2e}; "
          "max error / amplitude " + ", ".join(f"{k} {v:.2e}" for k, v in errs.items()))
    assert coupling_effect > 1e3 * DECAY_TOL, "test would not see the coupling terms"
    if gamma == 0.0 and kappa == 0.0:
        # reference energy balance: E(T) - E(0) = -int theta'^T h theta' dtau
        tt = np.linspace(0, t[-1], 200001)
        vv = ref.sol(tt)[M:]
        diss = integrate.trapezoid(np.einsum("it,ij,jt->t", vv, co["damping"], vv), tt)
        assert math.isclose(E[-1] - E[0], -diss, rel_tol=1e-6)
    for k, e in errs.items():
        assert e < DECAY_TOL, f"{case}: {k} differs from the independent solution by {e:.3e} (x amplitude)"
