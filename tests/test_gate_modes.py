"""The gate's two comparisons, on results made up for the purpose (no simulation): per cell
between equal platforms, by statistics across platforms, and what each lets through."""

from __future__ import annotations

import json
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from lfd_sim.bench import check, make_baseline
from lfd_sim.errors import InvalidInputError
from lfd_sim.numerics import fingerprint
from lfd_sim.results.episodes import EpisodeResult, append_result, record_platforms
from lfd_sim.statistics import mcnemar_exact, paired_shift
from lfd_sim.versions import versions

HERE = fingerprint()
ELSEWHERE = {**HERE, "blas": [{**b, "architecture": "Elsewhere"} for b in HERE["blas"]]}
CASES = ("case_a", "case_b")
METHODS = ("good", "other")
SEEDS = range(8)


def _cells(rng: np.random.Generator) -> list[EpisodeResult]:
    out = []
    for case in CASES:
        for method in METHODS:
            for seed in SEEDS:
                metrics = {
                    "cycle_time_s": round(float(rng.uniform(11.0, 14.0)), 2),
                    "heldout_dtw_mm": float(rng.uniform(10.0, 14.0)),
                }
                out.append(
                    EpisodeResult(case, seed, method, True, None, "", {}, metrics, {}, versions())
                )
    return out


def _write(directory: Path, results: list[EpisodeResult], platform: dict | None) -> Path:
    directory.mkdir(parents=True)
    for r in results:
        append_result(directory / "episodes.jsonl", r)
    if platform is not None:
        record_platforms(directory, [platform], had_cells=False)
    return directory


def _baseline(path: Path, results: list[EpisodeResult], platform: dict | None) -> Path:
    path.write_text(json.dumps(make_baseline(results, "test", platform)))
    return path


def _scaled(results, method: str, factor: float, name: str = "cycle_time_s"):
    return [
        replace(r, metrics={**r.metrics, name: r.metrics[name] * factor})
        if r.method == method
        else r
        for r in results
    ]


@pytest.fixture
def made(tmp_path):
    rng = np.random.default_rng(7)
    results = _cells(rng)
    return results, _baseline(tmp_path / "baseline.json", results, HERE)


def test_the_same_platform_compares_per_cell_and_any_moved_value_fails(tmp_path, made):
    results, baseline = made
    same = check(_write(tmp_path / "same", results, HERE), baseline)
    assert same.passed and same.mode == "per cell", same.regressions
    assert any(n.startswith("32 outcomes and 64 cell values compared") for n in same.notes)
    # One step slower in one cell: a change of behaviour where the bits must repeat.
    one = [
        replace(r, metrics={**r.metrics, "cycle_time_s": r.metrics["cycle_time_s"] + 0.01})
        if r.key == ("case_a", "good", 3)
        else r
        for r in results
    ]
    report = check(_write(tmp_path / "one", one, HERE), baseline)
    assert report.mode == "per cell"
    assert report.regressions == [
        f"case_a|good|3: cycle_time_s {results[3].metrics['cycle_time_s']} -> "
        f"{one[3].metrics['cycle_time_s']}"
    ]


def test_another_platform_compares_by_statistics_and_lets_last_bits_through(tmp_path, made):
    results, baseline = made
    rng = np.random.default_rng(1)
    # Another platform: a step either way in some cells, one K changed elsewhere (3 %),
    # and one outcome flipped each way.
    noisy = [
        replace(
            r,
            metrics={
                **r.metrics,
                "cycle_time_s": r.metrics["cycle_time_s"] + 0.01 * int(rng.integers(-1, 2)),
                "heldout_dtw_mm": r.metrics["heldout_dtw_mm"] * (1 + 1e-12),
            },
        )
        for r in results
    ]
    noisy[5] = replace(noisy[5], metrics={**noisy[5].metrics, "cycle_time_s": 13.9})
    noisy[9] = replace(noisy[9], success=False, reason="takt")
    report = check(_write(tmp_path / "noisy", noisy, ELSEWHERE), baseline)
    assert report.mode == "statistics"
    assert report.passed, report.regressions
    assert any("another or unrecorded numerical platform" in n for n in report.notes)
    assert any("1 of 32 outcomes changed" in n for n in report.notes), report.notes
    # An unrecorded platform (a directory made before fingerprints) is never "the same".
    unknown = check(_write(tmp_path / "unknown", results, None), baseline)
    assert unknown.mode == "statistics" and unknown.passed


@pytest.mark.parametrize(
    ("name", "factor", "fails"),
    [
        ("cycle_time_s", 1.05, True),  # 5 % slower: beyond 1 %
        ("cycle_time_s", 1.005, False),  # 0.5 % slower: within the tolerance
        ("cycle_time_s", 0.9, False),  # faster is no regression
        ("heldout_dtw_mm", 1.05, True),  # paths 5 % farther from the held-out demos
        ("heldout_dtw_mm", 1.015, False),  # within 2 %
    ],
)
def test_across_platforms_a_slower_or_bent_method_still_fails(tmp_path, made, name, factor, fails):
    results, baseline = made
    worse = _scaled(results, "good", factor, name)
    report = check(_write(tmp_path / "worse", worse, ELSEWHERE), baseline)
    assert report.mode == "statistics"
    flagged = [line for line in report.regressions if line.startswith("good on") and name in line]
    assert bool(flagged) == fails, report.regressions
    assert not [line for line in report.regressions if line.startswith("other")]


def test_across_platforms_lost_successes_fail_mcnemar(tmp_path, made):
    results, baseline = made
    lost = [
        replace(r, success=False, reason="collision") if r.method == "good" and r.seed < 6 else r
        for r in results
    ]
    report = check(_write(tmp_path / "lost", lost, ELSEWHERE), baseline)
    assert any(line.startswith("good on all cases: 12 cells lost") for line in report.regressions)
    assert any(line.startswith("good on case_a: 6 cells lost") for line in report.regressions)
    # Two cells of one case lost: a platform could do that much (p = 0.25), no regression.
    two = [
        replace(r, success=False, reason="takt")
        if r.key in {("case_a", "good", 0), ("case_a", "good", 1)}
        else r
        for r in results
    ]
    assert check(_write(tmp_path / "two", two, ELSEWHERE), baseline).passed


def test_a_partial_check_takes_only_the_pairs_on_file(tmp_path, made):
    results, baseline = made
    part = [r for r in results if r.case == "case_b" and r.method == "other"]
    with pytest.raises(InvalidInputError, match="miss"):
        check(_write(tmp_path / "part", part, HERE), baseline)
    report = check(tmp_path / "part", baseline, partial=True)
    assert report.passed and any("1 of 4 (case, method) pairs" in n for n in report.notes)
    with pytest.raises(InvalidInputError, match="none of the baseline"):
        check(_write(tmp_path / "none", part[:3], HERE), baseline, partial=True)


def test_the_tests_behind_the_gate_are_scipys():
    from scipy import stats

    # McNemar's exact test is the binomial test on the discordant pairs.
    assert mcnemar_exact(7, 1) == stats.binomtest(7, 8, alternative="greater").pvalue
    assert mcnemar_exact(0, 0) == 1.0
    shift = paired_shift([10.0] * 8, [10.5, 10.4, 10.6, 10.5, 10.3, 10.7, 10.5, 10.2])
    assert shift is not None and shift.median == pytest.approx(0.05)
    rel = np.array([0.05, 0.04, 0.06, 0.05, 0.03, 0.07, 0.05, 0.02])
    expected = stats.wilcoxon(rel, zero_method="zsplit", alternative="greater").pvalue
    assert shift.p_larger == pytest.approx(expected)
    assert shift.low <= shift.median <= shift.high and shift.exceeds(0.01)
    assert not shift.exceeds(0.06)
