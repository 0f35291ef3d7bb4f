"""Long runs are never silent: a log shows a sweep's progress, a raising learner is
reported at the end of its sweep, and --fail-fast stops at the first error."""

from __future__ import annotations

import io
import json
import subprocess
import sys
import time

import pytest

from lfd_sim.bench.sweep import LogProgress, progress_bar

LFD = [sys.executable, "-m", "lfd_sim.cli"]
BOOM = '''
class Learner:
    """A plug-in whose fit raises: its cells must be scored error and reported."""

    def fit(self, demos, context):
        raise RuntimeError("boom: this learner always fails")
'''


def test_a_log_gets_a_progress_line_every_period_and_a_closing_line():
    log = io.StringIO()
    bar = LogProgress(10, every_s=0.05, stream=log)
    for _ in range(4):
        bar.update(1)
        time.sleep(0.06)
    time.sleep(0.1)  # no update: the timer still reports (a slow group holds none up)
    bar.close()
    lines = log.getvalue().splitlines()
    assert len(lines) >= 4
    assert all(line.startswith("lfd-sim: ") for line in lines)
    assert "/10 cells" in lines[0] and "cells/s" in lines[0] and "ETA" in lines[0]
    assert lines[-1].startswith("lfd-sim: 4/10 cells in ")


def test_progress_goes_to_lines_when_stderr_is_not_a_terminal(monkeypatch):
    monkeypatch.setattr(sys, "stderr", io.StringIO())
    bar = progress_bar(3)
    assert isinstance(bar, LogProgress)
    bar.close()


@pytest.fixture
def boom(tmp_path):
    (tmp_path / "boom.py").write_text(BOOM)
    return tmp_path


def _bench(cwd, *extra):
    argv = [*LFD, "bench", "--case", "case1_conveyor", "--seeds", "2", "--methods"]
    argv += ["boom:Learner", "--out", "r", "--no-figure-data", "--workers", "1", *extra]
    with open(cwd / "stderr.log", "w") as err:  # stderr to a file, as under nohup or CI
        done = subprocess.run(argv, cwd=cwd, stdout=subprocess.PIPE, stderr=err, text=True)
    return done, (cwd / "stderr.log").read_text()


def test_a_sweep_with_error_cells_writes_them_all_then_exits_2_with_the_traceback(boom):
    done, log = _bench(boom)
    assert done.returncode == 2  # every cell written, and the raising learner loud
    assert "lfd-sim: 2/2 cells in " in log
    assert "2 cell(s) ended in error" in log and "boom: this learner always fails" in log
    assert "Traceback (innermost last):" in log and "boom.py:" in log and "in fit" in log
    rows = [json.loads(x) for x in (boom / "r" / "episodes.jsonl").read_text().splitlines()]
    assert [r["reason"] for r in rows] == ["error", "error"]
    summary = (boom / "r" / "summary.md").read_text()
    assert "learner raised in 2 cells" in summary and "| - | boom:Learner" in summary


def test_allow_errors_exits_0_and_run_exits_2_with_the_traceback(boom):
    done, _ = _bench(boom, "--allow-errors")
    assert done.returncode == 0
    argv = [*LFD, "run", "--case", "case1_conveyor", "--seed", "0", "--method", "boom:Learner"]
    ran = subprocess.run(argv, cwd=boom, capture_output=True, text=True)
    assert ran.returncode == 2
    assert "outcome: error (RuntimeError: boom: this learner always fails)" in ran.stdout
    assert "boom: this learner always fails" in ran.stderr and "in fit" in ran.stderr


def test_fail_fast_stops_at_the_first_error_with_one_line(boom):
    done, log = _bench(boom, "--fail-fast")
    assert done.returncode == 2
    lines = [x for x in log.splitlines() if "cells in " not in x]
    assert len(lines) == 1 and "stopped at the first cell in error" in lines[0], log
    assert "--resume" in lines[0]
    rows = (boom / "r" / "episodes.jsonl").read_text().splitlines()
    assert len(rows) == 1  # the failing cell is on file; the next never ran
