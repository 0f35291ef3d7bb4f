"""Baselines: exhaustive enumeration and random search."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from lfd_sim.learning.search.evaluator import Objective
from lfd_sim.learning.search.optimisers.base import Optimiser, _Recorder


@dataclass
class Exhaustive(Optimiser):
    """Evaluates every index; the ground truth. Ties go to the first in flat order."""

    name: str = "exhaustive"

    def _search(
        self, objective: Objective, rec: _Recorder, rng: np.random.Generator, notes: list[str]
    ) -> None:
        for idx in objective.space.indices():
            rec.look(idx, "exhaustive")


@dataclass
class RandomSearch(Optimiser):
    """Distinct indices drawn uniformly until the objective's budget is spent.

    Attributes:
        n_samples: Indices to draw when the objective has no budget.
    """

    n_samples: int = 60
    name: str = "random"

    def _search(
        self, objective: Objective, rec: _Recorder, rng: np.random.Generator, notes: list[str]
    ) -> None:
        space = objective.space
        n = space.size if objective.max_evaluations is not None else min(self.n_samples, space.size)
        for flat in rng.permutation(space.size)[:n]:
            rec.look(space.unflat(int(flat)), "random")
