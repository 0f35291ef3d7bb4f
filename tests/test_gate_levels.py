"""The quick suite's difficulty levels and generated layouts let the gate see a method
getting a little worse: ibe-z with its K forced 3 below its search's choice, on the takt
level, fails `check` against the committed baseline's cells of that level."""

from __future__ import annotations

import json
from dataclasses import replace
from pathlib import Path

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
LEVEL = "case2_obstacles@takt=12"


def test_the_quick_suite_runs_its_levels_and_the_baseline_holds_them():
    baseline = json.loads(BASELINE.read_text())
    assert LEVEL in SUITE_LEVELS["quick"]
    for level in SUITE_LEVELS["quick"]:
        cells = [k for k in baseline["outcomes"] if k.startswith(level + "|")]
        assert len(cells) == len(suite_methods()) * SUITES["quick"], level
        # Chosen where no method reaches 100 %: the gate can see a method get worse.
        assert max(baseline["rates"][level].values()) < 1.0, level


def test_the_quick_suites_layouts_are_the_ones_its_rule_picks():
    # The rule (SUITE_LAYOUTS' docstring), applied to the committed generalisation suite.
    results, _ = load_results(GENERALISATION)
    cells: dict[str, dict[str, list[bool]]] = {}
    for r in results:
        if not r.discarded:
            cells.setdefault(r.case, {}).setdefault(r.method, []).append(r.success)
    some = {case: methods for case, methods in cells.items() if any(map(any, methods.values()))}
    both = {case: sum(all(s) for s in methods.values()) for case, methods in some.items()}
    picked = [min(sorted(both), key=both.__getitem__)]
    assert tuple(picked) == SUITE_LAYOUTS["quick"]


def test_the_quick_suites_layouts_leave_every_method_below_100_percent():
    baseline = json.loads(BASELINE.read_text())
    for layout in SUITE_LAYOUTS["quick"]:
        cells = [k for k in baseline["outcomes"] if k.startswith(layout + "|")]
        assert len(cells) == len(suite_methods()) * SUITES["quick"], layout
        assert max(baseline["rates"][layout].values()) < 1.0, layout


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
    part = {
        "suite": "quick",
        "versions": baseline["versions"],
        "outcomes": mine,
        "rates": {LEVEL: {"ibe-z": baseline["rates"][LEVEL]["ibe-z"]}},
    }
    (tmp_path / "baseline.json").write_text(json.dumps(part))
    report = check(tmp_path / "worse", tmp_path / "baseline.json")
    assert not report.passed
    assert all(LEVEL in line and "ibe-z" in line for line in report.regressions)
