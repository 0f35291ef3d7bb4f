"""Fuzzing the boundary: generated case files and argument vectors never end in a traceback.

Every generated case file either loads or is refused with one :class:`CaseFileError`
line; every generated argument vector either passes validation, or exits 2 with one
line. Plus a property: a sweep interrupted at any cell and resumed gives exactly the
uninterrupted results. CI runs these derandomised (the ``ci`` hypothesis profile).
"""

from __future__ import annotations

import contextlib
import copy
import importlib
import io
import math
import tomllib
import warnings
from importlib import resources
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from lfd_sim.bench import METHODS, SweepSpec, load_results, run_sweep
from lfd_sim.cli import main
from lfd_sim.errors import CaseFileError, CaseWarning, SweepInterrupted
from lfd_sim.sim import CaseSpec, parse_case, shipped_cases

SHIPPED_TEXT = {
    c: resources.files("lfd_sim.cases").joinpath(f"{c}.toml").read_text() for c in shipped_cases()
}
SHIPPED_RAW = {c: tomllib.loads(t) for c, t in SHIPPED_TEXT.items()}


def leaf_paths(node, prefix=()) -> list[tuple]:
    """Every key path of a parsed case, tables and list items included."""
    out = [prefix] if prefix else []
    if isinstance(node, dict):
        for key, value in node.items():
            out += leaf_paths(value, (*prefix, key))
    elif isinstance(node, list):
        for i, value in enumerate(node):
            out += leaf_paths(value, (*prefix, i))
    return out


JUNK = st.one_of(
    st.integers(-(10**6), 10**6),
    st.floats(allow_nan=True, allow_infinity=True),
    st.floats(-2.0, 2.0),
    st.text(max_size=6),
    st.booleans(),
    st.lists(st.floats(-1.0, 1.0), max_size=4),
    st.lists(st.integers(-3, 30), max_size=4),
    st.lists(st.lists(st.floats(-1.0, 1.0), min_size=3, max_size=3), max_size=3),
    st.dictionaries(st.sampled_from(["pos", "size", "x", "n"]), st.floats(-1, 1), max_size=2),
    st.just("-"),  # delete the key
)


@st.composite
def mutated_cases(draw):
    case_id = draw(st.sampled_from(sorted(SHIPPED_RAW)))
    raw = copy.deepcopy(SHIPPED_RAW[case_id])
    for _ in range(draw(st.integers(1, 3))):
        paths = leaf_paths(raw)
        path = draw(st.sampled_from(paths)) if paths else ("id",)
        if draw(st.booleans()):  # sometimes a new, unknown key under an existing table
            path = (*path[:-1], draw(st.sampled_from(["extra", "speed", "n", "k_max"])))
        value = draw(JUNK)
        node = raw
        for key in path[:-1]:
            node = node[key] if isinstance(node, dict | list) else {}
        if not isinstance(node, dict | list):
            continue
        last = path[-1]
        if isinstance(node, list):
            if not isinstance(last, int) or last >= len(node):
                continue
            if value == "-":
                del node[last]
            else:
                node[last] = value
        elif value == "-":
            node.pop(last, None)
        else:
            node[last] = value
    return raw


def assert_loads_or_one_line(raw) -> CaseSpec | None:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", CaseWarning)
        try:
            spec = parse_case(raw, "fuzz.toml")
        except CaseFileError as exc:
            assert "\n" not in str(exc) and str(exc).startswith("case file fuzz.toml")
            return None
    for name in ("object_half_size", "object_mass", "tracking_tolerance_m"):
        assert math.isfinite(getattr(spec, name)) and getattr(spec, name) > 0
    assert spec.search.k_min <= spec.search.k_max and spec.demos.n >= 2
    return spec


@settings(max_examples=300, deadline=None)
@given(mutated_cases())
def test_generated_case_tables_load_or_are_refused_in_one_line(raw):
    assert_loads_or_one_line(raw)


@st.composite
def mutated_texts(draw):
    text = SHIPPED_TEXT[draw(st.sampled_from(sorted(SHIPPED_TEXT)))]
    lines = text.splitlines()
    for _ in range(draw(st.integers(1, 3))):
        i = draw(st.integers(0, len(lines) - 1))
        action = draw(st.sampled_from(["delete", "duplicate", "value", "garble"]))
        if action == "delete":
            del lines[i]
        elif action == "duplicate":
            lines.insert(i, lines[i])
        elif action == "value" and "=" in lines[i]:
            key = lines[i].split("=")[0]
            junk = draw(st.sampled_from(["-1", "nan", "inf", '"x"', "[]", "[1, 2]", "true", "0"]))
            lines[i] = f"{key}= {junk}"
        else:
            cut = draw(st.integers(0, len(lines[i])))
            lines[i] = lines[i][:cut] + draw(st.sampled_from(["", "[", '"', "=", "#", "\\"]))
        if not lines:
            lines = ["id = 1"]
    return "\n".join(lines) + "\n"


@settings(
    max_examples=300, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture]
)
@given(mutated_texts())
def test_generated_case_files_validate_or_exit_2_with_one_line(tmp_path, text):
    path = tmp_path / "fuzz.toml"
    path.write_text(text)
    err = io.StringIO()
    with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
        code = main(["validate", str(path)])
    lines = [x for x in err.getvalue().splitlines() if not x.startswith("lfd-sim: warning:")]
    assert "Traceback" not in err.getvalue()
    assert (code, len(lines)) in ((0, 0), (2, 1)), err.getvalue()


class Accepted(BaseException):
    """Raised by the stand-ins below: the arguments passed validation and work would start.

    The fuzz checks the boundary only; the work behind it (sweeps, studies, figures) has
    its own tests and takes seconds to minutes per call, far too long for 300 vectors.
    """


def accepted(*args, **kwargs):
    raise Accepted


# The commands import their work lazily. A module first imported while a stand-in is in
# place binds the stand-in for good (monkeypatch restores attributes, not the names other
# modules took meanwhile), and a later test then calls it: load every module that binds
# one of the names below at import time before any stand-in is set.
for _module in (
    "lfd_sim.bench.runner",
    "lfd_sim.studies.figure_data",
    "lfd_sim.studies.pipeline",
    "lfd_sim.viz.recorder",
    "lfd_sim.viz.video",
    "lfd_sim.viz.figures",
):
    importlib.import_module(_module)


WORK = [
    "lfd_sim.bench.run_sweep",
    "lfd_sim.bench.run_cell",
    "lfd_sim.bench.runner.trace_cell",
    "lfd_sim.studies.run_study",
    "lfd_sim.studies.sf.sf_study",
    "lfd_sim.studies.pipeline.reproduce",
    "lfd_sim.studies.figure_data.write_figure_data",
    "lfd_sim.viz.figures.write_report",
    "lfd_sim.report.reproduction.write_paper_report",
    "lfd_sim.sim.generate_demonstrations",
    "lfd_sim.viz.RecordingCell",
    # Filming starts by choosing the GL platform (a subprocess probe): work, here.
    "lfd_sim.render.gl.select_gl_platform",
    "lfd_sim.viz.video.write_gallery",
]
OPTIONS = {
    "cases": [],
    "validate": ["CASE"],
    "demos": ["--case", "--seed", "--n", "--out"],
    "run": ["--case", "--seed", "--method", "--json", "--rrd", "--video", "--video-size"],
    "record": ["--case", "--seed", "--method", "--out", "--spawn", "--video", "--no-video"],
    "video": ["--case", "--seed", "--methods", "--out", "--tail", "--video-size", "--follow-tcp"],
    "media": ["--out"],
    "bench": [
        "--suite",
        "--case",
        "--seeds",
        "--methods",
        "--out",
        "--workers",
        "--resume",
        "--rrd",
        "--video",
        "--video-seeds",
    ],
    "optimisers": ["--case", "--runs", "--out", "--workers"],
    "reproduce": ["--out", "--figures", "--report", "--seeds", "--runs", "--sf-seeds", "--workers"],
    "paper-report": ["--results", "--figures", "--out"],
    "check": ["--results", "--baseline"],
    "baseline": ["--results", "--out", "--suite"],
    "report": ["--results", "--out"],
    "view": ["--case"],
}
VALUES = [
    "-1",
    "0",
    "1",
    "2",
    "7",
    "1001",
    "1e3",
    "abc",
    "",
    ",",
    " ",
    "bic",
    "bic,dmp",
    "ibe:sa",
    "dmp:sa",
    "ibe:nope",
    "case1_conveyor",
    "case2_obstacles",
    "nope",
    "x.toml",
    "out.rrd",
    "out.txt",
    "x.mp4",
    "out.gif",
    "640x480",
    "641x480",
    "0,1",
    "results",
    "DIR",
    "FILE",
    "/nonexistent/dir/x",
    "quick",
    "full",
    "--",
]
FLAGS = {"--json", "--spawn", "--resume", "--no-cache", "--no-video", "--follow-tcp"}


@st.composite
def argument_vectors(draw):
    command = draw(st.sampled_from(sorted(OPTIONS)))
    argv = [command]
    for _ in range(draw(st.integers(0, 6))):
        options = OPTIONS[command] or ["--out"]
        option = draw(st.sampled_from([*options, "--bogus"]))
        if option == "CASE":
            argv.append(draw(st.sampled_from(["case1_conveyor", "nope", "x.toml", "FILE"])))
        elif option in FLAGS:
            argv.append(option)
        else:
            argv += [option, draw(st.sampled_from(VALUES))]
    return argv


@settings(
    max_examples=300, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture]
)
@given(argument_vectors())
def test_generated_argument_vectors_pass_or_exit_2_with_one_line(tmp_path, argv):
    (tmp_path / "DIR").mkdir(exist_ok=True)
    (tmp_path / "FILE").write_text("not a case\n")
    argv = [str(tmp_path / a) if a in ("DIR", "FILE") else a for a in argv]
    err = io.StringIO()
    with pytest.MonkeyPatch.context() as mp:
        mp.chdir(tmp_path)
        mp.delenv("DISPLAY", raising=False)
        mp.delenv("WAYLAND_DISPLAY", raising=False)
        for target in WORK:
            mp.setattr(target, accepted)
        try:
            with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
                code = main(argv)
        except Accepted:
            return
        except SystemExit as exc:  # argparse: --help, --version or a usage error
            code = int(exc.code or 0)
    text = err.getvalue()
    lines = [x for x in text.splitlines() if not x.startswith("lfd-sim: warning:")]
    assert "Traceback" not in text and "internal error" not in text, (argv, text)
    assert (code, len(lines)) in ((0, 0), (2, 1)), (argv, text)


# -- interrupted and resumed == uninterrupted -------------------------------------------

TINY = copy.deepcopy(SHIPPED_RAW["case1_conveyor"])
TINY["id"] = "tiny_conveyor"
TINY["demos"].update(n=2, n_points=40)
TINY["demos"].setdefault("motion", {})["duration_s"] = 3.0
TINY["search"] = {"mu_noise": [0.0], "sigma_noise": [0.0, 1.0], "k_min": 2, "k_max": 4}
TINY_SPEC = SweepSpec((parse_case(TINY, "tiny"),), (0, 1, 2), (METHODS["bic"], METHODS["dmp"]))


@pytest.fixture(scope="module")
def uninterrupted(tmp_path_factory):
    out = tmp_path_factory.mktemp("whole")
    run_sweep(TINY_SPEC, out, workers=1)
    results, _ = load_results(out / "episodes.jsonl")
    return {r.key: r.comparable() for r in results}


class InterruptAfter:
    """A progress bar that raises KeyboardInterrupt (as SIGINT would) after n cells."""

    def __init__(self, n: int) -> None:
        self.n = n

    def __call__(self, total: int) -> InterruptAfter:
        return self

    def update(self, k: int) -> None:
        self.n -= k
        if self.n <= 0:
            raise KeyboardInterrupt

    def close(self) -> None:
        pass


@settings(
    max_examples=5, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture]
)
@given(st.integers(1, len(TINY_SPEC.cells()) - 1))
def test_a_sweep_interrupted_at_any_cell_resumes_to_the_uninterrupted_results(
    uninterrupted, tmp_path_factory, stop_after
):
    out = Path(tmp_path_factory.mktemp("cut"))
    with pytest.raises(SweepInterrupted) as info:
        run_sweep(TINY_SPEC, out, workers=1, progress=InterruptAfter(stop_after))
    assert info.value.finished == stop_after
    report = run_sweep(TINY_SPEC, out, workers=1, resume=True)
    assert report.skipped == stop_after
    results, problems = load_results(out / "episodes.jsonl")
    assert not problems
    assert {r.key: r.comparable() for r in results} == uninterrupted
