"""The pick-and-place episode, its named phases, its success predicates and metrics.

One concept (~600 lines): an episode's phases share the simulation state, the watch of
contacts and the metrics, and splitting them would pass that state between modules.

Phases, in order: ``approach`` above the object, ``descend`` (following the belt),
``grasp`` (close the gripper), ``lift`` 2 cm, ``carry`` along the adapted path (computed
from where the object then is, ending above the box), ``release`` (open), ``retreat``,
``settle``. The first four form the *pick*, which does not depend on the learned path;
the rest form the *place*. :class:`PickAndPlace` runs them separately, so several carry
paths can branch from one simulated pick (:meth:`PickAndPlace.snapshot` /
:meth:`PickAndPlace.restore` copy the MuJoCo data of the cell and of the IK model, which
makes a branched episode bit-identical to one run from the start).

Timing of the carry (``timing``): ``"topp"`` (default) resolves the carry path to a
joint path with the IK and times it time-optimally under the UR5e's joint speed and
acceleration limits (TOPP-RA, :mod:`lfd_sim.sim.timing`), then tracks that joint
trajectory: sharp turns cost time. ``"min-jerk"`` is the earlier profile, kept for
comparison: a minimum-jerk speed profile along the path's arc length (peak
:data:`CARRY_SPEED`), tracked by the IK online, with the joint speed limit only.

Success = the object rests inside the box, no robot/object contact with an obstacle,
the IK kept up (kinematic error within :data:`KINEMATIC_TOLERANCE_M`), the physical
tracking error stays within the case tolerance, and a payload case's ball stays in its
cup. Otherwise the earliest failure is the reason (see ``docs/DEFINITIONS.md``).
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field, replace

import mujoco
import numpy as np

from lfd_sim.errors import InvalidInputError
from lfd_sim.learning.data.synthetic import minimum_jerk
from lfd_sim.learning.path.geometry import min_clearance
from lfd_sim.learning.path.metrics import integrated_squared_jerk, summarise_path
from lfd_sim.sim.physics import GRIPPER_CLOSED, GRIPPER_OPEN, CellSim, ContactWatch
from lfd_sim.sim.scene import HOME_Q, Cell
from lfd_sim.sim.timing import JointLimits, JointTrajectory, time_optimal
from lfd_sim.sim.tracker import (
    MAX_CARRY_WAYPOINTS,
    MAX_JOINT_ACCELERATION,
    MAX_JOINT_SPEED,
    MAX_WAYPOINT_SPACING_M,
    IKSolver,
    densify,
    min_jerk_profile,
    resolve_joint_path,
)
from lfd_sim.task.obstacles import obstacle_primitives

#: The IK state may lag its tcp target by this much before the target is unreachable, [m].
KINEMATIC_TOLERANCE_M = 0.02
#: The object counts as dropped when its centre is this far from the tcp while held, [m].
DROP_DISTANCE_M = 0.04
APPROACH_HEIGHT_M = 0.12  # above the object before the descent, [m]
CARRY_SPEED = 0.25  # peak tcp speed along the learned path, [m/s]
MOVE_SPEED = 0.3  # peak tcp speed of approach and retreat, [m/s]
LIFT_HEIGHT_M = 0.02
LIFT_TIME_S = 0.4
GRASP_HOLD_S = 0.6  # the fingers close while the tcp holds still (or follows the belt)
RELEASE_HOLD_S = 0.6  # the fingers open above the box
RETREAT_HEIGHT_M = 0.08
SETTLE_S = 0.5  # the released object comes to rest
#: Simulated-time budget of an episode, [s]. It catches a stuck simulation, not a slow
#: path: a carry timed under the joint limits may take tens of seconds along a path of
#: many sharp turns, and that cost is reported as cycle time, not as a failure.
MAX_SIM_TIME_S = 120.0
#: Phases in which the gripper holds the object.
HOLDING_PHASES = ("lift", "carry")
#: Ways to time the carry (module docstring).
TIMINGS = ("topp", "min-jerk")
#: The control period of an episode, [s]: cycle times are whole multiples of it.
CONTROL_DT_S = 0.01
#: The UR5e's joint limits used by the time-optimal timing (assets/ur5e/README.md).
UR5E_LIMITS = JointLimits(np.full(6, MAX_JOINT_SPEED), np.full(6, MAX_JOINT_ACCELERATION))
#: Per-step quantities logged besides the targets (see _drive).
_LOG_KEYS = (
    "t",
    "target",
    "ik",
    "sim",
    "obj",
    "phase",
    "grip",
    "vel",
    "qvel",
    "tau",
    "rel",
    "ball",
)


@dataclass
class EpisodeOutcome:
    """What happened in one episode.

    Attributes:
        success: All predicates held.
        reason: ``None`` on success, else one of :data:`~lfd_sim.results.reasons.FAILURE_REASONS`.
        detail: A sentence on the failure.
        metrics: Scalars (errors in [m], durations in [s], clearance in [m], ...);
            ``None`` where undefined (no obstacles: no clearance).
        times: Control-step times, shape (M,), in [s].
        target: tcp targets, shape (M, 3), in [m].
        tcp_ik: IK tcp positions, shape (M, 3).
        tcp_sim: Simulated tcp positions, shape (M, 3).
        object_pos: Object centre, shape (M, 3).
        phase: Phase name per step, length M.
        gripper: Finger opening per step, shape (M,), in [m].
        body_names: Names of the moving bodies, when recorded.
        body_pos: Their positions, shape (M, B, 3), in [m], when recorded.
        body_quat: Their orientations, shape (M, B, 4), wxyz, when recorded.
        qpos: The cell's whole ``qpos`` per step, shape (M, nq), when recorded: the
            state a video frame is rendered from (by kinematics, not re-simulation).
    """

    success: bool
    reason: str | None
    detail: str
    metrics: dict[str, float | None]
    times: np.ndarray = field(repr=False)
    target: np.ndarray = field(repr=False)
    tcp_ik: np.ndarray = field(repr=False)
    tcp_sim: np.ndarray = field(repr=False)
    object_pos: np.ndarray = field(repr=False)
    phase: list[str] = field(repr=False)
    gripper: np.ndarray = field(default_factory=lambda: np.zeros(0), repr=False)
    body_names: tuple[str, ...] = ()
    body_pos: np.ndarray | None = field(default=None, repr=False)
    body_quat: np.ndarray | None = field(default=None, repr=False)
    qpos: np.ndarray | None = field(default=None, repr=False)


def object_start_position(cell: Cell, xy: np.ndarray) -> np.ndarray:
    """Object centre resting on the belt at x-y ``xy`` (2,), in [m]."""
    c = cell.case.conveyor
    return np.array([xy[0], xy[1], c.pos[2] + c.size[2] + cell.case.object_half_size])


def in_box(cell: Cell, pos: np.ndarray) -> bool:
    """Predicate ``missed_box`` (negated): a point lies inside the box's inner volume."""
    b = cell.case.box
    lo = np.array([b.pos[0] - b.inner_half[0], b.pos[1] - b.inner_half[1], b.pos[2]])
    hi = np.array([b.pos[0] + b.inner_half[0], b.pos[1] + b.inner_half[1], b.pos[2] + b.height])
    return bool(np.all(pos >= lo) and np.all(pos <= hi))


def ik_lags(tcp_ik: np.ndarray, target: np.ndarray) -> float | None:
    """Predicate ``unreachable``: the IK's lag [m] when it exceeds the tolerance, else None."""
    lag = float(np.linalg.norm(tcp_ik - target))
    return lag if lag > KINEMATIC_TOLERANCE_M else None


def object_left_gripper(phase: str, object_pos: np.ndarray, tcp: np.ndarray) -> bool:
    """Predicate ``dropped``: while held, the object's centre is too far from the tcp."""
    return phase in HOLDING_PHASES and bool(np.linalg.norm(object_pos - tcp) > DROP_DISTANCE_M)


def ball_spilled(ball_in_object: np.ndarray | None, object_half_size: float) -> bool:
    """Predicate ``spilled``: the ball's centre has left the cup's footprint, i.e. lies
    beyond the rim's outer faces (in the object's frame, |x| or |y| > the half size)."""
    if ball_in_object is None:
        return False
    return bool(max(abs(ball_in_object[0]), abs(ball_in_object[1])) > object_half_size)


def tracking_exceeded(errors_m: np.ndarray, tolerance_m: float) -> bool:
    """Predicate ``tracking``: the physical tcp error ever exceeded the case tolerance."""
    return bool(errors_m.max() > tolerance_m)


@dataclass
class _Snapshot:
    """The whole episode state after the pick (see :meth:`PickAndPlace.snapshot`)."""

    sim_data: mujoco.MjData
    ik_data: mujoco.MjData
    contact: ContactWatch
    log: dict[str, list]
    poses: list
    failures: dict[str, tuple[float, str]]
    ok: bool
    pick_wall_s: float


class PickAndPlace:
    """One pick-and-place on the simulated UR5e, phase by phase.

    Args:
        cell: The compiled case.
        object_xy: Object start on the belt, (2,), in [m].
        control_dt: Control period, in [s].
        max_sim_time: Simulated-time budget, in [s]; beyond it the episode times out.
        record_bodies: Also keep every moving body's pose and the whole ``qpos`` per step
            (for traces and videos).
        timing: How the carry is timed, one of :data:`TIMINGS`.
    """

    def __init__(
        self,
        cell: Cell,
        object_xy: np.ndarray,
        *,
        control_dt: float = CONTROL_DT_S,
        max_sim_time: float = MAX_SIM_TIME_S,
        record_bodies: bool = False,
        timing: str = "topp",
    ) -> None:
        if timing not in TIMINGS:
            raise InvalidInputError(f"timing must be one of {', '.join(TIMINGS)}, got {timing!r}")
        self.timing = timing
        self.cell = cell
        self.dt = control_dt
        self.max_sim_time = max_sim_time
        self.record_bodies = record_bodies
        self.sim = CellSim(cell, control_dt)
        self.ik = IKSolver(cell, control_dt)
        self.start = object_start_position(cell, np.asarray(object_xy, dtype=np.float64))
        self.sim.reset(HOME_Q, self.start)
        self.ik.reset(HOME_Q)
        self.belt = np.array([0.0, cell.case.conveyor.speed, 0.0])
        self.log: dict[str, list] = {k: [] for k in _LOG_KEYS}
        self.dilation: float | None = None
        # Per step when recorded: body positions, body quaternions, the whole qpos.
        self.poses: list[tuple[np.ndarray, np.ndarray, np.ndarray]] = []
        # First occurrence of each failure: reason -> (time [s], detail).
        self.failures: dict[str, tuple[float, str]] = {}
        self.ok = True
        self.pick_wall_s = 0.0
        self.picked = False

    # -- phases ------------------------------------------------------------------------

    def pick(self) -> bool:
        """Phases approach, descend, grasp and lift; return whether the episode goes on."""
        wall0 = time.perf_counter()
        start, belt, dt = self.start, self.belt, self.dt
        # Where to meet the object: on a moving belt, where it will be when the tcp arrives.
        above = start + [0, 0, APPROACH_HEIGHT_M]
        # The descent follows the belt so that the object stays centred between the fingers.
        t_above = t_meet = 0.0
        for _ in range(4):  # fixed point on the arrival times
            approach = self._line(self.ik.tcp(), above + belt * t_above)
            descend = self._line(above + belt * t_above, start + belt * t_meet)
            t_above = len(approach) * dt
            t_meet = t_above + len(descend) * dt
        ok = self._drive(approach, "approach", GRIPPER_OPEN)
        ok = ok and self._drive(descend, "descend", GRIPPER_OPEN)
        ok = ok and self._hold(GRASP_HOLD_S, "grasp", GRIPPER_CLOSED, moving=bool(np.any(belt)))
        if ok:
            # Lift clear of the belt first (moving with it), so a running belt cannot drag
            # the held object while the carry path starts slowly.
            grasped = np.asarray(self.log["target"][-1])
            n_lift = int(round(LIFT_TIME_S / dt))
            tau = np.linspace(0.0, 1.0, n_lift + 1)[1:, None]
            lift = grasped + belt * tau * LIFT_TIME_S + [0, 0, LIFT_HEIGHT_M] * minimum_jerk(tau)
            ok = self._drive(lift, "lift", GRIPPER_CLOSED)
        self.ok, self.picked = ok, True
        self.pick_wall_s = time.perf_counter() - wall0
        return ok

    def place(self, adapt: Callable[[np.ndarray], np.ndarray] | np.ndarray) -> EpisodeOutcome:
        """Phases carry, release, retreat and settle (if the pick went well), then score.

        Args:
            adapt: The carry path, shape (N, 3) in [m], from the grasp point to the
                release point, or a callable grasp point (3,) -> such a path.

        Raises:
            InvalidInputError: a path with non-finite points or fewer than 2 points.
        """
        if not self.picked:
            self.pick()
        wall0 = time.perf_counter()
        carry_path = None
        ok = self.ok
        if ok:
            grasp_point = np.asarray(self.log["target"][-1])
            path = adapt(grasp_point) if callable(adapt) else np.asarray(adapt, dtype=np.float64)
            carry_path = check_carry_path(path)
            # Join the grasp point to the path's first point (equal for a cut-in path).
            joined = np.vstack([grasp_point, path])
            if self.timing == "topp":
                ok = self._carry_time_optimal(joined)
            else:
                carry = min_jerk_profile(joined, CARRY_SPEED, self.dt)
                ok = self._drive(carry, "carry", GRIPPER_CLOSED)
            ok = ok and self._hold(RELEASE_HOLD_S, "release", GRIPPER_OPEN)
            here = np.asarray(self.log["target"][-1])
            ok = ok and self._drive(
                self._line(here, here + [0, 0, RETREAT_HEIGHT_M]), "retreat", GRIPPER_OPEN
            )
            ok = ok and self._hold(SETTLE_S, "settle", GRIPPER_OPEN)
        wall_s = self.pick_wall_s + time.perf_counter() - wall0
        return self._score(carry_path, wall_s)

    # -- branching ---------------------------------------------------------------------

    def snapshot(self) -> _Snapshot:
        """The state after :meth:`pick`, to :meth:`restore` before each carry path."""
        if not self.picked:
            self.pick()
        return _Snapshot(
            sim_data=_copy_data(self.cell.model, self.sim.data),
            ik_data=_copy_data(self.ik.configuration.model, self.ik.configuration.data),
            contact=self.sim.contact,
            log={k: list(v) for k, v in self.log.items()},
            poses=list(self.poses),
            failures=dict(self.failures),
            ok=self.ok,
            pick_wall_s=self.pick_wall_s,
        )

    def _carry_time_optimal(self, path: np.ndarray) -> bool:
        """The carry resolved to joints by the IK, timed by TOPP-RA, then tracked."""
        t = float(self.sim.data.time)
        q_start = self.ik.q
        waypoints = densify(path, MAX_WAYPOINT_SPACING_M, MAX_CARRY_WAYPOINTS)
        q_path, lag = resolve_joint_path(self.ik, waypoints, give_up_m=KINEMATIC_TOLERANCE_M)
        if lag > KINEMATIC_TOLERANCE_M:
            # The earliest failure, known before the carry starts: nothing to simulate.
            self.failures.setdefault(
                "unreachable",
                (t, f"the IK cannot reach the carry path: {lag * 1000:.0f} mm short of it"),
            )
            self.ik.set_q(q_start)
            return False
        trajectory = time_optimal(np.vstack([q_start, q_path]), UR5E_LIMITS, self.dt)
        self.dilation = trajectory.dilation
        self.ik.set_q(q_start)
        if t + trajectory.duration > self.max_sim_time:
            # Known before a step is simulated: the episode would run out of time.
            self.failures.setdefault(
                "timeout",
                (
                    t + trajectory.duration,
                    f"the time-optimal carry takes {trajectory.duration:.0f} s, beyond the "
                    f"{self.max_sim_time:.0f} s budget",
                ),
            )
            return False
        return self._drive_joints(trajectory, "carry", GRIPPER_CLOSED)

    def restore(self, snap: _Snapshot) -> None:
        """Return to a :meth:`snapshot` (every MuJoCo field copied: bit-identical)."""
        mujoco.mj_copyData(self.sim.data, self.cell.model, snap.sim_data)
        cfg = self.ik.configuration
        mujoco.mj_copyData(cfg.data, cfg.model, snap.ik_data)
        self.sim.contact = snap.contact  # ContactWatch is replaced, never mutated
        self.log = {k: list(v) for k, v in snap.log.items()}
        self.poses = list(snap.poses)
        self.failures = dict(snap.failures)
        self.ok = snap.ok
        self.pick_wall_s = snap.pick_wall_s
        self.picked = True
        self.dilation = None

    # -- stepping ----------------------------------------------------------------------

    def _line(self, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        return min_jerk_profile(np.stack([a, b]), MOVE_SPEED, self.dt)

    def _drive(self, targets: np.ndarray, phase: str, grip: float) -> bool:
        """Track tcp targets (M, 3) [m] with the online IK, one control step each."""
        ik = self.ik
        for target in targets:
            v = ik.step(target)
            if not self._step(target, ik.q, v, phase, grip):
                return False
        return True

    def _drive_joints(self, trajectory: JointTrajectory, phase: str, grip: float) -> bool:
        """Track a timed joint trajectory; the IK state follows it (its tcp is the target)."""
        ik = self.ik
        for q, qd in zip(trajectory.q, trajectory.qd, strict=True):
            ik.set_q(q)
            if not self._step(ik.tcp(), q, qd, phase, grip):
                return False
        return True

    def _step(
        self, target: np.ndarray, q_ref: np.ndarray, v_ref: np.ndarray, phase: str, grip: float
    ) -> bool:
        """One control step: command, log, check every predicate; False ends the episode."""
        sim, ik, log, failures = self.sim, self.ik, self.log, self.failures
        ok = sim.step(q_ref, v_ref, grip)
        t = float(sim.data.time)
        tcp_ik, tcp_sim, obj = ik.tcp(), sim.tcp, sim.object_pos
        ball = sim.ball_in_object()
        row = (
            t,
            target,
            tcp_ik,
            tcp_sim,
            obj,
            phase,
            sim.gripper_opening,
            sim.tcp_velocity(),
            sim.arm_qvel,
            sim.arm_torque,
            sim.object_in_tcp(),
            ball,
        )
        for key, val in zip(log, row, strict=True):
            log[key].append(val)
        if self.record_bodies:
            self.poses.append((*sim.body_poses(), sim.data.qpos.copy()))
        if not ok:
            failures.setdefault("sim_unstable", (t, f"simulation diverged during {phase}"))
            return False
        lag = ik_lags(tcp_ik, target)
        if lag is not None:
            failures.setdefault(
                "unreachable",
                (t, f"IK fell {lag * 1000:.0f} mm behind its target during {phase}"),
            )
        if sim.contact.time is not None and sim.contact.pair is not None:
            pair = sim.contact.pair
            failures.setdefault("collision", (sim.contact.time, f"contact {pair[0]} / {pair[1]}"))
        if object_left_gripper(phase, obj, tcp_sim):
            failures.setdefault("dropped", (t, f"the object left the gripper during the {phase}"))
        if ball_spilled(ball, self.cell.case.object_half_size):
            failures.setdefault("spilled", (t, f"the ball left the cup during the {phase}"))
        if t > self.max_sim_time:
            failures.setdefault("timeout", (t, f"simulated time exceeded {self.max_sim_time} s"))
            return False
        return True

    def _hold(self, seconds: float, phase: str, grip: float, moving: bool = False) -> bool:
        here = self.log["target"][-1] if self.log["target"] else self.ik.tcp()
        n = int(round(seconds / self.dt))
        steps = (np.arange(1, n + 1) * self.dt)[:, None]
        offsets = steps * self.belt if moving else np.zeros((n, 3))
        return self._drive(here + offsets, phase, grip)

    # -- scoring -----------------------------------------------------------------------

    def _dynamics(self, carry_mask: np.ndarray, times: np.ndarray) -> dict[str, float | None]:
        """Cycle time and the dynamics of the carry (see docs/DEFINITIONS.md)."""
        log, dt = self.log, self.dt
        phases = log["phase"]
        out: dict[str, float | None] = {}
        done = [i for i, p in enumerate(phases) if p == "retreat"]
        out["cycle_time_s"] = float(times[done[-1]]) if done else None
        out["carry_duration_s"] = float(carry_mask.sum() * dt) if carry_mask.any() else None
        if self.dilation is not None:
            out["timing_dilation"] = self.dilation
        idx = np.flatnonzero(carry_mask)
        if idx.size >= 3:
            # Within the carry: the step into it (from the lift, which on a moving belt ends
            # at belt speed while the carry starts from rest) is the same for every path.
            span = idx
            vel = np.asarray(log["vel"])[span]
            acc = np.linalg.norm(np.diff(vel, axis=0), axis=1) / dt
            out["tcp_acceleration_peak_m_s2"] = float(acc.max())
            out["tcp_acceleration_rms_m_s2"] = float(np.sqrt((acc**2).mean()))
            qacc = np.abs(np.diff(np.asarray(log["qvel"])[span], axis=0)) / dt
            out["joint_acceleration_peak_rad_s2"] = float(qacc.max())
            out["joint_acceleration_peak_share"] = float((qacc / UR5E_LIMITS.acceleration).max())
            limits = self.sim.torque_limits
            tau = np.abs(np.asarray(log["tau"])[idx])
            out["torque_peak_share"] = float((tau / limits).max())
        held = np.flatnonzero([p in HOLDING_PHASES for p in phases])
        if held.size:
            rel = np.asarray(log["rel"])[held]
            out["slip_max_m"] = float(np.linalg.norm(rel - rel[0], axis=1).max())
        balls = [b for b in log["ball"] if b is not None]
        if balls:
            out["ball_offset_max_m"] = float(np.abs(np.asarray(balls)[:, :2]).max())
        return out

    def _score(self, carry_path: np.ndarray | None, wall_s: float) -> EpisodeOutcome:
        cell, log, dt = self.cell, self.log, self.dt
        failures = dict(self.failures)
        times = np.asarray(log["t"])
        target, tcp_ik, tcp_sim = (np.asarray(log[k]) for k in ("target", "ik", "sim"))
        obj = np.asarray(log["obj"])
        phases = log["phase"]
        carry_mask = np.array([p == "carry" for p in phases])
        kin_err = np.linalg.norm(tcp_ik - target, axis=1)
        phys_err = np.linalg.norm(tcp_sim - target, axis=1)
        final_obj = obj[-1] if len(obj) else self.start
        landed = in_box(cell, final_obj)
        if "dropped" in failures and landed:
            del failures["dropped"]  # let go over the box: it landed where it should
        if not failures and not landed:
            failures["missed_box"] = (
                float(times[-1]),
                f"the object ended at {np.round(final_obj, 3).tolist()}, outside the box",
            )
        if not failures and tracking_exceeded(phys_err, cell.case.tracking_tolerance_m):
            failures["tracking"] = (
                float(times[np.argmax(phys_err)]),
                f"physical tracking error reached {phys_err.max() * 1000:.1f} mm",
            )
        # The earliest failure is the reason.
        reason = min(failures, key=lambda r: failures[r][0]) if failures else None
        detail = failures[reason][1] if reason else ""

        executed = tcp_sim[carry_mask] if carry_mask.any() else tcp_sim
        metrics: dict[str, float | None] = {
            "kinematic_error_rms_m": float(np.sqrt((kin_err**2).mean())),
            "kinematic_error_max_m": float(kin_err.max()),
            "tracking_error_rms_m": float(np.sqrt((phys_err[carry_mask] ** 2).mean()))
            if carry_mask.any()
            else float("nan"),
            "tracking_error_max_m": float(phys_err.max()),
            "min_clearance_m": min_clearance(executed, obstacle_primitives(cell.case)),
            "episode_sim_time_s": float(times[-1]),
            "wall_time_s": wall_s,
        }
        if carry_mask.sum() >= 4:
            metrics["executed_squared_jerk_m2_s5"] = integrated_squared_jerk(executed, dt)
        metrics.update(self._dynamics(carry_mask, times))
        reason, detail = takt_verdict(
            reason, detail, metrics.get("cycle_time_s"), cell.case.test.takt_s, self.dt
        )
        if carry_path is not None and carry_path.shape[0] >= 4:
            # Geometry of the commanded carry path (evenly spaced points: curvature is
            # ill-conditioned where a time-sampled trajectory stands still).
            summary = summarise_path(carry_path, 1.0)
            metrics.update({f"path_{k}": v for k, v in summary.items() if "jerk" not in k})
        # JSON has no inf/nan: a clearance with no obstacles, for instance, becomes None.
        metrics = {
            k: (float(v) if v is not None and np.isfinite(v) else None) for k, v in metrics.items()
        }
        names: tuple[str, ...] = ()
        body_pos = body_quat = qpos = None
        if self.record_bodies and self.poses:
            names = tuple(cell.model.body(int(b)).name for b in self.sim.moving_bodies)
            body_pos = np.stack([p for p, _, _ in self.poses])
            body_quat = np.stack([q for _, q, _ in self.poses])
            qpos = np.stack([s for _, _, s in self.poses])
        return EpisodeOutcome(
            reason is None,
            reason,
            detail,
            metrics,
            times,
            target,
            tcp_ik,
            tcp_sim,
            obj,
            phases,
            np.asarray(log["grip"]),
            names,
            body_pos,
            body_quat,
            qpos,
        )


def meets_takt(cycle_s: float | None, takt_s: float, control_dt: float = CONTROL_DT_S) -> bool:
    """Whether a cycle of ``cycle_s`` meets a takt of ``takt_s`` [s], in whole control steps.

    A cycle time is a sum of control periods, so it is off a whole number of steps by
    ~1e-12 s, and on another platform by a step or so: a comparison of the floats would
    decide on that rounding where a cycle ends on the takt. So the cycle's steps (its
    time over the period, rounded) must be at most the takt's (its time over the period,
    rounded down: a takt between two steps admits the step before it). A cycle that did
    not finish (None) never meets a takt.
    """
    if cycle_s is None:
        return False
    return round(cycle_s / control_dt) <= math.floor(takt_s / control_dt + 1e-9)


def takt_verdict(
    reason: str | None,
    detail: str,
    cycle_s: float | None,
    takt_s: float | None,
    control_dt: float = CONTROL_DT_S,
) -> tuple[str | None, str]:
    """An episode's (reason, detail) once its takt is judged: ``"takt"`` when every other
    predicate held but the cycle did not meet ``takt_s`` (:func:`meets_takt`, or did not
    finish); the given ones otherwise, and always without a takt (``takt_s`` None)."""
    if reason is None and takt_s is not None and not meets_takt(cycle_s, takt_s, control_dt):
        # Last, as a production cell judges a cycle: only a cycle that did everything
        # else right can be too slow.
        shown = "did not finish" if cycle_s is None else f"took {cycle_s:.2f} s"
        return "takt", f"the cycle {shown}, over the takt time of {takt_s:g} s"
    return reason, detail


def with_takt(outcome: EpisodeOutcome, takt_s: float | None) -> EpisodeOutcome:
    """The outcome of an episode judged without a takt (the case's ``test.takt_s`` None),
    judged with ``takt_s``: the same episode, as the case with that takt simulates it
    (nothing but the last predicate reads the takt)."""
    if outcome.reason == "takt":
        raise ValueError("with_takt needs an episode judged without a takt")
    reason, detail = takt_verdict(
        outcome.reason, outcome.detail, outcome.metrics.get("cycle_time_s"), takt_s
    )
    return replace(outcome, success=reason is None, reason=reason, detail=detail)


def check_carry_path(path: np.ndarray) -> np.ndarray:
    """The carry path as given, after checking its shape (N >= 2, 3) and finiteness.

    Raises:
        InvalidInputError: a path of another shape or with NaN/infinite points.
    """
    if path.ndim != 2 or path.shape[0] < 2 or path.shape[1] != 3:
        raise InvalidInputError(f"the carry path must have shape (N >= 2, 3), got {path.shape}")
    if not np.all(np.isfinite(path)):
        raise InvalidInputError("the carry path holds NaN or infinite points")
    return path


def _copy_data(model: mujoco.MjModel, data: mujoco.MjData) -> mujoco.MjData:
    out = mujoco.MjData(model)
    mujoco.mj_copyData(out, model, data)
    return out


def run_episode(
    cell: Cell,
    adapt: Callable[[np.ndarray], np.ndarray] | np.ndarray,
    object_xy: np.ndarray,
    *,
    control_dt: float = CONTROL_DT_S,
    max_sim_time: float = MAX_SIM_TIME_S,
    record_bodies: bool = False,
) -> EpisodeOutcome:
    """Execute a pick-and-place on the simulated UR5e.

    Args:
        cell: The compiled case.
        adapt: Either the carry path, shape (N, 3) in [m], from the grasp point to the
            release point, or a callable grasp point (3,) -> such a path (the cut-in,
            applied where the object really is when grasped, e.g. on a moving belt).
        object_xy: Object start on the belt, (2,), in [m].
        control_dt: Control period, in [s].
        max_sim_time: Simulated-time budget, in [s]; beyond it the episode times out.
        record_bodies: Also keep every moving body's pose per step (for traces).

    Returns:
        The outcome, never raising for a physical failure.

    Raises:
        InvalidInputError: a path with non-finite points or fewer than 2 points.
    """
    episode = PickAndPlace(
        cell,
        object_xy,
        control_dt=control_dt,
        max_sim_time=max_sim_time,
        record_bodies=record_bodies,
    )
    episode.pick()
    return episode.place(adapt)
