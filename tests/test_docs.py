"""The README and every ``--help`` example stay true: each command they show parses, and
the cheap ones run. Documents point nowhere outside the repository."""

from __future__ import annotations

import re
import shlex
import subprocess
import sys
from pathlib import Path

import pytest

from lfd_sim.cli import build_parser, main

ROOT = Path(__file__).resolve().parents[1]


def readme_commands() -> list[str]:
    """Every ``lfd-sim ...`` line inside a fenced block of the README (comments cut)."""
    text = (ROOT / "README.md").read_text()
    out = []
    for block in re.findall(r"```[a-z]*\n(.*?)```", text, flags=re.S):
        for line in block.splitlines():
            line = line.split("  #")[0].strip()
            if line.startswith("lfd-sim "):
                out.append(line)
    return out


def help_examples() -> list[str]:
    parser = build_parser()
    sub = next(a for a in parser._actions if a.dest == "command")
    return [p.epilog.removeprefix("example: ") for p in sub.choices.values()]


def test_the_readme_shows_commands():
    assert len(readme_commands()) >= 15


@pytest.mark.parametrize("line", readme_commands() + help_examples())
def test_every_documented_command_parses(line):
    argv = shlex.split(line)[1:]
    if argv == ["--version"]:
        return
    args = build_parser().parse_args(argv)
    assert callable(args.func)


def test_the_cheap_documented_commands_run(capsys):
    assert main(["cases"]) == 0
    assert "case1_conveyor" in capsys.readouterr().out
    assert main(["validate", "case1_conveyor", "case2_obstacles"]) == 0
    out = subprocess.run(
        [sys.executable, "-m", "lfd_sim.cli", "--version"], capture_output=True, text=True
    )
    assert out.returncode == 0 and out.stdout.startswith("lfd-sim ")


def test_documents_point_nowhere_outside_the_repository():
    paths = [ROOT / "README.md", *(ROOT / "docs").glob("*.md"), ROOT / "benchmarks" / "REPORT.md"]
    for path in paths:
        text = path.read_text()
        assert "../shared" not in text and "DESIGN.md" not in text, path


def test_the_readme_run_example_runs(tmp_path, monkeypatch, capsys):
    line = next(x for x in readme_commands() if x.startswith("lfd-sim run ") and "--rrd" not in x)
    monkeypatch.chdir(tmp_path)
    assert main(shlex.split(line)[1:]) == 0
    assert "outcome:" in capsys.readouterr().out
