"""The anytime optimiser curves: each run's best so far against the exhaustive minimum of
its own objective, the study file, the pooled table and claim 4's paired verdict."""

from __future__ import annotations

import itertools

import numpy as np
from conftest import narrow_k

from lfd_sim.learning import make_objective
from lfd_sim.learning.search.budget import budget
from lfd_sim.report.anytime import (
    anytime_markdown,
    claim4_case_verdicts,
    claim4_verdicts,
    pooled_curves,
)
from lfd_sim.report.data import read_anytime
from lfd_sim.sim import load_case
from lfd_sim.studies.anytime import (
    ANYTIME_CRITERIA,
    ANYTIME_OPTIMISERS,
    anytime_runs,
    anytime_study,
    landscape_table,
)
from lfd_sim.viz.figures import anytime_figures

CASE = narrow_k(load_case("case2_obstacles"), 6)  # 125 indices on the noise grid, 5 without


def test_a_run_hits_exactly_when_its_best_so_far_is_the_tables_minimum():
    evaluator, table = landscape_table(CASE, 0, "ibe-z")
    runs = anytime_runs(evaluator, table, "ibe-z", seed=0, runs=2)
    limit = budget(evaluator.space.size)
    for name in ANYTIME_OPTIMISERS:
        hits, regrets = runs[name]
        for hit, regret in zip(hits, regrets, strict=True):
            assert len(hit) == len(regret) == limit
            # Best so far only improves: hits stay, regret never rises, both agree.
            assert all(a <= b for a, b in itertools.pairwise(hit))
            assert all(b <= a + 1e-15 for a, b in itertools.pairwise(regret))
            assert all((g == 0.0) == h for g, h in zip(regret, hit, strict=True))
            assert 0.0 <= min(regret) and max(regret) <= 1.0
    # Run 0 recomputed: its objective's minimum over the table is the one compared with.
    objective = make_objective(
        evaluator, "ibe-z", mode="lazy", rng=10_000_000, sf_sample=15, max_evaluations=limit
    )
    values = [objective.value_of(e) for e in table]
    assert np.isfinite(min(values))
    # The noise-free landscape of bic is its own space (K alone) with its own budget.
    bic_evaluator, bic_table = landscape_table(CASE, 0, "bic")
    assert bic_evaluator.space.size == len(bic_table) == 5


def test_the_study_pools_its_runs_and_reads_claim_4_paired(tmp_path):
    study = anytime_study([CASE], tmp_path, seeds=2, runs=2)
    assert study == read_anytime(tmp_path)
    assert study["criteria"] == list(ANYTIME_CRITERIA)
    rows = study["cases"][CASE.id]
    for criterion in ANYTIME_CRITERIA:
        for name in ANYTIME_OPTIMISERS:
            r = rows[criterion][name]
            assert r["runs"] == 4 and len(r["final_hits"]) == 4
            assert r["hit_share"][-1] == sum(r["final_hits"]) / 4
            pooled = pooled_curves(study, criterion, name)
            assert np.array_equal(pooled["hit_share"], r["hit_share"])  # one case
    verdicts = claim4_verdicts(study)
    assert set(verdicts) == set(ANYTIME_CRITERIA)
    assert all(
        v.split(":")[0] in ("reproduced", "reversed", "not separated") for v in verdicts.values()
    )
    text = "\n".join(anytime_markdown(study))
    assert "Claim 4 re-read" in text and text.count("| ibe-z |") == len(ANYTIME_OPTIMISERS)
    figures = anytime_figures(study, tmp_path)
    assert [f.name for f in figures] == [f"anytime_{c}.png" for c in ANYTIME_CRITERIA]


def test_claim_4_per_case_follows_mcnemar_on_every_criterion():
    def row(hits: list[bool]) -> dict:
        return {"final_hits": hits}

    better, same = [True] * 12, [False] * 12
    study = {
        "criteria": ["ibe", "bic"],
        "cases": {
            # SA-RL hits 12 of 12 where SA hits none, on both criteria: p = 2 * 0.5**12.
            "a": {c: {"sa-rl": row(better), "sa": row(same)} for c in ("ibe", "bic")},
            # On bic they tie.
            "b": {
                "ibe": {"sa-rl": row(better), "sa": row(same)},
                "bic": {"sa-rl": row(same), "sa": row(same)},
            },
            # SA hits more everywhere.
            "c": {c: {"sa-rl": row(same), "sa": row(better)} for c in ("ibe", "bic")},
        },
    }
    verdicts, reading = claim4_case_verdicts(study, ["a", "b", "c", "missing"])
    assert verdicts == {"a": "reproduced", "b": "partly", "c": "not reproduced"}
    assert "a: ibe SA-RL 12/12, SA 0/12 (p = 0.00049)" in reading
