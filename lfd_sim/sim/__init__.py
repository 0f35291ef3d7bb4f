"""The simulated cell: MJCF assets and scenes, the demonstrator, the tracker, the episode.

Imports :mod:`lfd_sim.learning`, mujoco, mink and dm_control; never rerun.
"""

from __future__ import annotations

from lfd_sim.sim.case import CaseSpec, load_case, parse_case, shipped_cases
from lfd_sim.sim.demonstrator import Demonstrations, generate_demonstrations
from lfd_sim.sim.episode import FAILURE_REASONS, EpisodeOutcome, in_box, run_episode
from lfd_sim.sim.scene import ARM_JOINTS, HOME_Q, Cell, build_cell, obstacle_primitives
from lfd_sim.sim.tracker import IKSolver, min_jerk_profile

__all__ = [
    "ARM_JOINTS",
    "FAILURE_REASONS",
    "HOME_Q",
    "CaseSpec",
    "Cell",
    "Demonstrations",
    "EpisodeOutcome",
    "IKSolver",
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
