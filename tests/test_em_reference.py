"""The component-major EM against the point-major EM it replaced (tests/reference/)."""

from __future__ import annotations

import numpy as np
from reference import em_point_major as reference

from lfd_sim.learning.mixture import _em


def _mixture(rng: np.random.Generator) -> tuple[np.ndarray, int]:
    """A random full-covariance mixture sample (m, D) and a K to fit it with."""
    d = int(rng.integers(1, 5))
    true_k = int(rng.integers(1, 8))
    m = int(rng.integers(60, 900))
    labels = rng.integers(0, true_k, m)
    means = rng.normal(size=(true_k, d)) * rng.uniform(1.0, 6.0)
    factors = rng.normal(size=(true_k, d, d)) * rng.uniform(0.1, 1.5)
    x = means[labels] + np.einsum("mde,me->md", factors[labels], rng.normal(size=(m, d)))
    x = x * rng.uniform(0.01, 500.0, size=d) + rng.normal(size=d) * 100.0  # any units
    return x, int(rng.integers(2, min(22, m // 3)))


def test_same_fit_as_the_reference_on_300_random_mixtures() -> None:
    rng = np.random.default_rng(2026)
    for case in range(300):
        x, k = _mixture(rng)
        kw = {"random_state": case, "reg_covar": 1e-6, "max_iter": 200, "tol": 1e-3}
        new, ref = _em.fit_em(x, k, **kw), reference.fit_em(x, k, **kw)
        # The same algorithm from the same K-means partition: the same iterations, and
        # a log-likelihood within 1e-6 relative (rounding of sums in another order).
        assert new.n_iter == ref.n_iter and new.converged == ref.converged, case
        ll, ll_ref = new.mean_log_likelihood, ref.mean_log_likelihood
        assert abs(ll - ll_ref) <= 1e-6 * abs(ll_ref), (case, ll, ll_ref)
        np.testing.assert_allclose(new.weights, ref.weights, rtol=1e-6, atol=1e-9)


def test_e_step_equals_the_point_major_layout() -> None:
    rng = np.random.default_rng(4)
    x = rng.normal(size=(500, 4))
    resp = rng.dirichlet(np.ones(9), size=500)
    nk, means, covs = reference.m_step(x, reference.outer_products(x), resp, 1e-6)
    weights, prec = nk / nk.sum(), reference.precision_cholesky(covs)
    old_norm, old_resp = reference.normalise(reference.weighted_log_prob(x, weights, means, prec))
    new_norm, new_resp = _em.normalise(
        _em.weighted_log_prob(_em.augmented(x.T), weights, means, prec)
    )
    np.testing.assert_allclose(new_norm, old_norm, rtol=1e-13)
    np.testing.assert_allclose(new_resp.T, old_resp, rtol=1e-11, atol=1e-15)
    new_m = _em.m_step(x, _em.outer_products(x), np.ascontiguousarray(resp.T), 1e-6)
    for a, b in zip(new_m, (nk, means, covs), strict=True):
        np.testing.assert_allclose(a, b, rtol=1e-12, atol=1e-14)
