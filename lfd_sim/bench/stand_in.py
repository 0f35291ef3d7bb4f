"""A stated stand-in for a cell's physics, to test and measure what surrounds a cell at
scale: the scheduler, the result files, the resume and their bookkeeping.

A real cell costs ~1 s of CPU (demonstrations, fits, an episode), so a sweep of 10,000 of
them takes hours on 2 cores and says nothing more about the scheduler than 10 of them
would. :class:`StandInCell` returns at once (or after ``work_s`` of busy time, so that a
kill lands inside a task) a result that looks like a real one to every reader: the schema,
the reasons, a learning record and metrics. Its values are drawn from the cell's (case,
seed, method) alone, so two runs, any backend and any resume give the same bits: what
differs is the bookkeeping under test, never the cell. It learns nothing and simulates
nothing; no verdict may be read from its results.
"""

from __future__ import annotations

import collections
import json
import math
import time
import zlib
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from lfd_sim.bench.methods import METHODS, Method
from lfd_sim.bench.sweep import SweepSpec
from lfd_sim.results.episodes import EpisodeResult
from lfd_sim.results.reasons import FAILURE_REASONS
from lfd_sim.task.case import load_case_file, shipped_cases
from lfd_sim.task.spec import CaseSpec
from lfd_sim.versions import versions

#: Share of stand-in cells that succeed (the shipped suites' overall rate is of this order).
SUCCESS_SHARE = 0.7


def _stream(case: str, seed: int, method: str) -> np.random.Generator:
    """The cell's own generator: its (case, seed, method), never the order it ran in."""
    return np.random.default_rng([zlib.crc32(case.encode()), seed, zlib.crc32(method.encode())])


@dataclass(frozen=True)
class StandInCell:
    """A cell function (``run_sweep(cell_fn=...)``) that does no physics.

    Attributes:
        work_s: Busy CPU time per cell, in [s] (0: return at once). A busy loop, not a
            sleep, so that a worker is as occupied as with a real cell.
    """

    work_s: float = 0.0

    def __call__(self, case: CaseSpec, seed: int, method: Method) -> EpisodeResult:
        start = time.perf_counter()
        while time.perf_counter() - start < self.work_s:
            pass
        rng = _stream(case.id, seed, method.label)
        success = bool(rng.random() < SUCCESS_SHARE)
        reason = None if success else str(rng.choice(FAILURE_REASONS))
        k = int(rng.integers(2, 61))
        return EpisodeResult(
            case=case.id,
            seed=seed,
            method=method.label,
            success=success,
            reason=reason,
            detail="" if success else "stand-in cell: no physics ran",
            learning={"n_components": k},
            metrics={
                "cycle_time_s": float(10.0 + 10.0 * rng.random()),
                "heldout_dtw_mm": float(10.0 + 5.0 * rng.random()),
                "wall_time_s": time.perf_counter() - start,
            },
            timings={"total_s": time.perf_counter() - start},
            versions=versions(),
            case_hash=case.content_hash,
        )


def stand_in_spec(cells: int) -> SweepSpec:
    """At least ``cells`` cells: every shipped case x every method x as many seeds as
    that takes, the methods with ``max_seeds`` on their first seeds only, as in a sweep
    (10,000 cells: 110 seeds, 10,050 cells with lfd-sim 0.3's 21 methods)."""
    cases = tuple(load_case_file(c) for c in shipped_cases())
    methods = tuple(METHODS.values())
    seeds = max(1, math.ceil(cells / (len(cases) * len(methods))))
    while len(SweepSpec(cases, tuple(range(seeds)), methods).cells()) < cells:
        seeds += 1
    return SweepSpec(cases, tuple(range(seeds)), methods)


@dataclass
class MemoryTrace:
    """A progress object (``run_sweep(progress=MemoryTrace.start)``'s kind) that samples
    this process's resident memory every ``every`` cells.

    Attributes:
        total: Cells the sweep runs. every: Cells between two samples.
        samples: (cells done, resident set size in [MiB]) pairs, the first at 0 cells.
        start_s: When the sweep started (``time.perf_counter``), in [s].
        end_s: When it closed, in [s].
    """

    total: int
    every: int = 500
    samples: list[tuple[int, float]] = field(default_factory=list)
    done: int = 0
    start_s: float = field(default_factory=time.perf_counter)
    end_s: float = 0.0

    def __post_init__(self) -> None:
        self.samples.append((0, _rss_mib()))

    def update(self, n: int = 1) -> None:
        """Count ``n`` more cells; sample when a multiple of ``every`` is passed."""
        before, self.done = self.done, self.done + n
        if before // self.every != self.done // self.every:
            self.samples.append((self.done, _rss_mib()))

    def close(self) -> None:
        """The last sample and the end time."""
        self.end_s = time.perf_counter()
        self.samples.append((self.done, _rss_mib()))

    def growth_mib(self) -> float:
        """Resident memory at the end minus at the first sample past 10 % of the cells
        (start-up, imports and the scheduler's first allocations left out), in [MiB]."""
        settled = [rss for cells, rss in self.samples if cells >= 0.1 * self.total]
        return settled[-1] - settled[0] if settled else 0.0

    def cells_per_s(self) -> float:
        """Cells per second of wall time, from start to close."""
        return self.done / max(self.end_s - self.start_s, 1e-9)


def cells_on_file(path: Path) -> collections.Counter:
    """How many readable lines each cell (case, method, seed) has in an ``episodes.jsonl``:
    1 for each, if nothing was lost or duplicated (a torn last line, left by a kill, is no
    cell)."""
    counts: collections.Counter = collections.Counter()
    for line in Path(path).read_text().splitlines():
        try:
            counts[EpisodeResult.from_dict(json.loads(line)).key] += 1
        except ValueError:
            continue
    return counts


def _rss_mib() -> float:
    """This process's resident set size, in [MiB] (psutil: a dependency of distributed)."""
    import psutil

    return float(psutil.Process().memory_info().rss) / 2**20


def main(argv: list[str] | None = None) -> None:
    """``python -m lfd_sim.bench.stand_in OUT CELLS WORK_S``: a stand-in sweep of at least
    CELLS cells on a LocalCluster of 2 workers into OUT, resumed if OUT holds some; the
    process that the client-kill tests and ``lfd-sim perf scale`` kill mid-way."""
    import sys
    from pathlib import Path

    from lfd_sim.bench.sweep import run_sweep

    out, cells, work_s = argv if argv is not None else sys.argv[1:]
    run_sweep(
        stand_in_spec(int(cells)),
        Path(out),
        workers=2,
        scheduler="local",
        resume=True,
        cell_fn=StandInCell(work_s=float(work_s)),
    )


if __name__ == "__main__":
    main()
