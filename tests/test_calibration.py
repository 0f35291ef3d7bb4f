"""Calibrating the hand model: parameters recovered from recordings the project
synthesises with known parameters, the hand files a case names, and the command on the
real UR5e recordings (skipped where they are not beside the repository)."""

from __future__ import annotations

import re
import subprocess
import sys
import tomllib
from dataclasses import replace
from importlib import resources
from pathlib import Path

import numpy as np
import pytest

from lfd_sim.errors import CaseFileError, InvalidInputError
from lfd_sim.learning.data.calibration import (
    FITTED,
    TIMING_TARGETS,
    WANDER_BANDS,
    band_response,
    calibrate,
    calibrate_hand,
    calibrate_timing,
)
from lfd_sim.learning.data.recording_stats import (
    BANDS,
    measure_recording,
    median_band_rms,
    medians,
)
from lfd_sim.learning.data.synthetic import HandMotionModel, hand_path, synthetic_demonstrations
from lfd_sim.sim import load_case, shipped_cases
from lfd_sim.task.hands import (
    DEFAULT_HAND,
    LEGACY_HAND,
    recorded_statistics,
    shipped_hands,
    shipped_motion,
)

CASE = load_case("case1_conveyor")
VIA = np.array(CASE.demos.via)
#: The machinery is tested on lfd-sim 0.2's hand (no wander, no idle, 5 s motions): its
#: sources are known and apart; the default hand is itself a calibration's output.
LEGACY = HandMotionModel()
ROOT = Path(__file__).resolve().parents[1]
REAL = ROOT.parent / "shared" / "data" / "ur5e-kinesthetic-2020.npz"


def _targets(model: HandMotionModel, n: int = 30, seed: int = 11) -> list[float]:
    """The median band RMS over ``n`` recordings synthesised with ``model`` (its own
    draws, not the calibration's), as the command measures files."""
    _, raw = synthetic_demonstrations(VIA, n, seed, model=model)
    stats = [measure_recording(np.arange(len(r)) / model.sample_rate_hz, r) for r in raw]
    return median_band_rms(medians(stats))


@pytest.mark.parametrize(
    ("truth", "identifiable"),
    [
        # A real arm's kind of recording: wander dominant, little tremor.
        (
            {"wander_rms_m": 8e-4, "tremor_rms_m": 4e-5, "sensor_noise_m": 3e-5},
            ("wander_rms_m", "tremor_rms_m", "sensor_noise_m"),
        ),
        # The shipped demonstrator's kind: strong tremor and jerks, no wander.
        (
            {"tremor_rms_m": 1.5e-3, "jerk_amplitude_m": 5e-3, "sensor_noise_m": 2e-4},
            ("tremor_rms_m", "sensor_noise_m"),
        ),
    ],
)
def test_calibration_recovers_known_parameters_from_synthesised_recordings(truth, identifiable):
    base = replace(LEGACY, wander_band_hz=(0.5, 4.0))
    true = replace(base, **{name: truth.get(name, 0.0) for name in FITTED})
    targets = _targets(true)
    # The wander's band known (the amplitudes are then determined): every band of the
    # spectrum comes back within 15 %, and the identifiable sources (those that dominate
    # a band of their own) within 15 % of their truth.
    fit = calibrate(targets, base, VIA, wander_bands=[(0.5, 4.0)])
    got = fit.amplitudes()
    assert fit.misfit < 0.15, (fit.target_mm, fit.fitted_mm)
    for name in identifiable:
        assert got[name] == pytest.approx(truth[name], rel=0.15), (name, got)
    # A source that is absent is found (nearly) absent: under 10 % of any band's variance
    # (the jerks' amplitude itself is weakly determined: 1 mm of jerks is ~0.5 % of a
    # 1-4 Hz band that a 0.8 mm wander fills).
    fitted_var = np.square(fit.fitted_mm)
    for name in set(FITTED) - set(truth):
        share = fit.response_mm2[FITTED.index(name)] * (got[name] * 1e3) ** 2 / fitted_var
        assert np.all(share < 0.10), (name, got, share)
    # The band searched too: the spectrum is reproduced at least as well (the band's shape
    # and the jerks can trade places; the spectrum cannot tell them apart, and the search
    # keeps the least misfit).
    searched = calibrate(targets, base, VIA)
    assert searched.misfit <= fit.misfit + 1e-9
    assert searched.model.wander_band_hz in (*WANDER_BANDS, (0.5, 4.0))


def test_each_source_s_response_lies_in_its_own_band_and_the_floor_is_small():
    base = LEGACY
    floor, response = band_response(base, VIA, draws=6, seed=3)
    assert response.shape == (len(FITTED), len(BANDS)) and np.all(response >= 0)
    # The tremor lives in its band: 8-12 Hz takes most of its variance.
    tremor = response[FITTED.index("tremor_rms_m")]
    assert np.argmax(tremor) == BANDS.index((8.0, 12.0))
    # The wander (0.5-4 Hz) fills 1-4 Hz most; the white sensor noise the widest band.
    assert np.argmax(response[FITTED.index("wander_rms_m")]) == BANDS.index((1.0, 4.0))
    assert np.argmax(response[FITTED.index("sensor_noise_m")]) == BANDS.index((12.0, 30.0))
    # The smooth path alone leaves little: under 0.1 mm in every band.
    assert np.all(np.sqrt(floor) < 0.1)


def test_a_model_without_wander_draws_what_it_drew_before_wander_existed():
    # Wander is drawn last and only when asked for: the same generator state after it.
    model = LEGACY
    assert model.wander_rms_m == 0
    rng_a, rng_b = np.random.default_rng(5), np.random.default_rng(5)
    _, with_field, _ = hand_path(VIA, model, rng_a)
    _, explicit, _ = hand_path(VIA, replace(model, wander_rms_m=0.0), rng_b)
    assert np.array_equal(with_field, explicit)
    assert rng_a.random() == rng_b.random()
    _, wandering, _ = hand_path(VIA, replace(model, wander_rms_m=1e-3), np.random.default_rng(5))
    assert not np.array_equal(wandering, with_field)


def test_a_bad_target_and_a_bad_band_are_refused():
    with pytest.raises(InvalidInputError, match="5 positive band RMS values"):
        calibrate([1.0, 0.5], LEGACY, VIA)
    with pytest.raises(InvalidInputError, match="wander_band_hz must satisfy"):
        HandMotionModel(wander_band_hz=(4.0, 1.0))


def _case_naming(tmp_path: Path, hand: str, motion: str = "") -> Path:
    raw = resources.files("lfd_sim.cases").joinpath("case1_conveyor.toml").read_text()
    raw = raw.replace('id = "case1_conveyor"', 'id = "case1-hand"', 1)
    raw = raw.replace("[demos]\n", f'[demos]\nhand = "{hand}"\n', 1)
    path = tmp_path / "case1-hand.toml"
    path.write_text(raw + (f"\n[demos.motion]\n{motion}\n" if motion else ""))
    return path


def test_a_case_names_a_hand_file_by_path_or_by_shipped_name(tmp_path):
    assert "ur5e-kinesthetic-2020" in shipped_hands()
    text = resources.files("lfd_sim.cases").joinpath("hands", "ur5e-kinesthetic-2020.toml")
    shipped = tomllib.loads(text.read_text())["demos"]["motion"]
    by_name = load_case(str(_case_naming(tmp_path, "ur5e-kinesthetic-2020")))
    assert by_name.demos.motion.wander_rms_m == shipped["wander_rms_m"] > 0
    (tmp_path / "hands").mkdir()
    (tmp_path / "hands" / "mine.toml").write_text(text.read_text())
    by_path = load_case(str(_case_naming(tmp_path, "hands/mine.toml")))
    assert by_path.demos.motion == by_name.demos.motion
    assert by_path.content_hash == by_name.content_hash != CASE.content_hash
    # The case's own motion keys replace the file's; the hash follows the values.
    own = load_case(str(_case_naming(tmp_path, "hands/mine.toml", "tremor_rms_m = 0.001")))
    assert own.demos.motion.tremor_rms_m == 0.001 and own.content_hash != by_path.content_hash
    (tmp_path / "hands" / "mine.toml").write_text(text.read_text().replace("0.4", "0.5"))
    changed = load_case(str(_case_naming(tmp_path, "hands/mine.toml")))
    assert changed.content_hash != by_path.content_hash  # a changed hand file, a changed case


def test_every_shipped_case_has_the_calibrated_hand_unless_it_names_another(tmp_path):
    calibrated = shipped_motion(DEFAULT_HAND)
    for case_id in shipped_cases():
        motion = load_case(case_id).demos.motion
        # Case 3 holds its routes tighter (its own via jitter); the hand is the default.
        assert replace(motion, via_jitter_m=calibrated.via_jitter_m) == calibrated, case_id
    # lfd-sim 0.2's hand is the model's own defaults, by name.
    assert shipped_motion(LEGACY_HAND) == HandMotionModel()
    legacy = load_case(str(_case_naming(tmp_path, LEGACY_HAND)))
    assert legacy.demos.motion == HandMotionModel()


@pytest.mark.parametrize(
    ("hand", "message"),
    [
        ("ur5e-kinesthetic-2002", r"unknown hand 'ur5e-kinesthetic-2002'.*did you mean"),
        ("nowhere.toml", r"cannot read hand file 'nowhere.toml'"),
    ],
)
def test_a_bad_hand_is_a_case_file_error(tmp_path, hand, message):
    with pytest.raises(CaseFileError, match=message):
        load_case(str(_case_naming(tmp_path, hand)))


def test_a_hand_file_with_unknown_keys_is_refused(tmp_path):
    (tmp_path / "bad.toml").write_text("[demos.motion]\ntremor_rms = 0.001\n")
    with pytest.raises(CaseFileError, match=r"unknown key\(s\) \['tremor_rms'\]"):
        load_case(str(_case_naming(tmp_path, "bad.toml")))


def test_the_command_writes_a_hand_file_that_recovers_a_synthesised_hand(tmp_path):
    true = replace(LEGACY, wander_rms_m=8e-4, tremor_rms_m=4e-5, sensor_noise_m=3e-5)
    _, raw = synthetic_demonstrations(VIA, 12, 2, model=true)
    arrays = {}
    for i, r in enumerate(raw):
        arrays[f"raw_{i}"], arrays[f"times_{i}"] = r, np.arange(len(r)) / true.sample_rate_hz
    np.savez(tmp_path / "rec.npz", **arrays)
    out = tmp_path / "hand.toml"

    def calibrate_command(target: Path) -> subprocess.CompletedProcess:
        argv = ["demos", "calibrate", str(tmp_path / "rec.npz"), "--out", str(target)]
        return subprocess.run(
            [sys.executable, "-m", "lfd_sim.cli", *argv], capture_output=True, text=True
        )

    done = calibrate_command(out)
    assert done.returncode == 0, done.stderr
    assert "| 8-12 Hz |" in done.stdout and "misfit" in done.stdout
    motion = tomllib.loads(out.read_text())["demos"]["motion"]
    # What the spectrum identifies comes back (the tremor and the sensor noise, each
    # dominating a band of its own) and the spectrum is reproduced; the wander and the
    # jerks share 1-4 Hz, where they can trade places (see the parametrised test).
    assert motion["tremor_rms_m"] == pytest.approx(4e-5, rel=0.2)
    assert motion["sensor_noise_m"] == pytest.approx(3e-5, rel=0.2)
    misfit = float(re.search(r"misfit ([0-9.]+)", done.stdout).group(1))
    assert misfit < 0.05
    # The timing: 5 s motions of the truth's route, no idle.
    assert motion["idle_before_s"] < 0.3 and motion["idle_after_s"] < 0.3
    assert HandMotionModel(**{k: tuple(v) if isinstance(v, list) else v for k, v in motion.items()})
    bad = calibrate_command(tmp_path / "hand.json")
    assert bad.returncode == 2 and "must end in .toml" in bad.stderr


@pytest.mark.skipif(not REAL.exists(), reason="the real recordings are not beside this clone")
def test_calibrating_on_the_2020_recordings_reproduces_the_shipped_hand(tmp_path):
    out = tmp_path / "hand.toml"
    subprocess.run(
        [sys.executable, "-m", "lfd_sim.cli", "demos", "calibrate", str(REAL), "--out", str(out)],
        check=True,
        capture_output=True,
    )
    text = resources.files("lfd_sim.cases").joinpath("hands", "ur5e-kinesthetic-2020.toml")
    shipped = tomllib.loads(text.read_text())["demos"]["motion"]
    again = tomllib.loads(out.read_text())["demos"]["motion"]
    assert again.keys() == shipped.keys()
    for key, value in shipped.items():
        assert again[key] == pytest.approx(value, rel=1e-6), key
    # And the statistics it was fitted on, which the report prints beside the simulated.
    table = tomllib.loads(out.read_text())["recordings"]
    for key, values in recorded_statistics().items():
        assert values == pytest.approx(tuple(table[key])), key


def test_demos_without_a_case_or_calibrate_without_files_is_a_one_line_error(capsys, tmp_path):
    from lfd_sim.cli import main

    assert main(["demos", "--out", str(tmp_path / "d")]) == 2
    assert "lfd-sim demos needs --case" in capsys.readouterr().err
    assert main(["demos", "calibrate", "--out", str(tmp_path / "h.toml")]) == 2
    assert "needs recording files" in capsys.readouterr().err
    missing = str(tmp_path / "none.npz")
    assert main(["demos", "calibrate", missing, "--out", str(tmp_path / "h.toml")]) == 2
    assert "no such recording file" in capsys.readouterr().err


def test_the_timing_calibration_recovers_a_synthesised_pace_and_idle_time():
    # A real arm's kind of recording (little tremor and sensor noise): the smoothed speed
    # the idle rule reads is the motion's (the legacy hand's 0.2 mm of white sensor noise
    # would cross the 1 cm/s threshold inside the idle time).
    quiet = replace(LEGACY, tremor_rms_m=4e-5, sensor_noise_m=3e-5)
    true = replace(quiet, pace_s_per_m=3.0, idle_before_s=1.0, idle_after_s=4.0)
    _, raw = synthetic_demonstrations(VIA, 32, 4, model=true)
    stats = medians([measure_recording(np.arange(len(r)) / 100.0, r) for r in raw])
    timed = calibrate_timing([stats[n][0] for n in TIMING_TARGETS], quiet, VIA)
    # The whole calibration reads neither the base's amplitudes nor its timing.
    whole = calibrate_hand(stats, quiet, VIA, draws=6)
    assert (
        calibrate_hand(
            stats, replace(quiet, jerk_amplitude_m=0.0, idle_after_s=9.0), VIA, draws=6
        ).model
        == whole.model
    )
    # Within 10 % (pace: the median of 32 motions of +-15 % durations moves by ~5 % from
    # one set of draws to another) and 0.1 s (idle): the draws differ from the calibration's.
    assert timed.pace_s_per_m == pytest.approx(3.0, rel=0.1)
    assert timed.idle_before_s == pytest.approx(1.0, abs=0.1)
    assert timed.idle_after_s == pytest.approx(4.0, abs=0.1)
    # Nothing else moves; a bad target is refused.
    assert replace(timed, pace_s_per_m=0.0, idle_before_s=0.0, idle_after_s=0.0) == quiet
    with pytest.raises(InvalidInputError, match="timing targets"):
        calibrate_timing([0.0, 1.0, 1.0], LEGACY, VIA)


def test_every_shipped_case_records_demonstrations_like_the_real_arm():
    # The bar, on the statistics the default hand was fitted to (its
    # [recordings] table): within 2 x in every band from 1 to 12 Hz and 1.5 x in peak
    # speed, on every shipped case's seed-0 recordings through the simulated arm.
    from lfd_sim.bench.cell_demos import record_demos

    real = recorded_statistics()
    for case_id in shipped_cases():
        demos = record_demos(load_case(case_id), 0)
        sim = medians(
            [measure_recording(t, r) for r, t in zip(demos.raw, demos.times, strict=True)]
        )
        for band in ((1.0, 4.0), (4.0, 8.0), (8.0, 12.0)):
            key = f"band_{band[0]:g}_{band[1]:g}_mm"
            assert 0.5 < sim[key][0] / real[key][0] < 2.0, (case_id, key)
        assert 1 / 1.5 < sim["peak_speed_m_s"][0] / real["peak_speed_m_s"][0] < 1.5, case_id
