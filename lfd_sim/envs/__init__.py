"""Gymnasium interface: each shipped case as an environment (``import lfd_sim.envs``).

Ids are versioned, ``LfdSim/PathTask-<case>-v0``; the suffix is bumped whenever the
dynamics or the success predicates change, so a number always means one task.
"""

from __future__ import annotations

from lfd_sim.envs.path_task import (
    ENV_VERSION,
    WORKSPACE_HIGH,
    WORKSPACE_LOW,
    PathTaskEnv,
    env_id,
    register_envs,
)

register_envs()

__all__ = [
    "ENV_VERSION",
    "WORKSPACE_HIGH",
    "WORKSPACE_LOW",
    "PathTaskEnv",
    "env_id",
    "register_envs",
]
