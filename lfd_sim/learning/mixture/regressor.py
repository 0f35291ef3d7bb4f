"""A scikit-learn regressor: a joint GMM over (X, Y) conditioned on X by GMR."""

from __future__ import annotations

from numbers import Integral, Real
from typing import Any

import numpy as np
from sklearn.base import BaseEstimator, RegressorMixin
from sklearn.mixture import GaussianMixture
from sklearn.utils._param_validation import Interval
from sklearn.utils.validation import check_is_fitted, validate_data

from lfd_sim.learning.mixture.gmm import DEFAULT_REG_COVAR, bic
from lfd_sim.learning.mixture.gmr import gmr
from lfd_sim.learning.threads import single_threaded


class GaussianMixtureRegressor(RegressorMixin, BaseEstimator):
    """Gaussian mixture regression as a scikit-learn estimator.

    ``fit`` learns a full-covariance GMM on the stacked data [X, Y] by K-means + EM;
    ``predict`` conditions it on X (paper eq. 3-10).

    Args:
        n_components: Number of Gaussian components K.
        reg_covar: Relative variance floor: column j's covariance diagonal gets
            ``reg_covar * var_j`` (fits are unit-equivariant, see :mod:`.gmm`).
        max_iter: EM iterations at most.
        tol: EM convergence threshold on the mean log-likelihood per point.
        random_state: Seed for the K-means initialisation (int, Generator-free: an
            int or ``None`` as in scikit-learn; ``None`` means nondeterministic).

    Attributes:
        weights_: Mixing weights, shape (K,).
        means_: Joint means, shape (K, n_features_in_ + n_outputs_).
        covariances_: Joint covariances, shape (K, D, D).
        bic_: BIC of the training data (eq. 20), in the data's units.
        n_features_in_: Number of input features.
        n_outputs_: Number of regressed outputs.
        n_iter_: EM iterations run.
        converged_: Whether EM met its tolerance.
    """

    _parameter_constraints: dict = {  # noqa: RUF012 (scikit-learn's declared contract)
        "n_components": [Interval(Integral, 1, None, closed="left")],
        "reg_covar": [Interval(Real, 0.0, None, closed="left")],
        "max_iter": [Interval(Integral, 1, None, closed="left")],
        "tol": [Interval(Real, 0.0, None, closed="left")],
        "random_state": ["random_state"],
    }

    def __init__(
        self,
        n_components: int = 2,
        *,
        reg_covar: float = DEFAULT_REG_COVAR,
        max_iter: int = 200,
        tol: float = 1e-3,
        random_state: int | None = None,
    ) -> None:
        self.n_components = n_components
        self.reg_covar = reg_covar
        self.max_iter = max_iter
        self.tol = tol
        self.random_state = random_state

    def fit(self, X: np.ndarray, y: np.ndarray) -> GaussianMixtureRegressor:
        """Fit the joint GMM.

        Args:
            X: Inputs, shape (n_samples, n_features).
            y: Outputs, shape (n_samples,) or (n_samples, n_outputs).

        Returns:
            self.
        """
        self._validate_params()
        X, y = validate_data(self, X, y, multi_output=True, y_numeric=True, dtype=np.float64)
        self._y_1d = y.ndim == 1
        y2 = y.reshape(-1, 1) if self._y_1d else y
        joint = np.hstack([X, y2])
        gm = GaussianMixture(
            n_components=self.n_components,
            covariance_type="full",
            init_params="kmeans",
            reg_covar=self.reg_covar,
            max_iter=self.max_iter,
            tol=self.tol,
            random_state=self.random_state,
        )
        with single_threaded():  # small fits: one native thread is faster (threads.py)
            gm.fit(joint)
            score = gm.score(joint)
        self.weights_ = gm.weights_
        self.means_ = gm.means_
        self.covariances_ = gm.covariances_
        self.n_outputs_ = y2.shape[1]
        m, d = joint.shape
        self.bic_ = float(bic(score * m, self.n_components, d, m))
        self.converged_ = bool(gm.converged_)
        self.n_iter_ = int(gm.n_iter_)
        return self

    def predict(
        self, X: np.ndarray, return_cov: bool = False
    ) -> np.ndarray | tuple[np.ndarray, np.ndarray]:
        """Conditional mean (and covariance) of y given X.

        Args:
            X: Inputs, shape (n_samples, n_features_in_).
            return_cov: Also return the conditional covariance.

        Returns:
            mean, shape (n_samples,) if fitted on 1-D y else (n_samples, n_outputs_);
            with ``return_cov`` also cov, shape (n_samples, n_outputs_, n_outputs_).
        """
        check_is_fitted(self)
        X = validate_data(self, X, reset=False, dtype=np.float64)
        d_in = self.n_features_in_
        in_idx = np.arange(d_in)
        out_idx = np.arange(d_in, d_in + self.n_outputs_)
        mean, cov = gmr(self.weights_, self.means_, self.covariances_, X, in_idx, out_idx)
        if self._y_1d:
            mean = mean[:, 0]
        return (mean, cov) if return_cov else mean

    def __sklearn_tags__(self) -> Any:  # sklearn.utils.Tags (scikit-learn >= 1.6)
        tags = super().__sklearn_tags__()
        tags.target_tags.multi_output = True
        tags.target_tags.single_output = True
        return tags
