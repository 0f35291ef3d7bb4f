"""Demonstration sets (validation, resampling) and the Gaussian noise strategy."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from lfd_sim.errors import DemonstrationError, InvalidInputError
from lfd_sim.learning import DemonstrationSet, NoiseStrategy


def test_resampling_keeps_ends_and_is_linear_in_time():
    a = np.column_stack([np.linspace(0, 1, 11), np.zeros(11), np.zeros(11)])
    b = np.column_stack([np.linspace(0, 2, 31), np.ones(31), np.zeros(31)])
    demos = DemonstrationSet.from_recordings([a, b], n_points=5)
    assert demos.positions.shape == (2, 5, 3)
    np.testing.assert_allclose(demos.positions[0, :, 0], [0, 0.25, 0.5, 0.75, 1.0])
    np.testing.assert_allclose(demos.positions[1, :, 0], [0, 0.5, 1.0, 1.5, 2.0])
    np.testing.assert_allclose(demos.positions_mm, demos.positions * 1000)


def test_resampling_uses_timestamps():
    t = np.array([0.0, 0.1, 1.0])
    x = np.column_stack([[0.0, 0.9, 1.0], np.zeros(3), np.zeros(3)])
    demos = DemonstrationSet.from_recordings([x, x], n_points=3, times=[t, t])
    np.testing.assert_allclose(demos.positions[0, 1, 0], 0.9 + 0.1 * (0.4 / 0.9))
    np.testing.assert_allclose(demos.durations, [1.0, 1.0])


@pytest.mark.parametrize(
    ("recordings", "match"),
    [
        ([np.zeros((5, 3))], "at least 2 demonstrations"),
        ([np.zeros((5, 3)), np.zeros((1, 3))], "at least 2 samples"),
        ([np.zeros((5, 3)), np.zeros((5, 2))], "size 3 on its last axis"),
        ([np.zeros((5, 3)), np.full((5, 3), np.nan)], "finite"),
        ([np.zeros((5, 3)), np.full((5, 3), np.inf)], "finite"),
    ],
)
def test_bad_recordings_raise(recordings, match):
    with pytest.raises(DemonstrationError, match=match):
        DemonstrationSet.from_recordings(recordings, n_points=10)


def test_t_below_two_and_wrong_shapes_raise():
    with pytest.raises(DemonstrationError, match="T=2"):
        DemonstrationSet.from_positions(np.zeros((3, 1, 3)))
    with pytest.raises(DemonstrationError, match="3 dimensions"):
        DemonstrationSet.from_positions(np.zeros((3, 3)))
    with pytest.raises(DemonstrationError, match="at least 2"):
        DemonstrationSet.from_recordings([np.zeros((4, 3))] * 2, n_points=1)


@settings(max_examples=50, deadline=None)
@given(
    lengths=st.lists(st.integers(2, 50), min_size=2, max_size=6),
    n_points=st.integers(2, 80),
    seed=st.integers(0, 1000),
)
def test_any_valid_recordings_resample(lengths, n_points, seed):
    rng = np.random.default_rng(seed)
    recs = [rng.normal(size=(n, 3)) for n in lengths]
    demos = DemonstrationSet.from_recordings(recs, n_points=n_points)
    assert demos.positions.shape == (len(lengths), n_points, 3)
    for rec, res in zip(recs, demos.positions, strict=True):
        np.testing.assert_allclose(res[[0, -1]], rec[[0, -1]])


def test_noise_statistics_mask_and_copies():
    base = np.zeros((4, 500, 3))
    strategy = NoiseStrategy(copies=3, axes=(True, False, True))
    noisy = strategy.apply(base, 2.0, 5.0, np.random.default_rng(0))
    assert noisy.shape == (12, 500, 3)
    assert np.all(noisy[..., 1] == 0.0)
    assert noisy[..., 0].mean() == pytest.approx(2.0, abs=0.1)
    assert noisy[..., 2].std() == pytest.approx(5.0, rel=0.03)
    # Axes are independent.
    assert (
        abs(np.corrcoef(noisy[..., 0].ravel(), noisy[..., 2].ravel())[0, 1]) < 0.06
    )  # 4.6 sigma for 6000 draws
    kept = NoiseStrategy(copies=1, keep_original=True).apply(
        base, 0.0, 1.0, np.random.default_rng(0)
    )
    assert kept.shape == (8, 500, 3) and np.all(kept[:4] == 0)


def test_noise_is_deterministic_per_seed():
    base = np.zeros((2, 10, 3))
    a = NoiseStrategy().apply(base, 0.0, 1.0, np.random.default_rng(5))
    b = NoiseStrategy().apply(base, 0.0, 1.0, np.random.default_rng(5))
    c = NoiseStrategy().apply(base, 0.0, 1.0, np.random.default_rng(6))
    assert np.array_equal(a, b) and not np.array_equal(a, c)


def test_bad_noise_parameters_raise():
    with pytest.raises(InvalidInputError, match=">= 0 mm"):
        NoiseStrategy().apply(np.zeros((2, 3, 3)), 0.0, -1.0, np.random.default_rng(0))
    with pytest.raises(InvalidInputError, match="positive integer"):
        NoiseStrategy(copies=0)
