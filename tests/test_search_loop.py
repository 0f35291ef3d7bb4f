"""The search's own loop: golden traces, the pieces it precomputes, and the optimiser
study's independence of its worker count.

The SA / SA-RL / polish loops run thousands of steps a search, most of them over indices
already charged, so they read precomputed board moves, a charged-value lookup by index and
a running least value, and build their trace only when it is read. None of that may change
a single draw or decision: the golden digest below was computed with the loops as they were
before (commit a7624b5), on an analytic landscape with infeasible indices, and every
optimiser's whole result (best index and value, evaluations, every trace step) must still
hash to it.

Platform: the digest holds on any numerical platform that draws numpy's Generator streams
and Python's ``math.exp`` alike (the landscape uses neither BLAS nor numpy's SIMD loops; the
annealing's acceptance reads ``math.exp``, glibc's on Linux, the same bits on every x86-64
CPU tried, pinned or not). A libm that rounds ``exp`` otherwise would fail it.
"""

from __future__ import annotations

import hashlib
import json
import math
from types import SimpleNamespace

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from lfd_sim.errors import BudgetExhausted, SearchSpaceError
from lfd_sim.learning import (
    OPTIMISERS,
    IndexEvaluator,
    SearchSpace,
    TraceStep,
    make_objective,
    make_optimiser,
)
from lfd_sim.learning.search.criteria import Criterion
from lfd_sim.learning.search.optimisers.sarl import ACTIONS, board_moves

#: The shipped cases' grid shape: 5 mu_noise x 5 sigma_noise x K 2..60.
SPACE = SearchSpace(
    mu_noise=np.linspace(-1.0, 1.0, 5),
    sigma_noise=np.linspace(0.0, 4.0, 5),
    n_components=range(2, 61),
)

#: sha256 of the results below under the search of a7624b5 (before its loops were sped up).
GOLDEN = "20f398453d0ae68e4ec963f5c4abdd0421a97c6e557dc59e185e1ca6232fc87a"


class Landscape:
    """An evaluator without fits: the criterion reads the index alone."""

    space = SPACE
    clearance = None

    def evaluate(self, index):
        return SimpleNamespace(index=tuple(int(v) for v in index))

    def evaluate_many(self, indices, n_jobs=1):
        return [self.evaluate(idx) for idx in indices]


def _value(ev, stats) -> float:
    """A bowl around (2, 1, K = 39) with hashed bumps and an infeasible lattice; exact
    arithmetic (no libm), so the digest does not depend on the platform's math library."""
    i, j, k = ev.index
    if (i + 2 * j + 3 * k) % 17 == 0:
        return math.inf
    bumps = ((i * 7919 + j * 104729 + k * 1299709) % 97) / 97
    return (k - 37) ** 2 / 50 + abs(i - 2) + (j - 1) ** 2 / 4 + 3 * bumps


LANDSCAPE = Criterion("landscape", _value)


def _objective(seed: int, budget: int | None):
    return make_objective(
        Landscape(), LANDSCAPE, mode="lazy", rng=100 + seed, sf_sample=15, max_evaluations=budget
    )


def test_every_optimiser_reproduces_its_golden_trace():
    rows = []
    for name in OPTIMISERS:
        for seed in range(1 if name == "exhaustive" else 4):
            budget = None if name == "exhaustive" else 222
            result = make_optimiser(name).minimise(_objective(seed, budget), rng=seed)
            rows.append(json.dumps(result.to_dict(), sort_keys=True))
    assert hashlib.sha256("\n".join(rows).encode()).hexdigest() == GOLDEN


def test_the_trace_is_built_once_and_numbers_its_steps():
    result = make_optimiser("sa-rl").minimise(_objective(0, 222), rng=0)
    trace = result.trace
    assert trace is result.trace  # cached
    assert len(trace) == len(result.steps) > 1000  # ~500 temperatures x 12 looks
    assert [s.step for s in trace] == list(range(len(trace)))
    assert all(isinstance(s, TraceStep) for s in trace)
    assert {s.phase for s in trace} == {"sa", "rl"}
    # best_value is the running minimum of the values looked at, after the sample's.
    sample_best = min(_value(SimpleNamespace(index=i), None) for i in _objective(0, 222).reference)
    running = sample_best
    for s in trace:
        running = min(running, s.value)
        assert s.best_value == running
    assert result.best_value == trace[-1].best_value
    assert any(not s.accepted for s in trace) and any(s.accepted for s in trace)


@pytest.mark.parametrize("n_rows,n_cols", [(2, 2), (2, 5), (5, 2), (3, 4), (5, 5)])
def test_board_moves_are_exactly_the_moves_that_stay_on_the_board(n_rows, n_cols):
    table = board_moves(n_rows, n_cols)
    assert len(table) == n_rows and all(len(row) == n_cols for row in table)
    for r in range(n_rows):
        for c in range(n_cols):
            for a, (dr, dc) in enumerate(ACTIONS):
                on_board = 0 <= r + dr < n_rows and 0 <= c + dc < n_cols
                assert (a in table[r][c]) == on_board
            assert list(table[r][c]) == sorted(table[r][c])  # Table 1's order


@settings(max_examples=40, deadline=None)
@given(st.lists(st.integers(0, SPACE.size - 1), min_size=1, max_size=60))
def test_charged_values_read_back_as_the_checked_path_gives_them(flats):
    objective = _objective(0, None)
    for flat in flats:
        index = SPACE.unflat(flat)
        value = objective(index)
        # The same value by a tuple of numpy integers and by a list (the checked path).
        assert objective(tuple(np.int64(v) for v in index)) == value
        assert objective(list(index)) == value
    known = objective.known_values()
    finite = known[np.isfinite(known)]
    least = objective.least_finite_value
    assert (least is None) == (finite.size == 0)
    if least is not None:
        assert least == finite.min()
    assert objective.n_evaluations == len(set(flats) | {SPACE.flat(i) for i in objective.reference})


def test_the_lookup_keeps_the_grid_check_and_the_budget():
    objective = _objective(0, 16)  # the 15-index sample and one more
    with pytest.raises(SearchSpaceError):
        objective((0, 0, SPACE.shape[2]))
    with pytest.raises(SearchSpaceError):
        objective((-1, 0, 0))
    fresh = next(i for i in SPACE.indices() if i not in objective.reference)
    objective(fresh)
    objective(fresh)  # charged: free again
    other = next(i for i in SPACE.indices() if i not in objective.reference and i != fresh)
    with pytest.raises(BudgetExhausted):
        objective(other)


def test_the_optimiser_study_does_not_depend_on_its_workers(trembling_demos, monkeypatch):
    from lfd_sim.studies import optimisers as study

    space = SearchSpace(mu_noise=[-1.0, 0.0, 1.0], sigma_noise=[0.0, 2.0], n_components=range(2, 9))
    evaluator = IndexEvaluator(trembling_demos, space, seed=3)
    table = evaluator.evaluate_all()
    monkeypatch.setattr(study, "ibe_table", lambda case, seed, n_jobs, cache: (evaluator, table))
    one = study.study_case(None, runs=5, n_jobs=1)  # type: ignore[arg-type]
    two = study.study_case(None, runs=5, n_jobs=2)  # type: ignore[arg-type]
    assert one == two
    assert set(one) == set(OPTIMISERS)
    assert one["exhaustive"]["hits"] == 1 and one["sa-rl"]["runs"] == 5
