"""Claim 9 (§5.1): sharp turns degrade execution; and the dynamics table. Read from the
sweep's results (carries timed by TOPP-RA under the UR5e's joint limits) and from the
comparison sweep in ``min-jerk/`` (the same cells timed by the arc-length profile).

With time-optimal timing a path's sharp turns cost cycle time (the arm must slow down
to keep its joint accelerations); with the arc-length profile they cost acceleration.
The claim is tested on both, paired on seeds (same demos, same start point).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from lfd_sim.report.claims.pairs import CLAIM_ALPHA, metric_difference
from lfd_sim.report.claims.paper import claim
from lfd_sim.report.markdown import md_table, median_ci
from lfd_sim.statistics import PairedDifference, holm_of_present

if TYPE_CHECKING:
    from lfd_sim.report.data import Results
    from lfd_sim.results.episodes import EpisodeResult

SHARP = ("bic", "eudis")
SMOOTH = ("ibe", "ibe-z", "dmp")
PAIRS = tuple((a, b) for a in SHARP for b in SMOOTH)
CYCLE, ACCEL = "cycle_time_s", "tcp_acceleration_peak_m_s2"

DYNAMICS_COLUMNS: tuple[tuple[str, str, float, str], ...] = (
    ("cycle time [s]", "cycle_time_s", 1.0, "{:.2f}"),
    ("carry [s]", "carry_duration_s", 1.0, "{:.2f}"),
    ("peak tcp acc. [m/s²]", "tcp_acceleration_peak_m_s2", 1.0, "{:.2f}"),
    ("rms tcp acc. [m/s²]", "tcp_acceleration_rms_m_s2", 1.0, "{:.2f}"),
    ("peak torque / limit", "torque_peak_share", 1.0, "{:.3f}"),
    ("slip [mm]", "slip_max_m", 1000.0, "{:.2f}"),
)


def _by_seed(rows: list[EpisodeResult], case: str, method: str) -> dict[int, EpisodeResult]:
    return {r.seed: r for r in rows if r.case == case and r.method == method}


def _value(r: EpisodeResult, key: str) -> float:
    v = r.metrics.get(key)
    return float(v) if isinstance(v, int | float) and np.isfinite(v) else float("nan")


def _median(
    rows: list[EpisodeResult], case: str, method: str, key: str, successes_only: bool = False
) -> float:
    vals = [
        _value(r, key)
        for r in _by_seed(rows, case, method).values()
        if r.success or not successes_only
    ]
    vals = [v for v in vals if np.isfinite(v)]
    return float(np.median(vals)) if vals else float("nan")


#: Why the dynamics table has no peak joint-acceleration share: time-optimal timing drives
#: some joint to its acceleration limit by construction, so the share is ~0.95 everywhere.
JOINT_SHARE_DROPPED = (
    "No peak joint-acceleration share: time-optimal timing drives some joint to its "
    "acceleration limit by construction, so the share is about 0.95 in every cell and "
    "tells no method apart."
)


def dynamics_table(results: Results) -> list[str]:
    """Per case and method: success and the execution metrics over the successful
    episodes, median [95 % CI]."""
    rows = []
    for case in results.cases:
        for method in results.methods:
            cells = results.get(case, method)
            row: list[Any] = [
                case,
                results.label(method),
                f"{sum(r.success for r in cells)}/{len(cells)}",
            ]
            for _, key, scale, fmt in DYNAMICS_COLUMNS:
                values = results.values(case, method, key, success_only=True)
                row.append(median_ci(values, fmt, scale))
            rows.append(row)
    return md_table(["case", "method", "success", *(c[0] for c in DYNAMICS_COLUMNS)], rows)


def _part(
    rows: list[EpisodeResult], case: str, key: str
) -> tuple[list[PairedDifference | None], list[float | None], str | None]:
    """One half of claim 9 on one sweep's rows: per (sharp, smooth) pair the paired
    difference sharp - smooth of ``key`` over the seeds both succeed, its Holm-corrected
    sign test over the six pairs, and the half's verdict (None without data)."""
    diffs = [
        metric_difference(_cells(rows, case, a), _cells(rows, case, b), key, successes_only=True)
        for a, b in PAIRS
    ]
    p_holm = holm_of_present(diffs)
    if all(p is None for p in p_holm):
        return diffs, p_holm, None
    held = sum(
        d is not None and p is not None and p < CLAIM_ALPHA and d.b_lower > d.a_lower
        for d, p in zip(diffs, p_holm, strict=True)
    )
    verdict = "reproduced" if held == len(PAIRS) else "partly" if held >= 3 else "not reproduced"
    return diffs, p_holm, f"{verdict} ({held}/{len(PAIRS)})"


def _cells(rows: list[EpisodeResult], case: str, method: str) -> list[EpisodeResult]:
    return [r for r in rows if r.case == case and r.method == method]


def _overall(cycle: str | None, accel: str | None) -> str:
    parts = [v.split(" (")[0] for v in (cycle, accel) if v is not None]
    if parts and all(v == "reproduced" for v in parts) and len(parts) == 2:
        return "reproduced"
    if parts and all(v == "not reproduced" for v in parts):
        return "not reproduced"
    return "partly"


def _diff_cell(d: PairedDifference | None, p: float | None, unit: str) -> str:
    if d is None or p is None:
        return "-"
    return (
        f"{d.median:+.2f} {unit} [{d.low:+.2f}, {d.high:+.2f}], longer/higher in "
        f"{d.b_lower}/{d.n}, Holm p = {p:.2g}"
    )


def sharp_turn_claim(
    results: Results, min_jerk: list[EpisodeResult], cases: list[str]
) -> tuple[list[str], list[str], dict[str, str]]:
    """Claim 9 in two halves, both over successful episodes and paired on seeds: the cycle
    time with time-optimal timing (the sweep), the peak tcp acceleration with the
    arc-length minimum-jerk profile (``min-jerk/``). The summary row, its section and the
    verdict per case."""
    rows = results.episodes
    verdicts: dict[str, str] = {}
    halves: dict[str, tuple[str | None, str | None]] = {}
    table = []
    for case in results.cases:
        cycle, cycle_p, cycle_v = _part(rows, case, CYCLE)
        accel, accel_p, accel_v = _part(min_jerk, case, ACCEL)
        if cycle_v is None:
            continue
        halves[case] = (cycle_v, accel_v)
        verdicts[case] = _overall(cycle_v, accel_v)
        for (a, b), dc, pc, da, pa in zip(PAIRS, cycle, cycle_p, accel, accel_p, strict=True):
            table.append(
                [
                    case,
                    f"{a} - {b}",
                    _diff_cell(dc, pc, "s"),
                    f"{_median(rows, case, a, CYCLE, True):.2f} / "
                    f"{_median(rows, case, b, CYCLE, True):.2f}",
                    _diff_cell(da, pa, "m/s²"),
                    _min_jerk_cell(min_jerk, case, a, b),
                ]
            )
    shown = [c for c in cases if c in verdicts] or list(verdicts)
    if not verdicts:
        return [], [], {}
    row = [
        claim("9").title,
        claim("9").paper,
        "; ".join(
            f"{c}: median cycle time over successes "
            + ", ".join(
                f"{label} {_median(rows, c, m, CYCLE, True):.2f} s"
                for m, label in (
                    ("bic", "BIC"),
                    ("eudis", "Eudis"),
                    ("ibe", "IBE"),
                    ("ibe-z", "ibe-z"),
                    ("dmp", "DMP"),
                )
            )
            for c in shown
        ),
        "; ".join(
            f"{c}: {verdicts[c]} (cycle time {halves[c][0]}; acceleration "
            f"{halves[c][1] or 'not measured (no min-jerk/ sweep)'})"
            for c in shown
        ),
        _reading(results, min_jerk, shown),
    ]
    section = [
        "### 9. Do sharp turns cost anything in execution?",
        "",
        "Two halves, each over the seeds where both methods succeeded (a failed episode's "
        "time or acceleration is no execution), paired on seeds, for the literal IBE as "
        "well as ibe-z and the DMP: the cycle time with the carry timed time-optimally "
        "under the UR5e's joint limits (the sweep), and the peak tcp acceleration with the "
        "arc-length minimum-jerk profile (the comparison sweep `min-jerk/`, fewer seeds). "
        "Each entry is the paired median difference sharp - smooth [95 % CI], the seeds "
        "where the sharp path's value is the larger, and the exact sign test, "
        "Holm-corrected over the six pairs of the half.",
        "",
        *md_table(
            [
                "case",
                "pair",
                "cycle time, sharp - smooth",
                "median cycle time [s] (successes)",
                "min-jerk: peak acc., sharp - smooth",
                "min-jerk: median peak acc. [m/s²] (successes); spilled or dropped",
            ],
            table,
        ),
    ]
    return row, section, verdicts


def _lost(rows: list[EpisodeResult], case: str, method: str) -> str:
    cells = _by_seed(rows, case, method).values()
    lost = sum(r.reason in ("spilled", "dropped") for r in cells)
    return f"{lost}/{len(cells)}"


def _min_jerk_cell(rows: list[EpisodeResult], case: str, a: str, b: str) -> str:
    if not _by_seed(rows, case, a) or not _by_seed(rows, case, b):
        return "-"
    return (
        f"{_median(rows, case, a, ACCEL, True):.2f} / {_median(rows, case, b, ACCEL, True):.2f}; "
        f"{_lost(rows, case, a)} / {_lost(rows, case, b)}"
    )


def _reading(results: Results, min_jerk: list[EpisodeResult], cases: list[str]) -> str:
    parts = []
    for c in cases:
        topp = (
            f"{c}: peak tcp acceleration (successes) with time-optimal timing BIC "
            f"{_median(results.episodes, c, 'bic', ACCEL, True):.2f}, IBE "
            f"{_median(results.episodes, c, 'ibe', ACCEL, True):.2f}, ibe-z "
            f"{_median(results.episodes, c, 'ibe-z', ACCEL, True):.2f} m/s²"
        )
        if _by_seed(min_jerk, c, "bic"):
            topp += (
                f"; with the min-jerk profile BIC {_median(min_jerk, c, 'bic', ACCEL, True):.2f}"
                f", IBE {_median(min_jerk, c, 'ibe', ACCEL, True):.2f}, ibe-z "
                f"{_median(min_jerk, c, 'ibe-z', ACCEL, True):.2f} m/s²"
            )
        parts.append(topp)
    return "; ".join(parts)
