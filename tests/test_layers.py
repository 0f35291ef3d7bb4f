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


# Every import anywhere in a layer's files, function-level ones included (the lazy
# imports above hide those from the run-time test): what each layer may not name.
STATIC_FORBIDDEN = {
    "learning": (*NO_SIMULATOR, "lfd_sim.viz", "lfd_sim.envs", "lfd_sim.baselines"),
    "baselines": (*NO_SIMULATOR, "lfd_sim.viz", "lfd_sim.envs"),
    "sim": ("rerun", "distributed", "lfd_sim.bench", "lfd_sim.cli", "lfd_sim.viz", "lfd_sim.envs"),
    "bench": ("rerun", "lfd_sim.cli", "lfd_sim.viz", "lfd_sim.envs"),
}


def _imports(path) -> list[str]:
    import ast

    names = []
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.Import):
            names += [alias.name for alias in node.names]
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            names += [node.module] + [f"{node.module}.{alias.name}" for alias in node.names]
    return names


def _layer_files():
    from pathlib import Path

    root = Path(__file__).resolve().parent.parent / "lfd_sim"
    return {
        layer: sorted((root / layer).rglob("*.py")) for layer in (*STATIC_FORBIDDEN, "envs", "viz")
    } | {"cli": sorted((root / "cli").rglob("*.py"))}


@pytest.mark.parametrize("layer", sorted(STATIC_FORBIDDEN))
def test_no_file_of_a_layer_imports_upward(layer):
    bad = [
        (path.name, name)
        for path in _layer_files()[layer]
        for name in _imports(path)
        if any(name == f or name.startswith(f + ".") for f in STATIC_FORBIDDEN[layer])
    ]
    assert not bad


def test_no_layer_imports_another_layers_private_modules():
    bad = []
    for layer, files in _layer_files().items():
        for path in files:
            for name in _imports(path):
                parts = name.split(".")
                private = any(p.startswith("_") and not p.startswith("__") for p in parts[2:])
                if parts[0] == "lfd_sim" and len(parts) > 2 and parts[1] != layer and private:
                    bad.append((f"{layer}/{path.name}", name))
    assert not bad
