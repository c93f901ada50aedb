"""The thesis' claims about its studies, rerun small (docs/models.md 7, the claims table).

Each test runs a job of jobs/ as it is shipped, made smaller only through --set (fewer
realizations, a shorter run), and checks the *direction* of the verdict the full job found.
Deterministic runs (free releases) are checked with a margin of several output steps;
Monte-Carlo runs by a paired difference (common random numbers: the same records at every
point) whose mean is more than 4 paired standard errors from zero. The statistics are
computed here from the per-realization datasets, independently of pagoda_analysis."""

import math
import os
import subprocess
from pathlib import Path

import h5py
import numpy as np
import pytest

import pagoda_physics

JOBS = Path(__file__).resolve().parents[2] / "jobs"


def run_shipped(tmp_path, job, *sets, timeout=300):
    """`pagoda run jobs/JOB --set ...` into tmp_path (JOB may be an absolute path); the result file."""
    reason = pagoda_physics.binary_missing_reason()
    if reason:
        pytest.skip(reason)
    Path(tmp_path).mkdir(parents=True, exist_ok=True)
    out = Path(tmp_path) / (Path(job).stem + ".h5")
    cmd = [str(pagoda_physics.pagoda_bin()), "run", str(JOBS / job), "-o", str(out), "--quiet"]
    for s in sets:
        cmd += ["--set", s]
    env = dict(os.environ, OMP_NUM_THREADS="2")
    proc = subprocess.run(cmd, env=env, capture_output=True, text=True, timeout=timeout)
    assert proc.returncode == 0, f"{' '.join(cmd)}\n{proc.stdout}\n{proc.stderr}"
    return out


def paired_z(a, b):
    """(mean, z) of the paired difference b - a over realizations finite in both (printed:
    pytest -s shows the measured numbers)."""
    ok = np.isfinite(a) & np.isfinite(b)
    d = b[ok] - a[ok]
    se = d.std(ddof=1) / math.sqrt(d.size)
    print(f"paired difference {d.mean():+.4g}, z {d.mean() / se:+.2f}, R {d.size}")
    return float(d.mean()), float(d.mean() / se)


def time_to_fraction(t, e, frac):
    """First time after the reference instant (t = 0 if E(0) > 0, else the peak of E) at which
    E <= frac of the reference energy, measured from that instant; NaN if never."""
    i = 0 if e[0] > 0.0 else int(np.argmax(e))
    below = np.nonzero(e[i:] <= frac * e[i])[0]
    return t[i + below[0]] - t[i] if below.size else math.nan


# ---------------------------------------------------------------------------------------
# Pagoda levels: the column, the total branch mass and the tuning held, only n changes
# ---------------------------------------------------------------------------------------

def check_fair_levels_design(f):
    """The study is fair by construction: every point has the same 1 m, 10 kg column, the same
    10 kg of branch mass spread over k L / n, the same total branch damping, and within a
    tuning group the same branch frequency ratio (checked on the file's coefficients)."""
    n = f["/design/model.levels"][...]
    L = f["/coefficients/column_length"][...]
    h = f["/coefficients/height"][...]
    m = f["/coefficients/mass"][...]
    C = f["/coefficients/C"][...]
    assert np.allclose(L, 1.0)
    for p, k in enumerate(n):
        assert np.allclose(h[p, :k], np.arange(1, k + 1) / k, atol=1e-9), (p, h[p])
        assert 2.0 * m[p, :k].sum() == pytest.approx(10.0, rel=1e-9)
        assert C[p, :k].sum() == pytest.approx(0.5, rel=1e-9)
    assert list(n) == [1, 2, 3, 4, 5, 1, 2, 3, 4, 5]


def test_levels_free_release_decays_faster_with_more_levels(tmp_path):
    """Figs. 3.25/3.31: released at theta0 = 1.57 rad, n = 5 loses half (detuned, tuned) and
    nine tenths (tuned) of its energy sooner than n = 1. The full 30 s job measured t50 3.03 ->
    1.72 s (detuned), 1.97 -> 1.33 s (tuned), tuned t10 5.79 -> 4.37 s; this rerun stops at 8 s
    and steps at 2e-4 s. Margin: 0.1 s (ten output steps); deterministic."""
    out = run_shipped(tmp_path, "claims_pagoda_levels_free.cfg", "job.duration=8.0", "job.dt=2.0e-4",
                      "job.output_every=50")
    with h5py.File(out, "r") as f:
        check_fair_levels_design(f)
        t = f["/time"][...]
        E = f["/samples/energy"][:, 0, :]
        t50 = [time_to_fraction(t, e, 0.5) for e in E]
        t10 = [time_to_fraction(t, e, 0.1) for e in E]
    for first in (0, 5):                                   # detuned, tuned
        assert t50[first] - t50[first + 4] > 0.1, t50
        assert all(t50[first + k] > t50[first + 4] for k in range(4)), t50
    assert t10[5] - t10[9] > 0.1, t10
    # the tuned branches dissipate faster than the detuned at every n
    assert all(t50[5 + k] < t50[k] for k in range(5)), t50


# ---------------------------------------------------------------------------------------
# Outriggers (eb_outrigger, single-mode, the SI earthquake; docs/models.md 7)
# ---------------------------------------------------------------------------------------

R_OUTRIGGER = 32   # realizations of the small reruns (the full jobs: 500 and 1000)


def tip_peaks(path):
    with h5py.File(path, "r") as f:
        return (f["/results/tip/peak"][...], f["/design/model.mode"][...],
                f["/design/model.positions"][...])


def point_of(modes, positions, mode, first_position):
    hits = [p for p in range(len(modes)) if modes[p] == mode
            and abs(positions[p, 0] - first_position) < 1e-9]
    assert len(hits) == 1, (mode, first_position)
    return hits[0]


def test_outrigger_position_per_mode_is_not_where_the_thesis_puts_it(tmp_path):
    """Fig. 3.3: the thesis' best positions (mode 2: 0.4; 3: 0.3, 0.7; 4: 0.2, 0.5; 5: 0.6,
    0.4) give a *larger* mean peak tip than this study's best (0.9; mode 5: 0.5), each by a
    paired difference > 4 SE; its mode-1 finding (0.8-0.9 best, 0.1 worst) holds."""
    out = run_shipped(tmp_path, "eb_position_sweep.cfg", f"job.realizations={R_OUTRIGGER}")
    peak, modes, pos = tip_peaks(out)
    thesis = {2: (0.4,), 3: (0.3, 0.7), 4: (0.2, 0.5), 5: (0.6, 0.4)}
    ours = {1: 0.9, 2: 0.9, 3: 0.9, 4: 0.9, 5: 0.5}
    for mode, bests in thesis.items():
        b = point_of(modes, pos, mode, ours[mode])
        for x in bests:
            d, z = paired_z(peak[b], peak[point_of(modes, pos, mode, x)])
            assert d > 0 and z > 4, (mode, x, d, z)
    d, z = paired_z(peak[point_of(modes, pos, 1, 0.9)], peak[point_of(modes, pos, 1, 0.1)])
    assert d > 0 and z > 4, (d, z)
    d, z = paired_z(peak[point_of(modes, pos, 1, 0.9)], peak[point_of(modes, pos, 1, 0.8)])
    assert d > 0 and z > 4, (d, z)


def test_five_outriggers_against_one(tmp_path):
    """Fig. 3.4, "five outriggers drastically reduce every mode": five lower mode 1 (the full job:
    -25 %) but raise mode 2 (+3 %), each by a paired difference beyond 4 SE."""
    out = run_shipped(tmp_path, "eb_one_vs_five.cfg", f"job.realizations={R_OUTRIGGER}")
    peak, modes, pos = tip_peaks(out)
    for mode, sign in ((1, -1.0), (2, +1.0)):
        d, z = paired_z(peak[point_of(modes, pos, mode, 0.9)], peak[point_of(modes, pos, mode, 0.277)])
        assert sign * z > 4, (mode, d, z)
    one = peak[point_of(modes, pos, 1, 0.9)].mean()
    five = peak[point_of(modes, pos, 1, 0.277)].mean()
    assert 0.15 < 1.0 - five / one < 0.35, (one, five)   # a moderate gain, not "no vibration"


def test_equidistant_against_clustered(tmp_path):
    """Fig. 3.5: mode 1 "exactly the same" (here within 1 %); mode 2 the thesis finds the
    equidistant layout worse, here it is better by a paired difference beyond 4 SE."""
    out = run_shipped(tmp_path, "eb_equidistant.cfg", f"job.realizations={R_OUTRIGGER}")
    peak, modes, pos = tip_peaks(out)
    eq = {m: peak[point_of(modes, pos, m, 0.166)] for m in (1, 2)}
    cl = {m: peak[point_of(modes, pos, m, 0.277)] for m in (1, 2)}
    assert abs(eq[1].mean() / cl[1].mean() - 1.0) < 0.01
    d, z = paired_z(eq[2], cl[2])
    assert d > 0 and z > 4, (d, z)


LEVELS_1_AND_5 = """sweep: { zip: { model: {
  levels = [1, 5, 1, 5];
  level: {
    height = ([1.0], [0.2, 0.4, 0.6, 0.8, 1.0], [1.0], [0.2, 0.4, 0.6, 0.8, 1.0]);
    mass = ([5.0], [1.0], [5.0], [1.0]);
    K = ([50.0], [10.0], [0.0], [0.7080351]);
    C = ([0.5], [0.1], [0.5], [0.1]);
  }; }; }; };
output: { per_realization = true; samples = 0; };
"""


def test_levels_earthquake_more_levels_help_only_detuned_branches(tmp_path):
    """Figs. 3.28-3.29 under the earthquake, the shipped job's n = 1 and n = 5 points of each
    tuning (its sweep cut to those four, 15 s instead of 30 s, the same 400 records): with
    detuned branches five levels lower the mean peak tilt (full job: -0.0276 rad, 95 % CI
    +-0.0100, z = -5.4) by a paired difference beyond 4 SE; with tuned branches five levels do
    not do better than one (full job: +0.0051 +- 0.0032 rad), i.e. z > -4; tuning halves the
    peak at either n (z < -4)."""
    text = (JOBS / "claims_pagoda_levels_earthquake.cfg").read_text()
    cfg = Path(tmp_path) / "claims_pagoda_levels_earthquake.cfg"
    cfg.write_text(text[:text.index("\nsweep:")] + "\n" + LEVELS_1_AND_5)
    out = run_shipped(tmp_path, cfg, "job.duration=15.0")
    with h5py.File(out, "r") as f:
        assert list(f["/design/model.levels"][...]) == [1, 5, 1, 5]
        assert not f["/results/diverged"][...].any()
        peak = f["/results/theta/peak"][...]
    d, z = paired_z(peak[0], peak[1])
    assert z < -4, ("detuned", d, z)
    d, z = paired_z(peak[2], peak[3])
    assert z > -4, ("tuned", d, z)
    for detuned, tuned in ((0, 2), (1, 3)):
        d, z = paired_z(peak[detuned], peak[tuned])
        assert z < -4 and peak[tuned].mean() < 0.7 * peak[detuned].mean(), (detuned, d, z)


# ---------------------------------------------------------------------------------------
# Single branches (pendulum_branch), the Y-branch (ybranch), the MR damper (timoshenko_mr)
# ---------------------------------------------------------------------------------------

def test_branch_length_is_an_optimum_not_shortest_best(tmp_path):
    """Figs. 3.21-3.22 ("the amplitude is reduced for small lengths and grows with the
    length"): under the earthquake one branch at 0.5 m keeps the mean peak tilt below 0.1,
    0.2, 0.3 m and below 0.7, 0.9 m, each by a paired difference > 4 SE (64 of the job's 100
    records; the full job: 0.141 rad at 0.5 m against 0.247 at 0.1 m)."""
    out = run_shipped(tmp_path, "pendulum_branch_length_sweep.cfg", "job.realizations=64")
    with h5py.File(out, "r") as f:
        L = f["/design/model.branch.length"][:, 0]
        peak = f["/results/phi/peak"][...]
    best = int(np.argmin(np.abs(L - 0.5)))
    assert int(np.argmin(peak.mean(axis=1))) == best
    for i in range(len(L)):
        if abs(L[i] - 0.4) > 1e-9 and i != best:
            d, z = paired_z(peak[best], peak[i])
            assert z > 4, (L[i], d, z)


def test_earthquake_first_branch_helps_and_a_third_hurts(tmp_path):
    """Fig. 3.20 ("the reduction grows with the number of branches"): jobs/
    pendulum_branch_earthquake.cfg, the tuned branch design held, 0-3 branches, the same
    records at every point. Full job (R = 2000): one branch lowers the mean peak tilt by
    0.0848 rad (z -68), a second changes it by -0.0006 +- 0.0009 (z -1.3, undecided), a
    third raises it by +0.0116 +- 0.0008 (z +30). At R = 400 the first and the last steps
    are still beyond 4 paired SE."""
    out = run_shipped(tmp_path, "pendulum_branch_earthquake.cfg", "job.realizations=400", "output.samples=0")
    with h5py.File(out, "r") as f:
        assert list(f["/design/model.branches"][...]) == [0, 1, 2, 3]
        peak = f["/results/phi/peak"][...]
    _, z_first = paired_z(peak[0], peak[1])
    _, z_third = paired_z(peak[2], peak[3])
    assert z_first < -4.0, "one tuned branch no longer lowers the peak tilt"
    assert z_third > 4.0, "a third branch no longer raises the peak tilt over two"


def test_tuned_branches_suppress_galloping(tmp_path):
    """Figs. 3.17-3.19 (branches reduce the wind-induced swing, "about 75 %" with two): the
    bare column gallops to 0.197 rad, one to three tuned branches hold max |phi| after 40 s
    below 1e-4 rad (measured 1.8e-8, 1.5e-7, 1.2e-6). Deterministic (steady wind)."""
    out = run_shipped(tmp_path, "pendulum_branch_wind.cfg")
    with h5py.File(out, "r") as f:
        t = f["/time"][...]
        phi = f["/samples/phi"][:, 0, :]
        assert list(f["/design/model.branches"][...]) == [0, 1, 2, 3]
    late = np.abs(phi[:, t >= 40.0]).max(axis=1)
    assert 0.15 < late[0] < 0.25, late
    assert (late[1:] < 1e-4).all(), late


def test_ybranch_dissipates_about_30_percent_per_oscillation(tmp_path):
    """Theckes et al. (thesis 1.4.2): "typically 30 % of the energy dissipated in one
    oscillation". At Gamma = 0.2, Omega = 2, xi_b = 0.2 the second and third trunk periods
    each dissipate 30 % +- 2 % of the energy they start with (measured 30.3 %, 28.6 %); the
    first, from rest of the branch, 21 %. Deterministic."""
    out = run_shipped(tmp_path, "ybranch_theckes.cfg")
    with h5py.File(out, "r") as f:
        t = f["/time"][...]
        xi = f["/design/model.xi_b"][...]
        E = f["/samples/energy"][int(np.argmin(np.abs(xi - 0.2))), 0, :]
    idx = [int(np.argmin(np.abs(t - k * 2.0 * np.pi))) for k in range(4)]
    e = E[idx]
    share = 1.0 - e[1:] / e[:-1]
    assert abs(share[1] - 0.30) < 0.02 and abs(share[2] - 0.30) < 0.02, share
    assert share[0] < share[1], share


def test_mf_9000_controls_displacement_not_acceleration(tmp_path):
    """Fig. 3.10 ("MF ~ 9000 controls best"), with the default Bouc-Wen preset large_scale
    (gamma = beta = 164 m^-2; Table 3.4 as printed gives the same verdict): against the
    uncontrolled structure (MF = 1e-6), MF = 9000 lowers the peak y_top (full job, 1000
    records, dt = 0.25 ms: -1.085 +- 0.020 m, z -107) but raises the peak a_top (+2.97 +-
    0.06 m/s^2, z +105). 6 records here, each |z| > 4. (MF = 1 lowers both in the full job,
    z -73 and -50.)"""
    out = run_shipped(tmp_path, "mr_mf_sweep.cfg", "job.realizations=6")
    with h5py.File(out, "r") as f:
        MF = f["/design/model.damper.MF"][...]
        y = f["/results/y_top/peak"][...]
        a = f["/results/a_top/peak"][...]
    off, big = (int(np.argmin(np.abs(np.log(MF / v)))) for v in (1e-6, 9000.0))
    assert paired_z(y[off], y[big])[1] < -4
    assert paired_z(a[off], a[big])[1] > 4


def test_lyapunov_law_is_not_better_than_passive_off_at_mf_1000(tmp_path):
    """The thesis' Lyapunov semi-active law "has been adequate" (l. 1558): in the shipped
    strategies job (coupled modes 1-3, MF = 1000, default Bouc-Wen preset, 1-kHz controller)
    it is worse than simply leaving the damper at 0 V under every objective. Full job, 1000
    records, paired against passive_off: peak y_top +3.2e-4 m (z +12.8), peak a_top
    +0.41 m/s^2 (z +14.3), peak structural energy +0.016 MJ (z +25.6), energy dissipated
    -0.078 MJ (z -46.9). Here 64 records and the two points: the energy and the dissipation,
    the two with the largest margins (expected z about +6.5 and -12), each |z| > 4."""
    out = run_shipped(tmp_path, "mr_strategies.cfg", "job.realizations=64",
                      'sweep.control=["passive_off", "lyapunov"]')
    with h5py.File(out, "r") as f:
        law = [c.decode() if isinstance(c, bytes) else str(c) for c in f["/design/model.control"][...]]
        energy = f["/results/energy/peak"][...]
        dissipated = f["/results/dissipated/final"][...]
    off, lyap = law.index("passive_off"), law.index("lyapunov")
    assert paired_z(energy[off], energy[lyap])[1] > 4
    assert paired_z(dissipated[off], dissipated[lyap])[1] < -4


def test_five_outriggers_lose_to_one_at_equal_total_damping(tmp_path):
    """Fig. 3.4's question with the total damping held: five outriggers of C_d/5 each
    (4e4 N s/m) against one of 2e5 at 0.9, the same records (same seed and realization index
    in both runs, the same step per mode): five are worse in mode 1 (full study, R = 200:
    +11.4 %, z +30) and mode 2 (+26.5 %, z +31); here 32 records, z > 4."""
    one = run_shipped(tmp_path / "one", "eb_one_vs_five.cfg", f"job.realizations={R_OUTRIGGER}")
    five = run_shipped(tmp_path / "five", "eb_one_vs_five.cfg", f"job.realizations={R_OUTRIGGER}",
                       "model.C_d=4.0e4")
    p1, modes, pos = tip_peaks(one)
    p5, modes5, pos5 = tip_peaks(five)
    assert np.array_equal(modes, modes5) and np.allclose(pos, pos5, equal_nan=True)
    for mode in (1, 2):
        d, z = paired_z(p1[point_of(modes, pos, mode, 0.9)], p5[point_of(modes, pos, mode, 0.277)])
        assert d > 0 and z > 4, (mode, d, z)
