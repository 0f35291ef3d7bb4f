"""Reading results: a results directory as the reports read it, the paper's claims as
data, the report's tables, claims and text, and the figure-data file format.

Imports only :mod:`lfd_sim.results`, the result files and their readers (never the
simulator, the fits or :mod:`lfd_sim.studies`): a report is a pure function of result
files. A new table or claim goes here; the pictures are :mod:`lfd_sim.viz`.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from lfd_sim._lazy import attach

if TYPE_CHECKING:
    from lfd_sim.report.claims.paper import CLAIMS, Claim
    from lfd_sim.report.data import Results
    from lfd_sim.report.figure_data import FigureData, load_figure_data
    from lfd_sim.report.reproduction import render_report, write_paper_report

__getattr__, __dir__ = attach(__name__, __file__)

__all__ = [
    "CLAIMS",
    "Claim",
    "FigureData",
    "Results",
    "load_figure_data",
    "render_report",
    "write_paper_report",
]
