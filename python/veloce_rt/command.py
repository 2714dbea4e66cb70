"""What every ``veloce-rt`` command shares, below the front end: the exit codes, the parsers
that give them, the numeric argument types, and the turning of an error into one line and a
code.

veloce_rt.cli builds ``veloce-rt`` from these; a module that is also run alone
(``python -m veloce_rt.demo``, ``.timing``, ``.harness``) runs its command through
:func:`run_alone`, so that it never imports the front end above it.
"""

from __future__ import annotations

import argparse
import errno
import math
import sys
import zipfile
from collections.abc import Sequence
from typing import Any, Callable, NoReturn

from .atomic import OutputPathError

#: Exit codes of ``veloce-rt`` (docs/experiments.md, "Exit codes").
EXIT_OK = 0
EXIT_ERROR = 1  #: bad input: any value (of an option, a setting, a file), a result directory
EXIT_USAGE = 2  #: the command line's shape: an unknown command or option, a missing value or argument
EXIT_RUN_STOPPED = 3  #: a closed-loop run stopped early (the plant failed); the outputs are written
EXIT_OUTPUT = 4  #: an output path that cannot be written: a file where a directory goes, below a file, /proc, read-only, full
EXIT_FAULTED = 5  #: a controller faulted during a closed-loop run (zero torque from then on); the outputs are written
EXIT_INTERNAL = 70  #: a bug: an unexpected exception (run again with --debug and report it)
EXIT_INTERRUPTED = 130  #: Ctrl-C; partial output removed or marked INCOMPLETE


class Parser(argparse.ArgumentParser):
    """argparse with the exit codes of ``veloce-rt`` (docs/experiments.md, "Exit codes"): a
    command line of the wrong shape (an unknown command or option, an option without its value,
    a missing argument) is EXIT_USAGE, and one line on stderr, not the usage block."""

    def error(self, message: str) -> NoReturn:
        self.exit(self._code(), f"{self.prog}: error: {' '.join(message.split())}; see {self.prog} --help\n")

    def _code(self) -> int:
        return EXIT_USAGE


class CommandParser(Parser):
    """A command's parser: a value the parser refuses (not a number, out of its range, not one
    of the choices) is bad input, EXIT_ERROR, as the same value refused anywhere else is (a
    setting, a TOML file); only the shape of the command line is EXIT_USAGE."""

    def _code(self) -> int:
        # argparse calls error() while it handles the ArgumentError of a value: its type
        # function raised (the ArgumentError's context), or the value is not among the choices.
        err = sys.exc_info()[1]
        if isinstance(err, argparse.ArgumentError) and (
            isinstance(err.__context__, (argparse.ArgumentTypeError, ValueError, TypeError)) or err.message.startswith("invalid choice")
        ):
            return EXIT_ERROR
        return EXIT_USAGE


def number_type(kind: type, minimum: float, *, many: bool = False, finite: bool = False) -> Callable[[str], Any]:
    """An argparse type: text -> a ``kind`` (int or float) >= minimum (finite: > minimum and
    finite); many: a comma-separated list of them, at least one. The one checker of every
    numeric option: its message names what was expected and what was given."""
    one, several = ("an integer", "integers") if kind is int else ("a number", "numbers")
    if finite:
        bound = "a positive finite number" if minimum == 0 else f"a finite number > {minimum:g}"
    else:
        bound = f"{one} >= {minimum:g}"
    plural = f"{several} >= {minimum:g} separated by commas"

    def parse(text: str) -> Any:
        try:
            # Every item of a list must be there: '1,,5' is a typo, not the list 1,5.
            if many and any(not v.strip() for v in text.split(",")):
                raise ValueError(text)
            values = [kind(v) for v in text.split(",")] if many else [kind(text)]
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected {several + ' separated by commas (no empty item)' if many else one}, got {text!r}") from None
        ok = (lambda v: minimum < v < math.inf) if finite else (lambda v: v >= minimum)
        if not values or not all(ok(v) for v in values):
            raise argparse.ArgumentTypeError(f"expected {plural if many else bound}, got {text!r}")
        return values if many else values[0]

    parse.__name__ = f"{'list of ' if many else ''}{kind.__name__}"
    return parse


#: argparse types: a finite number > 0, an integer >= 1, an integer >= 0, '1,5,10' (each >= 1).
positive_float = number_type(float, 0.0, finite=True)
positive_int = number_type(int, 1)
non_negative_int = number_type(int, 0)
int_list = number_type(int, 1, many=True)


def _output_hint(e: OSError) -> str:
    hints = {
        errno.ENOSPC: "free some space or choose another --out",
        errno.EDQUOT: "free some space or choose another --out",
        errno.EROFS: "the file system is read-only: choose another --out",
        errno.EACCES: "no permission: choose another --out or fix the permissions",
        errno.EPERM: "no permission: choose another --out or fix the permissions",
        errno.ENOTDIR: "a path component is a file, not a directory: choose another --out",
        errno.EEXIST: "a file of that name exists: remove it or choose another --out",
        errno.EISDIR: "that path is a directory, not a file",
        errno.ENAMETOOLONG: "choose a shorter path",
    }
    return hints.get(e.errno or 0, "check the path and the disk")


def describe_error(e: BaseException) -> tuple[int, str]:
    """(exit code, one-line message) of an exception escaping a command."""
    if isinstance(e, OutputPathError):  # an output path checked before the work (atomic.ensure_out_dir)
        return EXIT_OUTPUT, str(e)
    if isinstance(e, OSError) and e.errno is None:  # raised with a message of ours, e.g. PermissionError("...")
        return EXIT_ERROR, str(e) or type(e).__name__
    if isinstance(e, FileNotFoundError):
        return EXIT_ERROR, f"{e.filename}: no such file or directory" if e.filename else str(e)
    if isinstance(e, (ValueError, TypeError, KeyError, zipfile.BadZipFile, EOFError)) and not isinstance(e, OSError):
        text = str(e) or type(e).__name__
        if isinstance(e, (zipfile.BadZipFile, EOFError)):
            text = f"a file is truncated or not what it should be ({type(e).__name__}: {text}); run the command again"
        return EXIT_ERROR, text
    if isinstance(e, OSError):
        where = f"{e.filename}: " if e.filename else ""
        reason = e.strerror or str(e)
        return EXIT_OUTPUT, f"{where}{reason}; {_output_hint(e)}"
    return EXIT_INTERNAL, f"internal error ({type(e).__name__}: {e}); run again with --debug for the traceback and report it"


def run_parsed(command: str, args: argparse.Namespace) -> int:
    """``args._run(args)``, the command's exit code; an error is one line on stderr and its
    code (describe_error), or its traceback with ``--debug``."""
    try:
        return int(args._run(args))
    except KeyboardInterrupt:
        if getattr(args, "debug", False):
            raise
        print(f"veloce-rt {command}: interrupted; partial output removed or marked INCOMPLETE", file=sys.stderr)
        return EXIT_INTERRUPTED
    except Exception as e:  # one line, not a traceback (unless --debug)
        if getattr(args, "debug", False):
            raise
        code, message = describe_error(e)
        print(f"veloce-rt {command}: error: {' '.join(message.split())}", file=sys.stderr)
        return code


def unrecognized(where: str, unknown: Sequence[str]) -> int:
    """Arguments no parser took: said by the command's name, as its other errors are."""
    print(f"{where}: error: unrecognized arguments: {' '.join(unknown)}; see {where} --help", file=sys.stderr)
    return EXIT_USAGE


DEBUG_HELP = "show the Python traceback of an error instead of one line"


def run_alone(
    name: str,
    help: str,
    add_arguments: Callable[[argparse.ArgumentParser], None],
    run: Callable[[argparse.Namespace], int],
    argv: Sequence[str] | None = None,
    description: str | None = None,
) -> int:
    """``veloce-rt NAME ARGS`` without the front end: the parser ``veloce-rt`` gives the
    command (same prog, arguments, ``--debug``, messages and exit codes), for a module's
    ``python -m``."""
    parser = CommandParser(prog=f"veloce-rt {name}", description=description or help)
    add_arguments(parser)
    parser.add_argument("--debug", action="store_true", default=argparse.SUPPRESS, help=DEBUG_HELP)
    parser.set_defaults(_run=run)
    args, unknown = parser.parse_known_args(argv)
    if unknown:
        return unrecognized(f"veloce-rt {name}", unknown)
    return run_parsed(name, args)
