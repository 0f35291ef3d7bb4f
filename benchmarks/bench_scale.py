"""Sweeps at scale: 10,000 cells through the real Dask scheduler, the real result files and
the resume, with a stated stand-in for each cell's physics
(:class:`lfd_sim.bench.stand_in.StandInCell`: a real cell costs ~1 s, so 10,000 of them
would measure the physics, not the scheduler).

Run: ``lfd-sim perf scale`` (writes ``OUT/scale.json``). It measures, in one run:
- the cells per second of a LocalCluster of 2 workers against the same cells run in
  this process (the baseline: no scheduler, the same files);
- the client's resident memory over the sweep (sampled every 500 cells; its growth after
  the first 10 % is what "flat" means);
- a client SIGKILLed (with its process group, so its LocalCluster too) half-way, then
  resumed: cells lost and duplicated (both must be 0) and the resume's wall time.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from lfd_sim.bench.stand_in import MemoryTrace, StandInCell, cells_on_file, stand_in_spec
from lfd_sim.bench.sweep import run_sweep


def _sweep(out: Path, cells: int, scheduler: str | None) -> dict:
    traces: list[MemoryTrace] = []

    def progress(total: int) -> MemoryTrace:
        traces.append(MemoryTrace(total, every=500))
        return traces[-1]

    t0 = time.perf_counter()
    report = run_sweep(
        stand_in_spec(cells),
        out,
        workers=2 if scheduler else 1,
        scheduler=scheduler,
        progress=progress,
        cell_fn=StandInCell(),
    )
    (trace,) = traces
    return {
        "cells": report.ran,
        "cells_per_s": round(trace.cells_per_s(), 1),
        "wall_s_with_summaries": round(time.perf_counter() - t0, 2),
        "rss_growth_mib_after_10pct": round(trace.growth_mib(), 2),
        "rss_mib_samples": [[n, round(m, 1)] for n, m in trace.samples],
    }


def _killed_and_resumed(out: Path, cells: int) -> dict:
    """Kill the client at half the cells, resume, count what was lost or duplicated."""
    spec_cells = len(stand_in_spec(cells).cells())
    episodes = out / "episodes.jsonl"
    child = subprocess.Popen(
        [sys.executable, "-m", "lfd_sim.bench.stand_in", str(out), str(cells), "0.0005"],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
        start_new_session=True,
    )
    deadline = time.monotonic() + 600
    on_file = 0
    while time.monotonic() < deadline and on_file < spec_cells // 2:
        time.sleep(0.05)
        on_file = len(episodes.read_text().splitlines()) if episodes.exists() else 0
    os.killpg(child.pid, signal.SIGKILL)
    child.wait(timeout=30)
    before = len(cells_on_file(episodes))
    t0 = time.perf_counter()
    report = run_sweep(
        stand_in_spec(cells),
        out,
        workers=2,
        scheduler="local",
        resume=True,
        cell_fn=StandInCell(),
    )
    counts = cells_on_file(episodes)
    return {
        "cells_on_file_at_kill": before,
        "resumed_cells": report.ran,
        "resume_wall_s": round(time.perf_counter() - t0, 2),
        "lost": spec_cells - len(counts),
        "duplicated": sum(n - 1 for n in counts.values()),
    }


def main(quick: bool = False) -> dict:
    cells = 2000 if quick else 10_000
    with tempfile.TemporaryDirectory() as tmp:
        root = Path(tmp)
        local = _sweep(root / "local", cells, None)
        dask = _sweep(root / "dask", cells, "local")
        killed = _killed_and_resumed(root / "killed", cells)
    return {
        "stand_in": "StandInCell: no physics; tests the scheduler, files and resume",
        "local_in_process": local,
        "dask_local_cluster_2_workers": dask,
        "dask_over_local_cells_per_s": round(dask["cells_per_s"] / local["cells_per_s"], 3),
        "client_sigkilled_then_resumed": killed,
    }
