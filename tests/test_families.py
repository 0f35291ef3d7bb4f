"""Procedural task families: draws deterministic in (family, seed, index), each family's
geometric promise kept, feasible files written byte-identically, and the shipped
generalisation layouts exactly what their draws give."""

from __future__ import annotations

import json
import tomllib
from dataclasses import replace

import numpy as np
import pytest

from lfd_sim.bench import SUITES
from lfd_sim.bench.methods import METHODS
from lfd_sim.bench.runner import run_group
from lfd_sim.errors import CaseFileError
from lfd_sim.learning.data.synthetic import smooth_path
from lfd_sim.learning.path.geometry import min_clearance
from lfd_sim.sim import load_case
from lfd_sim.studies.difficulty import ROUTES_LAYOUTS
from lfd_sim.studies.generate import (
    STAGES,
    case_text,
    generate,
    generation_file,
    intended_outcome,
    pick_failure,
)
from lfd_sim.task.families import (
    BLOCKER_MIN_RADIUS_M,
    FAMILIES,
    GENERALISATION_FAMILIES,
    SLALOM_MIN_GAP_M,
    DrawRejected,
    approach_blocked,
    draw_table,
    generated_layouts,
    layout_id,
    layout_index,
    layout_seed,
    on_fixture,
)
from lfd_sim.task.obstacles import obstacle_primitives


def kept_draws(name: str, n: int, seed: int = 3):
    out = []
    for index in range(n):
        try:
            out.append((index, *draw_table(name, seed, index)))
        except DrawRejected:
            continue
    return out


@pytest.mark.parametrize("name", list(FAMILIES))
def test_a_draw_depends_on_family_seed_and_index_alone(name):
    a = kept_draws(name, 40)[:6]  # the slalom keeps ~1 draw in 8 at its geometry
    assert len(a) >= 2, name
    index, raw, case = a[0]
    again_raw, again = draw_table(name, 3, index)
    assert again_raw == raw and again.content_hash == case.content_hash
    assert case.id == layout_id(name, 3, index)
    others = {c.content_hash for _, _, c in a}
    assert len(others) == len(a)  # different draws, different layouts
    other_seed = [c.content_hash for _, _, c in kept_draws(name, 40, seed=4)]
    assert other_seed, name
    assert not set(other_seed) & others


def test_slalom_columns_block_the_corner_cuts_and_leave_the_demonstrated_path_room():
    draws = kept_draws("slalom", 150)  # ~1 draw in 8 passes the slalom's geometry
    assert len(draws) >= 8
    for _, _raw, case in draws:
        via = np.array(case.demos.via)
        hand = smooth_path(via, 600)
        carry_z = via[1, 2]
        columns = [o.name.startswith("column_") for o in case.obstacles]
        assert 1 <= sum(columns) <= 3 and len(case.obstacles) - sum(columns) <= 1
        for obs, primitive in zip(case.obstacles, obstacle_primitives(case), strict=True):
            # The demonstrated path keeps its stated room in x-y ...
            gap = np.min(np.linalg.norm(hand[:, :2] - obs.pos[:2], axis=1)) - obs.size[0]
            assert gap >= SLALOM_MIN_GAP_M - 1e-4
            if obs.name == "blocker":  # on the direct route (the test below)
                continue
            # ... while some chord between a displaced via-point's neighbours, at the
            # carry's height, runs through the column (a path cutting that corner hits it).
            chords = [np.linspace(via[i - 1], via[i + 1], 200) for i in range(2, len(via) - 2)]
            assert min(min_clearance(c, [primitive]) for c in chords) < 0
            assert obs.pos[2] + obs.size[1] > carry_z  # no way over it


def test_two_routes_pass_the_column_on_either_side_and_their_average_runs_into_it():
    draws = kept_draws("two-routes", 40)
    assert len(draws) >= 5
    for _, _raw, case in draws:
        (column,) = case.obstacles
        (primitive,) = obstacle_primitives(case)
        via, alt = np.array(case.demos.via), np.array(case.demos.alt_via)
        assert np.array_equal(via[[0, -1]], alt[[0, -1]])  # one pick, one release
        routes = [smooth_path(v, 600) for v in (via, alt)]
        sides = []
        for hand in routes:
            gap = np.min(np.linalg.norm(hand[:, :2] - column.pos[:2], axis=1)) - column.size[0]
            assert gap >= SLALOM_MIN_GAP_M - 1e-4
            assert np.min(np.linalg.norm(hand[:, :2], axis=1)) >= BLOCKER_MIN_RADIUS_M - 1e-4
            # Which side: the sign of the cross product of the course's direction at the
            # column with the route's bend seen from the column.
            course = via[4, :2] - via[2, :2]
            bend = hand[np.argmin(np.linalg.norm(hand[:, :2] - column.pos[:2], axis=1)), :2]
            offset = bend - column.pos[:2]
            sides.append(np.sign(course[0] * offset[1] - course[1] * offset[0]))
        assert sides[0] == -sides[1]  # two homotopy classes round the column
        # The pointwise average of the two routes (their mean demonstration) collides.
        assert min_clearance(0.5 * (routes[0] + routes[1]), [primitive]) < 0
        assert column.pos[2] + column.size[1] > via[1, 2]  # no way over it


def test_narrow_passage_slots_are_wider_than_the_cube_and_along_y():
    for _, _, case in kept_draws("narrow-passage", 30):
        left, right, fence = case.obstacles
        assert fence.name == "fence" and fence.pos[1] == left.pos[1]
        width = (left.pos[0] - left.size[0]) - (right.pos[0] + right.size[0])
        assert 2 * case.object_half_size + 0.01 - 1e-4 <= width <= 0.09 + 1e-4
        assert left.pos[1] == right.pos[1] and left.yaw_deg == right.yaw_deg == 0
        # The demonstrated path runs through the slot between the walls.
        hand = smooth_path(np.array(case.demos.via), 2000)
        centre_x = 0.5 * (left.pos[0] + right.pos[0])
        inside = (np.abs(hand[:, 1] - left.pos[1]) < left.size[1]) & (
            np.abs(hand[:, 0] - centre_x) < 0.1
        )
        assert inside.any()
        assert np.all(hand[inside, 0] < left.pos[0] - left.size[0])
        assert np.all(hand[inside, 0] > right.pos[0] + right.size[0])


@pytest.mark.parametrize("name", ["slalom", "narrow-passage"])
def test_the_direct_route_is_blocked_so_skipping_the_demonstrated_route_collides(name):
    draws = kept_draws(name, 150)
    assert len(draws) >= 5
    for _, _, case in draws:
        via = np.array(case.demos.via)
        # From above the pick to above the release at the carry's height: the straight
        # line the `straight` baseline shortens further.
        direct = np.linspace(via[1], [*via[-1][:2], via[1][2]], 400)
        assert min_clearance(direct, list(obstacle_primitives(case))) < 0.02


def test_moving_conveyor_and_cup_draw_what_they_say():
    for _, _, case in kept_draws("moving-conveyor", 10):
        assert 0.02 <= case.conveyor.speed <= 0.10
        assert -0.15 <= case.test.start_offset[1] <= -0.05  # upstream
    for _, _, case in kept_draws("cup", 10):
        assert case.payload is not None
        assert case.demos.via[-1][2] == pytest.approx(0.05)
    for _, _, case in kept_draws("open-carry", 10):
        assert not case.obstacles and case.conveyor.speed == 0


def test_no_kept_draw_blocks_the_approach_or_stands_on_the_belt_or_box():
    for name in ("slalom", "narrow-passage"):
        for _, _, case in kept_draws(name, 40):
            assert approach_blocked(case) == "" and on_fixture(case) == ""
    # A column put on the belt is refused, with its name.
    _, _, case = kept_draws("slalom", 40)[0]
    moved = replace(case, obstacles=(replace(case.obstacles[0], pos=case.conveyor.pos),))
    assert on_fixture(moved) == f"{case.obstacles[0].name} would stand on the belt"


def test_an_unknown_family_is_one_line_with_the_names():
    with pytest.raises(CaseFileError, match="families: open-carry, slalom"):
        draw_table("slalon", 0, 0)


def test_generate_writes_valid_files_byte_identically_and_records_every_fate(tmp_path):
    a = generate("open-carry", 2, 5, tmp_path / "a")
    b = generate("open-carry", 2, 5, tmp_path / "b", workers=2)
    files_a = sorted((tmp_path / "a" / "open-carry").glob("*.toml"))
    files_b = sorted((tmp_path / "b" / "open-carry").glob("*.toml"))
    assert [f.name for f in files_a] == [f.name for f in files_b] and len(files_a) == 2
    for fa, fb in zip(files_a, files_b, strict=True):
        assert fa.read_bytes() == fb.read_bytes()
        case = load_case(fa)  # passes every case-file check
        assert case.id == fa.stem
    record = json.loads((tmp_path / "a" / "open-carry" / generation_file(5)).read_text())
    assert record == a and a["fates"] == b["fates"]
    assert a["kept"] == 2 and a["draws"] == 2 + sum(a["discarded"].values())
    assert a["discard_rate"] == pytest.approx(1 - 2 / a["draws"])
    # The oracle keeps a draw; the earlier rule's verdict is on file beside it.
    assert a["reference"] == "intended-path" and set(a["discarded"]) == set(STAGES)
    rules = a["reference_rules"]
    assert rules["intended-path"] >= 2 and rules["checked"] >= rules["intended-path"]
    assert all(f["mean_demo_succeeds"] in (True, False) for f in a["fates"] if f["stage"] is None)


def test_the_oracle_carries_the_intended_path_and_the_pick_is_checked_at_the_suite_seeds():
    # A layout whose intention clears its obstacles is carried; one whose obstacles are
    # moved onto the demonstrated route (5 % of its clearance) is not.
    assert intended_outcome(load_case("case1_conveyor")).success
    blocked = intended_outcome(load_case("case2_obstacles@gap=0.05"))
    assert not blocked.success and blocked.reason == "collision"
    for seed in range(SUITES["generalisation"]):
        assert pick_failure(load_case("case1_conveyor"), seed) is None


def test_the_shipped_layouts_are_their_draws_and_their_records():
    layouts = generated_layouts()
    for name in FAMILIES:
        mine = generated_layouts(name)
        # The generalisation suite's families ship 20 layouts; two-routes the routes
        # axis's two, the first feasible draws.
        if name in GENERALISATION_FAMILIES:
            assert len(mine) >= 20, name
        else:
            assert tuple(p.stem for p in mine) == ROUTES_LAYOUTS
        record = json.loads((mine[0].parent / generation_file(0)).read_text())
        kept = {f["id"] for f in record["fates"] if f["stage"] is None}
        assert kept == {p.stem for p in mine}
        assert record["kept"] == len(mine)
        for path in mine:
            index, seed = layout_index(path.stem), layout_seed(path.stem)
            raw, case = draw_table(name, seed, index)
            # The file is the draw's text: regenerating it gives the same bytes.
            assert path.read_text() == case_text(raw, name, seed, index)
            assert tomllib.loads(path.read_text())["id"] == case.id
    assert len(layouts) == sum(len(generated_layouts(n)) for n in GENERALISATION_FAMILIES)
    assert set(GENERALISATION_FAMILIES) == set(FAMILIES) - {"two-routes"}


def test_layout_ids_sort_with_their_draws():
    assert layout_id("slalom", 0, 7) < layout_id("slalom", 0, 12)


def test_the_cases_command_generates_and_lists_the_families(tmp_path, capsys):
    from lfd_sim.cli import main

    assert (
        main(
            [
                "cases",
                "generate",
                "--family",
                "cup",
                "--count",
                "1",
                "--seed",
                "7",
                "--out",
                str(tmp_path),
                "--workers",
                "1",
            ]
        )
        == 0
    )
    out = capsys.readouterr().out
    assert "cup: 1 case files from" in out and "discard rate" in out
    assert len(list((tmp_path / "cup").glob("cup-s7-*.toml"))) == 1
    assert (
        main(["cases", "generate", "--family", "cupp", "--count", "1", "--out", str(tmp_path)]) == 2
    )
    assert "unknown family 'cupp'" in capsys.readouterr().err
    assert not (tmp_path / "cupp").exists()
    assert main(["cases"]) == 0
    listing = capsys.readouterr().out
    for name in FAMILIES:
        assert f"  {name}" in listing
    assert "(20 layouts shipped: cup-s0-000 .. cup-s0-019)" in listing


def test_a_smaller_regeneration_removes_its_own_stale_files_only(tmp_path):
    generate("open-carry", 2, 5, tmp_path)
    other = tmp_path / "open-carry" / "open-carry-s6-000.toml"
    other.write_text("# another seed's file\n")
    generate("open-carry", 1, 5, tmp_path)
    left = sorted(p.name for p in (tmp_path / "open-carry").glob("*.toml"))
    assert left == ["open-carry-s5-000.toml", "open-carry-s6-000.toml"]


def test_a_generated_layout_is_found_by_its_id_and_an_unknown_id_is_one_line():
    from lfd_sim.task.families import generated_layout, generated_layouts

    first = generated_layouts("slalom")[0]
    assert generated_layout(first.stem) == first
    with pytest.raises(CaseFileError, match="no generated layout 'slalom-s0-999'"):
        generated_layout("slalom-s0-999")
    # Wherever a case is accepted, a shipped layout's id is its file, axes included.
    assert load_case(first.stem) == load_case(str(first))
    assert load_case(f"{first.stem}@takt=20").base_id == first.stem
    with pytest.raises(CaseFileError, match="the id of a generated layout"):
        load_case("slalom-s0-999")


def test_the_home_tcp_families_draw_with_is_the_models_forward_kinematics():
    # Drawing needs no simulator: the home pose's tcp is written down in the task layer,
    # and must stay what the cell's model gives, to the bit.
    import mujoco

    from lfd_sim.sim.scene import HOME_Q, build_cell
    from lfd_sim.sim.tracker import TCP_SITE
    from lfd_sim.task.case import load_case_file
    from lfd_sim.task.families import HOME_TCP_M

    cell = build_cell(load_case_file("case1_conveyor"))
    data = mujoco.MjData(cell.model)
    data.qpos[cell.joint_qpos()] = HOME_Q
    mujoco.mj_kinematics(cell.model, data)
    assert np.array(data.site(TCP_SITE).xpos).tobytes() == np.array(HOME_TCP_M).tobytes()


def test_a_pick_that_fails_before_any_carry_is_a_discarded_draw_of_every_method():
    # A moving-conveyor draw (seed 2, draw 0) whose object slips in the lift at seed 0:
    # the pick is every method's, so no method is charged with it.
    _, case = draw_table("moving-conveyor", 2, 0)
    assert pick_failure(case, 0) is not None
    results = run_group(case, 0, [METHODS["mean-demo"], METHODS["straight"]])
    assert all(r.discarded and r.reason == "dropped" and "lift" in r.detail for r in results)
