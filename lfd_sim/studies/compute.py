"""The compute study: what each method's learning costs on its own.

A sweep's cells share work within a (case, seed) group (one evaluator for the methods
whose fits coincide, one search for a method and its ablations), so the learning time a
cell records is what was left for it, not what the method costs. Here every method runs
alone (``run_cell``, no cache, one process) on seed 0 of each shipped case, and its
learning time (the fit and the search, or a baseline's fit) is recorded: ``compute.json``
holds, per method, each case's seconds and their median. The machine and its load enter
the seconds; the ratios between methods are what the report reads.
"""

from __future__ import annotations

import json
import time
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from lfd_sim.bench.methods import Method
from lfd_sim.bench.runner import run_cell
from lfd_sim.bench.sweep import pooled
from lfd_sim.report.data import COMPUTE_FILE
from lfd_sim.results.episodes import write_atomic
from lfd_sim.task.spec import CaseSpec

#: The seed every method is timed on.
COMPUTE_SEED = 0


def _timed_cell(case: CaseSpec, method: Method) -> tuple[float, float]:
    """(learning time [s] the cell recorded, the cell's wall time [s]) of one method alone."""
    t0 = time.perf_counter()
    result = run_cell(case, COMPUTE_SEED, method)
    return float(result.timings.get("learning_s", 0.0)), time.perf_counter() - t0


def compute_study(
    cases: Sequence[CaseSpec],
    methods: Sequence[Method],
    out: Path,
    note: Callable[[str], None] | None = None,
    n_jobs: int = 1,
) -> dict[str, Any]:
    """Time each method's learning alone on seed :data:`COMPUTE_SEED` of each case, one
    cell per process at a time on ``n_jobs`` processes (each cell single-threaded, as in
    a sweep); write ``out/COMPUTE_FILE`` and return its content."""
    tasks = [(case, method) for method in methods for case in cases]
    if note is not None:
        note(f"compute study: {len(methods)} methods x {len(cases)} cases, each alone")
    if n_jobs <= 1:
        done = dict(enumerate(_timed_cell(*t) for t in tasks))
    else:
        done = dict(pooled(_timed_cell, tasks, n_jobs))
    rows: dict[str, Any] = {}
    for i, (case, method) in enumerate(tasks):
        learning, wall = done[i]
        row = rows.setdefault(method.label, {"cases": {}})
        row["cases"][case.id] = {"learning_s": learning, "cell_s": wall}
    for row in rows.values():
        row["median_learning_s"] = float(
            np.median([v["learning_s"] for v in row["cases"].values()])
        )
    study = {"seed": COMPUTE_SEED, "processes": max(1, n_jobs), "methods": rows}
    write_atomic(out / COMPUTE_FILE, json.dumps(study, indent=2, sort_keys=True))
    return study
