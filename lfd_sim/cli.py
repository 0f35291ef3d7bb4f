"""The ``lfd-sim`` command. Only this layer parses arguments and prints.

Commands so far: ``cases`` (list the shipped cases), ``demos`` (generate and save
demonstrations), ``perf`` (the speed benchmarks under ``benchmarks/``). The benchmark
sweep commands (``run``, ``bench``, ``check`` ...) come with the benchmark layer.
Exit codes: 0 done, 2 bad input (one line on stderr, no traceback).
"""

from __future__ import annotations

import argparse
import importlib.util
import json
import sys
import warnings
from pathlib import Path

from lfd_sim.errors import LfdSimError

BENCHMARKS = Path(__file__).resolve().parents[1] / "benchmarks"


def _cases(args: argparse.Namespace) -> int:
    from lfd_sim.sim import load_case, shipped_cases

    for cid in shipped_cases():
        print(f"{cid:24s} {load_case(cid).description}")
    return 0


def _demos(args: argparse.Namespace) -> int:
    from lfd_sim.sim import build_cell, generate_demonstrations, load_case

    cell = build_cell(load_case(args.case))
    recorded = generate_demonstrations(cell, args.seed, args.n)
    recorded.save(args.out)
    target = Path(args.out).with_suffix(".npz")
    print(
        f"{recorded.demos.n_demos} demonstrations of {cell.case.id} "
        f"({recorded.rejected} rejected for touching obstacles) -> {target}"
    )
    return 0


def _perf(args: argparse.Namespace) -> int:
    out = Path(args.out)
    for name in args.which:
        script = BENCHMARKS / f"bench_{name}.py"
        if not script.exists():
            raise LfdSimError(
                f"benchmark script {script} not found: run perf from a source checkout"
            )
        spec = importlib.util.spec_from_file_location(f"bench_{name}", script)
        assert spec and spec.loader
        module = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(module)
        result = module.main(out, quick=args.quick)
        print(f"== {name} ==")
        print(json.dumps(result, indent=2))
    return 0


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of ``lfd-sim``."""
    parser = argparse.ArgumentParser(prog="lfd-sim", description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", required=True)
    p = sub.add_parser(
        "cases", help="list the shipped case studies", epilog="example: lfd-sim cases"
    )
    p.set_defaults(func=_cases)
    p = sub.add_parser(
        "demos",
        help="generate and save trembling demonstrations",
        epilog="example: lfd-sim demos --case case2_obstacles --seed 0 --out demos",
    )
    p.add_argument("--case", required=True, help="shipped case id or path to a .toml case file")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--n", type=int, default=None, help="number of demos (default: the case's)")
    p.add_argument("--out", required=True, help="output path (writes .npz and .json)")
    p.set_defaults(func=_demos)
    p = sub.add_parser(
        "perf",
        help="run the speed benchmarks in benchmarks/",
        epilog="example: lfd-sim perf learning sim --out benchmarks/results",
    )
    p.add_argument("which", nargs="*", default=["learning", "sim"], choices=["learning", "sim"])
    p.add_argument("--out", default="benchmarks/results")
    p.add_argument("--quick", action="store_true", help="fewer repeats")
    p.set_defaults(func=_perf)
    return parser


def main(argv: list[str] | None = None) -> int:
    """Entry point; returns the exit code."""
    warnings.filterwarnings("ignore", module="glfw")
    args = build_parser().parse_args(argv)
    try:
        return int(args.func(args))
    except LfdSimError as exc:
        print(f"lfd-sim: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
