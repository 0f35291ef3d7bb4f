"""The quick suite's difficulty levels and generated layouts let the gate see a method
getting a little worse: ibe-z with its K forced 3 below its search's choice, on the takt
level, fails `check` against the committed baseline's cells of that level."""

from __future__ import annotations

import json
from dataclasses import replace
from pathlib import Path

import pytest

from lfd_sim.bench import (
    METHODS,
    SUITE_LAYOUTS,
    SUITE_LEVELS,
    SUITES,
    SweepSpec,
    check,
    load_results,
    run_sweep,
    runner,
)
from lfd_sim.bench.methods import suite_methods
from lfd_sim.sim import load_case

ROOT = Path(__file__).resolve().parents[1]
BASELINE = ROOT / "benchmarks" / "baseline.json"
GENERALISATION = ROOT / "benchmarks" / "reproduction" / "generalisation" / "episodes.jsonl"
DIFFICULTY = ROOT / "benchmarks" / "reproduction" / "difficulty" / "episodes.jsonl"
LEVEL = "case2_obstacles@takt=11.9"


def test_the_quick_suite_runs_its_levels_and_the_baseline_holds_them():
    baseline = json.loads(BASELINE.read_text())
    assert LEVEL in SUITE_LEVELS["quick"]
    for level in SUITE_LEVELS["quick"]:
        cells = [k for k in baseline["outcomes"] if k.startswith(level + "|")]
        assert len(cells) == len(suite_methods()) * SUITES["quick"], level
        # Chosen where no method reaches 100 %: the gate can see a method get worse.
        assert max(baseline["rates"][level].values()) < 1.0, level


def test_the_quick_suites_takt_level_is_the_one_its_rule_picks():
    # The rule (SUITE_LEVELS' docstring), applied to the committed baseline's case-2 cells.
    import statistics

    baseline = json.loads(BASELINE.read_text())
    cycles: dict[str, list[float]] = {}
    for key, outcome in baseline["outcomes"].items():
        case, method, _ = key.split("|")
        if case == "case2_obstacles" and outcome == "success":
            cycles.setdefault(method, []).append(baseline["cells"][key]["cycle_time_s"])
    medians = [statistics.median(v) for v in cycles.values()]
    every = [c for v in cycles.values() for c in v]

    def admissible(takt: float) -> bool:
        steps = round(takt / 0.01)
        apart = all(abs(round(c / 0.01) - steps) > 1 for c in every)
        rates = [
            sum(round(c / 0.01) <= steps for c in v) / SUITES["quick"] for v in cycles.values()
        ]
        return apart and all(abs(m - takt) > 0.01 + 1e-9 for m in medians) and max(rates) < 1

    grid = [round(11.5 + 0.05 * i, 2) for i in range(31)]
    picked = min((t for t in grid if admissible(t)), key=lambda t: (abs(t - 12.0), t))
    assert LEVEL == f"case2_obstacles@takt={picked:g}"


def test_the_quick_suites_offset_level_is_the_one_its_rule_picks():
    # The rule (SUITE_LEVELS' docstring), applied to the committed difficulty study's case-2
    # offset levels on the quick suite's seeds, over the methods the quick suite runs.
    results, _ = load_results(DIFFICULTY)
    names = {m.label for m in suite_methods()}
    prefix = "case2_obstacles@offset="
    cells: dict[str, dict[str, list[bool]]] = {}
    for r in results:
        if r.case.startswith(prefix) and r.seed < SUITES["quick"] and r.method in names:
            if not r.discarded:
                cells.setdefault(r.case, {}).setdefault(r.method, []).append(r.success)
    assert len(cells) >= 5  # the study's offset levels are on file
    admissible = [
        case
        for case, methods in cells.items()
        if not any(all(s) for s in methods.values()) and any(map(any, methods.values()))
    ]
    picked = sorted(admissible, key=lambda c: float(c.removeprefix(prefix)))[:1]
    assert tuple(picked) == tuple(c for c in SUITE_LEVELS["quick"] if c.startswith(prefix))


def test_the_quick_suites_layouts_are_the_ones_its_rule_picks(tmp_path):
    # The rule (SUITE_LAYOUTS' docstring), applied to the committed generalisation suite.
    results, _ = load_results(GENERALISATION)
    cells: dict[str, dict[str, list[bool]]] = {}
    for r in results:
        if not r.discarded:
            cells.setdefault(r.case, {}).setdefault(r.method, []).append(r.success)
    some = {case: methods for case, methods in cells.items() if any(map(any, methods.values()))}
    both = {case: sum(all(s) for s in methods.values()) for case, methods in some.items()}
    order = sorted(sorted(both), key=both.__getitem__)
    (picked,) = SUITE_LAYOUTS["quick"]
    skipped = order[: order.index(picked)]
    assert skipped == ["narrow-passage-s0-011"]
    # A skipped layout lets some method succeed in all of the quick suite's seeds
    # (the docstring names nearest-demo; the baseline shows the picked one does not).
    spec = SweepSpec(
        tuple(load_case(c) for c in skipped),
        tuple(range(SUITES["quick"])),
        (METHODS["nearest-demo"],),
    )
    run_sweep(spec, tmp_path / "skipped", workers=1)
    ran, _ = load_results(tmp_path / "skipped" / "episodes.jsonl")
    assert len(ran) == SUITES["quick"] and all(r.success for r in ran)


def test_the_quick_suites_layouts_leave_every_method_below_100_percent():
    baseline = json.loads(BASELINE.read_text())
    for layout in SUITE_LAYOUTS["quick"]:
        cells = [k for k in baseline["outcomes"] if k.startswith(layout + "|")]
        assert len(cells) == len(suite_methods()) * SUITES["quick"], layout
        assert max(baseline["rates"][layout].values()) < 1.0, layout


def _foreign(baseline: dict, tmp_path: Path) -> Path:
    """The committed baseline as if another numerical platform had made it."""
    platform = baseline["platform"]
    other = {**platform, "blas": [{**b, "architecture": "Elsewhere"} for b in platform["blas"]]}
    path = tmp_path / "foreign.json"
    path.write_text(json.dumps({**baseline, "platform": other}))
    return path


def _bit_comparable(baseline: dict) -> bool:
    from lfd_sim.numerics import fingerprint, same_numerics
    from lfd_sim.versions import versions

    return baseline["versions"] == versions() and same_numerics(baseline["platform"], fingerprint())


def test_a_slightly_worse_method_fails_the_gate_on_a_level(tmp_path, monkeypatch):
    baseline = json.loads(BASELINE.read_text())
    mine = {k: v for k, v in baseline["outcomes"].items() if k.startswith(f"{LEVEL}|ibe-z|")}
    assert len(mine) == SUITES["quick"]
    chosen = runner.search

    def three_fewer_components(*args, **kwargs):
        found, sf = chosen(*args, **kwargs)
        mu, sigma, k = found.best_index
        return replace(found, best_index=(mu, sigma, max(0, k - 3))), sf

    monkeypatch.setattr(runner, "search", three_fewer_components)
    spec = SweepSpec((load_case(LEVEL),), tuple(range(SUITES["quick"])), (METHODS["ibe-z"],))
    run_sweep(spec, tmp_path / "worse", workers=1)  # in this process: the patch holds
    report = check(tmp_path / "worse", BASELINE, partial=True)
    if not _bit_comparable(baseline):
        pytest.skip("not the baseline's versions and platform: the per-cell gate does not apply")
    assert report.mode == "per cell" and not report.passed
    assert all(LEVEL in line and "ibe-z" in line for line in report.regressions)


def test_an_over_fitting_method_fails_the_gate_on_cycle_time_on_any_platform(tmp_path, monkeypatch):
    # ibe-z with its K forced 10 above its search's choice on case 1: every carry still
    # succeeds, but follows more of the tremor and takes longer (+3 % median on seeds 0-7
    # when this test was written). The gate must see it per cell and across platforms.
    case = load_case("case1_conveyor")
    top = case.search.k_max - case.search.k_min  # the last K index
    chosen = runner.search

    def ten_more_components(*args, **kwargs):
        found, sf = chosen(*args, **kwargs)
        mu, sigma, k = found.best_index
        return replace(found, best_index=(mu, sigma, min(top, k + 10))), sf

    monkeypatch.setattr(runner, "search", ten_more_components)
    spec = SweepSpec((case,), tuple(range(SUITES["quick"])), (METHODS["ibe-z"],))
    run_sweep(spec, tmp_path / "worse", workers=1)  # in this process: the patch holds
    results, _ = load_results(tmp_path / "worse" / "episodes.jsonl")
    assert all(r.success for r in results)
    baseline = json.loads(BASELINE.read_text())
    across = check(tmp_path / "worse", _foreign(baseline, tmp_path), partial=True)
    assert across.mode == "statistics"
    assert any(
        line.startswith("ibe-z on all cases: cycle_time_s grew") for line in across.regressions
    ), (across.regressions, across.notes)
    if _bit_comparable(baseline):
        here = check(tmp_path / "worse", BASELINE, partial=True)
        assert here.mode == "per cell"
        assert any("cycle_time_s" in line for line in here.regressions)


def test_honest_results_on_another_platform_pass_the_gate(tmp_path):
    # A second platform on this machine: unpinned, OpenBLAS's Sandybridge kernel. Its cells
    # differ in their last bits; `check` says so, compares by statistics, and passes.
    import os
    import subprocess
    import sys

    env = {**os.environ, "LFD_SIM_NUMERICS": "native", "OPENBLAS_CORETYPE": "Sandybridge"}
    out = tmp_path / "other"
    cli = [sys.executable, "-m", "lfd_sim.cli"]
    args = ["--case", LEVEL, "--methods", "ibe-z,dmp", "--seeds", str(SUITES["quick"])]
    subprocess.run(
        [*cli, "bench", *args, "--out", str(out), "--no-figure-data", "--workers", "2"],
        env=env,
        check=True,
        capture_output=True,
        timeout=600,
    )
    ran = subprocess.run(
        [*cli, "check", "--results", str(out), "--baseline", str(BASELINE), "--partial"],
        env=env,
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert ran.returncode == 0, ran.stdout + ran.stderr
    assert "comparison: statistics" in ran.stdout, ran.stdout
    assert "openblas Sandybridge" in ran.stdout and "2 of " in ran.stdout
