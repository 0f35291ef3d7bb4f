"""Optimisers over the index space, one interface (:class:`Optimiser`)."""

from __future__ import annotations

from collections.abc import Callable

from lfd_sim.errors import InvalidInputError, did_you_mean
from lfd_sim.learning.search.optimisers.annealing import SimulatedAnnealing, sa_with_mutation
from lfd_sim.learning.search.optimisers.base import Optimiser, SearchResult, TraceStep
from lfd_sim.learning.search.optimisers.polish import SARLPolish
from lfd_sim.learning.search.optimisers.sarl import SARL
from lfd_sim.learning.search.optimisers.simple import Exhaustive, RandomSearch

#: The optimisers by name: each a factory taking the dataclass fields as keywords.
_REGISTRY: dict[str, Callable[..., Optimiser]] = {
    "exhaustive": Exhaustive,
    "random": RandomSearch,
    "sa": SimulatedAnnealing,
    "sa-mutation": sa_with_mutation,
    "sa-rl": SARL,
    "sa-rl-polish": SARLPolish,
}

#: Names accepted by :func:`make_optimiser`.
OPTIMISERS: tuple[str, ...] = tuple(_REGISTRY)


def make_optimiser(name: str, **params: object) -> Optimiser:
    """An optimiser by name, with optional parameters for its dataclass fields.

    Raises:
        InvalidInputError: an unknown name ("did you mean" and the valid names).
    """
    factory = _REGISTRY.get(name)
    if factory is None:
        raise InvalidInputError(
            f"unknown optimiser {name!r}; {did_you_mean(name, OPTIMISERS)}"
            f"valid optimisers: {', '.join(OPTIMISERS)}"
        )
    return factory(**params)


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
