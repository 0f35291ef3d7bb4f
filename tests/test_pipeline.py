"""The reproduction pipeline: every stage on one small case, then a resume that redoes nothing."""

from __future__ import annotations

import json

import pytest
from conftest import narrow_k

from lfd_sim.bench import METHODS
from lfd_sim.bench.cache import Cache
from lfd_sim.bench.methods import FULL_SUITE_ONLY, suite_methods
from lfd_sim.report.generalisation import generalisation_markdown
from lfd_sim.report.stage_times import stage_times_line
from lfd_sim.results.episodes import load_results, read_sweep_time
from lfd_sim.sim import load_case
from lfd_sim.studies.pipeline import ReproductionPlan, reproduce, stages
from lfd_sim.studies.staleness import KEY_FIELD, study_key
from lfd_sim.task.families import generated_layouts

#: The small reproduction's tests share its one run: on one xdist worker (make unit runs
#: ``--dist loadgroup``), the fixture runs once for the module.
pytestmark = pytest.mark.xdist_group("small-reproduction")


@pytest.fixture(scope="module")
def small_reproduction(tmp_path_factory):
    """(plan, run.json, the stages announced, the extra stage's calls) of a reproduction
    of every stage on one case, K up to 21, one seed."""
    out = tmp_path_factory.mktemp("small") / "repro"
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
        # The anytime curves and the compute study have tests of their own.
        anytime_seeds=0,
        compute=False,
        workers=2,
        cache=Cache.at(out / ".cache"),
        command="test",
    )
    extra_calls: list[int] = []
    announced: list[str] = []
    run = reproduce(
        plan, extra=[("extra", lambda: extra_calls.append(1))], announce=announced.append
    )
    return plan, run, announced, extra_calls


def test_a_small_reproduction_runs_every_stage_and_resumes(small_reproduction):
    plan, run, announced, extra_calls = small_reproduction
    out = plan.out
    assert announced == [
        "sweep",
        "min-jerk",
        "realism",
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
        "realism.json",
        "run.json",
        "datasets/lasa/evaluation.json",
        "datasets/lasa/reach.json",
        "generalisation/episodes.jsonl",
        "generalisation/families.json",
    )
    for name in (*files, "figure_data/case4_moving_conveyor.npz"):
        assert (out / name).exists(), name
    cells = (out / "episodes.jsonl").read_text().splitlines()
    assert len(cells) == len(METHODS)  # one (case, seed), every method
    assert json.loads((out / "run.json").read_text()) == run
    assert not any(stage.get("resumed") for stage in run["stages"].values())
    # Each sweep directory records its own compute, whichever command ran it.
    ledger = read_sweep_time(out)
    assert ledger is not None and ledger["cells"] == len(METHODS) and ledger["calls"] == 1

    # Resumed: the sweeps find every cell done and the studies are on file at this size.
    kept = (
        "episodes.jsonl",
        "optimisers.json",
        "sf.json",
        "figure_data/case4_moving_conveyor.npz",
        "datasets/lasa/rows.jsonl",
        "datasets/lasa/reach.json",
    )
    before = {p: (out / p).read_bytes() for p in kept}
    announced = []
    run = reproduce(plan, announce=announced.append)
    assert announced == ["sweep", "min-jerk", "generalisation", "lasa", "figure-data"]
    assert {p: (out / p).read_bytes() for p in before} == before
    assert run["stages"]["sweep"]["invocations"] == 2
    assert run["stages"]["sweep"]["resumed"] and run["stages"]["lasa"]["resumed"]
    assert read_sweep_time(out) == ledger  # nothing left to run: no call recorded
    assert run["stages"]["optimisers"]["invocations"] == 1
    # What made the studies reusable: the key of this code, its cases and the size.
    sf = json.loads((out / "sf.json").read_text())
    assert sf[KEY_FIELD] == study_key(plan.cases, plan.sf_seeds)

    # A study made by an older version of an optimiser is redone, not reported as today's.
    study = json.loads((out / "optimisers.json").read_text())
    study["cases"]["case4_moving_conveyor"]["sa-rl-polish"]["version"] = 1
    (out / "optimisers.json").write_text(json.dumps(study))
    announced.clear()
    reproduce(plan, announce=announced.append)
    assert announced == ["sweep", "min-jerk", "optimisers", "generalisation", "lasa", "figure-data"]
    again = json.loads((out / "optimisers.json").read_text())
    assert again["cases"]["case4_moving_conveyor"]["sa-rl-polish"]["version"] == 2


def test_the_generalisation_stage_records_its_families_and_the_report_reads_them(
    small_reproduction,
):
    # The small reproduction's generalisation stage: one open-carry layout, one seed.
    plan, *_ = small_reproduction
    out = plan.out
    (layout,) = plan.generalisation_layouts
    families = json.loads((out / "generalisation" / "families.json").read_text())
    family = "open-carry"
    assert list(families) == [family] and "fates" not in families[family]
    assert families[family]["kept"] == len(generated_layouts(family))
    assert families[family]["layouts"] == [layout.stem] and families[family]["seeds"] == [0]
    results, _ = load_results(out / "generalisation" / "episodes.jsonl")
    assert {r.case for r in results} == {layout.stem} and len(results) == len(suite_methods())
    lines = generalisation_markdown(
        results, families, sorted(METHODS), {m: (1, 1) for m in METHODS}
    )
    text = "\n".join(lines)
    assert f"| {family} |" in text and "shipped cases" in text
    # The full suite's own methods are named as left out, not shown as failing.
    left_out = ", ".join(sorted(FULL_SUITE_ONLY))
    assert f"({left_out}: not run in this suite)" in text and "| gmr-bic |" not in text
    straight = next(line for line in lines if line.startswith("| straight |"))
    k = sum(r.success for r in results if r.method == "straight")
    assert f"| {k}/1 = " in straight


def test_a_study_key_changes_with_versions_defaults_cases_and_size(tmp_path, monkeypatch):
    from lfd_sim.learning.search import budget
    from lfd_sim.studies import staleness

    case1, case2 = load_case("case1_conveyor"), load_case("case2_obstacles")
    key = study_key([case1], 10)
    path = tmp_path / "sf.json"
    assert not staleness.is_fresh(path, key)  # no file
    path.write_text(json.dumps({"cases": {}}))
    assert not staleness.is_fresh(path, key)  # a file from before keys: redone
    staleness.stamp(path, key)
    assert staleness.is_fresh(path, key)
    assert json.loads(path.read_text())["cases"] == {}  # the study itself untouched
    assert study_key([case1], 10) == key  # deterministic
    assert study_key([case1], 9) != key
    assert study_key([case2], 10) != key
    assert study_key([narrow_k(case1)], 10) != key  # another content of the case
    monkeypatch.setattr(budget, "BUDGET_SHARE", 0.2)
    assert not staleness.is_fresh(path, study_key([case1], 10))
    monkeypatch.undo()
    import lfd_sim.studies.staleness as module

    monkeypatch.setattr(module, "versions", lambda: {"lfd-sim": "0.0.0"})
    assert not staleness.is_fresh(path, study_key([case1], 10))


def test_the_wall_time_line_takes_a_resumed_stage_s_time_from_its_files():
    # The committed reproduction's case: LASA evaluated by an earlier `evaluate`, so the
    # reproduce run found it done (0.18 s); its file records 761.8 s.
    run = {
        "cores": 2,
        "workers": 2,
        "stages": {
            "sweep": {"wall_s": 600.0, "invocations": 1},
            "lasa": {"wall_s": 0.18, "invocations": 1},
            "figures": {"wall_s": 60.0, "invocations": 1, "resumed": True},
        },
    }
    line = stage_times_line(run, {"sweep": 599.5, "lasa": 761.8})
    assert "sweep 10.0 min," in line  # its own overhead above the files' record
    assert "lasa 12.7 min (resumed)" in line and "figures 1.0 min (resumed)" in line
    assert "total 23.7 min." in line and "Resumed: lasa, figures found work" in line
    plain = stage_times_line({"stages": {"sweep": {"wall_s": 60.0, "invocations": 1}}}, {})
    assert plain.endswith("sweep 1.0 min; total 1.0 min.")


def test_the_committed_studies_carry_todays_key():
    # A reproduction reuses a study only under today's key (versions, case specs, code
    # defaults, size). The committed ones must be current: a new case field that entered
    # every case's digest would make `make reproduce` redo every study for nothing.
    from pathlib import Path

    from lfd_sim.task.case import SHIPPED

    plan = ReproductionPlan(
        out=Path(__file__).parent.parent / "benchmarks" / "reproduction",
        cases=tuple(load_case(c) for c in SHIPPED),
    )
    pending = [name for name, _ in stages(plan)]
    keyed = {"realism", "optimisers", "anytime", "compute", "sf", "units"}
    assert not keyed & set(pending), pending
