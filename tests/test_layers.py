"""Layers import one way, and every curated __all__ names only what exists."""

from __future__ import annotations

import importlib
import subprocess
import sys

import pytest

# Learning and the baselines (which add only their own package) never touch the simulator.
NO_SIMULATOR = (
    "mujoco",
    "mink",
    "dm_control",
    "rerun",
    "lfd_sim.sim",
    "lfd_sim.bench",
    "lfd_sim.cli",
    "distributed",
)
FORBIDDEN = {
    "lfd_sim.learning": (*NO_SIMULATOR, "movement_primitives"),
    "lfd_sim.baselines": NO_SIMULATOR,
    "lfd_sim.sim": ("rerun", "lfd_sim.bench", "lfd_sim.cli", "distributed"),
    "lfd_sim.bench": ("rerun", "lfd_sim.cli", "lfd_sim.viz"),
}


@pytest.mark.parametrize("package", sorted(FORBIDDEN))
def test_layers_import_one_way(package):
    code = (
        f"import sys, {package}; "
        f"bad = [m for m in {FORBIDDEN[package]!r} if m in sys.modules]; "
        "assert not bad, bad"
    )
    subprocess.run([sys.executable, "-c", code], check=True)


@pytest.mark.parametrize(
    "package",
    [
        "lfd_sim",
        "lfd_sim.learning",
        "lfd_sim.learning.optimisers",
        "lfd_sim.baselines",
        "lfd_sim.sim",
        "lfd_sim.bench",
    ],
)
def test_all_names_exist(package):
    module = importlib.import_module(package)
    missing = [name for name in module.__all__ if not hasattr(module, name)]
    assert not missing
    assert len(set(module.__all__)) == len(module.__all__)
