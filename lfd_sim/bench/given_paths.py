"""Carry paths from files: score any learner's output in the physics without a plug-in.

A given path takes a learned path's place in a cell. It is the path from the demonstrated
pick to above the box, in the world frame, in metres, and it goes through everything a
learned path does: the cut-in to the grasp point, the time-optimal timing, the tracking,
the predicates and the metrics.

Files:
- ``.csv``: one point per row, columns x, y, z in [m], a header row optional.
- ``.npy``: an array (N, 3) in [m].
- ``.npz``: an array named ``path`` (or the file's only array).

With ``bench --paths DIR``, one file per seed: ``DIR/CASE/seedN.EXT``, or
``DIR/seedN.EXT`` when the file serves every case, EXT being csv, npy or npz.
"""

from __future__ import annotations

import hashlib
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from lfd_sim.errors import InvalidInputError

#: File formats of a given path.
PATH_SUFFIXES = (".csv", ".npy", ".npz")
#: A given path needs at least this many points: the cut-in keeps a tail of 3 after
#: its junction.
MIN_POINTS = 4
#: No shipped cell reaches this far from the robot's base, [m]: a path with larger
#: coordinates is in another unit (millimetres, most likely).
MAX_COORDINATE_M = 3.0


@dataclass(frozen=True, eq=False)
class GivenPath:
    """A carry path read from a file.

    Attributes:
        points: Shape (N, 3), in [m], world frame.
        source: The file it came from.
        sha256: The hex digest of the file's bytes, recorded in the results.
    """

    points: np.ndarray
    source: Path
    sha256: str

    @property
    def record(self) -> str:
        """What a result's ``learning.learner`` says about it."""
        return f"path {self.source.name} sha256:{self.sha256}"


def read_given_path(path: str | Path) -> GivenPath:
    """Read and check a carry path file (module docstring).

    Raises:
        InvalidInputError: a missing or unreadable file, another format, a row that is
            not three numbers, fewer than 4 points, non-finite values, or coordinates
            beyond 3 m (another unit).
    """
    file = Path(path)
    if file.suffix.lower() not in PATH_SUFFIXES:
        raise InvalidInputError(
            f"path file {file}: expected .csv, .npy or .npz, got {file.suffix or 'no suffix'!r}"
        )
    try:
        raw = file.read_bytes()
    except OSError as exc:
        raise InvalidInputError(f"cannot read path file {file}: {exc.strerror}") from None
    suffix = file.suffix.lower()
    points = _csv(file, raw) if suffix == ".csv" else _array(file, suffix)
    _check(file, points)
    return GivenPath(points, file, hashlib.sha256(raw).hexdigest())


def _csv(file: Path, raw: bytes) -> np.ndarray:
    rows: list[list[float]] = []
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError:
        raise InvalidInputError(f"path file {file}: not UTF-8 text") from None
    for number, line in enumerate(text.splitlines(), start=1):
        cells = [c.strip() for c in line.split(",")]
        if not line.strip():
            continue
        try:
            values = [float(c) for c in cells]
        except ValueError:
            if not rows and number == 1:
                continue  # a header row
            raise InvalidInputError(
                f"path file {file}, row {number}: expected three numbers x, y, z in m, "
                f"got {line.strip()[:60]!r}"
            ) from None
        if len(values) != 3:
            raise InvalidInputError(
                f"path file {file}, row {number}: expected three columns x, y, z, got {len(values)}"
            )
        rows.append(values)
    return np.array(rows, dtype=np.float64).reshape(-1, 3)


def _array(file: Path, suffix: str) -> np.ndarray:
    try:
        if suffix == ".npy":
            return np.asarray(np.load(file, allow_pickle=False), dtype=np.float64)
        with np.load(file, allow_pickle=False) as archive:
            names = list(archive.files)
            if "path" in names:
                return np.asarray(archive["path"], dtype=np.float64)
            if len(names) == 1:
                return np.asarray(archive[names[0]], dtype=np.float64)
    except (OSError, ValueError) as exc:
        raise InvalidInputError(f"cannot read path file {file}: {exc}") from None
    raise InvalidInputError(
        f"path file {file}: an .npz needs an array named 'path' (it holds {', '.join(names)})"
    )


def _check(file: Path, points: np.ndarray) -> None:
    if points.ndim != 2 or points.shape[1] != 3:
        raise InvalidInputError(
            f"path file {file}: expected points of shape (N, 3) (x, y, z in m), got {points.shape}"
        )
    if points.shape[0] < MIN_POINTS:
        raise InvalidInputError(
            f"path file {file}: a carry path needs at least {MIN_POINTS} points, "
            f"got {points.shape[0]}"
        )
    bad = np.flatnonzero(~np.all(np.isfinite(points), axis=1))
    if bad.size:
        raise InvalidInputError(
            f"path file {file}: point {int(bad[0])} is not finite ({points[bad[0]].tolist()})"
        )
    far = np.flatnonzero(np.abs(points).max(axis=1) > MAX_COORDINATE_M)
    if far.size:
        raise InvalidInputError(
            f"path file {file}: point {int(far[0])} lies {np.abs(points[far[0]]).max():.3g} "
            f"from the origin on an axis, beyond {MAX_COORDINATE_M} m: give the path in "
            "metres"
        )


def path_for_seed(source: str | Path, case_id: str, seed: int) -> Path:
    """The file of one (case, seed): ``source`` itself if it is a file, else the seed's
    file in the directory ``source`` (module docstring).

    Raises:
        InvalidInputError: no such file (the message names the places looked in).
    """
    root = Path(source)
    if root.is_file():
        return root
    if not root.is_dir():
        raise InvalidInputError(f"no path file or directory {root}")
    for folder in (root / case_id, root):
        for suffix in PATH_SUFFIXES:
            candidate = folder / f"seed{seed}{suffix}"
            if candidate.is_file():
                return candidate
    raise InvalidInputError(
        f"no path file for {case_id} seed {seed} in {root}: expected "
        f"{root / case_id / f'seed{seed}.csv'} or {root / f'seed{seed}.csv'} (or .npy, .npz)"
    )
