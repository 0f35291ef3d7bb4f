"""The realism study measures what a cell records, and the report sets it beside the real
recordings' statistics the default hand keeps."""

from __future__ import annotations

import json
from types import SimpleNamespace

import pytest

from lfd_sim.bench.cell_demos import record_demos
from lfd_sim.learning.data.recording_stats import STATISTIC_LABELS, measure_recording, medians
from lfd_sim.report.data import REALISM_FILE, read_realism
from lfd_sim.report.sections import realism_section
from lfd_sim.sim import load_case
from lfd_sim.studies.difficulty import PAPER_TREMOR_LEVEL
from lfd_sim.studies.realism import REALISM_SEED, realism_study
from lfd_sim.task.hands import DEFAULT_HAND, recorded_statistics


def test_the_study_measures_the_recorded_demonstrations_beside_the_hands_recordings(tmp_path):
    case = load_case("case1_conveyor")
    study = realism_study([case], tmp_path)
    assert read_realism(tmp_path) == json.loads((tmp_path / REALISM_FILE).read_text()) == study
    assert study["hand"] == DEFAULT_HAND and study["seed"] == REALISM_SEED
    assert study["recordings"] == {k: list(v) for k, v in recorded_statistics().items()}
    # Measured independently: the same demonstrations, the same statistics.
    demos = record_demos(case, REALISM_SEED)
    expected = medians(
        [measure_recording(t, r) for r, t in zip(demos.raw, demos.times, strict=True)]
    )
    assert study["cases"]["case1_conveyor"] == {k: list(v) for k, v in expected.items()}
    assert study["demonstrations"] == {"case1_conveyor": len(demos.raw)}
    # The paper's trembling regime, measured the same way on its level of the tremor axis:
    # the 8-12 Hz band scales with the tremor (64.3 x), far past every real recording.
    paper = study["paper_tremor"]
    assert paper["case"] == "case1_conveyor" and paper["level"] == PAPER_TREMOR_LEVEL
    band = paper["stats"]["band_8_12_mm"][0]
    assert band > 10 * study["cases"]["case1_conveyor"]["band_8_12_mm"][0]
    assert band > 5 * study["recordings"]["band_8_12_mm"][2]
    # Every statistic the tables print is measured on both sides.
    for key, _ in STATISTIC_LABELS:
        assert key in study["cases"]["case1_conveyor"]
        assert key in study["recordings"]


def test_the_section_prints_each_case_with_its_ratio_to_the_real_median():
    real = {key: [2.0, 1.0, 4.0] for key, _ in STATISTIC_LABELS}
    study = {
        "hand": "some-hand",
        "seed": 0,
        "recordings": real,
        "cases": {"a": {k: [3.0, 2.0, 5.0] for k in real}, "b": {k: [1.0, 0.5, 2.0] for k in real}},
        "demonstrations": {"a": 5, "b": 5},
    }
    study["paper_tremor"] = {"case": "a", "level": 64.3, "stats": {"band_8_12_mm": [40.0, 0, 0]}}
    lines = realism_section(SimpleNamespace(realism=study, cases=["a", "b", "c"]))
    text = "\n".join(lines)
    assert "level `tremor=64.3`" in text and "deviation of 40 mm over the motion" in text
    assert "20 x the real recordings' median and 10 x the most trembling of them (4 mm)" in text
    assert "`some-hand`" in text and "5 training demonstrations of seed 0" in text
    assert "| statistic | real UR5e | a | b |" in text  # case c has no measurement
    for _, label in STATISTIC_LABELS:
        assert f"| {label} | 2 (1-4) | 3 (1.50) | 1 (0.50) |" in text
    assert realism_section(SimpleNamespace(realism=None, cases=["a"])) == []


@pytest.mark.parametrize("missing", ["band_8_12_whole_mm"])
def test_a_statistic_the_recordings_lack_is_left_out(missing):
    real = {key: [2.0, 1.0, 4.0] for key, _ in STATISTIC_LABELS if key != missing}
    study = {
        "hand": "h",
        "seed": 0,
        "recordings": real,
        "cases": {"a": {key: [2.0, 2.0, 2.0] for key, _ in STATISTIC_LABELS}},
        "demonstrations": {"a": 4},
    }
    text = "\n".join(realism_section(SimpleNamespace(realism=study, cases=["a"])))
    label = dict(STATISTIC_LABELS)[missing]
    assert f"| {label} |" not in text and "4 training demonstrations" in text
