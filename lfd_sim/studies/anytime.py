"""Anytime optimiser curves: how fast each optimiser reaches a landscape's exhaustive
minimum, over many landscapes and three criteria.

The optimiser study (:mod:`.optimisers`, the paper's Table 3) reads one landscape per
case (seed 0's demonstrations, the literal IBE). Here every case contributes
:data:`ANYTIME_SEEDS` seeds' exhaustive tables (the ``ibe`` method's grid, as the sweep
and the sf study fit it; for ``bic`` its noise-free row, the ``bic`` method's space), and
each of :data:`ANYTIME_CRITERIA` is a landscape over its table. On each landscape every
optimiser but the exhaustive one runs :data:`ANYTIME_RUNS` times in the sweep's lazy mode
(the reference sample of 15 indices drawn first and charged) within the sweep's budget
(15 % of the table). Run r on seed s draws its sample from seed
``SAMPLE_SEED + 1000 s + r`` and searches with seed ``1000 s + r``.

After each distinct evaluation e (1 to the budget; a run that stops early keeps its
best), a run's best value so far is compared with the exhaustive minimum of the same
objective (the same reference sample, so the same sf and z-scores):

- it **hits** when that best is the minimum (ties within 1e-9 relative);
- its **regret** is (best - minimum) / (worst finite value - minimum), 0 at the minimum
  and 1 at the table's worst.

``anytime.json`` holds, per case, criterion and optimiser, the share of runs hitting and
the mean and median regret after each evaluation, and each run's hit at the budget (in
the order seed, run: the runs of two optimisers pair on the same sample).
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
    single_threaded,
)
from lfd_sim.learning.search.budget import SF_SAMPLE, budget
from lfd_sim.report.data import ANYTIME_FILE
from lfd_sim.results.episodes import write_atomic
from lfd_sim.studies.tables import method_table
from lfd_sim.task.spec import CaseSpec

#: Seeds (landscapes) per case and runs per optimiser and landscape.
ANYTIME_SEEDS = 20
ANYTIME_RUNS = 3
#: The landscapes' criteria: the literal IBE, its scale-free form and BIC.
ANYTIME_CRITERIA = ("ibe", "ibe-z", "bic")
#: The optimisers compared at equal budgets (the exhaustive one is the reference).
ANYTIME_OPTIMISERS = tuple(o for o in OPTIMISERS if o != "exhaustive")
#: Offset of the reference samples' seeds from the searches'.
SAMPLE_SEED = 10_000_000
#: Ties with the minimum, relative.
HIT_TOLERANCE = 1e-9


def landscape_table(
    case: CaseSpec, seed: int, criterion: str, n_jobs: int = 1, cache: Cache | None = None
) -> tuple[IndexEvaluator, list[IndexEvaluation]]:
    """The exhaustive table a criterion's landscape is read from: the ``ibe`` method's grid,
    or for ``bic`` the ``bic`` method's noise-free space (its fits are the grid's zero-noise
    row: the same demonstrations, seeds and settings)."""
    return method_table(case, seed, "bic" if criterion == "bic" else "ibe", n_jobs, cache)


def anytime_runs(
    evaluator: IndexEvaluator,
    table: list[IndexEvaluation],
    criterion: str,
    seed: int,
    runs: int,
) -> dict[str, tuple[list[list[bool]], list[list[float]]]]:
    """Per optimiser: each run's hit and regret after each evaluation (1 to the budget)."""
    evaluator.preload(table)  # a worker's copy comes without its fits
    limit = budget(evaluator.space.size)
    out: dict[str, tuple[list[list[bool]], list[list[float]]]] = {}
    for name in ANYTIME_OPTIMISERS:
        hits, regrets = [], []
        for r in range(runs):
            run_seed = 1000 * seed + r
            objective = make_objective(
                evaluator,
                criterion,
                mode="lazy",
                rng=SAMPLE_SEED + run_seed,
                sf_sample=min(SF_SAMPLE, evaluator.space.size),
                max_evaluations=limit,
            )
            values = np.array([objective.value_of(e) for e in table])
            finite = values[np.isfinite(values)]
            truth, worst = float(finite.min()), float(finite.max())
            make_optimiser(name).minimise(objective, rng=run_seed)
            best = np.minimum.accumulate(objective.known_values())
            best = np.concatenate([best, np.full(limit - best.size, best[-1])])[:limit]
            hit = best <= truth + HIT_TOLERANCE * abs(truth)
            spread = worst - truth
            regret = np.where(hit, 0.0, (best - truth) / spread if spread > 0 else 0.0)
            hits.append([bool(h) for h in hit])
            regrets.append([float(x) for x in regret])
        out[name] = (hits, regrets)
    return out


def _landscape_task(
    case: CaseSpec, seed: int, cache: Cache | None, runs: int
) -> dict[str, dict[str, tuple[list[list[bool]], list[list[float]]]]]:
    """Every criterion's runs on one (case, seed)'s tables (one worker's unit of work)."""
    out = {}
    with single_threaded():
        for criterion in ANYTIME_CRITERIA:
            evaluator, table = landscape_table(case, seed, criterion, 1, cache)
            out[criterion] = anytime_runs(evaluator, table, criterion, seed, runs)
    return out


def anytime_study(
    cases: list[CaseSpec],
    out_dir: Path,
    seeds: int = ANYTIME_SEEDS,
    runs: int = ANYTIME_RUNS,
    n_jobs: int = 1,
    cache: Cache | None = None,
    note: Callable[[str], None] | None = None,
) -> dict[str, Any]:
    """Run the study (one task per (case, seed) on ``n_jobs`` processes) and write
    ``ANYTIME_FILE``; return its content. A run depends on its seed and number only, so
    the file does not depend on ``n_jobs``."""
    tasks = [(case, seed, cache, runs) for case in cases for seed in range(seeds)]
    if note is not None:
        note(f"anytime curves: {len(tasks)} landscapes x {len(ANYTIME_CRITERIA)} criteria")
    if n_jobs <= 1:
        done = dict(enumerate(_landscape_task(*t) for t in tasks))
    else:
        done = dict(pooled(_landscape_task, tasks, n_jobs))
    study: dict[str, Any] = {
        "seeds": seeds,
        "runs": runs,
        "criteria": list(ANYTIME_CRITERIA),
        "optimisers": list(ANYTIME_OPTIMISERS),
        "cases": {},
    }
    for case in cases:
        per_case: dict[str, Any] = {}
        rows = [done[i] for i, t in enumerate(tasks) if t[0] is case]
        for criterion in ANYTIME_CRITERIA:
            per_case[criterion] = {}
            for name in ANYTIME_OPTIMISERS:
                hits = np.array([h for row in rows for h in row[criterion][name][0]])
                regrets = np.array([g for row in rows for g in row[criterion][name][1]])
                per_case[criterion][name] = {
                    "runs": int(hits.shape[0]),
                    "budget": int(hits.shape[1]),
                    "hit_share": [round(float(v), 6) for v in hits.mean(axis=0)],
                    "mean_regret": [round(float(v), 6) for v in regrets.mean(axis=0)],
                    "median_regret": [round(float(v), 6) for v in np.median(regrets, axis=0)],
                    "final_hits": [bool(h) for h in hits[:, -1]],
                }
        study["cases"][case.id] = per_case
    out_dir.mkdir(parents=True, exist_ok=True)
    write_atomic(out_dir / ANYTIME_FILE, json.dumps(study, indent=1, sort_keys=True))
    return study
