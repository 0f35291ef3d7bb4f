"""Doing each piece of work once: every speed-up of the grouped runner against the path
it replaced, measured in the same run. Ratios of medians over repeats (CPU seconds of
this process where work is in-process, wall seconds for start-up).

Run: ``lfd-sim perf work``, which writes the returned figures to ``OUT/work.json``.
"""

from __future__ import annotations

import statistics
import subprocess
import sys
import time

import mink
import mujoco
import numpy as np
from threadpoolctl import threadpool_limits

from lfd_sim.bench import METHODS, SUITE_LEVELS, run_cell, run_group, run_siblings
from lfd_sim.learning.data.synthetic import smooth_path
from lfd_sim.learning.mixture import _em
from lfd_sim.sim import IKSolver, build_cell, load_case
from lfd_sim.sim.physics import CellSim
from lfd_sim.sim.tracker import TOOL_DOWN


def _median_ratio(old, new, repeats: int) -> tuple[float, float, float]:
    """(median old [s], median new [s], old / new), old and new called alternately."""
    olds, news = [], []
    for _ in range(repeats):
        olds.append(old())
        news.append(new())
    a, b = statistics.median(olds), statistics.median(news)
    return a, b, a / b


def _per_call(fn, n: int):
    """A timer: the mean wall time of ``n`` calls of ``fn``, in [s]."""

    def run() -> float:
        t0 = time.perf_counter()
        for _ in range(n):
            fn()
        return (time.perf_counter() - t0) / n

    return run


def group_vs_cells(case_ids: list[str], seeds: list[int]) -> dict:
    """run_group of every method against run_cell per method; results must be equal."""
    methods = list(METHODS.values())
    per_cells, grouped = [], []
    for case_id in case_ids:
        case = load_case(case_id)
        run_cell(case, 0, METHODS["bic"])  # compile the cell outside the timing
        for seed in seeds:
            t0 = time.process_time()
            cells = [run_cell(case, seed, m) for m in methods]
            per_cells.append(time.process_time() - t0)
            t0 = time.process_time()
            group = run_group(case, seed, methods)
            grouped.append(time.process_time() - t0)
            assert [r.comparable() for r in cells] == [r.comparable() for r in group]
    return {
        "cells_cpu_s_per_case_seed_median": statistics.median(per_cells),
        "group_cpu_s_per_case_seed_median": statistics.median(grouped),
        "group_speedup_vs_cells": statistics.median(per_cells) / statistics.median(grouped),
        "group_cases": case_ids,
        "group_seeds": seeds,
    }


def siblings_vs_groups(case_id: str, levels: list[str], seeds: list[int]) -> dict:
    """run_siblings of a case and its offset/takt levels (one recording, one fit per
    index, the takt level's episodes judged again) against run_group per case; results
    must be equal. CPU seconds per seed, medians."""
    methods = list(METHODS.values())
    cases = [load_case(c) for c in (case_id, *levels)]
    run_group(cases[0], 0, [METHODS["bic"]])  # compile the cell outside the timing
    separate, together = [], []
    for seed in seeds:
        t0 = time.process_time()
        groups = [r for case in cases for r in run_group(case, seed, methods)]
        separate.append(time.process_time() - t0)
        t0 = time.process_time()
        siblings = run_siblings([(case, methods) for case in cases], seed)
        together.append(time.process_time() - t0)
        assert [r.comparable() for r in groups] == [r.comparable() for r in siblings]
    return {
        "groups_cpu_s_per_seed_median": statistics.median(separate),
        "siblings_cpu_s_per_seed_median": statistics.median(together),
        "siblings_speedup_vs_groups": statistics.median(separate) / statistics.median(together),
        "siblings_cases": [c.id for c in cases],
        "siblings_seeds": seeds,
    }


def ik_direct_vs_mink(repeats: int) -> dict:
    """One IK step with daqp called directly against mink.solve_ik through qpsolvers."""
    cell = build_cell(load_case("case2_obstacles"))
    targets = smooth_path(np.array(cell.case.demos.via), 400)

    def old() -> float:
        ik = IKSolver(cell)
        t0 = time.perf_counter()
        for target in targets:
            pose = mink.SE3.from_rotation_and_translation(mink.SO3.from_matrix(TOOL_DOWN), target)
            ik.frame_task.set_target(pose)
            v = mink.solve_ik(
                ik.configuration,
                [ik.frame_task, ik.posture_task],
                ik.dt,
                solver="daqp",
                damping=1e-3,
                limits=ik.limits,
            )
            ik.configuration.integrate_inplace(v, ik.dt)
        return (time.perf_counter() - t0) / len(targets)

    def new() -> float:
        ik = IKSolver(cell)
        t0 = time.perf_counter()
        for target in targets:
            ik.step(target)
        return (time.perf_counter() - t0) / len(targets)

    def via_build_ik() -> float:
        """The path before this one: mink.build_ik's assembly, daqp called directly."""
        ik = IKSolver(cell)
        ik._direct = False
        t0 = time.perf_counter()
        for target in targets:
            ik.step(target)
        return (time.perf_counter() - t0) / len(targets)

    a, b, r = _median_ratio(old, new, repeats)
    c, _, r2 = _median_ratio(via_build_ik, new, repeats)
    return {
        "ik_step_mink_s": a,
        "ik_step_direct_s": b,
        "ik_step_speedup": r,
        "ik_step_build_ik_s": c,
        "ik_step_direct_vs_build_ik_speedup": r2,
    }


def contacts_vectorised_vs_loop(repeats: int) -> dict:
    """The obstacle-contact test per physics step: the Python loop over every contact
    against numpy look-ups on views of the contact array (tried, and lost), and the
    watched-pair look-up that now runs before the loop."""
    cell = build_cell(load_case("case3_narrow_passage"))
    sim = CellSim(cell)
    sim.reset(np.zeros(6), np.array([0.45, -0.35, 0.07]))
    d, m = sim.data, cell.model
    for _ in range(50):
        mujoco.mj_step(m, d)  # object on the belt, fingers in contact: a few contacts
    obstacle = np.zeros(m.ngeom, dtype=bool)
    obstacle[list(sim._obstacles)] = True
    watched = np.zeros(m.ngeom, dtype=bool)
    watched[list(sim._watched)] = True
    n = 2000

    def vectorised() -> float:
        t0 = time.perf_counter()
        for _ in range(n):
            contact = d.contact
            g1, g2 = contact.geom[:, 0], contact.geom[:, 1]
            hit = ~(contact.dist > 0) & (
                (obstacle[g1] & watched[g2]) | (obstacle[g2] & watched[g1])
            )
            hit.any()
        return (time.perf_counter() - t0) / n

    def loop() -> float:
        t0 = time.perf_counter()
        for _ in range(n):
            sim._watch_contacts()
        return (time.perf_counter() - t0) / n

    def pair_lookup() -> float:
        """What the simulator runs now: one look-up of the watched pairs, then the loop
        only where one is in contact (never, in this state)."""
        table, key = sim._watched_pair, sim._pair_key
        t0 = time.perf_counter()
        for _ in range(n):
            if table[d.contact.geom @ key].any():
                sim._watch_contacts()
        return (time.perf_counter() - t0) / n

    a, b, r = _median_ratio(vectorised, loop, repeats)
    _, e, r2 = _median_ratio(loop, pair_lookup, repeats)
    return {
        "contact_check_vector_s": a,
        "contact_check_loop_s": b,
        "contacts": int(d.ncon),
        "contact_check_loop_speedup": r,
        "contact_check_pair_lookup_s": e,
        "contact_check_pair_lookup_vs_loop_speedup": r2,
    }


def _reference_em():
    """The point-major EM this package used before (tests/reference/em_point_major.py)."""
    import importlib.util
    from pathlib import Path

    path = Path(__file__).resolve().parents[1] / "tests" / "reference" / "em_point_major.py"
    spec = importlib.util.spec_from_file_location("em_point_major", path)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module  # dataclasses look their module up there
    spec.loader.exec_module(module)
    return module


def _fit_data() -> np.ndarray:
    """(t, x, y, z) of 5 noisy demonstrations, 200 points each, in [s] and [mm]."""
    rng = np.random.default_rng(0)
    t = np.linspace(0.0, 8.0, 200)
    demo = np.stack([t, 100 * np.sin(0.75 * t), 80 * np.cos(0.4 * t), 6 * t**2], axis=1)
    return np.concatenate([demo + [0, *rng.normal(0, 2.0, 3)] for _ in range(5)])


def fit_component_major_vs_point_major(repeats: int) -> dict:
    """Whole fits (K-means + EM, K = 5, 12, 21) by the component-major EM with its own
    K-means against the point-major EM with scikit-learn's KMeans it replaced (the same
    partition and iterations: tests/test_em_reference.py)."""
    reference = _reference_em()
    data = _fit_data()
    kw = {"reg_covar": 1e-6, "max_iter": 200, "tol": 1e-3}
    out: dict = {}
    for k in (5, 12, 21):

        def old(k: int = k) -> float:
            t0 = time.perf_counter()
            for seed in range(5):
                reference.fit_em(data, k, random_state=seed, **kw)
            return (time.perf_counter() - t0) / 5

        def new(k: int = k) -> float:
            t0 = time.perf_counter()
            for seed in range(5):
                _em.fit_em(data, k, random_state=seed, **kw)
            return (time.perf_counter() - t0) / 5

        a, b, r = _median_ratio(old, new, repeats)
        out.update({f"fit_k{k}_point_major_s": a, f"fit_k{k}_component_major_s": b})
        out[f"fit_k{k}_speedup"] = r
    return out


def kmeans_own_vs_scikit_learn(repeats: int) -> dict:
    """The EM's K-means start at K = 12: lfd_sim's numpy K-means against scikit-learn's
    KMeans(n_init=1) (equal labels, tests/test_kmeans.py)."""
    from sklearn.cluster import KMeans

    from lfd_sim.learning.mixture.kmeans import kmeans_labels

    x = _em.standardise(_fit_data())[0]
    sk = _per_call(lambda: KMeans(n_clusters=12, n_init=1, random_state=0).fit(x), 20)
    own = _per_call(lambda: kmeans_labels(x, 12, 0), 20)
    a, b, r = _median_ratio(sk, own, repeats)
    return {"kmeans_sklearn_s": a, "kmeans_own_s": b, "kmeans_speedup": r}


_TABLE_SCRIPT = """
import sys, time
from threadpoolctl import threadpool_limits
from lfd_sim.learning import IndexEvaluator, SearchSpace, synthetic_demonstrations
from lfd_sim.learning.search import evaluator as module
from lfd_sim.learning.data.synthetic import smooth_path
if sys.argv[1] == "plain":  # the limit as it was: entered before scikit-learn is loaded
    module.single_threaded = lambda: threadpool_limits(1)
via = [[0, 0, 300], [200, 100, 400], [400, 0, 300]]
demos = synthetic_demonstrations(smooth_path(via, 200), 5, 0)[0]
space = SearchSpace((0.0,), (0.0, 1.0, 2.0, 3.0, 4.0)[: int(sys.argv[2])], range(2, 22))
t0 = time.perf_counter()
IndexEvaluator(demos, space, seed=0).evaluate_all(n_jobs=2)
print(time.perf_counter() - t0)
"""


def table_threads(repeats: int, n_sigma: int) -> dict:
    """An exhaustive table on two worker processes, each in a fresh interpreter: with the
    plain ``threadpool_limits(1)`` entered before scikit-learn is imported (K-means then
    ran one OpenMP thread per core in each worker) against :func:`single_threaded`."""

    def wall(mode: str) -> float:
        argv = [sys.executable, "-c", _TABLE_SCRIPT, mode, str(n_sigma)]
        return float(subprocess.run(argv, check=True, capture_output=True, text=True).stdout)

    a, b, r = _median_ratio(lambda: wall("plain"), lambda: wall("single"), repeats)
    return {
        "table_fits": 20 * n_sigma,
        "table_plain_limit_s": a,
        "table_single_threaded_s": b,
        "table_threads_speedup": r,
    }


def search_hits(runs: int) -> dict:
    """SA-RL against SA-RL with the polish: how often each returns the exhaustive minimum
    of one IBE table, at 15 % and 8 % of the table (lazy sf sample included)."""
    from lfd_sim.learning import make_objective, make_optimiser
    from lfd_sim.learning.search.budget import SF_SAMPLE
    from lfd_sim.studies.tables import ibe_table

    evaluator, table = ibe_table(load_case("case2_obstacles"), 0, n_jobs=2)
    out: dict = {}
    for share in (0.15, 0.08):
        limit = int(round(share * evaluator.space.size))
        for name in ("sa-rl", "sa-rl-polish"):
            hits = 0
            for r in range(runs):
                objective = make_objective(
                    evaluator, "ibe", rng=10_000 + r, sf_sample=SF_SAMPLE, max_evaluations=limit
                )
                truth = min(objective.value_of(e) for e in table)
                found = make_optimiser(name).minimise(objective, rng=r)
                hits += found.best_value <= truth + 1e-9 * abs(truth)
            out[f"{name}_hit_rate_at_{limit}"] = hits / runs
        out[f"polish_hit_ratio_at_{limit}"] = out[f"sa-rl-polish_hit_rate_at_{limit}"] / max(
            out[f"sa-rl_hit_rate_at_{limit}"], 1e-9
        )
    return out


def startup(repeats: int) -> dict:
    """``lfd-sim cases`` against importing what the package imported eagerly before."""
    eager = (
        "import lfd_sim.learning.mixture.gmm, lfd_sim.learning.data.synthetic, "
        "lfd_sim.learning.search.evaluator, "
        "lfd_sim.sim.scene, lfd_sim.sim.episode, lfd_sim.bench.runner"
    )

    def wall(argv: list[str]) -> float:
        t0 = time.perf_counter()
        subprocess.run(argv, check=True, capture_output=True)
        return time.perf_counter() - t0

    a, b, r = _median_ratio(
        lambda: wall([sys.executable, "-c", eager]),
        lambda: wall([sys.executable, "-m", "lfd_sim.cli", "cases"]),
        repeats,
    )
    help_s = statistics.median(
        wall([sys.executable, "-m", "lfd_sim.cli", "--help"]) for _ in range(repeats)
    )
    return {"eager_imports_s": a, "cases_s": b, "cases_speedup": r, "help_s": help_s}


def main(quick: bool = False) -> dict:
    repeats = 3 if quick else 7
    with threadpool_limits(1):
        result = {
            **ik_direct_vs_mink(repeats),
            **contacts_vectorised_vs_loop(repeats),
            **fit_component_major_vs_point_major(repeats),
            **kmeans_own_vs_scikit_learn(repeats),
        }
        cases = (
            ["case2_obstacles"]
            if quick
            else [
                "case1_conveyor",
                "case2_obstacles",
                "case3_narrow_passage",
                "case4_moving_conveyor",
            ]
        )
        result.update(group_vs_cells(cases, [0] if quick else [0, 1]))
        result.update(
            siblings_vs_groups(
                "case2_obstacles",
                list(SUITE_LEVELS["quick"]),
                [1] if quick else [1, 2, 3],
            )
        )
        result.update(search_hits(30 if quick else 100))
    result.update(table_threads(3 if quick else 5, 2 if quick else 5))
    result.update(startup(repeats))
    return result
