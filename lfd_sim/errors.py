"""The project's exception hierarchy.

Every error lfd-sim raises on purpose derives from :class:`LfdSimError`. Errors that
mean "this value is not acceptable" also derive from :class:`ValueError`, so callers
that already catch ``ValueError`` keep working.
"""

from __future__ import annotations


class LfdSimError(Exception):
    """Base class of every error raised on purpose by lfd-sim."""


class InvalidInputError(LfdSimError, ValueError):
    """A value, shape or setting is outside what the function accepts."""


class DemonstrationError(InvalidInputError):
    """Demonstrations are malformed: wrong shape, non-finite, too few, too short."""


class SearchSpaceError(InvalidInputError):
    """A search space (mu_noise x sigma_noise x K) is empty or holds invalid values."""


class BudgetExhausted(LfdSimError):
    """An optimiser asked for a new evaluation beyond its budget of distinct indices.

    Optimisers catch it and return the best index seen so far; it never escapes them.
    """


class CaseFileError(InvalidInputError):
    """A case file is missing, malformed or names something that does not exist."""


class SceneError(InvalidInputError):
    """A scene cannot be built: unknown name, bad edit, MJCF that does not compile."""


class SimulationError(LfdSimError):
    """The simulation could not continue (diverged, IK unreachable); carries a reason."""

    def __init__(self, reason: str, message: str) -> None:
        super().__init__(f"{reason}: {message}")
        self.reason = reason
