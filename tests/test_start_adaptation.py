"""The cut-in's ablations: a straight join and a linear blend to the new start, and the
methods that use them instead of the cut-in."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from lfd_sim.bench.methods import METHODS
from lfd_sim.bench.runner import run_group
from lfd_sim.errors import InvalidInputError
from lfd_sim.learning import even_in_length, linear_blend, straight_join
from lfd_sim.sim import load_case


def _arc(n: int = 60) -> np.ndarray:
    s = np.linspace(0.0, np.pi, n)
    return np.column_stack([np.cos(s), np.sin(s), 0.1 * s])


@settings(max_examples=30, deadline=None)
@given(st.tuples(*[st.floats(-0.5, 0.5)] * 3))
def test_both_start_at_the_new_start_and_end_where_the_path_ends(offset):
    path = _arc()
    start = path[0] + np.array(offset)
    for adapt in (straight_join, linear_blend):
        out = adapt(path, start)
        assert out.shape == path.shape
        np.testing.assert_allclose(out[0], start, atol=1e-12)
        np.testing.assert_allclose(out[-1], path[-1], atol=1e-12)


def test_the_join_keeps_the_whole_path_after_a_straight_segment():
    path = _arc(400)
    start = np.array([1.0, -0.3, 0.0])  # 0.3 below the path's start
    out = straight_join(path, start)
    # Points up to the path's start lie on the segment (x = 1, z = 0, y from -0.3 to 0).
    before = out[out[:, 1] < 0]
    np.testing.assert_allclose(before[:, [0, 2]], np.tile([1.0, 0.0], (len(before), 1)))
    # The rest follows the path: every later point is within the path's sample spacing.
    after = out[out[:, 1] > 1e-9]
    distance = np.min(np.linalg.norm(after[:, None] - path[None], axis=2), axis=1)
    assert distance.max() < 0.01


def test_the_blend_moves_each_point_by_the_offset_faded_linearly():
    path = even_in_length(_arc(200), 200)
    offset = np.array([0.0, 0.0, 0.05])
    out = linear_blend(path, path[0] + offset)
    # The end keeps its place, the middle moved by half the offset (a constant offset in
    # z shifts the curve without changing its length much: compare in phase).
    assert out[-1] == pytest.approx(path[-1])
    middle = out[100]
    assert middle[2] - path[100][2] == pytest.approx(0.5 * offset[2], abs=2e-3)
    # No offset: the path itself (resampled evenly in length).
    np.testing.assert_allclose(linear_blend(path, path[0]), path, atol=1e-12)
    np.testing.assert_allclose(straight_join(path, path[0]), path, atol=1e-12)


def test_bad_input_is_refused():
    with pytest.raises(InvalidInputError):
        straight_join(np.zeros((1, 3)), np.zeros(3))
    with pytest.raises(InvalidInputError):
        linear_blend(_arc(), np.array([np.nan, 0.0, 0.0]))


def test_an_ablation_searches_as_its_method_and_runs_an_episode_of_its_own():
    case = load_case("case1_conveyor")
    methods = [METHODS[m] for m in ("bic", "bic-join", "bic-blend")]
    cut, join, blend = run_group(case, 0, methods)
    # The same search: the same K and the same chosen index.
    for other in (join, blend):
        assert other.learning["index"] == cut.learning["index"]
        assert other.learning["n_components"] == cut.learning["n_components"]
        # Another carry path: its own episode (not the cut-in's, borrowed by an equal key).
        assert other.metrics["path_path_length_m"] != cut.metrics["path_path_length_m"]
        assert other.metrics["carry_duration_s"] != cut.metrics["carry_duration_s"]
