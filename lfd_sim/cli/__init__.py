"""The ``lfd-sim`` command: the only layer that parses arguments and prints.

Exit codes: 0 done, 1 a regression found by ``check`` (and nothing else), 2 any other
failure: bad input of any kind, an unreachable scheduler, a locked results directory,
an internal error (one line on stderr, no traceback; ``LFD_SIM_DEBUG=1`` shows it),
130 interrupted (finished cells are on file; ``--resume`` continues).
"""

from __future__ import annotations

import os
import sys
import warnings
from typing import TextIO

from lfd_sim.cli.parser import build_parser
from lfd_sim.cli.video_commands import wants_rendering
from lfd_sim.errors import LfdSimError, SweepInterrupted

__all__ = ["build_parser", "main"]


def _one_line(exc: BaseException | str) -> str:
    return "; ".join(line.strip() for line in str(exc).splitlines() if line.strip())


def _show_warning(
    message: Warning | str,
    category: type[Warning],
    filename: str,
    lineno: int,
    file: TextIO | None = None,
    line: str | None = None,
) -> None:
    print(f"lfd-sim: warning: {_one_line(message)}", file=sys.stderr)


def main(argv: list[str] | None = None) -> int:
    """Entry point; returns the exit code (see the module docstring)."""
    warnings.filterwarnings("ignore", module="glfw")
    warnings.showwarning = _show_warning
    args = build_parser().parse_args(argv)
    args.command_line = " ".join(["lfd-sim", *(sys.argv[1:] if argv is None else argv)])
    try:
        if wants_rendering(args):
            # MuJoCo fixes its GL platform when first imported: choose it before any
            # command imports MuJoCo (one place, whatever each command imports first).
            from lfd_sim.render.gl import select_gl_platform

            select_gl_platform()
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
