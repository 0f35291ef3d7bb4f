"""Optimisers: SA-RL against SA on the paper's 500-index space, budgets, baselines."""

from __future__ import annotations

import numpy as np
import pytest

from lfd_sim.errors import InvalidInputError
from lfd_sim.learning import IndexEvaluator, SearchSpace, make_objective, make_optimiser

SPACE_500 = SearchSpace(
    mu_noise=np.linspace(-1.0, 1.0, 5),
    sigma_noise=np.linspace(0.0, 4.0, 5),
    n_components=range(2, 22),
)
BUDGET = 75  # 15 % of 500, the sf sample included
RUNS = 100


@pytest.fixture(scope="module")
def table(trembling_demos):
    ev = IndexEvaluator(trembling_demos, SPACE_500, seed=0)
    return ev, ev.evaluate_all(n_jobs=2)


def _success_rate(ev, table, optimiser: str, criterion: str = "ibe") -> tuple[int, float]:
    hits, evaluations = 0, []
    for seed in range(RUNS):
        obj = make_objective(
            ev, criterion, mode="lazy", rng=1000 + seed, sf_sample=15, max_evaluations=BUDGET
        )
        # Ground truth: the exhaustive minimum of the same objective (same sf).
        truth = min(obj.value_of(e) for e in table)
        result = make_optimiser(optimiser).minimise(obj, rng=seed)
        hits += result.best_value <= truth + 1e-9 * abs(truth)
        evaluations.append(result.n_evaluations)
    return hits, float(np.mean(evaluations))


def test_sa_rl_finds_the_global_minimum_within_15_percent(table):
    ev, tab = table
    hits, mean_evals = _success_rate(ev, tab, "sa-rl")
    sa_hits, _ = _success_rate(ev, tab, "sa")
    print(f"SA-RL {hits}/{RUNS} ({mean_evals:.1f} evaluations), SA {sa_hits}/{RUNS}")
    assert mean_evals <= BUDGET
    assert hits >= 95
    assert sa_hits <= hits - 20


def test_exhaustive_returns_the_table_minimum(table):
    ev, tab = table
    obj = make_objective(ev, "eudis", mode="eager", rng=0)
    result = make_optimiser("exhaustive").minimise(obj, rng=0)
    values = [e.eudis for e in tab]
    assert result.best_value == min(values)
    assert SPACE_500.flat(result.best_index) == int(np.argmin(values))
    assert result.n_evaluations == SPACE_500.size


@pytest.mark.parametrize("name", ["random", "sa", "sa-mutation", "sa-rl"])
def test_budget_is_respected_and_search_is_deterministic(table, name):
    ev, _ = table
    results = []
    for _ in range(2):
        obj = make_objective(ev, "ibe", mode="lazy", rng=3, sf_sample=10, max_evaluations=30)
        results.append(make_optimiser(name).minimise(obj, rng=42))
    a, b = results
    assert a.n_evaluations <= 30
    assert a.best_index == b.best_index and a.trace == b.trace
    assert all(step.value >= a.best_value for step in a.trace)
    phases = {s.phase for s in a.trace}
    assert phases <= {"random", "sa", "mutation", "rl"}
    if name == "sa-rl":
        assert "rl" in phases


def test_unknown_optimiser_lists_valid_names():
    with pytest.raises(InvalidInputError, match="sa-rl"):
        make_optimiser("genetic")
    with pytest.raises(InvalidInputError, match="t_start > t_end"):
        make_optimiser("sa", t_start=0.1, t_end=1.0)
