"""How often each method's chosen K sits at the upper bound of its case's K range.

A range that binds decides in the criterion's stead: with K up to 21, BIC chose K = 21
in 35 % of its cells on the shipped cases, and the paper's trade-off between BIC and
IBE (fewer clusters, a smoother and faster path) could not show. The default range is
meant to reach past every method's choice; the rule the benchmark holds itself to is at
most :data:`MAX_AT_BOUND` of any method's cells at the bound. The ln K criteria sit at
the lower bound by construction, which this does not count.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping

from lfd_sim.report.markdown import md_table
from lfd_sim.results.episodes import EpisodeResult

#: Largest share of a method's cells that may choose K at the range's upper bound.
MAX_AT_BOUND = 0.10


def at_upper_bound(
    results: Iterable[EpisodeResult], k_max: Mapping[str, int]
) -> dict[str, tuple[int, int]]:
    """Per method, in first-seen order: (cells whose chosen K equals their case's upper
    bound, cells that chose a K).

    Args:
        results: Cells; those of a case absent from ``k_max``, discarded draws and
            methods that choose no K (DMP, ProMP, the trivial baselines) are left out.
        k_max: Each case's upper bound of K.
    """
    counts: dict[str, list[int]] = {}
    for r in results:
        k = r.learning.get("n_components")
        if r.discarded or r.case not in k_max or not isinstance(k, int):
            continue
        row = counts.setdefault(r.method, [0, 0])
        row[0] += int(k == k_max[r.case])
        row[1] += 1
    return {method: (at, n) for method, (at, n) in counts.items()}


def k_bound_markdown(counts: Mapping[str, tuple[int, int]], bounds: Iterable[int]) -> list[str]:
    """The table of :func:`at_upper_bound`'s counts against :data:`MAX_AT_BOUND`, with a
    sentence naming the bound(s)."""
    shown = sorted(set(bounds))
    rows = [
        [
            method,
            f"{at}/{n} = {at / n:.1%}",
            "yes" if at <= MAX_AT_BOUND * n else f"**no** (> {MAX_AT_BOUND:.0%})",
        ]
        for method, (at, n) in counts.items()
        if n
    ]
    return [
        f"Cells choosing K at the K range's upper bound (K = {', '.join(map(str, shown))}), "
        f"per method over the shipped cases' seeds: a range that binds decides in the "
        f"criterion's stead. The rule is at most {MAX_AT_BOUND:.0%} of a method's cells.",
        "",
        *md_table(["method", "cells at the upper bound", f"within {MAX_AT_BOUND:.0%}"], rows),
    ]
