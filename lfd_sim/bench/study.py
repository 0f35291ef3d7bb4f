"""Studies over the exhaustive index table: the optimisers (Table 3) and sf (Fig. 20-21).

Optimiser study, per case: demonstrations of seed 0, the exhaustive IBE table as ground
truth, then R runs of each optimiser in lazy mode (sf from a 15-index sample, charged)
within the 15 % budget. A run succeeds when its value is the table's minimum under the
same sf (ties within 1e-9 relative). The exhaustive optimiser is the reference: it
always succeeds and evaluates the whole table.

sf study, per case and seed: the exhaustive IBE table, and the index IBE chooses when sf
is a multiple m of std(BIC)/std(Eudis) over that table (m = 1 is the paper's advice);
BIC's and Eudis's own minima of the same table come along for comparison.

Unit study, per case and seed: the same exhaustive table refitted with positions and
noise grid in mm, cm and m, and the index each built-in criterion picks in each unit;
with equivariant fits only the unit-dependent criteria (literal IBE, ln K * BIC) move.
"""

from __future__ import annotations

import json
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from lfd_sim.bench.cache import Cache
from lfd_sim.bench.methods import METHODS
from lfd_sim.bench.results import write_atomic
from lfd_sim.bench.runner import SF_SAMPLE, budget, make_evaluator, record_demos
from lfd_sim.bench.seeds import cell_seeds
from lfd_sim.learning import (
    BUILTIN_CRITERIA,
    OPTIMISERS,
    DemonstrationSet,
    IndexEvaluator,
    SearchSpace,
    TableStats,
    criterion_value,
    get_criterion,
    make_objective,
    make_optimiser,
    scaling_factor,
    single_threaded,
)
from lfd_sim.sim.case import CaseSpec

#: sf / (std(BIC) / std(Eudis)) values of the sf study and figure.
SF_MULTIPLES: tuple[float, ...] = tuple(float(m) for m in np.geomspace(0.1, 10.0, 21))


def ibe_table(
    case: CaseSpec, seed: int, n_jobs: int = 1, cache: Cache | None = None
) -> tuple[IndexEvaluator, list]:
    """The IBE method's evaluator on a seed's demos and its exhaustive table (flat order),
    read from ``cache`` where it holds them (the sweep and the other studies fill it)."""
    seeds = cell_seeds(case.id, seed)
    with single_threaded():
        demos = record_demos(case, seed, cache)
    evaluator = make_evaluator(case, METHODS["ibe"], demos.demos, seeds)
    known = cache.load_fits(case, evaluator) if cache is not None else -1
    table = evaluator.evaluate_all(n_jobs=n_jobs)
    if cache is not None:
        cache.save_fits(case, evaluator, known)
    return evaluator, table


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
) -> dict[str, Any]:
    """The sf study for seeds 0..seeds-1 of every case; writes ``sf.json``.

    Only the IBE method's space is searched (noise grid); the BIC method of the sweep
    searches without noise, so the ``bic`` choice here is BIC over the noise grid.
    """
    study = _per_table(
        cases, seeds, n_jobs, cache, lambda ev, table: sf_choices(ev, table, multiples)
    )
    return _write_study(out_dir / "sf.json", {"multiples": list(multiples), **study})


def _per_table(
    cases: Sequence[CaseSpec],
    seeds: int,
    n_jobs: int,
    cache: Cache | None,
    choose: Callable[[IndexEvaluator, list], dict[str, Any]],
) -> dict[str, Any]:
    """``{"cases": {case: {seed: choose(evaluator, table)}}}`` over seed-s IBE tables."""
    out: dict[str, Any] = {}
    for case in cases:
        out[case.id] = {}
        for seed in range(seeds):
            evaluator, table = ibe_table(case, seed, n_jobs, cache)
            out[case.id][str(seed)] = choose(evaluator, table)
    return {"cases": out}


def _write_study(path: Path, study: dict[str, Any]) -> dict[str, Any]:
    path.parent.mkdir(parents=True, exist_ok=True)
    write_atomic(path, json.dumps(study, indent=2))
    return study


def study_case(
    case: CaseSpec,
    runs: int,
    n_jobs: int = 1,
    optimisers: tuple[str, ...] = OPTIMISERS,
    cache: Cache | None = None,
) -> dict[str, Any]:
    """Success rates of each optimiser on one case's IBE landscape."""
    evaluator, table = ibe_table(case, 0, n_jobs, cache)
    space = evaluator.space
    limit = budget(space.size)
    out: dict[str, Any] = {}
    for name in optimisers:
        hits, evaluations = 0, []
        n_runs = 1 if name == "exhaustive" else runs
        for r in range(n_runs):
            objective = make_objective(
                evaluator,
                "ibe",
                mode="lazy",
                rng=10_000 + r,
                sf_sample=SF_SAMPLE,
                max_evaluations=None if name == "exhaustive" else limit,
            )
            truth = min(objective.value_of(e) for e in table)
            result = make_optimiser(name).minimise(objective, rng=r)
            hits += result.best_value <= truth + 1e-9 * abs(truth)
            evaluations.append(result.n_evaluations)
        out[name] = {
            "version": make_optimiser(name).version,
            "runs": n_runs,
            "hits": hits,
            "success_rate": hits / n_runs,
            "mean_evaluations": float(np.mean(evaluations)),
            "table_size": space.size,
            "budget": space.size if name == "exhaustive" else limit,
        }
    return out


def study_markdown(study: dict[str, Any]) -> str:
    """The study as a markdown table."""
    lines = [
        "# Optimiser study (paper Table 3)",
        "",
        "| case | optimiser | runs | hits | success rate | mean evaluations | table size |",
        "|---|---|---|---|---|---|---|",
    ]
    for case, rows in study["cases"].items():
        for name, r in rows.items():
            lines.append(
                f"| {case} | {name} | {r['runs']} | {r['hits']} | "
                f"{r['success_rate']:.2f} | {r['mean_evaluations']:.1f} | "
                f"{r['table_size']} |"
            )
    return "\n".join(lines) + "\n"


def run_study(
    cases: list[CaseSpec],
    runs: int,
    out_dir: Path,
    n_jobs: int = 1,
    cache: Cache | None = None,
) -> dict:
    """Run the study for every case; write ``optimisers.json`` and ``optimisers.md``."""
    study = {"cases": {case.id: study_case(case, runs, n_jobs, cache=cache) for case in cases}}
    out_dir.mkdir(parents=True, exist_ok=True)
    write_atomic(out_dir / "optimisers.json", json.dumps(study, indent=2))
    write_atomic(out_dir / "optimisers.md", study_markdown(study))
    return study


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
) -> dict[str, Any]:
    """The unit study for seeds 0..seeds-1 of every case; writes ``units.json``."""
    study = _per_table(
        cases, seeds, n_jobs, cache, lambda ev, table: unit_choices(ev, table, n_jobs)
    )
    return _write_study(out_dir / "units.json", {"units": list(UNITS), **study})
