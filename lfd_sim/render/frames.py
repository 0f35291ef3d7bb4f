"""Frames of a cell rendered offscreen from recorded states, with the learning drawn in.

A frame is the cell's model posed at a recorded ``qpos`` (forward kinematics, no
physics step: the video shows what the simulation did, it does not simulate again),
seen from the case's camera, with the learned carry path, the demonstrations and the
cut-in point added to MuJoCo's scene as decor geoms, and text burnt in with Pillow.

The OpenGL platform must be chosen before MuJoCo is imported (:mod:`lfd_sim.render.gl`);
where none works, :class:`FrameRenderer` raises :class:`~lfd_sim.errors.RenderError`
naming what to install.

Cost on a 2-core machine without a GPU (EGL on Mesa's llvmpipe), 640x480, overlays
drawn: about 12 ms a frame with the defaults below (no multisampling, no shadows), about
29 ms with a 1024-pixel shadow map, about 85 ms at the scenes' own quality (4x
multisampling, 4096-pixel shadows). ``lfd-sim perf video`` measures them.
"""

from __future__ import annotations

import itertools
import os
from collections.abc import Iterator
from dataclasses import dataclass

import mujoco
import numpy as np
from PIL import Image, ImageDraw, ImageFont

from lfd_sim.errors import InvalidInputError, RenderError
from lfd_sim.render.gl import INSTALL_HINT
from lfd_sim.sim.episode import EpisodeOutcome
from lfd_sim.sim.scene import Cell
from lfd_sim.sim.tracker import TCP_SITE
from lfd_sim.task.spec import CameraSpec, CaseSpec

#: Colours (RGBA, 0-1) of the overlays: the learned path, the demonstrations (faint),
#: the cut-in point.
PATH_RGBA = np.array([1.0, 0.8, 0.0, 1.0], dtype=np.float32)
DEMO_RGBA = np.array([0.15, 0.35, 1.0, 0.35], dtype=np.float32)
CUT_IN_RGBA = np.array([0.85, 0.1, 0.85, 1.0], dtype=np.float32)
# Lines, not capsules: 120 capsule segments (meshed, and drawn again for the shadow
# map) cost ~40 ms a frame on llvmpipe, lines well under 1 ms.
PATH_LINE_PX = 5.0
DEMO_LINE_PX = 2.0
CUT_IN_RADIUS_M = 0.012
#: Segments drawn per path and per demonstration (resampled; more adds cost, not shape).
MAX_PATH_SEGMENTS = 80
MAX_DEMO_SEGMENTS = 24
#: How long the outcome stays on screen at the end of a clip, in [s].
OUTCOME_HOLD_S = 1.5


@dataclass(frozen=True)
class RenderOptions:
    """How frames are rendered; the defaults cost about 12 ms a 640x480 frame on a CPU.

    Attributes:
        width: Frame width, in pixels.
        height: Frame height, in pixels.
        fps: Frames per second of simulated time (real-time playback).
        multisamples: MSAA samples (``vis.quality.offsamples``); 0 is cheapest.
        shadow_size: Shadow map size in pixels; 0 (the default) turns shadows off. The
            shadow pass draws the scene twice: 1024 costs ~21 ms a bare frame on
            llvmpipe against ~6 ms without.
        follow_tcp: Point the camera at the tcp in every frame instead of the fixed
            look-at point of the case's camera.
    """

    width: int = 640
    height: int = 480
    fps: float = 30.0
    multisamples: int = 0
    shadow_size: int = 0
    follow_tcp: bool = False

    def __post_init__(self) -> None:
        if not (16 <= self.width <= 4096 and 16 <= self.height <= 4096):
            raise InvalidInputError(
                f"frame size must be 16..4096 pixels a side, got {self.width}x{self.height}"
            )
        if not 1.0 <= self.fps <= 240.0:
            raise InvalidInputError(f"fps must be in [1, 240], got {self.fps}")
        if self.multisamples not in (0, 2, 4, 8):
            raise InvalidInputError(f"multisamples must be 0, 2, 4 or 8, got {self.multisamples}")
        if self.shadow_size < 0:
            raise InvalidInputError(f"shadow_size must be >= 0, got {self.shadow_size}")


@dataclass(frozen=True)
class Overlay:
    """What is drawn into the scene besides the cell.

    Attributes:
        path_m: The commanded carry path, (N, 3), in [m].
        demos_m: The demonstrations, (n, T, 3), in [m], drawn faint.
        cut_in_m: The cut-in point, (3,), in [m].
        caption: Text in the top-left corner of every frame (case, seed, method).
        outcome: Text shown over the last :data:`OUTCOME_HOLD_S` of the clip, e.g.
            ``"collision: contact ur5e/wrist_3 / obstacle_person"``.
    """

    path_m: np.ndarray | None = None
    demos_m: np.ndarray | None = None
    cut_in_m: np.ndarray | None = None
    caption: str = ""
    outcome: str = ""


def default_camera(case: CaseSpec) -> CameraSpec:
    """A fixed camera that shows the pick, the obstacles and the box of any case.

    It looks at the centre of the bounding box of the demonstrated via-points, the box
    and the obstacles' upper parts, from above the conveyor's side (azimuth 120 deg,
    50 deg down: a standing person proxy then hides little), far enough for that box to
    fill about 80 % of the frame's height at MuJoCo's default 45 deg field of view.
    """
    points = [np.asarray(v, dtype=np.float64) for v in case.demos.via]
    points.append(np.asarray(case.box.pos, dtype=np.float64))
    for obstacle in case.obstacles:
        top = np.asarray(obstacle.pos, dtype=np.float64).copy()
        if obstacle.kind == "human":  # pos is the feet: frame the torso near the table
            top[2] = 0.3
        points.append(top)
    cloud = np.stack(points)
    low, high = cloud.min(axis=0), cloud.max(axis=0)
    radius = float(np.linalg.norm(high - low) / 2.0)
    distance = max(1.0, float(radius / np.tan(np.radians(22.5)) / 0.8))
    centre = (low + high) / 2.0
    return CameraSpec(
        lookat=tuple(float(v) for v in centre),
        distance=round(distance, 3),
        azimuth=120.0,
        elevation=-50.0,
    )


def case_camera(case: CaseSpec) -> CameraSpec:
    """The case's own ``[camera]`` if it names one, else :func:`default_camera`."""
    return case.camera if case.camera is not None else default_camera(case)


def _resampled(points: np.ndarray, n: int) -> np.ndarray:
    """At most n + 1 points of a polyline, evenly in index (first and last kept)."""
    if len(points) <= n + 1:
        return points
    return points[np.linspace(0, len(points) - 1, n + 1).round().astype(int)]


class FrameRenderer:
    """Renders a cell posed at recorded states.

    Args:
        cell: The compiled case (its model's visual quality is set to ``options``).
        options: Size, rate and cost of the frames.
        camera: The camera, by default the case's (:func:`case_camera`).

    Raises:
        RenderError: no OpenGL context can be made (the message names what to install).
    """

    def __init__(
        self,
        cell: Cell,
        options: RenderOptions | None = None,
        camera: CameraSpec | None = None,
    ) -> None:
        self.options = options or RenderOptions()
        self.cell = cell
        # NOTE: a private copy of the model: the visual quality settings must not leak
        # into the physics model that a cache of compiled cells shares with the runner.
        model = mujoco.MjModel.from_xml_string(cell.xml) if cell.xml else cell.model
        vis = model.vis
        vis.global_.offwidth = max(int(vis.global_.offwidth), self.options.width)
        vis.global_.offheight = max(int(vis.global_.offheight), self.options.height)
        vis.quality.offsamples = self.options.multisamples
        if self.options.shadow_size:
            vis.quality.shadowsize = self.options.shadow_size
        self.model = model
        try:
            self._renderer = mujoco.Renderer(model, self.options.height, self.options.width)
        except Exception as exc:  # each GL platform fails in its own words
            first = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
            platform = os.environ.get("MUJOCO_GL", "glfw (MUJOCO_GL unset)")
            raise RenderError(
                f"cannot render offscreen with MUJOCO_GL={platform}: {first[:200]}; {INSTALL_HINT}"
            ) from None
        self._data = mujoco.MjData(model)
        self._camera = mujoco.MjvCamera()
        spec = camera or case_camera(cell.case)
        self._camera.type = mujoco.mjtCamera.mjCAMERA_FREE
        self._camera.lookat[:] = spec.lookat
        self._camera.distance = spec.distance
        self._camera.azimuth = spec.azimuth
        self._camera.elevation = spec.elevation
        self._options = mujoco.MjvOption()
        # Scene flags switched off in every frame (shadows when the map size is 0).
        self._scene_flags_off: tuple[int, ...] = (
            () if self.options.shadow_size else (int(mujoco.mjtRndFlag.mjRND_SHADOW),)
        )
        self._tcp = model.site(TCP_SITE).id

    def __enter__(self) -> FrameRenderer:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def close(self) -> None:
        """Free the OpenGL context."""
        self._renderer.close()

    def pose(self, qpos: np.ndarray) -> None:
        """Set the cell to ``qpos`` (nq,) and compute its kinematics (no dynamics)."""
        self._data.qpos[:] = qpos
        mujoco.mj_kinematics(self.model, self._data)
        mujoco.mj_camlight(self.model, self._data)

    def frame(self, qpos: np.ndarray, overlay: Overlay | None = None) -> np.ndarray:
        """The cell at ``qpos`` (nq,) with ``overlay`` drawn in: (height, width, 3) uint8."""
        self.pose(qpos)
        if self.options.follow_tcp:
            self._camera.lookat[:] = self._data.site_xpos[self._tcp]
        self._renderer.update_scene(self._data, self._camera, self._options)
        for flag in self._scene_flags_off:
            self._renderer.scene.flags[flag] = 0
        if overlay is not None:
            self._draw(overlay)
        return self._renderer.render()

    def segmentation(self, qpos: np.ndarray) -> np.ndarray:
        """Which geom each pixel shows at ``qpos``: (height, width) geom ids, -1 for none."""
        self.pose(qpos)
        self._renderer.enable_segmentation_rendering()
        try:
            self._renderer.update_scene(self._data, self._camera, self._options)
            seg = self._renderer.render()  # (H, W, 2): object id, object type
        finally:
            self._renderer.disable_segmentation_rendering()
        ids = seg[:, :, 0].astype(np.int64)
        ids[seg[:, :, 1] != mujoco.mjtObj.mjOBJ_GEOM] = -1
        return ids

    # -- overlays ------------------------------------------------------------------------

    def _geom(self) -> mujoco.MjvGeom | None:
        scene = self._renderer.scene
        if scene.ngeom >= scene.maxgeom:
            return None  # the scene is full: drop decor rather than fail the video
        geom = scene.geoms[scene.ngeom]
        scene.ngeom += 1
        return geom

    def _segments(self, points: np.ndarray, kind: int, width: float, rgba: np.ndarray) -> None:
        eye = np.eye(3).reshape(-1)
        zero = np.zeros(3)
        for a, b in itertools.pairwise(points):
            geom = self._geom()
            if geom is None:
                return
            mujoco.mjv_initGeom(geom, kind, zero, zero, eye, rgba)
            mujoco.mjv_connector(geom, kind, width, a, b)

    def _draw(self, overlay: Overlay) -> None:
        if overlay.demos_m is not None:
            for demo in overlay.demos_m:
                self._segments(
                    _resampled(np.asarray(demo, dtype=np.float64), MAX_DEMO_SEGMENTS),
                    mujoco.mjtGeom.mjGEOM_LINE,
                    DEMO_LINE_PX,
                    DEMO_RGBA,
                )
        if overlay.path_m is not None:
            self._segments(
                _resampled(np.asarray(overlay.path_m, dtype=np.float64), MAX_PATH_SEGMENTS),
                mujoco.mjtGeom.mjGEOM_LINE,
                PATH_LINE_PX,
                PATH_RGBA,
            )
        if overlay.cut_in_m is not None and (geom := self._geom()) is not None:
            size = np.full(3, CUT_IN_RADIUS_M)
            point = np.asarray(overlay.cut_in_m, dtype=np.float64)
            mujoco.mjv_initGeom(
                geom, mujoco.mjtGeom.mjGEOM_SPHERE, size, point, np.eye(3).reshape(-1), CUT_IN_RGBA
            )


def frame_steps(times: np.ndarray, fps: float, start_s: float | None = None) -> np.ndarray:
    """The recorded step shown at each frame of a real-time clip.

    Args:
        times: Step times, (M,), in [s], increasing.
        fps: Frames per second.
        start_s: Simulated time of the first frame (default: the first step's).

    Returns:
        Step indices, (F,): frame k shows the last step at or before start + k / fps.
    """
    times = np.asarray(times, dtype=np.float64)
    if times.size == 0:
        return np.zeros(0, dtype=np.int64)
    t0 = float(times[0]) if start_s is None else float(start_s)
    n = int(np.floor((float(times[-1]) - t0) * fps + 1e-9)) + 1
    at = t0 + np.arange(max(n, 1)) / fps
    return np.clip(np.searchsorted(times, at + 1e-9, side="right") - 1, 0, times.size - 1)


def outcome_line(success: bool, reason: str | None, detail: str = "") -> str:
    """What a clip shows at its end: ``success`` or ``reason: detail`` (cut to 70
    characters; :func:`annotate` shortens it further to fit the frame)."""
    if success:
        return "success"
    return (f"{reason}: {detail}" if detail else f"{reason}")[:70]


def _font(size: int) -> ImageFont.FreeTypeFont | ImageFont.ImageFont:
    try:
        return ImageFont.load_default(size=size)
    except TypeError:  # Pillow < 10.1 has only the bitmap font
        return ImageFont.load_default()


def _fitted(
    draw: ImageDraw.ImageDraw,
    text: str,
    font: ImageFont.FreeTypeFont | ImageFont.ImageFont,
    width: float,
) -> str:
    """``text``, shortened with an ellipsis until it is at most ``width`` pixels wide."""
    if draw.textlength(text, font=font) <= width:
        return text
    while len(text) > 1 and draw.textlength(text + "…", font=font) > width:
        text = text[:-1]
    return text.rstrip(" :,") + "…"


def annotate(frame: np.ndarray, caption: str = "", outcome: str = "") -> np.ndarray:
    """``frame`` (H, W, 3) uint8 with the caption top-left and the outcome centred low,
    each on a dark band so that it reads on any background."""
    if not caption and not outcome:
        return frame
    image = Image.fromarray(frame)
    draw = ImageDraw.Draw(image, "RGBA")
    height = frame.shape[0]
    font = _font(max(10, height // 28))
    if caption:
        box = draw.textbbox((8, 6), caption, font=font)
        draw.rectangle((box[0] - 4, box[1] - 3, box[2] + 4, box[3] + 3), fill=(0, 0, 0, 150))
        draw.text((8, 6), caption, font=font, fill=(255, 255, 255, 255))
    if outcome:
        big = _font(max(12, height // 18))
        outcome = _fitted(draw, outcome, big, frame.shape[1] - 16)
        width = draw.textlength(outcome, font=big)
        x, y = max(4.0, (frame.shape[1] - width) / 2), height - height // 8
        box = draw.textbbox((x, y), outcome, font=big)
        colour = (120, 255, 120, 255) if outcome.startswith("success") else (255, 110, 110, 255)
        draw.rectangle((box[0] - 6, box[1] - 4, box[2] + 6, box[3] + 4), fill=(0, 0, 0, 170))
        draw.text((x, y), outcome, font=big, fill=colour)
    return np.asarray(image)


def episode_frames(
    renderer: FrameRenderer,
    outcome: EpisodeOutcome,
    overlay: Overlay | None = None,
    start_s: float | None = None,
    stop_s: float | None = None,
) -> Iterator[np.ndarray]:
    """The episode as a real-time clip at ``renderer.options.fps``, rendered lazily.

    Args:
        renderer: The renderer of the episode's cell.
        outcome: An episode recorded with ``record_bodies=True`` (it holds ``qpos``).
        overlay: What to draw in; its outcome text shows over the clip's last
            :data:`OUTCOME_HOLD_S`.
        start_s: Simulated time of the first frame (default: the episode's start).
        stop_s: Simulated time of the last frame (default: the episode's end).

    Raises:
        InvalidInputError: the outcome holds no recorded states.
    """
    if outcome.qpos is None or len(outcome.qpos) != len(outcome.times):
        raise InvalidInputError(
            "the episode holds no recorded states; run it with record_bodies=True (trace_cell does)"
        )
    steps = frame_steps(outcome.times, renderer.options.fps, start_s)
    if stop_s is not None:
        steps = steps[outcome.times[steps] <= stop_s + 1e-9]
    hold = int(round(OUTCOME_HOLD_S * renderer.options.fps))
    for k, step in enumerate(steps):
        image = renderer.frame(outcome.qpos[step], overlay)
        if overlay is not None:
            shown = overlay.outcome if k >= len(steps) - hold else ""
            image = annotate(image, overlay.caption, shown)
        yield image
