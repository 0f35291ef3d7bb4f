"""Side effects for people: rerun recordings and matplotlib figures. Imports everything.

``lfd_sim.viz.figures`` (matplotlib) is imported on demand by ``lfd-sim report``.
"""

from __future__ import annotations

from lfd_sim.viz.recorder import RecordingCell, record_cell, record_path

__all__ = ["RecordingCell", "record_cell", "record_path"]
