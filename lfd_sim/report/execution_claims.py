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

from lfd_sim.report.markdown import md_table, spread
from lfd_sim.report.paper import claim

if TYPE_CHECKING:
    from lfd_sim.report.data import Results
    from lfd_sim.results.episodes import EpisodeResult

SHARP = ("bic", "eudis")
SMOOTH = ("ibe", "ibe-z", "dmp")
CYCLE, ACCEL = "cycle_time_s", "tcp_acceleration_peak_m_s2"

DYNAMICS_COLUMNS: tuple[tuple[str, str, float, str], ...] = (
    ("cycle time [s]", "cycle_time_s", 1.0, "{:.2f}"),
    ("carry [s]", "carry_duration_s", 1.0, "{:.2f}"),
    ("peak tcp acc. [m/s²]", "tcp_acceleration_peak_m_s2", 1.0, "{:.2f}"),
    ("rms tcp acc. [m/s²]", "tcp_acceleration_rms_m_s2", 1.0, "{:.2f}"),
    ("peak joint acc. / limit", "joint_acceleration_peak_share", 1.0, "{:.2f}"),
    ("peak torque / limit", "torque_peak_share", 1.0, "{:.3f}"),
    ("slip [mm]", "slip_max_m", 1000.0, "{:.2f}"),
)


def _by_seed(rows: list[EpisodeResult], case: str, method: str) -> dict[int, EpisodeResult]:
    return {r.seed: r for r in rows if r.case == case and r.method == method}


def _value(r: EpisodeResult, key: str) -> float:
    v = r.metrics.get(key)
    return float(v) if isinstance(v, int | float) and np.isfinite(v) else float("nan")


def _paired_longer(
    rows: list[EpisodeResult], case: str, a: str, b: str, key: str
) -> tuple[int, int]:
    """(seeds where a's ``key`` exceeds b's, seeds where both are defined)."""
    ra, rb = _by_seed(rows, case, a), _by_seed(rows, case, b)
    pairs = [(_value(ra[s], key), _value(rb[s], key)) for s in sorted(set(ra) & set(rb))]
    pairs = [(x, y) for x, y in pairs if np.isfinite(x) and np.isfinite(y)]
    return sum(x > y for x, y in pairs), len(pairs)


def _median(rows: list[EpisodeResult], case: str, method: str, key: str) -> float:
    vals = [_value(r, key) for r in _by_seed(rows, case, method).values()]
    vals = [v for v in vals if np.isfinite(v)]
    return float(np.median(vals)) if vals else float("nan")


def dynamics_table(results: Results) -> list[str]:
    """Per case and method: success and the execution metrics, median [IQR] over seeds."""
    rows = []
    for case in results.cases:
        for method in results.methods:
            cells = results.get(case, method)
            row: list[Any] = [case, method, f"{sum(r.success for r in cells)}/{len(cells)}"]
            for _, key, scale, fmt in DYNAMICS_COLUMNS:
                row.append(spread(results.values(case, method, key), fmt, scale))
            rows.append(row)
    return md_table(["case", "method", "success", *(c[0] for c in DYNAMICS_COLUMNS)], rows)


def sharp_turn_claim(
    results: Results, min_jerk: list[EpisodeResult], cases: list[str]
) -> tuple[list[str], list[str], dict[str, str]]:
    """Claim 9: the summary row, its section and the verdict per case."""
    rows = results.episodes
    verdicts: dict[str, str] = {}
    table = []
    for case in results.cases:
        held = 0
        compared = 0
        for a in SHARP:
            for b in SMOOTH:
                longer, n = _paired_longer(rows, case, a, b, CYCLE)
                if n == 0:
                    continue
                compared += 1
                held += longer > n / 2
                table.append(
                    [
                        case,
                        f"{a} vs {b}",
                        f"{longer}/{n}",
                        f"{_median(rows, case, a, CYCLE):.2f} / "
                        f"{_median(rows, case, b, CYCLE):.2f}",
                        _min_jerk_cell(min_jerk, case, a, b),
                    ]
                )
        if compared:
            verdicts[case] = (
                "reproduced" if held == compared else "partly" if held >= 3 else "not reproduced"
            )
    shown = [c for c in cases if c in verdicts] or list(verdicts)
    if not verdicts:
        return [], [], {}
    row = [
        claim("9").title,
        claim("9").paper,
        "; ".join(
            f"{c}: median cycle time "
            + ", ".join(
                f"{label} {_median(rows, c, m, CYCLE):.2f} s"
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
        "; ".join(f"{c}: {verdicts[c]}" for c in shown),
        _reading(results, min_jerk, shown),
    ]
    section = [
        "### 9. Do sharp turns cost anything in execution?",
        "",
        "Paired on seeds: the share of seeds where the first method's cycle time (carry timed "
        "time-optimally under the UR5e's joint limits) is longer than the second's, the "
        "median cycle times, and, from the comparison sweep with the arc-length minimum-jerk "
        "profile (`min-jerk/`, fewer seeds), the median peak tcp acceleration of the two "
        "methods and their spills/drops.",
        "",
        *md_table(
            [
                "case",
                "pair",
                "longer cycle",
                "median cycle time [s]",
                "min-jerk: median peak acc. [m/s²]; spilled or dropped",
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
        f"{_median(rows, case, a, ACCEL):.2f} / {_median(rows, case, b, ACCEL):.2f}; "
        f"{_lost(rows, case, a)} / {_lost(rows, case, b)}"
    )


def _reading(results: Results, min_jerk: list[EpisodeResult], cases: list[str]) -> str:
    parts = []
    for c in cases:
        topp = (
            f"{c}: peak tcp acceleration with time-optimal timing BIC "
            f"{_median(results.episodes, c, 'bic', ACCEL):.2f}, ibe-z "
            f"{_median(results.episodes, c, 'ibe-z', ACCEL):.2f} m/s²"
        )
        if _by_seed(min_jerk, c, "bic"):
            topp += (
                f"; with the min-jerk profile BIC {_median(min_jerk, c, 'bic', ACCEL):.2f}, ibe-z "
                f"{_median(min_jerk, c, 'ibe-z', ACCEL):.2f} m/s²"
            )
        parts.append(topp)
    return "; ".join(parts)
