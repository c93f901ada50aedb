"""Shared helpers for the physics tests of pagoda.

Everything here is an *independent* computation of what the engine should produce:
job-file writing, running the binary, and the exact (SciPy) models:

* clamped-free Euler-Bernoulli mode shapes and the coefficients of Eq. 3.9 as
  implemented (gamma, H, beta, V, omega_n, tip_factor);
* the linear 4-state system (theta, theta', x_f, v_f) driven by the Kanai-Tajimi
  filter, in dimensionless time tau or in SI time t, with its stationary covariance
  (algebraic Lyapunov equation) and its non-stationary covariance under the
  Shinozuka-Sato envelope (differential Lyapunov equation).

Nothing in this module reads files outside the repository.
"""

import math
import os
import subprocess
from pathlib import Path

import h5py
import numpy as np
from scipy import integrate, linalg, optimize

REPO = Path(__file__).resolve().parents[2]
DEFAULT_BIN = REPO / "build" / "pagoda"

# Beam data of thesis Table 3.1 (E as the engine reads it, 12 MPa) plus the damper data the
# engine uses by default.  The tests always write them explicitly into the job.
BEAM = dict(L=20.78, m=760.0, E=12.0e6, I=0.667, S=2.9, C_d=5000.0, r=2.0, gamma=0.009)


# --------------------------------------------------------------------------------------
# binary / job files / running
# --------------------------------------------------------------------------------------

def pagoda_bin():
    return Path(os.environ.get("PAGODA_BIN", str(DEFAULT_BIN)))


def binary_missing_reason():
    b = pagoda_bin()
    if not b.exists():
        return f"pagoda binary not found at {b} (set PAGODA_BIN or build into build/pagoda)"
    if not os.access(b, os.X_OK):
        return f"pagoda binary at {b} is not executable"
    return None


def _fmt_scalar(v):
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, (int, np.integer)):
        return str(int(v))
    if isinstance(v, (float, np.floating)):
        v = float(v)
        if not math.isfinite(v):
            raise ValueError("non-finite value in job")
        s = repr(v)  # shortest round-tripping representation
        if "." not in s and "e" not in s and "E" not in s:
            s += ".0"
        return s
    if isinstance(v, str):
        return '"' + v.replace("\\", "\\\\").replace('"', '\\"') + '"'
    raise TypeError(f"cannot write {type(v)} to a job file")


def _fmt_value(v, indent):
    if isinstance(v, dict):
        pad = "  " * (indent + 1)
        inner = "".join(f"{pad}{k} = {_fmt_value(x, indent + 1)};\n" for k, x in v.items())
        return "{\n" + inner + "  " * indent + "}"
    if isinstance(v, (list, tuple, np.ndarray)):
        v = list(v)
        if v and isinstance(v[0], (list, tuple, np.ndarray)):
            # libconfig list of arrays: ( [..], [..] )
            return "( " + ", ".join(_fmt_value(x, indent) for x in v) + " )"
        return "[ " + ", ".join(_fmt_scalar(x) for x in v) + " ]"
    return _fmt_scalar(v)


def job_text(job):
    """Serialise a nested dict {group: {key: value}} in libconfig syntax."""
    out = []
    for group, settings in job.items():
        out.append(f"{group} = {_fmt_value(settings, 0)};\n")
    return "".join(out)


def base_job(name, *, seed=20240611, realizations=1, dt=0.05, duration=1.0,
             integrator="kasdin_srk4", output_every=1, beam=None, mode=1,
             positions=(0.9,), override=None, initial=None,
             excitation=None, sweep=None, output=None, block=None, cubic=None):
    b = dict(BEAM)
    if beam:
        b.update(beam)
    model = dict(form="single_mode", modes=5)
    sweep = dict(sweep) if sweep else {}
    if "mode" not in sweep and mode is not None:
        model["mode"] = mode
    if "position" not in sweep and "positions" not in sweep and positions is not None:
        model["positions"] = [float(x) for x in positions]
    model.update(L=b["L"], m=b["m"], E=b["E"], I=b["I"], S=b["S"], gamma=b["gamma"],
                 C_d=b["C_d"], r=b["r"])
    if initial is not None:
        model["initial"] = [float(x) for x in initial]
    if cubic is not None:
        model["cubic"] = cubic
    if override:
        model["override"] = {k: float(v) for k, v in override.items()}
    jobg = dict(name=name, model="eb_outrigger", seed=seed, realizations=realizations,
                dt=float(dt), duration=float(duration), output_every=output_every,
                integrator=integrator)
    if block is not None:
        jobg["block"] = block
    if excitation is None:
        excitation = dict(type="none")
    out = dict(per_realization=False, samples=0)
    if output:
        out.update(output)
    job = dict(job=jobg, model=model, excitation=excitation)
    job["sweep"] = sweep
    job["output"] = out
    return job


def run_job(tmp_path, job, name="job", timeout=600):
    """Write JOB.cfg into tmp_path, run `pagoda run JOB.cfg -o OUT.h5 --quiet`, return OUT.h5."""
    reason = binary_missing_reason()
    if reason:
        import pytest
        pytest.skip(reason)
    tmp_path = Path(tmp_path)
    cfg = tmp_path / f"{name}.cfg"
    out = tmp_path / f"{name}.h5"
    cfg.write_text(job_text(job))
    env = dict(os.environ)
    env["OMP_NUM_THREADS"] = "2"
    proc = subprocess.run([str(pagoda_bin()), "run", str(cfg), "-o", str(out), "--quiet"],
                          env=env, capture_output=True, text=True, timeout=timeout)
    if proc.returncode != 0:
        raise AssertionError(
            f"pagoda run failed (exit {proc.returncode})\n--- job ---\n{cfg.read_text()}"
            f"--- stdout ---\n{proc.stdout}\n--- stderr ---\n{proc.stderr}")
    assert out.exists(), f"pagoda exited 0 but {out} does not exist"
    return out


# --------------------------------------------------------------------------------------
# clamped-free beam modes and the coefficients of Eq. 3.9 (as implemented)
# --------------------------------------------------------------------------------------


# The groups of a result file that must be the same bit for bit between runs that differ
# only in how the work was done (decomposition, vector path, stepper).
RESULT_GROUPS = ("results", "samples", "design", "coefficients", "time")


def result_datasets(file, groups=RESULT_GROUPS):
    """{name: array} of every dataset under the given groups of a result file."""
    found = {}
    with h5py.File(file, "r") as f:
        for g in groups:
            if g not in f:
                continue
            if isinstance(f[g], h5py.Dataset):
                found[g] = np.asarray(f[g][()])
            else:
                f[g].visititems(lambda n, o, g=g: found.__setitem__(f"{g}/{n}", np.asarray(o[()]))
                                if isinstance(o, h5py.Dataset) else None)
    return found


def beam_lambda(n):
    """n-th root of cos(l) cosh(l) = -1, via brentq on cos(l) + 1/cosh(l) (same roots)."""
    g = lambda l: math.cos(l) + 1.0 / math.cosh(l)
    c = (n - 0.5) * math.pi
    return optimize.brentq(g, c - 0.5, c + 0.5, xtol=1e-15, rtol=4 * np.finfo(float).eps,
                           maxiter=200)


class Mode:
    """X(xi) = -s [cos(l xi) - cosh(l xi)] + [sin(l xi) - sinh(l xi)],
    s = (sin l + sinh l)/(cos l + cosh l), evaluated without the cosh/sinh cancellation:
    s cosh y - sinh y = (s-1) cosh y + exp(-y), with
    s - 1 = (sin l - cos l - exp(-l)) / (cos l + cosh l)."""

    def __init__(self, n):
        self.n = n
        l = self.lam = beam_lambda(n)
        den = math.cos(l) + math.cosh(l)
        self.s = (math.sin(l) + math.sinh(l)) / den
        self.sm1 = (math.sin(l) - math.cos(l) - math.exp(-l)) / den

    def X(self, xi):
        y = self.lam * xi
        return self.sm1 * math.cosh(y) + math.exp(-y) + math.sin(y) - self.s * math.cos(y)

    def dX(self, xi):
        y = self.lam * xi
        return self.lam * (self.s * math.sin(y) + math.cos(y) + self.sm1 * math.sinh(y) - math.exp(-y))

    def d2X(self, xi):
        y = self.lam * xi
        return self.lam ** 2 * (self.s * math.cos(y) - math.sin(y) + self.sm1 * math.cosh(y) + math.exp(-y))


def _quad01(f):
    val, err = integrate.quad(f, 0.0, 1.0, epsabs=0.0, epsrel=1e-13, limit=400)
    return val


def mode_integrals(n):
    md = Mode(n)
    M = _quad01(lambda x: md.X(x) ** 2)
    A = _quad01(lambda x: md.dX(x) ** 2)
    B = _quad01(lambda x: md.X(x) * md.d2X(x))
    P = _quad01(md.X)
    return md, dict(M=M, A=A, B=B, P=P)


def coefficients(n, positions, beam=None):
    """Coefficients of the implemented Eq. 3.9 for mode n and outriggers at `positions`."""
    b = dict(BEAM)
    if beam:
        b.update(beam)
    md, I_ = mode_integrals(n)
    lam = md.lam
    L, m, E, I, S, Cd, r = b["L"], b["m"], b["E"], b["I"], b["S"], b["C_d"], b["r"]
    sumdx2 = sum(md.dX(x) ** 2 for x in positions)
    H = 2.0 * Cd * r ** 2 * sumdx2 / (L * I_["M"] * lam ** 2 * math.sqrt(m * E * I))
    kappa = S * L ** 2 / (2.0 * I * lam ** 4)
    # model.cubic = "energy" (the default): beta = -kappa A_nn^2 / M_n; "strong_form" (the
    # thesis' projection): +kappa A_nn B_nn / M_n (docs/models.md 3.4)
    beta = -kappa * I_["A"] ** 2 / I_["M"]
    beta_strong = kappa * I_["A"] * I_["B"] / I_["M"]
    V = I_["P"] / I_["M"]
    omega = lam ** 2 * math.sqrt(E * I / (m * L ** 4))
    return dict(lambda_=lam, omega=omega, gamma=b["gamma"], H=H, beta=beta, beta_strong=beta_strong,
                V=V, tip_factor=L * md.X(1.0), **I_)


# --------------------------------------------------------------------------------------
# linear 4-state model, state z = (theta, theta_dot, x_f, v_f)
# --------------------------------------------------------------------------------------

def drift_matrix(c, V, e, wg, zg, wn=1.0, Lfac=1.0):
    """dz/dt = F z + G n.  Dimensionless (wn = 1, Lfac = 1):
         theta'' = -c theta' - theta - V e (2 zg wg v_f + wg^2 x_f)
       SI (time t, wn = omega_n, Lfac = L):
         theta.. = -c wn theta. - wn^2 theta - (V/L) e (2 zg wg v_f + wg^2 x_f)
       filter: x_f' = v_f, v_f' = -2 zg wg v_f - wg^2 x_f - n."""
    k = V * e / Lfac
    return np.array([
        [0.0, 1.0, 0.0, 0.0],
        [-wn ** 2, -c * wn, -k * wg ** 2, -k * 2.0 * zg * wg],
        [0.0, 0.0, 0.0, 1.0],
        [0.0, 0.0, -wg ** 2, -2.0 * zg * wg],
    ])


def noise_matrix(S0):
    """G Q G^T with G = (0, 0, 0, -1)^T and <n(t) n(t')> = 2 pi S0 delta(t - t')."""
    W = np.zeros((4, 4))
    W[3, 3] = 2.0 * math.pi * S0
    return W


def stationary_covariance(c, V, S0, wg, zg, wn=1.0, Lfac=1.0):
    F = drift_matrix(c, V, 1.0, wg, zg, wn, Lfac)
    P = linalg.solve_continuous_lyapunov(F, -noise_matrix(S0))
    # residual check of the Lyapunov solve itself
    res = F @ P + P @ F.T + noise_matrix(S0)
    assert np.max(np.abs(res)) < 1e-10 * max(1.0, np.max(np.abs(noise_matrix(S0))))
    return P


def envelope_e0(b1, b2):
    tp = math.log(b2 / b1) / (b2 - b1)
    return 1.0 / (math.exp(-b1 * tp) - math.exp(-b2 * tp)), tp


def envelope(t, b1, b2):
    e0, _ = envelope_e0(b1, b2)
    return e0 * (np.exp(-b1 * np.asarray(t)) - np.exp(-b2 * np.asarray(t)))


def covariance_history(times, c, V, S0, wg, zg, b1=None, b2=None, wn=1.0, Lfac=1.0):
    """Solve dP/dt = F(t) P + P F(t)^T + G Q G^T, P(0) = 0, at `times` (rtol 1e-10)."""
    W = noise_matrix(S0)
    if b1 is None:
        efun = lambda t: 1.0
    else:
        efun = lambda t: float(envelope(t, b1, b2))

    def rhs(t, p):
        P = p.reshape(4, 4)
        F = drift_matrix(c, V, efun(t), wg, zg, wn, Lfac)
        return (F @ P + P @ F.T + W).ravel()

    times = np.asarray(times, dtype=float)
    sol = integrate.solve_ivp(rhs, (0.0, float(times[-1])), np.zeros(16), method="DOP853",
                              t_eval=times, rtol=1e-10, atol=1e-16 * max(1.0, 2 * math.pi * S0),
                              dense_output=True)
    assert sol.success, sol.message
    return sol.y.T.reshape(-1, 4, 4), sol


def ms_z(est_rms, exact_var, R):
    """z-score of an ensemble mean square.  For R i.i.d. zero-mean Gaussian y with variance
    s2, E[y^4] = 3 s2^2, so Var(y^2) = 2 s2^2 and the mean of y^2 over R realizations has
    standard error sqrt(2) s2 / sqrt(R)."""
    est = np.asarray(est_rms, dtype=float) ** 2
    se = math.sqrt(2.0) * np.asarray(exact_var, dtype=float) / math.sqrt(R)
    return (est - exact_var) / se, se


# --------------------------------------------------------------------------------------
# coupled (Galerkin, M retained modes) form, time tau = omega_1 t, theta_n = q_n / L
# --------------------------------------------------------------------------------------
#
#   theta_n'' + gamma r_n theta_n' + sum_k h_nk theta_k' / M_n + r_n^2 theta_n
#       - (kappa / M_n) (theta^T A theta) (B theta)_n = -(P_n / M_n) e(tau) a(tau),
#   r_n = (lambda_n / lambda_1)^2,
#   h_nk = 2 C_d r^2 sum_i X_n'(xi_i) X_k'(xi_i) / (L lambda_1^2 sqrt(m E I)),
#   kappa = S L^2 / (2 I lambda_1^4),
#   M_n = int X_n^2, P_n = int X_n, A_nk = int X_n' X_k', B_nk = int X_n X_k''.

def _quad01_abs(f, epsabs=1e-12):
    """quad on [0, 1] with an absolute floor, for integrals that may be (close to) zero
    (integrands up to ~lambda_5^2 ~ 200 in size; agrees with 30-digit mpmath to ~1e-15)."""
    val, err = integrate.quad(f, 0.0, 1.0, epsabs=epsabs, epsrel=1e-12, limit=400)
    return val


def coupled_coefficients(M, positions, beam=None):
    """Independent coefficients of the coupled form with modes 1..M (quad on [0, 1])."""
    b = dict(BEAM)
    if beam:
        b.update(beam)
    L, m, E, I, S, Cd, r = b["L"], b["m"], b["E"], b["I"], b["S"], b["C_d"], b["r"]
    mds = [Mode(n) for n in range(1, M + 1)]
    lam = np.array([md.lam for md in mds])
    mass = np.array([_quad01(lambda x, md=md: md.X(x) ** 2) for md in mds])
    part = np.array([_quad01(md.X) for md in mds])
    A = np.empty((M, M))
    B = np.empty((M, M))
    for n, mn in enumerate(mds):
        for k, mk in enumerate(mds):
            A[n, k] = _quad01_abs(lambda x: mn.dX(x) * mk.dX(x))
            B[n, k] = _quad01_abs(lambda x: mn.X(x) * mk.d2X(x))
    dX = np.array([[md.dX(x) for x in positions] for md in mds])  # [M][N]
    h = 2.0 * Cd * r ** 2 * (dX @ dX.T) / (L * lam[0] ** 2 * math.sqrt(m * E * I))
    kappa = S * L ** 2 / (2.0 * I * lam[0] ** 4)
    omega = lam ** 2 * math.sqrt(E * I / (m * L ** 4))
    tip = np.array([L * md.X(1.0) for md in mds])
    return dict(M=M, lambda_=lam, omega=omega, mass=mass, participation=part, A=A, B=B,
                damping=h, kappa=kappa, gamma=b["gamma"], tip_factor=tip,
                rate=(lam / lam[0]) ** 2, modes=mds)


def coupled_drift_matrix(co, gamma, wg=None, zg=None, e=1.0):
    """Linear (kappa = 0) coupled system in tau.  State z = (theta_1..M, theta_1..M', x_f, v_f)
    with the Kanai-Tajimi filter (omitted when wg is None):
        theta'' = -(gamma diag(r) + diag(1/M_n) h) theta' - diag(r^2) theta
                  - (P/M) e (wg^2 x_f + 2 zg wg v_f)
        x_f' = v_f,  v_f' = -2 zg wg v_f - wg^2 x_f - n(tau)."""
    M = co["M"]
    rt = co["rate"]
    C = gamma * np.diag(rt) + co["damping"] / co["mass"][:, None]
    K = np.diag(rt ** 2)
    nf = 0 if wg is None else 2
    F = np.zeros((2 * M + nf, 2 * M + nf))
    F[:M, M:2 * M] = np.eye(M)
    F[M:2 * M, :M] = -K
    F[M:2 * M, M:2 * M] = -C
    if nf:
        V = co["participation"] / co["mass"]
        F[M:2 * M, 2 * M] = -V * e * wg ** 2
        F[M:2 * M, 2 * M + 1] = -V * e * 2.0 * zg * wg
        F[2 * M, 2 * M + 1] = 1.0
        F[2 * M + 1, 2 * M] = -wg ** 2
        F[2 * M + 1, 2 * M + 1] = -2.0 * zg * wg
    return F


def coupled_stationary_covariance(co, gamma, S0, wg, zg):
    """Stationary covariance of the (2M+2)-state linear coupled system, noise intensity
    2 pi S0 on the filter velocity: F P + P F^T + W = 0."""
    F = coupled_drift_matrix(co, gamma, wg, zg)
    n = F.shape[0]
    W = np.zeros((n, n))
    W[n - 1, n - 1] = 2.0 * math.pi * S0
    P = linalg.solve_continuous_lyapunov(F, -W)
    res = F @ P + P @ F.T + W
    assert np.max(np.abs(res)) < 1e-10 * W[n - 1, n - 1]
    return P, F


def coupled_job(name, *, modes, positions, override=None, **kw):
    """base_job with model.form = "coupled", model.modes = modes (no model.mode)."""
    job = base_job(name, mode=None, positions=positions, override=override, **kw)
    job["model"]["form"] = "coupled"
    job["model"]["modes"] = int(modes)
    return job


def design_axes(f, n_points):
    """(modes, positions [P][Nmax] NaN-padded, outrigger counts) of an open result file.

    /design holds one dataset per swept setting (schema 2); a setting that was not swept
    is absent, and comes back as None here."""
    design = f["/design"]
    modes = design["model.mode"][...] if "model.mode" in design else None
    pos = design["model.positions"][...] if "model.positions" in design else None
    nout = None if pos is None else np.count_nonzero(np.isfinite(pos), axis=1)
    assert modes is None or modes.shape == (n_points,)
    return modes, pos, nout


# --------------------------------------------------------------------------------------
# exact discretisation of a linear SDE dz = F z dt + dW, <dW dW^T> = W dt (van Loan 1978)
# --------------------------------------------------------------------------------------

def exact_transition(F, W, h):
    """(Phi, Qd) of the exact one-step Gaussian transition z_{k+1} = Phi z_k + w_k,
    w_k ~ N(0, Qd), Phi = expm(F h), Qd = int_0^h expm(F s) W expm(F s)^T ds.
    Van Loan: expm([[-F, W], [0, F^T]] h) = [[., Phi^{-1} Qd], [0, Phi^T]]."""
    F = np.asarray(F, dtype=float)
    n = F.shape[0]
    C = np.zeros((2 * n, 2 * n))
    C[:n, :n] = -F
    C[:n, n:] = W
    C[n:, n:] = F.T
    E = linalg.expm(C * h)
    Phi = E[n:, n:].T
    Qd = Phi @ E[:n, n:]
    Qd = 0.5 * (Qd + Qd.T)
    # the Van Loan block against the direct expm of F h
    assert np.allclose(Phi, linalg.expm(F * h), rtol=1e-12, atol=1e-14)
    return Phi, Qd


def linear_peaks(F, W, h, n_steps, R, rng, index=0, z0=None, chunk=2000):
    """Monte Carlo of the linear SDE by its exact transition on the grid t_k = k h,
    k = 0..n_steps, from z0 (default rest).  Returns max_k |z_index(t_k)| per realization
    (t = 0 included), shape [R].  Noise from the numpy Generator `rng`."""
    Phi, Qd = exact_transition(F, W, h)
    Lc = np.linalg.cholesky(Qd)
    n = F.shape[0]
    peaks = np.empty(R)
    for r0 in range(0, R, chunk):
        m = min(chunk, R - r0)
        z = np.zeros((m, n)) if z0 is None else np.tile(np.asarray(z0, dtype=float), (m, 1))
        pk = np.abs(z[:, index]).copy()
        PhiT, LT = Phi.T, Lc.T
        for _ in range(n_steps):
            z = z @ PhiT + rng.standard_normal((m, n)) @ LT
            np.maximum(pk, np.abs(z[:, index]), out=pk)
        peaks[r0:r0 + m] = pk
    return peaks


def spectral_peaks(y, dt, guesses, halfwidth):
    """Peak frequencies of y near each guess: Hann-windowed periodogram, zero-padded 8x,
    the bin maximum refined by a parabola through log power."""
    n = len(y)
    w = np.hanning(n)
    Y = np.abs(np.fft.rfft((y - y.mean()) * w, 8 * n)) ** 2
    f = np.fft.rfftfreq(8 * n, dt)
    out = []
    for g in guesses:
        sel = np.where(np.abs(f - g) < halfwidth * g)[0]
        i = sel[np.argmax(Y[sel])]
        a, b, c = np.log(Y[i - 1: i + 2])
        out.append(f[i] + 0.5 * (a - c) / (a - 2 * b + c) * (f[1] - f[0]))
    return np.array(out)
