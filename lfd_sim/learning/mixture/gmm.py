"""GMM fitting by K-means initialisation + EM (scikit-learn), and the BIC of eq. 20.

The fit is scikit-learn's :class:`~sklearn.mixture.GaussianMixture` algorithm with full
covariances and ``init_params="kmeans"``: the paper's K-means + EM (§3.2), run on
standardised columns so that it commutes with a change of unit of any column.

Equivariance, the contract: if column j of the data is multiplied by s_j (and shifted by
any constant), every fitted mean and covariance transforms the same way, the weights do
not change, ln L shifts by -m * sum_j ln s_j and so BIC shifts by +2 m sum_j ln s_j. For
(t, x, y, z) with positions scaled by s and time by s_t that is 2 m (3 ln s + ln s_t).
``tests/test_equivariance.py`` checks it to 1e-9 relative.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np

from lfd_sim.errors import InvalidInputError
from lfd_sim.learning.checks import as_finite_array
from lfd_sim.learning.mixture._em import fit_em, standardise
from lfd_sim.learning.threads import limit_late_pools

#: Default ``reg_covar``, relative: column j's covariance diagonal gets
#: ``reg_covar * var_j``, var_j being that column's variance over the fitted points (a
#: column of zero variance gets ``reg_covar`` in its own unit). 1e-6 is scikit-learn's
#: default, applied to standardised data: for positions spread over ~100 mm it is a
#: floor of ~0.01 mm² (a 0.1 mm standard deviation), far below the demonstrator's
#: tremor, yet enough to keep every covariance positive definite.
DEFAULT_REG_COVAR = 1e-6

#: Version of the fitting rule, part of every cache key: 3 = the component-major EM and
#: the evaluator's shared noise-free fits (one per K for every mu_noise at sigma_noise = 0,
#: with their own K-means seeds); 2 = standardised columns and a relative reg_covar (1 was
#: K-means on raw columns with an absolute 1e-3 floor).
FIT_VERSION = 3


@dataclass(frozen=True, eq=False)
class FittedGMM:
    """Parameters of a fitted Gaussian mixture.

    Attributes:
        weights: Mixing weights omega, shape (K,), summing to one.
        means: Component means, shape (K, D).
        covariances: Full covariances, shape (K, D, D).
        log_likelihood: Total log-likelihood ln L of the fitted data (a sum over points).
        n_points: Number m of fitted points.
        n_iter: EM iterations run.
        converged: Whether EM met its tolerance.
        lower_bounds: Mean log-likelihood per point before each M-step.
    """

    weights: np.ndarray
    means: np.ndarray
    covariances: np.ndarray
    log_likelihood: float
    n_points: int
    n_iter: int
    converged: bool
    lower_bounds: tuple[float, ...] = ()

    @property
    def n_components(self) -> int:
        """K."""
        return int(self.weights.shape[0])

    @property
    def bic(self) -> float:
        """BIC = -2 ln L + p ln m (eq. 20), in the data's units."""
        return bic(self.log_likelihood, self.n_components, self.means.shape[1], self.n_points)


def n_free_parameters(n_components: int, n_features: int) -> int:
    """Free parameters p of a full-covariance GMM: (K-1) + K*D + K*D(D+1)/2."""
    k, d = n_components, n_features
    return (k - 1) + k * d + k * d * (d + 1) // 2


def bic(log_likelihood: float, n_components: int, n_features: int, n_points: int) -> float:
    """Bayesian information criterion, eq. 20: -2 ln L + p ln m."""
    return -2.0 * log_likelihood + n_free_parameters(n_components, n_features) * np.log(n_points)


def check_n_components(n_components: int, n_points: int) -> None:
    """Refuse K < 2 (ln 1 = 0 makes IBE degenerate) and K above the number of points."""
    if int(n_components) != n_components or n_components < 2:
        raise InvalidInputError(
            f"the number of clusters K must be an integer >= 2, got {n_components!r}"
        )
    if n_components > n_points:
        raise InvalidInputError(
            f"the number of clusters K={n_components} exceeds the number of points m={n_points}; "
            "lower K or give more demonstration points"
        )


def fit_gmm(
    data: np.ndarray,
    n_components: int,
    *,
    random_state: int,
    reg_covar: float = DEFAULT_REG_COVAR,
    max_iter: int = 200,
    tol: float = 1e-3,
    backend: str = "numpy",
) -> FittedGMM:
    """Fit a full-covariance GMM by K-means + EM.

    Args:
        data: Points, shape (m, D).
        n_components: K, between 2 and m.
        random_state: Seed of the K-means initialisation.
        reg_covar: Non-negative relative variance floor: column j's covariance diagonal
            gets ``reg_covar * var_j`` (see :data:`DEFAULT_REG_COVAR`).
        max_iter: EM iterations at most.
        tol: EM stops when the mean log-likelihood per point improves by less.
        backend: ``"numpy"`` (default) is the vectorised EM of :mod:`._em`;
            ``"sklearn"`` is scikit-learn's ``GaussianMixture`` on the same standardised
            columns, the same algorithm from the same K-means start (agreement tested to
            1e-8), slower for large K.

    Returns:
        The fitted parameters. Non-convergence is recorded in ``converged`` (scikit-learn's
        ``ConvergenceWarning`` is absorbed into that flag).
    """
    data = as_finite_array(data, "data", ndim=2)
    if data.shape[1] < 1:
        raise InvalidInputError(f"data must have shape (m, D >= 1), got {data.shape}")
    if isinstance(reg_covar, bool) or not isinstance(reg_covar, int | float | np.floating):
        raise InvalidInputError(f"reg_covar must be a number >= 0, got {reg_covar!r}")
    if not (np.isfinite(reg_covar) and reg_covar >= 0):
        raise InvalidInputError(
            f"reg_covar must be a finite number >= 0 (added to covariance diagonals), "
            f"got {reg_covar!r}"
        )
    check_n_components(n_components, data.shape[0])
    m = int(data.shape[0])
    if backend == "numpy":
        r = fit_em(
            data,
            n_components,
            random_state=random_state,
            reg_covar=reg_covar,
            max_iter=max_iter,
            tol=tol,
        )
        return FittedGMM(
            r.weights,
            r.means,
            r.covariances,
            r.mean_log_likelihood * m,
            m,
            r.n_iter,
            r.converged,
            r.lower_bounds,
        )
    if backend != "sklearn":
        raise InvalidInputError(f"backend must be 'numpy' or 'sklearn', got {backend!r}")
    from sklearn.exceptions import ConvergenceWarning
    from sklearn.mixture import GaussianMixture

    z, centre, scale = standardise(data)
    gm = GaussianMixture(
        n_components=n_components,
        covariance_type="full",
        init_params="kmeans",
        reg_covar=reg_covar,
        max_iter=max_iter,
        tol=tol,
        random_state=random_state,
    )
    # scikit-learn's K-means runs on its OpenMP runtime, loaded by the import above:
    # perhaps after the caller's single_threaded() was entered (threads.py).
    limit_late_pools()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ConvergenceWarning)
        gm.fit(z)
    # Back to the data's units, as fit_em does. score() is the mean log-likelihood per
    # point; BIC needs the total.
    log_jacobian = float(np.log(scale).sum())
    return FittedGMM(
        gm.weights_,
        gm.means_ * scale + centre,
        gm.covariances_ * scale[None, :, None] * scale[None, None, :],
        float((gm.score(z) - log_jacobian) * m),
        m,
        int(gm.n_iter_),
        bool(gm.converged_),
        tuple(b - log_jacobian for b in gm.lower_bounds_),
    )
