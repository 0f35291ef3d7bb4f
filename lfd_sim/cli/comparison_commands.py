"""Two comparison commands: ``lfd-sim recordings`` (the recording statistics of
demonstration files, and of a case's simulated demonstrations beside them) and ``lfd-sim
verdicts`` (the equal-verdicts table of two results directories); ``docs/DEFINITIONS.md``
defines both."""

from __future__ import annotations

import argparse
import json
import math
from pathlib import Path

from lfd_sim.errors import InvalidInputError


def cmd_recordings(args: argparse.Namespace) -> int:
    from lfd_sim.learning.data.recording_stats import (
        STATISTIC_LABELS,
        measure_recording,
        medians,
    )
    from lfd_sim.learning.data.recordings import read_recordings

    check_files(args.files)
    recordings = [r for path in args.files for r in read_recordings(Path(path))]
    real = medians([measure_recording(t, x) for _, t, x in recordings])
    simulated = None
    if args.case is not None:
        from lfd_sim.bench.cell_demos import record_demos
        from lfd_sim.sim import load_case

        demos = record_demos(load_case(args.case), args.seed)
        simulated = medians(
            [measure_recording(t, r) for r, t in zip(demos.raw, demos.times, strict=True)]
        )
    if args.json:
        print(json.dumps({"recordings": real, "simulated": simulated}, indent=1))
        return 0
    header = f"| statistic | files: median (range over {len(recordings)}) |"
    if simulated is not None:
        header += f" {args.case} seed {args.seed}: median | simulated / files |"
    print(header)
    print("|---|---|" + ("---|---|" if simulated is not None else ""))
    for key, label in STATISTIC_LABELS:
        med, low, high = real[key]
        line = f"| {label} | {med:.3g} ({low:.3g}-{high:.3g}) |"
        if simulated is not None:
            sim = simulated[key][0]
            ratio = sim / med if med else math.nan
            line += f" {sim:.3g} | {ratio:.2g} |"
        print(line)
    return 0


#: The case whose hand model and via-points a calibration starts from, unless told.
CALIBRATION_CASE = "case1_conveyor"


def cmd_calibrate(args: argparse.Namespace) -> int:
    """``lfd-sim demos calibrate FILE... --out MODEL.toml``: fit the hand model to the
    recordings' deviation spectrum, write the hand file, print target against fit."""
    import numpy as np

    from lfd_sim.learning.data.calibration import FITTED, calibrate_hand
    from lfd_sim.learning.data.recording_stats import (
        BANDS,
        measure_recording,
        medians,
    )
    from lfd_sim.learning.data.recordings import read_recordings
    from lfd_sim.results.episodes import write_atomic
    from lfd_sim.task.case import load_case_file
    from lfd_sim.task.hands import hand_file_text

    if not args.files:
        raise InvalidInputError("lfd-sim demos calibrate needs recording files (.npz or .csv)")
    check_files(args.files)
    out = Path(args.out)
    if out.suffix != ".toml":
        raise InvalidInputError(f"--out {out} must end in .toml (a hand file a case names)")
    case = load_case_file(args.case or CALIBRATION_CASE)
    recordings = [r for path in args.files for r in read_recordings(Path(path))]
    stats = medians([measure_recording(t, x) for _, t, x in recordings])
    fit = calibrate_hand(stats, case.demos.motion, np.array(case.demos.via))
    names = ", ".join(Path(f).name for f in args.files)
    comments = [
        f"Hand model calibrated by `lfd-sim demos calibrate` on {len(recordings)} recordings "
        f"({names}).",
        f"Base: the [demos.motion] of {case.id}; fitted: {', '.join(FITTED)}, wander_band_hz, "
        "and pace_s_per_m, idle_before_s, idle_after_s to the recordings' median duration per "
        "metre and idle times.",
        "Per band, the deviation's RMS over the motion [mm]: recordings' median, this model:",
        *(
            f"  {lo:g}-{hi:g} Hz: {t:.4g} -> {f:.4g}"
            for (lo, hi), t, f in zip(BANDS, fit.target_mm, fit.fitted_mm, strict=True)
        ),
        f"Misfit (RMS over the bands of ln(model / recordings)): {fit.misfit:.3f}.",
        f"Recordings' peak tcp speed {stats['peak_speed_m_s'][0]:.3g} m/s, motion duration "
        f"per metre {stats['duration_per_m_s'][0]:.3g} s/m, idle {stats['idle_before_s'][0]:.3g}"
        f" s before and {stats['idle_after_s'][0]:.3g} s after the motion.",
        "[recordings]: the recordings' statistics (median, min, max), figures derived from them.",
    ]
    out.parent.mkdir(parents=True, exist_ok=True)
    source = f"{names} ({len(recordings)} recordings)"
    write_atomic(out, hand_file_text(fit.model, comments, (source, stats)))
    print("| band | recordings: median [mm] | calibrated model [mm] |\n|---|---|---|")
    for (lo, hi), t, f in zip(BANDS, fit.target_mm, fit.fitted_mm, strict=True):
        print(f"| {lo:g}-{hi:g} Hz | {t:.3g} | {f:.3g} |")
    fitted = ", ".join(f"{k} {v * 1e3:.3g} mm" for k, v in fit.amplitudes().items())
    lo, hi = fit.model.wander_band_hz
    print(f"fitted: {fitted}; wander band {lo:g}-{hi:g} Hz; misfit {fit.misfit:.3f} -> {out}")
    return 0


def add_recordings_arguments(p: argparse.ArgumentParser) -> None:
    """The arguments of ``lfd-sim recordings``."""
    p.add_argument("files", nargs="+", help="recording files (.npz or .csv: demo, t, x, y, z)")
    p.add_argument(
        "--case",
        default=None,
        help="also measure this case's simulated demonstrations (a cell's, from --seed)",
    )
    p.add_argument("--seed", type=int, default=0, help="the case's seed (default 0)")
    p.add_argument("--json", action="store_true", help="print the medians as JSON")


def check_files(files: list[str]) -> None:
    """Every file exists (checked at the boundary, before any is read)."""
    missing = [f for f in files if not Path(f).is_file()]
    if missing:
        raise InvalidInputError(f"no such recording file: {', '.join(missing)}")


def cmd_verdicts(args: argparse.Namespace) -> int:
    """Print the equal-verdicts table; exit 1 when a rule breaks (as ``check`` does)."""
    from lfd_sim.report.equivalence import compare_directories

    table = compare_directories(Path(args.old), Path(args.new))
    print(table.markdown(), end="")
    return 0 if table.holds else 1
