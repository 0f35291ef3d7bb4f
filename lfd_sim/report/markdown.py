"""Markdown for the reports: spreads, rates and tables, one wording everywhere."""

from __future__ import annotations

from collections.abc import Iterable
from typing import Any

import numpy as np

from lfd_sim.statistics import median_interval, wilson_interval


def spread(values: np.ndarray, fmt: str = "{:.3g}", scale: float = 1.0) -> str:
    """``median [q1, q3]`` of the values, or ``-`` when there are none."""
    if values.size == 0:
        return "-"
    q1, med, q3 = np.percentile(values * scale, [25, 50, 75])
    return f"{fmt.format(med)} [{fmt.format(q1)}, {fmt.format(q3)}]"


def median_ci(values: np.ndarray, fmt: str = "{:.3g}", scale: float = 1.0) -> str:
    """``median [95 % CI]`` of the values (the median's distribution-free interval,
    :func:`lfd_sim.statistics.median_interval`), or ``-`` when there are none."""
    if values.size == 0:
        return "-"
    v = values * scale
    low, high = median_interval(v)
    return f"{fmt.format(float(np.median(v)))} [{fmt.format(low)}, {fmt.format(high)}]"


def median_of(values: np.ndarray) -> float:
    """The median, or NaN when there are no values."""
    return float(np.median(values)) if values.size else float("nan")


def rate(k: int, n: int) -> str:
    """``k/n = rate [Wilson 95 %]``, or ``-`` when n is 0."""
    lo, hi = wilson_interval(k, n)
    return f"{k}/{n} = {k / n:.2f} [{lo:.2f}, {hi:.2f}]" if n else "-"


def md_table(header: Iterable[str], rows: Iterable[Iterable[Any]]) -> list[str]:
    """A markdown table as lines, followed by a blank line."""
    header = list(header)
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(str(c) for c in row) + " |" for row in rows]
    return lines + [""]


def verdict_cell(verdicts: dict[str, str], cases: Iterable[str]) -> str:
    """``case: verdict; ...`` for the cases that have one, or ``-``."""
    return "; ".join(f"{c}: {verdicts[c]}" for c in cases if c in verdicts) or "-"
