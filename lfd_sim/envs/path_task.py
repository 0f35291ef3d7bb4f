"""One pick-and-place as a one-step Gymnasium episode: the agent sees the demonstrations
and answers with a carry path, which physics then executes and scores.

- ``reset(seed=s)`` records the case's demonstrations for seed s, exactly as the
  benchmark's cell (case, s) does (same seeds, same start point), so an agent and the
  benchmark's methods can be compared on the same episodes. Without a seed, the episode
  seed is drawn from the environment's generator. The recording is a function of the
  case and the seed alone, so the environment keeps the last :data:`RECORDINGS_KEPT`
  seeds' demonstrations: a reset to a seed seen before (an evaluation over fixed seeds,
  Gymnasium's own checker) simulates no demonstrator again, with the same bits.
- Observation (a Dict, lengths in m): ``demos`` (n, T, 3); ``start`` (3,), the object's
  centre on the belt (the gripper grasps it there, or downstream on a moving belt, and
  the episode joins the grasp point to the path's first point); ``goal`` (3,), the
  centre of the box opening; ``obstacles`` (MAX_OBSTACLES, 7): centre (3), half extents
  of a bounding box (3), kind (1 box, 2 cylinder, 3 human), zero rows past
  ``n_obstacles``; ``n_obstacles``.
- Action: the carry path, (n_points, 3) in [-1, 1], scaled affinely to the workspace box
  [WORKSPACE_LOW, WORKSPACE_HIGH] (m), from the grasp to the release point.
- ``step`` tracks it on the simulated UR5e (mink IK, MuJoCo) and returns reward 1.0 on
  success else 0.0, ``terminated=True``, and ``info = {"is_success", "reason",
  "metrics"}`` (no wall-clock values, so reruns are identical).
- Rendering (headless, :mod:`lfd_sim.render.frames`; set ``MUJOCO_GL=egl`` or ``osmesa``
  before importing): ``render_mode="rgb_array"`` returns the last frame, (480, 640, 3)
  uint8, of the cell after ``reset`` or at the end of ``step``; ``"rgb_array_list"``
  returns every frame since ``reset``, the episode in real time at ``render_fps``. Frames
  are drawn from the states the episode recorded, with the action's path and the
  demonstrations in the scene; rendering changes no outcome.
"""

from __future__ import annotations

from collections import OrderedDict
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from lfd_sim.bench.cell_demos import cached_cell, episode_start_xy
from lfd_sim.bench.seeds import cell_seeds
from lfd_sim.errors import InvalidInputError
from lfd_sim.render.frames import (
    FrameRenderer,
    Overlay,
    RenderOptions,
    annotate,
    episode_frames,
    outcome_line,
)
from lfd_sim.sim import CaseSpec, generate_demonstrations, load_case, run_episode, shipped_cases
from lfd_sim.sim.episode import EpisodeOutcome, object_start_position
from lfd_sim.sim.physics import CellSim
from lfd_sim.sim.scene import HOME_Q

ENV_VERSION = 0
#: The workspace the action is scaled to, in [m] (world frame): the UR5e's reach around
#: its base, above the table.
WORKSPACE_LOW = np.array([-0.85, -0.85, 0.0])
WORKSPACE_HIGH = np.array([0.85, 0.85, 0.85])
MAX_OBSTACLES = 8
#: Frames per second of simulated time of ``render_mode="rgb_array_list"``.
RENDER_FPS = 30
_KINDS = {"box": 1.0, "cylinder": 2.0, "human": 3.0}
_BOUND = 10.0  # [m]: generous finite bounds of the observation boxes
#: Episode seeds whose recorded demonstrations an environment keeps (least recently used
#: first out): ~24 kB each for 5 demonstrations of 200 points.
RECORDINGS_KEPT = 32


def env_id(case_id: str) -> str:
    """The registered id of a case's environment."""
    return f"LfdSim/PathTask-{case_id}-v{ENV_VERSION}"


class PathTaskEnv(gym.Env):
    """A case's pick-and-place as a one-step episode (see the module docstring).

    Args:
        case: A shipped case id, a case file path, or a :class:`CaseSpec`.
        n_points: Points of the action path.
    """

    metadata: dict[str, Any] = {  # noqa: RUF012 (gymnasium's attribute)
        "render_modes": ["rgb_array", "rgb_array_list"],
        "render_fps": RENDER_FPS,
    }

    def __init__(
        self,
        case: str | CaseSpec = "case1_conveyor",
        n_points: int = 100,
        render_mode: str | None = None,
    ) -> None:
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise InvalidInputError(
                f"render_mode must be one of {self.metadata['render_modes']} or None, "
                f"got {render_mode!r}"
            )
        self.render_mode = render_mode
        self.case = case if isinstance(case, CaseSpec) else load_case(case)
        if len(self.case.obstacles) > MAX_OBSTACLES:
            raise InvalidInputError(
                f"the environment shows at most {MAX_OBSTACLES} obstacles, the case has "
                f"{len(self.case.obstacles)}"
            )
        if not 2 <= int(n_points) <= 10_000:
            raise InvalidInputError(f"n_points must be in [2, 10000], got {n_points}")
        self.n_points = int(n_points)
        n, t = self.case.demos.n, self.case.demos.n_points
        box = lambda *shape: spaces.Box(-_BOUND, _BOUND, shape=shape, dtype=np.float64)  # noqa: E731
        self.observation_space = spaces.Dict(
            {
                "demos": box(n, t, 3),
                "start": box(3),
                "goal": box(3),
                "obstacles": box(MAX_OBSTACLES, 7),
                "n_obstacles": spaces.Discrete(MAX_OBSTACLES + 1),
            }
        )
        self.action_space = spaces.Box(-1.0, 1.0, shape=(self.n_points, 3), dtype=np.float64)
        self._cell = cached_cell(self.case)
        self._obs: dict[str, Any] | None = None
        self._start_xy: np.ndarray | None = None
        self._renderer: FrameRenderer | None = None
        self._frames: list[np.ndarray] = []
        # Episode seed -> (demonstrations (n, T, 3) [m], read-only; demos rejected).
        self._recordings: OrderedDict[int, tuple[np.ndarray, int]] = OrderedDict()

    def _recorded(self, episode: int, demos_seed: np.random.SeedSequence) -> tuple[np.ndarray, int]:
        """The case's demonstrations of episode seed ``episode`` (drawn from its cell seed
        ``demos_seed``), (n, T, 3) in [m], and how many demonstrations the recording
        rejected: recorded once per seed while kept."""
        if episode in self._recordings:
            self._recordings.move_to_end(episode)
            return self._recordings[episode]
        recorded = generate_demonstrations(self._cell, np.random.default_rng(demos_seed))
        positions = recorded.demos.positions.copy()
        positions.flags.writeable = False
        self._recordings[episode] = (positions, recorded.rejected)
        if len(self._recordings) > RECORDINGS_KEPT:
            self._recordings.popitem(last=False)
        return positions, recorded.rejected

    def reset(
        self, *, seed: int | None = None, options: dict | None = None
    ) -> tuple[dict[str, Any], dict[str, Any]]:
        super().reset(seed=seed)
        episode = int(seed) if seed is not None else int(self.np_random.integers(2**31 - 1))
        seeds = cell_seeds(self.case.seed_id, episode)
        demos, rejected = self._recorded(episode, seeds.demos)
        self._start_xy = episode_start_xy(self.case, np.random.default_rng(seeds.test))
        b = self.case.box
        obstacles = np.zeros((MAX_OBSTACLES, 7))
        for i, o in enumerate(self.case.obstacles):
            if o.kind == "box":
                half = o.size
            elif o.kind == "cylinder":
                half = (o.size[0], o.size[0], o.size[1])
            else:
                half = (o.size[0], o.size[0], o.size[1] / 2)
            centre = list(o.pos)
            if o.kind == "human":  # pos is at the feet
                centre[2] += o.size[1] / 2
            obstacles[i] = [*centre, *half, _KINDS[o.kind]]
        self._obs = {
            "demos": demos.copy(),
            "start": object_start_position(self._cell, self._start_xy),
            "goal": np.array([b.pos[0], b.pos[1], b.pos[2] + b.height]),
            "obstacles": obstacles,
            "n_obstacles": len(self.case.obstacles),
        }
        self._frames = []
        if self.render_mode is not None:
            # The cell as the episode will start: arm at home, object at rest on the belt.
            start = CellSim(self._cell)
            start.reset(HOME_Q, self._obs["start"])
            overlay = Overlay(demos_m=self._obs["demos"], caption=f"{self.case.id} seed {episode}")
            self._frames = [self._render_state(start.data.qpos.copy(), overlay)]
        return self._copy_obs(), {"episode_seed": episode, "rejected_demos": rejected}

    def step(self, action: np.ndarray) -> tuple[dict[str, Any], float, bool, bool, dict[str, Any]]:
        if self._obs is None or self._start_xy is None:
            raise InvalidInputError("call reset() before step()")
        action = np.asarray(action, dtype=np.float64)
        if action.shape != self.action_space.shape or not np.all(np.isfinite(action)):
            raise InvalidInputError(
                f"the action must be finite, of shape {self.action_space.shape}, got {action.shape}"
            )
        path = WORKSPACE_LOW + (np.clip(action, -1.0, 1.0) + 1.0) / 2 * (
            WORKSPACE_HIGH - WORKSPACE_LOW
        )
        outcome = run_episode(
            self._cell, path, self._start_xy, record_bodies=self.render_mode is not None
        )
        if self.render_mode is not None:
            self._frames = self._render_episode(outcome, path)
        metrics = {k: v for k, v in outcome.metrics.items() if k != "wall_time_s"}
        info = {"is_success": outcome.success, "reason": outcome.reason, "metrics": metrics}
        return self._copy_obs(), float(outcome.success), True, False, info

    def render(self) -> np.ndarray | list[np.ndarray] | None:  # type: ignore[override]
        """The last frame (``"rgb_array"``) or every frame since reset (``"rgb_array_list"``)."""
        if self.render_mode is None:
            return None
        if not self._frames:
            raise InvalidInputError("call reset() before render()")
        return self._frames[-1] if self.render_mode == "rgb_array" else list(self._frames)

    def close(self) -> None:
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None
        super().close()

    def _renderer_of(self) -> FrameRenderer:
        if self._renderer is None:
            self._renderer = FrameRenderer(self._cell, RenderOptions(fps=RENDER_FPS))
        return self._renderer

    def _render_state(self, qpos: np.ndarray, overlay: Overlay) -> np.ndarray:
        return self._renderer_of().frame(qpos, overlay)

    def _render_episode(self, outcome: EpisodeOutcome, path: np.ndarray) -> list[np.ndarray]:
        assert self._obs is not None
        overlay = Overlay(
            path_m=path,
            demos_m=self._obs["demos"],
            caption=self.case.id,
            outcome=outcome_line(outcome.success, outcome.reason, outcome.detail),
        )
        if self.render_mode == "rgb_array":  # only the last frame is asked for: render one
            assert outcome.qpos is not None
            last = self._render_state(outcome.qpos[-1], overlay)
            return [annotate(last, overlay.caption, overlay.outcome)]
        return list(episode_frames(self._renderer_of(), outcome, overlay))

    def _copy_obs(self) -> dict[str, Any]:
        assert self._obs is not None
        return {k: (v.copy() if isinstance(v, np.ndarray) else v) for k, v in self._obs.items()}


def path_to_action(path: np.ndarray) -> np.ndarray:
    """The action in [-1, 1] of a path in world coordinates [m] (inverse of the scaling)."""
    return 2 * (np.asarray(path) - WORKSPACE_LOW) / (WORKSPACE_HIGH - WORKSPACE_LOW) - 1.0


def register_envs() -> None:
    """Register ``LfdSim/PathTask-<case>-v0`` for every shipped case (idempotent)."""
    for case_id in shipped_cases():
        name = env_id(case_id)
        if name not in gym.registry:
            gym.register(
                id=name,
                entry_point="lfd_sim.envs.path_task:PathTaskEnv",
                kwargs={"case": case_id},
            )  # no max_episode_steps: the one step terminates, a time limit would truncate
