"""Side effects for people: rerun recordings and matplotlib figures.

Exports load on first use (:mod:`lfd_sim._lazy`): ``lfd_sim.viz.figures`` (matplotlib),
used by ``lfd-sim report``, reads result files only and must not pull in the recorder's
rerun, MuJoCo and the simulator.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from lfd_sim._lazy import attach

if TYPE_CHECKING:
    from lfd_sim.viz.recorder import RecordingCell, record_cell, record_path

__getattr__, __dir__ = attach(__name__, __file__)

__all__ = ["RecordingCell", "record_cell", "record_path"]
