"""The project's exception hierarchy.

Every error lfd-sim raises on purpose derives from :class:`LfdSimError`. Errors that
mean "this value is not acceptable" also derive from :class:`ValueError`, so callers
that already catch ``ValueError`` keep working.
"""

from __future__ import annotations

import difflib
from collections.abc import Iterable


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


class ResultsFileError(InvalidInputError):
    """A results file (``episodes.jsonl``) or a baseline does not follow its schema."""


class RenderError(LfdSimError):
    """Frames cannot be rendered or a video cannot be written: no offscreen OpenGL
    platform, or the video extra is not installed (the message names what to install)."""


class SchedulerError(LfdSimError):
    """The Dask scheduler could not be reached or started."""


class SweepLockedError(LfdSimError):
    """Another process is writing to the same results directory."""


class SweepFailed(LfdSimError):
    """A sweep run with ``fail_fast`` stopped at its first cell that ended in ``error``;
    the cells finished before it are on file."""


class SweepInterrupted(LfdSimError):
    """A sweep stopped on SIGINT/SIGTERM; finished cells are on file.

    Attributes:
        out_dir: The results directory (``--resume`` continues there).
        finished: Cells written by this run before it stopped.
        remaining: Cells it did not finish.
    """

    def __init__(self, out_dir: str, finished: int, remaining: int) -> None:
        super().__init__(
            f"interrupted: {finished} cells finished and on file in {out_dir}, {remaining} not "
            "run; run the same command with --resume to finish the sweep"
        )
        self.out_dir, self.finished, self.remaining = out_dir, finished, remaining


class CaseWarning(UserWarning):
    """A case file is valid but probably not what its author meant (e.g. the last
    via-point far from the box)."""


class SimulationError(LfdSimError):
    """The simulation could not continue (diverged, IK unreachable); carries a reason."""

    def __init__(self, reason: str, message: str) -> None:
        super().__init__(f"{reason}: {message}")
        self.reason = reason


def did_you_mean(name: object, known: Iterable[str]) -> str:
    """``"did you mean 'x' or 'y'? "`` for the registered names closest to ``name``, or ``""``.

    The one wording of every registry's unknown-name error (cases, methods, optimisers,
    criteria), which then lists the valid names.
    """
    close = difflib.get_close_matches(str(name), list(known), n=3)
    return f"did you mean {' or '.join(repr(c) for c in close)}? " if close else ""
