"""Simulated annealing over the index grid, optionally with a mutation operator.

Temperatures are in units of the criterion's spread over the objective's reference
sample (``Objective.scale``), so ``t_start``/``t_end`` do not depend on the case's
scale. Cooling follows the paper's Table 2: T = T_start / (1 + iteration).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from lfd_sim.errors import InvalidInputError
from lfd_sim.learning.search.evaluator import Objective
from lfd_sim.learning.search.optimisers.base import Optimiser, _Recorder
from lfd_sim.learning.search.space import Index, SearchSpace


def random_neighbour(space: SearchSpace, index: Index, rng: np.random.Generator) -> Index:
    """A random neighbour: one axis moved by 1..r steps, r = max(1, n_axis // 5).

    The step reflects at the grid's border so that border indices have as many
    neighbours as inner ones.
    """
    axes = space.varying_axes
    if not axes:
        return index
    axis = axes[int(rng.integers(len(axes)))]
    n = space.shape[axis]
    radius = max(1, n // 5)
    step = int(rng.integers(1, radius + 1)) * (1 if rng.random() < 0.5 else -1)
    pos = index[axis] + step
    if pos < 0 or pos >= n:
        pos = index[axis] - step
    pos = min(max(pos, 0), n - 1)
    out = list(index)
    out[axis] = pos
    return (out[0], out[1], out[2])


def metropolis_accept(
    new: float, current: float, temperature: float, rng: np.random.Generator
) -> bool:
    """Accept a move with probability min(1, exp(-(new - current) / T)).

    Infinite values (constraint violations) are never preferred to finite ones; a move
    between two infeasible indices is accepted (a random walk out of the infeasible set).
    """
    if new < current or (not math.isfinite(new) and not math.isfinite(current)):
        return True
    if not math.isfinite(new):
        return False
    return bool(rng.random() < math.exp(-(new - current) / max(temperature, 1e-300)))


@dataclass
class SimulatedAnnealing(Optimiser):
    """SA (Table 2's <<SA process>>), optionally with random-restart mutation.

    Attributes:
        t_start: Start temperature, in units of the criterion's spread.
        t_end: The search stops when T falls below it.
        steps_per_temperature: n, moves tried at each temperature.
        mutation_rate: Probability that a move is a uniform jump anywhere in the grid
            instead of a neighbour (0 is plain SA; > 0 is "SA with mutation", Table 3).
    """

    t_start: float = 1.0
    t_end: float = 0.002
    steps_per_temperature: int = 3
    mutation_rate: float = 0.0
    name: str = "sa"

    def __post_init__(self) -> None:
        if not (self.t_start > self.t_end > 0):
            raise InvalidInputError(
                f"need t_start > t_end > 0, got t_start={self.t_start}, t_end={self.t_end}"
            )
        if self.steps_per_temperature < 1:
            raise InvalidInputError(
                f"steps_per_temperature must be >= 1, got {self.steps_per_temperature}"
            )
        if not 0.0 <= self.mutation_rate <= 1.0:
            raise InvalidInputError(f"mutation_rate must be in [0, 1], got {self.mutation_rate}")

    def _search(
        self, objective: Objective, rec: _Recorder, rng: np.random.Generator, notes: list[str]
    ) -> None:
        space = objective.space
        agent = space.unflat(int(rng.integers(space.size)))
        agent_value = rec.look(agent, "sa", self.t_start * objective.scale)
        iteration = 0
        while (temp := self.t_start / (1 + iteration)) >= self.t_end:
            t_abs = temp * objective.scale
            for _ in range(self.steps_per_temperature):
                if self.mutation_rate > 0 and rng.random() < self.mutation_rate:
                    candidate, phase = space.unflat(int(rng.integers(space.size))), "mutation"
                else:
                    candidate, phase = random_neighbour(space, agent, rng), "sa"
                value = rec.look(candidate, phase, t_abs)
                if metropolis_accept(value, agent_value, t_abs, rng):
                    agent, agent_value = candidate, value
                else:
                    rec.mark_rejected()
            agent, agent_value = self._after_temperature(
                objective, rec, rng, notes, agent, agent_value, t_abs
            )
            iteration += 1

    def _after_temperature(
        self,
        objective: Objective,
        rec: _Recorder,
        rng: np.random.Generator,
        notes: list[str],
        agent: Index,
        agent_value: float,
        t_abs: float,
    ) -> tuple[Index, float]:
        """Hook run after each temperature's moves; plain SA does nothing."""
        return agent, agent_value


def sa_with_mutation(**kwargs: float) -> SimulatedAnnealing:
    """The paper's "SA enhanced with a mutation operation" (Table 3)."""
    kwargs.setdefault("mutation_rate", 0.2)
    return SimulatedAnnealing(name="sa-mutation", **kwargs)  # type: ignore[arg-type]
