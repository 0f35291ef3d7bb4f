"""The outlines of a cell's fixed parts projected on a plane, as the physics sees them.

For figures: an obstacle, the box or the conveyor drawn from the compiled model's own
geoms (their types, sizes and world poses), so that what a figure shows is what a path
collided with, whatever the case file's obstacle kind.
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np
from scipy.spatial import ConvexHull, QhullError

#: Points on a circle (cylinders, spheres, capsules): a 2 mm chord error at 10 cm radius.
CIRCLE_POINTS = 48


@dataclass(frozen=True)
class Outline:
    """One geom's silhouette on one plane.

    Attributes:
        geom: The geom's name in the model.
        plane: Two world axes, e.g. ``(0, 1)`` for x-y.
        polygon: The silhouette's vertices in order, shape (V, 2), in [m].
    """

    geom: str
    plane: tuple[int, int]
    polygon: np.ndarray


def _circle(radius: float) -> np.ndarray:
    angles = np.linspace(0.0, 2.0 * np.pi, CIRCLE_POINTS, endpoint=False)
    return radius * np.stack([np.cos(angles), np.sin(angles)], axis=1)


def _sphere(radius: float) -> np.ndarray:
    """Points whose hull's projection on any plane is the disc to within a chord."""
    ring = _circle(radius)
    zeros = np.zeros((len(ring), 1))
    return np.concatenate(
        [
            np.hstack([ring, zeros]),
            np.hstack([ring[:, :1], zeros, ring[:, 1:]]),
            np.hstack([zeros, ring]),
        ]
    )


def geom_surface_points(model: mujoco.MjModel, geom: int) -> np.ndarray:
    """Points of a geom's surface in its own frame whose convex hull is the geom (to
    within a chord of :data:`CIRCLE_POINTS`), shape (P, 3), in [m].

    Boxes give their corners; cylinders two rims; spheres and capsules rings in three
    planes (a capsule one per end); a plane its rectangle; any other type (a mesh) its
    axis-aligned bounding box.
    """
    size = model.geom_size[geom]
    kind = model.geom_type[geom]
    if kind == mujoco.mjtGeom.mjGEOM_BOX:
        signs = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)])
        return signs * size
    if kind == mujoco.mjtGeom.mjGEOM_CYLINDER:
        ring = _circle(size[0])
        return np.concatenate(
            [np.hstack([ring, np.full((len(ring), 1), z)]) for z in (-size[1], size[1])]
        )
    if kind == mujoco.mjtGeom.mjGEOM_SPHERE:
        return _sphere(size[0])
    if kind == mujoco.mjtGeom.mjGEOM_CAPSULE:
        ball = _sphere(size[0])
        return np.concatenate([ball + [0.0, 0.0, z] for z in (-size[1], size[1])])
    if kind == mujoco.mjtGeom.mjGEOM_PLANE:  # its rendered rectangle, of no thickness
        return np.array([[x, y, 0.0] for x in (-1, 1) for y in (-1, 1)]) * [*size[:2], 0.0]
    centre, half = model.geom_aabb[geom, :3], model.geom_aabb[geom, 3:]
    signs = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)])
    return centre + signs * half


def outlines(
    model: mujoco.MjModel, geoms: list[int], planes: tuple[tuple[int, int], ...]
) -> list[Outline]:
    """Each geom's silhouette on each plane, at the model's reference pose (``qpos0``:
    where fixed parts are).

    Args:
        model: A compiled model.
        geoms: Geom ids.
        planes: Pairs of world axes (0 = x, 1 = y, 2 = z).

    Returns:
        One :class:`Outline` per (geom, plane), geoms first.
    """
    data = mujoco.MjData(model)
    mujoco.mj_kinematics(model, data)
    shapes = []
    for geom in geoms:
        local = geom_surface_points(model, geom)
        world = data.geom_xpos[geom] + local @ data.geom_xmat[geom].reshape(3, 3).T
        for plane in planes:
            projected = world[:, list(plane)]
            # A geom seen edge-on (a plate in its own plane) has no area: its extent
            # along the one axis it covers is still drawn, as a segment.
            try:
                polygon = projected[ConvexHull(projected).vertices]
            except QhullError:
                order = np.lexsort(projected.T[::-1])
                polygon = projected[[order[0], order[-1]]]
            shapes.append(Outline(model.geom(geom).name, plane, polygon))
    return shapes
