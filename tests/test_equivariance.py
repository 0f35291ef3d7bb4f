"""Units must not decide results: equivariant fits, invariant criteria, learn_path's contract."""

from __future__ import annotations

import json
import subprocess
import sys
import textwrap

import numpy as np
import pytest
from conftest import narrow_case_file
from hypothesis import given
from hypothesis import strategies as st

from lfd_sim.errors import InvalidInputError
from lfd_sim.learning import (
    SearchSpace,
    fit_gmm,
    get_criterion,
    learn_path,
    register_criterion,
    registered_criteria,
    stack_time_position,
)
from lfd_sim.learning.search.criteria import TableStats


@pytest.fixture(scope="module")
def data(trembling_demos):
    rng = np.random.default_rng(3)
    noisy = trembling_demos.positions_mm + rng.normal(0.0, 2.0, trembling_demos.positions.shape)
    return stack_time_position(trembling_demos.time_steps, noisy)  # (1000, 4)


@given(
    log_scales=st.lists(st.floats(-7.0, 7.0), min_size=4, max_size=4),
    shifts=st.lists(st.floats(-1e3, 1e3), min_size=4, max_size=4),
    k=st.sampled_from([2, 5, 11]),
)
def test_fit_is_equivariant_under_per_column_affine_changes(data, log_scales, shifts, k):
    scale = np.exp(np.asarray(log_scales))
    moved = data * scale + np.asarray(shifts)
    ref = fit_gmm(data, k, random_state=4)
    fit = fit_gmm(moved, k, random_state=4)
    assert fit.n_iter == ref.n_iter
    np.testing.assert_allclose(fit.weights, ref.weights, rtol=1e-9, atol=1e-12)
    # Mapped back to the original units, the fit is the same fit.
    np.testing.assert_allclose(
        (fit.means - shifts) / scale, ref.means, rtol=1e-9, atol=1e-9 * np.abs(ref.means).max()
    )
    outer = scale[:, None] * scale[None, :]
    np.testing.assert_allclose(
        fit.covariances / outer,
        ref.covariances,
        rtol=1e-9,
        atol=1e-9 * np.abs(ref.covariances).max(),
    )
    # ln L shifts by -m sum ln s_j; BIC by +2 m sum ln s_j.
    m = data.shape[0]
    shift = 2 * m * np.log(scale).sum()
    assert fit.bic == pytest.approx(ref.bic + shift, rel=1e-9, abs=1e-9 * abs(shift))


def test_bic_shift_for_positions_and_time(data):
    s, s_t = 1e-3, 0.04  # mm -> m, steps -> seconds at 25 Hz
    scale = np.array([s_t, s, s, s])
    ref, fit = fit_gmm(data, 6, random_state=1), fit_gmm(data * scale, 6, random_state=1)
    m = data.shape[0]
    expected = 2 * m * (3 * np.log(s) + np.log(s_t))
    assert fit.bic - ref.bic == pytest.approx(expected, rel=1e-9)
    # mm -> m alone, m = 1000: the 41,447 of the docs.
    assert abs(2 * 1000 * 3 * np.log(1e-3)) == pytest.approx(41446.5, abs=0.5)


INVARIANT = ("ibe-z", "bic", "eudis")


@pytest.fixture(scope="module")
def demos_mm(trembling_demos):
    return trembling_demos.positions_mm


def _space(s: float) -> SearchSpace:
    return SearchSpace((-1.0 * s, 0.0, 1.0 * s), (0.0, 2.0 * s, 4.0 * s), range(2, 16))


@pytest.mark.parametrize("criterion", INVARIANT)
def test_learn_path_is_equivariant_for_invariant_criteria(demos_mm, criterion):
    base = learn_path(demos_mm, criterion=criterion, space=_space(1.0), seed=2)
    for s in (1e-3, 1e3):
        scaled = learn_path(demos_mm * s, criterion=criterion, space=_space(s), seed=2)
        assert scaled.index == base.index, (criterion, s)
        assert scaled.evaluations == base.evaluations
        np.testing.assert_allclose(scaled.path, s * base.path, rtol=1e-6, atol=1e-9 * s)
        assert scaled.sigma_noise == pytest.approx(s * base.sigma_noise)


def test_literal_ibe_depends_on_the_unit(demos_mm):
    # With equivariant fits, BIC shifts by c_s = 2 m 3 ln s and IBE gains (c_s / sf) ln K:
    # the exhaustive choice of K moves with the unit (the docs explain why).
    ks = {
        s: learn_path(
            demos_mm * s, criterion="ibe", optimiser="exhaustive", space=_space(s)
        ).n_components
        for s in (1e-3, 1.0, 1e3)
    }
    assert len(set(ks.values())) > 1, ks
    assert ks[1e-3] > ks[1e3]  # metres penalise K less than micrometres


def test_ibe_z_is_a_sum_of_z_scores():
    class Ev:
        n_components, bic, eudis, clearance = 4, 110.0, 30.0, None

    stats = TableStats(10, 100.0, 5.0, 1.0, 0.5, 20.0, 10.0, 0.5)
    expected = (110 - 100) / 5 + (np.log(4) - 1.0) / 0.5 + (30 - 20) / 10
    assert get_criterion("ibe-z")(Ev(), stats) == pytest.approx(expected)
    flat = TableStats(10, 100.0, 0.0, 1.0, 0.5, 20.0, 10.0, float("nan"))
    assert get_criterion("ibe-z")(Ev(), flat) == pytest.approx(expected - 2.0)  # constant BIC
    with pytest.raises(InvalidInputError, match="positive finite scaling factor"):
        get_criterion("ibe")(Ev(), flat)


def test_register_criterion_and_did_you_mean(demos_mm):
    def fewest_clusters(ev, stats):
        return ev.n_components + ev.eudis / (1e9 * stats.eudis_std)

    name = "test-fewest-clusters"
    if name not in registered_criteria():
        register_criterion(name, fewest_clusters, description="smallest K")
    learned = learn_path(demos_mm, criterion=name, optimiser="exhaustive", space=_space(1.0))
    assert learned.n_components == 2
    with pytest.raises(InvalidInputError, match="already registered"):
        register_criterion(name, fewest_clusters)
    with pytest.raises(InvalidInputError, match="already registered"):
        register_criterion("ibe", fewest_clusters, overwrite=True)
    with pytest.raises(InvalidInputError, match="did you mean 'ibe-z'"):
        get_criterion("ibe_z")
    with pytest.raises(InvalidInputError, match="callable"):
        register_criterion("test-not-callable", 3)  # type: ignore[arg-type]


def test_learn_path_takes_lists_of_2d_recordings_and_rejects_bad_input(demos_mm):
    rng = np.random.default_rng(0)
    recordings = [d[:: 1 + i % 2, :2] for i, d in enumerate(demos_mm)]  # lengths 200 / 100
    learned = learn_path(recordings, criterion="bic", space=_space(1.0), seed=1)
    assert learned.path.shape == (200, 2)
    assert learned.to_dict()["gmm"]["means"][0].__len__() == 3  # (t, x, y)
    json.dumps(learned.to_dict())
    with pytest.raises(InvalidInputError, match="D = 2 or 3"):
        learn_path(rng.normal(size=(3, 20, 4)))
    with pytest.raises(InvalidInputError, match="at least 2 demonstrations"):
        learn_path(rng.normal(size=(1, 20, 3)))
    with pytest.raises(InvalidInputError, match="finite"):
        learn_path(np.full((3, 20, 3), np.nan))
    with pytest.raises(InvalidInputError, match="seed"):
        learn_path(demos_mm, seed=-1)


CRITERION_MODULE = textwrap.dedent(
    """
    def fewest(ev, stats):
        '''Prefer few clusters, then the closest path (a user's criterion).'''
        return ev.n_components + ev.eudis / (1e9 * stats.eudis_std)
    """
)


def test_user_criterion_by_module_path_runs_through_run_and_bench(tmp_path):
    (tmp_path / "mycrit.py").write_text(CRITERION_MODULE)
    cli = [sys.executable, "-m", "lfd_sim.cli"]
    case = str(narrow_case_file(tmp_path))  # K up to 21: the plug-in's path, not the search
    run = subprocess.run(
        [*cli, "run", "--case", case, "--method", "mycrit:fewest", "--json"],
        cwd=tmp_path,
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert run.returncode == 0, run.stderr
    result = json.loads(run.stdout)
    assert result["learning"]["criterion"] == "mycrit:fewest"
    assert result["learning"]["n_components"] == 2
    bench = subprocess.run(
        [
            *cli,
            "bench",
            "--case",
            case,
            "--seeds",
            "1",
            "--methods",
            "mycrit:fewest,bic",
            "--out",
            "out",
            "--workers",
            "1",
            "--no-cache",
        ],
        cwd=tmp_path,
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert bench.returncode == 0, bench.stderr
    lines = [json.loads(x) for x in (tmp_path / "out" / "episodes.jsonl").read_text().splitlines()]
    assert {x["method"] for x in lines} == {"mycrit:fewest", "bic"}
    bad = subprocess.run(
        [*cli, "run", "--case", "case1_conveyor", "--method", "mycrit:nothing"],
        cwd=tmp_path,
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert bad.returncode == 2 and "no attribute" in bad.stderr and "\n" not in bad.stderr.strip()


def _write_csv(path, demos, dims, lengths):
    header = ["demo", "t", "x", "y", "z"][: 2 + dims]
    lines = [",".join(header)]
    for i, demo in enumerate(demos):
        picks = np.linspace(0, demo.shape[0] - 1, lengths[i]).round().astype(int)
        for j, p in enumerate(demo[picks]):
            lines.append(",".join([f"d{i}", f"{0.04 * j:.4f}", *(f"{v:.6f}" for v in p[:dims])]))
    path.write_text("\n".join(lines) + "\n")


@pytest.mark.parametrize("dims", [2, 3])
def test_learn_command_on_npz_and_csv(tmp_path, demos_mm, dims):
    from lfd_sim.cli import main

    npz = tmp_path / "demos.npz"
    np.savez(npz, positions=demos_mm[:, :, :dims] / 10.0)  # centimetres
    out = tmp_path / "path.npz"
    args = ["--criterion", "bic", "--k-max", "8", "--out", str(out)]
    assert main(["learn", "--demos", str(npz), *args]) == 0
    with np.load(out) as saved:
        assert saved["path"].shape == (200, dims)
        assert saved["means"].shape[1] == dims + 1
    summary = json.loads(out.with_suffix(".json").read_text())
    assert summary["criterion"] == "bic" and 2 <= summary["n_components"] <= 8
    csv_file = tmp_path / "demos.csv"
    _write_csv(csv_file, demos_mm, dims, [150, 180, 200, 170, 160])
    assert main(["learn", "--demos", str(csv_file), *args]) == 0
    with np.load(out) as saved:
        assert saved["path"].shape == (200, dims)  # resampled to the longest


def test_learn_commands_k_min_alone_keeps_the_default_grid_from_it(tmp_path, demos_mm):
    # Without --k-max the search keeps the default grid's Ks from --k-min on (114, 131, 150,
    # 171), not every K to 171; before, --k-min alone left the whole default grid.
    from lfd_sim.cli import main

    npz = tmp_path / "demos.npz"
    np.savez(npz, positions=demos_mm)
    out = tmp_path / "path.npz"
    noise_free = ["--mu-noise", "0", "--sigma-noise", "0"]
    args = ["--criterion", "bic", "--k-min", "114", *noise_free, "--out", str(out)]
    assert main(["learn", "--demos", str(npz), *args]) == 0
    summary = json.loads(out.with_suffix(".json").read_text())
    assert summary["space_size"] == 4 and summary["n_components"] in (114, 131, 150, 171)


@pytest.mark.parametrize(
    ("content", "name", "message"),
    [
        ("demo,t,x\nd0,0,1\n", "a.csv", "lacks the columns"),
        ("demo,t,x,y\nd0,0,1,zero\nd1,0,1,1\n", "b.csv", "must be numbers"),
        ("demo,t,x,y\nd0,0,1,1\nd0,0,2,2\nd1,0,1,1\nd1,1,1,1\n", "c.csv", "repeats a time"),
        ("demo,t,x,y\n", "d.csv", "no data rows"),
        ("not a zip", "e.npz", "not a readable .npz"),
        ("x", "f.txt", "must be .npz"),
    ],
)
def test_learn_command_rejects_bad_files_in_one_line(tmp_path, capsys, content, name, message):
    from lfd_sim.cli import main

    bad = tmp_path / name
    bad.write_text(content)
    assert main(["learn", "--demos", str(bad), "--out", str(tmp_path / "p.npz")]) == 2
    err = capsys.readouterr().err.strip()
    assert message in err and "\n" not in err
    assert not (tmp_path / "p.npz").exists()


def test_learn_command_rejects_npz_without_positions(tmp_path, capsys):
    from lfd_sim.cli import main

    bad = tmp_path / "bad.npz"
    np.savez(bad, trajectories=np.zeros((3, 10, 3)))
    assert main(["learn", "--demos", str(bad), "--out", str(tmp_path / "p.npz")]) == 2
    assert "needs 'positions'" in capsys.readouterr().err
