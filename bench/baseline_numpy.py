"""NumPy baseline for BENCHMARKS.md: the single-mode problem of bench/baseline_scalar.c,
vectorised over realizations the way a NumPy expert would write it.  For a chunk of C
lanes the state x[4, C], the stage values xs[4, C], the stage increments k[4, 4, C] and
the normals z[4, C] are preallocated and every update is done in place by ufuncs with
out= (about 70 calls per step, none allocating); the scalar coefficients (h, c, beta, the
filter's 2 zg wg and wg^2, the noise amplitudes g sqrt(Q_s h), the table) are folded in
advance and held as 0-d arrays; the Shinozuka-Sato envelope is one scalar per stage (it
depends on t only), computed for all steps at once; the 4 normals per realization per
step are drawn into z with Generator.standard_normal(out=z), from numpy's Philox as
before.  Chunks smaller than R were measured to be slower on the benchmark machine (the
per-call overhead of ~0.5 us outweighs the cache gain below ~8192 lanes), so the default
chunk is 8192 and the benchmark's 8192 realizations are one chunk, drawing the normals in
the same order as the previous version.  Same mathematics as bench/baseline_scalar.c:
Kasdin's 4-stage SRK4 table (A, B, Q below), h = 0.05, g = -sqrt(2 pi S0), S0 = 1e-6;
bench/check_numpy_baseline.py checks it against the straightforward version.
Usage: baseline_numpy.py REALIZATIONS STEPS [CHUNK [BITGEN]] -> prints realization-steps/s
(BITGEN: a numpy bit generator class name, default Philox)."""
import math
import sys
import time

import numpy as np

A = np.array([[0, 0, 0, 0],
              [0.66667754298442, 0, 0, 0],
              [0.63493935027993, 0.00342761715422, 0, 0],
              [-2.32428921184321, 2.69723745129487, 0.29093673271592, 0]])
B = np.array([0.25001351164789, 0.67428574806272, -0.00831795169360, 0.08401868181222])
Q = np.array([3.99956364361748, 1.64524970733585, 1.59330355118722, 0.26330006501868])

H = 0.05
G = -math.sqrt(2 * math.pi * 1e-6)
PARAMS = dict(c=0.05, beta=562.0, V=0.575, wg=9.42, zg=0.4, b1=0.0075, b2=0.015)


def envelope_coefficients(N, h=H, V=PARAMS["V"], b1=PARAMS["b1"], b2=PARAMS["b2"]):
    """V e(t) at the stage times t = (n + sum_j A[s, j]) h, as an N x 4 list of 0-d arrays
    (the envelope is a scalar per stage; computed once, vectorised over n)."""
    tm = math.log(b2 / b1) / (b2 - b1)
    e0 = 1 / (math.exp(-b1 * tm) - math.exp(-b2 * tm))
    t = (np.arange(N)[:, None] + A.sum(axis=1)[None, :]) * h
    return [[np.array(v) for v in row] for row in (V * e0 * (np.exp(-b1 * t) - np.exp(-b2 * t))).tolist()]


def make_stepper(C, h=H, g=G, c=PARAMS["c"], beta=PARAMS["beta"], wg=PARAMS["wg"], zg=PARAMS["zg"]):
    """Buffers for a chunk of C lanes and step(ve, z) that advances x by one step in place.
    ve: the 4 stage values of V e(t); z: (4, C) standard normals, scaled in place.
    Returns (x, peak, z, step); x, peak start at zero."""
    x = np.zeros((4, C))
    peak = np.zeros(C)
    z = np.empty((4, C))
    xs = np.empty((4, C))
    k = np.empty((4, 4, C))
    tmp = np.empty(C)
    # folded scalar coefficients
    # (as 0-d arrays: a ufunc call with a Python float operand costs ~0.2 us more)
    h0, bh, ch, kk, kc = (np.array(v) for v in (h, beta * h, -c * h, -wg * wg * h, -2 * zg * wg * h))
    gq = (g * np.sqrt(Q * h))[:, None]              # noise amplitude per stage, (4, 1)
    a = [[np.array(v) for v in row] for row in A.tolist()]
    b = [np.array(v) for v in B.tolist()]
    mul, add, sub, square, absolute, maximum = (np.multiply, np.add, np.subtract, np.square,
                                                np.absolute, np.maximum)
    x0 = x[0]
    stages = [(s, k[s], a[s][:s], (x if s == 0 else xs)) for s in range(4)]

    def step(ve, z=z):
        mul(z, gq, out=z)                           # g sqrt(Q_s h) z_s, all stages at once
        for s, ks, As, y in stages:
            if s:                                   # xs = x + sum_j A[s, j] k[j]
                mul(k[0], As[0], out=xs)
                for j in range(1, s):
                    mul(k[j], As[j], out=ks)        # ks is free until the drift below
                    add(xs, ks, out=xs)
                add(xs, x, out=xs)
            y0, y1, y2, y3 = y
            k1, k3 = ks[1], ks[3]
            # k = h f(t, xs):  f = (x1, -c x1 - x0 + beta x0^3 - V a, x3, -2 zg wg x3 - wg^2 x2)
            # with V a = V e (2 zg wg x3 + wg^2 x2) = -V e k3 / h before the noise is added
            mul(y[1::2], h0, out=ks[0::2])          # k0 = h x1, k2 = h x3 in one call
            mul(y3, kc, out=k3)
            mul(y2, kk, out=tmp)
            add(k3, tmp, out=k3)                    # h (-2 zg wg x3 - wg^2 x2)
            square(y0, out=k1)
            mul(k1, bh, out=k1)
            sub(k1, h0, out=k1)
            mul(k1, y0, out=k1)                     # h beta x0^3 - h x0
            mul(y1, ch, out=tmp)
            add(k1, tmp, out=k1)                    # - h c x1
            mul(k3, ve[s], out=tmp)
            add(k1, tmp, out=k1)                    # - h V a
            add(k3, z[s], out=k3)                   # + g sqrt(Q_s h) z_s
        for s in range(4):                          # x += sum_s B[s] k[s]
            mul(k[s], b[s], out=xs)
            add(x, xs, out=x)
        absolute(x0, out=tmp)
        maximum(peak, tmp, out=peak)

    return x, peak, z, step


def main():
    R = int(sys.argv[1]) if len(sys.argv) > 1 else 4096
    N = int(sys.argv[2]) if len(sys.argv) > 2 else 1000
    chunk = int(sys.argv[3]) if len(sys.argv) > 3 else 8192
    bitgen = sys.argv[4] if len(sys.argv) > 4 else "Philox"
    rng = np.random.Generator(getattr(np.random, bitgen)(20191219))
    start = time.perf_counter()
    ve = envelope_coefficients(N)
    peak_sum = 0.0
    for first in range(0, R, chunk):
        C = min(chunk, R - first)
        x, peak, z, step = make_stepper(C)
        normal = rng.standard_normal
        for n in range(N):
            normal(out=z)
            step(ve[n])
        peak_sum += math.fsum(peak.tolist())
    sec = time.perf_counter() - start
    print(f"{R * N / sec:.6g} realization-steps/s ({sec:.3f} s, mean peak {peak_sum / R:.6g})")


if __name__ == "__main__":
    main()
