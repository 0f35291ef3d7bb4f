"""Results: what a cell's record is, its files, their summaries and the gate.

The room between running cells (:mod:`lfd_sim.bench`, which writes these files) and
reading them (:mod:`lfd_sim.report`, the figures): the frozen episode record and
``episodes.jsonl`` (:mod:`~lfd_sim.results.episodes`), the typed learning record
(:mod:`~lfd_sim.results.records`), the failure reasons a result may carry
(:mod:`~lfd_sim.results.reasons`), the summaries (:mod:`~lfd_sim.results.summary`) and the
regression gate's baseline and check (:mod:`~lfd_sim.results.gate`). It imports numpy and
the package's root modules only, so that reading results loads no simulator and no fit.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from lfd_sim._lazy import attach

if TYPE_CHECKING:
    from lfd_sim.results.episodes import EpisodeResult, append_result, load_results, write_atomic
    from lfd_sim.results.gate import GateReport, check, make_baseline, write_baseline
    from lfd_sim.results.reasons import FAILURE_REASONS, RESULT_REASONS
    from lfd_sim.results.records import LearningRecord
    from lfd_sim.results.summary import summarise, summary_markdown

__getattr__, __dir__ = attach(__name__, __file__)

__all__ = [
    "FAILURE_REASONS",
    "RESULT_REASONS",
    "EpisodeResult",
    "GateReport",
    "LearningRecord",
    "append_result",
    "check",
    "load_results",
    "make_baseline",
    "summarise",
    "summary_markdown",
    "write_atomic",
    "write_baseline",
]
