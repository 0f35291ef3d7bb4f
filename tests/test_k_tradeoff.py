"""The K trade-off study: the fixed-K method fits its one K, the study runs and resumes
its sweep, tabulates it, and the report and figure read the table."""

from __future__ import annotations

import json

import pytest

from lfd_sim.bench.methods import fixed_k_method
from lfd_sim.bench.runner import run_cell
from lfd_sim.errors import InvalidInputError
from lfd_sim.report.data import K_TRADEOFF_DIR, K_TRADEOFF_FILE, read_k_tradeoff
from lfd_sim.report.k_tradeoff import chosen_ks, k_tradeoff_markdown
from lfd_sim.results.episodes import EPISODES_FILE, EpisodeResult
from lfd_sim.sim import load_case
from lfd_sim.studies.k_tradeoff import K_VALUES, k_tradeoff_study
from lfd_sim.viz.figures import k_tradeoff_figures


def test_a_fixed_k_method_fits_its_k_and_nothing_else():
    case = load_case("case1_conveyor")
    method = fixed_k_method(6)
    assert method.space(case).n_components == (6,) and method.space(case).size == 1
    result = run_cell(case, 0, method)
    assert result.learning["n_components"] == 6 and result.learning["n_evaluations"] == 1
    for bad in (0, 2.5, True):
        with pytest.raises(InvalidInputError):
            fixed_k_method(bad)  # type: ignore[arg-type]


def test_the_study_runs_resumes_and_tables_every_k(tmp_path):
    case = load_case("case1_conveyor")
    study = k_tradeoff_study(tmp_path, seeds=1, cases=(case,))
    assert study == read_k_tradeoff(tmp_path)
    assert study["k_values"] == list(K_VALUES) and study["seeds"] == 1
    rows = study["cases"]["case1_conveyor"]
    assert set(rows) == {str(k) for k in K_VALUES}
    assert all(r["n"] == 1 and r["successes"] in (0, 1) for r in rows.values())
    lines = (tmp_path / K_TRADEOFF_DIR / EPISODES_FILE).read_text().splitlines()
    assert len(lines) == len(K_VALUES)
    # Resumed: nothing runs again, the table is the same.
    assert k_tradeoff_study(tmp_path, seeds=1, cases=(case,)) == study
    assert len((tmp_path / K_TRADEOFF_DIR / EPISODES_FILE).read_text().splitlines()) == len(lines)
    assert json.loads((tmp_path / K_TRADEOFF_FILE).read_text()) == study

    def cell(method: str, k: int, discarded: bool = False) -> EpisodeResult:
        return EpisodeResult(
            "case1_conveyor",
            0,
            method,
            True,
            None,
            "",
            learning={"n_components": k},
            discarded=discarded,
        )

    chosen = chosen_ks(
        [cell("bic", 40), cell("bic", 60), cell("ibe", 3), cell("ibe", 50, discarded=True)],
        ["case1_conveyor"],
    )
    assert chosen == {"case1_conveyor": {"bic": 50.0, "ibe": 3.0}}
    text = "\n".join(k_tradeoff_markdown(study, chosen))
    assert "**case1_conveyor**" in text and "ibe 3, bic 50" in text
    assert text.count("\n| ") >= len(K_VALUES)
    (figure,) = k_tradeoff_figures(study, chosen, tmp_path)
    assert figure.name == "case1_conveyor_k_tradeoff.png" and figure.stat().st_size > 10_000
