"""lfd-sim report: every figure from result files alone, for a user's case; clear errors."""

from __future__ import annotations

import itertools
import json
import subprocess
import sys

import matplotlib.image as mpimg
import numpy as np
import pytest
from conftest import narrow_case_file

from lfd_sim.bench import METHODS, SweepSpec, run_sweep
from lfd_sim.errors import InvalidInputError, ResultsFileError
from lfd_sim.report.captions import caption
from lfd_sim.report.figure_data import (
    figure_data_is_current,
    figure_data_path,
    load_figure_data,
    save_figure_data,
)
from lfd_sim.sim import load_case
from lfd_sim.studies.figure_data import write_figure_data
from lfd_sim.viz.figures import (
    FAILURE_MARKER,
    METHOD_STYLES,
    _zero_markers,
    curvature_along_length,
    write_report,
)

USER_CASE = "my_conveyor"


@pytest.fixture(scope="module")
def results(tmp_path_factory):
    # A user's case (not shipped): the report must not need a case file to draw it.
    # K up to 21: the figures' shapes follow the case's range, and 20 Ks keep the
    # exhaustive tables a third of the default 59's.
    case_file = narrow_case_file(tmp_path_factory.mktemp("cases"), new_id=USER_CASE)
    case = load_case(case_file)
    out = tmp_path_factory.mktemp("results")
    spec = SweepSpec((case,), (0, 1), (METHODS["bic"], METHODS["ibe"]))
    run_sweep(spec, out, workers=2)
    write_figure_data([case], out, n_jobs=2)
    case_file.unlink()
    (out / "optimisers.json").write_text(
        json.dumps(
            {
                "cases": {
                    USER_CASE: {
                        name: {
                            "runs": 10,
                            "hits": h,
                            "success_rate": h / 10,
                            "mean_evaluations": 70.0,
                            "table_size": 500,
                        }
                        for name, h in (("sa", 6), ("sa-rl", 9))
                    }
                }
            }
        )
    )
    return out


def test_report_writes_every_figure_as_a_real_image(results, tmp_path):
    figures = write_report(results, tmp_path / "report")
    names = sorted(p.name for p in figures)
    assert names == sorted(
        [
            "success_rates.png",
            "optimisers.png",
            f"{USER_CASE}_paths.png",
            f"{USER_CASE}_curvature.png",
            f"{USER_CASE}_k_bic_sigma.png",
            f"{USER_CASE}_k_sf.png",
        ]
    )
    for path in figures:
        assert path.stat().st_size > 10_000, path
        image = mpimg.imread(path)
        assert image.shape[0] > 200 and image.shape[1] > 300
        assert np.std(image[..., :3]) > 0.05, f"{path.name} looks blank"
    report = (tmp_path / "report" / "report.md").read_text().splitlines()
    for path in figures:
        at = report.index(f"![{path.stem}]({path.name})")
        # One sentence under each figure, naming the case where the figure is a case's.
        assert report[at + 2] == caption(path.stem) and report[at + 2].endswith(".")
        if path.stem.startswith(USER_CASE):
            assert USER_CASE in report[at + 2]


def test_the_report_path_imports_no_simulator_and_fits_nothing(results, tmp_path):
    code = (
        "import sys; from pathlib import Path; from lfd_sim.viz.figures import write_report; "
        f"write_report(Path({str(results)!r}), Path({str(tmp_path / 'r')!r})); "
        "bad = [m for m in ('mujoco', 'mink', 'dm_control', 'rerun', 'sklearn', "
        "'lfd_sim.sim.episode', 'lfd_sim.bench.runner', 'lfd_sim.learning.mixture.gmm', "
        "'lfd_sim.baselines.dmp', 'lfd_sim.studies') if m in sys.modules]; assert not bad, bad"
    )
    subprocess.run([sys.executable, "-c", code], check=True, timeout=120)


def test_figure_data_round_trips_and_a_corrupt_file_is_a_clear_error(results, tmp_path):
    data = load_figure_data(figure_data_path(results, USER_CASE))
    assert data.case_id == USER_CASE and data.demos_m.shape[2] == 3
    assert set(data.paths_m) >= {"bic", "ibe", "dmp"}
    assert data.bic.shape == (
        len(data.mu_noise_mm),
        len(data.sigma_noise_mm),
        len(data.n_components),
    )
    again = load_figure_data(save_figure_data(data, tmp_path))
    for name in ("demos_m", "bic", "sf_k", "sf_eudis_mm", "start_m", "goal_m"):
        np.testing.assert_array_equal(getattr(again, name), getattr(data, name))
    assert (again.labels, again.outcomes, again.timing) == (data.labels, data.outcomes, "topp")
    for name in data.outcomes:
        np.testing.assert_array_equal(again.carries_m[name], data.carries_m[name])
        np.testing.assert_array_equal(again.object_end_m[name], data.object_end_m[name])
    assert [o[:3] for o in again.outlines] == [o[:3] for o in data.outlines]
    broken = figure_data_path(tmp_path, USER_CASE)
    broken.write_bytes(b"not an npz")
    with pytest.raises(ResultsFileError, match="bench --resume"):
        load_figure_data(broken)


def test_curvature_along_length_of_a_circle_is_its_inverse_radius_ends_included():
    # Crowded time samples at the ends (as a GMR path slows down) do not matter: the
    # curve is resampled evenly in length first.
    u = np.linspace(0.0, 1.0, 400) ** 3
    radius = 0.25
    theta = np.pi * u
    path = np.stack([radius * np.cos(theta), radius * np.sin(theta), 0.3 + 0.1 * u], axis=1)
    s, kappa = curvature_along_length(path, "xy")
    assert s[0] == 0.0 and s[-1] == pytest.approx(np.pi * radius, rel=1e-4)
    np.testing.assert_allclose(kappa, 1.0 / radius, rtol=1e-3)


def test_a_case_without_figure_data_gets_a_line_not_an_error(results, tmp_path):
    copy = tmp_path / "results"
    copy.mkdir()
    (copy / "episodes.jsonl").write_bytes((results / "episodes.jsonl").read_bytes())
    figures = write_report(copy, tmp_path / "report")
    assert [p.name for p in figures] == ["success_rates.png"]
    assert "bench --resume" in (tmp_path / "report" / "report.md").read_text()


def test_report_without_episodes_is_a_clear_error(tmp_path):
    with pytest.raises(InvalidInputError, match="no results"):
        write_report(tmp_path, tmp_path / "out")
    (tmp_path / "episodes.jsonl").write_text("")
    with pytest.raises(InvalidInputError, match="no readable episode"):
        write_report(tmp_path, tmp_path / "out")


def test_report_cli_refuses_an_unwritable_output(results, tmp_path):
    blocker = tmp_path / "a_file"
    blocker.write_text("")
    out = subprocess.run(
        [
            sys.executable,
            "-m",
            "lfd_sim.cli",
            "report",
            "--results",
            str(results),
            "--out",
            str(blocker / "sub"),
        ],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert out.returncode == 2 and "cannot create" in out.stderr
    assert "Traceback" not in out.stderr


def test_figure_data_tells_what_the_sweep_found_for_seed_0(results):
    # The figure's legend states each method's outcome: it must be the sweep's own.
    data = load_figure_data(figure_data_path(results, USER_CASE))
    assert list(data.outcomes) == list(METHODS)  # every shipped method, in order
    swept = [json.loads(line) for line in (results / "episodes.jsonl").read_text().splitlines()]
    for row in (r for r in swept if r["seed"] == 0):
        want = "success" if row["success"] else row["reason"]
        assert data.outcomes[row["method"]] == want
        k = row["learning"]["n_components"]
        assert data.labels[row["method"]] == f"{row['method']} (K={k})"
    box = load_case("case1_conveyor").box  # the user's case is case 1 under another id
    for name, outcome in data.outcomes.items():
        # A path the IK cannot reach is refused before the carry: nothing was carried.
        if outcome == "unreachable":
            assert len(data.carries_m[name]) == 0, name
            continue
        assert len(data.carries_m[name]) > 50, name
        end = data.object_end_m[name]
        inside = bool(
            np.all(np.abs(end[:2] - box.pos[:2]) <= box.inner_half)
            and box.pos[2] <= end[2] <= box.pos[2] + box.height
        )
        if outcome in ("success", "missed_box"):
            assert inside == (outcome == "success"), name
    # The carry starts where the object was grasped: above its start.
    first = data.carries_m["bic"][0]
    assert np.linalg.norm(first[:2] - data.start_m[:2]) < 0.02
    parts = {part for part, *_ in data.outlines}
    assert parts == {"box", "belt"}  # case 1 has no obstacles
    assert data.goal_m[2] == pytest.approx(box.pos[2] + box.height)


def test_figure_data_is_recomputed_for_other_methods_or_timing(results):
    path = figure_data_path(results, USER_CASE)
    data = load_figure_data(path)
    case = type("Case", (), {"content_hash": data.case_hash})()
    labels = list(data.outcomes)
    assert figure_data_is_current(path, case, labels, "topp")
    assert not figure_data_is_current(path, case, labels[:2], "topp")
    assert not figure_data_is_current(path, case, labels, "min-jerk")


def test_a_zero_bar_is_drawn_as_a_marker_on_the_axis():
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots()
    _zero_markers(ax, [0.0, 1.0, 2.0], [0.5, 0.0, 0.0], "red", "o")
    (line,) = ax.lines
    assert list(line.get_xdata()) == [1.0, 2.0] and list(line.get_ydata()) == [0.0, 0.0]
    assert line.get_marker() == "o" and not line.get_clip_on()
    _zero_markers(ax, [0.0], [0.25], "red", "o")
    assert len(ax.lines) == 1  # nothing for a bar that shows
    plt.close(fig)


def test_method_styles_differ_in_colour_dashes_and_marker_and_in_lightness():
    from matplotlib.colors import to_rgb

    styles = list(METHOD_STYLES.values())
    for attribute in ("colour", "marker"):
        assert len({getattr(s, attribute) for s in styles}) == len(styles)
    # No method wears the marker of a failed carry's end.
    assert FAILURE_MARKER not in {s.marker for s in styles}
    assert len({str(s.dashes) for s in styles}) == len(styles) - 1  # two solid: bic, ibe-z

    def lightness(colour: str) -> float:  # CIELAB L* from sRGB
        r, g, b = (
            c / 12.92 if c <= 0.04045 else ((c + 0.055) / 1.055) ** 2.4 for c in to_rgb(colour)
        )
        y = 0.2126 * r + 0.7152 * g + 0.0722 * b
        return 116 * (y ** (1 / 3) if y > 0.008856 else 7.787 * y + 16 / 116) - 16

    values = sorted(lightness(s.colour) for s in styles)
    assert min(b - a for a, b in itertools.pairwise(values)) > 5.0


def test_the_success_figure_pools_a_suite_of_many_layouts_into_one_panel(tmp_path):
    from lfd_sim.viz.figures import MAX_SUCCESS_PANELS, _success_panels, success_figure

    cell = {"successes": 1, "episodes": 2, "rate": 0.5, "ci95": [0.1, 0.9]}
    many = {"cases": {f"layout-{i}": {"a": dict(cell), "b": dict(cell)} for i in range(9)}}
    assert len(many["cases"]) > MAX_SUCCESS_PANELS
    (panel,) = _success_panels(many).values()
    assert panel["a"]["rate"] == 0.5 and panel["a"]["ci95"][0] > 0.25  # 9/18, not 1/2
    few = {"cases": dict(list(many["cases"].items())[:3])}
    assert list(_success_panels(few)) == ["layout-0", "layout-1", "layout-2"]
    assert success_figure(many, tmp_path / "s.png").stat().st_size > 1000
