"""The report's seed-by-seed table of the paper's IBE as written against the sweep's, and
the rank correlation it reads (scipy's)."""

from __future__ import annotations

from types import SimpleNamespace

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy import stats

from lfd_sim.errors import InvalidInputError
from lfd_sim.report.tables import ibe_forms_table
from lfd_sim.results.episodes import EpisodeResult
from lfd_sim.statistics import rank_correlation


@settings(max_examples=40, deadline=None)
@given(st.lists(st.tuples(st.integers(0, 9), st.integers(0, 9)), min_size=3, max_size=30))
def test_rank_correlation_is_scipys_spearman(pairs):
    x, y = [float(a) for a, _ in pairs], [float(b) for _, b in pairs]
    got = rank_correlation(x, y)
    if len(set(x)) < 2 or len(set(y)) < 2:
        assert got is None
    else:
        want = stats.spearmanr(x, y)
        assert got == pytest.approx((want.statistic, want.pvalue))


def test_rank_correlation_refuses_unpaired_samples():
    with pytest.raises(InvalidInputError, match="not paired"):
        rank_correlation([1.0, 2.0, 3.0], [1.0, 2.0])
    assert rank_correlation([1.0, 2.0], [2.0, 1.0]) is None


def _cell(method: str, seed: int, sf: float, k: int, ok: bool) -> EpisodeResult:
    learning = {"sf": sf, "n_components": k, "criterion": "ibe"}
    return EpisodeResult("c", seed, method, ok, None if ok else "missed_box", "", learning=learning)


def test_the_table_pairs_the_two_forms_seed_by_seed_and_reads_ks_order():
    cells = {
        # K rises with the sampled sf on every one of ibe's 6 seeds: Spearman 1.
        "ibe": [_cell("ibe", s, 0.5 * (s + 1), 2 + s, True) for s in range(6)],
        "ibe-paper": [_cell("ibe-paper", s, 0.4, 2, s % 2 == 0) for s in range(3)],
    }
    results = SimpleNamespace(get=lambda case, method: cells.get(method, []) if case == "c" else [])
    lines = ibe_forms_table(results, ["c", "other"])
    assert lines[2:5] == [
        "| c | 0 | 0.5 | 2 | success | 0.4 | 2 | success |",
        "| c | 1 | 1 | 3 | success | 0.4 | 2 | missed_box |",
        "| c | 2 | 1.5 | 4 | success | 0.4 | 2 | success |",
    ]
    assert "c: ibe's K against its sampled sf over its 6 seeds, Spearman 1.00" in lines[-2]
    assert ibe_forms_table(SimpleNamespace(get=lambda case, method: []), ["c"]) == []
