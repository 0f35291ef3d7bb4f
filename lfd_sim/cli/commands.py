"""What each ``lfd-sim`` command does, once its arguments are parsed: each ``cmd_*``
calls the library and prints. Imports happen inside, so ``--help`` stays fast. One
concept (~420 lines): the commands, one small function each."""

from __future__ import annotations

import argparse
import importlib.util
import json
import os
import sys
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING

from lfd_sim.cli.arguments import cache_of, methods_of, new_file, with_demos
from lfd_sim.cli.video_commands import film_sweep_cells, render_options, say_video, video_target
from lfd_sim.errors import InvalidInputError, LfdSimError

if TYPE_CHECKING:
    from lfd_sim.bench.methods import Method
    from lfd_sim.results.episodes import EpisodeResult
    from lfd_sim.task.spec import CaseSpec
    from lfd_sim.viz.video import VideoInfo

BENCHMARKS = Path(__file__).resolve().parents[2] / "benchmarks"


def _case_list(values: list[str]) -> list[CaseSpec]:
    """Load cases; refuse two that share an id (results are keyed by case id)."""
    from lfd_sim.sim import load_case

    cases = [load_case(v) for v in values]
    seen: dict[str, str] = {}
    for case in cases:
        if case.id in seen:
            raise InvalidInputError(
                f"two cases have the id {case.id!r} ({seen[case.id]} and {case.source}); "
                "results are keyed by id: give each case its own id, or pass it once"
            )
        seen[case.id] = case.source
    return cases


def _output_dir(path: str, flag: str) -> Path:
    """A directory to write into, created if needed (like ``bench --out``)."""
    directory = Path(path)
    if directory.exists() and not directory.is_dir():
        raise InvalidInputError(f"{flag} {path} is a file, not a directory")
    try:
        directory.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise InvalidInputError(f"cannot create {flag} {path}: {exc.strerror}") from None
    return directory


def cmd_cases(args: argparse.Namespace) -> int:
    from lfd_sim.sim import load_case, shipped_cases
    from lfd_sim.task.axes import AXES

    for cid in shipped_cases():
        print(f"{cid:24s} {load_case(cid).description}")
    print("\ndifficulty axes, written CASE@axis=value[,axis=value]:")
    for axis in AXES.values():
        unit = f" [{axis.unit}]" if axis.unit else ""
        print(f"  {axis.name:8s} {axis.description}{unit}, {axis.minimum:g}..{axis.maximum:g}")
    from lfd_sim.task.families import FAMILIES, generated_layouts

    print("\nprocedural task families (lfd-sim cases generate --family NAME):")
    for fam in FAMILIES.values():
        layouts = generated_layouts(fam.name)
        ids = f": {layouts[0].stem} .. {layouts[-1].stem}" if layouts else ""
        print(f"  {fam.name:16s} {fam.description} ({len(layouts)} layouts shipped{ids})")
    print("a shipped layout's id is a case id: lfd-sim run --case narrow-passage-s0-010")
    return 0


def cmd_cases_generate(args: argparse.Namespace) -> int:
    from lfd_sim.studies.generate import Draw, generate
    from lfd_sim.task.families import family

    family(args.family)  # an unknown family fails before any directory is made
    out = Path(args.out)

    def note(draw: Draw) -> None:
        fate = "kept     " if draw.kept else f"{draw.stage:9s}"
        print(f"  {draw.case_id:28s} {fate} {draw.reason[:100]}", flush=True)

    record = generate(args.family, args.count, args.seed, out, workers=args.workers, note=note)
    discarded = ", ".join(f"{n} at {stage}" for stage, n in record["discarded"].items() if n)
    print(
        f"{args.family}: {record['kept']} case files from {record['draws']} draws "
        f"(discard rate {record['discard_rate']:.0%}: {discarded or 'none'}) -> "
        f"{out / args.family}"
    )
    return 0


def cmd_validate(args: argparse.Namespace) -> int:
    for case in _case_list(args.cases):
        print(f"ok  {case.id:24s} {case.source}  sha256 {case.content_hash[:16]}")
    return 0


def cmd_scene(args: argparse.Namespace) -> int:
    from lfd_sim.results.episodes import write_atomic
    from lfd_sim.sim import build_cell, load_case

    case = load_case(args.case)
    out = new_file(args.out or f"scenes/{case.id}.xml", (".xml",))
    cell = build_cell(case)
    write_atomic(out, cell.xml)
    print(f"{case.id}: {cell.model.nbody} bodies, {cell.model.ngeom} geoms -> {out}")
    return 0


def cmd_demos(args: argparse.Namespace) -> int:
    if args.action == "calibrate":
        from lfd_sim.cli.comparison_commands import cmd_calibrate

        return cmd_calibrate(args)
    if args.files:
        raise InvalidInputError(
            f"lfd-sim demos takes no files ({' '.join(args.files)}) unless it calibrates: "
            "lfd-sim demos calibrate FILE... --out MODEL.toml"
        )
    if args.case is None:
        raise InvalidInputError("lfd-sim demos needs --case (or: lfd-sim demos calibrate FILE...)")
    from lfd_sim.sim import build_cell, generate_demonstrations, load_case

    cell = build_cell(load_case(args.case))
    # HDF5 carries MuJoCo's states, so that a robomimic user can replay each sample.
    recorded = generate_demonstrations(cell, args.seed, args.n, record_states=args.format == "hdf5")
    if args.format == "hdf5":
        from lfd_sim.sim.demonstrator import physics_steps_per_sample
        from lfd_sim.sim.hdf5 import save_hdf5

        target = save_hdf5(
            recorded,
            args.out,
            model_xml=cell.xml,
            case_hash=cell.case.content_hash,
            physics_steps_per_sample=physics_steps_per_sample(cell),
        )
    else:
        recorded.save(args.out)
        target = Path(args.out).with_suffix(".npz")
    print(
        f"{recorded.demos.n_demos} demonstrations of {cell.case.id} "
        f"({recorded.rejected} rejected for touching obstacles) -> {target}"
    )
    return 0


def cmd_run(args: argparse.Namespace) -> int:
    video = video_target(args.video) if args.video else None
    options = render_options(args) if video is not None else None
    from lfd_sim.bench import parse_method, run_cell
    from lfd_sim.sim import load_case

    rrd_dir = _output_dir(args.rrd, "--rrd") if args.rrd else None
    case = with_demos(load_case(args.case), args.demos)
    if args.path is not None:
        from lfd_sim.bench.given_paths import read_given_path
        from lfd_sim.bench.methods import given_path_method

        read_given_path(args.path)  # checked here, at the boundary
        method = given_path_method(args.path)
    else:
        method = parse_method(args.method)
    video_info, video_error = None, None
    if rrd_dir is not None or video is not None:
        from lfd_sim.bench.runner import trace_cell

        result, trace = trace_cell(
            case, args.seed, method, cache=cache_of(args, None), timing=args.timing
        )
        clip = None
        if video is not None:
            from lfd_sim.viz.video import cell_video

            try:  # the cell's result stands (and is printed) whatever the video does
                video_info = cell_video(trace, result, video, options)
                clip = video.read_bytes() if video.suffix.lower() == ".mp4" else None
            except LfdSimError as exc:
                video_error = exc
        if rrd_dir is not None:
            from lfd_sim.viz import record_cell, record_path

            record_cell(trace, result, record_path(rrd_dir, result), video=clip)
    else:
        result = run_cell(case, args.seed, method, cache=cache_of(args, None), timing=args.timing)
    if args.json:
        print(json.dumps(result.to_dict(), indent=2, sort_keys=True))
        return _learner_raised(result) or _video_outcome(video_info, video_error, quiet=True)
    learned = result.learning_record
    print(f"{result.case}  seed {result.seed}  method {result.method}")
    first = result.detail.splitlines()[0] if result.detail else ""
    print(f"  outcome: {result.outcome}" + (f" ({first})" if first else ""))
    if _learner_raised(result):
        return 2
    if learned.n_weights_per_dim is not None:
        kind = "ProMP" if learned.learner == "promp" else "DMP"
        print(f"  {kind} with {learned.n_weights_per_dim} weights per axis, no search")
    elif learned.n_components is not None and learned.search is None:
        print(f"  chose K={learned.n_components} by BIC over every K of the range")
    elif (found := learned.search) is not None:
        print(
            f"  chose K={found.n_components}, mu_noise={found.mu_noise_mm} mm, "
            f"sigma_noise={found.sigma_noise_mm} mm after {found.n_evaluations} of "
            f"{found.space_size} indices"
        )
    m = result.metrics
    if m:
        print(
            f"  tracking error max {m['tracking_error_max_m'] * 1000:.1f} mm, "
            f"simulated {m['episode_sim_time_s']:.1f} s"
        )
        if m.get("cycle_time_s") is not None:
            print(
                f"  cycle time {m['cycle_time_s']:.2f} s (carry {m['carry_duration_s']:.2f} s, "
                f"{result.timing}), peak tcp acceleration "
                f"{m['tcp_acceleration_peak_m_s2']:.2f} m/s², slip {m['slip_max_m'] * 1000:.1f} mm"
            )
    if m.get("heldout_dtw_mm") is not None:
        print(
            f"  against {m['heldout_demos']} held-out demos: DTW {m['heldout_dtw_mm']:.1f} mm "
            f"per point, Fréchet {m['heldout_frechet_mm']:.1f} mm"
        )
    print(f"  wall time {result.timings['total_s']:.1f} s")
    return _video_outcome(video_info, video_error)


def _learner_raised(result: EpisodeResult) -> int:
    """2, with the cell's traceback on stderr, if its learner or the runner raised."""
    if result.reason != "error":
        return 0
    print(
        f"lfd-sim: the cell ended in error (its learner or the runner raised):\n{result.detail}",
        file=sys.stderr,
    )
    return 2


def _video_outcome(info: VideoInfo | None, error: LfdSimError | None, quiet: bool = False) -> int:
    """Report the video of a command whose main work is done: 2 if it failed."""
    if error is not None:
        print(f"lfd-sim: no video: {str(error).splitlines()[0]}", file=sys.stderr)
        return 2
    if info is not None and not quiet:
        say_video(info)
    return 0


def _given_paths(source: str, cases: list[CaseSpec], n_seeds: int) -> Method:
    """The given-path method of ``bench --paths``, after reading every seed's file."""
    from lfd_sim.bench.given_paths import path_for_seed, read_given_path
    from lfd_sim.bench.methods import given_path_method

    if not Path(source).is_dir():
        raise InvalidInputError(f"--paths must be a directory of seedN.csv files, got {source}")
    for case in cases:
        for seed in range(n_seeds):
            read_given_path(path_for_seed(source, case.id, seed))
    return given_path_method(source)


def cmd_bench(args: argparse.Namespace) -> int:
    options = render_options(args) if args.video else None
    from lfd_sim.bench import (
        GENERATED_SUITES,
        SUITE_LAYOUTS,
        SUITE_LEVELS,
        SUITES,
        SweepSpec,
        run_sweep,
    )
    from lfd_sim.bench.methods import suite_methods
    from lfd_sim.bench.sweep import progress_bar
    from lfd_sim.sim import load_case, shipped_cases
    from lfd_sim.task.families import generated_layouts

    # A suite is its shipped cases plus its difficulty levels and layouts, or the
    # generated layouts (unless --case says which).
    suite: list[str | Path]
    if args.suite in GENERATED_SUITES:
        suite = list(generated_layouts())
    else:
        suite = list(shipped_cases())
        if args.seeds is None:
            suite += [*SUITE_LEVELS[args.suite], *SUITE_LAYOUTS[args.suite]]
    cases = _case_list(args.case) if args.case else [load_case(c) for c in suite]
    cases = [with_demos(c, args.demos) for c in cases]
    n_seeds = args.seeds if args.seeds is not None else SUITES[args.suite]
    if args.paths is not None:
        # Given carry paths, one file per seed: every file read and checked up front.
        methods = methods_of(args.methods) if args.methods is not None else []
        methods.append(_given_paths(args.paths, cases, n_seeds))
    else:
        # The full suite runs every method; the others leave out the costliest
        # (methods.FULL_SUITE_ONLY, a time budget: --methods names any).
        default = suite_methods(full=args.suite == "full")
        methods = methods_of(args.methods) if args.methods is not None else list(default)
    spec = SweepSpec(tuple(cases), tuple(range(n_seeds)), tuple(methods), timing=args.timing)
    video_dir = _output_dir(args.video, "--video") if args.video else None
    video_seeds = tuple(s for s in args.video_seeds if s < n_seeds)
    cell_fn = None  # each (case, seed) runs as a group, sharing its work
    if args.rrd:
        from lfd_sim.viz import RecordingCell

        # With --video too, the recorded cells of --video-seeds are filmed as they run,
        # their clips written to the video directory and put into their recordings.
        cell_fn = RecordingCell(
            _output_dir(args.rrd, "--rrd"), args.timing, options, video_seeds, video_dir
        )
    cache = cache_of(args, args.out)
    report = run_sweep(
        spec,
        Path(args.out),
        workers=args.workers,
        scheduler=args.scheduler,
        resume=args.resume,
        progress=progress_bar,
        cell_fn=cell_fn,
        cache=cache,
        fail_fast=args.fail_fast,
    )
    if args.figure_data:
        from lfd_sim.studies.figure_data import write_figure_data

        # What `lfd-sim report` draws for each case, computed once here (report only reads).
        _, problems = write_figure_data(
            cases,
            Path(args.out),
            n_jobs=args.workers,
            cache=cache,
            progress=_say_progress,
            methods=spec.methods,
            timing=spec.timing,
        )
        report.problems += problems
    if video_dir is not None and options is not None and cell_fn is None:
        from lfd_sim.bench import load_results

        swept, _ = load_results(Path(args.out) / "episodes.jsonl")
        report.problems += film_sweep_cells(spec, swept, video_dir, video_seeds, options, cache)
    for problem in report.problems:
        print(f"lfd-sim: {problem}", file=sys.stderr)
    if report.errors:  # scored, not fatal: but a raising learner must not pass unseen
        print(
            f"lfd-sim: {report.errors} cell(s) ended in error (reason 'error'); the first: "
            f"{report.first_error}"
            + (f"\n{report.first_traceback}" if report.first_traceback else ""),
            file=sys.stderr,
        )
    if report.stale:
        print(
            f"lfd-sim: {report.stale} cell(s) on file were run again: made by other package "
            "versions or from another content of their case file",
            file=sys.stderr,
        )
    print(f"{report.ran} cells run, {report.skipped} already done -> {args.out}/summary.md")
    for case, rows in report.summary["cases"].items():
        for method, s in rows.items():
            print(
                f"  {case:24s} {method:18s} {s['successes']:3d}/{s['episodes']:<3d} "
                f"rate {s['rate']:.2f} [{s['ci95'][0]:.2f}, {s['ci95'][1]:.2f}]"
                + (f"  ({s['discarded']} discarded draws)" if s.get("discarded") else "")
            )
    if report.errors and not args.allow_errors:
        # Every cell is written and summarised; the exit says a learner raised.
        print(
            f"lfd-sim: exit 2: {report.errors} cell(s) ended in error (--allow-errors exits 0)",
            file=sys.stderr,
        )
        return 2
    return 0


def _say_progress(text: str) -> None:
    """A stage's progress line on stderr (figure data, studies)."""
    print(f"lfd-sim: {text}", file=sys.stderr, flush=True)


def cmd_record(args: argparse.Namespace) -> int:
    out = new_file(args.out, (".rrd",))  # checked before the cell runs, not after
    video = video_target(args.video, (".mp4",)) if args.video else None
    # The clip goes into the recording unless --no-video (main chose the GL platform).
    options = render_options(args) if (video is not None or args.embed_video) else None
    from lfd_sim.bench import parse_method
    from lfd_sim.bench.runner import trace_cell
    from lfd_sim.sim import load_case
    from lfd_sim.viz import record_cell

    case, method = with_demos(load_case(args.case), args.demos), parse_method(args.method)
    result, trace = trace_cell(
        case, args.seed, method, cache=cache_of(args, None), timing=args.timing
    )
    clip, info = None, None
    if options is not None and trace.outcome is not None:
        import tempfile

        from lfd_sim.viz.video import cell_video

        with tempfile.TemporaryDirectory() as tmp:
            info = cell_video(trace, result, video or Path(tmp) / "clip.mp4", options)
            clip = info.path.read_bytes()
    record_cell(trace, result, out, spawn=args.spawn, video=clip)
    size_mb = out.stat().st_size / 1e6
    print(
        f"{result.case} seed {result.seed} {result.method}: {result.outcome} -> {out} "
        f"({size_mb:.1f} MB{', with its video' if clip is not None else ''})"
    )
    if info is not None and video is not None:
        say_video(info)
    return 0


def cmd_report(args: argparse.Namespace) -> int:
    from lfd_sim.viz.figures import write_report

    figures = write_report(Path(args.results), Path(args.out))
    print(f"{len(figures)} figures and report.md -> {args.out}")
    return 0


def cmd_optimisers(args: argparse.Namespace) -> int:
    from lfd_sim.sim import load_case, shipped_cases
    from lfd_sim.studies import run_study, study_markdown

    cases = _case_list(args.case) if args.case else [load_case(c) for c in shipped_cases()]
    study = run_study(
        cases, args.runs, Path(args.out), n_jobs=args.workers, cache=cache_of(args, args.out)
    )
    print(study_markdown(study), end="")
    return 0


def cmd_study(args: argparse.Namespace) -> int:
    from lfd_sim.bench.sweep import progress_bar
    from lfd_sim.report.difficulty import difficulty_markdown
    from lfd_sim.studies.difficulty import difficulty_study

    if args.name == "k-tradeoff":
        from lfd_sim.report.k_tradeoff import k_tradeoff_markdown
        from lfd_sim.studies.k_tradeoff import k_tradeoff_study

        if args.methods is not None:
            from lfd_sim.errors import InvalidInputError

            raise InvalidInputError(
                "the K trade-off study runs its own fixed-K methods: no --methods"
            )
        table = k_tradeoff_study(
            Path(args.out),
            seeds=args.seeds,
            workers=args.workers,
            scheduler=args.scheduler,
            cache=cache_of(args, args.out),
            progress=progress_bar,
        )
        print("\n".join(k_tradeoff_markdown(table, {})))
        return 0
    methods = tuple(methods_of(args.methods)) if args.methods is not None else None
    study = difficulty_study(
        Path(args.out),
        seeds=args.seeds,
        workers=args.workers,
        scheduler=args.scheduler,
        cache=cache_of(args, args.out),
        methods=methods,
        progress=progress_bar,
    )
    from lfd_sim.report.data import read_difficulty_episodes

    print("\n".join(difficulty_markdown(study, read_difficulty_episodes(Path(args.out)))))
    return 0


def cmd_learn(args: argparse.Namespace) -> int:
    import numpy as np

    from lfd_sim.learning import SearchSpace, learn_path
    from lfd_sim.learning.data.demo_files import read_demo_file
    from lfd_sim.learning.learn import K_GRID
    from lfd_sim.results.episodes import write_atomic

    out = new_file(args.out, (".npz",))
    recordings, times = read_demo_file(args.demos)
    space = None
    overrides = (args.mu_noise, args.sigma_noise, args.k_max)
    if any(v is not None for v in overrides) or args.k_min != K_GRID[0]:
        from lfd_sim.learning import as_demo_array, default_space

        default = default_space(as_demo_array(recordings, times, args.n_points))
        # --k-max asks for every K up to it; without it, the default grid's Ks from --k-min.
        ks = (
            tuple(range(args.k_min, args.k_max + 1))
            if args.k_max is not None
            else tuple(k for k in default.n_components if k >= args.k_min)
        )
        space = SearchSpace(
            args.mu_noise if args.mu_noise is not None else default.mu_noise,
            args.sigma_noise if args.sigma_noise is not None else default.sigma_noise,
            ks,
        )
    learned = learn_path(
        recordings,
        criterion=args.criterion,
        optimiser=args.optimiser,
        space=space,
        seed=args.seed,
        times=times,
        n_points=args.n_points,
    )
    import io

    buffer = io.BytesIO()
    np.savez(
        buffer,
        path=learned.path,
        weights=learned.weights,
        means=learned.means,
        covariances=learned.covariances,
    )
    write_atomic(out, buffer.getvalue())
    summary = {k: v for k, v in learned.to_dict().items() if k not in ("path", "gmm")}
    write_atomic(out.with_suffix(".json"), json.dumps(summary, indent=2))
    print(
        f"K = {learned.n_components}, mu_noise = {learned.mu_noise:.6g}, "
        f"sigma_noise = {learned.sigma_noise:.6g} (demos' unit), {args.criterion} = "
        f"{learned.criterion_value:.6g}, {learned.evaluations} of {learned.space_size} indices "
        f"evaluated; path ({learned.path.shape[0]}, {learned.path.shape[1]}) -> {out}"
    )
    return 0


def cmd_methods(args: argparse.Namespace) -> int:
    from lfd_sim.bench import METHODS
    from lfd_sim.learning import get_criterion, registered_criteria

    print("methods:")
    for m in METHODS.values():
        print(f"  {m.name:18s} {m.description}")
    print("criteria:")
    for name in registered_criteria():
        c = get_criterion(name)
        invariant = {True: "unit-free", False: "unit-dependent", None: "?"}[c.scale_invariant]
        print(f"  {name:18s} {c.description} [{invariant}]")
    return 0


def cmd_evaluate(args: argparse.Namespace) -> int:
    from lfd_sim.bench import METHODS
    from lfd_sim.report.evaluation import read_evaluation
    from lfd_sim.report.leaderboard import dataset_markdown, dataset_rows
    from lfd_sim.studies.evaluate import NOT_APPLICABLE, evaluate_dataset

    if args.methods is not None:
        methods = methods_of(args.methods)
    else:
        methods = [m for name, m in METHODS.items() if name not in NOT_APPLICABLE]
    shapes = [s.strip() for s in args.shapes.split(",")] if args.shapes else None
    summary_file = evaluate_dataset(
        args.dataset,
        Path(args.out),
        methods,
        repetitions=args.repetitions,
        workers=args.workers,
        shapes=shapes,
        note=_say_progress,
    )
    summary = read_evaluation(summary_file)
    assert summary is not None  # just written
    shown = {key: summary.get(key) for key in ("k_range", "k_values")}
    print("\n".join(dataset_markdown({**shown, "rows": dataset_rows(summary)})))
    print(f"summary -> {summary_file}")
    return 0


def cmd_leaderboard(args: argparse.Namespace) -> int:
    import json

    from lfd_sim.report.leaderboard import leaderboard, leaderboard_markdown
    from lfd_sim.results.episodes import write_atomic

    board = leaderboard([Path(d) for d in args.results])
    text = leaderboard_markdown(board)
    print(text, end="")
    if args.out:
        out = Path(args.out)
        out.mkdir(parents=True, exist_ok=True)
        write_atomic(out / "leaderboard.md", text)
        write_atomic(out / "leaderboard.json", json.dumps(board, indent=1, allow_nan=False))
        print(f"leaderboard -> {out / 'leaderboard.md'}, {out / 'leaderboard.json'}")
        from lfd_sim.viz.figures import pair_matrix_figure

        for i, suite in enumerate(board["suites"]):
            order = [r["method"] for r in suite["rows"]]
            name = "pairs.png" if i == 0 else f"pairs-{i + 1}.png"
            title = f"Paired verdicts: {', '.join(suite['cases'])[:80]}"
            figure = pair_matrix_figure(suite["pairs"], order, out / name, title)
            print(f"pair matrix -> {figure}")
    return 0


def cmd_reproduce(args: argparse.Namespace) -> int:
    from lfd_sim.bench.sweep import progress_bar
    from lfd_sim.report.reproduction import write_paper_report
    from lfd_sim.sim import load_case, shipped_cases
    from lfd_sim.studies.pipeline import ReproductionPlan, reproduce
    from lfd_sim.viz.figures import write_report

    out, figures, report = Path(args.out), Path(args.figures), Path(args.report)
    cache = cache_of(args, args.out)  # one cache: the studies and figures reuse the sweep's
    plan = ReproductionPlan(
        out=out,
        cases=tuple(load_case(c) for c in shipped_cases()),
        seeds=args.seeds,
        runs=args.runs,
        sf_seeds=args.sf_seeds,
        unit_seeds=args.unit_seeds,
        difficulty_seeds=args.difficulty_seeds,
        k_tradeoff_seeds=args.k_tradeoff_seeds,
        anytime_seeds=args.anytime_seeds,
        generalisation_seeds=args.generalisation_seeds,
        dataset_repetitions=args.dataset_repetitions,
        timing_seeds=args.timing_seeds,
        workers=args.workers,
        scheduler=args.scheduler,
        cache=cache,
        command=args.command_line,
    )
    extra: list[tuple[str, Callable[[], object]]] = [
        ("figures", lambda: write_report(out, figures))
    ]
    if args.media:
        from lfd_sim.viz.video import write_gallery

        extra.append(("media", lambda: write_gallery(Path(args.media))))
    reproduce(
        plan,
        extra=extra,
        progress=progress_bar,
        announce=lambda name: print(f"== {name}", flush=True),
        note=_say_progress,
    )
    write_paper_report(out, figures, report, source=args.out)
    print(f"results in {out}, figures in {figures}, report -> {report}")
    return 0


def cmd_paper_report(args: argparse.Namespace) -> int:
    from lfd_sim.report.reproduction import write_paper_report

    write_paper_report(Path(args.results), Path(args.figures), Path(args.out), args.results)
    print(f"report -> {args.out}")
    return 0


def cmd_check(args: argparse.Namespace) -> int:
    from lfd_sim.bench import check

    report = check(Path(args.results), Path(args.baseline), partial=args.partial)
    print(f"comparison: {report.mode}")
    for note in report.notes:
        print(f"note: {note}")
    if report.passed:
        print(f"no regression against {args.baseline}")
        return 0
    for line in report.regressions:
        print(f"REGRESSION {line}")
    return 1


def cmd_compact(args: argparse.Namespace) -> int:
    from lfd_sim.results.compaction import compact

    for target in args.results:
        done = compact(Path(target), drop_stale=args.stale, dry_run=args.dry_run)
        verb = "would drop" if args.dry_run else "dropped"
        print(
            f"{done.path}: {done.cells} cells; {verb} {done.superseded} superseded, "
            f"{done.unreadable} unreadable and {done.stale} stale lines"
        )
    return 0


def cmd_platform(args: argparse.Namespace) -> int:
    from lfd_sim.numerics import describe, fingerprint, pinned_environment

    if args.env:
        for name, value in pinned_environment().items():
            print(f"export {name}='{value}'")
        return 0
    fp = fingerprint()
    print(describe(fp))
    print(f"pin: {fp['pin']}")
    for blas in fp["blas"]:
        print(f"blas: {blas['library']} {blas['version']} kernel {blas['architecture']}")
    print(f"numpy SIMD: {' '.join(fp['numpy_simd'])}")
    return 0


def cmd_baseline(args: argparse.Namespace) -> int:
    from lfd_sim.bench import write_baseline

    baseline = write_baseline(Path(args.results), Path(args.out), args.suite)
    print(f"baseline of {len(baseline['outcomes'])} cells -> {args.out}")
    return 0


def cmd_view(args: argparse.Namespace) -> int:
    from lfd_sim.sim import build_cell, load_case

    if not (os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")):
        raise InvalidInputError("no display: MuJoCo's viewer needs one (set DISPLAY)")
    import mujoco.viewer

    mujoco.viewer.launch(build_cell(load_case(args.case)).model)
    return 0


def cmd_perf(args: argparse.Namespace) -> int:
    from lfd_sim.results.episodes import write_atomic

    out = Path(args.out)
    for name in args.which:
        script = BENCHMARKS / f"bench_{name.replace('-', '_')}.py"
        if not script.exists():
            raise LfdSimError(f"benchmark script {script} not found: run perf from a checkout")
        spec = importlib.util.spec_from_file_location(script.stem, script)
        assert spec and spec.loader
        module = importlib.util.module_from_spec(spec)
        # Registered, so that a benchmark's worker processes can unpickle its functions.
        sys.modules[spec.name] = module
        spec.loader.exec_module(module)
        result = module.main(quick=args.quick)
        out.mkdir(parents=True, exist_ok=True)
        write_atomic(out / f"{name}.json", json.dumps(result, indent=2))
        print(f"== {name} ==")
        print(json.dumps(result, indent=2))
    return 0
