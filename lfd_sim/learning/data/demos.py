"""Demonstration sets: n demonstrations resampled to T points evenly in time.

Positions arrive in metres (simulation SI units). The criteria work in millimetres
(see ``docs/DEFINITIONS.md``), so :attr:`DemonstrationSet.positions_mm` is what learning uses.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from lfd_sim.errors import DemonstrationError
from lfd_sim.learning.checks import as_finite_array

M_TO_MM = 1000.0


@dataclass(frozen=True, eq=False)
class DemonstrationSet:
    """n demonstrations of the same task, each with T points evenly spaced in time.

    Attributes:
        positions: TCP positions, shape (n_demos, T, 3), in [m].
        durations: Duration of each raw recording, shape (n_demos,), in [s]
            (the resampled arrays drop the timing; GMR time is the step index).
    """

    positions: np.ndarray
    durations: np.ndarray

    def __post_init__(self) -> None:
        positions = as_finite_array(
            self.positions, "demos", ndim=3, last_dim=3, error=DemonstrationError
        )
        if positions.shape[0] < 2:
            raise DemonstrationError(
                f"at least 2 demonstrations are needed to learn a path, got {positions.shape[0]}"
            )
        if positions.shape[1] < 2:
            raise DemonstrationError(
                f"each demonstration needs at least T=2 points, got T={positions.shape[1]}"
            )
        durations = as_finite_array(self.durations, "durations", ndim=1, error=DemonstrationError)
        if durations.shape[0] != positions.shape[0] or np.any(durations <= 0):
            raise DemonstrationError(
                f"durations must hold {positions.shape[0]} positive values, got {durations}"
            )
        positions.setflags(write=False)
        durations.setflags(write=False)
        object.__setattr__(self, "positions", positions)
        object.__setattr__(self, "durations", durations)

    @classmethod
    def from_positions(cls, positions: np.ndarray, duration: float = 1.0) -> DemonstrationSet:
        """Wrap already-resampled positions, shape (n_demos, T, 3) in [m]."""
        n = np.shape(positions)[0] if np.ndim(positions) >= 1 else 0
        return cls(np.asarray(positions, dtype=np.float64), np.full(n, float(duration)))

    @classmethod
    def from_recordings(
        cls,
        recordings: Sequence[np.ndarray],
        n_points: int = 200,
        times: Sequence[np.ndarray] | None = None,
    ) -> DemonstrationSet:
        """Resample raw recordings of different lengths to ``n_points`` evenly in time.

        Args:
            recordings: One array per demonstration, shape (T_i, 3), in [m].
            n_points: T, the number of points every resampled demonstration has.
            times: Optional timestamps per recording, shape (T_i,), strictly increasing,
                in [s]. Without them each recording is taken as uniformly sampled over
                one second.

        Returns:
            The resampled set; linear interpolation in time between recorded samples.

        Raises:
            DemonstrationError: fewer than 2 recordings, a recording with fewer than 2
                samples, non-finite values, or timestamps that do not increase.
        """
        if n_points < 2:
            raise DemonstrationError(f"n_points (T) must be at least 2, got {n_points}")
        if len(recordings) < 2:
            raise DemonstrationError(
                f"at least 2 demonstrations are needed to learn a path, got {len(recordings)}"
            )
        if times is not None and len(times) != len(recordings):
            raise DemonstrationError(
                f"got {len(times)} timestamp arrays for {len(recordings)} recordings"
            )
        resampled, durations = [], []
        for i, raw in enumerate(recordings):
            points = as_finite_array(
                raw, f"recording {i}", ndim=2, last_dim=3, error=DemonstrationError
            )
            if points.shape[0] < 2:
                raise DemonstrationError(
                    f"recording {i} needs at least 2 samples, got {points.shape[0]}"
                )
            stamps = recording_times(times, i, points.shape[0])
            query = np.linspace(stamps[0], stamps[-1], n_points)
            resampled.append(
                np.stack([np.interp(query, stamps, points[:, a]) for a in range(3)], axis=1)
            )
            durations.append(stamps[-1] - stamps[0])
        return cls(np.stack(resampled), np.asarray(durations))

    @property
    def n_demos(self) -> int:
        """Number of demonstrations n."""
        return int(self.positions.shape[0])

    @property
    def n_points(self) -> int:
        """Number of points T per demonstration."""
        return int(self.positions.shape[1])

    @property
    def positions_mm(self) -> np.ndarray:
        """Positions in [mm], shape (n_demos, T, 3): the unit of the criteria."""
        return self.positions * M_TO_MM

    @property
    def time_steps(self) -> np.ndarray:
        """GMM time input t = 0..T-1, shape (T,), in steps."""
        return np.arange(self.n_points, dtype=np.float64)


def recording_times(times: Sequence[np.ndarray] | None, i: int, n_samples: int) -> np.ndarray:
    """Timestamps of recording ``i`` (n_samples,): ``times[i]`` checked to increase
    strictly, or an even grid over [0, 1] when no timestamps are given.

    Raises:
        DemonstrationError: timestamps of the wrong length, non-finite or not increasing.
    """
    if times is None:
        return np.linspace(0.0, 1.0, n_samples)
    stamps = as_finite_array(times[i], f"times[{i}]", ndim=1, error=DemonstrationError)
    if stamps.shape[0] != n_samples or np.any(np.diff(stamps) <= 0):
        raise DemonstrationError(
            f"times[{i}] must be strictly increasing with {n_samples} entries, "
            f"got {stamps.shape[0]} entries"
        )
    return stamps


def stack_time_position(time_steps: np.ndarray, positions: np.ndarray) -> np.ndarray:
    """Build GMM training data: rows (t, x, y, z) (or (t, p_1..p_D)).

    Args:
        time_steps: Shape (T,).
        positions: Shape (n, T, D).

    Returns:
        Shape (n * T, 1 + D), demonstrations concatenated in order.
    """
    n, t_len, d = positions.shape
    t_col = np.broadcast_to(time_steps[None, :, None], (n, t_len, 1))
    return np.concatenate([t_col, positions], axis=2).reshape(n * t_len, 1 + d)
