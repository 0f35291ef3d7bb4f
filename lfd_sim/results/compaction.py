"""Compacting a results directory's ``episodes.jsonl`` (``lfd-sim compact``).

A resumed sweep appends: a cell re-run by newer code, or after a torn line, adds a line
and leaves the old one, which :func:`~lfd_sim.results.episodes.load_results` reads past
(a later line for the same cell replaces an earlier one). After a regeneration the file
can hold several superseded lines per cell. Compacting rewrites it with what it means:

- the last readable line of each cell, in the order the cells first appear;
- without the unreadable lines (a torn last line of an interrupted sweep);
- with ``drop_stale``, without the cells whose package versions are not the installed
  ones (a resumed sweep would re-run them anyway; they stand for no code on this machine).

The lines kept are the file's own bytes, not re-serialised, so the results read back equal
(bit for bit) to those :func:`~lfd_sim.results.episodes.load_results` read before. The
rewrite is atomic. The platform file (``platform.json``) is left as it is: a cell does not
record which platform made it, so no line says which entry it needs.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

from lfd_sim.errors import ResultsFileError
from lfd_sim.results.episodes import EPISODES_FILE, EpisodeResult, write_atomic
from lfd_sim.versions import versions


@dataclass(frozen=True)
class Compaction:
    """What compacting one file did.

    Attributes:
        path: The file.
        cells: Lines kept (one per cell).
        superseded: Lines dropped because a later line holds the same cell.
        unreadable: Lines dropped because they could not be read.
        stale: Cells dropped because their package versions are not the installed ones
            (only with ``drop_stale``).
    """

    path: Path
    cells: int
    superseded: int
    unreadable: int
    stale: int

    @property
    def dropped(self) -> int:
        """Lines dropped in all."""
        return self.superseded + self.unreadable + self.stale


def compact(path: Path, drop_stale: bool = False, dry_run: bool = False) -> Compaction:
    """Rewrite the results file ``path`` (or ``path/episodes.jsonl`` for a directory)
    with one line per cell (see the module docstring); ``dry_run`` only counts.

    Raises:
        ResultsFileError: the file cannot be read or written.
    """
    path = Path(path)
    if path.is_dir():
        path = path / EPISODES_FILE
    try:
        lines = path.read_bytes().splitlines(keepends=True)
    except OSError as exc:
        raise ResultsFileError(f"cannot read results {path}: {exc.strerror}") from None
    last: dict[tuple[str, str, int], tuple[int, bytes, EpisodeResult]] = {}
    order: dict[tuple[str, str, int], int] = {}
    readable = unreadable = 0
    for number, line in enumerate(lines):
        if not line.strip():
            continue
        try:
            result = EpisodeResult.from_dict(json.loads(line))
        except (ValueError, TypeError, RecursionError):
            unreadable += 1
            continue
        readable += 1
        order.setdefault(result.key, number)
        last[result.key] = (number, line if line.endswith(b"\n") else line + b"\n", result)
    installed = versions()
    kept = [
        (order[key], line)
        for key, (_, line, result) in last.items()
        if not (drop_stale and result.versions != installed)
    ]
    stale = len(last) - len(kept)
    outcome = Compaction(path, len(kept), readable - len(last), unreadable, stale)
    if not dry_run and outcome.dropped:
        try:
            write_atomic(path, b"".join(line for _, line in sorted(kept)))
        except OSError as exc:
            raise ResultsFileError(f"cannot write results {path}: {exc.strerror}") from None
    return outcome
