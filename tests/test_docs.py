"""The README and every ``--help`` example stay true: each command they show parses, the
cheap ones run, every Python example runs as written, and the Markdown renders as
written (CommonMark). Documents point nowhere outside the repository."""

from __future__ import annotations

import os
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


DOCUMENTS = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]


def _naive_headings(lines: list[str]) -> set[int]:
    """Lines that start a heading as an author reads the file: outside fences, where any
    line starting with three backticks opens or closes one."""
    out, fenced = set(), False
    for i, line in enumerate(lines):
        if line.startswith("```"):
            fenced = not fenced
        elif not fenced and re.match(r"#{1,6} ", line):
            out.add(i)
    return out


def _rendered_headings(text: str) -> set[int]:
    from markdown_it import MarkdownIt

    tokens = MarkdownIt("commonmark").parse(text)
    return {tok.map[0] for tok in tokens if tok.type == "heading_open" and tok.map}


@pytest.mark.parametrize("path", DOCUMENTS, ids=lambda p: p.name)
def test_the_markdown_renders_as_written(path):
    from markdown_it import MarkdownIt

    text = path.read_text()
    lines = text.splitlines()
    # Every section heading is a heading for a CommonMark parser too: a fence that does
    # not close (text after its closing backticks) would swallow the sections after it.
    assert _rendered_headings(text) == _naive_headings(lines)
    for tok in MarkdownIt("commonmark").parse(text):
        if tok.type == "fence" and tok.map:
            last = lines[tok.map[1] - 1].strip()
            assert tok.map[1] - 1 > tok.map[0] and last == tok.markup, (path.name, tok.map)


def test_an_unclosed_fence_is_caught():
    lines = ["# a", "```", "code", "``` text", "## b"]
    assert _rendered_headings("\n".join(lines)) != _naive_headings(lines)


def readme_python_blocks() -> list[str]:
    return re.findall(r"```python\n(.*?)```", (ROOT / "README.md").read_text(), flags=re.S)


def _run_block(block: str, cwd: Path) -> subprocess.CompletedProcess:
    env = {**os.environ, "MUJOCO_GL": os.environ.get("MUJOCO_GL", "egl")}
    return subprocess.run(
        [sys.executable, "-c", block], cwd=cwd, env=env, capture_output=True, text=True, timeout=300
    )


@pytest.mark.parametrize("index", range(len(readme_python_blocks())))
def test_every_python_example_of_the_readme_runs_as_written(index, tmp_path):
    done = _run_block(readme_python_blocks()[index], tmp_path)
    assert done.returncode == 0, done.stderr[-2000:]


def test_the_readme_gym_example_succeeds(tmp_path):
    block = next(b for b in readme_python_blocks() if "gym.make" in b)
    done = _run_block(block, tmp_path)
    assert done.stdout.strip().splitlines()[-1] == "1.0 None", done.stderr[-2000:]


def _readme_words() -> str:
    """The README's text with every run of whitespace one space (quotes span lines)."""
    return " ".join((ROOT / "README.md").read_text(encoding="utf-8").split())


def test_the_readmes_numbers_from_the_full_suite_are_what_its_results_give():
    """The README quotes the committed full suite: each quoted number is recomputed."""
    from lfd_sim.report.leaderboard import leaderboard

    text = _readme_words()
    board = leaderboard([ROOT / "benchmarks" / "reproduction"])
    rows = {r["method"]: r for r in board["suites"][0]["rows"]}

    def cycle(m: str) -> str:
        return f"{rows[m]['median_cycle_time_s']:.2f} s"

    def cells(m: str) -> str:
        return f"{rows[m]['successes']}/{rows[m]['cells']}"

    def dtw(m: str) -> str:
        return f"{rows[m]['median_heldout_dtw_mm']:.1f}"

    ranks = {m: r["rank"] for m, r in rows.items()}
    intended = {m: f"{r['median_intended_dtw_mm']:.1f}" for m, r in rows.items()}
    quoted = [
        f"`lnk-bic` at K = 2, {cells('lnk-bic')}",
        f"the literal `ibe` at median K 4, {cells('ibe')}",
        f"`dp-gmm` at K 8, {cells('dp-gmm')}",
        f"the straight line ({cells('straight')}) and the ProMP ({cells('promp')})",
        f"the leaderboard ranks `dmp` 1st (median cycle time {cycle('dmp')})",
        f"`mean-demo` and `ibe-z` 2nd ({cycle('mean-demo')} and {cycle('ibe-z')}",
        f"`ibe-z-nonoise` 3rd ({cycle('ibe-z-nonoise')})",
        f"`eudis` 5th ({cycle('eudis')}) and `bic` 9th ({cycle('bic')})",
        f"(`gmr-bic`, seeds 0-9: 50 cells) succeeds in {cells('gmr-bic')}",
        f"(`promp`) succeeds in {cells('promp')}",
        f"is {dtw('dmp')} mm for `dmp`, {dtw('mean-demo')} for `mean-demo`, "
        f"{dtw('bic')} for `bic`, {dtw('ibe-z')} for `ibe-z`, {dtw('ibe')} for the literal "
        f"`ibe` (median K 4), {dtw('promp')} for `promp` and {dtw('lnk-bic')} for `lnk-bic`",
        f"it is {intended['dmp']} mm for `dmp`, {intended['mean-demo']} for `mean-demo`, "
        f"{intended['bic']} for `bic`, {intended['ibe-z']} for `ibe-z` and "
        f"{intended['ibe']} for the literal `ibe`",
    ]
    missing = [q for q in quoted if q not in text]
    assert not missing, missing
    assert [ranks[m] for m in ("dmp", "mean-demo", "ibe-z", "ibe-z-nonoise", "eudis", "bic")] == [
        1,
        2,
        2,
        3,
        5,
        9,
    ]
    pairs = board["suites"][0]["pairs"]
    assert (
        f"{pairs['separated']} of the {len(pairs['pairs'])} pairs of the methods run on all "
        "50 seeds are separated" in text
    )


def test_the_readmes_numbers_from_the_difficulty_study_are_what_it_gives():
    """The README quotes the committed difficulty study: each quoted number is recomputed."""
    import json

    text = _readme_words()
    study = json.loads((ROOT / "benchmarks" / "reproduction" / "difficulty.json").read_text())
    case1, case2 = study["cases"]["case1_conveyor"], study["cases"]["case2_obstacles"]

    def row(case: dict, axis: str, method: str, level: str) -> dict:
        return case[axis]["methods"][method]["levels"][level]

    def held(case: dict, axis: str, method: str) -> float | None:
        return case[axis]["methods"][method]["breaking_point"]["level"]

    takt = [row(case2, "takt", m, "12")["successes"] for m in ("bic", "eudis", "ibe-z", "dmp")]
    takt.append(row(case2, "takt", "mean-demo", "12")["successes"])
    quoted = [
        "a takt time of 12 s fails most cycles (bic {}, eudis {}, ibe-z {}, dmp {}, "
        "`mean-demo` {} of 10)".format(*takt),
        f"({row(case1, 'tremor', 'ibe', '256')['successes']} of 10 at 256x)",
        f"({row(case1, 'spread', 'ibe', '0.016')['successes']} of 10 at 16 mm)",
    ]
    for method, label in (("bic", "bic"), ("eudis", "eudis"), ("dmp", "`dmp`")):
        hard = row(case2, "tremor", method, "512")["median_cycle_time_s"]
        own = row(case2, "tremor", method, "1")["median_cycle_time_s"]
        quoted.append(f"{label} {'takes ' if method == 'bic' else ''}{hard:.2f} s ({own:.2f} s")
    hard = row(case2, "tremor", "mean-demo", "512")["median_cycle_time_s"]
    own = row(case2, "tremor", "mean-demo", "1")["median_cycle_time_s"]
    quoted.append(f"the demos' own mean {hard:.2f} s ({own:.2f} s)")
    missing = [q for q in quoted if q not in text]
    assert not missing, missing
    assert len(study["methods"]) == 14 and study["seeds"] == 10
    # The breaking levels the README states.
    strong = ("bic", "eudis", "ibe", "ibe-z", "ibe-z-nonoise", "ibe-constrained", "dmp")
    for axis in ("tremor", "wander", "spread", "demos", "outlier"):
        assert all(case2[axis]["methods"][m]["breaking_point"]["held"] for m in strong), axis
    assert {held(case2, "offset", m) for m in strong} == {0.2}
    for method in ("ibe", "ibe-constrained", "lnk-bic"):
        assert held(case1, "tremor", method) == 128
    assert held(case1, "spread", "ibe") == held(case1, "spread", "ibe-constrained") == 0.008
    assert held(case1, "wander", "lnk-bic") == 4


def test_the_readmes_numbers_from_the_routes_axis_are_what_it_gives():
    """The README quotes the routes axis of the committed difficulty study, recomputed."""
    import json

    from lfd_sim.studies.difficulty import ROUTES_LAYOUTS

    text = _readme_words()
    study = json.loads((ROOT / "benchmarks" / "reproduction" / "difficulty.json").read_text())
    tables = [study["cases"][layout]["routes"]["methods"] for layout in ROUTES_LAYOUTS]

    def at(method: str, level: str) -> list[int]:
        return [t[method]["levels"][level]["successes"] for t in tables]

    averaging = {"bic": "bic", "eudis": "eudis", "ibe-z": "ibe-z", "dmp": "dmp"}
    averaging["mean-demo"] = "`mean-demo`"
    one = [f"{label} {' and '.join(map(str, at(m, '0.2')))}" for m, label in averaging.items()]
    one[0] += " of 10"
    quoted = "one demonstration of five on the other route leaves " + ", ".join(one[:-1])
    assert quoted + f" and {one[-1]} (each 10 of 10 with one route)" in text
    for method in averaging:
        assert at(method, "0") == [10, 10], method
        assert at(method, "0.4") == at(method, "0.6") == [0, 0], method  # none succeeds
    assert all(at("nearest-demo", f"{v:g}") == [10, 10] for v in study["levels"]["routes"])
    straight = [
        all(t["straight"]["levels"][f"{v:g}"]["successes"] == 10 for v in study["levels"]["routes"])
        for t in tables
    ]
    assert straight == [False, True]  # the layout whose direct route passes the column


def test_the_readmes_numbers_from_the_generalisation_suite_are_what_it_gives():
    """The README quotes the committed generalisation suite: each number is recomputed."""
    from collections import Counter

    from lfd_sim.results.episodes import load_results

    text = _readme_words()
    path = ROOT / "benchmarks" / "reproduction" / "generalisation" / "episodes.jsonl"
    results, _ = load_results(path)
    total: Counter[str] = Counter()
    family: Counter[tuple[str, str]] = Counter()
    for r in results:
        if r.success:
            total[r.method] += 1
            family[(r.method, r.case.rsplit("-s", 1)[0])] += 1
    assert len(results) == 200 * 14 and not any(r.discarded for r in results)

    def fam(method: str, name: str) -> str:
        return f"{family[(method, name)]}/40"

    quoted = [
        f"`nearest-demo` succeeds in {total['nearest-demo']}/200, then `ibe-z-nonoise` "
        f"{total['ibe-z-nonoise']}, `eudis` {total['eudis']}, `ibe-z` {total['ibe-z']}",
        f"`aic` {total['aic']}",
        f"{fam('bic', 'narrow-passage')} left for `bic`, {fam('nearest-demo', 'narrow-passage')}"
        " for `nearest-demo`)",
        f"passes {fam('dp-gmm', 'narrow-passage')} narrow passages",
        f"the straight line ({family[('straight', 'slalom')]}/40 each)",
        f"`lnk-bic` ({fam('lnk-bic', 'slalom')} and {fam('lnk-bic', 'narrow-passage')})",
        f"the literal `ibe` succeeds in {fam('ibe', 'cup')} cups, {fam('ibe', 'slalom')} "
        f"slaloms and {fam('ibe', 'narrow-passage')} slots",
    ]
    assert total["bic"] == total["dmp"] == total["mean-demo"]
    assert f"`bic`, `dmp` and `mean-demo` {total['bic']}" in text
    assert family[("straight", "narrow-passage")] == family[("straight", "slalom")]
    missing = [q for q in quoted if q not in text]
    assert not missing, missing


def test_the_readmes_numbers_from_the_lasa_protocol_are_what_it_gives():
    """The README quotes the committed LASA evaluation: each number is recomputed."""
    import json

    text = _readme_words()
    path = ROOT / "benchmarks" / "reproduction" / "datasets" / "lasa" / "evaluation.json"
    methods = json.loads(path.read_text())["methods"]

    def dtw(m: str) -> str:
        return f"{methods[m]['dtw_mm']['mean']:.2f}"

    from lfd_sim.learning.learn import K_GRID

    top = K_GRID[-1]
    gmr = ("bic", "eudis", "lnk-bic", "ibe", "ibe-z", "ibe-z-nonoise", "aic", "gmr-bic")

    def at_top(m: str) -> int:
        return int(methods[m]["k_at_bound"][0])

    choosing = [m for m, e in methods.items() if e["k_at_bound"]]
    most = max(choosing, key=at_top)
    also = sorted((m for m in choosing if m != most and at_top(m)), key=lambda m: -at_top(m))
    quoted = [
        f"(DTW {min(map(dtw, gmr))}-{max(map(dtw, gmr))} mm per point",
        f"`nearest-demo` ({dtw('nearest-demo')}), `promp` ({dtw('promp')}) and `dmp` "
        f"({dtw('dmp')})",
        f"`dp-gmm` ({dtw('dp-gmm')}), `cv-ll` ({dtw('cv-ll')}) and the literal IBE on the "
        f"shapes in mm ({dtw('ibe in mm')}, median K {methods['ibe in mm']['median_k']:g})",
        f"then ~14 % steps to {top}) no method that chooses K picks K = {top} in more than "
        f"{at_top(most)} of its 260 fits (`{most}`; "
        + ", ".join(f"`{m}` {at_top(m)}" for m in also)
        + ", the others none)",
    ]
    assert all(methods[m]["k_at_bound"][1] == 260 for m in gmr)
    # The sentence's claim is the rule's: every method that chooses K is within it.
    assert all(at_top(m) <= 0.1 * methods[m]["k_at_bound"][1] for m in choosing)
    reach = json.loads((path.parent / "reach.json").read_text())["criteria_summary"]

    def span(c: str) -> str:
        return f"{reach[c]['k_span'][0]}-{reach[c]['k_span'][1]}"

    assert span("lnk-bic") == span("ibe")
    past = [c for c in reach if reach[c]["past_grid"][0]]
    assert past == ["eudis"]
    quoted += [
        f"AIC's least K lies at {span('aic')} (median {reach['aic']['median_k']:g}), "
        f"ln K · BIC's and the literal IBE's at {span('ibe')} and BIC's at {span('bic')}; "
        f"only Eudis's lies past {top}, on {reach['eudis']['past_grid'][0]} of the 26 shapes "
        f"(up to {reach['eudis']['k_span'][1]}), where the protocol's noise search picks "
        f"K = {top} in {at_top('eudis')} of its 260 fits",
    ]
    missing = [q for q in quoted if q not in text]
    assert not missing, missing


def test_the_definitions_sim_vs_real_table_is_the_committed_realism_study():
    """DEFINITIONS' table of what the default demonstrator records is realism.json's."""
    import json

    study = json.loads((ROOT / "benchmarks" / "reproduction" / "realism.json").read_text())
    text = (ROOT / "docs" / "DEFINITIONS.md").read_text(encoding="utf-8")
    table = text[text.index("What the default demonstrator records through the simulated arm") :]
    rows = [line for line in table.splitlines() if line.startswith("| ")][1:12]  # no header
    from lfd_sim.learning.data.recording_stats import STATISTIC_LABELS

    # The table's rows: every statistic over the motion, in the statistics' own order.
    keys = [key for key, _ in STATISTIC_LABELS if "_whole_" not in key]
    assert len(rows) == len(keys)
    for key, row in zip(keys, rows, strict=True):
        real = study["recordings"][key][0]
        cells = [c.strip() for c in row.strip("|").split("|")][2:]
        want = [
            f"{v:.3g} ({v / real:.2f})"
            for v in (study["cases"][c][key][0] for c in sorted(study["cases"]))
        ]
        assert cells == want, key
