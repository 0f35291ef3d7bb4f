"""A results directory as the reports read it: one loader for every report file.

``episodes.jsonl`` (the sweep), ``optimisers.json`` (optimiser study), ``sf.json`` (sf
study), and when present ``units.json`` (unit study), ``difficulty.json`` (difficulty
study), ``min-jerk/`` (the comparison sweep) and ``run.json`` (the command and its wall
time per stage).
"""

from __future__ import annotations

import json
import math
from collections import defaultdict
from pathlib import Path
from typing import Any

import numpy as np

from lfd_sim.errors import InvalidInputError, ResultsFileError
from lfd_sim.report.figure_data import figure_data_path, load_figure_data
from lfd_sim.report.leaderboard import leaderboard
from lfd_sim.results.episodes import EpisodeResult
from lfd_sim.results.gate import read_results
from lfd_sim.results.paired import is_reference

GMR_METHODS = ("bic", "eudis", "lnk-bic", "ibe", "ibe-z", "ibe-z-nonoise", "ibe-constrained")
REPORT_FILES = ("episodes.jsonl", "optimisers.json", "sf.json")
#: The comparison sweep (the same cells timed by the arc-length profile), a subdirectory.
MIN_JERK_DIR = "min-jerk"
#: The unit study's file.
UNITS_FILE = "units.json"
#: The difficulty study's sweep (a subdirectory) and its table.
DIFFICULTY_DIR = "difficulty"
DIFFICULTY_FILE = "difficulty.json"
#: The compute study's file (each method's learning time alone).
COMPUTE_FILE = "compute.json"
#: The anytime optimiser curves' file.
ANYTIME_FILE = "anytime.json"
#: The realism study's file (the demonstrator's recording statistics against real ones).
REALISM_FILE = "realism.json"
#: The K trade-off study's sweep (a subdirectory) and its table.
K_TRADEOFF_DIR = "k_tradeoff"
K_TRADEOFF_FILE = "k_tradeoff.json"
#: The generalisation suite's sweep (every generated layout), and the generation records
#: of the families its layouts came from (``lfd-sim cases generate``'s, without fates).
GENERALISATION_DIR = "generalisation"
FAMILIES_FILE = "families.json"


def read_min_jerk(results_dir: Path) -> list[EpisodeResult]:
    """The comparison sweep's results, or [] if the directory has none."""
    path = Path(results_dir) / MIN_JERK_DIR
    if not (path / "episodes.jsonl").exists():
        return []
    return read_results(path)[0]


def read_units(results_dir: Path) -> dict[str, Any] | None:
    """The unit study, or None if the directory has none."""
    path = Path(results_dir) / UNITS_FILE
    return json.loads(path.read_text()) if path.exists() else None


def read_generalisation(
    results_dir: Path,
) -> tuple[list[EpisodeResult], dict[str, Any]] | None:
    """The generalisation suite's results and its families' generation records, or None
    when that stage has not run."""
    path = Path(results_dir) / GENERALISATION_DIR
    if not (path / "episodes.jsonl").exists() or not (path / FAMILIES_FILE).exists():
        return None
    results, _ = read_results(path)
    return results, json.loads((path / FAMILIES_FILE).read_text())


def read_difficulty_episodes(results_dir: Path) -> list[EpisodeResult]:
    """The difficulty study's cells (every level of every axis), or [] without them."""
    path = Path(results_dir) / DIFFICULTY_DIR
    if not (path / "episodes.jsonl").exists():
        return []
    return read_results(path)[0]


def read_difficulty(results_dir: Path) -> dict[str, Any] | None:
    """The difficulty study's table, or None if the directory has none."""
    path = Path(results_dir) / DIFFICULTY_FILE
    return json.loads(path.read_text()) if path.exists() else None


def read_k_tradeoff(results_dir: Path) -> dict[str, Any] | None:
    """The K trade-off study's table, or None if the directory has none."""
    path = Path(results_dir) / K_TRADEOFF_FILE
    return json.loads(path.read_text()) if path.exists() else None


def read_anytime(results_dir: Path) -> dict[str, Any] | None:
    """The anytime optimiser curves, or None if the directory has none."""
    path = Path(results_dir) / ANYTIME_FILE
    return json.loads(path.read_text()) if path.exists() else None


def read_realism(results_dir: Path) -> dict[str, Any] | None:
    """The realism study, or None if the directory has none."""
    path = Path(results_dir) / REALISM_FILE
    return json.loads(path.read_text()) if path.exists() else None


class Results:
    """A results directory, grouped for the report.

    Raises:
        InvalidInputError: a missing file among :data:`REPORT_FILES`.
    """

    def __init__(self, results_dir: Path) -> None:
        results_dir = Path(results_dir)
        for name in REPORT_FILES:
            if not (results_dir / name).exists():
                raise InvalidInputError(
                    f"{results_dir / name} is missing; the report needs {', '.join(REPORT_FILES)} "
                    "(run `lfd-sim reproduce --out DIR` to produce them)"
                )
        self.dir = results_dir
        self.episodes, _ = read_results(results_dir)
        self.optimisers = json.loads((results_dir / "optimisers.json").read_text())
        self.sf = json.loads((results_dir / "sf.json").read_text())
        self.units = read_units(results_dir)
        self.difficulty = read_difficulty(results_dir)
        self.difficulty_episodes = read_difficulty_episodes(results_dir)
        self.k_tradeoff = read_k_tradeoff(results_dir)
        self.anytime = read_anytime(results_dir)
        self.realism = read_realism(results_dir)
        compute_file = results_dir / COMPUTE_FILE
        self.compute = json.loads(compute_file.read_text()) if compute_file.exists() else None
        self.min_jerk = read_min_jerk(results_dir)
        self.generalisation = read_generalisation(results_dir)
        # The shipped suite's, the generalisation suite's and the dataset protocols'
        # ranked tables.
        loaded = {results_dir: self.episodes}
        if self.generalisation is not None:
            loaded[results_dir / GENERALISATION_DIR] = self.generalisation[0]
        self.leaderboard = leaderboard(list(loaded), loaded)
        run_file = results_dir / "run.json"
        self.run = json.loads(run_file.read_text()) if run_file.exists() else {}
        cells: dict[str, dict[str, list[EpisodeResult]]] = defaultdict(lambda: defaultdict(list))
        for r in sorted(self.episodes, key=lambda r: (r.case, r.method, r.seed)):
            cells[r.case][r.method].append(r)
        self.cells = cells
        self.cases = sorted(cells)
        methods = {m for rows in cells.values() for m in rows}
        order = [
            *GMR_METHODS,
            "ibe-paper",
            "aic",
            "dp-gmm",
            "cv-ll",
            "dmp",
            "promp",
            "gmr-bic",
            "mean-demo",
            "nearest-demo",
            "straight",
        ]
        self.methods = [m for m in order if m in methods] + sorted(methods - set(order))
        self.k_max = _k_bounds(results_dir, self.cases)
        # The trivial baselines, found once (every table's label reads them).
        self.references = {
            m for m in self.methods if is_reference(r for c in self.cases for r in self.get(c, m))
        }

    def label(self, method: str) -> str:
        """The method's name in a table: ``(reference)`` after a trivial baseline's."""
        return f"{method} (reference)" if method in self.references else method

    def get(self, case: str, method: str) -> list[EpisodeResult]:
        """The cell results of a case and method, by seed (empty if absent)."""
        return self.cells.get(case, {}).get(method, [])

    def values(
        self,
        case: str,
        method: str,
        key: str,
        source: str = "metrics",
        success_only: bool = False,
    ) -> np.ndarray:
        """A numeric field over seeds (missing and non-finite values dropped)."""
        out = []
        for r in self.get(case, method):
            if success_only and not r.success:
                continue
            v = getattr(r, source).get(key)
            if isinstance(v, int | float) and not isinstance(v, bool) and math.isfinite(v):
                out.append(float(v))
        return np.asarray(out)


def _k_bounds(results_dir: Path, cases: list[str]) -> dict[str, int]:
    """Each case's upper bound of K, from its figure data's index grid (cases without
    readable figure data are left out)."""
    out = {}
    for case in cases:
        path = figure_data_path(results_dir, case)
        if path.exists():
            try:
                out[case] = int(load_figure_data(path).n_components.max())
            except ResultsFileError:
                continue
    return out
