"""Paired verdicts: the tests against independent reference implementations, the ranking
rule's properties, and the rule on the committed results (no shared rank 1 that a paired
test separates; a slow replay below the learners)."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy import stats

from lfd_sim.baselines.trivial import TRIVIAL_LEARNERS
from lfd_sim.bench.methods import METHODS
from lfd_sim.report.leaderboard import dataset_markdown, dataset_rows, leaderboard
from lfd_sim.results.episodes import EpisodeResult, load_results
from lfd_sim.results.paired import REFERENCE_LEARNERS, compare
from lfd_sim.results.summary import summarise, summary_markdown
from lfd_sim.statistics import (
    PAIRED_ALPHA,
    holm,
    mcnemar_two_sided,
    median_interval,
    paired_difference,
)

ROOT = Path(__file__).resolve().parents[1]
REPRODUCTION = ROOT / "benchmarks" / "reproduction"


def _binomial_two_sided(k: int, n: int) -> float:
    """The exact two-sided binomial test at 1/2, by hand (the reference)."""
    tail = sum(math.comb(n, i) for i in range(min(k, n - k) + 1)) / 2**n
    return min(1.0, 2 * tail) if 2 * k != n else 1.0


def _holm_reference(p: list[float]) -> list[float]:
    order = sorted(range(len(p)), key=lambda i: p[i])
    out, running = [0.0] * len(p), 0.0
    for rank, i in enumerate(order):
        running = max(running, min(1.0, (len(p) - rank) * p[i]))
        out[i] = running
    return out


@settings(max_examples=60, deadline=None)
@given(st.lists(st.tuples(st.integers(-5, 5), st.integers(-5, 5)), min_size=1, max_size=40))
def test_the_sign_test_is_the_exact_binomial_on_the_pairs_that_differ(pairs):
    a = [float(x) for x, _ in pairs]
    b = [float(y) for _, y in pairs]
    d = paired_difference(a, b)
    assert d is not None
    lower, higher = sum(x < y for x, y in pairs), sum(x > y for x, y in pairs)
    assert (d.a_lower, d.b_lower, d.n) == (lower, higher, len(pairs))
    expected = 1.0 if lower + higher == 0 else _binomial_two_sided(lower, lower + higher)
    assert d.p == pytest.approx(expected, rel=1e-9)
    assert d.median == float(np.median(np.subtract(a, b)))
    assert d.low <= d.median <= d.high


@settings(max_examples=40, deadline=None)
@given(st.integers(0, 30), st.integers(0, 30))
def test_mcnemar_is_the_exact_binomial_on_the_discordant_cells(a_only, b_only):
    n = a_only + b_only
    expected = 1.0 if n == 0 else _binomial_two_sided(a_only, n)
    assert mcnemar_two_sided(a_only, b_only) == pytest.approx(expected, rel=1e-9)


@pytest.mark.parametrize("n", [6, 7, 12, 25, 49, 50, 250])
def test_the_medians_interval_is_scipys_order_statistics_even_with_ties(n):
    rng = np.random.default_rng(n)
    for _ in range(3):
        v = np.round(rng.normal(size=n), 1)  # ties, as cycle times on a 10 ms grid have
        ci = stats.quantile_test(v, q=float(np.median(v)), p=0.5).confidence_interval(0.95)
        assert median_interval(v) == (float(ci.low), float(ci.high))


def test_holm_is_the_step_down_correction():
    p = [0.01, 0.04, 0.03, 0.2, 0.0001, 0.049]
    assert holm(p) == pytest.approx(_holm_reference(p))
    assert holm([]) == []


def _cell(case: str, seed: int, method: str, success: bool, cycle: float, **kw) -> EpisodeResult:
    return EpisodeResult(
        case=case,
        seed=seed,
        method=method,
        success=success,
        reason=kw.pop("reason", None if success else "collision"),
        detail="",
        metrics={"cycle_time_s": cycle, "heldout_dtw_mm": kw.pop("dtw", 10.0)},
        learning=kw.pop("learning", {}),
    )


def _suite(seeds: int = 20) -> list[EpisodeResult]:
    """fast beats slow on cycle time in every seed; replay succeeds as often at +60 %;
    weak fails half the seeds; tie matches fast cell for cell."""
    cells = []
    for s in range(seeds):
        base = 12.0 + 0.01 * s
        cells += [
            _cell("c", s, "fast", True, base),
            _cell("c", s, "tie", True, base),
            _cell("c", s, "slow", True, base + 0.3),
            _cell("c", s, "replay", True, base * 1.6, learning={"learner": "mean-demo"}),
            _cell("c", s, "weak", s % 2 == 0, base - 1.0),
        ]
    return cells


def test_the_rule_ranks_a_faster_path_above_a_slower_one_at_equal_success():
    c = compare(_suite())
    assert c.ranks == {"fast": 1, "tie": 1, "slow": 3, "replay": 4, "weak": 5}
    assert c.pair("fast", "slow").better == "fast" and not c.pair("fast", "slow").success_differs
    assert c.pair("fast", "tie").better is None  # equal in every cell
    # weak is faster where it succeeds, but fails 10 of 20: success decides.
    weak = c.pair("weak", "replay")
    assert weak.success_differs and weak.better == "replay"
    assert c.references == {"replay"} and c.label("replay") == "replay (reference)"
    # A failed episode's time is no cycle: weak's pairs use its 10 successes only.
    assert c.pair("fast", "weak").cycle.n == 10


def test_a_method_whose_learner_raised_is_listed_apart_not_ranked():
    cells = _suite() + [_cell("c", s, "broken", False, 5.0, reason="error") for s in range(20)]
    c = compare(cells)
    assert "broken" not in c.ranks and c.broken == {"broken": 20}
    text = summary_markdown(summarise(cells))
    assert "not ranked, their learner raised: broken (20 cells in error)" in text
    assert "| - | broken (learner raised in 20 cells) |" in text


def test_the_summary_takes_cycle_time_over_successes_and_ranks_by_the_rule():
    s = summarise(_suite())
    weak = s["cases"]["c"]["weak"]
    assert weak["metrics"]["cycle_time_s"] == pytest.approx(
        np.median([11.0 + 0.01 * k for k in range(0, 20, 2)])
    )
    text = summary_markdown(s)
    assert "- **c**: rank 1: fast 20/20" in text and "tie 20/20" in text
    assert "| 4 | replay (reference) |" in text
    assert "pairs separated by the paired rule" in text


@settings(max_examples=25, deadline=None)
@given(
    st.lists(
        st.lists(st.tuples(st.booleans(), st.integers(0, 20)), min_size=8, max_size=8),
        min_size=2,
        max_size=5,
    )
)
def test_better_is_antisymmetric_and_rank_one_is_never_separated(methods):
    cells = [
        _cell("c", s, f"m{i}", ok, 12.0 + 0.1 * t)
        for i, seeds in enumerate(methods)
        for s, (ok, t) in enumerate(seeds)
    ]
    c = compare(cells)
    for p in c.pairs:
        assert p.better in (None, p.a, p.b)
        loser = None if p.better is None else (p.b if p.better == p.a else p.a)
        if loser is not None:
            assert c.ranks[loser] > 1
    best = c.best()
    assert best  # someone is never beaten: the relation has no cycle of length 2
    for i, a in enumerate(best):
        for b in best[i + 1 :]:
            assert c.pair(a, b).better is None


def test_the_reference_learners_are_the_trivial_baselines():
    assert set(REFERENCE_LEARNERS) == set(TRIVIAL_LEARNERS)


@pytest.fixture(scope="module")
def committed() -> list[EpisodeResult]:
    return load_results(REPRODUCTION / "episodes.jsonl")[0]


def test_on_the_committed_results_rank_1_is_never_shared_across_a_separating_test(committed):
    tables = [committed] + [
        [r for r in committed if r.case == case] for case in sorted({r.case for r in committed})
    ]
    for cells in tables:
        c = compare(cells)
        best = c.best()
        for i, a in enumerate(best):
            for b in best[i + 1 :]:
                p = c.pair(a, b)
                assert not p.success_differs and not p.cycle_differs, (a, b)
    # The mean of the demonstrations succeeds as often as the DMP; their paired cycle times
    # separate them, so they do not share a rank.
    pooled = compare(committed)
    assert pooled.ranks["mean-demo"] > pooled.ranks["dmp"]
    assert not pooled.pair("dmp", "mean-demo").success_differs
    assert pooled.pair("dmp", "mean-demo").cycle_p_holm < PAIRED_ALPHA


def test_the_leaderboard_has_intervals_and_the_pair_matrix(committed):
    board = leaderboard([REPRODUCTION], {REPRODUCTION: committed})
    rows = board["suites"][0]["rows"]
    for r in rows:
        if r["median_cycle_time_s"] is not None:
            low, high = r["median_cycle_time_s_ci95"]
            assert low <= r["median_cycle_time_s"] <= high
    # The methods run on seeds 0-9 only (max_seeds) are not ranked on all 50; they come
    # last, unranked, and the common table ranks everyone on the cells they share.
    ranked = [r for r in rows if r["rank"] is not None]
    partial = {m.label for m in METHODS.values() if m.max_seeds is not None}
    assert {r["method"] for r in rows[len(ranked) :]} == partial
    assert [r["rank"] for r in ranked] == sorted(r["rank"] for r in ranked)
    assert {r["method"] for r in rows if r["reference"]} == set(REFERENCE_LEARNERS)
    n = len(ranked)
    assert len(board["suites"][0]["pairs"]["pairs"]) == n * (n - 1) // 2
    common = board["suites"][0]["common"]["rows"]
    assert {r["method"] for r in common} == {r["method"] for r in rows}
    assert all(r["rank"] is not None for r in common)


def test_a_dataset_of_one_shape_ranks_nothing():
    summary = {
        "shapes": ["only"],
        "methods": {
            m: {
                "shapes": 1,
                "failed_shapes": [],
                "dtw_mm": {"mean": v, "ci95": [v, v]},
                "frechet_mm": {"mean": v, "ci95": [v, v]},
                "sea_xy_mm2": {"mean": v, "ci95": [v, v]},
            }
            for m, v in (("a", 1.0), ("b", 2.0))
        },
    }
    rows = dataset_rows(summary)
    assert [r["rank"] for r in rows] == [None, None]
    assert "Not ranked" in "\n".join(dataset_markdown({"rows": rows}))


def test_a_method_on_fewer_cells_is_ranked_only_where_every_method_has_cells(tmp_path):
    # a and b on 20 seeds, c on the first 5 only: c is not ranked on the 20 (5 pairs
    # separate nothing, so it would tie at the top); the leaderboard ranks everyone on
    # the 5 seeds all three share.
    cells = [_cell("k", s, "a", True, 10.0) for s in range(20)]
    cells += [_cell("k", s, "b", s < 4, 12.0) for s in range(20)]
    cells += [_cell("k", s, "c", True, 9.0) for s in range(5)]
    table = compare(cells)
    assert set(table.ranks) == {"a", "b"} and table.partial == {"c": 5}
    assert table.ranks["a"] < table.ranks["b"]
    assert all("c" not in (p.a, p.b) for p in table.pairs)
    lines = (json.dumps(r.to_dict()) + "\n" for r in cells)
    (tmp_path / "episodes.jsonl").write_text("".join(lines))
    (suite,) = leaderboard([tmp_path])["suites"]
    assert [r["rank"] for r in suite["rows"] if r["method"] == "c"] == [None]
    assert suite["common"]["cells"] == 5 and suite["common"]["seeds"] == [0, 1, 2, 3, 4]
    assert {r["method"] for r in suite["common"]["rows"]} == {"a", "b", "c"}
    # No method on every cell: none is partial, all are ranked on what they share.
    disjoint = [_cell("k", 0, "a", True, 1.0), _cell("k", 1, "b", True, 1.0)]
    assert compare(disjoint).partial == {} and set(compare(disjoint).ranks) == {"a", "b"}
