"""A case's obstacles as the learning layer's primitives: what clearance, the gap axis and
the families' geometric rules measure against (no simulator needed)."""

from __future__ import annotations

import numpy as np

from lfd_sim.learning.path.geometry import Box, Cylinder, Obstacle
from lfd_sim.task.spec import CaseSpec


def obstacle_primitives(case: CaseSpec) -> tuple[Obstacle, ...]:
    """The case's obstacles as learning-layer primitives (for clearance), in [m]."""
    out: list[Obstacle] = []
    for spec in case.obstacles:
        yaw = np.deg2rad(spec.yaw_deg)
        rot = np.array([[np.cos(yaw), -np.sin(yaw), 0], [np.sin(yaw), np.cos(yaw), 0], [0, 0, 1]])
        pos = np.asarray(spec.pos)
        if spec.kind == "box":
            out.append(Box(pos, np.asarray(spec.size), rot, spec.name))
        elif spec.kind == "cylinder":
            out.append(Cylinder(pos, spec.size[0], spec.size[1], rot, spec.name))
        else:
            radius, height = spec.size
            out.append(Cylinder(pos + [0, 0, height / 2], radius, height / 2, np.eye(3), spec.name))
    return tuple(out)
