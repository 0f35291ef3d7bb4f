"""The difficulty study's tables (``difficulty.json``, :mod:`lfd_sim.studies.difficulty`):
each method's breaking point per axis, success per level, and how well the levels tell
the methods apart."""

from __future__ import annotations

from typing import Any

from lfd_sim.report.markdown import md_table
from lfd_sim.report.paper import claim
from lfd_sim.statistics import discrimination

#: Claim 10's methods (the paper's literal IBE and its unit-free form) and counts.
DEMOS_CLAIM_METHODS = ("ibe", "ibe-z")
DEMOS_CLAIM_COUNTS = ("4", "7")

#: How each axis's values read: a factor (x the case's own), a count, or a unit.
AXIS_UNITS = {"tremor": "x", "demos": "demos", "offset": "m", "gap": "x", "takt": "s"}


def _level(value: float | None, axis: str) -> str:
    return "none" if value is None else f"{value:g} {AXIS_UNITS[axis]}"


def axis_label(axis: str) -> str:
    """An axis as a table header or a figure's axis label."""
    return {
        "tremor": "tremor (x the case's)",
        "demos": "demonstrations",
        "offset": "start offset [m]",
        "gap": "obstacle gap (x the case's)",
        "takt": "takt time [s]",
    }[axis]


def _interval(ci: list[float] | None) -> str:
    return "" if ci is None else f" [{ci[0]:.2f}, {ci[1]:.2f}]"


def breaking_point_table(study: dict[str, Any], case: str) -> list[str]:
    """Per method (rows) and axis (columns): the breaking point, the last level before
    success falls below the study's rate, with that level's Wilson 95 % interval."""
    axes = study["cases"][case]
    rows = []
    for method in study["methods"]:
        row = [method]
        for axis, table in axes.items():
            point = table["methods"][method]["breaking_point"]
            held = "held to " if point.get("held") else ""
            row.append(held + _level(point["level"], axis) + _interval(point["ci95"]))
        rows.append(row)
    header = ["method \\ axis (easy -> hard)", *axes]
    return md_table(header, rows)


def level_table(study: dict[str, Any], case: str, axis: str) -> list[str]:
    """Success k/n per method (rows) and level (columns, easy to hard), with each level's
    discarded draws (no demonstrations: out of k/n)."""
    table = study["cases"][case][axis]
    levels = [f"{v:g}" for v in study["levels"][axis]]
    rows = []
    for method in study["methods"]:
        cells = table["methods"][method]["levels"]
        rows.append(
            [method]
            + [
                f"{cells[lv]['successes']}/{cells[lv]['n']}"
                + (f" ({cells[lv]['discarded']} disc.)" if cells[lv]["discarded"] else "")
                for lv in levels
            ]
        )
    own = table["own_value"]
    header = [
        f"{axis} ({AXIS_UNITS[axis]})",
        *[lv + (" *" if own is not None and float(lv) == own else "") for lv in levels],
    ]
    return md_table(header, rows)


def discrimination_line(study: dict[str, Any]) -> str:
    """Over every (case, axis, level): method pairs whose Wilson intervals are disjoint."""
    disjoint = pairs = 0
    for axes in study["cases"].values():
        for table in axes.values():
            for level in table["methods"][study["methods"][0]]["levels"]:
                counts = {
                    m: (t["levels"][level]["successes"], t["levels"][level]["n"])
                    for m, t in table["methods"].items()
                }
                d, p, _ = discrimination(counts)
                disjoint, pairs = disjoint + d, pairs + p
    share = disjoint / pairs if pairs else 0.0
    return (
        f"Method pairs with disjoint Wilson 95 % intervals, over every case, axis and level: "
        f"{disjoint} of {pairs} ({share:.0%})."
    )


def _count(n: int) -> str:
    return f"{n} method is" if n == 1 else f"{n} methods are"


def _span_reasons(study: dict[str, Any], case: str) -> list[str]:
    """For each axis that does not span, why: the methods still >= the breaking rate at
    its hardest level (they do not break within its range, and why the range stops
    there), and those already below it at its easiest level."""
    lines = []
    rate = study["breaking_rate"]
    for axis, table in study["cases"][case].items():
        if (
            table["spans"]["all_at_least_90_at_easiest"]
            and table["spans"]["all_at_most_50_at_hardest"]
        ):
            continue
        levels = study["levels"][axis]
        hardest, easiest = f"{levels[-1]:g}", f"{levels[0]:g}"
        held = [m for m, t in table["methods"].items() if t["levels"][hardest]["rate"] > 0.5]
        weak = [m for m, t in table["methods"].items() if t["levels"][easiest]["rate"] < rate]
        parts = []
        if held:
            limit = table.get("hardest_limit")
            why = f" ({limit})" if limit else ""
            parts.append(
                f"{_count(len(held))} above 50 % at its hardest level, "
                f"{_level(levels[-1], axis)}{why}: " + ", ".join(held)
            )
        if weak:
            parts.append(
                f"{_count(len(weak))} below {rate:.0%} already at its easiest level, "
                f"{_level(levels[0], axis)}: " + ", ".join(weak)
            )
        lines.append(f"- `{axis}` does not span: " + "; ".join(parts) + ".")
    return [*lines, ""] if lines else []


def difficulty_markdown(study: dict[str, Any]) -> list[str]:
    """The study's section: breaking points, then success per level, per case."""
    lines = [
        f"{len(study['methods'])} methods along each axis, {study['seeds']} seeds per level; "
        "a method's "
        f"breaking point is the last level, from easy to hard, before its success falls "
        f"below {study['breaking_rate']:.0%} (`none`: it is below already at the easiest "
        "level; `held to`: it never fell below, the axis's range did not break it). `disc.` "
        "counts discarded draws, whose demonstrations could not be recorded (the "
        "demonstrator's failure, before any learning): they are left out of k/n and of "
        "every rate; `*` marks the case's own "
        "value. The takt levels are read from the case's own cells (a takt adds only the "
        "last predicate, cycle time <= takt).",
        "",
        discrimination_line(study),
        "",
    ]
    for case, axes in study["cases"].items():
        lines += [f"#### {case}: breaking points", "", *breaking_point_table(study, case)]
        spans = [
            axis
            for axis, table in axes.items()
            if table["spans"]["all_at_least_90_at_easiest"]
            and table["spans"]["all_at_most_50_at_hardest"]
        ]
        lines += [
            "Axes spanning from every method >= 90 % to every method <= 50 %: "
            + (", ".join(spans) if spans else "none")
            + ".",
            "",
            *_span_reasons(study, case),
        ]
        for axis in axes:
            lines += [f"#### {case}: {axis}", "", *level_table(study, case, axis)]
    return lines


def demos_claim(study: dict[str, Any] | None, cases: list[str]) -> tuple[list[str], dict[str, str]]:
    """Claim 10 from the demos axis: the summary row and the verdict per case (nothing
    without the study, or without those methods in it)."""
    if study is None or not all(m in study["methods"] for m in DEMOS_CLAIM_METHODS):
        return [], {}
    present = [c for c in cases if "demos" in study["cases"].get(c, {})]
    verdicts, ours, readings = {}, [], []
    rate = study["breaking_rate"]
    for case in present:
        table = study["cases"][case]["demos"]["methods"]
        held = []
        for method in DEMOS_CLAIM_METHODS:
            cells = [table[method]["levels"][n] for n in DEMOS_CLAIM_COUNTS]
            held.append(all(c["rate"] >= rate for c in cells))
            ours.append(
                f"{case} {method}: "
                + ", ".join(
                    f"{n} demos {c['successes']}/{c['n']}"
                    for n, c in zip(DEMOS_CLAIM_COUNTS, cells, strict=True)
                )
            )
            point = table[method]["breaking_point"]
            readings.append(
                f"{case} {method}: below {rate:.0%} at every count"
                if point["level"] is None
                else f"{case} {method}: >= {rate:.0%} down to {point['level']:g} demos"
            )
        verdicts[case] = "reproduced" if all(held) else "partly" if any(held) else "not reproduced"
    if not verdicts:
        return [], {}
    row = [
        claim("10").title,
        claim("10").paper,
        "; ".join(ours),
        "; ".join(f"{c}: {verdicts[c]}" for c in present),
        "the fewest demonstrations still at the breaking rate: " + "; ".join(readings),
    ]
    return row, verdicts
