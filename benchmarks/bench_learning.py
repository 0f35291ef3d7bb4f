"""Learning-core speed: the index evaluator against a naive loop of scikit-learn fits,
and GMR prediction against the gmr package. Ratios, medians, one run.

Run: ``lfd-sim perf learning``, which writes the returned figures to ``OUT/learning.json``.
"""

from __future__ import annotations

import os
import time

import numpy as np
from sklearn.mixture import GaussianMixture
from threadpoolctl import threadpool_limits

from lfd_sim.learning import (
    IndexEvaluator,
    SearchSpace,
    gmr,
    stack_time_position,
    synthetic_demonstrations,
)

VIA = np.array([[0.50, -0.30, 0.05], [0.45, -0.10, 0.25], [0.30, 0.15, 0.30], [0.10, 0.40, 0.15]])
SPACE = SearchSpace(np.linspace(-1, 1, 5), np.linspace(0, 4, 5), range(2, 22))


def naive_fit(
    demos_mm: np.ndarray, t: np.ndarray, mu: float, sigma: float, k: int, seed: int
) -> float:
    """What a user would write: draw noise, fit sklearn's GMM (default threading), BIC."""
    rng = np.random.default_rng(seed)
    noisy = demos_mm + rng.normal(mu, sigma, demos_mm.shape) if sigma > 0 else demos_mm + mu
    data = stack_time_position(t, noisy)
    return (
        GaussianMixture(k, covariance_type="full", reg_covar=1e-3, random_state=seed)
        .fit(data)
        .bic(data)
    )


def main(quick: bool = False) -> dict:
    demos, _ = synthetic_demonstrations(VIA, 5, 0)
    n_sub = 60 if quick else 100
    rng = np.random.default_rng(0)
    subset = [SPACE.unflat(int(f)) for f in rng.choice(SPACE.size, n_sub, replace=False)]

    def naive_loop() -> float:
        t0 = time.perf_counter()
        for i, idx in enumerate(subset):
            mu, sigma, k = SPACE.params(idx)
            naive_fit(demos.positions_mm, demos.time_steps, mu, sigma, k, i)
        return time.perf_counter() - t0

    # Naive: serial sklearn fits, library-default BLAS/OpenMP threads.
    naive_s = naive_loop()
    # The same naive loop pinned to one BLAS/OpenMP thread: separates the threading
    # effect from the algorithm (vectorised EM) and the process parallelism.
    with threadpool_limits(1):
        naive_1t_s = naive_loop()
    t0 = time.perf_counter()
    with threadpool_limits(1):
        IndexEvaluator(demos, SPACE, seed=0).evaluate_many(subset, n_jobs=1)
    ours_1w_s = time.perf_counter() - t0
    # Ours on the same indices, then the whole eager table.
    ev = IndexEvaluator(demos, SPACE, seed=0)
    t0 = time.perf_counter()
    ev.evaluate_many(subset, n_jobs=os.cpu_count() or 1)
    ours_s = time.perf_counter() - t0
    ev_full = IndexEvaluator(demos, SPACE, seed=0)
    t0 = time.perf_counter()
    ev_full.evaluate_all(n_jobs=os.cpu_count() or 1)
    table_s = time.perf_counter() - t0
    # GMR prediction against the gmr package on the same fitted model (K = 10).
    from gmr import GMM

    fit = ev_full.evaluate((2, 2, 8))
    data = stack_time_position(demos.time_steps, ev_full.noisy_demos((2, 2, 8)))
    gm = GaussianMixture(10, covariance_type="full", reg_covar=1e-3, random_state=0).fit(data)
    x = demos.time_steps[:, None]
    ref = GMM(10, priors=gm.weights_, means=gm.means_, covariances=gm.covariances_)
    ours_t, ref_t = [], []
    # Warm both up (first calls pay for imports and caches), then interleave many short
    # calls: each takes well under a millisecond, so few repeats are at the noise's mercy.
    gmr(gm.weights_, gm.means_, gm.covariances_, x, [0], [1, 2, 3])
    ref.predict(np.array([0]), x)
    for _ in range(31 if quick else 101):
        t0 = time.perf_counter()
        gmr(gm.weights_, gm.means_, gm.covariances_, x, [0], [1, 2, 3])
        ours_t.append(time.perf_counter() - t0)
        t0 = time.perf_counter()
        ref.predict(np.array([0]), x)
        ref_t.append(time.perf_counter() - t0)
    result = {
        "naive_sklearn_loop_s_per_index": naive_s / n_sub,
        "evaluator_s_per_index": ours_s / n_sub,
        "evaluator_speedup_vs_naive": naive_s / ours_s,
        "naive_one_thread_s_per_index": naive_1t_s / n_sub,
        "evaluator_one_worker_s_per_index": ours_1w_s / n_sub,
        "speedup_one_worker_vs_naive_one_thread": naive_1t_s / ours_1w_s,
        "evaluations_per_s": n_sub / ours_s,
        "eager_table_500_s": table_s,
        "naive_loop_500_s_extrapolated": naive_s / n_sub * SPACE.size,
        "gmr_predict_median_s": float(np.median(ours_t)),
        "gmr_package_predict_median_s": float(np.median(ref_t)),
        "gmr_speedup_vs_package": float(np.median(ref_t) / np.median(ours_t)),
        "workers": os.cpu_count(),
        "index_for_gmr": list(fit.index),
    }
    return result
