"""The model-selection baselines beside the information criteria: AIC, the
Dirichlet-process GMM and K by cross-validated likelihood, against closed forms,
independent references and data of known structure."""

from __future__ import annotations

import numpy as np
import pytest
from sklearn.mixture import GaussianMixture

from lfd_sim.baselines.cv_likelihood import evaluated_ks, fit_cv_likelihood, log_density
from lfd_sim.baselines.dp_gmm import WEIGHT_THRESHOLD, fit_dp_gmm
from lfd_sim.bench.methods import FULL_SUITE_ONLY, METHODS
from lfd_sim.errors import InvalidInputError
from lfd_sim.learning import DemonstrationSet, budget, criterion_value, fit_gmm, n_free_parameters

#: Three plateaus of the tcp in time, 67 + 67 + 66 steps: (t, x, y, z) holds three
#: well-separated groups of points, the structure a K-chooser should find.
LEVELS_M = np.array([[0.0, 0.0, 0.0], [0.2, 0.1, 0.0], [0.4, 0.0, 0.1]])


def _plateaus(seed: int, n: int = 5, t: int = 200) -> DemonstrationSet:
    rng = np.random.default_rng(seed)
    segment = np.repeat(np.arange(3), [67, 67, t - 134])
    demos = np.stack([LEVELS_M[segment] + rng.normal(0.0, 0.002, (t, 3)) for _ in range(n)])
    return DemonstrationSet(demos, np.full(n, 5.0))


def test_aic_is_akaikes_closed_form_and_never_picks_a_smaller_k_than_bic():
    rng = np.random.default_rng(3)
    centres = np.array([[0, 0, 0, 0], [8, 0, 0, 0], [0, 8, 0, 0]], dtype=float)
    data = np.vstack([c + rng.normal(0, 1, (300, 4)) for c in centres])
    fits = {k: fit_gmm(data, k, random_state=0) for k in range(1 + 1, 8)}
    aic = {}
    for k, f in fits.items():
        aic[k] = criterion_value("aic", k, f.bic, 0.0, log_likelihood=f.log_likelihood)
        assert aic[k] == pytest.approx(-2 * f.log_likelihood + 2 * n_free_parameters(k, 4))
        # AIC - BIC = -p (ln n - 2): the same fits, a lighter penalty.
        assert aic[k] - f.bic == pytest.approx(-n_free_parameters(k, 4) * (np.log(900) - 2))
    bic_k = min(fits, key=lambda k: fits[k].bic)
    assert bic_k == 3  # the mixture's own K
    assert min(aic, key=aic.get) >= bic_k
    # Without a log-likelihood the plain-number form has no AIC to give.
    assert np.isnan(criterion_value("aic", 3, 1.0, 1.0))


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_the_dirichlet_process_gmm_finds_the_three_plateaus(seed):
    policy = fit_dp_gmm(_plateaus(seed), k_max=20, seed=seed)
    # Stated tolerance: three groups, K in 3..4 (a plateau is uniform in time, which a
    # Gaussian may split once).
    assert 3 <= policy.n_components <= 4
    assert policy.n_components == int(np.sum(policy.weights > WEIGHT_THRESHOLD))
    assert policy.weights.shape == (20,) and policy.weights.sum() == pytest.approx(1.0)
    # Its GMR path holds each plateau in the plateau's middle.
    path = policy.reproduce()
    for step, level in ((33, 0), (100, 1), (166, 2)):
        assert np.linalg.norm(path[step] - LEVELS_M[level]) < 0.01


def test_the_held_out_density_is_scikit_learns_for_the_same_mixture():
    rng = np.random.default_rng(1)
    data = np.vstack([rng.normal(0, 1, (200, 4)), rng.normal(5, 2, (200, 4))])
    gmm = fit_gmm(data, 2, random_state=0)
    reference = GaussianMixture(2, covariance_type="full")
    reference.weights_, reference.means_ = gmm.weights, gmm.means
    reference.covariances_ = gmm.covariances
    reference.precisions_cholesky_ = np.linalg.cholesky(np.linalg.inv(gmm.covariances))
    points = rng.normal(2, 2, (50, 4))
    assert log_density(gmm, points) == pytest.approx(reference.score_samples(points).sum())


def test_the_budget_rule_spreads_its_ks_over_the_range_with_both_ends():
    ks = evaluated_ks(range(2, 61))
    assert len(ks) == budget(59) and ks[0] == 2 and ks[-1] == 60
    assert list(ks) == sorted(set(ks))
    assert evaluated_ks(range(2, 12)) == tuple(range(2, 12))  # a small range: every K
    with pytest.raises(InvalidInputError):
        evaluated_ks(())


def test_cross_validation_keeps_the_k_of_the_best_held_out_likelihood():
    demos = _plateaus(0)
    policy = fit_cv_likelihood(demos, range(2, 12), seed=0)
    scores = policy.heldout_log_likelihood
    assert policy.n_components == max(scores, key=scores.get)
    # Fewer components than plateaus predict a left-out demonstration worse.
    assert policy.n_components >= 3 and scores[2] < scores[3]
    # One fold recomputed by hand: fit on demos 1-4, score demo 0.
    steps = np.arange(200.0)[:, None]
    columns = [np.hstack([steps, d]) for d in demos.positions_mm]
    fold = log_density(fit_gmm(np.vstack(columns[1:]), 3, random_state=0), columns[0])
    others = sum(
        log_density(
            fit_gmm(np.vstack(columns[:i] + columns[i + 1 :]), 3, random_state=0), columns[i]
        )
        for i in range(1, 5)
    )
    assert scores[3] == pytest.approx(fold + others, rel=1e-12)


def test_the_costly_baselines_run_in_the_full_suite_on_stated_seeds():
    # cv-ll's refits cost it a place in the other suites; dp-gmm and aic run everywhere.
    assert "cv-ll" in FULL_SUITE_ONLY and not {"dp-gmm", "aic"} & set(FULL_SUITE_ONLY)
    assert METHODS["cv-ll"].max_seeds == 10 and METHODS["dp-gmm"].max_seeds is None
    assert METHODS["aic"].space is not None and not METHODS["aic"].noise  # like bic
