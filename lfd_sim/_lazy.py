"""Lazy package exports: a package writes its public imports once, and pays on first use.

A package ``__init__`` lists its re-exports as ordinary ``from ... import ...`` lines
under ``if TYPE_CHECKING:`` (so type checkers and readers see them) and calls
:func:`attach`, which reads those lines from the package's own source and returns a
module ``__getattr__`` that imports each name when it is first asked for (PEP 562).
``lfd-sim cases`` or ``--help`` then never import scikit-learn, MuJoCo or dm_control.
The idea is scientific-python's ``lazy_loader.attach_stub``, without the dependency.
"""

from __future__ import annotations

import ast
import importlib
import sys
from collections.abc import Callable
from pathlib import Path
from typing import Any


def _is_type_checking(test: ast.expr) -> bool:
    return (isinstance(test, ast.Name) and test.id == "TYPE_CHECKING") or (
        isinstance(test, ast.Attribute) and test.attr == "TYPE_CHECKING"
    )


def exports_of(init_file: str) -> dict[str, tuple[str, str]]:
    """``{exported name: (module, attribute)}`` from the TYPE_CHECKING imports of a file."""
    tree = ast.parse(Path(init_file).read_text(encoding="utf-8"))
    out: dict[str, tuple[str, str]] = {}
    for node in tree.body:
        if isinstance(node, ast.If) and _is_type_checking(node.test):
            for stmt in node.body:
                if isinstance(stmt, ast.ImportFrom) and stmt.module and stmt.level == 0:
                    for alias in stmt.names:
                        out[alias.asname or alias.name] = (stmt.module, alias.name)
    return out


def attach(package: str, init_file: str) -> tuple[Callable[[str], Any], Callable[[], list]]:
    """Module ``__getattr__`` and ``__dir__`` for ``package`` whose source is ``init_file``."""
    exports = exports_of(init_file)
    # A name that is also a submodule's (``learning.gmr``, the function in ``gmr.py``)
    # cannot be lazy: importing the submodule binds the module to that name on the
    # package, and __getattr__ is never asked. Those few load now.
    for name, (module, attr) in exports.items():
        if module == f"{package}.{name}":
            setattr(sys.modules[package], name, getattr(importlib.import_module(module), attr))

    def __getattr__(name: str) -> Any:
        try:
            module, attr = exports[name]
        except KeyError:
            raise AttributeError(f"module {package!r} has no attribute {name!r}") from None
        value = getattr(importlib.import_module(module), attr)
        setattr(sys.modules[package], name, value)  # later look-ups skip __getattr__
        return value

    def __dir__() -> list[str]:
        return sorted({*exports, *vars(sys.modules[package])})

    return __getattr__, __dir__
