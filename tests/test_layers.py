"""Layers import one way, and every curated __all__ names only what exists."""

from __future__ import annotations

import ast
import importlib
import subprocess
import sys
from pathlib import Path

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
ABOVE_BENCH = ("lfd_sim.studies", "lfd_sim.report", "lfd_sim.cli", "lfd_sim.viz", "lfd_sim.envs")
# The report reads result files: it loads neither the simulator, the fits nor the studies.
NO_FITS = ("mujoco", "mink", "dm_control", "rerun", "sklearn", "distributed")
# What a task is (case files, axes, families): data and geometry, no simulator.
NO_TASK = ("lfd_sim.task",)
# Results files, their summaries and the gate: numpy and the package's root modules only.
NOT_BELOW_RESULTS = (
    "lfd_sim.learning",
    "lfd_sim.baselines",
    "lfd_sim.task",
    "lfd_sim.render",
    "lfd_sim.studies",
    "lfd_sim.report",
    "lfd_sim.viz",
    "lfd_sim.envs",
)
FORBIDDEN = {
    "lfd_sim.results": (
        *NO_FITS,
        *NOT_BELOW_RESULTS,
        "lfd_sim.sim",
        "lfd_sim.bench",
        "lfd_sim.cli",
    ),
    "lfd_sim.learning": (*NO_SIMULATOR, *NO_TASK, "movement_primitives"),
    "lfd_sim.task": (*NO_SIMULATOR, "movement_primitives", "lfd_sim.render", "lfd_sim.baselines"),
    "lfd_sim.baselines": (*NO_SIMULATOR, *NO_TASK),
    "lfd_sim.sim": ("rerun", "lfd_sim.bench", "lfd_sim.cli", "distributed", "lfd_sim.render"),
    "lfd_sim.render": ("rerun", "lfd_sim.bench", "lfd_sim.cli", "distributed", "lfd_sim.viz"),
    "lfd_sim.bench": ("rerun", *ABOVE_BENCH),
    "lfd_sim.report": (*NO_FITS, "lfd_sim.studies", "lfd_sim.cli", "lfd_sim.viz"),
    "lfd_sim.studies": ("rerun", "lfd_sim.cli", "lfd_sim.viz", "lfd_sim.envs"),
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
        "lfd_sim.learning.search.optimisers",
        "lfd_sim.baselines",
        "lfd_sim.results",
        "lfd_sim.task",
        "lfd_sim.sim",
        "lfd_sim.bench",
        "lfd_sim.studies",
        "lfd_sim.report",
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
    # What a result is: the layer sim, bench and the report all stand on.
    "results": (
        *NO_FITS,
        *NOT_BELOW_RESULTS,
        "movement_primitives",
        "lfd_sim.sim",
        "lfd_sim.bench",
        "lfd_sim.cli",
    ),
    "learning": (*NO_SIMULATOR, *NO_TASK, "lfd_sim.viz", "lfd_sim.envs", "lfd_sim.baselines"),
    "baselines": (*NO_SIMULATOR, *NO_TASK, "lfd_sim.viz", "lfd_sim.envs"),
    # What a task is: the learning layer's geometry and numpy; no simulator, no runner.
    "task": (
        *NO_SIMULATOR,
        "lfd_sim.viz",
        "lfd_sim.envs",
        "lfd_sim.render",
        "lfd_sim.baselines",
        "movement_primitives",
    ),
    "sim": (
        "rerun",
        "distributed",
        "lfd_sim.bench",
        "lfd_sim.cli",
        "lfd_sim.viz",
        "lfd_sim.envs",
        "lfd_sim.render",
    ),
    # Frames of the simulation: the simulator and Pillow, nothing that runs a benchmark.
    "render": ("rerun", "distributed", *ABOVE_BENCH, "lfd_sim.bench"),
    "bench": ("rerun", *ABOVE_BENCH),
    # Reading results: the results layer and nothing that runs or fits.
    "report": (
        *NO_FITS,
        "movement_primitives",
        "lfd_sim.studies",
        "lfd_sim.cli",
        "lfd_sim.viz",
        "lfd_sim.envs",
        "lfd_sim.baselines",
        "lfd_sim.bench",
    ),
    "studies": ("rerun", "lfd_sim.cli", "lfd_sim.viz", "lfd_sim.envs"),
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


# Import circles between files: every import of a file of lfd_sim, function-level and
# TYPE_CHECKING ones included, is an edge to the file that defines the name. A name
# imported from a package facade (``from lfd_sim.learning import fit_gmm``) is followed
# through the facade's lazy exports to the module that defines it, as it loads at run time.
ROOT = Path(__file__).resolve().parent.parent / "lfd_sim"


def _module_of(path: Path) -> str:
    parts = path.relative_to(ROOT.parent).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def _import_graph() -> dict[str, set[str]]:
    from lfd_sim._lazy import exports_of

    files = {_module_of(p): p for p in ROOT.rglob("*.py")}
    packages = {m for m, p in files.items() if p.name == "__init__.py"}
    exports = {m: exports_of(str(files[m])) for m in packages}

    def target(module: str, name: str | None) -> str | None:
        if name is not None and f"{module}.{name}" in files:
            return f"{module}.{name}"  # a submodule
        if name is not None and module in exports and name in exports[module]:
            return exports[module][name][0]  # through the facade
        return module if module in files else None

    graph: dict[str, set[str]] = {m: set() for m in files}
    for module, path in files.items():
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.Import):
                found = [target(a.name, None) for a in node.names]
            elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
                found = [target(node.module, a.name) for a in node.names]
            else:
                continue
            graph[module] |= {t for t in found if t is not None and t != module}
    # A facade's own lazy exports are not loads of the facade's file: they are followed
    # above, so a package's __init__ keeps no edges of its own.
    for package in packages:
        graph[package] = {t for t in graph[package] if t == "lfd_sim._lazy"}
    return graph


def _circles(graph: dict[str, set[str]]) -> list[list[str]]:
    """The strongly connected components with more than one file (Tarjan)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    found: list[list[str]] = []

    def visit(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in sorted(graph[v]):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            component = []
            while True:
                w = stack.pop()
                on_stack.discard(w)
                component.append(w)
                if w == v:
                    break
            if len(component) > 1:
                found.append(sorted(component))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return found


def test_no_import_circle_between_files():
    assert _circles(_import_graph()) == []


def test_the_circle_finder_finds_a_circle():
    graph = {"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}
    assert _circles(graph) == [["a", "b", "c"]]
    assert _circles({"a": {"b"}, "b": set()}) == []
