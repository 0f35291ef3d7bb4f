"""Case studies as TOML files: the scene's parts, the demonstrator, the test condition.

A case names its parts and their parameters; users write their own and pass a path.
Every value is checked when the file is read, before anything is simulated: its type,
finiteness, sign and range, then the case as a whole (K range, grids, an obstacle in
the robot's base, a box beyond the arm's reach, ...). Unknown keys are refused (with
the valid keys listed) so a typo never silently falls back to a default. Each failure
is one :class:`~lfd_sim.errors.CaseFileError` naming the file, the key and what is
expected; doubtful but valid choices give a :class:`~lfd_sim.errors.CaseWarning`.
``docs/CASES.md`` lists every key.

One concept, one module (~600 lines): the case file's schema and its checks live together
so that each key's type, range and cross-key rule is written once, next to its default.
"""

from __future__ import annotations

import hashlib
import json
import math
import re
import tomllib
import warnings
from collections.abc import Callable
from dataclasses import fields
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np

from lfd_sim.errors import CaseFileError, CaseWarning, did_you_mean
from lfd_sim.learning.data.synthetic import HandMotionModel
from lfd_sim.task.hands import resolve_hand
from lfd_sim.task.spec import (
    PRESENTATION_KEYS,
    BoxSpec,
    CameraSpec,
    CaseSpec,
    ConveyorSpec,
    DemoSpec,
    ObstacleSpec,
    PayloadSpec,
    SearchSpec,
    TestSpec,
)

#: Bounds a case must respect; each is a physical or practical limit, not a tuning.
#: UR5e reach from the shoulder axis (datasheet: 850 mm).
UR5E_REACH_M = 0.85
#: Height of the UR5e shoulder axis above its base (DH d1 = 162.5 mm).
UR5E_SHOULDER_HEIGHT_M = 0.1625
#: Radius of the UR5e base footprint (149 mm diameter mounting flange), [m].
UR5E_BASE_RADIUS_M = 0.0745
#: The 2-finger gripper opens 42.5 mm each side of its centre: a wider object never fits.
MAX_OBJECT_HALF_SIZE_M = 0.042
#: Longest takt time a case may set, [s]: ten times a shipped case's ~12 s cycle.
MAX_TAKT_S = 120.0
#: The last via-point should lie within this horizontal margin of the box's opening, [m].
RELEASE_MARGIN_M = 0.05
MAX_DEMOS = 100
MAX_K = 100
MAX_INDICES = 100_000
MAX_BELT_SPEED = 1.0  # [m/s]
_ID = re.compile(r"^[A-Za-z0-9][A-Za-z0-9_.-]{0,63}$")


class _Where:
    """Where a value sits in a case file, for error messages: file and key."""

    def __init__(self, source: str) -> None:
        self.source = source

    def fail(self, key: str, expected: str, got: Any) -> CaseFileError:
        shown = repr(got)
        if len(shown) > 60:
            shown = shown[:57] + "..."
        return CaseFileError(
            f"case file {self.source}: {key} must be {expected}, got {shown} ({type(got).__name__})"
        )


def _number(
    value: Any,
    key: str,
    where: _Where,
    *,
    minimum: float | None = None,
    maximum: float | None = None,
    positive: bool = False,
    integer: bool = False,
) -> float:
    """A finite number (an int where ``integer``) within bounds, or a CaseFileError."""
    kind = "an integer" if integer else "a finite number"
    bounds = []
    if positive:
        bounds.append("> 0")
    if minimum is not None:
        bounds.append(f">= {minimum:g}")
    if maximum is not None:
        bounds.append(f"<= {maximum:g}")
    expected = kind + (" " + " and ".join(bounds) if bounds else "")
    ok_type = isinstance(value, int) if integer else isinstance(value, int | float)
    if isinstance(value, bool) or not ok_type:
        raise where.fail(key, expected, value)
    if not math.isfinite(value):
        raise where.fail(key, expected, value)
    if (positive and not value > 0) or (minimum is not None and value < minimum):
        raise where.fail(key, expected, value)
    if maximum is not None and value > maximum:
        raise where.fail(key, expected, value)
    return int(value) if integer else float(value)


def _vec(value: Any, n: int, key: str, where: _Where, **bounds: Any) -> tuple[float, ...]:
    """Exactly ``n`` finite numbers (each within ``bounds``)."""
    if not isinstance(value, list | tuple) or len(value) != n:
        raise where.fail(key, f"a list of {n} finite numbers", value)
    return tuple(_number(v, f"{key}[{i}]", where, **bounds) for i, v in enumerate(value))


def _grid(value: Any, key: str, where: _Where, **bounds: Any) -> tuple[float, ...]:
    """A non-empty list of distinct finite numbers."""
    if not isinstance(value, list | tuple) or not value:
        raise where.fail(key, "a non-empty list of finite numbers", value)
    out = tuple(_number(v, f"{key}[{i}]", where, **bounds) for i, v in enumerate(value))
    if len(set(out)) != len(out):
        raise where.fail(key, "a list of distinct values", value)
    return out


def _text(value: Any, key: str, where: _Where) -> str:
    if not isinstance(value, str):
        raise where.fail(key, "a string", value)
    return value


def _take(table: Any, cls: type, key: str, where: _Where, convert: dict[str, Any]) -> Any:
    """Build dataclass ``cls`` from ``table``: unknown keys refused, every value converted
    (and so type- and range-checked) by ``convert[name](value, full key)``."""
    if not isinstance(table, dict):
        raise where.fail(f"[{key}]", "a table", table)
    names = {f.name for f in fields(cls)}
    unknown = set(table) - names
    if unknown:
        raise CaseFileError(
            f"case file {where.source}: unknown key(s) {sorted(unknown)} in [{key}]; "
            f"valid keys: {sorted(names)}"
        )
    kwargs = {name: convert[name](value, f"{key}.{name}") for name, value in table.items()}
    try:
        return cls(**kwargs)
    except (TypeError, ValueError) as exc:
        raise CaseFileError(f"case file {where.source}: [{key}]: {exc}") from None


SHIPPED = (
    "case1_conveyor",
    "case2_obstacles",
    "case3_narrow_passage",
    "case4_moving_conveyor",
    "case5_open_cup",
)


def shipped_cases() -> tuple[str, ...]:
    """Ids of the cases shipped with lfd-sim."""
    return SHIPPED


def load_case_file(case: str | Path) -> CaseSpec:
    """Load a shipped case by id, or a user's TOML file by path (a case derived by
    difficulty axes, ``CASE@axis=value``, is :func:`lfd_sim.sim.load_case`'s).

    A user file may not reuse the id of a shipped case unless it is that case (same
    content): results are keyed by case id, and two different cases under one id would
    be mixed up.

    Raises:
        CaseFileError: unknown id (the valid ones are listed), missing, malformed or
            invalid file.
    """
    raw, source = read_case_table(case)
    spec = parse_case(raw, source)
    if not source.startswith("shipped:") and spec.id in SHIPPED:
        if spec.content_hash != load_case_file(spec.id).content_hash:
            raise CaseFileError(
                f"case file {source}: id {spec.id!r} is the id of a shipped case but the "
                "content differs; give your case an id of its own (results are keyed by id)"
            )
    return spec


#: Package folder of the procedural families' shipped layouts, ``FAMILY/ID.toml``.
GENERATED_DIR = "generated"
_LAYOUT_ID = re.compile(r"^[a-z][a-z0-9-]*-s[0-9]+-[0-9]+$")


def generated_root() -> Path:
    """The package folder of the shipped generated layouts, ``FAMILY/ID.toml`` under it."""
    return Path(str(resources.files("lfd_sim.cases").joinpath(GENERATED_DIR)))


def generated_case_path(case_id: str) -> Path | None:
    """The shipped file of the generated layout ``case_id`` (``FAMILY-sSEED-INDEX``, under
    :func:`generated_root`), or None if no shipped layout has that id."""
    if not _LAYOUT_ID.match(case_id):
        return None
    root = generated_root()
    hits = sorted(root.glob(f"*/{case_id}.toml")) if root.is_dir() else []
    return hits[0] if hits else None


def read_case_table(case: str | Path) -> tuple[dict[str, Any], str]:
    """The parsed TOML table of a shipped case (by id) or a case file, unchecked, and its
    source (``shipped:ID`` or the path); a hand the case names (``[demos] hand``,
    :mod:`lfd_sim.task.hands`) is read into its ``[demos.motion]``.

    Raises:
        CaseFileError: unknown id, missing, unreadable or malformed file.
    """
    text: str
    if isinstance(case, str) and case not in SHIPPED:
        case = generated_case_path(case) or case  # a shipped generated layout, by id
    if isinstance(case, str) and case in SHIPPED:
        text = resources.files("lfd_sim.cases").joinpath(f"{case}.toml").read_text()
        source = f"shipped:{case}"
    else:
        path = Path(case)
        if path.suffix != ".toml" and not path.exists():
            raise CaseFileError(
                f"unknown case {str(case)!r}; {did_you_mean(case, SHIPPED)}"
                f"shipped cases: {', '.join(SHIPPED)} "
                "(or give the path of a .toml case file, or the id of a generated layout "
                "that ships with lfd-sim: `lfd-sim cases`)"
            )
        try:
            text = path.read_text(encoding="utf-8")
        except (OSError, UnicodeDecodeError) as exc:
            reason = exc.strerror if isinstance(exc, OSError) else "not UTF-8 text"
            raise CaseFileError(f"cannot read case file {str(path)!r}: {reason}") from None
        source = str(path)
    try:
        raw = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise CaseFileError(f"case file {source} is not valid TOML: {exc}") from None
    # A named hand file's [demos.motion] becomes the case's, before the content hash.
    return resolve_hand(raw, source), source


def content_hash(raw: dict[str, Any]) -> str:
    """SHA-256 of a parsed case table as canonical JSON (sorted keys)."""
    text = json.dumps(raw, sort_keys=True, separators=(",", ":"), allow_nan=True)
    return hashlib.sha256(text.encode()).hexdigest()


def parse_case(raw: dict[str, Any], source: str = "") -> CaseSpec:
    """Build and check a :class:`CaseSpec` from a parsed TOML table.

    Raises:
        CaseFileError: a missing, unknown or invalid key (one line: file, key, expected).
    """
    where = _Where(source or "<table>")
    if not isinstance(raw, dict):
        raise where.fail("the case", "a table", raw)
    digest = content_hash({k: v for k, v in raw.items() if k not in PRESENTATION_KEYS})
    raw = dict(raw)
    allowed = {f.name for f in fields(CaseSpec)} - {
        "source",
        "content_hash",
        "user_demos",
        "base_id",
        "axes",
    }
    unknown = set(raw) - allowed
    if unknown:
        raise CaseFileError(
            f"case file {where.source}: unknown key(s) {sorted(unknown)}; valid: {sorted(allowed)}"
        )
    for key in ("id", "description", "demos"):
        if key not in raw:
            raise CaseFileError(f"case file {where.source} lacks the required key {key!r}")
    case_id = raw.pop("id")
    if not isinstance(case_id, str) or not _ID.match(case_id):
        raise where.fail(
            "id",
            "a string of letters, digits, '_', '.' or '-' (at most 64, used in file names)",
            case_id,
        )
    kwargs: dict[str, Any] = {
        "id": case_id,
        "description": _text(raw.pop("description"), "description", where),
    }
    kwargs["demos"] = _demos(raw.pop("demos"), where)
    if "conveyor" in raw:
        kwargs["conveyor"] = _take(
            raw.pop("conveyor"),
            ConveyorSpec,
            "conveyor",
            where,
            {
                "pos": lambda v, k: _vec(v, 3, k, where),
                "size": lambda v, k: _vec(v, 3, k, where, positive=True),
                "speed": lambda v, k: _number(
                    v, k, where, minimum=-MAX_BELT_SPEED, maximum=MAX_BELT_SPEED
                ),
            },
        )
    if "box" in raw:
        kwargs["box"] = _take(
            raw.pop("box"),
            BoxSpec,
            "box",
            where,
            {
                "pos": lambda v, k: _vec(v, 3, k, where),
                "inner_half": lambda v, k: _vec(v, 2, k, where, positive=True),
                "height": lambda v, k: _number(v, k, where, positive=True),
                "wall": lambda v, k: _number(v, k, where, positive=True),
            },
        )
    if "obstacles" in raw:
        kwargs["obstacles"] = _obstacles(raw.pop("obstacles"), where)
    if "test" in raw:
        kwargs["test"] = _take(
            raw.pop("test"),
            TestSpec,
            "test",
            where,
            {
                "start_offset": lambda v, k: _vec(v, 2, k, where),
                "start_jitter_m": lambda v, k: _number(v, k, where, minimum=0),
                "takt_s": lambda v, k: _number(v, k, where, positive=True, maximum=MAX_TAKT_S),
            },
        )
    if "search" in raw:
        kwargs["search"] = _search(raw.pop("search"), where)
    if "robot_base" in raw:
        kwargs["robot_base"] = _vec(raw.pop("robot_base"), 3, "robot_base", where)
    if "object_half_size" in raw:
        kwargs["object_half_size"] = _number(
            raw.pop("object_half_size"),
            "object_half_size",
            where,
            positive=True,
            maximum=MAX_OBJECT_HALF_SIZE_M,
        )
    if "object_mass" in raw:
        kwargs["object_mass"] = _number(raw.pop("object_mass"), "object_mass", where, positive=True)
    if "tracking_tolerance_m" in raw:
        kwargs["tracking_tolerance_m"] = _number(
            raw.pop("tracking_tolerance_m"), "tracking_tolerance_m", where, positive=True
        )
    if "payload" in raw:
        kwargs["payload"] = _take(
            raw.pop("payload"),
            PayloadSpec,
            "payload",
            where,
            {
                name: (lambda v, k: _number(v, k, where, positive=True, maximum=0.05))
                for name in ("ball_radius", "rim_height", "rim_thickness")
            }
            | {"ball_mass": lambda v, k: _number(v, k, where, positive=True, maximum=1.0)},
        )
    if "camera" in raw:
        kwargs["camera"] = _take(
            raw.pop("camera"),
            CameraSpec,
            "camera",
            where,
            {
                "lookat": lambda v, k: _vec(v, 3, k, where),
                "distance": lambda v, k: _number(v, k, where, positive=True, maximum=20.0),
                "azimuth": lambda v, k: _number(v, k, where, minimum=-360.0, maximum=360.0),
                "elevation": lambda v, k: _number(v, k, where, minimum=-90.0, maximum=90.0),
            },
        )
    assert not raw, raw  # every allowed key was taken above
    spec = CaseSpec(source=source, content_hash=digest, **kwargs)
    check_case(spec)
    return spec


def _demos(table: Any, where: _Where) -> DemoSpec:
    if not isinstance(table, dict) or "via" not in table:
        raise where.fail("demos.via", "a list of [x, y, z] points in m (pick first)", table)

    def via_points(value: Any, key: str) -> tuple[tuple[float, ...], ...]:
        if not isinstance(value, list | tuple) or len(value) < 2:
            raise where.fail(key, "a list of at least 2 [x, y, z] points (pick, release)", value)
        points = tuple(_vec(p, 3, f"{key}[{i}]", where) for i, p in enumerate(value))
        for i in range(1, len(points)):
            if points[i] == points[i - 1]:
                raise where.fail(f"{key}[{i}]", "a point different from the previous one", value[i])
        return points

    def motion(value: Any, key: str) -> HandMotionModel:
        def nonneg(v: Any, k: str) -> float:
            return _number(v, k, where, minimum=0)

        def pos(v: Any, k: str) -> float:
            return _number(v, k, where, positive=True)

        convert: dict[str, Callable[[Any, str], Any]] = {
            f.name: nonneg for f in fields(HandMotionModel)
        }
        convert.update(
            duration_s=pos,
            sample_rate_hz=lambda v, k: _number(v, k, where, positive=True, maximum=10_000),
            jerk_duration_s=pos,
            tremor_band_hz=lambda v, k: _vec(v, 2, k, where, positive=True),
            wander_band_hz=lambda v, k: _vec(v, 2, k, where, positive=True),
        )
        return _take(value, HandMotionModel, key, where, convert)

    return _take(
        table,
        DemoSpec,
        "demos",
        where,
        {
            "via": via_points,
            "n": lambda v, k: _number(v, k, where, integer=True, minimum=2, maximum=MAX_DEMOS),
            "start_jitter_m": lambda v, k: _number(v, k, where, minimum=0, maximum=0.1),
            "n_points": lambda v, k: _number(v, k, where, integer=True, minimum=10, maximum=10_000),
            "motion": motion,
            "outliers": lambda v, k: _number(
                v, k, where, integer=True, minimum=0, maximum=MAX_DEMOS - 1
            ),
            "alt_via": via_points,
            "routes": lambda v, k: _number(v, k, where, minimum=0, maximum=1),
        },
    )


#: Obstacle kinds and their ``size``: (number of values, meaning).
OBSTACLE_SIZES = {
    "box": (3, "3 half extents [m]"),
    "cylinder": (2, "[radius, half height] in m"),
    "human": (2, "[torso radius, height] in m"),
}


def _obstacles(items: Any, where: _Where) -> tuple[ObstacleSpec, ...]:
    if not isinstance(items, list):
        raise where.fail("obstacles", "an array of tables ([[obstacles]])", items)
    out: list[ObstacleSpec] = []
    for i, item in enumerate(items):
        key = f"obstacles[{i}]"
        kind = item.get("kind", "box") if isinstance(item, dict) else None
        if kind not in OBSTACLE_SIZES:
            raise where.fail(f"{key}.kind", f"one of {sorted(OBSTACLE_SIZES)}", kind)
        n_size, meaning = OBSTACLE_SIZES[kind]

        def size(v: Any, k: str, n: int = n_size, meaning: str = meaning) -> tuple[float, ...]:
            if not isinstance(v, list | tuple) or len(v) != n:
                raise where.fail(k, f"{meaning} ({n} positive numbers)", v)
            return _vec(v, n, k, where, positive=True)

        obs = _take(
            item,
            ObstacleSpec,
            key,
            where,
            {
                "name": lambda v, k: _obstacle_name(v, k, where),
                "kind": lambda v, k: v,
                "pos": lambda v, k: _vec(v, 3, k, where),
                "size": size,
                "yaw_deg": lambda v, k: _number(v, k, where, minimum=-360, maximum=360),
            },
        )
        if obs.kind == "human" and not obs.size[1] > 1.2 * obs.size[0]:
            raise where.fail(
                f"{key}.size", "[torso radius, height] with height > 1.2 radius", list(obs.size)
            )
        if any(o.name == obs.name for o in out):
            raise where.fail(f"{key}.name", "a name no other obstacle has", obs.name)
        out.append(obs)
    return tuple(out)


def _obstacle_name(value: Any, key: str, where: _Where) -> str:
    if not isinstance(value, str) or not _ID.match(value):
        raise where.fail(key, "a name of letters, digits, '_', '.' or '-'", value)
    return value


def _search(table: Any, where: _Where) -> SearchSpec:
    def flags(value: Any, key: str) -> tuple[bool, bool, bool]:
        if not (
            isinstance(value, list) and len(value) == 3 and all(isinstance(v, bool) for v in value)
        ):
            raise where.fail(key, "3 booleans (noise on x, y, z)", value)
        return (value[0], value[1], value[2])

    return _take(
        table,
        SearchSpec,
        "search",
        where,
        {
            "mu_noise": lambda v, k: _grid(v, k, where, minimum=-1000, maximum=1000),
            "sigma_noise": lambda v, k: _grid(v, k, where, minimum=0, maximum=1000),
            "k_min": lambda v, k: _number(v, k, where, integer=True, minimum=2, maximum=MAX_K),
            "k_max": lambda v, k: _number(v, k, where, integer=True, minimum=2, maximum=MAX_K),
            "noise_axes": flags,
            "theta_m": lambda v, k: _number(v, k, where, minimum=0, maximum=1),
        },
    )


def check_case(spec: CaseSpec) -> None:
    """Checks across keys, after each key was checked alone.

    Raises:
        CaseFileError: every demonstration is an outlier, a second route does not join the
            pick and the release of the first (or a share takes one that is not given),
            the K range is empty or exceeds the fitted points, the index space
            is too large, an obstacle stands in the robot's base, the test's object would
            start off the belt, or the pick point, a via-point, the test start or the box
            lies beyond the UR5e's reach.

    Warns:
        CaseWarning: the last via-point is not above the box opening.
    """
    where = _Where(spec.source or spec.id)
    if spec.demos.outliers >= spec.demos.n:
        raise where.fail(
            "demos.outliers",
            f"fewer than demos.n = {spec.demos.n} (at least one demonstration is sound)",
            spec.demos.outliers,
        )
    d = spec.demos
    if d.alt_via and (d.alt_via[0] != d.via[0] or d.alt_via[-1] != d.via[-1]):
        raise where.fail(
            "demos.alt_via",
            "a second route from the same pick to the same release (its first and last "
            "points those of demos.via)",
            [list(d.alt_via[0]), list(d.alt_via[-1])],
        )
    if d.routes > 0 and not d.alt_via:
        raise where.fail(
            "demos.routes", "0 when the case gives no second route (demos.alt_via)", d.routes
        )
    s = spec.search
    if s.k_min > s.k_max:
        raise where.fail("search.k_max", f"an integer >= search.k_min = {s.k_min}", s.k_max)
    n_points = spec.demos.n * spec.demos.n_points
    if s.k_max > n_points:
        raise where.fail(
            "search.k_max",
            f"at most the {n_points} fitted points (demos.n x demos.n_points)",
            s.k_max,
        )
    size = len(s.mu_noise) * len(s.sigma_noise) * (s.k_max - s.k_min + 1)
    if size > MAX_INDICES:
        raise where.fail(
            "search", f"a grid of at most {MAX_INDICES} indices (mu x sigma x K)", f"{size} indices"
        )
    base = np.asarray(spec.robot_base)
    for i, obs in enumerate(spec.obstacles):
        # Radius of the obstacle's footprint (a box's half diagonal), whatever its yaw.
        footprint = math.hypot(obs.size[0], obs.size[1]) if obs.kind == "box" else obs.size[0]
        gap = math.hypot(obs.pos[0] - base[0], obs.pos[1] - base[1]) - footprint
        if gap < UR5E_BASE_RADIUS_M:
            raise where.fail(
                f"obstacles[{i}].pos",
                f"a position whose footprint stays {UR5E_BASE_RADIUS_M * 1000:.1f} mm clear of "
                "the robot base's axis (the base would stand inside the obstacle)",
                list(obs.pos),
            )
    shoulder = base + [0.0, 0.0, UR5E_SHOULDER_HEIGHT_M]
    routes = [("via", spec.demos.via), ("alt_via", spec.demos.alt_via)]
    for key, i, point in ((k, i, p) for k, via in routes for i, p in enumerate(via)):
        # math.dist scales: a finite but huge coordinate gives a huge distance, no overflow.
        reach = math.dist(point, shoulder)
        if reach > UR5E_REACH_M:
            raise where.fail(
                f"demos.{key}[{i}]",
                f"a point within the UR5e's {UR5E_REACH_M * 1000:.0f} mm reach of its shoulder "
                f"(this one is {reach * 1000:.0f} mm away)",
                list(point),
            )
    # The test's object must rest on the belt wherever its jitter puts it, and within reach.
    c, t = spec.conveyor, spec.test
    start = np.asarray(spec.demos.via[0][:2]) + np.asarray(t.start_offset)
    half = np.asarray(c.size[:2]) - spec.object_half_size - t.start_jitter_m
    if np.any(np.abs(start - np.asarray(c.pos[:2])) > half):
        raise where.fail(
            "test.start_offset",
            "an offset that keeps the object (with its jitter) on the belt, whose top spans "
            f"x {c.pos[0] - c.size[0]:.3f}..{c.pos[0] + c.size[0]:.3f}, "
            f"y {c.pos[1] - c.size[1]:.3f}..{c.pos[1] + c.size[1]:.3f} m",
            list(t.start_offset),
        )
    resting = [*start, c.pos[2] + c.size[2] + spec.object_half_size]
    if math.dist(resting, shoulder) > UR5E_REACH_M:
        raise where.fail(
            "test.start_offset",
            f"an offset that keeps the object within the UR5e's {UR5E_REACH_M * 1000:.0f} mm "
            f"reach (it would be {math.dist(resting, shoulder) * 1000:.0f} mm away)",
            list(t.start_offset),
        )
    b = spec.box
    box_top = np.array([b.pos[0], b.pos[1], b.pos[2] + b.height])
    reach = math.dist(box_top, shoulder)
    if reach > UR5E_REACH_M:
        raise where.fail(
            "box.pos",
            f"a box whose opening lies within the UR5e's {UR5E_REACH_M * 1000:.0f} mm reach "
            f"(it is {reach * 1000:.0f} mm from the shoulder)",
            list(b.pos),
        )
    payload = spec.payload
    if payload is not None:
        inner = spec.object_half_size - payload.rim_thickness
        if payload.rim_thickness >= spec.object_half_size:
            raise where.fail(
                "payload.rim_thickness",
                f"less than object_half_size = {spec.object_half_size} m (the cup needs a floor)",
                payload.rim_thickness,
            )
        if payload.ball_radius >= inner:
            raise where.fail(
                "payload.ball_radius",
                f"less than the cup's inner half width {inner:.4f} m (object_half_size - "
                "rim_thickness), or the ball does not fit",
                payload.ball_radius,
            )
    last = np.asarray(spec.demos.via[-1])
    off = np.abs(last[:2] - np.asarray(b.pos[:2])) - np.asarray(b.inner_half)
    if np.any(off > RELEASE_MARGIN_M) or last[2] < b.pos[2]:
        warnings.warn(
            f"case {where.source}: the last via-point {list(last)} is not above the box "
            f"opening (within {RELEASE_MARGIN_M * 1000:.0f} mm); the demos will not release "
            "the object into the box",
            CaseWarning,
            stacklevel=3,
        )
