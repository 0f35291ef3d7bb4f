"""Discarded draws: a (case, seed) whose demonstrations cannot be recorded is the
demonstrator's failure, counted and left out of every rate, never a method's failure; and
the free-driven demonstrator records a shaky hand as a shaky (low-passed) demonstration
rather than failing."""

from __future__ import annotations

import json

import numpy as np
import pytest

from lfd_sim.bench import METHODS, EpisodeResult, cell_demos, runner, summarise
from lfd_sim.errors import ResultsFileError, SimulationError
from lfd_sim.learning.data.recording_stats import BANDS, measure_recording
from lfd_sim.results.episodes import append_result
from lfd_sim.results.gate import check, make_baseline
from lfd_sim.sim import build_cell, load_case
from lfd_sim.sim.demonstrator import generate_demonstrations


def _cell(seed: int, success: bool, discarded: bool = False) -> EpisodeResult:
    return EpisodeResult(
        case="c",
        seed=seed,
        method="m",
        success=success,
        reason=None if success else ("demo_collision" if discarded else "collision"),
        detail="",
        discarded=discarded,
    )


def test_a_draw_whose_demos_cannot_be_recorded_is_discarded_for_every_method(monkeypatch):
    def cannot(*args, **kwargs):
        raise SimulationError("demo_collision", "51 demonstrations touched obstacles")

    monkeypatch.setattr(cell_demos, "generate_demonstrations", cannot)
    case = load_case("case1_conveyor")
    results = runner.run_group(case, 0, [METHODS["mean-demo"], METHODS["straight"]])
    assert [r.discarded for r in results] == [True, True]
    assert {r.reason for r in results} == {"demo_collision"}
    again = EpisodeResult.from_dict(json.loads(json.dumps(results[0].to_dict())))
    assert again == results[0] and again.to_dict()["discarded"] is True


def test_a_bug_while_recording_stays_an_error_not_a_discard(monkeypatch):
    def bug(*args, **kwargs):
        raise KeyError("oops")

    monkeypatch.setattr(cell_demos, "generate_demonstrations", bug)
    (result,) = runner.run_group(load_case("case1_conveyor"), 0, [METHODS["straight"]])
    assert (result.reason, result.discarded) == ("error", False)
    assert "discarded" not in result.to_dict()  # other cells keep their bytes


def test_summaries_and_the_gate_leave_discarded_draws_out_of_the_rate(tmp_path):
    results = [_cell(0, True), _cell(1, False), _cell(2, False, discarded=True)]
    s = summarise(results)["cases"]["c"]["m"]
    assert (s["episodes"], s["successes"], s["rate"], s["discarded"]) == (2, 1, 0.5, 1)
    assert set(s["seeds"]) == {"0", "1"}
    only = summarise([_cell(0, False, discarded=True)])["cases"]["c"]["m"]
    assert (only["episodes"], only["rate"], only["ci95"]) == (0, 0.0, [0.0, 1.0])
    baseline = make_baseline(results, "quick")
    assert baseline["rates"]["c"]["m"] == 0.5
    assert baseline["outcomes"]["c|m|2"] == "demo_collision"
    (tmp_path / "base.json").write_text(json.dumps(baseline))
    for r in results:
        append_result(tmp_path / "episodes.jsonl", r)
    assert check(tmp_path, tmp_path / "base.json").passed


def test_a_discarded_success_or_a_non_boolean_flag_is_refused():
    good = _cell(0, False, discarded=True).to_dict()
    with pytest.raises(ResultsFileError, match="discarded"):
        EpisodeResult.from_dict({**good, "discarded": "yes"})
    with pytest.raises(ResultsFileError, match="discarded"):
        EpisodeResult.from_dict({**good, "success": True, "reason": None})


def test_a_very_shaky_hand_is_recorded_with_its_tremor_attenuated():
    # The tremor axis's hardest level, 12 mm of 8-12 Hz tremor: the arm lags the hand by
    # more than 2 cm (the earlier demonstrator stopped there with `unreachable`) and
    # records what it did. Its inertia and admittance attenuate the tremor's band and
    # those above it (measured 0.80-0.84 x on these draws); lower bands it does not
    # attenuate (its lag adds 1-8 Hz deviation), so the test reads the bands themselves.
    case = load_case("case1_conveyor@tremor=512")
    recorded = generate_demonstrations(build_cell(case), 0, n_demos=2)
    for t, raw, hand in zip(recorded.times, recorded.raw, recorded.hands, strict=True):
        assert np.max(np.linalg.norm(raw - hand, axis=1)) > 0.02
        arm, intended = measure_recording(t, raw), measure_recording(t, hand)
        for band, a, h in zip(BANDS, arm.band_rms_mm, intended.band_rms_mm, strict=True):
            if band[0] >= 8.0:
                assert a < h, band
