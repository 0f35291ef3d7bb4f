"""Plug-in learners: anyone's path learner, run through the same runner, predicates,
results, recordings and gate as the paper's method.

A learner is a class (instantiated without arguments) or an object with

    fit(demos: DemonstrationSet, context: LearnerContext) -> path, shape (N >= 2, 3), in [m]

called once per cell, at the grasp: ``context.start`` is where the gripper really holds
the object (on a moving belt it has travelled), so the path must start there and end
above the box. Name it in ``--methods`` as ``module:attr`` (the current directory is
importable, e.g. ``examples.gmr_fixed_k:Learner``), or register it under the entry-point
group ``lfd_sim.learners`` of an installed package and use its name::

    [project.entry-points."lfd_sim.learners"]
    my-learner = "my_package.learners:MyLearner"

On Dask workers the module must be importable there too.
"""

from __future__ import annotations

import importlib
import os
import re
import sys
from dataclasses import dataclass, field
from importlib import metadata
from typing import Any, Protocol

import numpy as np

from lfd_sim.errors import InvalidInputError
from lfd_sim.learning import DemonstrationSet
from lfd_sim.learning.path.geometry import Obstacle

ENTRY_POINT_GROUP = "lfd_sim.learners"
#: A plug-in or criterion path, ``module:attr``.
PLUGIN_PATH = re.compile(r"^[A-Za-z_][\w.]*:[A-Za-z_]\w*$")


@dataclass(frozen=True, eq=False)
class LearnerContext:
    """What a learner knows of the task besides the demonstrations.

    Attributes:
        start: The grasp point, (3,), in [m]: the path's first point.
        goal: The demonstrations' mean end point, (3,), in [m].
        obstacles: The case's obstacles as primitives with signed distances, in [m].
        seed: A seed for the learner's own randomness (from the cell's seeds).
        case_id: The case.
    """

    start: np.ndarray
    goal: np.ndarray
    obstacles: tuple[Obstacle, ...] = field(default=())
    seed: int = 0
    case_id: str = ""


class Learner(Protocol):
    """The plug-in interface."""

    def fit(self, demos: DemonstrationSet, context: LearnerContext) -> np.ndarray:
        """The carry path, shape (N >= 2, 3), in [m], from ``context.start``."""
        ...


def _import(path: str) -> Any:
    module_name, _, attr = path.partition(":")
    if os.getcwd() not in sys.path:  # as `python -m` would: user modules beside the run
        sys.path.insert(0, os.getcwd())
    try:
        module = importlib.import_module(module_name)
    except ImportError as exc:
        raise InvalidInputError(
            f"{path!r} is no method of lfd-sim (`lfd-sim methods` lists them) and its module "
            f"{module_name!r} cannot be imported as a plug-in learner ({exc})"
        ) from None
    try:
        return getattr(module, attr)
    except AttributeError:
        raise InvalidInputError(f"module {module_name!r} has no attribute {attr!r}") from None


def entry_point(name: str) -> str | None:
    for ep in metadata.entry_points(group=ENTRY_POINT_GROUP):
        if ep.name == name:
            return ep.value
    return None


def resolve(path: str) -> Learner:
    """The learner object a plug-in path names (a class is instantiated).

    Raises:
        InvalidInputError: not importable, or without a callable ``fit``.
    """
    target = _import(path)
    learner = target() if isinstance(target, type) else target
    if not callable(getattr(learner, "fit", None)):
        raise InvalidInputError(
            f"{path} is not a learner: it needs fit(demos, context) -> path (N, 3) [m]"
        )
    return learner


def checked_path(path: Any, label: str) -> np.ndarray:
    """A learner's output as a float array (N >= 2, 3) of finite points.

    Raises:
        InvalidInputError: anything else (the cell records it as reason ``error``).
    """
    try:
        array = np.asarray(path, dtype=np.float64)
    except (TypeError, ValueError):
        raise InvalidInputError(
            f"learner {label} returned {type(path).__name__}, not an array"
        ) from None
    if array.ndim != 2 or array.shape[0] < 2 or array.shape[1] != 3 or not np.isfinite(array).all():
        raise InvalidInputError(
            f"learner {label} must return finite points of shape (N >= 2, 3) in m, "
            f"got shape {array.shape}"
        )
    return array
