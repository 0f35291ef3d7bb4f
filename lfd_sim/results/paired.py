"""Paired verdicts: every pair of methods compared on the cells they share, and one rank.

Every (case, seed) gives every method the same demonstrations, the same test start and the
same physics (common random numbers), so two methods are compared cell by cell:

- **success**: McNemar's exact test on the discordant cells (one succeeded, the other
  failed);
- **cycle time**, over the cells where both succeeded (a failed episode's time is no
  cycle), and **held-out DTW**, over the cells where both have one: the median paired
  difference with its distribution-free 95 % interval and the exact sign test
  (:func:`lfd_sim.statistics.paired_difference`).

Each of the three families of p-values (success, cycle time, DTW) is corrected over the
pairs of one table by Holm's method. The ranking rule (:data:`RANKING_RULE`, stated once
in ``docs/DEFINITIONS.md``) reads only the corrected success and cycle-time tests; DTW is
shown as an effect. A method with a cell in ``error`` (its learner raised) is not ranked:
it is listed apart with its error count. Trivial baselines (:data:`REFERENCE_LEARNERS`)
are ranked like any method and marked as references wherever a table names them.
"""

from __future__ import annotations

from collections import defaultdict
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field

from lfd_sim.results.episodes import EpisodeResult
from lfd_sim.statistics import (
    PAIRED_ALPHA,
    PairedDifference,
    holm,
    holm_of_present,
    mcnemar_two_sided,
    paired_difference,
)

#: The ranking rule of every table that ranks methods (summary, leaderboard, report).
RANKING_RULE = (
    "A is better than B when, on the cells they share (same case and seed), A's success is "
    "higher by McNemar's exact test, or A's success is not lower by that test and A's "
    "cycle time (cells both succeed) is shorter by the exact sign test; each family of tests "
    f"Holm-corrected over the table's pairs at {PAIRED_ALPHA:.0%}. Rank = 1 + the number of "
    "methods better than it; equal ranks are ties. A method with a cell in `error` is not "
    "ranked, nor one that ran on fewer of the table's (case, seed) cells than the others "
    "(a method run on seeds 0-9 only: with fewer pairs no test separates it, so it would "
    "tie at the top; the leaderboard ranks it on the cells every method has)."
)

#: Learners that learn nothing (the demos' mean, the nearest demo, the straight line):
#: references, marked as such (the names of :mod:`lfd_sim.baselines.trivial`, held equal
#: by a test).
REFERENCE_LEARNERS = ("mean-demo", "nearest-demo", "straight")

CYCLE = "cycle_time_s"
DTW = "heldout_dtw_mm"
INTENDED = "intended_dtw_mm"


def is_reference(results: Iterable[EpisodeResult]) -> bool:
    """Whether a method's cells are a trivial baseline's (its learning record names one)."""
    return any(r.learning.get("learner") in REFERENCE_LEARNERS for r in results)


@dataclass(frozen=True)
class PairVerdict:
    """Methods ``a`` and ``b`` on the cells they share.

    Attributes:
        a, b: The methods (a < b by name). cells: Shared cells (neither discarded).
        a_only, b_only: Cells where only a (only b) succeeded.
        success_p, success_p_holm: McNemar's exact two-sided p-value, and Holm's.
        cycle, cycle_p_holm: The paired cycle-time difference a - b [s] over the cells
            both succeeded (None without such a cell), and its Holm-corrected sign test.
        dtw, dtw_p_holm: The same for held-out DTW [mm], over cells where both have one.
        intended, intended_p_holm: The same for the intended-path DTW [mm] (None where
            the cells have none: demonstrations read from files).
    """

    a: str
    b: str
    cells: int
    a_only: int
    b_only: int
    success_p: float
    success_p_holm: float
    cycle: PairedDifference | None
    cycle_p_holm: float | None
    dtw: PairedDifference | None
    dtw_p_holm: float | None
    intended: PairedDifference | None = None
    intended_p_holm: float | None = None

    @property
    def success_differs(self) -> bool:
        """McNemar, Holm-corrected, separates the two success rates."""
        return self.success_p_holm < PAIRED_ALPHA

    @property
    def cycle_differs(self) -> bool:
        """The sign test, Holm-corrected, separates the two cycle times."""
        return self.cycle_p_holm is not None and self.cycle_p_holm < PAIRED_ALPHA

    @property
    def decided_by(self) -> str | None:
        """What the rule decided the pair by: ``"success"``, ``"cycle time"`` or None (a
        tie)."""
        if self.success_differs:
            return "success"
        if self.cycle_differs and self.cycle is not None:
            return "cycle time"
        return None

    @property
    def better(self) -> str | None:
        """The better of the two by :data:`RANKING_RULE`, or None (a tie)."""
        if self.success_differs:
            return self.a if self.a_only > self.b_only else self.b
        if self.cycle_differs and self.cycle is not None:
            return self.a if self.cycle.a_lower > self.cycle.b_lower else self.b
        return None


@dataclass(frozen=True)
class Comparison:
    """The pairs of one table and the ranks they give.

    Attributes:
        ranks: Rank per ranked method (:data:`RANKING_RULE`).
        broken: Error cells per method left out of the ranking (its learner raised).
        partial: Cells per method left out of the ranking because it ran on fewer of the
            table's (case, seed) cells than the others.
        references: The ranked methods that are trivial baselines.
        pairs: Every pair of ranked methods.
    """

    ranks: dict[str, int]
    broken: dict[str, int]
    references: frozenset[str]
    pairs: tuple[PairVerdict, ...]
    partial: dict[str, int] = field(default_factory=dict)

    def pair(self, a: str, b: str) -> PairVerdict | None:
        """The verdict of a pair, either way round (None if either is not ranked)."""
        first, second = sorted((a, b))
        for p in self.pairs:
            if (p.a, p.b) == (first, second):
                return p
        return None

    def separated(self) -> int:
        """Pairs the rule tells apart (one is better)."""
        return sum(p.better is not None for p in self.pairs)

    def label(self, method: str) -> str:
        """The method's name, marked ``(reference)`` for a trivial baseline."""
        return f"{method} (reference)" if method in self.references else method

    def best(self) -> list[str]:
        """The methods at rank 1, by name."""
        return sorted(m for m, r in self.ranks.items() if r == 1)


def _metric(r: EpisodeResult, key: str) -> float | None:
    v = r.metrics.get(key)
    return float(v) if isinstance(v, int | float) and not isinstance(v, bool) else None


def _pair_values(
    xs: Sequence[EpisodeResult], ys: Sequence[EpisodeResult], key: str, successes_only: bool
) -> tuple[list[float], list[float]]:
    a, b = [], []
    for x, y in zip(xs, ys, strict=True):
        if successes_only and not (x.success and y.success):
            continue
        u, v = _metric(x, key), _metric(y, key)
        if u is not None and v is not None:
            a.append(u)
            b.append(v)
    return a, b


def compare(results: Iterable[EpisodeResult]) -> Comparison:
    """Every pair of methods in ``results``, matched on (case, seed), and their ranks.

    Pooled over whatever cases ``results`` holds: pass one case's cells for a case's
    table. Discarded draws are no cells.
    """
    by_method: dict[str, dict[tuple[str, int], EpisodeResult]] = defaultdict(dict)
    errors: dict[str, int] = defaultdict(int)
    for r in results:
        if r.discarded:
            continue
        by_method[r.method][(r.case, r.seed)] = r
        errors[r.method] += r.reason == "error"
    broken = {m: n for m, n in sorted(errors.items()) if n}
    # Every method is ranked on the same cells: one that ran on fewer of them than the
    # others (seeds 0-9 of 50) is left out, unless no method ran on all.
    everywhere = set().union(*(set(c) for c in by_method.values())) if by_method else set()
    partial = {m: len(c) for m, c in sorted(by_method.items()) if set(c) != everywhere}
    if len(partial) == len(by_method):
        partial = {}
    ranked = sorted(m for m in by_method if m not in broken and m not in partial)
    raw = []
    for i, a in enumerate(ranked):
        for b in ranked[i + 1 :]:
            shared = sorted(set(by_method[a]) & set(by_method[b]))
            xs = [by_method[a][c] for c in shared]
            ys = [by_method[b][c] for c in shared]
            a_only = sum(x.success and not y.success for x, y in zip(xs, ys, strict=True))
            b_only = sum(y.success and not x.success for x, y in zip(xs, ys, strict=True))
            cycle = paired_difference(*_pair_values(xs, ys, CYCLE, successes_only=True))
            dtw = paired_difference(*_pair_values(xs, ys, DTW, successes_only=False))
            intended = paired_difference(*_pair_values(xs, ys, INTENDED, successes_only=False))
            raw.append((a, b, len(shared), a_only, b_only, cycle, dtw, intended))
    success_p = [mcnemar_two_sided(t[3], t[4]) for t in raw]
    success_holm = holm(success_p)
    cycle_holm = holm_of_present([t[5] for t in raw])
    dtw_holm = holm_of_present([t[6] for t in raw])
    intended_holm = holm_of_present([t[7] for t in raw])
    pairs = tuple(
        PairVerdict(a, b, n, ao, bo, sp, sh, cy, ch, dt, dh, it, ih)
        for (a, b, n, ao, bo, cy, dt, it), sp, sh, ch, dh, ih in zip(
            raw, success_p, success_holm, cycle_holm, dtw_holm, intended_holm, strict=True
        )
    )
    better_count = dict.fromkeys(ranked, 0)
    for p in pairs:
        winner = p.better
        if winner is not None:
            better_count[p.b if winner == p.a else p.a] += 1
    references = frozenset(m for m in ranked if is_reference(by_method[m].values()))
    return Comparison(
        ranks={m: 1 + better_count[m] for m in ranked},
        broken=broken,
        references=references,
        pairs=pairs,
        partial=partial,
    )
