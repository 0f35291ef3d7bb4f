"""Difficulty axes: CASE@axis=value derives a valid case with its own id and hash, each axis
does what it says (closed forms), the levels share the base case's random numbers, and
results record the axis values."""

from __future__ import annotations

import subprocess
import sys
import tomllib
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
import tomlkit

import lfd_sim
from lfd_sim.bench import METHODS, run_cell
from lfd_sim.bench.cell_demos import record_demos, record_heldout
from lfd_sim.errors import CaseFileError
from lfd_sim.learning.data.synthetic import HandMotionModel, smooth_path
from lfd_sim.learning.path.geometry import min_clearance
from lfd_sim.results.episodes import EpisodeResult
from lfd_sim.sim import load_case
from lfd_sim.studies.difficulty import DIFFICULTY_LEVELS, PAPER_TREMOR_LEVEL
from lfd_sim.task.axes import GAP_PATH_SAMPLES, GAP_TOLERANCE_M, paper_tremor, parse_axes
from lfd_sim.task.case import load_case_file
from lfd_sim.task.obstacles import obstacle_primitives
from lfd_sim.task.spec import demonstration_hash


def test_a_derived_case_has_a_canonical_id_and_its_own_hash():
    a = load_case("case2_obstacles@tremor=2,demos=3")
    b = load_case("case2_obstacles@demos=3, tremor=2.0")
    base = load_case("case2_obstacles")
    assert a.id == b.id == "case2_obstacles@demos=3,tremor=2"
    assert a.content_hash == b.content_hash != base.content_hash
    assert (a.base_id, a.seed_id, a.axes) == (base.id, base.id, (("demos", 3.0), ("tremor", 2.0)))
    # An axis at the case's own value leaves the table as it was, but not the id or hash.
    same = load_case("case2_obstacles@tremor=1")
    assert same.demos == base.demos and same.content_hash != base.content_hash
    assert parse_axes("case2_obstacles") == ("case2_obstacles", {})


@pytest.mark.parametrize(
    ("axis", "value", "field", "expected"),
    [
        ("tremor", 2.5, "tremor_rms_m", lambda own: 2.5 * own.tremor_rms_m),
        ("wander", 3.0, "wander_rms_m", lambda own: 3.0 * own.wander_rms_m),
        ("spread", 0.03, "via_jitter_m", lambda own: 0.03),
    ],
)
def test_each_hand_axis_sets_its_parameter_and_nothing_else(axis, value, field, expected):
    base = load_case("case3_narrow_passage")
    case = load_case(f"case3_narrow_passage@{axis}={value}")
    motion, own = case.demos.motion, base.demos.motion
    assert getattr(motion, field) == pytest.approx(expected(own), rel=1e-15)
    assert replace(motion, **{field: 0.0}) == replace(own, **{field: 0.0})
    assert (case.obstacles, case.test, case.box) == (base.obstacles, base.test, base.box)


def test_the_paper_s_trembling_regime_is_the_legacy_hand_s_tremor():
    case = load_case("case1_conveyor")
    level = paper_tremor(case)
    assert level * case.demos.motion.tremor_rms_m == pytest.approx(HandMotionModel().tremor_rms_m)
    # The difficulty study's named level is that factor, rounded to its text.
    assert PAPER_TREMOR_LEVEL == pytest.approx(level, rel=1e-3)
    assert PAPER_TREMOR_LEVEL in DIFFICULTY_LEVELS["tremor"]


def test_wander_needs_a_hand_that_wanders(tmp_path):
    still = tmp_path / "still.toml"
    text = (Path(__file__).parents[1] / "lfd_sim/cases/case1_conveyor.toml").read_text()
    text = text.replace('id = "case1_conveyor"', 'id = "still-hand"')
    still.write_text(text + "\n[demos.motion]\nwander_rms_m = 0.0\n")
    with pytest.raises(CaseFileError, match="has no wander"):
        load_case(f"{still}@wander=2")


def test_demos_and_offset_and_takt_set_their_values():
    assert load_case("case1_conveyor@demos=7").demos.n == 7
    case = load_case("case4_moving_conveyor@offset=0.2")
    base = load_case("case4_moving_conveyor")
    offset, own = np.array(case.test.start_offset), np.array(base.test.start_offset)
    assert np.linalg.norm(offset) == pytest.approx(0.2)
    np.testing.assert_allclose(offset / 0.2, own / np.linalg.norm(own))  # the case's direction
    assert load_case("case1_conveyor@takt=13.5").test.takt_s == 13.5
    assert base.test.takt_s is None


@pytest.mark.parametrize("case_id", ["case2_obstacles", "case3_narrow_passage"])
@pytest.mark.parametrize("factor", [0.3, 0.7, 1.6])
def test_gap_scales_every_obstacles_clearance_to_the_demonstrated_path(case_id, factor):
    base = load_case(case_id)
    case = load_case(f"{case_id}@gap={factor}")
    path = smooth_path(np.array(base.demos.via), GAP_PATH_SAMPLES)
    for before, after, spec in zip(
        obstacle_primitives(base), obstacle_primitives(case), case.obstacles, strict=True
    ):
        c0, c1 = min_clearance(path, [before]), min_clearance(path, [after])
        assert c1 == pytest.approx(factor * c0, abs=GAP_TOLERANCE_M), spec.name
        old = next(o for o in base.obstacles if o.name == spec.name)
        assert spec.pos[2] == old.pos[2] and spec.size == old.size  # moved horizontally


@pytest.mark.parametrize(
    "text, message",
    [
        ("case1_conveyor@tremr=2", "did you mean 'tremor'"),
        ("case1_conveyor@tremor=x", "tremor must be a number"),
        ("case1_conveyor@tremor=-1", "tremor must lie in"),
        ("case1_conveyor@demos=2.5", "whole number"),
        ("case1_conveyor@demos=3,demos=4", "given twice"),
        ("case1_conveyor@", "no axis"),
        ("case1_conveyor@tremor", "not axis=value"),
        ("case1_conveyor@gap=2", "no obstacles"),
        ("case1_conveyor@routes=0.2", "no second route"),
        ("two-routes-s0-000@routes=1.5", "routes must lie in"),
        ("case1_conveyor@offset=0.5", "test.start_offset"),
        ("case9@tremor=2", "unknown case"),
    ],
)
def test_a_bad_axis_is_a_one_line_case_error(text, message):
    with pytest.raises(CaseFileError, match=message) as raised:
        load_case(text)
    assert "\n" not in str(raised.value)


def test_every_level_draws_the_base_cases_random_numbers():
    base = load_case("case2_obstacles")
    same = load_case("case2_obstacles@tremor=1")
    shakier = load_case("case2_obstacles@tremor=3")
    a, b, c = (record_demos(case, 2).demos.positions for case in (base, same, shakier))
    np.testing.assert_array_equal(a, b)  # same table, same seeds: the same demonstrations
    assert not np.array_equal(a, c)


def test_takt_fails_a_slow_cycle_last_and_leaves_everything_else_as_it_was():
    plain = run_cell(load_case("case1_conveyor"), 0, METHODS["bic"])
    loose = run_cell(load_case("case1_conveyor@takt=60"), 0, METHODS["bic"])
    tight = run_cell(load_case("case1_conveyor@takt=5"), 0, METHODS["bic"])
    assert plain.success and loose.success
    assert (tight.success, tight.reason) == (False, "takt")
    assert "over the takt time of 5 s" in tight.detail
    wall = {"wall_time_s"}
    for other in (loose, tight):
        assert other.learning == plain.learning
        assert {k: v for k, v in other.metrics.items() if k not in wall} == {
            k: v for k, v in plain.metrics.items() if k not in wall
        }
    assert (plain.axes, tight.axes) == ({}, {"takt": 5.0})
    assert tight.case == "case1_conveyor@takt=5"
    assert "axes" not in plain.to_dict()  # results of other cases keep their bytes
    assert EpisodeResult.from_dict(tight.to_dict()) == tight


def test_the_cli_validates_and_builds_a_derived_case(tmp_path):
    def cli(*argv: str) -> subprocess.CompletedProcess:
        return subprocess.run(
            [sys.executable, "-m", "lfd_sim.cli", *argv], capture_output=True, text=True
        )

    ok = cli("validate", "case2_obstacles@gap=0.6,tremor=2")
    assert ok.returncode == 0 and "ok  case2_obstacles@gap=0.6,tremor=2" in ok.stdout
    bad = cli("validate", "case2_obstacles@gapp=0.6")
    assert bad.returncode == 2 and bad.stderr.count("\n") == 1 and "did you mean" in bad.stderr
    scene = cli("scene", "--case", "case3_narrow_passage@gap=1.5", "--out", str(tmp_path / "s.xml"))
    assert scene.returncode == 0, scene.stderr
    assert "obstacle_" in (tmp_path / "s.xml").read_text()


def test_a_case_file_whose_name_holds_an_at_sign_is_still_a_file(tmp_path):
    from importlib import resources

    raw = resources.files("lfd_sim.cases").joinpath("case1_conveyor.toml").read_text()
    path = tmp_path / "mine@v2.toml"
    path.write_text(raw.replace('id = "case1_conveyor"', 'id = "mine"'))
    assert load_case(str(path)).id == "mine"


def _passes(path: np.ndarray, point: tuple[float, ...]) -> float:
    """How near a path (N, 3) [m] comes to a point, [m]."""
    return float(np.min(np.linalg.norm(path - np.asarray(point), axis=1)))


def test_routes_sends_the_first_of_the_set_round_the_other_side_and_keeps_held_out_sets():
    base = load_case("two-routes-s0-000")
    level = load_case("two-routes-s0-000@routes=0.4")
    assert base.demos.routes == 0 and level.demos.routes == 0.4
    assert level.demos.on_alternative_route == 2  # 0.4 x 5
    assert [
        load_case(f"two-routes-s0-000@routes={s}").demos.on_alternative_route for s in (0.2, 0.6, 1)
    ] == [1, 3, 5]  # rounded half up
    # The bends round the column are where the two routes part.
    bend, other = base.demos.via[3], base.demos.alt_via[3]
    assert np.linalg.norm(np.subtract(bend, other)) > 0.2
    recorded = record_demos(level, 0)
    assert recorded.intended is not None
    for i, path in enumerate(recorded.intended):
        near, far = (other, bend) if i < 2 else (bend, other)
        assert _passes(path, near) < 0.005 and _passes(path, far) > 0.1, i
    # Held-out sets keep the layout's own route, and are the base case's bit for bit.
    held, held_base = record_heldout(level, 0), record_heldout(base, 0)
    assert held is not None and held_base is not None and held.intended is not None
    assert all(_passes(path, bend) < 0.005 for path in held.intended)
    np.testing.assert_array_equal(held.demos.positions, held_base.demos.positions)
    # routes = 0 is the layout itself: the same demonstrations and hash of demonstrations.
    zero = load_case("two-routes-s0-000@routes=0")
    assert demonstration_hash(zero) == demonstration_hash(base)
    assert demonstration_hash(level) != demonstration_hash(base)


@pytest.mark.parametrize(
    "demos, message",
    [
        ({"alt_via": [[0.45, -0.35, 0.07], [0.3, 0.2, 0.3], [0.0, 0.5, 0.2]]}, "same pick"),
        ({"routes": 0.5}, "no second route"),
    ],
)
def test_a_second_route_must_join_the_same_pick_and_release(tmp_path, demos, message):
    raw = tomllib.loads((Path(lfd_sim.__file__).parent / "cases/case1_conveyor.toml").read_text())
    raw["id"] = "my_routes"
    raw["demos"].update(demos)
    path = tmp_path / "my_routes.toml"
    path.write_text(tomlkit.dumps(raw))
    with pytest.raises(CaseFileError, match=message) as raised:
        load_case_file(path)
    assert "\n" not in str(raised.value)
