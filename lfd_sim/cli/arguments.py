"""Argument types, the options several commands share (argparse ``parents``), and what
several commands make of them (method lists, the cache)."""

from __future__ import annotations

import argparse
import os
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING

from lfd_sim.errors import InvalidInputError

if TYPE_CHECKING:
    from lfd_sim.bench.cache import Cache
    from lfd_sim.bench.methods import Method
    from lfd_sim.task.spec import CaseSpec

#: Seeds per case and method at most: 1000 seeds of the full suite are ~24,000 cells,
#: about four days on 2 cores. A larger sweep is almost always a typo.
MAX_SEEDS = 1000
MAX_WORKERS = 512
CASE_HELP = (
    "shipped case id or generated layout id (see `lfd-sim cases`) or path to a .toml case "
    "file, optionally with "
    "difficulty axes: CASE@axis=value[,axis=value] (axes: tremor, demos, offset, gap, takt)"
)


def int_at_least(minimum: int, maximum: int | None = None) -> Callable[[str], int]:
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


SEED = int_at_least(0, 2**32 - 1)
COUNT = int_at_least(1, MAX_SEEDS)
WORKERS = int_at_least(1, MAX_WORKERS)


def cache_options(default: str) -> argparse.ArgumentParser:
    """``--cache DIR`` and ``--no-cache``; ``default`` names where the cache goes."""
    p = argparse.ArgumentParser(add_help=False)
    p.add_argument("--cache", default=None, help=f"cache of demos and fits (default: {default})")
    p.add_argument("--no-cache", action="store_true", help="compute everything afresh")
    return p


def workers_options(scheduler: bool) -> argparse.ArgumentParser:
    """``--workers N`` (default: the cores), and ``--scheduler`` where Dask may run it."""
    p = argparse.ArgumentParser(add_help=False)
    p.add_argument(
        "--workers",
        type=WORKERS,
        default=os.cpu_count() or 1,
        help="worker processes (default: the number of cores)",
    )
    if scheduler:
        p.add_argument(
            "--scheduler",
            default=None,
            help="Dask scheduler address, or 'local' to start a LocalCluster of --workers",
        )
    return p


def timing_options() -> argparse.ArgumentParser:
    """``--timing topp|min-jerk``: how the carry is timed."""
    p = argparse.ArgumentParser(add_help=False)
    p.add_argument(
        "--timing",
        choices=["topp", "min-jerk"],
        default="topp",
        help="carry timing: topp (time-optimal under the UR5e joint limits, default) or "
        "min-jerk (arc-length minimum-jerk profile, for comparison)",
    )
    return p


def cell_options(with_method: bool = True) -> argparse.ArgumentParser:
    """One cell: ``--case``, ``--seed``, ``--timing`` and (unless a command takes several
    methods) ``--method``."""
    p = argparse.ArgumentParser(add_help=False, parents=[timing_options()])
    p.add_argument("--case", required=True, help=CASE_HELP)
    p.add_argument("--seed", type=SEED, default=0, help="seed (>= 0)")
    if with_method:
        p.add_argument("--method", default="ibe", help="NAME or NAME:OPTIMISER (default ibe)")
    p.add_argument("--demos", default=None, help=DEMOS_HELP)
    return p


DEMOS_HELP = (
    "your own demonstrations instead of the simulated ones: .csv (demo, t, x, y, z in m, "
    "s), .npz or .hdf5; checked against the case (reach, start at its pick, end above "
    "its box); the case becomes CASE+demos"
)


def with_demos(case: CaseSpec, demos: str | None) -> CaseSpec:
    """The case, or its derived case with the user's demonstrations (``--demos``)."""
    if demos is None:
        return case
    from lfd_sim.bench.user_demos import with_user_demos

    return with_user_demos(case, demos)


def seed_list(text: str) -> tuple[int, ...]:
    """An argparse type: comma-separated seeds, each in [0, 2**32 - 1], no repeats."""
    try:
        seeds = tuple(SEED(part.strip()) for part in text.split(","))
    except argparse.ArgumentTypeError as exc:
        raise argparse.ArgumentTypeError(f"expected comma-separated seeds: {exc}") from None
    if len(set(seeds)) != len(seeds):
        raise argparse.ArgumentTypeError(f"a seed repeats in {text!r}")
    return seeds


seed_list.__name__ = "seeds"


def case_list_option() -> argparse.ArgumentParser:
    """``--case`` repeated: the cases of a sweep or study (default: every shipped case)."""
    p = argparse.ArgumentParser(add_help=False)
    p.add_argument("--case", action="append", help=CASE_HELP + " (repeatable; default: all)")
    return p


def frame_size(text: str) -> tuple[int, int]:
    """An argparse type: ``WIDTHxHEIGHT`` in pixels, each even and in [16, 4096]."""
    width, sep, height = text.lower().partition("x")
    try:
        size = (int(width), int(height)) if sep else None
    except ValueError:
        size = None
    if size is None or not all(16 <= v <= 4096 and v % 2 == 0 for v in size):
        raise argparse.ArgumentTypeError(
            f"expected WIDTHxHEIGHT in pixels, each even and in [16, 4096] (e.g. 640x480), "
            f"got {text!r}"
        )
    return size


frame_size.__name__ = "size"


def video_options() -> argparse.ArgumentParser:
    """How videos are rendered: size, shadows, multisampling, the camera."""
    p = argparse.ArgumentParser(add_help=False)
    p.add_argument(
        "--video-size",
        type=frame_size,
        default=(640, 480),
        help="frame (or tile) size WIDTHxHEIGHT (default 640x480)",
    )
    p.add_argument(
        "--video-shadows",
        type=int_at_least(0, 8192),
        default=0,
        help="shadow map size in pixels (e.g. 1024: ~2.5x the cost a frame); default 0, none",
    )
    p.add_argument(
        "--video-samples",
        type=int,
        choices=[0, 2, 4, 8],
        default=0,
        help="multisampling (anti-aliasing; default 0, the cheapest)",
    )
    p.add_argument(
        "--follow-tcp",
        action="store_true",
        help="aim the camera at the tcp in every frame (default: the case's fixed camera)",
    )
    return p


def methods_of(text: str) -> list[Method]:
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


def cache_of(args: argparse.Namespace, default_dir: str | None) -> Cache | None:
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


def new_file(text: str, suffixes: tuple[str, ...], flag: str = "--out") -> Path:
    """A file to write: one of ``suffixes``, not a directory, in an existing directory
    (checked before any work, so that a typo costs nothing)."""
    path = Path(text)
    kinds = " or ".join(suffixes)
    if path.suffix.lower() not in suffixes:
        raise InvalidInputError(f"{flag} must name a {kinds} file, got {text}")
    if path.is_dir():
        raise InvalidInputError(f"{flag} {text} is a directory; name a {kinds} file")
    if not path.parent.is_dir():
        raise InvalidInputError(f"cannot write {path}: directory {path.parent} does not exist")
    return path
