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
  signed-rank p-value (``wilcoxon``);
- :func:`mcnemar_two_sided`: whether two methods' paired outcomes differ (the two-sided
  binomial test on the discordant pairs);
- :func:`paired_difference`: the paired difference of a metric between two methods: its
  median, the median's distribution-free 95 % interval (``quantile_test``'s, from the
  order statistics) and the two-sided exact sign test (``binomtest`` on the pairs that
  differ);
- :func:`median_interval`: one sample's median with the same distribution-free interval;
- :func:`holm`: Holm's step-down correction of a family of p-values (statsmodels'
  ``multipletests``);
- :func:`rank_correlation`: Spearman's rank correlation of two samples and its p-value
  (``spearmanr``).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from functools import lru_cache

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


#: The level of every paired verdict (after Holm's correction over a table's pairs).
PAIRED_ALPHA = 0.05


def mcnemar_two_sided(a_only: int, b_only: int) -> float:
    """Two-sided p-value of McNemar's exact test that two methods' success rates differ.

    Args:
        a_only: Paired cells (same case, seed) where the first method succeeded and the
            second failed.
        b_only: Cells where the second succeeded and the first failed.

    Returns:
        The binomial test's p-value of ``a_only`` among the discordant pairs at 1/2; 1.0
        without discordant pairs.
    """
    if a_only < 0 or b_only < 0:
        raise InvalidInputError(f"pair counts must be >= 0, got {a_only} and {b_only}")
    if a_only + b_only == 0:
        return 1.0
    from scipy import stats

    return float(stats.binomtest(a_only, a_only + b_only, 0.5).pvalue)


@dataclass(frozen=True)
class PairedDifference:
    """The paired difference ``a - b`` of one metric over n pairs (same case and seed).

    Attributes:
        n: Pairs. median: Median of the differences, in the metric's unit.
        low, high: Distribution-free 95 % interval of that median (the order statistics
            that scipy's ``quantile_test`` gives for the 0.5 quantile).
        a_lower: Pairs where a's value is the lower. b_lower: where b's is.
        p: Two-sided exact sign test (binomial test of ``a_lower`` among the pairs that
            differ, at 1/2); 1.0 where no pair differs.
        relative: ``median`` over the median of b's values (0.05: a is 5 % larger), or
            None where that median is 0.
    """

    n: int
    median: float
    low: float
    high: float
    a_lower: int
    b_lower: int
    p: float
    relative: float | None

    def text(self, unit: str, fmt: str = "{:+.2f}") -> str:
        """``-0.60 s [-0.71, -0.52] (201/235 lower, sign test p = 3e-27)``."""
        return (
            f"{fmt.format(self.median)} {unit} [{fmt.format(self.low)}, {fmt.format(self.high)}] "
            f"({self.a_lower}/{self.n} lower, sign test p = {self.p:.2g})"
        )


@lru_cache(maxsize=1024)
def _median_ranks(n: int, confidence: float) -> tuple[int | None, int | None]:
    """The order statistics (0-based ranks) that bound the median's interval of any n
    values: ``quantile_test``'s interval of the ranks 0..n-1 themselves. The interval is
    formed by order statistics, so it depends on n only (checked against scipy on data
    with ties by ``tests/test_statistics.py``); None where scipy leaves a bound open."""
    from scipy import stats

    ranks = np.arange(n, dtype=float)
    ci = stats.quantile_test(ranks, q=float(np.median(ranks)), p=0.5).confidence_interval(
        confidence
    )
    low = int(ci.low) if np.isfinite(ci.low) else None
    high = int(ci.high) if np.isfinite(ci.high) else None
    return low, high


def median_interval(
    values: Sequence[float] | np.ndarray, confidence: float = 0.95
) -> tuple[float, float]:
    """A distribution-free interval of one sample's median: the order statistics of
    ``scipy.stats.quantile_test``'s interval for the 0.5 quantile; the sample's range for
    fewer than 2 values.

    Where the sample is too small for the confidence asked (n < 6 at 95 %), scipy leaves a
    bound open: that bound is the sample's extreme value, and the interval says less than
    95 %.

    Raises:
        InvalidInputError: no values, or a value is not finite.
    """
    v = np.asarray(values, dtype=float)
    if v.size == 0 or not np.all(np.isfinite(v)):
        raise InvalidInputError("a median's interval needs finite values")
    if v.size < 2 or np.all(v == v[0]):
        return (float(v.min()), float(v.max()))
    ordered = np.sort(v)
    low, high = _median_ranks(int(v.size), float(confidence))
    return (
        float(ordered[0] if low is None else ordered[low]),
        float(ordered[-1] if high is None else ordered[high]),
    )


def paired_difference(a: Sequence[float], b: Sequence[float]) -> PairedDifference | None:
    """The paired difference ``a - b`` (equal lengths, pair by pair).

    Returns:
        The :class:`PairedDifference`, or None without pairs.

    Raises:
        InvalidInputError: lengths differ, or a value is not finite.
    """
    if len(a) != len(b):
        raise InvalidInputError(f"paired samples differ in length: {len(a)} and {len(b)}")
    if not len(a):
        return None
    x, y = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    if not (np.all(np.isfinite(x)) and np.all(np.isfinite(y))):
        raise InvalidInputError("paired values must be finite")
    d = x - y
    a_lower, b_lower = int(np.sum(d < 0)), int(np.sum(d > 0))
    if a_lower + b_lower == 0:
        p = 1.0
    else:
        from scipy import stats

        p = float(stats.binomtest(a_lower, a_lower + b_lower, 0.5).pvalue)
    median = float(np.median(d))
    low, high = median_interval(d)
    scale = float(np.median(y))
    return PairedDifference(
        n=len(d),
        median=median,
        low=low,
        high=high,
        a_lower=a_lower,
        b_lower=b_lower,
        p=p,
        relative=median / scale if scale else None,
    )


def holm_of_present(diffs: Sequence[PairedDifference | None]) -> list[float | None]:
    """:func:`holm` over the sign tests of the differences that exist (one family), in
    order; None where a difference is None (no pairs)."""
    adjusted = iter(holm([d.p for d in diffs if d is not None]))
    return [None if d is None else next(adjusted) for d in diffs]


def holm(pvalues: Sequence[float]) -> list[float]:
    """Holm's step-down adjusted p-values of one family of tests (statsmodels'
    ``multipletests``, ``method="holm"``), in the order given; [] for no tests."""
    if not len(pvalues):
        return []
    import gc

    from statsmodels.stats.multitest import multipletests

    # multipletests' Holm branch calls gc.collect(), which walks every live object (0.07 s
    # a call beside a results file's episodes); frozen objects are not walked.
    gc.freeze()
    try:
        adjusted = multipletests(list(pvalues), method="holm")[1]
    finally:
        gc.unfreeze()
    return [float(p) for p in adjusted]


def rank_correlation(x: Sequence[float], y: Sequence[float]) -> tuple[float, float] | None:
    """Spearman's rank correlation of paired samples ``x`` and ``y`` and its two-sided
    p-value (``scipy.stats.spearmanr``); None with fewer than 3 pairs or a constant sample
    (no rank order to correlate)."""
    if len(x) != len(y):
        raise InvalidInputError(f"samples of {len(x)} and {len(y)} values are not paired")
    if len(x) < 3 or len(set(x)) < 2 or len(set(y)) < 2:
        return None
    from scipy import stats

    result = stats.spearmanr(x, y)
    return float(result.statistic), float(result.pvalue)
