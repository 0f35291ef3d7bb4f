"""The summaries of a results directory: per case and method, counts, the success rate and
its Wilson interval, failures by reason, medians with intervals, each case's paired
comparisons and ranks; ``summary.json`` and ``summary.md``.
"""

from __future__ import annotations

import json
import math
from collections import Counter, defaultdict
from collections.abc import Iterable
from dataclasses import asdict
from pathlib import Path
from typing import Any

import numpy as np

from lfd_sim.results.episodes import SCHEMA_VERSION, EpisodeResult, write_atomic
from lfd_sim.results.paired import RANKING_RULE, Comparison, compare
from lfd_sim.statistics import (
    SATURATED_RATE,
    PairedDifference,
    discrimination,
    median_interval,
    wilson_interval,
)


def _median_numbers(dicts: Iterable[dict[str, Any]]) -> dict[str, float]:
    values: dict[str, list[float]] = defaultdict(list)
    for d in dicts:
        for k, v in d.items():
            if isinstance(v, int | float) and not isinstance(v, bool) and math.isfinite(v):
                values[k].append(float(v))
    return {k: float(np.median(v)) for k, v in sorted(values.items())}


#: Metrics of the executed pick-and-place: summarised over successful episodes only (a
#: failed episode's cycle, clearance or tracking error describes no completed task). The
#: learned path's metrics (``path_*``) and the held-out errors (``heldout_*``) describe
#: what was learned, and are summarised over every episode that has them.
EXECUTION_PREFIXES = (
    "carry_",
    "cycle_",
    "episode_",
    "executed_",
    "joint_",
    "kinematic_",
    "min_clearance",
    "slip_",
    "tcp_",
    "timing_",
    "torque_",
    "tracking_",
    "ball_",
)

#: Metrics the summaries give with the 95 % interval of their median (over successes).
INTERVAL_METRICS = ("cycle_time_s", "tcp_acceleration_peak_m_s2", "slip_max_m")


def is_execution_metric(key: str) -> bool:
    """Whether ``key`` is a metric of the executed pick-and-place (successes only)."""
    return key.startswith(EXECUTION_PREFIXES)


def _defined_metrics(rs: list[EpisodeResult]) -> list[dict[str, Any]]:
    """Each episode's metrics where they are defined: execution metrics on successes."""
    return [
        {k: v for k, v in r.metrics.items() if r.success or not is_execution_metric(k)} for r in rs
    ]


def _intervals(rs: list[EpisodeResult]) -> dict[str, list[float]]:
    out = {}
    for key in INTERVAL_METRICS:
        raw = [r.metrics.get(key) for r in rs if r.success]
        v = [float(x) for x in raw if isinstance(x, int | float) and math.isfinite(x)]
        if v:
            out[key] = list(median_interval(v))
    return out


def summarise(results: list[EpisodeResult], paired: bool = True) -> dict[str, Any]:
    """The summary schema: per case and method, counts, rate, Wilson 95 %, failures, medians
    (execution metrics over successes, with the 95 % interval of the median), and with
    ``paired`` each case's paired comparisons and ranks (:mod:`lfd_sim.results.paired`).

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
                "metrics": _median_numbers(
                    [
                        {**m, **_numeric(r.learning)}
                        for m, r in zip(_defined_metrics(rs), rs, strict=True)
                    ]
                ),
                "metrics_ci95": _intervals(rs),
                "wall_times": _median_numbers(r.timings for r in rs),
                "seeds": {str(r.seed): r.outcome for r in rs},
            }
            if discarded[(case, method)]:
                cases[case][method]["discarded"] = discarded[(case, method)]
    versions = results[0].versions if results else {}
    out: dict[str, Any] = {"schema_version": SCHEMA_VERSION, "cases": cases, "versions": versions}
    if paired:
        by_case: dict[str, list[EpisodeResult]] = defaultdict(list)
        for r in results:
            by_case[r.case].append(r)
        out["paired"] = {
            case: comparison_dict(compare(by_case[case]))
            for case in sorted(by_case)
            if len({r.seed for r in by_case[case]}) >= MIN_PAIRED_SEEDS
        }
        if len(by_case) > 1:
            out["paired_all_cases"] = comparison_dict(compare(results))
    return out


#: Seeds a case needs for a paired verdict of its own: with fewer, no exact two-sided test
#: at 1/2 can reach 5 % (five discordant pairs give p = 0.0625), so every method would tie.
MIN_PAIRED_SEEDS = 6


def _numeric(d: dict[str, Any]) -> dict[str, Any]:
    return {f"learning_{k}": v for k, v in d.items()}


def _difference_dict(d: PairedDifference | None, p_holm: float | None) -> dict[str, Any] | None:
    if d is None:
        return None
    return {**asdict(d), "p_holm": p_holm}


def comparison_dict(c: Comparison) -> dict[str, Any]:
    """A :class:`~lfd_sim.results.paired.Comparison` as the summary stores it."""
    return {
        "ranks": c.ranks,
        "broken": c.broken,
        "partial": c.partial,
        "references": sorted(c.references),
        "separated": c.separated(),
        "pairs": [
            {
                "a": p.a,
                "b": p.b,
                "cells": p.cells,
                "a_only": p.a_only,
                "b_only": p.b_only,
                "success_p": p.success_p,
                "success_p_holm": p.success_p_holm,
                "cycle_time_s": _difference_dict(p.cycle, p.cycle_p_holm),
                "heldout_dtw_mm": _difference_dict(p.dtw, p.dtw_p_holm),
                "intended_dtw_mm": _difference_dict(p.intended, p.intended_p_holm),
                "better": p.better,
                "decided_by": p.decided_by,
            }
            for p in c.pairs
        ],
    }


#: What each column of a case's table means (``summary.md``'s legend).
LEGEND = (
    ("rank", "by the paired rule of the headline; `-` for a method whose learner raised"),
    ("method", "the method's label; `(reference)` marks a trivial baseline, which learns nothing"),
    ("episodes, successes", "cells run, and those whose every predicate held"),
    ("rate", "successes / episodes"),
    ("95 % CI", "the rate's Wilson score interval (95 %)"),
    (
        "failures",
        "failed cells per reason, the earliest failure of each cell; discarded draws "
        "(no demonstrations could be recorded) are neither episodes nor failures",
    ),
    ("K", "median number of GMM components chosen over the seeds (GMR methods)"),
    (
        "tracking rms [mm]",
        "median over the successful episodes of the carry's rms physical tcp tracking error "
        "(no maximum: the episode's largest error falls in the descent or the retreat, "
        "which every method shares, so it took one of a few values whatever the method)",
    ),
    (
        "clearance [mm]",
        "median over the successful episodes of the executed carry's minimum obstacle distance",
    ),
    (
        "cycle time [s], peak tcp acc. [m/s²]",
        "over the successful episodes only (a failed episode's time is no cycle): the "
        "median, then its distribution-free 95 % confidence interval",
    ),
    (
        "held-out DTW [mm]",
        "median over the cells of the learned path's DTW (mean aligned distance) from each "
        "held-out demonstration's start against that demonstration's recorded path",
    ),
    (
        "intended DTW [mm]",
        "the same reproductions against what the held-out demonstrations meant: the smooth "
        "path through the case's via-points from their start, without tremor, wander, jerks "
        "or via-point jitter (the ground truth of 'remove the tremor, keep the shape')",
    ),
    ("wall [s]", "median wall-clock time per cell on the machine that ran it"),
)


def _rank_lines(c: dict[str, Any], methods: dict[str, Any]) -> list[str]:
    """A case's rank-1 methods with their success and cycle time, and the broken ones."""
    refs = set(c["references"])
    parts = []
    for m in sorted(c["ranks"], key=lambda m: (c["ranks"][m], m)):
        if c["ranks"][m] != 1:
            continue
        s = methods.get(m)
        label = f"{m} (reference)" if m in refs else m
        if s is None:
            parts.append(label)
            continue
        cycle = s["metrics"].get("cycle_time_s")
        ci = s.get("metrics_ci95", {}).get("cycle_time_s")
        at = (
            f", median cycle time {cycle:.2f} s [{ci[0]:.2f}, {ci[1]:.2f}]"
            if cycle is not None and ci
            else ""
        )
        parts.append(
            f"{label} {s['successes']}/{s['episodes']} = {s['rate']:.2f} "
            f"[{s['ci95'][0]:.2f}, {s['ci95'][1]:.2f}]{at}"
        )
    lines = ["rank 1: " + ("; ".join(parts) if parts else "none")]
    if c["broken"]:
        lines.append(
            "not ranked, their learner raised: "
            + ", ".join(f"{m} ({n} cells in error)" for m, n in c["broken"].items())
        )
    return lines


def _headline(summary: dict[str, Any]) -> list[str]:
    lines = ["## Headline", "", f"Ranks per case: {RANKING_RULE}", ""]
    paired = summary.get("paired", {})
    few = [case for case in summary["cases"] if case not in paired]
    for case, methods in summary["cases"].items():
        if case in paired:
            lines.append(f"- **{case}**: " + "; ".join(_rank_lines(paired[case], methods)))
    raised = sorted(
        {
            m
            for methods in summary["cases"].values()
            for m, s in methods.items()
            if s["failures"].get("error")
        }
    )
    if raised and few:
        lines.append("- not ranked anywhere, their learner raised: " + ", ".join(raised))
    if few and "paired" in summary:
        lines.append(
            f"- {len(few)} case(s) with fewer than {MIN_PAIRED_SEEDS} seeds rank nothing on "
            "their own (no exact two-sided test reaches 5 % there): "
            + ", ".join(few[:10])
            + (f" and {len(few) - 10} more" if len(few) > 10 else "")
        )
    if "paired_all_cases" in summary:
        c = summary["paired_all_cases"]
        order = sorted(c["ranks"], key=lambda m: (c["ranks"][m], m))
        refs = set(c["references"])
        lines.append(
            "- **all cases, paired on (case, seed)**: "
            + ", ".join(f"{c['ranks'][m]}. {m}{' (reference)' if m in refs else ''}" for m in order)
        )
    lines += ["", "How well the cells tell the methods apart:", ""]
    for case, methods in summary["cases"].items():
        disjoint, pairs, saturated = discrimination(
            {m: (s["successes"], s["episodes"]) for m, s in methods.items()}
        )
        separated = (
            f"{paired[case]['separated']} of {len(paired[case]['pairs'])} pairs separated "
            "by the paired rule; "
            if case in paired
            else ""
        )
        lines.append(
            f"- {case}: {separated}{disjoint} of {pairs} with disjoint Wilson 95 % "
            f"intervals (success only, unpaired); {len(saturated)} of {len(methods)} methods "
            f"at >= {SATURATED_RATE:.0%} ({', '.join(saturated) or 'none'})"
        )
    lines += ["", "Columns of the tables below:", ""]
    lines += [f"- {name}: {meaning}" for name, meaning in LEGEND]
    return [*lines, ""]


def summary_markdown(summary: dict[str, Any]) -> str:
    """``summary.md``: a headline (each case's rank-1 methods by the paired rule), a legend
    of the columns, then one table per case."""
    lines = ["# lfd-sim benchmark summary", ""]
    if summary["cases"]:
        lines += _headline(summary)
    paired = summary.get("paired", {})
    for case, methods in summary["cases"].items():
        c = paired.get(case, {"ranks": {}, "references": [], "broken": {}})
        lines += [
            f"## {case}",
            "",
            "| rank | method | episodes | successes | rate | 95 % CI | failures | K | "
            "tracking rms [mm] | clearance [mm] | cycle time [s] | peak tcp acc. [m/s²] | "
            "held-out DTW [mm] | intended DTW [mm] | wall [s] |",
            "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|",
        ]
        order = sorted(methods, key=lambda m: (c["ranks"].get(m, math.inf), m))
        for method in order:
            s = methods[method]
            m = s["metrics"]
            fails = ", ".join(f"{k} {v}" for k, v in s["failures"].items()) or "-"
            if s.get("discarded"):
                fails += f"; {s['discarded']} discarded draws (not episodes)"

            def mm(key: str, digits: int = 1, m: dict[str, float] = m) -> str:
                return f"{m[key] * 1000:.{digits}f}" if key in m else "-"

            intervals = s.get("metrics_ci95", {})

            def with_ci(key: str, m: dict[str, float] = m, q: dict = intervals) -> str:
                if key not in m:
                    return "-"
                ci = f" [{q[key][0]:.2f}, {q[key][1]:.2f}]" if key in q else ""
                return f"{m[key]:.2f}{ci}"

            def plain(key: str, m: dict[str, float] = m) -> str:
                return f"{m[key]:.1f}" if key in m else "-"

            k_val = m.get("learning_n_components")
            label = f"{method} (reference)" if method in c["references"] else method
            raised = s["failures"].get("error", 0)
            if raised:
                label += f" (learner raised in {raised} cells)"
            lines.append(
                f"| {c['ranks'].get(method, '-')} | {label} | {s['episodes']} | "
                f"{s['successes']} | {s['rate']:.2f} | "
                f"[{s['ci95'][0]:.2f}, {s['ci95'][1]:.2f}] | {fails} | "
                f"{'-' if k_val is None else f'{k_val:g}'} | {mm('tracking_error_rms_m', 2)} | "
                f"{mm('min_clearance_m')} | {with_ci('cycle_time_s')} | "
                f"{with_ci('tcp_acceleration_peak_m_s2')} | "
                f"{plain('heldout_dtw_mm')} | {plain('intended_dtw_mm')} | "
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
