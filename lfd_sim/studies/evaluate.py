"""The dataset protocol (``lfd-sim evaluate``): every learner on demonstrations outside the
simulator, scored against demonstrations it did not see.

The protocol is the LPV-DS evaluation's on LASA (Figueroa & Billard, CoRL 2018): per
shape, learn from demonstrations 1-4, reproduce from the start of each of demonstrations
5-7 and compare with it; 10 repetitions. For a user's file of n demonstrations the last
max(1, floor(3n/7)) are held out (3 of 7, as on LASA).

* Each method learns through the cells' learner factory (:mod:`lfd_sim.bench.adapters`):
  the GMR criteria by their search on :func:`lfd_sim.learning.learn_path`'s default grid
  (its noise scaled to the demonstrations' spread, K on
  :data:`~lfd_sim.learning.learn.K_GRID`, 2 to 171) and the cut-in; ``gmr-bic`` and
  ``cv-ll`` choose from the same Ks and ``dp-gmm`` has 171 components; ``dmp``, ``promp``
  and the trivial baselines as in the cells; a plug-in with a
  :class:`~lfd_sim.bench.learners.LearnerContext` without obstacles.
  ``ibe-constrained`` is left out: a dataset has no obstacles to keep clear of.
* The literal IBE's choice depends on the unit of length (claim 7): ``ibe`` and
  ``ibe-paper`` also run on the demonstrations in mm (:data:`UNIT_SENSITIVE`, rows labelled
  ``ibe in mm``), beside the protocol's metres; every other method is unit-free here.
* Each summary counts a method's fits at the K grid's upper bound (:data:`K_RANGE`'s 171),
  which the report holds to the shipped cases' rule (at most 10 % of them).
* Repetitions reseed a method's own randomness (fits, search); the deterministic
  methods (``dmp``, ``promp``, the trivial baselines) are run once, their repetitions
  would be copies.
* Errors (:func:`lfd_sim.bench.heldout.shape_errors`): DTW per point, discrete Fréchet
  and the swept error area on the x-y plane (and x-z for 3-D demonstrations), in [mm]
  and [mm^2]. Learners here output paths, not timed trajectories (a robot times them,
  see the cells), so the dataset table has no velocity errors.
* Intervals: a bootstrap over shapes (2000 resamples of the per-shape means, seeded, so
  the table is reproducible), percentile 95 %.

Files: ``OUT/<dataset>/rows.jsonl`` (one line per shape and method: its rows and the
package versions that made them, appended as each shape finishes, so a run resumes; a
line of other versions is stale and redone) and ``OUT/<dataset>/evaluation.json`` (the
summary the report and the leaderboard read).
"""

from __future__ import annotations

import json
import time
import zlib
from collections.abc import Callable, Sequence
from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np

from lfd_sim.bench.adapters import Adapt, DatasetSink, LearnerSetting, LearningSink, adapt_for
from lfd_sim.bench.heldout import shape_errors
from lfd_sim.bench.methods import Method
from lfd_sim.bench.sweep import pooled
from lfd_sim.errors import InvalidInputError, LfdSimError
from lfd_sim.learning import (
    DemonstrationSet,
    SearchSpace,
    as_demo_array,
    cut_in,
    default_space,
    learn_path,
    single_threaded,
)
from lfd_sim.learning.learn import K_GRID, K_RANGE
from lfd_sim.report.evaluation import ERRORS, EVALUATION_VERSION, ROWS_FILE, SUMMARY_FILE
from lfd_sim.results.episodes import write_atomic
from lfd_sim.studies.datasets import LASA, Shape, lasa_shapes, load_file, load_lasa
from lfd_sim.versions import versions

#: LASA's protocol: repetitions per (shape, stochastic method).
REPETITIONS = 10
#: Points per resampled demonstration (T), as the shipped cases.
N_POINTS = 200
#: Methods that do not apply to a dataset, and why.
NOT_APPLICABLE = {"ibe-constrained": "a dataset has no obstacles to keep clear of"}
#: Methods run in mm too (the literal IBE, whose choice depends on the unit), and the
#: suffix of those rows' label.
UNIT_SENSITIVE = ("ibe", "ibe-paper")
MM_LABEL = " in mm"
#: Bootstrap resamples of the intervals, and their seed.
BOOTSTRAP = 2000
BOOTSTRAP_SEED = 0


def split(n_demos: int) -> tuple[tuple[int, ...], tuple[int, ...]]:
    """(train, test) demonstration indices: the last max(1, floor(3n/7)) are held out
    (LASA's 7 -> 1-4 train, 5-7 test).

    Raises:
        InvalidInputError: fewer than 3 demonstrations.
    """
    if n_demos < 3:
        raise InvalidInputError(f"evaluating needs at least 3 demonstrations, got {n_demos}")
    n_test = max(1, (3 * n_demos) // 7)
    return tuple(range(n_demos - n_test)), tuple(range(n_demos - n_test, n_demos))


def variants(method: Method) -> list[tuple[str, float]]:
    """(row label, scale from [m]) of each unit the protocol runs ``method`` in: metres,
    and millimetres for :data:`UNIT_SENSITIVE`."""
    out = [(method.label, 1.0)]
    if method.name in UNIT_SENSITIVE:
        out.append((method.label + MM_LABEL, 1000.0))
    return out


def stochastic(method: Method) -> bool:
    """Whether repetitions reseed anything of the method's (its fits, search, plug-in)."""
    return method.searches or method.learner in ("gmr-bic", "plugin")


def training_demos(shape: Shape) -> np.ndarray:
    """The protocol's training demonstrations of ``shape`` (:func:`split`'s first ones),
    resampled to :data:`N_POINTS`: shape (n_train, N_POINTS, D), in [m]."""
    train_idx, _ = split(len(shape.recordings))
    return as_demo_array(
        [shape.recordings[i] for i in train_idx], [shape.times[i] for i in train_idx], N_POINTS
    )


def repetition_seed(shape: str, repetition: int) -> int:
    """The seed of a stochastic method's ``repetition`` on ``shape``: from the shape's name
    (its CRC-32) and the repetition, the same whatever the method or the run."""
    return int(
        np.random.SeedSequence([zlib.crc32(shape.encode()), repetition]).generate_state(1)[0]
    )


def _padded(points: np.ndarray) -> np.ndarray:
    """(..., D) -> (..., 3): planar points at z = 0 (the cut-in and the baselines are 3-D)."""
    if points.shape[-1] == 3:
        return points
    pad = np.zeros((*points.shape[:-1], 3 - points.shape[-1]))
    return np.concatenate([points, pad], axis=-1)


def learner(
    method: Method, train_m: np.ndarray, seed: int, name: str
) -> tuple[Adapt, dict[str, Any]]:
    """Fit ``method`` on training demonstrations (n, T, D) in [m], through the one
    learner factory the cells use (:func:`lfd_sim.bench.adapters.adapt_for`).

    The GMR criteria search :func:`~lfd_sim.learning.learn_path`'s default grid (noise-free
    for the methods without noise) and the cut-in adapts the chosen path; gmr-bic fits
    K on that grid's Ks, as do cv-ll (and dp-gmm up to its greatest); a plug-in gets no
    obstacles.

    Returns:
        (start (3,) [m] -> path (N, 3) [m], what the fit chose: ``n_components``).
    """
    demos = DemonstrationSet(_padded(train_m), np.ones(train_m.shape[0]))

    def gmr(chosen: Method, sink: LearningSink) -> tuple[Adapt, bytes | None]:
        grid = default_space(train_m)
        if not chosen.noise:
            grid = SearchSpace((0.0,), (0.0,), grid.n_components)
        learned = learn_path(
            train_m, criterion=chosen.criterion, optimiser=chosen.optimiser, space=grid, seed=seed
        )
        sink.learning = replace(
            sink.learning, criterion=chosen.criterion, n_components=learned.n_components
        )
        path = _padded(learned.path)
        return (lambda start: cut_in(path, start).points), None  # one path: no key needed

    sink = DatasetSink()
    setting = LearnerSetting(
        gmr=gmr,
        case_id=name,
        k_values=K_GRID,
        gmr_bic_seed=seed,
        plugin_seed=seed,
    )
    adapt, _ = adapt_for(method, demos, sink, setting)
    k = sink.learning.n_components
    return adapt, ({} if k is None else {"n_components": k})


def evaluate_shape(
    shape: Shape, methods: Sequence[Method], repetitions: int = REPETITIONS
) -> list[dict[str, Any]]:
    """Every method on one shape: one row per (method, repetition, held-out demo).

    A method that fails on a shape leaves a row with ``error`` (its message) instead of
    errors; it never stops the evaluation.
    """
    _, test_idx = split(len(shape.recordings))
    train = training_demos(shape)
    tests = [shape.recordings[i] for i in test_idx]
    planar = train.shape[2] == 2
    rows: list[dict[str, Any]] = []
    with single_threaded():
        for method, (label, scale) in [(m, v) for m in methods for v in variants(m)]:
            for rep in range(repetitions if stochastic(method) else 1):
                seed = repetition_seed(shape.name, rep)
                row_base = {"shape": shape.name, "method": label, "repetition": rep}
                t0 = time.perf_counter()
                try:
                    adapt, chosen = learner(method, train * scale, seed, shape.name)
                    fit_s = None
                    for test, points in zip(test_idx, tests, strict=True):
                        reference = _padded(points)
                        # Learned in the variant's unit, compared in metres.
                        reproduction = adapt(reference[0] * scale) / scale
                        # The fit and the first reproduction (a plug-in fits at the start).
                        fit_s = fit_s if fit_s is not None else time.perf_counter() - t0
                        errors = shape_errors(reproduction, reference)
                        row = {**row_base, "test": test, "fit_s": fit_s, **chosen}
                        row.update({k.removeprefix("heldout_"): v for k, v in errors.items()})
                        if planar:
                            row.pop("sea_xz_mm2", None)
                        rows.append(row)
                except (LfdSimError, ValueError, np.linalg.LinAlgError) as exc:
                    rows.append({**row_base, "error": f"{type(exc).__name__}: {exc}"})
    return rows


def _bootstrap(values: np.ndarray, rng: np.random.Generator) -> tuple[float, float]:
    if values.size == 1:
        return float(values[0]), float(values[0])
    means = rng.choice(values, size=(BOOTSTRAP, values.size), replace=True).mean(axis=1)
    low, high = np.percentile(means, [2.5, 97.5])
    return float(low), float(high)


def summarise(
    rows: Sequence[dict[str, Any]], methods: Sequence[str], k_max: int = K_RANGE[1]
) -> dict[str, Any]:
    """Per method: the mean over shapes of each error's per-shape mean with its bootstrap
    95 % interval, the shapes that failed, the median K and fit time, and its fits (shape,
    repetition) at the K range's upper bound ``k_max`` as ``[at the bound, fits]``."""
    out: dict[str, Any] = {}
    for label in methods:
        mine = [r for r in rows if r["method"] == label]
        shapes = sorted({r["shape"] for r in mine})
        failed = sorted({r["shape"] for r in mine if "error" in r})
        scored = [s for s in shapes if s not in failed]
        entry: dict[str, Any] = {"shapes": len(shapes), "failed_shapes": failed}
        for key in ERRORS:
            per_shape = np.array(
                [np.mean([r[key] for r in mine if r["shape"] == s and key in r]) for s in scored]
            )
            if per_shape.size == 0:
                entry[key] = None
                continue
            rng = np.random.default_rng(BOOTSTRAP_SEED)
            low, high = _bootstrap(per_shape, rng)
            entry[key] = {"mean": float(per_shape.mean()), "ci95": [low, high]}
        ks = [r["n_components"] for r in mine if "n_components" in r]
        entry["median_k"] = float(np.median(ks)) if ks else None
        fits = {
            (r["shape"], r["repetition"]): r["n_components"] for r in mine if "n_components" in r
        }
        entry["k_at_bound"] = [sum(k >= k_max for k in fits.values()), len(fits)] if fits else None
        fit_s = [r["fit_s"] for r in mine if "fit_s" in r]
        entry["median_fit_s"] = float(np.median(fit_s)) if fit_s else None
        entry["repetitions"] = max((r["repetition"] for r in mine), default=-1) + 1
        out[label] = entry
    return out


def _shapes(dataset: str, only: Sequence[str] | None) -> list[Shape]:
    if dataset == LASA:
        names = list(only) if only else list(lasa_shapes())
        return [load_lasa(n) for n in names]
    if only:
        raise InvalidInputError("--shapes applies to the LASA dataset only")
    return [load_file(dataset)]


def dataset_name(dataset: str) -> str:
    """The results folder of a dataset: ``lasa`` or the file's stem."""
    return LASA if dataset == LASA else Path(dataset).stem


def evaluate_dataset(
    dataset: str,
    out: Path,
    methods: Sequence[Method],
    repetitions: int = REPETITIONS,
    workers: int = 1,
    shapes: Sequence[str] | None = None,
    note: Callable[[str], None] | None = None,
) -> Path:
    """Run the protocol on ``dataset`` (``"lasa"`` or a file), resuming ``out``'s rows.

    Returns:
        The summary file ``OUT/<dataset>/evaluation.json``.

    Raises:
        InvalidInputError: a method that does not apply, a bad dataset, repetitions < 1.
    """
    if repetitions < 1:
        raise InvalidInputError(f"repetitions must be >= 1, got {repetitions}")
    for m in methods:
        if m.name in NOT_APPLICABLE:
            raise InvalidInputError(f"method {m.label!r} does not apply: {NOT_APPLICABLE[m.name]}")
        if m.learner == "path":
            raise InvalidInputError("given paths (--paths) belong to a case, not to a dataset")
    todo_shapes = _shapes(dataset, shapes)
    where = out / dataset_name(dataset)
    where.mkdir(parents=True, exist_ok=True)
    rows_file = where / ROWS_FILE
    current = versions()
    stored = _read_rows(rows_file, repetitions, current)
    resumed = bool(stored)  # rows of an earlier run: its wall time counts too
    labels = [label for m in methods for label, _ in variants(m)]
    pending = []
    for shape in todo_shapes:
        missing = [m for m in methods if any((shape.name, v) not in stored for v, _ in variants(m))]
        if missing:
            pending.append((shape, missing))
    t0 = time.perf_counter()
    with rows_file.open("a") as sink:

        def keep(shape: Shape, missing: list[Method], rows: list[dict[str, Any]]) -> None:
            for label in [v for m in missing for v, _ in variants(m)]:
                mine = [r for r in rows if r["method"] == label]
                line = {"version": EVALUATION_VERSION, "shape": shape.name, "method": label}
                line.update(repetitions=repetitions, versions=current, rows=mine)
                sink.write(json.dumps(line) + "\n")
                stored[(shape.name, label)] = mine
            sink.flush()
            if note is not None:
                note(f"{shape.name}: {len(missing)} methods")

        if workers <= 1 or len(pending) <= 1:
            for shape, missing in pending:
                keep(shape, missing, evaluate_shape(shape, missing, repetitions))
        else:
            # Local processes as a sweep's (an interrupt kills them; finished shapes stay
            # on file). Shapes finish in any order; the summary reads them by name.
            tasks = [(shape, missing, repetitions) for shape, missing in pending]
            for i, rows in pooled(evaluate_shape, tasks, workers):
                keep(pending[i][0], pending[i][1], rows)
    names = [s.name for s in todo_shapes]
    rows = [
        r for (shape, label), rs in stored.items() if shape in names and label in labels for r in rs
    ]
    summary = {
        "version": EVALUATION_VERSION,
        "dataset": dataset_name(dataset),
        "protocol": {
            "train": "the first demonstrations",
            "split": [list(split(len(todo_shapes[0].recordings))[i]) for i in (0, 1)],
            "repetitions": repetitions,
            "n_points": N_POINTS,
            "bootstrap": BOOTSTRAP,
        },
        "shapes": names,
        "k_range": list(K_RANGE),
        "k_values": list(K_GRID),
        "methods": summarise(rows, labels),
        # Summed over the runs that built the rows: a resume that had nothing to do must
        # not report its own few milliseconds as the protocol's cost.
        "wall_s": _earlier_wall_s(where / SUMMARY_FILE, resumed) + time.perf_counter() - t0,
    }
    summary_file = where / SUMMARY_FILE
    write_atomic(summary_file, json.dumps(summary, indent=1, allow_nan=False))
    return summary_file


def _earlier_wall_s(summary_file: Path, resumed: bool) -> float:
    """The wall time an earlier run recorded, when this run resumed it (else 0)."""
    if not resumed or not summary_file.exists():
        return 0.0
    try:
        return float(json.loads(summary_file.read_text()).get("wall_s", 0.0))
    except (ValueError, OSError):
        return 0.0


def _read_rows(
    path: Path, repetitions: int, current: dict[str, str]
) -> dict[tuple[str, str], list[dict[str, Any]]]:
    """The rows on file per (shape, method), of this format, repetition count and the
    ``current`` package versions (rows an older install made are redone; a torn last line,
    from a stop mid-write, is dropped and rerun)."""
    stored: dict[tuple[str, str], list[dict[str, Any]]] = {}
    if not path.exists():
        return stored
    for text in path.read_text().splitlines():
        try:
            line = json.loads(text)
        except json.JSONDecodeError:
            continue
        if (
            line.get("version") == EVALUATION_VERSION
            and line.get("repetitions") == repetitions
            and line.get("versions") == current
        ):
            stored[(line["shape"], line["method"])] = line["rows"]
    return stored
