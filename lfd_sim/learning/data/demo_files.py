"""Reading users' demonstrations from files, for ``lfd-sim learn``.

Two formats, both in the user's own length unit:

- ``.npz`` with an array ``positions``, shape (n, T, D), D = 2 or 3, and optionally
  ``times``, shape (n, T) (any unit, strictly increasing per demonstration);
- ``.csv`` with a header naming the columns ``demo, t, x, y`` and optionally ``z``, one row
  per sample; rows of one demonstration share its ``demo`` label and are ordered by ``t``
  (demonstrations may have different lengths; they are resampled to a common T).
"""

from __future__ import annotations

import csv
import zipfile
from pathlib import Path

import numpy as np

from lfd_sim.errors import DemonstrationError


def read_demo_file(path: str | Path) -> tuple[list[np.ndarray], list[np.ndarray] | None]:
    """Demonstrations and their timestamps (None when the file has none).

    Returns:
        (recordings, each (T_i, D); times, each (T_i,), or None).

    Raises:
        DemonstrationError: missing or unreadable file, unknown suffix, missing columns
            or arrays, non-numeric values (the message names the file and what to fix).
    """
    path = Path(path)
    if not path.is_file():
        raise DemonstrationError(f"demonstration file {path} does not exist")
    suffix = path.suffix.lower()
    if suffix == ".npz":
        return _read_npz(path)
    if suffix == ".csv":
        return _read_csv(path)
    raise DemonstrationError(
        f"demonstration file {path} must be .npz (array 'positions' (n, T, D)) or .csv "
        f"(columns demo, t, x, y[, z]); got suffix {suffix!r}"
    )


def _read_npz(path: Path) -> tuple[list[np.ndarray], list[np.ndarray] | None]:
    try:
        with np.load(path, allow_pickle=False) as data:
            arrays = {k: np.asarray(data[k]) for k in data.files}
    except (OSError, ValueError, zipfile.BadZipFile) as exc:
        raise DemonstrationError(f"{path} is not a readable .npz file ({exc})") from None
    if "positions" not in arrays:
        raise DemonstrationError(
            f"{path} has arrays {sorted(arrays)}; it needs 'positions', shape (n, T, D)"
        )
    positions = arrays["positions"]
    if positions.ndim != 3:
        raise DemonstrationError(
            f"{path}: 'positions' must have shape (n, T, D), got {positions.shape}"
        )
    times = arrays.get("times")
    if times is not None and times.shape != positions.shape[:2]:
        raise DemonstrationError(
            f"{path}: 'times' must have shape (n, T) = {positions.shape[:2]}, got {times.shape}"
        )
    try:
        recordings = [np.asarray(p, dtype=np.float64) for p in positions]
        stamps = None if times is None else [np.asarray(t, dtype=np.float64) for t in times]
    except (TypeError, ValueError) as exc:
        raise DemonstrationError(f"{path}: arrays must be numeric ({exc})") from None
    return recordings, stamps


def _read_csv(path: Path) -> tuple[list[np.ndarray], list[np.ndarray] | None]:
    try:
        with path.open(newline="") as handle:
            rows = list(csv.DictReader(handle))
    except (OSError, UnicodeDecodeError, csv.Error) as exc:
        raise DemonstrationError(f"{path} is not a readable CSV file ({exc})") from None
    if not rows:
        raise DemonstrationError(f"{path} has no data rows (expected columns demo, t, x, y[, z])")
    header = [h.strip() for h in rows[0]]
    missing = [c for c in ("demo", "t", "x", "y") if c not in header]
    if missing:
        raise DemonstrationError(
            f"{path} lacks the columns {missing}; the header must name demo, t, x, y[, z], "
            f"got {header}"
        )
    axes = ["x", "y", "z"] if "z" in header else ["x", "y"]
    groups: dict[str, list[list[float]]] = {}
    for line, row in enumerate(rows, start=2):
        row = {k.strip(): v for k, v in row.items() if k is not None}
        try:
            values = [float(row["t"]), *(float(row[a]) for a in axes)]
        except (TypeError, ValueError):
            raise DemonstrationError(
                f"{path}, line {line}: t, {', '.join(axes)} must be numbers, got "
                f"{[row.get(c) for c in ['t', *axes]]}"
            ) from None
        groups.setdefault(str(row["demo"]).strip(), []).append(values)
    recordings, times = [], []
    for label, samples in groups.items():
        block = np.asarray(samples)
        block = block[np.argsort(block[:, 0], kind="stable")]
        if np.any(np.diff(block[:, 0]) <= 0):
            raise DemonstrationError(
                f"{path}: demonstration {label!r} repeats a time stamp t; each sample of "
                "one demonstration needs its own t"
            )
        times.append(block[:, 0])
        recordings.append(block[:, 1:])
    return recordings, times
