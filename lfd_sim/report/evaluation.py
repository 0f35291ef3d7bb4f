"""The dataset protocol's summary file (``OUT/<dataset>/evaluation.json``): its format,
its reader, and its table (written by :mod:`lfd_sim.studies.evaluate`)."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

#: Version of the rows and the summary; bumped when a change alters the numbers.
EVALUATION_VERSION = 4
#: The summary's error keys, each in [mm] or [mm^2].
ERRORS = ("dtw_mm", "frechet_mm", "sea_xy_mm2")
#: Where ``reproduce`` puts the dataset protocols: ``OUT/datasets/<dataset>/``.
DATASETS_DIR = "datasets"
#: The file names under ``OUT/<dataset>/``.
ROWS_FILE, SUMMARY_FILE = "rows.jsonl", "evaluation.json"
#: The reach study's file beside a summary (:mod:`lfd_sim.studies.k_reach`), and its
#: version.
REACH_FILE, REACH_VERSION = "reach.json", 1


def read_evaluation(path: Path) -> dict[str, Any] | None:
    """A summary ``evaluation.json`` (a file, or a directory holding one), or None if
    absent, unreadable or of another version."""
    file = path / SUMMARY_FILE if path.is_dir() else path
    try:
        data = json.loads(file.read_text())
    except (OSError, json.JSONDecodeError):
        return None
    if not isinstance(data, dict) or data.get("version") != EVALUATION_VERSION:
        return None
    return data


def read_reach(directory: Path) -> dict[str, Any] | None:
    """The reach study in ``directory`` (``reach.json``), or None if absent, unreadable or
    of another version."""
    try:
        data = json.loads((directory / REACH_FILE).read_text())
    except (OSError, json.JSONDecodeError):
        return None
    if not isinstance(data, dict) or data.get("version") != REACH_VERSION:
        return None
    return data
