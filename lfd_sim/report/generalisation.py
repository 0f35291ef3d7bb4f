"""The generalisation suite's section of the report: success per method and task family,
how the families' draws were kept or discarded, and how well each family tells the
methods apart, next to the shipped cases' verdicts."""

from __future__ import annotations

from collections import defaultdict
from collections.abc import Sequence
from typing import Any

from lfd_sim.report.markdown import md_table
from lfd_sim.results.episodes import EpisodeResult
from lfd_sim.results.paired import compare
from lfd_sim.statistics import discrimination, disjoint, wilson_interval


def family_of(families: dict[str, Any]) -> dict[str, str]:
    """Each generated layout's family, by case id, from the families' records."""
    return {case: name for name, record in families.items() for case in record["layouts"]}


def _counts(
    results: Sequence[EpisodeResult], families: dict[str, Any]
) -> dict[str, dict[str, tuple[int, int]]]:
    """Per family (and ``all``) and method: (successes, cells kept), discarded draws
    left out."""
    of = family_of(families)
    out: dict[str, dict[str, list[int]]] = defaultdict(lambda: defaultdict(lambda: [0, 0]))
    for r in results:
        if r.discarded:
            continue
        for group in (of.get(r.case, "other"), "all"):
            out[group][r.method][0] += r.success
            out[group][r.method][1] += 1
    return {g: {m: (k, n) for m, (k, n) in rows.items()} for g, rows in out.items()}


def _cell(k: int, n: int) -> str:
    lo, hi = wilson_interval(k, n)
    return f"{k}/{n} = {k / n:.2f} [{lo:.2f}, {hi:.2f}]" if n else "–"


def _rule(record: dict[str, Any], rule: str) -> str:
    rules = record.get("reference_rules", {})
    return f"{rules[rule]}/{rules['checked']}" if rule in rules else "–"


def generalisation_markdown(
    results: Sequence[EpisodeResult],
    families: dict[str, Any],
    methods: Sequence[str],
    shipped: dict[str, tuple[int, int]],
) -> list[str]:
    """The section's lines.

    Args:
        results: The generalisation suite's cells.
        families: Per family, its generation record (draws, kept, discarded per stage,
            its layouts' case ids).
        methods: Methods in the report's order.
        shipped: Per method, (successes, cells) over the shipped cases, to compare.
    """
    names = list(families)
    counts = _counts(results, families)
    # A method the suite does not run (methods.FULL_SUITE_ONLY) is named, not tabled: its
    # empty cells would count as pairs that never differ.
    ran = {m for rows in counts.values() for m in rows}
    left_out = [m for m in methods if m not in ran]
    methods = [m for m in methods if m in ran]
    layouts = {r.case for r in results}
    seeds = sorted({r.seed for r in results})
    discarded = len({(r.case, r.seed) for r in results if r.discarded})
    lines = [
        f"{len(methods)} methods on {len(layouts)} generated layouts of {len(names)} procedural "
        f"task families (`lfd-sim cases generate`, shipped under `lfd_sim/cases/generated`), "
        f"{len(seeds)} seeds each (`lfd-sim bench --suite generalisation`). A draw is kept "
        "when it passes every case-file check and its family's geometric rule, the "
        "demonstrator records its demonstrations collision-free, the intended path (the "
        "smooth path through its via-points, an oracle that favours no method) succeeds "
        "from the demonstrated start, and the pick and lift hold at the suite's seeds; the "
        "rest are discarded and counted. The last two columns count, of the draws that "
        "reached the reference check, how many the intended path keeps there and how many "
        "the earlier rule (`mean-demo` succeeds) would have kept:",
        "",
    ]
    rows = []
    for name, record in families.items():
        d = record["discarded"]
        rows.append(
            [
                name,
                record["draws"],
                record["kept"],
                d.get("geometry", 0),
                d.get("demos", 0),
                d.get("reference", 0),
                d.get("pick", 0),
                f"{record['discard_rate']:.0%}",
                _rule(record, "intended-path"),
                _rule(record, "mean-demo"),
            ]
        )
    lines += md_table(
        [
            "family",
            "draws",
            "kept",
            "geometry",
            "demos",
            "reference",
            "pick",
            "discard rate",
            "intended path keeps",
            "mean-demo would keep",
        ],
        rows,
    )
    lines += [
        f"Success per method and family (Wilson 95 %); {discarded} (layout, seed) draws of "
        "the suite whose demonstrations could not be recorded, or whose shared pick and "
        "lift failed before any carry, are left out. The last "
        "column is the same method over the shipped cases' cells, for comparison"
        + (f" ({', '.join(left_out)}: not run in this suite)" if left_out else "")
        + ":",
        "",
    ]
    table = []
    for method in methods:
        row = [method]
        for group in (*names, "all"):
            k, n = counts.get(group, {}).get(method, (0, 0))
            row.append(_cell(k, n))
        k, n = shipped.get(method, (0, 0))
        row.append(_cell(k, n))
        table.append(row)
    lines += md_table(["method", *names, "all families", "shipped cases"], table)
    differ = []
    for method in methods:
        (k1, n1), (k2, n2) = counts.get("all", {}).get(method, (0, 0)), shipped.get(method, (0, 0))
        if n1 and n2 and disjoint(wilson_interval(k1, n1), wilson_interval(k2, n2)):
            differ.append(f"{method} ({k1 / n1:.2f} against {k2 / n2:.2f})")
    lines += [
        "Methods whose success over the families differs from the shipped cases' (disjoint "
        "Wilson 95 % intervals): " + (", ".join(differ) if differ else "none") + "; for "
        "the others the shipped cases' verdict holds on the generated layouts.",
        "",
    ]
    # Paired on (layout, seed) within each family and pooled over the families.
    of = family_of(families)
    kept = [r for r in results if r.method in methods]
    paired = {name: compare([r for r in kept if of.get(r.case) == name]) for name in names}
    paired["all"] = compare(kept)
    lines += [
        "Rank per family by the paired rule (the leaderboard's: McNemar on success, then "
        "the sign test on cycle time over the cells both succeed, Holm over each column's "
        "pairs; cells paired on (layout, seed)):",
        "",
    ]
    rank_rows = [
        [paired["all"].label(m), *(paired[g].ranks.get(m, "–") for g in (*names, "all"))]
        for m in sorted(methods, key=lambda m: (paired["all"].ranks.get(m, len(methods)), m))
    ]
    lines += md_table(["method", *names, "all families"], rank_rows)
    lines += [
        "How well each family tells the methods apart: the pairs the paired rule "
        "separates, the pairs with disjoint Wilson 95 % intervals (success only, unpaired), "
        "and the methods at >= 95 %:",
        "",
    ]
    disc_rows = []
    for group in (*names, "all"):
        per = {m: counts.get(group, {}).get(m, (0, 0)) for m in methods}
        d, p, saturated = discrimination(per)
        c = paired[group]
        disc_rows.append(
            [
                group,
                f"{c.separated()}/{len(c.pairs)}",
                f"{d}/{p}",
                f"{len(saturated)}: {', '.join(saturated)}",
            ]
        )
    d, p, saturated = discrimination({m: shipped.get(m, (0, 0)) for m in methods})
    disc_rows.append(
        ["shipped cases", "–", f"{d}/{p}", f"{len(saturated)}: {', '.join(saturated)}"]
    )
    header = ["cells", "pairs separated (paired)", "disjoint pairs", "methods at >= 95 %"]
    return lines + md_table(header, disc_rows)
