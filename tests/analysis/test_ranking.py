"""Rankings: survivor means are refused when runaways differ; the paired
difference and the Wilson intervals are the ones recomputed here from the
file's own per-realization data (numpy, SciPy)."""

import h5py
import numpy as np
import pytest
from matplotlib.container import BarContainer
from scipy.stats import binomtest

from conftest import Point, sweep
from pagoda_analysis import load
from pagoda_analysis.figures import position_sweep_figure
from pagoda_analysis.points import best_positions
from pagoda_analysis.ranking import (
    RULE_DIVERGED,
    RULE_MEAN_PEAK,
    RULE_P_EXCEED,
    Z95,
    diverged_fraction,
    paired_difference,
    rank_points,
    wilson_interval,
)


def test_wilson_interval_matches_scipy():
    for k, n in ((0, 10), (1, 10), (5, 10), (10, 10), (3, 400), (37, 150)):
        ci = binomtest(k, n).proportion_ci(0.95, method="wilson")
        lo, hi = wilson_interval(k, n)
        # SciPy's exact quantile vs the engine's 1.959964: 8e-9 relative
        assert float(lo) == pytest.approx(ci.low, rel=1e-7, abs=1e-12)
        assert float(hi) == pytest.approx(ci.high, rel=1e-7)
    assert wilson_interval(0, 10)[0] == 0.0 and wilson_interval(10, 10)[1] == 1.0
    assert np.isnan(wilson_interval(1, 0)[0])


def test_paired_difference_is_numpy_recomputed():
    rng = np.random.default_rng(3)
    common = rng.normal(1.0, 0.3, 500)          # the shared noise of CRN
    a = common + rng.normal(0.0, 0.01, 500)
    b = common + 0.02 + rng.normal(0.0, 0.01, 500)
    d = paired_difference(a, b)
    diff = b - a
    assert d.mean == pytest.approx(diff.mean(), rel=1e-12)
    assert d.se == pytest.approx(diff.std(ddof=1) / np.sqrt(500), rel=1e-12)
    assert (d.lo, d.hi) == pytest.approx((d.mean - Z95 * d.se, d.mean + Z95 * d.se))
    separate = np.hypot(a.std(ddof=1), b.std(ddof=1)) / np.sqrt(500)
    assert d.se < separate / 10          # what pairing is for
    assert not d.indistinguishable
    assert paired_difference(a, a + rng.normal(0.0, 0.01, 500)).indistinguishable


def test_no_divergence_ranks_by_mean_peak_with_paired_difference(make_results):
    res = load(make_results(sweep([0.2, 0.4, 0.8], [1], lambda x, m: 1.0 + (x - 0.4) ** 2)))
    ranking = rank_points(res, "theta", range(res.n_points))
    assert ranking.rule == RULE_MEAN_PEAK and ranking.refused == ""
    assert ranking.best == 1 and ranking.runner_up == 0
    peak = res.observable("theta").peak
    diff = peak[0] - peak[1]
    assert ranking.difference.mean == pytest.approx(diff.mean(), rel=1e-12)
    assert ranking.difference.se == pytest.approx(diff.std(ddof=1) / np.sqrt(diff.size), rel=1e-12)
    assert "cannot be told apart" not in ranking.comparison()


def test_indistinguishable_points_are_said_so(make_results):
    path = make_results([Point((0.3,), mean_peak=1.0), Point((0.6,), mean_peak=1.001)])
    with h5py.File(path, "a") as h5:    # noise bigger than the 0.001 gap, not shared
        rng = np.random.default_rng(1)
        h5["/results/theta/peak"][...] = 1.0 + rng.normal(0.0, 0.05, (2, 8))
    ranking = rank_points(load(path), "theta", [0, 1])
    assert ranking.difference.indistinguishable
    assert ranking.comparison().startswith("runner-up cannot be told apart")


def test_survivor_ranking_is_refused_for_diverged_fraction(make_results):
    """Point 0 has the lowest survivor mean but lost 3 of 8 realizations."""
    points = [Point((0.3,), mean_peak=0.5, diverged=3), Point((0.6,), mean_peak=1.0),
              Point((0.9,), mean_peak=1.2, diverged=1)]
    res = load(make_results(points))
    ranking = rank_points(res, "theta", range(3))
    assert ranking.rule == RULE_DIVERGED
    assert "2 of 3 points lost realizations" in ranking.refused
    assert ranking.order == (1, 2, 0)
    ci = binomtest(0, 8).proportion_ci(0.95, method="wilson")
    assert ranking.value[1] == 0.0 and ranking.hi[1] == pytest.approx(ci.high)
    # paired difference of the runaway indicators, recomputed from the NaNs in the file
    peak = res.observable("theta").peak
    d = np.isnan(peak[2]).astype(float) - np.isnan(peak[1]).astype(float)
    assert ranking.difference.mean == pytest.approx(d.mean())
    assert ranking.difference.se == pytest.approx(d.std(ddof=1) / np.sqrt(8))


def test_survivor_ranking_is_refused_for_p_exceed(make_results):
    points = [Point((0.3,), mean_peak=0.5, diverged=1), Point((0.6,), mean_peak=1.0),
              Point((0.9,), mean_peak=2.0)]
    res = load(make_results(points, threshold=1.05))
    ranking = rank_points(res, "theta", range(3))
    assert ranking.rule == RULE_P_EXCEED and ranking.threshold == 1.05
    peak = res.observable("theta").peak
    p_exceed = (np.isnan(peak) | (peak > 1.05)).mean(axis=1)
    assert [ranking.value[p] for p in range(3)] == pytest.approx(p_exceed.tolist())
    assert p_exceed.tolist() == [1 / 8, 2 / 8, 1.0]   # the runaway counts as an exceedance
    assert ranking.order == (0, 1, 2)


def test_without_per_realization_the_paired_ci_is_unavailable(make_results):
    res = load(make_results([Point((0.3,), mean_peak=1.0), Point((0.6,), mean_peak=2.0)],
                            per_realization=False))
    ranking = rank_points(res, "theta", [0, 1])
    assert ranking.difference is None
    assert "paired CI unavailable" in ranking.comparison()


def test_load_reads_the_proportions(make_results):
    res = load(make_results([Point((0.3,), diverged=2), Point((0.6,))], threshold=1.0))
    ci = binomtest(2, 8).proportion_ci(0.95, method="wilson")
    assert res.diverged_fraction.value.tolist() == [0.25, 0.0]
    assert res.diverged_fraction.lo[0] == pytest.approx(ci.low)
    assert res.observable("theta").p_exceed.threshold == 1.0
    old = load(make_results([Point((0.3,), diverged=2)], name="old.h5", proportions=False))
    assert old.diverged_fraction is None and old.observable("theta").p_exceed is None
    fallback = diverged_fraction(old)
    assert fallback.value[0] == 0.25 and fallback.hi[0] == pytest.approx(ci.high, rel=1e-7)


def bars(ax):
    return [rect for c in ax.containers if isinstance(c, BarContainer) for rect in c]


def test_sweep_figure_shows_ranking_rule_and_diverged_fractions(sweep_file):
    res = load(sweep_file)
    best = best_positions(res, "theta")
    assert best[1].ranking.rule == RULE_MEAN_PEAK and best[2].ranking.rule == RULE_DIVERGED
    fig = position_sweep_figure(res, "theta")
    mode1, mode2, mode3 = fig.axes
    assert "runner-up" in mode1.get_title()
    assert "diverged fraction" in mode2.get_title() and "survivor means not ranked" in mode2.get_title()
    # the point whose 8 realizations all diverged is annotated, the others are not
    assert [t.get_text() for t in mode2.texts if t.get_text().startswith("div")] == ["div 100%"]
    assert not [t for t in mode1.texts if t.get_text().startswith("div")]
    for ax in fig.axes:   # every tick carries its position, on every panel
        labels = [t.get_text() for t in ax.get_xticklabels()]
        assert labels == ["0.1", "0.3", "0.6", "0.9"]
        assert all(t.get_visible() for t in ax.get_xticklabels())
