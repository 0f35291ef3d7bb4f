"""The anytime optimiser curves (``anytime.json``, :mod:`lfd_sim.studies.anytime`): per
criterion, each optimiser's share of runs at the exhaustive minimum and its regret
against the evaluations spent, pooled over the cases, and claim 4 re-read on them."""

from __future__ import annotations

from typing import Any

import numpy as np

from lfd_sim.report.tables import md_table
from lfd_sim.statistics import mcnemar_two_sided, wilson_interval

#: The pair claim 4 compares: the paper's SA-RL against plain SA.
CLAIM4_PAIR = ("sa-rl", "sa")
#: Significance of claim 4's paired test (McNemar, exact, two-sided).
CLAIM4_ALPHA = 0.05


def pooled_curves(study: dict[str, Any], criterion: str, optimiser: str) -> dict[str, Any]:
    """One optimiser's curves on one criterion pooled over the cases (every case has the
    same number of runs and budget, so the pooled share is the mean of the cases')."""
    rows = [study["cases"][c][criterion][optimiser] for c in study["cases"]]
    budgets = {r["budget"] for r in rows}
    if len(budgets) != 1:
        raise ValueError(f"{criterion}: the cases' budgets differ ({sorted(budgets)})")
    final = [h for r in rows for h in r["final_hits"]]
    return {
        "budget": budgets.pop(),
        "hit_share": np.mean([r["hit_share"] for r in rows], axis=0),
        "mean_regret": np.mean([r["mean_regret"] for r in rows], axis=0),
        "final_hits": final,
    }


def _first_at(share: np.ndarray, level: float) -> str:
    reached = np.flatnonzero(share >= level)
    return str(int(reached[0]) + 1) if reached.size else "never"


def claim4_verdicts(study: dict[str, Any]) -> dict[str, str]:
    """Per criterion: whether SA-RL reaches the exhaustive minimum more often than SA at
    the budget, paired on the same landscape, seed and sample (McNemar)."""
    out = {}
    a, b = CLAIM4_PAIR
    for criterion in study["criteria"]:
        x = pooled_curves(study, criterion, a)["final_hits"]
        y = pooled_curves(study, criterion, b)["final_hits"]
        a_only = sum(u and not v for u, v in zip(x, y, strict=True))
        b_only = sum(v and not u for u, v in zip(x, y, strict=True))
        p = mcnemar_two_sided(a_only, b_only)
        verdict = (
            "reproduced"
            if p < CLAIM4_ALPHA and a_only > b_only
            else ("reversed" if p < CLAIM4_ALPHA else "not separated")
        )
        out[criterion] = (
            f"{verdict}: {a} {sum(x)}/{len(x)}, {b} {sum(y)}/{len(y)} at the budget "
            f"({a_only} runs only {a} hits, {b_only} only {b}; McNemar p = {p:.3g})"
        )
    return out


def claim4_case_verdicts(study: dict[str, Any], cases: list[str]) -> tuple[dict[str, str], str]:
    """Claim 4 re-read on the curves, per case of ``cases`` the study holds: on each of
    its criteria, SA-RL against SA on the case's paired runs (the same landscape, seed and
    sample) at the budget, by McNemar's exact test; reproduced where SA-RL hits more often
    on every criterion, not reproduced where on none, partly otherwise. Returns the
    verdicts and the summary's reading."""
    a, b = CLAIM4_PAIR
    verdicts, readings = {}, []
    for case in [c for c in cases if c in study["cases"]]:
        wins, parts = 0, []
        for criterion in study["criteria"]:
            x = study["cases"][case][criterion][a]["final_hits"]
            y = study["cases"][case][criterion][b]["final_hits"]
            a_only = sum(u and not v for u, v in zip(x, y, strict=True))
            b_only = sum(v and not u for u, v in zip(x, y, strict=True))
            p = mcnemar_two_sided(a_only, b_only)
            wins += p < CLAIM4_ALPHA and a_only > b_only
            parts.append(f"{criterion} SA-RL {sum(x)}/{len(x)}, SA {sum(y)}/{len(y)} (p = {p:.2g})")
        n = len(study["criteria"])
        verdicts[case] = "reproduced" if wins == n else "not reproduced" if not wins else "partly"
        readings.append(f"{case}: " + ", ".join(parts))
    return verdicts, "; ".join(readings)


def anytime_markdown(study: dict[str, Any]) -> list[str]:
    """The curves' table per criterion and claim 4's verdicts."""
    cases = len(study["cases"])
    lines = [
        f"Every optimiser on {study['seeds']} seeds' exhaustive tables of each of {cases} cases "
        f"({study['runs']} runs a landscape, {cases * study['seeds'] * study['runs']} runs per "
        "criterion and optimiser), in the sweep's lazy mode within its budget (15 % of the "
        "table). Hit: the best value so far is the table's minimum of the same objective; "
        "regret: (best - minimum) / (worst - minimum). Pooled over the cases.",
        "",
    ]
    header = (
        "criterion",
        "optimiser",
        "at the minimum at the budget [Wilson 95 %]",
        "evaluations to 50 % / 90 % of runs",
        "mean regret at 25 % / 100 % of the budget",
    )
    rows = []
    for criterion in study["criteria"]:
        for name in study["optimisers"]:
            c = pooled_curves(study, criterion, name)
            hits, n = sum(c["final_hits"]), len(c["final_hits"])
            low, high = wilson_interval(hits, n)
            quarter = c["mean_regret"][max(0, c["budget"] // 4 - 1)]
            rows.append(
                [
                    criterion,
                    name,
                    f"{hits}/{n} = {hits / n:.2f} [{low:.2f}, {high:.2f}]",
                    f"{_first_at(c['hit_share'], 0.5)} / {_first_at(c['hit_share'], 0.9)} "
                    f"of {c['budget']}",
                    f"{quarter:.4f} / {c['mean_regret'][-1]:.4f}",
                ]
            )
    lines += [*md_table(header, rows), ""]
    lines.append(
        "Claim 4 re-read on these curves (SA-RL reaches the global minimum more often than "
        "SA, paired):"
    )
    lines.append("")
    lines += [f"- {criterion}: {text}" for criterion, text in claim4_verdicts(study).items()]
    return [*lines, ""]
