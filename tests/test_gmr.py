"""GMR against closed forms and an independent implementation (the gmr package)."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import random_mixture
from hypothesis import given, settings
from hypothesis import strategies as st

from lfd_sim.errors import InvalidInputError
from lfd_sim.learning import gmr


@pytest.mark.parametrize("seed", range(10))
def test_mean_and_covariance_match_gmr_package(seed):
    from gmr import GMM

    rng = np.random.default_rng(seed)
    k, d = int(rng.integers(1, 7)), int(rng.integers(2, 6))
    weights, means, covs = random_mixture(rng, k, d)
    n_in = int(rng.integers(1, d))
    in_idx = np.arange(n_in)
    out_idx = np.arange(n_in, d)
    x = rng.normal(0.0, 3.0, size=(25, n_in))
    mean, cov = gmr(weights, means, covs, x, in_idx, out_idx)
    ref = GMM(n_components=k, priors=weights, means=means, covariances=covs)
    np.testing.assert_allclose(mean, ref.predict(in_idx, x), rtol=0, atol=1e-9)
    for i in range(0, 25, 6):
        ref_cov = ref.condition(in_idx, x[i]).to_mvn().covariance
        np.testing.assert_allclose(cov[i], ref_cov, rtol=0, atol=1e-9)


def test_one_component_equals_conditional_gaussian():
    rng = np.random.default_rng(3)
    _, means, covs = random_mixture(rng, 1, 4)
    mu, s = means[0], covs[0]
    x = rng.normal(size=(7, 1))
    mean, cov = gmr(np.ones(1), means, covs, x, [0], [1, 2, 3])
    expected_mean = mu[1:] + np.outer(x[:, 0] - mu[0], s[1:, 0] / s[0, 0])
    expected_cov = s[1:, 1:] - np.outer(s[1:, 0], s[0, 1:]) / s[0, 0]
    np.testing.assert_allclose(mean, expected_mean, atol=1e-12)
    for c in cov:
        np.testing.assert_allclose(c, expected_cov, atol=1e-12)


def test_far_queries_do_not_underflow():
    # Queries 1e4 standard deviations away: every density underflows to zero, yet
    # log-sum-exp keeps the weights defined (the nearest component wins).
    weights = np.array([0.5, 0.5])
    means = np.array([[0.0, 0.0], [10.0, 5.0]])
    covs = np.stack([np.eye(2) * 1e-2] * 2)
    mean, cov = gmr(weights, means, covs, np.array([[1e3], [-1e3]]), [0], [1])
    assert np.all(np.isfinite(mean)) and np.all(np.isfinite(cov))
    assert mean[0, 0] == pytest.approx(5.0) and mean[1, 0] == pytest.approx(0.0)


def test_bad_inputs_raise_project_error():
    w, m, c = random_mixture(np.random.default_rng(0), 2, 3)
    with pytest.raises(InvalidInputError, match="sum to one"):
        gmr(w * 2, m, c, np.zeros((1, 1)), [0], [1, 2])
    with pytest.raises(InvalidInputError, match="overlap"):
        gmr(w, m, c, np.zeros((1, 1)), [0], [0, 1])
    with pytest.raises(InvalidInputError, match=r"shape \(n, 1\)"):
        gmr(w, m, c, np.zeros((1, 2)), [0], [1, 2])
    with pytest.raises(InvalidInputError, match="finite"):
        gmr(w, m, c, np.array([[np.nan]]), [0], [1, 2])
    # Symmetric and positive semi-definite, but singular on the input dimension.
    v = np.array([0.0, 1.0, 1.0])
    with pytest.raises(InvalidInputError, match="positive definite on the input"):
        gmr(w, m, c * v[None, :, None] * v[None, None, :], np.zeros((1, 1)), [0], [1, 2])
    with pytest.raises(InvalidInputError, match="not symmetric"):
        gmr(w, m, c * v[None, :, None], np.zeros((1, 1)), [0], [1, 2])


@settings(max_examples=60, deadline=None)
@given(
    seed=st.integers(0, 2**31 - 1),
    k=st.integers(1, 6),
    d=st.integers(2, 5),
    n=st.integers(1, 30),
    scale=st.floats(1e-3, 1e3),
)
def test_valid_mixtures_give_finite_psd_output(seed, k, d, n, scale):
    rng = np.random.default_rng(seed)
    weights, means, covs = random_mixture(rng, k, d)
    x = rng.normal(0.0, 3.0 * scale, size=(n, 1))
    mean, cov = gmr(weights, means * scale, covs * scale**2, x, [0], list(range(1, d)))
    assert mean.shape == (n, d - 1) and cov.shape == (n, d - 1, d - 1)
    assert np.all(np.isfinite(mean))
    assert np.all(np.linalg.eigvalsh(cov) > -1e-9 * scale**2)


@settings(max_examples=40, deadline=None)
@given(st.lists(st.floats(allow_nan=True, allow_infinity=True), min_size=1, max_size=8))
def test_arbitrary_queries_never_crash_unexpectedly(values):
    w, m, c = random_mixture(np.random.default_rng(1), 2, 3)
    x = np.array(values)[:, None]
    if np.all(np.isfinite(x)) and np.abs(x).max() < 1e150:
        mean, _ = gmr(w, m, c, x, [0], [1, 2])
        assert np.all(np.isfinite(mean))
    else:
        with pytest.raises(InvalidInputError):
            gmr(w, m, c, x, [0], [1, 2])
