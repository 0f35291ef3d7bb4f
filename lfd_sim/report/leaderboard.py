"""The leaderboard: one ranked table per suite, and one per dataset protocol.

Inputs are results directories as ``bench`` and ``evaluate`` write them. Directories
whose cells are the same (case, seed) pairs are one suite: a user who runs the quick
suite with a plug-in into a directory of their own lands in the same table as the
shipped methods (``lfd-sim leaderboard --results results/quick results/mine``). Where two
directories hold the same cell, the first given wins.

Ranking (stated once, :data:`SUITE_RULE` and :data:`DATASET_RULE`): a suite's methods by
the paired rule of :mod:`lfd_sim.results.paired` (the cells of a suite are paired on
(case, seed)); a dataset's by their intervals (the shapes are few): a method's rank is 1
plus the number of methods whose 95 % interval lies entirely on the better side of its
own. Methods sharing a rank are tied. Rows are listed by rank, then the point estimate.
"""

from __future__ import annotations

import math
from collections import defaultdict
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from lfd_sim.errors import ResultsFileError
from lfd_sim.report.evaluation import ERRORS, SUMMARY_FILE, read_evaluation, read_reach
from lfd_sim.report.k_range import MAX_AT_BOUND
from lfd_sim.report.markdown import md_table
from lfd_sim.results.episodes import EpisodeResult, load_results
from lfd_sim.results.paired import RANKING_RULE, REFERENCE_LEARNERS, Comparison, compare
from lfd_sim.results.summary import comparison_dict
from lfd_sim.statistics import median_interval, wilson_interval

SUITE_RULE = (
    "Suites are ranked by the paired rule: " + RANKING_RULE + " Success is over every cell "
    "of the suite, cycle time over successful episodes only; every median comes with its "
    "distribution-free 95 % interval. Trivial baselines are marked as references."
)
DATASET_RULE = (
    "Ranked by the mean over shapes of the DTW distance per point to the held-out "
    "demonstrations (bootstrap 95 % interval over shapes), then by the discrete Fréchet "
    "distance. Rank = 1 + the number of methods whose interval lies entirely below this "
    "one's; equal ranks are ties."
)
#: Shapes a dataset table needs before it ranks (an interval over shapes needs two).
MIN_RANKED_SHAPES = 2
#: The held-out error a suite table shows (median over cells), [mm].
SUITE_ERROR = "heldout_dtw_mm"
#: The shape error against the demonstrator's intended path (:mod:`lfd_sim.bench.heldout`).
INTENDED_ERROR = "intended_dtw_mm"


@dataclass(frozen=True)
class Suite:
    """The cells of one suite, merged from one or more directories."""

    name: str
    sources: tuple[str, ...]
    results: tuple[EpisodeResult, ...]


def _significance_ranks(intervals: dict[str, tuple[float, float]], higher: bool) -> dict[str, int]:
    """1 + the number of others whose interval lies entirely on the better side."""
    ranks = {}
    for name, (low, high) in intervals.items():
        if higher:
            better = sum(o[0] > high for n, o in intervals.items() if n != name)
        else:
            better = sum(o[1] < low for n, o in intervals.items() if n != name)
        ranks[name] = 1 + better
    return ranks


def _median_with_ci(values: list[float]) -> tuple[float | None, list[float] | None]:
    if not values:
        return None, None
    return float(np.median(values)), list(median_interval(values))


def suite_rows(
    results: Sequence[EpisodeResult], comparison: Comparison | None = None
) -> list[dict[str, Any]]:
    """The ranked rows of one suite (:data:`SUITE_RULE`), best first; methods whose
    learner raised (rank None) last. Discarded draws (no demonstrations) are counted and
    left out of the rates. ``comparison``: the suite's, if the caller has it."""
    comparison = comparison or compare(results)
    by_method: dict[str, list[EpisodeResult]] = defaultdict(list)
    discarded: dict[str, int] = defaultdict(int)
    for r in results:
        if r.discarded:
            discarded[r.method] += 1
        else:
            by_method[r.method].append(r)
    cells = {(r.case, r.seed) for r in results if not r.discarded}
    rows: list[dict[str, Any]] = []
    for method, rs in by_method.items():
        k = sum(r.success for r in rs)
        cycles = [
            r.metrics["cycle_time_s"] for r in rs if r.success and "cycle_time_s" in r.metrics
        ]
        errors = [r.metrics[SUITE_ERROR] for r in rs if r.metrics.get(SUITE_ERROR) is not None]
        frechet = [
            r.metrics["heldout_frechet_mm"]
            for r in rs
            if r.metrics.get("heldout_frechet_mm") is not None
        ]
        intended = [
            r.metrics[INTENDED_ERROR] for r in rs if r.metrics.get(INTENDED_ERROR) is not None
        ]
        cycle, cycle_ci = _median_with_ci(cycles)
        dtw, dtw_ci = _median_with_ci(errors)
        fre, fre_ci = _median_with_ci(frechet)
        ide, ide_ci = _median_with_ci(intended)
        rows.append(
            {
                "method": method,
                "rank": comparison.ranks.get(method),
                "reference": method in comparison.references,
                "error_cells": comparison.broken.get(method, 0),
                "successes": k,
                "cells": len(rs),
                "discarded": discarded[method],
                "complete": len({(r.case, r.seed) for r in rs}) == len(cells),
                "rate": k / len(rs),
                "ci95": list(wilson_interval(k, len(rs))),
                "median_cycle_time_s": cycle,
                "median_cycle_time_s_ci95": cycle_ci,
                "median_heldout_dtw_mm": dtw,
                "median_heldout_dtw_mm_ci95": dtw_ci,
                "median_heldout_frechet_mm": fre,
                "median_heldout_frechet_mm_ci95": fre_ci,
                "median_intended_dtw_mm": ide,
                "median_intended_dtw_mm_ci95": ide_ci,
            }
        )
    rows.sort(
        key=lambda r: (
            r["rank"] if r["rank"] is not None else math.inf,
            -r["rate"],
            r["median_cycle_time_s"] if r["median_cycle_time_s"] is not None else math.inf,
            r["method"],
        )
    )
    return rows


def dataset_rows(summary: dict[str, Any]) -> list[dict[str, Any]]:
    """The ranked rows of one dataset summary (:data:`DATASET_RULE`), best first."""
    rows = []
    for method, entry in summary["methods"].items():
        row = {
            "method": method,
            "reference": method in REFERENCE_LEARNERS,
            "shapes": entry["shapes"] - len(entry["failed_shapes"]),
            "failed_shapes": len(entry["failed_shapes"]),
            "median_k": entry.get("median_k"),
            "median_fit_s": entry.get("median_fit_s"),
            "repetitions": entry.get("repetitions"),
            "k_at_bound": entry.get("k_at_bound"),
        }
        for key in ERRORS:
            value = entry.get(key)
            row[key] = value["mean"] if value else None
            row[f"{key}_ci95"] = value["ci95"] if value else None
        rows.append(row)
    # A method without errors (it failed every shape) ranks below every other.
    missing = (math.inf, math.inf)
    intervals = {
        str(r["method"]): tuple(r["dtw_mm_ci95"]) if r["dtw_mm_ci95"] else missing for r in rows
    }
    ranks = _significance_ranks(intervals, higher=False)
    # With fewer than two shapes there is no interval (a bootstrap over one shape is a
    # point): such a table ranks nothing (:func:`dataset_markdown` says so).
    ranked = len(summary["shapes"]) >= MIN_RANKED_SHAPES
    for row in rows:
        row["rank"] = ranks[row["method"]] if ranked else None

    def last_if_none(v: float | None) -> float:
        return math.inf if v is None else v

    rows.sort(key=lambda r: (last_if_none(r["dtw_mm"]), last_if_none(r["frechet_mm"]), r["method"]))
    return rows


def _suites(dirs: Sequence[Path], loaded: Mapping[Path, Sequence[EpisodeResult]]) -> list[Suite]:
    """The directories holding ``episodes.jsonl``, merged by their (case, seed) cells
    (``loaded``: results a caller has read already, by directory)."""
    groups: dict[frozenset, list[tuple[Path, Sequence[EpisodeResult]]]] = {}
    for d in dirs:
        file = d / "episodes.jsonl"
        if d in loaded:
            results = loaded[d]
        elif file.is_file():
            results, _ = load_results(file)
        else:
            continue
        if not results:
            continue
        cells = frozenset((r.case, r.seed) for r in results)
        groups.setdefault(cells, []).append((d, results))
    suites = []
    for members in groups.values():
        seen: dict[tuple[str, int, str], EpisodeResult] = {}
        for _, results in members:
            for r in results:
                seen.setdefault((r.case, r.seed, r.method), r)
        names = tuple(str(d) for d, _ in members)
        suites.append(Suite(names[0], names, tuple(seen.values())))
    return suites


def _datasets(dirs: Sequence[Path]) -> list[tuple[str, dict[str, Any]]]:
    """Every readable ``evaluation.json`` in the directories or one or two levels below."""
    found: dict[str, tuple[str, dict[str, Any]]] = {}
    for d in dirs:
        for file in [
            d / SUMMARY_FILE,
            *d.glob(f"*/{SUMMARY_FILE}"),
            *d.glob(f"*/*/{SUMMARY_FILE}"),
        ]:
            summary = read_evaluation(file)
            if summary is not None:
                key = str(summary["dataset"])
                if key in found:  # merge: the first given wins per method
                    merged = dict(found[key][1])
                    merged["methods"] = {**summary["methods"], **found[key][1]["methods"]}
                    found[key] = (found[key][0], merged)
                else:
                    found[key] = (str(file.parent), {**summary, "reach": read_reach(file.parent)})
    return list(found.values())


def leaderboard(
    dirs: Sequence[Path], loaded: Mapping[Path, Sequence[EpisodeResult]] | None = None
) -> dict[str, Any]:
    """The leaderboard of results directories (``leaderboard.json``'s content).

    ``loaded``: the episodes of some of the directories, already read (the report's
    :class:`~lfd_sim.report.data.Results` has them), so they are not read again.

    Raises:
        ResultsFileError: no directory holds any results.
    """
    for d in dirs:
        if not d.is_dir():
            raise ResultsFileError(f"no results directory {d}")
    suites = _suites(dirs, loaded or {})
    datasets = _datasets(dirs)
    if not suites and not datasets:
        raise ResultsFileError(
            "no results in "
            + ", ".join(map(str, dirs))
            + " (no episodes.jsonl, no evaluation.json)"
        )
    return {
        "suite_rule": SUITE_RULE,
        "dataset_rule": DATASET_RULE,
        "suites": [
            {
                "name": s.name,
                "sources": list(s.sources),
                "cases": sorted({r.case for r in s.results}),
                "seeds": len({r.seed for r in s.results}),
                # (case, seed) draws whose demonstrations could not be recorded: out of
                # every method's rate.
                "discarded_draws": len({(r.case, r.seed) for r in s.results if r.discarded}),
                **_ranked(s.results),
            }
            for s in suites
        ],
        "datasets": [
            {
                "dataset": summary["dataset"],
                "source": source,
                "shapes": len(summary["shapes"]),
                "protocol": summary["protocol"],
                "k_range": summary.get("k_range"),
                "k_values": summary.get("k_values"),
                "reach": summary.get("reach"),
                "rows": dataset_rows(summary),
            }
            for source, summary in datasets
        ],
    }


def _ranked(results: Sequence[EpisodeResult]) -> dict[str, Any]:
    """A suite's ranked rows and pairs; when some methods ran on fewer cells than the
    others (``partial``), also every method ranked on the cells they all share."""
    comparison = compare(results)
    out: dict[str, Any] = {
        "rows": suite_rows(results, comparison),
        "pairs": comparison_dict(comparison),
    }
    if comparison.partial:
        kept = [r for r in results if not r.discarded]
        methods = {r.method for r in kept}
        shared = set.intersection(
            *({(r.case, r.seed) for r in kept if r.method == m} for m in methods)
        )
        common = [r for r in results if (r.case, r.seed) in shared]
        on_common = compare(common)
        out["common"] = {
            "cells": len(shared),
            "seeds": sorted({seed for _, seed in shared}),
            "rows": suite_rows(common, on_common),
            "pairs": comparison_dict(on_common),
        }
    return out


def _num(value: float | None, fmt: str) -> str:
    return "–" if value is None else fmt.format(value)


def _with_ci(value: float | None, ci: list[float] | None, fmt: str) -> str:
    if value is None:
        return "–"
    spread = f" [{fmt.format(ci[0])}, {fmt.format(ci[1])}]" if ci else ""
    return fmt.format(value) + spread


def suite_markdown(suite: dict[str, Any]) -> list[str]:
    """One suite's table: ranked methods, then those whose learner raised (unranked)."""
    rows = []
    for r in suite["rows"]:
        low, high = r["ci95"]
        method = r["method"] + (" (reference)" if r.get("reference") else "")
        if not r["complete"]:
            method += " (partial: ranked on the cells every method shares)"
        if r.get("error_cells"):
            method += f" (learner raised in {r['error_cells']} cells: not ranked)"
        rows.append(
            [
                "–" if r["rank"] is None else r["rank"],
                method,
                f"{r['successes']}/{r['cells']} = {r['rate']:.2f} [{low:.2f}, {high:.2f}]",
                _with_ci(r["median_cycle_time_s"], r.get("median_cycle_time_s_ci95"), "{:.2f}"),
                _with_ci(r["median_heldout_dtw_mm"], r.get("median_heldout_dtw_mm_ci95"), "{:.1f}"),
                _with_ci(
                    r["median_heldout_frechet_mm"],
                    r.get("median_heldout_frechet_mm_ci95"),
                    "{:.1f}",
                ),
                _with_ci(
                    r.get("median_intended_dtw_mm"), r.get("median_intended_dtw_mm_ci95"), "{:.1f}"
                ),
            ]
        )
    header = (
        "rank",
        "method",
        "success [Wilson 95 %]",
        "median cycle time, successes only [s] [95 %]",
        "held-out DTW [mm] [95 %]",
        "held-out Fréchet [mm] [95 %]",
        "intended-path DTW [mm] [95 %]",
    )
    return md_table(header, rows)


def pair_matrix_markdown(pairs: dict[str, Any], order: Sequence[str]) -> list[str]:
    """The pairs of one table as a matrix: the row method against the column method.

    Each entry is the paired median cycle-time difference row - column [s] over the cells
    both succeed, then the rule's verdict: ``▲`` the row is better, ``▼`` the column is,
    ``=`` a tie; ``(S)`` where success decided it (McNemar), ``(T)`` where cycle time did.
    """
    by_pair = {(p["a"], p["b"]): p for p in pairs["pairs"]}
    ranked = [m for m in order if m in pairs["ranks"]]
    rows = []
    for row in ranked:
        cells: list[Any] = [row]
        for col in ranked:
            if row == col:
                cells.append("")
                continue
            p = by_pair.get((row, col)) or by_pair.get((col, row))
            if p is None:
                cells.append("–")
                continue
            flip = p["a"] != row
            cycle = p["cycle_time_s"]
            diff = "–" if cycle is None else f"{(-1 if flip else 1) * cycle['median']:+.2f}"
            if p["better"] is None:
                mark = "="
            else:
                how = "S" if p["decided_by"] == "success" else "T"
                mark = ("▲" if p["better"] == row else "▼") + f" ({how})"
            cells.append(f"{diff} {mark}")
        rows.append(cells)
    return md_table(["row vs column", *ranked], rows)


def reach_markdown(reach: dict[str, Any]) -> list[str]:
    """The reach study's table: each criterion's noise-free least K past the grid."""
    top, shapes = reach["grid_top"], len(reach["shapes"])
    rows = [
        [
            c,
            f"{s['median_k']:g}",
            f"{s['k_span'][0]}-{s['k_span'][1]}",
            f"{s['past_grid'][0]}/{shapes}",
        ]
        for c, s in reach["criteria_summary"].items()
    ]
    return [
        f"How far past the grid's K = {top} the choices lie (the reach study, "
        f"`reach.json`): on each shape's training demonstrations in m, noise-free, one fit "
        f"per K = {_runs(reach['k_values'])}, each criterion's least K by an exhaustive "
        "search (the literal IBE's sf over the whole table) at the first repetition's seed. "
        "The protocol's rows search the noise grid too, so their K may differ.",
        "",
        *md_table(
            ("criterion", "median least K", "least K over shapes", f"shapes past K = {top}"),
            rows,
        ),
        "",
    ]


def _runs(values: Sequence[int]) -> str:
    """Ascending integers with their runs of consecutive values shortened:
    (2, 3, 4, 7, 9, 10) -> "2-4, 7, 9, 10" (a run of two stays two values)."""
    parts: list[str] = []
    start = prev = values[0]
    for v in [*values[1:], None]:
        if v is not None and v == prev + 1:
            prev = v
            continue
        parts += (
            [f"{start}-{prev}"] if prev - start >= 2 else list(map(str, range(start, prev + 1)))
        )
        if v is not None:
            start = prev = v
    return ", ".join(parts)


def dataset_markdown(dataset: dict[str, Any]) -> list[str]:
    """One dataset protocol's table."""
    rows = []
    for r in dataset["rows"]:
        label = r["method"] + (" (reference)" if r.get("reference") else "")
        cells = ["–" if r["rank"] is None else r["rank"], label]
        for key, fmt in (("dtw_mm", "{:.2f}"), ("frechet_mm", "{:.2f}"), ("sea_xy_mm2", "{:.0f}")):
            ci = r[f"{key}_ci95"]
            cells.append(
                "–"
                if r[key] is None
                else f"{fmt.format(r[key])} [{fmt.format(ci[0])}, {fmt.format(ci[1])}]"
            )
        at = r.get("k_at_bound")
        bound = (
            "–"
            if not at
            else f"{at[0]}/{at[1]}" + ("" if at[0] <= MAX_AT_BOUND * at[1] else " (**> 10 %**)")
        )
        cells += [
            _num(r["median_k"], "{:g}"),
            bound,
            _num(r["median_fit_s"], "{:.2f}"),
            f"{r['shapes']}" + (f" ({r['failed_shapes']} failed)" if r["failed_shapes"] else ""),
        ]
        rows.append(cells)
    header = (
        "rank",
        "method",
        "DTW per point [mm] [95 %]",
        "Fréchet [mm] [95 %]",
        "SEA x-y [mm²] [95 %]",
        "median K",
        "fits at K = " + (str(dataset["k_range"][1]) if dataset.get("k_range") else "k_max"),
        "median fit [s]",
        "shapes",
    )
    table = md_table(header, rows)
    if any(r.get("k_at_bound") for r in dataset["rows"]):
        grid = dataset.get("k_values")
        table += [
            "Fits at the K range's upper bound: the shipped cases' rule allows at most "
            f"{MAX_AT_BOUND:.0%} of a method's fits there (a range that binds chooses in the "
            "criterion's stead)."
            + (f" The methods that choose K choose from K = {_runs(grid)}." if grid else "")
            + " Rows `in mm` are the literal IBE on the demonstrations in "
            "mm, beside the protocol's metres: its choice depends on the unit (claim 7).",
            "",
        ]
    if dataset.get("reach"):
        table += reach_markdown(dataset["reach"])
    if any(r["rank"] is None for r in dataset["rows"]):
        table += [
            "",
            f"Not ranked: fewer than {MIN_RANKED_SHAPES} shapes give no interval over "
            "shapes, so the rows are listed by their point estimates only.",
        ]
    return table


def leaderboard_markdown(
    board: dict[str, Any], heading: str = "#", rename: tuple[str, str] | None = None
) -> str:
    """The leaderboard as Markdown: the rules, then each suite's and dataset's table.

    ``rename``: (directory, label): a suite's source under that directory is named from
    the label instead (the report names its results directory as the reader sees it)."""
    lines = [f"{heading} Leaderboard", "", board["suite_rule"], ""]
    for suite in board["suites"]:
        sources = list(suite["sources"])
        if rename is not None:
            base, label = rename
            sources = [label + s[len(base) :] if s.startswith(base) else s for s in sources]
        where = ", ".join(f"`{s}`" for s in sources)
        discarded = suite.get("discarded_draws", 0)
        dropped = f"; {discarded} discarded draws left out" if discarded else ""
        lines += [
            f"{heading}# Suite: {len(suite['cases'])} cases x {suite['seeds']} seeds "
            f"({where}{dropped})",
            "",
            *suite_markdown(suite),
            "",
        ]
        if "common" in suite:
            common = suite["common"]
            seeds = common["seeds"]
            span = f"seeds {seeds[0]}-{seeds[-1]}" if seeds else "no seeds"
            lines += [
                f"Every method on the {common['cells']} (case, seed) cells they all share "
                f"({span}): the partial methods ranked with the others on the same pairs.",
                "",
                *suite_markdown(common),
                "",
            ]
        if "pairs" in suite:
            lines += [
                "Pairs (row vs column): the paired median cycle-time difference [s] over "
                "the cells both succeed, and the rule's verdict: ▲ the row is better, ▼ the "
                "column is, = a tie; (S) decided by success (McNemar), (T) by cycle time "
                "(sign test), both Holm-corrected.",
                "",
                *pair_matrix_markdown(suite["pairs"], [r["method"] for r in suite["rows"]]),
                "",
            ]
    if board["datasets"]:
        lines += [board["dataset_rule"], ""]
    for data in board["datasets"]:
        protocol = data["protocol"]
        train, test = protocol["split"]
        lines += [
            f"{heading}# Dataset: {data['dataset']} ({data['shapes']} shapes; demonstrations "
            f"{train[0] + 1}-{train[-1] + 1} train, {test[0] + 1}-{test[-1] + 1} held out; "
            f"{protocol['repetitions']} repetitions of the stochastic methods)",
            "",
            *dataset_markdown(data),
            "",
        ]
    return "\n".join(lines).rstrip() + "\n"
