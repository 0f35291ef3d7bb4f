"""Optimiser study (paper Table 3), per case: demonstrations of seed 0, the exhaustive IBE
table as ground truth, then R runs of each optimiser in lazy mode (sf from a 15-index
sample, charged) within the 15 % budget. A run succeeds when its value is the table's
minimum under the same sf (ties within 1e-9 relative). The exhaustive optimiser is the
reference: it always succeeds and evaluates the whole table.
"""

from __future__ import annotations

import json
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from lfd_sim.bench.cache import Cache
from lfd_sim.bench.sweep import pooled
from lfd_sim.learning import (
    OPTIMISERS,
    IndexEvaluation,
    IndexEvaluator,
    make_objective,
    make_optimiser,
)
from lfd_sim.learning.search.budget import SF_SAMPLE, budget
from lfd_sim.results.episodes import write_atomic
from lfd_sim.studies.tables import ibe_table
from lfd_sim.task.spec import CaseSpec


def study_case(
    case: CaseSpec,
    runs: int,
    n_jobs: int = 1,
    optimisers: tuple[str, ...] = OPTIMISERS,
    cache: Cache | None = None,
) -> dict[str, Any]:
    """Success rates of each optimiser on one case's IBE landscape.

    The runs of each optimiser are split into ``n_jobs`` contiguous blocks run in worker
    processes, each given the table; a run depends only on its number, so the result does
    not depend on ``n_jobs``.
    """
    evaluator, table = ibe_table(case, 0, n_jobs, cache)
    space = evaluator.space
    limit = budget(space.size)
    tasks: list[tuple[Any, ...]] = []
    for name in optimisers:
        n_runs = 1 if name == "exhaustive" else runs
        blocks = np.array_split(np.arange(n_runs), max(1, min(n_jobs, n_runs)))
        tasks += [(evaluator, table, name, tuple(int(r) for r in b), limit) for b in blocks]
    if n_jobs <= 1 or len(tasks) <= 1:
        outcomes = [optimiser_runs(*task) for task in tasks]
    else:
        done = dict(pooled(optimiser_runs, tasks, n_jobs))
        outcomes = [done[i] for i in range(len(tasks))]
    per_name: dict[str, list[tuple[bool, int]]] = {name: [] for name in optimisers}
    for task, rows in zip(tasks, outcomes, strict=True):
        per_name[task[2]] += rows  # blocks in run order
    out: dict[str, Any] = {}
    for name, rows in per_name.items():
        hits = sum(hit for hit, _ in rows)
        out[name] = {
            "version": make_optimiser(name).version,
            "runs": len(rows),
            "hits": hits,
            "success_rate": hits / len(rows),
            "mean_evaluations": float(np.mean([n for _, n in rows])),
            "table_size": space.size,
            "budget": space.size if name == "exhaustive" else limit,
        }
    return out


def optimiser_runs(
    evaluator: IndexEvaluator,
    table: list[IndexEvaluation],
    name: str,
    runs: tuple[int, ...],
    limit: int,
) -> list[tuple[bool, int]]:
    """(hit, distinct evaluations) of optimiser ``name``'s runs ``runs`` on a table.

    Run r draws the lazy sf sample from seed 10000 + r and searches with seed r, within
    ``limit`` evaluations (the exhaustive optimiser: none). It hits when its value is the
    table's minimum under the same sf (ties within 1e-9 relative).
    """
    evaluator.preload(table)  # a worker's copy comes without its fits
    rows = []
    for r in runs:
        objective = make_objective(
            evaluator,
            "ibe",
            mode="lazy",
            rng=10_000 + r,
            sf_sample=SF_SAMPLE,
            max_evaluations=None if name == "exhaustive" else limit,
        )
        truth = min(objective.value_of(e) for e in table)
        result = make_optimiser(name).minimise(objective, rng=r)
        rows.append((bool(result.best_value <= truth + 1e-9 * abs(truth)), result.n_evaluations))
    return rows


def study_markdown(study: dict[str, Any]) -> str:
    """The study as a markdown table."""
    lines = [
        "# Optimiser study (paper Table 3)",
        "",
        "| case | optimiser | runs | hits | success rate | mean evaluations | table size |",
        "|---|---|---|---|---|---|---|",
    ]
    for case, rows in study["cases"].items():
        for name, r in rows.items():
            lines.append(
                f"| {case} | {name} | {r['runs']} | {r['hits']} | "
                f"{r['success_rate']:.2f} | {r['mean_evaluations']:.1f} | "
                f"{r['table_size']} |"
            )
    return "\n".join(lines) + "\n"


def run_study(
    cases: list[CaseSpec],
    runs: int,
    out_dir: Path,
    n_jobs: int = 1,
    cache: Cache | None = None,
    note: Callable[[str], None] | None = None,
) -> dict:
    """Run the study for every case; write ``optimisers.json`` and ``optimisers.md``
    (``note`` hears each case as it starts)."""
    study: dict[str, Any] = {"cases": {}}
    for k, case in enumerate(cases, 1):
        if note is not None:
            note(f"optimiser study {k}/{len(cases)}: {case.id}")
        study["cases"][case.id] = study_case(case, runs, n_jobs, cache=cache)
    out_dir.mkdir(parents=True, exist_ok=True)
    write_atomic(out_dir / "optimisers.json", json.dumps(study, indent=2))
    write_atomic(out_dir / "optimisers.md", study_markdown(study))
    return study
