"""The summaries of a results directory: per case and method, counts, the success rate and
its Wilson interval, failures by reason, medians and quartiles; ``summary.json`` and
``summary.md``.
"""

from __future__ import annotations

import json
import math
from collections import Counter, defaultdict
from collections.abc import Iterable
from pathlib import Path
from typing import Any

import numpy as np

from lfd_sim.results.episodes import SCHEMA_VERSION, EpisodeResult, write_atomic
from lfd_sim.statistics import SATURATED_RATE, discrimination, wilson_interval


def _median_numbers(dicts: Iterable[dict[str, Any]]) -> dict[str, float]:
    values: dict[str, list[float]] = defaultdict(list)
    for d in dicts:
        for k, v in d.items():
            if isinstance(v, int | float) and not isinstance(v, bool) and math.isfinite(v):
                values[k].append(float(v))
    return {k: float(np.median(v)) for k, v in sorted(values.items())}


#: Execution metrics the summaries give with their interquartile range.
IQR_METRICS = ("cycle_time_s", "tcp_acceleration_peak_m_s2", "slip_max_m")


def _quartiles(rs: list[EpisodeResult]) -> dict[str, list[float]]:
    out = {}
    for key in IQR_METRICS:
        raw = [r.metrics.get(key) for r in rs]
        v = [float(x) for x in raw if isinstance(x, int | float) and math.isfinite(x)]
        if v:
            out[key] = [float(np.percentile(v, 25)), float(np.percentile(v, 75))]
    return out


def summarise(results: list[EpisodeResult]) -> dict[str, Any]:
    """The summary schema: per case and method, counts, rate, Wilson 95 %, failures, medians.

    Discarded draws (``EpisodeResult.discarded``: the demonstrations could not be
    recorded) are counted under ``discarded`` and left out of ``episodes`` and every rate:
    they say nothing about the method. A (case, method) whose every draw was discarded
    has 0 episodes and the uninformative interval [0, 1].
    """
    groups: dict[str, dict[str, list[EpisodeResult]]] = defaultdict(lambda: defaultdict(list))
    discarded: dict[tuple[str, str], int] = Counter()
    for r in results:
        if r.discarded:
            discarded[(r.case, r.method)] += 1
            groups[r.case].setdefault(r.method, [])
        else:
            groups[r.case][r.method].append(r)
    cases: dict[str, dict[str, Any]] = {}
    for case in sorted(groups):
        cases[case] = {}
        for method in sorted(groups[case]):
            rs = sorted(groups[case][method], key=lambda r: r.seed)
            k = sum(r.success for r in rs)
            lo, hi = wilson_interval(k, len(rs))
            cases[case][method] = {
                "episodes": len(rs),
                "successes": k,
                "rate": k / len(rs) if rs else 0.0,
                "ci95": [lo, hi],
                "failures": dict(sorted(Counter(r.reason for r in rs if not r.success).items())),
                "metrics": _median_numbers([{**r.metrics, **_numeric(r.learning)} for r in rs]),
                "metrics_iqr": _quartiles(rs),
                "wall_times": _median_numbers(r.timings for r in rs),
                "seeds": {str(r.seed): r.outcome for r in rs},
            }
            if discarded[(case, method)]:
                cases[case][method]["discarded"] = discarded[(case, method)]
    versions = results[0].versions if results else {}
    return {"schema_version": SCHEMA_VERSION, "cases": cases, "versions": versions}


def _numeric(d: dict[str, Any]) -> dict[str, Any]:
    return {f"learning_{k}": v for k, v in d.items()}


#: How ``summary.md`` ranks the methods of a case (stated in the file itself).
RANKING_RULE = (
    "the highest success rate, then the shortest median cycle time; a method is tied "
    "with the best when their Wilson 95 % intervals overlap"
)

#: What each column of a case's table means (``summary.md``'s legend).
LEGEND = (
    ("episodes, successes", "cells run, and those whose every predicate held"),
    ("rate", "successes / episodes"),
    ("95 % CI", "the rate's Wilson score interval (95 %)"),
    (
        "failures",
        "failed cells per reason, the earliest failure of each cell; discarded draws "
        "(no demonstrations could be recorded) are neither episodes nor failures",
    ),
    ("K", "median number of GMM components chosen over the seeds (GMR methods)"),
    ("tracking max [mm]", "median over seeds of the largest physical tcp tracking error"),
    ("clearance [mm]", "median over seeds of the executed carry's minimum obstacle distance"),
    (
        "cycle time [s], peak tcp acc. [m/s²]",
        "median over seeds, then [first quartile, third quartile]: the spread of the seeds "
        "(IQR), not a confidence interval",
    ),
    ("wall [s]", "median wall-clock time per cell on the machine that ran it"),
)


def case_ranking(methods: dict[str, Any]) -> tuple[str, list[str]]:
    """The best method of one case of a summary and the methods tied with it
    (:data:`RANKING_RULE`)."""

    def key(item: tuple[str, Any]) -> tuple[float, float, str]:
        name, s = item
        cycle = s["metrics"].get("cycle_time_s", math.inf)
        return (-s["rate"], cycle, name)

    ranked = sorted(methods.items(), key=key)
    best, top = ranked[0]
    ties = [n for n, s in ranked[1:] if s["ci95"][1] >= top["ci95"][0]]
    return best, ties


def _headline(summary: dict[str, Any]) -> list[str]:
    lines = ["## Headline", "", f"Best method per case: {RANKING_RULE}.", ""]
    for case, methods in summary["cases"].items():
        best, ties = case_ranking(methods)
        s = methods[best]
        cycle = s["metrics"].get("cycle_time_s")
        at = f", median cycle time {cycle:.2f} s" if cycle is not None else ""
        tied = f"; tied: {', '.join(ties)}" if ties else "; no tie"
        lines.append(
            f"- **{case}**: {best}, {s['successes']}/{s['episodes']} = {s['rate']:.2f} "
            f"[{s['ci95'][0]:.2f}, {s['ci95'][1]:.2f}]{at}{tied}"
        )
    lines += ["", "How well the cells tell the methods apart (success only):", ""]
    for case, methods in summary["cases"].items():
        disjoint, pairs, saturated = discrimination(
            {m: (s["successes"], s["episodes"]) for m, s in methods.items()}
        )
        lines.append(
            f"- {case}: {disjoint} of {pairs} method pairs with disjoint Wilson 95 % "
            f"intervals; {len(saturated)} of {len(methods)} methods at >= "
            f"{SATURATED_RATE:.0%} ({', '.join(saturated) or 'none'})"
        )
    lines += ["", "Columns of the tables below:", ""]
    lines += [f"- {name}: {meaning}" for name, meaning in LEGEND]
    return [*lines, ""]


def summary_markdown(summary: dict[str, Any]) -> str:
    """``summary.md``: a headline (the best method per case, its ties), a legend of the
    columns, then one table per case."""
    lines = ["# lfd-sim benchmark summary", ""]
    if summary["cases"]:
        lines += _headline(summary)
    for case, methods in summary["cases"].items():
        lines += [
            f"## {case}",
            "",
            "| method | episodes | successes | rate | 95 % CI | failures | K | "
            "tracking max [mm] | clearance [mm] | cycle time [s] | peak tcp acc. [m/s²] | "
            "wall [s] |",
            "|---|---|---|---|---|---|---|---|---|---|---|---|",
        ]
        for method, s in methods.items():
            m = s["metrics"]
            fails = ", ".join(f"{k} {v}" for k, v in s["failures"].items()) or "-"
            if s.get("discarded"):
                fails += f"; {s['discarded']} discarded draws (not episodes)"

            def mm(key: str, m: dict[str, float] = m) -> str:
                return f"{m[key] * 1000:.1f}" if key in m else "-"

            quartiles = s.get("metrics_iqr", {})

            def iqr(key: str, m: dict[str, float] = m, q: dict = quartiles) -> str:
                if key not in m:
                    return "-"
                spread = f" [{q[key][0]:.2f}, {q[key][1]:.2f}]" if key in q else ""
                return f"{m[key]:.2f}{spread}"

            k_val = m.get("learning_n_components")
            lines.append(
                f"| {method} | {s['episodes']} | {s['successes']} | {s['rate']:.2f} | "
                f"[{s['ci95'][0]:.2f}, {s['ci95'][1]:.2f}] | {fails} | "
                f"{'-' if k_val is None else f'{k_val:g}'} | {mm('tracking_error_max_m')} | "
                f"{mm('min_clearance_m')} | {iqr('cycle_time_s')} | "
                f"{iqr('tcp_acceleration_peak_m_s2')} | "
                f"{s['wall_times'].get('total_s', float('nan')):.1f} |"
            )
        lines.append("")
    lines.append("Versions: " + ", ".join(f"{k} {v}" for k, v in summary["versions"].items()))
    return "\n".join(lines) + "\n"


def write_summaries(out_dir: Path, results: list[EpisodeResult]) -> dict[str, Any]:
    """Write ``summary.json`` and ``summary.md`` into ``out_dir``; return the summary."""
    summary = summarise(results)
    write_atomic(out_dir / "summary.json", json.dumps(summary, indent=2, sort_keys=True))
    write_atomic(out_dir / "summary.md", summary_markdown(summary))
    return summary
