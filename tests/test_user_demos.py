"""Your own demonstrations in a physics cell (--demos): read, checked against the case."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

from lfd_sim.bench import METHODS, run_cell
from lfd_sim.bench.cell_demos import record_demos
from lfd_sim.bench.user_demos import read_user_demos, with_user_demos
from lfd_sim.errors import LfdSimError
from lfd_sim.sim import load_case

EXAMPLE = Path(__file__).resolve().parents[1] / "examples" / "case1_recorded_demos.csv"


def rows(file: Path) -> list[str]:
    return file.read_text().splitlines()


def test_the_example_demos_replace_the_simulated_ones_and_the_cell_runs():
    case = load_case("case1_conveyor")
    derived = with_user_demos(case, EXAMPLE)
    assert derived.id == "case1_conveyor+demos" and derived.content_hash != case.content_hash
    demos = record_demos(derived, 3)  # the file's, for every seed
    assert demos.demos.positions.shape == (5, case.demos.n_points, 3)
    assert demos.metadata["demo_file_sha256"] and demos.rejected == 0
    result = run_cell(derived, 0, METHODS["ibe-z"])
    assert result.case == "case1_conveyor+demos" and result.case_hash == derived.content_hash
    assert result.success, result.detail


def test_the_derived_hash_follows_the_file_content(tmp_path):
    changed = tmp_path / "demos.csv"
    lines = rows(EXAMPLE)
    lines[5] = lines[5][:-1] + ("1" if lines[5][-1] != "1" else "2")
    changed.write_text("\n".join(lines) + "\n")
    case = load_case("case1_conveyor")
    assert (
        with_user_demos(case, changed).content_hash != with_user_demos(case, EXAMPLE).content_hash
    )


def test_the_demos_command_npz_layout_is_read(tmp_path):
    case = load_case("case1_conveyor")
    record_demos(case, 0).save(tmp_path / "d.npz")
    got = read_user_demos(tmp_path / "d.npz", case)
    assert len(got.raw) == 5


def _csv(tmp_path: Path, transform) -> Path:
    lines = rows(EXAMPLE)
    file = tmp_path / "bad.csv"
    file.write_text("\n".join(transform(lines)) + "\n")
    return file


def _shift(lines, demo: str, first: bool, dx: float, dz: float = 0.0):
    out = [lines[0]]
    picked = [i for i, line in enumerate(lines[1:], 1) if line.split(",")[0] == demo]
    target = picked[0] if first else picked[-1]
    for i, line in enumerate(lines[1:], 1):
        if i == target:
            d, t, x, y, z = line.split(",")
            line = f"{d},{t},{float(x) + dx},{y},{float(z) + dz}"
        out.append(line)
    return out


def _text_file(tmp_path: Path) -> Path:
    file = tmp_path / "demos.txt"
    file.write_text("demo,t,x,y,z\n")
    return file


MALFORMED = [
    ("suffix", _text_file, "must be"),
    ("missing", lambda p: p / "none.csv", "does not exist"),
    (
        "no z column",
        lambda p: _csv(p, lambda ls: [",".join(r.split(",")[:4]) for r in ls]),
        "a physics cell needs x, y, z",
    ),
    (
        "no demo column",
        lambda p: _csv(p, lambda ls: [",".join(r.split(",")[1:]) for r in ls]),
        "lacks the columns",
    ),
    ("not a number", lambda p: _csv(p, lambda ls: [*ls[:3], "0,0.1,abc,0,0", *ls[4:]]), "numbers"),
    (
        "one demo",
        lambda p: _csv(p, lambda ls: [ls[0], *[r for r in ls[1:] if r.startswith("0,")]]),
        "at least 2 demonstrations",
    ),
    (
        "millimetres",
        lambda p: _csv(
            p,
            lambda ls: [
                ls[0],
                *[
                    ",".join([*r.split(",")[:2], *(str(float(v) * 1000) for v in r.split(",")[2:])])
                    for r in ls[1:]
                ],
            ],
        ),
        "beyond the UR5e's reach",
    ),
    (
        "far start",
        lambda p: _csv(p, lambda ls: _shift(ls, "2", True, 0.2)),
        "demonstration 2, sample 0",
    ),
    (
        "end off the box",
        lambda p: _csv(p, lambda ls: _shift(ls, "1", False, 0.0, -0.3)),
        "not above the box",
    ),
    ("nan", lambda p: _csv(p, lambda ls: [*ls[:4], "0,0.07,nan,0,0", *ls[5:]]), "finite"),
    (
        "repeated time",
        lambda p: _csv(p, lambda ls: [*ls[:3], ls[2], *ls[3:]]),
        "repeats a time stamp",
    ),
]


@pytest.mark.parametrize(("kind", "make", "message"), MALFORMED, ids=[m[0] for m in MALFORMED])
def test_malformed_demos_get_one_line_errors(tmp_path, kind, make, message):
    file = make(tmp_path)
    with pytest.raises(LfdSimError, match=message) as info:
        with_user_demos(load_case("case1_conveyor"), file)
    assert "\n" not in str(info.value), kind


def test_the_cli_refuses_a_bad_file_with_exit_2(tmp_path):
    bad = _csv(tmp_path, lambda ls: _shift(ls, "0", True, 0.3))
    argv = [sys.executable, "-m", "lfd_sim.cli", "run", "--case", "case1_conveyor"]
    done = subprocess.run([*argv, "--demos", str(bad)], capture_output=True, text=True)
    assert done.returncode == 2
    assert "demonstration 0, sample 0 starts" in done.stderr and "Traceback" not in done.stderr
