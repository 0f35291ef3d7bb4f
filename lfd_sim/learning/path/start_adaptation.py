"""Ways to start a reproduced path at a new point other than the cut-in: the ablation of
claim 6 (the cut-in, :mod:`.cutin`, against what it replaces).

- the **straight join** keeps the whole reproduced path and prepends a straight segment
  from the new start a to the path's start O_s: the "redundant turn" the paper's cut-in
  avoids (the robot runs to O_s first, then follows the path);
- the **linear blend** moves the path by the offset a - O_s, fading linearly over the
  path's samples to no offset at its end O_e: every point moves, the release stays.

Both return the adapted path sampled evenly in arc length with as many points as the
reproduced path, like :func:`~lfd_sim.learning.path.cutin.cut_in`'s.
"""

from __future__ import annotations

import numpy as np

from lfd_sim.errors import InvalidInputError
from lfd_sim.learning.checks import as_finite_array
from lfd_sim.learning.path.metrics import even_in_length

#: The start adaptations, by a method's ``adaptation`` name (``"cut-in"`` is the paper's).
START_ADAPTATIONS = ("cut-in", "join", "blend")


def _checked(path: np.ndarray, start: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    path = as_finite_array(path, "path", ndim=2, last_dim=3)
    start = as_finite_array(start, "start", ndim=1, last_dim=3)
    if path.shape[0] < 2:
        raise InvalidInputError(f"the path needs at least 2 points, got {path.shape[0]}")
    return path, start


def straight_join(path: np.ndarray, start: np.ndarray) -> np.ndarray:
    """The straight segment a -> O_s, then the whole path.

    Args:
        path: Reproduced path, shape (T >= 2, 3), any length unit.
        start: New start a, shape (3,), same unit.

    Returns:
        Shape (T, 3), evenly in arc length: ``[0]`` is a, ``[-1]`` is O_e.
    """
    path, start = _checked(path, start)
    if np.linalg.norm(path[0] - start) == 0.0:
        return even_in_length(path, path.shape[0])
    return even_in_length(np.vstack([start, path]), path.shape[0])


def linear_blend(path: np.ndarray, start: np.ndarray) -> np.ndarray:
    """The path moved by (1 - s) (a - O_s), s = i / (T - 1) the sample's phase.

    Args:
        path: Reproduced path, shape (T >= 2, 3), any length unit.
        start: New start a, shape (3,), same unit.

    Returns:
        Shape (T, 3), evenly in arc length: ``[0]`` is a, ``[-1]`` is O_e.
    """
    path, start = _checked(path, start)
    fade = 1.0 - np.linspace(0.0, 1.0, path.shape[0])
    return even_in_length(path + fade[:, None] * (start - path[0]), path.shape[0])
