"""The report's tables, each computed from a :class:`~.data.Results`, and the
verdict of its claim by the rule :mod:`.paper` states (claims 1-6)."""

from __future__ import annotations

import math
from collections import Counter

import numpy as np

from lfd_sim.report.claims.pairs import CLAIM_ALPHA, higher, lower, metric_difference, sign_text
from lfd_sim.report.claims.paper import (
    PAPER_CURVATURE_PLANE,
    PAPER_K,
    PAPER_TABLE3,
    PAPER_VARIANCE,
    SF_NEAR,
)
from lfd_sim.report.data import GMR_METHODS, Results
from lfd_sim.report.markdown import md_table, median_ci, median_of, rate, spread
from lfd_sim.statistics import rank_correlation, wilson_interval


def success_table(results: Results) -> list[str]:
    """Task success per case and method: k/n = rate [Wilson 95 %]."""
    rows = []
    for case in results.cases:
        row = [case]
        for method in results.methods:
            rs = results.get(case, method)
            row.append(rate(sum(r.success for r in rs), len(rs)))
        rows.append(row)
    return md_table(["case", *map(results.label, results.methods)], rows)


def failure_table(results: Results) -> list[str]:
    """Failure reasons (first failure of each episode) per case and method."""
    rows = []
    for case in results.cases:
        row = [case]
        for method in results.methods:
            counts = Counter(r.reason for r in results.get(case, method) if not r.success)
            row.append(", ".join(f"{k} {v}" for k, v in sorted(counts.items())) or "-")
        rows.append(row)
    return md_table(["case", *map(results.label, results.methods)], rows)


#: Why the report gives no tracking maximum: the episode's largest tracking error falls in
#: the phases every method shares (the retreat or the descent, where the controller lags a
#: fixed motion), not in the carry, so it is one of a few values per (case, seed) whatever
#: the method (2.52 mm in 941 of 2,639 successful episodes, five values 87.5 % of them).
TRACKING_MAX_DROPPED = (
    "No tracking maximum: the episode's largest tracking error falls in the phases every "
    "method shares (the retreat or the descent, where the controller lags a fixed motion), "
    "not in the carry, so it takes one of a few values per (case, seed) whatever the method. "
    "The tracking rms is the carry's."
)


def quality_table(results: Results) -> list[str]:
    """Per case and method, over the successful episodes: median [95 % CI] of tracking,
    jerk, clearance and time; the learned path's length and the wall times over every
    episode."""
    columns: list[tuple[str, str, str, float, str, bool]] = [
        ("tracking rms [mm]", "metrics", "tracking_error_rms_m", 1000.0, "{:.2f}", True),
        ("executed jerk [m²/s⁵]", "metrics", "executed_squared_jerk_m2_s5", 1.0, "{:.3g}", True),
        ("min clearance [mm]", "metrics", "min_clearance_m", 1000.0, "{:.1f}", True),
        ("path length [m]", "metrics", "path_path_length_m", 1.0, "{:.3f}", False),
        ("sim time [s]", "metrics", "episode_sim_time_s", 1.0, "{:.1f}", True),
        ("learning wall [s]", "timings", "learning_s", 1.0, "{:.2f}", False),
        ("episode wall [s]", "timings", "episode_s", 1.0, "{:.2f}", False),
        ("cell wall [s]", "timings", "total_s", 1.0, "{:.2f}", False),
    ]
    rows = []
    for case in results.cases:
        for method in results.methods:
            row = [case, results.label(method)]
            for _, source, key, scale, fmt, successes in columns:
                values = results.values(case, method, key, source, success_only=successes)
                row.append(median_ci(values, fmt, scale))
            rows.append(row)
    return md_table(["case", "method", *(c[0] for c in columns)], rows)


def k_table(results: Results) -> tuple[list[str], dict[str, str]]:
    """Claim 1: K per criterion (median [IQR] over seeds) against the paper's K."""
    rows, verdicts = [], {}
    for case in results.cases:
        med = {
            m: median_of(results.values(case, m, "n_components", "learning")) for m in GMR_METHODS
        }
        paper = PAPER_K.get(case)
        row = [case]
        for m in ("bic", "eudis", "ibe", "lnk-bic", "ibe-z", "ibe-constrained"):
            ours = spread(results.values(case, m, "n_components", "learning"), "{:g}")
            if paper and m in paper:
                ours = f"{ours} (paper {paper[m]})"
            row.append(ours)
        rows.append(row)
        if med["ibe"] < min(med["bic"], med["eudis"]):
            full = med["bic"] > med["eudis"]
            if paper:  # the claim names values too: each within max(2, 30 %) of the paper's
                full = full and all(abs(med[m] - k) <= max(2.0, 0.3 * k) for m, k in paper.items())
            verdicts[case] = "reproduced" if full else "partly"
        else:
            verdicts[case] = "not reproduced"
    table = md_table(["case", "bic", "eudis", "ibe", "lnk-bic", "ibe-z", "ibe-constrained"], rows)
    return table, verdicts


def ibe_terms_table(results: Results) -> list[str]:
    """Why IBE chooses so few clusters: its two terms at the chosen index."""
    rows = []
    for case in results.cases:
        rs = results.get(case, "ibe")
        term1 = ibe_term(results, case)
        term2 = [s.eudis_mm for r in rs if (s := r.learning_record.search) is not None]
        bic = results.values(case, "ibe", "bic", "learning")
        sf = results.values(case, "ibe", "sf", "learning")
        sf0 = np.array([row["sf0"] for row in results.sf["cases"].get(case, {}).values()])
        rows.append(
            [
                case,
                spread(bic, "{:.4g}"),
                spread(sf, "{:.3g}"),
                spread(sf0, "{:.3g}"),
                spread(term1, "{:.4g}"),
                spread(np.asarray(term2), "{:.4g}"),
            ]
        )
    return md_table(
        [
            "case",
            "BIC at the choice",
            "sf (15-index sample)",
            "sf (whole table)",
            "ln K · BIC / sf [mm]",
            "Eudis [mm]",
        ],
        rows,
    )


CURVATURE_METHODS = ("bic", "eudis", "ibe", "lnk-bic", "dmp")


def curvature_key(case: str, which: str = "mean") -> str:
    """Learning-record key of the reproduced path's curvature on the paper's plane."""
    return f"reproduced_curvature_{PAPER_CURVATURE_PLANE.get(case, 'xy')}_{which}_per_m"


def curvature_table(
    results: Results,
) -> tuple[list[str], dict[str, str], dict[str, list[str]]]:
    """Claim 2: curvature of the reproduced path on the paper's plane, per method; the
    verdict per case; and per case the paired statistics the verdict read."""
    rows, verdicts = [], {}
    readings: dict[str, list[str]] = {}
    for case in results.cases:
        plane = PAPER_CURVATURE_PLANE.get(case, "xy")
        mean_key, max_key = curvature_key(case), curvature_key(case, "max")
        carry_key = f"path_curvature_{plane}_mean_per_m"
        per_seed = {
            m: {
                r.seed: r.learning[mean_key]
                for r in results.get(case, m)
                if r.learning.get(mean_key) is not None
            }
            for m in CURVATURE_METHODS
        }
        for m in CURVATURE_METHODS:
            row = [
                case,
                plane,
                m,
                spread(results.values(case, m, mean_key, "learning"), "{:.3g}"),
                spread(results.values(case, m, max_key, "learning"), "{:.3g}"),
                spread(results.values(case, m, carry_key), "{:.3g}"),
            ]
            if m in ("bic", "eudis"):
                common = sorted(set(per_seed["ibe"]) & set(per_seed[m]))
                below = sum(per_seed["ibe"][s] < per_seed[m][s] for s in common)
                row.append(f"{below}/{len(common)}")
            else:
                row.append("")
            rows.append(row)
        # Lower curvature only counts with the shape kept: paired on seeds, IBE's
        # held-out DTW must not be higher than the other's (a straight line is smoothest).
        ibe = results.get(case, "ibe")
        held = []
        for other in ("bic", "eudis"):
            curv = metric_difference(ibe, results.get(case, other), mean_key, "learning")
            dtw = metric_difference(ibe, results.get(case, other), "heldout_dtw_mm")
            held.append(lower(curv, CLAIM_ALPHA) and not higher(dtw, CLAIM_ALPHA))
            readings.setdefault(case, []).append(
                f"IBE - {other.upper() if other == 'bic' else 'Eudis'}: curvature "
                f"{sign_text(curv, ' /m')}; held-out DTW {sign_text(dtw, ' mm')}"
            )
        verdicts[case] = "reproduced" if all(held) else "partly" if any(held) else "not reproduced"
    header = [
        "case",
        "plane",
        "method",
        "reproduced path: mean [1/m]",
        "reproduced path: max [1/m]",
        "commanded carry path: mean [1/m]",
        "seeds where IBE's mean is lower",
    ]
    return md_table(header, rows), verdicts, readings


def variance_table(results: Results) -> tuple[list[str], dict[str, str]]:
    """Claim 3 (Tables 4-7): per-axis variance between reproduced path and demos."""
    rows, verdicts = [], {}
    for case in results.cases:
        medians = {}
        for m in ("bic", "ibe", "eudis", "lnk-bic", "dmp"):
            cells = []
            med = []
            for axis in "xyz":
                v = results.values(case, m, f"variance_{axis}_mm2", "learning")
                cells.append(spread(v, "{:.3g}"))
                med.append(median_of(v))
            medians[m] = med
            paper = PAPER_VARIANCE.get(case, {}).get(m)
            paper_text = " / ".join(f"{p:g}" for p in paper) if paper else "-"
            rows.append([case, m, *cells, paper_text])
        floor = [
            spread(results.values(case, "bic", f"demo_spread_{a}_mm2", "learning"), "{:.3g}")
            for a in "xyz"
        ]
        rows.append([case, "floor: demos about their mean", *floor, "-"])
        lower = sum(i < b for i, b in zip(medians["ibe"], medians["bic"], strict=True))
        verdicts[case] = {3: "reproduced", 0: "not reproduced"}.get(lower, "partly")
    header = ["case", "method", "x [mm²]", "y [mm²]", "z [mm²]", "paper x / y / z [mm²]"]
    return md_table(header, rows), verdicts


def optimiser_table(results: Results) -> tuple[list[str], dict[str, str]]:
    """Claim 4 (Table 3): global-minimum success rate per optimiser, Wilson 95 %."""
    rows, verdicts = [], {}
    names: list[str] = []
    for case_rows in results.optimisers["cases"].values():
        names += [n for n in case_rows if n not in names and n != "exhaustive"]
    for case, case_rows in results.optimisers["cases"].items():
        row = [case]
        for name in names:
            r = case_rows.get(name)
            text = "-" if r is None else rate(r["hits"], r["runs"])
            paper = PAPER_TABLE3.get(case, {}).get(name)
            row.append(text if paper is None else f"{text} (paper {paper:.2f})")
        evals = case_rows.get("sa-rl", {}).get("mean_evaluations")
        budget = case_rows.get("sa-rl", {}).get("budget")
        row.append(f"{evals:.1f} of {budget}" if evals is not None else "-")
        rows.append(row)
        sarl, sa = case_rows.get("sa-rl"), case_rows.get("sa")
        if sarl and sa:
            lo_sarl = wilson_interval(sarl["hits"], sarl["runs"])[0]
            hi_sa = wilson_interval(sa["hits"], sa["runs"])[1]
            verdicts[case] = (
                "reproduced"
                if lo_sarl > hi_sa
                else ("partly" if sarl["hits"] > sa["hits"] else "not reproduced")
            )
    header = ["case", *names, "SA-RL evaluations"]
    return md_table(header, rows), verdicts


def unit_multiple(multiples: list[float]) -> int:
    """Index of the sf multiple nearest to 1 (the paper's sf)."""
    return min(range(len(multiples)), key=lambda i: abs(math.log(multiples[i])))


def sf_share(results: Results, case: str) -> float:
    """Share of (seed, multiple in :data:`SF_NEAR`, other than 1) whose IBE choice is the
    choice at sf×1."""
    multiples = results.sf["multiples"]
    unit = unit_multiple(multiples)
    near = [
        i
        for i, m in enumerate(multiples)
        if SF_NEAR[0] * 0.95 <= m <= SF_NEAR[1] * 1.05 and i != unit
    ]
    idx = [[tuple(c["index"]) for c in row["ibe"]] for row in results.sf["cases"][case].values()]
    same = sum(seed_idx[i] == seed_idx[unit] for seed_idx in idx for i in near)
    return same / (len(near) * len(idx))


def sf_table(results: Results) -> tuple[list[str], dict[str, str]]:
    """Claim 5 (Fig. 20-21): IBE's choice against sf over seeds."""
    multiples = results.sf["multiples"]
    shown = [i for i, m in enumerate(multiples) if _is_round(m)]
    rows, verdicts = [], {}
    for case, seeds in results.sf["cases"].items():
        ks = np.array([[c["k"] for c in row["ibe"]] for row in seeds.values()])
        share = sf_share(results, case)
        rows.append(
            [case, len(seeds)]
            + [spread(ks[:, i].astype(float), "{:g}") for i in shown]
            + [f"{share:.2f}"]
        )
        verdicts[case] = (
            "reproduced" if share >= 0.8 else ("partly" if share >= 0.5 else "not reproduced")
        )
    header = ["case", "seeds", *(f"K at sf×{multiples[i]:.2g}" for i in shown)]
    header.append(f"same choice as sf×1 for sf×[{SF_NEAR[0]:g}, {SF_NEAR[1]:g}]")
    return md_table(header, rows), verdicts


def exhaustive_k_table(results: Results) -> list[str]:
    """K at each criterion's global minimum of the exhaustive noise-grid table."""
    rows = []
    for case, seeds in results.sf["cases"].items():
        unit = unit_multiple(results.sf["multiples"])
        row = [case, len(seeds)]
        for name in ("bic", "eudis", "lnk-bic"):
            row.append(spread(np.array([s[name]["k"] for s in seeds.values()], float), "{:g}"))
        row.append(spread(np.array([s["ibe"][unit]["k"] for s in seeds.values()], float), "{:g}"))
        z = [s["ibe-z"]["k"] for s in seeds.values() if "ibe-z" in s]
        row.append(spread(np.array(z, float), "{:g}"))
        rows.append(row)
    return md_table(["case", "seeds", "bic", "eudis", "lnk-bic", "ibe", "ibe-z"], rows)


def ibe_forms_table(results: Results, cases: list[str]) -> list[str]:
    """The paper's IBE as written (``ibe-paper``: sf over the whole table) beside the
    sweep's (``ibe``: sf from a sample), seed by seed on the seeds both ran: each one's sf,
    K and outcome; and per case how closely ibe's K follows its sf (Spearman, every seed).
    [] without ibe-paper's cells."""
    rows, notes = [], []
    for case in cases:
        paper = {r.seed: r for r in results.get(case, "ibe-paper")}
        sampled = {r.seed: r for r in results.get(case, "ibe")}
        if not paper or not sampled:
            continue
        for seed in sorted(set(paper) & set(sampled)):
            row: list[str | int] = [case, seed]
            for r in (sampled[seed], paper[seed]):
                sf, k = r.learning.get("sf"), r.learning.get("n_components")
                outcome = "success" if r.success else (r.reason or "failed")
                row += ["-" if sf is None else f"{sf:.3g}", "-" if k is None else k, outcome]
            rows.append(row)
        pairs = [
            (float(r.learning["sf"]), float(r.learning["n_components"]))
            for r in sampled.values()
            if r.learning.get("sf") is not None and r.learning.get("n_components") is not None
        ]
        rho = rank_correlation([p[0] for p in pairs], [p[1] for p in pairs])
        if rho is not None:
            notes.append(
                f"{case}: ibe's K against its sampled sf over its {len(pairs)} seeds, Spearman "
                f"{rho[0]:.2f} (p = {rho[1]:.2g})"
            )
    if not rows:
        return []
    header = ["case", "seed", "ibe: sf (sample)", "K", "outcome"]
    header += ["ibe-paper: sf (whole table)", "K", "outcome"]
    return [*md_table(header, rows), "; ".join(notes) + ".", ""]


def cut_in_summary(results: Results) -> tuple[list[str], str, str]:
    """Claim 6: the cut-in adapts the path to the offset start (success of BIC / Eudis)."""
    rows = []
    k_all = n_all = 0
    for case in results.cases:
        row = [case]
        for m in ("bic", "eudis"):
            rs = results.get(case, m)
            k, n = sum(r.success for r in rs), len(rs)
            k_all, n_all = k_all + k, n_all + n
            row.append(rate(k, n))
        rows.append(row)
    lo = wilson_interval(k_all, n_all)[0] if n_all else 0.0
    # No method runs without the cut-in, so success from the offset start cannot credit it:
    # the verdict waits for that counterfactual (the cut-in ablation).
    verdict = f"pending (no run without the cut-in; pooled lower Wilson bound {lo:.2f})"
    pooled = rate(k_all, n_all)
    rows.append(["all", pooled, ""])
    return md_table(["case", "bic (cut-in)", "eudis (cut-in)"], rows), verdict, pooled


def _is_round(m: float) -> bool:
    """A multiple worth a column: within 5 % of 0.1, 0.25, 0.5, 1, 2, 4 or 10."""
    return any(abs(math.log10(m / r)) < 0.02 for r in (0.1, 0.25, 0.5, 1.0, 2.0, 4.0, 10.0))


def ibe_term(results: Results, case: str) -> np.ndarray:
    """ln K * BIC / sf at IBE's choice, per seed [mm]."""
    terms = [r.learning_record.ibe_first_term_mm for r in results.get(case, "ibe")]
    return np.array([t for t in terms if t is not None])
