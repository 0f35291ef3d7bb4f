"""B-spline cut-in (C2 junction, no redundant turn) and path metrics in closed form."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from lfd_sim.errors import InvalidInputError
from lfd_sim.learning import (
    Box,
    Cylinder,
    curvature,
    cut_in,
    demo_variance,
    even_in_length,
    integrated_squared_jerk,
    min_clearance,
    path_length,
    reproduction_variance,
)


def arc_path(n: int = 200) -> np.ndarray:
    s = np.linspace(0, np.pi, n)
    return np.column_stack([np.cos(s) * -0.3, np.sin(s) * 0.2, 0.1 + 0.05 * s])


def test_cut_in_starts_at_a_ends_at_oe_and_drops_the_passed_part():
    path = arc_path()
    a = path[60] + np.array([0.0, 0.03, 0.0])
    adapted = cut_in(path, a)
    np.testing.assert_allclose(adapted.points[0], a)
    np.testing.assert_allclose(adapted.points[-1], path[-1])
    assert 50 <= adapted.cut_index <= 70


def test_cut_in_junction_is_c2():
    path = arc_path()
    adapted = cut_in(path, path[80] + np.array([0.02, 0.02, 0.01]))
    u, eps = adapted.junction_u, 1e-9
    for order in (0, 1, 2):
        left = adapted.spline(u - eps, nu=order)
        right = adapted.spline(u + eps, nu=order)
        scale = max(1.0, float(np.linalg.norm(left)))
        assert np.linalg.norm(left - right) < 1e-5 * scale, order


def _nearest_index(path: np.ndarray, points: np.ndarray) -> np.ndarray:
    return np.argmin(np.linalg.norm(points[:, None] - path[None], axis=2), axis=1)


@pytest.mark.parametrize("offset", [(0.0, 0.0, 0.02), (0.0, 0.03, 0.0), (-0.02, 0.02, 0.0)])
def test_cut_in_has_no_redundant_turn_unlike_naive_insertion(offset):
    path = arc_path()
    a = path[100] + np.array(offset)
    adapted = cut_in(path, a)
    # Where along the original path the robot is: it never runs back towards O_s.
    along = _nearest_index(path, adapted.points)
    assert along.min() >= adapted.cut_index - 2
    assert np.all(np.diff(along) >= -2)
    # Prepending a instead sends the robot back to O_s first.
    naive = np.vstack([a, path])
    assert _nearest_index(path, naive).min() == 0
    assert path_length(adapted.points) < path_length(naive) - 0.1


def test_cut_in_rejects_bad_input():
    with pytest.raises(InvalidInputError, match="finite"):
        cut_in(arc_path(), np.array([np.nan, 0, 0]))
    with pytest.raises(InvalidInputError, match="at least 4"):
        cut_in(arc_path()[:3], np.zeros(3))


@settings(max_examples=40, deadline=None)
@given(st.integers(0, 10_000), st.floats(0.0, 0.1))
def test_cut_in_never_crashes_on_valid_input(seed, offset):
    rng = np.random.default_rng(seed)
    path = arc_path(int(rng.integers(6, 300)))
    a = path[int(rng.integers(path.shape[0]))] + rng.normal(0, 1, 3) * offset
    adapted = cut_in(path, a)
    assert np.all(np.isfinite(adapted.points))


@pytest.mark.parametrize("n", [5, 40, 2000])
def test_curvature_of_a_circle_is_one_over_radius_ends_included(n):
    # An arc of 300 degrees sampled unevenly: Menger curvature is exact on a circle, at
    # every point and at both ends (derivative estimates spike there).
    step = 5 * np.pi / 3 / (n - 1)
    s = np.linspace(0, 5 * np.pi / 3, n) + np.random.default_rng(n).uniform(-0.3, 0.3, n) * step
    circle = np.column_stack([0.25 * np.cos(s), 0.25 * np.sin(s), 0.1 + 0 * s])
    np.testing.assert_allclose(curvature(circle), 4.0, rtol=1e-6)
    np.testing.assert_allclose(curvature(circle, "xy"), 4.0, rtol=1e-6)
    np.testing.assert_allclose(curvature(circle[:, :2]), 4.0, rtol=1e-6)
    assert np.allclose(curvature(circle, "xz"), 0.0)  # a projected line: no curvature
    tilted = circle @ np.linalg.qr(np.random.default_rng(1).normal(size=(3, 3)))[0]
    np.testing.assert_allclose(curvature(tilted), 4.0, rtol=1e-6)


def test_curvature_of_a_line_and_of_standstill_is_zero():
    line = np.outer(np.linspace(0, 1, 10), [1.0, 2.0, 3.0])
    assert np.allclose(curvature(line), 0.0)
    still = np.vstack([line[:3], line[2:3], line[3:]])  # a repeated point
    assert np.all(np.isfinite(curvature(still)))


def test_jerk_of_a_cubic_is_constant():
    dt = 0.01
    t = np.arange(0, 1 + dt / 2, dt)
    path = np.column_stack([2.0 * t**3, np.zeros_like(t), np.zeros_like(t)])  # jerk = 12
    n_jerk = t.size - 3
    assert integrated_squared_jerk(path, dt) == pytest.approx(144.0 * n_jerk * dt, rel=1e-6)


def test_variances_and_length():
    demos = np.zeros((2, 3, 3))
    demos[0, :, 0] = [0.0, 1.0, 2.0]
    demos[1, :, 0] = [0.0, 2.0, 4.0]
    v = demo_variance(demos)
    np.testing.assert_allclose(v["average"], [(2 / 3 + 8 / 3) / 2, 0, 0])
    np.testing.assert_allclose(v["maximum"], [8 / 3, 0, 0])
    path = demos.mean(axis=0)
    np.testing.assert_allclose(reproduction_variance(path, demos), [(0 + 0.25 + 1) / 3, 0, 0])
    assert path_length(np.array([[0, 0, 0], [3, 4, 0.0]])) == 5.0


def test_clearance_to_boxes_and_cylinders():
    box = Box(np.zeros(3), np.array([0.1, 0.1, 0.1]))
    cyl = Cylinder(np.array([1.0, 0, 0]), 0.2, 0.5)
    pts = np.array([[0.3, 0, 0], [0.0, 0.0, 0.05]])
    np.testing.assert_allclose(box.signed_distance(pts), [0.2, -0.05])
    assert min_clearance(np.array([[0.5, 0, 0]]), [box, cyl]) == pytest.approx(0.3)
    assert min_clearance(pts, []) == np.inf


@given(
    arrays(np.float64, st.tuples(st.integers(2, 30), st.just(3)), elements=st.floats(-1, 1)),
    st.integers(2, 50),
)
def test_even_in_length_spaces_points_evenly(path, n):
    length = np.linalg.norm(np.diff(path, axis=0), axis=1).sum()
    assume(length > 1e-6)
    out = even_in_length(path, n)
    assert out.shape == (n, 3)
    np.testing.assert_allclose(out[0], path[0], atol=1e-12)
    np.testing.assert_allclose(out[-1], path[-1], atol=1e-9)
    # Points lie on the polyline: the resampled length never exceeds the original.
    assert np.linalg.norm(np.diff(out, axis=0), axis=1).sum() <= length * (1 + 1e-9)
    with pytest.raises(InvalidInputError, match="2 distinct points"):
        even_in_length(np.ones((5, 3)), 10)


def test_curvature_at_scale_is_exact_on_a_crowded_circle_ends_included():
    from lfd_sim.learning import curvature_at_scale

    # Sampled like a path that slows down at both ends: crowded there, sparse inside.
    u = 0.5 - 0.5 * np.cos(np.linspace(0.0, np.pi, 300))
    radius = 0.2
    theta = 1.5 * np.pi * u
    circle = np.stack([radius * np.cos(theta), radius * np.sin(theta), np.zeros_like(u)], axis=1)
    s, kappa = curvature_at_scale(circle, 0.01)
    assert s[-1] == pytest.approx(1.5 * np.pi * radius, rel=1e-4)
    np.testing.assert_allclose(kappa, 1.0 / radius, rtol=1e-9)
    # A straight line has none, however it is sampled.
    line = np.stack([u, 2 * u, -u], axis=1)
    assert np.abs(curvature_at_scale(line, 0.01)[1]).max() < 1e-9
    with pytest.raises(InvalidInputError, match="baseline"):
        curvature_at_scale(circle, 0.0)
