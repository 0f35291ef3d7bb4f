"""The reproduction report: its tables come from the result files, its verdicts follow
their stated rules, and the committed REPORT.md is exactly what its results give."""

from __future__ import annotations

import json
import re
from pathlib import Path

import numpy as np
import pytest

from lfd_sim.errors import InvalidInputError
from lfd_sim.learning import (
    IndexEvaluator,
    SearchSpace,
    criterion_value,
    scaling_factor,
)
from lfd_sim.learning.data.synthetic import synthetic_demonstrations
from lfd_sim.report.data import Results
from lfd_sim.report.reproduction import figure_links, render_report
from lfd_sim.report.tables import (
    curvature_table,
    k_table,
    sf_table,
    success_table,
    variance_table,
)
from lfd_sim.results.episodes import EpisodeResult, append_result
from lfd_sim.studies.sf import sf_choices

ROOT = Path(__file__).resolve().parents[1]
REPORT = ROOT / "benchmarks" / "REPORT.md"
RESULTS = ROOT / "benchmarks" / "reproduction"
FIGURES = ROOT / "benchmarks" / "report"

# (case, method) -> list of (success, reason, K, variance per axis) per seed.
CELLS = {
    ("case1_conveyor", "bic"): [(True, None, 15, 6.0)] * 3 + [(False, "collision", 16, 7.0)],
    ("case1_conveyor", "eudis"): [(True, None, 9, 5.0)] * 4,
    ("case1_conveyor", "ibe"): [(True, None, 4, 4.0)] * 2 + [(False, "missed_box", 5, 8.0)] * 2,
    ("case2_obstacles", "bic"): [(True, None, 12, 3.0)] * 4,
    ("case2_obstacles", "eudis"): [(True, None, 14, 3.0)] * 4,
    ("case2_obstacles", "ibe"): [(False, "missed_box", 2, 9.0)] * 4,
}


def _write_results(directory: Path) -> None:
    directory.mkdir()
    for (case, method), rows in CELLS.items():
        for seed, (ok, reason, k, var) in enumerate(rows):
            learning = {"n_components": k, "bic": 3e4, "eudis_mm": 5e4, "sf": 0.5}
            learning |= {f"variance_{a}_mm2": var for a in "xyz"}
            # Curvature grows with K here, as the paper says it does.
            learning |= {f"reproduced_curvature_{p}_mean_per_m": float(k) for p in ("xy", "xz")}
            metrics = {f"path_curvature_{p}_mean_per_m": float(k) for p in ("xy", "xz")}
            append_result(
                directory / "episodes.jsonl",
                EpisodeResult(
                    case, seed, method, ok, reason, "", learning, metrics, {"total_s": 1.0}
                ),
            )
    study = {
        "cases": {
            "case1_conveyor": {
                "sa-rl": {
                    "runs": 100,
                    "hits": 93,
                    "success_rate": 0.93,
                    "mean_evaluations": 70.0,
                    "table_size": 500,
                    "budget": 75,
                },
                "sa": {
                    "runs": 100,
                    "hits": 65,
                    "success_rate": 0.65,
                    "mean_evaluations": 60.0,
                    "table_size": 500,
                    "budget": 75,
                },
            }
        }
    }
    (directory / "optimisers.json").write_text(json.dumps(study))
    # Two seeds; multiples 0.5, 1, 2: seed 0 keeps its choice, seed 1 changes at 2.
    pick = [
        {"index": [0, 0, 1], "k": 3, "eudis_mm": 1.0},
        {"index": [0, 0, 0], "k": 2, "eudis_mm": 2.0},
    ]
    sf = {
        "multiples": [0.5, 1.0, 2.0],
        "cases": {
            "case1_conveyor": {
                "0": {
                    "sf0": 0.3,
                    "ibe": [pick[0]] * 3,
                    "bic": pick[0],
                    "eudis": pick[0],
                    "lnk-bic": pick[1],
                },
                "1": {
                    "sf0": 0.3,
                    "ibe": [pick[0], pick[0], pick[1]],
                    "bic": pick[0],
                    "eudis": pick[0],
                    "lnk-bic": pick[1],
                },
            }
        },
    }
    (directory / "sf.json").write_text(json.dumps(sf))


@pytest.fixture
def small(tmp_path) -> Results:
    _write_results(tmp_path / "res")
    return Results(tmp_path / "res")


def _rows(lines: list[str]) -> list[list[str]]:
    return [[c.strip() for c in line.strip("|").split("|")] for line in lines[2:] if line]


def test_success_table_counts_and_wilson_intervals(small):
    rows = {r[0]: r[1:] for r in _rows(success_table(small))}
    assert small.methods == ["bic", "eudis", "ibe"]
    # Wilson 95 % for 3/4: [0.301, 0.954]; 4/4: [0.510, 1.000]; 2/4: [0.150, 0.850].
    assert rows["case1_conveyor"] == [
        "3/4 = 0.75 [0.30, 0.95]",
        "4/4 = 1.00 [0.51, 1.00]",
        "2/4 = 0.50 [0.15, 0.85]",
    ]
    assert rows["case2_obstacles"][2] == "0/4 = 0.00 [0.00, 0.49]"


def test_verdicts_follow_their_rules(small):
    _, k_verdicts = k_table(small)
    # case 1: medians BIC 15 > Eudis 9 > IBE 4.5 -> reproduced; case 2: IBE 2 smallest but
    # BIC 12 < Eudis 14 -> partly.
    assert k_verdicts == {"case1_conveyor": "reproduced", "case2_obstacles": "partly"}
    _, curvature_verdicts, paired = curvature_table(small)
    # IBE's curvature is the lowest on every seed, but 4 seeds cannot make an exact sign
    # test reach 5 % (4/4 lower: p = 0.125): the paired rule does not reproduce the claim.
    assert curvature_verdicts == {
        "case1_conveyor": "not reproduced",
        "case2_obstacles": "not reproduced",
    }
    assert "4/4 lower, p = 0.12" in paired["case1_conveyor"][0]
    lines, var_verdicts = variance_table(small)
    # IBE's median variance: case 1 6.0 = BIC's 6.0 (not below), case 2 9 > 3.
    assert var_verdicts == {"case1_conveyor": "not reproduced", "case2_obstacles": "not reproduced"}
    assert "6.19 / 5.3 / 6.62" in "\n".join(lines)
    sf_lines, sf_verdicts = sf_table(small)
    # 3 of the 4 (seed, multiple != 1) pairs keep the sf x 1 choice: 0.75, in [0.5, 0.8).
    assert sf_verdicts == {"case1_conveyor": "partly"}
    assert _rows(sf_lines)[0][-1] == "0.75"


def test_report_links_only_existing_figures(small, tmp_path):
    figures = tmp_path / "fig"
    figures.mkdir()
    (figures / "success_rates.png").write_bytes(b"png")
    text = render_report(small, figure_links(figures, tmp_path / "REPORT.md"))
    links = re.findall(r"!\[[^\]]*\]\(([^)]+)\)", text)
    assert links == ["fig/success_rates.png"]
    assert "3/4 = 0.75 [0.30, 0.95]" in text and "| case1_conveyor | sa-rl" not in text


def test_missing_result_files_are_named(tmp_path):
    _write_results(tmp_path / "res")
    (tmp_path / "res" / "sf.json").unlink()
    with pytest.raises(InvalidInputError, match=r"sf\.json is missing"):
        Results(tmp_path / "res")


def test_sf_choices_match_a_brute_force_minimum():
    demos, _ = synthetic_demonstrations(
        np.array([[0.4, 0, 0.1], [0.5, 0.1, 0.3], [0.6, 0.3, 0.2]]), 3, rng=2
    )
    space = SearchSpace(mu_noise=[0.0, 0.5], sigma_noise=[0.0, 2.0], n_components=[2, 3, 4, 6])
    evaluator = IndexEvaluator(demos, space, seed=5)
    table = evaluator.evaluate_all()
    out = sf_choices(evaluator, table, (0.1, 1.0, 10.0))
    sf0 = scaling_factor([e.bic for e in table], [e.eudis for e in table])
    assert out["sf0"] == pytest.approx(sf0)
    for mult, chosen in zip((0.1, 1.0, 10.0), out["ibe"], strict=True):
        values = [criterion_value("ibe", e.n_components, e.bic, e.eudis, sf0 * mult) for e in table]
        best = table[int(np.argmin(values))]
        assert chosen["k"] == best.n_components and tuple(chosen["index"]) == best.index
    assert out["bic"]["k"] == min(table, key=lambda e: e.bic).n_components


def test_committed_report_is_what_its_results_give():
    results = Results(RESULTS)
    regenerated = render_report(
        results, figure_links(FIGURES, REPORT), source="benchmarks/reproduction"
    )
    assert regenerated == REPORT.read_text(encoding="utf-8")
    # At the size the issue asks for: 50 seeds a method, the costly ones their first seeds.
    from lfd_sim.bench import METHODS

    per_case = sum(min(50, METHODS[m].max_seeds or 50) for m in results.methods)
    assert {len([r for r in results.episodes if r.case == c]) for c in results.cases} == {per_case}
    assert per_case == 21 * 50 - 3 * 40
    assert (
        min(
            r["runs"]
            for rows in results.optimisers["cases"].values()
            for n, r in rows.items()
            if n != "exhaustive"
        )
        >= 100
    )


def test_every_figure_the_report_links_exists():
    links = re.findall(r"!\[[^\]]*\]\(([^)]+)\)", REPORT.read_text(encoding="utf-8"))
    assert len(links) >= 10
    for link in links:
        figure = (REPORT.parent / link).resolve()
        assert figure.is_file() and figure.stat().st_size > 10_000, link


def test_paper_report_command(tmp_path):
    import subprocess
    import sys

    _write_results(tmp_path / "res")
    out = tmp_path / "REPORT.md"
    args = ["--results", str(tmp_path / "res"), "--figures", str(tmp_path), "--out", str(out)]
    done = subprocess.run(
        [sys.executable, "-m", "lfd_sim.cli", "paper-report", *args], capture_output=True, text=True
    )
    assert done.returncode == 0, done.stderr
    assert out.read_text() == render_report(
        Results(tmp_path / "res"), {}, source=str(tmp_path / "res")
    )
    (tmp_path / "res" / "optimisers.json").unlink()
    done = subprocess.run(
        [sys.executable, "-m", "lfd_sim.cli", "paper-report", *args], capture_output=True, text=True
    )
    assert done.returncode == 2 and "optimisers.json is missing" in done.stderr


def test_every_claim_names_the_function_that_applies_its_rule():
    import importlib

    from lfd_sim.report.claims.paper import CLAIMS, rules_text

    assert len({c.number for c in CLAIMS}) == len(CLAIMS)
    for c in CLAIMS:
        module, name = c.computed_by.rsplit(".", 1)
        assert callable(getattr(importlib.import_module(f"lfd_sim.report.{module}"), name))
        # Each rule says when the claim is reproduced, or why its verdict waits.
        assert "reproduced" in c.rule or c.rule.startswith("pending:")
    # The report states each rule once, from the claims' data.
    assert rules_text() in REPORT.read_text()
