"""Probabilistic movement primitive (ProMP) baseline, from the ``movement_primitives`` package.

A ProMP (Paraschos et al., NeurIPS 2013) is a Gaussian distribution over the weights of
radial basis functions in phase: :class:`movement_primitives.promp.ProMP` learns it from
the demonstrations by its own EM, and a new start is reached by *conditioning* that
distribution on the position at phase 0 (the paper's eq. 5-6). The conditioned mean
carries the demonstrations' correlation between where a motion starts and how it goes
on, which is how a ProMP generalises where the GMR methods use the B-spline cut-in and
the DMP a spring to its goal. We only wrap the package.

Hyper-parameters, stated once and used for every case (none is tuned per case):
:data:`DEFAULT_PROMP_WEIGHTS_PER_DIM` basis functions per axis, the package's EM
defaults, an exact (zero-covariance) condition at the grasp.

Units: positions in [m]; phase in [0, 1] (T points evenly in time, as the demos are).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from movement_primitives.promp import ProMP

from lfd_sim.errors import InvalidInputError
from lfd_sim.learning import DemonstrationSet, even_in_length
from lfd_sim.learning.checks import as_finite_array

#: Basis functions per axis, as many as the DMP's: the mean of the fitted distribution
#: follows the demos' mean to ~2 mm on the shipped cases (10 leave ~6 mm).
DEFAULT_PROMP_WEIGHTS_PER_DIM = 20


@dataclass(frozen=True, eq=False)
class ProMPPolicy:
    """A ProMP learned from demonstrations.

    Attributes:
        promp: The fitted weight distribution (movement_primitives).
        n_steps: Points per reproduction (the demos' T).
        n_weights_per_dim: Basis functions per axis.
    """

    promp: ProMP
    n_steps: int
    n_weights_per_dim: int

    def _phase(self) -> np.ndarray:
        return np.linspace(0.0, 1.0, self.n_steps)

    def reproduce(self) -> np.ndarray:
        """The distribution's mean path, shape (n_steps, 3), in [m], evenly in time."""
        return np.asarray(self.promp.mean_trajectory(self._phase()), dtype=np.float64)

    def adapt(self, start: np.ndarray) -> np.ndarray:
        """The mean path conditioned to pass through ``start`` (3,) [m] at phase 0,
        resampled evenly in length (as the cut-in's paths are): shape (n_steps, 3) [m].

        Raises:
            InvalidInputError: a start that is not 3 finite numbers.
        """
        start = as_finite_array(start, "start", ndim=1, last_dim=3)
        conditioned = self.promp.condition_position(start, t=0.0, t_max=1.0)
        path = np.asarray(conditioned.mean_trajectory(self._phase()), dtype=np.float64)
        # Conditioning is exact up to rounding; pin the first point so the carry starts
        # where the object is held.
        path[0] = start
        return even_in_length(path, self.n_steps)


def fit_promp(
    demos: DemonstrationSet, n_weights_per_dim: int = DEFAULT_PROMP_WEIGHTS_PER_DIM
) -> ProMPPolicy:
    """Learn a ProMP's weight distribution from every demonstration.

    Args:
        demos: Demonstrations resampled to T >= 4 points, positions in [m].
        n_weights_per_dim: Basis functions per axis (>= 2).

    Raises:
        InvalidInputError: too few points or weights, or a distribution that is not finite.
    """
    if not isinstance(demos, DemonstrationSet):
        raise InvalidInputError(f"demos must be a DemonstrationSet, got {type(demos).__name__}")
    n_demos, n_steps, _ = demos.positions.shape
    if n_steps < 4:
        raise InvalidInputError(f"a ProMP needs demos of at least 4 points, got T={n_steps}")
    if int(n_weights_per_dim) < 2:
        raise InvalidInputError(f"n_weights_per_dim must be >= 2, got {n_weights_per_dim}")
    promp = ProMP(n_dims=3, n_weights_per_dim=int(n_weights_per_dim))
    phases = np.tile(np.linspace(0.0, 1.0, n_steps), (n_demos, 1))
    promp.imitate(phases, np.array(demos.positions))
    if not (np.all(np.isfinite(promp.weight_mean)) and np.all(np.isfinite(promp.weight_cov))):
        raise InvalidInputError("the ProMP's fitted weight distribution is not finite")
    return ProMPPolicy(promp=promp, n_steps=n_steps, n_weights_per_dim=int(n_weights_per_dim))
