"""The optimiser interface: minimise an :class:`~lfd_sim.learning.search.evaluator.Objective`."""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass, field
from functools import cached_property
from typing import ClassVar

import numpy as np

from lfd_sim.errors import BudgetExhausted
from lfd_sim.learning.checks import as_rng
from lfd_sim.learning.search.evaluator import Objective
from lfd_sim.learning.search.space import Index


@dataclass(frozen=True)
class TraceStep:
    """One step of a search.

    Attributes:
        step: Position in the trace (0, 1, ...).
        index: The index looked at.
        value: Its criterion value.
        phase: ``"sample"``, ``"sa"``, ``"mutation"``, ``"rl"``, ``"random"`` or ``"exhaustive"``.
        temperature: SA temperature in units of the criterion (0 outside SA).
        accepted: Whether the search moved there.
        best_value: Best value seen up to and including this step.
    """

    step: int
    index: Index
    value: float
    phase: str
    temperature: float
    accepted: bool
    best_value: float

    def to_dict(self) -> dict[str, object]:
        """JSON-friendly form."""
        return {
            "step": self.step,
            "index": list(self.index),
            "value": self.value,
            "phase": self.phase,
            "temperature": self.temperature,
            "accepted": self.accepted,
            "best_value": self.best_value,
        }


@dataclass(frozen=True)
class SearchResult:
    """What an optimiser returns.

    Attributes:
        optimiser: Its name.
        best_index: The best index found.
        best_value: Its criterion value.
        n_evaluations: Distinct indices charged (the objective's sample included).
        steps: Every step of the search as a plain tuple, the fields of
            :class:`TraceStep` after ``step``; :attr:`trace` reads them.
        budget_exhausted: Whether the search stopped on its budget.
        notes: Remarks the search wants on record (e.g. a reward shift).
    """

    optimiser: str
    best_index: Index
    best_value: float
    n_evaluations: int
    steps: tuple[tuple[Index, float, str, float, bool, float], ...] = field(repr=False)
    budget_exhausted: bool = False
    notes: tuple[str, ...] = ()

    @cached_property
    def trace(self) -> tuple[TraceStep, ...]:
        """Every step of the search, in order. Built on first reading: a search takes
        thousands of steps (most over indices already charged), and sweeps read none."""
        return tuple(TraceStep(i, *step) for i, step in enumerate(self.steps))

    def to_dict(self) -> dict[str, object]:
        """JSON-friendly form."""
        return {
            "optimiser": self.optimiser,
            "best_index": list(self.best_index),
            "best_value": self.best_value,
            "n_evaluations": self.n_evaluations,
            "budget_exhausted": self.budget_exhausted,
            "notes": list(self.notes),
            "trace": [s.to_dict() for s in self.trace],
        }


class _Recorder:
    """Evaluates through the objective, keeps the best and the trace."""

    def __init__(self, objective: Objective) -> None:
        self.objective = objective
        # The steps as plain tuples (index, value, phase, temperature, accepted,
        # best_value): SearchResult.steps.
        self.steps: list[tuple[Index, float, str, float, bool, float]] = []
        self.best_index: Index | None = None
        self.best_value = float("inf")
        # The objective's reference sample already holds a best guess.
        for idx in objective.reference:
            self._offer(idx, objective(idx))

    def _offer(self, index: Index, value: float) -> None:
        if self.best_index is None or value < self.best_value:
            self.best_index, self.best_value = index, value

    def look(
        self, index: Index, phase: str, temperature: float = 0.0, accepted: bool = True
    ) -> float:
        value = self.objective(index)  # may raise BudgetExhausted
        self._offer(index, value)
        self.steps.append((index, value, phase, temperature, accepted, self.best_value))
        return value

    def mark_rejected(self) -> None:
        index, value, phase, temperature, _, best = self.steps[-1]
        self.steps[-1] = (index, value, phase, temperature, False, best)


class Optimiser(ABC):
    """Minimises an objective over its index space.

    Subclasses implement :meth:`_search`; :meth:`minimise` handles the seed, the
    budget and the result.
    """

    name: str = "optimiser"
    #: Bumped when a change of the algorithm changes its results for the same seed.
    version: ClassVar[int] = 1

    def minimise(self, objective: Objective, rng: int | np.random.Generator) -> SearchResult:
        """Search for the index of least criterion value.

        Args:
            objective: What to minimise; it counts distinct evaluations and holds the budget.
            rng: Seed or generator for the search's own draws.

        Returns:
            The best index seen, its value, the distinct evaluations and the trace.
        """
        gen = as_rng(rng)
        rec = _Recorder(objective)
        exhausted = False
        notes: list[str] = []
        try:
            self._search(objective, rec, gen, notes)
        except BudgetExhausted:
            exhausted = True
        if rec.best_index is None:  # the budget allowed nothing at all
            rec.look(objective.space.unflat(int(gen.integers(objective.space.size))), "random")
        assert rec.best_index is not None
        return SearchResult(
            self.name,
            rec.best_index,
            rec.best_value,
            objective.n_evaluations,
            tuple(rec.steps),
            exhausted,
            tuple(notes),
        )

    @abstractmethod
    def _search(
        self, objective: Objective, rec: _Recorder, rng: np.random.Generator, notes: list[str]
    ) -> None:
        """Look at indices through ``rec.look``; may stop by BudgetExhausted."""
