"""Where the committed reproduction's CPU went, read from its own cells: the simulation
(the demonstrator and the episodes) against the learning, per sweep, and what the
simulation alone costs on the cores the reproduction ran on.

Run: ``lfd-sim perf floor`` (writes ``OUT/floor.json``; nothing is run, ``--quick`` changes
nothing). Each cell records its stages' times (``EpisodeResult.timings``, seconds of the
worker that ran it). A (case, seed) group records its demonstrations once and every cell
of the group carries that time, so ``demos_s`` and ``heldout_s`` are counted once per
group; ``learning_s`` and ``episode_s`` (the pick and the place) once per cell. The
simulation's floor is its CPU over the workers: what the sweeps would still cost if every
fit were free. The studies that run no cells (the optimisers, the anytime curves, the
compute study, LASA, ...) are learning alone; their wall times are ``run.json``'s, summed
over every run that built their files (an older version's runs included, so they may
exceed the last regeneration's).
"""

from __future__ import annotations

import json
from pathlib import Path

from lfd_sim.report.stage_times import SWEEP_STAGE_DIRS
from lfd_sim.results.episodes import EPISODES_FILE, load_results

REPRODUCTION = Path(__file__).resolve().parent / "reproduction"


def sweep_cpu(directory: Path) -> dict[str, float]:
    """CPU seconds of one sweep's cells: demonstrations, episodes and learning."""
    results, _ = load_results(directory / EPISODES_FILE)
    groups: dict[tuple[str, int], float] = {}
    episode = learning = 0.0
    for r in results:
        t = r.timings
        groups.setdefault((r.case, r.seed), t.get("demos_s", 0.0) + t.get("heldout_s", 0.0))
        episode += t.get("episode_s", 0.0)
        learning += t.get("learning_s", 0.0)
    return {
        "cells": len(results),
        "groups": len(groups),
        "demonstrations_s": round(sum(groups.values()), 1),
        "episodes_s": round(episode, 1),
        "learning_s": round(learning, 1),
    }


def main(quick: bool = False) -> dict:
    run = json.loads((REPRODUCTION / "run.json").read_text())
    workers = int(run.get("workers") or 1)
    # The stages that run cells, each into its own directory; the rest run none.
    sweeps = {stage: sweep_cpu(REPRODUCTION / where) for stage, where in SWEEP_STAGE_DIRS.items()}
    simulation = sum(s["demonstrations_s"] + s["episodes_s"] for s in sweeps.values())
    learning = sum(s["learning_s"] for s in sweeps.values())
    studies = {
        name: round(stage["wall_s"] / 60, 1)
        for name, stage in run["stages"].items()
        if name not in SWEEP_STAGE_DIRS
    }
    return {
        "workers": workers,
        "sweeps": sweeps,
        "simulation_cpu_min": round(simulation / 60, 1),
        "learning_cpu_min": round(learning / 60, 1),
        "simulation_share": round(simulation / (simulation + learning), 3),
        "simulation_floor_wall_min": round(simulation / 60 / workers, 1),
        "studies_without_cells_wall_min": studies,
    }
