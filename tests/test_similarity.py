"""Path-similarity measures against similaritymeasures / dtw-python and closed forms,
and the held-out errors of a cell."""

from __future__ import annotations

import numpy as np
import pytest
import similaritymeasures
from dtw import dtw as dtw_python
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from lfd_sim.bench.heldout import N_COMPARE, heldout_errors, shape_errors, timing_errors
from lfd_sim.errors import InvalidInputError
from lfd_sim.learning.path.similarity import (
    dtw_distance,
    frechet_distance,
    swept_error_area,
    velocity_at_phases,
    velocity_errors,
)


def _fixed_curves() -> list[tuple[np.ndarray, np.ndarray]]:
    """Fixed pairs of curves of different lengths and dimensions."""
    rng = np.random.default_rng(11)
    t = np.linspace(0.0, 1.0, 40)
    u = np.linspace(0.0, 1.0, 27)
    pairs = [
        (np.column_stack([t, np.sin(3 * t)]), np.column_stack([u, np.sin(3 * u) + 0.2])),
        (np.column_stack([t, t**2, np.cos(t)]), np.column_stack([u, u, np.cos(2 * u)])),
    ]
    for n, m in ((5, 9), (17, 12), (30, 30)):
        pairs.append((rng.normal(size=(n, 3)), rng.normal(size=(m, 3))))
    return pairs


@pytest.mark.parametrize("pair", range(5))
def test_dtw_and_frechet_equal_the_reference_implementations(pair):
    a, b = _fixed_curves()[pair]
    reference_dtw, _ = similaritymeasures.dtw(a, b)
    assert dtw_distance(a, b) == pytest.approx(reference_dtw, rel=1e-12)
    # dtw-python's symmetric1 step pattern is the same recurrence.
    assert dtw_distance(a, b) == pytest.approx(
        dtw_python(a, b, step_pattern="symmetric1").distance, rel=1e-12
    )
    assert frechet_distance(a, b) == pytest.approx(similaritymeasures.frechet_dist(a, b), rel=1e-12)


@settings(max_examples=40, deadline=None)
@given(
    arrays(np.float64, st.tuples(st.integers(1, 12), st.just(3)), elements=st.floats(-5, 5)),
    arrays(np.float64, st.tuples(st.integers(1, 12), st.just(3)), elements=st.floats(-5, 5)),
)
def test_dtw_and_frechet_properties(a, b):
    # Zero against itself, symmetric, Fréchet between the end distances and DTW's bound.
    assert dtw_distance(a, a) == 0.0 and frechet_distance(a, a) == 0.0
    assert dtw_distance(a, b) == pytest.approx(dtw_distance(b, a), abs=1e-9)
    f = frechet_distance(a, b)
    assert f == pytest.approx(frechet_distance(b, a), abs=1e-12)
    ends = max(np.linalg.norm(a[0] - b[0]), np.linalg.norm(a[-1] - b[-1]))
    assert f >= ends - 1e-12
    assert dtw_distance(a, b) >= f - 1e-9  # a sum of distances bounds its largest term


def test_closed_forms_of_parallel_lines():
    # Two parallel segments 2 apart, 1 long: Fréchet 2, DTW 2 per point, SEA 2 x 1.
    x = np.linspace(0.0, 1.0, 11)
    a = np.column_stack([x, np.zeros_like(x)])
    b = np.column_stack([x, np.full_like(x, 2.0)])
    assert frechet_distance(a, b) == pytest.approx(2.0)
    assert dtw_distance(a, b) == pytest.approx(2.0 * 11)
    assert swept_error_area(a, b) == pytest.approx(2.0)
    assert swept_error_area(a, a) == 0.0


def test_sea_equals_similaritymeasures_area_where_the_tetragons_are_simple():
    # Curves that do not cross, of equal length: Jekel's quadrilateral area is ours.
    t = np.linspace(0.0, np.pi, 60)
    a = np.column_stack([t, np.sin(t)])
    b = np.column_stack([t, 0.3 + 1.4 * np.sin(t) + 0.1 * np.cos(3 * t)])
    expected = similaritymeasures.area_between_two_curves(a, b)
    assert swept_error_area(a, b) == pytest.approx(expected, rel=1e-9)
    # And the integral of the gap in closed form, to the trapezoid rule's accuracy.
    gap = np.trapezoid(b[:, 1] - a[:, 1], t)
    assert swept_error_area(a, b) == pytest.approx(gap, rel=1e-3)


def test_velocity_errors_closed_forms():
    times = np.linspace(0.0, 2.0, 201)
    line = np.column_stack([0.3 * times, np.zeros_like(times), np.zeros_like(times)])
    v = velocity_at_phases(times, line, 50)
    np.testing.assert_allclose(v, [[0.3, 0.0, 0.0]] * 50, atol=1e-12)
    # The same path twice as fast: RMSE 0.3 m/s, same direction.
    fast = velocity_at_phases(times / 2.0, line, 50)
    rmse, angle = velocity_errors(fast, v)
    assert rmse == pytest.approx(0.3) and angle == pytest.approx(0.0, abs=1e-12)
    # Backwards: 1 - cos = 2.
    assert velocity_errors(-v, v)[1] == pytest.approx(2.0)
    with pytest.raises(InvalidInputError, match="increase"):
        velocity_at_phases(times[::-1], line, 10)


def test_a_path_equal_to_a_held_out_demo_scores_zero():
    times = np.linspace(0.0, 4.0, 300)
    demo = np.column_stack([0.1 * times, 0.05 * np.sin(times), 0.2 + 0.01 * times**2])
    errors = heldout_errors([demo, demo], [(times, demo), (times, demo)], (times, demo))
    for key in (
        "heldout_dtw_mm",
        "heldout_frechet_mm",
        "heldout_sea_xy_mm2",
        "heldout_sea_xz_mm2",
        "heldout_velocity_rmse_m_s",
    ):
        assert errors[key] == pytest.approx(0.0, abs=1e-9), key
    assert errors["heldout_velocity_angle_error"] == pytest.approx(0.0, abs=1e-12)
    assert errors["heldout_demos"] == 2


def test_the_intended_path_error_compares_the_same_reproductions_with_what_was_meant():
    x = np.linspace(0.0, 0.5, 80)
    times = np.linspace(0.0, 1.0, 80)
    meant = np.column_stack([x, np.zeros_like(x), np.zeros_like(x)])
    recorded = meant + [0.0, 0.0, 0.003]  # the held-out demo: 3 mm above what it meant
    path = meant + [0.0, 0.001, 0.0]  # the reproduction: 1 mm beside it
    errors = heldout_errors([path], [(times, recorded)], None, [meant])
    assert errors["intended_frechet_mm"] == pytest.approx(1.0)
    assert errors["intended_dtw_mm"] == pytest.approx(1.0)
    assert errors["heldout_frechet_mm"] == pytest.approx(np.hypot(1.0, 3.0))
    # Where nothing is known of the intention, nothing is claimed.
    assert "intended_dtw_mm" not in heldout_errors([path], [(times, recorded)], None)
    with pytest.raises(InvalidInputError, match="intended paths"):
        heldout_errors([path], [(times, recorded)], None, [meant, meant])


def test_held_out_errors_are_in_millimetres_and_averaged_over_the_demos():
    x = np.linspace(0.0, 0.5, 80)
    demo = np.column_stack([x, np.zeros_like(x), np.zeros_like(x)])
    shifted = demo + [0.0, 0.004, 0.0]  # 4 mm to the side, everywhere
    errors = shape_errors(shifted, demo)
    assert errors["heldout_frechet_mm"] == pytest.approx(4.0)
    assert errors["heldout_dtw_mm"] == pytest.approx(4.0)  # DTW / N_COMPARE
    assert errors["heldout_sea_xy_mm2"] == pytest.approx(4.0 * 500.0)
    assert errors["heldout_sea_xz_mm2"] == pytest.approx(0.0, abs=1e-9)
    times = np.linspace(0.0, 1.0, 80)
    both = heldout_errors([shifted, demo], [(times, demo), (times, demo)], None)
    assert both["heldout_frechet_mm"] == pytest.approx(2.0)  # the mean of 4 and 0
    assert "heldout_velocity_rmse_m_s" not in both  # no carry ran
    timing = timing_errors(times, demo, times * 2.0, demo)
    assert timing["heldout_velocity_rmse_m_s"] == pytest.approx(0.25, rel=1e-9)
    assert N_COMPARE == 100
    with pytest.raises(InvalidInputError, match="reproductions"):
        heldout_errors([demo], [(times, demo), (times, demo)], None)
