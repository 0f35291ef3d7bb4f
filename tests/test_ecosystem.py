"""Fitting the ecosystem: demonstrations in robomimic-style HDF5, the lock file."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from lfd_sim.cli import main
from lfd_sim.sim import Demonstrations
from lfd_sim.sim.hdf5 import load_hdf5

ROOT = Path(__file__).resolve().parents[1]


def test_demos_export_to_hdf5_and_read_back_equal_to_the_npz(tmp_path, capsys):
    argv = ["demos", "--case", "case2_obstacles", "--seed", "1", "--n", "3"]
    assert main([*argv, "--out", str(tmp_path / "d")]) == 0
    assert main([*argv, "--out", str(tmp_path / "d"), "--format", "hdf5"]) == 0
    npz = Demonstrations.load(tmp_path / "d.npz")
    h5 = load_hdf5(tmp_path / "d.hdf5")
    np.testing.assert_array_equal(h5.demos.positions, npz.demos.positions)
    np.testing.assert_array_equal(h5.demos.durations, npz.demos.durations)
    for a, b in zip(h5.raw + h5.times + h5.hands, npz.raw + npz.times + npz.hands, strict=True):
        np.testing.assert_array_equal(a, b)
    assert h5.metadata == npz.metadata and h5.metadata["seed"] == 1
    import h5py

    with h5py.File(tmp_path / "d.hdf5") as f:
        data = f["data"]
        assert data.attrs["case"] == "case2_obstacles" and len(data.attrs["case_hash"]) == 64
        assert data.attrs["model_xml"].startswith("<mujoco")
        assert data["demo_0/obs/eef_pos"].shape == (data["demo_0"].attrs["num_samples"], 3)
        assert data["demo_2/actions"].shape[0] == data["demo_2/states"].shape[0]
        # states are MuJoCo's, not the tcp positions (those are obs/eef_pos only).
        assert (
            data["demo_2/states"].shape[1] > 3 and data.attrs["state_spec"] == "mjSTATE_INTEGRATION"
        )
    assert h5.states is not None and npz.states is None  # the npz layout keeps no states


def test_a_hdf5_state_replays_its_demonstration_bit_for_bit(tmp_path):
    import h5py
    import mujoco

    assert (
        main(
            ["demos", "--case", "case1_conveyor", "--seed", "0", "--n", "2"]
            + ["--out", str(tmp_path / "d"), "--format", "hdf5"]
        )
        == 0
    )
    with h5py.File(tmp_path / "d.hdf5") as f:
        data = f["data"]
        model = mujoco.MjModel.from_xml_string(data.attrs["model_xml"])
        spec = getattr(mujoco.mjtState, data.attrs["state_spec"])
        steps = int(data.attrs["physics_steps_per_sample"])
        states = np.asarray(data["demo_1/states"])
        ctrls = np.asarray(data["demo_1/obs/ctrl"])
    sim = mujoco.MjData(model)
    replayed = np.empty(states.shape[1])
    for k in (1, len(states) // 2, len(states) - 1):
        mujoco.mj_setState(model, sim, states[k - 1], spec)
        sim.ctrl[:] = ctrls[k]
        for _ in range(steps):
            mujoco.mj_step(model, sim)
        mujoco.mj_getState(model, sim, replayed, spec)
        np.testing.assert_array_equal(replayed, states[k])  # bit for bit


def test_the_lock_pins_every_declared_dependency_exactly():
    import tomllib

    lock = {
        line.split("==")[0].lower().replace("_", "-"): line.split("==")[1].strip()
        for line in (ROOT / "requirements" / "lock.txt").read_text().splitlines()
        if "==" in line and not line.startswith("#")
    }
    project = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    declared = project["dependencies"] + project["optional-dependencies"]["test"]
    for requirement in declared:
        name = requirement.split(">")[0].split("<")[0].split("=")[0].strip().lower()
        assert name.replace("_", "-") in lock, name
    assert "==" not in " ".join(declared)  # ranges in the metadata, pins in the lock


def test_a_plugin_learner_from_examples_runs_through_bench_and_the_gate(tmp_path, monkeypatch):
    from lfd_sim.bench import load_results, make_baseline

    monkeypatch.chdir(ROOT)  # examples/ is importable from the repository root
    label = "examples.gmr_fixed_k:Learner"
    out = tmp_path / "r"
    argv = ["bench", "--case", "case4_moving_conveyor", "--seeds", "2", "--methods", label]
    assert main([*argv, "--workers", "2", "--out", str(out)]) == 0
    results, problems = load_results(out / "episodes.jsonl")
    assert not problems and sorted(r.seed for r in results) == [0, 1]
    assert all(r.method == label and r.learning["learner"] == label for r in results)
    assert all(r.reason != "error" for r in results), [r.detail for r in results]
    assert all(r.timings["learning_s"] > 0 for r in results)
    baseline = tmp_path / "baseline.json"
    baseline.write_text(__import__("json").dumps(make_baseline(results, "plugin")))
    assert main(["check", "--results", str(out), "--baseline", str(baseline)]) == 0


def test_a_learner_without_fit_or_a_bad_path_is_refused_or_recorded(tmp_path, monkeypatch):
    from lfd_sim.bench import parse_method, run_cell
    from lfd_sim.errors import InvalidInputError
    from lfd_sim.sim import load_case

    (tmp_path / "my_learners.py").write_text(
        "import numpy as np\n"
        "class NoFit:\n    pass\n"
        "class Nan:\n    def fit(self, demos, context):\n        return np.full((5, 3), np.nan)\n"
    )
    monkeypatch.chdir(tmp_path)
    monkeypatch.syspath_prepend(str(tmp_path))
    import pytest

    with pytest.raises(InvalidInputError, match="is not a learner"):
        parse_method("my_learners:NoFit")
    result = run_cell(load_case("case1_conveyor"), 0, parse_method("my_learners:Nan"))
    assert result.reason == "error" and "finite points of shape" in result.detail
