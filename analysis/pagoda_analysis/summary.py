"""Plain-text table of the per-point results, for a quick look at a run in a
terminal or a job log without drawing anything."""

from __future__ import annotations

from .load import PagodaResults
from .points import availability, format_positions, mode_values, positions_of
from .ranking import diverged_fraction


def summary_text(res: PagodaResults, obs: str) -> str:
    """A header naming the run, one row per point, and the missing count.

    Missing points show why they are missing instead of numbers, so a
    leftover zero in an unfinished point is never printed as a result. Every
    complete point shows its diverged count and fraction with the 95 % Wilson
    interval: mean_peak and peak_rms are over the survivors only.
    """
    avail = availability(res, obs)
    positions = [format_positions(positions_of(res, p)) for p in range(res.n_points)]
    width = max(len("positions"), *(len(text) for text in positions))
    rows = [_header(res, obs), _column_titles(width)]
    for point in range(res.n_points):
        rows.append(_row(res, obs, point, positions[point].ljust(width),
                         bool(avail.usable[point])))
    rows.append(avail.message() or f"all {res.n_points} points complete")
    return "\n".join(rows)


def _header(res: PagodaResults, obs: str) -> str:
    """Which file, run and observable the table describes."""
    observable = res.observable(obs)
    attrs = res.attrs
    run = ", ".join(
        f"{key} {attrs[key]}"
        for key in ("pagoda_version", "form", "integrator", "realizations", "seed")
        if key in attrs
    )
    units = f" [{observable.units}]" if observable.units else ""
    description = f" - {observable.description}" if observable.description else ""
    return (f"{res.path}: schema {res.schema_version}, {run}\n"
            f"observable {obs}{units}{description}")


def _column_titles(width: int) -> str:
    """Column names, aligned with _row; `width` fits the longest positions."""
    return (f"{'point':>5}  {'positions':<{width}}  {'mode':>4}  "
            f"{'mean_peak ± se':>24}  {'peak_rms':>10}  diverged: count fraction [95% CI]")


def _row(res: PagodaResults, obs: str, point: int, positions: str, usable: bool) -> str:
    """One point; statistics only when the point is usable (mode 0 is the
    coupled form, all modes at once)."""
    observable = res.observable(obs)
    lead = f"{point:>5}  {positions}  {int(mode_values(res)[point]):>4}  "
    if not res.complete[point]:
        return lead + f"{'incomplete':>24}"
    fraction = diverged_fraction(res)
    diverged = (f"{int(res.diverged[point]):>8} {fraction.value[point]:.3g} "
                f"[{fraction.lo[point]:.2g}, {fraction.hi[point]:.2g}]")
    if not usable:
        return lead + f"{'NaN':>24}  {'':>10}  " + diverged
    stats = f"{observable.mean_peak[point]:.4g} ± {observable.mean_peak_se[point]:.2g}"
    return lead + f"{stats:>24}  {observable.peak_rms[point]:>10.4g}  " + diverged
