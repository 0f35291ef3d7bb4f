"""The typed learning record: it reads every committed result and writes it back exactly."""

from __future__ import annotations

import json
import math
from pathlib import Path

import pytest

from lfd_sim.baselines.trivial import TRIVIAL_LEARNERS
from lfd_sim.bench import METHODS
from lfd_sim.bench.methods import suite_methods
from lfd_sim.errors import ResultsFileError
from lfd_sim.results.records import AxisValues, LearningRecord, PathCurvature, SearchRecord
from lfd_sim.task.spec import SearchSpec

RESULTS = Path(__file__).resolve().parents[1] / "benchmarks" / "reproduction"
#: The learners that choose K by their own rule, outside the (noise, K) search.
OWN_K = ("gmr-bic", "dp-gmm", "cv-ll")


def _committed():
    for name in (
        "episodes.jsonl",
        "min-jerk/episodes.jsonl",
        "difficulty/episodes.jsonl",
        "generalisation/episodes.jsonl",
    ):
        for line in (RESULTS / name).read_text().splitlines():
            yield json.loads(line)


def test_every_committed_learning_record_round_trips_exactly():
    n = 0
    for row in _committed():
        record = LearningRecord.from_dict(row["learning"])
        assert record.to_dict() == row["learning"], (row["case"], row["method"], row["seed"])
        assert record.extra == {}
        if not row["learning"]:  # failed before learning (the demonstrations, in a study)
            assert not row["success"] and record == LearningRecord()
        elif row["method"] == "dmp":
            assert record.search is None and record.n_weights_per_dim == 20
        elif row["method"] in (*TRIVIAL_LEARNERS, "promp", *OWN_K):
            assert record.search is None and record.learner == row["method"]
            assert record.criterion is None
            # A discarded draw (every method failed before the carry: the start offset's
            # cut-in meets the machine) ends before the path's variance is measured.
            assert record.variance is not None or row.get("discarded"), (row["case"], row["seed"])
            if row["method"] == "promp":
                assert record.n_weights_per_dim == 20
            # The model-selection baselines' own K, from the case's range (2 to 60).
            assert (record.n_components is not None) == (row["method"] in OWN_K)
            if record.n_components is not None:
                assert SearchSpec.k_min <= record.n_components <= SearchSpec.k_max
        else:
            assert record.search is not None and record.criterion is not None
        n += 1
    # The full sweep (every method, those with max_seeds on their first seeds only), the
    # min-jerk sweep (10 seeds x 5 cases x its 5 methods), the difficulty study (68 case
    # levels of the paper's cases and 2 routes layouts x 4 levels, x 10 seeds) and the
    # generalisation suite (100 layouts x 2 seeds), these two of every method but the full
    # suite's own (methods.FULL_SUITE_ONLY).
    full = sum(5 * min(50, m.max_seeds or 50) for m in METHODS.values())
    others = len(suite_methods())
    assert n == full + 10 * 5 * 5 + (680 + 2 * 4 * 10) * others + 200 * others


def test_a_record_of_a_failure_before_learning_writes_nothing():
    assert LearningRecord().to_dict() == {}
    assert LearningRecord.from_dict({}) == LearningRecord()


def test_the_dmp_and_plugin_records_name_no_criterion():
    dmp = LearningRecord(n_weights_per_dim=20, variance=AxisValues(1.0, 2.0, 3.0))
    assert dmp.to_dict() == {
        "criterion": None,
        "n_weights_per_dim": 20,
        "variance_x_mm2": 1.0,
        "variance_y_mm2": 2.0,
        "variance_z_mm2": 3.0,
    }
    plugin = LearningRecord(learner="mypkg:Learner")
    assert plugin.to_dict() == {"criterion": None, "learner": "mypkg:Learner"}


def test_ibe_first_term_and_unknown_keys():
    search = SearchRecord(
        index=(2, 1, 5),
        mu_noise_mm=0.0,
        sigma_noise_mm=1.0,
        n_components=7,
        bic=3.0e4,
        eudis_mm=2.5,
        log_likelihood=-1.0e4,
        converged=True,
        clearance_m=None,
        criterion_value=10.0,
        feasible=True,
        sf=120.0,
        n_evaluations=75,
        space_size=500,
        budget_exhausted=True,
    )
    curvature = PathCurvature(1.0, 2.0, 3.0, 4.0, 5.0, 6.0)
    record = LearningRecord(criterion="ibe", search=search, curvature=curvature)
    assert record.ibe_first_term_mm == pytest.approx(math.log(7) * 3.0e4 / 120.0)
    data = {**record.to_dict(), "future_key_mm": 1.5}
    again = LearningRecord.from_dict(data)
    assert again.extra == {"future_key_mm": 1.5} and again.to_dict() == data
    assert data["index"] == [2, 1, 5] and data["reproduced_curvature_xz_max_per_m"] == 6.0


def test_a_malformed_record_is_a_clear_error():
    with pytest.raises(ResultsFileError, match="malformed"):
        LearningRecord.from_dict({"index": [1, 2, 3]})  # the rest of the search is missing
    with pytest.raises(ResultsFileError, match="malformed"):
        LearningRecord.from_dict({"variance_x_mm2": 1.0})


def test_every_committed_cell_of_the_sweeps_carries_the_held_out_errors():
    # Every sweep of the reproduction ran with the held-out demonstrations: every method's
    # every cell is scored against them and against what they meant, but a discarded draw,
    # whose demonstrations or shared pick failed before anything was learned or carried.
    for row in _committed():
        if row.get("discarded"):
            continue
        metrics = row["metrics"]
        where = (row["case"], row["method"], row["seed"])
        assert metrics["heldout_demos"] == 2, where
        assert metrics["heldout_frechet_mm"] >= metrics["heldout_dtw_mm"] > 0.0, where
        assert metrics["intended_frechet_mm"] >= metrics["intended_dtw_mm"] > 0.0, where
