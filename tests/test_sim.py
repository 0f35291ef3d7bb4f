"""The simulated cell: scenes, kinematics, episodes and their failure reasons, demos."""

from __future__ import annotations

from importlib import resources
from pathlib import Path

import mujoco
import numpy as np
import pytest
from scipy.signal import butter, sosfiltfilt

from lfd_sim.errors import CaseFileError, InvalidInputError
from lfd_sim.learning import cut_in
from lfd_sim.learning.data.synthetic import smooth_path
from lfd_sim.sim import (
    Demonstrations,
    build_cell,
    generate_demonstrations,
    in_box,
    load_case,
    run_episode,
    shipped_cases,
)

UR5E_DH = {  # UR e-Series published DH parameters (UR5e), in [m] and [rad]
    "d": [0.1625, 0, 0, 0.1333, 0.0997, 0.0996],
    "a": [0, -0.425, -0.3922, 0, 0, 0],
    "alpha": [np.pi / 2, 0, 0, np.pi / 2, -np.pi / 2, 0],
}


@pytest.fixture(scope="module")
def cells():
    return {cid: build_cell(load_case(cid)) for cid in shipped_cases()}


def nominal_path(cell) -> np.ndarray:
    return smooth_path(np.array(cell.case.demos.via), 200)


SCENES = Path(__file__).resolve().parents[1] / "scenes"


@pytest.mark.parametrize("case_id", shipped_cases())
def test_the_committed_scene_file_is_in_sync_with_its_case(cells, case_id):
    # Regenerate with `lfd-sim scene --case CASE` after changing a case or an asset.
    assert (SCENES / f"{case_id}.xml").read_text() == cells[case_id].xml


@pytest.mark.parametrize("case_id", shipped_cases())
@pytest.mark.parametrize("source", ["composed", "scene file"])
def test_every_scene_steps_one_second_of_random_control_without_warnings(cells, case_id, source):
    if source == "composed":
        m = cells[case_id].model
    else:  # what `python -m mujoco.viewer --mjcf scenes/CASE.xml` loads
        m = mujoco.MjModel.from_xml_path(str(SCENES / f"{case_id}.xml"))
    d = mujoco.MjData(m)
    rng = np.random.default_rng(0)
    lo, hi = m.actuator_ctrlrange[:, 0], m.actuator_ctrlrange[:, 1]
    centre = np.where(np.arange(m.nu) < 6, 0.0, (lo + hi) / 2)
    for _ in range(int(1.0 / m.opt.timestep)):
        d.ctrl[:] = np.clip(centre + rng.normal(0, 0.2, m.nu) * (hi - lo) / 10, lo, hi)
        mujoco.mj_step(m, d)
    assert all(d.warning[i].number == 0 for i in range(len(d.warning)))
    assert np.all(np.isfinite(d.qpos))


def _dh_flange(q: np.ndarray) -> np.ndarray:
    t = np.eye(4)
    for qi, d, a, al in zip(q, UR5E_DH["d"], UR5E_DH["a"], UR5E_DH["alpha"], strict=True):
        ct, st, ca, sa = np.cos(qi), np.sin(qi), np.cos(al), np.sin(al)
        t = t @ np.array(
            [
                [ct, -st * ca, st * sa, a * ct],
                [st, ct * ca, -ct * sa, a * st],
                [0, sa, ca, d],
                [0, 0, 0, 1],
            ]
        )
    return t


def test_forward_kinematics_match_the_dh_table():
    path = resources.files("lfd_sim.assets").joinpath("ur5e", "ur5e.xml")
    m = mujoco.MjModel.from_xml_path(str(path))
    d = mujoco.MjData(m)
    rng = np.random.default_rng(0)
    site = m.site("attachment_site").id
    worst = 0.0
    for _ in range(100):
        q = rng.uniform(-np.pi, np.pi, 6)
        d.qpos[:] = q
        mujoco.mj_kinematics(m, d)
        ref = _dh_flange(q)
        worst = max(worst, float(np.linalg.norm(d.site_xpos[site] - ref[:3, 3])))
        np.testing.assert_allclose(d.site_xmat[site].reshape(3, 3), ref[:3, :3], atol=1e-6)
    assert worst < 0.002


def test_model_carries_ur5e_limits_and_masses():
    path = resources.files("lfd_sim.assets").joinpath("ur5e", "ur5e.xml")
    m = mujoco.MjModel.from_xml_path(str(path))
    masses = [
        m.body(f"{n}_link").mass[0]
        for n in ("shoulder", "upper_arm", "forearm", "wrist_1", "wrist_2", "wrist_3")
    ]
    np.testing.assert_allclose(masses, [3.761, 8.058, 2.846, 1.37, 1.3, 0.365])
    np.testing.assert_allclose(m.jnt_range[2], [-np.pi, np.pi])
    np.testing.assert_allclose(m.jnt_actfrcrange[:, 1], [150, 150, 150, 28, 28, 28])
    assert m.keyframe("home") is not None


@pytest.mark.parametrize("case_id", shipped_cases())
def test_a_good_path_succeeds_and_the_cube_is_in_the_box(cells, case_id):
    cell = cells[case_id]
    path = nominal_path(cell)
    start = np.array(cell.case.demos.via[0][:2]) + np.array(cell.case.test.start_offset)
    out = run_episode(cell, lambda a: cut_in(path, a).points, start)
    assert out.success, (out.reason, out.detail)
    assert in_box(cell, out.object_pos[-1])
    assert out.metrics["tracking_error_max_m"] < cell.case.tracking_tolerance_m


def test_a_straight_path_through_an_obstacle_never_succeeds(cells):
    cell = cells["case2_obstacles"]
    via = np.array(cell.case.demos.via)
    straight = np.linspace(via[1], via[-2], 100)  # through the machine block
    straight = np.vstack([via[0], straight, via[-1]])
    out = run_episode(cell, straight, via[0, :2])
    assert not out.success
    assert out.reason in ("collision", "unreachable", "tracking")


def test_a_release_beside_the_box_is_missed_box(cells):
    cell = cells["case1_conveyor"]
    via = np.array(cell.case.demos.via)
    beside = smooth_path(np.array([via[0], via[1], [0.3, 0.3, 0.2]]), 100)
    out = run_episode(cell, beside, via[0, :2])
    assert not out.success and out.reason in ("missed_box", "dropped")
    assert not in_box(cell, out.object_pos[-1])


def test_a_path_with_nan_points_is_refused(cells):
    cell = cells["case1_conveyor"]
    path = nominal_path(cell)
    path[50] = np.nan
    with pytest.raises(InvalidInputError, match="NaN"):
        run_episode(cell, path, path[0, :2])


def test_an_object_out_of_reach_is_unreachable(cells):
    cell = cells["case1_conveyor"]
    out = run_episode(cell, nominal_path(cell), np.array([1.4, -0.3]), max_sim_time=15.0)
    assert not out.success and out.reason == "unreachable"
    assert all(v is None or np.isfinite(v) for v in out.metrics.values())


def test_a_diverging_simulation_is_detected():
    cell = build_cell(load_case("case1_conveyor"))
    cell.model.opt.timestep = 0.5  # far beyond what the servos tolerate
    out = run_episode(cell, nominal_path(cell), np.array(cell.case.demos.via[0][:2]))
    assert out.reason == "sim_unstable"


def test_demonstrations_tremble_differ_and_repeat_bit_for_bit(cells, tmp_path):
    cell = cells["case1_conveyor"]
    a = generate_demonstrations(cell, 3)
    b = generate_demonstrations(cell, 3)
    for x, y in zip(a.raw, b.raw, strict=True):
        assert np.array_equal(x, y)
    assert not np.allclose(a.demos.positions[0], a.demos.positions[1], atol=1e-3)
    fs = cell.case.demos.motion.sample_rate_hz
    via = np.array(cell.case.demos.via)
    high = butter(4, 4.0, btype="highpass", fs=fs, output="sos")

    def above_4_hz_mm(path: np.ndarray) -> float:
        return float(np.sqrt(np.mean(np.sum(sosfiltfilt(high, path, axis=0) ** 2, axis=1)))) * 1e3

    # The recordings hold the idle time before and after the motion, as a real recorder
    # does; the methods learn from the motion (the shared trimming).
    motion = cell.case.demos.motion
    assert a.motion is not None
    for (first, last), t, recorded in zip(a.motion, a.times, a.raw, strict=True):
        assert t[first] == pytest.approx(motion.idle_before_s, abs=0.3)
        assert t[-1] - t[last] == pytest.approx(motion.idle_after_s, abs=0.3)
        assert np.ptp(recorded[: max(first - 30, 1)], axis=0).max() < 5e-4  # held, to the noise
    # What each demonstration meant: the case's via-points from its own start, smooth;
    # the recording carries the hand's tremor, jerks and the sensor above 4 Hz besides.
    assert a.intended is not None and len(a.intended) == len(a.raw)
    for meant, (_, recorded) in zip(a.intended, a.moving(), strict=True):
        assert meant.shape == recorded.shape
        np.testing.assert_allclose(meant[-1], via[-1], atol=1e-12)
        assert np.linalg.norm(meant[0] - recorded[0]) < 0.01
        assert above_4_hz_mm(recorded) > 10 * above_4_hz_mm(meant)
    a.save(tmp_path / "demos")
    back = Demonstrations.load(tmp_path / "demos")
    assert np.array_equal(back.demos.positions, a.demos.positions)
    assert back.intended is not None and back.motion == a.motion
    assert all(np.array_equal(x, y) for x, y in zip(back.intended, a.intended, strict=True))
    assert back.metadata["case"] == "case1_conveyor"


def test_bad_case_files_get_clear_errors(tmp_path):
    with pytest.raises(CaseFileError, match="shipped cases"):
        load_case("case9_nothing")
    with pytest.raises(CaseFileError, match="cannot read"):
        load_case(tmp_path / "missing.toml")
    bad = tmp_path / "bad.toml"
    bad.write_text("id = [unclosed")
    with pytest.raises(CaseFileError, match="not valid TOML"):
        load_case(bad)
    typo = tmp_path / "typo.toml"
    typo.write_text(
        'id = "x"\ndescription = "y"\n[demos]\nvia = [[0,0,0],[1,1,1]]\n[conveyer]\nspeed = 1\n'
    )
    with pytest.raises(CaseFileError, match="conveyer"):
        load_case(typo)
    kind = tmp_path / "kind.toml"
    kind.write_text(
        'id = "x"\ndescription = "y"\n[demos]\nvia = [[0,0,0],[1,1,1]]\n'
        '[[obstacles]]\nname = "o"\nkind = "torus"\n'
    )
    with pytest.raises(CaseFileError, match="torus"):
        load_case(kind)


@pytest.mark.parametrize("case_id", ["case1_conveyor", "case3_narrow_passage"])
def test_the_direct_ik_qp_solves_minks_qp(cells, case_id):
    # IKSolver assembles mink's QP itself (limits as simple bounds); mink's own assembly
    # through qpsolvers is the reference, near joint limits and obstacles included.
    import mink

    from lfd_sim.sim import IKSolver
    from lfd_sim.sim.scene import HOME_Q

    rng = np.random.default_rng(7)
    for avoid in (True, False):
        ik = IKSolver(cells[case_id], collision_avoidance=avoid)
        assert ik._direct
        for trial in range(150):
            q = HOME_Q + rng.normal(size=6) * 0.3
            if trial % 5 == 0:
                q[2] = np.pi * 0.97  # the elbow near its limit: bounds active
            ik.set_q(q)
            target = ik.tcp() + rng.normal(size=3) * 0.05
            ik.frame_task.set_target(mink.SE3.from_rotation_and_translation(ik._tool_down, target))
            direct, reference = ik._solve_direct(), ik._solve_mink()
            scale = np.abs(reference).max()
            np.testing.assert_allclose(direct, reference, rtol=0, atol=1e-9 * scale)
