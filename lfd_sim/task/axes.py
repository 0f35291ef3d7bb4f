"""Difficulty axes: named, validated transforms of any case, written ``CASE@axis=value``.

``case2_obstacles@tremor=2,demos=3`` is case 2 with a hand twice as shaky and three
demonstrations. A derived case is the base case's TOML table with the axes applied, then
parsed and checked like any case file (so it passes ``validate`` or fails with the case
file's one-line errors); its id is the canonical text (axes sorted by name), its content
hash that of the changed table. Its cells draw the base case's random numbers
(:attr:`~lfd_sim.task.case.CaseSpec.seed_id`), so the levels of an axis differ only by the
axis. Every result of a derived case records the axis values.

The axes (:data:`AXES`):

- ``tremor``: scales the demonstrator's 8-12 Hz tremor RMS (1 = the case's own hand);
  :func:`paper_tremor` is the level of the paper's trembling regime;
- ``wander``: scales the demonstrator's low-frequency wander RMS (1 = the case's own);
- ``spread``: the via-point spread between demonstrations (``via_jitter_m``), in [m];
- ``demos``: the number of demonstrations;
- ``outlier``: how many of them are failed or hesitant attempts (a stop midway, an
  overshoot past the release, a second grasp), the last ones of the set;
- ``routes``: the share of the demonstrations that take the layout's second route, past
  an obstacle on its other side (cases with ``demos.alt_via``: the ``two-routes``
  family's layouts); averaging the two routes runs into the obstacle;
- ``offset``: the test start's distance from the demonstrated pick, in [m], along the
  case's own offset direction (+y when the case has none);
- ``gap``: scales each obstacle's clearance to the demonstrated hand path (the via-points'
  smooth path), moving it horizontally; cases with obstacles only;
- ``takt``: a cycle-time budget in [s]: success also needs cycle time <= takt.
"""

from __future__ import annotations

import copy
import hashlib
import json
import re
from collections.abc import Callable
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np

from lfd_sim.errors import CaseFileError, did_you_mean
from lfd_sim.learning.data.synthetic import smooth_path
from lfd_sim.learning.path.geometry import min_clearance
from lfd_sim.task.case import MAX_TAKT_S, load_case_file, parse_case, read_case_table
from lfd_sim.task.spec import CaseSpec, ObstacleSpec

#: Samples of the demonstrated hand path the gap is measured on (~2 mm apart on a carry).
GAP_PATH_SAMPLES = 600
#: How close a moved obstacle's clearance comes to the scaled one, [m].
GAP_TOLERANCE_M = 1e-5
#: Farthest an obstacle is moved to scale its gap, [m] (beyond it, the gap is unreachable).
GAP_MAX_SHIFT_M = 1.0
#: Step of the scan for the shift that brackets the scaled gap, [m].
GAP_SCAN_STEP_M = 0.005

Apply = Callable[[dict[str, Any], float, CaseSpec], None]


@dataclass(frozen=True)
class Axis:
    """One difficulty axis.

    Attributes:
        name: As written after ``@``.
        unit: Of its value (``""`` for a factor or a count).
        description: One line.
        minimum, maximum: The values it accepts (inclusive), physical or practical limits.
        integer: Whether the value is a count.
        apply: Changes a case's TOML table in place: (table, value, the base case).
    """

    name: str
    unit: str
    description: str
    minimum: float
    maximum: float
    integer: bool
    apply: Apply


def _table(raw: dict[str, Any], key: str) -> dict[str, Any]:
    table = raw.setdefault(key, {})
    assert isinstance(table, dict)
    return table


def _motion(raw: dict[str, Any]) -> dict[str, Any]:
    return _table(_table(raw, "demos"), "motion")


def _tremor(raw: dict[str, Any], factor: float, case: CaseSpec) -> None:
    _motion(raw)["tremor_rms_m"] = case.demos.motion.tremor_rms_m * factor


def _wander(raw: dict[str, Any], factor: float, case: CaseSpec) -> None:
    if case.demos.motion.wander_rms_m <= 0:
        raise CaseFileError(
            f"case {case.id}'s hand has no wander (wander_rms_m = 0): the wander axis scales it"
        )
    _motion(raw)["wander_rms_m"] = case.demos.motion.wander_rms_m * factor


def _spread(raw: dict[str, Any], metres: float, case: CaseSpec) -> None:
    _motion(raw)["via_jitter_m"] = float(metres)


def paper_tremor(case: CaseSpec) -> float:
    """The ``tremor`` level of the paper's trembling regime on ``case``: lfd-sim 0.2's hand
    (``legacy-synthetic``, made to look like the paper's trembling demonstrations) over
    the case's own 8-12 Hz tremor RMS."""
    from lfd_sim.task.hands import LEGACY_HAND, shipped_motion

    own = case.demos.motion.tremor_rms_m
    if own <= 0:
        raise CaseFileError(f"case {case.id}'s hand has no tremor: no level reaches the paper's")
    return shipped_motion(LEGACY_HAND).tremor_rms_m / own


def _demos(raw: dict[str, Any], n: float, case: CaseSpec) -> None:
    _table(raw, "demos")["n"] = int(n)


def _outlier(raw: dict[str, Any], count: float, case: CaseSpec) -> None:
    _table(raw, "demos")["outliers"] = int(count)


def _routes(raw: dict[str, Any], share: float, case: CaseSpec) -> None:
    if not case.demos.alt_via:
        raise CaseFileError(
            f"case {case.id} gives no second route (demos.alt_via): the routes axis applies "
            "to layouts that do, as the two-routes family's"
        )
    _table(raw, "demos")["routes"] = float(share)


def _offset(raw: dict[str, Any], distance: float, case: CaseSpec) -> None:
    own = np.asarray(case.test.start_offset, dtype=np.float64)
    direction = own / np.linalg.norm(own) if np.linalg.norm(own) > 0 else np.array([0.0, 1.0])
    _table(raw, "test")["start_offset"] = [float(v) for v in direction * distance]


def _takt(raw: dict[str, Any], seconds: float, case: CaseSpec) -> None:
    _table(raw, "test")["takt_s"] = float(seconds)


def _clearance(case: CaseSpec, spec: ObstacleSpec, path: np.ndarray) -> float:
    # Imported here: the scene module loads MuJoCo and dm_control, and `lfd-sim cases` or
    # `validate` on a case without a gap axis should not pay for them.
    from lfd_sim.task.obstacles import obstacle_primitives

    (primitive,) = obstacle_primitives(replace(case, obstacles=(spec,)))
    return min_clearance(path, [primitive])


def _gap(raw: dict[str, Any], factor: float, case: CaseSpec) -> None:
    if not case.obstacles:
        raise CaseFileError(f"case {case.id} has no obstacles: the gap axis does not apply")
    path = smooth_path(np.array(case.demos.via), GAP_PATH_SAMPLES)
    moved = []
    for spec in case.obstacles:
        before = _clearance(case, spec, path)
        if before <= 0:
            raise CaseFileError(
                f"case {case.id}: the demonstrated path enters obstacle {spec.name!r}; "
                "its gap cannot be scaled"
            )
        # Horizontally away from the path's nearest point: obstacles stay on their floor.
        nearest = path[np.argmin(np.linalg.norm(path[:, :2] - spec.pos[:2], axis=1))]
        away = np.asarray(spec.pos[:2]) - nearest[:2]
        if np.linalg.norm(away) < 1e-9:
            raise CaseFileError(
                f"case {case.id}: obstacle {spec.name!r} stands under the demonstrated path; "
                "the gap axis moves obstacles horizontally and cannot widen its gap"
            )
        away /= np.linalg.norm(away)
        target = factor * before

        def shifted(s: float, spec: ObstacleSpec = spec, away: np.ndarray = away) -> ObstacleSpec:
            pos = (spec.pos[0] + s * away[0], spec.pos[1] + s * away[1], spec.pos[2])
            return replace(spec, pos=pos)

        # Scan the shift s in GAP_SCAN_STEP_M steps (toward the path, s < 0, closes the
        # gap; away widens it) to the first crossing of the scaled clearance, then bisect:
        # far enough, an obstacle passed through the path gains clearance again.
        sign = 1.0 if factor >= 1 else -1.0
        lo, f_lo = 0.0, before - target
        hi = f_hi = None
        for step in range(1, int(GAP_MAX_SHIFT_M / GAP_SCAN_STEP_M) + 1):
            s = sign * step * GAP_SCAN_STEP_M
            f = _clearance(case, shifted(s), path) - target
            if f == 0 or (f > 0) != (f_lo > 0):
                hi, f_hi = s, f
                break
            lo, f_lo = s, f
        if hi is None or f_hi is None:
            raise CaseFileError(
                f"case {case.id}: obstacle {spec.name!r} cannot be moved to a gap of {factor:g}"
                f" x {before * 1000:.0f} mm within {GAP_MAX_SHIFT_M:g} m"
            )
        mid = hi
        for _ in range(60):
            if abs(f_hi) < GAP_TOLERANCE_M / 2:
                break
            mid = (lo + hi) / 2
            f_mid = _clearance(case, shifted(mid), path) - target
            if (f_mid > 0) == (f_lo > 0):
                lo, f_lo = mid, f_mid
            else:
                hi, f_hi = mid, f_mid
            mid = hi
        moved.append(shifted(mid))
    for table, spec in zip(raw["obstacles"], moved, strict=True):
        table["pos"] = [float(v) for v in spec.pos]


AXES: dict[str, Axis] = {
    a.name: a
    for a in (
        Axis(
            "tremor",
            "",
            "scales the hand's 8-12 Hz tremor (1 = the case's)",
            0,
            1000,
            False,
            _tremor,
        ),
        Axis(
            "wander",
            "",
            "scales the hand's low-frequency wander (1 = the case's)",
            0,
            100,
            False,
            _wander,
        ),
        Axis(
            "spread",
            "m",
            "via-point spread between demonstrations (the case's via_jitter_m)",
            0,
            0.1,
            False,
            _spread,
        ),
        Axis("demos", "", "number of demonstrations", 2, 50, True, _demos),
        Axis(
            "outlier",
            "",
            "how many demonstrations are failed or hesitant attempts (the last ones)",
            0,
            49,
            True,
            _outlier,
        ),
        Axis(
            "routes",
            "",
            "share of the demonstrations that take the layout's second route (demos.alt_via)",
            0,
            1,
            False,
            _routes,
        ),
        Axis(
            "offset",
            "m",
            "test start's distance from the demonstrated pick",
            0,
            0.5,
            False,
            _offset,
        ),
        Axis(
            "gap",
            "",
            "scales the obstacles' clearance to the demonstrated path",
            0.05,
            5,
            False,
            _gap,
        ),
        Axis(
            "takt",
            "s",
            "cycle-time budget: success needs cycle time <= takt",
            0.1,
            MAX_TAKT_S,
            False,
            _takt,
        ),
    )
}

_VARIANT = re.compile(r"^(?P<base>[^@]+)@(?P<axes>.*)$")


def parse_axes(text: str) -> tuple[str, dict[str, float]]:
    """``CASE@axis=value[,axis=value]`` -> (CASE, {axis: value}); a text without ``@`` is
    (text, {}).

    Raises:
        CaseFileError: an unknown axis ("did you mean"), a value that is not a number or
            out of the axis's range, an axis given twice, or an empty list.
    """
    match = _VARIANT.match(text)
    if match is None:
        return text, {}
    base, items = match["base"], match["axes"]
    values: dict[str, float] = {}
    if not items.strip():
        raise CaseFileError(f"{text!r}: no axis after '@' (write CASE@axis=value[,axis=value])")
    for item in items.split(","):
        name, sep, value = item.partition("=")
        name = name.strip()
        if not sep:
            raise CaseFileError(f"{text!r}: {item!r} is not axis=value")
        if name not in AXES:
            raise CaseFileError(
                f"{text!r}: unknown axis {name!r}; {did_you_mean(name, tuple(AXES))}"
                f"axes: {', '.join(AXES)}"
            )
        if name in values:
            raise CaseFileError(f"{text!r}: axis {name!r} is given twice")
        axis = AXES[name]
        try:
            number = float(value)
        except ValueError:
            raise CaseFileError(f"{text!r}: {name} must be a number, got {value!r}") from None
        if axis.integer and number != int(number):
            raise CaseFileError(f"{text!r}: {name} must be a whole number, got {value!r}")
        if not axis.minimum <= number <= axis.maximum:
            raise CaseFileError(
                f"{text!r}: {name} must lie in [{axis.minimum:g}, {axis.maximum:g}]"
                f"{' ' + axis.unit if axis.unit else ''}, got {number:g}"
            )
        values[name] = number
    return base, values


def variant_id(base_id: str, axes: dict[str, float]) -> str:
    """The canonical id of a derived case: axes sorted by name, values as ``%g``."""
    return base_id + "@" + ",".join(f"{n}={axes[n]:g}" for n in sorted(axes))


def derive(base: str | Path, axes: dict[str, float]) -> CaseSpec:
    """The case ``base`` (a shipped id or a case file) with ``axes`` applied.

    Raises:
        CaseFileError: the base is unknown or invalid, an axis does not apply to it, or
            the derived case fails a case-file check (the message names the key).
    """
    raw, source = read_case_table(base)
    case = load_case_file(base)
    changed = copy.deepcopy(raw)
    for name in sorted(axes):
        AXES[name].apply(changed, axes[name], case)
    new_id = variant_id(case.id, axes)
    derived = parse_case(changed, f"{source}@{new_id.partition('@')[2]}")
    # The hash covers the axes too: two axes may leave the table equal (tremor=1).
    canonical = json.dumps({"table": derived.content_hash, "axes": sorted(axes.items())})
    return replace(
        derived,
        id=new_id,
        base_id=case.id,
        axes=tuple(sorted(axes.items())),
        content_hash=hashlib.sha256(canonical.encode()).hexdigest(),
    )


def load_case(case: str | Path) -> CaseSpec:
    """Load a shipped case by id, a case file by path, or either with difficulty axes
    (``CASE@axis=value[,axis=value]``, see :data:`AXES`).

    Raises:
        CaseFileError: unknown id (the valid ones are listed), missing, malformed or
            invalid file, or an invalid axis.
    """
    if isinstance(case, str) and not Path(case).exists():  # a file's name may hold an '@'
        base, axes = parse_axes(case)
        if axes:
            return derive(base, axes)
    return load_case_file(case)
