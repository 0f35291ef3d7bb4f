"""The K trade-off study: the GMM/GMR path at fixed K, no search, on the paper's two cases.

The paper's under-fitting / over-fitting trade-off, measured rather than argued: at each
K of :data:`K_VALUES` (the range's ends and a roughly geometric ladder between), one
method per K (:func:`~lfd_sim.bench.methods.fixed_k_method`: no noise, the one index
fitted, GMR, the cut-in) runs on the seeds of the study. The cells are one resumable
sweep into ``K_TRADEOFF_DIR/`` of the results directory (the same demonstrations as the
full suite's cells of those seeds); :data:`~lfd_sim.report.data.K_TRADEOFF_FILE` holds,
per case and K, the success rate with its Wilson 95 % interval, the median cycle time
over successes and the median held-out and intended-path DTW over every cell. The report
marks on it each method's median chosen K from the full suite.
"""

from __future__ import annotations

import json
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from lfd_sim.bench.cache import Cache
from lfd_sim.bench.methods import fixed_k_method
from lfd_sim.bench.sweep import SweepSpec, run_sweep
from lfd_sim.report.data import K_TRADEOFF_DIR, K_TRADEOFF_FILE
from lfd_sim.results.episodes import EPISODES_FILE, EpisodeResult, load_results, write_atomic
from lfd_sim.statistics import wilson_interval
from lfd_sim.task.case import load_case_file
from lfd_sim.task.spec import CaseSpec

#: The paper's two cases.
K_TRADEOFF_CASES = ("case1_conveyor", "case2_obstacles")
#: The fixed Ks: the default range's ends (2, 60) and a ladder between them.
K_VALUES = (2, 3, 4, 6, 8, 12, 16, 24, 32, 48, 60)


def _median(values: list[float]) -> float | None:
    return float(np.median(values)) if values else None


def _row(cells: list[EpisodeResult]) -> dict[str, Any]:
    kept = [r for r in cells if not r.discarded]
    k = sum(r.success for r in kept)
    lo, hi = wilson_interval(k, len(kept))

    def metric(key: str, successes_only: bool = False) -> float | None:
        return _median(
            [
                float(r.metrics[key])
                for r in kept
                if key in r.metrics and (r.success or not successes_only)
            ]
        )

    return {
        "n": len(kept),
        "successes": k,
        "rate": k / len(kept) if kept else 0.0,
        "ci95": [lo, hi],
        "median_cycle_time_s": metric("cycle_time_s", successes_only=True),
        "median_heldout_dtw_mm": metric("heldout_dtw_mm"),
        "median_intended_dtw_mm": metric("intended_dtw_mm"),
        "discarded": sum(r.discarded for r in cells),
        "failures": sorted({str(r.reason) for r in kept if not r.success}),
    }


def tabulate(cases: list[str], results: list[EpisodeResult], seeds: int) -> dict[str, Any]:
    """The study file's content from its sweep's results (see the module docstring)."""
    by_cell: dict[tuple[str, str], list[EpisodeResult]] = {}
    for r in results:
        by_cell.setdefault((r.case, r.method), []).append(r)
    return {
        "k_values": list(K_VALUES),
        "seeds": seeds,
        "cases": {
            case: {str(k): _row(by_cell.get((case, fixed_k_method(k).label), [])) for k in K_VALUES}
            for case in cases
        },
    }


def k_tradeoff_study(
    out: Path,
    seeds: int = 10,
    workers: int = 1,
    scheduler: str | None = None,
    cache: Cache | None = None,
    progress: Callable | None = None,
    cases: tuple[CaseSpec, ...] | None = None,
) -> dict[str, Any]:
    """Run (or resume) the study's sweep into ``out/K_TRADEOFF_DIR`` and write
    ``out/K_TRADEOFF_FILE``; return its content (220 cells with 10 seeds)."""
    cases = tuple(load_case_file(c) for c in K_TRADEOFF_CASES) if cases is None else cases
    spec = SweepSpec(cases, tuple(range(seeds)), tuple(fixed_k_method(k) for k in K_VALUES))
    where = out / K_TRADEOFF_DIR
    run_sweep(
        spec,
        where,
        workers=workers,
        scheduler=scheduler,
        resume=True,
        progress=progress,
        cache=cache,
    )
    results, _ = load_results(where / EPISODES_FILE)
    study = tabulate([c.id for c in cases], results, seeds)
    write_atomic(out / K_TRADEOFF_FILE, json.dumps(study, indent=2, sort_keys=True))
    return study
