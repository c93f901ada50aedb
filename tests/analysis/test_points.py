"""Point selection: missing points, best position per mode, configurations."""

import numpy as np
import pytest

from conftest import Point, sweep
from pagoda_analysis import load
from pagoda_analysis.points import (
    mode_values,
    outrigger_counts,
    positions_of,
    availability,
    best_positions,
    configuration_labels,
    configurations,
    default_observable,
    single_outrigger_points,
)


def test_best_position_per_mode(sweep_file):
    res = load(sweep_file)
    best = best_positions(res, "theta")
    assert {m: b.position for m, b in best.items()} == {1: 0.6, 2: 0.3, 3: 0.9}
    assert best[2].mean_peak == pytest.approx(3.0)
    assert positions_of(res, best[3].point) == (0.9,) and mode_values(res)[best[3].point] == 3


def test_best_position_ignores_the_traps(sweep_file):
    """The designed file is only a test of the exclusion rule if a naive
    argmin over all points would pick the incomplete zero or the
    two-outrigger point."""
    res = load(sweep_file)
    naive = int(np.nanargmin(res.observable("theta").mean_peak))
    assert outrigger_counts(res)[naive] == 2 or not res.complete[naive]
    mode1 = np.flatnonzero((mode_values(res) == 1) & (outrigger_counts(res) == 1))
    naive1 = mode1[np.argmin(res.observable("theta").mean_peak[mode1])]
    assert positions_of(res, naive1) == (0.9,)
    assert best_positions(res, "theta")[1].position == 0.6


def test_best_position_tie_goes_to_first(make_results):
    res = load(make_results(sweep([0.2, 0.4, 0.8], [1], lambda x, m: 1.0 if x > 0.3 else 2.0)))
    assert best_positions(res, "theta")[1].position == 0.4


def test_mode_without_usable_point_has_no_best(make_results):
    points = [Point((0.5,), mode=1), Point((0.5,), mode=2, complete=False)]
    assert set(best_positions(load(make_results(points)), "theta")) == {1}


def test_availability_counts_missing(sweep_file):
    res = load(sweep_file)
    avail = availability(res, "theta")
    assert avail.n_missing == 2
    assert avail.message() == "2 of 13 points missing (1 incomplete, 1 with NaN statistics)"
    single = availability(res, "theta", single_outrigger_points(res))
    assert len(single.points) == 12 and single.n_missing == 2


def test_nan_standard_error_counts_as_missing(make_results):
    points = [Point((0.5,), se=np.nan), Point((0.7,))]
    avail = availability(load(make_results(points)), "theta")
    assert avail.usable.tolist() == [False, True]
    assert avail.nan_stats.tolist() == [True, False]


def test_configurations_in_sweep_order(make_results):
    five = (0.277, 0.379, 0.481, 0.583, 0.65)
    points = [Point(five, mode=1), Point((0.9,), mode=1), Point(five, mode=2),
              Point((0.9,), mode=2)]
    configs = configurations(load(make_results(points)))
    assert configs == [five, (0.9,)]
    assert configuration_labels(configs) == ["5 @ 0.277\u20130.65", "1 @ 0.9"]


def test_labels_spell_out_layouts_with_equal_ends():
    equidistant = (0.1, 0.3, 0.5, 0.7, 0.9)
    clustered = (0.1, 0.2, 0.3, 0.4, 0.9)
    labels = configuration_labels([equidistant, clustered, (0.5,)])
    assert labels == ["5 @ 0.1, 0.3, 0.5, 0.7, 0.9", "5 @ 0.1, 0.2, 0.3, 0.4, 0.9", "1 @ 0.5"]


def test_labels_stay_unique_beyond_print_precision():
    labels = configuration_labels([(0.30001,), (0.30002,)])
    assert len(set(labels)) == 2


def test_default_observable(make_results):
    assert default_observable(load(make_results([Point((0.5,))]))) == "theta"
    coupled = load(make_results([Point((0.5,), mode=0)], form="coupled"))
    assert default_observable(coupled) == "q1"
