"""Side effects for people: rerun recordings (and, next, figures). Imports everything."""

from __future__ import annotations

from lfd_sim.viz.recorder import RecordingCell, record_cell, record_path

__all__ = ["RecordingCell", "record_cell", "record_path"]
