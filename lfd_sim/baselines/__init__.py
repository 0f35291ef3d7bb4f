"""Baselines the paper compares against, from their own well-kept packages.

Same rule as :mod:`lfd_sim.learning` (no simulator, no orchestration), plus the
baseline's package: here ``movement_primitives`` for the DMP. The trivial baselines
(:mod:`lfd_sim.baselines.trivial`: mean demo, nearest demo, straight line) need numpy only.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from lfd_sim._lazy import attach

if TYPE_CHECKING:
    from lfd_sim.baselines.dmp import DEFAULT_WEIGHTS_PER_DIM, DMPPolicy, fit_dmp
    from lfd_sim.baselines.trivial import (
        TRIVIAL_LEARNERS,
        mean_demo,
        nearest_demo,
        release_point,
        straight_path,
    )

# Lazy, as every package of lfd_sim: the method registry reads the trivial learners'
# names, and `lfd-sim methods` must not import movement_primitives for that.
__getattr__, __dir__ = attach(__name__, __file__)

__all__ = [
    "DEFAULT_WEIGHTS_PER_DIM",
    "TRIVIAL_LEARNERS",
    "DMPPolicy",
    "fit_dmp",
    "mean_demo",
    "nearest_demo",
    "release_point",
    "straight_path",
]
