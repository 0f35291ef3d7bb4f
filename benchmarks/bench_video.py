"""Video speed: the cost of a 640x480 frame at three qualities, and what filming adds to
``lfd-sim record``. Medians over repeats, measured in the same run.

- Frame cost, case2_obstacles seed 0 (bic), frames of the recorded episode with the
  overlays: the scenes' own quality (4x multisampling, 4096-pixel shadow map), a
  1024-pixel shadow map, and the default (no multisampling, no shadows).
- ``record`` with its clip (trace, render, encode, the clip in the .rrd) against
  ``record --no-video`` (trace and recording) on the same cell.

Run: ``lfd-sim perf video`` (it chooses the GL platform first), which writes the
returned figures to ``OUT/video.json``.
"""

from __future__ import annotations

import os
import tempfile
import time
from pathlib import Path

import numpy as np

from lfd_sim.bench import METHODS
from lfd_sim.bench.runner import trace_cell
from lfd_sim.render.frames import FrameRenderer, RenderOptions
from lfd_sim.sim import load_case
from lfd_sim.viz import record_cell
from lfd_sim.viz.video import cell_video, trace_overlay

QUALITIES = {
    "scene_quality": RenderOptions(multisamples=4, shadow_size=4096),
    "shadows_1024": RenderOptions(shadow_size=1024),
    "default": RenderOptions(),
}


def main(quick: bool = False) -> dict:
    repeats = 3 if quick else 5
    case = load_case("case2_obstacles")
    result, trace = trace_cell(case, 0, METHODS["bic"])
    assert trace.outcome is not None and trace.outcome.qpos is not None
    overlay = trace_overlay(trace, result)
    states = trace.outcome.qpos[:: max(1, len(trace.outcome.qpos) // 40)]
    out: dict = {"case": case.id, "gl_platform": os.environ.get("MUJOCO_GL", "")}
    for name, options in QUALITIES.items():
        with FrameRenderer(trace.cell, options) as renderer:
            renderer.frame(states[0], overlay)  # the first frame builds GL buffers
            costs = []
            for q in states:
                t0 = time.perf_counter()
                renderer.frame(q, overlay)
                costs.append(time.perf_counter() - t0)
        out[f"frame_ms_median_{name}"] = 1000.0 * float(np.median(costs))
    plain, filmed, sizes = [], [], []
    with tempfile.TemporaryDirectory() as tmp:
        for i in range(repeats):
            t0 = time.perf_counter()
            res, tr = trace_cell(case, 0, METHODS["bic"])
            record_cell(tr, res, Path(tmp) / f"plain{i}.rrd")
            plain.append(time.perf_counter() - t0)
            t0 = time.perf_counter()
            res, tr = trace_cell(case, 0, METHODS["bic"])
            info = cell_video(tr, res, Path(tmp) / f"c{i}.mp4")
            record_cell(tr, res, Path(tmp) / f"filmed{i}.rrd", video=info.path.read_bytes())
            filmed.append(time.perf_counter() - t0)
            sizes.append(info.path.stat().st_size)
    out |= {
        "frames_per_clip": info.n_frames,
        "mp4_bytes_median": int(np.median(sizes)),
        "record_no_video_s_median": float(np.median(plain)),
        "record_with_video_s_median": float(np.median(filmed)),
        "record_video_ratio": float(np.median(filmed) / np.median(plain)),
    }
    return out
