"""What a task is: case files and their checks, difficulty axes, procedural families.

A case (:class:`CaseSpec`, :mod:`lfd_sim.task.spec`) is data: the scene's parts, the
demonstrator, the test condition and the search ranges, parsed and checked from a TOML
file (:mod:`lfd_sim.task.case`; the shipped files are the ``lfd_sim.cases`` package's
data), transformed along difficulty axes (``CASE@axis=value``, :mod:`lfd_sim.task.axes`)
or drawn by a family (:mod:`lfd_sim.task.families`). Imports :mod:`lfd_sim.learning`'s
geometry and numpy, never the simulator: what needs the physics to decide (whether the
demonstrator can record a draw, whether a reference path succeeds) is checked by the
simulator and the studies that use this layer.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from lfd_sim._lazy import attach

if TYPE_CHECKING:
    from lfd_sim.task.axes import AXES, derive, load_case, parse_axes
    from lfd_sim.task.case import load_case_file, parse_case, shipped_cases
    from lfd_sim.task.families import FAMILIES, family, generated_layouts
    from lfd_sim.task.obstacles import obstacle_primitives
    from lfd_sim.task.spec import CaseSpec, demonstration_hash

__getattr__, __dir__ = attach(__name__, __file__)

__all__ = [
    "AXES",
    "FAMILIES",
    "CaseSpec",
    "demonstration_hash",
    "derive",
    "family",
    "generated_layouts",
    "load_case",
    "load_case_file",
    "obstacle_primitives",
    "parse_axes",
    "parse_case",
    "shipped_cases",
]
