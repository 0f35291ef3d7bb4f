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

#: The statistics the table prints, with their units, in order.
ROWS = (
    ("band_0.5_1_mm", "0.5-1 Hz deviation RMS, motion [mm]"),
    ("band_1_4_mm", "1-4 Hz deviation RMS, motion [mm]"),
    ("band_4_8_mm", "4-8 Hz deviation RMS, motion [mm]"),
    ("band_8_12_mm", "8-12 Hz deviation RMS, motion [mm]"),
    ("band_12_30_mm", "12-30 Hz deviation RMS, motion [mm]"),
    ("band_1_4_whole_mm", "1-4 Hz, whole recording [mm]"),
    ("band_8_12_whole_mm", "8-12 Hz, whole recording [mm]"),
    ("peak_speed_m_s", "peak tcp speed [m/s]"),
    ("mean_to_peak_speed", "mean / peak speed, motion"),
    ("duration_per_m_s", "motion duration per metre [s/m]"),
    ("idle_before_s", "idle before the motion [s]"),
    ("idle_after_s", "idle after the motion [s]"),
    ("motion_share", "motion share of the recording"),
)


def cmd_recordings(args: argparse.Namespace) -> int:
    from lfd_sim.learning.data.recording_stats import measure_recording, medians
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
    for key, label in ROWS:
        med, low, high = real[key]
        line = f"| {label} | {med:.3g} ({low:.3g}-{high:.3g}) |"
        if simulated is not None:
            sim = simulated[key][0]
            ratio = sim / med if med else math.nan
            line += f" {sim:.3g} | {ratio:.2g} |"
        print(line)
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
