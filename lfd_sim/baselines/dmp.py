"""Dynamical movement primitive (DMP) baseline, from the ``movement_primitives`` package.

The paper's related work names DMPs as the usual alternative to GMM/GMR. This module
wraps :class:`movement_primitives.dmp.DMP` (we do not write DMPs ourselves) so that it
plugs into the same pipeline as the GMR methods:

* learn: one 3-D DMP imitates the mean of the time-aligned demonstrations (the demos are
  already resampled to T points evenly in time, so point j of every demo is the same
  phase); its forcing term smooths the tremor that averaging leaves;
* adapt: the DMP's start is set to the new start point, its goal is kept, and it is
  integrated open loop over its execution time; this is how a DMP generalises, where
  the GMR methods use the B-spline cut-in.

Units: positions in [m]. The DMP runs on normalised time (execution time 1, T steps):
a DMP is invariant to a time scaling, so the geometry does not depend on it, and the
episode retimes every path along its length anyway.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from movement_primitives.dmp import DMP

from lfd_sim.errors import InvalidInputError
from lfd_sim.learning import DemonstrationSet, even_in_length
from lfd_sim.learning.checks import as_finite_array

#: Basis functions per axis. Fixed for every case (not tuned per case): the reproduction
#: of the mean demo changes by < 1 mm between 20 and 50 on the shipped cases.
DEFAULT_WEIGHTS_PER_DIM = 20
#: The package's default integrator is its Cython RK4 when the extension was compiled and
#: a Python RK4 otherwise; naming one keeps results identical whichever build is installed.
STEP_FUNCTION = "rk4"


@dataclass(frozen=True, eq=False)
class DMPPolicy:
    """A DMP learned from demonstrations.

    Attributes:
        weights: Forcing-term weights, shape (3 * n_weights_per_dim,).
        start: Start learned from the demos, shape (3,), in [m].
        goal: Goal learned from the demos, shape (3,), in [m].
        n_steps: Points per reproduction (the demos' T).
        n_weights_per_dim: Basis functions per axis.
    """

    weights: np.ndarray
    start: np.ndarray
    goal: np.ndarray
    n_steps: int
    n_weights_per_dim: int

    def _dmp(self) -> DMP:
        # A fresh object per rollout: a movement_primitives DMP carries integration state.
        dmp = DMP(
            n_dims=3,
            execution_time=1.0,
            dt=1.0 / (self.n_steps - 1),
            n_weights_per_dim=self.n_weights_per_dim,
        )
        dmp.set_weights(self.weights)
        return dmp

    def rollout(self, start: np.ndarray | None = None) -> np.ndarray:
        """Integrate the DMP from ``start`` (default: the learned start) to its goal.

        Args:
            start: New start point, shape (3,), in [m].

        Returns:
            The path evenly spaced in time, shape (n_steps, 3), in [m].

        Raises:
            InvalidInputError: a start that is not 3 finite numbers.
        """
        y0 = self.start if start is None else as_finite_array(start, "start", ndim=1, last_dim=3)
        dmp = self._dmp()
        dmp.configure(start_y=y0, goal_y=self.goal)
        _, path = dmp.open_loop(step_function=STEP_FUNCTION)
        return np.asarray(path, dtype=np.float64)

    def adapt(self, start: np.ndarray) -> np.ndarray:
        """The path from a new start point, evenly spaced in length, shape (n_steps, 3) [m].

        Even spacing matches what the cut-in returns: path curvature is then measured the
        same way for every method (a time-sampled DMP stands still near its ends).
        """
        return even_in_length(self.rollout(start), self.n_steps)


def fit_dmp(demos: DemonstrationSet, n_weights_per_dim: int = DEFAULT_WEIGHTS_PER_DIM) -> DMPPolicy:
    """Learn a DMP from the mean of the demonstrations.

    Args:
        demos: Demonstrations resampled to T >= 4 points, positions in [m].
        n_weights_per_dim: Basis functions per axis (>= 2).

    Raises:
        InvalidInputError: too few points or weights.
    """
    if not isinstance(demos, DemonstrationSet):
        raise InvalidInputError(f"demos must be a DemonstrationSet, got {type(demos).__name__}")
    n_steps = demos.positions.shape[1]
    if n_steps < 4:
        raise InvalidInputError(f"a DMP needs demos of at least 4 points, got T={n_steps}")
    if int(n_weights_per_dim) < 2:
        raise InvalidInputError(f"n_weights_per_dim must be >= 2, got {n_weights_per_dim}")
    mean = demos.positions.mean(axis=0)
    dmp = DMP(
        n_dims=3,
        execution_time=1.0,
        dt=1.0 / (n_steps - 1),
        n_weights_per_dim=int(n_weights_per_dim),
    )
    dmp.imitate(np.linspace(0.0, 1.0, n_steps), mean)
    return DMPPolicy(
        weights=np.array(dmp.get_weights(), dtype=np.float64),
        start=np.array(dmp.start_y, dtype=np.float64),
        goal=np.array(dmp.goal_y, dtype=np.float64),
        n_steps=n_steps,
        n_weights_per_dim=int(n_weights_per_dim),
    )
