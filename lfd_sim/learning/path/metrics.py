"""Path quality metrics: curvature, jerk, length, variance against demos (paper Tables 4-7),
and resampling a path evenly in length (what curvature should be measured on).

Curvature and length are unit-agnostic (curvature is in 1/unit of the positions);
jerk needs a time step.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from lfd_sim.errors import InvalidInputError
from lfd_sim.learning.checks import as_finite_array

#: Projected planes of the paper: x-y for case 1 (Fig. 14), x-z for case 2 (Fig. 18).
PLANES: dict[str, tuple[int, int]] = {"xy": (0, 1), "xz": (0, 2), "yz": (1, 2)}


def _check_path(path: np.ndarray, min_points: int = 3) -> np.ndarray:
    path = np.asarray(path, dtype=np.float64)
    if path.ndim != 2 or path.shape[0] < min_points or path.shape[1] not in (2, 3):
        raise InvalidInputError(
            f"path must have shape (N >= {min_points}, 2 or 3), got {path.shape}"
        )
    return path


def path_length(path: np.ndarray) -> float:
    """Polyline length of a path (N, 2|3), in the unit of the positions."""
    path = _check_path(path, 2)
    return float(np.linalg.norm(np.diff(path, axis=0), axis=1).sum())


def curvature(path: np.ndarray, plane: str | None = None) -> np.ndarray:
    """Curvature at each point, shape (N,): the inverse radius of the circle through the
    point and its two neighbours (Menger curvature, kappa = 4 area / (a b c)).

    The circle through three points of a circle is that circle, so a circular arc has
    curvature exactly 1/R at every point, its ends included: the first and last points take
    the circle through the first (last) three points. Derivative estimates instead (central
    differences inside, one-sided ones at the ends) put spikes of 10^4-10^5 /m at the ends
    of a path. Points where the path stands still (a repeated neighbour) get curvature 0.

    Args:
        path: Points, shape (N >= 3, 3) (or (N, 2)), in [unit].
        plane: ``"xy"``, ``"xz"`` or ``"yz"`` to project first (the paper's Fig. 14/18).

    Returns:
        Curvature in [1/unit], shape (N,).
    """
    path = _check_path(path)
    if plane is not None:
        if plane not in PLANES or path.shape[1] != 3:
            raise InvalidInputError(
                f"plane must be one of {sorted(PLANES)} for a 3-D path, got {plane!r}"
            )
        path = path[:, PLANES[plane]]
    if path.shape[0] < 3:
        return np.zeros(path.shape[0])
    inner = _menger(path[:-2], path[1:-1], path[2:])  # each interior point, its neighbours
    return np.concatenate([inner[:1], inner, inner[-1:]])


def _menger(a: np.ndarray, b: np.ndarray, c: np.ndarray) -> np.ndarray:
    """Inverse radius of the circle through a[j], b[j], c[j] (kappa = 4 area / (|ab| |bc| |ca|)),
    shape (M,); 0 for coincident points. a, b, c: shape (M, 2) or (M, 3)."""
    ab, bc, ca = b - a, c - b, a - c
    if a.shape[1] == 2:
        twice_area = np.abs(ab[:, 0] * bc[:, 1] - ab[:, 1] * bc[:, 0])
    else:
        twice_area = np.linalg.norm(np.cross(ab, bc), axis=1)
    sides = np.linalg.norm(ab, axis=1) * np.linalg.norm(bc, axis=1) * np.linalg.norm(ca, axis=1)
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(sides > 1e-300, 2.0 * twice_area / np.maximum(sides, 1e-300), 0.0)


def curvature_at_scale(
    path: np.ndarray, baseline: float, plane: str | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """Curvature over a length scale: at each point, the inverse radius of the circle
    through it and the nearest points at least ``baseline`` before and after it along
    the path (at the ends: the next two points ``baseline`` and ``2 baseline`` on).

    Unlike :func:`curvature` (immediate neighbours), this does not depend on how densely
    the path is sampled: a time-sampled path crowds its points where it slows down, and a
    micrometre of wobble between crowded neighbours reads as a huge curvature, while
    resampling a polyline evenly puts collinear points (zero curvature) inside each
    segment. Three points of a circle still give that circle exactly.

    Args:
        path: Points, shape (N >= 3, 3) (or (N, 2)), in [unit].
        baseline: Arc length to each side, in [unit], > 0.
        plane: ``"xy"``, ``"xz"`` or ``"yz"`` to project first.

    Returns:
        (arc length at each point, shape (N,), in [unit]; curvature, shape (N,), in
        [1/unit]; 0 where the path is shorter than two baselines).
    """
    path = _check_path(path)
    if not (baseline > 0 and math.isfinite(baseline)):
        raise InvalidInputError(f"baseline must be a positive length, got {baseline!r}")
    if plane is not None:
        if plane not in PLANES or path.shape[1] != 3:
            raise InvalidInputError(
                f"plane must be one of {sorted(PLANES)} for a 3-D path, got {plane!r}"
            )
        path = path[:, PLANES[plane]]
    s = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(path, axis=0), axis=1))])
    n = path.shape[0]
    if s[-1] < 2 * baseline:
        return s, np.zeros(n)
    i = np.arange(n)
    before = np.searchsorted(s, s - baseline, side="right") - 1  # last point >= baseline back
    after = np.searchsorted(s, s + baseline, side="left")  # first point >= baseline on
    # Ends: no point far enough on one side, so take two on the other side.
    start = before < 0
    end = after >= n
    first = np.searchsorted(s, s + 2 * baseline, side="left")
    last = np.searchsorted(s, s - 2 * baseline, side="right") - 1
    a = np.where(start, i, np.where(end, last, before))
    b = np.where(start, after, np.where(end, before, i))
    c = np.where(start, np.minimum(first, n - 1), np.where(end, i, after))
    return s, _menger(path[a], path[b], path[c])


def integrated_squared_jerk(path: np.ndarray, dt: float) -> float:
    """Integral of ||d^3 r / dt^3||^2 dt for a path sampled every ``dt`` seconds.

    Args:
        path: Positions, shape (N >= 4, 3), in [m].
        dt: Sample period, in [s].

    Returns:
        In [m^2 / s^5].
    """
    path = _check_path(path, 4)
    if not dt > 0:
        raise InvalidInputError(f"dt must be positive, got {dt}")
    jerk = np.diff(path, n=3, axis=0) / dt**3
    return float((jerk**2).sum() * dt)


def demo_variance(demos: np.ndarray) -> dict[str, np.ndarray]:
    """Per-axis variance of each demonstration over time (paper Tables 4-7, first rows).

    Args:
        demos: Shape (n, T, 3), in [mm].

    Returns:
        ``{"average": (3,), "maximum": (3,)}``: mean and max over demos, in [mm^2].
    """
    per_demo = np.var(np.asarray(demos, dtype=np.float64), axis=1)  # (n, 3)
    return {"average": per_demo.mean(axis=0), "maximum": per_demo.max(axis=0)}


def reproduction_variance(path: np.ndarray, demos: np.ndarray) -> np.ndarray:
    """Per-axis variance between the reproduced path and the demos, point by point.

    mean_j mean_i (demo_ij - path_j)^2 for each axis (paper Tables 4-7, last row).

    Args:
        path: Shape (T, 3), in [mm].
        demos: Shape (n, T, 3), in [mm].

    Returns:
        Shape (3,), in [mm^2].
    """
    demos = np.asarray(demos, dtype=np.float64)
    if demos.ndim != 3 or np.shape(path) != demos.shape[1:]:
        raise InvalidInputError(
            f"path (T, 3) must match demos (n, T, 3); got {np.shape(path)} and {demos.shape}"
        )
    return ((demos - np.asarray(path)[None]) ** 2).mean(axis=(0, 1))


def summarise_path(
    path: np.ndarray, dt: float, planes: Sequence[str] = ("xy", "xz")
) -> dict[str, float]:
    """A dictionary of the scalar path metrics for results files.

    Args:
        path: Shape (N, 3), in [m].
        dt: Sample period, in [s].
        planes: Projected planes on which to report curvature too.
    """
    kappa = curvature(path)
    out = {
        "path_length_m": path_length(path),
        "curvature_mean_per_m": float(kappa.mean()),
        "curvature_max_per_m": float(kappa.max()),
        "squared_jerk_m2_s5": integrated_squared_jerk(path, dt),
    }
    for plane in planes:
        k_plane = curvature(path, plane)
        out[f"curvature_{plane}_mean_per_m"] = float(k_plane.mean())
        out[f"curvature_{plane}_max_per_m"] = float(k_plane.max())
    return out


def even_in_length(path: np.ndarray, n_points: int) -> np.ndarray:
    """Resample a polyline at ``n_points`` evenly spaced along its length.

    Args:
        path: Shape (N >= 2, 3), any length unit, not all one point.

    Returns:
        Shape (n_points, 3); the first and last points are kept.
    """
    path = as_finite_array(path, "path", ndim=2, last_dim=3)
    s = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(path, axis=0), axis=1))])
    if path.shape[0] < 2 or s[-1] <= 0.0:
        raise InvalidInputError("the path must have at least 2 distinct points")
    keep = np.concatenate([[True], np.diff(s) > 0.0])  # interp needs increasing abscissae
    u = np.linspace(0.0, s[-1], n_points)
    return np.stack([np.interp(u, s[keep], path[keep, i]) for i in range(3)], axis=1)
