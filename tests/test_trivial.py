"""The trivial baselines: closed forms, and as methods through the physics."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from lfd_sim.baselines.trivial import mean_demo, nearest_demo, release_point, straight_path
from lfd_sim.bench import METHODS, run_group
from lfd_sim.bench.runner import trace_group
from lfd_sim.errors import InvalidInputError
from lfd_sim.learning import DemonstrationSet
from lfd_sim.sim import load_case

TRIVIAL = ("mean-demo", "nearest-demo", "straight")


def _demos(positions: np.ndarray) -> DemonstrationSet:
    return DemonstrationSet(positions, np.ones(len(positions)))


@settings(max_examples=50, deadline=None)
@given(arrays(np.float64, (4, 9, 3), elements=st.floats(-1, 1)))
def test_mean_and_release_are_the_pointwise_and_final_means(positions):
    demos = _demos(positions)
    np.testing.assert_allclose(mean_demo(demos), positions.sum(axis=0) / 4, atol=1e-15)
    np.testing.assert_allclose(release_point(demos), positions[:, -1].sum(axis=0) / 4, atol=1e-15)


def test_nearest_demo_is_the_one_starting_nearest_first_of_equals():
    positions = np.zeros((3, 5, 3))
    positions[:, 0, 0] = [0.3, 0.1, -0.1]  # starts at x = 0.3, 0.1, -0.1
    positions[:, 1:, 1] = np.arange(3)[:, None]
    demos = _demos(positions)
    index, path = nearest_demo(demos, np.array([0.12, 0.0, 0.0]))
    assert index == 1
    np.testing.assert_array_equal(path, positions[1])
    assert nearest_demo(demos, np.array([0.0, 0.0, 0.0]))[0] == 1  # 0.1 and -0.1 tie
    with pytest.raises(InvalidInputError, match="point"):
        nearest_demo(demos, np.zeros(2))


def test_straight_path_is_evenly_spaced_between_its_ends():
    start, end = np.array([0.4, -0.3, 0.1]), np.array([-0.05, 0.5, 0.2])
    path = straight_path(start, end, 11)
    np.testing.assert_array_equal(path[0], start)
    np.testing.assert_allclose(path[-1], end, atol=1e-15)
    steps = np.linalg.norm(np.diff(path, axis=0), axis=1)
    np.testing.assert_allclose(steps, np.linalg.norm(end - start) / 10)
    direction = (end - start) / np.linalg.norm(end - start)
    np.testing.assert_allclose(np.cross(path - start, direction), 0.0, atol=1e-15)
    with pytest.raises(InvalidInputError, match="at least 2"):
        straight_path(start, end, 1)
    with pytest.raises(InvalidInputError, match="coincide"):
        straight_path(start, start, 5)


@pytest.fixture(scope="module")
def case1_group():
    case = load_case("case1_conveyor")
    return case, trace_group(case, 0, [METHODS[m] for m in TRIVIAL])


def test_trivial_methods_run_through_the_physics_and_start_at_the_grasp(case1_group):
    _, group = case1_group
    for (result, trace), name in zip(group, TRIVIAL, strict=True):
        assert result.method == name and result.learning["learner"] == name
        assert result.reason != "error", result.detail
        assert trace.adapted is not None and trace.outcome is not None
        # The commanded carry starts where the gripper holds the object (the first
        # control step is one step along it), not at the demonstrated pick ~5 cm away.
        carry = trace.outcome.target[[p == "carry" for p in trace.outcome.phase]]
        np.testing.assert_allclose(trace.adapted[0], carry[0], atol=1e-4)
    straight = group[2][1].adapted
    demos = group[2][1].demos.demos
    np.testing.assert_allclose(straight[-1], release_point(demos), atol=1e-12)


def test_the_mean_demo_reaches_the_variance_floor_exactly(case1_group):
    # Tables 4-7's floor is the demos' spread about their own mean: the mean's variance.
    _, group = case1_group
    learning = group[0][0].learning
    for axis in "xyz":
        assert learning[f"variance_{axis}_mm2"] == pytest.approx(
            learning[f"demo_spread_{axis}_mm2"], rel=1e-12
        )


def test_trivial_results_do_not_depend_on_the_group():
    case = load_case("case4_moving_conveyor")
    together = run_group(case, 1, [METHODS[m] for m in ("bic", *TRIVIAL)])
    for name, result in zip(TRIVIAL, together[1:], strict=True):
        (alone,) = run_group(case, 1, [METHODS[name]])
        assert (alone.success, alone.reason) == (result.success, result.reason)
        assert alone.learning == result.learning
        wall = "wall_time_s"
        assert {k: v for k, v in alone.metrics.items() if k != wall} == {
            k: v for k, v in result.metrics.items() if k != wall
        }
