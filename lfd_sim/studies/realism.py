"""The realism study: what the shipped demonstrator records, against the real recordings
its hand was calibrated on.

Per case, the training demonstrations of seed :data:`REALISM_SEED` as a cell records them
(the tool-centre point of the simulated arm, driven by the case's hand model), measured by
the recording statistics (:mod:`lfd_sim.learning.data.recording_stats`) and summarised as
(median, min, max) over the demonstrations. Beside them, the ``[recordings]`` table of the
default hand (:data:`~lfd_sim.task.hands.DEFAULT_HAND`): the same statistics of the real
kinesthetic recordings it was fitted on, figures derived from them and shipped in the hand
file, so that the comparison needs no recording. ``realism.json`` holds both; the report
prints each case's medians and their ratio to the recordings' median.

The paper's trembling regime, the difficulty study's ``tremor`` level
:data:`~lfd_sim.studies.difficulty.PAPER_TREMOR_LEVEL` on the paper's first case, is
measured the same way (``paper_tremor``), so that the report can say where that regime lies
against the real recordings.
"""

from __future__ import annotations

import json
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

from lfd_sim.bench.cache import Cache
from lfd_sim.bench.cell_demos import record_demos
from lfd_sim.learning.data.recording_stats import measure_recording, medians
from lfd_sim.report.data import REALISM_FILE
from lfd_sim.results.episodes import write_atomic
from lfd_sim.studies.difficulty import DIFFICULTY_CASES, PAPER_TREMOR_LEVEL
from lfd_sim.task.axes import derive
from lfd_sim.task.hands import DEFAULT_HAND, recorded_statistics
from lfd_sim.task.spec import CaseSpec

#: The seed whose demonstrations are measured (the one the figures trace).
REALISM_SEED = 0


def realism_study(
    cases: Sequence[CaseSpec],
    out: Path,
    seed: int = REALISM_SEED,
    cache: Cache | None = None,
    note: Callable[[str], None] | None = None,
) -> dict[str, Any]:
    """Measure each case's recorded demonstrations of ``seed``; write ``out/REALISM_FILE``
    with the default hand's recording statistics beside them, and return its content.

    Raises:
        SimulationError: a case's demonstrations cannot be recorded.
    """
    if note is not None:
        note(f"realism: the demonstrations of seed {seed} on {len(cases)} cases")
    measured: dict[str, Any] = {}
    counts: dict[str, int] = {}
    for case in cases:
        measured[case.id], counts[case.id] = _measured(case, seed, cache)
    study: dict[str, Any] = {
        "hand": DEFAULT_HAND,
        "seed": seed,
        "recordings": {k: list(v) for k, v in recorded_statistics(DEFAULT_HAND).items()},
        "cases": measured,
        "demonstrations": counts,
    }
    paper_case = DIFFICULTY_CASES[0]
    if any(case.id == paper_case for case in cases):
        level = derive(paper_case, {"tremor": PAPER_TREMOR_LEVEL})
        stats, _ = _measured(level, seed, cache)
        study["paper_tremor"] = {"case": paper_case, "level": PAPER_TREMOR_LEVEL, "stats": stats}
    write_atomic(Path(out) / REALISM_FILE, json.dumps(study, indent=2, sort_keys=True))
    return study


def _measured(case: CaseSpec, seed: int, cache: Cache | None) -> tuple[dict[str, list], int]:
    """The (median, min, max) of each recording statistic over the case's training
    demonstrations of ``seed``, and how many there are."""
    demos = record_demos(case, seed, cache)
    stats = [measure_recording(t, r) for r, t in zip(demos.raw, demos.times, strict=True)]
    return {k: list(v) for k, v in medians(stats).items()}, len(stats)
