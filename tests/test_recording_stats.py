"""Recording statistics: closed forms on synthesised recordings (a minimum-jerk motion
with idle time and a known tremor), the three file layouts, and the command."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from lfd_sim.errors import InvalidInputError
from lfd_sim.learning.data.recording_stats import BANDS, measure_recording, medians
from lfd_sim.learning.data.recordings import read_recordings

RATE = 500.0
LENGTH_M, MOTION_S, BEFORE_S, AFTER_S = 0.8, 2.0, 1.0, 3.0
TREMOR_HZ, TREMOR_M = 10.0, 0.5e-3


def _recording(tremor_m: float = TREMOR_M, seed: int = 0) -> tuple[np.ndarray, np.ndarray]:
    """A straight minimum-jerk carry of 0.8 m in 2 s between 1 s and 3 s of rest, with a
    10 Hz tremor on y during the motion, sampled at 500 Hz with 1 % jitter of the steps."""
    rng = np.random.default_rng(seed)
    steps = 1.0 + 0.01 * rng.uniform(-1, 1, size=int((BEFORE_S + MOTION_S + AFTER_S) * RATE))
    t = np.concatenate([[0.0], np.cumsum(steps / RATE)])
    tau = np.clip((t - BEFORE_S) / MOTION_S, 0.0, 1.0)
    s = 10 * tau**3 - 15 * tau**4 + 6 * tau**5
    xyz = np.zeros((len(t), 3))
    xyz[:, 0] = LENGTH_M * s
    moving = (tau > 0) & (tau < 1)
    xyz[moving, 1] = tremor_m * np.sin(2 * np.pi * TREMOR_HZ * t[moving])
    return t, xyz


def test_a_synthesised_recording_gives_its_known_statistics():
    stats = measure_recording(*_recording())
    band = BANDS.index((8.0, 12.0))
    # A sine of amplitude A has RMS A / sqrt(2) = 0.354 mm; the other bands see (almost)
    # none of it.
    assert stats.band_rms_mm[band] == pytest.approx(TREMOR_M / np.sqrt(2) * 1e3, rel=0.08)
    assert stats.band_rms_mm[BANDS.index((12.0, 30.0))] < 0.1 * stats.band_rms_mm[band]
    # Minimum jerk: peak speed 1.875 L / T, mean / peak = 1 / 1.875 over the motion.
    assert stats.peak_speed_m_s == pytest.approx(1.875 * LENGTH_M / MOTION_S, rel=0.02)
    assert stats.mean_to_peak_speed == pytest.approx(1 / 1.875, rel=0.05)
    # The motion starts once the speed passes 1 cm/s (~0.06 s into the profile).
    assert stats.idle_before_s == pytest.approx(BEFORE_S, abs=0.1)
    assert stats.idle_after_s == pytest.approx(AFTER_S, abs=0.1)
    assert stats.duration_per_m_s == pytest.approx(MOTION_S / LENGTH_M, rel=0.08)
    assert stats.motion_share == pytest.approx(MOTION_S / (BEFORE_S + MOTION_S + AFTER_S), abs=0.03)
    # Over the whole recording, the rest dilutes the tremor by sqrt(motion share).
    whole = stats.band_rms_whole_mm[band]
    assert whole == pytest.approx(stats.band_rms_mm[band] * np.sqrt(stats.motion_share), rel=0.1)


def test_the_band_rms_scales_with_the_tremor_and_medians_summarise():
    small, large = (measure_recording(*_recording(a, seed=1)) for a in (0.2e-3, 0.8e-3))
    band = BANDS.index((8.0, 12.0))
    assert large.band_rms_mm[band] / small.band_rms_mm[band] == pytest.approx(4.0, rel=0.05)
    summary = medians([small, large])
    low, high = sorted((small.band_rms_mm[band], large.band_rms_mm[band]))
    assert summary["band_8_12_mm"] == (pytest.approx((low + high) / 2), low, high)


def test_bad_recordings_get_one_clear_error():
    t, xyz = _recording()
    with pytest.raises(InvalidInputError, match="cannot resolve"):
        measure_recording(t[::10], xyz[::10])  # 50 Hz
    with pytest.raises(InvalidInputError, match="increasing"):
        measure_recording(t[::-1], xyz)
    with pytest.raises(InvalidInputError, match="never moves"):
        measure_recording(t, np.zeros_like(xyz))
    with pytest.raises(InvalidInputError, match="no recordings"):
        medians([])


def test_the_three_file_layouts_read_alike(tmp_path):
    t, xyz = _recording()
    quaternion = np.tile([0.0, 0.0, 0.0, 1.0], (len(t), 1))
    np.savez(tmp_path / "tool.npz", a_t=t, a_tcp=np.hstack([xyz, quaternion]).astype(np.float32))
    np.savez(tmp_path / "demos.npz", raw_0=xyz, times_0=t)
    rows = ["demo,t,x,y,z"] + [
        ",".join(["a", *(repr(float(v)) for v in (ti, *p))]) for ti, p in zip(t, xyz, strict=True)
    ]
    (tmp_path / "demos.csv").write_text("\n".join(rows) + "\n")
    for name in ("tool.npz", "demos.npz", "demos.csv"):
        ((_, times, positions),) = read_recordings(tmp_path / name)
        assert np.array_equal(times, t)
        assert np.allclose(positions, xyz, atol=1e-7 if name == "tool.npz" else 0.0)
    (tmp_path / "other.npz").write_bytes((tmp_path / "tool.npz").read_bytes())
    np.savez(tmp_path / "empty.npz", x=np.zeros(3))
    with pytest.raises(InvalidInputError, match="holds no recordings"):
        read_recordings(tmp_path / "empty.npz")
    with pytest.raises(InvalidInputError, match=r"\.npz or \.csv"):
        read_recordings(tmp_path / "demos.txt")


def test_the_recordings_command_prints_the_table_and_json(tmp_path):
    t, xyz = _recording()
    np.savez(tmp_path / "demos.npz", raw_0=xyz, times_0=t)
    lfd = [sys.executable, "-m", "lfd_sim.cli", "recordings", str(tmp_path / "demos.npz")]
    done = subprocess.run([*lfd, "--json"], capture_output=True, text=True, check=True)
    medians_ = json.loads(done.stdout)["recordings"]
    assert medians_["peak_speed_m_s"][0] == pytest.approx(0.75, rel=0.02)
    table = subprocess.run(lfd, capture_output=True, text=True, check=True).stdout
    assert "| 8-12 Hz deviation RMS, motion [mm] | 0.3" in table
    missing = subprocess.run([*lfd[:-1], str(tmp_path / "no.npz")], capture_output=True, text=True)
    assert missing.returncode == 2 and "no such recording file" in missing.stderr


SHARED = Path(__file__).resolve().parents[2] / "shared" / "data" / "ur5e-kinesthetic-2020.npz"


@pytest.mark.skipif(not SHARED.exists(), reason="the real recordings are not on this machine")
def test_the_real_recordings_give_the_figures_the_docs_state():
    """DEFINITIONS states the medians over the ten real UR5e recordings: they hold."""
    real = medians([measure_recording(t, x) for _, t, x in read_recordings(SHARED)])
    stated = {
        "band_1_4_mm": 1.12,
        "band_4_8_mm": 0.223,
        "band_8_12_mm": 0.0423,
        "band_12_30_mm": 0.0333,
        "band_1_4_whole_mm": 0.61,
        "band_8_12_whole_mm": 0.0221,
        "peak_speed_m_s": 0.613,
        "motion_share": 0.289,
    }
    for key, value in stated.items():
        assert real[key][0] == pytest.approx(value, rel=0.01), key
