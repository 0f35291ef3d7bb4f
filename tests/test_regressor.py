"""GaussianMixtureRegressor honours scikit-learn's estimator contract."""

from __future__ import annotations

import numpy as np
from sklearn.utils.estimator_checks import parametrize_with_checks

from lfd_sim.learning import GaussianMixtureRegressor, gmr


# All checks run; none is skipped. (pandas-based checks skip themselves when pandas is
# not installed, and the array-API check when SCIPY_ARRAY_API is unset.)
@parametrize_with_checks([GaussianMixtureRegressor(), GaussianMixtureRegressor(n_components=3)])
def test_sklearn_compatible_estimator(estimator, check):
    check(estimator)


def test_predict_returns_the_gmr_of_its_fitted_mixture():
    rng = np.random.default_rng(0)
    x = np.linspace(0, 10, 300)[:, None]
    y = np.column_stack([np.sin(x[:, 0]), np.cos(x[:, 0])]) + rng.normal(0, 0.05, (300, 2))
    reg = GaussianMixtureRegressor(n_components=8, random_state=0).fit(x, y)
    mean, cov = reg.predict(x, return_cov=True)
    ref_mean, ref_cov = gmr(reg.weights_, reg.means_, reg.covariances_, x, [0], [1, 2])
    np.testing.assert_array_equal(mean, ref_mean)
    np.testing.assert_array_equal(cov, ref_cov)
    assert reg.score(x, y) > 0.95
    assert np.isfinite(reg.bic_)
