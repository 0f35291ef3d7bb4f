"""sf study (paper Fig. 20-21), per case and seed: the exhaustive IBE table, and the index
IBE chooses when sf is a multiple m of std(BIC)/std(Eudis) over that table (m = 1 is the
paper's advice); BIC's and Eudis's own minima of the same table come along for comparison.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from lfd_sim.bench.cache import Cache
from lfd_sim.learning import (
    IndexEvaluator,
    TableStats,
    criterion_value,
    get_criterion,
    scaling_factor,
)
from lfd_sim.studies.tables import per_table, write_study
from lfd_sim.task.spec import CaseSpec

#: sf / (std(BIC) / std(Eudis)) values of the sf study and figure.
SF_MULTIPLES: tuple[float, ...] = tuple(float(m) for m in np.geomspace(0.1, 10.0, 21))


def sf_choices(
    evaluator: IndexEvaluator, table: list, multiples: tuple[float, ...] = SF_MULTIPLES
) -> dict[str, Any]:
    """What each criterion picks from one exhaustive table, IBE at each sf multiple.

    Returns:
        ``sf0`` (std(BIC)/std(Eudis) over the table), ``ibe`` (one ``{"index", "k",
        "eudis_mm"}`` per multiple), and ``bic``, ``eudis``, ``lnk-bic`` (one each).
    """
    sf0 = scaling_factor(np.array([e.bic for e in table]), np.array([e.eudis for e in table]))

    def pick(criterion: str, sf: float | None = None) -> dict[str, Any]:
        values = [criterion_value(criterion, e.n_components, e.bic, e.eudis, sf) for e in table]
        flat = int(np.argmin(values))
        return {
            "index": list(evaluator.space.unflat(flat)),
            "k": int(table[flat].n_components),
            "eudis_mm": float(table[flat].eudis),
        }

    stats = TableStats.of(table)
    z_values = [get_criterion("ibe-z")(e, stats) for e in table]
    z_flat = int(np.argmin(z_values))
    return {
        "sf0": sf0,
        "ibe": [pick("ibe", sf0 * m) for m in multiples],
        "bic": pick("bic"),
        "eudis": pick("eudis"),
        "lnk-bic": pick("lnk-bic"),
        "ibe-z": {
            "index": list(evaluator.space.unflat(z_flat)),
            "k": int(table[z_flat].n_components),
            "eudis_mm": float(table[z_flat].eudis),
        },
    }


def sf_study(
    cases: list[CaseSpec],
    seeds: int,
    out_dir: Path,
    n_jobs: int = 1,
    multiples: tuple[float, ...] = SF_MULTIPLES,
    cache: Cache | None = None,
    note: Callable[[str], None] | None = None,
) -> dict[str, Any]:
    """The sf study for seeds 0..seeds-1 of every case; writes ``sf.json``.

    Only the IBE method's space is searched (noise grid); the BIC method of the sweep
    searches without noise, so the ``bic`` choice here is BIC over the noise grid.
    """
    study = per_table(
        cases, seeds, n_jobs, cache, lambda ev, table: sf_choices(ev, table, multiples), note
    )
    return write_study(out_dir / "sf.json", {"multiples": list(multiples), **study})
