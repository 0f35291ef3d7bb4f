"""Headless video: frames of every case show the robot, clips are real time and read back,
the clip inside a recording sits on its simulated times, Gymnasium renders, and a
machine without OpenGL gets one line that names what to install."""

from __future__ import annotations

import os
import subprocess
import sys

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from lfd_sim.bench import METHODS
from lfd_sim.bench.runner import trace_cell
from lfd_sim.errors import InvalidInputError, RenderError
from lfd_sim.render.frames import (
    FrameRenderer,
    RenderOptions,
    annotate,
    case_camera,
    frame_steps,
)
from lfd_sim.sim import load_case, shipped_cases
from lfd_sim.sim.physics import CellSim
from lfd_sim.sim.scene import HOME_Q, ROBOT_PREFIX, build_cell
from lfd_sim.task.case import parse_case

LFD = [sys.executable, "-m", "lfd_sim.cli"]
# The commands' subprocesses choose the GL platform themselves, as on a user's machine
# (the tests' own MUJOCO_GL, set by conftest, would hide a command that imports MuJoCo
# before choosing).
AS_A_USER = {k: v for k, v in os.environ.items() if k not in ("MUJOCO_GL", "PYOPENGL_PLATFORM")}
SMALL = RenderOptions(width=160, height=120)


def _gl_or_skip() -> None:
    try:
        FrameRenderer(build_cell(load_case("case1_conveyor")), SMALL).close()
    except RenderError as exc:
        pytest.skip(f"no offscreen OpenGL platform on this machine: {exc}")


@pytest.fixture(scope="module")
def traced():
    _gl_or_skip()
    return trace_cell(load_case("case2_obstacles"), 0, METHODS["bic"])


@pytest.mark.parametrize("case_id", shipped_cases())
def test_every_case_renders_a_frame_in_which_the_robot_is_seen(case_id):
    _gl_or_skip()
    cell = build_cell(load_case(case_id))
    home = CellSim(cell)
    home.reset(HOME_Q, np.array(cell.case.demos.via[0]))
    qpos = home.data.qpos.copy()
    with FrameRenderer(cell, RenderOptions(width=320, height=240)) as renderer:
        frame = renderer.frame(qpos)
        ids = renderer.segmentation(qpos)
    model = cell.model
    robot = [
        g
        for g in range(model.ngeom)
        if model.body(int(model.geom_bodyid[g])).name.startswith(ROBOT_PREFIX)
    ]
    mask = np.isin(ids, robot)
    assert frame.shape == (240, 320, 3) and frame.dtype == np.uint8
    # The case's camera sees the arm (at least 2 % of the frame) ...
    assert mask.mean() > 0.02
    # ... and its pixels differ from the rest: the frame is not blank or one colour.
    robot_colour = frame[mask].astype(float).mean(axis=0)
    rest_colour = frame[~mask].astype(float).mean(axis=0)
    assert np.abs(robot_colour - rest_colour).max() > 10
    assert frame.std() > 10


def test_a_camera_is_presentation_not_content():
    raw = {
        "id": "cam",
        "description": "d",
        "demos": {"via": [[0.45, -0.3, 0.07], [0.2, 0.2, 0.3], [-0.05, 0.5, 0.16]]},
    }
    plain = parse_case(raw)
    framed = parse_case(raw | {"camera": {"lookat": [0, 0, 0.2], "distance": 2.0}})
    # A camera changes no result: same hash, so results, baselines and caches stay valid.
    assert framed.content_hash == plain.content_hash
    assert case_camera(framed).distance == 2.0 and case_camera(framed).azimuth == 120.0
    assert case_camera(plain).lookat != case_camera(framed).lookat
    for bad, match in (
        ({"distance": -1.0}, "camera.distance"),
        ({"zoom": 2.0}, "unknown key"),
        ({"elevation": 120.0}, "camera.elevation"),
    ):
        with pytest.raises(InvalidInputError, match=match):
            parse_case(raw | {"camera": bad})


def test_the_shipped_cases_name_their_cameras():
    for case_id in shipped_cases():
        assert load_case(case_id).camera is not None, case_id


@given(
    st.integers(2, 400),
    st.floats(0.001, 0.05),
    st.sampled_from([10.0, 24.0, 30.0, 60.0]),
)
def test_frame_k_shows_the_last_step_at_or_before_k_over_fps(n, dt, fps):
    times = 0.01 + dt * np.arange(n)
    steps = frame_steps(times, fps)
    at = times[0] + np.arange(len(steps)) / fps
    assert np.all(times[steps] <= at + 1e-9)
    later = np.minimum(steps + 1, n - 1)
    assert np.all((later == steps) | (times[later] > at + 1e-9))
    # Real time: the clip lasts as long as the episode, to within one frame.
    assert abs(len(steps) / fps - (times[-1] - times[0])) <= 1.0 / fps + 1e-9


def test_an_mp4_reads_back_with_its_frame_count_size_and_rate(tmp_path):
    from lfd_sim.viz.video import read_video, write_mp4

    rng = np.random.default_rng(0)
    frames = [rng.integers(0, 255, (48, 64, 3), dtype=np.uint8) for _ in range(45)]
    info = write_mp4(iter(frames), tmp_path / "x.mp4", fps=30.0)
    assert (info.n_frames, info.width, info.height) == (45, 64, 48)
    assert read_video(tmp_path / "x.mp4") == (45, 64, 48, 30.0)
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".")]  # no temporary left
    with pytest.raises(InvalidInputError, match=r"\.mp4"):
        write_mp4(iter(frames), tmp_path / "x.avi", fps=30.0)
    with pytest.raises(InvalidInputError, match="not 64x48"):
        write_mp4(iter([frames[0], frames[0][:32]]), tmp_path / "y.mp4", fps=30.0)
    assert not (tmp_path / "y.mp4").exists()


def test_a_cell_video_is_real_time_and_shows_the_outcome_at_the_end(traced, tmp_path):
    from lfd_sim.viz.video import cell_video, read_video

    result, trace = traced
    info = cell_video(trace, result, tmp_path / "c2.mp4", SMALL)
    times = trace.outcome.times
    assert info.n_frames == len(frame_steps(times, 30.0))
    assert abs(info.n_frames / 30.0 - (times[-1] - times[0])) < 1 / 30.0 + 1e-9
    assert read_video(info.path)[:3] == (info.n_frames, 160, 120)


def test_the_overlays_and_the_outcome_are_drawn(traced):
    from lfd_sim.viz.video import trace_overlay

    result, trace = traced
    overlay = trace_overlay(trace, result)
    assert overlay.outcome == "success" and overlay.cut_in_m is not None
    q = trace.outcome.qpos[0]
    with FrameRenderer(trace.cell, SMALL) as renderer:
        bare = renderer.frame(q)
        drawn = renderer.frame(q, overlay)
    assert (np.abs(bare.astype(int) - drawn.astype(int)).max(axis=2) > 30).sum() > 50
    labelled = annotate(bare, "caption", "collision: contact a / b")
    assert labelled.shape == bare.shape and not np.array_equal(labelled, bare)


def test_the_recording_holds_the_clip_on_sim_time(traced, tmp_path):
    from test_viz import RERUN, read_columns

    from lfd_sim.viz import record_cell
    from lfd_sim.viz.recorder import VIDEO_ENTITY
    from lfd_sim.viz.video import cell_video

    result, trace = traced
    info = cell_video(trace, result, tmp_path / "c.mp4", SMALL)
    path = record_cell(trace, result, tmp_path / "c.rrd", video=info.path.read_bytes())
    cols = read_columns(path)[f"/{VIDEO_ENTITY}"]
    blob = [b for b in cols["AssetVideo:blob"] if b is not None]
    assert len(blob) == 1 and bytes(blob[0][0]) == info.path.read_bytes()
    stamps = [s[0] for s in cols["VideoFrameReference:timestamp"] if s is not None]
    sim_ns = [t for t in cols["sim_time"] if t is not None]
    assert len(stamps) == info.n_frames
    t0_ns = round(trace.outcome.times[0] * 1e9)
    # Frame k sits at the simulated time it shows: the episode's start + k / fps.
    np.testing.assert_allclose(np.array(sim_ns) - t0_ns, stamps, atol=1_000)
    np.testing.assert_allclose(np.diff(stamps), 1e9 / 30.0, atol=1e6)
    verify = subprocess.run(
        [str(RERUN), "rrd", "verify", str(path)], capture_output=True, text=True, timeout=120
    )
    assert verify.returncode == 0, verify.stderr


def test_gymnasium_renders_the_episode_and_rendering_changes_no_outcome():
    import gymnasium as gym

    import lfd_sim.envs  # noqa: F401 (registers the environments)
    from lfd_sim.envs.path_task import RENDER_FPS, path_to_action

    _gl_or_skip()
    env = gym.make("LfdSim/PathTask-case1_conveyor-v0", render_mode="rgb_array")
    plain = gym.make("LfdSim/PathTask-case1_conveyor-v0")
    assert env.metadata["render_fps"] == RENDER_FPS
    obs, _ = env.reset(seed=0)
    plain.reset(seed=0)
    first = env.render()
    assert first.shape == (480, 640, 3)
    mean = obs["demos"].mean(axis=0)
    path = np.vstack([obs["start"], mean[1:]])[np.linspace(0, len(mean) - 1, 100).astype(int)]
    _, reward, _, _, info = env.step(path_to_action(path))
    _, reward_plain, _, _, info_plain = plain.step(path_to_action(path))
    assert (reward, info) == (reward_plain, info_plain)
    last = env.render()
    assert last.shape == (480, 640, 3) and not np.array_equal(first, last)
    env.close()
    from lfd_sim.envs import PathTaskEnv

    # (gym.make wraps "human" in its own HumanRendering; the environment refuses it.)
    with pytest.raises(InvalidInputError, match="render_mode"):
        PathTaskEnv("case1_conveyor", render_mode="human")


def test_the_video_command_films_methods_side_by_side(tmp_path):
    from lfd_sim.viz.video import read_video

    _gl_or_skip()
    out = tmp_path / "grid.mp4"
    done = subprocess.run(
        [*LFD, "video", "--case", "case1_conveyor", "--methods", "bic,dmp,lnk-bic"]
        + ["--seed", "0", "--video-size", "160x120", "--tail", "2", "--out", str(out)],
        env=AS_A_USER,
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert done.returncode == 0, done.stderr
    n, width, height, fps = read_video(out)
    # Three tiles in rows of two; one second before the carry and two after it.
    assert (width, height, fps) == (320, 240, 30.0)
    assert 85 <= n <= 95


def test_a_platform_that_cannot_render_is_one_line_before_any_work(tmp_path):
    env = {**os.environ, "MUJOCO_GL": "osmesa"}
    probe = subprocess.run(
        [sys.executable, "-c", "import mujoco; mujoco.GLContext(8, 8)"],
        env=env,
        capture_output=True,
    )
    if probe.returncode == 0:
        pytest.skip("OSMesa works on this machine: there is no failing platform to try")
    done = subprocess.run(
        [*LFD, "run", "--case", "case1_conveyor", "--video", str(tmp_path / "x.mp4")],
        env=env,
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert done.returncode == 2
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1 and "apt-get install" in lines[0] and "MUJOCO_GL=osmesa" in lines[0]
    assert done.stdout == ""  # refused before the cell ran


@pytest.mark.parametrize("with_rrd", [False, True])
def test_bench_films_the_seeds_it_is_asked_for(tmp_path, with_rrd):
    from test_viz import read_columns

    from lfd_sim.viz.recorder import VIDEO_ENTITY
    from lfd_sim.viz.video import read_video

    _gl_or_skip()
    rrd = ["--rrd", str(tmp_path / "rrd")] if with_rrd else []
    done = subprocess.run(
        [*LFD, "bench", "--case", "case1_conveyor", "--seeds", "2", "--methods", "dmp"]
        + ["--out", str(tmp_path / "r"), "--no-figure-data", "--workers", "1", *rrd]
        + ["--video", str(tmp_path / "v"), "--video-seeds", "1", "--video-size", "96x72"],
        env=AS_A_USER,
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert done.returncode == 0, done.stderr
    assert [p.name for p in (tmp_path / "v").iterdir()] == ["case1_conveyor__dmp__seed1.mp4"]
    assert read_video(tmp_path / "v" / "case1_conveyor__dmp__seed1.mp4")[1:3] == (96, 72)
    if with_rrd:  # the filmed cell's recording holds its clip, the other's none
        holds = {
            p.name: f"/{VIDEO_ENTITY}" in read_columns(p) for p in (tmp_path / "rrd").iterdir()
        }
        assert holds == {
            "case1_conveyor__dmp__seed0.rrd": False,
            "case1_conveyor__dmp__seed1.rrd": True,
        }
