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


#: Demo sets for the search study: several, because one set's landscape can flatter one
#: optimiser (on seed 7 alone SA-RL scores 95 % and SA 70 %, on seed 3 both 78 %).
STUDY_DEMO_SEEDS = (1, 2, 3, 4, 5, 6, 7)


def _demos(seed: int):
    from conftest import PICK_PLACE_VIA

    from lfd_sim.learning import synthetic_demonstrations

    return synthetic_demonstrations(PICK_PLACE_VIA, 5, seed)[0]


@pytest.fixture(scope="module")
def table(trembling_demos):
    ev = IndexEvaluator(trembling_demos, SPACE_500, seed=0)
    return ev, ev.evaluate_all(n_jobs=2)


@pytest.fixture(scope="module")
def study_tables():
    out = []
    for seed in STUDY_DEMO_SEEDS:
        ev = IndexEvaluator(_demos(seed), SPACE_500, seed=0)
        out.append((ev, ev.evaluate_all(n_jobs=2)))
    return out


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


def test_sa_rl_beats_sa_at_15_percent_of_the_space(study_tables):
    # Measured with these defaults (hits of 100 per demo set, seeds 1-7), on the tables of
    # the unit-equivariant fit (FIT_VERSION 2):
    #   SA-RL 90 89 79 67 99 95 92 (87.3 %), SA 82 80 83 74 73 74 74 (77.1 %).
    # Table 1's reward 1/IBE instead of the unit-free one gives 91 89 79 67 99 95 92: the
    # reward's form does not matter here. The 95 % target is reached on 2 of the 7 sets.
    sarl, sa = [], []
    for ev, tab in study_tables:
        hits, mean_evals = _success_rate(ev, tab, "sa-rl")
        assert mean_evals <= BUDGET
        sarl.append(hits)
        sa.append(_success_rate(ev, tab, "sa")[0])
    print(f"SA-RL {sarl}, SA {sa}")
    n = RUNS * len(study_tables)
    assert sum(sarl) / n >= 0.85
    assert sum(sa) / n <= sum(sarl) / n - 0.10
    assert min(sarl) >= 65


def test_exhaustive_returns_the_table_minimum(table):
    ev, tab = table
    obj = make_objective(ev, "eudis", mode="eager", rng=0)
    result = make_optimiser("exhaustive").minimise(obj, rng=0)
    values = [e.eudis for e in tab]
    assert result.best_value == min(values)
    assert SPACE_500.flat(result.best_index) == int(np.argmin(values))
    assert result.n_evaluations == SPACE_500.size


def test_the_polish_reaches_95_percent_on_every_demo_set(study_tables):
    # Measured (polish version 2, hits of 100 per demo set, seeds 1-7):
    #   SA-RL + polish 100 100 100 95 100 100 98 (99.0 %), SA-RL 90 89 79 67 99 95 92.
    # Version 1 (axis scans only) scored 642/700 and fell below SA-RL on 4 of the 7 sets.
    polished, sarl = [], []
    for ev, tab in study_tables:
        hits, mean_evals = _success_rate(ev, tab, "sa-rl-polish")
        assert mean_evals <= BUDGET
        polished.append(hits)
        sarl.append(_success_rate(ev, tab, "sa-rl")[0])
    print(f"SA-RL + polish {polished}, SA-RL {sarl}")
    assert min(polished) >= 95
    assert all(p >= q for p, q in zip(polished, sarl, strict=True))


def test_the_polish_scans_the_k_window_and_the_noise_plane_at_the_best_index(table):
    ev, _ = table
    # Lazy without a budget: SA-RL to its last temperature, then the polish.
    obj = make_objective(ev, "ibe", mode="lazy", rng=0, sf_sample=15)
    result = make_optimiser("sa-rl-polish").minimise(obj, rng=5)
    best = result.best_index
    seen = {s.index for s in result.trace} | set(obj.reference)
    n_mu, n_sigma, n_k = SPACE_500.shape
    plane = {(i, j, best[2]) for i in range(n_mu) for j in range(n_sigma)}
    window = {(best[0], best[1], k) for k in range(max(0, best[2] - 2), min(n_k, best[2] + 3))}
    assert plane | window <= seen
    assert "polish" in {s.phase for s in result.trace}


@pytest.mark.parametrize("name", ["random", "sa", "sa-mutation", "sa-rl", "sa-rl-polish"])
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
    assert phases <= {"random", "sa", "mutation", "rl", "polish"}
    if name == "sa-rl":
        assert "rl" in phases


def test_unknown_optimiser_lists_valid_names():
    with pytest.raises(InvalidInputError, match="sa-rl"):
        make_optimiser("genetic")
    with pytest.raises(InvalidInputError, match="t_start > t_end"):
        make_optimiser("sa", t_start=0.1, t_end=1.0)
