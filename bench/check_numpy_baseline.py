"""Check that bench/baseline_numpy.py is the same computation as the straightforward NumPy
version it replaced (kept here as reference_step, unchanged in its mathematics): with the
same normals, both are stepped side by side for STEPS steps of R realizations and the
state and running peak must agree to round-off (relative 1e-12 per state component,
measured against that component's largest magnitude over the lanes).
Then the two whole runs from the same Philox seed (256 x 600) must give the same peaks.
Usage: check_numpy_baseline.py [R [STEPS [CHUNK...]]]; exits non-zero on disagreement."""
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import baseline_numpy as nb  # noqa: E402

A, B, Q, H, G = nb.A, nb.B, nb.Q, nb.H, nb.G


def drift(t, x, c=0.05, beta=562.0, V=0.575, wg=9.42, zg=0.4, b1=0.0075, b2=0.015):
    tm = np.log(b2 / b1) / (b2 - b1)
    e = (np.exp(-b1 * t) - np.exp(-b2 * t)) / (np.exp(-b1 * tm) - np.exp(-b2 * tm))
    a = e * (2 * zg * wg * x[3] + wg * wg * x[2])
    return np.stack([x[1], -c * x[1] - x[0] + beta * x[0] ** 3 - V * a,
                     x[3], -2 * zg * wg * x[3] - wg * wg * x[2]])


def reference_step(n, x, z, h=H, g=G):
    """One step of the previous bench/baseline_numpy.py (its loop body, verbatim)."""
    c = A.sum(axis=1)
    k = []
    for s in range(4):
        xs = x + sum(A[s, j] * k[j] for j in range(s))
        ks = h * drift((n + c[s]) * h, xs)
        ks[3] += g * np.sqrt(Q[s] * h) * z[s]
        k.append(ks)
    return x + sum(B[s] * k[s] for s in range(4))


def check(R, N, chunk, seed=7):
    rng = np.random.Generator(np.random.Philox(seed))
    Z = rng.standard_normal((N, 4, R))              # identical normals for both versions
    x_ref = np.zeros((4, R))
    peak_ref = np.zeros(R)
    ve = nb.envelope_coefficients(N)
    chunks = [(f, min(chunk, R - f)) for f in range(0, R, chunk)]
    steppers = [nb.make_stepper(C) for _, C in chunks]
    worst = 0.0
    for n in range(N):
        x_ref = reference_step(n, x_ref, Z[n])
        np.maximum(peak_ref, np.abs(x_ref[0]), out=peak_ref)
        for (f, C), (x, peak, z, step) in zip(chunks, steppers):
            z[...] = Z[n, :, f:f + C]
            step(ve[n])
        x_new = np.concatenate([st[0] for st in steppers], axis=1)
        scale = np.abs(x_ref).max(axis=1, keepdims=True)
        worst = max(worst, float((np.abs(x_new - x_ref) / scale).max()))
    peak_new = np.concatenate([st[1] for st in steppers])
    worst_peak = float((np.abs(peak_new - peak_ref) / np.abs(peak_ref).max()).max())
    return worst, worst_peak, float(np.abs(x_ref).max())


def end_to_end(R, N, seed=20191219):
    """The whole run as each version's main() does it, from the same Philox seed: with one
    chunk of R lanes the new version draws the normals in the old order, so the per-lane
    peaks must agree to round-off."""
    rng = np.random.Generator(np.random.Philox(seed))
    x = np.zeros((4, R))
    peak_ref = np.zeros(R)
    for n in range(N):
        x = reference_step(n, x, rng.standard_normal((4, R)))
        np.maximum(peak_ref, np.abs(x[0]), out=peak_ref)
    rng = np.random.Generator(np.random.Philox(seed))
    ve = nb.envelope_coefficients(N)
    _, peak, z, step = nb.make_stepper(R)
    for n in range(N):
        rng.standard_normal(out=z)
        step(ve[n])
    return float((np.abs(peak - peak_ref) / np.abs(peak_ref).max()).max())


def main():
    R = int(sys.argv[1]) if len(sys.argv) > 1 else 64
    N = int(sys.argv[2]) if len(sys.argv) > 2 else 50
    chunks = [int(a) for a in sys.argv[3:]] or [R, 24]
    ok = True
    for chunk in chunks:
        worst, worst_peak, xmax = check(R, N, chunk)
        good = worst <= 1e-12 and worst_peak <= 1e-12
        ok &= good
        print(f"R={R} steps={N} chunk={chunk}: max relative difference of the state {worst:.2e}, "
              f"of the peak {worst_peak:.2e} (max |x| {xmax:.3g}) -> {'OK' if good else 'FAIL'}")
    worst = end_to_end(256, 600)
    good = worst <= 1e-12
    ok &= good
    print(f"end to end, R=256 steps=600, same Philox stream: max relative difference of the peaks "
          f"{worst:.2e} -> {'OK' if good else 'FAIL'}")
    sys.exit(0 if ok else 1)


if __name__ == "__main__":
    main()
