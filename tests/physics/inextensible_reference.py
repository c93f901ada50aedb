#!/usr/bin/python3
"""Reference coefficients for the planar inextensible cantilever (Crespo da Silva &
Glynn 1978, third order), projected on the clamped-free modes in the pagoda
normalisation.  Derivation: derivation.md.

Conventions (dimensionless, tau = omega_1 t, theta_n = q_n / L, ' = d/dtau):

  w(x,t) = L sum_n X_n(xi) theta_n,   xi = x/L,
  X_n = -s_n [cos(l xi) - cosh(l xi)] + [sin(l xi) - sinh(l xi)],
  M_n = int_0^1 X_n^2 = s_n^2,  r_n = (lambda_n/lambda_1)^2.

  Energy (unit m L^3 omega_1^2):
    E = 1/2 theta'^T [diag(M) + A(theta)] theta' + 1/2 sum r_n^2 M_n theta_n^2
        + 1/4 sum Gamma_ijkl theta_i theta_j theta_k theta_l
  with
    G_ij(xi)  = int_0^xi X_i' X_j' ds                       (X' = dX/dxi)
    Nin_ijkl  = int_0^1 G_ij G_kl dxi          T4 = 1/2 sum Nin_ijkl th_i th'_j th_k th'_l
    A_jl(th)  = sum_ik Nin_ijkl th_i th_k
    C_ijkl    = int_0^1 X_i'' X_j'' X_k' X_l' dxi
    Gamma     = (2 / lambda_1^4) Sym(C)       (fully symmetric; V4 = 1/4 Gamma th^4)

  Equations (multiplied form, row n):
    sum_l [M_n delta_nl + A_nl] th_l'' + r_n^2 M_n th_n
        + sum_kij Nin_nkij th_k th_i' th_j'  + sum_jkl Gamma_njkl th_j th_k th_l  = f_n
  f_n = generalised force in the same units, e.g. -P_n a_hat - gamma r_n M_n th_n'
        - sum_k h_nk th_k'  (project's linear terms multiplied back by M_n).

Two independent evaluations:
  * closed form: every integrand is a finite sum of c xi^p exp(r xi); the exponents are
    tracked as exact integer combinations of the lambda_n, so 0 is recognised exactly;
    evaluated with mpmath at 40 digits                          -> tensors()
  * Gauss-Legendre (double precision, cancellation-free mode formula as in
    src/modal/cantilever.c, nested GL for G)                    -> tensors_gl()
  plus scipy.integrate.quad for a few entries in the self-test.
"""
import itertools
import math
import sys

import numpy as np
import mpmath as mp

MP_DPS = 40
mp.mp.dps = MP_DPS

# ----------------------------------------------------------------------------- modes


def _lambda_mp(n):
    """n-th root of cos l cosh l = -1 (n = 1, 2, ...), at MP_DPS digits."""
    f = lambda l: mp.cos(l) + 1 / mp.cosh(l)   # same roots, well scaled
    x0 = mp.mpf("1.8751040687") if n == 1 else (n - mp.mpf(1) / 2) * mp.pi
    return mp.findroot(f, x0)


_LAM_CACHE = {}


def lam_mp(n):
    if n not in _LAM_CACHE:
        _LAM_CACHE[n] = _lambda_mp(n)
    return _LAM_CACHE[n]


def s_mp(n):
    l = lam_mp(n)
    return (mp.sin(l) + mp.sinh(l)) / (mp.cos(l) + mp.cosh(l))


def modes(M):
    """lambda_n, s_n, M_n = s_n^2 (float64 arrays) for n = 1..M."""
    lam = np.array([float(lam_mp(n)) for n in range(1, M + 1)])
    s = np.array([float(s_mp(n)) for n in range(1, M + 1)])
    return lam, s, s * s


# ----------------------------------------------------- closed-form exponential algebra
# A function is a dict {(key, p): coef}, meaning sum coef * xi^p * exp(rate(key) xi),
# key = (a_1..a_K, b_1..b_K) integers, rate = sum a_k lam_k + i sum b_k lam_k.


class ExpAlgebra:
    def __init__(self, M):
        self.M = M
        self.lam = [lam_mp(n) for n in range(1, M + 1)]
        self.s = [s_mp(n) for n in range(1, M + 1)]
        self._rate = {}
        self._defint = {}

    def rate(self, key):
        r = self._rate.get(key)
        if r is None:
            M = self.M
            re = mp.fsum(key[k] * self.lam[k] for k in range(M) if key[k])
            im = mp.fsum(key[M + k] * self.lam[k] for k in range(M) if key[M + k])
            r = mp.mpc(re, im)
            self._rate[key] = r
        return r

    def _unit(self, n, kind):
        """exponential key for mode n (0-based): kind in '+', '-', '+i', '-i'."""
        key = [0] * (2 * self.M)
        if kind == "+":
            key[n] = 1
        elif kind == "-":
            key[n] = -1
        elif kind == "+i":
            key[self.M + n] = 1
        else:
            key[self.M + n] = -1
        return tuple(key)

    def shape(self, n, deriv):
        """X_n^(deriv)(xi) as an exponential sum, n 0-based, deriv in 0,1,2."""
        l, s = self.lam[n], self.s[n]
        h, hi = mp.mpf(1) / 2, mp.mpc(0, 1) / 2 * (-1)  # 1/2 and 1/(2i) = -i/2
        if deriv == 0:   # s(cosh - cos) - (sinh - sin)
            c = {"+": (s - 1) * h, "-": (s + 1) * h, "+i": -s * h + hi, "-i": -s * h - hi}
        elif deriv == 1:  # l [ s(sin + sinh) + (cos - cosh) ]
            c = {"+": l * (s - 1) * h, "-": -l * (s + 1) * h,
                 "+i": l * (s * hi + h), "-i": l * (-s * hi + h)}
        else:            # l^2 [ s(cos + cosh) - (sin + sinh) ]
            c = {"+": l * l * (s - 1) * h, "-": l * l * (s + 1) * h,
                 "+i": l * l * (s * h - hi), "-i": l * l * (s * h + hi)}
        return {(self._unit(n, k), 0): mp.mpc(v) for k, v in c.items()}

    @staticmethod
    def mul(f, g):
        out = {}
        for (k1, p1), c1 in f.items():
            for (k2, p2), c2 in g.items():
                k = tuple(a + b for a, b in zip(k1, k2))
                kp = (k, p1 + p2)
                out[kp] = out.get(kp, 0) + c1 * c2
        return out

    def antider(self, f):
        """int_0^xi f(s) ds, for terms with p <= 1."""
        out = {}
        zero = tuple([0] * (2 * self.M))

        def add(kp, c):
            out[kp] = out.get(kp, 0) + c

        for (k, p), c in f.items():
            if k == zero:
                add((k, p + 1), c / (p + 1))
                continue
            r = self.rate(k)
            if p == 0:
                add((k, 0), c / r)
                add((zero, 0), -c / r)
            elif p == 1:
                add((k, 1), c / r)
                add((k, 0), -c / r**2)
                add((zero, 0), c / r**2)
            else:
                raise ValueError("antider: p > 1 not needed")
        return out

    def _I(self, k, p):
        """int_0^1 xi^p exp(r xi) dxi."""
        v = self._defint.get((k, p))
        if v is not None:
            return v
        if all(a == 0 for a in k):
            v = mp.mpf(1) / (p + 1)
        else:
            r = self.rate(k)
            if abs(r) < mp.mpf("1e-6"):      # series: sum r^m / (m! (m+p+1))
                v = mp.fsum(r**m / (mp.factorial(m) * (m + p + 1)) for m in range(60))
            else:
                er = mp.exp(r)
                v = (er - 1) / r
                for q in range(1, p + 1):
                    v = er / r - q * v / r
        self._defint[(k, p)] = v
        return v

    def defint(self, f):
        tot = mp.fsum(c * self._I(k, p) for (k, p), c in f.items())
        return tot


def _sym(T):
    """Full symmetrisation over the 24 index permutations."""
    return sum(np.transpose(T, p) for p in itertools.permutations(range(4))) / 24.0


_TENSOR_CACHE = {}


def tensors_mp(M):
    """All tensors for modes 1..M by the closed form (mpmath), as mpmath matrices
    flattened into nested lists, plus float64 numpy arrays."""
    if M in _TENSOR_CACHE:
        return _TENSOR_CACHE[M]
    alg = ExpAlgebra(M)
    X0 = [alg.shape(n, 0) for n in range(M)]
    X1 = [alg.shape(n, 1) for n in range(M)]
    X2 = [alg.shape(n, 2) for n in range(M)]
    imag_max = mp.mpf(0)

    def real(v):
        nonlocal imag_max
        v = mp.mpc(v)
        imag_max = max(imag_max, abs(v.imag))
        return v.real

    mass = [real(alg.defint(alg.mul(X0[n], X0[n]))) for n in range(M)]
    Kmat = [[real(alg.defint(alg.mul(X2[i], X2[j]))) for j in range(M)] for i in range(M)]
    Mmat = [[real(alg.defint(alg.mul(X0[i], X0[j]))) for j in range(M)] for i in range(M)]
    P = [real(alg.defint(X0[n])) for n in range(M)]
    Amat = [[real(alg.defint(alg.mul(X1[i], X1[j]))) for j in range(M)] for i in range(M)]
    pairs = [(i, j) for i in range(M) for j in range(i, M)]
    f1 = {pr: alg.mul(X1[pr[0]], X1[pr[1]]) for pr in pairs}     # X_i' X_j'
    f2 = {pr: alg.mul(X2[pr[0]], X2[pr[1]]) for pr in pairs}     # X_i'' X_j''
    G = {pr: alg.antider(f1[pr]) for pr in pairs}                 # G_ij(xi)
    Cmp, Nmp = {}, {}
    for a, pa in enumerate(pairs):
        for b, pb in enumerate(pairs):
            Cmp[pa + pb] = real(alg.defint(alg.mul(f2[pa], f1[pb])))
            if b >= a:
                Nmp[pa + pb] = real(alg.defint(alg.mul(G[pa], G[pb])))
    C = np.zeros((M,) * 4)
    N = np.zeros((M,) * 4)

    def canon(i, j):
        return (i, j) if i <= j else (j, i)

    for i, j, k, l in itertools.product(range(M), repeat=4):
        pa, pb = canon(i, j), canon(k, l)
        C[i, j, k, l] = float(Cmp[pa + pb])
        key = pa + pb if pairs.index(pa) <= pairs.index(pb) else pb + pa
        N[i, j, k, l] = float(Nmp[key])
    lam1 = alg.lam[0]
    out = {
        "M": M,
        "lam": np.array([float(x) for x in alg.lam]),
        "s": np.array([float(x) for x in alg.s]),
        "Mlin": np.array([float(x) for x in mass]),
        "Mmat": np.array([[float(x) for x in row] for row in Mmat]),
        "Kmat_raw": np.array([[float(x) for x in row] for row in Kmat]),  # int X_i''X_j''
        "Amat": np.array([[float(x) for x in row] for row in Amat]),      # int X_i'X_j'
        "P": np.array([float(x) for x in P]),
        "C": C,
        "Nin": N,
        "imag_max": float(imag_max),
        "_mp": {"mass": mass, "C": Cmp, "N": Nmp, "lam": alg.lam, "s": alg.s},
    }
    r = out["lam"] / out["lam"][0]
    out["r"] = r * r
    out["Klin"] = out["r"] ** 2 * out["Mlin"]                 # r_n^2 M_n
    out["Gamma"] = _sym(C) * (2.0 / float(lam1) ** 4)
    _TENSOR_CACHE[M] = out
    return out


def tensors(M):
    """dict for modes 1..M (0-based arrays):
    lam, s; Mlin[M] = M_n = s_n^2; r[M] = r_n = (lambda_n/lambda_1)^2; Klin[M] = r_n^2 M_n;
    Gamma[M,M,M,M]: V4 = 1/4 sum Gamma_ijkl th_i th_j th_k th_l, fully symmetric;
    Nin[M,M,M,M]:   T4 = 1/2 sum Nin_ijkl th_i th'_j th_k th'_l, Nin_ijkl = int_0^1 G_ij G_kl;
    C (raw int X_i''X_j''X_k'X_l'), P (int X_n), Amat (int X_i'X_j'), Kmat_raw, Mmat.
    Units: energy / (m L^3 omega_1^2), tau = omega_1 t."""
    return tensors_mp(M)


# --------------------------------------------- independent double-precision evaluation


def shape_stable(l, deriv, xi):
    """Cancellation-free X_n^(deriv), identical algebra to src/modal/cantilever.c."""
    d = (math.sin(l) - math.cos(l) - math.exp(-l)) / (math.cos(l) + math.cosh(l))
    s = 1.0 + d
    y = l * xi
    if deriv == 0:
        return -s * np.cos(y) + np.sin(y) + np.exp(-y) + d * np.cosh(y)
    if deriv == 1:
        return l * (s * np.sin(y) + np.cos(y) - np.exp(-y) + d * np.sinh(y))
    return l * l * (s * np.cos(y) - np.sin(y) + np.exp(-y) + d * np.cosh(y))


def tensors_gl(M, nodes=160, inner=120):
    """Same tensors by Gauss-Legendre quadrature in double precision (nested rule for G)."""
    lam = np.array([float(lam_mp(n)) for n in range(1, M + 1)])
    x, w = np.polynomial.legendre.leggauss(nodes)
    xi, wq = 0.5 * (x + 1.0), 0.5 * w
    t, wt = np.polynomial.legendre.leggauss(inner)
    t, wt = 0.5 * (t + 1.0), 0.5 * wt
    X0 = np.array([shape_stable(l, 0, xi) for l in lam])
    X1 = np.array([shape_stable(l, 1, xi) for l in lam])
    X2 = np.array([shape_stable(l, 2, xi) for l in lam])
    # G_ij(xi_q) = xi_q int_0^1 X_i'(xi_q t) X_j'(xi_q t) dt
    Xi1 = np.array([shape_stable(l, 1, np.outer(xi, t)) for l in lam])   # [M, q, t]
    G = np.einsum("iqt,jqt,t->ijq", Xi1, Xi1, wt) * xi[None, None, :]
    Mlin = np.einsum("iq,iq,q->i", X0, X0, wq)
    C = np.einsum("iq,jq,kq,lq,q->ijkl", X2, X2, X1, X1, wq)
    N = np.einsum("ijq,klq,q->ijkl", G, G, wq)
    r = (lam / lam[0]) ** 2
    return {"M": M, "lam": lam, "Mlin": Mlin, "C": C, "Nin": N, "r": r,
            "Klin": r**2 * Mlin, "Gamma": _sym(C) * 2.0 / lam[0] ** 4,
            "P": X0 @ wq, "Amat": np.einsum("iq,jq,q->ij", X1, X1, wq),
            "Kmat_raw": np.einsum("iq,jq,q->ij", X2, X2, wq),
            "Mmat": np.einsum("iq,jq,q->ij", X0, X0, wq)}


# --------------------------------------------------------------- single mode, dynamics


def single_mode(n):
    """(alpha, beta) of mode n (1-based) in  th'' + th + alpha th^3 + beta (th^2 th'' +
    th th'^2) = forcing,  tau_n = omega_n t, theta = q_n / L (project normalisation):
        alpha = 2 C_nnnn / (lambda_n^4 M_n) = Gamma_nnnn / (r_n^2 M_n),  beta = Nin_nnnn / M_n."""
    T = tensors(n)
    i = n - 1
    alpha = T["Gamma"][i, i, i, i] / (T["r"][i] ** 2 * T["Mlin"][i])
    beta = T["Nin"][i, i, i, i] / T["Mlin"][i]
    return alpha, beta


def mass_matrix(theta, T):
    A = np.einsum("ijkl,i,k->jl", T["Nin"], theta, theta)
    return np.diag(T["Mlin"]) + A


def energy(theta, theta_dot, T):
    """E / (m L^3 omega_1^2) = T2 + T4 + V2 + V4 (tau = omega_1 t)."""
    theta = np.asarray(theta, float)
    thd = np.asarray(theta_dot, float)
    kin = 0.5 * thd @ mass_matrix(theta, T) @ thd
    v2 = 0.5 * np.sum(T["Klin"] * theta**2)
    v4 = 0.25 * np.einsum("ijkl,i,j,k,l->", T["Gamma"], theta, theta, theta, theta)
    return kin + v2 + v4


def forces(theta, theta_dot, T):
    """(Q, F): velocity-quadratic inertia force Q_n = sum Nin_nkij th_k th'_i th'_j and
    curvature force F_n = sum Gamma_njkl th_j th_k th_l."""
    Q = np.einsum("nkij,k,i,j->n", T["Nin"], theta, theta_dot, theta_dot)
    F = np.einsum("njkl,j,k,l->n", T["Gamma"], theta, theta, theta)
    return Q, F


def acceleration(theta, theta_dot, forcing, T):
    """theta'' from [diag(M)+A(theta)] theta'' = forcing - Klin theta - Q - F.
    forcing: generalised force (multiplied form), e.g. -P a_hat - damping."""
    theta = np.asarray(theta, float)
    thd = np.asarray(theta_dot, float)
    Q, F = forces(theta, thd, T)
    rhs = np.asarray(forcing, float) - T["Klin"] * theta - Q - F
    return np.linalg.solve(mass_matrix(theta, T), rhs)


# --------------------------------------------------------------------------- self-test


def _rel(a, b):
    a, b = np.asarray(a, float), np.asarray(b, float)
    scale = max(np.max(np.abs(b)), 1e-300)
    return float(np.max(np.abs(a - b)) / scale)


def pattern_summary(T, name, tol=1e-12):
    X = T[name]
    mx = np.max(np.abs(X))
    nz = np.abs(X) > tol * mx
    lines = [f"{name}: shape {X.shape}, max |entry| = {mx:.6g}, "
             f"{int(nz.sum())} of {X.size} entries nonzero (|x| > {tol:g} max)"]
    zero = [idx for idx in itertools.product(range(T['M']), repeat=4) if not nz[idx]]
    lines.append(f"  (near-)zero entries: {len(zero)}"
                 + (f", e.g. {[tuple(i + 1 for i in z) for z in zero[:8]]}" if zero else ""))
    return lines


def selftest():
    import time
    import warnings
    from scipy.integrate import quad, solve_ivp, IntegrationWarning
    warnings.simplefilter("ignore", IntegrationWarning)  # nested quad near 1e-13: harmless

    ok = True
    out = []

    def check(label, cond, detail=""):
        nonlocal ok
        ok &= bool(cond)
        out.append(f"[{'PASS' if cond else 'FAIL'}] {label} {detail}")
        print(out[-1])

    t0 = time.time()
    T5 = tensors(5)
    print(f"closed-form tensors for M = 5 in {time.time() - t0:.1f} s "
          f"(max imaginary residue {T5['imag_max']:.1e})")

    # (a) coefficients, modes 1-5
    table = []
    table.append("Single-mode coefficients, project normalisation (M_n = s_n^2, theta = q_n/L, "
                 "tau_n = omega_n t):")
    table.append("  th'' + th + alpha th^3 + beta (th^2 th'' + th th'^2) = forcing,"
                 "  backbone omega = 1 + (3/8) alpha_eff a^2, alpha_eff = alpha - (2/3) beta")
    table.append(f"{'n':>2} {'lambda_n':>12} {'M_n':>12} {'r_n':>12} {'alpha':>16} {'beta':>16}"
                 f" {'alpha_eff':>16}  type        | mass-normalised (int phi^2=1):"
                 "   a1 = 2 int phi''^2 phi'^2   a2 = int (int_0^xi phi'^2)^2     a1/lambda^4")
    for n in range(1, 6):
        a, b = single_mode(n)
        i = n - 1
        Mn, lam = T5["Mlin"][i], T5["lam"][i]
        a1 = 2 * T5["C"][i, i, i, i] / Mn**2
        a2 = T5["Nin"][i, i, i, i] / Mn**2
        eff = a - 2.0 / 3.0 * b
        table.append(f"{n:>2} {lam:12.8f} {Mn:12.8f} {T5['r'][i]:12.6f} {a:16.10f} {b:16.10f}"
                     f" {eff:16.10f}  {'hardening' if eff > 0 else 'softening':10s}  |"
                     f" {a1:20.10f} {a2:20.10f} {a1 / lam**4:12.8f}")
    print("\n".join(table))

    # (b) published first-mode values (mass-normalised phi, time t sqrt(EI/mL^4))
    i = 0
    a1 = 2 * T5["C"][0, 0, 0, 0] / T5["Mlin"][0] ** 2
    a2 = T5["Nin"][0, 0, 0, 0] / T5["Mlin"][0] ** 2
    check("published curvature coefficient 40.44 (mass-normalised)", abs(a1 - 40.44) < 0.005,
          f"computed {a1:.6f}")
    check("published inertia coefficient 4.597 (mass-normalised)", abs(a2 - 4.597) < 0.0005,
          f"computed {a2:.6f}")
    al, be = single_mode(1)
    M1, l1 = T5["Mlin"][0], T5["lam"][0]
    check("conversion alpha_1 = a1 M_1/lambda_1^4, beta_1 = a2 M_1",
          abs(al - a1 * M1 / l1**4) < 1e-12 and abs(be - a2 * M1) < 1e-12,
          f"alpha_1 = {al:.10f}, beta_1 = {be:.10f}")

    # (d) symmetry
    N, Gm, C = T5["Nin"], T5["Gamma"], T5["C"]
    sN = max(_rel(N, N.transpose(1, 0, 2, 3)), _rel(N, N.transpose(0, 1, 3, 2)),
             _rel(N, N.transpose(2, 3, 0, 1)))
    check("Nin_ijkl = Nin_jikl = Nin_ijlk = Nin_klij", sN < 1e-14, f"(rel {sN:.1e})")
    nsym = _rel(N, N.transpose(0, 2, 1, 3))
    out.append(f"[info] Nin is NOT fully symmetric: |Nin_ijkl - Nin_ikjl|/max = {nsym:.3f}")
    print(out[-1])
    sG = max(_rel(Gm, Gm.transpose(p)) for p in itertools.permutations(range(4)))
    check("Gamma fully symmetric", sG < 1e-14, f"(rel {sG:.1e})")
    sC = max(_rel(C, C.transpose(1, 0, 2, 3)), _rel(C, C.transpose(0, 1, 3, 2)))
    check("C_ijkl = C_jikl = C_ijlk", sC < 1e-14, f"(rel {sC:.1e})")
    th = np.array([0.03, -0.02, 0.01, 0.004, -0.002])
    ev = np.linalg.eigvalsh(np.einsum("ijkl,i,k->jl", N, th, th))
    check("A(theta) symmetric positive semidefinite", ev.min() > -1e-14 * ev.max(),
          f"(eigs {ev.min():.2e} .. {ev.max():.2e})")
    check("V4 >= 0 (curvature energy int w''^2 w'^2)",
          np.einsum("ijkl,i,j,k,l->", Gm, th, th, th, th) > 0)

    # (e) independent evaluations
    TG = tensors_gl(5)
    for key in ("Mlin", "C", "Nin", "Gamma", "P", "Amat", "Kmat_raw", "Mmat"):
        e = _rel(TG[key], T5[key])
        check(f"closed form (mpmath) vs Gauss-Legendre (double): {key}", e < 1e-10,
              f"(max rel {e:.1e})")
    e = _rel(T5["Mlin"], T5["s"] ** 2)
    check("M_n = s_n^2 (closed form)", e < 1e-13, f"(rel {e:.1e})")
    e = _rel(T5["Kmat_raw"], np.diag(T5["lam"] ** 4 * T5["Mlin"]))
    check("int X_i''X_j'' = lambda^4 M_n delta_ij", e < 1e-12, f"(rel {e:.1e})")
    e = _rel(T5["Mmat"], np.diag(T5["Mlin"]))
    check("int X_i X_j = M_n delta_ij", e < 1e-12, f"(rel {e:.1e})")
    # mode 1 mass at 40 digits against the textbook value s_1^2
    mpm = T5["_mp"]
    check("M_1 = s_1^2 at 40 digits", abs(mpm["mass"][0] - mpm["s"][0] ** 2) < mp.mpf("1e-30"),
          f"({mp.nstr(mpm['mass'][0], 25)})")
    # scipy quad, nested, for a few entries
    lam = T5["lam"]
    X = lambda n, d, x: float(shape_stable(lam[n], d, x))
    Gq = lambda i, j, x: quad(lambda s: X(i, 1, s) * X(j, 1, s), 0.0, x, epsabs=0, epsrel=1e-13,
                              limit=200)[0]
    for (i, j, k, l) in [(0, 0, 0, 0), (0, 1, 0, 2), (1, 1, 2, 2), (4, 4, 4, 4), (0, 4, 2, 3)]:
        cq = quad(lambda x: X(i, 2, x) * X(j, 2, x) * X(k, 1, x) * X(l, 1, x), 0, 1,
                  epsabs=0, epsrel=1e-13, limit=200)[0]
        nq = quad(lambda x: Gq(i, j, x) * Gq(k, l, x), 0, 1, epsabs=0, epsrel=1e-12,
                  limit=200)[0]
        ec = abs(cq - C[i, j, k, l]) / max(abs(C[i, j, k, l]), np.max(np.abs(C)) * 1e-3)
        en = abs(nq - N[i, j, k, l]) / max(abs(N[i, j, k, l]), np.max(np.abs(N)) * 1e-3)
        check(f"scipy quad vs closed form, C{(i+1, j+1, k+1, l+1)}, Nin{(i+1, j+1, k+1, l+1)}",
              ec < 1e-10 and en < 1e-10,
              f"(C = {C[i, j, k, l]:.12g}, rel {ec:.1e}; Nin = {N[i, j, k, l]:.12g}, rel {en:.1e})")
    # alternative (Crespo da Silva) form of Nin: int X_i'X_j' (int_xi^1 G_kl) dxi
    e = 0.0
    xg, wg = np.polynomial.legendre.leggauss(160)
    xg, wg = 0.5 * (xg + 1), 0.5 * wg
    for (i, j, k, l) in [(0, 0, 0, 0), (0, 1, 2, 2), (3, 4, 1, 0)]:
        Htail = np.array([quad(lambda y: Gq(k, l, y), x, 1.0, epsabs=0, epsrel=1e-12)[0]
                          for x in xg])
        v = np.sum(wg * shape_stable(lam[i], 1, xg) * shape_stable(lam[j], 1, xg) * Htail)
        e = max(e, abs(v - N[i, j, k, l]) / np.max(np.abs(N)))
    check("Nin = int X_i'X_j' (int_xi^1 G_kl) (the PDE's double-integral form)", e < 1e-10,
          f"(rel {e:.1e})")

    # (f) backbone of the single-mode equation vs (3/8)(alpha - 2/3 beta) a^2
    for n in (1, 2):
        al, be = single_mode(n)

        def rhs1(t, y):
            q, v = y
            return [v, -(q + al * q**3 + be * q * v * v) / (1 + be * q * q)]

        a = 0.01
        # period: time between successive maxima (v crosses 0 downward) from q = a, v = 0
        ev_ = lambda t, y: y[1]
        ev_.direction = -1
        sol = solve_ivp(rhs1, (0, 40 * math.pi), [a, 0.0], method="DOP853", rtol=1e-13,
                        atol=1e-16, events=ev_)
        tt = sol.t_events[0]
        tt = tt[tt > 1.0]
        period = (tt[-1] - tt[0]) / (len(tt) - 1)
        wnum = 2 * math.pi / period
        wlp = 1 + 3.0 / 8.0 * (al - 2.0 / 3.0 * be) * a * a
        shift_num, shift_lp = wnum - 1, wlp - 1
        check(f"backbone mode {n}, a = {a}: omega-1 numeric {shift_num:.6e} vs "
              f"(3/8) alpha_eff a^2 = {shift_lp:.6e}",
              abs(shift_num - shift_lp) < 0.02 * abs(shift_lp), "")

    # (c) energy conservation, 3 modes, undamped, unforced
    T3 = tensors(3)
    Mv, K = T3["Mlin"], T3["Klin"]
    Nn, Gg = T3["Nin"], T3["Gamma"]

    def rhs(t, y):
        q, v = y[:3], y[3:]
        A = np.einsum("ijkl,i,k->jl", Nn, q, q)
        Q = np.einsum("nkij,k,i,j->n", Nn, q, v, v)
        F = np.einsum("njkl,j,k,l->n", Gg, q, q, q)
        acc = np.linalg.solve(np.diag(Mv) + A, -K * q - Q - F)
        return np.concatenate([v, acc])

    y0 = np.array([0.05, 0.0, 0.0, 0.0, 0.0, 0.0])
    # consistency of acceleration() with the rhs used here
    check("acceleration() == rhs", _rel(acceleration(y0[:3] + [0, .01, -.003], [0.1, -.2, .3],
                                                      np.zeros(3), T3),
                                         rhs(0, np.concatenate([y0[:3] + [0, .01, -.003],
                                                                [0.1, -.2, .3]]))[3:]) < 1e-14)
    e = max(_rel(T3[k], T5[k][:3, :3, :3, :3]) for k in ("Gamma", "Nin"))
    check("M = 3 tensors are the leading sub-blocks of the M = 5 tensors", e < 1e-15,
          f"(rel {e:.1e})")
    E0 = energy(y0[:3], y0[3:], T3)
    periods = 1000
    tend = periods * 2 * math.pi
    t0 = time.time()
    sol = solve_ivp(rhs, (0, tend), y0, method="DOP853", rtol=1e-12, atol=1e-15,
                    t_eval=np.linspace(0, tend, 20001))
    Es = np.array([energy(sol.y[:3, k], sol.y[3:, k], T3) for k in range(sol.y.shape[1])])
    drift = np.max(np.abs(Es - E0)) / E0
    lin = 0.5 * np.sum(K * y0[:3] ** 2)
    v4 = E0 - lin
    check(f"energy drift, 3 modes, theta_1(0) = 0.05, {periods} mode-1 periods, DOP853 rtol 1e-12",
          drift < 1e-9, f"(max |E-E0|/E0 = {drift:.2e}; nonlinear part of E0 = {v4 / E0:.2e}; "
          f"{sol.nfev} evaluations, {time.time() - t0:.0f} s; max |theta_2|, |theta_3| = "
          f"{np.max(np.abs(sol.y[1])):.2e}, {np.max(np.abs(sol.y[2])):.2e})")
    # a control: drop the velocity-quadratic term -> energy is NOT conserved
    def rhs_bad(t, y):
        q, v = y[:3], y[3:]
        A = np.einsum("ijkl,i,k->jl", Nn, q, q)
        F = np.einsum("njkl,j,k,l->n", Gg, q, q, q)
        return np.concatenate([v, np.linalg.solve(np.diag(Mv) + A, -K * q - F)])
    sb = solve_ivp(rhs_bad, (0, 20 * 2 * math.pi), y0, method="DOP853", rtol=1e-12, atol=1e-15,
                   t_eval=np.linspace(0, 40 * math.pi, 2001))
    Eb = np.array([energy(sb.y[:3, k], sb.y[3:, k], T3) for k in range(sb.y.shape[1])])
    out.append(f"[info] control: without the velocity-quadratic term the energy varies by "
               f"{np.max(np.abs(Eb - E0)) / E0:.1e} (relative) within 20 periods")
    print(out[-1])

    return ok, table, out


def coefficients_txt(table, checks, path="coefficients.txt"):
    T5 = tensors(5)
    lines = list(table)
    lines.append("")
    lines.append("Literature check (first mode, mass-normalised, time t sqrt(EI/(m L^4))): "
                 "curvature 40.44, inertia 4.597")
    lines.append("")
    lines.append("M = 5 tensors (tau = omega_1 t, multiplied form): ")
    lines.append("  M_n      = " + " ".join(f"{x:.12f}" for x in T5["Mlin"]))
    lines.append("  r_n      = " + " ".join(f"{x:.12f}" for x in T5["r"]))
    lines.append("  r_n^2M_n = " + " ".join(f"{x:.10f}" for x in T5["Klin"]))
    lines.append("  P_n      = " + " ".join(f"{x:.12f}" for x in T5["P"]))
    for name in ("Gamma", "Nin"):
        lines += ["  " + s for s in pattern_summary(T5, name)]
    lines.append("  Gamma: fully symmetric (24 permutations); independent entries 70 for M=5")
    lines.append("  Nin  : symmetric under i<->j, k<->l, (ij)<->(kl); independent entries 120 "
                 "for M=5; NOT symmetric under j<->k")
    lines.append("  Diagonal entries Gamma_nnnn, Nin_nnnn:")
    for n in range(5):
        lines.append(f"    n={n + 1}: Gamma = {T5['Gamma'][n, n, n, n]:.12g}   "
                     f"Nin = {T5['Nin'][n, n, n, n]:.12g}")
    lines.append("  Sign pattern: every entry is nonzero; the sign of an entry flips with the sign "
                 "convention of any mode appearing an odd number of times (X_n(1) > 0 for n odd, "
                 "< 0 for n even here).")
    lines.append("  X_n(1) = " + " ".join(f"{float(shape_stable(l, 0, 1.0)):.10f}"
                                          for l in T5["lam"]))
    lines.append("")
    lines.append("Full tensors (every entry, 17 digits): tensors_M5.txt, written by the self-test.")
    lines.append("")
    lines.append("Self-test:")
    lines += checks
    with open(path, "w") as f:
        f.write("\n".join(lines) + "\n")


def dump_tensors(path="tensors_M5.txt", M=5):
    """Every entry of Gamma and Nin (1-based indices), 17 significant digits; the tensors
    for M < 5 are the leading sub-blocks (each entry depends only on its own modes)."""
    T = tensors(M)
    with open(path, "w") as f:
        f.write("# pagoda inextensible cantilever, tau = omega_1 t, theta_n = q_n/L, M_n = s_n^2\n")
        f.write("# V4 = 1/4 sum Gamma_ijkl th_i th_j th_k th_l ;"
                " T4 = 1/2 sum Nin_ijkl th_i th'_j th_k th'_l\n")
        f.write("# n lambda_n M_n r_n P_n\n")
        for n in range(M):
            f.write(f"mode {n + 1} {T['lam'][n]:.17g} {T['Mlin'][n]:.17g} {T['r'][n]:.17g}"
                    f" {T['P'][n]:.17g}\n")
        f.write("# i j k l Gamma_ijkl Nin_ijkl\n")
        for i, j, k, l in itertools.product(range(M), repeat=4):
            f.write(f"{i + 1} {j + 1} {k + 1} {l + 1} {T['Gamma'][i, j, k, l]:.17g}"
                    f" {T['Nin'][i, j, k, l]:.17g}\n")


if __name__ == "__main__":
    ok, table, checks = selftest()
    coefficients_txt(table, checks)
    dump_tensors()
    print("ALL PASS" if ok else "SOME CHECKS FAILED")
    sys.exit(0 if ok else 1)
