"""The commands and options that film episodes: ``video`` (methods side by side),
``media`` (the README's gallery) and the ``--video`` of ``run``, ``record`` and ``bench``.

Every one of them chooses the OpenGL platform before MuJoCo is imported
(:func:`lfd_sim.render.gl.select_gl_platform`), so a machine without one gets a one-line
error before any cell runs.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import TYPE_CHECKING

from lfd_sim.errors import InvalidInputError

if TYPE_CHECKING:
    from lfd_sim.bench.cache import Cache
    from lfd_sim.bench.runner import CellTrace
    from lfd_sim.bench.sweep import SweepSpec
    from lfd_sim.render.frames import RenderOptions
    from lfd_sim.results.episodes import EpisodeResult
    from lfd_sim.viz.video import VideoInfo


def video_target(text: str, suffixes: tuple[str, ...] = (".mp4", ".gif")) -> Path:
    """A video file to write (``--video`` or ``--out``), checked before any work."""
    from lfd_sim.cli.arguments import new_file

    return new_file(text, suffixes, "--video")


def wants_rendering(args: argparse.Namespace) -> bool:
    """Whether a parsed command line will render frames (so needs a GL platform)."""
    command = getattr(args, "command", "")
    return bool(
        command in ("video", "media")
        or getattr(args, "video", None)
        or (command == "record" and getattr(args, "embed_video", False))
        or (command == "perf" and "video" in getattr(args, "which", ()))
        or (command == "reproduce" and getattr(args, "media", None))
    )


def render_options(args: argparse.Namespace) -> RenderOptions:
    """The render options of ``video_options()`` (the GL platform is chosen by then)."""
    from lfd_sim.render.frames import RenderOptions

    width, height = args.video_size
    return RenderOptions(
        width=width,
        height=height,
        multisamples=args.video_samples,
        shadow_size=args.video_shadows,
        follow_tcp=args.follow_tcp,
    )


def say_video(info: VideoInfo) -> None:
    """One line on a written video: file, frames, size, cost per frame."""
    size_kb = info.path.stat().st_size / 1000
    print(
        f"  video -> {info.path} ({info.n_frames} frames {info.width}x{info.height} at "
        f"{info.fps:g} fps, {size_kb:.0f} kB; {info.ms_per_frame:.0f} ms a frame, "
        f"{info.total_s:.1f} s in all)"
    )


def film_sweep_cells(
    spec: SweepSpec,
    results: list[EpisodeResult],
    out_dir: Path,
    seeds: tuple[int, ...],
    options: RenderOptions,
    cache: Cache | None,
) -> list[str]:
    """Film the sweep's cells of ``seeds`` as ``CASE__METHOD__seedN.mp4`` in ``out_dir``.

    Each cell is traced again (``trace_cell`` records the states a frame needs; the
    sweep's groups do not) and checked equal to the sweep's result, so every clip shows
    the scored episode. Returns one problem line per cell that could not be filmed.
    """
    from lfd_sim.bench.runner import trace_cell
    from lfd_sim.viz.recorder import record_path
    from lfd_sim.viz.video import cell_video

    scored = {(r.case, r.method, r.seed): r for r in results}
    problems: list[str] = []
    todo = [(c, m, s) for c in spec.cases for m in spec.methods for s in seeds]
    for n, (case, method, seed) in enumerate(todo, 1):
        result, trace = trace_cell(case, seed, method, cache=cache, timing=spec.timing)
        swept = scored.get((case.id, method.label, seed))
        if swept is not None and swept.comparable() != result.comparable():
            problems.append(
                f"{case.id} seed {seed} {method.label}: the traced cell differs from the "
                "sweep's result (not deterministic here); its video shows the traced one"
            )
        try:
            info = cell_video(
                trace, result, record_path(out_dir, result).with_suffix(".mp4"), options
            )
        except InvalidInputError as exc:
            problems.append(f"no video of {case.id} seed {seed} {method.label}: {exc}")
            continue
        print(
            f"video {n}/{len(todo)}: {info.path.name} ({result.outcome}, "
            f"{info.ms_per_frame:.0f} ms a frame)",
            file=sys.stderr,
            flush=True,
        )
    return problems


def _traced(args: argparse.Namespace, labels: str) -> list[tuple[CellTrace, EpisodeResult]]:
    from lfd_sim.bench.runner import trace_cell
    from lfd_sim.cli.arguments import cache_of, methods_of
    from lfd_sim.sim import load_case

    case = load_case(args.case)
    cache = cache_of(args, None)
    cells = []
    for method in methods_of(labels):
        result, trace = trace_cell(case, args.seed, method, cache=cache, timing=args.timing)
        print(f"  {method.label:18s} {result.outcome}", file=sys.stderr, flush=True)
        cells.append((trace, result))
    return cells


def cmd_video(args: argparse.Namespace) -> int:
    from lfd_sim.viz.video import grid_video

    out = video_target(args.out)
    options = render_options(args)
    cells = _traced(args, args.methods)
    info = grid_video(cells, out, options, tail_s=args.tail)
    print(f"{args.case} seed {args.seed}: {', '.join(r.method for _, r in cells)}")
    say_video(info)
    return 0


def cmd_media(args: argparse.Namespace) -> int:
    from lfd_sim.viz.video import write_gallery

    total = 0
    for info, results in write_gallery(Path(args.out)):
        total += info.path.stat().st_size
        print(f"{results[0].case}: {', '.join(f'{r.method} {r.outcome}' for r in results)}")
        say_video(info)
    print(f"{total / 1e6:.2f} MB in all -> {args.out}")
    return 0
