"""The pick-and-place episode (``DESIGN.md`` §5), its success predicates and metrics.

Phases: approach above the object, descend (following the belt), close the gripper,
lift 2 cm, follow the adapted path (computed from where the object then is, ending
above the box), open, retreat, settle.
Success = the object rests inside the box, no robot/object contact with an obstacle,
the IK kept up (kinematic error within 2 cm), and the physical tracking error stays
within the case tolerance. Otherwise the earliest failure is the reason.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from lfd_sim.errors import InvalidInputError
from lfd_sim.learning.geometry import min_clearance
from lfd_sim.learning.metrics import integrated_squared_jerk, summarise_path
from lfd_sim.learning.synthetic import minimum_jerk
from lfd_sim.sim.physics import GRIPPER_CLOSED, GRIPPER_OPEN, CellSim
from lfd_sim.sim.scene import HOME_Q, Cell, obstacle_primitives
from lfd_sim.sim.tracker import IKSolver, min_jerk_profile

FAILURE_REASONS = (
    "collision",
    "dropped",
    "missed_box",
    "unreachable",
    "tracking",
    "sim_unstable",
    "timeout",
)
KINEMATIC_TOLERANCE_M = 0.02
APPROACH_HEIGHT_M = 0.12
CARRY_SPEED = 0.25  # peak tcp speed along the learned path, [m/s]
MOVE_SPEED = 0.3  # peak tcp speed of approach and retreat, [m/s]
LIFT_HEIGHT_M = 0.02
LIFT_TIME_S = 0.4


@dataclass
class EpisodeOutcome:
    """What happened in one episode.

    Attributes:
        success: All predicates held.
        reason: ``None`` on success, else one of :data:`FAILURE_REASONS`.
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


def object_start_position(cell: Cell, xy: np.ndarray) -> np.ndarray:
    """Object centre resting on the belt at x-y ``xy`` (2,), in [m]."""
    c = cell.case.conveyor
    return np.array([xy[0], xy[1], c.pos[2] + c.size[2] + cell.case.object_half_size])


def in_box(cell: Cell, pos: np.ndarray) -> bool:
    """Whether a point lies inside the packaging box's inner volume."""
    b = cell.case.box
    lo = np.array([b.pos[0] - b.inner_half[0], b.pos[1] - b.inner_half[1], b.pos[2]])
    hi = np.array([b.pos[0] + b.inner_half[0], b.pos[1] + b.inner_half[1], b.pos[2] + b.height])
    return bool(np.all(pos >= lo) and np.all(pos <= hi))


def run_episode(
    cell: Cell,
    adapt: Callable[[np.ndarray], np.ndarray] | np.ndarray,
    object_xy: np.ndarray,
    *,
    control_dt: float = 0.01,
    max_sim_time: float = 40.0,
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
    wall0 = time.perf_counter()
    object_xy = np.asarray(object_xy, dtype=np.float64)
    sim = CellSim(cell, control_dt)
    ik = IKSolver(cell, control_dt)
    start = object_start_position(cell, object_xy)
    sim.reset(HOME_Q, start)
    ik.reset(HOME_Q)
    belt = np.array([0.0, cell.case.conveyor.speed, 0.0])

    log: dict[str, list] = {k: [] for k in ("t", "target", "ik", "sim", "obj", "phase", "grip")}
    poses: list[tuple[np.ndarray, np.ndarray]] = []
    # First occurrence of each failure: reason -> (time [s], detail).
    failures: dict[str, tuple[float, str]] = {}

    def drive(targets: np.ndarray, phase: str, grip: float) -> bool:
        for target in targets:
            v = ik.step(target)
            ok = sim.step(ik.q, v, grip)
            t = float(sim.data.time)
            tcp_ik, tcp_sim, obj = ik.tcp(), sim.tcp, sim.object_pos
            row = (t, target, tcp_ik, tcp_sim, obj, phase, sim.gripper_opening)
            for key, val in zip(log, row, strict=True):
                log[key].append(val)
            if record_bodies:
                poses.append(sim.body_poses())
            if not ok:
                failures.setdefault("sim_unstable", (t, f"simulation diverged during {phase}"))
                return False
            lag = float(np.linalg.norm(tcp_ik - target))
            if lag > KINEMATIC_TOLERANCE_M:
                failures.setdefault(
                    "unreachable",
                    (t, f"IK fell {lag * 1000:.0f} mm behind its target during {phase}"),
                )
            if sim.contact.time is not None:
                pair = sim.contact.pair
                failures.setdefault(
                    "collision", (sim.contact.time, f"contact {pair[0]} / {pair[1]}")
                )
            if phase in ("lift", "carry") and np.linalg.norm(obj - tcp_sim) > 0.04:
                failures.setdefault(
                    "dropped", (t, f"the object left the gripper during the {phase}")
                )
            if t > max_sim_time:
                failures.setdefault("timeout", (t, f"simulated time exceeded {max_sim_time} s"))
                return False
        return True

    def hold(seconds: float, phase: str, grip: float, moving: bool = False) -> bool:
        here = log["target"][-1] if log["target"] else ik.tcp()
        n = int(round(seconds / control_dt))
        offsets = (np.arange(1, n + 1) * control_dt)[:, None] * belt if moving else np.zeros((n, 3))
        return drive(here + offsets, phase, grip)

    def line(a: np.ndarray, b: np.ndarray) -> np.ndarray:
        return min_jerk_profile(np.stack([a, b]), MOVE_SPEED, control_dt)

    # Where to meet the object: on a moving belt, where it will be when the tcp arrives.
    above = start + [0, 0, APPROACH_HEIGHT_M]
    # The descent follows the belt so that the object stays centred between the fingers.
    t_above = t_meet = 0.0
    for _ in range(4):  # fixed point on the arrival times
        approach = line(ik.tcp(), above + belt * t_above)
        descend = line(above + belt * t_above, start + belt * t_meet)
        t_above = len(approach) * control_dt
        t_meet = t_above + len(descend) * control_dt
    ok = drive(approach, "approach", GRIPPER_OPEN) and drive(descend, "descend", GRIPPER_OPEN)
    ok = ok and hold(0.6, "grasp", GRIPPER_CLOSED, moving=bool(np.any(belt)))
    carry_path = None
    if ok:
        # Lift clear of the belt first (moving with it), so a running belt cannot drag
        # the held object while the carry path starts slowly.
        grasped = np.asarray(log["target"][-1])
        n_lift = int(round(LIFT_TIME_S / control_dt))
        tau = np.linspace(0.0, 1.0, n_lift + 1)[1:, None]
        lift = grasped + belt * tau * LIFT_TIME_S + [0, 0, LIFT_HEIGHT_M] * minimum_jerk(tau)
        ok = drive(lift, "lift", GRIPPER_CLOSED)
    if ok:
        grasp_point = np.asarray(log["target"][-1])
        path = adapt(grasp_point) if callable(adapt) else np.asarray(adapt, dtype=np.float64)
        if path.ndim != 2 or path.shape[0] < 2 or path.shape[1] != 3:
            raise InvalidInputError(f"the carry path must have shape (N >= 2, 3), got {path.shape}")
        if not np.all(np.isfinite(path)):
            raise InvalidInputError("the carry path holds NaN or infinite points")
        carry_path = path
        # Join the grasp point to the path's first point (equal for a cut-in path).
        carry = min_jerk_profile(np.vstack([grasp_point, path]), CARRY_SPEED, control_dt)
        ok = drive(carry, "carry", GRIPPER_CLOSED)
        ok = ok and hold(0.6, "release", GRIPPER_OPEN)
        ok = ok and drive(
            line(np.asarray(log["target"][-1]), np.asarray(log["target"][-1]) + [0, 0, 0.08]),
            "retreat",
            GRIPPER_OPEN,
        )
        ok = ok and hold(0.5, "settle", GRIPPER_OPEN)

    times = np.asarray(log["t"])
    target, tcp_ik, tcp_sim = (np.asarray(log[k]) for k in ("target", "ik", "sim"))
    obj = np.asarray(log["obj"])
    phases = log["phase"]
    carry_mask = np.array([p == "carry" for p in phases])
    kin_err = np.linalg.norm(tcp_ik - target, axis=1)
    phys_err = np.linalg.norm(tcp_sim - target, axis=1)
    final_obj = obj[-1] if len(obj) else start
    landed = in_box(cell, final_obj)
    if "dropped" in failures and landed:
        del failures["dropped"]  # let go over the box: it landed where it should
    if not failures and not landed:
        failures["missed_box"] = (
            float(times[-1]),
            f"the object ended at {np.round(final_obj, 3).tolist()}, outside the box",
        )
    if not failures and phys_err.max() > cell.case.tracking_tolerance_m:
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
        "wall_time_s": time.perf_counter() - wall0,
    }
    if carry_mask.sum() >= 4:
        metrics["executed_squared_jerk_m2_s5"] = integrated_squared_jerk(executed, control_dt)
    if carry_path is not None and carry_path.shape[0] >= 4:
        # Geometry of the commanded carry path (evenly spaced points: curvature is
        # ill-conditioned where a time-sampled trajectory stands still).
        metrics.update(
            {f"path_{k}": v for k, v in summarise_path(carry_path, 1.0).items() if "jerk" not in k}
        )
    # JSON has no inf/nan: a clearance with no obstacles, for instance, becomes None.
    metrics = {k: (float(v) if np.isfinite(v) else None) for k, v in metrics.items()}
    names: tuple[str, ...] = ()
    body_pos = body_quat = None
    if record_bodies and poses:
        names = tuple(cell.model.body(int(b)).name for b in sim.moving_bodies)
        body_pos = np.stack([p for p, _ in poses])
        body_quat = np.stack([q for _, q in poses])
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
    )
