"""The simulated cell: MJCF assets and scenes, the demonstrator, the tracker, the episode.

Imports :mod:`lfd_sim.learning`, :mod:`lfd_sim.task` (what a case is), mujoco, mink and
dm_control; never rerun. It re-exports the task layer's public names (``load_case``,
``CaseSpec``, ``parse_case``, ``shipped_cases``, ``AXES``, ``obstacle_primitives``), which
lived here before that layer existed.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from lfd_sim._lazy import attach

if TYPE_CHECKING:
    from lfd_sim.results.reasons import FAILURE_REASONS
    from lfd_sim.sim.demonstrator import Demonstrations, generate_demonstrations
    from lfd_sim.sim.episode import EpisodeOutcome, PickAndPlace, in_box, run_episode
    from lfd_sim.sim.scene import ARM_JOINTS, HOME_Q, Cell, build_cell
    from lfd_sim.sim.tracker import IKSolver, min_jerk_profile
    from lfd_sim.task.axes import AXES, load_case
    from lfd_sim.task.case import parse_case, shipped_cases
    from lfd_sim.task.obstacles import obstacle_primitives
    from lfd_sim.task.spec import CaseSpec

__getattr__, __dir__ = attach(__name__, __file__)

__all__ = [
    "ARM_JOINTS",
    "AXES",
    "FAILURE_REASONS",
    "HOME_Q",
    "CaseSpec",
    "Cell",
    "Demonstrations",
    "EpisodeOutcome",
    "IKSolver",
    "PickAndPlace",
    "build_cell",
    "generate_demonstrations",
    "in_box",
    "load_case",
    "min_jerk_profile",
    "obstacle_primitives",
    "parse_case",
    "run_episode",
    "shipped_cases",
]
