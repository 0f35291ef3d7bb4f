"""Unit study, per case and seed: the same exhaustive table refitted with positions and
noise grid in mm, cm and m, and the index each built-in criterion picks in each unit;
with equivariant fits only the unit-dependent criteria (literal IBE, ln K * BIC) move.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from lfd_sim.bench.cache import Cache
from lfd_sim.learning import (
    BUILTIN_CRITERIA,
    DemonstrationSet,
    IndexEvaluator,
    SearchSpace,
    TableStats,
    get_criterion,
)
from lfd_sim.studies.tables import per_table, write_study
from lfd_sim.task.spec import CaseSpec

#: Units of the unit study: millimetres per unit (positions and the noise grid scale by
#: the inverse: 1 mm is 0.1 cm and 0.001 m).
UNITS: dict[str, float] = {"mm": 1.0, "cm": 10.0, "m": 1000.0}


def unit_choices(evaluator: IndexEvaluator, table: list, n_jobs: int = 1) -> dict[str, Any]:
    """Each built-in criterion's exhaustive choice with lengths in mm, cm and m.

    The mm table is given; the others are refitted from the same demos, seeds and noise
    draws scaled to the unit (not derived from the mm table), so the row also measures
    equivariance: ``bic_shift_error`` is the largest relative deviation of the BIC shift
    from its closed form 2 m 3 ln s over the table.

    Returns:
        ``{"units": {unit: {criterion: {"index", "k"}}}, "bic_shift_error": float}``.
    """
    space = evaluator.space
    demos = evaluator.demos
    assert isinstance(demos, DemonstrationSet), "the studies run on recorded demonstrations"
    m = evaluator.noise.n_fitted_demos(demos.n_demos) * demos.n_points
    out: dict[str, Any] = {"units": {}, "bic_shift_error": 0.0}
    for unit, mm_per_unit in UNITS.items():
        s = 1.0 / mm_per_unit
        if mm_per_unit == 1.0:
            rows = table
        else:
            scaled = IndexEvaluator(
                demos.positions_mm * s,
                SearchSpace(
                    tuple(v * s for v in space.mu_noise),
                    tuple(v * s for v in space.sigma_noise),
                    space.n_components,
                ),
                seed=evaluator.root_seed,
                noise=evaluator.noise,
                reg_covar=evaluator.reg_covar,
                max_iter=evaluator.max_iter,
                tol=evaluator.tol,
            )
            rows = scaled.evaluate_all(n_jobs=n_jobs)
            shift = 2 * m * 3 * np.log(s)
            err = max(
                abs((b.bic - a.bic) - shift) / abs(shift) for a, b in zip(table, rows, strict=True)
            )
            out["bic_shift_error"] = max(out["bic_shift_error"], float(err))
        stats = TableStats.of(rows)
        picks = {}
        for name in BUILTIN_CRITERIA:
            criterion = get_criterion(name)
            values = [criterion(e, stats) for e in rows]
            flat = int(np.argmin(values))
            picks[name] = {"index": list(space.unflat(flat)), "k": int(rows[flat].n_components)}
        out["units"][unit] = picks
    return out


def unit_study(
    cases: list[CaseSpec],
    seeds: int,
    out_dir: Path,
    n_jobs: int = 1,
    cache: Cache | None = None,
    note: Callable[[str], None] | None = None,
) -> dict[str, Any]:
    """The unit study for seeds 0..seeds-1 of every case; writes ``units.json``."""
    study = per_table(
        cases, seeds, n_jobs, cache, lambda ev, table: unit_choices(ev, table, n_jobs), note
    )
    return write_study(out_dir / "units.json", {"units": list(UNITS), **study})
