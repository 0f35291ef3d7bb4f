"""Equal verdicts: a directory is equal to itself, and each rule catches the change it
is about (on the committed cells, changed in memory)."""

from __future__ import annotations

import dataclasses
import json
import subprocess
import sys
from pathlib import Path

import pytest

from lfd_sim.report.equivalence import chosen_k, compare_results
from lfd_sim.results.episodes import EpisodeResult, load_results

ROOT = Path(__file__).resolve().parents[1]
REPRODUCTION = ROOT / "benchmarks" / "reproduction"


@pytest.fixture(scope="module")
def cells() -> list[EpisodeResult]:
    return load_results(REPRODUCTION / "episodes.jsonl")[0]


def test_the_committed_results_are_equal_to_themselves(cells):
    table = compare_results(cells, cells)
    assert table.holds and table.cells == len(cells)
    searching = sum(chosen_k(r) is not None for r in cells)
    assert f"| chosen K identical >= 90% | 100.0% of {searching} | yes |" in table.markdown()


def test_a_slower_carry_and_a_bent_path_are_caught(cells):
    def slower(r: EpisodeResult) -> EpisodeResult:
        if r.method != "bic" or r.case != "case1_conveyor":
            return r
        m = dict(r.metrics)
        m["cycle_time_s"] *= 1.03
        m["heldout_dtw_mm"] *= 1.05
        return dataclasses.replace(r, metrics=m)

    table = compare_results(cells, [slower(r) for r in cells])
    assert not table.holds
    assert table.broken["cycle time moved"] == ["case1_conveyor bic (+3.0%)"]
    assert table.broken["held-out DTW moved"] == ["case1_conveyor bic (+5.0%)"]
    assert not table.broken["flipped cells"]


def test_flipped_outcomes_and_other_ks_are_caught(cells):
    def changed(r: EpisodeResult) -> EpisodeResult:
        if r.case == "case2_obstacles" and r.method == "ibe-z" and r.seed < 20:
            learning = dict(r.learning)
            learning["n_components"] = learning["n_components"] + 5
            return dataclasses.replace(r, success=False, reason="collision", learning=learning)
        return r

    table = compare_results(cells, [changed(r) for r in cells])
    lines = {rule: (measured, ok) for rule, measured, ok in table.lines}
    assert lines["success flips <= 2%"] == (f"20 ({20 / len(cells):.2%})", True)
    assert lines["no rate leaves its old Wilson 95 % interval"][1] is False
    chosen = sum(chosen_k(r) is not None for r in cells)
    assert lines["chosen K within 2 >= 98%"] == (f"{1 - 20 / chosen:.1%}", True)
    assert table.broken["rates outside the old interval"] == [
        "case2_obstacles ibe-z (50 -> 30 of 50)"
    ]
    assert "ibe-z 2 -> " in " ".join(table.broken["ranks moved"])


def test_the_verdicts_command_exits_1_when_a_rule_breaks(tmp_path, cells):
    lfd = [sys.executable, "-m", "lfd_sim.cli", "verdicts", str(REPRODUCTION)]
    same = subprocess.run([*lfd, str(REPRODUCTION)], capture_output=True, text=True)
    assert same.returncode == 0 and "| leaderboard ranks unchanged | 0 moved | yes |" in same.stdout
    failed = [dataclasses.replace(r, success=False, reason="collision") for r in cells]
    (tmp_path / "episodes.jsonl").write_text(
        "".join(json.dumps(r.to_dict()) + "\n" for r in failed)
    )
    other = subprocess.run([*lfd, str(tmp_path)], capture_output=True, text=True)
    assert other.returncode == 1 and "| success flips <= 2% |" in other.stdout
    missing = subprocess.run([*lfd, str(tmp_path / "no")], capture_output=True, text=True)
    assert missing.returncode == 2 and "no results at" in missing.stderr
