"""One adapter per learner: a method label made into what learns a carry path.

:func:`adapt_for` is the one place that turns a :class:`~lfd_sim.bench.methods.Method`
into an :data:`Adapt` (start point -> path) and fills its learning record: the runner's
cells (:mod:`lfd_sim.bench.runner`) and the dataset protocol (:mod:`lfd_sim.studies.evaluate`)
both call it, so a new learner is added here once and learns alike in both.

What a learner reads besides the demonstrations comes in a :class:`LearnerSetting`: gmr-bic's
K range and seed, a plug-in's seed, case id and obstacles, a given path's case and seed,
and how the GMR criteria choose their index (a cell searches its case's grid with shared,
cached fits; a dataset calls :func:`lfd_sim.learning.learn_path`). What it learned goes to
a :class:`LearningSink` (the runner's per-method plan, or a plain record for a dataset):
the learning record, the trace of a recorded cell, and time spent while adapting.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field, replace
from typing import Any, Protocol

import numpy as np

from lfd_sim.baselines import fit_dmp
from lfd_sim.baselines.cv_likelihood import CVLikelihoodPolicy, fit_cv_likelihood
from lfd_sim.baselines.dp_gmm import DPGMMPolicy, fit_dp_gmm
from lfd_sim.baselines.gmr_bic import BENCHMARK_PATIENCE, GMRBICPolicy, fit_gmr_bic
from lfd_sim.baselines.promp import fit_promp
from lfd_sim.baselines.trivial import (
    TRIVIAL_LEARNERS,
    mean_demo,
    nearest_demo,
    release_point,
    straight_path,
)
from lfd_sim.bench.given_paths import path_for_seed, read_given_path
from lfd_sim.bench.learners import LearnerContext, checked_path, resolve
from lfd_sim.bench.methods import Method
from lfd_sim.errors import InvalidInputError
from lfd_sim.learning import (
    DemonstrationSet,
    curvature,
    cut_in,
    even_in_length,
    reproduction_variance,
)
from lfd_sim.learning.learn import K_GRID
from lfd_sim.learning.path.geometry import Obstacle
from lfd_sim.results.records import AxisValues, LearningRecord, PathCurvature

#: A learned carry path's adaptation: start point (3,) [m] -> path (N, 3) [m].
Adapt = Callable[[np.ndarray], np.ndarray]


class LearningSink(Protocol):
    """Where a learner puts what it learned (the runner's plan has these attributes).

    Attributes:
        learning: The learning record, replaced as the learner fills it in.
        trace: A recorded cell's trace (``cut`` and ``adapted`` are set), or None.
        timings: Wall times [s]; a learner fitted at the start adds to ``learning_s``.
    """

    learning: LearningRecord
    trace: Any
    timings: dict[str, float]


@dataclass
class DatasetSink:
    """A :class:`LearningSink` outside a cell (no trace)."""

    learning: LearningRecord = field(default_factory=LearningRecord)
    trace: Any = None
    timings: dict[str, float] = field(default_factory=dict)


#: How the GMR criteria choose and adapt a path: (method, sink) -> (adaptation, a key of
#: the chosen path: equal keys, equal carry paths).
GmrLearner = Callable[[Method, LearningSink], tuple[Adapt, bytes | None]]


@dataclass(frozen=True)
class LearnerSetting:
    """What learners read besides the demonstrations.

    Attributes:
        gmr: The GMR criteria's search and cut-in (see :data:`GmrLearner`).
        case_id: The case (or dataset shape) learned on.
        seed: The cell's seed (a given path's file is chosen by it).
        k_values: The Ks gmr-bic and cv-ll choose from, ascending; dp-gmm's upper bound
            is the greatest (a case's k_min to k_max; a dataset's, the default grid's).
        gmr_bic_seed: gmr-bic's EM seed.
        plugin_seed: A plug-in's seed (``LearnerContext.seed``).
        obstacles: The case's obstacles, for a plug-in (none on a dataset).
        gmr_bic_fits: gmr-bic's fitted policy per K values, shared by the cases of a
            sibling group (their demonstrations are the same).
    """

    gmr: GmrLearner
    case_id: str
    seed: int = 0
    k_values: tuple[int, ...] = K_GRID
    gmr_bic_seed: int = 0
    plugin_seed: int = 0
    obstacles: tuple[Obstacle, ...] = ()
    gmr_bic_fits: dict[tuple[int, ...], GMRBICPolicy] = field(default_factory=dict)


def adapt_for(
    method: Method, demos: DemonstrationSet, sink: LearningSink, setting: LearnerSetting
) -> tuple[Adapt, bytes | None]:
    """Fit ``method`` on ``demos`` (positions in [m]) and return its adaptation and the
    chosen path's key (GMR criteria; None for the others, whose paths depend on the start).

    Raises:
        InvalidInputError: a method no learner here knows.
        Exception: whatever the learner raises (a cell records it as its reason).
    """
    if method.searches:
        return setting.gmr(method, sink)
    if method.learner == "plugin":
        return _learn_plugin(method, demos, sink, setting), None
    if method.learner == "path":
        return _given_path(method, sink, setting), None
    if method.learner in TRIVIAL_LEARNERS:
        return _learn_trivial(method, demos, sink), None
    if method.learner == "promp":
        return _learn_promp(demos, sink), None
    if method.learner == "gmr-bic":
        return _learn_gmr_bic(demos, sink, setting), None
    if method.learner in ("dp-gmm", "cv-ll"):
        return _learn_model_selection(method.learner, demos, sink, setting), None
    if method.learner == "dmp":
        return _learn_dmp(demos, sink), None
    raise InvalidInputError(f"method {method.label!r} has no learner")


def reproduced_curvature(path_m: np.ndarray) -> PathCurvature:
    """Curvature [1/m] of a reproduced path (before any adaptation), resampled evenly in
    length first: a time-sampled path slows down near its ends, where curvature of the
    raw samples is noise."""
    even = even_in_length(path_m, path_m.shape[0])
    out = {}
    for plane in (None, "xy", "xz"):
        kappa = curvature(even, plane)
        name = plane or "3d"
        out[f"mean_{name}_per_m"] = float(kappa.mean())
        out[f"max_{name}_per_m"] = float(kappa.max())
    return PathCurvature(**out)


def _traced(sink: LearningSink, path: np.ndarray, cut: Any = None) -> np.ndarray:
    """Keep the commanded path (and the cut-in) in a recorded cell's trace."""
    if sink.trace is not None:
        if cut is not None:
            sink.trace.cut = cut
        sink.trace.adapted = path
    return path


def _learn_dmp(demos: DemonstrationSet, sink: LearningSink) -> Adapt:
    """Fit the DMP; at the grasp its start is set to the grasp point."""
    policy = fit_dmp(demos)
    reproduced = policy.rollout()  # from the demos' own start, for the variance of Tables 4-7
    variance = reproduction_variance(reproduced * 1000.0, demos.positions_mm)
    sink.learning = replace(
        sink.learning,
        criterion=None,
        n_weights_per_dim=policy.n_weights_per_dim,
        variance=AxisValues.of(variance),
    )
    sink.learning = replace(sink.learning, curvature=reproduced_curvature(reproduced))
    return lambda grasp: _traced(sink, policy.adapt(grasp))


def _baseline_record(
    sink: LearningSink,
    learner: str,
    reproduced_m: np.ndarray,
    demos: DemonstrationSet,
    **fields: Any,
) -> None:
    """A third-party baseline's learning record: its name, its reproduction's variance
    to the demos and curvature (before any adaptation), and its own ``fields``."""
    variance = reproduction_variance(reproduced_m * 1000.0, demos.positions_mm)
    sink.learning = replace(
        sink.learning,
        criterion=None,
        learner=learner,
        variance=AxisValues.of(variance),
        curvature=reproduced_curvature(reproduced_m),
        **fields,
    )


def _learn_promp(demos: DemonstrationSet, sink: LearningSink) -> Adapt:
    """Fit the ProMP; at the grasp it is conditioned to start there."""
    policy = fit_promp(demos)
    _baseline_record(
        sink, "promp", policy.reproduce(), demos, n_weights_per_dim=policy.n_weights_per_dim
    )
    return lambda grasp: _traced(sink, policy.adapt(grasp))


def _learn_gmr_bic(demos: DemonstrationSet, sink: LearningSink, setting: LearnerSetting) -> Adapt:
    """Fit the gmr package's GMM over the K range (stopped by :data:`BENCHMARK_PATIENCE`),
    keep the least BIC; the cut-in adapts its GMR path at the grasp, as for the project's
    GMR methods."""
    ks = setting.k_values
    policy = setting.gmr_bic_fits.get(ks)
    if policy is None:
        policy = fit_gmr_bic(
            demos,
            ks,
            seed=setting.gmr_bic_seed,
            patience=BENCHMARK_PATIENCE,
        )
        setting.gmr_bic_fits[ks] = policy
    path_m = policy.reproduce()
    _baseline_record(sink, "gmr-bic", path_m, demos, n_components=policy.n_components)

    def adapt(grasp: np.ndarray) -> np.ndarray:
        cut = cut_in(path_m, grasp)
        return _traced(sink, cut.points, cut)

    return adapt


def _learn_model_selection(
    learner: str, demos: DemonstrationSet, sink: LearningSink, setting: LearnerSetting
) -> Adapt:
    """A model-selection baseline (the Dirichlet-process GMM, or K by cross-validated
    likelihood) over the setting's K values; the cut-in adapts its GMR path at the grasp."""
    policy: DPGMMPolicy | CVLikelihoodPolicy
    if learner == "dp-gmm":
        policy = fit_dp_gmm(demos, max(setting.k_values), seed=setting.gmr_bic_seed)
    else:
        policy = fit_cv_likelihood(demos, setting.k_values, seed=setting.gmr_bic_seed)
    path_m = policy.reproduce()
    _baseline_record(sink, learner, path_m, demos, n_components=policy.n_components)

    def adapt(grasp: np.ndarray) -> np.ndarray:
        cut = cut_in(path_m, grasp)
        return _traced(sink, cut.points, cut)

    return adapt


def _learn_trivial(method: Method, demos: DemonstrationSet, sink: LearningSink) -> Adapt:
    """A trivial baseline (:mod:`lfd_sim.baselines.trivial`): its path at the grasp.

    The variance and curvature on file are those of the path before the cut-in (the mean,
    the chosen demonstration, the straight line), as for the other learners.
    """
    sink.learning = replace(sink.learning, criterion=None, learner=method.learner)

    def adapt(grasp: np.ndarray) -> np.ndarray:
        cut = None
        if method.learner == "straight":
            path = straight_path(grasp, release_point(demos), demos.positions.shape[1])
            base = path
        else:
            base = (
                mean_demo(demos) if method.learner == "mean-demo" else nearest_demo(demos, grasp)[1]
            )
            cut = cut_in(base, grasp)
            path = cut.points
        sink.learning = replace(
            sink.learning,
            variance=AxisValues.of(reproduction_variance(base * 1000.0, demos.positions_mm)),
            curvature=reproduced_curvature(base),
        )
        return _traced(sink, path, cut)

    return adapt


def _given_path(method: Method, sink: LearningSink, setting: LearnerSetting) -> Adapt:
    """A carry path from a file, adapted at the grasp by the cut-in as a learned path is."""
    given = read_given_path(path_for_seed(method.plugin, setting.case_id, setting.seed))
    sink.learning = replace(
        sink.learning,
        criterion=None,
        learner=given.record,
        curvature=reproduced_curvature(given.points),
    )

    def adapt(grasp: np.ndarray) -> np.ndarray:
        cut = cut_in(given.points, grasp)
        return _traced(sink, cut.points, cut)

    return adapt


def _learn_plugin(
    method: Method, demos: DemonstrationSet, sink: LearningSink, setting: LearnerSetting
) -> Adapt:
    """A plug-in learner, fitted at the grasp (where the path must start)."""
    learner = resolve(method.plugin)
    sink.learning = replace(sink.learning, criterion=None, learner=method.plugin)
    goal = demos.positions[:, -1].mean(axis=0)

    def adapt(grasp: np.ndarray) -> np.ndarray:
        t0 = time.perf_counter()
        context = LearnerContext(
            start=np.array(grasp, dtype=np.float64),
            goal=goal.copy(),
            obstacles=setting.obstacles,
            seed=setting.plugin_seed,
            case_id=setting.case_id,
        )
        path = checked_path(learner.fit(demos, context), method.label)
        sink.timings["learning_s"] = sink.timings.get("learning_s", 0.0) + (
            time.perf_counter() - t0
        )
        sink.learning = replace(sink.learning, curvature=reproduced_curvature(path))
        return _traced(sink, path)

    return adapt
