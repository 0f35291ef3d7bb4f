"""What the per-case figures show, as a results file: its fields, and how it is written
and read back.

The figures (:mod:`lfd_sim.viz.figures`) and ``lfd-sim report`` only read result files:
they never simulate or fit. Everything a case's figures need is computed by
:mod:`lfd_sim.studies.figure_data` (``bench`` and ``reproduce`` call it after their
sweep) and stored in ``FIGURE_DATA_DIR/CASE.npz`` inside the results directory:

- the traced cell (seed 0, method ``ibe``): the recorded demonstrations and every
  criterion's chosen path on the same evaluator, plus the DMP's rollout;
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

from lfd_sim.bench.results import write_atomic
from lfd_sim.errors import ResultsFileError

if TYPE_CHECKING:  # reading figure data (the report) imports neither the simulator nor fits
    from lfd_sim.sim.case import CaseSpec

#: Subdirectory of a results directory holding one ``CASE.npz`` per case.
FIGURE_DATA_DIR = "figure_data"
#: Bumped when the stored fields change; an older file is recomputed, never misread.
FIGURE_DATA_VERSION = 1


@dataclass(frozen=True)
class FigureData:
    """One case's figure inputs.

    Attributes:
        case_id: The case.
        case_hash: The case file's content hash (a changed case is recomputed).
        demos_m: The traced cell's demonstrations, (n, T, 3), in [m].
        paths_m: Reproduced path per criterion (and ``"dmp"``), each (T', 3), in [m].
        labels: Legend per path (criterion and K, or the DMP's weight count).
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
    demos_m: np.ndarray
    paths_m: dict[str, np.ndarray]
    labels: dict[str, str]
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
)


def save_figure_data(data: FigureData, results_dir: Path) -> Path:
    """Write ``FIGURE_DATA_DIR/CASE.npz`` atomically; return its path."""
    path = figure_data_path(results_dir, data.case_id)
    path.parent.mkdir(parents=True, exist_ok=True)
    names = list(data.paths_m)
    meta = {
        "version": FIGURE_DATA_VERSION,
        "case_id": data.case_id,
        "case_hash": data.case_hash,
        "paths": names,
        "labels": [data.labels[n] for n in names],
    }
    arrays = {name: getattr(data, name) for name in _ARRAYS}
    arrays |= {f"path_{i}": data.paths_m[n] for i, n in enumerate(names)}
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
            paths = {n: np.array(npz[f"path_{i}"]) for i, n in enumerate(meta["paths"])}
            return FigureData(
                case_id=str(meta["case_id"]),
                case_hash=str(meta["case_hash"]),
                paths_m=paths,
                labels=dict(zip(meta["paths"], meta["labels"], strict=True)),
                **arrays,
            )
    except ResultsFileError:
        raise
    except (OSError, ValueError, KeyError, TypeError, EOFError, zipfile.BadZipFile) as exc:
        raise ResultsFileError(f"{path}: not readable figure data ({exc}); {fix}") from None


def figure_data_is_current(path: Path, case: CaseSpec) -> bool:
    """Whether a readable file of this version and of this very case file is on disk
    (then it is not recomputed)."""
    if not path.exists():
        return False
    try:
        return load_figure_data(path).case_hash == case.content_hash
    except ResultsFileError:
        return False
