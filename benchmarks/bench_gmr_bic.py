"""gmr-bic's stopping rule over K against its full scan: how often a scan stopped after P
Ks without a lower BIC keeps the full scan's K, and what share of the fitting it costs.

Run: ``lfd-sim perf gmr-bic`` (writes ``OUT/gmr-bic.json``). For each shipped case and
seed (the cells' own demonstrations and EM seed), every K of the case's range is fitted
once (``fit_gmr_bic``); since each K's fit is independent of the others, a scan stopped
with patience P is that full scan's prefix bit for bit (tests/test_third_party_baselines.py),
so every P is read off the same curves. A K's fit costs ~K (the EM's work per iteration is
linear in K), so the cost of a scan is the sum of its Ks over the full scan's. Beside the
rule, the full scan's K is compared with the committed full sweep's cell, where one is on
file: the gmr package's EM is not bit-stable across numerical platforms, and neither is
the K its flat BIC curve picks.
"""

from __future__ import annotations

import json
import statistics
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

from lfd_sim.baselines.gmr_bic import fit_gmr_bic, stopped_scan
from lfd_sim.bench.cell_demos import record_demos
from lfd_sim.bench.seeds import cell_seeds
from lfd_sim.learning import single_threaded
from lfd_sim.sim import load_case
from lfd_sim.task.case import shipped_cases

#: The patience values read off the curves (stated before the curves are drawn).
PATIENCES = (3, 5, 8, 10, 12, 15, 20)
COMMITTED = Path(__file__).resolve().parent / "reproduction" / "episodes.jsonl"


def _curve(case_id: str, seed: int) -> tuple[str, int, int, dict[int, float | None], float]:
    case = load_case(case_id)
    t0 = time.process_time()
    with single_threaded():
        demos = record_demos(case, seed).demos
        em_seed = int(cell_seeds(case.seed_id, seed).evaluator.generate_state(1)[0])
        policy = fit_gmr_bic(demos, range(case.search.k_min, case.search.k_max + 1), em_seed)
    return case_id, seed, policy.n_components, policy.bic_by_k, time.process_time() - t0


def main(quick: bool = False) -> dict:
    seeds = range(2 if quick else 10)
    cells = [(c, s) for s in seeds for c in shipped_cases()]
    with ProcessPoolExecutor(2) as pool:
        curves = list(pool.map(_curve, *zip(*cells, strict=True)))
    committed = {}
    if COMMITTED.exists():
        for line in COMMITTED.read_text().splitlines():
            d = json.loads(line)
            if d["method"] == "gmr-bic":
                committed[(d["case"], d["seed"])] = d["learning"].get("n_components")
    full_cost = sum(sum(curve) for _, _, _, curve, _ in curves)
    rules = {}
    for patience in PATIENCES:
        same = cost = 0
        for _, _, k, curve, _ in curves:
            chosen, fitted = stopped_scan(curve, patience)
            same += chosen == k
            cost += sum(fitted)
        rules[str(patience)] = {
            "same_k_share": round(same / len(curves), 3),
            "fit_cost_share": round(cost / full_cost, 3),
        }
    on_file = [(c, s, k) for c, s, k, _, _ in curves if (c, s) in committed]
    return {
        "cells": len(curves),
        "seeds": list(seeds),
        "cpu_s_per_full_scan_median": round(statistics.median(t for *_, t in curves), 2),
        "full_scan_k_equals_committed_cell": (
            f"{sum(committed[(c, s)] == k for c, s, k in on_file)}/{len(on_file)}"
        ),
        "patience": rules,
    }
