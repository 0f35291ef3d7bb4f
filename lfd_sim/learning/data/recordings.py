"""Timed demonstration recordings from files, as the recording statistics read them.

Three layouts, each a list of (name, times [s], tcp positions [m]):

- ``.npz`` with one ``NAME_t`` (n,) and ``NAME_tcp`` (n, >= 3) pair per recording (x, y, z
  first; a quaternion after them is ignored): the layout of recorders that log the tool
  frame;
- ``.npz`` as ``lfd-sim demos`` writes it: ``raw_i`` (n, 3) and ``times_i`` (n,);
- ``.csv`` with a header and the columns ``demo, t, x, y, z`` (one row per sample).
"""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np

from lfd_sim.errors import InvalidInputError

Recording = tuple[str, np.ndarray, np.ndarray]


def _from_npz(path: Path) -> list[Recording]:
    try:
        data = np.load(path, allow_pickle=False)
    except (OSError, ValueError) as exc:
        raise InvalidInputError(f"cannot read {path}: {str(exc)[:80]}") from None
    with data:
        keys = set(data.files)
        out: list[Recording] = []
        for key in sorted(k for k in keys if k.endswith("_tcp")):
            name = key.removesuffix("_tcp")
            if f"{name}_t" in keys:
                out.append((name, data[f"{name}_t"], data[key][:, :3]))
        i = 0
        while f"raw_{i}" in keys and f"times_{i}" in keys:
            out.append((f"demo {i}", data[f"times_{i}"], data[f"raw_{i}"][:, :3]))
            i += 1
    if not out:
        raise InvalidInputError(
            f"{path} holds no recordings (NAME_t with NAME_tcp, or raw_i with times_i)"
        )
    return out


def _from_csv(path: Path) -> list[Recording]:
    rows: dict[str, list[tuple[float, float, float, float]]] = {}
    try:
        with open(path, newline="", encoding="utf-8") as fh:
            reader = csv.DictReader(fh)
            missing = {"demo", "t", "x", "y", "z"} - set(reader.fieldnames or [])
            if missing:
                raise InvalidInputError(
                    f"{path} needs the columns demo, t, x, y, z; missing {sorted(missing)}"
                )
            for line in reader:
                rows.setdefault(line["demo"], []).append(
                    (float(line["t"]), float(line["x"]), float(line["y"]), float(line["z"]))
                )
    except OSError as exc:
        raise InvalidInputError(f"cannot read {path}: {exc.strerror}") from None
    except InvalidInputError:
        raise
    except ValueError as exc:
        raise InvalidInputError(f"{path}: a value is not a number ({exc})") from None
    out = []
    for name, samples in rows.items():
        a = np.asarray(samples, dtype=float)
        out.append((name, a[:, 0], a[:, 1:]))
    return out


def read_recordings(path: str | Path) -> list[Recording]:
    """The recordings of one file (see the module's layouts).

    Raises:
        InvalidInputError: the file cannot be read, has another suffix, or holds none.
    """
    path = Path(path)
    if path.suffix == ".npz":
        return _from_npz(path)
    if path.suffix == ".csv":
        return _from_csv(path)
    raise InvalidInputError(f"recordings are .npz or .csv files, got {path}")
