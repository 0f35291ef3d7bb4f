"""SA-RL with a pattern-search polish: the paper's search, then a last look along each
axis of the grid through the best index found.

SA-RL's local search moves on a (sigma_noise, K) board around its best index and leaves
mu_noise to SA, so a minimum that differs from the best index found only in mu_noise (or
lies just beyond the board in K) is often missed. The polish reserves part of the
budget: SA-RL runs until the rest is spent, then each axis is scanned through the
incumbent (every mu_noise and sigma_noise value, K within ``k_radius``), nearest values
first, and the scans repeat from any improvement until none. If budget is left, another
round (SA-RL from a random start, then the polish) spends it. Indices already charged
cost nothing again.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from lfd_sim.errors import BudgetExhausted
from lfd_sim.learning.evaluator import Objective
from lfd_sim.learning.optimisers.base import _Recorder
from lfd_sim.learning.optimisers.sarl import SARL


@dataclass
class SARLPolish(SARL):
    """SA-RL, then coordinate scans through the best index.

    Attributes:
        polish_share: Share of the objective's budget kept for the polish.
        k_radius: Half width of the K window the polish scans.
    """

    # Measured on 8 IBE tables (4 cases x 2 seeds, 100 runs each): shares 0.05-0.15 and
    # radii 1-2 gave the same hit rates within 2 points.
    polish_share: float = 0.15
    k_radius: int = 2
    name: str = "sa-rl-polish"

    def _search(
        self, objective: Objective, rec: _Recorder, rng: np.random.Generator, notes: list[str]
    ) -> None:
        limit = objective.max_evaluations
        if limit is None:
            super()._search(objective, rec, rng, notes)
            self._polish(objective, rec)
            return
        # Rounds of SA-RL then polish, until the budget is spent: a polish that converges
        # early leaves budget that a fresh SA-RL round (from a random start) can use.
        while objective.n_evaluations < limit:
            before = objective.n_evaluations
            remaining = limit - before
            soft = before + max(1, int(round(remaining * (1 - self.polish_share))))
            objective.max_evaluations = soft  # SA-RL stops here; restored below
            try:
                super()._search(objective, rec, rng, notes)
            except BudgetExhausted:
                pass
            finally:
                objective.max_evaluations = limit
            self._polish(objective, rec)
            if objective.n_evaluations == before:
                return  # nothing new to look at

    def _polish(self, objective: Objective, rec: _Recorder) -> None:
        space = objective.space
        while True:
            start = rec.best_index
            assert start is not None
            for axis, n in enumerate(space.shape):
                centre = rec.best_index[axis]
                radius = self.k_radius if axis == 2 else n
                positions = [p for p in range(n) if 0 < abs(p - centre) <= radius]
                for pos in sorted(positions, key=lambda p: (abs(p - centre), p)):
                    index = list(rec.best_index)
                    index[axis] = pos
                    rec.look((index[0], index[1], index[2]), "polish")
            if rec.best_index == start:
                return
