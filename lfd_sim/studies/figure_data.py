"""Each case's figure data, computed once after a sweep (the report only reads it).

For seed 0 of a case: the traced group of the sweep's methods (the recorded
demonstrations, each method's learned path and its simulated carry and outcome), the
outlines of the scene's fixed parts, and the seed-0 exhaustive IBE table (BIC over the
grid, IBE's choice per sf multiple). The file format is :mod:`lfd_sim.report.figure_data`;
with the sweep's cache nothing is refitted.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import numpy as np

from lfd_sim.baselines import fit_dmp
from lfd_sim.baselines.trivial import mean_demo
from lfd_sim.bench.cache import Cache
from lfd_sim.bench.cell_demos import episode_start_xy
from lfd_sim.bench.methods import METHODS, Method
from lfd_sim.bench.runner import trace_group
from lfd_sim.bench.seeds import cell_seeds
from lfd_sim.errors import InvalidInputError
from lfd_sim.report.figure_data import (
    PLANES,
    FigureData,
    figure_data_is_current,
    figure_data_path,
    save_figure_data,
)
from lfd_sim.sim.episode import object_start_position
from lfd_sim.sim.outline import outlines
from lfd_sim.sim.scene import OBSTACLE_PREFIX, Cell
from lfd_sim.studies.sf import SF_MULTIPLES, sf_choices
from lfd_sim.studies.tables import ibe_table
from lfd_sim.task.spec import CaseSpec


def _parts(cell: Cell) -> list[tuple[str, list[int]]]:
    """The fixed parts a figure draws, each with its geoms in the physics model."""
    model = cell.model
    return [
        ("obstacle", cell.geom_ids(model, OBSTACLE_PREFIX)),
        ("box", cell.geom_ids(model, "box_")),
        ("belt", cell.geom_ids(model, "conveyor_belt")),
    ]


def scene_outlines(cell: Cell) -> list[tuple[str, str, tuple[int, int], np.ndarray]]:
    """(part, geom, plane, polygon in [m]) for every fixed part on every figure plane."""
    found = []
    for part, geoms in _parts(cell):
        for shape in outlines(cell.model, geoms, PLANES):
            found.append((part, shape.geom, shape.plane, shape.polygon))
    return found


def compute_figure_data(
    case: CaseSpec,
    n_jobs: int = 1,
    cache: Cache | None = None,
    methods: tuple[Method, ...] | None = None,
    timing: str = "topp",
) -> FigureData:
    """Trace seed 0 of ``methods`` (default: every shipped method) as one group, its carry
    timed by ``timing`` as the sweep's, outline the scene, and take the seed-0 exhaustive
    table.

    With the sweep's cache the traced learning and the table reuse its fits.

    Raises:
        InvalidInputError: seed 0 failed before learning (no demonstrations).
    """
    methods = tuple(METHODS.values()) if methods is None else methods
    group = trace_group(case, 0, methods, cache=cache, timing=timing)
    demos = next((t.demos for _, t in group if t.demos is not None), None)
    if demos is None:
        raise InvalidInputError(f"case {case.id}: seed 0 did not get as far as learning")
    paths, labels, carries, ends, outcomes = {}, {}, {}, {}, {}
    for method, (result, trace) in zip(methods, group, strict=True):
        name = result.method
        labels[name] = name
        if trace.chosen is not None:
            paths[name] = trace.chosen.path_mm / 1000.0
            labels[name] = f"{name} (K={trace.chosen.n_components})"
        elif method.learner == "dmp":
            policy = fit_dmp(demos.demos)
            paths[name] = policy.rollout()
            labels[name] = f"{name} ({policy.n_weights_per_dim} weights/axis)"
        elif method.learner == "mean-demo":
            paths[name] = mean_demo(demos.demos)  # its averaged tremor is its cycle time
        outcome = trace.outcome
        if outcome is None:
            carries[name], ends[name] = np.zeros((0, 3)), np.full(3, np.nan)
        else:
            carrying = np.array([phase == "carry" for phase in outcome.phase], dtype=bool)
            carries[name], ends[name] = outcome.tcp_sim[carrying], outcome.object_pos[-1]
        outcomes[name] = "success" if result.success else str(result.reason)
    cell = group[0][1].cell
    start_xy = episode_start_xy(case, np.random.default_rng(cell_seeds(case.seed_id, 0).test))
    box = case.box
    evaluator, table = ibe_table(case, 0, n_jobs, cache)
    space = evaluator.space
    choices = sf_choices(evaluator, table, SF_MULTIPLES)
    return FigureData(
        case_id=case.id,
        case_hash=case.content_hash,
        timing=timing,
        demos_m=np.asarray(demos.demos.positions, dtype=np.float64),
        paths_m=paths,
        labels=labels,
        carries_m=carries,
        object_end_m=ends,
        outcomes=outcomes,
        start_m=object_start_position(cell, start_xy),
        goal_m=np.array([box.pos[0], box.pos[1], box.pos[2] + box.height]),
        outlines=scene_outlines(cell),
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
    methods: tuple[Method, ...] | None = None,
    timing: str = "topp",
) -> tuple[list[Path], list[str]]:
    """Compute and store each case's figure data for ``methods`` (default: every shipped
    method) and the sweep's ``timing``, skipping cases whose file is current.

    ``progress`` is told of each case before its work (a trace and an exhaustive table,
    ~10-20 s each from scratch on 2 cores).

    Returns:
        (the files on disk; one line per case left without figure data, because its
        seed 0 failed before learning: the sweep's results stand, only its figures lack).
    """
    methods = tuple(METHODS.values()) if methods is None else methods
    labels = [m.label for m in methods]
    written, problems = [], []
    for k, case in enumerate(cases, 1):
        path = figure_data_path(results_dir, case.id)
        if not figure_data_is_current(path, case, labels, timing):
            if progress is not None:
                progress(f"figure data {k}/{len(cases)}: {case.id}")
            try:
                data = compute_figure_data(case, n_jobs, cache, methods, timing)
            except InvalidInputError as exc:
                problems.append(f"no figure data for {case.id}: {exc}")
                continue
            save_figure_data(data, results_dir)
        written.append(path)
    return written, problems
