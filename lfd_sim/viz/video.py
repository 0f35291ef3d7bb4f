"""Videos of episodes: one cell's clip, a side-by-side grid of methods, a GIF for the README.

Frames come from :mod:`lfd_sim.render.frames` (the episode's own recorded states); this
module encodes them. MP4 (H.264, yuv420p, which browsers and rerun's viewer decode) goes
through imageio-ffmpeg, whose wheels bundle ffmpeg; GIFs through Pillow. Both writers
belong to the ``video`` extra (``pip install 'lfd-sim[video]'``); without it a video
request is a one-line :class:`~lfd_sim.errors.RenderError` naming that command.

Files are written atomically: to a temporary name beside the target, renamed when whole.
"""

from __future__ import annotations

import contextlib
import math
import os
import tempfile
import time
from collections.abc import Iterable, Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from lfd_sim.errors import InvalidInputError, RenderError
from lfd_sim.render.frames import (
    FrameRenderer,
    Overlay,
    RenderOptions,
    episode_frames,
    outcome_line,
)

if TYPE_CHECKING:
    from lfd_sim.bench.runner import CellTrace
    from lfd_sim.results.episodes import EpisodeResult

EXTRA_HINT = "pip install 'lfd-sim[video]'"
#: x264 settings: constant quality 28 and the 'veryfast' preset keep a 10 s 640x480 clip
#: near 300 kB and the encoder (its own process, on the other core) ahead of rendering.
H264_PARAMS = ("-preset", "veryfast", "-crf", "28")


@dataclass(frozen=True)
class VideoInfo:
    """A written video.

    Attributes:
        path: The file.
        n_frames: Frames written.
        fps: Frames per second.
        width: Frame width, in pixels.
        height: Frame height, in pixels.
        render_s: Wall time spent rendering the frames, in [s].
        total_s: Wall time of rendering and encoding, in [s].
    """

    path: Path
    n_frames: int
    fps: float
    width: int
    height: int
    render_s: float
    total_s: float

    @property
    def ms_per_frame(self) -> float:
        """Rendering cost of a frame, in [ms]."""
        return 1000.0 * self.render_s / max(self.n_frames, 1)


def _imageio() -> Any:
    try:
        import imageio.v2 as imageio
        import imageio_ffmpeg  # noqa: F401 (the mp4 writer imageio needs)
    except ImportError:
        raise RenderError(f"videos need imageio and imageio-ffmpeg: {EXTRA_HINT}") from None
    return imageio


def _temporary_beside(path: Path) -> str:
    """An empty temporary file next to ``path``, with the mode a new file gets here
    (``mkstemp`` makes it 0600; the umask decides for the renamed video)."""
    fd, tmp = tempfile.mkstemp(suffix=path.suffix, dir=path.parent, prefix=f".{path.stem}.")
    os.close(fd)
    umask = os.umask(0)
    os.umask(umask)
    os.chmod(tmp, 0o666 & ~umask)
    return tmp


def _check_target(path: Path, suffixes: tuple[str, ...]) -> Path:
    path = Path(path)
    if path.suffix.lower() not in suffixes:
        raise InvalidInputError(f"{path}: a video file must end in {' or '.join(suffixes)}")
    if not path.parent.is_dir():
        raise InvalidInputError(f"cannot write {path}: directory {path.parent} does not exist")
    if not os.access(path.parent, os.W_OK):
        raise InvalidInputError(f"cannot write {path}: directory {path.parent} is not writable")
    return path


class _Timed:
    """Wraps a frame iterator and adds up the time spent producing its frames."""

    def __init__(self, frames: Iterable[np.ndarray]) -> None:
        self._frames = iter(frames)
        self.seconds = 0.0

    def __iter__(self) -> Iterator[np.ndarray]:
        while True:
            t0 = time.perf_counter()
            try:
                frame = next(self._frames)
            except StopIteration:
                return
            self.seconds += time.perf_counter() - t0
            yield frame


def write_mp4(frames: Iterable[np.ndarray], path: Path, fps: float) -> VideoInfo:
    """Encode RGB frames (each (H, W, 3) uint8, H and W even) as H.264 MP4, atomically.

    Raises:
        RenderError: the video extra is missing.
        InvalidInputError: a bad target, no frames, or frames of changing size.
    """
    imageio = _imageio()
    path = _check_target(path, (".mp4",))
    wall0 = time.perf_counter()
    timed = _Timed(frames)
    tmp = _temporary_beside(path)
    n, size = 0, (0, 0)
    try:
        writer = imageio.get_writer(
            tmp,
            format="FFMPEG",
            mode="I",
            fps=fps,
            codec="libx264",
            pixelformat="yuv420p",
            macro_block_size=2,
            ffmpeg_log_level="error",
            output_params=list(H264_PARAMS),
        )
        try:
            for frame in timed:
                if n == 0:
                    size = (frame.shape[1], frame.shape[0])
                elif (frame.shape[1], frame.shape[0]) != size:
                    raise InvalidInputError(
                        f"frame {n} is {frame.shape[1]}x{frame.shape[0]}, not {size[0]}x{size[1]}"
                    )
                writer.append_data(frame)
                n += 1
        finally:
            writer.close()
        if n == 0:
            raise InvalidInputError(f"no frames to write to {path}")
        os.replace(tmp, path)
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)
    return VideoInfo(path, n, fps, size[0], size[1], timed.seconds, time.perf_counter() - wall0)


def write_gif(frames: Iterable[np.ndarray], path: Path, fps: float) -> VideoInfo:
    """Frames as a looping GIF (Pillow, adaptive palette per frame), atomically."""
    from PIL import Image

    path = _check_target(path, (".gif",))
    wall0 = time.perf_counter()
    timed = _Timed(frames)
    images = [Image.fromarray(f).quantize(colors=128, dither=Image.Dither.NONE) for f in timed]
    if not images:
        raise InvalidInputError(f"no frames to write to {path}")
    tmp = _temporary_beside(path)
    try:
        images[0].save(
            tmp,
            save_all=True,
            append_images=images[1:],
            duration=int(round(1000.0 / fps)),
            loop=0,
            optimize=True,
        )
        os.replace(tmp, path)
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)
    width, height = images[0].size
    return VideoInfo(
        path, len(images), fps, width, height, timed.seconds, time.perf_counter() - wall0
    )


def read_video(path: Path) -> tuple[int, int, int, float]:
    """(frames, width, height, fps) of a video file, decoded by ffmpeg (for checks).

    Raises:
        RenderError: the video extra is missing.
    """
    imageio = _imageio()
    reader = imageio.get_reader(str(path), format="FFMPEG")
    try:
        meta = reader.get_meta_data()
        n = reader.count_frames()
        width, height = meta["size"]
        return int(n), int(width), int(height), float(meta["fps"])
    finally:
        reader.close()


def trace_overlay(trace: CellTrace, result: EpisodeResult, caption: str | None = None) -> Overlay:
    """What a cell's video draws in: its commanded path, demonstrations, cut-in point,
    the caption (case, seed, method) and the outcome."""
    cut_in = None
    if trace.cut is not None:
        cut_in = np.asarray(trace.cut.spline(trace.cut.junction_u), dtype=np.float64)
    demos = trace.demos.demos.positions if trace.demos is not None else None
    return Overlay(
        path_m=trace.adapted,
        demos_m=None if demos is None else np.asarray(demos),
        cut_in_m=cut_in,
        caption=caption or f"{result.case}  seed {result.seed}  {result.method}",
        outcome=outcome_line(result.success, result.reason, result.detail),
    )


def _frames_of(
    trace: CellTrace, result: EpisodeResult, options: RenderOptions
) -> Iterator[np.ndarray]:
    if trace.outcome is None:
        raise InvalidInputError(
            f"{result.case} seed {result.seed} {result.method} ended before its episode "
            f"({result.outcome}): there is nothing to film"
        )
    with FrameRenderer(trace.cell, options) as renderer:
        yield from episode_frames(renderer, trace.outcome, trace_overlay(trace, result))


def cell_video(
    trace: CellTrace, result: EpisodeResult, path: Path, options: RenderOptions | None = None
) -> VideoInfo:
    """Write a traced cell's real-time clip (``trace_cell`` records the states).

    Raises:
        RenderError: no GL platform or no video extra.
        InvalidInputError: a bad target, or the cell never reached its episode.
    """
    options = options or RenderOptions()
    writer = write_gif if Path(path).suffix.lower() == ".gif" else write_mp4
    return writer(_frames_of(trace, result, options), Path(path), options.fps)


def carry_start(trace: CellTrace) -> float:
    """Simulated time at which the carry starts, in [s] (the episode's end if it never does)."""
    out = trace.outcome
    if out is None or not len(out.times):
        return 0.0
    carry = [i for i, phase in enumerate(out.phase) if phase == "carry"]
    return float(out.times[carry[0]] if carry else out.times[-1])


def grid_frames(
    cells: Sequence[tuple[CellTrace, EpisodeResult]],
    options: RenderOptions,
    lead_s: float = 1.0,
    tail_s: float | None = None,
) -> Iterator[np.ndarray]:
    """One frame stream of several traced cells side by side, aligned on their carry.

    Each tile shows one cell from ``lead_s`` before its carry starts; a clip that ends
    early holds its last frame. ``tail_s`` cuts every tile that long after the carry
    started (default: until the longest ends). Tiles are laid out in rows of
    ceil(sqrt(n)), labelled with the method and, at the end, the outcome.

    Raises:
        InvalidInputError: no cells, or a cell that never reached its episode.
    """
    if not cells:
        raise InvalidInputError("a grid video needs at least one cell")
    for trace, result in cells:
        if trace.outcome is None:
            raise InvalidInputError(
                f"{result.method} ended before its episode ({result.outcome}): nothing to film"
            )
    columns = math.ceil(math.sqrt(len(cells)))
    rows = math.ceil(len(cells) / columns)
    starts = [carry_start(t) - lead_s for t, _ in cells]
    stops = [float(t.outcome.times[-1]) if t.outcome is not None else 0.0 for t, _ in cells]
    if tail_s is not None:
        stops = [min(b, a + lead_s + tail_s) for a, b in zip(starts, stops, strict=True)]
    blank = np.zeros((options.height, options.width, 3), dtype=np.uint8)
    # One renderer and one lazy clip per tile, advanced together: a frame of the grid is
    # built from one frame of each tile, so memory holds one frame per tile, not clips.
    with contextlib.ExitStack() as stack:
        clips = []
        for (trace, result), start, stop in zip(cells, starts, stops, strict=True):
            assert trace.outcome is not None
            renderer = stack.enter_context(FrameRenderer(trace.cell, options))
            overlay = trace_overlay(trace, result, caption=result.method)
            clips.append(episode_frames(renderer, trace.outcome, overlay, start, stop))
        last: list[np.ndarray | None] = [None] * len(clips)
        while True:
            fresh = [next(clip, None) for clip in clips]
            if all(f is None for f in fresh):
                return
            # A clip that ended holds its last frame.
            last = [f if f is not None else held for f, held in zip(fresh, last, strict=True)]
            tiles = [t if t is not None else blank for t in last]
            tiles += [blank] * (rows * columns - len(tiles))
            yield np.vstack(
                [np.hstack(tiles[r * columns : (r + 1) * columns]) for r in range(rows)]
            )


def grid_video(
    cells: Sequence[tuple[CellTrace, EpisodeResult]],
    path: Path,
    options: RenderOptions | None = None,
    tail_s: float | None = None,
) -> VideoInfo:
    """Write :func:`grid_frames` as MP4 or GIF (by the file's suffix)."""
    options = options or RenderOptions()
    frames = grid_frames(cells, options, tail_s=tail_s)
    writer = write_gif if Path(path).suffix.lower() == ".gif" else write_mp4
    return writer(frames, Path(path), options.fps)


#: The criteria the gallery compares on each of the paper's cases.
GALLERY_METHODS = ("bic", "eudis", "ibe", "ibe-z")
#: Gallery GIFs: small tiles and a low rate keep all of them under 3 MB; their frames are
#: few, so they get shadows.
GALLERY_TILE = (288, 216)
GALLERY_SHADOWS = 1024
GALLERY_FPS = 8.0
#: Seconds of each gallery clip after the carry starts (the carry, release and retreat).
GALLERY_TAIL_S = 7.0


def write_gallery(
    out_dir: Path, cases: Sequence[str] | None = None
) -> list[tuple[VideoInfo, list[EpisodeResult]]]:
    """The README's gallery: per paper case (seed 0), a GIF of :data:`GALLERY_METHODS`
    side by side, ``OUT/CASE.gif``. Deterministic: the cells are the benchmark's own.

    Returns:
        Per case, the GIF written and the filmed cells' results.
    """
    from lfd_sim.bench.methods import METHODS
    from lfd_sim.bench.runner import trace_cell
    from lfd_sim.report.claims.paper import PAPER_CASES
    from lfd_sim.sim import load_case

    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    options = RenderOptions(
        width=GALLERY_TILE[0], height=GALLERY_TILE[1], fps=GALLERY_FPS, shadow_size=GALLERY_SHADOWS
    )
    written = []
    for case_id in cases if cases is not None else tuple(PAPER_CASES):
        case = load_case(case_id)
        cells = [trace_cell(case, 0, METHODS[m]) for m in GALLERY_METHODS]
        pairs = [(trace, result) for result, trace in cells]
        info = grid_video(pairs, out_dir / f"{case_id}.gif", options, GALLERY_TAIL_S)
        written.append((info, [result for result, _ in cells]))
    return written
