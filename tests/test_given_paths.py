"""Given carry paths (run --path, bench --paths): read, checked, tracked like a learned path."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest

from lfd_sim.bench import METHODS, load_results, run_cell
from lfd_sim.bench.given_paths import path_for_seed, read_given_path
from lfd_sim.bench.methods import given_path_method
from lfd_sim.bench.runner import trace_cell
from lfd_sim.errors import InvalidInputError
from lfd_sim.learning.data.synthetic import smooth_path
from lfd_sim.sim import load_case


def nominal(case_id: str) -> np.ndarray:
    return smooth_path(np.array(load_case(case_id).demos.via), 120)


def test_a_learned_path_given_back_runs_the_same_episode(tmp_path):
    # BIC's own reproduced path, written to a file and given back, goes through the same
    # cut-in, timing and physics: the same episode, metric for metric.
    case = load_case("case1_conveyor")
    learned, trace = trace_cell(case, 0, METHODS["bic"])
    assert trace.chosen is not None
    file = tmp_path / "bic.npy"
    np.save(file, trace.chosen.path_mm / 1000.0)
    given = run_cell(case, 0, given_path_method(str(file)))
    assert given.method == "path" and given.success == learned.success
    drop = {"wall_time_s"}
    assert {k: v for k, v in given.metrics.items() if k not in drop} == {
        k: v for k, v in learned.metrics.items() if k not in drop
    }
    digest = read_given_path(file).sha256
    assert given.learning_record.learner == f"path bic.npy sha256:{digest}"


def test_csv_with_or_without_header_and_npz_read_alike(tmp_path):
    points = nominal("case1_conveyor")
    np.savetxt(tmp_path / "a.csv", points, delimiter=",", header="x,y,z", comments="")
    np.savetxt(tmp_path / "b.csv", points, delimiter=",")
    np.savez(tmp_path / "c.npz", path=points)
    for name in ("a.csv", "b.csv", "c.npz"):
        np.testing.assert_allclose(read_given_path(tmp_path / name).points, points, rtol=1e-15)


@pytest.mark.parametrize(
    ("name", "content", "message"),
    [
        ("p.txt", "0,0,0\n", "expected .csv, .npy or .npz"),
        ("p.csv", None, "cannot read path file"),
        ("p.csv", "0.1,0.2\n0.1,0.2\n0.1,0.2\n0.1,0.2\n", "row 1: expected three columns"),
        ("p.csv", "x,y,z\n0.1,0.2,0.3\n0.1,oops,0.3\n", "row 3: expected three numbers"),
        ("p.csv", "0.1,0.2,0.3\n0.1,0.2,0.3\n0.2,0.2,0.3\n", "at least 4 points, got 3"),
        ("p.csv", "0.1,0.2,0.3\n0.1,nan,0.3\n0.1,0.2,0.3\n0.1,0.2,0.3\n", "point 1 is not fin"),
        ("p.csv", "450,-350,70\n450,-300,90\n400,0,200\n300,150,300\n", "give the path in metres"),
        ("p.csv", b"\xff\xfe\x00", "not UTF-8"),
    ],
)
def test_malformed_path_files_get_one_line_errors(tmp_path, name, content, message):
    file = tmp_path / name
    if isinstance(content, bytes):
        file.write_bytes(content)
    elif content is not None:
        file.write_text(content)
    with pytest.raises(InvalidInputError, match=message) as info:
        read_given_path(file)
    assert "\n" not in str(info.value)


def test_arrays_of_the_wrong_shape_or_layout_are_refused(tmp_path):
    np.save(tmp_path / "flat.npy", np.zeros((10, 2)))
    with pytest.raises(InvalidInputError, match=r"shape \(N, 3\)"):
        read_given_path(tmp_path / "flat.npy")
    np.savez(tmp_path / "two.npz", a=np.zeros((5, 3)), b=np.zeros((5, 3)))
    with pytest.raises(InvalidInputError, match="array named 'path'"):
        read_given_path(tmp_path / "two.npz")


def test_seed_files_are_found_per_case_then_shared(tmp_path):
    (tmp_path / "case2_obstacles").mkdir()
    (tmp_path / "case2_obstacles" / "seed0.npy").write_bytes(b"")
    (tmp_path / "seed0.csv").write_text("")
    assert path_for_seed(tmp_path, "case2_obstacles", 0).name == "seed0.npy"
    assert path_for_seed(tmp_path, "case1_conveyor", 0).name == "seed0.csv"
    with pytest.raises(InvalidInputError, match="no path file for case1_conveyor seed 1"):
        path_for_seed(tmp_path, "case1_conveyor", 1)


def test_bench_scores_one_path_per_seed_and_refuses_a_missing_one(tmp_path):
    paths = tmp_path / "paths"
    paths.mkdir()
    for seed in (0, 1):
        np.savetxt(paths / f"seed{seed}.csv", nominal("case1_conveyor"), delimiter=",")
    argv = [sys.executable, "-m", "lfd_sim.cli", "bench", "--case", "case1_conveyor"]
    argv += ["--paths", str(paths), "--no-figure-data", "--workers", "1"]
    done = subprocess.run(
        [*argv, "--seeds", "2", "--out", str(tmp_path / "r")], text=True, capture_output=True
    )
    assert done.returncode == 0, done.stderr
    results, _ = load_results(tmp_path / "r" / "episodes.jsonl")
    assert sorted((r.method, r.seed) for r in results) == [("path", 0), ("path", 1)]
    assert all(r.success for r in results)  # the nominal path through the via-points
    missing = subprocess.run(
        [*argv, "--seeds", "3", "--out", str(tmp_path / "s")], text=True, capture_output=True
    )
    assert missing.returncode == 2
    assert "no path file for case1_conveyor seed 2" in missing.stderr
