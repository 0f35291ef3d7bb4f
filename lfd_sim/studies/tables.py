"""The exhaustive IBE table of a (case, seed), the ground truth every study reads.

A study is a plan over these tables (or over sweeps of :mod:`lfd_sim.bench`) that writes
one JSON file of a results directory; the report reads that file and nothing else. Each
study lives in its own module: :mod:`~lfd_sim.studies.optimisers` (paper Table 3),
:mod:`~lfd_sim.studies.sf` (Fig. 20-21), :mod:`~lfd_sim.studies.units` (mm, cm, m).
"""

from __future__ import annotations

import json
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

from lfd_sim.bench.cache import Cache
from lfd_sim.bench.cell_demos import record_demos
from lfd_sim.bench.gmr_search import make_evaluator
from lfd_sim.bench.methods import METHODS
from lfd_sim.bench.seeds import cell_seeds
from lfd_sim.learning import IndexEvaluator, single_threaded
from lfd_sim.results.episodes import write_atomic
from lfd_sim.task.spec import CaseSpec


def method_table(
    case: CaseSpec, seed: int, method: str, n_jobs: int = 1, cache: Cache | None = None
) -> tuple[IndexEvaluator, list]:
    """A method's evaluator on a seed's demos and its exhaustive table (flat order), read
    from ``cache`` where it holds them (the sweep and the other studies fill it)."""
    seeds = cell_seeds(case.seed_id, seed)
    with single_threaded():
        demos = record_demos(case, seed, cache)
    evaluator = make_evaluator(case, METHODS[method], demos.demos, seeds)
    known = cache.load_fits(case, evaluator) if cache is not None else -1
    table = evaluator.evaluate_all(n_jobs=n_jobs)
    if cache is not None:
        cache.save_fits(case, evaluator, known)
    return evaluator, table


def ibe_table(
    case: CaseSpec, seed: int, n_jobs: int = 1, cache: Cache | None = None
) -> tuple[IndexEvaluator, list]:
    """The IBE method's evaluator on a seed's demos and its exhaustive table: the noise
    grid every GMR criterion with noise searches (:func:`method_table`)."""
    return method_table(case, seed, "ibe", n_jobs, cache)


def per_table(
    cases: Sequence[CaseSpec],
    seeds: int,
    n_jobs: int,
    cache: Cache | None,
    choose: Callable[[IndexEvaluator, list], dict[str, Any]],
    note: Callable[[str], None] | None = None,
) -> dict[str, Any]:
    """``{"cases": {case: {seed: choose(evaluator, table)}}}`` over seed-s IBE tables;
    ``note`` hears each table as it starts (a table from scratch: ~3 s on 2 cores)."""
    out: dict[str, Any] = {}
    total, k = len(cases) * seeds, 0
    for case in cases:
        out[case.id] = {}
        for seed in range(seeds):
            k += 1
            if note is not None:
                note(f"table {k}/{total}: {case.id} seed {seed}")
            evaluator, table = ibe_table(case, seed, n_jobs, cache)
            out[case.id][str(seed)] = choose(evaluator, table)
    return {"cases": out}


def write_study(path: Path, study: dict[str, Any]) -> dict[str, Any]:
    path.parent.mkdir(parents=True, exist_ok=True)
    write_atomic(path, json.dumps(study, indent=2))
    return study
