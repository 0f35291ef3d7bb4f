"""Outlines of fixed parts, against closed forms: a box's rectangle, a cylinder's disc and
its side view, a sphere's disc, a yawed box's rotated corners, and a shipped case's parts."""

from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest

from lfd_sim.sim import load_case
from lfd_sim.sim.outline import CIRCLE_POINTS, outlines
from lfd_sim.sim.scene import OBSTACLE_PREFIX, build_cell

XY, XZ = (0, 1), (0, 2)


def _model(geoms: str) -> mujoco.MjModel:
    return mujoco.MjModel.from_xml_string(f"<mujoco><worldbody>{geoms}</worldbody></mujoco>")


def _area(polygon: np.ndarray) -> float:
    x, y = polygon.T
    return 0.5 * abs(float(np.dot(x, np.roll(y, 1)) - np.dot(y, np.roll(x, 1))))


def _as_set(polygon: np.ndarray) -> set[tuple[float, float]]:
    return {(round(float(x), 9), round(float(y), 9)) for x, y in polygon}


def test_a_box_projects_to_its_rectangles():
    model = _model('<geom name="b" type="box" pos="0.1 0.2 0.3" size="0.04 0.05 0.06"/>')
    top, side = outlines(model, [0], (XY, XZ))
    assert top.geom == "b" and top.plane == XY and side.plane == XZ
    assert _as_set(top.polygon) == {(x, y) for x in (0.06, 0.14) for y in (0.15, 0.25)}
    assert _as_set(side.polygon) == {(x, z) for x in (0.06, 0.14) for z in (0.24, 0.36)}


def test_a_yawed_box_has_its_rotated_corners():
    yaw = math.radians(30.0)
    model = _model(
        f'<geom type="box" pos="0 0 0" size="0.2 0.1 0.05" euler="0 0 {math.degrees(yaw)}"/>'
    )
    (top,) = outlines(model, [0], (XY,))
    c, s = math.cos(yaw), math.sin(yaw)
    want = {
        (round(c * x - s * y, 9), round(s * x + c * y, 9)) for x in (-0.2, 0.2) for y in (-0.1, 0.1)
    }
    assert _as_set(top.polygon) == want


@pytest.mark.parametrize("radius,half", [(0.05, 0.2), (0.3, 0.01)])
def test_a_cylinder_is_a_disc_from_above_and_a_rectangle_from_the_side(radius, half):
    model = _model(f'<geom type="cylinder" pos="0.5 0 1" size="{radius} {half}"/>')
    top, side = outlines(model, [0], (XY, XZ))
    # The inscribed regular polygon's area: the disc's to within the chord.
    n = CIRCLE_POINTS
    assert _area(top.polygon) == pytest.approx(0.5 * n * radius**2 * math.sin(2 * math.pi / n))
    assert _area(top.polygon) == pytest.approx(math.pi * radius**2, rel=0.01)
    np.testing.assert_allclose(np.linalg.norm(top.polygon - [0.5, 0.0], axis=1), radius)
    assert _area(side.polygon) == pytest.approx(4 * radius * half)


def test_a_sphere_is_a_disc_on_every_plane():
    model = _model('<geom type="sphere" pos="0 0 0" size="0.1"/>')
    for shape in outlines(model, [0], (XY, XZ, (1, 2))):
        assert _area(shape.polygon) == pytest.approx(math.pi * 0.01, rel=0.01)


def test_a_capsule_side_view_is_a_stadium():
    model = _model('<geom type="capsule" pos="0 0 0" size="0.05 0.2"/>')
    (side,) = outlines(model, [0], (XZ,))
    stadium = 2 * 0.05 * 0.4 + math.pi * 0.05**2
    assert _area(side.polygon) == pytest.approx(stadium, rel=0.01)
    assert side.polygon[:, 1].max() == pytest.approx(0.25)


def test_a_plate_seen_edge_on_is_a_segment():
    model = _model('<geom type="plane" pos="0 0 0" size="0.1 0.1 0.01"/>')
    (side,) = outlines(model, [0], (XZ,))
    assert side.polygon.shape == (2, 2)
    np.testing.assert_allclose(sorted(side.polygon[:, 0]), [-0.1, 0.1])


def test_a_shipped_cases_obstacle_box_outline_is_its_case_file_extent():
    case = load_case("case2_obstacles")
    cell = build_cell(case)
    spec = next(o for o in case.obstacles if o.kind == "box" and o.yaw_deg == 0.0)
    geom = cell.model.geom(OBSTACLE_PREFIX + spec.name).id
    (top,) = outlines(cell.model, [geom], (XY,))
    centre = np.asarray(spec.pos[:2])
    np.testing.assert_allclose(top.polygon.min(axis=0), centre - spec.size[:2], atol=1e-9)
    np.testing.assert_allclose(top.polygon.max(axis=0), centre + spec.size[:2], atol=1e-9)
