"""GMM/GMR from the ``gmr`` package, with K chosen by BIC: a third-party reference for the
project's own GMM/GMR.

The paper's pipeline without its additions: a GMM over (t, x, y, z) fitted by the
package's EM (k-means++ start) for the Ks of the case's range in order (the benchmark stops
the scan :data:`BENCHMARK_PATIENCE` Ks past the least BIC so far), the K of least BIC
(eq. 20), Gaussian mixture regression of (x, y, z) on t (the package's ``predict``), and
the same B-spline cut-in at the grasp as the GMR methods. No noise, no IBE, no search
budget. Where this and the project's ``bic`` method differ, the
difference is the EM implementation (start, stopping rule, no covariance floor) and the
search: ``bic`` runs SA-RL within the 15 % budget, which over the default K range (59
values) evaluates 25 of them (all of them when the range had 20).

Hyper-parameters, stated once: the package's EM defaults (100 iterations at most,
tolerance 1e-4 on the responsibilities), k-means++ start, one seed per cell.

Columns are standardised before fitting (phase in [0, 1], positions in [mm], each minus
its mean over the points, over its standard deviation) for the EM's numerics. An affine
change of the columns shifts every K's log-likelihood by the same constant, so the BIC
ranking, and the chosen K, do not depend on it.

Units: positions in [m] in and out; BIC of the standardised data (dimensionless).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from gmr import GMM

from lfd_sim.errors import InvalidInputError
from lfd_sim.learning import DemonstrationSet

#: Dimensions of the fitted data: phase and three positions.
N_COLUMNS = 4
#: The scan's stopping rule in the benchmark: stop after this many Ks in a row that do not
#: lower the least BIC. Chosen on the full scans of 50 cells (5 cases x seeds 0-9: the
#: stopped scan keeps the full scan's K in 49) and checked on 50 others (seeds 10-19: 50
#: of 50), at 0.66 of the full scan's fits (``lfd-sim perf gmr-bic`` measures it); 10
#: kept 84 %, 15 kept 97 %, short of the 95 % the rule asks on the first half.
BENCHMARK_PATIENCE = 20


def gmm_parameters(n_components: int, n_dims: int = N_COLUMNS) -> int:
    """Free parameters of a full-covariance GMM in ``n_dims`` dimensions: means,
    covariances, weights."""
    return n_components * (n_dims + n_dims * (n_dims + 1) // 2) + n_components - 1


@dataclass(frozen=True, eq=False)
class GMRBICPolicy:
    """The GMM of least BIC and its regression of position on phase.

    Attributes:
        path_m: The GMR path (conditional mean at T phases), shape (T, 3), in [m].
        n_components: The chosen K.
        bic: Its BIC (standardised data).
        bic_by_k: Every fitted K's BIC (None where the fit failed).
        failed_fits: Ks whose EM failed (singular covariance, non-finite likelihood).
    """

    path_m: np.ndarray
    n_components: int
    bic: float
    bic_by_k: dict[int, float | None]
    failed_fits: int

    def reproduce(self) -> np.ndarray:
        """The GMR path from the demonstrations' own start, shape (T, 3), in [m]."""
        return np.array(self.path_m)


def _fit(data: np.ndarray, n_components: int, seed: int) -> tuple[GMM, float] | None:
    """One K's fit and its total log-likelihood, or None if the EM failed."""
    gmm = GMM(n_components=n_components, random_state=np.random.RandomState(seed))
    try:
        with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
            gmm.from_samples(data, init_params="kmeans++")
            density = gmm.to_probability_density(data)
            log_likelihood = float(np.sum(np.log(density)))
    except (np.linalg.LinAlgError, ValueError):
        return None
    if not math.isfinite(log_likelihood):
        return None
    return gmm, log_likelihood


def stopped_scan(bic_by_k: dict[int, float | None], patience: int) -> tuple[int, list[int]]:
    """The K a scan with ``patience`` keeps and the Ks it fits, read off a full scan's BICs
    (``GMRBICPolicy.bic_by_k``; None where a fit failed): the rule of
    :func:`fit_gmr_bic`, for measuring it without refitting (each K's fit is independent,
    so the stopped scan is the full scan's prefix).

    Raises:
        InvalidInputError: no K's fit succeeded within the scan.
    """
    best: tuple[float, int] | None = None
    since_best, fitted = 0, []
    for k in sorted(bic_by_k):
        if best is not None and since_best >= patience:
            break
        since_best += 1
        fitted.append(k)
        value = bic_by_k[k]
        if value is not None and (best is None or value < best[0]):
            best, since_best = (value, k), 0
    if best is None:
        raise InvalidInputError("no K's fit succeeded in the scan")
    return best[1], fitted


def fit_gmr_bic(
    demos: DemonstrationSet,
    k_values: range | tuple[int, ...],
    seed: int,
    patience: int | None = None,
) -> GMRBICPolicy:
    """Fit the Ks of ``k_values`` in order, keep the least BIC, regress position on phase.

    Args:
        demos: Demonstrations resampled to T points, shape (n, T, 3), in [m].
        k_values: The Ks to fit (the case's ``k_min`` to ``k_max``).
        seed: Seed of every K's EM start (the same for each K, so a K's fit does not
            depend on which other Ks are fitted).
        patience: Stop after this many Ks in a row (failed fits included) that do not
            lower the least BIC so far; None fits every K. Each K's fit is independent
            of the others, so a stopped scan is the full scan's prefix, bit for bit.

    Raises:
        InvalidInputError: no K given, a K above the number of points, or no K's fit
            succeeded.
    """
    if not isinstance(demos, DemonstrationSet):
        raise InvalidInputError(f"demos must be a DemonstrationSet, got {type(demos).__name__}")
    ks = tuple(int(k) for k in k_values)
    n_demos, n_steps, _ = demos.positions.shape
    n_points = n_demos * n_steps
    if not ks or min(ks) < 1 or max(ks) > n_points:
        raise InvalidInputError(f"K must lie in [1, {n_points}] (the fitted points), got {ks}")
    phase = np.linspace(0.0, 1.0, n_steps)
    data = np.column_stack([np.tile(phase, n_demos), demos.positions_mm.reshape(-1, 3)])
    centre = data.mean(axis=0)
    scale = data.std(axis=0)
    # A constant position column (planar demos, e.g. LASA's shapes at z = 0) has no
    # density: it is left out of the fit and comes back as its constant.
    varying = scale > 1e-12 * max(1.0, float(np.abs(centre).max()))
    varying[0] = True
    columns = np.flatnonzero(varying)
    # Every column varies (the cells' demos): the whole array, as it was first written;
    # a column subset is a copy of another memory layout, whose sums round differently.
    standard = (
        (data - centre) / scale
        if varying.all()
        else (data[:, columns] - centre[columns]) / scale[columns]
    )
    if patience is not None and (isinstance(patience, bool) or patience < 1):
        raise InvalidInputError(f"patience must be an integer >= 1 or None, got {patience!r}")
    best: tuple[float, int, GMM] | None = None
    bic_by_k: dict[int, float | None] = {}
    since_best = 0
    for k in ks:
        if patience is not None and best is not None and since_best >= patience:
            break
        since_best += 1
        fitted = _fit(standard, k, seed)
        if fitted is None:
            bic_by_k[k] = None
            continue
        gmm, log_likelihood = fitted
        bic = -2.0 * log_likelihood + gmm_parameters(k, len(columns)) * math.log(n_points)
        bic_by_k[k] = bic
        if best is None or bic < best[0]:
            best, since_best = (bic, k, gmm), 0
    if best is None:
        raise InvalidInputError(f"the gmr package's EM failed for every K of {ks}")
    bic, k, gmm = best
    query = ((phase - centre[0]) / scale[0])[:, None]
    predicted = np.asarray(gmm.predict(np.array([0]), query), dtype=np.float64)
    if varying.all():
        path_mm = predicted * scale[1:] + centre[1:]
    else:
        path_mm = np.tile(centre[1:], (n_steps, 1))
        outputs = columns[1:]
        path_mm[:, outputs - 1] = predicted * scale[outputs] + centre[outputs]
    return GMRBICPolicy(
        path_m=path_mm / 1000.0,
        n_components=k,
        bic=bic,
        bic_by_k=bic_by_k,
        failed_fits=sum(v is None for v in bic_by_k.values()),
    )
