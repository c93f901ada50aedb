"""The normal generators of core/rng.c (job.normal) against exact references (issue #20,
item 2). The draws and their sums come from a C helper (tests/physics/normal_stats.c, in
build/tests next to the binary); every reference is computed here, independently:

* moments E z^k, k = 1..8, against 0, 1, 0, 3, 0, 15, 0, 105, each in standard errors
  sqrt(Var z^k / n) with the exact Var z^k = E z^2k - (E z^k)^2, E z^2k = (2k - 1)!!;
* Kolmogorov-Smirnov: the helper bounds sup |F_n - Phi| from a histogram of bin width
  2^-16; the upper bound's asymptotic Kolmogorov p-value must exceed 6.3e-5 (|z| < 4);
* tail frequencies P(|z| > 4, 5, 6) against mpmath's erfc, by the exact binomial law (at
  1e8 draws 6 334, 57 and 0.2 expected: the 6-sigma count can only reveal an excess);
* the two normals of one Philox block are uncorrelated;
* the inverse CDF's quantiles against mpmath's erfinv at 40 digits, over the whole range
  and deep into both tails (|x| up to 1 - 2^-53, |z| = 8.29);
* Box-Muller's circle point (cos, sin)(2 pi u2), an octant fold and fdlibm's polynomials,
  against mpmath's cospi/sinpi in ulp over the whole circle and at every octant edge;
* the ziggurat's table (src/core/normal_ziggurat_table.h): equal layer areas, closure.
Decomposition invariance of every method is tests/unit/test_rng.c's."""
import math
import os
import random
import re
import subprocess
from pathlib import Path

import mpmath as mp
import pytest
from scipy import stats

REPO = Path(__file__).resolve().parents[2]
PAGODA = Path(os.environ.get("PAGODA_BIN", str(REPO / "build" / "pagoda")))
HELPER = PAGODA.resolve().parent / "tests" / "normal_stats"
METHODS = ["box_muller", "inverse_cdf", "ziggurat"]
DRAWS = 100_000_000
Z_LIMIT = 4.0
P_LIMIT = 2 * stats.norm.sf(Z_LIMIT)  # 6.3e-5: the two-sided probability of |z| > 4


def helper(*args, stdin=None, path="baseline"):
    """The helper's output; `path` picks its copy for that vector path (tests/CMakeLists.txt:
    normal_stats_avx2, normal_stats_avx512, the generators built with the path's flags)."""
    exe = HELPER if path == "baseline" else HELPER.with_name(f"{HELPER.name}_{path}")
    if not exe.exists():
        pytest.skip(f"{exe} is missing (built with the project: cmake --build build)")
    out = subprocess.run([str(exe), *args], input=stdin, capture_output=True, text=True, timeout=300)
    if out.returncode == -4:  # SIGILL
        pytest.skip(f"this CPU cannot run the {path} path")
    assert out.returncode == 0, out.stderr
    return out.stdout


def double_factorial(k):
    return math.prod(range(k, 0, -2)) if k > 0 else 1


def normal_moment(k):
    return 0 if k % 2 else double_factorial(k - 1)


# every generator on the baseline path; the default also on the paths with FMA and wider
# libmvec variants (the engine's avx2 and avx512 copies)
@pytest.mark.parametrize("path,method", [*(("baseline", m) for m in METHODS),
                                         ("avx2", "box_muller"), ("avx512", "box_muller")])
def test_statistics_of_1e8_normals(path, method):
    got = dict(line.split() for line in helper("stats", method, str(DRAWS), path=path).splitlines())
    n = int(got["n"])
    lines = []
    failures = []

    for k in range(1, 9):
        se = math.sqrt((normal_moment(2 * k) - normal_moment(k) ** 2) / n)
        z = (float(got[f"m{k}"]) - normal_moment(k)) / se
        lines.append(f"E z^{k}: {float(got[f'm{k}']):.6g} (exact {normal_moment(k)}), z = {z:+.2f}")
        if abs(z) > Z_LIMIT:
            failures.append(f"moment {k}: z = {z:.2f}")

    pairs = n // 2
    z_pair = float(got["pair"]) / math.sqrt(pairs)
    lines.append(f"pair correlation: z = {z_pair:+.2f}")
    if abs(z_pair) > Z_LIMIT:
        failures.append(f"pair correlation: z = {z_pair:.2f}")

    for a in (4, 5, 6):
        p = float(mp.erfc(a / mp.sqrt(2)))
        count = int(got[f"tail{a}"])
        expected = n * p
        z = (count - expected) / math.sqrt(n * p * (1 - p))
        p_two = min(1.0, 2 * min(stats.binom.cdf(count, n, p), stats.binom.sf(count - 1, n, p)))
        lines.append(f"P(|z| > {a}): {count} against {expected:.4g} expected, z = {z:+.2f}, "
                     f"binomial p = {p_two:.3g}")
        if p_two < P_LIMIT:
            failures.append(f"tail beyond {a}: {count} against {expected:.4g} (p = {p_two:.2g})")

    ks_lo, ks_hi = float(got["ks_lo"]), float(got["ks_hi"])
    p_ks = stats.kstwobign.sf(math.sqrt(n) * ks_hi)
    lines.append(f"Kolmogorov-Smirnov: {ks_lo:.4g} <= D <= {ks_hi:.4g}, sqrt(n) D <= "
                 f"{math.sqrt(n) * ks_hi:.3f}, p >= {p_ks:.3g}")
    if p_ks < P_LIMIT:
        failures.append(f"Kolmogorov-Smirnov: D up to {ks_hi:.3g}, p = {p_ks:.2g}")
    print(f"\n{method}, {n} draws:\n  " + "\n  ".join(lines))
    assert not failures, f"{method}: " + "; ".join(failures)


def quantile_points():
    """x in (-1, 1), every one an odd multiple of 2^-53 as the generator makes them: random
    over the range, then 1 - 2^-k (1 + f) for k up to 53, into both tails."""
    rnd = random.Random(20261220)
    xs = [(2 * rnd.getrandbits(52) + 1) * 2.0 ** -53 * rnd.choice((-1, 1)) for _ in range(4000)]
    for k in range(1, 54):
        for f in (0.0, 0.25, 0.5, 0.75):
            x = 1 - 2.0 ** -k * (1 + f)
            if 0 < x < 1:
                xs += [x, -x]
    # both sides of the branch points w = 6.25 and 16
    for w in (6.25, 16.0):
        x0 = math.sqrt(1 - math.exp(-w))
        xs += [x0 * (1 + d) for d in (-1e-12, -1e-15, 0, 1e-15, 1e-12) if x0 * (1 + d) < 1]
    return xs


@pytest.mark.quick
def test_inverse_cdf_quantiles_against_mpmath():
    xs = quantile_points()
    out = helper("quantiles", stdin="\n".join(x.hex() for x in xs) + "\n").split()
    assert len(out) == len(xs)
    mp.mp.dps = 40
    worst = {}
    for x, text in zip(xs, out):
        z = float.fromhex(text)
        exact = mp.sqrt(2) * mp.erfinv(mp.mpf(x))
        rel = float(abs((z - exact) / exact))
        w = float(-mp.log((1 - mp.mpf(x)) * (1 + mp.mpf(x))))
        region = "|z| < 3.30 (w < 6.25)" if w < 6.25 else "3.30 <= |z| < 5.46 (w < 16)" if w < 16 \
            else "|z| >= 5.46"
        if rel >= worst.get(region, (-1.0,))[0]:
            worst[region] = (rel, x, z)
    for region, (rel, x, z) in worst.items():
        print(f"\n{region}: max relative error {rel:.3g} (x = {x!r}, z = {z!r})")
    # about 4.5 ulp: a wrong coefficient or a digit lost in w = -ln((1 - x)(1 + x)) gives
    # 1e-12 or worse
    assert max(r for r, _, _ in worst.values()) < 1e-15, worst
    assert len(worst) == 3


@pytest.mark.quick
def test_ziggurat_table_has_equal_layers():
    text = (REPO / "src/core/normal_ziggurat_table.h").read_text()

    def table(name):
        body = re.search(name + r"\[\d+\] = \{(.*?)\};", text, re.S).group(1)
        return [float(v) for v in body.replace("\n", " ").split(",") if v.strip()]

    x, ratio, f = table("pg_zig_x"), table("pg_zig_ratio"), table("pg_zig_f")
    r = float(re.search(r"#define PG_ZIG_R ([0-9.e+-]+)", text).group(1))
    mp.mp.dps = 40
    assert len(x) == 257 and x[256] == 0.0 and x[1] == r
    phi = lambda t: mp.e ** (-mp.mpf(t) ** 2 / 2)  # noqa: E731
    # the common area: the base strip R f(R) plus the tail beyond R
    v = r * phi(r) + mp.sqrt(mp.pi / 2) * mp.erfc(r / mp.sqrt(2))
    areas = [mp.mpf(x[0]) * phi(r)] + [mp.mpf(x[i]) * (phi(x[i + 1]) - phi(x[i])) for i in range(1, 256)]
    worst = max(abs(a / v - 1) for a in areas)
    print(f"\nziggurat: 256 layers of area {float(v):.17g}, largest relative deviation {float(worst):.2g}")
    # the widths are rounded to double once; near the top f(X[i+1]) - f(X[i]) is a difference
    # of nearly equal numbers, which turns their 1e-16 into a few 1e-14 of a layer's area
    assert worst < 1e-13
    assert all(x[i + 1] < x[i] for i in range(256))
    # two rounded values' quotient against the rounded exact quotient: within 2 ulp
    assert max(abs(ratio[i] / (x[i + 1] / x[i]) - 1) for i in range(1, 255)) < 4.5e-16
    assert ratio[255] == 0.0
    # f(X) was rounded from the exact X, here it is taken at the rounded X: the width's
    # half-ulp moves f by X^2 half-ulps
    assert all(abs(f[i] / float(phi(x[i])) - 1) < (1 + x[i] ** 2) * 2.3e-16 for i in range(257))


def circle_words():
    """Philox words for Box-Muller's circle point: a grid of 2^16 angles over the whole
    circle (each with random low bits), both sides of every octant edge (the first and last
    64 of each octant's 2^50 angles, where the fold and the sign and swap change) and 8000
    random words."""
    rng = random.Random(20261220)
    words = [(g << 48) | rng.getrandbits(48) for g in range(1 << 16)]
    for k in range(8):
        for j in [*range(64), *range((1 << 50) - 64, 1 << 50)]:
            words.append((((k << 50) | j) << 11) | rng.getrandbits(11))
    return words + [rng.getrandbits(64) for _ in range(8000)]


@pytest.fixture(scope="module")
def circle_references():
    """The words and, for each, mpmath's cos 2 pi u and sin 2 pi u at 30 digits, computed
    once, each as (hi, lo, ulp): hi + lo the exact value to 2^-106, ulp the double spacing
    at its magnitude (so each path's check is plain float arithmetic)."""
    mp.mp.dps = 30
    words = circle_words()
    refs = []
    for w in words:
        u = (mp.mpf(w >> 11) + mp.mpf(0.5)) * mp.mpf(2) ** -53
        pair = []
        for exact in (mp.cospi(2 * u), mp.sinpi(2 * u)):
            hi = float(exact)
            pair.append((hi, float(exact - hi), math.ldexp(1.0, int(mp.floor(mp.log(abs(exact), 2))) - 52)))
        refs.append(pair)
    return words, refs


@pytest.mark.parametrize("path", ["baseline", "avx2", "avx512"])
def test_box_muller_circle_point_against_mpmath(circle_references, path):
    """cos 2 pi u and sin 2 pi u, u = (i + 1/2) 2^-53 for the word's top 53 bits i, against
    mpmath's cospi/sinpi at 30 digits (exact reduction), in ulp of the exact value, on each
    path (FMA contraction changes the roundings). The bound 2 ulp is the evaluation's: the
    angle (pi/4) t rounded once (at most 0.5 ulp in sin, 0.4 ulp in cos, where cos >= 0.7 on
    the folded octant), fdlibm's polynomial (2^-58) and the rounding of its few terms (about
    1 ulp). A wrong octant, sign or swap errs by 1e10 ulp or more; S1 changed in its 14th
    digit (-0.16666666666666632 to -0.16666666666666) errs by 28 ulp."""
    words, refs = circle_references
    out = helper("circle", stdin="".join(f"{w:x}\n" for w in words), path=path).splitlines()
    assert len(out) == len(words)
    worst = {"cos": (0.0, 0), "sin": (0.0, 0)}
    for w, line, ref in zip(words, out, refs):
        for name, got, (hi, lo, ulp) in zip(("cos", "sin"), (float.fromhex(v) for v in line.split()), ref):
            err = abs((got - hi) - lo) / ulp  # got - hi is exact: they are a few ulp apart
            if err > worst[name][0]:
                worst[name] = (err, w)
    for name, (err, w) in worst.items():
        print(f"\n{path}: box_muller {name}: max error {err:.3f} ulp over {len(words)} words (word {w:#018x})")
    assert max(err for err, _ in worst.values()) < 2.0, worst


@pytest.mark.parametrize("method", METHODS)
def test_sdof_exact_covariance_with_each_generator(tmp_path, method):
    """End to end: `job.normal` reaches the stepper, the file records it, and the
    stationary response of a linear SDOF under Kanai-Tajimi ground motion matches its
    Lyapunov covariance (solved here) within 4 standard errors with every generator."""
    import h5py
    import numpy as np
    from scipy import linalg

    import pagoda_physics as pp

    if pp.binary_missing_reason():
        pytest.skip(pp.binary_missing_reason())
    R, omega, zeta, S0, wg, zg = 8000, 2 * math.pi, 0.05, 0.02, 3.0 * math.pi, 0.4
    job = dict(
        job=dict(name=f"sdof_{method}", model="sdof", seed=424242, realizations=R, dt=0.005,
                 duration=30.0, output_every=100, normal=method),
        model=dict(zeta=zeta, omega=omega),
        excitation=dict(type="kanai_tajimi", units="SI", S0=S0, omega_g=wg, zeta_g=zg),
        output=dict(per_realization=False, samples=0))
    out = pp.run_job(tmp_path, job, f"sdof_{method}")
    A = np.array([[0, 1, 0, 0], [-omega ** 2, -2 * zeta * omega, -wg ** 2, -2 * zg * wg],
                  [0, 0, 0, 1], [0, 0, -wg ** 2, -2 * zg * wg]], dtype=float)
    BQB = np.zeros((4, 4))
    BQB[3, 3] = 2 * math.pi * S0
    P = linalg.solve_continuous_lyapunov(A, -BQB)
    with h5py.File(out, "r") as f:
        recorded = f.attrs["normal"]
        rms = {o: f[f"/results/{o}/rms"][0, -1] for o in ("x", "v")}
    assert (recorded.decode() if isinstance(recorded, bytes) else recorded) == method
    for o, var in (("x", P[0, 0]), ("v", P[1, 1])):
        z, _ = pp.ms_z(rms[o], var, R)
        print(f"\n{method}: var {o} {rms[o] ** 2:.6e} exact {var:.6e} z = {z:+.2f}")
        assert abs(z) < 4.0, f"{method}: {o} mean square z = {z:.2f}"


def small_sdof_job(method, block):
    return dict(
        job=dict(name=f"sdof_{method}_{block}", model="sdof", seed=97531, realizations=200, dt=0.005,
                 duration=5.0, output_every=50, normal=method, block=block),
        model=dict(zeta=0.05, omega=2 * math.pi),
        excitation=dict(type="kanai_tajimi", units="SI", S0=0.02, omega_g=3.0 * math.pi, zeta_g=0.4),
        output=dict(per_realization=True, samples=3))


@pytest.mark.quick
@pytest.mark.parametrize("method", METHODS)
def test_realizations_do_not_depend_on_the_block(tmp_path, method):
    """Blocks of 16 and of 128 realizations (on 2 threads) give bitwise the same
    per-realization statistics and histories: the generator's rare paths (the inverse
    CDF's tail, the ziggurat's sub-streams) keep a realization's noise its own. (Ensemble
    sums are summed per block and then over blocks, so /results/<obs>/mean and rms depend
    on the block size in their last bits by design; across ranks and threads at one block
    size they are bitwise equal: tests/mpi/test_decomposition.py.)"""
    import h5py
    import numpy as np

    import pagoda_physics as pp

    R = small_sdof_job(method, 16)["job"]["realizations"]
    files = [pp.run_job(tmp_path, small_sdof_job(method, block), f"b{block}") for block in (16, 128)]
    with h5py.File(files[0], "r") as a, h5py.File(files[1], "r") as b:
        names = []
        a.visititems(lambda name, obj: names.append(name) if isinstance(obj, h5py.Dataset) and (
            name.startswith("samples") or (name.startswith("results") and obj.ndim == 2 and obj.shape[1] == R))
            else None)
        assert any(n.startswith("samples") for n in names) and len(names) > 5, names
        for name in names:
            assert np.array_equal(a[name][...], b[name][...], equal_nan=True), f"{method}: {name} differs"


@pytest.mark.quick
def test_unknown_generator_is_bad_input(tmp_path):
    import pagoda_physics as pp

    if pp.binary_missing_reason():
        pytest.skip(pp.binary_missing_reason())
    cfg = tmp_path / "bad.cfg"
    cfg.write_text(pp.job_text(small_sdof_job("box_muller", 16)))
    proc = subprocess.run([str(pp.pagoda_bin()), "check", str(cfg), "--set", 'job.normal="box-muller"'],
                          capture_output=True, text=True, timeout=60)
    assert proc.returncode == 1, proc.stderr
    assert "job.normal" in proc.stderr and "box_muller" in proc.stderr, proc.stderr
    assert len(proc.stderr.strip().splitlines()) == 1, proc.stderr
