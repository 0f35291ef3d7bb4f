"""A numpy model of a trembling human hand path, for demonstrations without a simulator.

A person dragging a cobot (kinesthetic teaching) moves along a smooth path through a
few via-points with a bell-shaped speed profile (minimum jerk), plus:

- physiological tremor: band-limited noise, about 8-12 Hz;
- wander: a slow band-limited drift (by default none; 0.5-4 Hz when calibrated), the
  deviation that real kinesthetic recordings carry most (``lfd-sim demos calibrate``);
- occasional jerks: fast corrective deviations (a smooth bump of ~0.1 s, several mm);
- sensor noise: white, sub-millimetre.

The simulation layer's demonstrator drives the simulated arm along this hand path and
records what the arm really did; tests and benchmarks of the learning layer use
:func:`synthetic_demonstrations` directly.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from lfd_sim.errors import InvalidInputError
from lfd_sim.learning.checks import as_finite_array, as_rng
from lfd_sim.learning.data.demos import DemonstrationSet


@dataclass(frozen=True)
class HandMotionModel:
    """Parameters of the human demonstrator. Lengths in [m], times in [s], rates in [Hz].

    Attributes:
        duration_s: Mean duration of a demonstration.
        duration_jitter: Relative spread of the duration (uniform, +-).
        speed_warp: Spread of the speed-profile warp exponent (uniform, 1 +- this).
        via_jitter_m: Standard deviation of each via-point's displacement per demo.
        tremor_rms_m: RMS of the tremor per axis.
        tremor_band_hz: Pass band of the tremor.
        wander_rms_m: RMS of the low-frequency wander per axis (0: none, and no draw, so
            a model without it gives the bits it gave before wander existed).
        wander_band_hz: Pass band of the wander.
        jerk_rate_hz: Mean rate of sudden corrective jerks (Poisson).
        jerk_amplitude_m: Typical peak deviation of a jerk.
        jerk_duration_s: Width of a jerk bump.
        sensor_noise_m: Standard deviation of white sensor noise.
        sample_rate_hz: Recording rate.
        pace_s_per_m: The motion's mean duration per metre of its smooth path (0: the
            fixed ``duration_s``); a person moves a longer route for longer.
        idle_before_s, idle_after_s: The hand held still at the start and at the end of a
            recording, as a recorder runs before and after the motion (0: none).
    """

    duration_s: float = 5.0
    duration_jitter: float = 0.15
    speed_warp: float = 0.15
    via_jitter_m: float = 0.008
    tremor_rms_m: float = 0.0015
    tremor_band_hz: tuple[float, float] = (8.0, 12.0)
    jerk_rate_hz: float = 0.4
    jerk_amplitude_m: float = 0.005
    jerk_duration_s: float = 0.12
    sensor_noise_m: float = 0.0002
    sample_rate_hz: float = 100.0
    wander_rms_m: float = 0.0
    wander_band_hz: tuple[float, float] = (0.5, 4.0)
    pace_s_per_m: float = 0.0
    idle_before_s: float = 0.0
    idle_after_s: float = 0.0

    def __post_init__(self) -> None:
        for name in ("tremor_band_hz", "wander_band_hz"):
            lo, hi = getattr(self, name)
            if not 0 < lo < hi < self.sample_rate_hz / 2:
                raise InvalidInputError(
                    f"{name} must satisfy 0 < low < high < sample_rate/2 = "
                    f"{self.sample_rate_hz / 2}, got {getattr(self, name)}"
                )
        for name in ("duration_s", "sample_rate_hz", "jerk_duration_s"):
            if not getattr(self, name) > 0:
                raise InvalidInputError(f"{name} must be positive, got {getattr(self, name)}")
        for name in (
            "duration_jitter",
            "speed_warp",
            "via_jitter_m",
            "tremor_rms_m",
            "jerk_rate_hz",
            "jerk_amplitude_m",
            "sensor_noise_m",
            "wander_rms_m",
            "pace_s_per_m",
            "idle_before_s",
            "idle_after_s",
        ):
            if getattr(self, name) < 0:
                raise InvalidInputError(f"{name} must be >= 0, got {getattr(self, name)}")
        if self.duration_jitter >= 1 or self.speed_warp >= 1:
            raise InvalidInputError("duration_jitter and speed_warp must be below 1")


def minimum_jerk(tau: np.ndarray) -> np.ndarray:
    """Minimum-jerk time scaling s(tau) = 10 tau^3 - 15 tau^4 + 6 tau^5, tau in [0, 1]."""
    return tau**3 * (10.0 - 15.0 * tau + 6.0 * tau**2)


def smooth_path(via_points: np.ndarray, n_samples: int, warp: float = 1.0) -> np.ndarray:
    """A smooth path through via-points, travelled with a minimum-jerk speed profile.

    Args:
        via_points: Shape (V >= 2, 3), in [m].
        n_samples: Samples over the whole duration (evenly spaced in time).
        warp: Exponent on normalised time before the minimum-jerk scaling; 1 is
            symmetric, > 1 starts slower, < 1 starts faster.

    Returns:
        Shape (n_samples, 3), in [m]; starts at the first and ends at the last via-point.
    """
    # scipy is imported here, not at the top: case files need HandMotionModel, and
    # `lfd-sim cases` should not pay ~0.4 s for scipy.interpolate and scipy.signal.
    from scipy.interpolate import make_interp_spline

    via = as_finite_array(via_points, "via_points", ndim=2, last_dim=3)
    if via.shape[0] < 2:
        raise InvalidInputError(f"need at least 2 via-points, got {via.shape[0]}")
    chord = np.linalg.norm(np.diff(via, axis=0), axis=1)
    if np.any(chord <= 1e-9):
        raise InvalidInputError("consecutive via-points must differ")
    u = np.concatenate([[0.0], np.cumsum(chord)])
    k = min(3, via.shape[0] - 1)
    if k == 3:
        spline = make_interp_spline(u, via, k=3, bc_type="natural")
    else:
        spline = make_interp_spline(u, via, k=k)
    # Arc length of the spline on a dense grid, to travel it at a chosen speed profile.
    dense_u = np.linspace(0.0, u[-1], 2000)
    dense = spline(dense_u)
    arc = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(dense, axis=0), axis=1))])
    tau = np.linspace(0.0, 1.0, n_samples) ** warp
    s = minimum_jerk(tau) * arc[-1]
    return spline(np.interp(s, arc, dense_u))


def band_noise(
    n_samples: int,
    rms_m: float,
    band_hz: tuple[float, float],
    rate_hz: float,
    rng: np.random.Generator,
    pad: int = 64,
) -> np.ndarray:
    """Band-limited Gaussian noise, shape (n_samples, 3), RMS ``rms_m`` per axis: white
    noise through a 4th-order Butterworth band-pass (zero-phase), ``pad`` samples
    discarded at each end past the filter's transient."""
    from scipy.signal import butter, sosfiltfilt  # lazily, see smooth_path

    sos = butter(4, band_hz, btype="bandpass", fs=rate_hz, output="sos")
    white = rng.standard_normal((n_samples + 2 * pad, 3))
    band = sosfiltfilt(sos, white, axis=0)[pad:-pad]
    rms = np.sqrt((band**2).mean(axis=0))
    return band * (rms_m / np.maximum(rms, 1e-12))


def tremor(n_samples: int, model: HandMotionModel, rng: np.random.Generator) -> np.ndarray:
    """Band-limited tremor, shape (n_samples, 3), RMS ``model.tremor_rms_m`` per axis."""
    if model.tremor_rms_m == 0 or n_samples < 16:
        return np.zeros((n_samples, 3))
    return band_noise(
        n_samples, model.tremor_rms_m, model.tremor_band_hz, model.sample_rate_hz, rng
    )


def wander(n_samples: int, model: HandMotionModel, rng: np.random.Generator) -> np.ndarray:
    """The slow drift, shape (n_samples, 3), RMS ``model.wander_rms_m`` per axis (zeros,
    without a draw, when it is 0). Its padding is a full period of the band's low edge,
    so that the slowest component is past the filter's transient too."""
    if model.wander_rms_m == 0 or n_samples < 16:
        return np.zeros((n_samples, 3))
    pad = max(64, int(np.ceil(model.sample_rate_hz / model.wander_band_hz[0])))
    return band_noise(
        n_samples, model.wander_rms_m, model.wander_band_hz, model.sample_rate_hz, rng, pad
    )


def jerks(times: np.ndarray, model: HandMotionModel, rng: np.random.Generator) -> np.ndarray:
    """Sudden corrective deviations: Gaussian bumps in random directions, shape (N, 3)."""
    out = np.zeros((times.shape[0], 3))
    duration = times[-1] - times[0]
    count = int(rng.poisson(model.jerk_rate_hz * duration))
    for _ in range(count):
        center = rng.uniform(times[0] + 0.1 * duration, times[-1] - 0.1 * duration)
        direction = rng.standard_normal(3)
        direction /= np.linalg.norm(direction)
        amplitude = model.jerk_amplitude_m * rng.uniform(0.5, 1.5)
        width = model.jerk_duration_s / 2.0
        out += amplitude * direction * np.exp(-0.5 * ((times - center) / width) ** 2)[:, None]
    return out


#: Samples of the smooth route whose length sets a paced demonstration's duration.
PACE_SAMPLES = 400
#: The kinds of failed or hesitant attempt an outlier demonstration is, in turn:
#: ``hesitation`` stops midway for :data:`HESITATION_S`; ``overshoot`` carries
#: :data:`OVERSHOOT_M` past the release along its approach and comes back; ``regrasp``
#: sets off towards the first via-point, returns to the pick (a second grasp), then goes.
OUTLIER_KINDS = ("hesitation", "overshoot", "regrasp")
#: How long a hesitant attempt stops, [s].
HESITATION_S = 1.0
#: How far an overshooting attempt passes the release, [m].
OVERSHOOT_M = 0.05
#: How far towards its first via-point a regrasping attempt sets off first (a share).
REGRASP_SHARE = 0.3


def _attempt_via(via: np.ndarray, outlier: str | None) -> np.ndarray:
    """The via-points an attempt of kind ``outlier`` follows (None: ``via`` itself)."""
    if outlier is None or outlier == "hesitation":
        return via
    if outlier == "overshoot":
        approach = via[-1] - via[-2]
        beyond = via[-1] + OVERSHOOT_M * approach / max(float(np.linalg.norm(approach)), 1e-12)
        return np.vstack([via[:-1], beyond, via[-1:]])
    if outlier == "regrasp":
        false_start = via[0] + REGRASP_SHARE * (via[1] - via[0])
        return np.vstack([via[:1], false_start, via])
    raise InvalidInputError(f"outlier must be one of {OUTLIER_KINDS} or None, got {outlier!r}")


def hand_path(
    via_points: np.ndarray,
    model: HandMotionModel,
    rng: np.random.Generator,
    outlier: str | None = None,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """One demonstration's intended hand motion, before any sensor.

    The first and last via-points stay fixed (object and box are where they are); inner
    via-points move by ``via_jitter_m``. Tremor and jerks fade in and out over the first
    and last 5 % of the motion so that the start and end positions are held; the idle
    time (``idle_before_s``, ``idle_after_s``) holds them before and after the motion.
    The motion lasts ``duration_s``, or ``pace_s_per_m`` times the smooth route's length,
    with the relative jitter ``duration_jitter``. An ``outlier`` (one of
    :data:`OUTLIER_KINDS`) is a failed or hesitant attempt at the same route: it draws the
    same numbers in the same order as a sound one (its via jitter first), so only its
    own path differs.

    Returns:
        (times [s] (N,), trembling path [m] (N, 3), smooth path [m] (N, 3)).
    """
    via = as_finite_array(via_points, "via_points", ndim=2, last_dim=3).copy()
    via[1:-1] += rng.normal(0.0, model.via_jitter_m, size=via[1:-1].shape)
    via = _attempt_via(via, outlier)
    mean_duration = model.duration_s
    if model.pace_s_per_m > 0:
        route = smooth_path(via, PACE_SAMPLES)
        mean_duration = model.pace_s_per_m * float(
            np.sum(np.linalg.norm(np.diff(route, axis=0), axis=1))
        )
    duration = mean_duration * (1.0 + rng.uniform(-model.duration_jitter, model.duration_jitter))
    n = max(round(duration * model.sample_rate_hz) + 1, 4)
    times = np.arange(n) / model.sample_rate_hz
    warp = 1.0 + rng.uniform(-model.speed_warp, model.speed_warp)
    smooth = smooth_path(via, n, warp)
    envelope = np.clip(np.minimum(times, times[-1] - times) / (0.05 * times[-1]), 0.0, 1.0)
    # Wander is drawn last: a model without it draws exactly what it drew before.
    disturbance = tremor(n, model, rng) + jerks(times, model, rng) + wander(n, model, rng)
    disturbance *= envelope[:, None]
    path = smooth + disturbance
    if outlier == "hesitation":
        # Stopped midway: held at the middle sample, then on.
        middle, hold = n // 2, round(HESITATION_S * model.sample_rate_hz)

        def stopped(a: np.ndarray) -> np.ndarray:
            return np.vstack([a[:middle], np.repeat(a[middle : middle + 1], hold, 0), a[middle:]])

        path, smooth = stopped(path), stopped(smooth)
        times = np.arange(len(path)) / model.sample_rate_hz
    before = round(model.idle_before_s * model.sample_rate_hz)
    after = round(model.idle_after_s * model.sample_rate_hz)
    if before or after:
        # Held still (the envelope holds the ends): the recorder ran before and after.
        def held(a: np.ndarray) -> np.ndarray:
            return np.vstack([np.repeat(a[:1], before, 0), a, np.repeat(a[-1:], after, 0)])

        path, smooth = held(path), held(smooth)
        times = np.arange(len(path)) / model.sample_rate_hz
    return times, path, smooth


def synthetic_demonstrations(
    via_points: np.ndarray,
    n_demos: int,
    rng: int | np.random.Generator,
    *,
    model: HandMotionModel | None = None,
    start_jitter_m: float = 0.01,
    n_points: int = 200,
) -> tuple[DemonstrationSet, list[np.ndarray]]:
    """Trembling demonstrations without a simulator (hand path + sensor noise).

    Args:
        via_points: Nominal via-points, shape (V, 3), in [m]; the first is the pick point.
        n_demos: Number of demonstrations (>= 2).
        rng: Seed or generator.
        model: Human motion parameters.
        start_jitter_m: Spread of the pick point in x-y (objects on a conveyor deviate).
        n_points: T of the resampled set.

    Returns:
        The resampled :class:`DemonstrationSet` and the raw recordings (N_i, 3).
    """
    gen = as_rng(rng)
    model = model or HandMotionModel()
    if n_demos < 2:
        raise InvalidInputError(f"at least 2 demonstrations are needed, got {n_demos}")
    raw, stamps = [], []
    for _ in range(n_demos):
        via = np.array(via_points, dtype=np.float64)
        via[0, :2] += gen.normal(0.0, start_jitter_m, size=2)
        times, path, _ = hand_path(via, model, gen)
        raw.append(path + gen.normal(0.0, model.sensor_noise_m, size=path.shape))
        stamps.append(times)
    return DemonstrationSet.from_recordings(raw, n_points=n_points, times=stamps), raw
