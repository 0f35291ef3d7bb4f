"""lfd-sim: a MuJoCo benchmark for GMM/GMR learning from demonstration.

Layers import one way: :mod:`lfd_sim.learning` (numpy, scipy, scikit-learn) <-
:mod:`lfd_sim.sim` (mujoco, mink, dm_control) <- :mod:`lfd_sim.bench` (running cells) <-
:mod:`lfd_sim.report` (reading results) <- :mod:`lfd_sim.studies` <- ``cli``/``viz``.
Nothing heavy happens at import time.

Importing it first pins the numerical platform before numpy loads (:mod:`lfd_sim.numerics`;
``LFD_SIM_NUMERICS=native`` leaves it as the machine chooses): the cells' last bits then
do not depend on which x86-64 CPU runs them.
"""

from __future__ import annotations

from lfd_sim import numerics

numerics.pin()

from lfd_sim.errors import (  # noqa: E402  (after the pin: nothing below may load numpy first)
    BudgetExhausted,
    CaseFileError,
    DemonstrationError,
    InvalidInputError,
    LfdSimError,
    SceneError,
    SearchSpaceError,
    SimulationError,
)

__version__ = "0.3.0"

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
