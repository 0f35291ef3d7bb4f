"""The benchmark layer: cells, sweeps on both backends, resume, summaries, the gate, the CLI."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from dataclasses import replace

import pytest
from conftest import narrow_case_file

from lfd_sim.bench import (
    METHODS,
    SweepSpec,
    check,
    load_results,
    make_baseline,
    parse_method,
    run_cell,
    run_sweep,
    wilson_interval,
)
from lfd_sim.errors import InvalidInputError
from lfd_sim.numerics import fingerprint, same_numerics
from lfd_sim.results.episodes import EpisodeResult, read_platforms
from lfd_sim.results.summary import summarise
from lfd_sim.sim import load_case

CASE1 = load_case("case1_conveyor")
BIC = METHODS["bic"]  # the cheapest search: the K range alone, no noise


def cli(*args: str, timeout: float = 300) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "lfd_sim.cli", *args],
        capture_output=True,
        text=True,
        timeout=timeout,
    )


def test_wilson_interval_closed_form():
    lo, hi = wilson_interval(8, 10)
    assert lo == pytest.approx(0.4902, abs=1e-4) and hi == pytest.approx(0.9433, abs=1e-4)
    assert wilson_interval(0, 5)[0] == 0.0 and wilson_interval(5, 5)[1] == 1.0
    # Exact at the ends for any n (rounding once left a bound 1e-17 past the rate).
    for n in range(1, 120):
        assert wilson_interval(0, n)[0] == 0.0 and wilson_interval(n, n)[1] == 1.0
    with pytest.raises(InvalidInputError, match="successes"):
        wilson_interval(6, 5)


def test_a_cell_is_deterministic_and_round_trips_through_json():
    a, b = run_cell(CASE1, 3, BIC), run_cell(CASE1, 3, BIC)
    assert a.comparable() == b.comparable()
    back = EpisodeResult.from_dict(json.loads(json.dumps(a.to_dict())))
    assert back == a
    # BIC searches K alone (no noise): the case's K range is its whole space.
    k_range = CASE1.search.k_max - CASE1.search.k_min + 1
    assert a.learning["n_components"] >= 2 and a.learning["space_size"] == k_range
    assert a.versions["mujoco"] == "4.0.1"


def test_a_crash_inside_a_cell_is_a_recorded_failure():
    broken = replace(CASE1, demos=replace(CASE1.demos, via=((9.0, 9.0, 9.0), (9.5, 9.0, 9.0))))
    result = run_cell(broken, 0, BIC)
    assert not result.success and result.reason in ("unreachable", "error")
    assert result.detail


def test_methods_parse_and_list_valid_names():
    assert parse_method("ibe:sa").optimiser == "sa" and parse_method("ibe:sa").label == "ibe:sa"
    assert parse_method("ibe").label == "ibe"
    with pytest.raises(InvalidInputError, match="valid methods: bic, eudis"):
        parse_method("aicc")
    # Every part of a label gets the same "did you mean" as the registries themselves.
    with pytest.raises(InvalidInputError, match=r"did you mean 'sa-rl'.*valid optimisers"):
        parse_method("ibe:sarl")
    with pytest.raises(InvalidInputError, match="did you mean 'ibe-z'"):
        parse_method("ibe_z:sa")


def test_dask_local_cluster_gives_the_local_backend_results_bit_for_bit(tmp_path):
    spec = SweepSpec((CASE1,), (0, 1), (BIC,))
    run_sweep(spec, tmp_path / "local", workers=1)
    run_sweep(spec, tmp_path / "dask", workers=2, scheduler="local")
    local, _ = load_results(tmp_path / "local" / "episodes.jsonl")
    dask, _ = load_results(tmp_path / "dask" / "episodes.jsonl")
    assert {r.key: r.comparable() for r in local} == {r.key: r.comparable() for r in dask}
    assert len(local) == 2
    # Dask's local workers inherit the pinned platform and say so: one platform each.
    (here,) = read_platforms(tmp_path / "local")
    (there,) = read_platforms(tmp_path / "dask")
    assert same_numerics(here, there) and same_numerics(here, fingerprint())


def test_an_unreachable_scheduler_fails_within_seconds(tmp_path):
    start = time.monotonic()
    out = cli(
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
        "tcp://127.0.0.1:9",
    )
    assert out.returncode == 2 and "could not be reached" in out.stderr
    assert "Traceback" not in out.stderr
    assert time.monotonic() - start < 40  # 5 s timeout + interpreter and Dask import


def test_a_killed_sweep_resumes_without_lost_or_duplicated_cells(tmp_path):
    out = tmp_path / "r"
    case = narrow_case_file(tmp_path)  # K up to 21: a test of the sweep, not the search
    sweep = [
        "bench",
        "--case",
        str(case),
        "--methods",
        "bic",
        "--seeds",
        "4",
        "--workers",
        "1",
        "--out",
        str(out),
    ]
    args = [sys.executable, "-m", "lfd_sim.cli", *sweep]
    proc = subprocess.Popen(
        args, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True
    )
    episodes = out / "episodes.jsonl"
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and not (episodes.exists() and episodes.read_text()):
        time.sleep(0.2)
    os.killpg(proc.pid, signal.SIGKILL)
    proc.wait()
    first = [json.loads(line) for line in episodes.read_text().splitlines()]
    assert 1 <= len(first) < 4
    with open(episodes, "a") as fh:
        fh.write('{"torn line')  # what a kill in the middle of a write would leave
    resumed = cli(*sweep, "--resume")
    assert resumed.returncode == 0, resumed.stderr
    assert "skipped an unreadable line" in resumed.stderr
    results, problems = load_results(episodes)
    assert sorted(r.seed for r in results) == [0, 1, 2, 3] and len(problems) == 1
    summary = json.loads((out / "summary.json").read_text())
    assert summary["cases"][case.stem]["bic"]["episodes"] == 4


def test_summary_schema():
    results = [run_cell(CASE1, s, BIC) for s in (0, 1)]
    s = summarise(results)["cases"]["case1_conveyor"]["bic"]
    assert set(s) >= {"episodes", "successes", "rate", "ci95", "failures", "metrics"}
    assert s["episodes"] == 2 and 0 <= s["ci95"][0] <= s["rate"] <= s["ci95"][1] <= 1


def test_a_degraded_method_fails_the_gate(tmp_path):
    spec = SweepSpec((CASE1,), (0, 1, 2), (BIC,))
    run_sweep(spec, tmp_path / "good", workers=2)
    good, _ = load_results(tmp_path / "good" / "episodes.jsonl")
    assert all(r.success for r in good)
    baseline = tmp_path / "baseline.json"
    (platform,) = read_platforms(tmp_path / "good")
    baseline.write_text(json.dumps(make_baseline(good, "test", platform)))
    assert check(tmp_path / "good", baseline).passed
    # Cells the baseline does not know are reported, not silently ignored.
    partial = tmp_path / "partial.json"
    partial.write_text(json.dumps(make_baseline([r for r in good if r.seed < 2], "test", platform)))
    notes = check(tmp_path / "good", partial).notes
    assert any("1 cells are not in the baseline" in n and "bic" in n for n in notes), notes
    # The same method name, but noise with a 15 cm mean shift is forced on the data:
    # the path is displaced and the cube misses the box (whose inner half-width is 10 cm).
    degraded_case = replace(
        CASE1, search=replace(CASE1.search, mu_noise=(150.0,), sigma_noise=(5.0,))
    )
    degraded = replace(BIC, noise=True)
    run_sweep(SweepSpec((degraded_case,), (0, 1, 2), (degraded,)), tmp_path / "bad", workers=2)
    report = check(tmp_path / "bad", baseline)
    assert not report.passed and report.mode == "per cell"
    assert any("outcome success -> missed_box" in line for line in report.regressions)
    assert any("fell below the baseline" in line for line in report.regressions)
    out = cli("check", "--results", str(tmp_path / "bad"), "--baseline", str(baseline))
    assert out.returncode == 1 and "REGRESSION" in out.stdout


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["run", "--case", "case9"], "shipped cases: case1_conveyor"),
        (["run", "--case", "case1_conveyor", "--method", "aicc"], "valid methods"),
        (["bench", "--seeds", "0", "--out", "/tmp/x"], "--seeds: expected an integer >= 1"),
    ],
)
def test_bad_input_exits_2_with_one_line(args, message):
    out = cli(*args, timeout=120)
    assert out.returncode == 2, out.stderr
    assert message in out.stderr and "Traceback" not in out.stderr
    assert len(out.stderr.strip().splitlines()) == 1


def test_check_with_missing_results_or_baseline_exits_2(tmp_path):
    baseline = tmp_path / "baseline.json"
    baseline.write_text(json.dumps({"outcomes": {"a|b|0": "success"}, "rates": {"a": {"b": 1.0}}}))
    for args, message in (
        (["--results", str(tmp_path / "none"), "--baseline", str(baseline)], "no results"),
        (
            ["--results", str(tmp_path), "--baseline", str(tmp_path / "no.json")],
            "cannot read baseline",
        ),
    ):
        out = cli("check", *args)
        assert out.returncode == 2 and message in out.stderr, out.stderr
        assert "Traceback" not in out.stderr


def test_malformed_case_and_unwritable_output_exit_2(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text("id = [")
    out = cli("run", "--case", str(bad))
    assert out.returncode == 2 and "not valid TOML" in out.stderr
    # A path below a regular file cannot be created, even by root.
    blocker = tmp_path / "a_file"
    blocker.write_text("")
    out = cli(
        "bench",
        "--case",
        "case1_conveyor",
        "--methods",
        "bic",
        "--seeds",
        "1",
        "--out",
        str(blocker / "sub"),
    )
    assert out.returncode == 2 and "cannot write" in out.stderr


def test_every_command_has_help_with_an_example():
    out = cli("--help")
    for name in ("cases", "demos", "run", "bench", "optimisers", "check", "view"):
        assert name in out.stdout
        sub = cli(name, "--help")
        assert sub.returncode == 0 and "example: lfd-sim" in sub.stdout


def test_run_prints_a_readable_summary_and_json():
    out = cli("run", "--case", "case1_conveyor", "--seed", "0", "--method", "bic")
    assert out.returncode == 0 and "outcome:" in out.stdout
    js = cli("run", "--case", "case1_conveyor", "--seed", "0", "--method", "bic", "--json")
    assert json.loads(js.stdout)["method"] == "bic"


def test_a_resume_runs_again_the_cells_of_another_install_or_case_file(tmp_path):
    spec = SweepSpec((CASE1,), (0,), (METHODS["mean-demo"], METHODS["straight"]))
    out = tmp_path / "sweep"
    assert run_sweep(spec, out).ran == 2
    path = out / "episodes.jsonl"
    first = [json.loads(line) for line in path.read_text().splitlines()]
    edited = [dict(row) for row in first]
    edited[0]["versions"] = {**edited[0]["versions"], "numpy": "0.0.1"}  # another install
    edited[1]["case_hash"] = "0" * 64  # made from another content of the case file
    path.write_text("".join(json.dumps(row) + "\n" for row in edited))
    again = run_sweep(spec, out, resume=True)
    assert (again.ran, again.stale, again.skipped) == (2, 2, 0)
    results, _ = load_results(path)  # the later lines supersede the stale ones
    expected = {r.key: r.comparable() for r in map(EpisodeResult.from_dict, first)}
    assert {r.key: r.comparable() for r in results} == expected
    third = run_sweep(spec, out, resume=True)
    assert (third.ran, third.stale, third.skipped) == (0, 0, 2)
