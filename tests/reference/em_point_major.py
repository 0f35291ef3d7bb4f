"""Reference implementation: the point-major EM (and scikit-learn's K-means start) that
lfd_sim 0.2.0 used, kept verbatim as the yardstick of the faster component-major
EM in ``lfd_sim.learning.mixture._em`` (``tests/test_em_reference.py``) and of its
speed (``benchmarks/bench_learning.py``). Not part of the package.

Its own description, as it was:

Vectorised EM for full-covariance Gaussian mixtures, started from K-means labels.

It is scikit-learn's ``GaussianMixture(covariance_type="full", init_params="kmeans",
n_init=1)`` algorithm step for step (same K-means initialisation, same E/M steps, same
``10 * eps`` guard on component masses, same stopping rule on the change of the mean
log-likelihood), with the per-component Python loops replaced by batched linear algebra
over the K components. ``tests/test_gmm.py`` checks it against scikit-learn to 1e-8.
Small fits with many components are where it pays: at K = 21 on 1000 points each
scikit-learn iteration runs 2K small Cholesky and covariance calls in Python.

Units: :func:`fit_em` runs on standardised columns (each centred and divided by its
standard deviation), so that K-means, ``reg_covar`` and the stopping rule see the same
numbers whatever unit each column is in; the parameters are mapped back to the data's
units at the end (see :func:`standardise`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from lfd_sim.errors import InvalidInputError

_EPS = 10 * np.finfo(np.float64).eps


@dataclass(frozen=True, eq=False)
class EMResult:
    """Parameters after EM and its record.

    Attributes:
        weights: (K,). means: (K, D). covariances: (K, D, D).
        mean_log_likelihood: Mean log-likelihood per point under the final parameters.
        lower_bounds: Mean log-likelihood before each M-step, one per iteration.
        n_iter: Iterations run. converged: Whether the change fell below tol.
    """

    weights: np.ndarray
    means: np.ndarray
    covariances: np.ndarray
    mean_log_likelihood: float
    lower_bounds: tuple[float, ...]
    n_iter: int
    converged: bool


def kmeans_responsibilities(data: np.ndarray, n_components: int, random_state: int) -> np.ndarray:
    """One-hot responsibilities (m, K) from scikit-learn's K-means (n_init=1)."""
    from sklearn.cluster import KMeans  # here: importing scikit-learn costs ~0.5 s

    labels = KMeans(n_clusters=n_components, n_init=1, random_state=random_state).fit(data).labels_
    resp = np.zeros((data.shape[0], n_components))
    resp[np.arange(data.shape[0]), labels] = 1.0
    return resp


def outer_products(data: np.ndarray) -> np.ndarray:
    """Per-point outer products x x^T flattened, shape (m, D*D): computed once per fit."""
    return (data[:, :, None] * data[:, None, :]).reshape(data.shape[0], -1)


def m_step(
    data: np.ndarray, outer: np.ndarray, resp: np.ndarray, reg_covar: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Masses nk (K,), means (K, D) and regularised covariances (K, D, D) (eq. 12-14).

    Covariances come from weighted second moments, E[x x^T] - mu mu^T, as one matrix
    product over all components. ``data`` is standardised by the caller, which keeps the
    cancellation in that difference small (~1e-12 relative).
    """
    d = data.shape[1]
    nk = resp.sum(axis=0) + _EPS  # (K,): the guard keeps empty components finite
    means = resp.T @ data / nk[:, None]  # (K, D)
    second = (resp.T @ outer).reshape(-1, d, d) / nk[:, None, None]  # (K, D, D)
    covs = second - means[:, :, None] * means[:, None, :]
    covs = 0.5 * (covs + np.swapaxes(covs, 1, 2))
    covs[:, np.arange(d), np.arange(d)] += reg_covar
    return nk, means, covs


def batched_cholesky(covs: np.ndarray, failure: str) -> np.ndarray:
    """Lower Cholesky factors of a stack (K, D, D); ``failure`` is the error's message."""
    try:
        return np.linalg.cholesky(covs)
    except np.linalg.LinAlgError:
        raise InvalidInputError(failure) from None


def precision_cholesky(covs: np.ndarray) -> np.ndarray:
    """Upper factors U with U U^T = Sigma^-1 (scikit-learn's precisions_cholesky_), (K, D, D)."""
    chol = batched_cholesky(
        covs,
        "a fitted covariance is not positive definite (degenerate data or a collapsed "
        "component); increase reg_covar or reduce the number of clusters",
    )
    eye = np.broadcast_to(np.eye(covs.shape[1]), covs.shape)
    return np.swapaxes(np.linalg.solve(chol, eye), 1, 2)  # (L^-1)^T


def weighted_log_prob(
    data: np.ndarray, weights: np.ndarray, means: np.ndarray, prec_chol: np.ndarray
) -> np.ndarray:
    """log(w_k N(x_j | mu_k, Sigma_k)) for every point and component, shape (m, K)."""
    k, d = means.shape
    log_det = np.log(np.diagonal(prec_chol, axis1=1, axis2=2)).sum(axis=1)  # (K,)
    # Whitened residuals y = (x - mu_k) U_k for all k in one product: (m, D) @ (D, K*D).
    stacked = np.swapaxes(prec_chol, 0, 1).reshape(d, k * d)
    offset = np.einsum("kd,kde->ke", means, prec_chol).reshape(k * d)  # mu_k U_k, flat
    y = data @ stacked  # (m, K*D)
    # In place, on the flat (m, K*D) layout: the same subtraction as broadcasting a
    # (K, D) array over (m, K, D), bit for bit, but its inner loop runs K*D long, not D.
    y -= offset
    y = y.reshape(-1, k, d)
    out = np.einsum("mkd,mkd->mk", y, y)  # (m, K): Mahalanobis distances
    # -0.5 * (d ln 2pi + maha) + (log_det + ln w), in place: the same operations in the
    # same order (IEEE addition and multiplication commute exactly), one array fewer.
    out += d * np.log(2 * np.pi)
    out *= -0.5
    out += (log_det + np.log(weights))[None, :]
    return out


def normalise(wlp: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Log-sum-exp over components and the responsibilities, with one exponential.

    Returns:
        (log p(x_j), shape (m,); responsibilities, shape (m, K)).
    """
    top = row_max(wlp)
    e = wlp - top[:, None]
    np.exp(e, out=e)  # the largest term is exp(0) = 1: no overflow
    total = e.sum(axis=1)
    e /= total[:, None]
    return top + np.log(total), e


def row_max(a: np.ndarray) -> np.ndarray:
    """The maximum of each row of a (m, K) array, shape (m,): equal to ``a.max(axis=1)``.

    A maximum is exact whatever the order, and K strided column maxima run ~3.5x faster
    than numpy's reduction over a short last axis (15 vs 55 us at m = 1000, K = 15).
    """
    top = a[:, 0].copy()
    for k in range(1, a.shape[1]):
        np.maximum(top, a[:, k], out=top)
    return top


def standardise(data: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Centre each column and divide it by its (population) standard deviation.

    A column with zero spread is only centred (divided by 1): it carries no unit to
    undo, and the fit cannot be equivariant in it.

    Returns:
        (z, shape (m, D); centre, shape (D,); scale, shape (D,)) with data = z * scale + centre.
    """
    centre = data.mean(axis=0)
    x = data - centre
    scale = np.sqrt(np.mean(x * x, axis=0))
    scale[~(scale > 0)] = 1.0
    return x / scale, centre, scale


def fit_em(
    data: np.ndarray,
    n_components: int,
    *,
    random_state: int,
    reg_covar: float,
    max_iter: int,
    tol: float,
) -> EMResult:
    """K-means initialisation then EM until the mean log-likelihood changes by < tol.

    Both run on the standardised columns z = (x - centre) / scale (:func:`standardise`);
    ``reg_covar`` is added to the diagonal there, so in the data's units column j gets
    ``reg_covar * scale_j**2``: a variance floor relative to that column's variance. EM is
    affine-equivariant, so the returned parameters are the data-unit fit, and a change of
    unit of any column maps them exactly (the log-likelihood shifts by -m * ln s_j).
    ``tol`` applies to the mean log-likelihood per point, whose changes do not depend on
    units either.
    """
    m = data.shape[0]
    # Standardised: centring keeps the second moments accurate, and the scale makes
    # K-means (Euclidean), reg_covar and tol independent of the unit of each column.
    x, centre, scale = standardise(data)
    outer = outer_products(x)
    resp = kmeans_responsibilities(x, n_components, random_state)
    nk, means, covs = m_step(x, outer, resp, reg_covar)
    weights = nk / m  # scikit-learn's initial weights (later ones are normalised by sum)
    prec_chol = precision_cholesky(covs)
    lower_bound = -np.inf
    bounds: list[float] = []
    converged = False
    n_iter = 0
    for n_iter in range(1, max_iter + 1):  # noqa: B007 (n_iter is reported)
        prev = lower_bound
        norm, resp = normalise(weighted_log_prob(x, weights, means, prec_chol))  # E-step
        nk, means, covs = m_step(x, outer, resp, reg_covar)  # M-step
        weights = nk / nk.sum()
        prec_chol = precision_cholesky(covs)
        lower_bound = float(norm.mean())
        bounds.append(lower_bound)
        if abs(lower_bound - prev) < tol:
            converged = True
            break
    final = float(normalise(weighted_log_prob(x, weights, means, prec_chol))[0].mean())
    # Back to the data's units: x = z * scale + centre; densities gain the Jacobian.
    log_jacobian = float(np.log(scale).sum())
    return EMResult(
        weights,
        means * scale + centre,
        covs * scale[None, :, None] * scale[None, None, :],
        final - log_jacobian,
        tuple(b - log_jacobian for b in bounds),
        n_iter,
        converged,
    )
