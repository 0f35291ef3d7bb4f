"""Hand-model files: a demonstrator's parameters in a file of their own, which a case file
names (``[demos] hand = "..."``) instead of spelling out ``[demos.motion]``.

``lfd-sim demos calibrate`` writes one (its comments say what it was fitted to). A case
names it by a path ending in ``.toml`` (relative to the case file) or by the name of a
hand shipped in ``lfd_sim/cases/hands/``; a case that names none has :data:`DEFAULT_HAND`,
the hand calibrated on ten kinesthetic recordings of a real UR5e. Its ``[demos.motion]``
table becomes the case's, and keys the case's own ``[demos.motion]`` sets replace the
file's. The case's content hash is taken after that, so a changed hand file is a changed
case.

Shipped hands:

- ``ur5e-kinesthetic-2020``: fitted by ``lfd-sim demos calibrate`` to the per-band RMS of
  ten demonstrations given by dragging a real UR5e (the default);
- ``legacy-synthetic``: lfd-sim 0.2's hand, set by eye before any recording was compared
  (over the motion, 52 x the real arm's 8-12 Hz band and a third of its 1-4 Hz wander);
  made to look like the paper's trembling demonstrations, it reproduces lfd-sim 0.2's.
"""

from __future__ import annotations

import copy
import json
import tomllib
from dataclasses import fields
from importlib import resources
from pathlib import Path
from typing import Any

from lfd_sim.errors import CaseFileError, did_you_mean
from lfd_sim.learning.data.synthetic import HandMotionModel

#: The package folder of the shipped hand models, ``NAME.toml``.
HANDS_DIR = "hands"
#: The hand of a case that names none: calibrated on real kinesthetic recordings.
DEFAULT_HAND = "ur5e-kinesthetic-2020"
#: lfd-sim 0.2's hand (the hand model's own defaults): the paper's trembling regime.
LEGACY_HAND = "legacy-synthetic"


def shipped_hands() -> tuple[str, ...]:
    """The names of the hand models shipped with lfd-sim."""
    root = resources.files("lfd_sim.cases").joinpath(HANDS_DIR)
    if not root.is_dir():
        return ()
    return tuple(
        sorted(p.name.removesuffix(".toml") for p in root.iterdir() if p.name.endswith(".toml"))
    )


def _hand_text(name: str, source: str) -> tuple[str, str]:
    """(text, where it came from) of the hand file a case at ``source`` names."""
    if name.endswith(".toml"):
        path = Path(name)
        if not path.is_absolute() and not source.startswith("shipped:") and source:
            path = Path(source).parent / path
        try:
            return path.read_text(encoding="utf-8"), str(path)
        except (OSError, UnicodeDecodeError) as exc:
            reason = exc.strerror if isinstance(exc, OSError) else "not UTF-8 text"
            raise CaseFileError(
                f"case file {source}: cannot read hand file {name!r}: {reason}"
            ) from None
    if name not in shipped_hands():
        raise CaseFileError(
            f"case file {source}: unknown hand {name!r}; {did_you_mean(name, shipped_hands())}"
            f"shipped hands: {', '.join(shipped_hands()) or 'none'} (or a path ending in .toml)"
        )
    text = resources.files("lfd_sim.cases").joinpath(HANDS_DIR, f"{name}.toml").read_text()
    return text, f"shipped hand {name}"


def shipped_motion(name: str) -> HandMotionModel:
    """The hand model of the shipped hand ``name``.

    Raises:
        CaseFileError: no shipped hand of that name, or its file is malformed.
    """
    return HandMotionModel(**_hand_motion_values(*_hand_text(name, "shipped:")))


def _hand_motion_values(text: str, where: str) -> dict[str, Any]:
    motion = hand_motion_table(text, where)
    return {k: tuple(v) if isinstance(v, list) else v for k, v in motion.items()}


def hand_motion_table(text: str, where: str) -> dict[str, Any]:
    """The ``[demos.motion]`` table of a hand file's text (unchecked values; the case's
    parser checks them as its own).

    Raises:
        CaseFileError: not TOML, or no ``[demos.motion]`` table, or keys the hand model
            does not have.
    """
    try:
        raw = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise CaseFileError(f"hand file {where} is not valid TOML: {exc}") from None
    motion = raw.get("demos", {}).get("motion") if isinstance(raw.get("demos"), dict) else None
    if not isinstance(motion, dict):
        raise CaseFileError(f"hand file {where} has no [demos.motion] table")
    unknown = sorted(set(motion) - {f.name for f in fields(HandMotionModel)})
    if unknown:
        raise CaseFileError(f"hand file {where}: unknown key(s) {unknown} in [demos.motion]")
    return motion


def resolve_hand(raw: dict[str, Any], source: str) -> dict[str, Any]:
    """``raw`` with ``[demos] hand`` (:data:`DEFAULT_HAND` when it names none) replaced by
    that file's ``[demos.motion]``, the case's own motion keys on top.

    Raises:
        CaseFileError: ``hand`` is not a string, or its file is missing or malformed.
    """
    demos = raw.get("demos", {})
    if not isinstance(demos, dict):
        return raw  # the case's parser says what is wrong with it
    name = demos.get("hand", DEFAULT_HAND)
    if not isinstance(name, str) or not name:
        raise CaseFileError(
            f"case file {source}: demos.hand must be a hand's name or a path ending in .toml, "
            f"got {name!r}"
        )
    text, where = _hand_text(name, source)
    out = copy.deepcopy(raw)
    out.setdefault("demos", {}).pop("hand", None)
    own = out["demos"].get("motion", {})
    if not isinstance(own, dict):
        raise CaseFileError(f"case file {source}: [demos.motion] must be a table")
    out["demos"]["motion"] = {**hand_motion_table(text, where), **own}
    return out


def _toml_value(value: Any) -> str:
    if isinstance(value, tuple | list):
        return "[" + ", ".join(_toml_value(v) for v in value) + "]"
    return repr(float(value))


def hand_file_text(
    model: HandMotionModel,
    comments: list[str],
    recordings: tuple[str, dict[str, tuple[float, float, float]]] | None = None,
) -> str:
    """A hand file for ``model``: ``comments`` (each a line, ``#`` added), then its
    ``[demos.motion]`` table with every parameter, and with ``recordings`` = (their
    source, :func:`~lfd_sim.learning.data.recording_stats.medians`) a ``[recordings]``
    table of the statistics it was calibrated on (median, min, max per statistic)."""
    lines = [f"# {c}".rstrip() for c in comments]
    lines += ["", "[demos.motion]"]
    lines += [f"{f.name} = {_toml_value(getattr(model, f.name))}" for f in fields(HandMotionModel)]
    if recordings is not None:
        source, stats = recordings
        lines += ["", "[recordings]", f"source = {json.dumps(source)}"]
        lines += [f'"{k}" = {_toml_value(v)}' for k, v in sorted(stats.items())]
    return "\n".join(lines) + "\n"


def recorded_statistics(name: str = DEFAULT_HAND) -> dict[str, tuple[float, float, float]]:
    """The ``[recordings]`` table of a shipped hand: per statistic, the (median, min, max)
    over the recordings it was calibrated on ({} for a hand calibrated on none)."""
    text, _ = _hand_text(name, "shipped:")
    table = tomllib.loads(text).get("recordings", {})
    return {k: (float(v[0]), float(v[1]), float(v[2])) for k, v in table.items() if k != "source"}
