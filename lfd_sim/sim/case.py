"""Case studies as TOML files: the scene's parts, the demonstrator, the test condition.

A case names its parts and their parameters; users write their own and pass a path.
Unknown keys are refused (with the valid keys listed) so a typo never silently falls
back to a default.
"""

from __future__ import annotations

import tomllib
from dataclasses import dataclass, field, fields
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np

from lfd_sim.errors import CaseFileError
from lfd_sim.learning.synthetic import HandMotionModel


def _vec(value: Any, n: int, where: str) -> tuple[float, ...]:
    arr = np.asarray(value, dtype=np.float64).reshape(-1)
    if arr.size != n or not np.all(np.isfinite(arr)):
        raise CaseFileError(f"{where} must be {n} finite numbers, got {value!r}")
    return tuple(float(v) for v in arr)


def _take(table: dict[str, Any], cls: type, where: str, **convert: Any) -> Any:
    """Build dataclass ``cls`` from ``table``, refusing unknown keys."""
    if not isinstance(table, dict):
        raise CaseFileError(f"[{where}] must be a table, got {type(table).__name__}")
    names = {f.name for f in fields(cls)}
    unknown = set(table) - names
    if unknown:
        raise CaseFileError(
            f"unknown key(s) {sorted(unknown)} in [{where}]; valid keys: {sorted(names)}"
        )
    kwargs = {}
    for key, value in table.items():
        kwargs[key] = convert[key](value, f"{where}.{key}") if key in convert else value
    try:
        return cls(**kwargs)
    except (TypeError, ValueError) as exc:
        raise CaseFileError(f"[{where}]: {exc}") from None


@dataclass(frozen=True)
class ObstacleSpec:
    """A static obstacle. ``kind`` is "box" (size = half extents), "cylinder"
    (size = radius, half height) or "human" (a standing person proxy: size = torso
    radius, height); positions in [m], yaw in [deg]."""

    name: str
    kind: str = "box"
    pos: tuple[float, ...] = (0.0, 0.0, 0.0)
    size: tuple[float, ...] = (0.05, 0.05, 0.05)
    yaw_deg: float = 0.0


@dataclass(frozen=True)
class ConveyorSpec:
    """Belt: centre and half extents in [m]; speed in [m/s] along +y of the world."""

    pos: tuple[float, ...] = (0.45, -0.3, 0.025)
    size: tuple[float, ...] = (0.12, 0.45, 0.025)
    speed: float = 0.0


@dataclass(frozen=True)
class BoxSpec:
    """Packaging box: floor centre [m], inner half extents in x-y [m], wall height [m]."""

    pos: tuple[float, ...] = (-0.05, 0.5, 0.0)
    inner_half: tuple[float, ...] = (0.1, 0.1)
    height: float = 0.08
    wall: float = 0.008


@dataclass(frozen=True)
class DemoSpec:
    """Demonstrator: via-points of the nominal hand path [m] (first = pick point on the
    belt, last = release point above the box), count, spread and human motion model."""

    via: tuple[tuple[float, ...], ...]
    n: int = 5
    start_jitter_m: float = 0.015
    n_points: int = 200
    motion: HandMotionModel = field(default_factory=HandMotionModel)


@dataclass(frozen=True)
class TestSpec:
    """Test condition: where the object starts, relative to the demos' nominal pick point
    in x-y [m], with a uniform jitter [m]."""

    start_offset: tuple[float, ...] = (0.0, 0.0)
    start_jitter_m: float = 0.01


@dataclass(frozen=True)
class SearchSpec:
    """Search ranges: mu_noise and sigma_noise values [mm], K from k_min to k_max,
    noise axes (x, y, z), and the clearance threshold theta [m] of the constrained IBE."""

    mu_noise: tuple[float, ...] = (-1.0, -0.5, 0.0, 0.5, 1.0)
    sigma_noise: tuple[float, ...] = (0.0, 1.0, 2.0, 3.0, 4.0)
    k_min: int = 2
    k_max: int = 21
    noise_axes: tuple[bool, ...] = (True, True, True)
    theta_m: float = 0.02


@dataclass(frozen=True)
class CaseSpec:
    """A whole case study."""

    id: str
    description: str
    demos: DemoSpec
    conveyor: ConveyorSpec = field(default_factory=ConveyorSpec)
    box: BoxSpec = field(default_factory=BoxSpec)
    obstacles: tuple[ObstacleSpec, ...] = ()
    test: TestSpec = field(default_factory=TestSpec)
    search: SearchSpec = field(default_factory=SearchSpec)
    robot_base: tuple[float, ...] = (0.0, 0.0, 0.0)
    object_half_size: float = 0.02
    object_mass: float = 0.1
    tracking_tolerance_m: float = 0.02
    source: str = ""


SHIPPED = ("case1_conveyor", "case2_obstacles", "case3_narrow_passage", "case4_moving_conveyor")


def shipped_cases() -> tuple[str, ...]:
    """Ids of the cases shipped with lfd-sim."""
    return SHIPPED


def load_case(case: str | Path) -> CaseSpec:
    """Load a shipped case by id, or a user's TOML file by path.

    Raises:
        CaseFileError: unknown id (the valid ones are listed), missing or malformed file.
    """
    text: str
    if isinstance(case, str) and case in SHIPPED:
        text = resources.files("lfd_sim.cases").joinpath(f"{case}.toml").read_text()
        source = f"shipped:{case}"
    else:
        path = Path(case)
        if path.suffix != ".toml" and not path.exists():
            raise CaseFileError(
                f"unknown case {str(case)!r}; shipped cases: {', '.join(SHIPPED)} "
                "(or give the path of a .toml case file)"
            )
        try:
            text = path.read_text()
        except OSError as exc:
            raise CaseFileError(f"cannot read case file {str(path)!r}: {exc.strerror}") from None
        source = str(path)
    try:
        raw = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise CaseFileError(f"case file {source} is not valid TOML: {exc}") from None
    return parse_case(raw, source)


def parse_case(raw: dict[str, Any], source: str = "") -> CaseSpec:
    """Build a :class:`CaseSpec` from a parsed TOML table."""
    raw = dict(raw)
    allowed = {f.name for f in fields(CaseSpec)} - {"source"}
    unknown = set(raw) - allowed
    if unknown:
        raise CaseFileError(
            f"unknown key(s) {sorted(unknown)} in {source}; valid: {sorted(allowed)}"
        )
    for key in ("id", "description", "demos"):
        if key not in raw:
            raise CaseFileError(f"case file {source} lacks the required key {key!r}")
    demos = raw.pop("demos")
    if not isinstance(demos, dict) or "via" not in demos:
        raise CaseFileError(f"[demos] of {source} needs 'via', a list of [x, y, z] points in m")

    def via_points(value: Any, where: str) -> tuple[tuple[float, ...], ...]:
        points = tuple(_vec(p, 3, where) for p in value)
        if len(points) < 2:
            raise CaseFileError(f"{where} needs at least 2 points (pick and release)")
        return points

    def motion_model(value: Any, where: str) -> HandMotionModel:
        return _take(value, HandMotionModel, where, tremor_band_hz=lambda v, w: _vec(v, 2, w))

    kwargs: dict[str, Any] = {
        "demos": _take(demos, DemoSpec, "demos", via=via_points, motion=motion_model)
    }
    v3 = {"pos": lambda v, w: _vec(v, 3, w), "size": lambda v, w: _vec(v, np.size(v), w)}
    if "conveyor" in raw:
        kwargs["conveyor"] = _take(raw.pop("conveyor"), ConveyorSpec, "conveyor", **v3)
    if "box" in raw:
        kwargs["box"] = _take(
            raw.pop("box"), BoxSpec, "box", pos=v3["pos"], inner_half=lambda v, w: _vec(v, 2, w)
        )
    if "obstacles" in raw:
        obstacles = []
        for i, item in enumerate(raw.pop("obstacles")):
            obs = _take(item, ObstacleSpec, f"obstacles[{i}]", **v3)
            if obs.kind not in ("box", "cylinder", "human"):
                raise CaseFileError(
                    f"obstacles[{i}].kind must be 'box', 'cylinder' or 'human', got {obs.kind!r}"
                )
            obstacles.append(obs)
        kwargs["obstacles"] = tuple(obstacles)
    if "test" in raw:
        kwargs["test"] = _take(
            raw.pop("test"), TestSpec, "test", start_offset=lambda v, w: _vec(v, 2, w)
        )
    if "search" in raw:
        kwargs["search"] = _take(
            raw.pop("search"),
            SearchSpec,
            "search",
            mu_noise=lambda v, w: _vec(v, np.size(v), w),
            sigma_noise=lambda v, w: _vec(v, np.size(v), w),
            noise_axes=lambda v, w: tuple(bool(x) for x in v),
        )
    if "robot_base" in raw:
        kwargs["robot_base"] = _vec(raw.pop("robot_base"), 3, "robot_base")
    kwargs.update(raw)
    try:
        return CaseSpec(source=source, **kwargs)
    except TypeError as exc:
        raise CaseFileError(f"case {source}: {exc}") from None
