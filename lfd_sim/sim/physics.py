"""Stepping the cell: arm servo + feed-forward, gripper, contact and stability watch."""

from __future__ import annotations

from dataclasses import dataclass, field

import mujoco
import numpy as np

from lfd_sim.sim.scene import ARM_JOINTS, OBSTACLE_PREFIX, ROBOT_PREFIX, Cell
from lfd_sim.sim.tracker import TCP_SITE

GRIPPER_OPEN = 0.0425  # finger opening from the centre, in [m]
GRIPPER_CLOSED = 0.0


def _has_body(model: mujoco.MjModel, name: str) -> bool:
    return mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, name) >= 0


@dataclass
class ContactWatch:
    """First contact between robot/object and an obstacle, if any."""

    time: float | None = None
    pair: tuple[str, str] | None = None


@dataclass
class CellSim:
    """Physics of one cell, advanced one control step at a time.

    Attributes:
        cell: The compiled case.
        control_dt: Control period, in [s] (a multiple of the physics timestep).
    """

    cell: Cell
    control_dt: float = 0.01
    data: mujoco.MjData = field(init=False)
    contact: ContactWatch = field(default_factory=ContactWatch)

    def __post_init__(self) -> None:
        m = self.cell.model
        self.data = mujoco.MjData(m)
        self.n_sub = max(1, round(self.control_dt / m.opt.timestep))
        self._qadr = self.cell.joint_qpos()
        self._dof = self.cell.joint_dof()
        self._tcp = m.site(TCP_SITE).id
        self._obj_body = m.body("object").id
        self._obj_qadr = m.jnt_qposadr[m.joint("object_joint").id]
        self._obstacles = set(self.cell.geom_ids(m, OBSTACLE_PREFIX))
        # The robot and every geom of the object (its cup rim too) must not touch obstacles.
        object_geoms = {g for g in range(m.ngeom) if m.geom_bodyid[g] == self._obj_body}
        self._watched = set(self.cell.geom_ids(m, ROBOT_PREFIX)) | object_geoms
        #: Without obstacles there is no contact to watch for.
        self._has_obstacles = bool(self._obstacles)
        # Watched pairs as a flat (ngeom * ngeom) lookup: one vectorised test per substep
        # passes the usual contacts (object on belt, fingers on object) without a loop.
        pairs = np.zeros((m.ngeom, m.ngeom), dtype=bool)
        for a in self._obstacles:
            for b in self._watched:
                pairs[a, b] = pairs[b, a] = True
        self._watched_pair = pairs.ravel()
        self._pair_key = np.array([m.ngeom, 1])
        self._act_pos = [m.actuator(f"{ROBOT_PREFIX}{j}_pos").id for j in ARM_JOINTS]
        self._act_vel = [m.actuator(f"{ROBOT_PREFIX}{j}_vel").id for j in ARM_JOINTS]
        self._act_grip = m.actuator(f"{ROBOT_PREFIX}gripper/fingers").id
        finger = m.joint(f"{ROBOT_PREFIX}gripper/left_finger_joint").id
        self._finger_qadr = m.jnt_qposadr[finger]
        self._site_vel = np.zeros(6)
        #: The loose load of a payload case (a ball in an open cup), if any.
        self._ball_body = m.body("ball").id if _has_body(m, "ball") else None
        #: Bodies that move (not welded to the world): the arm, the gripper, the object.
        self.moving_bodies = np.array([b for b in range(1, m.nbody) if m.body_weldid[b] != 0])

    def reset(self, q: np.ndarray, object_pos: np.ndarray) -> None:
        """Arm at q (6,) [rad], gripper open, object at rest at object_pos (3,) [m]."""
        m, d = self.cell.model, self.data
        mujoco.mj_resetData(m, d)
        d.qpos[self._qadr] = q
        d.qpos[self._obj_qadr : self._obj_qadr + 3] = object_pos
        d.qpos[self._obj_qadr + 3 : self._obj_qadr + 7] = [1, 0, 0, 0]
        payload = self.cell.case.payload
        if payload is not None:  # the ball rests on the cup's floor, at its centre
            adr = m.jnt_qposadr[m.joint("ball_joint").id]
            lift = self.cell.case.object_half_size + payload.ball_radius
            d.qpos[adr : adr + 3] = object_pos + [0.0, 0.0, lift]
            d.qpos[adr + 3 : adr + 7] = [1, 0, 0, 0]
        d.ctrl[self._act_pos] = q
        d.ctrl[self._act_grip] = GRIPPER_OPEN
        for j in ("left_finger_joint", "right_finger_joint"):
            d.qpos[m.jnt_qposadr[m.joint(f"{ROBOT_PREFIX}gripper/{j}").id]] = GRIPPER_OPEN
        mujoco.mj_forward(m, d)
        self.contact = ContactWatch()

    def step(self, q_ref: np.ndarray, v_ref: np.ndarray, grip: float) -> bool:
        """Advance one control step; return False if the simulation became unstable."""
        m, d = self.cell.model, self.data
        d.ctrl[self._act_pos] = q_ref
        d.ctrl[self._act_vel] = v_ref
        d.ctrl[self._act_grip] = grip
        if self._has_obstacles and self.contact.time is None:
            for done in range(1, self.n_sub + 1):
                mujoco.mj_step(m, d)
                if d.ncon and self._watched_pair[d.contact.geom @ self._pair_key].any():
                    if self._watch_contacts():
                        # The first contact is on record: the rest is stepped unwatched.
                        if done < self.n_sub:
                            mujoco.mj_step(m, d, self.n_sub - done)
                        break
        else:
            # No contact to watch: the substeps in one call, the same steps bit for bit
            # without a Python round trip per substep.
            mujoco.mj_step(m, d, self.n_sub)
        bad_qacc = d.warning[mujoco.mjtWarning.mjWARN_BADQACC].number > 0
        return bool(np.all(np.isfinite(d.qpos)) and not bad_qacc)

    def _watch_contacts(self) -> bool:
        """Record the first penetrating robot/object-obstacle contact; return if found.

        Called only where a watched pair is in contact (:meth:`step` tests the pairs
        first, ~2.5x cheaper than this loop over every contact); the loop then checks
        penetration and names the pair."""
        d, m = self.data, self.cell.model
        obstacles, watched = self._obstacles, self._watched
        for i in range(d.ncon):
            c = d.contact[i]
            if c.dist > 0:
                continue
            g1, g2 = int(c.geom1), int(c.geom2)
            if (g1 in obstacles and g2 in watched) or (g2 in obstacles and g1 in watched):
                self.contact = ContactWatch(float(d.time), (m.geom(g1).name, m.geom(g2).name))
                return True
        return False

    @property
    def tcp(self) -> np.ndarray:
        """Simulated tcp position (3,), in [m]."""
        return self.data.site_xpos[self._tcp].copy()

    @property
    def object_pos(self) -> np.ndarray:
        """Object centre (3,), in [m]."""
        return self.data.xpos[self._obj_body].copy()

    @property
    def gripper_opening(self) -> float:
        """Opening of each finger from the centre, in [m]."""
        return float(self.data.qpos[self._finger_qadr])

    def body_poses(self) -> tuple[np.ndarray, np.ndarray]:
        """Positions (B, 3) [m] and quaternions (B, 4) (wxyz) of :attr:`moving_bodies`."""
        return (
            self.data.xpos[self.moving_bodies].copy(),
            self.data.xquat[self.moving_bodies].copy(),
        )

    @property
    def torque_limits(self) -> np.ndarray:
        """The arm joints' torque limits (6,), in [N m] (``actuatorfrcrange``)."""
        m = self.cell.model
        ids = [m.joint(f"{ROBOT_PREFIX}{j}").id for j in ARM_JOINTS]
        return np.abs(m.jnt_actfrcrange[ids]).max(axis=1)

    def tcp_velocity(self) -> np.ndarray:
        """Linear velocity of the simulated tcp (3,), world frame, in [m/s]."""
        mujoco.mj_objectVelocity(
            self.cell.model, self.data, mujoco.mjtObj.mjOBJ_SITE, self._tcp, self._site_vel, 0
        )
        return self._site_vel[3:].copy()

    @property
    def arm_qvel(self) -> np.ndarray:
        """Arm joint velocities (6,), in [rad/s]."""
        return self.data.qvel[self._dof].copy()

    @property
    def arm_torque(self) -> np.ndarray:
        """Torque the actuators apply at each arm joint (6,), in [N m] (after the joints'
        ``actuatorfrcrange`` clamp: the UR5e's torque limits)."""
        return self.data.qfrc_actuator[self._dof].copy()

    def object_in_tcp(self) -> np.ndarray:
        """Object centre in the tcp frame (3,), in [m]: it moves when the object slips."""
        d = self.data
        rot = d.site_xmat[self._tcp].reshape(3, 3)
        return rot.T @ (d.xpos[self._obj_body] - d.site_xpos[self._tcp])

    def ball_in_object(self) -> np.ndarray | None:
        """The loose ball's centre in the object's frame (3,), in [m], if there is one."""
        if self._ball_body is None:
            return None
        d = self.data
        rot = d.xmat[self._obj_body].reshape(3, 3)
        return rot.T @ (d.xpos[self._ball_body] - d.xpos[self._obj_body])

    @property
    def q(self) -> np.ndarray:
        """Simulated arm joint positions (6,), in [rad]."""
        return self.data.qpos[self._qadr].copy()
