"""Sweeps at scale on a real Dask cluster (a LocalCluster): a worker killed mid-way, a
client killed mid-way, and many cells through the real scheduler and result files.

The scale tests put :class:`lfd_sim.bench.stand_in.StandInCell` in place of a cell's
physics (stated there): what they test is the scheduler, the files and the bookkeeping.
The 10,000-cell run is ``lfd-sim perf scale`` (benchmarks/bench_scale.py).
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest
from conftest import narrow_k

from lfd_sim.bench import METHODS, SweepSpec, load_results, run_sweep
from lfd_sim.bench.stand_in import MemoryTrace, StandInCell, cells_on_file, stand_in_spec
from lfd_sim.bench.sweep import dask_client
from lfd_sim.sim import load_case

pytestmark = pytest.mark.filterwarnings("ignore::ResourceWarning")


def _lines(path: Path) -> int:
    return len(path.read_text().splitlines()) if path.exists() else 0


def test_a_sweep_whose_busy_worker_is_sigkilled_completes_with_each_cell_once(tmp_path):
    # Real cells: 2 seeds x 2 cases sharing nothing, 2 methods each (4 tasks on 2 workers).
    cases = (narrow_k(load_case("case1_conveyor")), narrow_k(load_case("case2_obstacles")))
    spec = SweepSpec(cases, (0, 1), (METHODS["bic"], METHODS["dmp"]))
    out = tmp_path / "dask"
    killed: list[int] = []

    # The sweep's own LocalCluster (dask_client's settings); its client watches the
    # workers, and the sweep connects to its address.
    client = dask_client("local", 2)
    cluster = client.cluster

    def kill_a_busy_worker() -> None:
        # Once the first task is on file, SIGKILL a worker that is running one: its task
        # is lost mid-way and the scheduler must give it to another worker.
        deadline = time.monotonic() + 120
        while time.monotonic() < deadline and not killed:
            busy = {a for a, keys in client.processing().items() if keys}
            if _lines(out / "episodes.jsonl") >= 1 and busy:
                for nanny in cluster.workers.values():
                    if nanny.worker_address in busy and nanny.process is not None:
                        os.kill(nanny.process.pid, signal.SIGKILL)
                        killed.append(nanny.process.pid)
                        return
            time.sleep(0.05)

    try:
        killer = threading.Thread(target=kill_a_busy_worker, daemon=True)
        killer.start()
        report = run_sweep(spec, out, scheduler=cluster.scheduler_address)
        killer.join(timeout=5)
    finally:
        client.close()
        cluster.close()

    assert killed, "no worker was busy after the first task: the test proved nothing"
    assert report.ran == 8 and report.errors == 0
    assert set(cells_on_file(out / "episodes.jsonl").values()) == {1}
    run_sweep(spec, tmp_path / "local", workers=1)
    got, _ = load_results(out / "episodes.jsonl")
    want, _ = load_results(tmp_path / "local" / "episodes.jsonl")
    assert {r.key: r.comparable() for r in got} == {r.key: r.comparable() for r in want}


def test_many_stand_in_cells_through_dask_are_each_on_file_once_in_flat_memory(tmp_path):
    spec = stand_in_spec(2000)
    traces: list[MemoryTrace] = []

    def progress(total: int) -> MemoryTrace:
        traces.append(MemoryTrace(total, every=200))
        return traces[-1]

    report = run_sweep(
        spec,
        tmp_path / "dask",
        workers=2,
        scheduler="local",
        progress=progress,
        cell_fn=StandInCell(),
    )
    (trace,) = traces
    cells = len(spec.cells())
    assert report.ran == cells >= 2000
    counts = cells_on_file(tmp_path / "dask" / "episodes.jsonl")
    assert len(counts) == cells and set(counts.values()) == {1}
    # Flat: after the first 10 %, the client holds nothing per cell (a few MiB of noise).
    assert trace.growth_mib() < 16, trace.samples
    # The stand-in's cells are the same bits on any backend: what moved is bookkeeping.
    run_sweep(spec, tmp_path / "local", workers=1, cell_fn=StandInCell())
    got, _ = load_results(tmp_path / "dask" / "episodes.jsonl")
    want, _ = load_results(tmp_path / "local" / "episodes.jsonl")
    assert {r.key: r.comparable() for r in got} == {r.key: r.comparable() for r in want}


def test_a_sigkilled_client_resumes_with_nothing_lost_and_nothing_duplicated(tmp_path):
    out = tmp_path / "r"
    # Its own process group: the kill takes the client and the LocalCluster it started.
    child = subprocess.Popen(
        [sys.executable, "-m", "lfd_sim.bench.stand_in", str(out), "1000", "0.004"],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
        start_new_session=True,
    )
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and _lines(out / "episodes.jsonl") < 200:
        time.sleep(0.02)
    os.killpg(child.pid, signal.SIGKILL)
    child.wait(timeout=10)
    before = _lines(out / "episodes.jsonl")
    spec = stand_in_spec(1000)
    assert 200 <= before < len(spec.cells()), "the kill did not land mid-sweep"

    report = run_sweep(spec, out, workers=2, scheduler="local", resume=True, cell_fn=StandInCell())
    assert report.skipped >= 200 and report.skipped + report.ran == len(spec.cells())
    counts = cells_on_file(out / "episodes.jsonl")
    assert len(counts) == len(spec.cells()) and set(counts.values()) == {1}
    run_sweep(spec, tmp_path / "whole", workers=1, cell_fn=StandInCell())
    got, _ = load_results(out / "episodes.jsonl")
    want, _ = load_results(tmp_path / "whole" / "episodes.jsonl")
    assert {r.key: r.comparable() for r in got} == {r.key: r.comparable() for r in want}
