"""The argument parser of ``lfd-sim``: every command, its options and its example."""

from __future__ import annotations

import argparse
from collections.abc import Callable

from lfd_sim.cli import commands, comparison_commands, video_commands
from lfd_sim.cli.arguments import (
    CASE_HELP,
    COUNT,
    DEMOS_HELP,
    MAX_SEEDS,
    SEED,
    cache_options,
    case_list_option,
    cell_options,
    int_at_least,
    seed_list,
    timing_options,
    video_options,
    workers_options,
)


class _Parser(argparse.ArgumentParser):
    """argparse with one-line errors: what was wrong and where the help is, exit 2."""

    def error(self, message: str) -> None:  # type: ignore[override]
        self.exit(2, f"{self.prog}: {message} (see `{self.prog} --help`)\n")


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of ``lfd-sim``."""
    from lfd_sim import __version__
    from lfd_sim.bench import GENERATED_SUITES, SUITE_LAYOUTS, SUITE_LEVELS, SUITES

    parser = _Parser(
        prog="lfd-sim", description="MuJoCo benchmark for GMM/GMR learning from demonstration."
    )
    parser.add_argument("--version", action="version", version=f"lfd-sim {__version__}")
    sub = parser.add_subparsers(
        dest="command", required=True, metavar="COMMAND", parser_class=_Parser
    )

    def command(
        name: str,
        help_: str,
        example: str,
        func: Callable[[argparse.Namespace], int],
        parents: tuple[argparse.ArgumentParser, ...] = (),
    ) -> argparse.ArgumentParser:
        p = sub.add_parser(
            name,
            help=help_,
            description=help_,
            epilog=f"example: {example}",
            parents=list(parents),  # type: ignore[arg-type]  # typeshed ties them to _Parser
        )
        p.set_defaults(func=func)
        return p

    p = command(
        "cases",
        "list the shipped case studies, the difficulty axes and the task families; "
        "'cases generate' writes case files of a family",
        "lfd-sim cases generate --family slalom --count 20 --seed 0 --out my_cases",
        commands.cmd_cases,
    )
    actions = p.add_subparsers(dest="cases_action", metavar="ACTION", parser_class=_Parser)
    g = actions.add_parser(
        "generate",
        help="write the first COUNT feasible draws of a procedural task family as case files",
        description="write the first COUNT feasible draws of a procedural task family as "
        "case files OUT/FAMILY/ID.toml, and OUT/FAMILY/generation-sSEED.json (every draw's fate: "
        "kept, or discarded at its geometry, its demonstrations, the intended path from the "
        "demonstrated start or the pick at the suite's seeds); deterministic in (family, "
        "seed, draw)",
        epilog="example: lfd-sim cases generate --family slalom --count 20 --seed 0 --out my_cases",
        parents=[workers_options(False)],  # type: ignore[list-item]  # as in command()
    )
    g.set_defaults(func=commands.cmd_cases_generate)
    g.add_argument("--family", required=True, help="a family of `lfd-sim cases`")
    g.add_argument("--count", type=COUNT, required=True, help="feasible case files to write")
    g.add_argument("--seed", type=SEED, default=0, help="seed of the draws (>= 0)")
    g.add_argument("--out", required=True, help="directory (FAMILY/ is made in it)")
    command("methods", "list the methods and the criteria", "lfd-sim methods", commands.cmd_methods)
    p = command(
        "learn",
        "learn a path from your own demonstrations (.npz or .csv): noise + GMM/GMR + search",
        "lfd-sim learn --demos demos.csv --criterion ibe-z --out path.npz",
        commands.cmd_learn,
    )
    p.add_argument(
        "--demos",
        required=True,
        help=".npz (array positions (n, T, D), optional times (n, T)) or .csv "
        "(columns demo, t, x, y[, z]); any length unit",
    )
    p.add_argument(
        "--criterion",
        default="ibe-z",
        help="criterion name or module:attr (default ibe-z, the unit-free form of the "
        "paper's IBE; ibe is the literal one, whose choice depends on the length unit)",
    )
    p.add_argument("--optimiser", default="sa-rl", help="sa-rl (default), sa, exhaustive, ...")
    p.add_argument("--seed", type=SEED, default=0, help="seed (>= 0)")
    p.add_argument(
        "--n-points",
        type=int_at_least(2, 100_000),
        default=None,
        help="common T after resampling (default: the longest demo's)",
    )
    p.add_argument(
        "--mu-noise",
        type=float,
        nargs="+",
        default=None,
        help="mu_noise values, demos' unit (default: from their spread)",
    )
    p.add_argument(
        "--sigma-noise",
        type=float,
        nargs="+",
        default=None,
        help="sigma_noise values, demos' unit (default: from their spread)",
    )
    p.add_argument("--k-min", type=int_at_least(2, 1000), default=2, help="least K (default 2)")
    p.add_argument(
        "--k-max",
        type=int_at_least(2, 1000),
        default=None,
        help="largest K: every K from --k-min to it (default: the grid 2-20, then ~14 %% "
        "steps to 171, capped by the points)",
    )
    p.add_argument("--out", required=True, help="the .npz path (and its .json summary)")
    p = command(
        "validate",
        "check case files without simulating anything (exit 2 on the first bad one)",
        "lfd-sim validate my_case.toml case2_obstacles",
        commands.cmd_validate,
    )
    p.add_argument("cases", nargs="+", metavar="CASE", help=CASE_HELP)
    p = command(
        "scene",
        "write a case's whole cell as one self-contained MJCF file (opens in MuJoCo's viewer)",
        "lfd-sim scene --case case2_obstacles --out scenes/case2_obstacles.xml",
        commands.cmd_scene,
    )
    p.add_argument("--case", required=True, help=CASE_HELP)
    p.add_argument("--out", default=None, help="the .xml file (default: scenes/CASE.xml)")
    p = command(
        "demos",
        "generate and save trembling demonstrations, or calibrate the hand model on "
        "recordings (demos calibrate)",
        "lfd-sim demos --case case2_obstacles --seed 0 --out demos",
        commands.cmd_demos,
    )
    p.add_argument(
        "action",
        nargs="?",
        choices=["calibrate"],
        default=None,
        help="calibrate: fit the hand model's wander, tremor, jerks and sensor noise to "
        "recordings' deviation spectrum and write a hand file a case can name",
    )
    p.add_argument(
        "files",
        nargs="*",
        help="with calibrate: recording files (.npz or .csv: demo, t, x, y, z)",
    )
    p.add_argument(
        "--case",
        default=None,
        help=CASE_HELP + "; with calibrate, the case whose hand model and via-points are the "
        "base (default case1_conveyor)",
    )
    p.add_argument("--seed", type=SEED, default=0, help="seed (>= 0)")
    p.add_argument(
        "--n",
        type=int_at_least(2, 100),
        default=None,
        help="number of demos (default: the case's)",
    )
    p.add_argument(
        "--out",
        required=True,
        help="output path (npz: writes .npz and .json; hdf5: .hdf5; calibrate: the hand file)",
    )
    p.add_argument(
        "--format",
        choices=["npz", "hdf5"],
        default="npz",
        help="npz (default) or a robomimic-style HDF5 file (needs h5py)",
    )

    p = command(
        "verdicts",
        "do two results directories of the same cells conclude the same? the equal-verdicts "
        "table (chosen K, flips, rates, paired cycle-time and DTW shifts, ranks)",
        "lfd-sim verdicts benchmarks/reproduction results/new",
        comparison_commands.cmd_verdicts,
    )
    p.add_argument("old", help="the reference results directory")
    p.add_argument("new", help="the results directory to compare with it")

    p = command(
        "recordings",
        "measure demonstration recordings (tremor and wander per band, speed, pace, idle "
        "time), and a case's simulated demonstrations beside them",
        "lfd-sim recordings demos.npz --case case1_conveyor",
        comparison_commands.cmd_recordings,
    )
    comparison_commands.add_recordings_arguments(p)

    p = command(
        "run",
        "run one episode: demos, learning, cut-in, tracked pick-and-place",
        "lfd-sim run --case case1_conveyor --seed 0 --method ibe",
        commands.cmd_run,
        (cell_options(), cache_options("none"), video_options()),
    )
    p.add_argument("--json", action="store_true", help="print the whole EpisodeResult")
    p.add_argument(
        "--path",
        default=None,
        help="track this carry path instead of learning one (replaces --method): .csv rows "
        "x,y,z in m (header optional), .npy (N, 3) or .npz array 'path'; from the "
        "demonstrated pick to above the box, cut in at the grasp like a learned path",
    )
    p.add_argument("--rrd", default=None, help="also write a rerun recording into this directory")
    p.add_argument(
        "--video",
        default=None,
        help="also film the episode: FILE.mp4 (or .gif), real time at 30 fps, headless; "
        "with --rrd the clip goes into the recording too",
    )
    p = command(
        "record",
        "run one episode and write its rerun recording (.rrd)",
        "lfd-sim record --case case2_obstacles --seed 0 --method ibe --out c2.rrd",
        commands.cmd_record,
        (cell_options(), cache_options("none"), video_options()),
    )
    p.add_argument("--out", required=True, help="the .rrd file to write")
    p.add_argument("--video", default=None, help="also write the episode's clip as FILE.mp4")
    p.add_argument(
        "--no-video",
        dest="embed_video",
        action="store_false",
        help="record without the clip (the recording then needs no OpenGL)",
    )
    p.add_argument("--spawn", action="store_true", help="also open the rerun viewer")
    p = command(
        "bench",
        "sweep cases x seeds x methods; write episodes.jsonl and summaries",
        "lfd-sim bench --suite quick --out results/quick",
        commands.cmd_bench,
        (
            case_list_option(),
            timing_options(),
            workers_options(True),
            cache_options("OUT/.cache"),
            video_options(),
        ),
    )
    p.add_argument(
        "--suite",
        choices=list(SUITES),
        default="quick",
        help="; ".join(
            f"{name}: {n} seeds per case and method"
            + (
                f", the shipped cases and {', '.join((*SUITE_LEVELS[name], *SUITE_LAYOUTS[name]))}"
                if SUITE_LEVELS[name] or SUITE_LAYOUTS[name]
                else ", every generated layout of the task families"
                if name in GENERATED_SUITES
                else ""
            )
            for name, n in SUITES.items()
        ),
    )
    p.add_argument(
        "--no-figure-data",
        dest="figure_data",
        action="store_false",
        help="skip what `lfd-sim report` needs (each case's seed-0 trace and exhaustive table)",
    )
    p.add_argument(
        "--seeds",
        type=COUNT,
        default=None,
        help=f"run seeds 0..N-1, N <= {MAX_SEEDS} (overrides --suite)",
    )
    p.add_argument(
        "--methods",
        default=None,
        help="comma-separated labels (default: every method of `lfd-sim methods`; with "
        "--paths, none besides the paths)",
    )
    p.add_argument("--demos", default=None, help=DEMOS_HELP)
    p.add_argument(
        "--paths",
        default=None,
        help="also score given carry paths, method label 'path': a directory with one file "
        "per seed, DIR/CASE/seedN.csv or DIR/seedN.csv (or .npy, .npz; see `run --path`)",
    )
    p.add_argument("--out", required=True, help="results directory")
    p.add_argument("--resume", action="store_true", help="skip cells already in --out")
    p.add_argument(
        "--fail-fast",
        action="store_true",
        help="stop at the first cell that ends in error (a learner or the runner raised)",
    )
    p.add_argument(
        "--allow-errors",
        action="store_true",
        help="exit 0 even when cells ended in error (by default bench writes every cell, "
        "then exits 2 and names the first)",
    )
    p.add_argument("--rrd", default=None, help="write one recording per cell into this directory")
    p.add_argument(
        "--video",
        default=None,
        help="film each (case, method) of --video-seeds into this directory as "
        "CASE__METHOD__seedN.mp4 (after the sweep; with --rrd, as it records them)",
    )
    p.add_argument(
        "--video-seeds",
        type=seed_list,
        default=(0,),
        help="comma-separated seeds to film with --video (default 0)",
    )
    p = command(
        "video",
        "film one cell of several methods side by side (same demos and start), headless",
        "lfd-sim video --case case2_obstacles --methods bic,ibe,ibe-z,dmp --seed 0 --out c2.mp4",
        video_commands.cmd_video,
        (cell_options(with_method=False), cache_options("none"), video_options()),
    )
    p.add_argument(
        "--methods",
        default="bic,eudis,ibe,ibe-z",
        help="comma-separated method labels, one tile each (default bic,eudis,ibe,ibe-z)",
    )
    p.add_argument("--out", required=True, help="the video: FILE.mp4 (or .gif)")
    p.add_argument(
        "--tail",
        type=float,
        default=None,
        help="seconds to show after the carry starts (default: until the longest episode ends)",
    )
    p = command(
        "media",
        "write the README's gallery: one GIF per paper case comparing the criteria",
        "lfd-sim media --out benchmarks/media",
        video_commands.cmd_media,
    )
    p.add_argument("--out", default="benchmarks/media", help="directory of the GIFs")
    p = command(
        "optimisers",
        "optimiser study (paper Table 3): global-minimum success rates",
        "lfd-sim optimisers --runs 100 --out results/optimisers",
        commands.cmd_optimisers,
        (case_list_option(), workers_options(False), cache_options("OUT/.cache")),
    )
    p.add_argument("--runs", type=COUNT, default=100, help="optimiser seeds per optimiser")
    p.add_argument("--out", required=True)
    p = command(
        "study",
        "a study on the paper's two cases: 'difficulty' runs every method along each axis "
        "(tremor, wander, spread, demos, outlier, offset, gap, takt; and routes, on two "
        "two-routes layouts) to its breaking point; "
        "'k-tradeoff' the GMR path at fixed K from 2 to 60, no search",
        "lfd-sim study difficulty --out results/difficulty --seeds 10",
        commands.cmd_study,
        (workers_options(True), cache_options("OUT/.cache")),
    )
    p.add_argument("name", choices=["difficulty", "k-tradeoff"], help="the study")
    p.add_argument("--out", required=True, help="results directory (resumed if it exists)")
    p.add_argument("--seeds", type=COUNT, default=10, help="seeds per level and method")
    p.add_argument("--methods", default=None, help="comma-separated method labels (default: all)")
    p = command(
        "reproduce",
        "the paper reproduction: full suite, optimiser and sf studies, figures, REPORT.md",
        "lfd-sim reproduce --out benchmarks/reproduction --figures benchmarks/report "
        "--report benchmarks/REPORT.md",
        commands.cmd_reproduce,
        (workers_options(True), cache_options("OUT/.cache")),
    )
    p.add_argument("--out", required=True, help="results directory (resumed if it exists)")
    p.add_argument("--figures", required=True, help="directory for the figures")
    p.add_argument("--report", required=True, help="the markdown report to write")
    p.add_argument("--seeds", type=COUNT, default=50, help="seeds per case and method")
    p.add_argument("--runs", type=COUNT, default=100, help="optimiser study runs")
    p.add_argument("--sf-seeds", type=COUNT, default=10, help="seeds of the sf study per case")
    p.add_argument(
        "--unit-seeds", type=COUNT, default=1, help="seeds of the unit study (mm, cm, m) per case"
    )
    p.add_argument(
        "--difficulty-seeds",
        type=COUNT,
        default=10,
        help="seeds per level of the difficulty study (lfd-sim study difficulty)",
    )
    p.add_argument(
        "--anytime-seeds",
        type=COUNT,
        default=20,
        help="landscapes (seeds) per case of the anytime optimiser curves",
    )
    p.add_argument(
        "--k-tradeoff-seeds",
        type=COUNT,
        default=10,
        help="seeds per K of the K trade-off study (lfd-sim study k-tradeoff)",
    )
    p.add_argument(
        "--generalisation-seeds",
        type=COUNT,
        default=SUITES["generalisation"],
        help="seeds per generated layout of the generalisation suite "
        "(lfd-sim bench --suite generalisation)",
    )
    p.add_argument(
        "--dataset-repetitions",
        type=COUNT,
        default=10,
        help="repetitions of the LASA protocol (lfd-sim evaluate --dataset lasa)",
    )
    p.add_argument(
        "--timing-seeds",
        type=COUNT,
        default=10,
        help="seeds of the comparison sweep with the min-jerk carry timing",
    )
    p.add_argument(
        "--media",
        default=None,
        help="also write the README's gallery GIFs into this directory (needs OpenGL)",
    )
    p = command(
        "paper-report",
        "write the reproduction report from a results directory (no simulation)",
        "lfd-sim paper-report --results benchmarks/reproduction --figures benchmarks/report "
        "--out benchmarks/REPORT.md",
        commands.cmd_paper_report,
    )
    p.add_argument("--results", required=True)
    p.add_argument("--figures", required=True)
    p.add_argument("--out", required=True)
    p = command(
        "check",
        "compare results with a baseline; exit 1 on a regression",
        "lfd-sim check --results results/quick --baseline benchmarks/baseline.json",
        commands.cmd_check,
    )
    p.add_argument("--results", required=True)
    p.add_argument("--baseline", required=True)
    p.add_argument(
        "--partial",
        action="store_true",
        help="check only the baseline's (case, method) pairs whose every cell is in the "
        "results (a part of the suite)",
    )
    p = command(
        "compact",
        "rewrite results files with one line per cell: drop superseded and unreadable lines "
        "(and, with --stale, cells made by other package versions)",
        "lfd-sim compact benchmarks/reproduction benchmarks/reproduction/difficulty",
        commands.cmd_compact,
    )
    p.add_argument("results", nargs="+", help="results directories or episodes.jsonl files")
    p.add_argument(
        "--stale",
        action="store_true",
        help="also drop the cells whose package versions are not the installed ones (a "
        "resumed sweep would re-run them)",
    )
    p.add_argument("--dry-run", action="store_true", help="count what would go; write nothing")
    p = command(
        "platform",
        "print this process's numerical platform (what decides a cell's last bits), or with "
        "--env the variables that pin it for a process that loads numpy first",
        "lfd-sim platform --env",
        commands.cmd_platform,
    )
    p.add_argument(
        "--env",
        action="store_true",
        help="print `export` lines of the pinned platform's variables (none where it does not pin)",
    )
    p = command(
        "baseline",
        "write a baseline file from a results directory",
        "lfd-sim baseline --results results/quick --out benchmarks/baseline.json",
        commands.cmd_baseline,
    )
    p.add_argument("--results", required=True)
    p.add_argument("--out", required=True)
    p.add_argument("--suite", choices=list(SUITES), default="quick")
    p = command(
        "report",
        "figures like the paper's and report.md from a results directory",
        "lfd-sim report --results results/quick --out results/quick/report",
        commands.cmd_report,
    )
    p.add_argument("--results", required=True, help="a results directory (read only)")
    p.add_argument("--out", required=True)
    p = command(
        "evaluate",
        "every learner on a demonstration dataset (LASA, or your file), scored against "
        "held-out demonstrations (the LPV-DS protocol)",
        "lfd-sim evaluate --dataset lasa --out results/datasets",
        commands.cmd_evaluate,
        (workers_options(False),),
    )
    p.add_argument(
        "--dataset",
        required=True,
        help="'lasa' (26 single-pattern shapes; needs pip install 'lfd-sim[datasets]') or a "
        "demonstration file (.npz, .csv, .hdf5 as `learn` and --demos read, in m)",
    )
    p.add_argument("--out", required=True, help="results directory (resumed if it exists)")
    p.add_argument(
        "--methods",
        default=None,
        help="comma-separated method labels or plug-ins (default: every method that applies)",
    )
    p.add_argument(
        "--repetitions", type=COUNT, default=10, help="repetitions of the stochastic methods"
    )
    p.add_argument("--shapes", default=None, help="comma-separated LASA shapes (default: all 26)")
    p = command(
        "leaderboard",
        "one ranked table per suite and per dataset, from results directories",
        "lfd-sim leaderboard --results results/quick results/mine --out results/leaderboard",
        commands.cmd_leaderboard,
    )
    p.add_argument(
        "--results",
        required=True,
        nargs="+",
        help="results directories of bench, reproduce or evaluate (the same cells merge)",
    )
    p.add_argument(
        "--out", default=None, help="also write leaderboard.md and leaderboard.json here"
    )
    p = command(
        "view",
        "open MuJoCo's interactive viewer on a case (needs a display)",
        "lfd-sim view --case case2_obstacles",
        commands.cmd_view,
    )
    p.add_argument("--case", required=True, help=CASE_HELP)
    p = command(
        "perf",
        "run the speed benchmarks in benchmarks/",
        "lfd-sim perf learning sim work --out benchmarks/results",
        commands.cmd_perf,
    )
    p.add_argument(
        "which",
        nargs="*",
        default=["learning", "sim", "work"],
        choices=[
            "learning",
            "sim",
            "work",
            "video",
            "profile",
            "scale",
            "gmr-bic",
            "em-tolerance",
            "floor",
        ],
        help="which benchmarks (default: learning sim work; video needs an OpenGL platform; "
        "profile: where one (case, seed) group's time goes, stage by stage and by function; "
        "scale: 10,000 stand-in cells through Dask, the result files and a killed client; "
        "gmr-bic: its stopping rule over K against the full scan; em-tolerance: looser EM "
        "tolerances against the committed cells, by the equal-verdicts rule; floor: the "
        "committed reproduction's CPU, simulation against learning, from its cells)",
    )
    p.add_argument("--out", default="benchmarks/results")
    p.add_argument("--quick", action="store_true", help="fewer repeats")
    return parser
