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
from lfd_sim.report.data import COMPUTE_FILE
from lfd_sim.results.episodes import write_atomic
from lfd_sim.task.spec import CaseSpec

#: The seed every method is timed on.
COMPUTE_SEED = 0


def compute_study(
    cases: Sequence[CaseSpec],
    methods: Sequence[Method],
    out: Path,
    note: Callable[[str], None] | None = None,
) -> dict[str, Any]:
    """Time each method's learning alone on seed :data:`COMPUTE_SEED` of each case; write
    ``out/COMPUTE_FILE`` and return its content."""
    rows: dict[str, Any] = {}
    for k, method in enumerate(methods, 1):
        if note is not None:
            note(f"compute study {k}/{len(methods)}: {method.label}")
        seconds = {}
        for case in cases:
            t0 = time.perf_counter()
            result = run_cell(case, COMPUTE_SEED, method)
            wall = time.perf_counter() - t0
            seconds[case.id] = {
                "learning_s": float(result.timings.get("learning_s", 0.0)),
                "cell_s": wall,
            }
        learning = [v["learning_s"] for v in seconds.values()]
        rows[method.label] = {"cases": seconds, "median_learning_s": float(np.median(learning))}
    study = {"seed": COMPUTE_SEED, "methods": rows}
    write_atomic(out / COMPUTE_FILE, json.dumps(study, indent=2, sort_keys=True))
    return study
