"""The ``veloce-rt`` command line.

Each subcommand is a pair of functions registered in ``SUBCOMMANDS``: ``_args_<name>``
adds its arguments to its parser and ``cmd_<name>`` runs it and returns an exit code.
To add one, write the pair and append a ``Subcommand`` row.
"""

from __future__ import annotations

import argparse
import sys
from typing import Callable, NamedTuple, Optional, Sequence


def positive_float(text: str) -> float:
    """argparse type: a finite number > 0."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
    if not (value > 0.0 and value < float("inf")):
        raise argparse.ArgumentTypeError(f"expected a positive finite number, got {text!r}")
    return value


# --- demo -----------------------------------------------------------------------------


def _args_demo(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--duration", type=positive_float, default=0.1, help="simulated time of the plant run [s] (default 0.1)"
    )
    parser.add_argument(
        "--print-every", type=positive_float, default=0.02, help="interval between printed lines [s] (default 0.02)"
    )


def cmd_demo(args: argparse.Namespace) -> int:
    from .demo import run

    return run(duration=args.duration, print_every=args.print_every)


# --- registry -------------------------------------------------------------------------


class Subcommand(NamedTuple):
    name: str
    help: str
    add_arguments: Callable[[argparse.ArgumentParser], None]
    run: Callable[[argparse.Namespace], int]


SUBCOMMANDS = [
    Subcommand("demo", "print the model at home and run a brief plant simulation", _args_demo, cmd_demo),
]


def build_parser() -> argparse.ArgumentParser:
    from . import __version__

    parser = argparse.ArgumentParser(
        prog="veloce-rt", description="Real-time fast NMPC for the 4-DOF VELOCE parallel robot."
    )
    parser.add_argument("--version", action="version", version=f"%(prog)s {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for command in SUBCOMMANDS:
        p = sub.add_parser(command.name, help=command.help, description=command.help)
        command.add_arguments(p)
        p.set_defaults(_run=command.run)
    return parser


def main(argv: Optional[Sequence[str]] = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if args.command is None:
        parser.print_usage(sys.stderr)
        print("veloce-rt: error: a command is required", file=sys.stderr)
        return 2
    try:
        return int(args._run(args))
    except ValueError as e:  # bad input found by the library: a message, not a traceback
        print(f"veloce-rt {args.command}: error: {e}", file=sys.stderr)
        return 1


if __name__ == "__main__":
    sys.exit(main())
