"""Procedural task families: case tables drawn at random, deterministic in (family, seed,
index).

A family draws the layout of a pick-and-place within stated physical ranges: where the
belt and the box stand around the UR5e, how high the carry arcs, and what the family is
about (obstacles blocking the chords of the carry, a slot, a moving belt, a cup). Each
draw is one case table; :func:`draw_table` gives it, parsed and checked like any case
file by :func:`~lfd_sim.task.case.parse_case`. A draw that fails a geometric rule of its
family (or of every family: no obstacle on the belt or in the box, none in the way of the
moves from the home pose) or a case-file check is rejected here (:class:`DrawRejected`,
with the reason); whether the demonstrator can record it and the reference path succeeds is
:mod:`lfd_sim.studies.generate`'s (it simulates). The ranges are the UR5e's workspace
and the gripper's, never chosen for a method.

Families (:data:`FAMILIES`):

- ``open-carry``: no obstacle; belt, box and arc height drawn;
- ``slalom``: 1-3 columns, each standing on the chord between the neighbours of a
  displaced via-point of the carry, so a path that cuts the corner hits it, and one on
  the direct route, so a path that cuts every corner (the straight line) hits it too;
  the demonstrated path passes each with a clearance of at least
  :data:`SLALOM_MIN_GAP_M`;
- ``narrow-passage``: a slot of two walls on the carry, along y as case 3's, its width
  drawn from the cube's width + 10 mm to + 50 mm, in a partition (a fence from the slot
  towards the base) that the direct route meets, so skipping the slot collides;
- ``moving-conveyor``: the belt moves at a drawn speed and the test object starts
  upstream of the demonstrated pick;
- ``cup``: the open cup holding a loose ball of ``case5_open_cup``, set down low in the box;
- ``two-routes``: one column on the carry's course (not necessarily on the direct route,
  which the course's arc round the base passes inside), and two demonstrated routes round
  it, one on each side (``demos.alt_via``), each passing it with a clearance of at least
  :data:`SLALOM_MIN_GAP_M`: the layouts of the ``routes`` difficulty axis, where averaging
  the routes runs into the column. They are not among the generalisation suite's
  (:data:`GENERALISATION_FAMILIES`).

Files written by ``lfd-sim cases generate`` are shipped for the generalisation suite under
``lfd_sim/cases/generated/FAMILY/``; :func:`generated_layouts` lists them.
"""

from __future__ import annotations

import math
import zlib
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any, NamedTuple

import numpy as np

from lfd_sim.errors import CaseFileError, did_you_mean
from lfd_sim.task.case import generated_case_path, generated_root, parse_case
from lfd_sim.task.spec import CaseSpec

#: Decimals of every drawn length in a file (0.1 mm): files stay readable and their bytes
#: depend on the draw alone.
DECIMALS = 4
#: Belt top height [m] (the shipped belt: centre 0.025, half height 0.025) and the pick
#: point above it: the 40 mm cube's centre.
BELT_TOP_M = 0.05
PICK_Z_M = 0.07
#: The release point above the box floor [m]: the shipped cases drop from 16 cm (cube)
#: and set the cup down from 5 cm.
RELEASE_Z_M = 0.16
CUP_RELEASE_Z_M = 0.05
#: The least horizontal clearance of a slalom's demonstrated (smooth) hand path to each
#: column, [m]: the cube's half diagonal (28 mm) plus the finger's width and margin.
SLALOM_MIN_GAP_M = 0.05
#: Half edge of the shipped cube [m] (a slot's width is drawn above its width; a column
#: blocks a route it comes this close to).
CUBE_HALF_M = 0.02
#: The least distance of the slalom's blocking column (on the direct route) from the
#: robot base's axis, [m]: nearer, the arm's shoulder and upper arm sweep through it.
BLOCKER_MIN_RADIUS_M = 0.20
#: Samples of the demonstrated hand path the slalom's geometry is checked on.
PATH_SAMPLES = 600


class DrawRejected(Exception):
    """A draw broke its family's geometric rule or a case-file check (``reason``)."""

    def __init__(self, reason: str) -> None:
        super().__init__(reason)
        self.reason = reason


@dataclass(frozen=True)
class Family:
    """A procedural task family.

    Attributes:
        name: As given to ``--family`` (also the prefix of its case ids).
        description: One line.
        draw: (table without id, random generator) -> fills the table in place; raises
            :class:`DrawRejected` for a draw that breaks the family's rule.
    """

    name: str
    description: str
    draw: Callable[[dict[str, Any], np.random.Generator], None]


def _r(value: float) -> float:
    return round(float(value), DECIMALS)


def _vec(values: Any) -> list[float]:
    return [_r(v) for v in values]


def _polar(angle_deg: float, radius: float) -> np.ndarray:
    a = math.radians(angle_deg)
    return np.array([radius * math.cos(a), radius * math.sin(a)])


class _Layout(NamedTuple):
    """What every family builds its via-points from: the pick point (3,) and the box's
    floor centre (3,) [m], and the carry's apex height [m]."""

    pick: np.ndarray
    box: np.ndarray
    apex_z: float


def _layout(raw: dict[str, Any], rng: np.random.Generator) -> _Layout:
    """The belt and the box of every family, written into ``raw``: the belt's centre in
    front of the robot (x 0.35..0.55 m, y -0.35..-0.20 m), the pick 2..10 cm before it,
    the box 0.40..0.60 m from the base at 60..150 deg (the shipped box is at 96 deg), the
    carry's apex 0.22..0.38 m high."""
    belt_x = rng.uniform(0.35, 0.55)
    belt_y = rng.uniform(-0.35, -0.20)
    pick = np.array([belt_x, belt_y + rng.uniform(-0.10, -0.02), PICK_Z_M])
    box_xy = _polar(rng.uniform(60.0, 150.0), rng.uniform(0.40, 0.60))
    apex_z = rng.uniform(0.22, 0.38)
    raw["conveyor"] = {
        "pos": _vec([belt_x, belt_y, BELT_TOP_M / 2]),
        "size": [0.12, 0.45, BELT_TOP_M / 2],
        "speed": 0.0,
    }
    raw["box"] = {"pos": _vec([*box_xy, 0.0]), "inner_half": [0.1, 0.1], "height": 0.08}
    # The belt's far end and the box's near wall must not overlap (0.11 m: inner half
    # plus wall), or the box would stand on the belt.
    box_lo = box_xy - 0.11
    box_hi = box_xy + 0.11
    belt_lo = np.array([belt_x - 0.12, belt_y - 0.45])
    belt_hi = np.array([belt_x + 0.12, belt_y + 0.45])
    if np.all(box_lo < belt_hi) and np.all(belt_lo < box_hi):
        raise DrawRejected("the box stands on the belt")
    return _Layout(pick, np.array([*box_xy, 0.0]), float(apex_z))


def _spine(lift: np.ndarray, box: np.ndarray) -> Callable[[float], np.ndarray]:
    """The carry's course in x-y, t in [0, 1] from above the lift to above the box: round
    the front of the robot, the angle and the radius about the base interpolated, the
    radius dipping by a fifth at the middle (the shipped arcs pass ~0.35 m from the base),
    so the carry never cuts across the base."""
    a0, a1 = math.atan2(lift[1], lift[0]), math.atan2(box[1], box[0])
    r0, r1 = math.hypot(lift[0], lift[1]), math.hypot(box[0], box[1])

    def at(t: float) -> np.ndarray:
        radius = (r0 + t * (r1 - r0)) * (1.0 - 0.2 * math.sin(math.pi * t))
        return _polar(math.degrees(a0 + t * (a1 - a0)), radius)

    return at


def _lift(pick: np.ndarray, z: float) -> np.ndarray:
    return np.array([pick[0], pick[1] + 0.07, z])


def _carry(pick: np.ndarray, box: np.ndarray, apex_z: float, release_z: float) -> list:
    """Via-points of an arc from the pick over to the box: lift, apex (the spine's
    middle) and a point above the release, 5 cm short of it."""
    lift = _lift(pick, apex_z - 0.08)
    apex = _spine(lift, box)(0.5)
    above = box[:2] + 0.05 * (apex - box[:2]) / np.linalg.norm(apex - box[:2])
    return [
        pick,
        lift,
        np.array([*apex, apex_z]),
        np.array([*above, apex_z - 0.06]),
        np.array([box[0], box[1], release_z]),
    ]


def _test(raw: dict[str, Any], rng: np.random.Generator, along: tuple[float, float]) -> None:
    raw["test"] = {"start_offset": [0.0, _r(rng.uniform(*along))], "start_jitter_m": 0.01}


def _draw_open(raw: dict[str, Any], rng: np.random.Generator) -> None:
    p = _layout(raw, rng)
    raw["demos"] = {"via": [_vec(v) for v in _carry(p.pick, p.box, p.apex_z, RELEASE_Z_M)]}
    _test(raw, rng, (0.03, 0.08))


def _draw_moving(raw: dict[str, Any], rng: np.random.Generator) -> None:
    p = _layout(raw, rng)
    raw["conveyor"]["speed"] = _r(rng.uniform(0.02, 0.10))
    raw["demos"] = {"via": [_vec(v) for v in _carry(p.pick, p.box, p.apex_z, RELEASE_Z_M)]}
    # Upstream (-y) of the demonstrated pick: the belt carries the object towards it.
    _test(raw, rng, (-0.15, -0.05))


def _draw_cup(raw: dict[str, Any], rng: np.random.Generator) -> None:
    p = _layout(raw, rng)
    via = _carry(p.pick, p.box, p.apex_z, RELEASE_Z_M)
    # Set down low, as case 5 does: a 14 cm drop would throw the ball out whatever the path.
    via.append(np.array([p.box[0], p.box[1], CUP_RELEASE_Z_M]))
    raw["demos"] = {"via": [_vec(v) for v in via]}
    raw["payload"] = {
        "ball_radius": 0.004,
        "ball_mass": 0.0021,
        "rim_height": 0.002,
        "rim_thickness": 0.003,
    }
    _test(raw, rng, (0.03, 0.08))


def _tangent(spine: Callable[[float], np.ndarray], t: float) -> np.ndarray:
    """The spine's unit tangent at ``t`` in x-y (a central difference)."""
    d = spine(min(t + 1e-3, 1.0)) - spine(max(t - 1e-3, 0.0))
    return d / np.linalg.norm(d)


def _normal(spine: Callable[[float], np.ndarray], t: float) -> np.ndarray:
    """The spine's unit normal at ``t`` in x-y (its tangent turned +90 deg)."""
    d = _tangent(spine, t)
    return np.array([-d[1], d[0]])


def _draw_slalom(raw: dict[str, Any], rng: np.random.Generator) -> None:
    from lfd_sim.learning.data.synthetic import smooth_path

    p = _layout(raw, rng)
    pick, box, z = p.pick, p.box, p.apex_z - 0.04
    lift = _lift(pick, z)
    spine = _spine(lift, box)
    n = int(rng.integers(1, 4))
    side = 1.0 if rng.random() < 0.5 else -1.0
    # Spine points at t = k / (2n + 2), k = 1..2n+1: the even ones displaced sideways
    # (alternately), the odd ones on the spine; a column on each displaced point's chord.
    via = [pick, lift]
    displaced = []
    for k in range(1, 2 * n + 2):
        t = k / (2 * n + 2)
        xy = spine(t)
        if k % 2 == 0:
            xy = xy + side * rng.uniform(0.10, 0.16) * _normal(spine, t)
            side = -side
            displaced.append(len(via))
        via.append(np.array([*xy, z]))
    above = np.array([box[0], box[1], z])
    via += [above, np.array([box[0], box[1], RELEASE_Z_M])]
    obstacles: list[dict[str, Any]] = []
    for number, i in enumerate(displaced, start=1):
        a, w, b = via[i - 1], via[i], via[i + 1]
        # The column stands where the chord of a -> b passes w: a path that cuts this
        # corner runs into it. Its top is 5 cm above the carry, so going over it is no
        # way round either.
        u = np.clip(np.dot(w[:2] - a[:2], b[:2] - a[:2]) / np.sum((b[:2] - a[:2]) ** 2), 0, 1)
        centre = a[:2] + u * (b[:2] - a[:2])
        radius = rng.uniform(0.03, 0.05)
        top = z + 0.05
        obstacles.append(
            {
                "name": f"column_{number}",
                "kind": "cylinder",
                "pos": _vec([*centre, top / 2]),
                "size": _vec([radius, top / 2]),
            }
        )
    # The direct route (the chord from above the pick to above the release) must be
    # blocked too, so that a path cutting every corner at once, down to the straight line,
    # collides, as case 2's machine stands on its direct route. When no column stands on
    # it already, one more does, where the demonstrated path is farthest from it, and no
    # nearer the base than BLOCKER_MIN_RADIUS_M (the arm's shoulder sweeps there).
    hand = smooth_path(np.array([_vec(v) for v in via]), PATH_SAMPLES)
    direct = above[:2] - lift[:2]

    def off_route(xy: np.ndarray) -> float:
        u = np.clip(np.dot(xy - lift[:2], direct) / np.dot(direct, direct), 0, 1)
        return float(np.linalg.norm(lift[:2] + u * direct - xy))

    radius = rng.uniform(0.04, 0.06)
    blocked = any(off_route(np.array(o["pos"][:2])) < o["size"][0] + CUBE_HALF_M for o in obstacles)
    if not blocked:
        along = lift[:2] + np.linspace(0.15, 0.85, 71)[:, None] * direct
        room = np.min(np.linalg.norm(along[:, None, :] - hand[None, :, :2], axis=2), axis=1)
        room[np.linalg.norm(along, axis=1) - radius < BLOCKER_MIN_RADIUS_M] = -np.inf
        best = int(np.argmax(room))
        if not np.isfinite(room[best]):
            raise DrawRejected(
                f"the direct route passes within {BLOCKER_MIN_RADIUS_M:.2f} m of the base: "
                "no room for a column on it"
            )
        obstacles.append(
            {
                "name": "blocker",
                "kind": "cylinder",
                "pos": _vec([*along[best], (z + 0.05) / 2]),
                "size": _vec([radius, (z + 0.05) / 2]),
            }
        )
    raw["obstacles"] = obstacles
    raw["demos"] = {"via": [_vec(v) for v in via]}
    _test(raw, rng, (0.03, 0.08))
    for obs in obstacles:
        column, radius = np.array(obs["pos"][:2]), float(obs["size"][0])
        gap = float(np.min(np.linalg.norm(hand[:, :2] - column, axis=1))) - radius
        if gap < SLALOM_MIN_GAP_M:
            raise DrawRejected(
                f"the demonstrated path passes {obs['name']} {gap * 1000:.0f} mm away "
                f"(< {SLALOM_MIN_GAP_M * 1000:.0f} mm)"
            )


def _draw_passage(raw: dict[str, Any], rng: np.random.Generator) -> None:
    p = _layout(raw, rng)
    pick, box = p.pick, p.box
    z = rng.uniform(0.18, 0.26)
    lift = _lift(pick, z)
    spine = _spine(lift, box)
    # The slot runs along world y, as case 3's: the gripper holds its fingers along y
    # whatever the path (the tracker's fixed tool orientation), so across the slot it
    # presents the cube's 40 mm. Its centre is the spine's point at a drawn angle 5..35 deg
    # past the home pose's tcp, so the approach from home to the pick does not cross it.
    a0, a1 = math.atan2(lift[1], lift[0]), math.atan2(box[1], box[0])
    home = home_tcp()
    past = math.atan2(home[1], home[0]) + math.radians(rng.uniform(5.0, 35.0))
    t = (past - a0) / (a1 - a0)
    if not 0.15 < t < 0.85:
        raise DrawRejected("the slot would stand at an end of the carry")
    centre = spine(t)
    width = 2 * CUBE_HALF_M + rng.uniform(0.01, 0.05)
    half_length = 0.1
    walls = []
    for name, sign in (("slot_wall_left", 1.0), ("slot_wall_right", -1.0)):
        walls.append(
            {
                "name": name,
                "kind": "box",
                "pos": _vec([centre[0] + sign * (width / 2 + 0.01), centre[1], (z + 0.02) / 2]),
                "size": _vec([0.01, half_length, (z + 0.02) / 2]),
            }
        )
    # A fence from the slot's wall on the base's side towards the base, ending
    # BLOCKER_MIN_RADIUS_M from its axis (the arm's shoulder sweeps nearer): the slot is
    # the way through a partition, not a gate beside an open route.
    side = -1.0 if centre[0] > 0 else 1.0
    start_x = centre[0] + side * (width + 0.04) / 2
    inner = BLOCKER_MIN_RADIUS_M**2 - centre[1] ** 2
    end_x = -side * math.sqrt(inner) if inner > 0 else 0.0
    if (end_x - start_x) * side <= 0.02:
        raise DrawRejected("the slot stands too near the base for a fence")
    walls.append(
        {
            "name": "fence",
            "kind": "box",
            "pos": _vec([(start_x + end_x) / 2, centre[1], (z + 0.02) / 2]),
            "size": _vec([abs(end_x - start_x) / 2, 0.01, (z + 0.02) / 2]),
        }
    )
    raw["obstacles"] = walls
    # The hand lines up 5 cm before the walls and holds the line through the slot until
    # 5 cm after it (via-points every 5-10 cm on its axis: the spline through them stays
    # within 1 mm of the axis, where one via-point at each end lets it swing ~8 mm).
    line = [
        np.array([centre[0], centre[1] + dy, z])
        for dy in (-half_length - 0.05, -half_length, 0.0, half_length, half_length + 0.05)
    ]
    if line[0][1] < lift[1] + 0.02:
        raise DrawRejected("the slot's entry lies behind the lift")
    above = np.array([box[0], box[1], z])
    raw["demos"] = {
        "via": [_vec(v) for v in (pick, lift, *line, above, [box[0], box[1], RELEASE_Z_M])],
        # Case 3's demonstrator: the default hand, its routes held tighter through a slot.
        "start_jitter_m": 0.005,
        "motion": {"via_jitter_m": 0.002},
    }
    raw["test"] = {"start_offset": [0.0, _r(rng.uniform(0.02, 0.05))], "start_jitter_m": 0.005}
    # The direct route (from above the pick to above the release) must meet the
    # partition: otherwise a path that skips the slot would pass beside it.
    fence_y, fence_x = centre[1], sorted((start_x, end_x))
    crosses = (lift[1] - fence_y) * (above[1] - fence_y) < 0
    x_at = lift[0] + (fence_y - lift[1]) * (above[0] - lift[0]) / (above[1] - lift[1])
    if not (crosses and fence_x[0] - CUBE_HALF_M <= x_at <= fence_x[1] + CUBE_HALF_M):
        raise DrawRejected("the direct route passes beside the slot's partition")
    # Noise across the slot collides: the constrained IBE's threshold is case 3's.
    raw["search"] = {"theta_m": 0.005}
    raw["description"] += f"; slot {width * 1000:.0f} mm wide"


def _draw_two_routes(raw: dict[str, Any], rng: np.random.Generator) -> None:
    from lfd_sim.learning.data.synthetic import smooth_path

    p = _layout(raw, rng)
    pick, box, z = p.pick, p.box, p.apex_z - 0.04
    lift = _lift(pick, z)
    spine = _spine(lift, box)
    # The column stands on the course's middle; each route bends round it, one to each
    # side, by the slalom's displacement (10-16 cm), through the course at a quarter and
    # three quarters: their average runs along the course, into the column. Its top is 5 cm
    # above the carry, so going over it is no third route.
    centre = spine(0.5)
    radius = rng.uniform(0.03, 0.05)
    shift = rng.uniform(0.10, 0.16) * _normal(spine, 0.5)
    above = np.array([box[0], box[1], z])
    release = np.array([box[0], box[1], RELEASE_Z_M])

    def route(side: float) -> list[np.ndarray]:
        middle = [np.array([*spine(t), z]) for t in (0.25, 0.75)]
        bend = np.array([*(centre + side * shift), z])
        return [pick, lift, middle[0], bend, middle[1], above, release]

    first = 1.0 if rng.random() < 0.5 else -1.0
    via, alt = route(first), route(-first)
    top = z + 0.05
    raw["obstacles"] = [
        {
            "name": "column",
            "kind": "cylinder",
            "pos": _vec([*centre, top / 2]),
            "size": _vec([radius, top / 2]),
        }
    ]
    raw["demos"] = {"via": [_vec(v) for v in via], "alt_via": [_vec(v) for v in alt]}
    _test(raw, rng, (0.03, 0.08))
    for name, points in (("via", via), ("alt_via", alt)):
        hand = smooth_path(np.array([_vec(v) for v in points]), PATH_SAMPLES)
        gap = float(np.min(np.linalg.norm(hand[:, :2] - centre, axis=1))) - radius
        if gap < SLALOM_MIN_GAP_M:
            raise DrawRejected(
                f"the demonstrated route {name} passes the column {gap * 1000:.0f} mm away "
                f"(< {SLALOM_MIN_GAP_M * 1000:.0f} mm)"
            )
        inner = float(np.min(np.linalg.norm(hand[:, :2], axis=1)))
        if inner < BLOCKER_MIN_RADIUS_M:
            raise DrawRejected(
                f"the demonstrated route {name} passes {inner:.2f} m from the base's axis "
                f"(< {BLOCKER_MIN_RADIUS_M:.2f} m: the arm's shoulder sweeps there)"
            )
    raw["description"] += (
        f"; column {radius * 1000:.0f} mm, routes {np.linalg.norm(shift) * 2000:.0f} mm apart"
    )


FAMILIES: dict[str, Family] = {
    f.name: f
    for f in (
        Family("open-carry", "no obstacle: belt, box and arc height drawn", _draw_open),
        Family(
            "slalom",
            "1-3 columns on the chords of a displaced via path and one on the direct "
            "route: cutting a corner collides",
            _draw_slalom,
        ),
        Family(
            "narrow-passage",
            "a slot 50-90 mm wide (the cube is 40 mm) in a partition across the carry",
            _draw_passage,
        ),
        Family(
            "moving-conveyor",
            "the belt moves at 2-10 cm/s; the object starts 5-15 cm upstream",
            _draw_moving,
        ),
        Family("cup", "an open cup holding a loose ball, set down low in the box", _draw_cup),
        Family(
            "two-routes",
            "a column on the carry, a demonstrated route round each side (the routes axis)",
            _draw_two_routes,
        ),
    )
}
#: The families whose layouts the generalisation suite runs. ``two-routes`` is the
#: ``routes`` axis's (the difficulty study's), not a sixth family of that suite: its
#: layouts at ``routes = 0`` are the slalom's task with one column.
GENERALISATION_FAMILIES = ("open-carry", "slalom", "narrow-passage", "moving-conveyor", "cup")


def family(name: str) -> Family:
    """The family called ``name``.

    Raises:
        CaseFileError: unknown family (the valid names are listed).
    """
    if name not in FAMILIES:
        raise CaseFileError(
            f"unknown family {name!r}; {did_you_mean(name, FAMILIES)}"
            f"families: {', '.join(FAMILIES)}"
        )
    return FAMILIES[name]


def layout_id(name: str, seed: int, index: int) -> str:
    """The case id of draw ``index`` of family ``name`` under ``seed``."""
    return f"{name}-s{seed}-{index:03d}"


def layout_seed(case_id: str) -> int:
    """The seed in a generated layout's id (``FAMILY-sSEED-INDEX``)."""
    return int(case_id.rsplit("-", 2)[1][1:])


def layout_index(case_id: str) -> int:
    """The draw index in a generated layout's id (``FAMILY-sSEED-INDEX``)."""
    return int(case_id.rsplit("-", 1)[1])


def draw_rng(name: str, seed: int, index: int) -> np.random.Generator:
    """The generator of one draw: SeedSequence([crc32(family), seed, index]), so a file
    depends on (family, seed, index) alone, not on the draws before it."""
    return np.random.default_rng(np.random.SeedSequence([zlib.crc32(name.encode()), seed, index]))


def draw_table(name: str, seed: int, index: int) -> tuple[dict[str, Any], CaseSpec]:
    """Draw ``index`` of family ``name`` under ``seed``: its TOML table and its case.

    Raises:
        CaseFileError: unknown family.
        DrawRejected: the draw breaks its family's rule or a case-file check.
    """
    fam = family(name)
    cid = layout_id(name, seed, index)
    raw: dict[str, Any] = {
        "id": cid,
        "description": f"{fam.name} layout {index} of seed {seed}: {fam.description}",
    }
    fam.draw(raw, draw_rng(name, seed, index))
    try:
        case = parse_case(raw, f"family {name}, seed {seed}, draw {index}")
    except CaseFileError as exc:
        raise DrawRejected(str(exc).partition(": ")[2] or str(exc)) from None
    for rule in (on_fixture, approach_blocked):  # in order: the first broken rule says why
        why = rule(case)
        if why:
            raise DrawRejected(why)
    return raw, case


def on_fixture(case: CaseSpec) -> str:
    """Why an obstacle would stand on the belt or in the box (empty if none does): its
    footprint (a box's rectangle, yawed, bounded by its half diagonal; a column's circle)
    overlaps the belt's top or the box's outer walls in x-y."""
    fixtures = {
        "the belt": (np.asarray(case.conveyor.pos[:2]), np.asarray(case.conveyor.size[:2])),
        "the box": (
            np.asarray(case.box.pos[:2]),
            np.asarray(case.box.inner_half) + case.box.wall,
        ),
    }
    for obs in case.obstacles:
        centre = np.asarray(obs.pos[:2])
        if obs.kind == "box" and obs.yaw_deg % 180 == 0:
            reach = np.asarray(obs.size[:2])
        elif obs.kind == "box":
            reach = np.full(2, math.hypot(obs.size[0], obs.size[1]))
        else:
            reach = np.full(2, obs.size[0])
        for name, (middle, half) in fixtures.items():
            if np.all(np.abs(centre - middle) < reach + half):
                return f"{obs.name} would stand on {name}"
    return ""


#: Room the open gripper needs around the tcp on its way to the pick, [m]: each finger
#: stands 42.5 mm out and 16 mm thick (a 59 mm half span), and reaches 20 mm below the tcp.
APPROACH_ROOM_M = 0.06
FINGER_DROP_M = 0.02


#: The tcp at the robot's home pose, for a robot at the origin, [m]: where every
#: demonstration and episode starts. The forward kinematics of the cell's model gives it;
#: it is written here so that drawing a layout needs no simulator, and
#: ``tests/test_families.py`` holds it to the model's value bit for bit.
HOME_TCP_M = (0.49189999999999984, 0.13329999999999986, 0.3579000000000001)


def home_tcp() -> np.ndarray:
    """The tcp [m] at the robot's home pose, for a robot at the origin (:data:`HOME_TCP_M`)."""
    return np.array(HOME_TCP_M)


def approach_blocked(case: CaseSpec) -> str:
    """Why the open gripper's straight moves from the home pose to the demonstrations'
    pick point and to above the test's start would meet an obstacle (empty if not): the
    demonstrator and the episode both start with them, before any learned path."""
    if not case.obstacles:
        return ""
    from lfd_sim.learning.path.geometry import min_clearance
    from lfd_sim.task.obstacles import obstacle_primitives

    home = home_tcp() + np.asarray(case.robot_base)
    pick = np.asarray(case.demos.via[0])
    start = np.array([*(pick[:2] + np.asarray(case.test.start_offset)), pick[2]])
    tau = np.linspace(0.0, 1.0, 200)[:, None]
    moves = np.concatenate([home + tau * (pick - home), home + tau * (start + [0, 0, 0.12] - home)])
    tips = moves - [0.0, 0.0, FINGER_DROP_M]
    primitives = obstacle_primitives(case)
    for spec, primitive in zip(case.obstacles, primitives, strict=True):
        room = min_clearance(np.concatenate([moves, tips]), [primitive])
        if room < APPROACH_ROOM_M:
            return (
                f"the approach from the home pose passes {room * 1000:.0f} mm from "
                f"{spec.name} (< {APPROACH_ROOM_M * 1000:.0f} mm)"
            )
    return ""


def generated_layout(case_id: str) -> Path:
    """The shipped case file of one generated layout, by its id (``FAMILY-sSEED-INDEX``).

    Raises:
        CaseFileError: no shipped layout has that id.
    """
    path = generated_case_path(case_id)
    if path is not None:
        return path
    raise CaseFileError(
        f"no generated layout {case_id!r} ships with lfd-sim; `lfd-sim cases` lists the "
        "families and `lfd-sim cases generate` writes layouts"
    )


def generated_layouts(name: str | None = None) -> tuple[Path, ...]:
    """The generated case files shipped with the package, of one family or of the
    generalisation suite's (:data:`GENERALISATION_FAMILIES`), sorted by path.

    Raises:
        CaseFileError: unknown family.
    """
    names = list(GENERALISATION_FAMILIES) if name is None else [family(name).name]
    root = generated_root()
    out: list[Path] = []
    for fam in names:
        folder = root / fam
        if folder.is_dir():
            out += sorted(folder.glob("*.toml"))
    return tuple(out)
