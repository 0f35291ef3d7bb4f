"""Sweeps over (case x seed x method) on local processes or a Dask cluster.

Cells are independent; each finished cell is appended to ``episodes.jsonl`` at once,
so killing a sweep loses at most the cells in flight, and ``resume`` skips every cell
already on file. Results do not depend on the backend: each cell's randomness comes from
its (case, seed) alone.
"""

from __future__ import annotations

import os
import sys
from collections.abc import Callable, Iterator, Sequence
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import dataclass, field
from pathlib import Path

from lfd_sim.bench.methods import Method
from lfd_sim.bench.results import (
    EpisodeResult,
    append_result,
    load_results,
    write_summaries,
)
from lfd_sim.bench.runner import run_cell
from lfd_sim.errors import InvalidInputError, LfdSimError
from lfd_sim.sim.case import CaseSpec

EPISODES = "episodes.jsonl"
#: Seconds to wait for a Dask scheduler before giving up.
SCHEDULER_TIMEOUT_S = 5


class SchedulerError(LfdSimError):
    """The Dask scheduler could not be reached or started."""


@dataclass(frozen=True)
class SweepSpec:
    """What to run: cases x seeds x methods."""

    cases: tuple[CaseSpec, ...]
    seeds: tuple[int, ...]
    methods: tuple[Method, ...]

    def cells(self) -> list[tuple[CaseSpec, int, Method]]:
        """Every cell, in a stable order (case, method, seed)."""
        return [(c, s, m) for c in self.cases for m in self.methods for s in self.seeds]


@dataclass
class SweepReport:
    """What a sweep did."""

    ran: int = 0
    skipped: int = 0
    problems: list[str] = field(default_factory=list)
    summary: dict = field(default_factory=dict)


def prepare_output(out_dir: Path, resume: bool) -> tuple[set[tuple[str, str, int]], list[str]]:
    """Create ``out_dir``; return the keys already done and the unreadable-line messages.

    Raises:
        InvalidInputError: the directory cannot be written, or it holds results and
            ``resume`` is off (nothing is overwritten).
    """
    try:
        out_dir.mkdir(parents=True, exist_ok=True)
        probe = out_dir / ".write_probe"
        probe.write_text("")
        probe.unlink()
    except OSError as exc:
        raise InvalidInputError(
            f"cannot write to output directory {out_dir}: {exc.strerror}"
        ) from None
    path = out_dir / EPISODES
    if not path.exists():
        return set(), []
    if not resume:
        raise InvalidInputError(
            f"{path} already holds results; pass --resume to continue that sweep, "
            "or choose another --out"
        )
    # A sweep killed mid-write leaves a torn last line without its newline; end it, or
    # the next result would be glued onto it and lost too.
    with open(path, "rb+") as fh:
        fh.seek(0, os.SEEK_END)
        if fh.tell() > 0:
            fh.seek(-1, os.SEEK_END)
            if fh.read(1) != b"\n":
                fh.write(b"\n")
    results, problems = load_results(path)
    return {r.key for r in results}, problems


#: Runs one cell; must be picklable to reach worker processes and Dask workers.
CellFn = Callable[[CaseSpec, int, Method], EpisodeResult]


def _local(
    cells: Sequence[tuple[CaseSpec, int, Method]], workers: int, cell_fn: CellFn
) -> Iterator[EpisodeResult]:
    if workers <= 1:
        for case, seed, method in cells:
            yield cell_fn(case, seed, method)
        return
    with ProcessPoolExecutor(max_workers=workers) as pool:
        futures = [pool.submit(cell_fn, c, s, m) for c, s, m in cells]
        for future in as_completed(futures):
            yield future.result()


def dask_client(scheduler: str, workers: int):
    """A ``distributed.Client``: to ``scheduler``, or to a new LocalCluster if it is
    ``"local"`` (``workers`` processes, one thread each).

    Raises:
        SchedulerError: the address does not answer within SCHEDULER_TIMEOUT_S seconds.
    """
    try:
        from distributed import Client, LocalCluster
    except ImportError:
        raise SchedulerError(
            "Dask is not installed: pip install 'distributed' (it is in lfd-sim's dependencies)"
        ) from None
    if scheduler == "local":
        cluster = LocalCluster(
            n_workers=max(1, workers), threads_per_worker=1, processes=True, dashboard_address=None
        )
        return Client(cluster)
    try:
        return Client(scheduler, timeout=f"{SCHEDULER_TIMEOUT_S}s")
    except (OSError, TimeoutError) as exc:
        raise SchedulerError(
            f"the Dask scheduler at {scheduler} did not answer within {SCHEDULER_TIMEOUT_S} s "
            f"({type(exc).__name__}); start it with `dask scheduler` or check the address"
        ) from None


def _dask(
    cells: Sequence[tuple[CaseSpec, int, Method]], scheduler: str, workers: int, cell_fn: CellFn
) -> Iterator[EpisodeResult]:
    from distributed import as_completed as dask_completed

    client = dask_client(scheduler, workers)
    try:
        futures = [client.submit(cell_fn, c, s, m, pure=False) for c, s, m in cells]
        for future in dask_completed(futures):
            yield future.result()
    finally:
        cluster = client.cluster if scheduler == "local" else None
        client.close()
        if cluster is not None:
            cluster.close()


def run_sweep(
    spec: SweepSpec,
    out_dir: Path,
    *,
    workers: int = 1,
    scheduler: str | None = None,
    resume: bool = False,
    progress: Callable[[int], object] | None = None,
    cell_fn: CellFn = run_cell,
) -> SweepReport:
    """Run every cell not yet on file, appending results as they finish, then summarise.

    Args:
        spec: The cells.
        out_dir: Where ``episodes.jsonl``, ``summary.json`` and ``summary.md`` go.
        workers: Local worker processes (or LocalCluster workers with ``scheduler="local"``).
        scheduler: ``None`` for local processes, ``"local"`` for a Dask LocalCluster, or a
            Dask scheduler address such as ``tcp://10.0.0.5:8786``.
        resume: Continue a sweep in ``out_dir``, skipping finished cells.
        progress: Called with the number of cells to run, returns an object with
            ``update(n)`` and ``close()`` (e.g. ``tqdm``); ``None`` for silence.
        cell_fn: Runs one cell; the default records nothing, ``lfd_sim.viz.RecordingCell``
            also writes one recording per cell.
    """
    done, problems = prepare_output(out_dir, resume)
    todo = [cell for cell in spec.cells() if (cell[0].id, cell[2].label, cell[1]) not in done]
    report = SweepReport(skipped=len(spec.cells()) - len(todo), problems=problems)
    bar = progress(len(todo)) if progress else None
    path = out_dir / EPISODES
    if scheduler is None:
        stream = _local(todo, workers, cell_fn)
    else:
        stream = _dask(todo, scheduler, workers, cell_fn)
    try:
        for result in stream:
            append_result(path, result)
            report.ran += 1
            if bar is not None:
                bar.update(1)
    finally:
        if bar is not None:
            bar.close()
    results, more = load_results(path)
    report.problems += [p for p in more if p not in report.problems]
    wanted = {(c.id, m.label, s) for c, s, m in spec.cells()}
    report.summary = write_summaries(out_dir, [r for r in results if r.key in wanted])
    return report


def progress_bar(total: int):
    """A tqdm bar on stderr (silent when stderr is not a terminal)."""
    from tqdm import tqdm

    return tqdm(total=total, unit="cell", file=sys.stderr, disable=None)
