"""The ProMP and gmr-bic baselines: closed forms, invariances, and as methods through the
physics with their held-out errors."""

from __future__ import annotations

import math

import numpy as np
import pytest
from conftest import narrow_k

from lfd_sim.baselines.gmr_bic import fit_gmr_bic, gmm_parameters, stopped_scan
from lfd_sim.baselines.promp import fit_promp
from lfd_sim.bench import METHODS, run_group
from lfd_sim.bench.runner import trace_group
from lfd_sim.errors import InvalidInputError
from lfd_sim.learning import DemonstrationSet
from lfd_sim.sim import load_case


def test_promp_mean_follows_the_demos_and_its_condition_passes_the_start(trembling_demos):
    policy = fit_promp(trembling_demos)
    mean = trembling_demos.positions.mean(axis=0)
    # 20 basis functions per axis smooth the tremor a mean keeps: within a few mm.
    assert np.abs(policy.reproduce() - mean).max() < 0.005
    start = mean[0] + np.array([0.0, 0.01, 0.0])
    adapted = policy.adapt(start)
    np.testing.assert_array_equal(adapted[0], start)
    assert adapted.shape == mean.shape
    # Conditioning on the distribution's own mean start leaves the mean path (resampled
    # evenly in length) where it was.
    own = policy.adapt(policy.reproduce()[0])
    assert np.abs(own[-1] - policy.reproduce()[-1]).max() < 1e-6
    again = fit_promp(trembling_demos)
    np.testing.assert_array_equal(again.adapt(start), adapted)
    with pytest.raises(InvalidInputError, match="n_weights_per_dim"):
        fit_promp(trembling_demos, n_weights_per_dim=1)


def _line_demos(rng: np.random.Generator) -> DemonstrationSet:
    """Demos on one straight line in time with Gaussian scatter: one Gaussian in (t, x)."""
    t = np.linspace(0.0, 1.0, 60)
    base = np.column_stack([0.2 + 0.3 * t, -0.1 + 0.1 * t, 0.1 + 0.05 * t])
    positions = base[None] + rng.normal(0.0, 0.004, size=(4, 60, 3))
    return DemonstrationSet(positions, np.ones(4))


def test_gmr_bic_with_one_component_is_the_gaussian_and_linear_regression():
    demos = _line_demos(np.random.default_rng(3))
    policy = fit_gmr_bic(demos, (1,), seed=0)
    n, steps, _ = demos.positions.shape
    t = np.tile(np.linspace(0.0, 1.0, steps), n)
    data = np.column_stack([t, demos.positions_mm.reshape(-1, 3)])
    z = (data - data.mean(axis=0)) / data.std(axis=0)
    # The maximum-likelihood Gaussian: sample mean, biased covariance.
    cov = np.cov(z.T, bias=True)
    _, logdet = np.linalg.slogdet(cov)
    log_likelihood = -0.5 * len(z) * (4 * math.log(2 * math.pi) + logdet + 4)
    bic = -2.0 * log_likelihood + gmm_parameters(1) * math.log(len(z))
    assert policy.n_components == 1 and gmm_parameters(1) == 14
    assert policy.bic == pytest.approx(bic, rel=1e-6)
    # GMR with one component is the least-squares line of each position on t.
    phase = np.linspace(0.0, 1.0, steps)
    for axis in range(3):
        slope, intercept = np.polyfit(t, demos.positions[:, :, axis].ravel(), 1)
        np.testing.assert_allclose(policy.path_m[:, axis], intercept + slope * phase, atol=1e-6)


def test_gmr_bic_chooses_the_least_bic_and_does_not_depend_on_the_unit(trembling_demos):
    ks = range(2, 9)
    policy = fit_gmr_bic(trembling_demos, ks, seed=5)
    fitted = {k: v for k, v in policy.bic_by_k.items() if v is not None}
    assert policy.n_components == min(fitted, key=lambda k: fitted[k])
    assert set(policy.bic_by_k) == set(ks) and policy.failed_fits == len(ks) - len(fitted)
    scaled = DemonstrationSet(trembling_demos.positions * 100.0, trembling_demos.durations)
    other = fit_gmr_bic(scaled, ks, seed=5)
    assert other.n_components == policy.n_components
    np.testing.assert_allclose(other.path_m, policy.path_m * 100.0, rtol=1e-6, atol=1e-9)
    with pytest.raises(InvalidInputError, match="K must lie"):
        fit_gmr_bic(trembling_demos, (), seed=0)


@pytest.mark.parametrize("patience", [1, 2, 3])
def test_a_stopped_scan_is_the_full_scan_s_prefix_and_keeps_its_least_bic(
    trembling_demos, patience
):
    ks = range(2, 12)
    full = fit_gmr_bic(trembling_demos, ks, seed=5)
    stopped = fit_gmr_bic(trembling_demos, ks, seed=5, patience=patience)
    fitted = list(stopped.bic_by_k)
    assert fitted == list(ks)[: len(fitted)]  # a prefix, in order
    assert all(stopped.bic_by_k[k] == full.bic_by_k[k] for k in fitted)  # bit for bit
    # It stopped only after `patience` Ks in a row without a new least BIC, or at the end.
    best_at = fitted.index(stopped.n_components)
    assert len(fitted) == len(ks) or len(fitted) - 1 - best_at == patience
    prefix = {k: v for k, v in stopped.bic_by_k.items() if v is not None}
    assert stopped.n_components == min(prefix, key=lambda k: prefix[k])
    # The rule read off the full scan (lfd-sim perf gmr-bic) is the fit's own.
    assert stopped_scan(full.bic_by_k, patience) == (stopped.n_components, fitted)
    if full.n_components in fitted:
        assert stopped.n_components == full.n_components
        np.testing.assert_array_equal(stopped.path_m, full.path_m)
    with pytest.raises(InvalidInputError, match="patience must be an integer >= 1"):
        fit_gmr_bic(trembling_demos, ks, seed=5, patience=0)


@pytest.fixture(scope="module")
def case1_traced():
    case = narrow_k(load_case("case1_conveyor"))
    return trace_group(case, 0, [METHODS[m] for m in ("promp", "gmr-bic", "mean-demo")])


def test_promp_and_gmr_bic_run_through_the_physics_with_held_out_errors(case1_traced):
    case = narrow_k(load_case("case1_conveyor"))
    for (result, trace), name in zip(case1_traced, ("promp", "gmr-bic", "mean-demo"), strict=True):
        assert result.method == name and result.learning["learner"] == name
        assert result.reason != "error", result.detail
        assert trace.adapted is not None
        # The commanded carry starts at the grasp, not at a held-out demo's start: the
        # held-out reproductions leave the trace as the test episode made it.
        carry = trace.outcome.target[[p == "carry" for p in trace.outcome.phase]]
        if result.reason == "unreachable":
            # The IK refused the path before the carry (promp on the calibrated demos:
            # its conditioned path runs out of reach, README): nothing was carried.
            assert carry.size == 0, name
        else:
            np.testing.assert_allclose(trace.adapted[0], carry[0], atol=1e-4)
        assert result.metrics["heldout_demos"] == 2
        assert 0.0 < result.metrics["heldout_dtw_mm"] <= result.metrics["heldout_frechet_mm"]
    k = case1_traced[1][0].learning["n_components"]
    assert case.search.k_min <= k <= case.search.k_max


def test_held_out_demos_change_no_other_number():
    # The same group with and without the held-out errors' keys: identical otherwise,
    # and the held-out errors do not depend on the group either.
    case = narrow_k(load_case("case4_moving_conveyor"))
    together = run_group(case, 2, [METHODS[m] for m in ("bic", "promp", "gmr-bic")])
    for result in together[1:]:
        (alone,) = run_group(case, 2, [METHODS[result.method]])
        assert (alone.success, alone.reason, alone.learning) == (
            result.success,
            result.reason,
            result.learning,
        )
        wall = "wall_time_s"
        assert {k: v for k, v in alone.metrics.items() if k != wall} == {
            k: v for k, v in result.metrics.items() if k != wall
        }
