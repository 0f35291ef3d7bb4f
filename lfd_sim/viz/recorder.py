"""Recording a cell to a rerun ``.rrd`` (the only module that imports rerun).

Layout of the recording (world frame z up, SI units):

- ``world/static/*``: the cell's fixed geoms as rerun primitives (static);
- ``world/bodies/<body>``: each moving body's pose over ``sim_time``, its geoms below it;
- ``learning/demos/raw/<i>`` and ``learning/demos/resampled/<i>``: line strips;
- ``learning/noise_points``: the noise-enhanced points of the chosen index;
- ``learning/gmm/<criterion>``: ellipsoids (position part of each component, 1 sigma);
- ``learning/paths/<criterion>``: the path each criterion's own search chose;
- ``learning/adapted`` and ``learning/cut_in_point``: the cut-in;
- ``episode/tcp/target``, ``episode/tcp/actual``: points over ``sim_time``;
- ``episode/gripper_opening``, ``episode/error/{kinematic,physical}``,
  ``episode/clearance``: scalars over ``sim_time``; ``episode/outcome``: a text log;
- ``search/{value,best,temperature,i_mu,i_sigma,i_k}`` and ``search/phase`` over the
  ``search_step`` timeline.

Whole series go in with ``send_columns`` (one call per entity), never one ``log`` per
step. NOTE: MuJoCo quaternions are wxyz, rerun's are xyzw.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING

import mujoco
import numpy as np
import rerun as rr
import rerun.blueprint as rrb

from lfd_sim.bench.runner import CellTrace
from lfd_sim.errors import InvalidInputError
from lfd_sim.learning.path.geometry import min_clearance
from lfd_sim.results.episodes import EpisodeResult
from lfd_sim.task.obstacles import obstacle_primitives

if TYPE_CHECKING:
    from lfd_sim.bench.methods import Method
    from lfd_sim.render.frames import RenderOptions
    from lfd_sim.task.spec import CaseSpec

APP_ID = "lfd-sim"
SIM_TIME = "sim_time"
SEARCH_STEP = "search_step"
#: Where a recording holds the episode's clip (an AssetVideo and its frame references).
VIDEO_ENTITY = "episode/video"
CRITERION_COLOURS = {
    "bic": (220, 60, 60),
    "eudis": (240, 160, 30),
    "lnk-bic": (60, 160, 220),
    "ibe": (40, 180, 80),
}


def wxyz_to_xyzw(q: np.ndarray) -> np.ndarray:
    """MuJoCo (w, x, y, z) to rerun (x, y, z, w), any leading shape."""
    return np.concatenate([q[..., 1:], q[..., :1]], axis=-1)


def _rgba(model: mujoco.MjModel, g: int) -> np.ndarray:
    return np.clip(model.geom_rgba[g] * 255, 0, 255).astype(np.uint8)


def log_geom(
    rec: rr.RecordingStream,
    path: str,
    model: mujoco.MjModel,
    g: int,
    pos: np.ndarray,
    quat_wxyz: np.ndarray,
) -> None:
    """Log one MuJoCo geom as a rerun primitive at pos/quat (in its parent's frame)."""
    size = model.geom_size[g]
    colour = _rgba(model, g)
    quat = rr.Quaternion(xyzw=wxyz_to_xyzw(quat_wxyz))
    kind = model.geom_type[g]
    arch: rr.AsComponents
    if kind == mujoco.mjtGeom.mjGEOM_BOX:
        arch = rr.Boxes3D(
            half_sizes=[size], centers=[pos], quaternions=[quat], colors=[colour], fill_mode="solid"
        )
    elif kind == mujoco.mjtGeom.mjGEOM_SPHERE:
        arch = rr.Ellipsoids3D(
            half_sizes=[[size[0]] * 3], centers=[pos], colors=[colour], fill_mode="solid"
        )
    elif kind == mujoco.mjtGeom.mjGEOM_ELLIPSOID:
        arch = rr.Ellipsoids3D(
            half_sizes=[size], centers=[pos], quaternions=[quat], colors=[colour], fill_mode="solid"
        )
    elif kind == mujoco.mjtGeom.mjGEOM_CYLINDER:
        arch = rr.Cylinders3D(
            lengths=[2 * size[1]],
            radii=[size[0]],
            centers=[pos],
            quaternions=[quat],
            colors=[colour],
            fill_mode="solid",
        )
    elif kind == mujoco.mjtGeom.mjGEOM_CAPSULE:
        # rerun's capsule starts at its translation and runs along +z; MuJoCo's is centred.
        rot = np.empty(9)
        mujoco.mju_quat2Mat(rot, quat_wxyz)
        base = pos - rot.reshape(3, 3) @ np.array([0.0, 0.0, size[1]])
        arch = rr.Capsules3D(
            lengths=[2 * size[1]],
            radii=[size[0]],
            translations=[base],
            quaternions=[quat],
            colors=[colour],
        )
    elif kind == mujoco.mjtGeom.mjGEOM_PLANE:
        half = size[:2] if np.all(size[:2] > 0) else np.array([2.0, 2.0])
        arch = rr.Boxes3D(
            half_sizes=[[half[0], half[1], 0.001]],
            centers=[pos],
            quaternions=[quat],
            colors=[colour],
        )
    else:
        return  # meshes, heightfields: none in lfd-sim's scenes
    rec.log(path, arch, static=True)


def log_scene(
    rec: rr.RecordingStream, model: mujoco.MjModel, body_names: tuple[str, ...]
) -> dict[str, str]:
    """Static geometry: world geoms under world/static, moving bodies' geoms under their
    body entity (in body coordinates). Returns body name -> entity path."""
    entities = {name: f"world/bodies/{name.replace('/', '_') or 'body'}" for name in body_names}
    for g in range(model.ngeom):
        body = model.body(int(model.geom_bodyid[g])).name
        name = (model.geom(g).name or f"geom_{g}").replace("/", "_")
        if body in entities:
            log_geom(
                rec, f"{entities[body]}/{name}", model, g, model.geom_pos[g], model.geom_quat[g]
            )
        elif model.body_weldid[model.geom_bodyid[g]] == 0:
            # Fixed to the world: place it once with the world pose of a forward pass.
            data = mujoco.MjData(model)
            mujoco.mj_kinematics(model, data)
            quat = np.empty(4)
            mujoco.mju_mat2Quat(quat, data.geom_xmat[g])
            log_geom(rec, f"world/static/{name}", model, g, data.geom_xpos[g], quat)
    return entities


def _strips(
    rec: rr.RecordingStream, path: str, points: np.ndarray, colour: Sequence[int], radius: float
) -> None:
    rec.log(path, rr.LineStrips3D([points], colors=[colour], radii=[radius]), static=True)


def log_learning(rec: rr.RecordingStream, trace: CellTrace) -> None:
    """Demos, noise cloud, GMM ellipsoids and paths per criterion, the cut-in (static)."""
    if trace.demos is not None:
        for i, raw in enumerate(trace.demos.raw):
            _strips(rec, f"learning/demos/raw/{i}", raw, (120, 120, 255), 0.001)
        for i, res in enumerate(trace.demos.demos.positions):
            _strips(rec, f"learning/demos/resampled/{i}", res, (60, 60, 200), 0.0015)
    if trace.noisy_mm is not None:
        rec.log(
            "learning/noise_points",
            rr.Points3D(
                trace.noisy_mm.reshape(-1, 3) / 1000.0, colors=[(150, 150, 150)], radii=[0.001]
            ),
            static=True,
        )
    for criterion, ev in trace.choices.items():
        colour = CRITERION_COLOURS.get(criterion, (200, 200, 200))
        _strips(rec, f"learning/paths/{criterion}", ev.path_mm / 1000.0, colour, 0.002)
        if ev.gmm_means is not None and ev.gmm_covariances is not None:
            centres, halves, quats = [], [], []
            for mean, cov in zip(ev.gmm_means, ev.gmm_covariances, strict=True):
                values, vectors = np.linalg.eigh(cov[1:, 1:] / 1e6)  # position part, m^2
                if np.linalg.det(vectors) < 0:
                    vectors[:, 0] *= -1  # a proper rotation for the quaternion
                q = np.empty(4)
                mujoco.mju_mat2Quat(q, vectors.reshape(-1))
                centres.append(mean[1:] / 1000.0)
                halves.append(np.sqrt(np.maximum(values, 0.0)))
                quats.append(rr.Quaternion(xyzw=wxyz_to_xyzw(q)))
            rec.log(
                f"learning/gmm/{criterion}",
                rr.Ellipsoids3D(
                    centers=centres, half_sizes=halves, quaternions=quats, colors=[colour + (90,)]
                ),
                static=True,
            )
    if trace.adapted is not None:
        _strips(rec, "learning/adapted", trace.adapted, (200, 60, 200), 0.003)
    if trace.cut is not None:
        rec.log(
            "learning/cut_in_point",
            rr.Points3D([trace.cut.points[0]], colors=[(200, 60, 200)], radii=[0.008]),
            static=True,
        )


def log_episode(
    rec: rr.RecordingStream, trace: CellTrace, entities: dict[str, str], result: EpisodeResult
) -> None:
    """Time series of the executed episode, each entity in one ``send_columns``."""
    out = trace.outcome
    if out is None or out.times.size == 0:
        rec.log(
            "episode/outcome",
            rr.TextLog(f"{result.outcome}: {result.detail}", level="ERROR"),
            static=True,
        )
        return
    times = rr.TimeColumn(SIM_TIME, duration=out.times)
    if out.body_pos is not None and out.body_quat is not None:
        for b, name in enumerate(out.body_names):
            rec.send_columns(
                entities[name],
                indexes=[times],
                columns=rr.Transform3D.columns(
                    translation=out.body_pos[:, b], quaternion=wxyz_to_xyzw(out.body_quat[:, b])
                ),
            )
    rec.send_columns(
        "episode/tcp/target", indexes=[times], columns=rr.Points3D.columns(positions=out.target)
    )
    rec.send_columns(
        "episode/tcp/actual", indexes=[times], columns=rr.Points3D.columns(positions=out.tcp_sim)
    )
    obstacles = obstacle_primitives(trace.cell.case)
    series = {
        "episode/gripper_opening": out.gripper,
        "episode/error/kinematic": np.linalg.norm(out.tcp_ik - out.target, axis=1),
        "episode/error/physical": np.linalg.norm(out.tcp_sim - out.target, axis=1),
    }
    if obstacles:
        series["episode/clearance"] = np.array(
            [min_clearance(p[None], obstacles) for p in out.tcp_sim]
        )
    for path, values in series.items():
        rec.send_columns(path, indexes=[times], columns=rr.Scalars.columns(scalars=values))
    # send_columns rather than log: log() would stamp a wall-clock log_time, and the same
    # cell must give the same recording.
    text = "success" if result.success else f"{result.reason}: {result.detail}"
    rec.send_columns(
        "episode/outcome",
        indexes=[rr.TimeColumn(SIM_TIME, duration=[float(out.times[-1])])],
        columns=rr.TextLog.columns(text=[text], level=["INFO" if result.success else "ERROR"]),
    )


def log_search(rec: rr.RecordingStream, trace: CellTrace) -> None:
    """The optimiser's trace on its own timeline."""
    if trace.search is None or not trace.search.trace:
        return
    steps = trace.search.trace
    index = rr.TimeColumn(SEARCH_STEP, sequence=[s.step for s in steps])
    values = np.array([s.value for s in steps], dtype=np.float64)
    cols = {
        "search/value": np.where(np.isfinite(values), values, np.nan),
        "search/best": np.array([s.best_value for s in steps], dtype=np.float64),
        "search/temperature": np.array([s.temperature for s in steps]),
        "search/i_mu": np.array([s.index[0] for s in steps], dtype=np.float64),
        "search/i_sigma": np.array([s.index[1] for s in steps], dtype=np.float64),
        "search/i_k": np.array([s.index[2] for s in steps], dtype=np.float64),
    }
    for path, v in cols.items():
        rec.send_columns(path, indexes=[index], columns=rr.Scalars.columns(scalars=v))
    rec.send_columns(
        "search/phase", indexes=[index], columns=rr.TextLog.columns(text=[s.phase for s in steps])
    )


def blueprint(video: bool = False) -> rrb.Blueprint:
    """The default layout: the cell in 3D (above the clip, if the recording holds one),
    the episode's series and the search on the right."""
    cell: rrb.View = rrb.Spatial3DView(
        origin="/", name="cell", contents=["world/**", "learning/**", "episode/tcp/**"]
    )
    left: rrb.Container | rrb.View = (
        rrb.Vertical(cell, rrb.Spatial2DView(origin=VIDEO_ENTITY, name="video")) if video else cell
    )
    return rrb.Blueprint(
        rrb.Horizontal(
            left,
            rrb.Vertical(
                rrb.TimeSeriesView(origin="episode/error", name="tracking error [m]"),
                rrb.TimeSeriesView(
                    origin="episode",
                    name="gripper and clearance [m]",
                    contents=["episode/gripper_opening", "episode/clearance"],
                ),
                rrb.TimeSeriesView(
                    origin="search", name="search", contents=["search/value", "search/best"]
                ),
                rrb.TextLogView(origin="episode/outcome", name="outcome"),
            ),
            column_shares=[3, 2],
        ),
        collapse_panels=True,
    )


def log_video(rec: rr.RecordingStream, mp4: bytes, start_s: float) -> int:
    """The episode's clip as an ``AssetVideo``, each frame referenced at its simulated
    time on the ``sim_time`` timeline (frame k of a real-time clip shows start + k/fps).

    Returns:
        The number of frames referenced.
    """
    asset = rr.AssetVideo(contents=mp4, media_type="video/mp4")
    rec.log(VIDEO_ENTITY, asset, static=True)
    stamps_ns = asset.read_frame_timestamps_nanos()
    rec.send_columns(
        VIDEO_ENTITY,
        indexes=[rr.TimeColumn(SIM_TIME, duration=start_s + stamps_ns / 1e9)],
        columns=rr.VideoFrameReference.columns_nanos(stamps_ns),
    )
    return len(stamps_ns)


def record_cell(
    trace: CellTrace,
    result: EpisodeResult,
    path: str | Path,
    spawn: bool = False,
    video: bytes | None = None,
) -> Path:
    """Write a cell's recording to ``path`` (.rrd).

    Args:
        trace: The traced cell.
        result: Its result.
        path: The .rrd file.
        spawn: Also open the rerun viewer.
        video: The episode's real-time MP4 clip (:func:`lfd_sim.viz.video.cell_video`),
            embedded on the ``sim_time`` timeline from the episode's first step.

    Raises:
        InvalidInputError: the directory of ``path`` does not exist or is not writable.
    """
    path = Path(path)
    if not path.parent.is_dir():
        raise InvalidInputError(f"cannot write {path}: directory {path.parent} does not exist")
    if not _writable(path.parent):
        raise InvalidInputError(f"cannot write {path}: directory {path.parent} is not writable")
    # The recording id derives from the cell, so the same cell gives the same recording.
    rec = rr.RecordingStream(
        APP_ID, recording_id=f"{result.case}-{result.method}-{result.seed}", send_properties=False
    )
    rec.save(path, default_blueprint=blueprint(video is not None))
    if spawn:
        rec.spawn(connect=False)
    rec.log("/", rr.ViewCoordinates.RIGHT_HAND_Z_UP, static=True)
    names = trace.outcome.body_names if trace.outcome is not None else ()
    entities = log_scene(rec, trace.cell.model, names)
    log_learning(rec, trace)
    log_episode(rec, trace, entities, result)
    log_search(rec, trace)
    if video is not None and trace.outcome is not None and len(trace.outcome.times):
        log_video(rec, video, float(trace.outcome.times[0]))
    rec.flush()
    rec.disconnect()
    return path


def _writable(directory: Path) -> bool:
    probe = directory / ".rrd_write_probe"
    try:
        probe.write_text("")
        probe.unlink()
    except OSError:
        return False
    return True


def record_path(out_dir: Path, result: EpisodeResult) -> Path:
    """Deterministic file name of a cell's recording: CASE__METHOD__seedN.rrd."""
    method = result.method.replace(":", "-")
    return Path(out_dir) / f"{result.case}__{method}__seed{result.seed}.rrd"


class RecordingCell:
    """A cell function for sweeps that also writes each cell's recording.

    Picklable (a module-level class holding a path), so it runs on worker processes and
    Dask workers alike; results equal :func:`lfd_sim.bench.run_cell`'s. With ``video``
    render options it also films the cells of ``video_seeds`` (default: every cell):
    ``CASE__METHOD__seedN.mp4`` in ``video_dir`` (default: beside the recording), and
    the same clip inside the recording on the ``sim_time`` timeline.
    """

    def __init__(
        self,
        out_dir: str | Path,
        timing: str = "topp",
        video: RenderOptions | None = None,
        video_seeds: tuple[int, ...] | None = None,
        video_dir: str | Path | None = None,
    ) -> None:
        # Create (or refuse) the directory now, before any cell runs on a worker.
        self.out_dir = Path(out_dir)
        self.timing = timing
        self.video = video
        self.video_seeds = video_seeds
        self.video_dir = Path(video_dir) if video_dir is not None else self.out_dir
        try:
            self.out_dir.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise InvalidInputError(
                f"cannot create recording directory {self.out_dir}: {exc.strerror}"
            ) from None
        if not _writable(self.out_dir):
            raise InvalidInputError(f"recording directory {self.out_dir} is not writable")

    def __call__(self, case: CaseSpec, seed: int, method: Method) -> EpisodeResult:
        from lfd_sim.bench.runner import trace_cell

        result, trace = trace_cell(case, seed, method, timing=self.timing)
        clip = None
        filmed = self.video_seeds is None or seed in self.video_seeds
        if self.video is not None and filmed and trace.outcome is not None:
            from lfd_sim.viz.video import cell_video

            mp4 = record_path(self.video_dir, result).with_suffix(".mp4")
            cell_video(trace, result, mp4, self.video)
            clip = mp4.read_bytes()
        record_cell(trace, result, record_path(self.out_dir, result), video=clip)
        return result
