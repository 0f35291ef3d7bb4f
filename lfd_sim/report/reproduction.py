"""The reproduction report's text: ``REPORT.md`` from a results directory.

The results come through :class:`~.data.Results` (the one loader), the tables and
verdicts from :mod:`.tables`, :mod:`.claims.scale` and :mod:`.claims.execution`,
and each claim's statement, the paper's figure and the verdict rule from :mod:`.paper`.
This module only writes prose around them; one concept (~550 lines): the report is one
document, read top to bottom, and its sections are kept in that order here.
"""

from __future__ import annotations

import math
import os
from collections import Counter
from collections.abc import Callable
from pathlib import Path

import numpy as np

from lfd_sim.learning.search.budget import SF_SAMPLE
from lfd_sim.report.anytime import anytime_markdown, claim4_case_verdicts
from lfd_sim.report.captions import caption
from lfd_sim.report.claims.cut_in import cut_in_claim
from lfd_sim.report.claims.execution import JOINT_SHARE_DROPPED, dynamics_table, sharp_turn_claim
from lfd_sim.report.claims.pairs import metric_difference, sign_text, success_difference
from lfd_sim.report.claims.paper import (
    PAPER_CASES,
    PAPER_CURVATURE_PLANE,
    PAPER_K,
    PAPER_TABLE3,
    PAPER_VARIANCE,
    SF_NEAR,
    claim,
    rules_text,
)
from lfd_sim.report.claims.scale import noise_claim, unit_claim
from lfd_sim.report.data import Results
from lfd_sim.report.difficulty import demos_claim, difficulty_markdown
from lfd_sim.report.generalisation import generalisation_markdown
from lfd_sim.report.k_range import at_upper_bound, k_bound_markdown
from lfd_sim.report.k_tradeoff import chosen_ks, k_tradeoff_markdown
from lfd_sim.report.leaderboard import leaderboard_markdown
from lfd_sim.report.markdown import md_table, median_of, verdict_cell
from lfd_sim.report.sections import (
    Success,
    compute_section,
    constrained_section,
    discrimination_section,
    dmp_section,
    dmp_weights_text,
    heldout_section,
    intended_section,
    realism_section,
    third_party_section,
)
from lfd_sim.report.stage_times import recorded_stage_times, stage_times_line
from lfd_sim.report.tables import (
    TRACKING_MAX_DROPPED,
    curvature_key,
    curvature_table,
    cut_in_summary,
    exhaustive_k_table,
    failure_table,
    ibe_forms_table,
    ibe_term,
    ibe_terms_table,
    k_table,
    optimiser_table,
    quality_table,
    sf_share,
    sf_table,
    success_table,
    unit_multiple,
    variance_table,
)
from lfd_sim.results.episodes import write_atomic


def render_report(results: Results, figures: dict[str, str], source: str | None = None) -> str:
    """``REPORT.md`` from a results directory.

    Args:
        results: The loaded results.
        source: How the report names the results directory (default: its path).
        figures: Figure name -> link (relative to the report), e.g.
            ``{"success_rates": "report/success_rates.png"}``; names not present are
            simply not linked.
    """
    paper_cases = [c for c in PAPER_CASES if c in results.cases]
    k_lines, k_verdicts = k_table(results)
    curv_lines, curv_verdicts, curv_paired = curvature_table(results)
    var_lines, var_verdicts = variance_table(results)
    opt_lines, opt_verdicts = optimiser_table(results)
    sf_lines, sf_verdicts = sf_table(results)
    cut_lines, cut_verdict, cut_pooled = cut_in_summary(results)
    ablation_lines, cut_verdicts, cut_reading = cut_in_claim(results, paper_cases)
    anytime_verdicts, anytime_reading = (
        claim4_case_verdicts(results.anytime, paper_cases) if results.anytime else ({}, "")
    )

    def med(case: str, method: str, key: str, source: str = "learning") -> float:
        return median_of(results.values(case, method, key, source))

    def success(case: str, method: str) -> tuple[int, int]:
        rs = results.get(case, method)
        return sum(r.success for r in rs), len(rs)

    def link(name: str) -> list[str]:
        return [f"![{name}]({figures[name]})", "", caption(name), ""] if name in figures else []

    run = results.run
    versions = results.episodes[0].versions if results.episodes else {}
    n_opt = max(
        (r["runs"] for rows in results.optimisers["cases"].values() for r in rows.values()),
        default=0,
    )
    seeds = sorted({r.seed for r in results.episodes})
    # Methods that ran on fewer seeds than the sweep's (Method.max_seeds): said in the scope.
    seeds_of = {m: {r.seed for r in results.episodes if r.method == m} for m in results.methods}
    partial = [m for m in results.methods if len(seeds_of[m]) < len(seeds)]
    partial_seeds = sorted(set().union(*(seeds_of[m] for m in partial))) if partial else []
    lines = ["# lfd-sim reproduction report", ""]
    lines += [
        "Paper: Wang, Hu, El Zaatari, Li, Zhou, *Optimised Learning from Demonstrations for "
        "Collaborative Robots* (Gaussian noise strategy, IBE criterion, SA-RL search, B-spline "
        "cut-in). Definitions: `docs/DEFINITIONS.md`.",
        "Every number below is generated from the result files in "
        f"`{source or results.dir.as_posix()}/` by `lfd-sim paper-report`; nothing is typed "
        "by hand except the paper's own figures.",
        "",
        "Command that produced the results:",
        "",
        "```",
        run.get("command", "(not recorded: no run.json)"),
        "```",
        "",
        "Versions: " + ", ".join(f"{k} {v}" for k, v in versions.items()),
        "",
        f"Scope: {len(results.cases)} cases x {len(results.methods)} methods x "
        f"{len(seeds)} seeds"
        + (
            f" ({', '.join(partial)} on seeds {min(partial_seeds)}-{max(partial_seeds)} only)"
            if partial
            else ""
        )
        + f" = {len(results.episodes)} episodes; optimiser study "
        f"{n_opt} runs per optimiser and case; sf study "
        f"{max((len(s) for s in results.sf['cases'].values()), default=0)} seeds per case.",
        "",
    ]
    if run.get("stages"):
        lines += [stage_times_line(run, recorded_stage_times(results.dir)), ""]
    lines += [
        "Case mapping: the paper's case study 1 (barrier-free) is `case1_conveyor`, case "
        "study 2 (S-shape between obstacles) is `case2_obstacles`; `case3_narrow_passage` "
        "(§5.3, Fig. 19) and `case4_moving_conveyor` are ours. No parameter is set per case "
        "to match a paper figure: the search ranges, noise axes and theta are those of the "
        f"case files, the budget is {_budget_text(results)} of the index space for every "
        f"case, and the DMP uses {dmp_weights_text(results)} basis functions per axis "
        "everywhere.",
        "",
        "Spread: `median [q1, q3]` over seeds where a table says so; `median [95 % CI]` "
        "(the median's distribution-free interval) for every number compared between "
        "methods; rates as `k/n = rate [Wilson 95 %]`. Paired verdicts (same case and "
        "seed) are stated where they are used.",
        "",
        "## Claims of the paper, side by side",
        "",
    ]
    cs = paper_cases
    summary_rows = [
        [
            claim("1").title,
            claim("1").paper,
            "; ".join(
                f"{c}: BIC {med(c, 'bic', 'n_components'):g}, Eudis "
                f"{med(c, 'eudis', 'n_components'):g}, IBE {med(c, 'ibe', 'n_components'):g}"
                for c in cs
            ),
            verdict_cell(k_verdicts, cs),
        ],
        [
            claim("2").title,
            claim("2").paper,
            "; ".join(
                f"{c}: mean curvature ({PAPER_CURVATURE_PLANE[c]}) BIC "
                f"{med(c, 'bic', curvature_key(c)):.3g}, Eudis "
                f"{med(c, 'eudis', curvature_key(c)):.3g}, "
                f"IBE {med(c, 'ibe', curvature_key(c)):.3g} /m; paired on seeds, "
                + "; ".join(curv_paired.get(c, []))
                for c in cs
            ),
            verdict_cell(curv_verdicts, cs),
        ],
        [
            claim("2b").title,
            claim("2b").paper,
            "; ".join(
                f"{c}: lnK·BIC K {med(c, 'lnk-bic', 'n_components'):g}, success "
                f"{success(c, 'lnk-bic')[0]}/{success(c, 'lnk-bic')[1]}"
                for c in cs
            ),
            "case2_obstacles: "
            + (
                "reproduced"
                if success("case2_obstacles", "lnk-bic")[0] < success("case2_obstacles", "bic")[0]
                else "not reproduced"
            ),
        ],
        [
            claim("3").title,
            claim("3").paper,
            "; ".join(
                f"{c}: BIC "
                + "/".join(f"{med(c, 'bic', f'variance_{a}_mm2'):.3g}" for a in "xyz")
                + ", IBE "
                + "/".join(f"{med(c, 'ibe', f'variance_{a}_mm2'):.3g}" for a in "xyz")
                + " mm²"
                for c in cs
            ),
            verdict_cell(var_verdicts, cs),
        ],
        [
            claim("4").title,
            claim("4").paper,
            "; ".join(
                f"{c}: SA-RL {results.optimisers['cases'][c]['sa-rl']['success_rate']:.0%}, "
                f"SA {results.optimisers['cases'][c]['sa']['success_rate']:.0%}"
                for c in cs
                if c in results.optimisers["cases"]
            )
            + (f"; anytime curves at the budget: {anytime_reading}" if anytime_reading else ""),
            verdict_cell(anytime_verdicts or opt_verdicts, cs),
        ],
        [
            claim("5").title,
            claim("5").paper,
            f"share of (seed, sf×m), m in [{SF_NEAR[0]:g}, {SF_NEAR[1]:g}], that choose as "
            "sf×1 does: "
            + "; ".join(f"{c}: {sf_share(results, c):.2f}" for c in cs if c in results.sf["cases"]),
            verdict_cell(sf_verdicts, cs),
        ],
        [
            claim("6").title,
            claim("6").paper,
            "BIC and Eudis paths cut in from the offset start, pooled over cases: "
            + cut_pooled
            + (f"; against the ablation: {cut_reading}" if cut_reading else ""),
            verdict_cell(cut_verdicts, cs) if cut_verdicts else cut_verdict,
        ],
    ]
    for row, reading in zip(summary_rows, _readings(results, cs, med, success), strict=True):
        row.append(reading)
    unit_row, unit_section = unit_claim(results.units, cs)
    noise_row, noise_section = noise_claim(results, cs, curvature_key)
    turn_row, turn_section, _ = sharp_turn_claim(results, results.min_jerk, cs)
    demos_row, _ = demos_claim(results.difficulty, results.difficulty_episodes, cs)
    summary_rows += [r for r in (unit_row, noise_row, turn_row, demos_row) if r]
    lines += md_table(["claim", "paper", "ours", "verdict", "reading"], summary_rows)
    tally = Counter(
        v
        for verdicts in (k_verdicts, curv_verdicts, var_verdicts, opt_verdicts, sf_verdicts)
        for c, v in verdicts.items()
        if c in cs
    )
    lines += [
        "Over the paper's two case studies and claims 1-5: "
        + ", ".join(f"{tally[v]} {v}" for v in ("reproduced", "partly", "not reproduced"))
        + " (case, claim) pairs. Task success, which the paper did not measure: "
        + "; ".join(
            f"{c}: IBE {success(c, 'ibe')[0]}/{success(c, 'ibe')[1]}, ln K · BIC "
            f"{success(c, 'lnk-bic')[0]}/{success(c, 'lnk-bic')[1]}, BIC "
            f"{success(c, 'bic')[0]}/{success(c, 'bic')[1]}, DMP "
            f"{success(c, 'dmp')[0]}/{success(c, 'dmp')[1]}"
            for c in results.cases
        )
        + " (details in the simulation-only results).",
        "",
    ]
    lines += [
        "Verdict rules (stated in `lfd_sim/report/claims/paper.py`, each applied by the function "
        f"it names): {rules_text()}.",
        "",
        "### 1. Number of clusters",
        "",
        "K chosen by each method's SA-RL search within the budget (sweep):",
        "",
        *k_lines,
        *_k_bound_lines(results),
        "K at each criterion's global minimum of the exhaustive noise-grid table (sf study seeds):",
        "",
        *exhaustive_k_table(results),
        "IBE's two terms at its chosen index: with the DESIGN units (mm) BIC is large and "
        "its spread small compared with its size, so ln K · BIC / sf is far larger than "
        "Eudis and grows with ln K; IBE then behaves like ln K · BIC: its median K is "
        + ", ".join(f"{c} {med(c, 'ibe', 'n_components'):g}" for c in results.cases)
        + ".",
        "",
        *ibe_terms_table(results),
        "### 2. Curvature of the paths",
        "",
        "Curvature [1/m] projected on the paper's plane of the reproduced path (GMR output "
        "or DMP rollout from the demos' start, before any adaptation, resampled evenly in "
        "length), and the mean curvature of the carry path actually commanded (after the "
        "cut-in). The last column counts the seeds where IBE's path has the lower mean "
        "curvature than that row's method (paired: same demos).",
        "",
        *curv_lines,
    ]
    for c in results.cases:
        lines += link(f"{c}_paths") + link(f"{c}_curvature")
    lines += [
        "### 3. Variance between the demonstrations and the reproduced path (Tables 4-7)",
        "",
        "Per-axis variance point by point between the reproduced path (before the cut-in, "
        "from the demos' start) and the noise-free demos. BIC searches without noise as in "
        "Tables 4/6; IBE with noise as in Tables 5/7. The floor row is the variance of the "
        "demos about their own pointwise mean, which no path can beat: our demonstrator "
        "varies the pick point, the via-points and the timing between demos (case files "
        "and the human-motion model), "
        f"so the floor is {_floor_range(results)} mm² where the paper's reproduced paths "
        f"are {_paper_variance_range()} mm² from its demos: those demos must have been far "
        "closer to one another. Absolute values are therefore not comparable with the "
        "paper's; the claim tested is the order IBE < BIC.",
        "",
        *var_lines,
        "### 4. Optimisers (Table 3)",
        "",
        f"Global minimum of the exhaustive IBE table found within the {_budget_text(results)} "
        f"budget (lazy sf from a {SF_SAMPLE}-index sample, charged), seed-0 demos of each "
        "case:",
        "",
        *opt_lines,
        *link("optimisers"),
        "### 5. Scaling factor sf (Fig. 20-21)",
        "",
        "K chosen by IBE on the exhaustive table when sf is a multiple of "
        "std(BIC)/std(Eudis) over that table:",
        "",
        *sf_lines,
    ]
    for c in results.cases:
        lines += link(f"{c}_k_sf")
    forms = ibe_forms_table(results, paper_cases)
    if forms:
        lines += [
            "The paper's IBE as written against the sweep's: `ibe-paper` computes sf over the "
            "whole table, as the paper's pseudo-code states, then searches; `ibe` estimates sf "
            "from a 15-index sample within its budget (seeds 0-9, where both ran):",
            "",
            *forms,
        ]
    lines += [
        "### 6. Cut-in",
        "",
        "Every episode starts from an object position offset from the demos' pick point "
        "(case file `test.start_offset`, plus jitter); the GMR methods cut in with the "
        "B-spline of §4.4 at the grasp point. Success of the two criteria whose paths keep "
        "the demonstrated shape:",
        "",
        *cut_lines,
        *(
            [
                "Against the cut-in ablation (claim 6's rule): the same searches, the start "
                "adapted by a straight join from the grasp to the path's start (`-join`, the "
                "paper's redundant turn) or by the offset faded linearly along the path "
                "(`-blend`), paired on seeds:",
                "",
                *ablation_lines,
            ]
            if ablation_lines
            else []
        ),
        *unit_section,
        *noise_section,
        *turn_section,
        "## Simulation-only results",
        "",
        *realism_section(results),
        "### Task success (object grasped, carried without collision, resting in the box)",
        "",
        *success_table(results),
        *link("success_rates"),
        "### Failure reasons",
        "",
        *failure_table(results),
        "### Tracking, jerk, clearance and time",
        "",
        "Over the successful episodes (a failed episode completed no task), median [95 % "
        "CI]: tracking error is physical TCP against target during the carry; jerk is the "
        "integrated squared jerk of the executed carry; clearance is the least distance of "
        "the executed TCP path to an obstacle (no obstacle in "
        + (", ".join(_cases_without(results, "min_clearance_m")) or "none")
        + "). The learned path's length and the wall times (per cell on one worker) are over "
        "every episode. " + TRACKING_MAX_DROPPED,
        "",
        *quality_table(results),
        "### Execution: cycle time and dynamics",
        "",
        "Carries timed time-optimally under the UR5e's joint limits (`docs/DEFINITIONS.md`, "
        "Metrics); the cycle time runs from the start to the end of the retreat. Every "
        "column is over the successful episodes only, median [95 % CI]. " + JOINT_SHARE_DROPPED,
        "",
        *dynamics_table(results),
    ]
    lines += dmp_section(results, success)
    lines += third_party_section(results, success)
    lines += heldout_section(results)
    lines += intended_section(results)
    lines += constrained_section(results, success)
    lines += discrimination_section(results)
    lines += compute_section(results)
    lines += link("compute_quality")
    if results.difficulty is not None:
        lines += [
            "### Difficulty axes: where each method breaks",
            "",
            *difficulty_markdown(results.difficulty, results.difficulty_episodes),
        ]
        for c, axes in results.difficulty["cases"].items():
            for axis in axes:
                lines += link(f"{c}_difficulty_{axis}")
    if results.anytime is not None:
        lines += [
            "### Anytime optimiser curves: reaching the global minimum over many landscapes",
            "",
            *anytime_markdown(results.anytime),
        ]
        for criterion in results.anytime["criteria"]:
            lines += link(f"anytime_{criterion}")
    if results.k_tradeoff is not None:
        chosen = chosen_ks(results.episodes, results.k_tradeoff["cases"])
        lines += [
            "### The K trade-off: the GMR path at fixed K",
            "",
            *k_tradeoff_markdown(results.k_tradeoff, chosen),
        ]
        for c in results.k_tradeoff["cases"]:
            lines += link(f"{c}_k_tradeoff")
    if results.generalisation is not None:
        episodes, families = results.generalisation
        kept = {
            m: [r for c in results.cases for r in results.get(c, m) if not r.discarded]
            for m in results.methods
        }
        shipped = {m: (sum(r.success for r in rs), len(rs)) for m, rs in kept.items()}
        lines += [
            "### Generalisation: procedural task families",
            "",
            *generalisation_markdown(episodes, families, results.methods, shipped),
        ]
    for c in results.cases:
        lines += link(f"{c}_k_bic_sigma")
    label = source or results.dir.as_posix()
    board = leaderboard_markdown(
        results.leaderboard, heading="##", rename=(str(results.dir), label)
    )
    lines += ["", *board.splitlines(), ""]
    lines += link("pairs")
    if not results.leaderboard["datasets"]:
        lines += ["", "The LASA protocol has not been run (`lfd-sim evaluate --dataset lasa`)."]
    return "\n".join(lines).rstrip() + "\n"


def _k_bound_lines(results: Results) -> list[str]:
    """The share of each method's cells at the K range's upper bound (shipped cases with
    figure data), or nothing when no case has figure data."""
    if not results.k_max:
        return []
    counts = at_upper_bound(results.episodes, results.k_max)
    return k_bound_markdown(counts, results.k_max.values())


def _readings(
    results: Results, cases: list[str], med: Callable[..., float], success: Success
) -> list[str]:
    """One generated sentence per claim row, with the numbers a verdict alone hides."""

    def same_k(case: str) -> str:
        ibe = {r.seed: r.learning.get("n_components") for r in results.get(case, "ibe")}
        lnk = {r.seed: r.learning.get("n_components") for r in results.get(case, "lnk-bic")}
        common = sorted(set(ibe) & set(lnk))
        return f"{sum(ibe[s] == lnk[s] for s in common)}/{len(common)}"

    def wins(case: str, method: str) -> str:  # successes k/n
        k, n = success(case, method)
        return f"{k}/{n}"

    def k_at(case: str, i: int) -> float:
        rows = results.sf["cases"].get(case, {}).values()
        return median_of(np.array([row["ibe"][i]["k"] for row in rows], dtype=float))

    def x_var(case: str, method: str, key: str = "variance_x_mm2") -> float:
        return med(case, method, key)

    study = results.optimisers["cases"]
    multiples = results.sf["multiples"]
    unit = unit_multiple(multiples)

    def paired(case: str, a: str, b: str, key: str, unit: str) -> str:
        d = metric_difference(results.get(case, a), results.get(case, b), key, "learning")
        return f"{a} - {b} {sign_text(d, unit, '{:+.3g}')}"

    def mcnemar(case: str, a: str, b: str) -> str:
        a_only, b_only, p = success_difference(results.get(case, a), results.get(case, b))
        return f"only {a} {a_only}, only {b} {b_only} (McNemar p = {p:.2g})"

    return [
        "; ".join(
            f"{c}: IBE picks ln K · BIC's K in {same_k(c)} seeds; ln K · BIC / sf "
            f"{median_of(ibe_term(results, c)):.3g} mm against Eudis "
            f"{med(c, 'ibe', 'eudis_mm'):.3g} mm at IBE's choice; paired K "
            f"{paired(c, 'ibe', 'bic', 'n_components', '')}, "
            f"{paired(c, 'ibe', 'eudis', 'n_components', '')}"
            for c in cases
        ),
        "; ".join(
            f"{c}: ln K · BIC {med(c, 'lnk-bic', curvature_key(c)):.3g}, DMP "
            f"{med(c, 'dmp', curvature_key(c)):.3g} /m"
            for c in cases
        )
        + " (same plane, same statistic)",
        "; ".join(
            f"{c}: success IBE {wins(c, 'ibe')}, ln K · BIC {wins(c, 'lnk-bic')}, BIC "
            f"{wins(c, 'bic')}, DMP {wins(c, 'dmp')}; paired {mcnemar(c, 'lnk-bic', 'bic')}"
            for c in cases
        ),
        "; ".join(
            f"{c}: paired variance "
            + ", ".join(
                f"{a}: {paired(c, 'ibe', 'bic', f'variance_{a}_mm2', ' mm²')}" for a in "xyz"
            )
            + f"; x variance IBE / BIC = {x_var(c, 'ibe') / x_var(c, 'bic'):.2f}, BIC / floor "
            f"= {x_var(c, 'bic') / x_var(c, 'bic', 'demo_spread_x_mm2'):.3f}, floor "
            f"{x_var(c, 'bic', 'demo_spread_x_mm2'):.3g} mm²"
            for c in cases
        ),
        "; ".join(
            f"{c}: SA-RL {study[c]['sa-rl']['success_rate']:.0%} (paper "
            f"{PAPER_TABLE3[c]['sa-rl']:.0%}), SA {study[c]['sa']['success_rate']:.0%} "
            f"(paper {PAPER_TABLE3[c]['sa']:.0%}); SA-RL spends "
            f"{study[c]['sa-rl']['mean_evaluations']:.0f} of {study[c]['sa-rl']['budget']} "
            "evaluations (paper: global minimum within 10 steps)"
            for c in cases
            if c in study
        ),
        "; ".join(
            f"{c}: median IBE K {k_at(c, 0):g} at sf×{multiples[0]:.2g}, {k_at(c, unit):g} "
            f"at sf×1, {k_at(c, len(multiples) - 1):g} at sf×{multiples[-1]:.2g} (paper's "
            f"IBE K {PAPER_K[c]['ibe']})"
            for c in cases
            if c in results.sf["cases"]
        ),
        "DMP (start reset instead of a cut-in): "
        + ", ".join(f"{c} {wins(c, 'dmp')}" for c in results.cases),
    ]


def _budget_text(results: Results) -> str:
    """The optimisers' budget as a share of the table, from the optimiser study."""
    shares = {
        r["budget"] / r["table_size"]
        for rows in results.optimisers["cases"].values()
        for name, r in rows.items()
        if name != "exhaustive"
    }
    return " / ".join(f"{100 * v:.0f} %" for v in sorted(shares)) or "-"


def _floor_range(results: Results) -> str:
    floors = [
        median_of(results.values(c, "bic", f"demo_spread_{a}_mm2", "learning"))
        for c in results.cases
        for a in "xyz"
    ]
    floors = [f for f in floors if math.isfinite(f)]
    return f"{min(floors):.3g}-{max(floors):.3g}" if floors else "-"


def _paper_variance_range() -> str:
    values = [v for rows in PAPER_VARIANCE.values() for axes in rows.values() for v in axes]
    return f"{min(values):g}-{max(values):g}"


def _cases_without(results: Results, metric: str) -> list[str]:
    """Cases where no method recorded ``metric`` (e.g. clearance with no obstacle)."""
    return [
        c
        for c in results.cases
        if not any(results.values(c, m, metric).size for m in results.methods)
    ]


def figure_links(figures_dir: Path, report_path: Path) -> dict[str, str]:
    """Every PNG in ``figures_dir`` by stem, as a link relative to the report's folder."""
    base = Path(report_path).resolve().parent
    return {
        p.stem: Path(os.path.relpath(p.resolve(), base)).as_posix()
        for p in sorted(Path(figures_dir).glob("*.png"))
    }


def write_paper_report(
    results_dir: Path, figures_dir: Path, report_path: Path, source: str | None = None
) -> str:
    """Render the report of ``results_dir`` with the figures of ``figures_dir`` linked
    relative to ``report_path``, write it there atomically, and return it."""
    report_path = Path(report_path)
    text = render_report(
        Results(results_dir), figure_links(figures_dir, report_path), source=source
    )
    report_path.parent.mkdir(parents=True, exist_ok=True)
    write_atomic(report_path, text)
    return text
