"""The difficulty study's tables (``difficulty.json``, :mod:`lfd_sim.studies.difficulty`):
each method's breaking point per axis, success per level, and how well the levels tell
the methods apart."""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

from lfd_sim.report.claims.pairs import (
    CLAIM_ALPHA,
    higher,
    metric_difference,
    sign_text,
    success_difference,
)
from lfd_sim.report.claims.paper import claim
from lfd_sim.report.markdown import md_table
from lfd_sim.results.paired import Comparison, compare
from lfd_sim.statistics import discrimination

if TYPE_CHECKING:
    from lfd_sim.results.episodes import EpisodeResult

#: Claim 10's methods (the paper's literal IBE and its unit-free form) and counts.
DEMOS_CLAIM_METHODS = ("ibe", "ibe-z")
DEMOS_CLAIM_COUNTS = ("4", "7")
#: The demos axis's largest count: "too many" is tested there, against 7.
TOO_MANY = "10"

#: How each axis's values read: a factor (x the case's own), a count, or a unit.
AXIS_UNITS = {
    "tremor": "x",
    "wander": "x",
    "spread": "m",
    "demos": "demos",
    "outlier": "of the demos",
    "routes": "of the demos",
    "offset": "m",
    "gap": "x",
    "takt": "s",
}


def _level(value: float | None, axis: str) -> str:
    return "none" if value is None else f"{value:g} {AXIS_UNITS[axis]}"


def axis_label(axis: str) -> str:
    """An axis as a table header or a figure's axis label."""
    return {
        "tremor": "8-12 Hz tremor (x the case's)",
        "wander": "wander (x the case's)",
        "spread": "via-point spread [m]",
        "demos": "demonstrations",
        "outlier": "failed or hesitant demonstrations",
        "routes": "share of the demonstrations on the other route",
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


#: Axes whose levels are cells of their own (a takt level re-judges the case's own cells
#: against the takt, so its pairs are those of the case: no paired rank of its own).
PAIRED_AXES = ("tremor", "wander", "spread", "demos", "outlier", "routes", "offset", "gap")


def level_cells(
    episodes: Sequence[EpisodeResult], case: str, axis: str, value: float, own: float | None
) -> list[EpisodeResult]:
    """The difficulty study's cells of one level (the case's own cells at its own value)."""
    cid = case if own is not None and value == own else f"{case}@{axis}={value:g}"
    return [r for r in episodes if r.case == cid]


def _level_comparisons(
    study: dict[str, Any], episodes: Sequence[EpisodeResult], case: str, axis: str
) -> dict[str, Comparison]:
    """Per level (its label), the paired comparison of the level's cells."""
    if axis not in PAIRED_AXES or not episodes:
        return {}
    own = study["cases"][case][axis]["own_value"]
    out = {}
    for value in study["levels"][axis]:
        cells = level_cells(episodes, case, axis, value, own)
        if cells:
            out[f"{value:g}"] = compare(cells)
    return out


def _ranks_at(ranks: dict[str, Comparison], level: str) -> dict[str, int]:
    return ranks[level].ranks if level in ranks else {}


def level_table(
    study: dict[str, Any], case: str, axis: str, episodes: Sequence[EpisodeResult] = ()
) -> list[str]:
    """Success k/n per method (rows) and level (columns, easy to hard), with each level's
    discarded draws (no demonstrations: out of k/n) and, where the level's cells are on
    file, the method's rank at that level by the paired rule (``#r``)."""
    table = study["cases"][case][axis]
    levels = [f"{v:g}" for v in study["levels"][axis]]
    ranks = _level_comparisons(study, episodes, case, axis)
    rows = []
    for method in study["methods"]:
        cells = table["methods"][method]["levels"]
        rows.append(
            [method]
            + [
                f"{cells[lv]['successes']}/{cells[lv]['n']}"
                + (
                    f" #{ranks[lv].ranks[method]}"
                    if lv in ranks and method in ranks[lv].ranks
                    else ""
                )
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


def discrimination_line(study: dict[str, Any], episodes: Sequence[EpisodeResult] = ()) -> str:
    """Over every (case, axis, level): method pairs whose Wilson intervals are disjoint,
    and, over the levels whose cells are on file, the pairs the paired rule separates."""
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
    line = (
        f"Method pairs with disjoint Wilson 95 % intervals, over every case, axis and level: "
        f"{disjoint} of {pairs} ({share:.0%})."
    )
    separated = compared = 0
    for case, axes in study["cases"].items():
        for axis in axes:
            for c in _level_comparisons(study, episodes, case, axis).values():
                separated, compared = separated + c.separated(), compared + len(c.pairs)
    if compared:
        line += (
            f" Paired on seeds (the ranking rule: McNemar on success, then the sign test on "
            f"cycle time, Holm over each level's pairs), over the levels of "
            f"{', '.join(PAIRED_AXES)}: {separated} of {compared} pairs separated "
            f"({separated / compared:.0%}); `#r` in the level tables is a method's rank at "
            "that level (takt levels re-judge the case's own cells: no rank of their own)."
        )
    return line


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


def difficulty_markdown(study: dict[str, Any], episodes: Sequence[EpisodeResult] = ()) -> list[str]:
    """The study's section: breaking points, then success per level, per case (with the
    paired ranks per level where ``episodes``, the study's cells, are given)."""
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
        "last predicate, cycle time <= takt). The `routes` axis, the share of the "
        "demonstrations that pass an obstacle on its other side, needs a layout with room on "
        "both sides of an obstacle, which the paper's cases do not give: it is studied on the "
        "first two feasible layouts of the `two-routes` family (seed 0; a column on the carry "
        "and a demonstrated route round each side), along that axis alone. At a share s, "
        "the first 5 s of the five demonstrations (rounded half up: 1, 2, 3) take the other "
        "route; the held-out demonstrations and the intended path keep the layout's own.",
        "",
        discrimination_line(study, episodes),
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
            lines += [f"#### {case}: {axis}", "", *level_table(study, case, axis, episodes)]
    return lines


def _level_cells(
    episodes: list[EpisodeResult], case: str, method: str, count: str
) -> list[EpisodeResult]:
    level = f"{case}@demos={count}"
    return [r for r in episodes if r.case == level and r.method == method]


def demos_claim(
    study: dict[str, Any] | None, episodes: list[EpisodeResult], cases: list[str]
) -> tuple[list[str], dict[str, str]]:
    """Claim 10 from the demos axis of the difficulty study (its seeds, its cells): the
    summary row and the verdict per case (nothing without the study, or without those
    methods in it).

    Two halves per method, paired on the study's seeds: **suffice**, at 4 and at 7
    demonstrations the success is >= the study's breaking rate and not lower than at 10
    by McNemar's exact test; **too many** (the paper: "too many demonstrations are not
    recommended"), at 10 demonstrations the success is lower than at 7 by McNemar or the
    cycle time (seeds both succeed) longer by the exact sign test.
    """
    if study is None or not all(m in study["methods"] for m in DEMOS_CLAIM_METHODS):
        return [], {}
    present = [c for c in cases if "demos" in study["cases"].get(c, {})]
    verdicts, ours, readings = {}, [], []
    rate = study["breaking_rate"]
    for case in present:
        table = study["cases"][case]["demos"]["methods"]
        halves = []
        for method in DEMOS_CLAIM_METHODS:
            cells = [table[method]["levels"][n] for n in DEMOS_CLAIM_COUNTS]
            many = _level_cells(episodes, case, method, TOO_MANY)
            suffice = all(c["rate"] >= rate for c in cells)
            for n in DEMOS_CLAIM_COUNTS:
                few = _level_cells(episodes, case, method, n)
                gained, lost, p = success_difference(few, many)
                suffice = suffice and not (p < CLAIM_ALPHA and lost > gained)
            seven = _level_cells(episodes, case, method, "7")
            gained, lost, p_success = success_difference(many, seven)
            cycle = metric_difference(many, seven, "cycle_time_s", successes_only=True)
            too_many = (p_success < CLAIM_ALPHA and lost > gained) or higher(cycle, CLAIM_ALPHA)
            halves += [suffice, too_many]
            ours.append(
                f"{case} {method}: "
                + ", ".join(
                    f"{n} demos {c['successes']}/{c['n']}"
                    for n, c in zip(DEMOS_CLAIM_COUNTS, cells, strict=True)
                )
                + f"; {TOO_MANY} - 7 demos: success only at {TOO_MANY} {gained}, only at 7 "
                f"{lost} (McNemar p = {p_success:.2g}), cycle time "
                f"{sign_text(cycle, ' s', '{:+.2f}')}"
            )
            point = table[method]["breaking_point"]
            readings.append(
                f"{case} {method}: below {rate:.0%} at every count"
                if point["level"] is None
                else f"{case} {method}: >= {rate:.0%} down to {point['level']:g} demos"
            )
        verdicts[case] = (
            "reproduced" if all(halves) else "partly" if any(halves) else "not reproduced"
        )
    if not verdicts:
        return [], {}
    seeds = sorted({r.seed for r in episodes})
    seed_text = f"seeds {seeds[0]}-{seeds[-1]}" if seeds else "no cells"
    row = [
        claim("10").title,
        claim("10").paper,
        f"the difficulty study's {seed_text}: " + "; ".join(ours),
        "; ".join(f"{c}: {verdicts[c]}" for c in present),
        "the fewest demonstrations still at the breaking rate: " + "; ".join(readings),
    ]
    return row, verdicts
