"""Gaussian mixture regression (paper eq. 3-10), vectorised and numerically stable.

Conditioning a joint GMM over (input, output) on the input gives, for each query,
a mixture of conditional Gaussians with weights alpha_i(x) (eq. 9) and means
m_i(x) (eq. 5). We return its mean (eq. 10) and its covariance.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from lfd_sim.errors import InvalidInputError
from lfd_sim.learning.checks import as_finite_array
from lfd_sim.learning.mixture._em import batched_cholesky, normalise


def _index_array(idx: Sequence[int] | np.ndarray, n_features: int, name: str) -> np.ndarray:
    # Plain-Python checks: these lists hold a handful of entries, and numpy's unique/isin
    # cost more than the regression itself on small queries.
    array = np.asarray(idx)
    if array.dtype.kind not in "iu":  # bools and floats are refused, not truncated
        raise InvalidInputError(
            f"{name} must hold integer feature indices, got {idx!r} (dtype {array.dtype})"
        )
    values = [int(i) for i in array.reshape(-1)]
    if not values or min(values) < 0 or max(values) >= n_features:
        raise InvalidInputError(
            f"{name} must be a non-empty list of feature indices in [0, {n_features}), got {idx!r}"
        )
    if len(set(values)) != len(values):
        raise InvalidInputError(f"{name} has repeated indices: {idx!r}")
    return np.array(values, dtype=np.intp)


#: Relative tolerance of the symmetry and positive semi-definiteness checks: entries of
#: C - C^T, and negative eigenvalues, up to this times the largest |entry| pass (EM
#: symmetrises its covariances exactly; rounding elsewhere stays far below 1e-9).
COVARIANCE_RTOL = 1e-9


def check_covariances(covariances: np.ndarray) -> None:
    """Refuse covariances that are not symmetric positive semi-definite, shape (K, D, D).

    Raises:
        InvalidInputError: names the first bad component and by how much it fails.
    """
    scale = np.abs(covariances).max(axis=(1, 2))  # (K,)
    asym = np.abs(covariances - np.swapaxes(covariances, 1, 2)).max(axis=(1, 2))
    bad = np.flatnonzero(asym > COVARIANCE_RTOL * np.maximum(scale, 1e-300))
    if bad.size:
        k = int(bad[0])
        raise InvalidInputError(
            f"covariances[{k}] is not symmetric: max |C - C^T| = {asym[k]:.3g} against "
            f"entries up to {scale[k]:.3g}; pass (C + C^T) / 2"
        )
    lowest = np.linalg.eigvalsh(covariances)[:, 0]  # (K,), ascending per component
    bad = np.flatnonzero(lowest < -COVARIANCE_RTOL * np.maximum(scale, 1e-300))
    if bad.size:
        k = int(bad[0])
        raise InvalidInputError(
            f"covariances[{k}] is not positive semi-definite: its smallest eigenvalue is "
            f"{lowest[k]:.3g}; a covariance matrix has none below 0"
        )


def gmr(
    weights: np.ndarray,
    means: np.ndarray,
    covariances: np.ndarray,
    x_in: np.ndarray,
    in_idx: Sequence[int] | np.ndarray,
    out_idx: Sequence[int] | np.ndarray,
) -> tuple[np.ndarray, np.ndarray]:
    """Condition a Gaussian mixture on some of its dimensions.

    Args:
        weights: Mixing weights, shape (K,), non-negative, summing to one.
        means: Component means, shape (K, D).
        covariances: Component covariances, shape (K, D, D), symmetric positive definite.
        x_in: Query values of the input dimensions, shape (n, len(in_idx)).
        in_idx: Input dimensions (e.g. ``[0]`` for time).
        out_idx: Output dimensions (e.g. ``[1, 2, 3]`` for x, y, z); disjoint from ``in_idx``.

    Returns:
        ``(mean, cov)``: the conditional mean E[y | x], shape (n, len(out_idx)), and the
        conditional covariance Cov[y | x], shape (n, len(out_idx), len(out_idx)).

    Raises:
        InvalidInputError: inconsistent shapes, bad weights, overlapping indices, or a
            covariance that is not positive definite on the input dimensions.
    """
    weights = as_finite_array(weights, "weights", ndim=1)
    means = as_finite_array(means, "means", ndim=2)
    covariances = as_finite_array(covariances, "covariances", ndim=3)
    k, d = means.shape
    if weights.shape[0] != k or covariances.shape != (k, d, d):
        raise InvalidInputError(
            f"expected weights (K,), means (K, D), covariances (K, D, D) with one K and D; "
            f"got {weights.shape}, {means.shape}, {covariances.shape}"
        )
    if k == 0:
        raise InvalidInputError("the mixture has no components (K = 0)")
    if weights.min() < 0:
        raise InvalidInputError(
            f"weights must be non-negative, got min(weights) = {weights.min():.10g}"
        )
    if abs(float(weights.sum()) - 1.0) > 1e-8:
        raise InvalidInputError(
            f"weights must sum to one (within 1e-8), got sum(weights) = {weights.sum():.10g}"
        )
    check_covariances(covariances)
    i_in = _index_array(in_idx, d, "in_idx")
    i_out = _index_array(out_idx, d, "out_idx")
    if set(i_in.tolist()) & set(i_out.tolist()):
        raise InvalidInputError(f"in_idx {in_idx!r} and out_idx {out_idx!r} overlap")
    x_in = as_finite_array(x_in, "x_in")
    if x_in.ndim == 1 and i_in.size == 1:
        x_in = x_in[:, None]
    if x_in.ndim != 2 or x_in.shape[1] != i_in.size:
        raise InvalidInputError(f"x_in must have shape (n, {i_in.size}), got {x_in.shape}")

    mu_in = means[:, i_in]  # (K, I)
    mu_out = means[:, i_out]  # (K, O)
    s_ii = covariances[:, i_in[:, None], i_in[None, :]]  # (K, I, I)
    s_oi = covariances[:, i_out[:, None], i_in[None, :]]  # (K, O, I)
    s_oo = covariances[:, i_out[:, None], i_out[None, :]]  # (K, O, O)

    chol = batched_cholesky(  # (K, I, I), lower
        s_ii,
        "a component covariance is not positive definite on the input dimensions; "
        "regularise the covariances (reg_covar) before conditioning",
    )

    # Regression matrices A_k = S_oi S_ii^-1, via two triangular solves: (K, O, I).
    # S_ii^-1 S_io = L^-T L^-1 S_io, and A = (S_ii^-1 S_io)^T since S_ii is symmetric.
    s_io = np.swapaxes(s_oi, 1, 2)  # (K, I, O)
    tmp = np.linalg.solve(chol, s_io)  # L^-1 S_io, (K, I, O)
    gain = np.swapaxes(np.linalg.solve(np.swapaxes(chol, 1, 2), tmp), 1, 2)  # (K, O, I)
    cond_cov = s_oo - gain @ s_io  # eq. 6, (K, O, O)
    cond_cov = 0.5 * (cond_cov + np.swapaxes(cond_cov, 1, 2))

    diff = x_in[None, :, :] - mu_in[:, None, :]  # (K, n, I)
    # Mahalanobis distances through the Cholesky factor: z = L^-1 diff.
    z = np.linalg.solve(chol, np.swapaxes(diff, 1, 2))  # (K, I, n)
    with np.errstate(over="ignore", invalid="ignore"):
        maha = np.einsum("kin,kin->kn", z, z)  # (K, n)
    if not np.all(np.isfinite(maha)):
        raise InvalidInputError(
            "x_in holds values so far from every component that their Mahalanobis distance "
            f"overflows (max |x_in| = {np.abs(x_in).max():.3g}); query inside the data's range"
        )
    log_det = 2.0 * np.log(np.diagonal(chol, axis1=1, axis2=2)).sum(axis=1)  # (K,)
    with np.errstate(divide="ignore"):
        log_w = np.log(weights)  # zero weights give -inf, which logsumexp handles
    log_prior = log_w[:, None] - 0.5 * (maha + log_det[:, None] + i_in.size * np.log(2 * np.pi))
    # eq. 9 in log space: alpha = exp(log_prior - logsumexp(log_prior)). Subtracting the
    # maximum keeps far-away queries (all densities underflow to 0) well defined.
    alpha = normalise(log_prior)[1].T  # (n, K)

    cond_means = mu_out[None, :, :] + np.einsum("koi,kni->nko", gain, diff)  # eq. 5, (n, K, O)
    mean = np.einsum("nk,nko->no", alpha, cond_means)  # eq. 10, (n, O)
    # Law of total covariance: sum_k alpha_k (C_k + m_k m_k^T) - mean mean^T.
    centred = cond_means - mean[:, None, :]  # (n, K, O)
    spread = np.swapaxes(alpha[:, :, None] * centred, 1, 2) @ centred  # (n, O, O)
    cov = (alpha @ cond_cov.reshape(k, -1)).reshape(-1, *cond_cov.shape[1:]) + spread
    return mean, cov
