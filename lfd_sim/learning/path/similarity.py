"""Shape errors of a path against a reference curve: the field's standard measures.

Learning-from-demonstration evaluations (the LASA protocol of Khansari-Zadeh & Billard,
LPV-DS, the similaritymeasures package of Jekel et al.) compare a reproduction with a
demonstration the learner did not see by:

* **DTW distance**: the least sum of point distances over monotone alignments of the two
  point sequences (dynamic time warping);
* **discrete Fréchet distance**: the least, over monotone alignments, of the largest
  point distance ("the shortest leash");
* **swept error area (SEA)**: the area swept between corresponding points of two curves
  on a plane, summed over the tetragons (a_i, a_i+1, b_i+1, b_i);
* **velocity errors**: the RMSE of the velocity at equal normalised time, and 1 - cos of
  the angle between the velocities.

Both DP recurrences run one anti-diagonal at a time (cells with i + j = d depend only on
diagonals d - 1 and d - 2), so a 100 x 100 comparison is ~200 numpy operations rather
than 10^4 Python steps; ``tests/test_similarity.py`` checks them against
``similaritymeasures`` and against closed forms.

Units: whatever the inputs carry (the results use mm, mm^2 and m/s).
"""

from __future__ import annotations

import numpy as np

from lfd_sim.errors import InvalidInputError
from lfd_sim.learning.checks import as_finite_array


def _curves(a: object, b: object) -> tuple[np.ndarray, np.ndarray]:
    a = as_finite_array(a, "curve a", ndim=2)
    b = as_finite_array(b, "curve b", ndim=2)
    if a.shape[1] != b.shape[1]:
        raise InvalidInputError(f"curves of different dimension: {a.shape[1]} and {b.shape[1]}")
    if a.shape[0] < 1 or b.shape[0] < 1:
        raise InvalidInputError("a curve needs at least one point")
    return a, b


def _warp(cost: np.ndarray, combine: str) -> float:
    """The DP over monotone alignments of a cost matrix (n, m), by anti-diagonals:
    ``combine = "sum"`` gives DTW, ``"max"`` the discrete Fréchet distance."""
    n, m = cost.shape
    acc = np.full((n, m), np.inf)
    for d in range(n + m - 1):
        i = np.arange(max(0, d - m + 1), min(n, d + 1))
        j = d - i
        if d == 0:
            acc[0, 0] = cost[0, 0]
            continue
        best = np.full(i.shape, np.inf)
        up = i >= 1
        best[up] = acc[i[up] - 1, j[up]]
        left = j >= 1
        best[left] = np.minimum(best[left], acc[i[left], j[left] - 1])
        diag = up & left
        best[diag] = np.minimum(best[diag], acc[i[diag] - 1, j[diag] - 1])
        c = cost[i, j]
        acc[i, j] = c + best if combine == "sum" else np.maximum(c, best)
    return float(acc[-1, -1])


def _distances(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return np.linalg.norm(a[:, None, :] - b[None, :, :], axis=-1)


def dtw_distance(a: np.ndarray, b: np.ndarray) -> float:
    """DTW distance of two point sequences (n, d) and (m, d): the least total Euclidean
    distance over monotone, continuous alignments of their points (same unit)."""
    a, b = _curves(a, b)
    return _warp(_distances(a, b), "sum")


def frechet_distance(a: np.ndarray, b: np.ndarray) -> float:
    """Discrete Fréchet distance of two point sequences (n, d) and (m, d) (same unit)."""
    a, b = _curves(a, b)
    return _warp(_distances(a, b), "max")


def _triangle_areas(p: np.ndarray, q: np.ndarray, r: np.ndarray) -> np.ndarray:
    u, v = q - p, r - p
    return 0.5 * np.abs(u[:, 0] * v[:, 1] - u[:, 1] * v[:, 0])


def swept_error_area(a: np.ndarray, b: np.ndarray) -> float:
    """Swept error area between two planar curves of equal length, (N, 2) each: the sum
    over i of the tetragon (a_i, a_i+1, b_i+1, b_i), each split into two triangles along
    its diagonal a_i b_i+1 (exact for convex tetragons; where the curves cross within
    one step it counts both lobes). Unit: the inputs' squared."""
    a, b = _curves(a, b)
    if a.shape != b.shape or a.shape[1] != 2 or a.shape[0] < 2:
        raise InvalidInputError(
            f"SEA needs two planar curves of equal length >= 2, got {a.shape} and {b.shape}"
        )
    first = _triangle_areas(a[:-1], a[1:], b[1:])
    second = _triangle_areas(a[:-1], b[1:], b[:-1])
    return float(np.sum(first + second))


def velocity_errors(
    velocity: np.ndarray, reference: np.ndarray, min_speed: float = 1e-6
) -> tuple[float, float]:
    """Velocity errors at equal normalised time, both (N, d) (same unit and sampling).

    Returns:
        (RMSE of the velocity difference, mean of 1 - cos of the angle between the
        velocities over the samples where both speeds exceed ``min_speed``; 0 if none).
    """
    velocity, reference = _curves(velocity, reference)
    if velocity.shape != reference.shape:
        raise InvalidInputError(
            f"velocities of different shape: {velocity.shape} and {reference.shape}"
        )
    rmse = float(np.sqrt(np.mean(np.sum((velocity - reference) ** 2, axis=1))))
    speed, ref_speed = np.linalg.norm(velocity, axis=1), np.linalg.norm(reference, axis=1)
    moving = (speed > min_speed) & (ref_speed > min_speed)
    if not np.any(moving):
        return rmse, 0.0
    cosine = np.sum(velocity[moving] * reference[moving], axis=1) / (
        speed[moving] * ref_speed[moving]
    )
    return rmse, float(np.mean(1.0 - np.clip(cosine, -1.0, 1.0)))


def velocity_at_phases(times: np.ndarray, points: np.ndarray, n_samples: int) -> np.ndarray:
    """Velocity of a timed curve at ``n_samples`` phases evenly in [0, 1] of its duration:
    central differences (``numpy.gradient``) interpolated linearly. ``times`` (M,) [s],
    increasing; ``points`` (M, d). Shape (n_samples, d), in the points' unit per s."""
    times = as_finite_array(times, "times", ndim=1)
    points = as_finite_array(points, "points", ndim=2)
    if times.shape[0] != points.shape[0] or times.shape[0] < 2:
        raise InvalidInputError("a timed curve needs >= 2 points with one time each")
    if np.any(np.diff(times) <= 0):
        raise InvalidInputError("a timed curve's times must increase")
    velocity = np.gradient(points, times, axis=0)
    phase = (times - times[0]) / (times[-1] - times[0])
    query = np.linspace(0.0, 1.0, int(n_samples))
    return np.column_stack(
        [np.interp(query, phase, velocity[:, k]) for k in range(points.shape[1])]
    )
