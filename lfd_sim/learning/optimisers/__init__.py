"""Optimisers over the index space, one interface (:class:`Optimiser`)."""

from __future__ import annotations

from lfd_sim.errors import InvalidInputError
from lfd_sim.learning.optimisers.annealing import SimulatedAnnealing, sa_with_mutation
from lfd_sim.learning.optimisers.base import Optimiser, SearchResult, TraceStep
from lfd_sim.learning.optimisers.polish import SARLPolish
from lfd_sim.learning.optimisers.sarl import SARL
from lfd_sim.learning.optimisers.simple import Exhaustive, RandomSearch

#: Names accepted by :func:`make_optimiser`.
OPTIMISERS: tuple[str, ...] = ("exhaustive", "random", "sa", "sa-mutation", "sa-rl", "sa-rl-polish")


def make_optimiser(name: str, **params: object) -> Optimiser:
    """An optimiser by name, with optional parameters for its dataclass fields.

    Raises:
        InvalidInputError: an unknown name (the message lists the valid ones).
    """
    if name == "exhaustive":
        return Exhaustive(**params)  # type: ignore[arg-type]
    if name == "random":
        return RandomSearch(**params)  # type: ignore[arg-type]
    if name == "sa":
        return SimulatedAnnealing(**params)  # type: ignore[arg-type]
    if name == "sa-mutation":
        return sa_with_mutation(**params)  # type: ignore[arg-type]
    if name == "sa-rl":
        return SARL(**params)  # type: ignore[arg-type]
    if name == "sa-rl-polish":
        return SARLPolish(**params)  # type: ignore[arg-type]
    raise InvalidInputError(
        f"unknown optimiser {name!r}; valid optimisers: {', '.join(OPTIMISERS)}"
    )


__all__ = [
    "OPTIMISERS",
    "SARL",
    "Exhaustive",
    "Optimiser",
    "RandomSearch",
    "SARLPolish",
    "SearchResult",
    "SimulatedAnnealing",
    "TraceStep",
    "make_optimiser",
    "sa_with_mutation",
]
