"""Obstacle primitives and signed distances, for clearance metrics and the constrained IBE.

Only numpy: the simulation layer converts its MuJoCo geoms into these primitives, so the
learning layer can judge a path's clearance without importing MuJoCo.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from lfd_sim.errors import InvalidInputError


def _rotation(rotation: np.ndarray | None) -> np.ndarray:
    if rotation is None:
        return np.eye(3)
    rot = np.asarray(rotation, dtype=np.float64).reshape(3, 3)
    if not np.allclose(rot @ rot.T, np.eye(3), atol=1e-6):
        raise InvalidInputError("rotation must be a 3x3 orthonormal matrix")
    return rot


@dataclass(frozen=True, eq=False)
class Box:
    """Oriented box: centre (3,), half extents (3,), rotation world<-box (3, 3); in [m]."""

    center: np.ndarray
    half_extents: np.ndarray
    rotation: np.ndarray = field(default_factory=lambda: np.eye(3))
    name: str = ""

    def signed_distance(self, points: np.ndarray) -> np.ndarray:
        """Signed distance of points (N, 3) to the surface, negative inside; shape (N,)."""
        local = (points - np.asarray(self.center)) @ _rotation(self.rotation)  # R^T (p - c)
        q = np.abs(local) - np.asarray(self.half_extents)  # (N, 3)
        outside = np.linalg.norm(np.maximum(q, 0.0), axis=1)
        inside = np.minimum(q.max(axis=1), 0.0)
        return outside + inside


@dataclass(frozen=True, eq=False)
class Cylinder:
    """Capped cylinder along its local z: centre (3,), radius, half height, rotation; in [m]."""

    center: np.ndarray
    radius: float
    half_height: float
    rotation: np.ndarray = field(default_factory=lambda: np.eye(3))
    name: str = ""

    def signed_distance(self, points: np.ndarray) -> np.ndarray:
        """Signed distance of points (N, 3) to the surface, negative inside; shape (N,)."""
        local = (points - np.asarray(self.center)) @ _rotation(self.rotation)
        d = np.stack(
            [
                np.hypot(local[:, 0], local[:, 1]) - self.radius,
                np.abs(local[:, 2]) - self.half_height,
            ],
            axis=1,
        )
        return np.minimum(d.max(axis=1), 0.0) + np.linalg.norm(np.maximum(d, 0.0), axis=1)


@dataclass(frozen=True, eq=False)
class Sphere:
    """Sphere: centre (3,), radius; in [m]."""

    center: np.ndarray
    radius: float
    name: str = ""

    def signed_distance(self, points: np.ndarray) -> np.ndarray:
        """Signed distance of points (N, 3) to the surface, negative inside; shape (N,)."""
        return np.linalg.norm(points - np.asarray(self.center), axis=1) - self.radius


Obstacle = Box | Cylinder | Sphere


def min_clearance(path: np.ndarray, obstacles: Sequence[Obstacle]) -> float:
    """Smallest signed distance from any path point to any obstacle.

    Args:
        path: Points, shape (N, 3), in the obstacles' unit (normally [m]).
        obstacles: Primitives; an empty sequence gives ``inf``.

    Returns:
        The minimum clearance; negative when the path enters an obstacle.
    """
    path = np.asarray(path, dtype=np.float64).reshape(-1, 3)
    if not obstacles:
        return float("inf")
    return float(min(obs.signed_distance(path).min() for obs in obstacles))


@dataclass(frozen=True, eq=False)
class ClearanceFunction:
    """Picklable callable: path in [mm] -> minimum clearance in [m] minus a tool radius.

    Attributes:
        obstacles: Obstacle primitives in [m].
        tool_radius: Radius of a sphere swept along the path standing for the gripper
            and carried object, in [m]; clearance is measured from its surface.
    """

    obstacles: tuple[Obstacle, ...]
    tool_radius: float = 0.0

    def __call__(self, path_mm: np.ndarray) -> float:
        return min_clearance(np.asarray(path_mm) / 1000.0, self.obstacles) - self.tool_radius
