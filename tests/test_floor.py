"""``lfd-sim perf floor``: the committed reproduction's CPU read from its cells counts a
group's demonstrations once and each cell's learning and episode once."""

from __future__ import annotations

import importlib.util
from pathlib import Path

import pytest

from lfd_sim.report.stage_times import SWEEP_STAGE_DIRS
from lfd_sim.results.episodes import EPISODES_FILE, EpisodeResult, append_result

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def floor():
    spec = importlib.util.spec_from_file_location(
        "bench_floor", ROOT / "benchmarks" / "bench_floor.py"
    )
    assert spec and spec.loader
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def _cell(case: str, seed: int, method: str, demos: float, learning: float, episode: float):
    # The held-out recording: half the training one's time, as a group records both.
    timings = {"demos_s": demos, "heldout_s": demos / 2, "learning_s": learning}
    timings["episode_s"] = episode
    return EpisodeResult(case, seed, method, True, None, "", timings=timings)


def test_a_groups_demonstrations_count_once_and_each_cells_work_once(floor, tmp_path):
    # Group (c, 0): two methods, each carrying the group's 2 s + 1 s of demonstrations;
    # group (c, 1): one method (4 s + 2 s); a takt level's cell records no demonstrations
    # and flies no episode of its own (its sibling's are judged with its takt).
    for cell in (
        _cell("c", 0, "bic", 2.0, 3.0, 0.5),
        _cell("c", 0, "dmp", 2.0, 0.5, 0.5),
        _cell("c", 1, "bic", 4.0, 5.0, 1.0),
        _cell("c@takt=12", 0, "bic", 0.0, 0.0, 0.0),
    ):
        append_result(tmp_path / EPISODES_FILE, cell)
    got = floor.sweep_cpu(tmp_path)
    assert got == {
        "cells": 4,
        "groups": 3,
        "demonstrations_s": 3.0 + 6.0,
        "episodes_s": 2.0,
        "learning_s": 8.5,
    }


def test_the_committed_reproduction_adds_up(floor):
    result = floor.main()
    for name, sweep in result["sweeps"].items():
        where = floor.REPRODUCTION / SWEEP_STAGE_DIRS[name] / EPISODES_FILE
        assert sweep["cells"] == len(where.read_text().splitlines()), name
    simulation = sum(s["demonstrations_s"] + s["episodes_s"] for s in result["sweeps"].values())
    assert result["simulation_cpu_min"] == round(simulation / 60, 1)
    assert result["simulation_floor_wall_min"] == round(simulation / 60 / result["workers"], 1)
    assert 0 < result["simulation_share"] < 1
