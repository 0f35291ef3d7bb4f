"""What each reproduction stage cost, wherever its work came from.

``run.json`` sums the wall time of the ``reproduce`` invocations that ran a stage. A
stage whose work an earlier command made (a ``bench --resume`` into the same directory, an
``evaluate`` of the LASA protocol) then shows only what was left for it, down to "lasa
0.0 min". The stages that write sweeps and the LASA protocol record their own time in
their files, across every call that made them (``sweep_time.json``, the protocol's
``evaluation.json``): the line reads that, and marks the stages that were resumed.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from lfd_sim.report.data import DIFFICULTY_DIR, GENERALISATION_DIR, K_TRADEOFF_DIR, MIN_JERK_DIR
from lfd_sim.report.evaluation import DATASETS_DIR, ROWS_FILE, SUMMARY_FILE
from lfd_sim.results.episodes import EPISODES_FILE, read_sweep_time

#: Where each sweep stage of the reproduction writes its cells (relative to OUT).
SWEEP_STAGE_DIRS: dict[str, str] = {
    "sweep": ".",
    "min-jerk": MIN_JERK_DIR,
    "difficulty": DIFFICULTY_DIR,
    "k-tradeoff": K_TRADEOFF_DIR,
    "generalisation": GENERALISATION_DIR,
}
#: The LASA stage's summary file (relative to OUT).
LASA_SUMMARY = f"{DATASETS_DIR}/lasa/{SUMMARY_FILE}"
#: A stage's files record "more" than run.json when they exceed it by this, in [s]: the
#: difference is work of another command (below it: this run's own overhead).
RESUMED_MARGIN_S = 1.0


def stage_has_work_on_file(results_dir: Path, stage: str) -> bool:
    """Whether ``stage``'s files already hold work before it runs (it will resume)."""
    out = Path(results_dir)
    if stage in SWEEP_STAGE_DIRS:
        return (out / SWEEP_STAGE_DIRS[stage] / EPISODES_FILE).exists()
    if stage == "lasa":
        summary = out / LASA_SUMMARY
        return summary.exists() or summary.with_name(ROWS_FILE).exists()
    return False


def recorded_stage_times(results_dir: Path) -> dict[str, float]:
    """The wall time each stage's own files record, in [s], summed over every call that
    made them; stages without such a record (the studies, figures) are absent."""
    out = Path(results_dir)
    times = {}
    for stage, where in SWEEP_STAGE_DIRS.items():
        record = read_sweep_time(out / where)
        if record is not None:
            times[stage] = float(record["wall_s"])
    try:
        times["lasa"] = float(json.loads((out / LASA_SUMMARY).read_text())["wall_s"])
    except (OSError, ValueError, KeyError, TypeError):
        pass
    return times


def stage_times_line(run: dict[str, Any], recorded: dict[str, float]) -> str:
    """REPORT.md's wall-time line: each stage's time (its files' record where it has one
    and it is larger, else ``run.json``'s), resumed stages marked, and the total."""
    parts, resumed, total = [], [], 0.0
    for name, entry in run["stages"].items():
        own = float(entry["wall_s"])
        files = recorded.get(name)
        was_resumed = bool(entry.get("resumed")) or (
            files is not None and files > own + RESUMED_MARGIN_S
        )
        seconds = max(own, files) if files is not None else own
        total += seconds
        parts.append(f"{name} {seconds / 60:.1f} min" + (" (resumed)" if was_resumed else ""))
        if was_resumed:
            resumed.append(name)
    line = (
        f"Wall time on {run.get('cores', '?')} cores ({run.get('workers', '?')} workers): "
        + ", ".join(parts)
        + f"; total {total / 60:.1f} min."
    )
    if resumed:
        line += (
            f" Resumed: {', '.join(resumed)} found work on file that an earlier command "
            "made; a resumed stage's time is the one its files record of every call that "
            "made them (`sweep_time.json`, the protocol's `evaluation.json`) where they "
            "record one, else that of the reproduce runs alone."
        )
    return line
