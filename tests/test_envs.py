"""The Gymnasium interface: every registered id passes Gymnasium's own checker, resets
reproducibly and scores a path as the benchmark would."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import lfd_sim.envs  # noqa: F401  (registers the ids)
from lfd_sim.bench.cell_demos import cached_cell, episode_start_xy
from lfd_sim.bench.seeds import cell_seeds
from lfd_sim.envs.path_task import WORKSPACE_HIGH, WORKSPACE_LOW, env_id, path_to_action
from lfd_sim.errors import InvalidInputError
from lfd_sim.sim import generate_demonstrations, load_case, shipped_cases

IDS = [env_id(c) for c in shipped_cases()]


def test_every_shipped_case_is_registered_with_a_version():
    assert all(i in gym.registry for i in IDS)
    assert all(i.endswith("-v0") and i.startswith("LfdSim/PathTask-") for i in IDS)
    with pytest.raises(gym.error.Error, match="Did you mean"):
        gym.make("LfdSim/PathTask-case1_convyor-v0")


@pytest.mark.parametrize("name", IDS)
def test_gymnasium_env_checker_passes(name):
    check_env(gym.make(name).unwrapped)


def test_reset_gives_the_benchmark_cells_demonstrations_and_is_reproducible():
    env = gym.make(IDS[1])
    a, info = env.reset(seed=3)
    b, _ = env.reset(seed=3)
    for key in a:
        np.testing.assert_array_equal(a[key], b[key])
    case = load_case("case2_obstacles")
    seeds = cell_seeds(case.id, 3)
    demos = generate_demonstrations(cached_cell(case), np.random.default_rng(seeds.demos))
    np.testing.assert_array_equal(a["demos"], demos.demos.positions)
    start_xy = episode_start_xy(case, np.random.default_rng(seeds.test))
    np.testing.assert_array_equal(a["start"][:2], start_xy)
    assert a["n_obstacles"] == 2 and info["episode_seed"] == 3


def test_a_reset_to_a_seed_seen_before_records_nothing_again(monkeypatch):
    from lfd_sim.envs import path_task

    recorded: list[int] = []
    real = path_task.generate_demonstrations

    def counting(cell, rng):
        recorded.append(1)
        return real(cell, rng)

    monkeypatch.setattr(path_task, "generate_demonstrations", counting)
    monkeypatch.setattr(path_task, "RECORDINGS_KEPT", 2)
    env = path_task.PathTaskEnv("case1_conveyor")
    first, info = env.reset(seed=5)
    first["demos"][:] = 0.0  # the caller's copy: what the environment keeps is untouched
    again, again_info = env.reset(seed=5)
    assert len(recorded) == 1 and again_info == info
    case = load_case("case1_conveyor")
    fresh = generate_demonstrations(
        cached_cell(case), np.random.default_rng(cell_seeds(case.id, 5).demos)
    )
    np.testing.assert_array_equal(again["demos"], fresh.demos.positions)
    env.reset(seed=6)
    env.reset(seed=5)  # the most recently used stays
    env.reset(seed=7)  # the third seed evicts the least recently used, 6
    assert len(recorded) == 3
    env.reset(seed=5)
    env.reset(seed=6)
    assert len(recorded) == 4


def test_the_mean_demonstration_succeeds_and_a_path_into_an_obstacle_does_not():
    env = gym.make(IDS[1])
    obs, _ = env.reset(seed=0)
    mean = obs["demos"].mean(axis=0)[np.linspace(0, obs["demos"].shape[1] - 1, 100).astype(int)]
    _, reward, terminated, truncated, info = env.step(path_to_action(mean))
    assert (reward, terminated, truncated, info["is_success"]) == (1.0, True, False, True)
    assert "wall_time_s" not in info["metrics"]
    env.reset(seed=0)
    machine = obs["obstacles"][0, :3]
    through = (
        np.linspace(mean[0], machine, 50).tolist() + np.linspace(machine, mean[-1], 50).tolist()
    )
    _, reward, _, _, info = env.step(path_to_action(np.array(through)))
    assert reward == 0.0 and info["reason"] is not None


def test_actions_are_checked_and_scaled_to_the_stated_workspace():
    env = gym.make(IDS[0]).unwrapped
    np.testing.assert_allclose(path_to_action(WORKSPACE_LOW), -1.0)
    np.testing.assert_allclose(path_to_action(WORKSPACE_HIGH), 1.0)
    env.reset(seed=0)
    with pytest.raises(InvalidInputError, match="shape"):
        env.step(np.zeros((3, 3)))
