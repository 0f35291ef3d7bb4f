"""The reproduction pipeline: every stage on one small case, then a resume that redoes nothing."""

from __future__ import annotations

import json

from conftest import narrow_k

from lfd_sim.bench import METHODS
from lfd_sim.bench.cache import Cache
from lfd_sim.bench.methods import suite_methods
from lfd_sim.report.generalisation import generalisation_markdown
from lfd_sim.results.episodes import load_results
from lfd_sim.sim import load_case
from lfd_sim.studies.pipeline import ReproductionPlan, reproduce, stages
from lfd_sim.task.families import generated_layouts


def test_a_small_reproduction_runs_every_stage_and_resumes(tmp_path):
    out = tmp_path / "repro"
    plan = ReproductionPlan(
        out=out,
        cases=(narrow_k(load_case("case4_moving_conveyor")),),
        seeds=1,
        runs=2,
        sf_seeds=1,
        unit_seeds=1,
        timing_seeds=1,
        dataset_repetitions=1,
        dataset_shapes=("Line",),
        generalisation_seeds=1,
        generalisation_layouts=generated_layouts("open-carry")[:1],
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
        "generalisation",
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
        "generalisation/episodes.jsonl",
        "generalisation/families.json",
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
    assert announced == ["sweep", "min-jerk", "generalisation", "lasa", "figure-data"]
    assert {p: (out / p).read_bytes() for p in before} == before
    assert run["stages"]["sweep"]["invocations"] == 2
    assert run["stages"]["optimisers"]["invocations"] == 1

    # A study made by an older version of an optimiser is redone, not reported as today's.
    study = json.loads((out / "optimisers.json").read_text())
    study["cases"]["case4_moving_conveyor"]["sa-rl-polish"]["version"] = 1
    (out / "optimisers.json").write_text(json.dumps(study))
    announced.clear()
    reproduce(plan, announce=announced.append)
    assert announced == ["sweep", "min-jerk", "optimisers", "generalisation", "lasa", "figure-data"]
    again = json.loads((out / "optimisers.json").read_text())
    assert again["cases"]["case4_moving_conveyor"]["sa-rl-polish"]["version"] == 2


def test_the_generalisation_stage_records_its_families_and_the_report_reads_them(tmp_path):
    out = tmp_path / "repro"
    layout = generated_layouts("slalom")[0]
    plan = ReproductionPlan(
        out=out,
        cases=(),
        generalisation_seeds=1,
        generalisation_layouts=(layout,),
        workers=1,
    )
    # Only the generalisation stage: the sweep over no cases and the studies are empty.
    (_, work) = next(s for s in stages(plan) if s[0] == "generalisation")
    work()
    families = json.loads((out / "generalisation" / "families.json").read_text())
    assert list(families) == ["slalom"] and "fates" not in families["slalom"]
    assert families["slalom"]["kept"] == len(generated_layouts("slalom"))
    assert families["slalom"]["layouts"] == [layout.stem] and families["slalom"]["seeds"] == [0]
    results, _ = load_results(out / "generalisation" / "episodes.jsonl")
    assert {r.case for r in results} == {layout.stem} and len(results) == len(suite_methods())
    lines = generalisation_markdown(
        results, families, sorted(METHODS), {m: (1, 1) for m in METHODS}
    )
    text = "\n".join(lines)
    assert "| slalom |" in text and "shipped cases" in text
    # The full suite's own methods are named as not run, not tabled as empty cells.
    assert "(gmr-bic: not run in this suite)" in text and "| gmr-bic |" not in text
    straight = next(line for line in lines if line.startswith("| straight |"))
    k = sum(r.success for r in results if r.method == "straight")
    assert f"| {k}/1 = " in straight
