"""Sweeps over (case x seed x method) on local processes or a Dask cluster.

A task is one *sibling group*: the (case, seed) groups of one seed whose cases share their
demonstrations (a case and its ``offset`` and ``takt`` levels,
:func:`~lfd_sim.task.case.demonstration_hash`), each with the methods it still needs, run
by :func:`lfd_sim.bench.runner.run_siblings` so that demonstrations and fits are computed
once per sibling group and the pick once per case. Each finished task's cells are
appended to ``episodes.jsonl`` at once, so killing a sweep loses at most the tasks in
flight, and ``resume`` skips every cell already on file (a group then runs only its
missing methods), unless that cell was made by other package versions or from another
content of its case file: then it runs again (:func:`is_current`). Results do not
depend on the backend or the grouping: each cell's randomness comes from its (case,
seed) alone.

One writer per results directory: a sweep holds an advisory lock (``flock``) on
``DIR/.lock`` while it runs, released by the kernel even if the process is killed.
SIGINT and SIGTERM stop a sweep at once: no new group starts, the groups in flight are
abandoned (their workers terminated), what finished is on file, and
:class:`~lfd_sim.errors.SweepInterrupted` says how to resume.
"""

from __future__ import annotations

import contextlib
import logging
import os
import signal
import sys
import threading
import time
import warnings
from collections.abc import Callable, Generator, Iterator, Sequence
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, TextIO, TypeVar

from lfd_sim.bench.cache import Cache
from lfd_sim.bench.methods import Method
from lfd_sim.bench.runner import run_siblings
from lfd_sim.errors import (
    InvalidInputError,
    SchedulerError,
    SweepFailed,
    SweepInterrupted,
    SweepLockedError,
)
from lfd_sim.numerics import describe, fingerprint, same_numerics
from lfd_sim.results.episodes import (
    EPISODES_FILE,
    EpisodeResult,
    add_sweep_time,
    append_result,
    load_results,
    record_platforms,
)
from lfd_sim.results.summary import write_summaries
from lfd_sim.task.spec import CaseSpec, demonstration_hash
from lfd_sim.versions import versions

try:  # POSIX; elsewhere sweeps run without the lock
    import fcntl
except ImportError:  # pragma: no cover
    fcntl = None  # type: ignore[assignment]

EPISODES = EPISODES_FILE
LOCK = ".lock"
#: Seconds to wait for a Dask scheduler before giving up.
SCHEDULER_TIMEOUT_S = 5


@dataclass(frozen=True)
class SweepSpec:
    """What to run: cases x seeds x methods."""

    cases: tuple[CaseSpec, ...]
    seeds: tuple[int, ...]
    methods: tuple[Method, ...]
    #: How carries are timed (``lfd_sim.sim.episode.TIMINGS``); one per results directory.
    timing: str = "topp"

    def cells(self) -> list[tuple[CaseSpec, int, Method]]:
        """Every cell, in a stable order (case, method, seed); a method with ``max_seeds``
        only on the seeds below it."""
        return [
            (c, s, m)
            for c in self.cases
            for m in self.methods
            for s in self.seeds
            if m.max_seeds is None or s < m.max_seeds
        ]


Group = tuple[CaseSpec, int, tuple[Method, ...]]
#: Groups of one seed whose cases share their demonstrations, run as one unit of work.
Task = tuple[Group, ...]


def group_cells(cells: Sequence[tuple[CaseSpec, int, Method]]) -> list[Group]:
    """Cells gathered by (case, seed), in order of first appearance; methods in order."""
    groups: dict[tuple[int, int], list] = {}
    for case, seed, method in cells:
        groups.setdefault((id(case), seed), [case, seed, []])[2].append(method)
    return [(case, seed, tuple(methods)) for case, seed, methods in groups.values()]


def sibling_tasks(groups: Sequence[Group]) -> list[Task]:
    """The groups gathered by (demonstration hash, seed), in order of first appearance:
    the groups of a task record one set of demonstrations and fit it once."""
    tasks: dict[tuple[str, int], list[Group]] = {}
    for group in groups:
        case, seed, _ = group
        tasks.setdefault((demonstration_hash(case), seed), []).append(group)
    return [tuple(task) for task in tasks.values()]


@dataclass
class SweepReport:
    """What a sweep did.

    Attributes:
        ran: Cells run by this call.
        skipped: Cells already on file (resume).
        stale: Cells on file that were run again: made by other package versions or
            from another content of their case file (:func:`is_current`).
        problems: One line per skipped result line or other problem.
        summary: The summary of every cell of the sweep on file.
        errors: Cells of this call that ended in ``error`` (a learner or the runner
            raised), with ``first_error`` the first one's ``case seed method: detail``
            (its first line) and ``first_traceback`` where it raised.
    """

    ran: int = 0
    skipped: int = 0
    stale: int = 0
    problems: list[str] = field(default_factory=list)
    summary: dict = field(default_factory=dict)
    errors: int = 0
    first_error: str = ""
    first_traceback: str = ""


@contextlib.contextmanager
def results_lock(out_dir: Path) -> Iterator[None]:
    """Hold the advisory lock of a results directory for the duration of the block.

    Raises:
        SweepLockedError: another process holds it.
    """
    if fcntl is None:  # pragma: no cover
        yield
        return
    path = out_dir / LOCK
    fd = os.open(path, os.O_RDWR | os.O_CREAT, 0o644)
    try:
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            holder = os.pread(fd, 32, 0).decode(errors="replace").strip() or "another process"
            raise SweepLockedError(
                f"{out_dir} is being written by process {holder}; wait for that sweep to "
                "finish (or stop it), or choose another --out"
            ) from None
        os.ftruncate(fd, 0)
        os.pwrite(fd, str(os.getpid()).encode(), 0)
        yield
    finally:
        os.close(fd)  # closing releases the lock


def ensure_directory(out_dir: Path) -> None:
    """Create ``out_dir`` if needed and check that it can be written.

    Raises:
        InvalidInputError: the path is a file or the directory cannot be written.
    """
    if out_dir.exists() and not out_dir.is_dir():
        raise InvalidInputError(f"--out {out_dir} is a file, not a directory; choose a directory")
    try:
        out_dir.mkdir(parents=True, exist_ok=True)
        probe = out_dir / f".write_probe_{os.getpid()}"
        probe.write_text("")
        probe.unlink()
    except OSError as exc:
        raise InvalidInputError(
            f"cannot write to output directory {out_dir}: {exc.strerror}"
        ) from None


def prepare_output(
    out_dir: Path, resume: bool, timing: str = "topp"
) -> tuple[list[EpisodeResult], list[str]]:
    """Create ``out_dir``; return the results on file and the unreadable-line messages.

    Raises:
        InvalidInputError: the path is a file or cannot be written, it holds results and
            ``resume`` is off (nothing is overwritten), or its results were timed another
            way (one directory, one timing: they would not compare).
    """
    ensure_directory(out_dir)
    path = out_dir / EPISODES
    if not path.exists():
        return [], []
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
    other = sorted({r.timing for r in results} - {timing})
    if other:
        raise InvalidInputError(
            f"{path} holds results timed {', '.join(other)}, not {timing}; resume with "
            f"--timing {other[0]}, or choose another --out"
        )
    return results, problems


def is_current(result: EpisodeResult, case: CaseSpec, installed: dict[str, str]) -> bool:
    """Whether a result on file stands for ``case`` as it is now: made by these package
    versions (:func:`~lfd_sim.versions.versions`) from this case file's content. A
    result from before the case hash was recorded (empty) is taken on its versions."""
    same_case = not result.case_hash or result.case_hash == case.content_hash
    return same_case and result.versions == installed


#: Runs one cell; must be picklable to reach worker processes and Dask workers.
CellFn = Callable[[CaseSpec, int, Method], EpisodeResult]
#: Runs one task (sibling groups of one seed, :func:`sibling_tasks`); picklable likewise.
TaskFn = Callable[["Task"], list[EpisodeResult]]


@dataclass(frozen=True)
class PerCell:
    """A task function that runs a cell function once per cell (no sharing)."""

    cell_fn: CellFn

    def __call__(self, task: Task) -> list[EpisodeResult]:
        return [self.cell_fn(case, seed, m) for case, seed, methods in task for m in methods]


@dataclass(frozen=True)
class Siblings:
    """A task function that runs a task's groups with
    :func:`~lfd_sim.bench.runner.run_siblings` (shared demonstrations and fits)."""

    cache: Cache | None = None
    timing: str = "topp"

    def __call__(self, task: Task) -> list[EpisodeResult]:
        seed = task[0][1]
        members = [(case, methods) for case, _, methods in task]
        return run_siblings(members, seed, cache=self.cache, timing=self.timing)


def _worker_signals() -> None:
    # Workers leave interrupts to the main process, which terminates them: a Ctrl-C in a
    # terminal reaches the whole process group, and nine tracebacks would bury the one
    # line that says how to resume. SIGTERM from the main process must kill them.
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)


def _terminate(pool: ProcessPoolExecutor) -> None:
    """Stop a pool now: cancel queued groups, kill the ones running."""
    if hasattr(pool, "terminate_workers"):  # Python >= 3.14
        pool.terminate_workers()
        return
    # NOTE: before 3.14 the executor has no public way to kill running workers; its
    # private process table is read before shutdown() clears it.
    processes = list((getattr(pool, "_processes", None) or {}).values())
    pool.shutdown(wait=False, cancel_futures=True)
    for process in processes:
        process.terminate()
    for process in processes:
        process.join(timeout=1)
    # NOTE: the executor's manager thread closes its wake-up pipe once it sees the workers
    # gone, while the interpreter's exit hook checks that pipe and then writes to it without a
    # lock (3.11.7 and 3.12.1 alike): an exit racing the manager thread printed "OSError: Bad
    # file descriptor" (seen once in CI). Waiting for the thread closes that window.
    manager = getattr(pool, "_executor_manager_thread", None)
    if manager is not None:
        manager.join(timeout=1)


T = TypeVar("T")


def pooled(
    fn: Callable[..., T], tasks: Sequence[tuple[Any, ...]], workers: int
) -> Generator[tuple[int, T], None, None]:
    """``fn(*task)`` for every task on ``workers`` local processes: (task index, result)
    as each finishes. Workers ignore SIGINT; when the consumer stops early (an interrupt,
    an error, a ``close``), queued tasks are cancelled and running ones killed."""
    pool = ProcessPoolExecutor(max_workers=workers, initializer=_worker_signals)
    finished = False
    try:
        pending: dict[Future, int] = {pool.submit(fn, *task): i for i, task in enumerate(tasks)}
        while pending:
            # A short timeout keeps the main thread where a signal can reach it.
            done, _ = wait(pending, timeout=0.2, return_when=FIRST_COMPLETED)
            for future in done:
                yield pending.pop(future), future.result()
        finished = True
    finally:
        if finished:
            pool.shutdown(wait=True)
        else:
            _terminate(pool)


def _local(
    tasks: Sequence[Task], workers: int, task_fn: TaskFn
) -> Generator[EpisodeResult, None, None]:
    if workers <= 1:
        for task in tasks:
            yield from task_fn(task)
        return
    for _, results in pooled(task_fn, [(task,) for task in tasks], workers):
        yield from results


def dask_client(scheduler: str, workers: int) -> Any:  # a distributed.Client
    """A ``distributed.Client``: to ``scheduler``, or to a new LocalCluster if it is
    ``"local"`` (``workers`` processes, one thread each, on loopback, no dashboard).

    Raises:
        SchedulerError: the address does not answer within SCHEDULER_TIMEOUT_S seconds,
            or is not an address.
    """
    try:
        from distributed import Client, LocalCluster
    except ImportError:
        raise SchedulerError(
            "Dask is not installed: pip install 'distributed' (it is in lfd-sim's dependencies)"
        ) from None
    if scheduler == "local":
        cluster = LocalCluster(
            n_workers=max(1, workers),
            threads_per_worker=1,
            processes=True,
            dashboard_address=None,
            host="127.0.0.1",
        )
        return Client(cluster)
    try:
        return Client(scheduler, timeout=f"{SCHEDULER_TIMEOUT_S}s")
    except (OSError, TimeoutError, ValueError, TypeError) as exc:
        raise SchedulerError(
            f"the Dask scheduler at {scheduler!r} could not be reached within "
            f"{SCHEDULER_TIMEOUT_S} s ({type(exc).__name__}: {str(exc)[:100]}); start it with "
            "`dask scheduler` and pass its address, e.g. tcp://127.0.0.1:8786"
        ) from None


#: Loggers silenced when a sweep kills its own Dask workers (see _kill_local_workers).
QUIET_LOGGERS = ("distributed", "tornado", "asyncio")


def _dask(
    tasks: Sequence[Task],
    scheduler: str,
    workers: int,
    task_fn: TaskFn,
    platforms: list[dict[str, Any]],
) -> Generator[EpisodeResult, None, None]:
    from distributed import as_completed as dask_completed

    client = dask_client(scheduler, workers)
    futures = []
    finished = False
    try:
        # Each worker's numerical platform, as the results directory records it: a
        # remote worker need not be this machine.
        if tasks:
            reported = list(client.run(fingerprint).values())
            platforms += reported
            here = fingerprint()
            if not all(same_numerics(fp, here) for fp in reported):
                warnings.warn(
                    "some Dask workers run another numerical platform than this process "
                    f"({'; '.join(sorted({describe(fp) for fp in reported}))}): their cells "
                    "differ in the last bits, and `check` compares them by statistics; start "
                    'workers after `eval "$(lfd-sim platform --env)"` to pin them',
                    stacklevel=2,
                )
        futures = [client.submit(task_fn, task, pure=False) for task in tasks]
        for future in dask_completed(futures):
            yield from future.result()
        finished = True
    finally:
        cluster = client.cluster if scheduler == "local" else None
        if cluster is not None and not finished:
            # Our own LocalCluster's workers: killed first, so that closing does not wait
            # for a worker busy in a group (a group runs seconds; its nanny would wait
            # for it, then kill it, ~12 s). Their cells are redone on --resume.
            _kill_local_workers(cluster)
        # On an interrupt: nothing new starts, and a slow shutdown must not replace the
        # interrupt by its timeout.
        with contextlib.suppress(Exception):
            client.cancel(futures, force=True)
        with contextlib.suppress(Exception):
            client.close(timeout=1)
        if cluster is not None:
            with contextlib.suppress(Exception):
                cluster.close(timeout=1)


def _kill_local_workers(cluster: Any) -> None:
    """SIGKILL the worker processes of a LocalCluster this process started (their
    nannies then see them gone; the cluster's close no longer waits for them).

    The scheduler, in this process, then logs the closed connections with tracebacks:
    expected, since we closed them, so Dask's and tornado's loggers are silenced first
    (the process is about to exit with the resume line)."""
    names = [n for n in logging.root.manager.loggerDict if n.split(".")[0] in QUIET_LOGGERS]
    for name in [*QUIET_LOGGERS, *names]:
        logging.getLogger(name).setLevel(logging.CRITICAL + 1)
    for nanny in list(getattr(cluster, "workers", {}).values()):
        pid = getattr(getattr(nanny, "process", None), "pid", None)
        if pid:
            with contextlib.suppress(OSError):
                os.kill(pid, signal.SIGKILL)


@contextlib.contextmanager
def _interrupts() -> Iterator[None]:
    """SIGINT and SIGTERM raise KeyboardInterrupt in the main thread while a sweep runs.

    SIGINT's default already does, unless the process was started with it ignored (a
    background job of a non-interactive shell); SIGTERM's default would kill the process
    before it could stop its workers and say how to resume.
    """
    if threading.current_thread() is not threading.main_thread():
        yield
        return

    def raise_interrupt(signum: int, frame: object) -> None:
        raise KeyboardInterrupt(signal.Signals(signum).name)

    previous = {s: signal.signal(s, raise_interrupt) for s in (signal.SIGINT, signal.SIGTERM)}
    try:
        yield
    finally:
        for sig, handler in previous.items():
            signal.signal(sig, handler)


def run_sweep(
    spec: SweepSpec,
    out_dir: Path,
    *,
    workers: int = 1,
    scheduler: str | None = None,
    resume: bool = False,
    progress: Callable[[int], object] | None = None,
    cell_fn: CellFn | None = None,
    cache: Cache | None = None,
    fail_fast: bool = False,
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
        cell_fn: Runs one cell, e.g. ``lfd_sim.viz.RecordingCell`` (which also writes
            one recording per cell); ``None`` runs each task (:func:`sibling_tasks`) with
            :func:`~lfd_sim.bench.runner.run_siblings` (same results, shared work).
        cache: Where groups read and store demonstrations and fits (``None``: nowhere).
        fail_fast: Stop at the first cell that ends in ``error`` (its result and every
            earlier one are on file) instead of recording it and going on.

    Raises:
        InvalidInputError: ``workers < 1``, an unusable ``out_dir``, or results there
            without ``resume``.
        SweepLockedError: another sweep is writing to ``out_dir``.
        SchedulerError: the Dask scheduler cannot be reached.
        SweepInterrupted: SIGINT or SIGTERM stopped the sweep (finished cells are on file).
        SweepFailed: with ``fail_fast``, a cell ended in ``error``.
    """
    if isinstance(workers, bool) or not isinstance(workers, int) or workers < 1:
        raise InvalidInputError(f"workers must be an integer >= 1, got {workers!r}")
    out_dir = Path(out_dir)
    ensure_directory(out_dir)  # where the lock lives
    with results_lock(out_dir):
        on_file, problems = prepare_output(out_dir, resume, spec.timing)
        # A cell on file from other package versions or an edited case file is run
        # again (the new line supersedes it): a resumed sweep never mixes installs.
        cases = {c.id: c for c in spec.cases}
        installed = versions()
        done = {
            r.key for r in on_file if r.case in cases and is_current(r, cases[r.case], installed)
        }
        cells = spec.cells()
        todo = [c for c in cells if (c[0].id, c[2].label, c[1]) not in done]
        wanted = {(c.id, m.label, s) for c, s, m in cells}
        report = SweepReport(
            skipped=len(cells) - len(todo),
            problems=problems,
            stale=len(({r.key for r in on_file} & wanted) - done),
        )
        path = out_dir / EPISODES
        tasks = sibling_tasks(group_cells(todo))
        task_fn: TaskFn = Siblings(cache, spec.timing) if cell_fn is None else PerCell(cell_fn)
        bar: Any = progress(len(todo)) if progress else None  # has update() and close()
        # Local workers are this process's children: its platform is theirs. Dask's
        # workers report their own.
        platforms = [fingerprint()] if scheduler is None and tasks else []
        started = time.perf_counter()
        try:
            with _interrupts():
                if scheduler is None:
                    stream = _local(tasks, workers, task_fn)
                else:
                    stream = _dask(tasks, scheduler, workers, task_fn, platforms)
                try:
                    for result in stream:
                        append_result(path, result)
                        report.ran += 1
                        if bar is not None:
                            bar.update(1)
                        if result.reason == "error":
                            report.errors += 1
                            if not report.first_error:
                                first, *trace = result.detail.splitlines() or [""]
                                report.first_error = (
                                    f"{result.case} seed {result.seed} {result.method}: {first}"
                                )
                                report.first_traceback = "\n".join(trace)
                            if fail_fast:
                                stream.close()  # workers stopped, as on an interrupt
                                raise SweepFailed(
                                    f"stopped at the first cell in error ({report.first_error});"
                                    f" {report.ran} cells on file in {out_dir}, "
                                    f"{len(todo) - report.ran} not run (--resume continues)"
                                )
                except KeyboardInterrupt:
                    stream.close()  # runs the backend's clean-up: workers stopped
                    raise SweepInterrupted(
                        str(out_dir), report.ran, len(todo) - report.ran
                    ) from None
        finally:
            if bar is not None:
                bar.close()
            if report.ran:
                record_platforms(out_dir, platforms, had_cells=bool(on_file or problems))
                # What this call cost, added to the directory's own record: a stage's
                # time is then its files', whoever ran it (interrupted calls count too).
                add_sweep_time(out_dir, time.perf_counter() - started, report.ran, workers)
        results, more = load_results(path) if path.exists() else ([], [])
        report.problems += [p for p in more if p not in report.problems]
        report.summary = write_summaries(out_dir, [r for r in results if r.key in wanted])
    return report


#: How often a sweep writing to a log (stderr not a terminal) prints its progress, in [s].
LOG_EVERY_S = 30.0


def _duration(seconds: float) -> str:
    seconds = max(0, round(seconds))
    if seconds < 60:
        return f"{seconds} s"
    if seconds < 3600:
        return f"{seconds // 60} min {seconds % 60:02d} s"
    return f"{seconds // 3600} h {seconds % 3600 // 60:02d} min"


class LogProgress:
    """Progress as plain lines, for logs: ``lfd-sim: 120/320 cells, 1.9 cells/s, ETA
    1 min 45 s`` every ``every_s`` seconds (from a timer thread, so a line comes even
    while one slow group holds up every update), and a closing line.

    Args:
        total: Items to run.
        unit: What an item is called (plural), e.g. ``"cells"``.
        every_s: Time between two lines, in [s].
        stream: Where lines go (default: stderr).
    """

    def __init__(
        self,
        total: int,
        unit: str = "cells",
        every_s: float = LOG_EVERY_S,
        stream: TextIO | None = None,
    ) -> None:
        self.total, self.unit, self.every_s = total, unit, every_s
        self.stream = stream if stream is not None else sys.stderr
        self.done = 0
        self.start = time.monotonic()
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._tick, daemon=True, name="lfd-sim-progress")
        self._thread.start()

    def _line(self, text: str) -> None:
        print(f"lfd-sim: {text}", file=self.stream, flush=True)

    def _tick(self) -> None:
        while not self._stop.wait(self.every_s):
            elapsed = time.monotonic() - self.start
            rate = self.done / max(elapsed, 1e-9)
            eta = _duration((self.total - self.done) / rate) if rate > 0 else "unknown"
            self._line(f"{self.done}/{self.total} {self.unit}, {rate:.2g} {self.unit}/s, ETA {eta}")

    def update(self, n: int = 1) -> None:
        """Count ``n`` more items done."""
        self.done += n

    def close(self) -> None:
        """Stop the timer and print the closing line: how many, and how long it took."""
        self._stop.set()
        self._thread.join()
        elapsed = _duration(time.monotonic() - self.start)
        self._line(f"{self.done}/{self.total} {self.unit} in {elapsed}")


def progress_bar(total: int) -> Any:  # a tqdm bar or a LogProgress
    """A tqdm bar when stderr is a terminal, else :class:`LogProgress` lines (a log file
    then shows the sweep is alive at least every :data:`LOG_EVERY_S` seconds)."""
    if not sys.stderr.isatty():
        return LogProgress(total)
    from tqdm import tqdm

    return tqdm(total=total, unit="cell", file=sys.stderr)
