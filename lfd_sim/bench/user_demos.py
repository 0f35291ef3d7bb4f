"""Your own demonstrations in a physics cell: ``run``/``bench``/``record --demos FILE``.

The cell comes from the case; the file's demonstrations replace the simulated ones (for
every seed: the seeds still vary the search, the optimiser and the test start). Files,
in metres and seconds, in the layouts ``lfd-sim learn`` reads:

- ``.csv`` with the columns ``demo, t, x, y, z``, one row per sample (e.g. a cobot's
  free-drive tcp log; ``examples/case1_recorded_demos.csv``);
- ``.npz`` with ``positions`` (n, T, 3) and optionally ``times`` (n, T), or as
  ``lfd-sim demos`` writes it (``raw_i``, ``times_i``);
- ``.hdf5`` as ``lfd-sim demos --format hdf5`` writes it (``obs/eef_pos``, ``obs/time``).

They are checked against the case before anything runs: every sample within the arm's
reach, each demonstration starting near the case's pick point and ending above the box.
The case becomes a derived case, id ``CASE+demos``, whose content hash covers the file's
SHA-256: results, the cache and ``--resume`` keep it apart from the simulated case.
"""

from __future__ import annotations

import hashlib
from dataclasses import replace
from pathlib import Path

import numpy as np

from lfd_sim import __version__
from lfd_sim.errors import DemonstrationError, InvalidInputError
from lfd_sim.learning.data.demo_files import read_demo_file
from lfd_sim.learning.data.demos import DemonstrationSet
from lfd_sim.sim.demonstrator import Demonstrations
from lfd_sim.task.spec import CaseSpec

#: The UR5e's reach from its base axis, [m] (datasheet: 850 mm).
REACH_M = 0.85
#: A demonstration must start within this distance of the case's pick point, [m].
START_TOLERANCE_M = 0.05
#: Suffix of a derived case's id.
DERIVED_SUFFIX = "+demos"


def read_recordings(file: Path) -> tuple[list[np.ndarray], list[np.ndarray] | None]:
    """The recordings (each (T_i, D)) and their timestamps (or None) of a demonstration
    file: `.hdf5`/`.h5` (`lfd-sim demos --format hdf5`), `lfd-sim demos`'s `.npz` layout,
    or the `.npz`/`.csv` formats of `lfd-sim learn`."""
    suffix = file.suffix.lower()
    if suffix in (".hdf5", ".h5"):
        from lfd_sim.sim.hdf5 import load_hdf5

        loaded = load_hdf5(file)
        return list(loaded.raw), list(loaded.times)
    if suffix == ".npz" and file.is_file():
        try:
            with np.load(file, allow_pickle=False) as data:
                names = set(data.files)
                if "positions" not in names and "raw_0" in names:
                    # `lfd-sim demos`'s layout: the recorded tcp paths raw_i, times_i.
                    n = sum(1 for k in names if k.startswith("raw_"))
                    return (
                        [np.asarray(data[f"raw_{i}"]) for i in range(n)],
                        [np.asarray(data[f"times_{i}"]) for i in range(n)],
                    )
        except (OSError, ValueError, KeyError) as exc:
            raise DemonstrationError(f"cannot read demonstration file {file}: {exc}") from None
    return read_demo_file(file)


def check_demos_against_case(file: Path, recordings: list[np.ndarray], case: CaseSpec) -> None:
    """Reach, start and end of every demonstration (module docstring).

    Raises:
        DemonstrationError: the first violation, naming the demonstration and the sample.
    """
    base = np.asarray(case.robot_base, dtype=np.float64)
    pick = np.asarray(case.demos.via[0], dtype=np.float64)
    box = case.box
    lo = np.array([box.pos[0] - box.inner_half[0], box.pos[1] - box.inner_half[1]])
    hi = np.array([box.pos[0] + box.inner_half[0], box.pos[1] + box.inner_half[1]])
    top = box.pos[2] + box.height
    for i, rec in enumerate(recordings):
        if rec.ndim != 2 or rec.shape[1] != 3:
            raise DemonstrationError(
                f"{file}: demonstration {i} has {rec.shape[-1]} position columns; a physics "
                "cell needs x, y, z in m"
            )
        bad = np.flatnonzero(~np.all(np.isfinite(rec), axis=1))
        if bad.size:
            raise DemonstrationError(f"{file}: demonstration {i}, sample {bad[0]} is not finite")
        reach = np.linalg.norm(rec - base, axis=1)
        far = np.flatnonzero(reach > REACH_M)
        if far.size:
            raise DemonstrationError(
                f"{file}: demonstration {i}, sample {far[0]} lies {reach[far[0]]:.3f} m from "
                f"the robot base, beyond the UR5e's reach of {REACH_M} m (are the positions "
                "in metres, in the world frame?)"
            )
        off = float(np.linalg.norm(rec[0] - pick))
        if off > START_TOLERANCE_M:
            raise DemonstrationError(
                f"{file}: demonstration {i}, sample 0 starts {off:.3f} m from the case's pick "
                f"point {np.round(pick, 3).tolist()}; within {START_TOLERANCE_M} m expected"
            )
        end = rec[-1]
        if not (np.all(end[:2] >= lo) and np.all(end[:2] <= hi) and end[2] >= top):
            raise DemonstrationError(
                f"{file}: demonstration {i}, sample {len(rec) - 1} ends at "
                f"{np.round(end, 3).tolist()}, not above the box (x-y within "
                f"{np.round(lo, 3).tolist()}..{np.round(hi, 3).tolist()}, z >= {top:.3f} m)"
            )


def read_user_demos(file: str | Path, case: CaseSpec) -> Demonstrations:
    """A demonstrations file as the cell's demonstrations, checked against ``case``.

    Raises:
        DemonstrationError: an unreadable file or a demonstration the case cannot use.
        InvalidInputError: an unreadable HDF5 file.
    """
    path = Path(file)
    recordings, times = read_recordings(path)
    check_demos_against_case(path, recordings, case)
    demos = DemonstrationSet.from_recordings(recordings, n_points=case.demos.n_points, times=times)
    raw = tuple(np.asarray(r, dtype=np.float64) for r in recordings)
    stamps = (
        tuple(np.asarray(t, dtype=np.float64) for t in times)
        if times
        else tuple(np.linspace(0.0, 1.0, len(r)) for r in raw)
    )
    metadata = {
        "case": case.id,
        "case_source": case.source,
        "case_hash": case.content_hash,
        "seed": None,
        "n_demos": len(raw),
        "rejected": 0,
        "n_points": case.demos.n_points,
        "demo_file": str(path),
        "demo_file_sha256": file_sha256(path),
        "versions": {"lfd_sim": __version__},
    }
    return Demonstrations(demos, raw, stamps, raw, 0, metadata)


def file_sha256(path: Path) -> str:
    """Hex SHA-256 of a file's bytes."""
    try:
        return hashlib.sha256(path.read_bytes()).hexdigest()
    except OSError as exc:
        raise InvalidInputError(f"cannot read demonstration file {path}: {exc.strerror}") from None


def with_user_demos(case: CaseSpec, file: str | Path) -> CaseSpec:
    """The derived case whose demonstrations come from ``file`` (read and checked now).

    Raises:
        DemonstrationError, InvalidInputError: see :func:`read_user_demos`.
    """
    path = Path(file).resolve()
    # Read at the boundary: a bad file fails before any cell runs.
    file_digest = read_user_demos(path, case).metadata["demo_file_sha256"]
    digest = hashlib.sha256(f"{case.content_hash}:{file_digest}".encode()).hexdigest()
    return replace(case, id=case.id + DERIVED_SUFFIX, content_hash=digest, user_demos=str(path))
