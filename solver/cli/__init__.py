"""`python -m solver COMMAND ...`: one module per sub-command in this package.

Each command module defines ``NAME``, ``HELP`` and ``add_arguments(parser)`` and ``run(args) -> int``; the list
below is the order `--help` shows them in. An :class:`~solver.validation.InputError` (bad input) becomes a one-line
message on stderr and exit code 2, never a traceback.
"""
from __future__ import annotations

import argparse
import importlib
import sys

from ..validation import InputError

COMMANDS = ["presets", "simulate", "sweep", "stiffness", "errors", "montecarlo", "dynamic_factor", "analyze",
            "map", "reproduce"]


class _Parser(argparse.ArgumentParser):
    def error(self, message):  # argparse's own errors: usage + message, exit 2 (its default), kept explicit
        self.print_usage(sys.stderr)
        self.exit(2, f"{self.prog}: error: {message}\n")


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="python -m solver",
                     description="spurdyn: nonlinear dynamics of a spur gear pair with backlash, time-varying mesh "
                                 "stiffness and manufacturing errors (Bonori & Pellicano 2007).")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    for name in COMMANDS:
        try:
            mod = importlib.import_module(f".{name}", __name__)
        except ModuleNotFoundError as err:
            if err.name == f"{__name__}.{name}":
                continue  # a command not built yet
            raise
        p = sub.add_parser(mod.NAME, help=mod.HELP, description=getattr(mod, "DESCRIPTION", mod.HELP))
        mod.add_arguments(p)
        p.set_defaults(_run=mod.run)
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if not getattr(args, "_run", None):
        parser.print_help()
        return 2
    try:
        return int(args._run(args) or 0)
    except InputError as err:
        print(f"error: {err}", file=sys.stderr)
        return 2
    except MemoryError:  # a request valid in range but too large for this machine: say so, no traceback
        print(f"error: {args.command}: not enough memory for this request (fewer points or a higher speed "
              f"needs less)", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return 130
