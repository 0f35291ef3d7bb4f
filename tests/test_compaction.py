"""`lfd-sim compact`: one line per cell, the last one, the results read back unchanged."""

from __future__ import annotations

import json

from lfd_sim.cli import main
from lfd_sim.results.compaction import compact
from lfd_sim.results.episodes import EpisodeResult, append_result, load_results
from lfd_sim.versions import versions


def _cell(case: str, seed: int, success: bool, made_by: dict[str, str]) -> EpisodeResult:
    return EpisodeResult(
        case=case,
        seed=seed,
        method="bic",
        success=success,
        reason=None if success else "collision",
        detail="",
        metrics={"cycle_time_s": 12.0 + seed},
        versions=made_by,
    )


def _write(tmp_path):
    path = tmp_path / "episodes.jsonl"
    now, old = versions(), {**versions(), "lfd-sim": "0.1.0"}
    append_result(path, _cell("a", 0, False, now))  # superseded by the 3rd line
    append_result(path, _cell("b", 0, True, now))
    append_result(path, _cell("a", 0, True, now))
    append_result(path, _cell("c", 1, True, old))  # made by other package versions
    with open(path, "a", encoding="utf-8") as fh:
        fh.write('{"case": "d", "se')  # torn by an interrupted sweep
    return path


def test_compacting_keeps_each_cells_last_line_in_first_seen_order(tmp_path):
    path = _write(tmp_path)
    before, problems = load_results(path)
    assert len(problems) == 1
    done = compact(tmp_path)
    assert (done.cells, done.superseded, done.unreadable, done.stale) == (3, 1, 1, 0)
    after, problems = load_results(path)
    assert not problems
    assert sorted(after, key=lambda r: r.key) == sorted(before, key=lambda r: r.key)
    lines = [json.loads(line) for line in path.read_text().splitlines()]
    assert [(r["case"], r["success"]) for r in lines] == [("a", True), ("b", True), ("c", True)]
    again = path.read_bytes()
    assert compact(path).dropped == 0 and path.read_bytes() == again  # idempotent


def test_stale_cells_go_only_when_asked_and_a_dry_run_writes_nothing(tmp_path, capsys):
    path = _write(tmp_path)
    untouched = path.read_bytes()
    counted = compact(path, drop_stale=True, dry_run=True)
    assert (counted.cells, counted.stale, counted.dropped) == (2, 1, 3)
    assert path.read_bytes() == untouched
    assert main(["compact", str(tmp_path), "--stale"]) == 0
    said = capsys.readouterr().out
    assert "2 cells; dropped 1 superseded, 1 unreadable and 1 stale lines" in said
    assert {r.case for r in load_results(path)[0]} == {"a", "b"}


def test_a_missing_results_file_is_a_one_line_error(tmp_path, capsys):
    assert main(["compact", str(tmp_path / "nowhere")]) == 2
    err = capsys.readouterr().err
    assert "cannot read results" in err and err.count("\n") == 1
