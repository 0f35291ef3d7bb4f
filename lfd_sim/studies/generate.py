"""``lfd-sim cases generate``: feasible case files of a procedural family.

Draws ``0, 1, 2, ...`` of a family (:mod:`lfd_sim.task.families`) are tried in order, and
the first ``count`` feasible ones are written. A draw is feasible when

1. it keeps its family's geometric rule and passes every case-file check (stage
   ``geometry``);
2. the demonstrator records its seed-0 demonstrations, collision-free (stage ``demos``;
   for a layout with a second route, ``demos.alt_via``, on each route, as in 3);
3. the intended path succeeds from the demonstrated start (stage ``reference``): the
   smooth path through the layout's via-points, what the demonstrator means before its
   hand's tremor, wander and jerks, carried with the test object placed at the
   demonstrations' pick point, without jitter. It is an oracle that favours no method; a
   layout whose own intention cannot be carried tests nothing. (Until lfd-sim 0.3 the
   reference was ``mean-demo``, which favoured the methods that average; the record
   counts the draws either rule keeps.)
4. the pick and the lift hold at each seed the generalisation suite runs (the difficulty
   study, for the ``two-routes`` family: :func:`pick_seeds`), from that seed's own test
   start (stage ``pick``): the pick is every method's, so a layout where
   it fails would score no learner.

Every draw's fate is recorded in ``FAMILY/generation-sSEED.json`` next to the case files,
so the discard rate per stage is on file. Each file depends on (family, seed, index) alone, and
the same arguments write byte-identical files (the feasibility checks are simulations,
deterministic for equal package versions).
"""

from __future__ import annotations

import json
from collections import Counter
from collections.abc import Callable
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np
import tomlkit

from lfd_sim.bench import SUITES
from lfd_sim.bench.cell_demos import cached_cell, episode_start_xy
from lfd_sim.bench.methods import METHODS
from lfd_sim.bench.runner import run_cell
from lfd_sim.bench.seeds import cell_seeds
from lfd_sim.bench.sweep import pooled
from lfd_sim.errors import InvalidInputError
from lfd_sim.learning import cut_in
from lfd_sim.learning.data.synthetic import smooth_path
from lfd_sim.results.episodes import write_atomic
from lfd_sim.sim.episode import EpisodeOutcome, PickAndPlace
from lfd_sim.studies.difficulty import DIFFICULTY_SEEDS
from lfd_sim.task.families import (
    GENERALISATION_FAMILIES,
    DrawRejected,
    draw_table,
    family,
    layout_id,
)
from lfd_sim.task.spec import CaseSpec
from lfd_sim.versions import versions

#: What makes a draw feasible from the demonstrated start: the intended path's success.
REFERENCE = "intended-path"
#: The earlier rule, still counted in the record for comparison.
EARLIER_REFERENCE_METHOD = "mean-demo"
#: Samples of the intended path (a demonstration's resampled length).
INTENDED_PATH_POINTS = 200
#: Draws tried per requested file before giving up (a family whose draws are almost all
#: infeasible is a defect of the family, to be reported, not looped on). The slalom keeps
#: ~1 draw in 9: most fail its geometric rules, which cost no simulation.
MAX_DRAWS_PER_FILE = 50


def generation_file(seed: int) -> str:
    """The name of the record of a family's draws under ``seed`` (beside its files)."""
    return f"generation-s{seed}.json"


STAGES = ("geometry", "demos", "reference", "pick")


@dataclass(frozen=True)
class Draw:
    """The fate of one draw.

    Attributes:
        index: The draw's index. case_id: Its case id.
        stage: The first check it failed (:data:`STAGES`), or None when it was kept.
        reason: Why (empty when kept).
        earlier_rule: Whether ``mean-demo`` succeeded from the demonstrated start (the
            rule before 0.3); None when the draw did not reach that check.
    """

    index: int
    case_id: str
    stage: str | None
    reason: str
    earlier_rule: bool | None = None

    @property
    def kept(self) -> bool:
        return self.stage is None


def demonstrated_start(case: CaseSpec) -> CaseSpec:
    """``case`` with its test object at the demonstrations' pick point, without jitter
    (same id, so the same demonstrations)."""
    return replace(case, test=replace(case.test, start_offset=(0.0, 0.0), start_jitter_m=0.0))


def intended_outcome(case: CaseSpec) -> EpisodeOutcome:
    """The intended path (the smooth path through the case's via-points) carried from the
    demonstrated start: the pick, then that path joined at the grasp by the cut-in."""
    start = demonstrated_start(case)
    path = smooth_path(np.array(case.demos.via), INTENDED_PATH_POINTS)
    episode = PickAndPlace(cached_cell(start), np.asarray(start.demos.via[0][:2]))
    return episode.place(lambda grasp: cut_in(path, grasp).points)


def pick_seeds(name: str) -> int:
    """How many seeds (0, 1, ...) a family's layouts run, where the pick is checked: the
    generalisation suite's, or the difficulty study's for the ``routes`` axis's family
    (whose layouts are that axis's)."""
    return SUITES["generalisation"] if name in GENERALISATION_FAMILIES else DIFFICULTY_SEEDS


def second_route(case: CaseSpec) -> CaseSpec | None:
    """``case`` with its second route (``demos.alt_via``) as its only one, every
    demonstration on it, or None when it has none: generation checks that the
    demonstrator records it and that its intended path succeeds, as for the first."""
    demos = case.demos
    if not demos.alt_via:
        return None
    return replace(case, demos=replace(demos, via=demos.alt_via, alt_via=(), routes=0.0))


def pick_failure(case: CaseSpec, seed: int) -> str | None:
    """Why the pick and lift fail at ``seed``'s test start (as a suite's cell starts), or
    None when they hold."""
    start_xy = episode_start_xy(case, np.random.default_rng(cell_seeds(case.seed_id, seed).test))
    episode = PickAndPlace(cached_cell(case), start_xy)
    if episode.pick() and not episode.failures:
        return None
    outcome = episode.place(np.zeros((2, 3)))  # scored without a carry: the pick's failure
    return f"{outcome.reason}: {outcome.detail}"


def _reference_fate(
    raw: dict[str, Any], case: CaseSpec, name: str, seed: int, index: int
) -> tuple[Draw, str]:
    """The fate of a draw that passed its geometry (stages ``demos``, ``reference`` and
    ``pick``, simulated) and, when kept, its file's text."""
    cid = case.id
    earlier = run_cell(demonstrated_start(case), 0, METHODS[EARLIER_REFERENCE_METHOD])
    if earlier.discarded:
        return Draw(index, cid, "demos", f"{earlier.reason}: {earlier.detail}"), ""
    second = second_route(case)
    if second is not None:
        other = run_cell(demonstrated_start(second), 0, METHODS[EARLIER_REFERENCE_METHOD])
        if other.discarded:
            why = f"on the second route: {other.reason}: {other.detail}"
            return Draw(index, cid, "demos", why), ""
    for route, layout in (("", case), ("on the second route: ", second)):
        if layout is None:
            continue
        intended = intended_outcome(layout)
        if not intended.success:
            reason = f"{route}{intended.reason}: {intended.detail}"
            return Draw(index, cid, "reference", reason, earlier.success), ""
    for suite_seed in range(pick_seeds(name)):
        failure = pick_failure(case, suite_seed)
        if failure is not None:
            return Draw(index, cid, "pick", f"seed {suite_seed}: {failure}", earlier.success), ""
    return Draw(index, cid, None, "", earlier.success), case_text(raw, name, seed, index)


def case_text(raw: dict[str, Any], name: str, seed: int, index: int) -> str:
    """The TOML text of a kept draw, with a header saying where it came from."""
    header = (
        f"# Draw {index} of family {name!r}, seed {seed}: written by `lfd-sim cases generate"
        f" --family {name} --seed {seed}`.\n# Regenerate it rather than edit it (the id "
        "names the draw).\n\n"
    )
    doc = tomlkit.document()
    doc.update(raw)
    # One via-point per line: the carry reads top to bottom.
    for key in ("via", "alt_via"):
        if key in raw["demos"]:
            via = tomlkit.array()
            via.extend(raw["demos"][key])
            doc["demos"][key] = via.multiline(True)
    return header + tomlkit.dumps(doc)


def generate(
    name: str,
    count: int,
    seed: int,
    out: Path,
    workers: int = 1,
    note: Callable[[Draw], None] | None = None,
) -> dict[str, Any]:
    """Write the first ``count`` feasible draws of family ``name`` under ``seed`` into
    ``out/NAME/`` (one ``ID.toml`` each) with :func:`generation_file`; return that record.
    Files of an earlier run of the same family and seed that are no longer among the
    first ``count`` feasible draws are removed (a suite reading the folder would run
    them); other seeds' files are left alone.

    Draws rejected by their geometry cost no simulation; the others are simulated by
    ``workers`` processes, ``workers`` at a time; the files and the record are the same
    for any number. ``note`` hears each draw's fate in index order.

    Raises:
        CaseFileError: unknown family.
        InvalidInputError: ``count`` < 1, or fewer than ``count`` feasible draws among
            ``count * MAX_DRAWS_PER_FILE``.
    """
    family(name)
    if count < 1:
        raise InvalidInputError(f"--count must be at least 1, got {count}")
    folder = out / name
    folder.mkdir(parents=True, exist_ok=True)
    draws: list[Draw] = []
    texts: dict[str, str] = {}  # the kept draws' files, by case id
    limit = count * MAX_DRAWS_PER_FILE
    index = 0
    while len(texts) < count:
        if index >= limit:
            raise InvalidInputError(
                f"family {name}: only {len(texts)} of {limit} draws were feasible, fewer "
                f"than --count {count}"
            )
        # The next draws up to ``workers`` that pass their geometry (checked here, at no
        # cost), simulated in parallel; the geometric rejections between them in order.
        found: dict[int, tuple[Draw, str]] = {}
        tasks: list[tuple[dict[str, Any], CaseSpec, str, int, int]] = []
        while len(tasks) < max(1, workers) and index < limit:
            try:
                raw, case = draw_table(name, seed, index)
            except DrawRejected as exc:
                found[index] = (
                    Draw(index, layout_id(name, seed, index), "geometry", exc.reason),
                    "",
                )
            else:
                tasks.append((raw, case, name, seed, index))
            index += 1
        if workers <= 1:
            simulated = [_reference_fate(*t) for t in tasks]
        else:
            simulated = [r for _, r in pooled(_reference_fate, tasks, workers)]
        found.update({draw.index: (draw, text) for draw, text in simulated})
        for i in sorted(found):
            # Index order: the first ``count`` kept draws, whatever the batch size.
            if len(texts) == count:
                break
            draw, text = found[i]
            draws.append(draw)
            if draw.kept:
                texts[draw.case_id] = text
            if note is not None:
                note(draw)
    for case_id, text in texts.items():
        write_atomic(folder / f"{case_id}.toml", text)
    for stale in folder.glob(f"{name}-s{seed}-*.toml"):
        if stale.stem not in texts:
            stale.unlink()
    stages = Counter(d.stage for d in draws if not d.kept)
    record = {
        "family": name,
        "seed": seed,
        "count": count,
        "draws": len(draws),
        "kept": count,
        "discarded": {stage: stages.get(stage, 0) for stage in STAGES},
        "discard_rate": 1.0 - count / len(draws),
        "reference": REFERENCE,
        # Of the draws that reached the reference check, how many each rule keeps there.
        "reference_rules": {
            REFERENCE: sum(d.stage not in ("geometry", "demos", "reference") for d in draws),
            EARLIER_REFERENCE_METHOD: sum(bool(d.earlier_rule) for d in draws),
            "checked": sum(d.earlier_rule is not None for d in draws),
        },
        "fates": [
            {
                "index": d.index,
                "id": d.case_id,
                "stage": d.stage,
                "reason": d.reason,
                "mean_demo_succeeds": d.earlier_rule,
            }
            for d in draws
        ],
        "versions": versions(),
    }
    write_atomic(folder / generation_file(seed), json.dumps(record, indent=2) + "\n")
    return record
