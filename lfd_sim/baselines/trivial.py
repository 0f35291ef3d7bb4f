"""Trivial baselines: what a path learner must beat for its learning to count.

None of them models anything; each anchors a ranking from below:

* ``mean-demo``: the pointwise mean of the demonstrations (they are resampled to T points
  evenly in time, so point j of every demo is the same phase), adapted at the grasp by
  the same B-spline cut-in as a GMR path. It is also the floor of the variance tables: no
  path is closer to the demos than their own mean.
* ``nearest-demo``: the one demonstration whose first point is nearest to the grasp,
  replayed through the same cut-in: learning by lookup.
* ``straight``: the straight segment from the grasp to the demos' mean release point, T
  points evenly spaced. It ignores every obstacle and the arc over the box wall: a lower
  bound, not a contender.

Units: positions in [m].
"""

from __future__ import annotations

import numpy as np

from lfd_sim.errors import InvalidInputError
from lfd_sim.learning import DemonstrationSet
from lfd_sim.learning.checks import as_finite_array

#: The trivial learners by name, each with its one-line description.
TRIVIAL_LEARNERS = {
    "mean-demo": "the demonstrations' pointwise mean, through the same cut-in (no learning)",
    "nearest-demo": "the demonstration starting nearest the grasp, replayed through the cut-in",
    "straight": "a straight line from the grasp to the demos' mean release point (lower bound)",
}


def mean_demo(demos: DemonstrationSet) -> np.ndarray:
    """The demonstrations' pointwise mean, shape (T, 3), in [m]."""
    return np.asarray(demos.positions.mean(axis=0))


def nearest_demo(demos: DemonstrationSet, start: np.ndarray) -> tuple[int, np.ndarray]:
    """The demonstration whose first point is nearest to ``start`` (3,) [m] (the first of
    equals): (its index, its points (T, 3) in [m])."""
    start = as_finite_array(start, "start", ndim=1)
    if start.shape != (3,):
        raise InvalidInputError(f"start must be a point (3,), got shape {start.shape}")
    distances = np.linalg.norm(demos.positions[:, 0] - start, axis=1)
    index = int(np.argmin(distances))
    return index, np.array(demos.positions[index])


def release_point(demos: DemonstrationSet) -> np.ndarray:
    """Where the demonstrations release the object: the mean of their last points, (3,) [m]."""
    return np.asarray(demos.positions[:, -1].mean(axis=0))


def straight_path(start: np.ndarray, end: np.ndarray, n_points: int) -> np.ndarray:
    """``n_points`` >= 2 evenly spaced on the segment from ``start`` to ``end`` (each (3,),
    in [m]), ends included: shape (n_points, 3).

    Raises:
        InvalidInputError: fewer than 2 points, non-finite or coincident ends.
    """
    start = as_finite_array(start, "start", ndim=1)
    end = as_finite_array(end, "end", ndim=1)
    if n_points < 2:
        raise InvalidInputError(f"a straight path needs at least 2 points, got {n_points}")
    if np.linalg.norm(end - start) < 1e-9:
        raise InvalidInputError("a straight path's start and end coincide")
    u = np.linspace(0.0, 1.0, n_points)[:, None]
    return (1.0 - u) * start + u * end
