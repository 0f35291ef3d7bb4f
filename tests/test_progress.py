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


def test_a_sweep_with_error_cells_says_so_and_the_log_shows_its_progress(boom):
    done, log = _bench(boom)
    assert done.returncode == 0  # errors are scored outcomes, not a failed sweep
    assert "lfd-sim: 2/2 cells in " in log
    assert "2 cell(s) ended in error" in log and "boom: this learner always fails" in log
    rows = [json.loads(x) for x in (boom / "r" / "episodes.jsonl").read_text().splitlines()]
    assert [r["reason"] for r in rows] == ["error", "error"]


def test_fail_fast_stops_at_the_first_error_with_one_line(boom):
    done, log = _bench(boom, "--fail-fast")
    assert done.returncode == 2
    lines = [x for x in log.splitlines() if "cells in " not in x]
    assert len(lines) == 1 and "stopped at the first cell in error" in lines[0], log
    assert "--resume" in lines[0]
    rows = (boom / "r" / "episodes.jsonl").read_text().splitlines()
    assert len(rows) == 1  # the failing cell is on file; the next never ran
