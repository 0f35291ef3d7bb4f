"""SA-RL with a polish: the paper's search, then a last look around the best index found.

SA-RL's local search moves on a (sigma_noise, K) board around its best index and leaves
mu_noise to SA, so a minimum that differs from the best index found only in mu_noise (or
lies just beyond the board in K) is often missed. The polish reserves part of the
budget: SA-RL runs until the rest is spent, then the polish looks at K within
``k_radius`` of the incumbent and at the whole mu_noise x sigma_noise plane at the best
K (25 indices on the shipped grids), nearest first, and repeats from any improvement
until none. If budget is left, another round (SA-RL from a random start, then the
polish) spends it. Indices already charged cost nothing again.

Version 2: the polish scans the whole noise plane at the best K; version
1 scanned the mu and sigma axes separately through the incumbent and missed diagonal
near-ties (case 1, seed 0: 90 -> 99 hits in 100 runs at 15 % of the table).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from lfd_sim.errors import BudgetExhausted
from lfd_sim.learning.search.evaluator import Objective
from lfd_sim.learning.search.optimisers.base import _Recorder
from lfd_sim.learning.search.optimisers.sarl import SARL


@dataclass
class SARLPolish(SARL):
    """SA-RL, then a K window and the whole noise plane around the best index.

    Attributes:
        polish_share: Share of the objective's budget kept for the polish.
        k_radius: Half width of the K window the polish scans.
    """

    # Version 1, on 8 IBE tables (4 cases x 2 seeds, 100 runs each): shares 0.05-0.15
    # and radii 1-2 gave the same hit rates within 2 points. Version 2 on case 1, seed 0:
    # shares 0.15 / 0.30 / 0.45 gave 99 / 98 / 99 hits.
    polish_share: float = 0.15
    k_radius: int = 2
    name: str = "sa-rl-polish"
    version: ClassVar[int] = 2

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
        n_mu, n_sigma, n_k = space.shape
        while True:
            start = rec.best_index
            assert start is not None
            # K first, within k_radius of the incumbent (K shapes the fit most) ...
            centre = start[2]
            window = [p for p in range(n_k) if 0 < abs(p - centre) <= self.k_radius]
            for pos in sorted(window, key=lambda p: (abs(p - centre), p)):
                rec.look((start[0], start[1], pos), "polish")
            # ... then the whole noise plane at the best K, nearest (L1) first. Scans along
            # the mu and sigma axes alone missed diagonal near-ties: IBE's minimum and
            # runner-up often share K and differ in both mu_noise and sigma_noise.
            best = rec.best_index
            assert best is not None
            plane = [(i, j) for i in range(n_mu) for j in range(n_sigma)]
            for i, j in sorted(
                plane, key=lambda ij: (abs(ij[0] - best[0]) + abs(ij[1] - best[1]), ij)
            ):
                if (i, j) != (best[0], best[1]):
                    rec.look((i, j, best[2]), "polish")
            if rec.best_index == start:
                return
