"""The GMR criteria's search on a case's grid: the method's memoised index evaluator, its
lazy search within the budget, and what a results file keeps of the choice.
"""

from __future__ import annotations

import math

import numpy as np

from lfd_sim.bench.methods import Method
from lfd_sim.bench.seeds import CellSeeds
from lfd_sim.learning import (
    ClearanceFunction,
    DemonstrationSet,
    FittedGMM,
    IndexEvaluation,
    IndexEvaluator,
    NoiseStrategy,
    SearchResult,
    make_objective,
    make_optimiser,
)
from lfd_sim.learning.search.budget import SF_SAMPLE, budget
from lfd_sim.results.records import SearchRecord
from lfd_sim.sim import obstacle_primitives
from lfd_sim.task.spec import CaseSpec


def make_evaluator(
    case: CaseSpec,
    method: Method,
    demos: DemonstrationSet,
    seeds: CellSeeds,
    noise_free_fits: dict[int, FittedGMM] | None = None,
) -> IndexEvaluator:
    """The method's index evaluator on these demos (memoised; shared by traced searches).

    ``noise_free_fits``: a store shared by every evaluator of one (case, seed): they fit
    the same demonstrations with the same seed and settings, so their noise-free fits
    (sigma_noise = 0) are the same (:mod:`lfd_sim.learning.search.evaluator`).
    """
    clearance = None
    if method.constrained:
        clearance = ClearanceFunction(obstacle_primitives(case), tool_radius=case.object_half_size)
    return IndexEvaluator(
        demos,
        method.space(case),
        seed=seeds.evaluator,
        noise=NoiseStrategy(axes=case.search.noise_axes),
        clearance=clearance,
        noise_free_fits=noise_free_fits,
    )


def search(
    case: CaseSpec,
    method: Method,
    evaluator: IndexEvaluator,
    seeds: CellSeeds,
    criterion: str | None = None,
) -> tuple[SearchResult, float | None]:
    """The method's search: lazy within its budget, its reference statistics from a
    sample; or, for a method whose ``sf_scope`` is the table, the whole table evaluated
    first and its statistics over it (optionally with another criterion).

    Returns:
        The search result and the objective's sf (None for criteria without one).
    """
    space = evaluator.space
    whole_table = method.sf_scope == "table"
    objective = make_objective(
        evaluator,
        criterion or method.criterion,
        mode="eager" if whole_table else "lazy",
        rng=np.random.default_rng(seeds.sample),
        sf_sample=min(SF_SAMPLE, space.size),
        theta=case.search.theta_m if method.constrained else None,
        # The whole table is evaluated before the search: no budget bounds it.
        max_evaluations=None if whole_table else budget(space.size),
    )
    result = make_optimiser(method.optimiser).minimise(
        objective, rng=np.random.default_rng(seeds.optimiser)
    )
    return result, objective.sf


def search_record(
    result: SearchResult, sf: float | None, chosen: IndexEvaluation, space_size: int
) -> SearchRecord:
    """What a results file keeps of a GMR search: its choice and its cost."""
    return SearchRecord(
        index=chosen.index,
        mu_noise_mm=chosen.mu_noise,
        sigma_noise_mm=chosen.sigma_noise,
        n_components=chosen.n_components,
        bic=chosen.bic,
        eudis_mm=chosen.eudis,
        log_likelihood=chosen.log_likelihood,
        converged=chosen.converged,
        clearance_m=chosen.clearance,
        criterion_value=result.best_value if math.isfinite(result.best_value) else None,
        feasible=math.isfinite(result.best_value),
        sf=sf,
        n_evaluations=result.n_evaluations,
        space_size=space_size,
        budget_exhausted=result.budget_exhausted,
    )
