"""The paper's IBE as written (``ibe-paper``): sf over the whole index table, against the
sweep's ``ibe`` (sf from a 15-index sample charged to the budget)."""

from __future__ import annotations

import dataclasses

from conftest import narrow_k

from lfd_sim.bench import METHODS, run_cell
from lfd_sim.bench.methods import FULL_SUITE_ONLY, suite_methods
from lfd_sim.learning.search.criteria import TableStats, criterion_value
from lfd_sim.sim import load_case
from lfd_sim.studies.tables import ibe_table


def test_ibe_paper_takes_sf_over_the_whole_table_the_sf_study_computes():
    case = narrow_k(load_case("case2_obstacles"), 6)  # 5 x 5 x 5 = 125 indices
    paper = run_cell(case, 0, METHODS["ibe-paper"])
    sampled = run_cell(case, 0, METHODS["ibe"])
    # An independent path to the same table: the sf study's exhaustive IBE table.
    evaluator, table = ibe_table(case, 0)
    stats = TableStats.of(table)
    assert paper.learning["sf"] == stats.sf
    assert paper.learning["n_evaluations"] == evaluator.space.size == 125
    assert sampled.learning["n_evaluations"] < 125  # the budget bounds the sampled form
    # Its choice is a least literal IBE of that table, judged with the table's sf, or
    # SA-RL's best there (it searches the known table within the same rules).
    values = {
        ev.index: criterion_value("ibe", ev.n_components, ev.bic, ev.eudis, stats=stats)
        for ev in table
    }
    chosen = next(
        ev
        for ev in table
        if ev.n_components == paper.learning["n_components"]
        and ev.mu_noise == paper.learning["mu_noise_mm"]
        and ev.sigma_noise == paper.learning["sigma_noise_mm"]
    )
    assert values[chosen.index] == paper.learning["criterion_value"]
    assert values[chosen.index] <= sorted(values.values())[len(values) // 10]  # top 10 %


def test_ibe_paper_runs_in_the_full_suite_only_and_is_named_apart_from_ibe():
    assert "ibe-paper" in FULL_SUITE_ONLY
    assert METHODS["ibe-paper"] in suite_methods(full=True)
    assert METHODS["ibe-paper"] not in suite_methods()
    paper, sampled = METHODS["ibe-paper"], METHODS["ibe"]
    # The same method but for sf's scope, and the seeds it runs on (those of the sf study).
    assert paper.max_seeds == 10 and sampled.max_seeds is None
    assert dataclasses.replace(
        paper, name="ibe", sf_scope="sample", description="", max_seeds=None
    ) == dataclasses.replace(sampled, description="")
    assert "whole index table" in paper.description and "sample" in sampled.description
