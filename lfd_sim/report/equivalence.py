"""Equal verdicts: whether two results directories of the same cells conclude the same.

The rule a change that is not bit-identical (a faster fit, another platform) is held to
(``docs/DEFINITIONS.md``, "Equal verdicts"), cell by cell on the (case, seed, method) cells
both directories hold:

- the chosen K is identical in >= :data:`SAME_K` of the cells that chose a K (by a search
  or by a learner's own rule, :func:`chosen_k`), and within 2 in >= :data:`NEAR_K`;
- success flips in <= :data:`FLIPS` of the cells, and no method's success rate on a case
  leaves its old Wilson 95 % interval;
- per method and case, the paired median relative change is <= :data:`CYCLE_SHIFT` in cycle
  time (cells both succeed) and <= :data:`DTW_SHIFT` in held-out DTW;
- every suite rank of the leaderboard is unchanged.

Each rule is reported with its numbers, and which (case, method) broke it.
"""

from __future__ import annotations

from collections import defaultdict
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path

from lfd_sim.errors import InvalidInputError
from lfd_sim.report.leaderboard import suite_rows
from lfd_sim.results.episodes import EpisodeResult
from lfd_sim.results.gate import read_results
from lfd_sim.statistics import paired_shift, wilson_interval

SAME_K, NEAR_K, FLIPS = 0.90, 0.98, 0.02
CYCLE_SHIFT, DTW_SHIFT = 0.01, 0.02


@dataclass
class Equivalence:
    """The table of :func:`compare_directories`: one line per rule, and what broke it.

    Attributes:
        cells: Cells both directories hold (discarded draws out).
        lines: ``(rule, measured, holds)`` per rule.
        broken: Per rule, the (case, method) or method that broke it.
    """

    cells: int
    lines: list[tuple[str, str, bool]] = field(default_factory=list)
    broken: dict[str, list[str]] = field(default_factory=dict)

    @property
    def holds(self) -> bool:
        """Every rule holds."""
        return all(ok for _, _, ok in self.lines)

    def markdown(self) -> str:
        """The table, then each broken rule's cases."""
        out = [
            f"Equal verdicts over {self.cells} shared cells:",
            "",
            "| rule | measured | holds |",
            "|---|---|---|",
        ]
        out += [
            f"| {rule} | {measured} | {'yes' if ok else 'NO'} |"
            for rule, measured, ok in self.lines
        ]
        for rule, where in self.broken.items():
            if where:
                out.append(
                    f"\n{rule}: " + ", ".join(where[:20]) + (" ..." if len(where) > 20 else "")
                )
        return "\n".join(out) + "\n"


def chosen_k(r: EpisodeResult) -> int | None:
    """The K a cell chose: by a criterion's search, or by a learner's own rule (gmr-bic,
    dp-gmm, cv-ll); None for a method that chooses none."""
    k = r.learning.get("n_components")
    chose = r.learning.get("criterion") is not None or r.learning.get("learner") is not None
    return int(k) if chose and isinstance(k, int | float) else None


def compare_results(old: Sequence[EpisodeResult], new: Sequence[EpisodeResult]) -> Equivalence:
    """The equal-verdicts table of two sets of cells (see the module)."""
    before = {r.key: r for r in old if not r.discarded}
    after = {r.key: r for r in new if not r.discarded}
    shared = sorted(set(before) & set(after))
    if not shared:
        raise InvalidInputError("the two results share no cell")
    table = Equivalence(cells=len(shared))
    ks: list[tuple[int, int]] = []
    for c in shared:
        k_old, k_new = chosen_k(before[c]), chosen_k(after[c])
        if k_old is not None and k_new is not None:
            ks.append((k_old, k_new))
    same = sum(a == b for a, b in ks) / len(ks) if ks else 1.0
    near = sum(abs(a - b) <= 2 for a, b in ks) / len(ks) if ks else 1.0
    table.lines.append(
        (f"chosen K identical >= {SAME_K:.0%}", f"{same:.1%} of {len(ks)}", same >= SAME_K)
    )
    table.lines.append((f"chosen K within 2 >= {NEAR_K:.0%}", f"{near:.1%}", near >= NEAR_K))
    flips = [c for c in shared if before[c].success != after[c].success]
    share = len(flips) / len(shared)
    table.lines.append(
        (f"success flips <= {FLIPS:.0%}", f"{len(flips)} ({share:.2%})", share <= FLIPS)
    )
    groups: dict[tuple[str, str], list[tuple[EpisodeResult, EpisodeResult]]] = defaultdict(list)
    for c in shared:
        groups[(before[c].case, before[c].method)].append((before[c], after[c]))
    left: list[str] = []
    cycle_moved: list[str] = []
    dtw_moved: list[str] = []
    for (case, method), pairs in sorted(groups.items()):
        k_old = sum(a.success for a, _ in pairs)
        k_new = sum(b.success for _, b in pairs)
        low, high = wilson_interval(k_old, len(pairs))
        if not low <= k_new / len(pairs) <= high:
            left.append(f"{case} {method} ({k_old} -> {k_new} of {len(pairs)})")
        for key, tolerance, moved, successes in (
            ("cycle_time_s", CYCLE_SHIFT, cycle_moved, True),
            ("heldout_dtw_mm", DTW_SHIFT, dtw_moved, False),
        ):
            xs, ys = [], []
            for a, b in pairs:
                if successes and not (a.success and b.success):
                    continue
                u, v = a.metrics.get(key), b.metrics.get(key)
                if isinstance(u, int | float) and isinstance(v, int | float) and u > 0:
                    xs.append(float(u))
                    ys.append(float(v))
            shift = paired_shift(xs, ys)
            if shift is not None and abs(shift.median) > tolerance:
                moved.append(f"{case} {method} ({shift.median:+.1%})")
    table.lines.append(
        ("no rate leaves its old Wilson 95 % interval", f"{len(left)} left", not left)
    )
    table.lines.append(
        (
            f"paired median cycle-time change <= {CYCLE_SHIFT:.0%}",
            f"{len(cycle_moved)} beyond",
            not cycle_moved,
        )
    )
    table.lines.append(
        (
            f"paired median held-out DTW change <= {DTW_SHIFT:.0%}",
            f"{len(dtw_moved)} beyond",
            not dtw_moved,
        )
    )
    old_ranks = {r["method"]: r["rank"] for r in suite_rows([before[c] for c in shared])}
    new_ranks = {r["method"]: r["rank"] for r in suite_rows([after[c] for c in shared])}
    moved_ranks = [
        f"{m} {old_ranks[m]} -> {new_ranks.get(m)}"
        for m in sorted(old_ranks)
        if old_ranks[m] != new_ranks.get(m)
    ]
    table.lines.append(
        ("leaderboard ranks unchanged", f"{len(moved_ranks)} moved", not moved_ranks)
    )
    table.broken = {
        "flipped cells": [f"{c[0]} {c[1]} seed {c[2]}" for c in flips],
        "rates outside the old interval": left,
        "cycle time moved": cycle_moved,
        "held-out DTW moved": dtw_moved,
        "ranks moved": moved_ranks,
    }
    return table


def compare_directories(old: Path, new: Path) -> Equivalence:
    """:func:`compare_results` of two results directories (their ``episodes.jsonl``).

    Raises:
        InvalidInputError: a directory has no results, or they share no cell.
    """
    return compare_results(read_results(old)[0], read_results(new)[0])
