"""The paper's claims as data: each stated once, with the paper's figure and our rule.

Wang, Hu, El Zaatari, Li, Zhou, *Optimised Learning from Demonstrations for Collaborative
Robots*. The numbers the paper reports are typed here once (``PAPER_*``); everything else
in the report is computed from result files. Each :class:`Claim` holds what the report's
summary row says the paper claims, what the paper shows for it, and the rule that turns
our statistics into ``reproduced`` / ``partly`` / ``not reproduced``; the functions that
apply the rules are named in :attr:`Claim.computed_by`, and the report prints every rule
next to the verdicts.
"""

from __future__ import annotations

from dataclasses import dataclass

#: The paper's two case studies and the shipped cases that stand for them.
PAPER_CASES = {"case1_conveyor": "case study 1", "case2_obstacles": "case study 2"}
#: §5.1-5.2: clusters chosen by BIC, Eudis and IBE.
PAPER_K = {
    "case1_conveyor": {"bic": 15, "eudis": 7, "ibe": 5},
    "case2_obstacles": {"bic": 15, "eudis": 13, "ibe": 7},
}
#: Tables 4-7: per-axis variance between the reproduced path and the demos [mm^2];
#: BIC without noise (Tables 4, 6), IBE with noise (Tables 5, 7).
PAPER_VARIANCE = {
    "case1_conveyor": {"bic": (6.19, 5.30, 6.62), "ibe": (5.89, 4.11, 5.66)},
    "case2_obstacles": {"bic": (41.69, 135.74, 25.81), "ibe": (11.61, 131.14, 1.45)},
}
#: Table 3: share of runs that found the global minimum.
PAPER_TABLE3 = {
    "case1_conveyor": {"sa": 0.65, "sa-rl": 0.93},
    "case2_obstacles": {"sa": 0.68, "sa-rl": 0.90},
}
#: Fig. 14 projects case study 1 on the x-y plane, Fig. 18 case study 2 on x-z.
PAPER_CURVATURE_PLANE = {"case1_conveyor": "xy", "case2_obstacles": "xz"}
#: sf multiples counted as "near std(BIC)/std(Eudis)" for the robustness verdict.
SF_NEAR = (0.5, 2.0)


@dataclass(frozen=True)
class Claim:
    """One claim of the paper.

    Attributes:
        number: Its label in the report (``"1"``, ``"2b"``, ...).
        statement: The claim, as the summary row names it.
        paper: What the paper reports for it (its figure, table or numbers).
        rule: The verdict rule, from "reproduced if ...".
        computed_by: The function that computes our statistic and applies the rule.
    """

    number: str
    statement: str
    paper: str
    rule: str
    computed_by: str

    @property
    def title(self) -> str:
        """``"N. statement"``, the summary row's first cell."""
        return f"{self.number}. {self.statement}"


CLAIMS: tuple[Claim, ...] = (
    Claim(
        "1",
        "IBE selects fewer clusters than BIC and Eudis",
        "K: case 1 BIC 15, Eudis 7, IBE 5; case 2: 15, 13, 7",
        "reproduced if the median K orders BIC > Eudis > IBE and each median is within "
        "max(2, 30 %) of the paper's K, partly if only the order holds or only IBE is the "
        "smallest",
        "tables.k_table",
    ),
    Claim(
        "2",
        "BIC and Eudis paths keep trembling and sharp turns (higher curvature than IBE)",
        "Fig. 13-14, 17-18 (curvature plots, no numbers)",
        "reproduced if, paired on seeds, IBE's reproduced path has the lower mean curvature "
        "than BIC's and than Eudis's by the exact sign test (p < 0.05) while its held-out "
        "DTW is not higher by that test (the shape guard: a straight line is smoothest), "
        "partly if against one of the two",
        "tables.curvature_table",
    ),
    Claim(
        "2b",
        "ln K · BIC underfits and loses the S-shape of case 2",
        "Fig. 17: a feature lost",
        "reproduced if ln K · BIC succeeds less often than BIC on case 2",
        "reproduction.render_report",
    ),
    Claim(
        "3",
        "Variance between demos and reproduced path is lower with IBE than BIC",
        "Tables 4-7: case 1 BIC 6.19/5.30/6.62, IBE 5.89/4.11/5.66 mm²; "
        "case 2 BIC 41.69/135.74/25.81, IBE 11.61/131.14/1.45 mm²",
        "reproduced if IBE's median variance is below BIC's on all three axes, partly on "
        "one or two",
        "tables.variance_table",
    ),
    Claim(
        "4",
        "SA-RL finds the global minimum far more often than SA",
        "Table 3: SA-RL 93 % / 90 %, SA 65 % / 68 %",
        "on the anytime curves (every seed's landscape of the case, each run paired with "
        "SA's on the same landscape, seed and sample): reproduced if SA-RL reaches the "
        "exhaustive minimum at the budget more often than SA by McNemar's exact test (5 %) "
        "on every criterion of the study (ibe, ibe-z, bic), not reproduced if on none, partly "
        "otherwise; without the curves, on the seed-0 landscape of Table 3's study: "
        "reproduced if SA-RL's Wilson interval lies wholly above SA's, partly if SA-RL only "
        "has more hits",
        "anytime.claim4_case_verdicts",
    ),
    Claim(
        "5",
        "sf near std(BIC)/std(Eudis) is robust",
        "Fig. 20-21 (no numbers)",
        f"reproduced if >= 80 % of (seed, multiple) pairs in [{SF_NEAR[0]:g}, "
        f"{SF_NEAR[1]:g}] choose the index of sf×1, partly if >= 50 %",
        "tables.sf_table",
    ),
    Claim(
        "6",
        "The cut-in adapts the reproduced path to a new start point",
        "Fig. 15 (one example)",
        "against the cut-in ablation (bic and ibe-z, each against its straight join and its "
        "linear blend: four pairs per paper case, paired on seeds), the cut-in holds in a "
        "pair when its success is not lower by McNemar's exact test (5 %) and it is better "
        "in success by that test or in cycle time over the seeds both succeed (exact sign "
        "test, Holm over the case's four pairs, 5 %); reproduced if it holds in all four "
        "pairs, not reproduced if in none, partly otherwise; pending without the ablation's "
        "cells (the full suite runs them)",
        "claims.cut_in.cut_in_claim",
    ),
    Claim(
        "7",
        "IBE's choice does not depend on the unit of length (our finding, not a claim of "
        "the paper)",
        "IBE K 5 / 7, unit not discussed",
        "reproduced if the literal IBE picks the same K in mm, cm and m on every (case, "
        "seed) of the unit study, not reproduced otherwise",
        "claims.scale.unit_claim",
    ),
    Claim(
        "8",
        "The Gaussian noise strategy improves the learned path",
        "§3.1, Tables 4-7 (IBE with noise against BIC without)",
        "reproduced if, paired on seeds, ibe-z's reproduced path with noise has the lower "
        "mean curvature than without by the exact sign test (p < 0.05, ties left out) and "
        "its success is not lower by McNemar's exact test; not supported otherwise",
        "claims.scale.noise_claim",
    ),
    Claim(
        "9",
        "Sharp turns degrade execution (§5.1: speed and acceleration changes, vibration)",
        "§5.1 (no numbers)",
        "two halves over the seeds both methods succeed, paired, each of BIC and Eudis "
        "against each of IBE, ibe-z and DMP (6 pairs): the cycle time with time-optimal "
        "timing, and the peak tcp acceleration with the minimum-jerk profile; a pair holds "
        "where the sharp path's value is larger by the exact sign test, Holm-corrected "
        "over the half's six pairs at 5 %; a half is reproduced at 6/6, partly at >= 3/6; "
        "the claim is reproduced if both halves are, not reproduced if neither holds in "
        "any part, partly otherwise",
        "claims.execution.sharp_turn_claim",
    ),
    Claim(
        "10",
        "4-7 demonstrations suffice (§5.3 (4))",
        "§5.3 (4) (no figure or table)",
        "on the difficulty study's demos axis (its seeds, stated), for the paper's method "
        "(ibe) and its unit-free form (ibe-z), paired on seeds: *suffice*, at 4 and 7 "
        "demonstrations success >= the breaking rate (90 %) and not lower than at 10 by "
        "McNemar's exact test; *too many*, at 10 demonstrations success lower than at 7 by "
        "McNemar or cycle time longer by the exact sign test; reproduced if both halves "
        "hold for both methods, not reproduced if none does, partly otherwise",
        "difficulty.demos_claim",
    ),
)


def claim(number: str) -> Claim:
    """The claim labelled ``number``.

    Raises:
        KeyError: no such claim (the labels are those of :data:`CLAIMS`).
    """
    for c in CLAIMS:
        if c.number == number:
            return c
    raise KeyError(f"no claim {number!r}; claims: {', '.join(c.number for c in CLAIMS)}")


def rules_text() -> str:
    """Every verdict rule, in claim order: ``"1 reproduced if ...; 2 ...; 9 ..."``."""
    return "; ".join(f"{c.number} {c.rule}" for c in CLAIMS)
