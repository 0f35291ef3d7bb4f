"""Bad input is refused at the boundary with one line; results are never lost or mixed up.

Each probe of a new user's mistakes has a test here: case files, arguments, results and
baseline files, concurrent writers, interrupts, and the learning API.
"""

from __future__ import annotations

import copy
import json
import math
import os
import signal
import subprocess
import sys
import time
import tomllib
import warnings
from importlib import resources
from pathlib import Path

import numpy as np
import pytest
from conftest import narrow_case_file

from lfd_sim.bench import METHODS, SweepSpec, load_results, run_sweep
from lfd_sim.bench.sweep import results_lock
from lfd_sim.cli import main
from lfd_sim.errors import (
    CaseFileError,
    CaseWarning,
    InvalidInputError,
    ResultsFileError,
    SweepLockedError,
)
from lfd_sim.learning import fit_gmm, gmr
from lfd_sim.results.gate import read_baseline
from lfd_sim.sim import load_case, parse_case

ROOT = Path(__file__).resolve().parents[1]


def shipped_raw(case_id: str = "case2_obstacles") -> dict:
    text = resources.files("lfd_sim.cases").joinpath(f"{case_id}.toml").read_text()
    return tomllib.loads(text)


def mutate(raw: dict, path: str, value) -> dict:
    """Set raw[a][b]... = value for path "a.b" (integers index lists); "-" deletes."""
    out = copy.deepcopy(raw)
    keys = [int(k) if k.isdigit() else k for k in path.split(".")]
    node = out
    for key in keys[:-1]:
        if isinstance(key, str) and key not in node:
            node[key] = {}
        node = node[key]
    if value == "-":
        del node[keys[-1]]
    else:
        node[keys[-1]] = value
    return out


NAN = float("nan")
# (key path, bad value, what the message must say)
CASE_PROBES = [
    (
        "obstacles.0.size",
        [-0.1, 0.06, 0.175],
        r"obstacles\[0\]\.size\[0\] must be a finite number > 0",
    ),
    ("obstacles.0.size", [NAN, 0.06, 0.175], r"obstacles\[0\]\.size\[0\] must be a finite number"),
    ("obstacles.0.size", [0.06, 0.175], r"obstacles\[0\]\.size must be 3 half extents"),
    ("obstacles.1.size", [0.1, 0.1], r"height > 1.2 radius"),
    ("obstacles.0.kind", "sphere", r"obstacles\[0\]\.kind must be one of"),
    ("obstacles.0.yaw_deg", "north", r"obstacles\[0\]\.yaw_deg must be a finite number"),
    ("obstacles.1.name", "machine", r"obstacles\[1\]\.name must be a name no other obstacle has"),
    ("obstacles.0.pos", [0.0, 0.05, 0.1], r"robot base"),
    ("object_mass", -1.0, r"object_mass must be a finite number > 0"),
    ("object_mass", "heavy", r"object_mass must be a finite number"),
    ("object_half_size", 0.05, r"object_half_size must be .*<= 0.042"),
    ("conveyor.size", [0.12, 0.45], r"conveyor\.size must be a list of 3 finite numbers"),
    ("conveyor.speed", NAN, r"conveyor\.speed must be a finite number"),
    ("conveyor.speed", 5.0, r"conveyor\.speed must be .*<= 1"),
    ("tracking_tolerance_m", NAN, r"tracking_tolerance_m must be a finite number > 0"),
    ("tracking_tolerance_m", 0.0, r"tracking_tolerance_m must be a finite number > 0"),
    ("id", 5, r"id must be a string"),
    ("id", "my case/1", r"id must be a string of letters"),
    ("description", 3, r"description must be a string"),
    ("robot_base", [0.0, 0.0], r"robot_base must be a list of 3"),
    ("box.inner_half", [0.1, 0.0], r"box\.inner_half\[1\] must be a finite number > 0"),
    ("box.pos", [2.0, 2.0, 0.0], r"box\.pos must be a box whose opening lies within the UR5e"),
    ("box.height", -0.08, r"box\.height must be a finite number > 0"),
    ("demos.n", "five", r"demos\.n must be an integer"),
    ("demos.n", 0, r"demos\.n must be an integer >= 2"),
    ("demos.n", 1, r"demos\.n must be an integer >= 2"),
    ("demos.n", 2.5, r"demos\.n must be an integer"),
    ("demos.n_points", 5, r"demos\.n_points must be an integer >= 10"),
    ("demos.via", [[0.45, -0.35, 0.07]], r"demos\.via must be a list of at least 2"),
    ("demos.via.0", [0.45, -0.35], r"demos\.via\[0\] must be a list of 3"),
    ("demos.via.1", [2.0, 0.0, 0.2], r"demos\.via\[1\] must be a point within the UR5e"),
    ("demos.start_jitter_m", -0.01, r"demos\.start_jitter_m must be a finite number >= 0"),
    ("demos.motion.tremor_rms_m", NAN, r"demos\.motion\.tremor_rms_m must be a finite number"),
    ("demos.motion.tremor_rms_m", -1e-3, r"demos\.motion\.tremor_rms_m must be .*>= 0"),
    ("demos.motion.tremor_band_hz", [12.0, 8.0], r"tremor_band_hz must satisfy"),
    ("demos.motion.duration_s", 0, r"demos\.motion\.duration_s must be a finite number > 0"),
    ("demos.motion.shake", 1.0, r"unknown key\(s\) \['shake'\] in \[demos\.motion\]"),
    ("search.k_min", 10, None),  # placeholder replaced below (needs k_max too)
    ("search.sigma_noise", [], r"search\.sigma_noise must be a non-empty list"),
    ("search.sigma_noise", [-1.0, 1.0], r"search\.sigma_noise\[0\] must be .*>= 0"),
    ("search.mu_noise", [0.0, 0.0], r"search\.mu_noise must be a list of distinct values"),
    ("search.k_max", 5000, r"search\.k_max must be an integer .*<= 100"),
    ("search.k_max", 21.5, r"search\.k_max must be an integer"),
    ("search.noise_axes", [1, 0, 1], r"search\.noise_axes must be 3 booleans"),
    ("search.theta_m", -0.01, r"search\.theta_m must be a finite number >= 0"),
    ("test.start_jitter_m", -1.0, r"test\.start_jitter_m must be a finite number >= 0"),
    ("test.start_offset", [0.0], r"test\.start_offset must be a list of 2"),
    ("colour", "red", r"unknown key\(s\) \['colour'\]"),
    ("demos", "-", r"lacks the required key 'demos'"),
]
CASE_PROBES = [p for p in CASE_PROBES if p[2] is not None]


@pytest.mark.parametrize(("path", "value", "message"), CASE_PROBES)
def test_a_bad_case_value_is_refused_with_its_key_and_what_is_expected(path, value, message):
    raw = mutate(shipped_raw(), path, value)
    with pytest.raises(CaseFileError, match=message) as info:
        parse_case(raw, "mine.toml")
    text = str(info.value)
    assert "\n" not in text and text.startswith("case file mine.toml")


def test_cross_field_checks():
    raw = shipped_raw()
    with pytest.raises(CaseFileError, match=r"search\.k_max must be an integer >= search\.k_min"):
        parse_case(mutate(mutate(raw, "search.k_min", 10), "search.k_max", 5), "a.toml")
    few = mutate(mutate(raw, "demos.n", 2), "demos.n_points", 10)
    with pytest.raises(CaseFileError, match=r"at most the 20 fitted points"):
        parse_case(few, "b.toml")
    huge = mutate(raw, "search.mu_noise", [float(i) for i in range(100)])
    huge = mutate(huge, "search.sigma_noise", [float(i) for i in range(100)])
    with pytest.raises(CaseFileError, match=r"at most 100000 indices"):
        parse_case(huge, "c.toml")


def test_a_release_far_from_the_box_warns_but_loads():
    raw = mutate(shipped_raw(), "demos.via.5", [0.3, 0.3, 0.16])
    with pytest.warns(CaseWarning, match="not above the box opening"):
        spec = parse_case(raw, "d.toml")
    assert spec.demos.via[-1] == (0.3, 0.3, 0.16)


def test_shipped_cases_load_without_warnings_and_hash_their_content():
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        hashes = {load_case(c).content_hash for c in ("case1_conveyor", "case2_obstacles")}
    assert len(hashes) == 2 and all(len(h) == 64 for h in hashes)


def test_a_user_file_may_not_reuse_a_shipped_id_with_other_content(tmp_path):
    shipped = resources.files("lfd_sim.cases").joinpath("case1_conveyor.toml").read_text()
    same = tmp_path / "copy.toml"
    same.write_text("# my copy, unchanged\n" + shipped)
    assert load_case(same).content_hash == load_case("case1_conveyor").content_hash
    changed = tmp_path / "changed.toml"
    changed.write_text(shipped.replace("n = 5", "n = 4", 1))
    with pytest.raises(CaseFileError, match="id 'case1_conveyor' is the id of a shipped case"):
        load_case(changed)
    renamed = tmp_path / "renamed.toml"
    renamed.write_text(changed.read_text().replace('"case1_conveyor"', '"my_conveyor"'))
    assert load_case(renamed).id == "my_conveyor"


def run_cli(capsys, *argv: str) -> tuple[int, str]:
    code = main(list(argv))
    err = capsys.readouterr().err
    return code, err


def run_cli_exit(capsys, *argv: str) -> tuple[int, str]:
    """Like run_cli, for argument errors that argparse reports by SystemExit."""
    try:
        code = main(list(argv))
    except SystemExit as exc:
        code = int(exc.code or 0)
    return code, capsys.readouterr().err


ARG_PROBES = [
    (["run", "--case", "case1_conveyor", "--seed", "-1"], r"--seed: expected an integer >= 0"),
    (["run", "--case", "case1_conveyor", "--seed", "x"], r"--seed: expected an integer"),
    (
        ["demos", "--case", "case1_conveyor", "--n", "1", "--out", "d"],
        r"--n: expected an integer >= 2",
    ),
    (["bench", "--methods", "", "--out", "r"], r"--methods must be a comma-separated list"),
    (["bench", "--methods", ",", "--out", "r"], r"--methods must be a comma-separated list"),
    (["bench", "--methods", "bic,bic", "--out", "r"], r"--methods names bic more than once"),
    (["bench", "--methods", "bic,aicc", "--out", "r"], r"unknown method 'aicc'"),
    (["bench", "--workers", "0", "--out", "r"], r"--workers: expected an integer >= 1"),
    (["bench", "--workers", "-3", "--out", "r"], r"--workers: expected an integer >= 1"),
    (
        ["bench", "--seeds", "100000", "--out", "r"],
        r"--seeds: expected an integer >= 1 and <= 1000",
    ),
    (["bench", "--seeds", "0", "--out", "r"], r"--seeds: expected an integer >= 1"),
    (["bench", "--suite", "huge", "--out", "r"], r"invalid choice: 'huge'"),
    (["bench", "--case", "nope", "--out", "r"], r"unknown case 'nope'"),
    (
        ["bench", "--case", "case1_conveyor", "--case", "case1_conveyor", "--out", "r"],
        r"two cases have the id 'case1_conveyor'",
    ),
    (["optimisers", "--runs", "0", "--out", "o"], r"--runs: expected an integer >= 1"),
    (
        ["reproduce", "--out", "o", "--figures", "f", "--report", "r.md", "--sf-seeds", "-2"],
        r"--sf-seeds: expected an integer >= 1",
    ),
    (["record", "--case", "case1_conveyor", "--out", "c2.txt"], r"--out must name a \.rrd file"),
    (["validate", "nope.toml"], r"cannot read case file 'nope.toml'"),
    (["frobnicate"], r"invalid choice: 'frobnicate'"),
]


@pytest.mark.parametrize(("argv", "message"), ARG_PROBES)
def test_bad_arguments_exit_2_with_one_line(capsys, tmp_path, monkeypatch, argv, message):
    monkeypatch.chdir(tmp_path)
    code, err = run_cli_exit(capsys, *argv)
    assert code == 2, err
    lines = err.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in err
    assert __import__("re").search(message, lines[0]), lines[0]


def test_record_refuses_an_existing_directory_before_running(capsys, tmp_path):
    target = tmp_path / "trace.rrd"
    target.mkdir()
    start = time.monotonic()
    code, err = run_cli(capsys, "record", "--case", "case1_conveyor", "--out", str(target))
    assert code == 2 and "is a directory" in err
    assert time.monotonic() - start < 2  # refused before any simulation


def test_bench_refuses_an_output_that_is_a_file(capsys, tmp_path):
    out = tmp_path / "results"
    out.write_text("not a directory")
    code, err = run_cli(capsys, "bench", "--seeds", "1", "--methods", "bic", "--out", str(out))
    assert code == 2 and "is a file, not a directory" in err


def test_an_address_that_is_no_address_is_a_scheduler_error(capsys, tmp_path):
    code, err = run_cli(
        capsys,
        "bench",
        "--case",
        "case1_conveyor",
        "--methods",
        "bic",
        "--seeds",
        "1",
        "--out",
        str(tmp_path / "r"),
        "--scheduler",
        "notanaddress",
    )
    assert code == 2 and "Dask scheduler at 'notanaddress' could not be reached" in err


def test_a_broken_case_file_exits_2_before_any_simulation(capsys, tmp_path):
    bad = tmp_path / "bad.toml"
    raw = (ROOT / "lfd_sim" / "cases" / "case1_conveyor.toml").read_text()
    bad.write_text(raw.replace('id = "case1_conveyor"', 'id = "bad"\nobject_mass = -1'))
    start = time.monotonic()
    code, err = run_cli(capsys, "run", "--case", str(bad))
    assert code == 2 and "object_mass must be a finite number > 0" in err
    assert time.monotonic() - start < 2


# -- results files and baselines ---------------------------------------------------------


def test_bad_result_lines_are_reported_with_their_number_and_skipped(tmp_path):
    first = (ROOT / "benchmarks" / "reproduction" / "episodes.jsonl").open().readline()
    good = {**json.loads(first), "seed": 0}  # whichever cell finished first
    lines = [
        json.dumps(good),
        "42",
        json.dumps({**good, "success": "no"}),
        json.dumps({**good, "seed": -3}),
        json.dumps({**good, "reason": "bored", "success": False}),
        json.dumps({**good, "extra": 1}),
        "[1, 2",
        json.dumps({**good, "seed": 1}),
    ]
    path = tmp_path / "episodes.jsonl"
    path.write_text("\n".join(lines) + "\n")
    results, problems = load_results(path)
    assert sorted(r.seed for r in results) == [0, 1]
    assert [p.split(":")[1] for p in problems] == ["2", "3", "4", "5", "6", "7"]
    assert all("\n" not in p for p in problems)


def test_resume_reruns_the_cell_of_a_bad_line(tmp_path):
    case = load_case("case1_conveyor")
    spec = SweepSpec((case,), (0, 1), (METHODS["dmp"],))
    run_sweep(spec, tmp_path, workers=1)
    path = tmp_path / "episodes.jsonl"
    first, second = path.read_text().splitlines()
    path.write_text(first + "\n" + second.replace('"success": true', '"success": "no"') + "\n")
    report = run_sweep(spec, tmp_path, workers=1, resume=True)
    assert report.ran == 1 and any(":2: skipped" in p for p in report.problems)
    results, _ = load_results(path)
    assert sorted(r.seed for r in results) == [0, 1] and all(r.success for r in results)


BASELINE_PROBES = [
    ("[1, 2, 3]", "expected a JSON object"),
    ('{"outcomes": {}, "rates": {}}', "'outcomes' must be a non-empty"),
    ('{"outcomes": ["success"], "rates": {}}', "'outcomes' must be a non-empty"),
    ('{"outcomes": {"a|b|0": "success"}, "rates": {"a": 1.0}}', r"rates\['a'\] must be an object"),
    ('{"outcomes": {"a|b|0": "success"}, "rates": {"a": {"b": "high"}}}', "must be a number in"),
    ('{"outcomes": {"a|b|0": "success"}, "rates": {"a": {"b": 1.5}}}', "must be a number in"),
    (
        '{"outcomes": {"a|b|zero": "success"}, "rates": {"a": {"b": 1.0}}}',
        "is not 'case|method|seed'",
    ),
    ('{"outcomes": {"a|b|0": "great"}, "rates": {"a": {"b": 1.0}}}', "is not 'case|method|seed'"),
    (
        '{"outcomes": {"a|b|0": "success"}, "rates": {"a": {"c": 1.0}}}',
        "different \\(case, method\\)",
    ),
    ("{not json", "not JSON"),
]


@pytest.mark.parametrize(("text", "message"), BASELINE_PROBES)
def test_a_baseline_of_the_wrong_shape_is_an_error_not_a_pass(tmp_path, capsys, text, message):
    path = tmp_path / "baseline.json"
    path.write_text(text)
    with pytest.raises(ResultsFileError, match=message):
        read_baseline(path)
    results = tmp_path / "r"
    results.mkdir()
    (results / "episodes.jsonl").write_text(
        (ROOT / "benchmarks" / "reproduction" / "episodes.jsonl").open().readline()
    )
    code, err = run_cli(capsys, "check", "--results", str(results), "--baseline", str(path))
    assert code == 2 and "malformed" in err and len(err.strip().splitlines()) == 1


def test_the_committed_baseline_is_well_formed():
    baseline = read_baseline(ROOT / "benchmarks" / "baseline.json")
    assert len(baseline["outcomes"]) >= 100


def test_a_second_writer_on_the_same_output_is_refused(tmp_path):
    spec = SweepSpec((load_case("case1_conveyor"),), (0,), (METHODS["dmp"],))
    with results_lock(tmp_path):
        with pytest.raises(SweepLockedError, match=f"being written by process {os.getpid()}"):
            run_sweep(spec, tmp_path, workers=1)
    assert not (tmp_path / "episodes.jsonl").exists()
    run_sweep(spec, tmp_path, workers=1)  # the lock is gone with its holder


# -- interrupts ------------------------------------------------------------------------


def sweep(tmp_path) -> list[str]:
    """8 cells on case 1, K up to 21: the interrupts test the sweep, not the search."""
    return ["--case", str(narrow_case_file(tmp_path)), "--methods", "bic,dmp", "--seeds", "4"]


def _interrupt(argv: list[str], out, wait_s: float, comm_timeout_s: float):
    """Start a sweep, SIGINT its main process (as `kill -INT` does) once a cell is on
    file; return (return code, stderr, seconds from the signal to the exit)."""
    proc = subprocess.Popen(
        [*argv, "--out", str(out)], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True
    )
    episodes = out / "episodes.jsonl"
    deadline = time.monotonic() + wait_s
    while time.monotonic() < deadline and not (episodes.exists() and episodes.read_text()):
        time.sleep(0.05)
    sent = time.monotonic()
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=comm_timeout_s)
    return proc.returncode, err, time.monotonic() - sent


def test_sigint_stops_a_two_worker_sweep_within_2_s_and_resume_finishes_it(tmp_path):
    out = tmp_path / "r"
    argv = [sys.executable, "-m", "lfd_sim.cli", "bench", *sweep(tmp_path), "--workers", "2"]
    code, err, stopped = _interrupt(argv, out, 120, 30)
    episodes = out / "episodes.jsonl"
    assert code == 130, err
    assert stopped < 2.0, f"stopped after {stopped:.2f} s"
    assert "--resume" in err and "Traceback" not in err
    partial, _ = load_results(episodes)
    assert 1 <= len(partial) < 8
    resumed = subprocess.run([*argv, "--out", str(out), "--resume"], capture_output=True, text=True)
    assert resumed.returncode == 0, resumed.stderr
    whole = tmp_path / "whole"
    subprocess.run([*argv, "--out", str(whole)], check=True, capture_output=True)
    got, _ = load_results(episodes)
    want, _ = load_results(whole / "episodes.jsonl")
    assert {r.key: r.comparable() for r in got} == {r.key: r.comparable() for r in want}


# -- the learning API ----------------------------------------------------------------


def mixture():
    return np.array([0.5, 0.5]), np.zeros((2, 2)), np.stack([np.eye(2), np.eye(2)])


@pytest.mark.parametrize(
    ("change", "message"),
    [
        (lambda w, m, c: (np.array([1.5, -0.5]), m, c), r"non-negative, got min\(weights\) = -0.5"),
        (lambda w, m, c: (np.array([0.7, 0.7]), m, c), r"sum\(weights\) = 1.4"),
        (lambda w, m, c: (w, m, np.stack([np.eye(2), [[1.0, 0.3], [0.0, 1.0]]])), "not symmetric"),
        (
            lambda w, m, c: (w, m, np.stack([np.eye(2), [[1.0, 0.0], [0.0, -1.0]]])),
            "not positive semi",
        ),
        (
            lambda w, m, c: (w, m, np.stack([np.eye(2), [[1.0, 2.0], [2.0, 1.0]]])),
            "not positive semi",
        ),
    ],
)
def test_gmr_refuses_bad_mixtures(change, message):
    w, m, c = change(*mixture())
    with pytest.raises(InvalidInputError, match=message):
        gmr(w, m, c, [[0.0]], [0], [1])


@pytest.mark.parametrize("idx", [[0.5], [True], ["0"]])
def test_gmr_refuses_non_integer_indices(idx):
    with pytest.raises(InvalidInputError, match="integer feature indices"):
        gmr(*mixture(), [[0.0]], idx, [1])


def test_fit_gmm_checks_its_data_and_reg_covar():
    rng = np.random.default_rng(0)
    points = rng.normal(size=(40, 2))
    assert fit_gmm(points.tolist(), 2, random_state=0).n_components == 2  # a list is fine
    with pytest.raises(InvalidInputError, match="must have 2 dimensions"):
        fit_gmm(points[:, 0], 2, random_state=0)
    with pytest.raises(InvalidInputError, match="reg_covar must be a finite number >= 0"):
        fit_gmm(points, 2, random_state=0, reg_covar=-1)
    with pytest.raises(InvalidInputError, match="reg_covar must be a finite number >= 0"):
        fit_gmm(points, 2, random_state=0, reg_covar=math.nan)
    with pytest.raises(InvalidInputError, match="finite"):
        fit_gmm(np.where(points > 2, np.nan, points), 2, random_state=0)


def test_sigint_stops_a_dask_sweep_within_3_s_and_resume_finishes_it(tmp_path):
    # A LocalCluster of two workers, each busy in a group when the interrupt comes: the
    # sweep kills its own workers instead of waiting for them (exit 130, resumable).
    out = tmp_path / "r"
    argv = [sys.executable, "-m", "lfd_sim.cli", "bench", *sweep(tmp_path), "--workers", "2"]
    argv += ["--scheduler", "local"]
    code, err, stopped = _interrupt(argv, out, 180, 60)
    episodes = out / "episodes.jsonl"
    assert code == 130, err
    assert stopped < 3.0, f"stopped after {stopped:.2f} s"
    assert "--resume" in err and "Traceback" not in err
    partial, _ = load_results(episodes)
    assert 1 <= len(partial) < 8
    resumed = subprocess.run([*argv, "--out", str(out), "--resume"], capture_output=True, text=True)
    assert resumed.returncode == 0, resumed.stderr
    got, _ = load_results(episodes)
    assert len(got) == 8 and len({r.key for r in got}) == 8
