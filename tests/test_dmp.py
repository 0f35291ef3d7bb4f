"""The DMP baseline: what it learns, how it adapts, and how it runs as a benchmark method."""

from __future__ import annotations

import numpy as np
import pytest

from lfd_sim.baselines import DMPPolicy, fit_dmp
from lfd_sim.bench import METHODS, parse_method, run_cell
from lfd_sim.bench.runner import trace_cell
from lfd_sim.errors import InvalidInputError
from lfd_sim.learning import DemonstrationSet
from lfd_sim.learning.data.synthetic import smooth_path, synthetic_demonstrations
from lfd_sim.sim import load_case

VIA = np.array([[0.40, 0.00, 0.10], [0.50, 0.10, 0.30], [0.60, 0.30, 0.20]])


def _smooth_demos(shift=(0.0, 0.0, 0.0)) -> tuple[DemonstrationSet, np.ndarray]:
    path = smooth_path(VIA, 200) + np.asarray(shift)
    return DemonstrationSet.from_positions(np.stack([path, path, path])), path


def test_reproduces_a_smooth_demonstration():
    demos, path = _smooth_demos()
    policy = fit_dmp(demos)
    out = policy.rollout()
    assert out.shape == path.shape
    np.testing.assert_allclose(out[0], path[0], atol=1e-12)
    # A DMP reaches its goal and follows the demo to a few mm (the package's imitation
    # error on this 0.5 m path is 4.1 mm at 20 and at 100 weights per axis).
    assert np.linalg.norm(out[-1] - path[-1]) < 1e-3
    assert np.abs(out - path).max() < 6e-3


def test_learns_the_mean_of_the_demonstrations():
    demos, _ = synthetic_demonstrations(VIA, 5, rng=3)
    policy = fit_dmp(demos)
    mean = demos.positions.mean(axis=0)
    np.testing.assert_allclose(policy.start, mean[0])
    np.testing.assert_allclose(policy.goal, mean[-1])
    # Tremor is smoothed away, the shape kept.
    assert np.sqrt(((policy.rollout() - mean) ** 2).sum(axis=1).mean()) < 0.015


def test_translating_the_demos_translates_the_dmp():
    # The transformation system depends on g - y only: shifting start and goal by d
    # shifts the whole path by d and leaves the weights unchanged (closed form).
    d = np.array([0.05, -0.1, 0.02])
    a = fit_dmp(_smooth_demos()[0])
    b = fit_dmp(_smooth_demos(d)[0])
    np.testing.assert_allclose(b.weights, a.weights, rtol=1e-6, atol=1e-6 * np.abs(a.weights).max())
    np.testing.assert_allclose(b.rollout(), a.rollout() + d, atol=1e-9)


def test_adapt_starts_at_the_new_start_and_keeps_the_goal():
    policy = fit_dmp(_smooth_demos()[0])
    start = np.array([0.38, 0.05, 0.12])
    out = policy.adapt(start)
    np.testing.assert_array_equal(out[0], start)
    assert np.linalg.norm(out[-1] - policy.goal) < 1e-3
    steps = np.linalg.norm(np.diff(out, axis=0), axis=1)
    # Even in arc length: chords across a bend are a little shorter than the arc.
    np.testing.assert_allclose(steps, steps.mean(), rtol=1e-2)


def test_rollouts_are_repeatable():
    demos, _ = synthetic_demonstrations(VIA, 4, rng=1)
    a, b = fit_dmp(demos), fit_dmp(demos)
    np.testing.assert_array_equal(a.weights, b.weights)
    np.testing.assert_array_equal(a.rollout(), b.rollout())
    # A rollout does not change the policy (movement_primitives DMPs carry state).
    np.testing.assert_array_equal(a.rollout(VIA[0]), a.rollout(VIA[0]))


def test_bad_inputs_are_refused():
    demos, _ = _smooth_demos()
    with pytest.raises(InvalidInputError, match="DemonstrationSet"):
        fit_dmp(np.zeros((2, 10, 3)))
    with pytest.raises(InvalidInputError, match="n_weights_per_dim"):
        fit_dmp(demos, n_weights_per_dim=1)
    short = DemonstrationSet.from_positions(demos.positions[:, :3])
    with pytest.raises(InvalidInputError, match="at least 4"):
        fit_dmp(short)
    with pytest.raises(InvalidInputError, match="finite"):
        fit_dmp(demos).rollout(np.array([0.0, np.nan, 0.0]))
    assert isinstance(fit_dmp(demos), DMPPolicy)


def test_dmp_is_a_method_without_an_optimiser():
    assert METHODS["dmp"].learner == "dmp" and not METHODS["dmp"].searches
    assert parse_method("dmp").label == "dmp"
    with pytest.raises(InvalidInputError, match="takes no optimiser"):
        parse_method("dmp:sa")


def test_dmp_cell_runs_through_the_same_tracker_and_predicates():
    case = load_case("case2_obstacles")
    result = run_cell(case, 0, METHODS["dmp"])
    assert result.success, result.detail
    assert result.method == "dmp" and result.learning["criterion"] is None
    assert result.learning["n_weights_per_dim"] == 20
    # Same metrics as a GMR cell, and the variance of Tables 4-7 above its floor.
    for axis in "xyz":
        assert result.learning[f"variance_{axis}_mm2"] >= result.learning[f"demo_spread_{axis}_mm2"]
    assert result.metrics["min_clearance_m"] > 0 and result.metrics["tracking_error_max_m"] < 0.01
    # The trace gives the same result and the carry path that was commanded.
    traced, trace = trace_cell(case, 0, METHODS["dmp"])
    assert traced.comparable() == result.comparable()
    assert trace.adapted is not None and trace.cut is None and not trace.choices
