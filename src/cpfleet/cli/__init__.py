"""The ``cpfleet`` command line.

Each sub-command lives in its own module of this package and exposes
``register(subparsers)``, which adds its parser and sets ``func`` to a callable
``(args) -> int`` returning the exit status.  User errors
(:class:`~cpfleet.exceptions.CpfleetInputError`, a missing file) print one line
``cpfleet: error: ...`` and exit with status 2, without a traceback.
"""

from __future__ import annotations

import argparse
import importlib
import sys
from collections.abc import Sequence

from cpfleet import __version__
from cpfleet.exceptions import CpfleetInputError

__all__ = ["main"]

#: Sub-command modules, in the order ``cpfleet --help`` lists them.
_COMMANDS = ("list", "generate", "solve", "check", "simulate", "bench")


class _Parser(argparse.ArgumentParser):
    """An argument parser whose usage errors exit with status 2 and one line."""

    def error(self, message: str) -> None:  # type: ignore[override]
        self.exit(2, f"{self.prog}: error: {message}\n")


def build_parser() -> argparse.ArgumentParser:
    """The ``cpfleet`` argument parser with every available sub-command."""
    parser = _Parser(
        prog="cpfleet",
        description="Plan missions for fleets of underwater robots with CP-SAT.",
    )
    parser.add_argument("--version", action="version", version=f"cpfleet {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    for name in _COMMANDS:
        try:
            module = importlib.import_module(f"cpfleet.cli.{name}_cmd")
        except ModuleNotFoundError as exc:
            if exc.name == f"cpfleet.cli.{name}_cmd":
                continue
            raise
        module.register(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``cpfleet`` command; returns the exit status."""
    parser = build_parser()
    args = parser.parse_args(argv)
    if getattr(args, "func", None) is None:
        parser.print_help()
        return 2
    try:
        status: int = args.func(args)
    except CpfleetInputError as exc:
        print(f"cpfleet: error: {exc}", file=sys.stderr)
        return 2
    except FileNotFoundError as exc:
        name = exc.filename if exc.filename is not None else str(exc)
        print(f"cpfleet: error: file not found: {name}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("cpfleet: interrupted", file=sys.stderr)
        return 130
    return status


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
