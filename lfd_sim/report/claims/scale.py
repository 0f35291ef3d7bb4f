"""Two claims about the method's scale and noise, read from result files only.

- Claim 7, "IBE's choice does not depend on the unit of length" (the paper reports IBE's K
  without a unit): from ``units.json`` (the unit study), the K each criterion picks on the
  exhaustive table in mm, cm and m.
- Claim 8, "the Gaussian noise strategy improves the learned path" (§3.1): ``ibe-z``
  against ``ibe-z-nonoise``, paired on seeds of the sweep: success, K, curvature of the
  reproduced path and jerk of the executed carry.

Each claim gives its summary row (claim, paper, ours, verdict, reading), its section and
its verdict rule as text.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import TYPE_CHECKING, Any

import numpy as np

from lfd_sim.report.claims.pairs import (
    CLAIM_ALPHA,
    lower,
    metric_difference,
    sign_text,
    success_difference,
)
from lfd_sim.report.claims.paper import claim
from lfd_sim.report.markdown import md_table

if TYPE_CHECKING:
    from lfd_sim.report.data import Results

NOISE, NO_NOISE = "ibe-z", "ibe-z-nonoise"
UNIT_CRITERIA = ("ibe", "ibe-z", "bic", "eudis", "lnk-bic")
JERK = "executed_squared_jerk_m2_s5"


def _ks(units: dict[str, Any], case: str, unit: str, criterion: str) -> list[int]:
    rows = units["cases"].get(case, {}).values()
    return [int(r["units"][unit][criterion]["k"]) for r in rows]


def _k_text(ks: list[int]) -> str:
    return "-" if not ks else (f"{ks[0]}" if len(set(ks)) == 1 else "/".join(map(str, ks)))


def unit_claim(units: dict[str, Any] | None, cases: list[str]) -> tuple[list[str], list[str]]:
    """Claim 7: the summary row and the section (a K table per unit and criterion)."""
    if units is None:
        return [], []
    names = units["units"]
    verdicts, rows = {}, []
    for case in units["cases"]:
        ibe = [tuple(_ks(units, case, u, "ibe")) for u in names]
        verdicts[case] = "reproduced" if len(set(ibe)) == 1 else "not reproduced"
        for criterion in UNIT_CRITERIA:
            rows.append(
                [case, criterion, *(_k_text(_ks(units, case, u, criterion)) for u in names)]
            )
    shown = [c for c in cases if c in verdicts] or list(verdicts)
    worst = max(r["bic_shift_error"] for c in units["cases"].values() for r in c.values())
    n_seeds = max(len(c) for c in units["cases"].values())
    row = [
        claim("7").title,
        claim("7").paper,
        "; ".join(
            f"{c}: IBE K "
            + ", ".join(f"{_k_text(_ks(units, c, u, 'ibe'))} in {u}" for u in names)
            + f"; ibe-z K {_k_text(_ks(units, c, names[0], 'ibe-z'))} in every unit"
            for c in shown
        ),
        "; ".join(f"{c}: {verdicts[c]}" for c in shown),
        "with equivariant fits BIC shifts by 2 m 3 ln s under a change of unit (measured: "
        f"within {worst:.1e} relative over every refitted table), which the literal IBE turns "
        "into a penalty on ln K; bic, eudis and ibe-z are unit-free",
    ]
    section = [
        "### 7. The unit of length",
        "",
        f"K at each criterion's minimum of the exhaustive table (seeds 0-{n_seeds - 1}, one "
        "value per seed when they differ), refitted with positions and noise grid in each "
        "unit from the same demos and seeds. BIC shifts by the constant 2 m 3 ln s, s the "
        "unit change, so the literal IBE = ln K · BIC / sf + Eudis gains (c_s / sf) ln K: "
        "the unit of length sets its penalty on K. ibe-z standardises each term over the "
        "table and is unit-free, like bic and eudis.",
        "",
        *md_table(["case", "criterion", *names], rows),
    ]
    return row, section


def _paired(results: Results, case: str) -> list[tuple[Any, Any]]:
    noise = {r.seed: r for r in results.get(case, NOISE)}
    plain = {r.seed: r for r in results.get(case, NO_NOISE)}
    return [(noise[s], plain[s]) for s in sorted(set(noise) & set(plain))]


def _median(values: list[float]) -> float:
    finite = [v for v in values if isinstance(v, int | float) and np.isfinite(v)]
    return float(np.median(finite)) if finite else float("nan")


def noise_claim(
    results: Results, cases: list[str], curvature_key: Callable[[str], str]
) -> tuple[list[str], list[str]]:
    """Claim 8: the summary row and the section, or nothing if either method is absent."""
    present = [c for c in results.cases if _paired(results, c)]
    if not present:
        return [], []
    verdicts, rows, readings = {}, [], []
    for case in present:
        pairs = _paired(results, case)
        key = curvature_key(case)
        wins = sum(a.success for a, _ in pairs), sum(b.success for _, b in pairs)
        smoother = sum(a.learning.get(key, np.inf) < b.learning.get(key, np.inf) for a, b in pairs)
        chosen = [a.learning_record.search for a, _ in pairs]
        with_noise = sum(
            s is not None and (s.sigma_noise_mm > 0 or s.mu_noise_mm != 0) for s in chosen
        )
        noisy, plain = results.get(case, NOISE), results.get(case, NO_NOISE)
        curv = metric_difference(noisy, plain, key, "learning")
        gained, lost, p_success = success_difference(noisy, plain)
        success_lower = p_success < CLAIM_ALPHA and lost > gained
        verdicts[case] = (
            "reproduced" if lower(curv, CLAIM_ALPHA) and not success_lower else "not supported"
        )
        med = {
            m: {
                "k": _median([p[i].learning.get("n_components") for p in pairs]),
                "curv": _median([p[i].learning.get(key) for p in pairs]),
                "jerk": _median([p[i].metrics.get(JERK) for p in pairs]),
            }
            for i, m in enumerate((NOISE, NO_NOISE))
        }
        n = len(pairs)
        rows.append(
            [
                case,
                n,
                f"{wins[0]}/{n}",
                f"{wins[1]}/{n}",
                f"{med[NOISE]['k']:g} / {med[NO_NOISE]['k']:g}",
                f"{med[NOISE]['curv']:.3g} / {med[NO_NOISE]['curv']:.3g}",
                f"{smoother}/{n}",
                f"{med[NOISE]['jerk']:.3g} / {med[NO_NOISE]['jerk']:.3g}",
                f"{with_noise}/{n}",
            ]
        )
        readings.append(
            f"{case}: noise chosen (mu or sigma != 0) in {with_noise}/{n} seeds; curvature "
            f"with - without noise {sign_text(curv, ' /m')} (exact sign test, ties out); "
            f"success only with noise {gained}, only without {lost} (McNemar p = "
            f"{p_success:.2g})"
        )
    shown = [c for c in cases if c in verdicts] or present
    row = [
        claim("8").title,
        claim("8").paper,
        "; ".join(
            f"{r[0]}: success {r[2]} with noise, {r[3]} without; K {r[4]}"
            for r in rows
            if r[0] in shown
        ),
        "; ".join(f"{c}: {verdicts[c]}" for c in shown),
        "; ".join(x for x, r in zip(readings, rows, strict=True) if r[0] in shown),
    ]
    section = [
        "### 8. Does the noise strategy help?",
        "",
        "The same criterion (ibe-z), search, budget and demos, with the noise grid of the "
        "case against mu = sigma = 0 only, paired on seeds. Every criterion that contains "
        "BIC sees noise as a worse fit (sigma > 0 spreads the points), so the search picks "
        "noise only when the other terms gain more. Curvature is the reproduced path's, on "
        "the paper's plane [1/m]; jerk is the executed carry's integrated squared jerk "
        "[m²/s⁵]; pairs show with noise / without.",
        "",
        *md_table(
            [
                "case",
                "seeds",
                "success with noise",
                "success without",
                "median K",
                "median curvature",
                "seeds smoother with noise",
                "median jerk",
                "noise chosen",
            ],
            rows,
        ),
    ]
    return row, section
