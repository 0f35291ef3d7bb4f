"""A persistent cache of demonstrations and index evaluations, so that no table or trace
is computed twice: not by the sweep, the studies and the figures of one reproduction,
nor by a rerun.

Keys are everything a value depends on: the case's demonstration hash (the case without
its test condition, :func:`~lfd_sim.task.case.demonstration_hash`, so a case's ``offset``
and ``takt`` levels share its entries), the seed, for fits the
evaluator's whole configuration (index grid, noise strategy, EM settings, seed) and the
demonstrations themselves, and always the versions of lfd-sim and of the numerical
libraries. Entries are NPZ files (no pickle) that carry their own key; an entry whose
key differs (stale) or that does not read back (corrupt) is ignored and rewritten, never
trusted. Writes go through a temporary file and a rename.

Default location: ``<results dir>/.cache`` for ``bench``, ``optimisers`` and
``reproduce``; ``--cache DIR`` sets another, ``--no-cache`` turns it off. A cached value
equals the computed one bit for bit (float64 round trip), so results never depend on it.
"""

from __future__ import annotations

import hashlib
import json
import os
import zipfile
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from lfd_sim.learning import DemonstrationSet, IndexEvaluation, IndexEvaluator
from lfd_sim.learning.mixture.gmm import FIT_VERSION
from lfd_sim.numerics import fingerprint, numeric_part
from lfd_sim.sim import CaseSpec, Demonstrations
from lfd_sim.task.spec import demonstration_hash
from lfd_sim.versions import versions

FORMAT = 1


def digest(parts: Any) -> str:
    """SHA-256 of ``parts`` as canonical JSON (sorted keys; other objects by ``str``): the
    cache's keys, and the studies' staleness keys."""
    text = json.dumps(parts, sort_keys=True, separators=(",", ":"), default=str)
    return hashlib.sha256(text.encode()).hexdigest()


def _demos_fingerprint(demos: DemonstrationSet | np.ndarray) -> str:
    positions = demos.positions if isinstance(demos, DemonstrationSet) else demos
    return hashlib.sha256(np.ascontiguousarray(positions).tobytes()).hexdigest()


def evaluator_fingerprint(evaluator: IndexEvaluator) -> dict:
    """What an evaluator's fits depend on (besides the package versions)."""
    space, noise = evaluator.space, evaluator.noise
    return {
        "mu_noise": list(space.mu_noise),
        "sigma_noise": list(space.sigma_noise),
        "n_components": list(space.n_components),
        "noise": [noise.copies, noise.keep_original, list(noise.axes)],
        "fit_version": FIT_VERSION,
        "reg_covar": evaluator.reg_covar,
        "max_iter": evaluator.max_iter,
        "tol": evaluator.tol,
        "seed": [evaluator.root_seed.entropy, list(evaluator.root_seed.spawn_key)],
        "demos": _demos_fingerprint(evaluator.demos),
    }


@dataclass(frozen=True)
class Cache:
    """The cache under ``root`` (picklable: workers open the same directory).

    Args:
        root: Directory of the entries (created on first write).
        versions: Package versions and the numerical platform (its fingerprint's numeric
            part, :mod:`lfd_sim.numerics`) entering every key: a fit made on another
            platform differs in its last bits, so it is never mixed into a sweep.
    """

    root: Path
    versions: tuple[tuple[str, str], ...]

    @classmethod
    def at(cls, root: str | Path) -> Cache:
        platform = json.dumps(numeric_part(fingerprint()), sort_keys=True)
        return cls(Path(root), (*sorted(versions().items()), ("numerics", platform)))

    def _path(self, kind: str, key: str) -> Path:
        return self.root / kind / f"{key}.npz"

    def _key(self, kind: str, parts: dict) -> str:
        return digest({"kind": kind, "format": FORMAT, "versions": self.versions, **parts})

    def _read(self, kind: str, key: str) -> dict[str, np.ndarray] | None:
        path = self._path(kind, key)
        try:
            with np.load(path, allow_pickle=False) as data:
                arrays = {name: data[name] for name in data.files}
        except (OSError, ValueError, zipfile.BadZipFile, EOFError, KeyError):
            return None  # missing or corrupt: recompute, and the write replaces it
        if str(arrays.pop("key", "")) != key:
            return None  # stale (or a hash collision): never trusted
        return arrays

    def _write(self, kind: str, key: str, arrays: dict[str, np.ndarray]) -> None:
        path = self._path(kind, key)
        try:
            path.parent.mkdir(parents=True, exist_ok=True)
            tmp = path.with_name(f"{path.stem}.{os.getpid()}.tmp.npz")
            # numpy's stubs read **kwds as its allow_pickle flag; these are arrays by name.
            np.savez(tmp, key=np.array(key), **arrays)  # type: ignore[arg-type]
            os.replace(tmp, path)
        except OSError:
            pass  # a cache that cannot be written only costs recomputation

    # -- demonstrations --------------------------------------------------------------

    def _demos_key(self, case: CaseSpec, seed: int, purpose: str) -> str:
        parts = {"demonstrations": demonstration_hash(case), "seed": int(seed), "purpose": purpose}
        return self._key("demos", parts)

    def load_demos(
        self, case: CaseSpec, seed: int, purpose: str = "demos"
    ) -> Demonstrations | None:
        """The recorded demonstrations of (case, seed), if cached and valid; ``purpose``
        ``"heldout"`` names the held-out ones (their own seed stream)."""
        key = self._demos_key(case, seed, purpose)
        arrays = self._read("demos", key)
        if arrays is None:
            return None
        try:
            meta = json.loads(str(arrays.pop("metadata")))
            return Demonstrations.from_arrays(arrays, meta)
        except (KeyError, ValueError, TypeError):
            return None

    def save_demos(
        self, case: CaseSpec, seed: int, recorded: Demonstrations, purpose: str = "demos"
    ) -> None:
        metadata = np.array(json.dumps(recorded.metadata))
        self._write(
            "demos",
            self._demos_key(case, seed, purpose),
            {**recorded.to_arrays(), "metadata": metadata},
        )

    # -- index evaluations -----------------------------------------------------------

    def _fits_key(self, case: CaseSpec, evaluator: IndexEvaluator) -> str:
        return self._key(
            "fits", {"demonstrations": demonstration_hash(case), **evaluator_fingerprint(evaluator)}
        )

    def load_fits(self, case: CaseSpec, evaluator: IndexEvaluator) -> int:
        """Give ``evaluator`` every cached fit of its configuration; return how many."""
        arrays = self._read("fits", self._fits_key(case, evaluator))
        if arrays is None:
            return 0
        try:
            fits = _unpack(arrays, evaluator)
        except (KeyError, ValueError, IndexError):
            return 0
        evaluator.preload(fits)
        return len(fits)

    def save_fits(self, case: CaseSpec, evaluator: IndexEvaluator, known: int = -1) -> None:
        """Store the evaluator's fits (skipped when it made none beyond ``known``)."""
        fits = evaluator.fits()
        if fits and len(fits) != known:
            self._write("fits", self._fits_key(case, evaluator), _pack(fits))


def _pack(fits: list[IndexEvaluation]) -> dict[str, np.ndarray]:
    k_max = max(f.n_components for f in fits)
    d = fits[0].gmm_means.shape[1] if fits[0].gmm_means is not None else 4
    n = len(fits)
    weights = np.full((n, k_max), np.nan)
    means = np.full((n, k_max, d), np.nan)
    covs = np.full((n, k_max, d, d), np.nan)
    for i, f in enumerate(fits):
        k = f.n_components
        weights[i, :k], means[i, :k], covs[i, :k] = f.gmm_weights, f.gmm_means, f.gmm_covariances
    return {
        "index": np.array([f.index for f in fits], dtype=np.int64),
        "scalars": np.array(
            [[f.mu_noise, f.sigma_noise, f.bic, f.eudis, f.log_likelihood] for f in fits]
        ),
        "k": np.array([f.n_components for f in fits], dtype=np.int64),
        "converged": np.array([f.converged for f in fits], dtype=bool),
        "paths": np.stack([f.path_mm for f in fits]),
        "weights": weights,
        "means": means,
        "covariances": covs,
    }


def _unpack(arrays: dict[str, np.ndarray], evaluator: IndexEvaluator) -> list[IndexEvaluation]:
    space = evaluator.space
    out = []
    for i, index in enumerate(arrays["index"]):
        idx = (int(index[0]), int(index[1]), int(index[2]))
        _, _, k = space.params(idx)  # raises for an index outside the grid
        if int(arrays["k"][i]) != k:
            raise ValueError("cached K does not match the grid")
        s = arrays["scalars"][i]
        out.append(
            IndexEvaluation(
                index=idx,
                mu_noise=float(s[0]),
                sigma_noise=float(s[1]),
                n_components=k,
                bic=float(s[2]),
                eudis=float(s[3]),
                log_likelihood=float(s[4]),
                converged=bool(arrays["converged"][i]),
                path_mm=np.array(arrays["paths"][i]),
                gmm_weights=np.array(arrays["weights"][i, :k]),
                gmm_means=np.array(arrays["means"][i, :k]),
                gmm_covariances=np.array(arrays["covariances"][i, :k]),
            )
        )
    return out
