"""K-means + EM fits: monotone likelihood, BIC formula, validation."""

from __future__ import annotations

import numpy as np
import pytest
from sklearn.mixture import GaussianMixture

from lfd_sim.errors import InvalidInputError
from lfd_sim.learning import bic, fit_gmm, n_free_parameters, stack_time_position


def test_free_parameters_of_full_covariance_gmm():
    # D = 4: (K-1) + 4K + 10K = 15K - 1.
    assert n_free_parameters(5, 4) == 74
    assert n_free_parameters(1, 1) == 2


def test_bic_matches_scikit_learn(trembling_demos):
    # Our fit runs on standardised columns with a relative floor; scikit-learn fitted on
    # those columns by hand with the same absolute floor is the same model, and the BIC in
    # data units is its BIC plus the Jacobian term 2 m sum_j ln s_j.
    data = stack_time_position(trembling_demos.time_steps, trembling_demos.positions_mm)
    fit = fit_gmm(data, 6, random_state=0)
    scale = data.std(axis=0)
    z = (data - data.mean(axis=0)) / scale
    gm = GaussianMixture(6, covariance_type="full", reg_covar=1e-6, random_state=0).fit(z)
    jacobian = 2 * data.shape[0] * np.log(scale).sum()
    assert fit.bic == pytest.approx(gm.bic(z) + jacobian, rel=1e-10)
    assert fit.bic == pytest.approx(bic(fit.log_likelihood, 6, 4, data.shape[0]))
    np.testing.assert_allclose(fit.means, gm.means_ * scale + data.mean(axis=0), rtol=1e-8)


@pytest.mark.parametrize("k", [2, 5, 12, 21])
def test_em_log_likelihood_never_decreases(trembling_demos, k):
    data = stack_time_position(trembling_demos.time_steps, trembling_demos.positions_mm)
    # Monotonicity is EM's theorem for the likelihood itself: with reg_covar > 0 the M-step
    # maximises a regularised objective and ln L may dip by ~reg_covar per point.
    fit = fit_gmm(data, k, random_state=1, tol=0.0, max_iter=40, reg_covar=0.0)
    history = np.asarray(fit.lower_bounds)
    assert history.size == 40
    steps = np.diff(history)
    assert np.all(steps >= -1e-9 * np.abs(history[:-1])), steps.min()
    assert history[-1] > history[0]


@pytest.mark.parametrize(("k", "seed"), [(2, 0), (5, 1), (9, 2), (15, 3), (21, 4)])
def test_vectorised_em_agrees_with_scikit_learn(trembling_demos, k, seed):
    rng = np.random.default_rng(seed)
    noisy = trembling_demos.positions_mm + rng.normal(0.0, 2.0, trembling_demos.positions.shape)
    data = stack_time_position(trembling_demos.time_steps, noisy)
    ours = fit_gmm(data, k, random_state=seed)
    ref = fit_gmm(data, k, random_state=seed, backend="sklearn")
    assert ours.n_iter == ref.n_iter and ours.converged == ref.converged
    np.testing.assert_allclose(ours.weights, ref.weights, rtol=1e-7, atol=1e-12)
    np.testing.assert_allclose(ours.means, ref.means, rtol=1e-8, atol=1e-8)
    scale = np.abs(ref.covariances).max()
    np.testing.assert_allclose(ours.covariances, ref.covariances, rtol=0, atol=1e-8 * scale)
    assert ours.log_likelihood == pytest.approx(ref.log_likelihood, rel=1e-10)
    assert ours.bic == pytest.approx(ref.bic, rel=1e-10)


def test_k_validation():
    data = np.random.default_rng(0).normal(size=(10, 4))
    with pytest.raises(InvalidInputError, match=">= 2"):
        fit_gmm(data, 1, random_state=0)
    with pytest.raises(InvalidInputError, match="exceeds the number of points"):
        fit_gmm(data, 11, random_state=0)


def test_planar_and_constant_demos_still_fit():
    t = np.arange(200.0)
    planar = np.stack([t, np.sin(t / 30) * 50, np.zeros(200), np.zeros(200)], axis=1)
    for backend in ("numpy", "sklearn"):
        fit = fit_gmm(np.vstack([planar] * 3), 4, random_state=0, backend=backend)
        assert np.isfinite(fit.bic) and np.all(np.linalg.eigvalsh(fit.covariances) > 0)
