"""K by cross-validated likelihood: the K whose GMM best predicts a demonstration it was
not fitted on, a model-selection baseline beside the information criteria.

For each K evaluated, leave one demonstration out in turn: fit the project's GMM (K-means
+ EM, :func:`~lfd_sim.learning.fit_gmm`, its defaults) over (t, x, y, z) of the others,
and score the left-out demonstration's points by their total log-density under it. The
K of the largest sum over the folds is refitted on every demonstration, and its GMR
path is the learned path, with the same B-spline cut-in at the grasp as the GMR methods.
No noise is added (like ``bic``).

The Ks evaluated follow the sweep's budget rule (:func:`~lfd_sim.learning.budget`: 15 %
of the case's K range, at least 25): that many Ks spread evenly over the range, both
ends included (a grid, not SA-RL: the folds make each K five fits, and a grid is what
cross-validation is usually run on). A K whose fit fails on some fold scores -inf there.

Units: time in steps and positions in [mm] inside (as the GMR methods fit), [m] in and
out.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.special import logsumexp
from scipy.stats import multivariate_normal

from lfd_sim.errors import InvalidInputError, LfdSimError
from lfd_sim.learning import DemonstrationSet, FittedGMM, budget, fit_gmm, gmr


@dataclass(frozen=True, eq=False)
class CVLikelihoodPolicy:
    """The GMM of the best cross-validated likelihood and its GMR path.

    Attributes:
        path_m: The GMR path, shape (T, 3), in [m].
        n_components: The chosen K.
        heldout_log_likelihood: Per K evaluated, the summed held-out log-density
            (-inf where a fold's fit failed), in the fitted units.
    """

    path_m: np.ndarray
    n_components: int
    heldout_log_likelihood: dict[int, float]

    def reproduce(self) -> np.ndarray:
        """The GMR path from the demonstrations' own start, shape (T, 3), in [m]."""
        return np.array(self.path_m)


def evaluated_ks(k_values: range | tuple[int, ...]) -> tuple[int, ...]:
    """The Ks of ``k_values`` the budget rule evaluates: evenly spread, both ends kept."""
    ks = tuple(int(k) for k in k_values)
    if not ks:
        raise InvalidInputError("no K to choose from")
    n = min(len(ks), budget(len(ks)))
    positions = np.unique(np.round(np.linspace(0, len(ks) - 1, n)).astype(int))
    return tuple(ks[i] for i in positions)


def log_density(gmm: FittedGMM, points: np.ndarray) -> float:
    """Total log-density of ``points`` (m, D) under ``gmm``, in its data's units."""
    per_component = np.stack(
        [
            np.log(w) + multivariate_normal(mean=mu, cov=cov, allow_singular=False).logpdf(points)
            for w, mu, cov in zip(gmm.weights, gmm.means, gmm.covariances, strict=True)
        ],
        axis=-1,
    ).reshape(len(points), -1)
    return float(logsumexp(per_component, axis=1).sum())


def _columns(demos: DemonstrationSet) -> list[np.ndarray]:
    """Each demonstration as points (T, 4): time step, x, y, z [mm]."""
    steps = np.arange(demos.positions.shape[1], dtype=np.float64)
    return [np.column_stack([steps, d]) for d in demos.positions_mm]


def fit_cv_likelihood(
    demos: DemonstrationSet, k_values: range | tuple[int, ...], seed: int
) -> CVLikelihoodPolicy:
    """Choose K by leave-one-demonstration-out likelihood; fit it on all; regress.

    Args:
        demos: At least 2 demonstrations resampled to T points, shape (n, T, 3), in [m].
        k_values: The case's K range.
        seed: Seed of every fit's K-means start.

    Raises:
        InvalidInputError: fewer than 2 demonstrations, or every K failed.
    """
    if not isinstance(demos, DemonstrationSet):
        raise InvalidInputError(f"demos must be a DemonstrationSet, got {type(demos).__name__}")
    per_demo = _columns(demos)
    if len(per_demo) < 2:
        raise InvalidInputError("leaving one demonstration out needs at least 2")
    scores: dict[int, float] = {}
    for k in evaluated_ks(k_values):
        total = 0.0
        for i, held in enumerate(per_demo):
            train = np.vstack([d for j, d in enumerate(per_demo) if j != i])
            try:
                total += log_density(fit_gmm(train, k, random_state=seed), held)
            except (LfdSimError, np.linalg.LinAlgError, ValueError):
                total = -np.inf
                break
        scores[k] = total
    finite = {k: v for k, v in scores.items() if np.isfinite(v)}
    if not finite:
        raise InvalidInputError(f"every K's fit failed on some fold: {sorted(scores)}")
    best = max(finite, key=lambda k: (finite[k], -k))  # the smaller K on a tie
    full = fit_gmm(np.vstack(per_demo), best, random_state=seed)
    steps = per_demo[0][:, :1]
    path_mm, _ = gmr(full.weights, full.means, full.covariances, steps, [0], [1, 2, 3])
    return CVLikelihoodPolicy(
        path_m=path_mm / 1000.0, n_components=best, heldout_log_likelihood=scores
    )
