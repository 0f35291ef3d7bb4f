"""One cell = (case, seed, method): demos -> learning -> cut-in -> tracked pick-and-place.

Whatever goes wrong inside a cell (IK cannot reach, simulation diverges, a degenerate
fit) becomes the cell's failure reason; :func:`run_cell` only raises for bad arguments.

One concept: the grouped run of one (case, seed), or of a sibling group (a case and its
``offset``/``takt`` levels at one seed, which share their demonstrations), whose stages
(demos, shared evaluators and searches, learning per method, the shared pick, the branched
places, a takt level's borrowed episodes) pass one plan per method along; the learning
record and the trace are what those stages keep. What each learner does is
:mod:`lfd_sim.bench.adapters`'; the demonstrations a cell starts from are
:mod:`lfd_sim.bench.cell_demos`' and the GMR criteria's search :mod:`lfd_sim.bench.gmr_search`'.
"""

from __future__ import annotations

import math
import time
import traceback
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from lfd_sim.baselines.gmr_bic import GMRBICPolicy
from lfd_sim.bench.adapters import Adapt, LearnerSetting, adapt_for, reproduced_curvature
from lfd_sim.bench.cell_demos import cached_cell, episode_start_xy, record_demos, record_heldout
from lfd_sim.bench.gmr_search import make_evaluator, search, search_record
from lfd_sim.bench.heldout import heldout_errors
from lfd_sim.bench.methods import Method
from lfd_sim.bench.seeds import CellSeeds, cell_seeds
from lfd_sim.errors import InvalidInputError, LfdSimError, SimulationError
from lfd_sim.learning import (
    CRITERIA,
    CutIn,
    DemonstrationSet,
    FittedGMM,
    IndexEvaluation,
    IndexEvaluator,
    SearchResult,
    cut_in,
    linear_blend,
    reproduction_variance,
    single_threaded,
    straight_join,
)
from lfd_sim.results.episodes import EpisodeResult
from lfd_sim.results.records import AxisValues, LearningRecord
from lfd_sim.sim import (
    Demonstrations,
    EpisodeOutcome,
    PickAndPlace,
    obstacle_primitives,
)
from lfd_sim.sim.episode import TIMINGS, with_takt
from lfd_sim.sim.scene import Cell
from lfd_sim.task.spec import CaseSpec, demonstration_hash
from lfd_sim.versions import versions

if TYPE_CHECKING:
    from lfd_sim.bench.cache import Cache


@dataclass(eq=False)
class CellTrace:
    """Everything a recording of one cell shows; fields stay None past a failure.

    Attributes:
        cell: The compiled case.
        demos: The recorded demonstrations.
        search: The method's search (with its trace).
        chosen: The chosen index's evaluation (GMM, reproduced path in mm).
        noisy_mm: The noise-enhanced demonstrations fitted there, (n', T, 3), in [mm].
        choices: Each criterion's own choice (same evaluator, seeds and budget).
        cut: The cut-in applied at the grasp point (GMR methods).
        adapted: The carry path actually commanded, (N, 3) in [m] (cut-in or DMP).
        outcome: The executed episode, with body poses.
        comparison_s: Wall time of the other criteria's searches, in [s].
    """

    cell: Cell
    demos: Demonstrations | None = None
    search: SearchResult | None = None
    chosen: IndexEvaluation | None = None
    noisy_mm: np.ndarray | None = None
    choices: dict[str, IndexEvaluation] = field(default_factory=dict)
    cut: CutIn | None = None
    adapted: np.ndarray | None = None
    outcome: EpisodeOutcome | None = None
    comparison_s: float = 0.0


def _learn_gmr(
    case: CaseSpec,
    method: Method,
    recorded: Demonstrations,
    seeds: CellSeeds,
    plan: _Plan,
    evaluator: IndexEvaluator,
    searched: Callable[[Method], tuple[SearchResult, float | None]] | None = None,
) -> tuple[Adapt, bytes | None]:
    """Search (mu, sigma, K), reproduce the chosen path; the cut-in adapts it at the grasp:
    the GMR criteria's learner in a cell (:data:`~lfd_sim.bench.adapters.GmrLearner`).

    ``searched``: the method's search, memoised across the cases of a sibling group
    (:class:`_SharedFits`); None runs :func:`search` here.

    Returns:
        The adaptation (grasp point -> carry path) and the chosen path's key (its bytes:
        equal keys, equal carry paths).
    """
    trace = plan.trace
    found, sf = searched(method) if searched is not None else search(case, method, evaluator, seeds)
    chosen = evaluator.evaluate(found.best_index)
    plan.learning = replace(
        plan.learning,
        criterion=method.criterion,
        search=search_record(found, sf, chosen, evaluator.space.size),
        variance=AxisValues.of(reproduction_variance(chosen.path_mm, recorded.demos.positions_mm)),
    )
    path_m = chosen.path_mm / 1000.0
    plan.learning = replace(plan.learning, curvature=reproduced_curvature(path_m))
    if trace is not None:
        t0 = time.perf_counter()
        trace.demos, trace.search, trace.chosen = recorded, found, chosen
        trace.noisy_mm = evaluator.noisy_demos(found.best_index)
        trace.choices[method.criterion] = chosen
        for other in CRITERIA:
            if other != method.criterion:
                other_found, _ = search(case, method, evaluator, seeds, other)
                trace.choices[other] = evaluator.evaluate(other_found.best_index)
        trace.comparison_s = time.perf_counter() - t0

    if method.adaptation != "cut-in":
        start_at = straight_join if method.adaptation == "join" else linear_blend

        def ablated(grasp: np.ndarray) -> np.ndarray:
            points = start_at(path_m, grasp)
            if trace is not None:
                trace.adapted = points
            return points

        # The key names the adaptation: the same chosen path started otherwise is another
        # carry path, never the cut-in's episode.
        return ablated, chosen.path_mm.tobytes() + method.adaptation.encode()

    def adapt(grasp: np.ndarray) -> np.ndarray:
        cut = cut_in(path_m, grasp)
        if trace is not None:
            trace.cut, trace.adapted = cut, cut.points
        return cut.points

    return adapt, chosen.path_mm.tobytes()


def run_cell(
    case: CaseSpec,
    seed: int,
    method: Method,
    cache: Cache | None = None,
    timing: str = "topp",
) -> EpisodeResult:
    """Run one cell; never raises for what happens inside the cell."""
    return _execute_group([(case, (method,))], seed, traced=False, cache=cache, timing=timing)[0][0]


def run_group(
    case: CaseSpec,
    seed: int,
    methods: Sequence[Method],
    cache: Cache | None = None,
    timing: str = "topp",
) -> list[EpisodeResult]:
    """Run every method of one (case, seed), doing shared work once.

    The demonstrations are recorded once; methods whose fits coincide (same index space,
    noise and seeds) share one evaluator, so no index is fitted twice; the pick (approach,
    descend, grasp, lift) is simulated once and every carry path branches from a copy
    of its state; methods that chose the same path share one simulated episode. Each
    result equals :func:`run_cell`'s for that method, bit for bit (wall times aside).

    With a :class:`~lfd_sim.bench.cache.Cache`, demonstrations and fits computed before
    (by any command) are read instead of recomputed, and new ones are stored. ``timing``
    is how the carry is timed (:data:`lfd_sim.sim.episode.TIMINGS`).

    Returns:
        One result per method, in the order given.
    """
    group = _execute_group([(case, tuple(methods))], seed, False, cache=cache, timing=timing)
    return [result for result, _ in group]


def run_siblings(
    members: Sequence[tuple[CaseSpec, Sequence[Method]]],
    seed: int,
    cache: Cache | None = None,
    timing: str = "topp",
) -> list[EpisodeResult]:
    """:func:`run_group` for several cases at one seed that share their demonstrations
    (equal :func:`~lfd_sim.task.case.demonstration_hash`: a case and its ``offset`` and
    ``takt`` levels): demonstrations, held-out demonstrations, fits and searches are made
    once; each case then simulates its own pick and carries. Each result equals
    :func:`run_cell`'s, bit for bit (wall times aside).

    Args:
        members: (case, its methods) pairs.
        seed: The seed of every member.

    Returns:
        One result per (member, method), member by member, methods in the order given.

    Raises:
        InvalidInputError: the cases' demonstrations differ, or ``timing`` is unknown.
    """
    group = _execute_group(
        [(case, tuple(methods)) for case, methods in members], seed, False, cache, timing
    )
    return [result for result, _ in group]


def trace_cell(
    case: CaseSpec,
    seed: int,
    method: Method,
    cache: Cache | None = None,
    timing: str = "topp",
) -> tuple[EpisodeResult, CellTrace]:
    """Run one cell and keep what a recording needs: the same result as :func:`run_cell`
    (same seeds), plus every other criterion's choice and the bodies' poses."""
    ((result, trace),) = trace_group(case, seed, (method,), cache=cache, timing=timing)
    return result, trace


def trace_group(
    case: CaseSpec,
    seed: int,
    methods: Sequence[Method],
    cache: Cache | None = None,
    timing: str = "topp",
) -> list[tuple[EpisodeResult, CellTrace]]:
    """:func:`trace_cell` for every method of one (case, seed), sharing work as
    :func:`run_group` does; one (result, trace) per method, in the order given."""
    group = _execute_group([(case, tuple(methods))], seed, True, cache=cache, timing=timing)
    return [(result, trace) for result, trace in group if trace is not None]


@dataclass
class _Plan:
    """One method's way through a group: its learning, then its episode."""

    method: Method
    trace: CellTrace | None
    learning: LearningRecord = field(default_factory=LearningRecord)
    timings: dict[str, float] = field(default_factory=dict)
    adapt: Adapt | None = None
    path_key: bytes | None = None  # equal keys -> identical carry paths -> one episode
    reproductions: list[np.ndarray] = field(default_factory=list)  # from held-out starts
    outcome: EpisodeOutcome | None = None
    failure: tuple[str, str] | None = None  # (reason, detail) of an exception
    discarded: bool = False  # no demonstrations, or the shared pick failed: no learner tested
    heldout: dict[str, float] = field(default_factory=dict)  # errors vs held-out demos


#: Frames of an unexpected exception's traceback a cell's ``detail`` keeps.
TRACEBACK_FRAMES = 8


def _failure(exc: BaseException) -> tuple[str, str]:
    """(reason, detail) of an exception raised inside a cell."""
    if isinstance(exc, SimulationError):
        return exc.reason, str(exc)
    if isinstance(exc, LfdSimError):
        return "error", f"{type(exc).__name__}: {exc}"
    tail = traceback.format_exception_only(exc)[-1].strip()
    # Where it raised, innermost last: file names without their directories, so that the
    # same failure reads the same wherever the package is installed.
    frames = traceback.extract_tb(exc.__traceback__)[-TRACEBACK_FRAMES:]
    where = "\n".join(
        f"  {Path(f.filename).name}:{f.lineno} in {f.name}: {f.line or ''}".rstrip() for f in frames
    )
    return "error", f"{tail}\nTraceback (innermost last):\n{where}" if where else tail


class _SharedFits:
    """Every fit and search of a sibling group, made once.

    One evaluator per distinct fit configuration; the constrained and unconstrained
    methods of one space share fits (:meth:`IndexEvaluator.with_clearance`). The cases of
    a sibling group (equal :func:`~lfd_sim.task.case.demonstration_hash`) have the same
    demonstrations, index spaces, obstacles and seeds, so each method's search and the
    gmr package's fits are memoised here too: the first case computes them, the others
    read them (a memoised value is the computed one, so results do not change).
    """

    def __init__(
        self,
        case: CaseSpec,
        demos: DemonstrationSet,
        seeds: CellSeeds,
        cache: Cache | None = None,
    ) -> None:
        self.case, self.demos, self.seeds, self.cache = case, demos, seeds, cache
        self._plain: dict[Any, IndexEvaluator] = {}
        self._constrained: dict[Any, IndexEvaluator] = {}
        self._loaded: dict[Any, int] = {}
        self._noise_free: dict[int, FittedGMM] = {}  # shared by every evaluator here
        self._searches: dict[Method, tuple[SearchResult, float | None]] = {}
        #: gmr-bic's policy per (k_min, k_max).
        self.gmr_bic: dict[tuple[int, ...], GMRBICPolicy] = {}

    def searched(self, method: Method) -> tuple[SearchResult, float | None]:
        """The method's :func:`search` on its evaluator, run once per group."""
        found = self._searches.get(method)
        if found is None:
            found = search(self.case, method, self.get(method), self.seeds)
            self._searches[method] = found
        return found

    def get(self, method: Method) -> IndexEvaluator:
        key = method.space(self.case)
        plain = self._plain.get(key)
        if plain is None:
            plain = make_evaluator(
                self.case,
                replace(method, constrained=False),
                self.demos,
                self.seeds,
                self._noise_free,
            )
            self._plain[key] = plain
            if self.cache is not None:
                self._loaded[key] = self.cache.load_fits(self.case, plain)
        if not method.constrained:
            return plain
        constrained = self._constrained.get(key)
        if constrained is None:
            constrained = plain.with_clearance(
                make_evaluator(self.case, method, self.demos, self.seeds).clearance
            )
            self._constrained[key] = constrained
        return constrained

    def save(self) -> None:
        """Store every evaluator's fits (the constrained ones share the plain ones')."""
        if self.cache is not None:
            for key, evaluator in self._plain.items():
                self.cache.save_fits(self.case, evaluator, self._loaded.get(key, -1))


#: One case of a sibling group and the methods it runs.
Member = tuple[CaseSpec, tuple[Method, ...]]


def _execute_group(
    members: Sequence[Member],
    seed: int,
    traced: bool,
    cache: Cache | None = None,
    timing: str = "topp",
) -> list[tuple[EpisodeResult, CellTrace | None]]:
    """Run the methods of each member case at ``seed``; the members share their
    demonstrations (equal :func:`~lfd_sim.task.case.demonstration_hash`), so those, the
    held-out ones and every fit and search are made once, for the first member.

    A later member's ``demos_s`` is 0 and its ``heldout_s`` only its reproductions: the
    recordings were not made again. Results come member by member, methods in order.
    """
    if timing not in TIMINGS:
        raise InvalidInputError(f"timing must be one of {', '.join(TIMINGS)}, got {timing!r}")
    if not members:
        return []
    first = members[0][0]
    key = demonstration_hash(first)
    strangers = [c.id for c, _ in members if demonstration_hash(c) != key]
    if strangers:
        raise InvalidInputError(
            f"cases {strangers} do not share {first.id}'s demonstrations: "
            "they cannot run as one sibling group"
        )
    out: list[tuple[EpisodeResult, CellTrace | None]] = []
    with single_threaded():  # one BLAS/OpenMP thread per worker: small fits are faster
        seeds = cell_seeds(first.seed_id, seed)
        recorded: Demonstrations | None = None
        failure: tuple[str, str] | None = None
        discarded = False
        t0 = time.perf_counter()
        try:
            cached_cell(first)
        except Exception as exc:
            failure = _failure(exc)
        else:
            t0 = time.perf_counter()
            try:
                recorded = record_demos(first, seed, cache)
            except Exception as exc:
                failure = _failure(exc)
                # The demonstrator failed, not a method: a discarded draw (the error of a
                # bug stays an error).
                discarded = isinstance(exc, SimulationError)
        demos_s = time.perf_counter() - t0
        fits = None if recorded is None else _SharedFits(first, recorded.demos, seeds, cache)
        heldout: Demonstrations | None = None
        heldout_s = 0.0
        if recorded is not None:
            t0 = time.perf_counter()
            try:
                heldout = record_heldout(first, seed, cache)
            except Exception:
                # Held-out demos that cannot be recorded leave the cells' errors off the
                # record; the cells themselves stand.
                heldout = None
            heldout_s = time.perf_counter() - t0
        # A member judged without a takt: its test start and its plans. A later member
        # with the same start differs from it only by its takt, which only the last
        # predicate reads, so its episodes are these, judged again (with_takt).
        untimed: tuple[Any, dict[Method, _Plan]] | None = None
        for position, (case, methods) in enumerate(members):
            t_group = time.perf_counter()
            shared = {} if recorded is None else {"demos_s": demos_s if position == 0 else 0.0}
            plans: list[_Plan] = []
            try:
                cell = cached_cell(case)
                plans = [_Plan(m, CellTrace(cell) if traced else None) for m in methods]
            except Exception as exc:
                plans = [_Plan(m, None) for m in methods]
                for plan in plans:
                    plan.failure = _failure(exc)
            if recorded is None or fits is None:
                for plan in plans:
                    plan.failure = plan.failure or failure
                    plan.discarded = discarded
            elif all(plan.failure is None for plan in plans):
                for plan in plans:
                    _learn(case, seed, plan, recorded, seeds, fits)
                t0 = time.perf_counter()
                references = [] if heldout is None else heldout.moving()
                for plan in plans:
                    _reproduce_heldout(plan, references)
                shared["heldout_s"] = (heldout_s if position == 0 else 0.0) + (
                    time.perf_counter() - t0
                )
                start = (case.test.start_offset, case.test.start_jitter_m)
                if untimed is not None and untimed[0] == start and not traced:
                    unjudged = _judged_episodes(case, plans, untimed[1])
                    if unjudged:
                        _episodes(case, cell, seeds, unjudged, traced, timing)
                else:
                    _episodes(case, cell, seeds, plans, traced, timing)
                    if case.test.takt_s is None:
                        untimed = (start, {plan.method: plan for plan in plans})
                truths = None if heldout is None or heldout.intended is None else heldout.intended
                for plan in plans:
                    _heldout_errors(plan, references, truths)
            shared["group_s"] = (
                time.perf_counter() - t_group + (demos_s + heldout_s if position == 0 else 0.0)
            )
            out += [_result(case, seed, plan, shared, traced, timing) for plan in plans]
        if fits is not None:
            fits.save()
    return out


def _reproduce_heldout(plan: _Plan, references: list[tuple[np.ndarray, np.ndarray]]) -> None:
    """Each held-out demonstration's reproduction: the method's path from that demo's own
    start (its ``adapt``, as at the grasp), kept on the plan for the errors.

    ``adapt`` may note what it did (the learning record, a trace, a plug-in's fit time):
    those belong to the test episode, so they are put back as they were.
    """
    if plan.adapt is None or plan.failure is not None or not references:
        return
    learning, timings = plan.learning, dict(plan.timings)
    trace = plan.trace
    kept = (trace.cut, trace.adapted) if trace is not None else None
    try:
        plan.reproductions = [np.array(plan.adapt(points[0])) for _, points in references]
    except Exception:
        plan.reproductions = []  # not reproducible from there: no shape errors on file
    plan.learning, plan.timings = learning, timings
    if trace is not None and kept is not None:
        trace.cut, trace.adapted = kept


def _heldout_errors(
    plan: _Plan,
    references: list[tuple[np.ndarray, np.ndarray]],
    intended: tuple[np.ndarray, ...] | None = None,
) -> None:
    """The reproductions against their held-out demos (and their intended paths, where
    known), and the timed carry (if it ran) against the demos' velocity profiles
    (:func:`lfd_sim.bench.heldout.heldout_errors`)."""
    if len(plan.reproductions) != len(references) or not references:
        return
    carry = None
    outcome = plan.outcome
    if outcome is not None:
        mask = np.array([p == "carry" for p in outcome.phase], dtype=bool)
        if np.count_nonzero(mask) >= 2:
            carry = (outcome.times[mask], outcome.target[mask])
    try:
        plan.heldout = heldout_errors(
            plan.reproductions, references, carry, None if intended is None else list(intended)
        )
    except LfdSimError:
        plan.heldout = {}  # a degenerate reproduction (one point): no shape to compare


def _learn(
    case: CaseSpec,
    seed: int,
    plan: _Plan,
    recorded: Demonstrations,
    seeds: CellSeeds,
    shared: _SharedFits,
) -> None:
    t0 = time.perf_counter()
    method, trace = plan.method, plan.trace
    try:
        # A traced search keeps its own trace: it is not shared.
        searched = shared.searched if trace is None else None
        setting = LearnerSetting(
            gmr=lambda m, sink: _learn_gmr(case, m, recorded, seeds, plan, shared.get(m), searched),
            case_id=case.id,
            seed=seed,
            k_values=tuple(range(case.search.k_min, case.search.k_max + 1)),
            gmr_bic_seed=int(seeds.evaluator.generate_state(1)[0]),
            plugin_seed=int(seeds.optimiser.generate_state(1)[0]),
            obstacles=obstacle_primitives(case),
            gmr_bic_fits=shared.gmr_bic,
        )
        if trace is not None:
            trace.demos = recorded
        plan.adapt, plan.path_key = adapt_for(method, recorded.demos, plan, setting)
        # The floor of the Tables 4-7 variance: no path is closer to the demos than
        # their own pointwise mean.
        demos_mm = recorded.demos.positions_mm
        floor = reproduction_variance(demos_mm.mean(axis=0), demos_mm)
        plan.learning = replace(
            plan.learning, demo_rejections=recorded.rejected, demo_spread=AxisValues.of(floor)
        )
    except Exception as exc:
        plan.failure = _failure(exc)
    plan.timings["learning_s"] = time.perf_counter() - t0
    if trace is not None:  # the other criteria's searches are not this method's cost
        plan.timings["learning_s"] -= trace.comparison_s
        plan.timings["comparison_s"] = trace.comparison_s


def _episodes(
    case: CaseSpec, cell: Cell, seeds: CellSeeds, plans: list[_Plan], traced: bool, timing: str
) -> None:
    """Simulate the pick once, then each distinct carry path from a copy of its state."""
    ready = [p for p in plans if p.failure is None]
    if not ready:
        return
    start_xy = episode_start_xy(case, np.random.default_rng(seeds.test))
    try:
        t0 = time.perf_counter()
        episode = PickAndPlace(cell, start_xy, record_bodies=traced, timing=timing)
        episode.pick()
        picked = episode.snapshot()
        pick_s = time.perf_counter() - t0
    except Exception as exc:
        for plan in ready:
            plan.failure = _failure(exc)
        return
    if not episode.ok or episode.failures:
        # The pick and the lift are every method's: where they fail (the drive stopped, or
        # a predicate already failed: the object slipped in the lift), before any carry,
        # no learner is tested. The cells are discarded draws with the pick's reason.
        scored = episode.place(np.zeros((2, 3)))
        for plan in ready:
            plan.timings["pick_s"] = pick_s
            plan.outcome, plan.discarded = scored, True
        return
    done: dict[bytes, EpisodeOutcome] = {}
    for plan in ready:
        plan.timings["pick_s"] = pick_s
        t0 = time.perf_counter()
        known = done.get(plan.path_key) if plan.path_key is not None else None
        if known is not None:
            plan.outcome = known  # the same path from the same state: the same episode
        else:
            try:
                episode.restore(picked)
                assert plan.adapt is not None
                fitted_before = plan.timings.get("learning_s", 0.0)
                plan.outcome = episode.place(plan.adapt)
                # A plug-in learns at the grasp, inside place(): that is learning time.
                t0 += plan.timings.get("learning_s", 0.0) - fitted_before
                if plan.path_key is not None:
                    done[plan.path_key] = plan.outcome
            except Exception as exc:
                plan.failure = _failure(exc)
        plan.timings["place_s"] = time.perf_counter() - t0
        if plan.trace is not None:
            plan.trace.outcome = plan.outcome


#: Learners whose carry path may depend on the case's id (a plug-in sees it in its
#: context; a given path is read per case id): their episodes are never borrowed.
_PER_CASE_LEARNERS = frozenset({"plugin", "path"})


def _judged_episodes(
    case: CaseSpec, plans: list[_Plan], untimed: dict[Method, _Plan]
) -> list[_Plan]:
    """Each plan's episode from a sibling's plan of the same method, simulated from the
    same start without a takt, judged with this case's takt (no simulation).

    Returns:
        The plans left to simulate: the sibling did not run their method (a resumed sweep
        runs only each case's missing methods), or their path may depend on the case's id.
    """
    unjudged = []
    for plan in plans:
        if plan.failure is not None:
            continue
        earlier = untimed.get(plan.method)
        if earlier is None or plan.method.learner in _PER_CASE_LEARNERS:
            unjudged.append(plan)
            continue
        if earlier.outcome is None:
            if earlier.failure is None:
                unjudged.append(plan)
            else:
                plan.failure = earlier.failure  # its episode failed there (pick or place)
            continue
        plan.outcome = with_takt(earlier.outcome, case.test.takt_s)
        plan.discarded = earlier.discarded  # a failed pick is every sibling's
        # What the method noted at the grasp (a trivial path's variance, a plug-in's
        # curvature): the same grasp, the same notes.
        plan.learning = earlier.learning
        plan.timings["pick_s"] = plan.timings["place_s"] = 0.0
    return unjudged


def _result(
    case: CaseSpec,
    seed: int,
    plan: _Plan,
    shared: dict[str, float],
    traced: bool,
    timing: str,
) -> tuple[EpisodeResult, CellTrace | None]:
    outcome = plan.outcome
    if plan.failure is not None or outcome is None:
        reason: str | None
        reason, detail = plan.failure or ("error", "the episode did not run")
        success, metrics = False, {}
    else:
        success, reason, detail = outcome.success, outcome.reason, outcome.detail
        metrics = outcome.metrics
    if plan.heldout:
        metrics = {**metrics, **plan.heldout}
    timings = {**plan.timings}
    if "demos_s" in shared:
        timings["demos_s"] = shared["demos_s"]
    if "heldout_s" in shared:
        timings["heldout_s"] = shared["heldout_s"]
    timings["episode_s"] = timings.get("pick_s", 0.0) + timings.get("place_s", 0.0)
    own = ("demos_s", "learning_s", "comparison_s", "episode_s")
    timings["total_s"] = sum(timings.get(k, 0.0) for k in own)
    result = EpisodeResult(
        case=case.id,
        seed=int(seed),
        method=plan.method.label,
        success=success,
        reason=reason,
        detail=detail,
        learning=_jsonable(plan.learning.to_dict()),
        metrics=_jsonable(metrics),
        timings=timings,
        versions=versions(),
        case_hash=case.content_hash,
        timing=timing,
        axes=dict(case.axes),
        discarded=plan.discarded,
    )
    trace = plan.trace
    if traced and trace is None:
        trace = CellTrace(cached_cell(case))
    return result, trace


def _jsonable(d: dict[str, Any]) -> dict[str, Any]:
    out: dict[str, Any] = {}
    for k, v in d.items():
        if isinstance(v, float | np.floating):
            out[k] = float(v) if math.isfinite(v) else None
        elif isinstance(v, np.integer):
            out[k] = int(v)
        elif isinstance(v, np.bool_):
            out[k] = bool(v)
        else:
            out[k] = v
    return out
