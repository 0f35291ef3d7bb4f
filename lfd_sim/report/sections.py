"""The report's simulation-only sections past the tables: the demonstrations against real
recordings, the DMP, the third-party baselines, the held-out errors, the constrained IBE,
and how well the shipped cases tell the methods apart (paired and unpaired)."""

from __future__ import annotations

import math
from collections import Counter
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

from lfd_sim.learning.data.recording_stats import STATISTIC_LABELS
from lfd_sim.report.data import GMR_METHODS, Results
from lfd_sim.report.markdown import md_table, median_of, rate, spread
from lfd_sim.results.episodes import EpisodeResult
from lfd_sim.results.paired import compare
from lfd_sim.statistics import discrimination

#: (case, method) -> (successes, episodes).
Success = Callable[[str, str], tuple[int, int]]


def realism_section(results: Results) -> list[str]:
    """What the shipped demonstrator records through the simulated arm, per case, against
    the real recordings its hand was calibrated on (median and range over them), with each
    case's ratio to the real median."""
    study = results.realism
    if study is None:
        return []
    real = study["recordings"]
    cases = [c for c in results.cases if c in study["cases"]]
    counts = {study["demonstrations"][c] for c in cases}
    demos = (
        f"{counts.pop()} training demonstrations" if len(counts) == 1 else "training demonstrations"
    )
    rows = []
    for key, label in STATISTIC_LABELS:
        if key not in real:
            continue
        med, low, high = real[key]
        cells = []
        for case in cases:
            value = study["cases"][case][key][0]
            cells.append(f"{value:.3g} ({value / med:.2f})" if med else f"{value:.3g}")
        rows.append([label, f"{med:.3g} ({low:.3g}-{high:.3g})", *cells])
    tremor = []
    paper = study.get("paper_tremor")
    key = "band_8_12_mm"
    if paper is not None and key in real:
        value, (med, _, high) = paper["stats"][key][0], real[key]
        tremor = [
            "The paper's trembling regime, the difficulty study's level "
            f"`tremor={paper['level']:g}` (lfd-sim 0.2's hand tremor), records on "
            f"{paper['case']} an 8-12 Hz deviation of "
            f"{value:.3g} mm over the motion: {value / med:.0f} x the real recordings' median and "
            f"{value / high:.0f} x the most trembling of them ({high:.3g} mm).",
            "",
        ]
    return [
        "### The demonstrations against real recordings",
        "",
        f"Every shipped case's demonstrator is the hand `{study['hand']}`, calibrated on ten "
        "kinesthetic recordings of a real UR5e (one person dragging the arm, ~500 Hz; "
        "B. Hertel and S. R. Ahmadzadeh, IROS 2021; the recordings are not part of this "
        "package, its hand file keeps their statistics). Per statistic (`docs/DEFINITIONS.md`, "
        "Recording statistics): the recordings' median (range over the ten), and the median "
        f"over each case's {demos} of seed {study['seed']}, recorded "
        "through the simulated arm (`realism.json`), with its ratio to the real median:",
        "",
        *md_table(["statistic", "real UR5e", *cases], rows),
        *tremor,
    ]


def discrimination_section(results: Results) -> list[str]:
    """How well the shipped suite tells the methods apart, per case: the pairs the paired
    rule separates, the pairs with disjoint Wilson intervals, the saturated methods, and
    the rank-1 methods by the paired rule."""
    rows = []
    for case in results.cases:
        counts = {}
        cells = []
        for method in results.methods:
            rs = results.get(case, method)
            cells += rs
            counts[method] = (sum(r.success for r in rs), len(rs))
        disjoint, pairs, saturated = discrimination(counts)
        paired = compare(cells)
        rows.append(
            [
                case,
                f"{paired.separated()}/{len(paired.pairs)}",
                f"{disjoint}/{pairs}",
                f"{len(saturated)}: {', '.join(saturated)}",
                ", ".join(paired.label(m) for m in paired.best()),
            ]
        )
    return [
        "### How well the shipped cases tell the methods apart",
        "",
        "Per case, over its seeds: the method pairs the paired rule separates (McNemar on "
        "success, then the sign test on cycle time over the seeds both succeed, Holm over "
        "the case's pairs), the pairs whose success intervals (Wilson 95 %, unpaired) are "
        "disjoint, the methods at >= 95 % success (saturated: success alone cannot rank "
        "them; their paired cycle times still can), and the methods ranked 1 on the case.",
        "",
        *md_table(
            [
                "case",
                "pairs separated (paired)",
                "disjoint pairs (Wilson)",
                "methods at >= 95 %",
                "rank 1 (paired)",
            ],
            rows,
        ),
    ]


def dmp_section(results: Results, success: Success) -> list[str]:
    if "dmp" not in results.methods:
        return []
    rows = []
    for case in results.cases:
        best = max(GMR_METHODS, key=lambda m: (success(case, m)[0], m == "ibe"))
        k, n = success(case, "dmp")
        kb, nb = success(case, best)
        ki, ni = success(case, "ibe")
        var = [
            median_of(results.values(case, "dmp", f"variance_{a}_mm2", "learning")) for a in "xyz"
        ]
        rows.append(
            [
                case,
                rate(k, n),
                rate(ki, ni),
                f"{best}: {rate(kb, nb)}",
                "/".join(f"{v:.3g}" for v in var),
            ]
        )
    return [
        "### DMP baseline against the GMM/GMR methods",
        "",
        f"`dmp`: one movement_primitives DMP ({dmp_weights_text(results)} Gaussian basis "
        "functions per axis) imitating the mean of the time-aligned demos, its start set to "
        "the grasp point and its goal kept; the same tracker and predicates as the GMR "
        "methods. It searches nothing, so its learning time is a single fit.",
        "",
        *md_table(["case", "dmp", "ibe", "best GMR method", "dmp variance x/y/z [mm²]"], rows),
    ]


def third_party_section(results: Results, success: Success) -> list[str]:
    """ProMP and the gmr package's GMM/GMR against the project's own BIC and the DMP."""
    if "promp" not in results.methods or "gmr-bic" not in results.methods:
        return []
    rows = []
    for case in results.cases:
        fails = Counter(r.reason for r in results.get(case, "promp") if not r.success)
        k_pairs = [
            (a.learning.get("n_components"), b.learning.get("n_components"))
            for a, b in zip(results.get(case, "gmr-bic"), results.get(case, "bic"), strict=False)
        ]
        close = sum(a is not None and b is not None and abs(a - b) <= 2 for a, b in k_pairs)
        rows.append(
            [
                case,
                rate(*success(case, "gmr-bic")),
                rate(*success(case, "bic")),
                f"{spread(results.values(case, 'gmr-bic', 'n_components', 'learning'), '{:g}')}"
                f" / {spread(results.values(case, 'bic', 'n_components', 'learning'), '{:g}')}"
                f" ({close}/{len(k_pairs)} within 2)",
                rate(*success(case, "promp")),
                ", ".join(f"{r} {c}" for r, c in sorted(fails.items())) or "-",
                f"{spread(results.values(case, 'promp', 'path_path_length_m'), '{:.2f}')} / "
                f"{spread(results.values(case, 'dmp', 'path_path_length_m'), '{:.2f}')}",
            ]
        )
    header = [
        "case",
        "gmr-bic",
        "bic",
        "K gmr-bic / bic",
        "promp",
        "promp failures",
        "path length promp / dmp [m]",
    ]
    return [
        "### Third-party baselines: ProMP and the gmr package's GMM/GMR",
        "",
        "`gmr-bic` fits the gmr package's GMM (its own EM, k-means++ start) for the case's "
        "Ks in order until 20 in a row do not lower the least BIC, keeps the least BIC, "
        "then the same cut-in (seeds 0-9, for its cost); it checks the project's EM and "
        "`bic` method against an independent implementation. `promp` is "
        "movement_primitives' ProMP, its weight distribution learned from the 5 "
        "demonstrations and conditioned exactly on the grasp point at phase 0. The test "
        "start lies a few cm from the demonstrated pick, and a weight covariance estimated "
        "from 5 demonstrations carries spurious correlations between the start and the "
        "rest of the path, which the exact condition extrapolates: the commanded path is "
        "longer than the DMP's (last column), and the carry fails. From the held-out "
        "demonstrations' own starts, inside the demonstrated spread, what it reproduces "
        "is scored in the next section: what fails here is the extrapolation.",
        "",
        *md_table(header, rows),
    ]


def heldout_section(results: Results) -> list[str]:
    """Each method's errors against the held-out demonstrations, per case."""
    if not any(
        results.values(c, m, "heldout_dtw_mm").size for c in results.cases for m in results.methods
    ):
        return []
    rows = []
    for m in results.methods:
        cells = []
        for case in results.cases:
            dtw = results.values(case, m, "heldout_dtw_mm")
            fre = results.values(case, m, "heldout_frechet_mm")
            cells.append(f"{median_of(dtw):.1f} / {median_of(fre):.1f}" if dtw.size else "-")
        rows.append([m, *cells])
    return [
        "### Shape errors against held-out demonstrations",
        "",
        "Per (case, seed) the demonstrator records 2 demonstrations no method sees (their own "
        "seed stream); each method reproduces each from its first point, as it adapts to "
        "the test grasp, and is compared with it (`docs/DEFINITIONS.md`). Median over seeds "
        "of DTW per point / discrete Fréchet distance, in mm:",
        "",
        *md_table(["method", *results.cases], rows),
    ]


def intended_section(results: Results) -> list[str]:
    """Each method's shape error against what the held-out demonstrations meant."""
    if not any(
        results.values(c, m, "intended_dtw_mm").size for c in results.cases for m in results.methods
    ):
        return []
    rows = []
    for m in results.methods:
        cells = []
        for case in results.cases:
            dtw = results.values(case, m, "intended_dtw_mm")
            fre = results.values(case, m, "intended_frechet_mm")
            cells.append(f"{median_of(dtw):.1f} / {median_of(fre):.1f}" if dtw.size else "-")
        rows.append([results.label(m), *cells])
    return [
        "### Shape errors against the intended path",
        "",
        "The same reproductions against what each held-out demonstration meant: the smooth "
        "path through the case's via-points from its start, without the hand's tremor, "
        "wander, jerks or the demonstration's own via-point jitter (`docs/DEFINITIONS.md`): "
        "the paper's aim, remove the tremor and keep the shape, measured directly. Median "
        "over seeds of DTW per point / discrete Fréchet distance, in mm:",
        "",
        *md_table(["method", *results.cases], rows),
    ]


def compute_rows(
    episodes: Sequence[EpisodeResult],
    methods: Sequence[str],
    compute: dict[str, Any] | None,
) -> list[dict[str, float | int | str | None]]:
    """Per method (in the order of ``methods``): its median learning time alone (the
    compute study's, None without it), its rank over all the cells paired on (case,
    seed), and its median held-out and intended-path DTW (discarded draws left out)."""
    ranks = compare(episodes).ranks
    by_method: dict[str, list[EpisodeResult]] = {m: [] for m in methods}
    for r in episodes:
        if not r.discarded and r.method in by_method:
            by_method[r.method].append(r)
    timed = (compute or {}).get("methods", {})
    rows: list[dict[str, float | int | str | None]] = []
    for m, cells in by_method.items():

        def median(key: str, cells: list = cells) -> float | None:
            values = [r.metrics.get(key) for r in cells]
            kept = [float(v) for v in values if isinstance(v, int | float) and math.isfinite(v)]
            return float(np.median(kept)) if kept else None

        rows.append(
            {
                "method": m,
                "cells": len(cells),
                "rank": ranks.get(m),
                "learning_s": timed.get(m, {}).get("median_learning_s"),
                "heldout_dtw_mm": median("heldout_dtw_mm"),
                "intended_dtw_mm": median("intended_dtw_mm"),
            }
        )
    return rows


def compute_section(results: Results) -> list[str]:
    """Compute against quality: each method's learning time alone beside its rank and
    shape errors (the paper's efficiency argument for SA-RL, given a number)."""
    if results.compute is None:
        return []
    rows = compute_rows(results.episodes, results.methods, results.compute)
    table = [
        [
            results.label(str(r["method"])),
            r["cells"],
            "–" if r["rank"] is None else r["rank"],
            "–" if r["learning_s"] is None else f"{r['learning_s']:.3g}",
            "–" if r["heldout_dtw_mm"] is None else f"{r['heldout_dtw_mm']:.1f}",
            "–" if r["intended_dtw_mm"] is None else f"{r['intended_dtw_mm']:.1f}",
        ]
        for r in rows
    ]
    return [
        "### Compute against quality",
        "",
        "Per method: the median CPU time of its learning alone (the fit and the search on one "
        f"core, seed {results.compute['seed']} of each shipped case, no cell sharing its work: "
        "`compute.json`), its rank over all cases paired on (case, seed) (the ranking rule "
        "above), and its median shape errors over every shipped case:",
        "",
        *md_table(
            [
                "method",
                "cells",
                "rank (all cases)",
                "learning alone [s]",
                "held-out DTW [mm]",
                "intended-path DTW [mm]",
            ],
            table,
        ),
    ]


def constrained_section(results: Results, success: Success) -> list[str]:
    case = "case3_narrow_passage"
    if case not in results.cases:
        return []
    rows = []
    for m in ("ibe", "ibe-constrained"):
        k, n = success(case, m)
        fails = Counter(r.reason for r in results.get(case, m) if not r.success)
        rows.append(
            [
                m,
                rate(k, n),
                ", ".join(f"{r} {c}" for r, c in sorted(fails.items())) or "-",
                spread(results.values(case, m, "n_components", "learning"), "{:g}"),
                spread(results.values(case, m, "min_clearance_m"), "{:.1f}", 1000.0),
            ]
        )
    return [
        "### The constrained criterion on the narrow passage (§5.3)",
        "",
        "IBE subject to a least path clearance theta (case file) against plain IBE, both "
        "with noise on every axis of the case's grid:",
        "",
        *md_table(["method", "success", "failures", "K", "min clearance [mm]"], rows),
    ]


def dmp_weights_text(results: Results) -> str:
    weights = {
        r.learning.get("n_weights_per_dim")
        for rows in results.cells.values()
        for r in rows.get("dmp", [])
    }
    return " / ".join(str(w) for w in sorted(w for w in weights if w is not None)) or "-"
