"""Sibling groups: a case and its ``offset`` and ``takt`` levels share demonstrations and
fits (one recording, one fit per index), a takt level the episodes too, and every cell
equals its own group's run."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import narrow_k

from lfd_sim.bench import METHODS, SweepSpec, run_group, run_siblings
from lfd_sim.bench.cache import Cache
from lfd_sim.bench.cell_demos import record_demos, record_heldout
from lfd_sim.bench.sweep import group_cells, sibling_tasks
from lfd_sim.errors import InvalidInputError
from lfd_sim.sim import load_case
from lfd_sim.task.spec import demonstration_hash

BASE = "case2_obstacles"
SIBLINGS = (f"{BASE}@takt=12", f"{BASE}@offset=0.15")
# A GMR search, the constrained search (clearance to the obstacles), the third-party fit
# and a baseline whose path depends on the grasp: each shared part of a group.
SHARED_METHODS = ("bic", "ibe-constrained", "gmr-bic", "nearest-demo")


def test_the_test_condition_is_all_a_demonstration_hash_leaves_out():
    base = demonstration_hash(load_case(BASE))
    assert all(demonstration_hash(load_case(c)) == base for c in SIBLINGS)
    assert demonstration_hash(load_case(f"{BASE}@offset=0.15,takt=11")) == base
    for other in (f"{BASE}@tremor=2", f"{BASE}@demos=3", f"{BASE}@gap=0.5", "case1_conveyor"):
        assert demonstration_hash(load_case(other)) != base, other


@pytest.mark.parametrize("level", SIBLINGS)
def test_a_sibling_records_the_base_cases_demonstrations_bit_for_bit(level):
    base, sibling = load_case(BASE), load_case(level)
    for record in (record_demos, record_heldout):
        a, b = record(base, 3), record(sibling, 3)
        assert a is not None and b is not None
        assert np.array_equal(a.demos.positions, b.demos.positions)
        assert all(np.array_equal(x, y) for x, y in zip(a.raw, b.raw, strict=True))


def test_siblings_run_together_as_each_alone():
    cases = [narrow_k(load_case(c)) for c in (BASE, *SIBLINGS)]
    methods = [METHODS[m] for m in SHARED_METHODS]
    together = run_siblings([(c, methods) for c in cases], 1)
    assert [(r.case, r.method) for r in together] == [
        (c.id, m.label) for c in cases for m in methods
    ]
    alone = [r for c in cases for r in run_group(c, 1, methods)]
    assert [r.comparable() for r in together] == [r.comparable() for r in alone]
    # The later members made no recording of their own; the takt level simulated nothing
    # (the base's episodes judged with its takt), the offset level its own episodes.
    n = len(methods)
    assert {r.timings["demos_s"] for r in together[n:]} == {0.0}
    assert {r.timings["place_s"] for r in together[n : 2 * n]} == {0.0}
    assert all(r.timings["place_s"] > 0 for r in together[2 * n :] if r.success)
    # The test start differs with the offset, so does the grasp-dependent baseline's path.
    by = {(r.case, r.method): r for r in together}
    assert by[(BASE, "nearest-demo")].metrics != by[(SIBLINGS[1], "nearest-demo")].metrics


def test_cases_with_other_demonstrations_are_refused_as_siblings():
    with pytest.raises(InvalidInputError, match="do not share"):
        run_siblings([(load_case(BASE), []), (load_case(f"{BASE}@tremor=2"), [])], 0)


def test_a_sweep_runs_a_case_and_its_levels_as_one_task_per_seed():
    cases = [load_case(c) for c in ("case1_conveyor", BASE, *SIBLINGS, f"{BASE}@tremor=2")]
    spec = SweepSpec(tuple(cases), (0, 1), (METHODS["bic"], METHODS["dmp"]))
    tasks = sibling_tasks(group_cells(spec.cells()))
    assert [[(c.id, s) for c, s, _ in task] for task in tasks] == [
        [("case1_conveyor", 0)],
        [("case1_conveyor", 1)],
        [(BASE, 0), *((c, 0) for c in SIBLINGS)],
        [(BASE, 1), *((c, 1) for c in SIBLINGS)],
        [(f"{BASE}@tremor=2", 0)],
        [(f"{BASE}@tremor=2", 1)],
    ]


def test_a_level_reads_the_base_cases_cached_demonstrations_and_fits(tmp_path):
    cache = Cache.at(tmp_path)
    base = run_group(load_case(BASE), 0, [METHODS["ibe-z"]], cache=cache)
    entries = sorted(p.relative_to(tmp_path) for p in tmp_path.rglob("*.npz"))
    assert {p.parts[0] for p in entries} == {"demos", "fits"}
    level = run_group(load_case(SIBLINGS[1]), 0, [METHODS["ibe-z"]], cache=cache)
    assert sorted(p.relative_to(tmp_path) for p in tmp_path.rglob("*.npz")) == entries
    assert base[0].learning == level[0].learning


def test_a_takt_is_judged_last_and_only_on_an_episode_judged_without_one():
    from lfd_sim.sim.episode import EpisodeOutcome, takt_verdict, with_takt

    assert takt_verdict(None, "", 12.5, 12.0) == (
        "takt",
        "the cycle took 12.50 s, over the takt time of 12 s",
    )
    assert takt_verdict(None, "", 11.5, 12.0) == (None, "")
    assert takt_verdict(None, "", None, 12.0)[0] == "takt"  # the cycle did not finish
    assert takt_verdict("collision", "x", 20.0, 5.0) == ("collision", "x")
    assert takt_verdict(None, "", 99.0, None) == (None, "")
    empty = np.zeros((0, 3))
    done = EpisodeOutcome(
        True,
        None,
        "",
        {"cycle_time_s": 12.5},
        np.zeros(0),
        empty,
        empty,
        empty,
        empty,
        [],
        np.zeros(0),
    )
    late = with_takt(done, 12.0)
    assert (late.success, late.reason, late.metrics) == (False, "takt", done.metrics)
    assert with_takt(done, 13.0).success
    with pytest.raises(ValueError):
        with_takt(late, 13.0)


CASE_AWARE = '''
import numpy as np


class Learner:
    """A plug-in whose path depends on the case's id: a takt level must fly its own."""

    def fit(self, demos, context):
        mean = demos.positions.mean(axis=0)
        path = mean - mean[0] + context.start
        if "@" in context.case_id:
            path[:, 2] += 0.02 * np.sin(np.linspace(0.0, np.pi, len(path)))
        return path
'''


def test_a_plug_in_that_reads_the_case_id_flies_its_own_episode_on_a_takt_level(
    tmp_path, monkeypatch
):
    from lfd_sim.bench.methods import parse_method

    (tmp_path / "case_aware.py").write_text(CASE_AWARE)
    monkeypatch.syspath_prepend(str(tmp_path))
    methods = [parse_method("case_aware:Learner"), METHODS["mean-demo"]]
    cases = [load_case(BASE), load_case(SIBLINGS[0])]
    together = run_siblings([(c, methods) for c in cases], 0)
    alone = [r for c in cases for r in run_group(c, 0, methods)]
    assert [r.comparable() for r in together] == [r.comparable() for r in alone]
    plugin_base, _, plugin_takt, trivial_takt = together
    assert plugin_takt.metrics["path_path_length_m"] != plugin_base.metrics["path_path_length_m"]
    assert plugin_takt.timings["place_s"] > 0 and trivial_takt.timings["place_s"] == 0


def test_a_takt_level_simulates_a_method_its_sibling_did_not_run():
    # A resumed sweep runs only each case's missing methods: here the case needs bic only,
    # its takt level bic and dmp; dmp has no episode to borrow and flies its own.
    base, level = load_case(BASE), load_case(SIBLINGS[0])
    together = run_siblings(
        [(base, [METHODS["bic"]]), (level, [METHODS["bic"], METHODS["dmp"]])], 2
    )
    alone = [
        *run_group(base, 2, [METHODS["bic"]]),
        *run_group(level, 2, [METHODS["bic"], METHODS["dmp"]]),
    ]
    assert [r.comparable() for r in together] == [r.comparable() for r in alone]
    assert together[2].reason != "error" and together[2].timings["place_s"] > 0
