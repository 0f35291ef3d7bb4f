"""The EM tolerance as a speed lever, held to the equal-verdicts rule: the quick suite's
methods on the five shipped cases at the default tolerance and at looser ones, each
compared with the committed full sweep's same cells.

Run: ``lfd-sim perf em-tolerance`` (writes ``OUT/em-tolerance.json``; ``--quick``: seeds
0-1 instead of 0-7). The project's EM (:class:`lfd_sim.learning.IndexEvaluator`, used by
every GMR criterion's search) stops when the mean log-likelihood per point changes by less
than its ``tol`` (default 1e-3). This benchmark sets that default for the whole run, in
this process and in its forked workers (a what-if: no case or method has a tolerance of
its own, so the committed results stay the code's). Per tolerance it reports the learning
time summed over the cells (the cells' own ``learning_s``, the GMR methods' fits) as a
ratio to the default's, measured back to back in the same run, and the equal-verdicts
table (:mod:`lfd_sim.report.equivalence`) against the committed cells: the default run
must match them exactly on this platform, which is this benchmark's control.

The tolerances are stated before running: 3e-3 and 1e-2, the two an earlier measurement
of the log-likelihood's movement named (1e-3 relative at 1e-2).
"""

from __future__ import annotations

import multiprocessing
import tempfile
from pathlib import Path

from lfd_sim.bench import SweepSpec, load_results, run_sweep
from lfd_sim.bench.methods import suite_methods
from lfd_sim.learning.search import evaluator
from lfd_sim.report.equivalence import compare_directories
from lfd_sim.sim import load_case
from lfd_sim.task.case import shipped_cases

DEFAULT = 1e-3
LOOSER = (3e-3, 1e-2)
COMMITTED = Path(__file__).resolve().parent / "reproduction"


def _sweep(tol: float, seeds: range, out: Path) -> float:
    """The quick methods on the shipped cases at EM tolerance ``tol`` into ``out``; the
    cells' summed learning time [s]."""
    defaults = evaluator.IndexEvaluator.__init__.__kwdefaults__
    before = defaults["tol"]
    defaults["tol"] = tol
    try:
        spec = SweepSpec(
            tuple(load_case(c) for c in shipped_cases()), tuple(seeds), suite_methods()
        )
        # Forked workers inherit the tolerance; another start method would not.
        workers = 2 if multiprocessing.get_start_method() == "fork" else 1
        run_sweep(spec, out, workers=workers)
    finally:
        defaults["tol"] = before
    results, _ = load_results(out / "episodes.jsonl")
    return sum(r.timings.get("learning_s", 0.0) for r in results)


def main(quick: bool = False) -> dict:
    seeds = range(2 if quick else 8)
    runs: dict[str, dict] = {}
    with tempfile.TemporaryDirectory() as tmp:
        for tol in (DEFAULT, *LOOSER):
            out = Path(tmp) / f"tol-{tol:g}"
            learning_s = _sweep(tol, seeds, out)
            table = compare_directories(COMMITTED, out)
            runs[f"{tol:g}"] = {
                "learning_s": round(learning_s, 1),
                "holds": table.holds,
                "cells": table.cells,
                "rules": {rule: [measured, ok] for rule, measured, ok in table.lines},
                "broken": table.broken,
            }
    base = runs[f"{DEFAULT:g}"]["learning_s"]
    for run in runs.values():
        run["learning_ratio"] = round(run["learning_s"] / base, 3) if base else None
    return {"seeds": list(seeds), "cases": list(shipped_cases()), "tolerances": runs}
