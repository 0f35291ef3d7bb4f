"""Work done once per (case, seed): the grouped runner, shared fits, the branched pick.

Every shortcut must leave results bit-identical to running each cell alone, so these
tests compare with :func:`run_cell` and with the committed reproduction results
(made cell by cell before grouping existed): bit for bit on the platform that made them,
within stated tolerances on another (``tests/golden.py``).
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from golden import assert_like_golden, golden_platform, say_mode

from lfd_sim.bench import METHODS, SweepSpec, load_results, run_cell, run_group, run_sweep
from lfd_sim.bench.gmr_search import make_evaluator
from lfd_sim.bench.seeds import cell_seeds
from lfd_sim.bench.sweep import group_cells
from lfd_sim.learning import ClearanceFunction
from lfd_sim.results.episodes import EpisodeResult
from lfd_sim.sim import PickAndPlace, build_cell, load_case, obstacle_primitives, run_episode
from lfd_sim.sim.demonstrator import generate_demonstrations

REPRODUCTION = Path(__file__).resolve().parents[1] / "benchmarks" / "reproduction"
COMMITTED = REPRODUCTION / "episodes.jsonl"


def committed_methods() -> set[str]:
    """The methods the committed results hold (a method added since has no golden cell
    until the next regeneration)."""
    with open(COMMITTED, encoding="utf-8") as fh:
        return {json.loads(line)["method"] for line in fh}


def committed(keys: set[tuple[str, str, int]]) -> dict[tuple[str, str, int], EpisodeResult]:
    out = {}
    with open(COMMITTED, encoding="utf-8") as fh:
        for line in fh:
            r = EpisodeResult.from_dict(json.loads(line))
            if r.key in keys:
                out[r.key] = r
    return out


@pytest.mark.parametrize(
    ("case_id", "seed"),
    [
        ("case1_conveyor", 0),
        ("case2_obstacles", 1),
        ("case3_narrow_passage", 2),
        ("case4_moving_conveyor", 3),
        ("case5_open_cup", 4),
    ],
)
def test_a_group_reproduces_the_committed_cells_bit_for_bit(case_id, seed):
    # The costliest methods share little with the group (gmr-bic fits every K with its own
    # EM, ~33 s a cell; ibe-paper the whole table, ~47 s; cv-ll a fit per left-out
    # demonstration, ~5 s): one group each checks their bits.
    on_file = committed_methods()
    costly = {
        "gmr-bic": "case2_obstacles",
        "ibe-paper": "case1_conveyor",
        "cv-ll": "case3_narrow_passage",
    }
    labels = [m for m in METHODS if m in on_file and costly.get(m, case_id) == case_id]
    results = run_group(load_case(case_id), seed, [METHODS[m] for m in labels])
    assert [r.method for r in results] == labels
    golden = committed({r.key for r in results})
    if golden[results[0].key].versions != results[0].versions:
        pytest.skip("other package versions than the committed results': not comparable")
    made_on = golden_platform(REPRODUCTION)
    modes = {assert_like_golden(r, golden[r.key], made_on) for r in results}
    assert all(len(r.case_hash) == 64 for r in results)
    say_mode(modes.pop(), made_on)


def test_a_group_equals_its_cells_run_alone():
    case = load_case("case2_obstacles")
    methods = [METHODS["ibe"], METHODS["ibe-constrained"], METHODS["dmp"]]
    grouped = run_group(case, 4, methods)
    for method, result in zip(methods, grouped, strict=True):
        assert result.comparable() == run_cell(case, 4, method).comparable()


def test_a_branched_pick_gives_the_episode_run_from_the_start():
    cell = build_cell(load_case("case2_obstacles"))
    via = np.asarray(cell.case.demos.via)
    start = via[0, :2]
    paths = [np.linspace(via[0], via[-1], 50), np.vstack([via[0], via[1:]])]
    episode = PickAndPlace(cell, start)
    episode.pick()
    picked = episode.snapshot()
    for path in paths[::-1] + paths:  # any order, any number of times
        episode.restore(picked)
        branched = episode.place(path)
        alone = run_episode(cell, path, start)
        assert branched.reason == alone.reason
        for name in ("times", "target", "tcp_ik", "tcp_sim", "object_pos", "gripper"):
            np.testing.assert_array_equal(getattr(branched, name), getattr(alone, name))
        same = {k: v for k, v in alone.metrics.items() if k != "wall_time_s"}
        assert {k: branched.metrics[k] for k in same} == same


def test_constrained_and_plain_evaluators_share_their_fits():
    case = load_case("case3_narrow_passage")
    seeds = cell_seeds(case.id, 0)
    demos = generate_demonstrations(build_cell(case), np.random.default_rng(seeds.demos)).demos
    plain = make_evaluator(case, METHODS["ibe"], demos, seeds)
    clearance = ClearanceFunction(obstacle_primitives(case), tool_radius=case.object_half_size)
    shared = plain.with_clearance(clearance)
    alone = make_evaluator(case, METHODS["ibe-constrained"], demos, seeds)
    for index in [(0, 0, 0), (2, 3, 5), (4, 4, 19)]:
        a, b, c = plain.evaluate(index), shared.evaluate(index), alone.evaluate(index)
        assert a.clearance is None and b.clearance == c.clearance is not None
        assert b.bic == c.bic and np.array_equal(b.path_mm, c.path_mm)
        assert b.path_mm is a.path_mm  # fitted once, for both
    assert plain.n_computed == shared.n_computed == 3


def test_cells_group_by_case_and_seed_in_order():
    c1, c2 = load_case("case1_conveyor"), load_case("case2_obstacles")
    spec = SweepSpec((c1, c2), (0, 1), (METHODS["bic"], METHODS["dmp"]))
    groups = group_cells(spec.cells())
    assert [(c.id, s, [m.name for m in ms]) for c, s, ms in groups] == [
        (c.id, s, ["bic", "dmp"]) for c in (c1, c2) for s in (0, 1)
    ]


def test_a_resumed_sweep_runs_only_the_missing_methods_of_a_group(tmp_path):
    case = load_case("case1_conveyor")
    first = SweepSpec((case,), (0,), (METHODS["bic"],))
    run_sweep(first, tmp_path, workers=1)
    both = SweepSpec((case,), (0,), (METHODS["bic"], METHODS["dmp"]))
    report = run_sweep(both, tmp_path, workers=1, resume=True)
    assert (report.ran, report.skipped) == (1, 1)
    results, _ = load_results(tmp_path / "episodes.jsonl")
    by_method = {r.method: r for r in results}
    assert by_method["dmp"].comparable() == run_cell(case, 0, METHODS["dmp"]).comparable()


@pytest.mark.parametrize("direct", [False, True])
def test_the_ik_step_follows_mink_solve_ik(direct):
    # Through mink's assembly (direct=False) the step is mink.solve_ik's, bit for bit;
    # with the QP assembled here (the default) it is the same QP, so the same steps to
    # daqp's precision at every state along a whole path.
    import mink

    from lfd_sim.learning.data.synthetic import smooth_path
    from lfd_sim.sim import IKSolver
    from lfd_sim.sim.tracker import TCP_SITE, TOOL_DOWN

    cell = build_cell(load_case("case2_obstacles"))  # with its collision-avoidance limit
    ours, reference = IKSolver(cell), IKSolver(cell)
    assert ours._direct
    ours._direct = direct
    for target in smooth_path(np.array(cell.case.demos.via), 150):
        pose = mink.SE3.from_rotation_and_translation(mink.SO3.from_matrix(TOOL_DOWN), target)
        reference.frame_task.set_target(pose)
        if direct:  # the same state for both: compare the solutions, not their drift
            ours.configuration.update(reference.configuration.q.copy())
        v = mink.solve_ik(
            reference.configuration,
            [reference.frame_task, reference.posture_task],
            reference.dt,
            solver="daqp",
            damping=1e-3,
            limits=reference.limits,
        )
        reference.configuration.integrate_inplace(v, reference.dt)
        step = ours.step(target)
        frame = reference.configuration.get_transform_frame_to_world(TCP_SITE, "site")
        if direct:
            np.testing.assert_allclose(step, v[reference._qadr], rtol=0, atol=1e-9)
            np.testing.assert_allclose(ours.tcp(), frame.translation(), rtol=0, atol=1e-11)
        else:
            assert np.array_equal(step, v[reference._qadr])
            assert np.array_equal(ours.tcp(), frame.translation())
