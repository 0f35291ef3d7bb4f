"""The statistics every verdict uses, in one place: intervals, unpaired and paired comparisons.

The summaries, the report, the leaderboard and the gate read their intervals and tests from
here, and every test is scipy's (``scipy.stats``): nothing here computes a p-value or an
interval by its own formula.

- :func:`wilson_interval`: a success rate's Wilson score interval (``binomtest``);
- :func:`disjoint`, :func:`discrimination`: the unpaired rule, disjoint Wilson intervals;
- :func:`mcnemar_exact`: paired binary outcomes, McNemar's exact test (the binomial test on
  the discordant pairs);
- :func:`paired_shift`: a paired relative change of a metric: its median with a seeded
  percentile-bootstrap 95 % interval (``bootstrap``) and the one-sided Wilcoxon
  signed-rank p-value (``wilcoxon``).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from lfd_sim.errors import InvalidInputError

#: The share of successes at which a method counts as saturated in the discrimination line.
SATURATED_RATE = 0.95


def wilson_interval(successes: int, n: int, confidence: float = 0.95) -> tuple[float, float]:
    """Wilson score interval of a binomial proportion (95 % by default), ``(0, 1)`` for n = 0.

    Raises:
        InvalidInputError: ``successes`` outside [0, n].
    """
    if n == 0:
        return (0.0, 1.0)
    if not 0 <= successes <= n:
        raise InvalidInputError(f"successes must be in [0, {n}], got {successes}")
    from scipy import stats  # on first use: readers of results that test nothing skip it

    ci = stats.binomtest(successes, n).proportion_ci(confidence_level=confidence, method="wilson")
    # At k = 0 (k = n) the bound is exactly 0 (1); rounding would leave ~1e-17 off it.
    lo = 0.0 if successes == 0 else max(0.0, float(ci.low))
    hi = 1.0 if successes == n else min(1.0, float(ci.high))
    return (lo, hi)


def disjoint(a: tuple[float, float], b: tuple[float, float]) -> bool:
    """Whether two intervals (low, high) do not overlap: the methods they bound differ."""
    return a[1] < b[0] or b[1] < a[0]


def discrimination(counts: dict[str, tuple[int, int]]) -> tuple[int, int, list[str]]:
    """How well one case's cells tell its methods apart.

    Args:
        counts: Per method, (successes, cells).

    Returns:
        (method pairs whose Wilson 95 % intervals are disjoint, method pairs, methods at
        a success rate >= :data:`SATURATED_RATE`).
    """
    intervals = {m: wilson_interval(k, n) for m, (k, n) in counts.items()}
    names = sorted(intervals)
    pairs = [(a, b) for i, a in enumerate(names) for b in names[i + 1 :]]
    apart = sum(disjoint(intervals[a], intervals[b]) for a, b in pairs)
    saturated = [m for m in names if counts[m][1] and counts[m][0] / counts[m][1] >= SATURATED_RATE]
    return apart, len(pairs), saturated


def mcnemar_exact(lost: int, gained: int) -> float:
    """One-sided p-value of McNemar's exact test that outcomes got worse.

    Args:
        lost: Pairs that succeeded before and fail now.
        gained: Pairs that failed before and succeed now.

    Returns:
        P(at least ``lost`` of the ``lost + gained`` discordant pairs are losses) when a
        loss and a gain are equally likely; 1.0 without discordant pairs.
    """
    if lost < 0 or gained < 0:
        raise InvalidInputError(f"pair counts must be >= 0, got {lost} and {gained}")
    if lost + gained == 0:
        return 1.0
    from scipy import stats

    return float(stats.binomtest(lost, lost + gained, 0.5, alternative="greater").pvalue)


#: The level of a paired shift's one-sided Wilcoxon test (:meth:`PairedShift.exceeds`).
SHIFT_ALPHA = 0.05
#: Bootstrap resamples for a paired median's interval (seeded: the same data, the same
#: interval).
BOOTSTRAP_RESAMPLES = 9999


@dataclass(frozen=True)
class PairedShift:
    """A paired relative change ``(new - old) / old`` of one metric over n pairs.

    Attributes:
        n: Pairs. median: Median relative change (0.01 = 1 % larger now).
        low, high: Percentile-bootstrap 95 % interval of that median (seeded).
        p_larger: One-sided Wilcoxon signed-rank p-value that the values grew (1.0 where
            no value changed).
    """

    n: int
    median: float
    low: float
    high: float
    p_larger: float

    def exceeds(self, tolerance: float, alpha: float = SHIFT_ALPHA) -> bool:
        """Larger now beyond doubt and beyond ``tolerance``: the Wilcoxon test that the
        values grew is significant at ``alpha`` and the median change is more than
        ``tolerance`` (relative)."""
        return self.p_larger < alpha and self.median > tolerance

    def text(self) -> str:
        """``+2.1 % [+0.8 %, +3.0 %] (n = 8, Wilcoxon one-sided p = 0.008)``."""
        return (
            f"{self.median:+.1%} [{self.low:+.1%}, {self.high:+.1%}] "
            f"(n = {self.n}, Wilcoxon one-sided p = {self.p_larger:.2g})"
        )


def paired_shift(old: Sequence[float], new: Sequence[float]) -> PairedShift | None:
    """The paired relative change from ``old`` to ``new`` (equal lengths, pair by pair).

    Returns:
        The :class:`PairedShift`, or None without pairs.

    Raises:
        InvalidInputError: lengths differ, or an ``old`` value is not a positive number.
    """
    if len(old) != len(new):
        raise InvalidInputError(f"paired samples differ in length: {len(old)} and {len(new)}")
    if not old:
        return None
    a, b = np.asarray(old, dtype=float), np.asarray(new, dtype=float)
    if not (np.all(np.isfinite(a)) and np.all(np.isfinite(b)) and np.all(a > 0)):
        raise InvalidInputError("paired values must be finite and the old ones positive")
    from scipy import stats

    rel = (b - a) / a
    median = float(np.median(rel))
    if not np.any(rel):
        return PairedShift(len(rel), 0.0, 0.0, 0.0, 1.0)
    p = float(stats.wilcoxon(rel, zero_method="zsplit", alternative="greater").pvalue)
    if len(rel) < 2 or np.all(rel == rel[0]):
        low = high = median
    else:
        ci = stats.bootstrap(
            (rel,),
            np.median,
            n_resamples=BOOTSTRAP_RESAMPLES,
            method="percentile",
            rng=np.random.default_rng(0),
        ).confidence_interval
        low, high = float(ci.low), float(ci.high)
    return PairedShift(len(rel), median, low, high, p)
