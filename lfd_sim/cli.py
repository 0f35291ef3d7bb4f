"""The ``lfd-sim`` command: the only layer that parses arguments and prints.

Exit codes: 0 done, 1 a regression found by ``check`` (and nothing else), 2 any other
failure: bad input of any kind, an unreachable scheduler, a locked results directory,
an internal error (one line on stderr, no traceback; ``LFD_SIM_DEBUG=1`` shows it),
130 interrupted (finished cells are on file; ``--resume`` continues).
"""

from __future__ import annotations

import argparse
import importlib.util
import json
import os
import sys
import warnings
from pathlib import Path

from lfd_sim.errors import InvalidInputError, LfdSimError, SweepInterrupted

BENCHMARKS = Path(__file__).resolve().parents[1] / "benchmarks"
#: Seeds per case and method at most: 1000 seeds of the full suite are ~24,000 cells,
#: about four days on 2 cores. A larger sweep is almost always a typo.
MAX_SEEDS = 1000
MAX_WORKERS = 512


def _case_list(values: list[str]):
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


def _methods(text: str):
    """Method labels from a comma-separated list: non-empty, each known, no repeats."""
    from lfd_sim.bench import parse_method

    labels = [m.strip() for m in text.split(",")]
    if not any(labels) or not all(labels):
        raise InvalidInputError(
            f"--methods must be a comma-separated list of method labels, got {text!r} "
            "(an empty entry); see `lfd-sim bench --help` for the methods"
        )
    methods = [parse_method(m) for m in labels]
    names = [m.label for m in methods]
    repeated = sorted({n for n in names if names.count(n) > 1})
    if repeated:
        raise InvalidInputError(f"--methods names {', '.join(repeated)} more than once")
    return methods


def _int_at_least(minimum: int, maximum: int | None = None):
    """An argparse type: an integer in [minimum, maximum]."""

    def parse(text: str) -> int:
        bounds = f">= {minimum}" + (f" and <= {maximum}" if maximum is not None else "")
        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(
                f"expected an integer {bounds}, got {text!r}"
            ) from None
        if value < minimum or (maximum is not None and value > maximum):
            raise argparse.ArgumentTypeError(f"expected an integer {bounds}, got {value}")
        return value

    parse.__name__ = "integer"
    return parse


SEED = _int_at_least(0, 2**32 - 1)
COUNT = _int_at_least(1, MAX_SEEDS)
WORKERS = _int_at_least(1, MAX_WORKERS)


def _new_file(path: str, suffix: str) -> Path:
    """An output file path: the given suffix, not a directory, in an existing directory."""
    out = Path(path)
    if out.suffix != suffix:
        raise InvalidInputError(f"--out must name a {suffix} file, got {path}")
    if out.is_dir():
        raise InvalidInputError(f"--out {path} is a directory; name a {suffix} file")
    if not out.parent.is_dir():
        raise InvalidInputError(f"cannot write {out}: directory {out.parent} does not exist")
    return out


def _cache(args: argparse.Namespace, default_dir: str | None):
    """The cache the arguments ask for: --no-cache, --cache DIR, or DEFAULT/.cache."""
    from lfd_sim.bench.cache import Cache

    if getattr(args, "no_cache", False):
        return None
    root = getattr(args, "cache", None) or (
        str(Path(default_dir) / ".cache") if default_dir else None
    )
    if root is None:
        return None
    if Path(root).exists() and not Path(root).is_dir():
        raise InvalidInputError(f"--cache {root} is a file, not a directory")
    return Cache.at(root)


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


def _cmd_cases(args: argparse.Namespace) -> int:
    from lfd_sim.sim import load_case, shipped_cases

    for cid in shipped_cases():
        print(f"{cid:24s} {load_case(cid).description}")
    return 0


def _cmd_validate(args: argparse.Namespace) -> int:
    for case in _case_list(args.cases):
        print(f"ok  {case.id:24s} {case.source}  sha256 {case.content_hash[:16]}")
    return 0


def _cmd_scene(args: argparse.Namespace) -> int:
    from lfd_sim.bench.results import write_atomic
    from lfd_sim.sim import build_cell, load_case

    case = load_case(args.case)
    out = _new_file(args.out or f"scenes/{case.id}.xml", ".xml")
    cell = build_cell(case)
    write_atomic(out, cell.xml)
    print(f"{case.id}: {cell.model.nbody} bodies, {cell.model.ngeom} geoms -> {out}")
    return 0


def _cmd_demos(args: argparse.Namespace) -> int:
    from lfd_sim.sim import build_cell, generate_demonstrations, load_case

    cell = build_cell(load_case(args.case))
    recorded = generate_demonstrations(cell, args.seed, args.n)
    if args.format == "hdf5":
        from lfd_sim.sim.hdf5 import save_hdf5

        target = save_hdf5(recorded, args.out, model_xml=cell.xml, case_hash=cell.case.content_hash)
    else:
        recorded.save(args.out)
        target = Path(args.out).with_suffix(".npz")
    print(
        f"{recorded.demos.n_demos} demonstrations of {cell.case.id} "
        f"({recorded.rejected} rejected for touching obstacles) -> {target}"
    )
    return 0


def _cmd_run(args: argparse.Namespace) -> int:
    from lfd_sim.bench import parse_method, run_cell
    from lfd_sim.sim import load_case

    case, method = load_case(args.case), parse_method(args.method)
    if args.rrd:
        from lfd_sim.viz import RecordingCell

        rrd_dir = _output_dir(args.rrd, "--rrd")
        result = RecordingCell(rrd_dir, args.timing)(case, args.seed, method)
    else:
        result = run_cell(case, args.seed, method, cache=_cache(args, None), timing=args.timing)
    if args.json:
        print(json.dumps(result.to_dict(), indent=2, sort_keys=True))
        return 0
    ln = result.learning
    print(f"{result.case}  seed {result.seed}  method {result.method}")
    print(f"  outcome: {result.outcome}" + (f" ({result.detail})" if result.detail else ""))
    if "n_weights_per_dim" in ln:
        print(f"  DMP with {ln['n_weights_per_dim']} weights per axis, no search")
    elif "n_components" in ln:
        print(
            f"  chose K={ln['n_components']}, mu_noise={ln['mu_noise_mm']} mm, "
            f"sigma_noise={ln['sigma_noise_mm']} mm after {ln['n_evaluations']} of "
            f"{ln['space_size']} indices"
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
    print(f"  wall time {result.timings['total_s']:.1f} s")
    return 0


def _cmd_bench(args: argparse.Namespace) -> int:
    from lfd_sim.bench import METHODS, SUITES, SweepSpec, run_sweep
    from lfd_sim.bench.sweep import progress_bar
    from lfd_sim.sim import load_case, shipped_cases

    cases = _case_list(args.case) if args.case else [load_case(c) for c in shipped_cases()]
    n_seeds = args.seeds if args.seeds is not None else SUITES[args.suite]
    methods = _methods(args.methods) if args.methods is not None else list(METHODS.values())
    spec = SweepSpec(tuple(cases), tuple(range(n_seeds)), tuple(methods), timing=args.timing)
    cell_fn = None  # each (case, seed) runs as a group, sharing its work
    if args.rrd:
        from lfd_sim.viz import RecordingCell

        cell_fn = RecordingCell(_output_dir(args.rrd, "--rrd"), args.timing)
    report = run_sweep(
        spec,
        Path(args.out),
        workers=args.workers,
        scheduler=args.scheduler,
        resume=args.resume,
        progress=progress_bar,
        cell_fn=cell_fn,
        cache=_cache(args, args.out),
    )
    if args.figure_data:
        from lfd_sim.bench.figure_data import write_figure_data

        # What `lfd-sim report` draws for each case, computed once here (report only reads).
        write_figure_data(cases, Path(args.out), n_jobs=args.workers, cache=_cache(args, args.out))
    for problem in report.problems:
        print(f"lfd-sim: {problem}", file=sys.stderr)
    print(f"{report.ran} cells run, {report.skipped} already done -> {args.out}/summary.md")
    for case, rows in report.summary["cases"].items():
        for method, s in rows.items():
            print(
                f"  {case:24s} {method:18s} {s['successes']:3d}/{s['episodes']:<3d} "
                f"rate {s['rate']:.2f} [{s['ci95'][0]:.2f}, {s['ci95'][1]:.2f}]"
            )
    return 0


def _cmd_record(args: argparse.Namespace) -> int:
    from lfd_sim.bench import parse_method
    from lfd_sim.bench.runner import trace_cell
    from lfd_sim.sim import load_case
    from lfd_sim.viz import record_cell

    out = _new_file(args.out, ".rrd")  # checked before the cell runs, not after
    case, method = load_case(args.case), parse_method(args.method)
    result, trace = trace_cell(
        case, args.seed, method, cache=_cache(args, None), timing=args.timing
    )
    record_cell(trace, result, out, spawn=args.spawn)
    size_mb = out.stat().st_size / 1e6
    print(
        f"{result.case} seed {result.seed} {result.method}: {result.outcome} -> {out} "
        f"({size_mb:.1f} MB)"
    )
    return 0


def _cmd_report(args: argparse.Namespace) -> int:
    from lfd_sim.viz.figures import write_report

    figures = write_report(Path(args.results), Path(args.out))
    print(f"{len(figures)} figures and report.md -> {args.out}")
    return 0


def _cmd_optimisers(args: argparse.Namespace) -> int:
    from lfd_sim.bench import run_study
    from lfd_sim.bench.study import study_markdown
    from lfd_sim.sim import load_case, shipped_cases

    cases = _case_list(args.case) if args.case else [load_case(c) for c in shipped_cases()]
    study = run_study(
        cases, args.runs, Path(args.out), n_jobs=args.workers, cache=_cache(args, args.out)
    )
    print(study_markdown(study), end="")
    return 0


def _cmd_learn(args: argparse.Namespace) -> int:
    import numpy as np

    from lfd_sim.bench.results import write_atomic
    from lfd_sim.learning import SearchSpace, learn_path
    from lfd_sim.learning.demo_files import read_demo_file

    out = _new_file(args.out, ".npz")
    recordings, times = read_demo_file(args.demos)
    space = None
    if args.mu_noise is not None or args.sigma_noise is not None or args.k_max is not None:
        from lfd_sim.learning import as_demo_array, default_space

        default = default_space(as_demo_array(recordings, times, args.n_points))
        space = SearchSpace(
            args.mu_noise if args.mu_noise is not None else default.mu_noise,
            args.sigma_noise if args.sigma_noise is not None else default.sigma_noise,
            range(args.k_min, (args.k_max or max(default.n_components)) + 1),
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


def _cmd_methods(args: argparse.Namespace) -> int:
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


def _cmd_reproduce(args: argparse.Namespace) -> int:
    from lfd_sim.bench.pipeline import ReproductionPlan, reproduce
    from lfd_sim.bench.reproduction import write_paper_report
    from lfd_sim.bench.sweep import progress_bar
    from lfd_sim.sim import load_case, shipped_cases
    from lfd_sim.viz.figures import write_report

    out, figures, report = Path(args.out), Path(args.figures), Path(args.report)
    cache = _cache(args, args.out)  # one cache: the studies and figures reuse the sweep's
    plan = ReproductionPlan(
        out=out,
        cases=tuple(load_case(c) for c in shipped_cases()),
        seeds=args.seeds,
        runs=args.runs,
        sf_seeds=args.sf_seeds,
        unit_seeds=args.unit_seeds,
        timing_seeds=args.timing_seeds,
        workers=args.workers,
        scheduler=args.scheduler,
        cache=cache,
        command=args.command_line,
    )
    figures_stage = (
        "figures",
        lambda: write_report(out, figures, n_jobs=args.workers, cache=cache),
    )
    reproduce(
        plan,
        extra=[figures_stage],
        progress=progress_bar,
        announce=lambda name: print(f"== {name}", flush=True),
    )
    write_paper_report(out, figures, report, source=args.out)
    print(f"results in {out}, figures in {figures}, report -> {report}")
    return 0


def _cmd_paper_report(args: argparse.Namespace) -> int:
    from lfd_sim.bench.reproduction import write_paper_report

    write_paper_report(Path(args.results), Path(args.figures), Path(args.out), args.results)
    print(f"report -> {args.out}")
    return 0


def _cmd_check(args: argparse.Namespace) -> int:
    from lfd_sim.bench import check

    report = check(Path(args.results), Path(args.baseline))
    for note in report.notes:
        print(f"note: {note}")
    if report.passed:
        print(f"no regression against {args.baseline}")
        return 0
    for line in report.regressions:
        print(f"REGRESSION {line}")
    return 1


def _cmd_baseline(args: argparse.Namespace) -> int:
    from lfd_sim.bench import write_baseline

    baseline = write_baseline(Path(args.results), Path(args.out), args.suite)
    print(f"baseline of {len(baseline['outcomes'])} cells -> {args.out}")
    return 0


def _cmd_view(args: argparse.Namespace) -> int:
    from lfd_sim.sim import build_cell, load_case

    if not (os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")):
        raise InvalidInputError("no display: MuJoCo's viewer needs one (set DISPLAY)")
    import mujoco.viewer

    mujoco.viewer.launch(build_cell(load_case(args.case)).model)
    return 0


def _cmd_perf(args: argparse.Namespace) -> int:
    from lfd_sim.bench.results import write_atomic

    out = Path(args.out)
    for name in args.which:
        script = BENCHMARKS / f"bench_{name}.py"
        if not script.exists():
            raise LfdSimError(f"benchmark script {script} not found: run perf from a checkout")
        spec = importlib.util.spec_from_file_location(f"bench_{name}", script)
        assert spec and spec.loader
        module = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(module)
        result = module.main(quick=args.quick)
        out.mkdir(parents=True, exist_ok=True)
        write_atomic(out / f"{name}.json", json.dumps(result, indent=2))
        print(f"== {name} ==")
        print(json.dumps(result, indent=2))
    return 0


class _Parser(argparse.ArgumentParser):
    """argparse with one-line errors: what was wrong and where the help is, exit 2."""

    def error(self, message: str) -> None:  # type: ignore[override]
        self.exit(2, f"{self.prog}: {message} (see `{self.prog} --help`)\n")


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of ``lfd-sim``."""
    from lfd_sim import __version__
    from lfd_sim.bench import SUITES

    parser = _Parser(
        prog="lfd-sim", description="MuJoCo benchmark for GMM/GMR learning from demonstration."
    )
    parser.add_argument("--version", action="version", version=f"lfd-sim {__version__}")
    sub = parser.add_subparsers(
        dest="command", required=True, metavar="COMMAND", parser_class=_Parser
    )

    def cache_arguments(p: argparse.ArgumentParser, default: str) -> None:
        p.add_argument(
            "--cache", default=None, help=f"cache of demos and fits (default: {default})"
        )
        p.add_argument("--no-cache", action="store_true", help="compute everything afresh")

    def command(name: str, help_: str, example: str, func) -> argparse.ArgumentParser:
        p = sub.add_parser(name, help=help_, description=help_, epilog=f"example: {example}")
        p.set_defaults(func=func)
        return p

    case_help = "shipped case id (see `lfd-sim cases`) or path to a .toml case file"
    command("cases", "list the shipped case studies", "lfd-sim cases", _cmd_cases)
    command("methods", "list the methods and the criteria", "lfd-sim methods", _cmd_methods)
    p = command(
        "learn",
        "learn a path from your own demonstrations (.npz or .csv) with the paper's method",
        "lfd-sim learn --demos demos.csv --criterion ibe-z --out path.npz",
        _cmd_learn,
    )
    p.add_argument(
        "--demos",
        required=True,
        help=".npz (array positions (n, T, D), optional times (n, T)) or .csv "
        "(columns demo, t, x, y[, z]); any length unit",
    )
    p.add_argument("--criterion", default="ibe-z", help="criterion name or module:attr")
    p.add_argument("--optimiser", default="sa-rl", help="sa-rl (default), sa, exhaustive, ...")
    p.add_argument("--seed", type=SEED, default=0, help="seed (>= 0)")
    p.add_argument(
        "--n-points",
        type=_int_at_least(2, 100_000),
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
    p.add_argument("--k-min", type=_int_at_least(2, 1000), default=2, help="least K")
    p.add_argument("--k-max", type=_int_at_least(2, 1000), default=None, help="largest K")
    p.add_argument("--out", required=True, help="the .npz path (and its .json summary)")
    p = command(
        "validate",
        "check case files without simulating anything (exit 2 on the first bad one)",
        "lfd-sim validate my_case.toml case2_obstacles",
        _cmd_validate,
    )
    p.add_argument("cases", nargs="+", metavar="CASE", help=case_help)
    p = command(
        "scene",
        "write a case's whole cell as one self-contained MJCF file (opens in MuJoCo's viewer)",
        "lfd-sim scene --case case2_obstacles --out scenes/case2_obstacles.xml",
        _cmd_scene,
    )
    p.add_argument("--case", required=True, help=case_help)
    p.add_argument("--out", default=None, help="the .xml file (default: scenes/CASE.xml)")
    p = command(
        "demos",
        "generate and save trembling demonstrations",
        "lfd-sim demos --case case2_obstacles --seed 0 --out demos",
        _cmd_demos,
    )
    p.add_argument("--case", required=True, help=case_help)
    p.add_argument("--seed", type=SEED, default=0, help="seed (>= 0)")
    p.add_argument(
        "--n",
        type=_int_at_least(2, 100),
        default=None,
        help="number of demos (default: the case's)",
    )
    p.add_argument(
        "--out", required=True, help="output path (npz: writes .npz and .json; hdf5: .hdf5)"
    )
    p.add_argument(
        "--format",
        choices=["npz", "hdf5"],
        default="npz",
        help="npz (default) or a robomimic-style HDF5 file (needs h5py)",
    )

    def timing_argument(p: argparse.ArgumentParser) -> None:
        p.add_argument(
            "--timing",
            choices=["topp", "min-jerk"],
            default="topp",
            help="carry timing: topp (time-optimal under the UR5e joint limits, default) or "
            "min-jerk (arc-length minimum-jerk profile, for comparison)",
        )

    def cell_arguments(p: argparse.ArgumentParser) -> None:
        p.add_argument("--case", required=True, help=case_help)
        p.add_argument("--seed", type=SEED, default=0, help="seed (>= 0)")
        p.add_argument("--method", default="ibe", help="NAME or NAME:OPTIMISER (default ibe)")
        timing_argument(p)

    p = command(
        "run",
        "run one episode: demos, learning, cut-in, tracked pick-and-place",
        "lfd-sim run --case case1_conveyor --seed 0 --method ibe",
        _cmd_run,
    )
    cell_arguments(p)
    p.add_argument("--json", action="store_true", help="print the whole EpisodeResult")
    cache_arguments(p, "none")
    p.add_argument("--rrd", default=None, help="also write a rerun recording into this directory")
    p = command(
        "record",
        "run one episode and write its rerun recording (.rrd)",
        "lfd-sim record --case case2_obstacles --seed 0 --method ibe --out c2.rrd",
        _cmd_record,
    )
    cell_arguments(p)
    p.add_argument("--out", required=True, help="the .rrd file to write")
    p.add_argument("--spawn", action="store_true", help="also open the rerun viewer")
    cache_arguments(p, "none")
    p = command(
        "bench",
        "sweep cases x seeds x methods; write episodes.jsonl and summaries",
        "lfd-sim bench --suite quick --out results/quick",
        _cmd_bench,
    )
    p.add_argument(
        "--suite",
        choices=list(SUITES),
        default="quick",
        help=", ".join(f"{name}: {n} seeds" for name, n in SUITES.items()) + " per case and method",
    )
    p.add_argument("--case", action="append", help=case_help + " (repeatable; default: all)")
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
        help="comma-separated labels (default: every method of `lfd-sim methods`)",
    )
    timing_argument(p)
    p.add_argument("--out", required=True, help="results directory")
    p.add_argument(
        "--workers",
        type=WORKERS,
        default=os.cpu_count() or 1,
        help="worker processes (default: the number of cores)",
    )
    p.add_argument(
        "--scheduler",
        default=None,
        help="Dask scheduler address, or 'local' to start a LocalCluster of --workers",
    )
    p.add_argument("--resume", action="store_true", help="skip cells already in --out")
    p.add_argument("--rrd", default=None, help="write one recording per cell into this directory")
    cache_arguments(p, "OUT/.cache")
    p = command(
        "optimisers",
        "optimiser study (paper Table 3): global-minimum success rates",
        "lfd-sim optimisers --runs 100 --out results/optimisers",
        _cmd_optimisers,
    )
    p.add_argument("--case", action="append", help=case_help + " (repeatable; default: all)")
    p.add_argument("--runs", type=COUNT, default=100, help="optimiser seeds per optimiser")
    p.add_argument("--out", required=True)
    p.add_argument("--workers", type=WORKERS, default=os.cpu_count() or 1)
    cache_arguments(p, "OUT/.cache")
    p = command(
        "reproduce",
        "the paper reproduction: full suite, optimiser and sf studies, figures, REPORT.md",
        "lfd-sim reproduce --out benchmarks/reproduction --figures benchmarks/report "
        "--report benchmarks/REPORT.md",
        _cmd_reproduce,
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
        "--timing-seeds",
        type=COUNT,
        default=10,
        help="seeds of the comparison sweep with the min-jerk carry timing",
    )
    p.add_argument("--workers", type=WORKERS, default=os.cpu_count() or 1)
    p.add_argument("--scheduler", default=None, help="Dask scheduler address, or 'local'")
    cache_arguments(p, "OUT/.cache")
    p = command(
        "paper-report",
        "write the reproduction report from a results directory (no simulation)",
        "lfd-sim paper-report --results benchmarks/reproduction --figures benchmarks/report "
        "--out benchmarks/REPORT.md",
        _cmd_paper_report,
    )
    p.add_argument("--results", required=True)
    p.add_argument("--figures", required=True)
    p.add_argument("--out", required=True)
    p = command(
        "check",
        "compare results with a baseline; exit 1 on a regression",
        "lfd-sim check --results results/quick --baseline benchmarks/baseline.json",
        _cmd_check,
    )
    p.add_argument("--results", required=True)
    p.add_argument("--baseline", required=True)
    p = command(
        "baseline",
        "write a baseline file from a results directory",
        "lfd-sim baseline --results results/quick --out benchmarks/baseline.json",
        _cmd_baseline,
    )
    p.add_argument("--results", required=True)
    p.add_argument("--out", required=True)
    p.add_argument("--suite", choices=list(SUITES), default="quick")
    p = command(
        "report",
        "figures like the paper's and report.md from a results directory",
        "lfd-sim report --results results/quick --out results/quick/report",
        _cmd_report,
    )
    p.add_argument("--results", required=True, help="a results directory (read only)")
    p.add_argument("--out", required=True)
    p = command(
        "view",
        "open MuJoCo's interactive viewer on a case (needs a display)",
        "lfd-sim view --case case2_obstacles",
        _cmd_view,
    )
    p.add_argument("--case", required=True, help=case_help)
    p = command(
        "perf",
        "run the speed benchmarks in benchmarks/",
        "lfd-sim perf learning sim work --out benchmarks/results",
        _cmd_perf,
    )
    p.add_argument(
        "which",
        nargs="*",
        default=["learning", "sim", "work"],
        choices=["learning", "sim", "work"],
        help="which benchmarks (default: all)",
    )
    p.add_argument("--out", default="benchmarks/results")
    p.add_argument("--quick", action="store_true", help="fewer repeats")
    return parser


def _one_line(exc: BaseException) -> str:
    return "; ".join(line.strip() for line in str(exc).splitlines() if line.strip())


def _show_warning(message, category, filename, lineno, file=None, line=None) -> None:
    print(f"lfd-sim: warning: {_one_line(message)}", file=sys.stderr)


def main(argv: list[str] | None = None) -> int:
    """Entry point; returns the exit code (see the module docstring)."""
    warnings.filterwarnings("ignore", module="glfw")
    warnings.showwarning = _show_warning
    args = build_parser().parse_args(argv)
    args.command_line = " ".join(["lfd-sim", *(sys.argv[1:] if argv is None else argv)])
    try:
        return int(args.func(args))
    except SweepInterrupted as exc:
        print(f"lfd-sim: {_one_line(exc)}", file=sys.stderr)
        return 130
    except LfdSimError as exc:
        print(f"lfd-sim: {_one_line(exc)}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(
            "lfd-sim: interrupted; finished cells are on file, rerun with --resume", file=sys.stderr
        )
        return 130
    except Exception as exc:
        if os.environ.get("LFD_SIM_DEBUG"):
            raise
        print(
            f"lfd-sim: internal error ({type(exc).__name__}: {_one_line(exc)[:300]}); "
            "please report it (LFD_SIM_DEBUG=1 shows the traceback)",
            file=sys.stderr,
        )
        return 2


if __name__ == "__main__":
    sys.exit(main())
