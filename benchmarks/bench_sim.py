"""Simulated-cell speed: IK solves per second, real-time factor with IK in the loop, one
episode's wall time, demonstration generation time. Medians over repeats, one core.

Run: ``lfd-sim perf sim``, which writes the returned figures to ``OUT/sim.json``.
"""

from __future__ import annotations

import tempfile
import time
from pathlib import Path

import numpy as np
from threadpoolctl import threadpool_limits

from lfd_sim.learning import cut_in
from lfd_sim.learning.data.synthetic import smooth_path
from lfd_sim.sim import IKSolver, build_cell, generate_demonstrations, load_case, run_episode


def main(quick: bool = False) -> dict:
    repeats = 3 if quick else 7
    cell = build_cell(load_case("case2_obstacles"))
    via = np.array(cell.case.demos.via)
    path = smooth_path(via, 200)
    with threadpool_limits(1):
        ik = IKSolver(cell)
        targets = smooth_path(via, 1000)
        t0 = time.perf_counter()
        for target in targets:
            ik.step(target)
        ik_rate = len(targets) / (time.perf_counter() - t0)
        walls, sims = [], []
        for _ in range(repeats):
            out = run_episode(cell, lambda a: cut_in(path, a).points, via[0, :2])
            walls.append(out.metrics["wall_time_s"])
            sims.append(out.metrics["episode_sim_time_s"])
        demo_t = []
        for seed in range(max(1, repeats // 2)):
            t0 = time.perf_counter()
            generate_demonstrations(cell, seed)
            demo_t.append(time.perf_counter() - t0)
    # Recording overhead: a plain cell against a traced + recorded one (same cell). The
    # other criteria's searches a recording shows are timed apart: they are extra
    # learning, not the cost of recording.
    from lfd_sim.bench import METHODS, run_cell
    from lfd_sim.bench.runner import trace_cell
    from lfd_sim.viz import record_cell

    plain, recorded, comparison, sizes = [], [], [], []
    with tempfile.TemporaryDirectory() as tmp:
        for i in range(repeats):
            t0 = time.perf_counter()
            run_cell(cell.case, 0, METHODS["ibe"])
            plain.append(time.perf_counter() - t0)
            t0 = time.perf_counter()
            res, trace = trace_cell(cell.case, 0, METHODS["ibe"])
            rrd = record_cell(trace, res, Path(tmp) / f"c{i}.rrd")
            total = time.perf_counter() - t0
            comparison.append(res.timings["comparison_s"])
            recorded.append(total - res.timings["comparison_s"])
            sizes.append(rrd.stat().st_size)
    result = {
        "ik_solves_per_s": ik_rate,
        "episode_wall_s_median": float(np.median(walls)),
        "episode_sim_time_s": float(np.median(sims)),
        "real_time_factor_with_ik": float(np.median(sims) / np.median(walls)),
        "episode_success": bool(out.success),
        "demo_generation_5_demos_s_median": float(np.median(demo_t)),
        "case": cell.case.id,
        "cell_plain_s_median": float(np.median(plain)),
        "cell_recorded_s_median": float(np.median(recorded)),
        "recording_overhead_ratio": float(np.median(recorded) / np.median(plain)),
        "comparison_searches_s_median": float(np.median(comparison)),
        "rrd_bytes": int(np.median(sizes)),
    }
    return result
