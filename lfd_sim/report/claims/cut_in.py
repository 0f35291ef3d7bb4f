"""Claim 6 (§4.4, Fig. 15): the B-spline cut-in adapts the reproduced path to a new start,
against its counterfactual.

The cut-in ablation runs the same searches with the start adapted otherwise (the full
suite's ``bic-join``, ``bic-blend``, ``ibe-z-join`` and ``ibe-z-blend``; ``docs/DEFINITIONS.md``):
a straight segment from the grasp to the path's start, the "redundant turn" the paper's
cut-in avoids, or the offset faded linearly along the path. Each cell of an ablation has
the same demonstrations, K, path and start as its method's cell of that (case, seed), so
the comparison is paired on seeds.

The rule, per paper case, for each of the four (method, ablation) pairs: the cut-in
**holds** when its success is not lower (McNemar's exact test, two-sided, 5 %) and it is
better, either in success (that test) or in cycle time over the seeds both succeed (the
exact sign test, Holm-corrected over the case's four pairs, 5 %): the cost the paper gives
the redundant turn. Reproduced if it holds in all four pairs, not reproduced if in none,
partly otherwise. The intended-path DTW is read beside it, not in the rule.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from lfd_sim.report.claims.pairs import (
    CLAIM_ALPHA,
    metric_difference,
    sign_text,
    success_difference,
)
from lfd_sim.report.markdown import md_table
from lfd_sim.statistics import holm_of_present

if TYPE_CHECKING:
    from lfd_sim.report.data import Results

#: The methods whose start adaptation is ablated, and the ablations' suffixes.
ADAPTED = ("bic", "ibe-z")
ABLATIONS = ("join", "blend")
PAIRS = tuple((m, f"{m}-{a}") for m in ADAPTED for a in ABLATIONS)
CYCLE, SHAPE = "cycle_time_s", "intended_dtw_mm"


def cut_in_claim(results: Results, cases: list[str]) -> tuple[list[str], dict[str, str], str]:
    """Claim 6 on ``cases`` (those with every pair's cells): the section's table, the
    verdict per case and the summary's reading; ([], {}, "") without the ablation's cells."""
    present = [c for c in cases if all(results.get(c, m) for pair in PAIRS for m in pair)]
    rows, verdicts, readings = [], {}, []
    for case in present:
        cycle = [
            metric_difference(
                results.get(case, a), results.get(case, b), CYCLE, successes_only=True
            )
            for a, b in PAIRS
        ]
        adjusted = holm_of_present(cycle)
        held = 0
        for (a, b), diff, p_holm in zip(PAIRS, cycle, adjusted, strict=True):
            cut_only, other_only, p_success = success_difference(
                results.get(case, a), results.get(case, b)
            )
            lower_success = p_success < CLAIM_ALPHA and other_only > cut_only
            higher_success = p_success < CLAIM_ALPHA and cut_only > other_only
            faster = (
                diff is not None
                and p_holm is not None
                and p_holm < CLAIM_ALPHA
                and diff.a_lower > diff.b_lower
            )
            holds = not lower_success and (higher_success or faster)
            held += holds
            shape = metric_difference(results.get(case, a), results.get(case, b), SHAPE)
            rows.append(
                [
                    case,
                    f"{a} against {b}",
                    f"{cut_only} / {other_only} (p = {p_success:.2g})",
                    sign_text(diff, " s", "{:+.2f}")
                    + ("" if p_holm is None else f", Holm p = {p_holm:.2g}"),
                    sign_text(shape, " mm", "{:+.2f}"),
                    "yes" if holds else "no",
                ]
            )
        verdicts[case] = (
            "reproduced" if held == len(PAIRS) else "not reproduced" if not held else "partly"
        )
        readings.append(f"{case}: the cut-in holds in {held}/{len(PAIRS)} pairs")
    if not present:
        return [], {}, ""
    table = md_table(
        [
            "case",
            "cut-in against ablation",
            "seeds only the cut-in / only the ablation succeeds",
            "cycle time, cut-in - ablation (both succeed)",
            "intended-path DTW, cut-in - ablation",
            "cut-in holds",
        ],
        rows,
    )
    return table, verdicts, "; ".join(readings)
