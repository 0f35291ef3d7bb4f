"""The reproduction pipeline: every stage on one small case, then a resume that redoes nothing."""

from __future__ import annotations

import json

from lfd_sim.bench import METHODS
from lfd_sim.bench.cache import Cache
from lfd_sim.sim import load_case
from lfd_sim.studies.pipeline import ReproductionPlan, reproduce


def test_a_small_reproduction_runs_every_stage_and_resumes(tmp_path):
    out = tmp_path / "repro"
    plan = ReproductionPlan(
        out=out,
        cases=(load_case("case4_moving_conveyor"),),
        seeds=1,
        runs=2,
        sf_seeds=1,
        unit_seeds=1,
        timing_seeds=1,
        dataset_repetitions=1,
        dataset_shapes=("Line",),
        workers=2,
        cache=Cache.at(out / ".cache"),
        command="test",
    )
    extra_calls = []
    announced = []
    run = reproduce(
        plan, extra=[("extra", lambda: extra_calls.append(1))], announce=announced.append
    )
    assert announced == [
        "sweep",
        "min-jerk",
        "optimisers",
        "sf",
        "units",
        "lasa",
        "figure-data",
        "extra",
    ]
    assert extra_calls == [1]
    files = (
        "episodes.jsonl",
        "optimisers.json",
        "sf.json",
        "units.json",
        "run.json",
        "datasets/lasa/evaluation.json",
    )
    for name in (*files, "figure_data/case4_moving_conveyor.npz"):
        assert (out / name).exists(), name
    cells = (out / "episodes.jsonl").read_text().splitlines()
    assert len(cells) == len(METHODS)  # one (case, seed), every method
    assert json.loads((out / "run.json").read_text()) == run

    # Resumed: the sweeps find every cell done and the studies are on file at this size.
    kept = (
        "episodes.jsonl",
        "optimisers.json",
        "sf.json",
        "figure_data/case4_moving_conveyor.npz",
        "datasets/lasa/rows.jsonl",
    )
    before = {p: (out / p).read_bytes() for p in kept}
    announced.clear()
    run = reproduce(plan, announce=announced.append)
    assert announced == ["sweep", "min-jerk", "lasa", "figure-data"]
    assert {p: (out / p).read_bytes() for p in before} == before
    assert run["stages"]["sweep"]["invocations"] == 2
    assert run["stages"]["optimisers"]["invocations"] == 1

    # A study made by an older version of an optimiser is redone, not reported as today's.
    study = json.loads((out / "optimisers.json").read_text())
    study["cases"]["case4_moving_conveyor"]["sa-rl-polish"]["version"] = 1
    (out / "optimisers.json").write_text(json.dumps(study))
    announced.clear()
    reproduce(plan, announce=announced.append)
    assert announced == ["sweep", "min-jerk", "optimisers", "lasa", "figure-data"]
    again = json.loads((out / "optimisers.json").read_text())
    assert again["cases"]["case4_moving_conveyor"]["sa-rl-polish"]["version"] == 2
