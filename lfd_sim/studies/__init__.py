"""Studies: plans over the cells and exhaustive tables of :mod:`lfd_sim.bench`, each writing
one file of a results directory, and the reproduction pipeline that runs them all.

A new study is a new module here: it computes, writes its file atomically, and leaves
reading it to :mod:`lfd_sim.report`. Prints nothing.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from lfd_sim._lazy import attach

if TYPE_CHECKING:
    from lfd_sim.studies.figure_data import compute_figure_data, write_figure_data
    from lfd_sim.studies.optimisers import run_study, study_markdown
    from lfd_sim.studies.pipeline import ReproductionPlan, reproduce
    from lfd_sim.studies.sf import SF_MULTIPLES, sf_choices, sf_study
    from lfd_sim.studies.tables import ibe_table
    from lfd_sim.studies.units import UNITS, unit_study

__getattr__, __dir__ = attach(__name__, __file__)

__all__ = [
    "SF_MULTIPLES",
    "UNITS",
    "ReproductionPlan",
    "compute_figure_data",
    "ibe_table",
    "reproduce",
    "run_study",
    "sf_choices",
    "sf_study",
    "study_markdown",
    "unit_study",
    "write_figure_data",
]
