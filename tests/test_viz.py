"""Recordings: what a .rrd holds, read back with rerun's own reader, and its errors."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pyarrow as pa
import pytest
import rerun.chunk as rrc

from lfd_sim.bench import METHODS, SweepSpec, load_results, run_cell, run_sweep
from lfd_sim.bench.runner import trace_cell
from lfd_sim.errors import InvalidInputError
from lfd_sim.sim import load_case
from lfd_sim.viz import RecordingCell, record_cell, record_path

CASE2 = load_case("case2_obstacles")
BIC = METHODS["bic"]
RERUN = Path(sys.executable).with_name("rerun")


def read_columns(path: Path) -> dict[str, dict[str, list]]:
    """entity path -> column name -> values, rerun's random row ids left out."""
    out: dict[str, dict[str, list]] = {}
    for chunk in rrc.RrdReader(path).store().stream().to_chunks():
        batch = chunk.to_record_batch()
        cols = out.setdefault(chunk.entity_path, {})
        for name in batch.schema.names:
            if "RowId" in name or "row_id" in name.lower():
                continue
            column = batch.column(name)
            if pa.types.is_duration(column.type):
                column = column.cast(pa.int64())  # nanoseconds; timedelta would round
            cols.setdefault(name, []).extend(column.to_pylist())
    return out


@pytest.fixture(scope="module")
def recorded(tmp_path_factory):
    result, trace = trace_cell(CASE2, 0, BIC)
    path = tmp_path_factory.mktemp("rrd") / "c2.rrd"
    record_cell(trace, result, path)
    return result, trace, path


def test_the_traced_cell_equals_the_plain_one(recorded):
    result, _, _ = recorded
    assert result.comparable() == run_cell(CASE2, 0, BIC).comparable()


def test_recording_holds_the_scene_learning_episode_and_search(recorded):
    _, trace, path = recorded
    cols = read_columns(path)
    for entity in (
        "/world/static/obstacle_machine",
        "/world/bodies/object",
        "/world/bodies/ur5e_gripper_left_finger",
        "/learning/demos/raw/0",
        "/learning/demos/resampled/4",
        "/learning/noise_points",
        "/learning/gmm/bic",
        "/learning/gmm/ibe",
        "/learning/paths/eudis",
        "/learning/paths/lnk-bic",
        "/learning/adapted",
        "/learning/cut_in_point",
        "/episode/tcp/target",
        "/episode/tcp/actual",
        "/episode/gripper_opening",
        "/episode/error/kinematic",
        "/episode/error/physical",
        "/episode/clearance",
        "/episode/outcome",
        "/search/value",
        "/search/temperature",
        "/search/phase",
    ):
        assert entity in cols, entity
    out = trace.outcome
    tcp = cols["/episode/tcp/actual"]
    assert len(tcp["sim_time"]) == out.times.size
    actual = np.array(tcp["Points3D:positions"]).reshape(-1, 3)
    np.testing.assert_array_equal(actual, out.tcp_sim.astype(np.float32))
    assert len(cols["/world/bodies/object"]["sim_time"]) == out.times.size
    assert len(cols["/search/value"]["search_step"]) == len(trace.search.trace)
    assert cols["/episode/outcome"]["TextLog:text"][-1][0].startswith(
        "success" if trace.outcome.success else trace.outcome.reason
    )


def test_rerun_verifies_the_file(recorded):
    _, _, path = recorded
    done = subprocess.run(
        [str(RERUN), "rrd", "verify", str(path)], capture_output=True, text=True, timeout=120
    )
    assert done.returncode == 0, done.stderr


def test_recording_content_is_deterministic(recorded, tmp_path):
    _, _, path = recorded
    again, again_trace = trace_cell(CASE2, 0, BIC)
    second = tmp_path / "again.rrd"
    record_cell(again_trace, again, second)
    assert read_columns(path) == read_columns(second)


def test_bad_output_paths_raise(recorded, tmp_path):
    result, trace, _ = recorded
    with pytest.raises(InvalidInputError, match="does not exist"):
        record_cell(trace, result, tmp_path / "missing" / "x.rrd")
    if os.geteuid() == 0:
        pytest.skip("running as root: a read-only directory does not stop root's writes")
    locked = tmp_path / "locked"
    locked.mkdir()
    locked.chmod(0o500)
    with pytest.raises(InvalidInputError, match="not writable"):
        record_cell(trace, result, locked / "x.rrd")


def test_a_sweep_records_one_file_per_cell_and_its_results_are_unchanged(tmp_path):
    spec = SweepSpec((load_case("case1_conveyor"),), (0, 1), (BIC,))
    run_sweep(spec, tmp_path / "r", workers=2, cell_fn=RecordingCell(tmp_path / "rrd"))
    results, _ = load_results(tmp_path / "r" / "episodes.jsonl")
    for r in results:
        assert record_path(tmp_path / "rrd", r).stat().st_size > 100_000
        assert r.comparable() == run_cell(load_case("case1_conveyor"), r.seed, BIC).comparable()
    assert sorted(p.name for p in (tmp_path / "rrd").iterdir()) == [
        "case1_conveyor__bic__seed0.rrd",
        "case1_conveyor__bic__seed1.rrd",
    ]


def test_a_dmp_cell_records_its_commanded_path(tmp_path):
    result, trace = trace_cell(CASE2, 0, METHODS["dmp"])
    path = record_cell(trace, result, tmp_path / "dmp.rrd")
    cols = read_columns(path)
    adapted = np.array(cols["/learning/adapted"]["LineStrips3D:strips"][0]).reshape(-1, 3)
    np.testing.assert_array_equal(adapted, trace.adapted.astype(np.float32))
    assert "/learning/cut_in_point" not in cols and "/search/value" not in cols
    assert len(cols["/episode/tcp/actual"]["sim_time"]) == trace.outcome.times.size
