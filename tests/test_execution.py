"""The execution model: UR5e limits, time-optimal timing, dynamics metrics, the payload."""

from __future__ import annotations

import warnings
from pathlib import Path

import mujoco
import numpy as np
import pytest

import lfd_sim.cases
from lfd_sim.errors import InvalidInputError
from lfd_sim.sim import build_cell, load_case
from lfd_sim.sim.episode import UR5E_LIMITS, PickAndPlace, ball_spilled
from lfd_sim.sim.scene import ARM_JOINTS, ROBOT_PREFIX
from lfd_sim.sim.timing import JointLimits, time_optimal
from lfd_sim.sim.tracker import IKSolver, densify, resolve_joint_path

DT = 0.01


def _check_limits(traj, limits: JointLimits) -> tuple[float, float]:
    """Peak velocity and acceleration shares on the commanded samples and a fine grid."""
    v = np.abs(traj.qd) / limits.velocity
    a = np.abs(traj.qdd) / limits.acceleration
    return float(v.max()), float(a.max())


@pytest.mark.parametrize("seed", range(5))
def test_topp_timing_never_exceeds_a_joint_limit(seed):
    rng = np.random.default_rng(seed)
    # A wobbly random joint path (smooth part plus tremor): the hard case between grid points.
    s = np.linspace(0.0, 1.0, 150)[:, None]
    q = np.sin(2 * np.pi * s * rng.uniform(0.3, 1.5, 6)) * rng.uniform(0.2, 1.0, 6)
    q += 0.002 * rng.standard_normal(q.shape)
    traj = time_optimal(q, UR5E_LIMITS, DT)
    v_share, a_share = _check_limits(traj, UR5E_LIMITS)
    assert v_share <= 1 + 1e-6 and a_share <= 1 + 1e-6
    assert max(traj.check_peaks) <= 1 + 1e-6  # the fine grid, 10 samples per period
    assert max(v_share, a_share) > 0.8  # and it is not timid: some limit is nearly used
    # Rest to rest, ending exactly at the path's end.
    np.testing.assert_allclose(traj.q[-1], q[-1], atol=1e-9)
    np.testing.assert_allclose(traj.qd[-1], 0.0, atol=1e-6)


def _corner_path(radius: float, n: int = 400, total: float = 1.2) -> np.ndarray:
    """Joint path in (q0, q1) of length ``total`` [rad]: two equal legs joined by a quarter
    circle of ``radius``."""
    arc = np.linspace(0.0, np.pi / 2, n // 4)
    half = (total - np.pi * radius / 2) / 2
    leg = np.linspace(0.0, half, n // 2)
    first = np.stack([leg - half, np.full_like(leg, -radius)], 1)  # along +q0 at q1 = -r
    corner = np.stack([radius * np.sin(arc), -radius * np.cos(arc)], 1)  # centre (0, 0)
    second = np.stack([np.full_like(leg, radius), leg], 1)  # along +q1 at q0 = r
    xy = np.vstack([first, corner[1:], second[1:]])
    return np.hstack([xy, np.zeros((xy.shape[0], 4))])


def test_a_sharp_corner_takes_longer_than_a_round_one_of_the_same_length():
    limits = UR5E_LIMITS
    sharp, round_ = _corner_path(0.005), _corner_path(0.2)
    length = [np.linalg.norm(np.diff(p, axis=0), axis=1).sum() for p in (sharp, round_)]
    assert length[0] == pytest.approx(length[1], rel=1e-3)
    t_sharp = time_optimal(sharp, limits, DT).duration
    t_round = time_optimal(round_, limits, DT).duration
    assert t_sharp > 1.1 * t_round


@pytest.mark.parametrize("radius", [0.02, 0.05, 0.1])
def test_speed_at_a_corner_respects_the_closed_form_bound(radius):
    # On a circular arc of curvature kappa = 1/r in (q0, q1) at constant speed v, joint i
    # accelerates by kappa v^2 |n_i|, n the unit normal; at the arc's midpoint n = (1, 1)/sqrt 2
    # so |q_ddot_i| <= a gives v <= sqrt(sqrt(2) a / kappa), and s_ddot = 0 at the slowest
    # point of the arc makes that bound exact there.
    limits = JointLimits(np.full(6, 100.0), np.full(6, 1.0))  # velocity never binds
    traj = time_optimal(_corner_path(radius), limits, DT / 10)
    q = traj.q[:, :2]
    speed = np.linalg.norm(traj.qd[:, :2], axis=1)
    on_arc = (q[:, 0] > 0) & (q[:, 1] < 0)
    mid = np.argmin(np.abs(np.arctan2(q[:, 0], -q[:, 1]) - np.pi / 4) + 10 * ~on_arc)
    bound = np.sqrt(np.sqrt(2) * 1.0 * radius)
    assert speed[mid] <= bound * (1 + 1e-3)
    assert speed[mid] >= 0.8 * bound  # time-optimal: it goes nearly as fast as allowed


def test_timing_rejects_bad_paths():
    with pytest.raises(InvalidInputError, match="shape"):
        time_optimal(np.zeros((5, 3)), UR5E_LIMITS, DT)
    with pytest.raises(InvalidInputError, match="NaN"):
        time_optimal(np.full((5, 6), np.nan), UR5E_LIMITS, DT)
    still = time_optimal(np.zeros((5, 6)), UR5E_LIMITS, DT)
    assert still.q.shape == (1, 6)


def test_torque_limits_and_grip_are_in_the_compiled_model():
    cell = build_cell(load_case("case1_conveyor"))
    m = cell.model
    limits = [m.jnt_actfrcrange[m.joint(ROBOT_PREFIX + j).id] for j in ARM_JOINTS]
    np.testing.assert_array_equal(np.abs(np.array(limits)).max(axis=1), [150] * 3 + [28] * 3)
    assert all(m.jnt_actfrclimited[m.joint(ROBOT_PREFIX + j).id] for j in ARM_JOINTS)
    grip = m.actuator(ROBOT_PREFIX + "gripper/fingers")
    np.testing.assert_array_equal(grip.forcerange, [-20, 20])
    pad = m.geom(ROBOT_PREFIX + "gripper/left_pad")
    assert pad.friction[0] == 1.0


def test_the_ik_resolves_a_cartesian_path_to_joints_within_tolerance():
    cell = build_cell(load_case("case1_conveyor"))
    ik = IKSolver(cell, DT)
    start = ik.tcp()
    path = densify(np.stack([start, start + [0.0, 0.1, -0.05]]), 0.004)
    q, lag = resolve_joint_path(ik, path)
    assert q.shape == (path.shape[0], 6) and lag < 1e-3
    np.testing.assert_allclose(ik.tcp(), path[-1], atol=1e-3)


@pytest.fixture(scope="module")
def cup_cell():
    return build_cell(load_case("case5_open_cup"))


def _carry(amplitude: float, axis: int = 0):
    """From the grasp up, over and down into the box; a square-wave zig-zag on one axis."""

    def adapt(grasp: np.ndarray) -> np.ndarray:
        via = np.array(
            [
                grasp,
                [grasp[0], grasp[1], 0.24],
                [0.30, 0.12, 0.32],
                [0.0, 0.45, 0.26],
                [-0.05, 0.5, 0.16],
                [-0.05, 0.5, 0.05],
            ]
        )
        arc = np.r_[0.0, np.cumsum(np.linalg.norm(np.diff(via, axis=0), axis=1))]
        s = np.linspace(0.0, arc[-1], 800)
        path = np.stack([np.interp(s, arc, via[:, a]) for a in range(3)], 1)
        middle = (s > 0.1) & (s < arc[-1] - 0.15)
        path[middle, axis] += amplitude * np.sign(np.sin(2 * np.pi * s[middle] / 0.02))
        return path

    return adapt


def _run(cell, amplitude: float, timing: str):
    episode = PickAndPlace(cell, np.array([0.45, -0.29]), timing=timing)
    episode.pick()
    return episode.place(_carry(amplitude))


def test_a_violent_zigzag_spills_the_ball_and_a_smooth_carry_does_not(cup_cell):
    # The earlier arc-length profile takes an 8 mm zig-zag at full speed: ~39 m/s^2. At
    # 4 mm (~37 m/s^2) the ball's fate sits on an edge: it spilled on OpenBLAS's Haswell,
    # SkylakeX and Sandybridge kernels with numpy's AVX-512 loops and stayed in the cup on
    # the pinned platform (numpy's AVX2 loops). From 5 mm on it spills on all four.
    violent = _run(cup_cell, 0.008, "min-jerk")
    assert violent.reason == "spilled", (violent.reason, violent.detail)
    assert violent.metrics["tcp_acceleration_peak_m_s2"] > 17.0
    smooth = _run(cup_cell, 0.0, "min-jerk")
    assert smooth.success, (smooth.reason, smooth.detail)
    # Under the joint limits the same zig-zag is slowed down: no spill, a long carry.
    timed = _run(cup_cell, 0.008, "topp")
    assert timed.success, (timed.reason, timed.detail)
    assert timed.metrics["carry_duration_s"] > 3 * smooth.metrics["carry_duration_s"] / 1.5
    assert timed.metrics["tcp_acceleration_peak_m_s2"] < 2.0


def _heavy_case(mass: float):
    """Case 1 with another object mass (a test case, not shipped)."""
    import tomllib

    from lfd_sim.task.case import parse_case

    path = Path(lfd_sim.cases.__file__).parent / "case1_conveyor.toml"
    raw = tomllib.loads(path.read_text())
    raw.update(id=f"test_heavy_{mass:g}", object_mass=mass)
    return parse_case(raw, source="test")


def test_the_grasp_is_friction_limited():
    # Two fingers of 20 N with friction 1 hold at most 40 N: a 1 kg object stays put in a
    # smooth, time-optimal carry but slips out under the violent zig-zag (~37 m/s^2 needs
    # ~47 N); the shipped 0.1 kg cube needs ~5 N there and does not move in the fingers.
    heavy = build_cell(_heavy_case(1.0))
    violent = _run(heavy, 0.004, "min-jerk")
    assert violent.reason == "dropped", (violent.reason, violent.detail)
    assert violent.metrics["slip_max_m"] > 0.05
    calm = _run(heavy, 0.0, "topp")
    assert calm.success, (calm.reason, calm.detail)
    assert calm.metrics["slip_max_m"] < 0.003
    light = _run(build_cell(load_case("case1_conveyor")), 0.004, "min-jerk")
    assert light.metrics["slip_max_m"] < 0.003


def test_ball_spilled_predicate():
    assert not ball_spilled(None, 0.02)
    assert not ball_spilled(np.array([0.019, -0.01, 0.024]), 0.02)
    assert ball_spilled(np.array([0.021, 0.0, 0.01]), 0.02)
    assert ball_spilled(np.array([0.0, -0.3, -0.2]), 0.02)


def test_the_cup_case_compiles_and_steps_without_warnings(cup_cell):
    m = cup_cell.model
    d = mujoco.MjData(m)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        mujoco.mj_forward(m, d)
        for _ in range(500):
            mujoco.mj_step(m, d)
    assert all(d.warning[i].number == 0 for i in range(len(d.warning)))
    assert m.body("ball").id > 0
    assert {m.geom(g).name for g in range(m.ngeom) if m.geom_bodyid[g] == m.body("object").id} >= {
        "object_geom",
        "object_rim_px",
    }


def test_metrics_of_an_episode_carry_the_dynamics(cup_cell):
    out = _run(cup_cell, 0.0, "topp")
    m = out.metrics
    for key in (
        "cycle_time_s",
        "carry_duration_s",
        "tcp_acceleration_peak_m_s2",
        "tcp_acceleration_rms_m_s2",
        "joint_acceleration_peak_rad_s2",
        "joint_acceleration_peak_share",
        "torque_peak_share",
        "slip_max_m",
        "ball_offset_max_m",
        "timing_dilation",
        "executed_squared_jerk_m2_s5",
    ):
        assert m[key] is not None and np.isfinite(m[key]), key
    assert m["cycle_time_s"] > m["carry_duration_s"] > 0
    assert 0 < m["torque_peak_share"] <= 1.0
    assert m["tcp_acceleration_rms_m_s2"] <= m["tcp_acceleration_peak_m_s2"]
    assert 1.0 <= m["timing_dilation"] < 1.5


@pytest.mark.parametrize(
    ("payload", "key"),
    [
        ({"rim_thickness": 0.02}, "payload.rim_thickness"),
        ({"ball_radius": 0.018}, "payload.ball_radius"),
        ({"ball_mass": -1.0}, "payload.ball_mass"),
        ({"lid": True}, "lid"),
    ],
)
def test_bad_payloads_are_refused_naming_the_key(payload, key):
    import tomllib

    from lfd_sim.errors import CaseFileError
    from lfd_sim.task.case import parse_case

    path = Path(lfd_sim.cases.__file__).parent / "case5_open_cup.toml"
    raw = tomllib.loads(path.read_text())
    raw["id"] = "test_payload"
    raw["payload"].update(payload)
    with pytest.raises(CaseFileError, match=key):
        parse_case(raw, source="test")


def test_results_record_their_timing_and_a_directory_holds_one(tmp_path):
    import json

    from lfd_sim.bench import SweepSpec, parse_method, run_sweep
    from lfd_sim.results.episodes import EpisodeResult

    legacy = {
        "case": "c", "seed": 0, "method": "bic", "success": True, "reason": None,
        "detail": "", "schema_version": 1,
    }  # fmt: skip
    assert EpisodeResult.from_dict(legacy).timing == "min-jerk"
    case = load_case("case1_conveyor")
    spec = SweepSpec((case,), (0,), (parse_method("dmp"),), timing="min-jerk")
    run_sweep(spec, tmp_path, workers=1)
    line = json.loads((tmp_path / "episodes.jsonl").read_text().splitlines()[0])
    assert line["timing"] == "min-jerk" and line["schema_version"] == 2
    with pytest.raises(InvalidInputError, match="timed min-jerk, not topp"):
        run_sweep(SweepSpec((case,), (0, 1), (parse_method("dmp"),)), tmp_path, resume=True)
