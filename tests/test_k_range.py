"""The K range reaches past every method's choice: the count of cells at its upper bound,
and the rule held on the committed reproduction."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from lfd_sim.bench.methods import FULL_SUITE_ONLY, METHODS, suite_methods
from lfd_sim.learning import default_space
from lfd_sim.learning.learn import K_GRID, K_RANGE
from lfd_sim.report.data import Results
from lfd_sim.report.k_range import MAX_AT_BOUND, at_upper_bound, k_bound_markdown
from lfd_sim.results.episodes import EpisodeResult
from lfd_sim.sim import load_case, shipped_cases
from lfd_sim.task.spec import SearchSpec

RESULTS = Path(__file__).resolve().parents[1] / "benchmarks" / "reproduction"


def _cell(case: str, method: str, seed: int, k: int | None, discarded: bool = False):
    learning = {} if k is None else {"n_components": k}
    return EpisodeResult(case, seed, method, True, None, "", learning=learning, discarded=discarded)


def test_cells_at_the_upper_bound_are_counted_per_method():
    cells = [
        _cell("a", "bic", 0, 60),
        _cell("a", "bic", 1, 59),
        _cell("b", "bic", 0, 21),  # b's bound is 21
        _cell("a", "eudis", 0, 60),
        _cell("a", "eudis", 1, 60, discarded=True),  # a discarded draw chose nothing
        _cell("a", "dmp", 0, None),  # chooses no K
        _cell("c", "bic", 0, 60),  # a case without a known bound
    ]
    counts = at_upper_bound(cells, {"a": 60, "b": 21})
    assert counts == {"bic": (2, 3), "eudis": (1, 1)}
    table = "\n".join(k_bound_markdown(counts, [60, 21]))
    assert "K = 21, 60" in table
    assert "| bic | 2/3 = 66.7% | **no** (> 10%) |" in table


def test_the_rule_allows_exactly_its_share():
    cells = [_cell("a", "bic", s, 60 if s < 1 else 30) for s in range(10)]
    table = "\n".join(k_bound_markdown(at_upper_bound(cells, {"a": 60}), [60]))
    assert "| bic | 1/10 = 10.0% | yes |" in table


def test_learn_paths_default_grid_is_every_k_to_20_then_one_ratio_to_171():
    assert K_GRID[:19] == tuple(range(2, 21)) and K_RANGE == (2, 171)
    steps = np.array(K_GRID[18:], dtype=float)
    ratios = steps[1:] / steps[:-1]
    assert len(ratios) == 16 and np.all(np.abs(ratios - 5 ** (1 / 12)) < 0.035), ratios
    assert all(np.diff(K_GRID) > 0)
    # Fewer points than the grid's top: the grid stops at the number of points.
    demos = np.random.default_rng(0).normal(size=(2, 20, 2))
    assert default_space(demos).n_components == tuple(k for k in K_GRID if k <= 40)


def test_every_shipped_case_has_the_default_range():
    for case_id in shipped_cases():
        search = load_case(case_id).search
        assert (search.k_min, search.k_max) == (SearchSpec.k_min, SearchSpec.k_max), case_id


def test_only_the_full_suite_runs_the_costliest_methods():
    assert set(FULL_SUITE_ONLY) <= set(METHODS)
    assert suite_methods(full=True) == tuple(METHODS.values())
    assert [m.name for m in suite_methods()] == [m for m in METHODS if m not in FULL_SUITE_ONLY]


#: Methods whose choice the range binds on the committed cells, said in the report's K-bound
#: table: AIC's penalty (2 per parameter, against BIC's ln N, about 7 on these tables) keeps
#: its curve falling past K = 60 on 29 % of the full sweep's cells. Widening the range for
#: it alone would change every searching method's table, so the report states the bound.
BOUND_BY_THE_RANGE = ("aic",)


def test_on_the_committed_shipped_cases_only_the_stated_methods_sit_at_the_bound():
    results = Results(RESULTS)
    assert set(results.k_max) == set(shipped_cases())
    assert set(results.k_max.values()) == {SearchSpec.k_max}
    counts = at_upper_bound(results.episodes, results.k_max)
    assert {"bic", "eudis", "ibe", "gmr-bic", *BOUND_BY_THE_RANGE} <= set(counts)
    for method, (at, n) in counts.items():
        holds = at <= MAX_AT_BOUND * n
        assert holds == (method not in BOUND_BY_THE_RANGE), (method, at, n)
    table = "\n".join(k_bound_markdown(counts, [SearchSpec.k_max]))
    for method in BOUND_BY_THE_RANGE:
        assert f"| {method} | " in table and "**no**" in table


#: Methods the LASA protocol's grid (K to 171) still binds: none. On the grid to 100 the
#: rule failed for aic, lnk-bic, the literal IBE in m and gmr-bic (25-76 % of their fits at
#: 100); the grid reaches 171 because the protocol's own AIC search on the grid's rule
#: continued to 256 chose at most 171 (learning/learn.py's K_GRID says so before the run).
BOUND_ON_LASA: tuple[str, ...] = ()


def test_on_the_committed_lasa_protocol_only_the_stated_methods_sit_at_the_bound():
    import json

    from lfd_sim.report.evaluation import read_evaluation

    summary = read_evaluation(RESULTS / "datasets" / "lasa")
    assert summary is not None and summary["k_values"] == list(K_GRID)
    counts = {m: e["k_at_bound"] for m, e in summary["methods"].items() if e["k_at_bound"]}
    # Not vacuous: the grid's top is reached, by AIC at least, yet within the rule.
    assert set(BOUND_ON_LASA) <= set(counts) and counts["aic"][0] > 0
    for method, (at, n) in counts.items():
        holds = at <= MAX_AT_BOUND * n
        assert holds == (method not in BOUND_ON_LASA), (method, at, n)
    reach = json.loads((RESULTS / "datasets" / "lasa" / "reach.json").read_text())
    assert reach["grid_top"] == K_RANGE[1] and reach["shapes"] == summary["shapes"]
