"""Running cells: methods, one adapter per learner, plug-in learners, the cell runner,
sweeps, the cache and seeds.

Imports :mod:`lfd_sim.learning`, :mod:`lfd_sim.baselines`, :mod:`lfd_sim.task`,
:mod:`lfd_sim.sim` and :mod:`lfd_sim.results` (the files it writes, and the gate, which it
re-exports); prints nothing. Studies over these cells are :mod:`lfd_sim.studies`; reading
their results is :mod:`lfd_sim.report`.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from lfd_sim._lazy import attach

if TYPE_CHECKING:
    from lfd_sim.bench.methods import METHODS, Method, parse_method
    from lfd_sim.bench.runner import run_cell, run_group, run_siblings
    from lfd_sim.bench.sweep import SweepSpec, run_sweep
    from lfd_sim.errors import SchedulerError
    from lfd_sim.results.episodes import EpisodeResult, load_results
    from lfd_sim.results.gate import GateReport, check, make_baseline, write_baseline
    from lfd_sim.results.summary import summarise
    from lfd_sim.statistics import wilson_interval

__getattr__, __dir__ = attach(__name__, __file__)

SUITES: dict[str, int] = {"quick": 8, "full": 50, "generalisation": 2}
"""Seeds per (case, method) of each named suite. ``quick`` and ``full`` cover every
shipped case; ``generalisation`` covers the generated layouts instead
(:data:`GENERATED_SUITES`). ``full`` runs every method, the others every method but
:data:`~lfd_sim.bench.methods.FULL_SUITE_ONLY`'s (gmr-bic: 22 s of CPU a cell)."""

GENERATED_SUITES: tuple[str, ...] = ("generalisation",)
"""Suites whose cases are the procedural families' layouts shipped with the package
(``lfd_sim/cases/generated/FAMILY/``, written by ``lfd-sim cases generate``: 20 feasible
draws of seed 0 per family), not the shipped cases. Their verdicts say whether a method's
results on five hand-written layouts generalise."""

SUITE_LEVELS: dict[str, tuple[str, ...]] = {
    "quick": ("case2_obstacles@takt=11.9",),
    "full": (),
    "generalisation": (),
}
"""Difficulty levels (``CASE@axis=value``) a suite runs besides the shipped cases, every
method at the suite's seeds. The quick suite's is a level on case 2 where no method reaches
100 %: a takt time, where cycle time decides. A method getting a little worse flips seeds
there, so the gate sees it where the shipped cases saturate.

A start offset up the belt was the second level (0.15 m on lfd-sim 0.2's cells, most
methods at 4-5 of 8), by the rule: the smallest offset level of case 2 in the committed
difficulty study at which, on the quick suite's 8 seeds, no method succeeds in every draw
the demonstrator could record and some method succeeds in one. On lfd-sim 0.3's cells (the
calibrated hand) no level meets it: at 0.15 and 0.2 m the draws that can be recorded (4
and 3 of 8; the others are discarded) all succeed for every strong method, and at 0.25 m
none does. So the quick suite runs no offset level (``tests/test_gate_levels.py`` applies
the rule to ``benchmarks/reproduction/difficulty``).

The takt level is placed by one rule, for every method alike and not for a winner: of the
takts from 11.50 to 13.00 s in 0.05 s steps, those at which no method's median cycle time on
case 2 (the quick suite's 8 seeds, successes) and no single cell's cycle time lies within one
10 ms control step, and no method reaches 100 %; of those, the one nearest 12 s. A takt on
the crowd of cycle times (12 s: cells end at 11.99 and 12.00 s) flips outcomes when a platform
shifts a cycle by one step. On the pinned platform's cells (lfd-sim 0.3, the calibrated
hand) that is 11.9 s (the nearest cell 20 ms away; dmp, ibe and ibe-constrained 3 of 8,
ibe-z and ibe-z-nonoise 2, dp-gmm 1, every other method 0; it was 11.85 s on lfd-sim 0.2's
cells);
``tests/test_gate_levels.py`` checks the rule on the committed baseline."""

SUITE_LAYOUTS: dict[str, tuple[str, ...]] = {
    "quick": ("narrow-passage-s0-032",),
    "full": (),
    "generalisation": (),
}
"""Generated layouts (``lfd_sim/cases/generated/``, by id) a suite runs besides its cases
and levels, every method at the suite's seeds. The quick suite's is chosen by one rule
from the generalisation suite's committed results (2 seeds a layout): of the layouts
where some cell succeeds (one where none does tells nothing apart), ordered by how many
methods succeed at both seeds, fewest first, then by id, the first on which no method
succeeds in all of the quick suite's 8 seeds (two seeds cannot promise that, so it is
checked by running the layout). On lfd-sim 0.3's cells the first in that order,
narrow-passage-s0-011 (1 of 14 methods at both seeds), gives nearest-demo 8 of 8; the
next, narrow-passage-s0-032 (1 of 14), leaves every method below: nearest-demo 7 of 8, the
GMR criteria, dmp and mean-demo 4-5 (``tests/test_gate_levels.py`` applies the rule to
``benchmarks/reproduction/generalisation`` and re-runs the skipped layout). On 0.2's cells
it was narrow-passage-s0-010, 1 of 12. There a method getting a little worse flips seeds.
One layout, because a layout's 8 seeds add ~45 s to the gate on 2 cores (README)."""

__all__ = [
    "GENERATED_SUITES",
    "METHODS",
    "SUITES",
    "SUITE_LAYOUTS",
    "SUITE_LEVELS",
    "EpisodeResult",
    "GateReport",
    "Method",
    "SchedulerError",
    "SweepSpec",
    "check",
    "load_results",
    "make_baseline",
    "parse_method",
    "run_cell",
    "run_group",
    "run_siblings",
    "run_sweep",
    "summarise",
    "wilson_interval",
    "write_baseline",
]
