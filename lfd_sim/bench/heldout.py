"""A cell's errors against held-out demonstrations: demonstrations no learner saw.

The demonstrator records :data:`HELDOUT_DEMOS` extra demonstrations per (case, seed) from
their own seed stream (:mod:`lfd_sim.bench.seeds`, purpose ``heldout``), so the training
demonstrations and every other number of a cell are what they were without them. Every
method of the (case, seed) is scored against the same ones.

What is compared, as in the LASA protocol (reproduce from the held-out demo's own start,
compare with that demo):

* the shape: the method's path from each held-out demonstration's first point (its
  ``adapt``, exactly as at the test grasp: the cut-in for GMR and the trivial
  baselines, the DMP's new start, the ProMP's condition, a plug-in's fit) against that
  demonstration's recorded tcp path. Both are resampled to :data:`N_COMPARE` points
  evenly in arc length first, so the shape, not the sampling, is compared;
* the speed: the test episode's timed carry (from the grasp) against each held-out
  demonstration's velocity at equal normalised time.

The errors are averaged over the held-out demonstrations. Where the demonstrator knows
what each held-out demonstration means (its intended path: the smooth path through the
case's via-points from that demonstration's start, without tremor, wander, jerks or its
own via-point jitter), the same reproduction is also compared with that: the direct test
of the paper's aim, remove the tremor and keep the shape, without the floor that the
held-out recording's own variation sets.

Keys (``EpisodeResult.metrics``), units in the names:

* ``heldout_dtw_mm``: DTW distance over ``N_COMPARE`` (the mean aligned distance), [mm];
* ``heldout_frechet_mm``: discrete Fréchet distance, [mm];
* ``heldout_sea_xy_mm2``, ``heldout_sea_xz_mm2``: swept error area on the x-y and x-z
  planes (the paper's figure planes), [mm^2];
* ``heldout_velocity_rmse_m_s``: RMSE of the timed carry's commanded tcp velocity
  against the held-out demonstration's at equal normalised time, [m/s] (it includes the
  speed-up of a carry timed at the UR5e's limits over a human's pace);
* ``heldout_velocity_angle_error``: mean 1 - cos of the angle between those velocities
  (timing-free), dimensionless in [0, 2];
* ``heldout_demos``: how many held-out demonstrations were compared;
* ``intended_dtw_mm``, ``intended_frechet_mm``: DTW and Fréchet distance, as above, of
  the same reproductions against the held-out demonstrations' intended paths, [mm].
"""

from __future__ import annotations

import numpy as np

from lfd_sim.errors import InvalidInputError
from lfd_sim.learning import even_in_length
from lfd_sim.learning.path.similarity import (
    dtw_distance,
    frechet_distance,
    swept_error_area,
    velocity_at_phases,
    velocity_errors,
)

#: Held-out demonstrations recorded per (case, seed).
HELDOUT_DEMOS = 2
#: Points of both curves in a comparison (evenly in arc length).
N_COMPARE = 100
#: The planes of the swept error area: world (x, y) and (x, z).
SEA_PLANES = {"xy": (0, 1), "xz": (0, 2)}


def shape_errors(path_m: np.ndarray, reference_m: np.ndarray) -> dict[str, float]:
    """DTW, Fréchet and SEA of a path (N, 3) against one reference path (M, 3), both in
    [m], after resampling both to :data:`N_COMPARE` points evenly in length."""
    a = even_in_length(path_m, N_COMPARE) * 1000.0
    b = even_in_length(reference_m, N_COMPARE) * 1000.0
    out = {
        "heldout_dtw_mm": dtw_distance(a, b) / N_COMPARE,
        "heldout_frechet_mm": frechet_distance(a, b),
    }
    for name, (i, j) in SEA_PLANES.items():
        out[f"heldout_sea_{name}_mm2"] = swept_error_area(a[:, [i, j]], b[:, [i, j]])
    return out


def timing_errors(
    carry_times_s: np.ndarray,
    carry_points_m: np.ndarray,
    reference_times_s: np.ndarray,
    reference_m: np.ndarray,
) -> dict[str, float]:
    """Velocity RMSE [m/s] and 1 - cos of the velocity angle of a timed carry against a
    timed reference, at :data:`N_COMPARE` equal phases of their durations."""
    carry = velocity_at_phases(carry_times_s, carry_points_m, N_COMPARE)
    reference = velocity_at_phases(reference_times_s, reference_m, N_COMPARE)
    rmse, angle = velocity_errors(carry, reference)
    return {"heldout_velocity_rmse_m_s": rmse, "heldout_velocity_angle_error": angle}


def heldout_errors(
    reproductions: list[np.ndarray],
    references: list[tuple[np.ndarray, np.ndarray]],
    carry: tuple[np.ndarray, np.ndarray] | None,
    intended: list[np.ndarray] | None = None,
) -> dict[str, float]:
    """The mean errors over the held-out demonstrations.

    Args:
        reproductions: The method's path from each held-out demo's start, (N, 3) in [m].
        references: Each held-out demonstration as (times (M,) [s], tcp path (M, 3) [m]),
            in the order of ``reproductions``.
        carry: The test episode's timed carry as (times (K,) [s], commanded tcp (K, 3)
            [m]), or None if the carry did not run (then no velocity errors).
        intended: Each held-out demonstration's intended path (M, 3) [m], in the same
            order, or None when unknown (then no ``intended_*`` keys).

    Returns:
        The keys of this module's docstring; empty without references.

    Raises:
        InvalidInputError: as many reproductions as references are needed.
    """
    if len(reproductions) != len(references) or (
        intended is not None and len(intended) != len(references)
    ):
        raise InvalidInputError(
            f"{len(reproductions)} reproductions for {len(references)} held-out demos"
            + ("" if intended is None else f" and {len(intended)} intended paths")
        )
    if not references:
        return {}
    per_demo = []
    for i, (path, (times, points)) in enumerate(zip(reproductions, references, strict=True)):
        errors = shape_errors(path, points)
        if carry is not None:
            errors.update(timing_errors(carry[0], carry[1], times, points))
        if intended is not None:
            truth = shape_errors(path, intended[i])
            errors["intended_dtw_mm"] = truth["heldout_dtw_mm"]
            errors["intended_frechet_mm"] = truth["heldout_frechet_mm"]
        per_demo.append(errors)
    keys = [k for k in per_demo[0] if all(k in e for e in per_demo)]
    out: dict[str, float] = {k: float(np.mean([e[k] for e in per_demo])) for k in keys}
    out["heldout_demos"] = len(references)
    return out
