"""The K trade-off study's tables (``k_tradeoff.json``, :mod:`lfd_sim.studies.k_tradeoff`):
per case, the fixed-K path's success, cycle time and shape errors against K, and where
each method's median chosen K (from the full suite's cells of that case) falls on it."""

from __future__ import annotations

from collections import defaultdict
from collections.abc import Iterable, Mapping
from typing import Any

import numpy as np

from lfd_sim.report.tables import md_table
from lfd_sim.results.episodes import EpisodeResult


def chosen_ks(
    episodes: Iterable[EpisodeResult], cases: Iterable[str]
) -> dict[str, dict[str, float]]:
    """Per case and method: the median K the method chose over its cells (methods that
    choose no K are absent; discarded draws chose nothing)."""
    wanted = set(cases)
    ks: dict[str, dict[str, list[int]]] = defaultdict(lambda: defaultdict(list))
    for r in episodes:
        k = r.learning.get("n_components")
        if r.case in wanted and not r.discarded and isinstance(k, int):
            ks[r.case][r.method].append(k)
    return {
        case: {m: float(np.median(v)) for m, v in sorted(methods.items())}
        for case, methods in ks.items()
    }


def _num(value: float | None, fmt: str) -> str:
    return "–" if value is None else fmt.format(value)


def k_tradeoff_markdown(
    study: Mapping[str, Any], chosen: Mapping[str, Mapping[str, float]]
) -> list[str]:
    """Per case: the table of the fixed-K paths against K, then each method's median
    chosen K (``chosen``: :func:`chosen_ks`) and the fixed K nearest it."""
    lines = [
        f"The GMR path at fixed K (no noise, no search, the cut-in), {study['seeds']} seeds per K. "
        "Success with its Wilson 95 % interval; cycle time over the successes; held-out and "
        "intended-path DTW over every cell (medians).",
        "",
    ]
    header = (
        "K",
        "success [Wilson 95 %]",
        "median cycle time [s]",
        "held-out DTW [mm]",
        "intended-path DTW [mm]",
    )
    for case, rows in study["cases"].items():
        table = []
        for k in study["k_values"]:
            r = rows[str(k)]
            low, high = r["ci95"]
            table.append(
                [
                    k,
                    f"{r['successes']}/{r['n']} = {r['rate']:.2f} [{low:.2f}, {high:.2f}]",
                    _num(r["median_cycle_time_s"], "{:.2f}"),
                    _num(r["median_heldout_dtw_mm"], "{:.1f}"),
                    _num(r["median_intended_dtw_mm"], "{:.1f}"),
                ]
            )
        lines += [f"**{case}**", "", *md_table(header, table), ""]
        marks = chosen.get(case, {})
        if marks:
            lines.append(
                "Median K chosen in the full suite: "
                + ", ".join(f"{m} {k:g}" for m, k in sorted(marks.items(), key=lambda x: x[1]))
                + "."
            )
            lines.append("")
    return lines
