"""A Dirichlet-process GMM that chooses its own K: scikit-learn's variational
``BayesianGaussianMixture``, then GMR and the cut-in, as a model-selection baseline.

No criterion and no search: the mixture is fitted once with the case's ``k_max``
components under a Dirichlet-process (stick-breaking) prior on the weights, which drives
the weights of components the data do not need towards zero. K is the number of
components whose posterior weight exceeds :data:`WEIGHT_THRESHOLD`; the path is the
Gaussian mixture regression of (x, y, z) on phase over those components (their weights
renormalised), with their posterior mean locations and covariances, then the same
B-spline cut-in at the grasp as the GMR methods.

Hyper-parameters, stated before any cell was run and the same on every case:

- the weight concentration prior: scikit-learn's default, 1 / n_components;
- the other priors (mean, precision, degrees of freedom): scikit-learn's defaults, which
  are set from the data;
- :data:`WEIGHT_THRESHOLD` = 0.01: a component is kept when it carries at least 1 % of
  the points (10 of the 1,000 points of five demonstrations of 200 steps): ten times
  the weight the prior leaves an unused component on these data (~0.001);
- :data:`MAX_ITER` = 500 variational iterations at most (tolerance 1e-3, the default),
  k-means initialisation, one seed per cell.

Columns are standardised before fitting (phase in [0, 1], positions in [mm], each minus
its mean over the points, over its standard deviation), as for ``gmr-bic``.
Units: positions in [m] in and out.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np
from sklearn.exceptions import ConvergenceWarning
from sklearn.mixture import BayesianGaussianMixture

from lfd_sim.errors import InvalidInputError
from lfd_sim.learning import DemonstrationSet, gmr

#: A component counts (and enters the GMR) when its posterior weight exceeds this.
WEIGHT_THRESHOLD = 0.01
#: Variational iterations at most.
MAX_ITER = 500


@dataclass(frozen=True, eq=False)
class DPGMMPolicy:
    """The variational mixture's GMR path.

    Attributes:
        path_m: The GMR path (conditional mean at T phases), shape (T, 3), in [m].
        n_components: K, the components above :data:`WEIGHT_THRESHOLD`.
        weights: Every component's posterior weight, shape (k_max,), summing to one.
        converged: Whether the variational inference met its tolerance.
    """

    path_m: np.ndarray
    n_components: int
    weights: np.ndarray
    converged: bool

    def reproduce(self) -> np.ndarray:
        """The GMR path from the demonstrations' own start, shape (T, 3), in [m]."""
        return np.array(self.path_m)


def fit_dp_gmm(demos: DemonstrationSet, k_max: int, seed: int) -> DPGMMPolicy:
    """Fit the Dirichlet-process GMM with ``k_max`` components; regress position on phase.

    Args:
        demos: Demonstrations resampled to T points, shape (n, T, 3), in [m].
        k_max: The mixture's number of components (the case's upper K).
        seed: Seed of the k-means initialisation.

    Raises:
        InvalidInputError: ``k_max`` < 2 or above the number of points, or no component
            above the threshold.
    """
    if not isinstance(demos, DemonstrationSet):
        raise InvalidInputError(f"demos must be a DemonstrationSet, got {type(demos).__name__}")
    n_demos, n_steps, _ = demos.positions.shape
    if not 2 <= int(k_max) <= n_demos * n_steps:
        raise InvalidInputError(f"k_max must lie in [2, {n_demos * n_steps}], got {k_max}")
    phase = np.linspace(0.0, 1.0, n_steps)
    data = np.column_stack([np.tile(phase, n_demos), demos.positions_mm.reshape(-1, 3)])
    centre, scale = data.mean(axis=0), data.std(axis=0)
    # A constant column (planar demos) has no density: it is held at its constant.
    scale = np.where(scale > 1e-12 * max(1.0, float(np.abs(centre).max())), scale, 0.0)
    varying = np.flatnonzero(scale > 0)
    if varying[0] != 0:
        raise InvalidInputError("the demonstrations' phase column does not vary")
    standard = (data[:, varying] - centre[varying]) / scale[varying]
    model = BayesianGaussianMixture(
        n_components=int(k_max),
        covariance_type="full",
        weight_concentration_prior_type="dirichlet_process",
        max_iter=MAX_ITER,
        init_params="kmeans",
        random_state=np.random.RandomState(seed),
    )
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ConvergenceWarning)
        model.fit(standard)
    weights = np.asarray(model.weights_, dtype=np.float64)
    kept = np.flatnonzero(weights > WEIGHT_THRESHOLD)
    if kept.size == 0:
        raise InvalidInputError(f"no component's weight exceeds {WEIGHT_THRESHOLD}")
    query = ((phase - centre[0]) / scale[0])[:, None]
    predicted, _ = gmr(
        weights[kept] / weights[kept].sum(),
        np.asarray(model.means_)[kept],
        np.asarray(model.covariances_)[kept],
        query,
        [0],
        list(range(1, varying.size)),
    )
    path_mm = np.tile(centre[1:], (n_steps, 1))
    outputs = varying[1:]
    path_mm[:, outputs - 1] = predicted * scale[outputs] + centre[outputs]
    return DPGMMPolicy(
        path_m=path_mm / 1000.0,
        n_components=int(kept.size),
        weights=weights,
        converged=bool(model.converged_),
    )
