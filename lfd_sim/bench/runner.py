"""One cell = (case, seed, method): demos -> learning -> cut-in -> tracked pick-and-place.

Whatever goes wrong inside a cell (IK cannot reach, simulation diverges, a degenerate
fit) becomes the cell's failure reason; :func:`run_cell` only raises for bad arguments.
"""

from __future__ import annotations

import math
import time
import traceback
from functools import lru_cache
from importlib import metadata
from typing import Any

import numpy as np
from threadpoolctl import threadpool_limits

from lfd_sim.bench.methods import Method
from lfd_sim.bench.results import EpisodeResult
from lfd_sim.bench.seeds import cell_seeds
from lfd_sim.errors import LfdSimError, SimulationError
from lfd_sim.learning import (
    ClearanceFunction,
    IndexEvaluator,
    NoiseStrategy,
    SearchResult,
    cut_in,
    make_objective,
    make_optimiser,
    reproduction_variance,
)
from lfd_sim.sim import build_cell, generate_demonstrations, obstacle_primitives, run_episode
from lfd_sim.sim.case import CaseSpec
from lfd_sim.sim.scene import Cell

#: Size of the lazy sample that estimates sf (and the SA temperature unit).
SF_SAMPLE = 15
#: Share of the index space an optimiser may evaluate (the paper's 15 % regime).
BUDGET_SHARE = 0.15
PACKAGES = ("lfd-sim", "numpy", "scipy", "scikit-learn", "mujoco", "mink", "daqp", "dm-control")


@lru_cache(maxsize=1)
def versions() -> dict[str, str]:
    """Versions of the packages results depend on."""
    out = {}
    for name in PACKAGES:
        try:
            out[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            out[name] = "absent"
    return out


@lru_cache(maxsize=8)
def cached_cell(case: CaseSpec) -> Cell:
    """Compiling a cell takes ~0.1 s; a worker reuses it across its cells."""
    return build_cell(case)


def budget(space_size: int) -> int:
    """Distinct evaluations allowed: 15 % of the space, at least the sf sample + 10."""
    return min(space_size, max(math.ceil(BUDGET_SHARE * space_size), SF_SAMPLE + 10))


def episode_start_xy(case: CaseSpec, rng: np.random.Generator) -> np.ndarray:
    """Object start (x, y) [m] of the test episode: demos' pick point + offset + jitter."""
    nominal = np.asarray(case.demos.via[0][:2]) + np.asarray(case.test.start_offset)
    return nominal + rng.uniform(-case.test.start_jitter_m, case.test.start_jitter_m, size=2)


def learn(case: CaseSpec, method: Method, demos, seeds) -> tuple[SearchResult, Any, dict]:
    """Search the method's space; return the search result, the chosen evaluation, and
    the learning record."""
    space = method.space(case)
    clearance = None
    if method.constrained:
        clearance = ClearanceFunction(obstacle_primitives(case), tool_radius=case.object_half_size)
    evaluator = IndexEvaluator(
        demos,
        space,
        seed=seeds.evaluator,
        noise=NoiseStrategy(axes=case.search.noise_axes),
        clearance=clearance,
    )
    objective = make_objective(
        evaluator,
        method.criterion,
        mode="lazy",
        rng=np.random.default_rng(seeds.sample),
        sf_sample=min(SF_SAMPLE, space.size),
        theta=case.search.theta_m if method.constrained else None,
        max_evaluations=budget(space.size),
    )
    result = make_optimiser(method.optimiser).minimise(
        objective, rng=np.random.default_rng(seeds.optimiser)
    )
    chosen = evaluator.evaluate(result.best_index)
    variance = reproduction_variance(chosen.path_mm, demos.positions_mm)
    record = {
        **chosen.to_dict(),
        "criterion": method.criterion,
        "criterion_value": result.best_value if math.isfinite(result.best_value) else None,
        "feasible": math.isfinite(result.best_value),
        "sf": objective.sf,
        "n_evaluations": result.n_evaluations,
        "space_size": space.size,
        "budget_exhausted": result.budget_exhausted,
        "variance_x_mm2": float(variance[0]),
        "variance_y_mm2": float(variance[1]),
        "variance_z_mm2": float(variance[2]),
    }
    return result, chosen, record


def run_cell(case: CaseSpec, seed: int, method: Method) -> EpisodeResult:
    """Run one cell; never raises for what happens inside the cell."""
    timings: dict[str, float] = {}
    t_start = time.perf_counter()
    learning: dict[str, Any] = {}
    try:
        with threadpool_limits(1):  # one BLAS/OpenMP thread per worker: small fits are faster
            seeds = cell_seeds(case.id, seed)
            cell = cached_cell(case)
            t0 = time.perf_counter()
            recorded = generate_demonstrations(cell, np.random.default_rng(seeds.demos))
            timings["demos_s"] = time.perf_counter() - t0
            t0 = time.perf_counter()
            _, chosen, learning = learn(case, method, recorded.demos, seeds)
            learning["demo_rejections"] = recorded.rejected
            timings["learning_s"] = time.perf_counter() - t0
            path_m = chosen.path_mm / 1000.0
            start_xy = episode_start_xy(case, np.random.default_rng(seeds.test))
            t0 = time.perf_counter()
            outcome = run_episode(cell, lambda a: cut_in(path_m, a).points, start_xy)
            timings["episode_s"] = time.perf_counter() - t0
        success, reason, detail, metrics = (
            outcome.success,
            outcome.reason,
            outcome.detail,
            outcome.metrics,
        )
    except SimulationError as exc:
        success, reason, detail, metrics = False, exc.reason, str(exc), {}
    except LfdSimError as exc:
        success, reason, detail, metrics = False, "error", f"{type(exc).__name__}: {exc}", {}
    except Exception as exc:
        tail = traceback.format_exc(limit=3).strip().splitlines()[-1]
        success, reason, detail, metrics = False, "error", f"{type(exc).__name__}: {tail}", {}
    timings["total_s"] = time.perf_counter() - t_start
    return EpisodeResult(
        case=case.id,
        seed=int(seed),
        method=method.label,
        success=success,
        reason=reason,
        detail=detail,
        learning=_jsonable(learning),
        metrics=_jsonable(metrics),
        timings=timings,
        versions=versions(),
    )


def _jsonable(d: dict[str, Any]) -> dict[str, Any]:
    out: dict[str, Any] = {}
    for k, v in d.items():
        if isinstance(v, float | np.floating):
            out[k] = float(v) if math.isfinite(v) else None
        elif isinstance(v, np.integer):
            out[k] = int(v)
        elif isinstance(v, np.bool_):
            out[k] = bool(v)
        else:
            out[k] = v
    return out
