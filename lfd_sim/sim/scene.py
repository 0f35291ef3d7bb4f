"""Scene composition with ``dm_control.mjcf``: robot + gripper + cell parts from a case.

Parts: the UR5e (``assets/ur5e``) with the gripper (``assets/gripper``) attached at its
``attachment_site``, a table, a conveyor belt (a geom with ``surfacevel``), a packaging
box, the object (a free cube) and the case's obstacles. ``dm_control.mjcf`` composes
them (attach with name prefixes ``ur5e/`` and ``ur5e/gripper/``); the compiled
``mujoco.MjModel`` is what the simulation steps.

Two models come from one case: the **cell** (everything, for physics) and the **IK
model** (arm + rigid gripper + static obstacles, no free object and no finger joints,
so mink moves only the six arm joints).

Collision bits: robot geoms have contype 2 / conaffinity 1, the environment contype 1 /
conaffinity 3, so the robot touches the world but not itself (overlapping primitive
links would otherwise collide all the time).
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass
from importlib import resources
from xml.etree import ElementTree

import mujoco
import numpy as np

from lfd_sim.errors import SceneError
from lfd_sim.task.spec import CaseSpec, ObstacleSpec

with warnings.catch_warnings():
    # dm_control imports glfw, which warns when no display exists; we never open a window.
    warnings.simplefilter("ignore")
    from dm_control import mjcf

ARM_JOINTS = (
    "shoulder_pan_joint",
    "shoulder_lift_joint",
    "elbow_joint",
    "wrist_1_joint",
    "wrist_2_joint",
    "wrist_3_joint",
)


def _asset(*parts: str) -> str:
    return str(resources.files("lfd_sim.assets").joinpath(*parts))


def _home_keyframe() -> np.ndarray:
    """qpos of the robot file's ``home`` keyframe: the one place the home pose is written."""
    key = (
        ElementTree.parse(_asset("ur5e", "ur5e.xml")).getroot().find("./keyframe/key[@name='home']")
    )
    if key is None:
        raise SceneError("assets/ur5e/ur5e.xml has no 'home' keyframe")
    return np.array(key.get("qpos", "").split(), dtype=np.float64)


#: The classic UR home pose, tool pointing down (rad), from the ``home`` keyframe.
HOME_Q = _home_keyframe()
ROBOT_PREFIX = "ur5e/"
GRIPPER_PREFIX = "ur5e/gripper/"
OBSTACLE_PREFIX = "obstacle_"


def _robot(rigid_gripper: bool) -> mjcf.RootElement:
    robot = mjcf.from_path(_asset("ur5e", "ur5e.xml"))
    for key in robot.keyframe.all_children():
        key.remove()  # keyframes do not survive composition; HOME_Q keeps the home pose
    gripper = mjcf.from_path(_asset("gripper", "gripper.xml"))
    if rigid_gripper:
        for joint in gripper.find_all("joint"):
            joint.remove()
        for element in [*gripper.equality.all_children(), *gripper.actuator.all_children()]:
            element.remove()
    for geom in [*robot.find_all("geom"), *gripper.find_all("geom")]:
        geom.contype, geom.conaffinity = 2, 1
    # The UR controller compensates gravity; so does the simulated one.
    for body in [*robot.find_all("body"), *gripper.find_all("body")]:
        body.gravcomp = 1
    robot.find("site", "attachment_site").attach(gripper)
    return robot


def _yaw_quat(yaw_deg: float) -> list[float]:
    half = np.deg2rad(yaw_deg) / 2
    return [float(np.cos(half)), 0.0, 0.0, float(np.sin(half))]


def _add_obstacle(body: mjcf.Element, spec: ObstacleSpec) -> None:
    name = OBSTACLE_PREFIX + spec.name
    common = {"contype": 1, "conaffinity": 3, "rgba": [0.8, 0.35, 0.3, 1]}
    quat = _yaw_quat(spec.yaw_deg)
    if spec.kind in ("box", "cylinder"):
        n_size, meaning = (
            (3, "3 half extents") if spec.kind == "box" else (2, "[radius, half height]")
        )
        if len(spec.size) != n_size:
            raise SceneError(f"{spec.kind} obstacle {spec.name!r} needs size = {meaning}")
        body.add(
            "geom", name=name, type=spec.kind, pos=spec.pos, quat=quat, size=spec.size, **common
        )
    else:  # a standing person: torso cylinder and head sphere
        if len(spec.size) != 2:
            raise SceneError(f"human obstacle {spec.name!r} needs size = [torso radius, height]")
        radius, height = spec.size
        torso_half = (height - 2 * radius * 0.6) / 2
        common["rgba"] = [0.9, 0.75, 0.6, 1]
        body.add(
            "geom",
            name=name,
            type="cylinder",
            pos=[spec.pos[0], spec.pos[1], spec.pos[2] + torso_half],
            size=[radius, torso_half],
            **common,
        )
        body.add(
            "geom",
            name=name + "_head",
            type="sphere",
            pos=[spec.pos[0], spec.pos[1], spec.pos[2] + 2 * torso_half + radius * 0.6],
            size=[radius * 0.6],
            **common,
        )


#: Mass of each rim wall of a payload cup (thin plastic), [kg].
RIM_WALL_MASS = 0.002


def _add_cup_and_ball(static: mjcf.Element, obj: mjcf.Element, case: CaseSpec) -> None:
    """The open cup (a rim of four walls on the object's top face) and its loose ball."""
    p, s = case.payload, case.object_half_size
    assert p is not None
    t, h = p.rim_thickness, p.rim_height
    z = s + h / 2
    for name, pos, size in (
        ("px", [s - t / 2, 0, z], [t / 2, s, h / 2]),
        ("nx", [-s + t / 2, 0, z], [t / 2, s, h / 2]),
        ("py", [0, s - t / 2, z], [s - t, t / 2, h / 2]),
        ("ny", [0, -s + t / 2, z], [s - t, t / 2, h / 2]),
    ):
        obj.add(
            "geom",
            name=f"object_rim_{name}",
            type="box",
            pos=pos,
            size=size,
            mass=RIM_WALL_MASS,
            rgba=[0.2, 0.5, 0.9, 1],
            contype=1,
            conaffinity=3,
        )
    ball = static.add("body", name="ball", pos=[0, 0, 0.5])
    ball.add("freejoint", name="ball_joint")
    ball.add(
        "geom",
        name="ball_geom",
        type="sphere",
        size=[p.ball_radius],
        mass=p.ball_mass,
        friction=[0.5, 0.005, 0.0001],
        rgba=[0.95, 0.8, 0.1, 1],
        contype=1,
        conaffinity=3,
    )


def _world(case: CaseSpec, robot: mjcf.RootElement, with_cell: bool) -> mjcf.RootElement:
    world = mjcf.RootElement(model=case.id)
    world.compiler.angle = "radian"
    world.option.timestep = 0.002
    world.option.integrator = "implicitfast"
    world.option.cone = "elliptic"
    world.option.impratio = 10
    getattr(world.visual, "global").offwidth = 640
    world.worldbody.add("light", pos=[0, 0, 2.5], dir=[0, 0, -1], directional=True)
    mount = world.worldbody.add(
        "site", name="robot_mount", pos=case.robot_base, quat=_yaw_quat(180.0)
    )
    mount.attach(robot)
    # The shoulder housing stands on the table it is bolted to: not a collision.
    world.contact.add(
        "exclude", name="mount", body1="world", body2=robot.find("body", "shoulder_link")
    )
    static = world.worldbody
    env = {"contype": 1, "conaffinity": 3}
    if with_cell:
        for name, kind, size, pos, rgba in (
            ("floor", "plane", [2, 2, 0.05], [0, 0, -0.75], [0.5, 0.5, 0.5, 1]),
            ("table", "box", [0.9, 0.9, 0.02], [0, 0, -0.02], [0.6, 0.5, 0.4, 1]),
        ):
            static.add("geom", name=name, type=kind, size=size, pos=pos, rgba=rgba, **env)
        c = case.conveyor
        static.add(
            "geom",
            name="conveyor_belt",
            type="box",
            pos=c.pos,
            size=c.size,
            surfacevel=[0.0, c.speed, 0.0],
            friction=[1.0, 0.01, 0.001],
            rgba=[0.1, 0.1, 0.12, 1],
            **env,
        )
        b = case.box
        x, y, z = b.pos
        hx, hy = b.inner_half
        w, h = b.wall, b.height
        box = static.add("body", name="packaging_box", pos=[x, y, z])
        box.add(
            "geom",
            name="box_floor",
            type="box",
            pos=[0, 0, w / 2],
            size=[hx + w, hy + w, w / 2],
            rgba=[0.75, 0.6, 0.4, 1],
            **env,
        )
        for name, pos, size in (
            ("box_wall_px", [hx + w / 2, 0, h / 2], [w / 2, hy + w, h / 2]),
            ("box_wall_nx", [-hx - w / 2, 0, h / 2], [w / 2, hy + w, h / 2]),
            ("box_wall_py", [0, hy + w / 2, h / 2], [hx, w / 2, h / 2]),
            ("box_wall_ny", [0, -hy - w / 2, h / 2], [hx, w / 2, h / 2]),
        ):
            box.add(
                "geom", name=name, type="box", pos=pos, size=size, rgba=[0.75, 0.6, 0.4, 1], **env
            )
        obj = static.add("body", name="object", pos=[c.pos[0], c.pos[1], 0.3])
        obj.add("freejoint", name="object_joint")
        s = case.object_half_size
        obj.add(
            "geom",
            name="object_geom",
            type="box",
            size=[s, s, s],
            mass=case.object_mass,
            friction=[1.0, 0.02, 0.001],
            condim=4,
            solref=[0.004, 1],
            solimp=[0.95, 0.99, 0.001],
            rgba=[0.2, 0.5, 0.9, 1],
            **env,
        )
        if case.payload is not None:
            _add_cup_and_ball(static, obj, case)
    obstacles = static.add("body", name="obstacles")
    for spec in case.obstacles:
        _add_obstacle(obstacles, spec)
    return world


@dataclass(frozen=True, eq=False)
class Cell:
    """A compiled case: the physics model, the IK model and the names that matter.

    Attributes:
        case: The case it was built from.
        model: Physics model of the whole cell.
        ik_model: Arm + rigid gripper + obstacles, for mink.
        xml: The cell's MJCF text (for saving or viewing).
    """

    case: CaseSpec
    model: mujoco.MjModel
    ik_model: mujoco.MjModel
    xml: str

    def joint_qpos(self, model: mujoco.MjModel | None = None) -> np.ndarray:
        """qpos addresses of the six arm joints in ``model`` (default: the cell)."""
        m = model or self.model
        return np.array([m.jnt_qposadr[m.joint(ROBOT_PREFIX + j).id] for j in ARM_JOINTS])

    def joint_dof(self) -> np.ndarray:
        """dof addresses of the six arm joints in the cell."""
        m = self.model
        return np.array([m.jnt_dofadr[m.joint(ROBOT_PREFIX + j).id] for j in ARM_JOINTS])

    def geom_ids(self, model: mujoco.MjModel, prefix: str) -> list[int]:
        """Ids of geoms whose name starts with ``prefix``."""
        return [i for i in range(model.ngeom) if (model.geom(i).name or "").startswith(prefix)]


def _compile(root: mjcf.RootElement) -> tuple[mujoco.MjModel, str]:
    xml = root.to_xml_string()
    try:
        return mujoco.MjModel.from_xml_string(xml, root.get_assets()), xml
    except ValueError as exc:
        raise SceneError(f"the scene of case {root.model!r} does not compile: {exc}") from None


def build_cell(case: CaseSpec) -> Cell:
    """Compose and compile the case's cell and IK models.

    Raises:
        SceneError: a part is malformed or the MJCF does not compile.
    """
    model, xml = _compile(_world(case, _robot(rigid_gripper=False), with_cell=True))
    ik_model, _ = _compile(_world(case, _robot(rigid_gripper=True), with_cell=False))
    return Cell(case=case, model=model, ik_model=ik_model, xml=xml)
