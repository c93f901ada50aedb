"""Ranking design points without survivor bias, with the uncertainty of the
comparison that decides them (the same rules as `pagoda info`).

* When every candidate kept all its realizations, points are ranked by
  mean_peak, and the best is compared with the runner-up by the *paired*
  difference mean_r(peak_runnerup[r] - peak_best[r]): with common random
  numbers realization r of every point saw the same noise, so most of the noise
  cancels and the paired standard error is much smaller than the two separate
  ones combined.
* When some candidate lost realizations to divergence, its mean_peak is a mean
  over the survivors, which flatters the designs that run away most; such a
  ranking is refused. The points are ranked instead by p_exceed (P(max |y| >
  threshold) over all realizations, a runaway counting as an exceedance) when
  the run set output.exceedance for the observable, else by the diverged
  fraction, each with its 95 % Wilson interval.

The returned Ranking says which rule was used and why.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Optional, Sequence

import numpy as np

from .load import PagodaResults, Proportion

#: The two-sided 95 % normal quantile, as the engine uses it (core/binomial.h).
Z95 = 1.959964

RULE_MEAN_PEAK = "mean_peak"
RULE_P_EXCEED = "p_exceed"
RULE_DIVERGED = "diverged_fraction"


def wilson_interval(k, n, z: float = Z95):
    """Wilson score interval of k successes in n trials (arrays broadcast):
    centre (p + z²/2n) / (1 + z²/n), half-width z sqrt(p(1-p)/n + z²/4n²) /
    (1 + z²/n), clipped to [0, 1]; exactly 0 (1) at k = 0 (k = n)."""
    k = np.asarray(k, dtype=float)
    n = np.asarray(n, dtype=float)
    with np.errstate(invalid="ignore", divide="ignore"):
        p = k / n
        denom = 1.0 + z * z / n
        centre = (p + z * z / (2.0 * n)) / denom
        half = z * np.sqrt(p * (1.0 - p) / n + z * z / (4.0 * n * n)) / denom
    lo = np.where(k == 0, 0.0, np.maximum(0.0, centre - half))
    hi = np.where(k == n, 1.0, np.minimum(1.0, centre + half))
    bad = ~(n > 0) | (k < 0) | (k > n)
    return np.where(bad, np.nan, lo), np.where(bad, np.nan, hi)


def diverged_fraction(res: PagodaResults) -> Proportion:
    """/results/diverged_fraction, or the same numbers from /results/diverged
    for a file written before the fraction was stored."""
    if res.diverged_fraction is not None:
        return res.diverged_fraction
    R = int(res.attrs.get("realizations", 0))
    lo, hi = wilson_interval(res.diverged, R)
    value = res.diverged / R if R > 0 else np.full(res.n_points, np.nan)
    return Proportion(value=np.asarray(value, dtype=float), lo=lo, hi=hi)


@dataclass(frozen=True)
class PairedDifference:
    """mean over realizations of other[r] - best[r], its standard error and
    the 95 % interval mean ± Z95·se, over the n realizations where both are
    finite."""

    mean: float
    se: float
    lo: float
    hi: float
    n: int

    @property
    def indistinguishable(self) -> bool:
        """The interval contains 0: the data cannot tell the two points apart."""
        return not (self.lo > 0.0 or self.hi < 0.0)

    def text(self) -> str:
        """'+2.8e-05 (95% CI [2.7e-05, 2.9e-05])', with 'cannot be told apart'
        in front when the interval contains 0."""
        ci = f"{self.mean:+.2g} (95% CI [{self.lo:.2g}, {self.hi:.2g}])"
        return f"cannot be told apart: {ci}" if self.indistinguishable else ci


def paired_difference(best: np.ndarray, other: np.ndarray, z: float = Z95) -> PairedDifference:
    """The paired difference other - best of two per-realization arrays."""
    best = np.asarray(best, dtype=float)
    other = np.asarray(other, dtype=float)
    both = ~np.isnan(best) & ~np.isnan(other)
    d = other[both] - best[both]
    n = int(d.size)
    mean = float(d.mean()) if n else float("nan")
    se = float(d.std(ddof=1) / np.sqrt(n)) if n > 1 else float("nan")
    return PairedDifference(mean=mean, se=se, lo=mean - z * se, hi=mean + z * se, n=n)


@dataclass(frozen=True)
class Ranking:
    """How a set of candidate points was ranked, and its outcome.

    `rule` is RULE_MEAN_PEAK, RULE_P_EXCEED or RULE_DIVERGED; `refused` says
    why a mean_peak ranking was refused ("" when it was used). `order` holds
    the candidates best first. `value`, `lo`, `hi` are the ranked statistic of
    each candidate (for mean_peak lo/hi are mean ± Z95·se). `difference` is the
    paired difference runner-up - best, None without a runner-up or without
    per-realization values.
    """

    rule: str
    order: tuple
    value: dict
    lo: dict
    hi: dict
    difference: Optional[PairedDifference]
    refused: str = ""
    threshold: Optional[float] = None

    @property
    def best(self) -> Optional[int]:
        return self.order[0] if self.order else None

    @property
    def runner_up(self) -> Optional[int]:
        return self.order[1] if len(self.order) > 1 else None

    @property
    def statistic(self) -> str:
        """The ranked statistic as text, e.g. 'P(|theta| > 0.02)'."""
        if self.rule == RULE_P_EXCEED:
            return f"P(peak > {self.threshold:g})"
        if self.rule == RULE_DIVERGED:
            return "diverged fraction"
        return "mean peak"

    def comparison(self) -> str:
        """The best against the runner-up, for titles and reports."""
        if self.runner_up is None:
            return "no runner-up"
        if self.difference is None:
            return "paired CI unavailable (no per-realization peaks)"
        return f"runner-up {self.difference.text()}"


def rank_points(res: PagodaResults, obs: str, points: Sequence[int]) -> Ranking:
    """Rank the complete points among `points` (ties: first in sweep order)."""
    observable = res.observable(obs)
    candidates = [int(p) for p in points if res.complete[int(p)]]
    peaks = observable.peak
    n_diverging = sum(1 for p in candidates if res.diverged[p] > 0)
    if n_diverging == 0:
        mean, se = observable.mean_peak, observable.mean_peak_se
        usable = [p for p in candidates if np.isfinite(mean[p])]
        order = tuple(sorted(usable, key=lambda p: mean[p]))
        return Ranking(
            rule=RULE_MEAN_PEAK, order=order,
            value={p: float(mean[p]) for p in order},
            lo={p: float(mean[p] - Z95 * se[p]) for p in order},
            hi={p: float(mean[p] + Z95 * se[p]) for p in order},
            difference=(paired_difference(peaks[order[0]], peaks[order[1]])
                        if peaks is not None and len(order) > 1 else None))
    refused = (f"{n_diverging} of {len(candidates)} points lost realizations to divergence: "
               "a ranking on survivors is not meaningful")
    prop = observable.p_exceed
    rule = RULE_P_EXCEED if prop is not None else RULE_DIVERGED
    if prop is None:
        prop = diverged_fraction(res)
    usable = [p for p in candidates if np.isfinite(prop.value[p])]
    order = tuple(sorted(usable, key=lambda p: prop.value[p]))

    def counts(p: int) -> np.ndarray:
        """Realization r counts: diverged, or its peak above the threshold."""
        over = np.isnan(peaks[p])
        if rule == RULE_P_EXCEED:
            over |= peaks[p] > prop.threshold
        return over.astype(float)

    difference = (paired_difference(counts(order[0]), counts(order[1]))
                  if peaks is not None and len(order) > 1 else None)
    return Ranking(rule=rule, order=order,
                   value={p: float(prop.value[p]) for p in order},
                   lo={p: float(prop.lo[p]) for p in order},
                   hi={p: float(prop.hi[p]) for p in order},
                   difference=difference, refused=refused, threshold=prop.threshold)
