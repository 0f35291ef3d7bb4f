"""The K-means start of the EM partitions exactly as scikit-learn's KMeans(n_init=1)."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from sklearn.cluster import KMeans

from lfd_sim.learning.mixture.kmeans import kmeans_labels, kmeans_plusplus, squared_distances


def _clustered(rng: np.random.Generator, m: int, d: int) -> np.ndarray:
    centres = rng.normal(size=(int(rng.integers(1, 10)), d)) * 3.0
    x = centres[rng.integers(0, len(centres), m)] + rng.normal(size=(m, d))
    return (x - x.mean(axis=0)) / x.std(axis=0)


def test_labels_equal_scikit_learn_on_300_random_data_sets() -> None:
    rng = np.random.default_rng(0)
    for _ in range(300):
        m, d = int(rng.integers(30, 1200)), int(rng.integers(1, 6))
        k = int(rng.integers(2, min(25, m)))
        x = _clustered(rng, m, d)
        seed = int(rng.integers(0, 2**31 - 1))
        ref = KMeans(n_clusters=k, n_init=1, random_state=seed).fit(x).labels_
        np.testing.assert_array_equal(kmeans_labels(x, k, seed), ref)


@settings(max_examples=50, deadline=None)
@given(st.integers(2, 12), st.integers(0, 2**31 - 2))
def test_seeding_picks_data_points_with_a_falling_potential(k: int, seed: int) -> None:
    x = _clustered(np.random.default_rng(seed), 200, 3)
    centres = kmeans_plusplus(x, k, np.random.RandomState(seed))
    # Every centre is a data point, and no point is chosen twice unless points coincide.
    dist = squared_distances(centres, x, np.einsum("md,md->m", x, x))
    assert np.all(dist.min(axis=1) < 1e-12)
    potentials = [dist[: c + 1].min(axis=0).sum() for c in range(k)]
    assert np.all(np.diff(potentials) <= 1e-9)


def test_squared_distances_match_the_differences() -> None:
    rng = np.random.default_rng(3)
    x, p = rng.normal(size=(50, 4)), rng.normal(size=(7, 4))
    direct = ((p[:, None, :] - x[None, :, :]) ** 2).sum(axis=2)
    got = squared_distances(p, x, np.einsum("md,md->m", x, x))
    np.testing.assert_allclose(got, direct, rtol=1e-12, atol=1e-12)


def test_an_empty_cluster_takes_the_farthest_point() -> None:
    # 3 coincident points and one far point, K = 3: seeding may duplicate the coincident
    # point, Lloyd then empties a cluster, which must be refilled (every label used).
    x = np.array([[0.0, 0.0]] * 6 + [[1.0, 1.0]] * 2 + [[10.0, 10.0]])
    for seed in range(20):
        labels = kmeans_labels(x, 3, seed)
        ref = KMeans(n_clusters=3, n_init=1, random_state=seed).fit(x).labels_
        assert len(set(labels.tolist())) == len(set(ref.tolist()))


@pytest.mark.parametrize("k", [2, 7])
def test_same_seed_same_labels(k: int) -> None:
    x = _clustered(np.random.default_rng(5), 300, 4)
    np.testing.assert_array_equal(kmeans_labels(x, k, 11), kmeans_labels(x, k, 11))
