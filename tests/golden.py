"""Golden comparisons that travel between numerical platforms.

A golden file's cells were made on one platform (its results directory's
``platform.json``, :mod:`lfd_sim.numerics`). Where this process runs on that platform with
the same package versions, a cell must repeat bit for bit. Elsewhere its last bits may
differ and a search may choose a neighbouring index, so it must keep what is stable across
platforms: the same outcome, a K within :data:`K_TOLERANCE` and cycle time and held-out
DTW within :data:`RELATIVE_TOLERANCE`. Each comparison says which of the two it made, as a
:class:`PlatformWarning` in pytest's summary.
"""

from __future__ import annotations

import warnings
from pathlib import Path
from typing import Any

from lfd_sim.numerics import describe, fingerprint, same_numerics
from lfd_sim.results.episodes import EpisodeResult, read_platforms

#: Another platform: a chosen K may differ by this much (the speed issue's "within 2").
K_TOLERANCE = 2
#: Another platform: cycle time and held-out DTW may differ by this much, relative.
RELATIVE_TOLERANCE = 0.03
#: The metrics compared within RELATIVE_TOLERANCE on another platform.
STABLE_METRICS = ("cycle_time_s", "heldout_dtw_mm")


class PlatformWarning(UserWarning):
    """Which comparison a golden test made, and why."""


def golden_platform(results_dir: Path) -> dict[str, Any] | None:
    """The one platform that made a golden results directory (None: unknown or mixed)."""
    platforms = read_platforms(results_dir)
    return platforms[0] if len(platforms) == 1 else None


def bit_comparable(golden: EpisodeResult, made_on: dict[str, Any] | None) -> bool:
    """Whether this process can repeat ``golden``'s bits: same versions, same platform."""
    from lfd_sim.versions import versions

    return golden.versions == versions() and same_numerics(fingerprint(), made_on)


def assert_like_golden(
    result: EpisodeResult, golden: EpisodeResult, made_on: dict[str, Any] | None
) -> str:
    """Assert ``result`` repeats ``golden`` as far as the platforms allow; return the mode
    (``"bits"`` or ``"stable"``)."""
    if bit_comparable(golden, made_on):
        assert result.comparable() == golden.comparable(), result.key
        return "bits"
    assert result.outcome == golden.outcome, (result.key, result.outcome, golden.outcome)
    k, k0 = result.learning.get("n_components"), golden.learning.get("n_components")
    assert (k is None) == (k0 is None), (result.key, k, k0)
    if k is not None:
        assert abs(k - k0) <= K_TOLERANCE, (result.key, k, k0)
    for name in STABLE_METRICS:
        a, b = result.metrics.get(name), golden.metrics.get(name)
        assert (a is None) == (b is None), (result.key, name, a, b)
        if a is not None:
            assert abs(a - b) <= RELATIVE_TOLERANCE * abs(b), (result.key, name, a, b)
    return "stable"


def say_mode(mode: str, made_on: dict[str, Any] | None) -> None:
    """Say which comparison a golden test made (a warning in pytest's summary)."""
    if mode == "stable":
        warnings.warn(
            PlatformWarning(
                f"golden cells compared within tolerances, not bit for bit: made on "
                f"{describe(made_on)}, run on {describe(fingerprint())}"
            ),
            stacklevel=2,
        )
