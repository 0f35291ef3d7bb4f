"""Each case's figure data, computed once after a sweep (the report only reads it).

For seed 0 of a case: the traced cell (method ``ibe``: the recorded demonstrations and
every criterion's chosen path on the same evaluator) plus the DMP's rollout, and the
seed-0 exhaustive IBE table (BIC over the grid, IBE's choice per sf multiple). The file
format is :mod:`lfd_sim.report.figure_data`; with the sweep's cache nothing is refitted.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import numpy as np

from lfd_sim.baselines import fit_dmp
from lfd_sim.bench.cache import Cache
from lfd_sim.bench.methods import METHODS
from lfd_sim.bench.runner import trace_cell
from lfd_sim.errors import InvalidInputError
from lfd_sim.report.figure_data import (
    FigureData,
    figure_data_is_current,
    figure_data_path,
    save_figure_data,
)
from lfd_sim.sim.case import CaseSpec
from lfd_sim.studies.sf import SF_MULTIPLES, sf_choices
from lfd_sim.studies.tables import ibe_table


def compute_figure_data(case: CaseSpec, n_jobs: int = 1, cache: Cache | None = None) -> FigureData:
    """Trace seed 0 with ``ibe``, fit the DMP, and take the seed-0 exhaustive table.

    With the sweep's cache the traced learning and the table reuse its fits.

    Raises:
        InvalidInputError: seed 0 failed before learning (no demonstrations or choices).
    """
    _, trace = trace_cell(case, 0, METHODS["ibe"], cache=cache)
    if trace.demos is None or not trace.choices:
        raise InvalidInputError(f"case {case.id}: seed 0 did not get as far as learning")
    paths = {c: ev.path_mm / 1000.0 for c, ev in trace.choices.items()}
    labels = {c: f"{c} (K={ev.n_components})" for c, ev in trace.choices.items()}
    policy = fit_dmp(trace.demos.demos)
    paths["dmp"] = policy.rollout()
    labels["dmp"] = f"dmp ({policy.n_weights_per_dim} weights/axis)"
    evaluator, table = ibe_table(case, 0, n_jobs, cache)
    space = evaluator.space
    choices = sf_choices(evaluator, table, SF_MULTIPLES)
    return FigureData(
        case_id=case.id,
        case_hash=case.content_hash,
        demos_m=np.asarray(trace.demos.demos.positions, dtype=np.float64),
        paths_m=paths,
        labels=labels,
        mu_noise_mm=np.array(space.mu_noise),
        sigma_noise_mm=np.array(space.sigma_noise),
        n_components=np.array(space.n_components),
        bic=np.array([e.bic for e in table]).reshape(space.shape),
        sf_multiples=np.array(SF_MULTIPLES),
        sf_k=np.array([c["k"] for c in choices["ibe"]]),
        sf_eudis_mm=np.array([c["eudis_mm"] for c in choices["ibe"]]),
    )


def write_figure_data(
    cases: list[CaseSpec] | tuple[CaseSpec, ...],
    results_dir: Path,
    n_jobs: int = 1,
    cache: Cache | None = None,
    progress: Callable[[str], None] | None = None,
) -> tuple[list[Path], list[str]]:
    """Compute and store each case's figure data, skipping cases whose file is current.

    ``progress`` is told of each case before its work (a trace and an exhaustive table,
    ~10 s each from scratch on 2 cores).

    Returns:
        (the files on disk; one line per case left without figure data, because its
        seed 0 failed before learning: the sweep's results stand, only its figures lack).
    """
    written, problems = [], []
    for k, case in enumerate(cases, 1):
        path = figure_data_path(results_dir, case.id)
        if not figure_data_is_current(path, case):
            if progress is not None:
                progress(f"figure data {k}/{len(cases)}: {case.id}")
            try:
                data = compute_figure_data(case, n_jobs, cache)
            except InvalidInputError as exc:
                problems.append(f"no figure data for {case.id}: {exc}")
                continue
            save_figure_data(data, results_dir)
        written.append(path)
    return written, problems
