"""Vectorised EM for full-covariance Gaussian mixtures, started from K-means labels.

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
from lfd_sim.learning.mixture.kmeans import kmeans_labels

_EPS = 10 * np.finfo(np.float64).eps
#: Lower bound of the exponents in :func:`normalise` (see there).
EXP_FLOOR = -700.0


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
    """One-hot responsibilities (K, m) of the K-means partition (:mod:`.kmeans`)."""
    labels = kmeans_labels(data, n_components, random_state)
    resp = np.zeros((n_components, data.shape[0]))
    resp[labels, np.arange(data.shape[0])] = 1.0
    return resp


def outer_products(data: np.ndarray) -> np.ndarray:
    """Per-point outer products x x^T flattened, shape (m, D*D): computed once per fit."""
    return (data[:, :, None] * data[:, None, :]).reshape(data.shape[0], -1)


def m_step(
    data: np.ndarray, outer: np.ndarray, resp: np.ndarray, reg_covar: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Masses nk (K,), means (K, D) and regularised covariances (K, D, D) (eq. 12-14).

    ``resp`` is component-major, (K, m). Covariances come from weighted second moments,
    E[x x^T] - mu mu^T, as one matrix product over all components. ``data`` is
    standardised by the caller, which keeps the cancellation in that difference small
    (~1e-12 relative).
    """
    d = data.shape[1]
    nk = resp.sum(axis=1) + _EPS  # (K,): the guard keeps empty components finite
    means = resp @ data / nk[:, None]  # (K, D)
    second = (resp @ outer).reshape(-1, d, d) / nk[:, None, None]  # (K, D, D)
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


def augmented(data_t: np.ndarray) -> np.ndarray:
    """The points as columns with a row of ones below, (D + 1, m): one product then
    applies an affine map (see :func:`weighted_log_prob`)."""
    out = np.ones((data_t.shape[0] + 1, data_t.shape[1]))  # C order: the product's fast layout
    out[:-1] = data_t
    return out


def weighted_log_prob(
    data_aug: np.ndarray, weights: np.ndarray, means: np.ndarray, prec_chol: np.ndarray
) -> np.ndarray:
    """log(w_k N(x_j | mu_k, Sigma_k)) for every component and point, shape (K, m).

    Component-major: ``data_aug`` is the points as columns over a row of ones, (D + 1, m)
    (:func:`augmented`), so that every operation after the one product runs along m
    contiguous values. (Point-major (m, K) arrays put the short K or D axis innermost,
    where numpy's reductions and broadcasts run ~3x slower at K ~ 10-20.)
    """
    k, d = means.shape
    log_det = np.log(np.diagonal(prec_chol, axis1=1, axis2=2)).sum(axis=1)  # (K,)
    # Whitened residuals y = U_k^T (x - mu_k) for all k in one product,
    # [U_k^T | -U_k^T mu_k] (K*D, D + 1) @ [x; 1] (D + 1, m): no separate subtraction.
    affine = np.empty((k * d, d + 1))
    affine[:, :d] = np.swapaxes(prec_chol, 1, 2).reshape(k * d, d)
    affine[:, d] = -np.einsum("kd,kde->ke", means, prec_chol).reshape(k * d)
    y = (affine @ data_aug).reshape(k, d, -1)  # (K, D, m)
    out = np.einsum("kdm,kdm->km", y, y)  # (K, m): Mahalanobis distances
    out += d * np.log(2 * np.pi)
    out *= -0.5
    out += (log_det + np.log(weights))[:, None]
    return out


def normalise(wlp: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Log-sum-exp over components and the responsibilities, with one exponential.

    Args:
        wlp: Weighted log-probabilities, component-major (K, m).

    Returns:
        (log p(x_j), shape (m,); responsibilities, shape (K, m)).
    """
    top = wlp.max(axis=0)  # (m,): K contiguous passes, fast in this layout
    e = wlp - top
    # Floor the exponents at -700: numpy's exp takes a slow path, ~20x, where its result
    # underflows to a subnormal or zero (far components, e^-1000), and e^-700 ~ 1e-304
    # is as good as zero next to the largest term, 1.
    np.maximum(e, EXP_FLOOR, out=e)
    np.exp(e, out=e)  # the largest term is exp(0) = 1: no overflow
    total = e.sum(axis=0)
    e *= 1.0 / total  # one division per point, not per component
    return top + np.log(total), e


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
    x_aug = augmented(x.T)  # (D + 1, m): the E-step's layout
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
        norm, resp = normalise(weighted_log_prob(x_aug, weights, means, prec_chol))  # E-step
        nk, means, covs = m_step(x, outer, resp, reg_covar)  # M-step
        weights = nk / nk.sum()
        prec_chol = precision_cholesky(covs)
        lower_bound = float(norm.mean())
        bounds.append(lower_bound)
        if abs(lower_bound - prev) < tol:
            converged = True
            break
    final = float(normalise(weighted_log_prob(x_aug, weights, means, prec_chol))[0].mean())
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
