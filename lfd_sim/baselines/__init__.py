"""Baselines the paper compares against, from their own well-kept packages.

Same rule as :mod:`lfd_sim.learning` (no simulator, no orchestration), plus the
baseline's package: here ``movement_primitives`` for the DMP.
"""

from __future__ import annotations

from lfd_sim.baselines.dmp import DEFAULT_WEIGHTS_PER_DIM, DMPPolicy, fit_dmp

__all__ = ["DEFAULT_WEIGHTS_PER_DIM", "DMPPolicy", "fit_dmp"]
