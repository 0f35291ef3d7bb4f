"""The paper reproduction as a pipeline of named, resumable stages.

Stages, in order: the full sweep (every shipped case and method, ``seeds`` seeds), the
min-jerk comparison sweep, the realism study (the demonstrations' recording statistics
against the real ones, :mod:`lfd_sim.studies.realism`), the optimiser study, the anytime
optimiser curves
(:mod:`lfd_sim.studies.anytime`), the sf study, the unit study, the difficulty study
(:mod:`lfd_sim.studies.difficulty`), the K trade-off study
(:mod:`lfd_sim.studies.k_tradeoff`), the generalisation suite (every
method on the generated layouts of :mod:`lfd_sim.task.families`), the LASA protocol
(:mod:`lfd_sim.studies.evaluate`, with the reach study :mod:`lfd_sim.studies.k_reach`)
and each case's figure data
(:mod:`lfd_sim.studies.figure_data`, skipped when current); a caller adds its own
stages after them (the CLI adds the figures, which live in :mod:`lfd_sim.viz`). Every
stage resumes: the sweeps per cell, the studies as a whole (a study file on disk is not
redone while its key, :mod:`lfd_sim.studies.staleness`, says this code made it at the
requested size). ``run.json`` in the output directory records each
stage's wall time, summed over resumed invocations, so it stays the cost of the whole
run. One cache serves every stage, so the studies reuse the fits and demonstrations of
the sweep.
"""

from __future__ import annotations

import json
import os
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from lfd_sim.bench.cache import Cache
from lfd_sim.bench.methods import METHODS, suite_methods
from lfd_sim.bench.sweep import SweepSpec, run_sweep
from lfd_sim.errors import InvalidInputError
from lfd_sim.learning import make_optimiser
from lfd_sim.report.data import (
    ANYTIME_FILE,
    COMPUTE_FILE,
    FAMILIES_FILE,
    GENERALISATION_DIR,
    MIN_JERK_DIR,
    REALISM_FILE,
    UNITS_FILE,
)
from lfd_sim.report.evaluation import DATASETS_DIR
from lfd_sim.report.stage_times import stage_has_work_on_file
from lfd_sim.results.episodes import write_atomic
from lfd_sim.studies.anytime import ANYTIME_SEEDS, anytime_study
from lfd_sim.studies.compute import compute_study
from lfd_sim.studies.datasets import LASA, lasa_shapes
from lfd_sim.studies.difficulty import (
    DIFFICULTY_CASES,
    DIFFICULTY_SEEDS,
    ROUTES_LAYOUTS,
    difficulty_study,
)
from lfd_sim.studies.evaluate import NOT_APPLICABLE, evaluate_dataset
from lfd_sim.studies.figure_data import write_figure_data
from lfd_sim.studies.generate import generation_file
from lfd_sim.studies.k_reach import reach_study
from lfd_sim.studies.k_tradeoff import k_tradeoff_study
from lfd_sim.studies.optimisers import run_study
from lfd_sim.studies.realism import realism_study
from lfd_sim.studies.sf import sf_study
from lfd_sim.studies.staleness import is_fresh, stamp, study_key
from lfd_sim.studies.units import unit_study
from lfd_sim.task.axes import load_case
from lfd_sim.task.families import FAMILIES, generated_layouts, layout_seed
from lfd_sim.task.spec import CaseSpec

#: Methods the comparison sweep runs under the arc-length profile (claim 9 pairs them).
MIN_JERK_METHODS = ("bic", "eudis", "ibe", "ibe-z", "dmp")

#: A stage: its name and the work (it writes files; what it returns is not used).
Stage = tuple[str, Callable[[], object]]


@dataclass(frozen=True)
class ReproductionPlan:
    """What a reproduction runs.

    Attributes:
        out: Results directory (resumed if it exists).
        cases: The cases (the shipped ones for the paper).
        seeds: Seeds per case and method of the full sweep.
        runs: Runs per optimiser of the optimiser study.
        sf_seeds: Seeds per case of the sf study (exhaustive tables).
        unit_seeds: Seeds per case of the unit study (tables refitted in mm, cm, m).
        difficulty_seeds: Seeds per level of the difficulty study (0: not run).
        k_tradeoff_seeds: Seeds per K of the K trade-off study (0: not run).
        anytime_seeds: Landscapes per case of the anytime optimiser curves (0: not run).
        compute: Whether to time each method's learning alone (the compute study).
        generalisation_seeds: Seeds per generated layout of the generalisation suite
            (every method on every layout shipped under ``lfd_sim/cases/generated``;
            0: not run).
        generalisation_layouts: Its layouts (None: every shipped one).
        dataset_repetitions: Repetitions of the LASA protocol (0: not run; skipped with a
            note when the ``datasets`` extra is not installed).
        dataset_shapes: The LASA shapes (None: all 26).
        timing_seeds: Seeds of the min-jerk comparison sweep (at most ``seeds``).
        workers: Worker processes.
        scheduler: Dask scheduler address, ``"local"``, or None for processes.
        cache: The cache shared by every stage, or None.
        command: The command line, recorded in ``run.json``.
    """

    out: Path
    cases: tuple[CaseSpec, ...]
    seeds: int = 50
    runs: int = 100
    sf_seeds: int = 10
    unit_seeds: int = 1
    difficulty_seeds: int = DIFFICULTY_SEEDS
    k_tradeoff_seeds: int = 10
    anytime_seeds: int = ANYTIME_SEEDS
    compute: bool = True
    generalisation_seeds: int = 2
    generalisation_layouts: tuple[Path, ...] | None = None
    dataset_repetitions: int = 10
    dataset_shapes: tuple[str, ...] | None = None
    timing_seeds: int = 10
    workers: int = 1
    scheduler: str | None = None
    cache: Cache | None = None
    command: str = ""


def _optimisers_done(path: Path, key: dict[str, Any]) -> bool:
    """The optimiser study is on file for this code and size, and every row by the
    optimisers' current versions (a study of an older optimiser is redone, not reported
    as today's)."""
    if not is_fresh(path, key):
        return False
    rows = json.loads(path.read_text())["cases"].values()
    return all(
        r.get("version") == make_optimiser(name).version
        for case_rows in rows
        for name, r in case_rows.items()
    )


def _stamped(path: Path, key: dict[str, Any], work: Callable[[], object]) -> Callable[[], None]:
    """``work``, then ``key`` stamped into the study file it wrote."""

    def run() -> None:
        work()
        stamp(path, key)

    return run


def stages(
    plan: ReproductionPlan,
    progress: Callable | None = None,
    note: Callable[[str], None] | None = None,
) -> list[Stage]:
    """The reproduction's own stages still to run, in order (``note`` hears each study
    table and each case's figure data as it starts)."""
    out, cases, cache = plan.out, list(plan.cases), plan.cache

    def sweep(spec: SweepSpec, where: Path) -> Callable[[], None]:
        return lambda: _resume_sweep(plan, spec, where, progress)

    full = SweepSpec(plan.cases, tuple(range(plan.seeds)), suite_methods(full=True))
    comparison = SweepSpec(
        plan.cases,
        tuple(range(min(plan.timing_seeds, plan.seeds))),
        tuple(METHODS[m] for m in MIN_JERK_METHODS),
        timing="min-jerk",
    )
    out_stages: list[Stage] = [
        ("sweep", sweep(full, out)),
        ("min-jerk", sweep(comparison, out / MIN_JERK_DIR)),
    ]
    # A study on file is reused only if its key says this code made it at this size.
    studies: list[tuple[str, Path, int, Callable[[], object], Callable[..., bool]]] = [
        (
            "realism",
            out / REALISM_FILE,
            1,
            lambda: realism_study(cases, out, cache=cache, note=note),
            is_fresh,
        ),
        (
            "optimisers",
            out / "optimisers.json",
            plan.runs,
            lambda: run_study(cases, plan.runs, out, plan.workers, cache, note),
            _optimisers_done,
        ),
        (
            "anytime",
            out / ANYTIME_FILE,
            plan.anytime_seeds,
            lambda: anytime_study(
                cases, out, seeds=plan.anytime_seeds, n_jobs=plan.workers, cache=cache, note=note
            ),
            is_fresh,
        ),
        (
            "compute",
            out / COMPUTE_FILE,
            1,
            lambda: compute_study(cases, suite_methods(full=True), out, note, n_jobs=plan.workers),
            is_fresh,
        ),
        (
            "sf",
            out / "sf.json",
            plan.sf_seeds,
            lambda: sf_study(
                cases, plan.sf_seeds, out, n_jobs=plan.workers, cache=cache, note=note
            ),
            is_fresh,
        ),
        (
            "units",
            out / UNITS_FILE,
            plan.unit_seeds,
            lambda: unit_study(
                cases, plan.unit_seeds, out, n_jobs=plan.workers, cache=cache, note=note
            ),
            is_fresh,
        ),
    ]
    for name, path, size, work, fresh in studies:
        if not size or (name == "compute" and not plan.compute):
            continue
        key = study_key(cases, size)
        if not fresh(path, key):
            out_stages.append((name, _stamped(path, key, work)))
    # The paper's two cases, every method along each axis (a resumable sweep).
    paper = tuple(c for c in plan.cases if c.id in DIFFICULTY_CASES)
    if plan.difficulty_seeds and paper:
        out_stages.append(
            (
                "difficulty",
                lambda: difficulty_study(
                    out,
                    seeds=plan.difficulty_seeds,
                    workers=plan.workers,
                    scheduler=plan.scheduler,
                    cache=cache,
                    progress=progress,
                    cases=paper,
                    routes_layouts=ROUTES_LAYOUTS,
                ),
            )
        )
    if plan.k_tradeoff_seeds and paper:
        out_stages.append(
            (
                "k-tradeoff",
                lambda: k_tradeoff_study(
                    out,
                    seeds=plan.k_tradeoff_seeds,
                    workers=plan.workers,
                    scheduler=plan.scheduler,
                    cache=cache,
                    progress=progress,
                    cases=paper,
                ),
            )
        )
    if plan.generalisation_seeds:
        out_stages.append(("generalisation", lambda: _generalisation(plan, progress)))
    if plan.dataset_repetitions:
        out_stages.append(("lasa", lambda: _lasa(plan, note)))
    out_stages.append(
        (
            "figure-data",
            lambda: write_figure_data(cases, out, plan.workers, cache, progress=note),
        )
    )
    return out_stages


def _resume_sweep(
    plan: ReproductionPlan, spec: SweepSpec, where: Path, progress: Callable | None
) -> None:
    """One of the reproduction's sweeps, resumed into ``where`` on the plan's workers,
    scheduler and cache."""
    run_sweep(
        spec,
        where,
        workers=plan.workers,
        scheduler=plan.scheduler,
        resume=True,
        progress=progress,
        cache=plan.cache,
    )


def _generalisation(plan: ReproductionPlan, progress: Callable | None) -> None:
    """Every method on every shipped generated layout (``bench --suite generalisation``),
    into ``OUT/generalisation``, with the families' generation records beside it."""
    where = plan.out / GENERALISATION_DIR
    layouts = (
        generated_layouts() if plan.generalisation_layouts is None else plan.generalisation_layouts
    )
    spec = SweepSpec(
        tuple(load_case(p) for p in layouts),
        tuple(range(plan.generalisation_seeds)),
        suite_methods(),
    )
    _resume_sweep(plan, spec, where, progress)
    records = {}
    for name in FAMILIES:
        mine = [p for p in generated_layouts(name) if p in layouts]
        if mine:
            records[name] = _family_record(mine)
    write_atomic(where / FAMILIES_FILE, json.dumps(records, indent=2) + "\n")


def _family_record(layouts: list[Path]) -> dict[str, Any]:
    """What the report says of one family's layouts: the generation records of the seeds
    they were drawn under, summed (draws, kept, discards per stage, discard rate), and
    the layouts' case ids."""
    seeds = sorted({layout_seed(p.stem) for p in layouts})
    records = [json.loads((layouts[0].parent / generation_file(s)).read_text()) for s in seeds]
    draws = sum(r["draws"] for r in records)
    kept = sum(r["kept"] for r in records)
    return {
        "seeds": seeds,
        "draws": draws,
        "kept": kept,
        "discarded": {
            stage: sum(r["discarded"][stage] for r in records) for stage in records[0]["discarded"]
        },
        "discard_rate": 1.0 - kept / draws,
        "reference": records[0]["reference"],
        "reference_rules": {
            rule: sum(r["reference_rules"][rule] for r in records)
            for rule in records[0]["reference_rules"]
        },
        "layouts": [p.stem for p in layouts],
    }


def _lasa(plan: ReproductionPlan, note: Callable[[str], None] | None) -> None:
    """The LASA protocol for every method that applies (``lfd-sim evaluate``) and the reach
    study (:mod:`lfd_sim.studies.k_reach`), into ``OUT/datasets/lasa``; without the
    ``datasets`` extra, a note and nothing else."""
    try:
        lasa_shapes()
    except InvalidInputError as exc:
        if note is not None:
            note(f"LASA skipped: {exc}")
        return
    methods = [m for name, m in METHODS.items() if name not in NOT_APPLICABLE]
    summary = evaluate_dataset(
        LASA,
        plan.out / DATASETS_DIR,
        methods,
        repetitions=plan.dataset_repetitions,
        workers=plan.workers,
        shapes=plan.dataset_shapes,
        note=note,
    )
    # How far past the grid the choices lie (noise-free, a few minutes): the table's
    # methods at the bound are read against it.
    shapes = list(plan.dataset_shapes) if plan.dataset_shapes else list(lasa_shapes())
    reach_study(shapes, summary.parent, workers=plan.workers)


def reproduce(
    plan: ReproductionPlan,
    extra: Sequence[Stage] = (),
    progress: Callable | None = None,
    announce: Callable[[str], None] = lambda name: None,
    note: Callable[[str], None] | None = None,
) -> dict[str, Any]:
    """Run the reproduction's stages, then ``extra``; return the ``run.json`` record.

    Args:
        plan: What to run.
        extra: Further stages run after the reproduction's own (figures, say).
        progress: The sweeps' progress callback.
        announce: Called with each stage's name before it starts.
        note: Called with a line as each study table or figure-data case starts.

    Returns:
        ``{"command", "cores", "workers", "stages": {name: {"wall_s", "invocations",
        "resumed"}}}``: ``resumed`` when an invocation found the stage's work on file.
    """
    run_file = plan.out / "run.json"
    run = json.loads(run_file.read_text()) if run_file.exists() else {}
    run.update(command=plan.command, cores=os.cpu_count(), workers=plan.workers)
    timings = run.setdefault("stages", {})
    for name, work in [*stages(plan, progress, note), *extra]:
        announce(name)
        resumed = stage_has_work_on_file(plan.out, name)
        t0 = time.perf_counter()
        work()
        entry = timings.setdefault(name, {"wall_s": 0.0, "invocations": 0})
        entry["wall_s"] += time.perf_counter() - t0
        entry["invocations"] += 1
        # Which stages found work on file: the report then reads their time from the
        # files (every call that made them), not from these invocations alone.
        entry["resumed"] = bool(entry.get("resumed")) or resumed
        plan.out.mkdir(parents=True, exist_ok=True)
        write_atomic(run_file, json.dumps(run, indent=2))
    return run
