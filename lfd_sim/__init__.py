"""lfd-sim: a MuJoCo benchmark for GMM/GMR learning from demonstration.

Layers import one way: :mod:`lfd_sim.learning` (numpy, scipy, scikit-learn) <-
:mod:`lfd_sim.sim` (mujoco, mink, dm_control) <- :mod:`lfd_sim.bench` (running cells) <-
:mod:`lfd_sim.report` (reading results) <- :mod:`lfd_sim.studies` <- ``cli``/``viz``.
Nothing heavy happens at import time.
"""

from __future__ import annotations

from lfd_sim.errors import (
    BudgetExhausted,
    CaseFileError,
    DemonstrationError,
    InvalidInputError,
    LfdSimError,
    SceneError,
    SearchSpaceError,
    SimulationError,
)

__version__ = "0.2.0"

__all__ = [
    "BudgetExhausted",
    "CaseFileError",
    "DemonstrationError",
    "InvalidInputError",
    "LfdSimError",
    "SceneError",
    "SearchSpaceError",
    "SimulationError",
    "__version__",
]
