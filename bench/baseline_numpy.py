"""NumPy baseline for BENCHMARKS.md: the single-mode problem of bench/baseline_scalar.c,
vectorised over realizations the way a NumPy user would write it (arrays of lanes,
Kasdin's SRK4 table, numpy's Philox generator for the normals).
Usage: baseline_numpy.py REALIZATIONS STEPS -> prints realization-steps/s."""
import sys
import time

import numpy as np

A = np.array([[0, 0, 0, 0],
              [0.66667754298442, 0, 0, 0],
              [0.63493935027993, 0.00342761715422, 0, 0],
              [-2.32428921184321, 2.69723745129487, 0.29093673271592, 0]])
B = np.array([0.25001351164789, 0.67428574806272, -0.00831795169360, 0.08401868181222])
Q = np.array([3.99956364361748, 1.64524970733585, 1.59330355118722, 0.26330006501868])


def drift(t, x, c=0.05, beta=562.0, V=0.575, wg=9.42, zg=0.4, b1=0.0075, b2=0.015):
    tm = np.log(b2 / b1) / (b2 - b1)
    e = (np.exp(-b1 * t) - np.exp(-b2 * t)) / (np.exp(-b1 * tm) - np.exp(-b2 * tm))
    a = e * (2 * zg * wg * x[3] + wg * wg * x[2])
    return np.stack([x[1], -c * x[1] - x[0] + beta * x[0] ** 3 - V * a,
                     x[3], -2 * zg * wg * x[3] - wg * wg * x[2]])


def main():
    R = int(sys.argv[1]) if len(sys.argv) > 1 else 4096
    N = int(sys.argv[2]) if len(sys.argv) > 2 else 1000
    h, g = 0.05, -np.sqrt(2 * np.pi * 1e-6)
    rng = np.random.Generator(np.random.Philox(20191219))
    c = A.sum(axis=1)
    start = time.perf_counter()
    x = np.zeros((4, R))
    peak = np.zeros(R)
    for n in range(N):
        z = rng.standard_normal((4, R))
        k = []
        for s in range(4):
            xs = x + sum(A[s, j] * k[j] for j in range(s))
            ks = h * drift((n + c[s]) * h, xs)
            ks[3] += g * np.sqrt(Q[s] * h) * z[s]
            k.append(ks)
        x = x + sum(B[s] * k[s] for s in range(4))
        np.maximum(peak, np.abs(x[0]), out=peak)
    sec = time.perf_counter() - start
    print(f"{R * N / sec:.6g} realization-steps/s ({sec:.3f} s, mean peak {peak.mean():.6g})")


if __name__ == "__main__":
    main()
