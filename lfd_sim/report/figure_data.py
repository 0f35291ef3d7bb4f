"""What the per-case figures show, as a results file: its fields, and how it is written
and read back.

The figures (:mod:`lfd_sim.viz.figures`) and ``lfd-sim report`` only read result files:
they never simulate or fit. Everything a case's figures need is computed by
:mod:`lfd_sim.studies.figure_data` (``bench`` and ``reproduce`` call it after their
sweep) and stored in ``FIGURE_DATA_DIR/CASE.npz`` inside the results directory:

- the traced seed-0 group of the sweep's methods: the recorded demonstrations, each
  method's learned path (a GMR method's chosen path, the DMP's rollout), and what the
  physics did with it: the simulated tcp during the carry, where the object ended and the
  episode's outcome;
- the scene as the physics sees it: the outlines of the obstacles, the box and the belt
  on the x-y and x-z planes, the object's start and the box opening (the goal);
- the seed-0 exhaustive IBE table: BIC over the whole grid, and IBE's choice at each sf
  multiple of the sf study (:func:`lfd_sim.studies.tables.sf_choices`).

It works for a user's case file as for a shipped case: the report needs no case file.
"""

from __future__ import annotations

import io
import json
import zipfile
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from lfd_sim.errors import ResultsFileError
from lfd_sim.results.episodes import write_atomic

if TYPE_CHECKING:  # reading figure data (the report) imports neither the simulator nor fits
    from lfd_sim.task.spec import CaseSpec

#: Subdirectory of a results directory holding one ``CASE.npz`` per case.
FIGURE_DATA_DIR = "figure_data"
#: Bumped when the stored fields change; an older file is recomputed, never misread.
FIGURE_DATA_VERSION = 3
#: The planes every figure draws: world axes (x, y) and (x, z), the paper's.
PLANES = ((0, 1), (0, 2))


@dataclass(frozen=True)
class FigureData:
    """One case's figure inputs.

    Attributes:
        case_id: The case.
        case_hash: The case file's content hash (a changed case is recomputed).
        timing: How the traced carries were timed (the sweep's ``--timing``).
        demos_m: The traced cell's demonstrations, (n, T, 3), in [m].
        paths_m: Learned path per method (its label), each (T', 3), in [m]: a GMR
            method's chosen path, the DMP's rollout from the demonstrated start, the
            demos' mean. Methods whose path depends on the grasp (a plug-in, a given
            path, nearest-demo, straight) have none.
        labels: Legend per method (its label and K, or the DMP's weight count).
        carries_m: Per method, the simulated tcp during the carry phase, (M, 3), in [m];
            empty (0, 3) when the episode failed before the carry.
        object_end_m: Per method, where the object was at the episode's end, (3,), in [m].
        outcomes: Per method, ``"success"`` or the failure reason.
        start_m: The object's start in the test episode, (3,), in [m].
        goal_m: The centre of the box's opening, (3,), in [m].
        outlines: The fixed parts' silhouettes: (part, geom, plane, polygon (V, 2) in
            [m]), part one of ``"obstacle"``, ``"box"``, ``"belt"``; plane in
            :data:`PLANES`.
        mu_noise_mm: The grid's mu_noise values (n_mu,), in [mm].
        sigma_noise_mm: The grid's sigma_noise values (n_sigma,), in [mm].
        n_components: The grid's K values (n_k,).
        bic: BIC of the seed-0 exhaustive table, (n_mu, n_sigma, n_k) (data in [mm]).
        sf_multiples: sf / (std(BIC)/std(Eudis)) values, (n_sf,).
        sf_k: K chosen by IBE at each sf multiple, (n_sf,).
        sf_eudis_mm: Eudis of that choice, (n_sf,), in [mm].
    """

    case_id: str
    case_hash: str
    timing: str
    demos_m: np.ndarray
    paths_m: dict[str, np.ndarray]
    labels: dict[str, str]
    carries_m: dict[str, np.ndarray]
    object_end_m: dict[str, np.ndarray]
    outcomes: dict[str, str]
    start_m: np.ndarray
    goal_m: np.ndarray
    outlines: list[tuple[str, str, tuple[int, int], np.ndarray]]
    mu_noise_mm: np.ndarray
    sigma_noise_mm: np.ndarray
    n_components: np.ndarray
    bic: np.ndarray
    sf_multiples: np.ndarray
    sf_k: np.ndarray
    sf_eudis_mm: np.ndarray


def figure_data_path(results_dir: Path, case_id: str) -> Path:
    """Where a case's figure data lives in a results directory."""
    return Path(results_dir) / FIGURE_DATA_DIR / f"{case_id}.npz"


_ARRAYS = (
    "demos_m",
    "mu_noise_mm",
    "sigma_noise_mm",
    "n_components",
    "bic",
    "sf_multiples",
    "sf_k",
    "sf_eudis_mm",
    "start_m",
    "goal_m",
)


def save_figure_data(data: FigureData, results_dir: Path) -> Path:
    """Write ``FIGURE_DATA_DIR/CASE.npz`` atomically; return its path."""
    path = figure_data_path(results_dir, data.case_id)
    path.parent.mkdir(parents=True, exist_ok=True)
    methods = list(data.outcomes)
    meta = {
        "version": FIGURE_DATA_VERSION,
        "case_id": data.case_id,
        "case_hash": data.case_hash,
        "timing": data.timing,
        "methods": methods,
        "labels": [data.labels[n] for n in methods],
        "outcomes": [data.outcomes[n] for n in methods],
        "learned": [n for n in methods if n in data.paths_m],
        "outlines": [[part, geom, list(plane)] for part, geom, plane, _ in data.outlines],
    }
    arrays = {name: getattr(data, name) for name in _ARRAYS}
    for i, name in enumerate(methods):
        if name in data.paths_m:
            arrays[f"path_{i}"] = data.paths_m[name]
        arrays[f"carry_{i}"] = data.carries_m[name]
        arrays[f"object_end_{i}"] = data.object_end_m[name]
    arrays |= {f"outline_{i}": o[3] for i, o in enumerate(data.outlines)}
    buffer = io.BytesIO()
    np.savez(buffer, meta=np.array(json.dumps(meta)), **arrays)
    write_atomic(path, buffer.getvalue())
    return path


def load_figure_data(path: Path) -> FigureData:
    """Read a file written by :func:`save_figure_data`.

    Raises:
        ResultsFileError: unreadable, of another version, or missing a field (the
            message says to rerun ``lfd-sim bench --resume``, which rewrites it).
    """
    fix = "rerun `lfd-sim bench --resume` (or `lfd-sim reproduce`) on it to rewrite it"
    try:
        with np.load(path, allow_pickle=False) as npz:
            meta = json.loads(str(npz["meta"]))
            if meta.get("version") != FIGURE_DATA_VERSION:
                raise ResultsFileError(
                    f"{path}: figure data version {meta.get('version')!r}, this lfd-sim "
                    f"reads version {FIGURE_DATA_VERSION}; {fix}"
                )
            arrays = {name: np.array(npz[name]) for name in _ARRAYS}
            methods = [str(n) for n in meta["methods"]]
            learned = set(meta["learned"])
            index = dict(enumerate(methods))
            return FigureData(
                case_id=str(meta["case_id"]),
                case_hash=str(meta["case_hash"]),
                timing=str(meta["timing"]),
                paths_m={n: np.array(npz[f"path_{i}"]) for i, n in index.items() if n in learned},
                labels=dict(zip(methods, meta["labels"], strict=True)),
                carries_m={n: np.array(npz[f"carry_{i}"]) for i, n in index.items()},
                object_end_m={n: np.array(npz[f"object_end_{i}"]) for i, n in index.items()},
                outcomes=dict(zip(methods, meta["outcomes"], strict=True)),
                outlines=[
                    (str(part), str(geom), (int(a), int(b)), np.array(npz[f"outline_{i}"]))
                    for i, (part, geom, (a, b)) in enumerate(meta["outlines"])
                ],
                **arrays,
            )
    except ResultsFileError:
        raise
    except (OSError, ValueError, KeyError, TypeError, EOFError, zipfile.BadZipFile) as exc:
        raise ResultsFileError(f"{path}: not readable figure data ({exc}); {fix}") from None


def figure_data_is_current(path: Path, case: CaseSpec, methods: list[str], timing: str) -> bool:
    """Whether a readable file of this version, of this very case file, of these methods
    (labels, in order) and of this timing is on disk (then it is not recomputed)."""
    if not path.exists():
        return False
    try:
        data = load_figure_data(path)
    except ResultsFileError:
        return False
    return (data.case_hash, list(data.outcomes), data.timing) == (
        case.content_hash,
        methods,
        timing,
    )
