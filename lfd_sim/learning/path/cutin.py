"""B-spline cut-in (paper §4.4, eq. 26): adapt a reproduced path to a new start point a.

1. Build a frame from a, the path's start O_s and end O_e: x along O_s -> O_e, y towards
   a in the plane (a, O_s, O_e), z normal to it.
2. Project the path onto that frame's x-y plane; the point whose projection is nearest to
   a is the cut-in point; the points before it are dropped. Simply prepending a would
   make the robot run back to O_s first: the "redundant turn" the paper avoids.
3. Join a to the trimmed path with one cubic B-spline interpolating a, the cut-in point
   and every later point, leaving a towards the cut-in point. One C2 spline over all of
   them (instead of a separate join segment) makes the junction C2 by construction.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.interpolate import BSpline, make_interp_spline

from lfd_sim.errors import InvalidInputError
from lfd_sim.learning.checks import as_finite_array


@dataclass(frozen=True, eq=False)
class CutIn:
    """An adapted path.

    Attributes:
        points: The adapted path sampled evenly in chord length, shape (N, 3), in the
            input unit; ``points[0]`` is the new start a, ``points[-1]`` is O_e.
        spline: The cubic B-spline, parameter u = chord length from a, in the input unit.
        cut_index: Index in the reproduced path of the cut-in point.
        junction_u: Spline parameter of the cut-in point.
        frame: Rows are the frame's x, y, z axes, shape (3, 3).
    """

    points: np.ndarray
    spline: BSpline
    cut_index: int
    junction_u: float
    frame: np.ndarray


def cut_in_frame(start: np.ndarray, path_start: np.ndarray, path_end: np.ndarray) -> np.ndarray:
    """Axes (rows x, y, z) of the frame built on a, O_s and O_e, shape (3, 3)."""
    x = path_end - path_start
    if np.linalg.norm(x) < 1e-12:
        raise InvalidInputError("the reproduced path starts and ends at the same point")
    x = x / np.linalg.norm(x)
    y = (start - path_start) - np.dot(start - path_start, x) * x
    if np.linalg.norm(y) < 1e-9 * max(1.0, float(np.linalg.norm(start - path_start))):
        # a lies on the line O_s O_e: any normal will do; prefer one in the horizontal plane.
        helper = np.array([0.0, 0.0, 1.0]) if abs(x[2]) < 0.9 else np.array([1.0, 0.0, 0.0])
        y = np.cross(helper, x)
    y = y / np.linalg.norm(y)
    return np.stack([x, y, np.cross(x, y)])


def cut_in(path: np.ndarray, start: np.ndarray, n_points: int | None = None) -> CutIn:
    """Adapt ``path`` so that it starts at ``start`` without a redundant turn.

    Args:
        path: Reproduced path, shape (T >= 4, 3), any length unit.
        start: New start point a, shape (3,), same unit.
        n_points: Samples of the adapted path; defaults to T.

    Returns:
        The :class:`CutIn`; its spline is C2 everywhere, the junction included.

    Raises:
        InvalidInputError: non-finite input, fewer than 4 points, a path of zero extent.
    """
    path = as_finite_array(path, "path", ndim=2, last_dim=3)
    start = as_finite_array(start, "start", ndim=1, last_dim=3)
    if path.shape[0] < 4:
        raise InvalidInputError(f"the path needs at least 4 points, got {path.shape[0]}")
    n_out = path.shape[0] if n_points is None else int(n_points)
    if n_out < 2:
        raise InvalidInputError(f"n_points must be at least 2, got {n_points}")
    frame = cut_in_frame(start, path[0], path[-1])
    rel = (path - start) @ frame[:2].T  # (T, 2): coordinates in the frame's x-y plane
    # Keep at least 4 points from the cut on, so the spline keeps a tail of 3 to follow
    # even when a coincides with the cut-in point.
    cut = int(min(np.argmin(np.linalg.norm(rel, axis=1)), path.shape[0] - 4))
    tail = path[cut:]
    scale = max(float(np.linalg.norm(path[-1] - path[0])), 1e-12)
    if np.linalg.norm(tail[0] - start) < 1e-9 * scale:
        tail = tail[1:]  # a coincides with the cut-in point: it takes its place
    knots = np.vstack([start, tail])
    steps = np.linalg.norm(np.diff(knots, axis=0), axis=1)
    keep = np.concatenate([[True], steps > 1e-12 * scale])  # drop repeated points
    knots = knots[keep]
    u = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(knots, axis=0), axis=1))])
    if knots.shape[0] < 4:
        raise InvalidInputError("the path after the cut-in point has fewer than 3 distinct points")
    # At a the curve leaves heading straight for the cut-in point (unit speed in the
    # chord-length parameter): a natural end there can swing backwards first, which is
    # the redundant turn this algorithm exists to avoid. Natural end at O_e.
    heading = (knots[1] - knots[0]) / np.linalg.norm(knots[1] - knots[0])
    spline = make_interp_spline(u, knots, k=3, bc_type=([(1, heading)], [(2, np.zeros(3))]))
    samples = spline(np.linspace(0.0, u[-1], n_out))
    samples[0], samples[-1] = start, knots[-1]
    return CutIn(points=samples, spline=spline, cut_index=cut, junction_u=float(u[1]), frame=frame)
