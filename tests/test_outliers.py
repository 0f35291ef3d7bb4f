"""Failed or hesitant attempts among the demonstrations (the ``outlier`` axis): each kind
does what it says, and the sound demonstrations are those of the clean set, bit for bit."""

from __future__ import annotations

import numpy as np
import pytest

from lfd_sim.bench.cell_demos import record_demos, record_heldout
from lfd_sim.errors import CaseFileError, InvalidInputError
from lfd_sim.learning.data.synthetic import (
    HESITATION_S,
    OUTLIER_KINDS,
    OVERSHOOT_M,
    HandMotionModel,
    hand_path,
)
from lfd_sim.sim import load_case
from lfd_sim.task.spec import demonstration_hash

CASE = "case1_conveyor"


def test_the_sound_demonstrations_are_the_clean_sets_and_the_held_out_ones_unchanged():
    clean = record_demos(load_case(CASE), 1)
    mixed = record_demos(load_case(f"{CASE}@outlier=3"), 1)
    for a, b in zip(clean.raw[:2], mixed.raw[:2], strict=True):
        assert np.array_equal(a, b)
    for a, b in zip(clean.raw[2:], mixed.raw[2:], strict=True):
        assert a.shape != b.shape or not np.array_equal(a, b)
    held = [record_heldout(load_case(c), 1) for c in (CASE, f"{CASE}@outlier=3")]
    assert all(np.array_equal(a, b) for a, b in zip(held[0].raw, held[1].raw, strict=True))
    assert demonstration_hash(load_case(CASE)) != demonstration_hash(load_case(f"{CASE}@outlier=3"))


def _attempt(kind: str | None) -> tuple[np.ndarray, np.ndarray]:
    via = np.array(load_case(CASE).demos.via)
    model = HandMotionModel(tremor_rms_m=0.0, jerk_amplitude_m=0.0)  # the route alone
    times, path, _ = hand_path(via, model, np.random.default_rng(3), kind)
    return times, path


def test_each_kind_of_attempt_does_what_it_says():
    via = np.array(load_case(CASE).demos.via)
    times, _ = _attempt(None)
    # A hesitant attempt stops midway for HESITATION_S: that much longer, a still stretch.
    t_h, hesitant = _attempt("hesitation")
    assert t_h[-1] - times[-1] == pytest.approx(HESITATION_S, abs=0.02)
    speed = np.linalg.norm(np.diff(hesitant, axis=0), axis=1) * 100.0
    still = np.flatnonzero(speed < 1e-9)
    assert len(still) >= 0.95 * HESITATION_S * 100 and 0.2 < still.mean() / len(speed) < 0.8
    # An overshoot passes the release along its approach by OVERSHOOT_M, and returns.
    _, over = _attempt("overshoot")
    approach = (via[-1] - via[-2]) / np.linalg.norm(via[-1] - via[-2])
    beyond = np.max((over - via[-1]) @ approach)
    assert beyond == pytest.approx(OVERSHOOT_M, rel=0.2)
    np.testing.assert_allclose(over[-1], via[-1], atol=1e-9)
    # A second grasp: off towards the first via-point, back to the pick, then the route.
    _, again = _attempt("regrasp")
    away = np.linalg.norm(again - via[0], axis=1)
    off = int(np.flatnonzero(away > 0.02)[0])
    returned = np.flatnonzero(away[off:] < 0.005)
    assert returned.size and away[off + returned[0] :].max() > 0.2  # then the whole route
    assert OUTLIER_KINDS == ("hesitation", "overshoot", "regrasp")
    with pytest.raises(InvalidInputError, match="outlier must be one of"):
        _attempt("stumble")


def test_a_set_needs_a_sound_demonstration():
    with pytest.raises(CaseFileError, match=r"fewer than demos\.n"):
        load_case(f"{CASE}@outlier=5")
    assert load_case(f"{CASE}@outlier=4").demos.outliers == 4
