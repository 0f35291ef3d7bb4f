"""Calibrating the hand model on recordings: the amplitudes of its sources of deviation
that reproduce the recordings' deviation spectrum (``docs/DEFINITIONS.md``, "Calibrated
hand").

The hand model (:class:`~lfd_sim.learning.data.synthetic.HandMotionModel`) deviates from
its smooth path by four independent zero-mean sources, each scaled by one parameter:
the wander (``wander_rms_m``), the tremor (``tremor_rms_m``), the jerks
(``jerk_amplitude_m``) and the sensor noise (``sensor_noise_m``). Independent sources add
their variances, and each source's variance in a band grows with the square of its
amplitude. So the deviation's variance in band i, measured as the recordings are measured
(:func:`~lfd_sim.learning.data.recording_stats.measure_recording`, over the motion), is

    v_i = b_i + sum_j G_ij a_j^2,

with b_i what the smooth path alone leaves (its deviation from the smoothing) and G_ij the
variance source j gives band i at unit amplitude, both estimated by drawing the model's
own paths (:func:`band_response`). The calibration solves for a_j^2 >= 0 by non-negative
least squares (``scipy.optimize.nnls``) on the relative misfit (each band's equation
divided by its target variance, so a 0.02 mm band counts as much as a 1 mm one). Every
other parameter (duration, via-point jitter, the tremor's band, the jerks' rate and
width) is the base model's: the data do not constrain them through the spectrum. The
wander's band is chosen among :data:`WANDER_BANDS` by the least misfit.

What the spectrum cannot tell apart it does not pretend to: where the wander fills the
bands the jerks would (as on the 2020 UR5e recordings), the jerks' amplitude comes out 0.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from lfd_sim.errors import InvalidInputError
from lfd_sim.learning.data.recording_stats import (
    BANDS,
    RecordingStatistics,
    measure_recording,
    median_band_rms,
)
from lfd_sim.learning.data.synthetic import HandMotionModel, hand_path

#: The parameters the calibration fits, one per source of deviation, in [m].
FITTED: tuple[str, ...] = ("wander_rms_m", "tremor_rms_m", "jerk_amplitude_m", "sensor_noise_m")
#: The source whose band the calibration chooses.
WANDER = "wander_rms_m"
#: The amplitude at which a source's response is drawn, [m] (1 mm; the response is
#: quadratic in it, so the choice does not matter beyond numerical noise).
UNIT_M = 1e-3
#: Default paths drawn per source for the response (each ~5 s; the jerks' Poisson count
#: is what needs the draws).
DRAWS = 24
#: The wander's pass bands the calibration chooses among, [Hz]: the spectrum's shape is
#: the one free choice beside the amplitudes (a real hand's drift, seen through the
#: 0.5 s smoothing, sits in 1-4 Hz and falls off steeply above it). The band of least
#: misfit is kept; a tie keeps the earlier, wider one.
WANDER_BANDS: tuple[tuple[float, float], ...] = tuple(
    (lo, hi) for lo in (0.5, 1.0, 1.5, 2.0, 2.5) for hi in (3.0, 3.5, 4.0, 5.0) if lo < hi
)


@dataclass(frozen=True)
class Calibration:
    """A calibrated hand model and how well it reproduces its target.

    Attributes:
        model: The base model with the :data:`FITTED` amplitudes and the wander band
            replaced.
        target_mm: Per band of :data:`~lfd_sim.learning.data.recording_stats.BANDS`, the
            deviation RMS it was fitted to, [mm].
        fitted_mm: The same, predicted for the calibrated model, [mm].
        floor_mm: What the smooth path alone leaves in each band, [mm].
        response_mm2: (sources, bands): each source's band variance at 1 mm, [mm^2].
        misfit: RMS over bands of ln(fitted / target): 0.1 is ~10 % per band.
    """

    model: HandMotionModel
    target_mm: tuple[float, ...]
    fitted_mm: tuple[float, ...]
    floor_mm: tuple[float, ...]
    response_mm2: np.ndarray
    misfit: float

    def amplitudes(self) -> dict[str, float]:
        """The fitted parameters, [m]."""
        return {name: float(getattr(self.model, name)) for name in FITTED}


def _only(base: HandMotionModel, source: str | None) -> HandMotionModel:
    """``base`` with every fitted source off but ``source`` (at :data:`UNIT_M`)."""
    amplitudes: dict[str, Any] = {name: (UNIT_M if name == source else 0.0) for name in FITTED}
    return replace(base, **amplitudes)


def _measured(
    model: HandMotionModel, via: np.ndarray, draws: int, rng: np.random.Generator
) -> list[RecordingStatistics]:
    """The statistics of ``draws`` of the model's paths, measured as recordings are (the
    sensor noise added as :func:`~lfd_sim.learning.data.synthetic.synthetic_demonstrations`
    adds it)."""
    out = []
    for _ in range(draws):
        times, path, _ = hand_path(via, model, rng)
        if model.sensor_noise_m > 0:
            path = path + rng.normal(0.0, model.sensor_noise_m, size=path.shape)
        out.append(measure_recording(times, path))
    return out


def _band_variance(
    model: HandMotionModel, via: np.ndarray, draws: int, rng: np.random.Generator
) -> np.ndarray:
    """Mean over ``draws`` paths of each band's deviation variance, [mm^2] (bands,)."""
    rows = [np.square(s.band_rms_mm) for s in _measured(model, via, draws, rng)]
    return np.mean(rows, axis=0)


def _floor(base: HandMotionModel, via: np.ndarray, draws: int, seed: int) -> np.ndarray:
    """What the smooth path alone leaves in each band, [mm^2] (bands,)."""
    return _band_variance(_only(base, None), via, draws, np.random.default_rng(seed))


def _source_response(
    base: HandMotionModel,
    source: str,
    via: np.ndarray,
    draws: int,
    seed: int,
    floor: np.ndarray,
) -> np.ndarray:
    """One source's band variance per mm^2 of its amplitude squared, [mm^2] (bands,),
    drawn with the floor's random numbers so that the difference is the source's alone."""
    measured = _band_variance(_only(base, source), via, draws, np.random.default_rng(seed))
    return np.maximum(measured - floor, 0.0) / (UNIT_M * 1e3) ** 2


def band_response(
    base: HandMotionModel,
    via_points: np.ndarray,
    draws: int = DRAWS,
    seed: int = 0,
) -> tuple[np.ndarray, np.ndarray]:
    """The floor b (bands,) and the response G (sources, bands), both in [mm^2]: what the
    smooth path leaves, and each :data:`FITTED` source's band variance per mm^2 of its
    amplitude squared, from ``draws`` of the model's own paths through ``via_points``
    ((V, 3), [m]). Every source and the floor use the same draws (common random numbers),
    so their difference is the source's alone."""
    via = np.asarray(via_points, dtype=float)
    floor = _floor(base, via, draws, seed)
    rows = [_source_response(base, source, via, draws, seed, floor) for source in FITTED]
    return floor, np.array(rows)


def calibrate(
    target_band_rms_mm: Sequence[float],
    base: HandMotionModel,
    via_points: np.ndarray,
    draws: int = DRAWS,
    seed: int = 0,
    wander_bands: Sequence[tuple[float, float]] = WANDER_BANDS,
) -> Calibration:
    """The :data:`FITTED` amplitudes and the wander band (among ``wander_bands``) that
    reproduce ``target_band_rms_mm``.

    Args:
        target_band_rms_mm: Per band of ``BANDS``, the deviation RMS to reproduce (the
            recordings' medians over the motion), [mm].
        base: The model whose other parameters are kept.
        via_points: The path the response is drawn on, (V, 3), [m] (a case's via-points).
        draws: Paths per source for the response.
        seed: Seed of those draws.
        wander_bands: The wander bands to choose among, [Hz] (one: that band is kept).

    Raises:
        InvalidInputError: a target that is not one positive finite number per band, or
            no wander band.
    """
    target = np.asarray(target_band_rms_mm, dtype=float)
    if target.shape != (len(BANDS),) or not np.all(np.isfinite(target)) or np.any(target <= 0):
        raise InvalidInputError(
            f"a calibration target is {len(BANDS)} positive band RMS values in mm, got "
            f"{target_band_rms_mm!r}"
        )
    if not wander_bands:
        raise InvalidInputError("a calibration needs at least one wander band to choose from")
    # Only the wander's row depends on the wander's band: the floor and the other
    # sources' rows (drawn with the wander off) are drawn once for every band.
    via = np.asarray(via_points, dtype=float)
    floor = _floor(base, via, draws, seed)
    others = {
        source: _source_response(base, source, via, draws, seed, floor)
        for source in FITTED
        if source != WANDER
    }
    best: Calibration | None = None
    for band in wander_bands:
        model = replace(base, wander_band_hz=band)
        wander = _source_response(model, WANDER, via, draws, seed, floor)
        response = np.array([wander if s == WANDER else others[s] for s in FITTED])
        candidate = _fit(target, model, floor, response)
        if best is None or candidate.misfit < best.misfit - 1e-12:
            best = candidate
    assert best is not None
    return best


def _fit(
    target: np.ndarray, base: HandMotionModel, floor: np.ndarray, response: np.ndarray
) -> Calibration:
    """The non-negative least-squares fit of the amplitudes, given the floor and the
    response drawn for ``base``'s bands."""
    from scipy.optimize import nnls

    variance = target**2
    # Relative misfit per band: (b_i + sum_j G_ij x_j - v_i) / v_i, with x_j = a_j^2 >= 0.
    squares, _ = nnls(response.T / variance[:, None], (variance - floor) / variance)
    fitted_amplitudes: dict[str, Any] = {
        name: float(np.sqrt(x)) * 1e-3 for name, x in zip(FITTED, squares, strict=True)
    }
    model = replace(base, **fitted_amplitudes)
    fitted = np.sqrt(floor + response.T @ squares)
    return Calibration(
        model=model,
        target_mm=tuple(float(v) for v in target),
        fitted_mm=tuple(float(v) for v in fitted),
        floor_mm=tuple(float(v) for v in np.sqrt(floor)),
        response_mm2=response,
        misfit=float(np.sqrt(np.mean(np.log(fitted / target) ** 2))),
    )


#: The recording statistics the timing calibration fits (medians over the recordings).
TIMING_TARGETS: tuple[str, ...] = ("duration_per_m_s", "idle_before_s", "idle_after_s")
#: Fixed-point steps of the timing calibration (each measured statistic is affine in
#: its parameter for fixed draws: two steps leave < 0.1 % of it).
TIMING_STEPS = 2


def _timing(model: HandMotionModel, via: np.ndarray, draws: int, seed: int) -> np.ndarray:
    """Median over ``draws`` paths of the :data:`TIMING_TARGETS`, measured as the
    recordings are."""
    measured = _measured(model, via, draws, np.random.default_rng(seed))
    rows = [[getattr(stats, name) for name in TIMING_TARGETS] for stats in measured]
    return np.median(np.array(rows), axis=0)


def calibrate_timing(
    targets: Sequence[float],
    base: HandMotionModel,
    via_points: np.ndarray,
    draws: int = DRAWS,
    seed: int = 0,
) -> HandMotionModel:
    """``base`` with ``pace_s_per_m``, ``idle_before_s`` and ``idle_after_s`` set so that
    its paths through ``via_points`` reproduce the recordings' median duration per metre
    of motion, idle time before and idle time after (``targets``, in the order of
    :data:`TIMING_TARGETS`, [s/m], [s], [s]).

    The paths are ``base``'s own, its sources of deviation included (the jerks lengthen
    the path the duration per metre is measured on). The measured statistics differ from
    the parameters by what the measurement's rules take (the speed threshold trims the
    motion's slow ends into the idle time): each parameter is corrected by its
    statistic's miss, :data:`TIMING_STEPS` times (the pace by the ratio, the idle times by
    the difference), starting from the targets themselves. Only the three parameters
    change in the returned model.

    Raises:
        InvalidInputError: not three positive finite targets (idle times may be 0).
    """
    goal = np.asarray(targets, dtype=float)
    if goal.shape != (3,) or not np.all(np.isfinite(goal)) or goal[0] <= 0 or np.any(goal < 0):
        raise InvalidInputError(
            f"timing targets are (duration per metre > 0, idle before >= 0, idle after >= 0), "
            f"got {targets!r}"
        )
    via = np.asarray(via_points, dtype=float)
    model = replace(
        base,
        pace_s_per_m=float(goal[0]),
        idle_before_s=float(goal[1]),
        idle_after_s=float(goal[2]),
    )
    for _ in range(TIMING_STEPS):
        measured = _timing(model, via, draws, seed)
        model = replace(
            model,
            pace_s_per_m=model.pace_s_per_m * float(goal[0] / measured[0]),
            idle_before_s=max(0.0, model.idle_before_s + float(goal[1] - measured[1])),
            idle_after_s=max(0.0, model.idle_after_s + float(goal[2] - measured[2])),
        )
    return model


def calibrate_hand(
    stats: dict[str, tuple[float, float, float]],
    base: HandMotionModel,
    via_points: np.ndarray,
    draws: int = DRAWS,
    seed: int = 0,
) -> Calibration:
    """The whole calibration on recordings' statistics (:func:`~lfd_sim.learning.data.
    recording_stats.medians`): the spectrum (:func:`calibrate`) and the timing
    (:func:`calibrate_timing`), each read at the other's result.

    Three steps, none of which reads ``base``'s own amplitudes or timing (so that a hand
    calibrated again from itself is the same hand): the spectrum fitted with the timing
    set to the targets, the timing calibrated with those amplitudes, the spectrum fitted
    again at that timing.
    """
    bands = median_band_rms(stats)
    targets = [stats[name][0] for name in TIMING_TARGETS]
    via = np.asarray(via_points, dtype=float)
    start = replace(
        base, pace_s_per_m=targets[0], idle_before_s=targets[1], idle_after_s=targets[2]
    )
    first = calibrate(bands, start, via, draws, seed)
    timed = calibrate_timing(targets, first.model, via, draws, seed)
    return calibrate(bands, timed, via, draws, seed)
