"""Argument types and the options several commands share (argparse ``parents``)."""

from __future__ import annotations

import argparse
import os
from collections.abc import Callable

#: Seeds per case and method at most: 1000 seeds of the full suite are ~24,000 cells,
#: about four days on 2 cores. A larger sweep is almost always a typo.
MAX_SEEDS = 1000
MAX_WORKERS = 512
CASE_HELP = "shipped case id (see `lfd-sim cases`) or path to a .toml case file"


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


def cell_options() -> argparse.ArgumentParser:
    """One cell: ``--case``, ``--seed``, ``--method`` and ``--timing``."""
    p = argparse.ArgumentParser(add_help=False, parents=[timing_options()])
    p.add_argument("--case", required=True, help=CASE_HELP)
    p.add_argument("--seed", type=SEED, default=0, help="seed (>= 0)")
    p.add_argument("--method", default="ibe", help="NAME or NAME:OPTIMISER (default ibe)")
    return p


def case_list_option() -> argparse.ArgumentParser:
    """``--case`` repeated: the cases of a sweep or study (default: every shipped case)."""
    p = argparse.ArgumentParser(add_help=False)
    p.add_argument("--case", action="append", help=CASE_HELP + " (repeatable; default: all)")
    return p
