"""Criteria in closed form, and the deterministic memoised index evaluator."""

from __future__ import annotations

import numpy as np
import pytest

from lfd_sim.errors import InvalidInputError, SearchSpaceError
from lfd_sim.learning import (
    ClearanceFunction,
    DemonstrationSet,
    IndexEvaluator,
    SearchSpace,
    Sphere,
    criterion_value,
    eudis,
    make_objective,
    scaling_factor,
)

SMALL = SearchSpace(mu_noise=[0.0, 0.5], sigma_noise=[0.0, 2.0], n_components=[2, 3, 4])


def test_eudis_closed_form():
    path = np.zeros((4, 3))
    demos = np.zeros((2, 4, 3))
    demos[0, :, 0] = 3.0
    demos[1, :, 1] = 4.0
    assert eudis(path, demos) == pytest.approx(4 * 3.0 + 4 * 4.0)


def test_ibe_and_sf():
    assert scaling_factor([1.0, 3.0], [10.0, 20.0]) == pytest.approx(0.2)
    assert criterion_value("ibe", 3, 100.0, 7.0, sf=2.0) == pytest.approx(np.log(3) * 50 + 7)
    assert criterion_value("lnk-bic", 3, 100.0, 7.0) == pytest.approx(np.log(3) * 100)
    with pytest.raises(InvalidInputError, match="registered criteria"):
        criterion_value("aicc", 3, 1.0, 1.0)
    with pytest.raises(InvalidInputError, match="undefined"):
        scaling_factor([1.0, 2.0], [5.0, 5.0])


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"mu_noise": [], "sigma_noise": [1.0], "n_components": [2]}, "empty"),
        ({"mu_noise": [0.0], "sigma_noise": [-1.0], "n_components": [2]}, ">= 0 mm"),
        ({"mu_noise": [0.0], "sigma_noise": [1.0], "n_components": [1, 2]}, ">= 2"),
        ({"mu_noise": [0.0], "sigma_noise": [1.0], "n_components": [2.5]}, "integers"),
        ({"mu_noise": [np.nan], "sigma_noise": [1.0], "n_components": [2]}, "finite"),
    ],
)
def test_bad_search_spaces_raise(kwargs, match):
    with pytest.raises(SearchSpaceError, match=match):
        SearchSpace(**kwargs)


def test_k_above_number_of_points_is_refused():
    demos = DemonstrationSet.from_positions(np.random.default_rng(0).normal(size=(2, 3, 3)))
    with pytest.raises(InvalidInputError, match="exceeds the number of points"):
        IndexEvaluator(demos, SearchSpace([0.0], [1.0], [2, 7]), seed=0)


def test_evaluation_is_bit_identical_and_order_independent(trembling_demos):
    a = IndexEvaluator(trembling_demos, SMALL, seed=11)
    b = IndexEvaluator(trembling_demos, SMALL, seed=11)
    forward = a.evaluate_all()
    backward = [b.evaluate(i) for i in reversed(list(SMALL.indices()))][::-1]
    for x, y in zip(forward, backward, strict=True):
        assert x.bic == y.bic and x.eudis == y.eudis
        assert np.array_equal(x.path_mm, y.path_mm)
    c = IndexEvaluator(trembling_demos, SMALL, seed=11)
    parallel = c.evaluate_all(n_jobs=2)
    assert [e.bic for e in parallel] == [e.bic for e in forward]


def test_different_seeds_draw_different_noise(trembling_demos):
    a = IndexEvaluator(trembling_demos, SMALL, seed=1).noisy_demos((0, 1, 0))
    b = IndexEvaluator(trembling_demos, SMALL, seed=2).noisy_demos((0, 1, 0))
    assert not np.array_equal(a, b)
    # The same noise level shares its draw across K: BIC compares fits of the same data.
    ev = IndexEvaluator(trembling_demos, SMALL, seed=1)
    assert np.array_equal(ev.noisy_demos((0, 1, 0)), ev.noisy_demos((0, 1, 2)))


def test_memoisation_counts_distinct_indices(trembling_demos):
    ev = IndexEvaluator(trembling_demos, SMALL, seed=0)
    obj = make_objective(ev, "ibe", mode="lazy", rng=0, sf_sample=3, max_evaluations=5)
    assert obj.n_evaluations == 3
    for idx in [(0, 0, 0), (0, 0, 0), (1, 1, 2)]:
        obj(idx)
    assert obj.n_evaluations <= 5 and ev.n_computed == obj.n_evaluations
    eager = make_objective(ev, "ibe", mode="eager", rng=0)
    assert eager.n_evaluations == SMALL.size and ev.n_computed == SMALL.size


def test_constrained_ibe_marks_close_paths_infeasible(trembling_demos):
    # A sphere sitting on the demonstrated path: every path is closer than theta.
    centre = trembling_demos.positions[0, 100]
    clearance = ClearanceFunction((Sphere(centre, 0.01),))
    ev = IndexEvaluator(trembling_demos, SMALL, seed=0, clearance=clearance)
    obj = make_objective(ev, "ibe", mode="eager", rng=0, theta=0.05)
    assert all(np.isinf(obj(i)) for i in SMALL.indices())
    loose = make_objective(ev, "ibe", mode="eager", rng=0, theta=-1.0)
    assert all(np.isfinite(loose(i)) for i in SMALL.indices())


def test_degenerate_planar_demos_fit():
    t = np.linspace(0, 1, 50)
    planar = np.stack(
        [np.column_stack([t, 0.1 * np.sin(3 * t) + 0.001 * i, np.zeros(50)]) for i in range(3)]
    )
    ev = IndexEvaluator(DemonstrationSet.from_positions(planar), SMALL, seed=0)
    for e in ev.evaluate_all():
        assert np.isfinite(e.bic) and np.isfinite(e.eudis)


def test_noise_free_indices_are_one_fit_shifted_by_mu(trembling_demos):
    # sigma = 0: every mu's data is the noise-free data shifted by mu, and the fit
    # commutes with the shift: one fit per K serves every mu (and every evaluator).
    from lfd_sim.learning import fit_gmm, stack_time_position

    shared: dict = {}
    ev = IndexEvaluator(trembling_demos, SMALL, seed=3, noise_free_fits=shared)
    at_zero, shifted = ev.evaluate((0, 0, 1)), ev.evaluate((1, 0, 1))
    assert set(shared) == {3}  # one fit, K = 3, for both mu
    np.testing.assert_allclose(shifted.path_mm, at_zero.path_mm + 0.5, rtol=0, atol=1e-9)
    assert shifted.bic == at_zero.bic
    # It is the fit of the shifted data itself (same K-means seed), up to rounding.
    data = stack_time_position(trembling_demos.time_steps, trembling_demos.positions_mm + 0.5)
    seed = int(
        np.random.SeedSequence(ev.root_seed.entropy, spawn_key=(2, 3)).generate_state(1)[0]
        % (2**31 - 1)
    )
    direct = fit_gmm(data, 3, random_state=seed)
    assert shifted.bic == pytest.approx(direct.bic, rel=1e-10)
    np.testing.assert_allclose(shifted.gmm_means, direct.means, rtol=1e-8, atol=1e-8)
    # Another evaluator of the same demos and seed (a noise-free method's) reuses it.
    other = IndexEvaluator(
        trembling_demos, SearchSpace([0.0], [0.0], [2, 3]), seed=3, noise_free_fits=shared
    )
    assert other.evaluate((0, 0, 1)).bic == at_zero.bic and set(shared) == {3}
    # Noisy indices are fitted on their own draws.
    assert ev.evaluate((1, 1, 1)).bic != shifted.bic
