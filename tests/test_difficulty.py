"""The difficulty study: breaking points and takt levels by closed form, the levels'
cases, the discrimination count, and a small study end to end (sweep, table, report,
figures), resumed without re-running a cell."""

from __future__ import annotations

import json

import matplotlib.image as mpimg
import pytest

from lfd_sim.bench import METHODS
from lfd_sim.report.data import DIFFICULTY_DIR, DIFFICULTY_FILE
from lfd_sim.report.difficulty import demos_claim, difficulty_markdown
from lfd_sim.results.episodes import EpisodeResult
from lfd_sim.sim import load_case
from lfd_sim.statistics import discrimination, wilson_interval
from lfd_sim.studies.difficulty import (
    DIFFICULTY_LEVELS,
    ROUTES_LAYOUTS,
    _cell_rows,
    applies,
    breaking_point,
    difficulty_study,
    level_cases,
)
from lfd_sim.viz.figures import difficulty_figures


def _result(seed: int, success: bool, cycle: float | None, learned: bool = True) -> EpisodeResult:
    return EpisodeResult(
        case="c",
        seed=seed,
        method="m",
        success=success,
        reason=None if success else ("demo_collision" if not learned else "collision"),
        detail="",
        learning={"learner": "straight"} if learned else {},
        metrics={"cycle_time_s": cycle},
        discarded=not learned,
    )


def test_breaking_point_is_the_last_level_before_the_first_below_the_rate():
    def rows(*rates: float) -> dict:
        return {f"{i:g}": {"rate": r, "ci95": [r - 0.1, r]} for i, r in enumerate(rates)}

    point = breaking_point([0, 1, 2, 3], rows(1.0, 0.9, 0.5, 1.0))
    assert point == {"level": 1, "ci95": [0.8, 0.9], "held": False}
    assert breaking_point([0, 1], rows(0.8, 1.0))["level"] is None  # fails at the easiest
    held = breaking_point([0, 1, 2], rows(1.0, 1.0, 0.95))
    assert (held["level"], held["held"]) == (2, True)  # never breaks in the range


def test_a_takt_level_counts_successes_with_a_cycle_within_it_and_leaves_discards_out():
    results = [
        _result(0, True, 11.0),
        _result(1, True, 12.5),
        _result(2, True, 13.0),
        _result(3, False, None),  # a collision of the learned path
        _result(4, False, None, learned=False),  # the demonstrations could not be recorded
    ]
    row = _cell_rows(results, takt=12.5)
    # The discarded draw is neither a success nor a failure of the method: out of n.
    assert (row["n"], row["successes"], row["discarded"]) == (4, 2, 1)
    assert row["ci95"] == list(wilson_interval(2, 4))
    assert row["rate"] == 0.5
    assert row["median_cycle_time_s"] == pytest.approx(11.75)
    assert row["failures_learned_path"] == 2
    plain = _cell_rows(results)
    assert (plain["successes"], plain["failures_learned_path"]) == (3, 1)


def test_discrimination_counts_disjoint_intervals_and_saturated_methods():
    disjoint, pairs, saturated = discrimination({"a": (10, 10), "b": (0, 10), "c": (5, 10)})
    # Wilson: a [0.72, 1], b [0, 0.28], c [0.24, 0.76]: only a and b are apart.
    assert (disjoint, pairs, saturated) == (1, 3, ["a"])


def test_each_level_runs_the_case_itself_at_its_own_value_else_a_derived_case():
    case = load_case("case2_obstacles")
    runs = level_cases(case)
    assert ("takt", 12.0) not in runs  # read from the base cells, not simulated
    assert runs[("tremor", 1.0)] is case and runs[("demos", 5.0)] is case
    assert runs[("wander", 1.0)] is case and runs[("spread", 0.008)] is case
    assert runs[("outlier", 0.0)] is case and runs[("outlier", 2.0)].demos.outliers == 2
    assert runs[("gap", 1.0)] is case and runs[("offset", 0.05)] is case
    assert runs[("gap", 0.5)].id == "case2_obstacles@gap=0.5"
    assert runs[("demos", 2.0)].demos.n == 2
    assert not any(axis == "gap" for axis, _ in level_cases(load_case("case1_conveyor")))
    # The paper's cases give no second route; the routes layouts are studied along it alone.
    assert not any(axis == "routes" for axis, _ in runs)
    for layout in ROUTES_LAYOUTS:
        two = load_case(layout)
        levels = level_cases(two)
        assert set(levels) == {("routes", v) for v in DIFFICULTY_LEVELS["routes"]}
        assert levels[("routes", 0.0)] is two
        assert levels[("routes", 0.6)].demos.on_alternative_route == 3
        assert applies(two, "routes") and not applies(two, "tremor") and not applies(two, "takt")


def test_a_small_study_end_to_end_and_resumed(tmp_path):
    case = load_case("case1_conveyor")
    straight = (METHODS["straight"],)
    study = difficulty_study(tmp_path, seeds=1, workers=2, methods=straight, cases=(case,))
    on_file = json.loads((tmp_path / DIFFICULTY_FILE).read_text())
    assert on_file == study and study["seeds"] == 1
    axes = study["cases"]["case1_conveyor"]
    assert set(axes) == {"tremor", "wander", "spread", "demos", "outlier", "offset", "takt"}
    for axis, table in axes.items():
        rows = table["methods"]["straight"]["levels"]
        assert [float(v) for v in rows] == list(DIFFICULTY_LEVELS[axis])
        assert all(r["n"] == 1 for r in rows.values()), axis
    # The takt levels are the base cell judged against each takt.
    base = [
        EpisodeResult.from_dict(json.loads(line))
        for line in (tmp_path / DIFFICULTY_DIR / "episodes.jsonl").read_text().splitlines()
    ]
    (plain,) = [r for r in base if r.case == "case1_conveyor"]
    for level, row in axes["takt"]["methods"]["straight"]["levels"].items():
        assert row["successes"] == int(
            plain.success and plain.metrics["cycle_time_s"] <= float(level)
        )
    # Results of derived cases record their axis.
    assert {tuple(r.axes) for r in base} == {
        (),
        ("tremor",),
        ("wander",),
        ("spread",),
        ("demos",),
        ("outlier",),
        ("offset",),
    }
    cells = (tmp_path / DIFFICULTY_DIR / "episodes.jsonl").read_bytes()
    difficulty_study(tmp_path, seeds=1, workers=2, methods=straight, cases=(case,))
    assert (tmp_path / DIFFICULTY_DIR / "episodes.jsonl").read_bytes() == cells  # nothing re-run
    text = "\n".join(difficulty_markdown(study))
    assert "#### case1_conveyor: breaking points" in text and "disjoint" in text
    figures = difficulty_figures(study, tmp_path)
    assert len(figures) == 7
    for path in figures:
        assert mpimg.imread(path).shape[0] > 200


def _claim_10(at4: int, at7: int, slower_at_10: bool) -> tuple[dict, list[EpisodeResult]]:
    """A demos axis of 10 seeds for ibe and ibe-z: ``at4``/``at7`` successes (seeds from
    0), every seed a success at 10 demonstrations, whose cycle is 0.3 s longer than at 7
    (``slower_at_10``) or 0.3 s shorter."""
    cells = []
    for method in ("ibe", "ibe-z"):
        for count, wins in (("4", at4), ("7", at7), ("10", 10)):
            for seed in range(10):
                cycle = 12.0 + 0.01 * seed + (0.3 if slower_at_10 else -0.3) * (count == "10")
                success = seed < wins
                cells.append(
                    EpisodeResult(
                        case=f"c@demos={count}",
                        seed=seed,
                        method=method,
                        success=success,
                        reason=None if success else "collision",
                        detail="",
                        metrics={"cycle_time_s": cycle},
                    )
                )

    def level(count: str, method: str) -> dict:
        k = sum(r.success for r in cells if r.case == f"c@demos={count}" and r.method == method)
        return {"successes": k, "n": 10, "rate": k / 10}

    methods = {
        m: {
            "levels": {n: level(n, m) for n in ("10", "7", "4")},
            "breaking_point": {"level": 4.0 if min(at4, at7) >= 9 else None},
        }
        for m in ("ibe", "ibe-z")
    }
    study = {
        "methods": ["ibe", "ibe-z"],
        "breaking_rate": 0.9,
        "cases": {"c": {"demos": {"methods": methods}}},
    }
    return study, cells


def test_claim_10_needs_4_to_7_demonstrations_to_suffice_and_10_to_cost_something():
    # Both halves: 4 and 7 suffice, and 10 carries slower than 7 in every seed (sign test
    # p = 0.002).
    assert demos_claim(*_claim_10(10, 9, slower_at_10=True), ["c"])[1] == {"c": "reproduced"}
    # Ten demonstrations cost nothing: "too many are not recommended" fails; "suffice" holds.
    assert demos_claim(*_claim_10(10, 10, slower_at_10=False), ["c"])[1] == {"c": "partly"}
    # Four demonstrations lose 6 of the seeds that 10 win (McNemar p = 0.03), and 10 cost
    # nothing: neither half holds.
    assert demos_claim(*_claim_10(4, 10, slower_at_10=False), ["c"])[1] == {"c": "not reproduced"}
    assert demos_claim(None, [], ["c"]) == ([], {})
    row, _ = demos_claim(*_claim_10(4, 10, slower_at_10=True), ["c"])
    assert row[0].startswith("10. ") and "seeds 0-9" in row[2]
    assert "c ibe-z: 4 demos 4/10, 7 demos 10/10" in row[2] and "McNemar p = 1" in row[2]
