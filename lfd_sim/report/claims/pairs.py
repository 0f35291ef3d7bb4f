"""Paired statistics between two methods' cells of one case, as the claims read them.

Two methods' cells of one case share their seeds' demonstrations, start and physics, so a
claim compares them seed by seed (:mod:`lfd_sim.statistics`: McNemar's exact test on the
outcomes, the exact sign test and the median's interval on a metric).
"""

from __future__ import annotations

import math
from collections.abc import Sequence

from lfd_sim.results.episodes import EpisodeResult
from lfd_sim.statistics import PairedDifference, mcnemar_two_sided, paired_difference

#: The level of every paired test a claim's rule reads (one test per comparison named).
CLAIM_ALPHA = 0.05


def _by_seed(rows: Sequence[EpisodeResult]) -> dict[int, EpisodeResult]:
    return {r.seed: r for r in rows if not r.discarded}


def _number(r: EpisodeResult, key: str, source: str) -> float | None:
    v = getattr(r, source).get(key)
    if isinstance(v, int | float) and not isinstance(v, bool) and math.isfinite(v):
        return float(v)
    return None


def metric_difference(
    a: Sequence[EpisodeResult],
    b: Sequence[EpisodeResult],
    key: str,
    source: str = "metrics",
    successes_only: bool = False,
) -> PairedDifference | None:
    """The paired difference a - b of ``key`` on the seeds both have (and, with
    ``successes_only``, both succeeded on); None without such a seed."""
    ra, rb = _by_seed(a), _by_seed(b)
    xs, ys = [], []
    for seed in sorted(set(ra) & set(rb)):
        if successes_only and not (ra[seed].success and rb[seed].success):
            continue
        x, y = _number(ra[seed], key, source), _number(rb[seed], key, source)
        if x is not None and y is not None:
            xs.append(x)
            ys.append(y)
    return paired_difference(xs, ys)


def success_difference(
    a: Sequence[EpisodeResult], b: Sequence[EpisodeResult]
) -> tuple[int, int, float]:
    """(seeds only a succeeded on, seeds only b did, McNemar's exact two-sided p)."""
    ra, rb = _by_seed(a), _by_seed(b)
    common = sorted(set(ra) & set(rb))
    a_only = sum(ra[s].success and not rb[s].success for s in common)
    b_only = sum(rb[s].success and not ra[s].success for s in common)
    return a_only, b_only, mcnemar_two_sided(a_only, b_only)


def lower(d: PairedDifference | None, alpha: float) -> bool:
    """a's values are lower than b's by the sign test at ``alpha``."""
    return d is not None and d.p < alpha and d.a_lower > d.b_lower


def higher(d: PairedDifference | None, alpha: float) -> bool:
    """a's values are higher than b's by the sign test at ``alpha``."""
    return d is not None and d.p < alpha and d.b_lower > d.a_lower


def sign_text(d: PairedDifference | None, unit: str, fmt: str = "{:+.3g}") -> str:
    """``-2.1 /m [-3, -1.2], 40/50 lower, p = 1e-05``, or ``no pairs``."""
    if d is None:
        return "no pairs"
    return (
        f"{fmt.format(d.median)}{unit} [{fmt.format(d.low)}, {fmt.format(d.high)}], "
        f"{d.a_lower}/{d.n} lower, p = {d.p:.2g}"
    )
