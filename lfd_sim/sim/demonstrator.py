"""The trembling human demonstrator (kinesthetic teaching), recorded in the simulator.

A person drags the arm along a hand path through the case's via-points (minimum-jerk
speed profile, per-demo variation of start, via-points, duration and speed profile, with
tremor and occasional jerks: :mod:`lfd_sim.learning.data.synthetic`). The simulated arm
follows that hand through mink IK and physics; the demonstration is the tcp path the
arm actually followed, plus sensor noise, as a free-driven arm records it. The arm's IK
steps and joint servos low-pass the hand: a shakier hand gives a shakier demonstration,
however far the arm lags, never a failed recording. So every demo is reachable by
construction; one that touches an obstacle is rejected and redrawn, and the rejections
are counted. A draw whose demonstrations cannot be recorded at all (too many rejections,
a diverged simulation) is the demonstrator's failure, and sweeps count it as a
discarded draw, never as a method's.
"""

from __future__ import annotations

import json
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path

import mujoco
import numpy as np

from lfd_sim import __version__
from lfd_sim.errors import InvalidInputError, SimulationError
from lfd_sim.learning.checks import as_rng
from lfd_sim.learning.data.demos import DemonstrationSet
from lfd_sim.learning.data.recording_stats import motion_span
from lfd_sim.learning.data.synthetic import OUTLIER_KINDS, hand_path, smooth_path
from lfd_sim.sim.physics import GRIPPER_OPEN, CellSim
from lfd_sim.sim.scene import HOME_Q, Cell
from lfd_sim.sim.tracker import IKSolver, min_jerk_profile

PARKED_OBJECT = np.array([-0.6, -0.6, 0.02])  # out of the way while demonstrating
#: What a recorded state holds: everything mj_step reads (mjSTATE_INTEGRATION: time, qpos,
#: qvel, act, the constraint solver's warm start, controls, applied forces, mocap). The
#: narrower mjSTATE_FULLPHYSICS lacks the warm start, and a replay from it drifts ~1e-10.
STATE_SPEC = mujoco.mjtState.mjSTATE_INTEGRATION
STATE_SPEC_NAME = "mjSTATE_INTEGRATION"


@dataclass(frozen=True, eq=False)
class Demonstrations:
    """Recorded demonstrations of one case.

    Attributes:
        demos: Resampled set, shape (n, T, 3), in [m].
        raw: Recorded tcp paths, each (N_i, 3), in [m].
        times: Their timestamps, each (N_i,), in [s].
        hands: The intended (trembling) hand paths, each (N_i, 3), in [m].
        rejected: Demos redrawn because the arm touched an obstacle.
        metadata: Seed, case, parameters and versions.
        states: When recorded (``record_states``), MuJoCo's state after each sample's
            control step, each (N_i, mj_stateSize(INTEGRATION)): with ``ctrls`` it
            replays the demonstration bit for bit (``mj_setState``).
        ctrls: The actuator controls applied at each sample, each (N_i, nu).
        intended: The path each demonstration means, the smooth path through the case's
            via-points from that demonstration's own start: without its tremor, wander,
            jerks and its own via-point jitter, which no learner can know from the others.
            Each (N_i, 3), in [m]: the ground truth of "remove the tremor, keep the
            shape". None where it is not known (demonstrations read from a file).
        motion: Each recording's motion as (first, last) sample, both included: the
            recording without the idle time before and after it (the shared trimming,
            :func:`~lfd_sim.learning.data.recording_stats.motion_span`), which is what
            ``demos`` is resampled from. None: the whole recording.
    """

    demos: DemonstrationSet
    raw: tuple[np.ndarray, ...]
    times: tuple[np.ndarray, ...]
    hands: tuple[np.ndarray, ...]
    rejected: int
    metadata: dict
    states: tuple[np.ndarray, ...] | None = None
    ctrls: tuple[np.ndarray, ...] | None = None
    intended: tuple[np.ndarray, ...] | None = None
    motion: tuple[tuple[int, int], ...] | None = None

    def moving(self) -> list[tuple[np.ndarray, np.ndarray]]:
        """Each recording's motion as (times from its start [s], tcp path [m]): what the
        methods learn from and are compared with, without the idle time."""
        spans = self.motion or tuple((0, len(r) - 1) for r in self.raw)
        return [
            (t[a : b + 1] - t[a], r[a : b + 1])
            for (a, b), t, r in zip(spans, self.times, self.raw, strict=True)
        ]

    def to_arrays(self) -> dict[str, np.ndarray]:
        """The arrays of the ``.npz`` layout: ``resampled``, ``durations``, and
        ``raw_i``, ``times_i``, ``hand_i`` (and ``intended_i`` where known) per
        demonstration."""
        arrays = {"resampled": self.demos.positions, "durations": self.demos.durations}
        for i, (r, t, h) in enumerate(zip(self.raw, self.times, self.hands, strict=True)):
            arrays[f"raw_{i}"], arrays[f"times_{i}"], arrays[f"hand_{i}"] = r, t, h
        for i, path in enumerate(self.intended or ()):
            arrays[f"intended_{i}"] = path
        if self.motion is not None:
            arrays["motion"] = np.array(self.motion, dtype=np.int64)
        return arrays

    @classmethod
    def from_arrays(cls, arrays: Mapping[str, np.ndarray], metadata: dict) -> Demonstrations:
        """Inverse of :meth:`to_arrays` (``arrays``: a mapping such as an open ``.npz``).

        Raises:
            KeyError, ValueError: arrays or metadata of another layout.
        """
        n = int(metadata["n_demos"])
        intended = (
            tuple(arrays[f"intended_{i}"] for i in range(n)) if "intended_0" in arrays else None
        )
        motion = (
            tuple((int(a), int(b)) for a, b in arrays["motion"]) if "motion" in arrays else None
        )
        return cls(
            DemonstrationSet(arrays["resampled"], arrays["durations"]),
            tuple(arrays[f"raw_{i}"] for i in range(n)),
            tuple(arrays[f"times_{i}"] for i in range(n)),
            tuple(arrays[f"hand_{i}"] for i in range(n)),
            int(metadata["rejected"]),
            metadata,
            intended=intended,
            motion=motion,
        )

    def save(self, path: str | Path) -> None:
        """Write ``path`` (.npz arrays) and ``path`` with .json (metadata)."""
        path = Path(path).with_suffix(".npz")
        try:
            # numpy's stubs read **kwds as its allow_pickle flag; these are arrays by name.
            np.savez_compressed(path, **self.to_arrays())  # type: ignore[arg-type]
            path.with_suffix(".json").write_text(json.dumps(self.metadata, indent=2))
        except OSError as exc:
            raise InvalidInputError(
                f"cannot write demonstrations to {path}: {exc.strerror}"
            ) from None

    @classmethod
    def load(cls, path: str | Path) -> Demonstrations:
        """Read what :meth:`save` wrote."""
        path = Path(path).with_suffix(".npz")
        try:
            with np.load(path) as data:
                meta = json.loads(path.with_suffix(".json").read_text())
                return cls.from_arrays(data, meta)
        except (OSError, ValueError, KeyError) as exc:
            raise InvalidInputError(f"cannot read demonstrations from {path}: {exc}") from None


def physics_steps_per_sample(cell: Cell) -> int:
    """MuJoCo steps between two samples of a demonstration (the control period)."""
    return max(1, round(1.0 / cell.case.demos.motion.sample_rate_hz / cell.model.opt.timestep))


def record_demonstration(
    cell: Cell,
    hand: np.ndarray,
    control_dt: float,
    sensor_noise_m: float,
    rng: np.random.Generator,
    physics: list[tuple[np.ndarray, np.ndarray]] | None = None,
) -> np.ndarray | None:
    """Drag the simulated arm along ``hand`` (N, 3) [m]; the recorded tcp path, or None
    if the arm or gripper touched an obstacle.

    With ``physics``, the demonstration's MuJoCo states (N, mj_stateSize) and controls
    (N, nu) after each sample's control step are appended to it as one pair (only for a
    demonstration that is kept). Recording them draws nothing from ``rng``.

    Raises:
        SimulationError: the simulation diverged.
    """
    sim = CellSim(cell, control_dt)
    ik = IKSolver(cell, control_dt, collision_avoidance=False)
    sim.reset(HOME_Q, PARKED_OBJECT)
    ik.reset(HOME_Q)
    for target in min_jerk_profile(np.stack([ik.tcp(), hand[0]]), 0.3, control_dt):
        if not sim.step(ik.q, ik.step(target), GRIPPER_OPEN):
            raise SimulationError("sim_unstable", "diverged while moving to the demo start")
    recorded = np.empty_like(hand)
    m, d = cell.model, sim.data
    if physics is not None:
        states = np.empty((len(hand), mujoco.mj_stateSize(m, STATE_SPEC)))
        ctrls = np.empty((len(hand), m.nu))
    for i, target in enumerate(hand):
        if not sim.step(ik.q, ik.step(target), GRIPPER_OPEN):
            raise SimulationError("sim_unstable", "diverged during a demonstration")
        # Wherever the arm lags the hand, the arm's own tcp is the demonstration (a
        # free-driven arm records what it did, not what the hand meant).
        recorded[i] = sim.tcp
        if physics is not None:
            mujoco.mj_getState(m, d, states[i], STATE_SPEC)
            ctrls[i] = d.ctrl
    if sim.contact.time is not None:
        return None
    if physics is not None:
        physics.append((states, ctrls))
    return recorded + rng.normal(0.0, sensor_noise_m, size=recorded.shape)


def _motion_samples(times: np.ndarray, raw: np.ndarray) -> tuple[int, int]:
    """(first, last) sample of a recording's motion (:func:`motion_span`'s times)."""
    start, end = motion_span(times, raw)
    first = int(np.searchsorted(times, start, side="left"))
    last = int(np.searchsorted(times, end, side="right")) - 1
    return first, max(last, first + 1)


def generate_demonstrations(
    cell: Cell,
    rng: int | np.random.Generator,
    n_demos: int | None = None,
    max_rejections: int = 50,
    record_states: bool = False,
) -> Demonstrations:
    """Record ``n_demos`` (default: the case's) trembling demonstrations; the case's set
    (``n_demos`` not given) ends with its ``outliers`` failed or hesitant attempts and
    starts with the demonstrations that take its second route
    (:meth:`~lfd_sim.task.spec.DemoSpec.route`).

    The hand path is sampled at the control rate (``motion.sample_rate_hz`` sets it).
    ``record_states`` also keeps MuJoCo's states and controls per sample (for a
    replayable HDF5 export); the demonstrations are the same bits either way.

    Raises:
        SimulationError: more than ``max_rejections`` demos touched obstacles (the case's
            via-points or tremor leave too little room), or the simulation diverged.
    """
    gen = as_rng(rng)
    spec = cell.case.demos
    n = spec.n if n_demos is None else int(n_demos)
    # Outliers belong to the training set; other sets (the held-out ones) are sound.
    outliers = spec.outliers if n_demos is None else 0
    if n < 2:
        raise InvalidInputError(f"at least 2 demonstrations are needed, got {n}")
    control_dt = 1.0 / spec.motion.sample_rate_hz
    raw: list[np.ndarray] = []
    times: list[np.ndarray] = []
    hands: list[np.ndarray] = []
    intended: list[np.ndarray] = []  # each demonstration's via-points (its own start)
    physics: list[tuple[np.ndarray, np.ndarray]] | None = [] if record_states else None
    rejected = 0
    while len(raw) < n:
        # The route: the first of the training set may take the layout's other one.
        via = np.array(spec.route(len(raw), training=n_demos is None), dtype=np.float64)
        via[0, :2] += gen.normal(0.0, spec.start_jitter_m, size=2)
        # The last ``outliers`` of the set are failed or hesitant attempts, the kinds in
        # turn; recorded after the sound ones, they leave those as they were.
        attempt = len(raw) - (n - outliers)
        outlier = OUTLIER_KINDS[attempt % len(OUTLIER_KINDS)] if attempt >= 0 else None
        t, hand, _ = hand_path(via, spec.motion, gen, outlier)
        recorded = record_demonstration(
            cell, hand, control_dt, spec.motion.sensor_noise_m, gen, physics
        )
        if recorded is None:
            rejected += 1
            if rejected > max_rejections:
                raise SimulationError(
                    "demo_collision",
                    f"{rejected} demonstrations touched obstacles; widen the case's "
                    "clearances or lower its via_jitter_m / tremor",
                )
            continue
        raw.append(recorded)
        times.append(t)
        hands.append(hand)
        intended.append(via)
    # The shared trimming: every method learns from the motion, without the idle time.
    motion = tuple(_motion_samples(t, r) for t, r in zip(times, raw, strict=True))
    moving = [r[a : b + 1] for (a, b), r in zip(motion, raw, strict=True)]
    stamps = [t[a : b + 1] - t[a] for (a, b), t in zip(motion, times, strict=True)]
    demos = DemonstrationSet.from_recordings(moving, n_points=spec.n_points, times=stamps)
    meant = tuple(smooth_path(v, len(m)) for v, m in zip(intended, moving, strict=True))
    metadata = {
        "case": cell.case.id,
        "case_source": cell.case.source,
        "case_hash": cell.case.content_hash,
        # The seed when one was given (a Generator carries no number to record).
        "seed": int(rng) if isinstance(rng, int | np.integer) else None,
        "n_demos": n,
        "rejected": rejected,
        "n_points": spec.n_points,
        "motion": {k: getattr(spec.motion, k) for k in spec.motion.__dataclass_fields__},
        "versions": {"lfd_sim": __version__, "mujoco": mujoco.__version__, "numpy": np.__version__},
    }
    return Demonstrations(
        demos,
        tuple(raw),
        tuple(times),
        tuple(hands),
        rejected,
        metadata,
        states=None if physics is None else tuple(s for s, _ in physics),
        ctrls=None if physics is None else tuple(c for _, c in physics),
        intended=meant,
        motion=motion,
    )
