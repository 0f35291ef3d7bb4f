"""Episode results: the frozen record, its JSONL file, atomic writes and the platform file.

``episodes.jsonl`` gets one line per finished cell, written with a single ``write`` on a
file opened for appending and flushed to disk, so an interrupted sweep loses at most the
cells in flight; a torn last line is reported and skipped when the file is read back.
Summaries (:mod:`lfd_sim.results.summary`) are written to a temporary file and renamed
into place (atomic).
"""

from __future__ import annotations

import json
import os
from dataclasses import asdict, dataclass, field, fields
from pathlib import Path
from typing import Any

from lfd_sim.errors import ResultsFileError
from lfd_sim.numerics import numeric_part
from lfd_sim.results.reasons import RESULT_REASONS
from lfd_sim.results.records import LearningRecord

#: 2 added ``timing``; version-1 records (all timed by the minimum-jerk profile) still read.
SCHEMA_VERSION = 2
LEGACY_TIMING = {1: "min-jerk"}


@dataclass(frozen=True)
class EpisodeResult:
    """One cell = (case, seed, method): what was learned and what the robot did.

    Attributes:
        case: Case id. seed: Seed. method: Method label (``NAME`` or ``NAME:OPTIMISER``).
        success: All predicates held. reason: First failure, or None.
        detail: A sentence on the failure.
        learning: Chosen index and criterion values (K, mu, sigma in mm, BIC, Eudis in mm,
            criterion value, sf, distinct evaluations, space size).
        metrics: Episode metrics (lengths in m, times in s, ...).
        timings: Wall time per stage, in [s] (not compared across runs). Work shared by
            the methods of one (case, seed) (``demos_s``, ``pick_s``) is reported in each
            of them; ``learning_s`` and ``place_s`` are the cell's own (fits or an episode
            another method of the group already made cost it nothing).
        versions: Package versions.
        case_hash: SHA-256 of the case's content (empty in results made before it existed).
        timing: How the carry was timed: ``"topp"`` (time-optimal under the joint limits)
            or ``"min-jerk"`` (the earlier arc-length profile).
        axes: A derived case's difficulty axes and their values (``CASE@axis=value``,
            :mod:`lfd_sim.task.axes`); empty, and not written, for any other case.
        discarded: The draw tested no learner: its demonstrations could not be recorded
            (the demonstrator failed), or the pick and lift, which every method shares,
            failed before any carry (``reason`` says how): a discarded draw, counted in
            the summaries but left out of every rate. Written only when true.
        schema_version: Of this record.
    """

    case: str
    seed: int
    method: str
    success: bool
    reason: str | None
    detail: str
    learning: dict[str, Any] = field(default_factory=dict)
    metrics: dict[str, Any] = field(default_factory=dict)
    timings: dict[str, float] = field(default_factory=dict)
    versions: dict[str, str] = field(default_factory=dict)
    case_hash: str = ""
    timing: str = "topp"
    axes: dict[str, float] = field(default_factory=dict)
    discarded: bool = False
    schema_version: int = SCHEMA_VERSION

    @property
    def key(self) -> tuple[str, str, int]:
        """(case, method, seed): what identifies a cell."""
        return (self.case, self.method, self.seed)

    @property
    def learning_record(self) -> LearningRecord:
        """The learning stage, typed (:class:`~.records.LearningRecord`)."""
        return LearningRecord.from_dict(self.learning)

    @property
    def outcome(self) -> str:
        """``"success"`` or the failure reason."""
        return "success" if self.success else str(self.reason)

    def to_dict(self) -> dict[str, Any]:
        """JSON-friendly form (without ``axes`` when there are none and without
        ``discarded`` when false: the results of every other cell are the bytes they were
        before those fields existed)."""
        out = asdict(self)
        if not self.axes:
            del out["axes"]
        if not self.discarded:
            del out["discarded"]
        return out

    @classmethod
    def from_dict(cls, data: Any) -> EpisodeResult:
        """Inverse of :meth:`to_dict`, checking the schema field by field.

        Raises:
            ResultsFileError: not a JSON object, another schema version, a missing or
                unknown field, or a field of the wrong type (the message names it).
        """
        if not isinstance(data, dict):
            raise ResultsFileError(f"a result must be a JSON object, got {type(data).__name__}")
        version = data.get("schema_version")
        if version in LEGACY_TIMING and "timing" not in data:
            data = {**data, "timing": LEGACY_TIMING[version], "schema_version": SCHEMA_VERSION}
        if data.get("schema_version") != SCHEMA_VERSION:
            raise ResultsFileError(
                f"result schema version {data.get('schema_version')!r} is not {SCHEMA_VERSION} "
                f"(or a legacy {', '.join(map(str, LEGACY_TIMING))})"
            )
        names = {f.name for f in fields(cls)}
        unknown = sorted(set(data) - names)
        missing = sorted({"case", "seed", "method", "success", "reason", "detail"} - set(data))
        if unknown or missing:
            raise ResultsFileError(f"result fields unknown: {unknown}, missing: {missing}")
        _expect(data, "case", str)
        _expect(data, "method", str)
        _expect(data, "detail", str)
        _expect(data, "case_hash", str, optional=True)
        _expect(data, "timing", str, optional=True)
        seed = data["seed"]
        if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
            raise ResultsFileError(f"result field 'seed' must be an integer >= 0, got {seed!r}")
        if not isinstance(data["success"], bool):
            raise ResultsFileError(
                f"result field 'success' must be true or false, got {data['success']!r}"
            )
        reason = data["reason"]
        if data["success"] and reason is not None:
            raise ResultsFileError(f"a successful result has no reason, got {reason!r}")
        discarded = data.get("discarded", False)
        if not isinstance(discarded, bool) or (discarded and data["success"]):
            raise ResultsFileError(
                f"result field 'discarded' must be true or false, and false for a success, "
                f"got {discarded!r}"
            )
        if not data["success"] and reason not in RESULT_REASONS:
            raise ResultsFileError(
                f"result field 'reason' must be one of {', '.join(RESULT_REASONS)}, got {reason!r}"
            )
        for name in ("learning", "metrics"):
            _expect(data, name, dict, optional=True)
        axes = data.get("axes", {})
        if not isinstance(axes, dict) or not all(
            isinstance(k, str) and isinstance(v, int | float) and not isinstance(v, bool)
            for k, v in axes.items()
        ):
            raise ResultsFileError(
                f"result field 'axes' must map names to numbers, got {axes!r:.80}"
            )
        for name, kind in (("timings", (int, float)), ("versions", str)):
            value = data.get(name, {})
            if not isinstance(value, dict) or not all(
                isinstance(k, str) and isinstance(v, kind) and not isinstance(v, bool)
                for k, v in value.items()
            ):
                raise ResultsFileError(
                    f"result field {name!r} must map names to {kind}, got {value!r:.80}"
                )
        return cls(**data)

    def comparable(self) -> dict[str, Any]:
        """Everything but wall times: equal for equal seeds, whatever ran the cell."""
        out = self.to_dict()
        out.pop("timings")
        out["metrics"] = {k: v for k, v in out["metrics"].items() if k != "wall_time_s"}
        return out


def _expect(data: dict[str, Any], name: str, kind: type, optional: bool = False) -> None:
    if optional and name not in data:
        return
    if not isinstance(data.get(name), kind):
        raise ResultsFileError(
            f"result field {name!r} must be a {kind.__name__}, got {data.get(name)!r:.80}"
        )


def append_result(path: Path, result: EpisodeResult) -> None:
    """Append one result as a JSON line, flushed to disk before returning."""
    line = json.dumps(result.to_dict(), sort_keys=True, allow_nan=False) + "\n"
    with open(path, "a", encoding="utf-8") as fh:
        fh.write(line)
        fh.flush()
        os.fsync(fh.fileno())


def load_results(path: Path) -> tuple[list[EpisodeResult], list[str]]:
    """Read ``episodes.jsonl``: the results, and one message per line that was skipped.

    Later lines for the same cell replace earlier ones.
    """
    results: dict[tuple[str, str, int], EpisodeResult] = {}
    problems: list[str] = []
    try:
        fh = open(path, encoding="utf-8", errors="replace")
    except OSError as exc:
        raise ResultsFileError(f"cannot read results {path}: {exc.strerror}") from None
    with fh:
        for number, line in enumerate(fh, start=1):
            if not line.strip():
                continue
            try:
                result = EpisodeResult.from_dict(json.loads(line))
            except (ValueError, TypeError, RecursionError) as exc:
                # A bad line loses only itself: resume runs that cell again.
                message = str(exc).splitlines()[0][:200] if str(exc) else type(exc).__name__
                problems.append(f"{path}:{number}: skipped an unreadable line ({message})")
                continue
            results[result.key] = result
    return list(results.values()), problems


def write_atomic(path: Path, text: str | bytes) -> None:
    """Write a file (text as UTF-8, or bytes) through a temporary sibling and a rename."""
    tmp = path.with_name(path.name + ".tmp")
    if isinstance(text, bytes):
        tmp.write_bytes(text)
    else:
        tmp.write_text(text, encoding="utf-8")
    os.replace(tmp, path)


#: The numerical platforms that made a results directory's cells (:mod:`lfd_sim.numerics`).
PLATFORM = "platform.json"


def read_platforms(out_dir: Path) -> list[dict[str, Any] | None]:
    """The fingerprints of the platforms that made ``out_dir``'s cells, one per distinct
    platform; ``[None]`` (unknown) for a directory made before fingerprints were recorded.

    Raises:
        ResultsFileError: the file is there but is not a list of fingerprints.
    """
    path = Path(out_dir) / PLATFORM
    if not path.exists():
        return [None]
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError) as exc:
        raise ResultsFileError(f"cannot read {path}: {str(exc)[:80]}") from None
    platforms = data.get("platforms") if isinstance(data, dict) else None
    if not isinstance(platforms, list) or not platforms:
        raise ResultsFileError(f"{path} must hold a non-empty list 'platforms'")
    if not all(p is None or isinstance(p, dict) for p in platforms):
        raise ResultsFileError(f"{path}: each platform is a fingerprint object or null")
    return platforms


def record_platforms(out_dir: Path, made: list[dict[str, Any]], had_cells: bool) -> None:
    """Add the fingerprints of the processes that just made cells to ``out_dir``'s
    platform file (atomically), keeping one entry per distinct numerical platform.

    Args:
        out_dir: The results directory.
        made: Fingerprints of the processes that ran this sweep's cells.
        had_cells: The directory held cells before this sweep: without a platform file,
            those came from an unknown platform (recorded as null).
    """
    path = Path(out_dir) / PLATFORM
    before = read_platforms(out_dir) if path.exists() or had_cells else []
    platforms: list[dict[str, Any] | None] = []
    seen: list[Any] = []
    for fp in [*before, *made]:
        part = None if fp is None else numeric_part(fp)
        if part not in seen:
            seen.append(part)
            platforms.append(fp)
    body = {"version": 1, "platforms": platforms}
    write_atomic(path, json.dumps(body, indent=2, sort_keys=True) + "\n")


#: A results directory's cells, one JSON line each.
EPISODES_FILE = "episodes.jsonl"

#: The file of a results directory that sums the wall time of every sweep that ran cells
#: into it (``bench``, ``reproduce``, the difficulty study, resumed or not).
SWEEP_TIME = "sweep_time.json"


def add_sweep_time(out_dir: Path, wall_s: float, cells: int, workers: int) -> None:
    """Add one sweep call's wall time and cells to ``out_dir``'s :data:`SWEEP_TIME` file
    (atomically): the directory's compute, whichever command made it.

    Args:
        out_dir: The results directory.
        wall_s: Wall time this call spent running cells, in [s].
        cells: Cells this call ran.
        workers: Its worker processes (Dask: the workers requested).
    """
    before = read_sweep_time(out_dir) or {"wall_s": 0.0, "worker_s": 0.0, "cells": 0, "calls": 0}
    body = {
        "version": 1,
        "wall_s": before["wall_s"] + wall_s,
        "worker_s": before["worker_s"] + wall_s * workers,
        "cells": before["cells"] + cells,
        "calls": before["calls"] + 1,
    }
    write_atomic(Path(out_dir) / SWEEP_TIME, json.dumps(body, indent=2, sort_keys=True) + "\n")


def read_sweep_time(out_dir: Path) -> dict[str, Any] | None:
    """``out_dir``'s :data:`SWEEP_TIME` record (``wall_s``, ``worker_s`` in [s], ``cells``,
    ``calls``), or None where no sweep recorded one (results made before it existed)."""
    path = Path(out_dir) / SWEEP_TIME
    try:
        body = json.loads(path.read_text())
    except (OSError, ValueError):
        return None
    if not isinstance(body, dict) or not all(
        isinstance(body.get(k), int | float) for k in ("wall_s", "worker_s", "cells", "calls")
    ):
        return None
    return body
