"""K-means (k-means++ seeding, then Lloyd's iterations): the EM's initial partition.

It is scikit-learn's ``KMeans(n_init=1, random_state=seed)`` algorithm (``lloyd``) step
for step: the greedy k-means++ seeding with ``2 + int(ln K)`` candidates per centre drawn
from a legacy ``RandomState(seed)`` in the same order, Lloyd's iterations with the same
stopping rules (labels unchanged, or a total squared centre shift <= 1e-4 times the mean
column variance, at most 300 iterations), the same relocation of empty clusters to the
points farthest from their centres, and a last assignment to the final centres.
``tests/test_kmeans.py`` checks that it partitions like scikit-learn's.

Why not scikit-learn's own: on the EM's small inputs (~1000 points, D = 4) its input
validation, thread-pool control and OpenMP start-up cost more than the clustering, ~3 ms
a call at K = 21 against ~1 ms here, and its OpenMP threads oversubscribe the cores of a
caller who has not limited them. This one is numpy only and single-threaded.
"""

from __future__ import annotations

import numpy as np

#: Lloyd's iterations at most, and its relative tolerance (scikit-learn's defaults).
MAX_ITER = 300
TOL = 1e-4


def squared_distances(points: np.ndarray, data: np.ndarray, data_sq: np.ndarray) -> np.ndarray:
    """Squared Euclidean distances of each of ``points`` (P, D) to each row of ``data``
    (m, D), shape (P, m), as |p|^2 + |x|^2 - 2 p.x (``data_sq``: |x|^2 per row, (m,)),
    clipped at 0 against rounding, as scikit-learn computes them."""
    out = points @ (-2.0 * data.T)
    out += data_sq[None, :]
    out += np.einsum("pd,pd->p", points, points)[:, None]
    np.maximum(out, 0.0, out=out)
    return out


def kmeans_plusplus(data: np.ndarray, n_clusters: int, rng: np.random.RandomState) -> np.ndarray:
    """Greedy k-means++ seeding (Arthur & Vassilvitskii 2007): initial centres (K, D).

    The first centre is a uniformly drawn point; each further one is the best, by the
    resulting potential (sum of squared distances to the nearest centre), of
    ``2 + int(ln K)`` points drawn with probability proportional to their squared
    distance to the nearest centre so far.
    """
    m = data.shape[0]
    data_sq = np.einsum("md,md->m", data, data)
    trials = 2 + int(np.log(n_clusters))
    centres = np.empty((n_clusters, data.shape[1]))
    # The uniform draw as scikit-learn makes it (choice with p), to consume the same numbers.
    first = rng.choice(m, p=np.ones(m) / m)
    centres[0] = data[first]
    closest = squared_distances(data[first][None, :], data, data_sq)[0]  # (m,)
    potential = closest.sum()
    for c in range(1, n_clusters):
        draws = rng.uniform(size=trials) * potential
        candidates = np.searchsorted(np.cumsum(closest), draws)
        np.clip(candidates, None, m - 1, out=candidates)  # rounding can point past the end
        dist = squared_distances(data[candidates], data, data_sq)  # (trials, m)
        np.minimum(closest, dist, out=dist)
        potentials = dist.sum(axis=1)
        best = int(np.argmin(potentials))
        potential, closest = potentials[best], dist[best]
        centres[c] = data[candidates[best]]
    return centres


def _assign(data: np.ndarray, centres: np.ndarray) -> np.ndarray:
    """Index of the nearest centre for every point, shape (m,) (ties: the lowest index)."""
    # |c|^2 - 2 x.c orders the centres as |x - c|^2 does (|x|^2 is common to a row).
    scores = data @ (-2.0 * centres.T)  # (m, K)
    scores += np.einsum("kd,kd->k", centres, centres)[None, :]
    return np.argmin(scores, axis=1)


def _means(data: np.ndarray, labels: np.ndarray, old: np.ndarray) -> np.ndarray:
    """Each cluster's mean (K, D); an empty cluster takes the point farthest from its
    centre (which leaves its own cluster), as scikit-learn relocates them."""
    k, d = old.shape
    counts = np.bincount(labels, minlength=k).astype(np.float64)
    sums = np.stack([np.bincount(labels, weights=data[:, j], minlength=k) for j in range(d)], 1)
    empty = np.flatnonzero(counts == 0)
    if empty.size:
        diff = data - old[labels]
        far = np.argsort(-np.einsum("md,md->m", diff, diff), kind="stable")
        for new_id, point in zip(empty, far[: empty.size], strict=True):
            sums[labels[point]] -= data[point]
            counts[labels[point]] -= 1.0
            sums[new_id] = data[point]
            counts[new_id] = 1.0
    return sums / counts[:, None]


def kmeans_labels(data: np.ndarray, n_clusters: int, random_state: int) -> np.ndarray:
    """Cluster labels (m,) of ``data`` (m, D) into ``n_clusters`` by K-means.

    Args:
        data: Points, shape (m, D), m >= n_clusters.
        n_clusters: K.
        random_state: Seed of the k-means++ seeding (a legacy ``RandomState``, as
            scikit-learn's ``random_state``).
    """
    x = data - data.mean(axis=0)  # translation-invariant; centred as scikit-learn does
    tol = float(np.mean(np.var(x, axis=0))) * TOL
    centres = kmeans_plusplus(x, n_clusters, np.random.RandomState(random_state))
    labels_old = np.full(x.shape[0], -1)
    strict = False
    for _ in range(MAX_ITER):
        labels = _assign(x, centres)
        new = _means(x, labels, centres)
        shift = float(((new - centres) ** 2).sum())
        centres = new
        if np.array_equal(labels, labels_old):
            strict = True
            break
        if shift <= tol:
            break
        labels_old = labels
    if not strict:
        labels = _assign(x, centres)
    return labels
