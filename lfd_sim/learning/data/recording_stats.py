"""Statistics of timed demonstration recordings: what a real kinesthetic recording and the
simulated demonstrator are compared on (``docs/DEFINITIONS.md``, "Recording statistics").

Per recording, resampled to a uniform rate (the median of its sample steps, by linear
interpolation: real recorders leave gaps):

- the **smoothing**: a Savitzky-Golay filter over :data:`SMOOTHING_S` (cubic), which keeps
  the intended motion and leaves the hand's tremor and wander in the deviation from it;
- per frequency band (:data:`BANDS`), the **3-D RMS of the deviation** band-passed (a
  4th-order Butterworth, zero-phase), over the motion and over the whole recording;
- the **motion**: from the first to the last sample whose smoothed speed exceeds
  :data:`MOVING_M_S`; the **idle time** before and after it;
- the **peak speed** (smoothed), the **mean / peak speed** over the motion, and the
  motion's **duration per metre** of smoothed path.

The filters are scipy.signal's; nothing here is a hand-made filter.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from lfd_sim.errors import InvalidInputError

#: Frequency bands of the deviation, [Hz].
BANDS: tuple[tuple[float, float], ...] = (
    (0.5, 1.0),
    (1.0, 4.0),
    (4.0, 8.0),
    (8.0, 12.0),
    (12.0, 30.0),
)
#: The smoothing window, [s].
SMOOTHING_S = 0.5
#: Speed above which the arm is moving, [m/s] (1 cm/s).
MOVING_M_S = 0.01
#: Every statistic of :func:`medians` a table prints (``lfd-sim recordings``, the report),
#: with its label and unit, in order.
STATISTIC_LABELS: tuple[tuple[str, str], ...] = (
    ("band_0.5_1_mm", "0.5-1 Hz deviation RMS, motion [mm]"),
    ("band_1_4_mm", "1-4 Hz deviation RMS, motion [mm]"),
    ("band_4_8_mm", "4-8 Hz deviation RMS, motion [mm]"),
    ("band_8_12_mm", "8-12 Hz deviation RMS, motion [mm]"),
    ("band_12_30_mm", "12-30 Hz deviation RMS, motion [mm]"),
    ("band_1_4_whole_mm", "1-4 Hz, whole recording [mm]"),
    ("band_8_12_whole_mm", "8-12 Hz, whole recording [mm]"),
    ("peak_speed_m_s", "peak tcp speed [m/s]"),
    ("mean_to_peak_speed", "mean / peak speed, motion"),
    ("duration_per_m_s", "motion duration per metre [s/m]"),
    ("idle_before_s", "idle before the motion [s]"),
    ("idle_after_s", "idle after the motion [s]"),
    ("motion_share", "motion share of the recording"),
)


@dataclass(frozen=True)
class RecordingStatistics:
    """One recording's statistics (units in the names).

    Attributes:
        rate_hz: The uniform rate it was resampled to.
        band_rms_mm: Per band of :data:`BANDS`, the deviation's 3-D RMS over the motion.
        band_rms_whole_mm: The same over the whole recording, idle time included.
        peak_speed_m_s: Largest smoothed tcp speed.
        mean_to_peak_speed: Mean over the motion / peak speed.
        duration_per_m_s: The motion's duration per metre of smoothed path, [s/m].
        idle_before_s, idle_after_s: Time before the motion starts and after it ends.
        motion_share: The motion's share of the recorded time.
    """

    rate_hz: float
    band_rms_mm: tuple[float, ...]
    band_rms_whole_mm: tuple[float, ...]
    peak_speed_m_s: float
    mean_to_peak_speed: float
    duration_per_m_s: float
    idle_before_s: float
    idle_after_s: float
    motion_share: float


def _band_pass(deviation: np.ndarray, rate_hz: float, band: tuple[float, float]) -> np.ndarray:
    from scipy import signal

    sos = signal.butter(4, list(band), btype="bandpass", fs=rate_hz, output="sos")
    return signal.sosfiltfilt(sos, deviation, axis=0)


def _smoothed(
    t: np.ndarray, x: np.ndarray, rate: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(uniform times, positions resampled to them, their Savitzky-Golay smoothing)."""
    from scipy import signal

    uniform = np.arange(t[0], t[-1], 1.0 / rate)
    xu = np.stack([np.interp(uniform, t, x[:, i]) for i in range(3)], axis=1)
    window = int(round(SMOOTHING_S * rate)) | 1  # odd
    if len(uniform) < 2 * window:
        raise InvalidInputError(
            f"a recording of {t[-1] - t[0]:.2f} s is shorter than twice the {SMOOTHING_S} s "
            "smoothing"
        )
    return uniform, xu, signal.savgol_filter(xu, window, 3, axis=0)


def motion_span(times_s: np.ndarray, xyz_m: np.ndarray) -> tuple[float, float]:
    """(start, end) [s] of a recording's motion: the first and last time its smoothed
    speed exceeds :data:`MOVING_M_S` (the rule :func:`measure_recording` splits the
    motion from the idle time by). The recording's own rate (the median step) is kept.

    Raises:
        InvalidInputError: as :func:`measure_recording` (bad shapes, too short, no motion).
    """
    t = np.asarray(times_s, dtype=float)
    x = np.asarray(xyz_m, dtype=float)
    steps = np.diff(t)
    if t.ndim != 1 or x.shape != (len(t), 3) or len(t) < 2 or np.any(steps <= 0):
        raise InvalidInputError("a recording needs increasing times (n,) and positions (n, 3)")
    rate = 1.0 / float(np.median(steps))
    uniform, _, smooth = _smoothed(t, x, rate)
    speed = np.linalg.norm(np.gradient(smooth, 1.0 / rate, axis=0), axis=1)
    moving = np.flatnonzero(speed > MOVING_M_S)
    if moving.size == 0:
        raise InvalidInputError(f"the recording never moves faster than {MOVING_M_S} m/s")
    return float(uniform[moving[0]]), float(uniform[moving[-1]])


def measure_recording(times_s: np.ndarray, xyz_m: np.ndarray) -> RecordingStatistics:
    """The statistics of one recording.

    Args:
        times_s: Sample times, (n,), increasing, [s].
        xyz_m: Tcp positions, (n, 3), [m].

    Raises:
        InvalidInputError: shapes disagree, times do not increase, the recording is shorter
            than twice the smoothing window, its rate cannot resolve the highest band, or it
            never moves faster than :data:`MOVING_M_S`.
    """
    t = np.asarray(times_s, dtype=float)
    x = np.asarray(xyz_m, dtype=float)
    if t.ndim != 1 or x.shape != (len(t), 3):
        raise InvalidInputError(
            f"times (n,) and positions (n, 3) expected, got {t.shape}, {x.shape}"
        )
    steps = np.diff(t)
    if len(t) < 2 or np.any(steps <= 0) or not np.all(np.isfinite(x)):
        raise InvalidInputError("a recording needs increasing times and finite positions")
    rate = 1.0 / float(np.median(steps))
    if rate <= 2 * BANDS[-1][1]:
        raise InvalidInputError(
            f"a recording at {rate:.0f} Hz cannot resolve the {BANDS[-1][0]:g}-{BANDS[-1][1]:g} "
            f"Hz band (it needs more than {2 * BANDS[-1][1]:g} Hz)"
        )
    uniform, xu, smooth = _smoothed(t, x, rate)
    deviation = xu - smooth
    speed = np.linalg.norm(np.gradient(smooth, 1.0 / rate, axis=0), axis=1)
    moving = np.flatnonzero(speed > MOVING_M_S)
    if moving.size == 0:
        raise InvalidInputError(f"the recording never moves faster than {MOVING_M_S} m/s")
    first, last = int(moving[0]), int(moving[-1])
    motion = slice(first, last + 1)
    whole, during = [], []
    for band in BANDS:
        d = _band_pass(deviation, rate, band)
        whole.append(float(np.sqrt(np.mean(np.sum(d**2, axis=1)))) * 1000.0)
        during.append(float(np.sqrt(np.mean(np.sum(d[motion] ** 2, axis=1)))) * 1000.0)
    length = float(np.sum(np.linalg.norm(np.diff(smooth[motion], axis=0), axis=1)))
    duration = (last - first) / rate
    return RecordingStatistics(
        rate_hz=rate,
        band_rms_mm=tuple(during),
        band_rms_whole_mm=tuple(whole),
        peak_speed_m_s=float(speed.max()),
        mean_to_peak_speed=float(speed[motion].mean() / speed.max()),
        duration_per_m_s=duration / length if length > 0 else float("inf"),
        idle_before_s=first / rate,
        idle_after_s=(len(uniform) - 1 - last) / rate,
        motion_share=duration / ((len(uniform) - 1) / rate),
    )


def band_key(band: tuple[float, float], whole: bool = False) -> str:
    """The name :func:`medians` gives a band's RMS, e.g. ``band_8_12_mm``."""
    return f"band_{band[0]:g}_{band[1]:g}{'_whole' if whole else ''}_mm"


def median_band_rms(
    summary: dict[str, tuple[float, float, float]],
) -> list[float]:
    """Per band of :data:`BANDS`, the median deviation RMS over the motion, [mm], from a
    :func:`medians` summary: what a calibration fits."""
    return [summary[band_key(band)][0] for band in BANDS]


def medians(stats: Sequence[RecordingStatistics]) -> dict[str, tuple[float, float, float]]:
    """Per statistic (band RMS as ``band_LO_HI_mm``), (median, min, max) over recordings."""
    if not stats:
        raise InvalidInputError("no recordings to summarise")
    columns: dict[str, list[float]] = {}
    for s in stats:
        for band, v, w in zip(BANDS, s.band_rms_mm, s.band_rms_whole_mm, strict=True):
            columns.setdefault(band_key(band), []).append(v)
            columns.setdefault(band_key(band, whole=True), []).append(w)
        for name in (
            "peak_speed_m_s",
            "mean_to_peak_speed",
            "duration_per_m_s",
            "idle_before_s",
            "idle_after_s",
            "motion_share",
        ):
            columns.setdefault(name, []).append(getattr(s, name))
    return {k: (float(np.median(v)), float(min(v)), float(max(v))) for k, v in columns.items()}
