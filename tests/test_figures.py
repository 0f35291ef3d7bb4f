"""lfd-sim report: every figure written, non-trivial images, clear errors."""

from __future__ import annotations

import json
import subprocess
import sys

import matplotlib.image as mpimg
import numpy as np
import pytest

from lfd_sim.bench import METHODS, SweepSpec, run_sweep
from lfd_sim.errors import InvalidInputError
from lfd_sim.sim import load_case
from lfd_sim.viz.figures import write_report


@pytest.fixture(scope="module")
def results(tmp_path_factory):
    out = tmp_path_factory.mktemp("results")
    spec = SweepSpec((load_case("case1_conveyor"),), (0, 1), (METHODS["bic"], METHODS["ibe"]))
    run_sweep(spec, out, workers=2)
    (out / "optimisers.json").write_text(
        json.dumps(
            {
                "cases": {
                    "case1_conveyor": {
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
    figures = write_report(results, tmp_path / "report", n_jobs=2)
    names = sorted(p.name for p in figures)
    assert names == sorted(
        [
            "success_rates.png",
            "optimisers.png",
            "case1_conveyor_paths.png",
            "case1_conveyor_curvature.png",
            "case1_conveyor_k_bic_sigma.png",
            "case1_conveyor_k_sf.png",
        ]
    )
    for path in figures:
        assert path.stat().st_size > 10_000, path
        image = mpimg.imread(path)
        assert image.shape[0] > 200 and image.shape[1] > 300
        assert np.std(image[..., :3]) > 0.05, f"{path.name} looks blank"
    report = (tmp_path / "report" / "report.md").read_text()
    for path in figures:
        assert f"]({path.name})" in report
    assert "case1_conveyor" in report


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
