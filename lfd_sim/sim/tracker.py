"""Cartesian path tracking: mink differential IK on the arm, driving the simulated arm.

mink runs on the IK model (arm + rigid gripper + obstacles) with a ``FrameTask`` on the
``tcp`` site (gripper pointing down), a ``PostureTask`` towards the home pose, and
``ConfigurationLimit``, ``VelocityLimit`` (pi rad/s per joint) and, when the case has
obstacles, ``CollisionAvoidanceLimit`` as a safety filter. The IK solution q_ik and its
velocity v_ik drive the physics: position servos on q_ik plus velocity actuators on
v_ik (feed-forward), which keeps the physical lag to a few mm.
"""

from __future__ import annotations

import itertools
from ctypes import c_int

import daqp
import mink
import mujoco
import numpy as np
import qpsolvers

from lfd_sim.learning.data.synthetic import minimum_jerk
from lfd_sim.sim.scene import ARM_JOINTS, HOME_Q, OBSTACLE_PREFIX, ROBOT_PREFIX, Cell

TCP_SITE = "ur5e/gripper/tcp"
#: Rotation world<-tcp with the tool's z axis pointing down, as at the home pose
#: (tool x along world -y): the fingers then close along world y.
TOOL_DOWN = np.array([[0.0, -1.0, 0.0], [-1.0, 0.0, 0.0], [0.0, 0.0, -1.0]])
MAX_JOINT_SPEED = np.pi  # UR5e: 180 deg/s on every joint
#: Joint acceleration used for timing, [rad/s^2]: UR's default joint acceleration of
#: movej (URScript manual, module motion: movej(q, a=1.4, v=1.05)); see assets/ur5e/README.md.
MAX_JOINT_ACCELERATION = 1.4
#: mink's Levenberg-Marquardt damping of the IK QP, on every dof.
IK_DAMPING = 1e-3
#: What stands for an infinite bound in daqp (as qpsolvers passes it).
QP_INFINITY = 1e30


class IKSolver:
    """Differential IK for the tcp, one velocity solve per control step.

    Args:
        cell: The compiled case.
        control_dt: Control period, in [s].
        collision_avoidance: Add mink's collision limit against the case's obstacles.
    """

    def __init__(self, cell: Cell, control_dt: float = 0.01, collision_avoidance: bool = True):
        self.cell = cell
        self.dt = control_dt
        model = cell.ik_model
        self.configuration = mink.Configuration(model)
        self.frame_task = mink.FrameTask(
            TCP_SITE, "site", position_cost=1.0, orientation_cost=0.3, lm_damping=1e-2
        )
        self.posture_task = mink.PostureTask(model, cost=1e-3)
        self.limits: list[mink.Limit] = [
            mink.ConfigurationLimit(model),
            mink.VelocityLimit(model, {ROBOT_PREFIX + j: MAX_JOINT_SPEED for j in ARM_JOINTS}),
        ]
        obstacles = cell.geom_ids(model, OBSTACLE_PREFIX)
        if collision_avoidance and obstacles:
            robot = [
                g
                for g in cell.geom_ids(model, ROBOT_PREFIX)
                if "base" not in (model.geom(g).name or "")
            ]
            self.limits.append(
                mink.CollisionAvoidanceLimit(
                    model,
                    geom_pairs=[(robot, obstacles)],
                    minimum_distance_from_collisions=0.005,
                    collision_detection_distance=0.05,
                )
            )
        self._qadr = cell.joint_qpos(model)
        self._tool_down = mink.SO3.from_matrix(TOOL_DOWN)  # the same every step
        self._tcp = model.site(TCP_SITE).id
        self._direct = self._plan_direct()
        self.reset(HOME_Q)

    def reset(self, q: np.ndarray) -> None:
        """Set the IK state to joint positions q (6,), in [rad]."""
        qpos = np.zeros(self.cell.ik_model.nq)
        qpos[self._qadr] = q
        self.configuration.update(qpos)
        self.posture_task.set_target(qpos)

    @property
    def q(self) -> np.ndarray:
        """Current IK joint positions (6,), in [rad]."""
        return self.configuration.q[self._qadr].copy()

    def set_q(self, q: np.ndarray) -> None:
        """Move the IK state to joint positions q (6,) [rad] (the posture target stays)."""
        qpos = self.configuration.q.copy()
        qpos[self._qadr] = q
        self.configuration.update(qpos)

    def tcp(self) -> np.ndarray:
        """tcp position (3,) of the IK state, in [m]."""
        # The site's position as kinematics left it: what mink's frame transform returns
        # as its translation, without building the SE3 (and its rotation) every step.
        return self.configuration.data.site_xpos[self._tcp].copy()

    def step(self, target: np.ndarray) -> np.ndarray:
        """Move the IK state one control step towards a tcp target; return v (6,) [rad/s]."""
        pose = mink.SE3.from_rotation_and_translation(self._tool_down, target)
        self.frame_task.set_target(pose)
        vel = self.solve()
        self.configuration.integrate_inplace(vel, self.dt)
        return vel[self._qadr]

    def solve(self) -> np.ndarray:
        """The IK velocity (nv,) [rad/s] for the current targets.

        The QP of ``mink.solve_ik(..., solver="daqp", damping=1e-3)``, assembled here
        and passed to daqp directly (:meth:`_solve_direct`) where the problem allows it;
        other problem shapes go through mink and qpsolvers (:meth:`_solve_mink`).
        """
        return self._solve_direct() if self._direct else self._solve_mink()

    def _plan_direct(self) -> bool:
        """Whether :meth:`_solve_direct` applies: hinge/slide joints only (so q minus q*
        is a difference), the posture task on every joint, and the limits of
        ``__init__`` (configuration, velocity, optionally collision avoidance)."""
        model = self.cell.ik_model
        joint_kinds = {int(mujoco.mjtJoint.mjJNT_HINGE), int(mujoco.mjtJoint.mjJNT_SLIDE)}
        simple = all(int(t) in joint_kinds for t in model.jnt_type)
        kinds = [type(limit) for limit in self.limits]
        if not (simple and model.nq == model.nv and self.posture_task._v_ids is None):
            return False
        if kinds[:2] != [mink.ConfigurationLimit, mink.VelocityLimit] or len(kinds) > 3:
            return False
        if len(kinds) == 3 and kinds[2] is not mink.CollisionAvoidanceLimit:
            return False
        config, velocity = self.limits[0], self.limits[1]
        assert isinstance(config, mink.ConfigurationLimit)  # checked above
        assert isinstance(velocity, mink.VelocityLimit)
        nv = model.nv
        # Both limits bound each dof's displacement dq within one step: as simple bounds.
        self._cfg_idx = np.asarray(config.indices, dtype=np.intp)
        self._cfg_gain = float(config.gain)
        self._cfg_lower = np.asarray(config.lower, dtype=np.float64)[self._cfg_idx]
        self._cfg_upper = np.asarray(config.upper, dtype=np.float64)[self._cfg_idx]
        step = np.full(nv, np.inf)
        step[np.asarray(velocity.indices, dtype=np.intp)] = self.dt * np.asarray(velocity.limit)
        self._max_step = step
        self._posture_cost = np.broadcast_to(self.posture_task.cost, (nv,)).astype(np.float64)
        self._diag = np.arange(nv)
        return True

    def _solve_direct(self) -> np.ndarray:
        """mink's IK QP without its generic assembly (measured: ~2x per solve).

        Objective (as ``mink.build_ik``): H = W^T W + (damping + mu) I and c = -e_w^T W
        over the frame task's and the posture task's weighted residuals. The
        configuration and velocity limits are per-dof bounds on the step dq, so they go
        to daqp as simple bounds (the tighter of the two); collision avoidance, when
        present, as general rows G dq <= h. The same QP, solved to daqp's tolerances
        (tests/test_sim.py compares it with mink.solve_ik).
        """
        cfg, posture = self.configuration, self.posture_task
        q = cfg.data.qpos
        w_frame, e_frame, mu_frame = self.frame_task.compute_qp_residual(cfg)
        assert posture.target_q is not None  # set in reset()
        cost = self._posture_cost
        e_posture = cost * (-posture.gain * (q - posture.target_q))  # J = I: W = diag(cost)
        mu = mu_frame + posture.lm_damping * float(e_posture @ e_posture)
        hessian = w_frame.T @ w_frame
        hessian[self._diag, self._diag] += cost * cost + (IK_DAMPING + mu)
        linear = -(e_frame @ w_frame) - e_posture * cost
        upper = self._max_step.copy()
        lower = -self._max_step
        i = self._cfg_idx
        upper[i] = np.minimum(upper[i], self._cfg_gain * (self._cfg_upper - q[i]))
        lower[i] = np.maximum(lower[i], -self._cfg_gain * (q[i] - self._cfg_lower))
        upper = np.minimum(upper, QP_INFINITY)
        lower = np.maximum(lower, -QP_INFINITY)
        rows = np.zeros((0, hessian.shape[0]))
        if len(self.limits) == 3:
            collision = self.limits[2].compute_qp_inequalities(cfg, self.dt)
            if not collision.inactive:
                assert collision.G is not None and collision.h is not None
                rows = collision.G
                upper = np.concatenate([upper, collision.h])
                lower = np.concatenate([lower, np.full(rows.shape[0], -QP_INFINITY)])
        x, _, exitflag, _ = daqp.solve(
            hessian, linear, rows, upper, lower, np.zeros(upper.shape[0], dtype=c_int)
        )
        if exitflag <= 0:
            raise mink.NoSolutionFound("daqp")
        return x / self.dt

    def _solve_mink(self) -> np.ndarray:
        """The same QP through mink's assembly (the reference of :meth:`_solve_direct`)."""
        cfg = self.configuration
        problem = mink.build_ik(
            cfg,
            [self.frame_task, self.posture_task],
            self.dt,
            damping=IK_DAMPING,
            limits=self.limits,
        )
        H, f, G, h, A, _, lb, ub = problem.unpack_as_dense()
        if G is None or A is not None or lb is not None or ub is not None:
            solution = qpsolvers.solve_problem(problem, solver="daqp")
            if not solution.found:
                raise mink.NoSolutionFound("daqp")
            assert solution.x is not None  # found
            return solution.x / self.dt
        # qpsolvers' daqp branch for inequalities only: bounds h above, -1e30 below.
        n_ineq = G.shape[0]
        x, _, exitflag, _ = daqp.solve(
            H,
            f,
            G,
            h,
            np.full(n_ineq, -QP_INFINITY),
            np.zeros(n_ineq, dtype=c_int),
            primal_start=None,
        )
        if exitflag <= 0:
            raise mink.NoSolutionFound("daqp")
        return x / self.dt


def min_jerk_profile(path: np.ndarray, max_speed: float, dt: float) -> np.ndarray:
    """Resample a path in time with a minimum-jerk speed profile along its arc length.

    Peak speed of a minimum-jerk profile is 1.875 L / T, so T = 1.875 L / max_speed.

    Args:
        path: Points, shape (N, 3), in [m].
        max_speed: Peak Cartesian speed, in [m/s].
        dt: Sample period, in [s].

    Returns:
        Targets, one per control step, shape (M, 3), in [m].
    """
    seg = np.linalg.norm(np.diff(path, axis=0), axis=1)
    arc = np.concatenate([[0.0], np.cumsum(seg)])
    length = arc[-1]
    duration = max(1.875 * length / max_speed, 4 * dt)
    tau = np.linspace(0.0, 1.0, int(np.ceil(duration / dt)) + 1)
    s = minimum_jerk(tau) * length
    return np.stack([np.interp(s, arc, path[:, a]) for a in range(3)], axis=1)


#: The joint path is resolved at waypoints at most this far apart along the carry, [m]...
MAX_WAYPOINT_SPACING_M = 0.004
#: ...unless that would make more than this many: a path tens of metres long (a random
#: agent's) is resolved more coarsely rather than at the cost of minutes.
MAX_CARRY_WAYPOINTS = 2000
#: IK steps per waypoint at most, and the tcp error at which a waypoint counts as reached.
WAYPOINT_IK_STEPS = 5
WAYPOINT_TOLERANCE_M = 2e-4


def densify(path: np.ndarray, spacing: float, max_points: int | None = None) -> np.ndarray:
    """The path's own points, with evenly spaced points inserted in every segment longer
    than ``spacing`` (corners are kept exactly). Shape (N, 3) -> (N', 3), in [m].

    With ``max_points``, the spacing grows to length / max_points where the path is long
    enough to need it (the path's own points are always kept)."""
    if max_points is not None:
        length = float(np.linalg.norm(np.diff(path, axis=0), axis=1).sum())
        spacing = max(spacing, length / max_points)
    out = [path[:1]]
    for a, b in itertools.pairwise(path):
        n = max(1, int(np.ceil(np.linalg.norm(b - a) / spacing)))
        out.append(a + (b - a) * (np.arange(1, n + 1)[:, None] / n))
    return np.concatenate(out)


def resolve_joint_path(
    ik: IKSolver, points: np.ndarray, give_up_m: float | None = None
) -> tuple[np.ndarray, float]:
    """Joint positions along a tcp path, by the IK from its current state.

    Each waypoint gets up to :data:`WAYPOINT_IK_STEPS` IK steps (with every limit of the
    solver: joint ranges, speed, collision avoidance), until the tcp is within
    :data:`WAYPOINT_TOLERANCE_M`. The IK state ends at the last waypoint.

    Args:
        ik: The solver, at the path's start.
        points: tcp waypoints, shape (N, 3), in [m] (see :func:`densify`).
        give_up_m: Stop at the first waypoint the IK misses by more than this (the path
            is unreachable; the rest is not resolved).

    Returns:
        (joint positions at each waypoint, shape (N, 6), in [rad]; the largest distance
        between a waypoint and the tcp the IK reached for it, in [m]).
    """
    qs = np.empty((points.shape[0], len(ARM_JOINTS)))
    worst = 0.0
    for i, point in enumerate(points):
        for _ in range(WAYPOINT_IK_STEPS):
            ik.step(point)
            lag = float(np.linalg.norm(ik.tcp() - point))
            if lag < WAYPOINT_TOLERANCE_M:
                break
        worst = max(worst, lag)
        qs[i] = ik.q
        if give_up_m is not None and lag > give_up_m:
            return qs[: i + 1], worst
    return qs, worst
