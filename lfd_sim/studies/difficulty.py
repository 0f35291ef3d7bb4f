"""The difficulty study: every method along each difficulty axis, to its breaking point.

On the paper's two cases (§5.1 conveyor, §5.2 obstacles), each axis of
:mod:`lfd_sim.task.axes` at :data:`DIFFICULTY_LEVELS`, every method but the full suite's
own (:data:`~lfd_sim.bench.methods.FULL_SUITE_ONLY`, for its cost), ``seeds`` seeds per
level. The cells are one resumable sweep into ``DIFFICULTY_DIR/`` of the results
directory; :data:`DIFFICULTY_FILE` then holds, per case, axis, level and method, the
success rate with its Wilson 95 % interval, the median cycle time, the failures of the
learned path (the carry's reasons) and the discarded draws, whose demonstrations could
not be recorded (left out of the rate: the demonstrator failed); and per method and axis
its breaking point, the last level, from easy to hard, before the first level whose
success falls below :data:`BREAKING_RATE`.

A level equal to the case's own value is the case itself (the derived case has the same
table and draws the same random numbers: the same cells, bit for bit). The ``takt``
levels are read from the base cells: a takt only adds the last predicate, cycle time <=
takt, to an episode whose physics it does not change (``tests/test_axes.py`` shows the
metrics are equal), so success at takt t is success with a cycle time <= t.

Levels are physical ranges, not tuned to a method: see each entry's comment.
"""

from __future__ import annotations

import json
import math
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from lfd_sim.bench.cache import Cache
from lfd_sim.bench.methods import Method, suite_methods
from lfd_sim.bench.sweep import SweepSpec, run_sweep
from lfd_sim.report.data import DIFFICULTY_DIR, DIFFICULTY_FILE
from lfd_sim.results.episodes import EpisodeResult, load_results, write_atomic
from lfd_sim.sim.episode import meets_takt
from lfd_sim.statistics import wilson_interval
from lfd_sim.task.axes import derive
from lfd_sim.task.case import load_case_file
from lfd_sim.task.spec import CaseSpec

#: The ``tremor`` level of the paper's trembling regime on the calibrated hand, rounded to
#: the level's text (``tests/test_difficulty.py`` checks it against ``axes.paper_tremor``).
PAPER_TREMOR_LEVEL = 64.3
#: The paper's two cases.
DIFFICULTY_CASES = ("case1_conveyor", "case2_obstacles")
#: The layouts of the ``routes`` axis, which the paper's cases do not allow (no obstacle
#: there stands free with room on both sides): the first two feasible draws of the
#: ``two-routes`` family under seed 0 (``lfd_sim/cases/generated/two-routes/``), taken in
#: the family's order, not chosen. Along the other axes they would repeat the slalom.
ROUTES_LAYOUTS = ("two-routes-s0-000", "two-routes-s0-004")
#: Seeds per level (the study's and ``lfd-sim reproduce``'s default).
DIFFICULTY_SEEDS = 10
#: Levels per axis, from easy to hard.
DIFFICULTY_LEVELS: dict[str, tuple[float, ...]] = {
    # 8-12 Hz tremor RMS from the calibrated hand's 0.023 mm (what a real UR5e records
    # under a steady hand) to 12 mm, a severe pathological tremor (essential and
    # Parkinsonian tremor reach centimetres). 64.3 x (1.50 mm) is the paper's trembling
    # regime: lfd-sim 0.2's hand, made to look like the paper's demonstrations
    # (axes.paper_tremor; through the arm 52 x the real recordings' median 8-12 Hz band).
    "tremor": (1.0, 4.0, 16.0, PAPER_TREMOR_LEVEL, 128.0, 256.0, 512.0),
    # The low-frequency wander as a multiple of the calibrated hand's, from none to 8 x:
    # the ten real recordings' 1-4 Hz band spans 0.39-2.1 x its median, so beyond 2 x is a
    # hand that drifts further from its route than any of them.
    "wander": (0.0, 0.5, 1.0, 2.0, 4.0, 8.0),
    # The via-point spread between demonstrations from none to 64 mm (the cases': 8 mm):
    # a person repeating a carry takes routes a hand's width apart.
    "spread": (0.0, 0.008, 0.016, 0.032, 0.048, 0.064),
    # From ten demonstrations down to the two a GMM over time needs at least.
    "demos": (10.0, 7.0, 5.0, 4.0, 3.0, 2.0),
    # Of the five, none to four failed or hesitant attempts (a stop midway, an overshoot
    # past the release, a second grasp, in turn): from a clean set to one sound
    # demonstration among four attempts.
    "outlier": (0.0, 1.0, 2.0, 3.0, 4.0),
    # The test start's distance from the demonstrated pick along the case's offset
    # direction, from the pick itself to 25 cm (the belt holds the object to ~40 cm).
    "offset": (0.0, 0.05, 0.10, 0.15, 0.20, 0.25),
    # Obstacle clearance to the demonstrated path from twice the case's to a quarter (the
    # held cube is 40 mm wide: at a quarter the machine's gap is ~29 mm). Obstacle cases.
    "gap": (2.0, 1.5, 1.0, 0.75, 0.5, 0.25),
    # The share of the five demonstrations that pass the column on its other side: none,
    # one, two, and three (the majority switches route). Like the outliers, the second
    # route is the training set's alone: the held-out and intended paths keep the first.
    "routes": (0.0, 0.2, 0.4, 0.6),
    # Takt times from 16 s to 10 s: slower than every learned cycle of the shipped cases to
    # faster than the fastest GMR cycle (10.7 s in the quick suite).
    "takt": (16.0, 14.0, 13.0, 12.0, 11.0, 10.0),
}
#: Why each axis's hardest level is where its range stops (the report gives it for an axis
#: along which some method does not break): a physical limit, not a choice for a method.
HARDEST_LEVEL_LIMITS: dict[str, str] = {
    "tremor": "12 mm RMS of 8-12 Hz tremor (512 x the calibrated hand's), a severe "
    "pathological tremor",
    "wander": "8 x the calibrated wander, ~4 x the most wandering of the ten real recordings",
    "spread": "routes 64 mm apart (8 x the cases' spread)",
    "demos": "the fewest a GMM over time needs",
    "outlier": "one sound demonstration of five",
    "routes": "three of five demonstrations on the other route: past it, the other route "
    "is the layout's",
    "offset": "five times the shipped offset; the belt would hold the object to ~40 cm, a "
    "range not studied",
    "gap": "the machine's gap is then ~29 mm for the 40 mm cube",
    "takt": "faster than the fastest GMR cycle of the shipped cases, 10.7 s",
}
#: A level a method passes: success rate >= this (its breaking point is the last one).
BREAKING_RATE = 0.9
#: Axes whose levels are read from the base cells instead of being simulated.
POST_HOC_AXES = ("takt",)


def own_value(case: CaseSpec, axis: str) -> float | None:
    """The case's own value on an axis (None for takt: a case has none by default)."""
    return {
        "tremor": 1.0,
        "wander": 1.0,
        "spread": float(case.demos.motion.via_jitter_m),
        "demos": float(case.demos.n),
        "outlier": float(case.demos.outliers),
        "routes": float(case.demos.routes),
        "offset": float(np.linalg.norm(case.test.start_offset)),
        "gap": 1.0,
        "takt": case.test.takt_s,
    }[axis]


def applies(case: CaseSpec, axis: str) -> bool:
    """Whether an axis applies to a case (``gap`` needs obstacles, ``wander`` a hand that
    wanders, ``routes`` a second route; a layout with a second route is studied along
    ``routes`` alone: the paper's cases carry the other axes)."""
    if axis == "routes" or case.demos.alt_via:
        return axis == "routes" and bool(case.demos.alt_via)
    if axis == "gap":
        return bool(case.obstacles)
    if axis == "wander":
        return case.demos.motion.wander_rms_m > 0
    return True


def _reference(case: CaseSpec) -> str:
    """What :func:`~lfd_sim.task.axes.derive` reads the case from: its id or its file."""
    return case.id if case.source.startswith("shipped:") else case.source


def level_cases(case: CaseSpec) -> dict[tuple[str, float], CaseSpec]:
    """The case each simulated (axis, level) runs: the case itself at its own value."""
    out = {}
    for axis, levels in DIFFICULTY_LEVELS.items():
        if axis in POST_HOC_AXES or not applies(case, axis):
            continue
        for level in levels:
            same = own_value(case, axis)
            out[(axis, level)] = (
                case
                if same is not None and math.isclose(level, same)
                else derive(case.id, {axis: level})
            )
    return out


def _cell_rows(results: list[EpisodeResult], takt: float | None = None) -> dict[str, Any]:
    """Success, interval, cycle time and failure split of one (level, method)'s cells.

    Draws whose demonstrations could not be recorded (``EpisodeResult.discarded``) are
    counted under ``discarded`` and left out of ``n`` and the rate: the demonstrator
    failed, not the method.
    """
    discarded = sum(r.discarded for r in results)
    kept = [r for r in results if not r.discarded]
    n = len(kept)

    def passed(r: EpisodeResult) -> bool:
        cycle = r.metrics.get("cycle_time_s")
        return r.success and (takt is None or meets_takt(cycle, takt))

    k = sum(passed(r) for r in kept)
    cycles = [r.metrics["cycle_time_s"] for r in kept if passed(r)]
    lo, hi = wilson_interval(k, n)
    return {
        "n": n,
        "successes": k,
        "rate": k / n if n else 0.0,
        "ci95": [lo, hi],
        "median_cycle_time_s": float(np.median(cycles)) if cycles else None,
        "discarded": discarded,
        "failures_learned_path": n - k,
    }


def breaking_point(levels: list[float], rows: dict[str, dict[str, Any]]) -> dict[str, Any]:
    """The last level (easy to hard) before the first whose rate falls below
    :data:`BREAKING_RATE`, with that level's interval (None if the easiest fails), and
    whether the method held to the hardest level (then it did not break in the range)."""
    last = None
    for level in levels:
        row = rows[f"{level:g}"]
        if row["rate"] < BREAKING_RATE:
            break
        last = level
    if last is None:
        return {"level": None, "ci95": None, "held": False}
    return {"level": last, "ci95": rows[f"{last:g}"]["ci95"], "held": last == levels[-1]}


def tabulate(
    cases: list[CaseSpec],
    level_runs: dict[str, dict[tuple[str, float], CaseSpec]],
    results: list[EpisodeResult],
    methods: list[str],
) -> dict[str, Any]:
    """The study file's content from the sweep's results (see the module docstring);
    ``level_runs`` is :func:`level_cases` of each case, by case id."""
    by_cell: dict[tuple[str, str], list[EpisodeResult]] = {}
    for r in results:
        by_cell.setdefault((r.case, r.method), []).append(r)
    study: dict[str, Any] = {
        "levels": {a: list(v) for a, v in DIFFICULTY_LEVELS.items()},
        "breaking_rate": BREAKING_RATE,
        "methods": methods,
        "cases": {},
    }
    for case in cases:
        axes: dict[str, Any] = {}
        simulated = level_runs[case.id]
        for axis, levels in DIFFICULTY_LEVELS.items():
            if not applies(case, axis):
                continue
            per_method: dict[str, Any] = {}
            for method in methods:
                rows = {}
                for level in levels:
                    if axis in POST_HOC_AXES:
                        cells, takt = by_cell.get((case.id, method), []), level
                    else:
                        cells, takt = by_cell.get((simulated[(axis, level)].id, method), []), None
                    rows[f"{level:g}"] = _cell_rows(cells, takt)
                per_method[method] = {
                    "levels": rows,
                    "breaking_point": breaking_point(list(levels), rows),
                }
            hardest, easiest = f"{levels[-1]:g}", f"{levels[0]:g}"
            axes[axis] = {
                "own_value": own_value(case, axis),
                "hardest_limit": HARDEST_LEVEL_LIMITS[axis],
                "methods": per_method,
                "spans": {
                    "all_at_least_90_at_easiest": all(
                        per_method[m]["levels"][easiest]["rate"] >= BREAKING_RATE for m in methods
                    ),
                    "all_at_most_50_at_hardest": all(
                        per_method[m]["levels"][hardest]["rate"] <= 0.5 for m in methods
                    ),
                },
            }
        study["cases"][case.id] = axes
    return study


def difficulty_study(
    out: Path,
    seeds: int = DIFFICULTY_SEEDS,
    workers: int = 1,
    scheduler: str | None = None,
    cache: Cache | None = None,
    methods: tuple[Method, ...] | None = None,
    progress: Callable | None = None,
    cases: tuple[CaseSpec, ...] | None = None,
    routes_layouts: tuple[str, ...] | None = None,
) -> dict[str, Any]:
    """Run (or resume) the study's sweep into ``out/DIFFICULTY_DIR`` and write
    ``out/DIFFICULTY_FILE``; return its content. ``cases`` default to the paper's two,
    and ``routes_layouts`` (studied along ``routes``) to :data:`ROUTES_LAYOUTS` when
    ``cases`` is not given, to none when it is.

    10,640 cells (68 level cases of the paper's two and 8 of the routes layouts, the 14
    methods of ``suite_methods()``, 10 seeds): 105 min on 2 cores from scratch (86 for
    the paper's cases, 19 for the routes axis; K 2 to 60, lfd-sim 0.3; ``sweep_time.json``
    records it), the full suite's costly methods left out
    (:data:`~lfd_sim.bench.methods.FULL_SUITE_ONLY`).
    """
    methods = suite_methods() if methods is None else methods
    if routes_layouts is None:
        routes_layouts = ROUTES_LAYOUTS if cases is None else ()
    cases = tuple(load_case_file(c) for c in DIFFICULTY_CASES) if cases is None else cases
    cases = (*cases, *(load_case_file(c) for c in routes_layouts))
    # Derived once: a gap level moves obstacles by a scan and a bisection.
    levels = {case.id: level_cases(case) for case in cases}
    runs: list[CaseSpec] = []
    for case in cases:
        runs.append(case)
        runs += [c for c in levels[case.id].values() if c is not case]
    spec = SweepSpec(tuple(runs), tuple(range(seeds)), methods)
    where = Path(out) / DIFFICULTY_DIR
    run_sweep(
        spec,
        where,
        workers=workers,
        scheduler=scheduler,
        resume=True,
        progress=progress,
        cache=cache,
    )
    results, _ = load_results(where / "episodes.jsonl")
    wanted = {(c.id, m.label, s) for c, s, m in spec.cells()}
    study = tabulate(
        list(cases), levels, [r for r in results if r.key in wanted], [m.label for m in methods]
    )
    study["seeds"] = seeds
    write_atomic(Path(out) / DIFFICULTY_FILE, json.dumps(study, indent=2))
    return study
