"""The ``cpfleet`` command line.

Each sub-command lives in its own module of this package and exposes
``register(subparsers)``, which adds its parser and sets ``func`` to a callable
``(args) -> int`` returning the exit status.

The frame keeps these promises for every sub-command:

* exit status 0 on success, 1 when the command ran but its answer is negative
  (no plan, an invalid plan, goals lost), 2 on bad input, 130 when
  interrupted (SIGINT or SIGTERM);
* user errors (:class:`~cpfleet.exceptions.CpfleetInputError`, a missing or
  unreadable file, a file that cannot be written) print one line
  ``cpfleet: error: ...`` and no traceback;
* warnings print one line ``cpfleet: warning: ...``;
* a closed output pipe (``cpfleet list | head -1``) ends the output quietly
  and the command keeps its normal exit status;
* Ctrl-C or SIGTERM at any time, imports included, print
  ``cpfleet: interrupted`` and exit 130 without a traceback (``solve`` first
  writes the best plan found so far, see :mod:`cpfleet.cli.solve_cmd`).
"""

from __future__ import annotations

import argparse
import importlib
import io
import os
import signal
import sys
import threading
import warnings
from collections.abc import Sequence
from types import FrameType
from typing import Any, TextIO

from cpfleet import __version__
from cpfleet.exceptions import CpfleetInputError

__all__ = ["main"]

#: Sub-command modules, in the order ``cpfleet --help`` lists them.
_COMMANDS = ("list", "generate", "solve", "plan", "check", "simulate", "report", "bench")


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


class _QuietPipe(io.TextIOBase):
    """A text stream that turns a closed pipe into silence.

    After the reader of the pipe has gone (``BrokenPipeError``), writes are
    dropped and the file descriptor is pointed at ``/dev/null``, so neither
    the command nor the interpreter's final flush fails.
    """

    def __init__(self, stream: TextIO) -> None:
        self._stream = stream
        self.broken = False

    def write(self, text: str) -> int:
        if not self.broken:
            try:
                self._stream.write(text)
            except BrokenPipeError:
                self._close_quietly()
        return len(text)

    def flush(self) -> None:
        if not self.broken:
            try:
                self._stream.flush()
            except BrokenPipeError:
                self._close_quietly()

    def _close_quietly(self) -> None:
        self.broken = True
        try:
            devnull = os.open(os.devnull, os.O_WRONLY)
            os.dup2(devnull, self._stream.fileno())
            os.close(devnull)
        except (OSError, ValueError, io.UnsupportedOperation):
            pass

    def isatty(self) -> bool:
        return not self.broken and self._stream.isatty()

    def fileno(self) -> int:
        return self._stream.fileno()

    @property
    def encoding(self) -> str:  # type: ignore[override]
        return self._stream.encoding

    def __getattr__(self, name: str) -> Any:
        return getattr(self._stream, name)


def _show_warning(
    message: Warning | str,
    category: type[Warning],
    filename: str,
    lineno: int,
    file: TextIO | None = None,
    line: str | None = None,
) -> None:
    """Print a warning as one line ``cpfleet: warning: MESSAGE``.

    cpfleet's warnings name the user's file and line themselves; the source
    line of cpfleet's code that issued them is of no use to a user.
    """
    text = " ".join(str(message).split())
    stream = file if file is not None else sys.stderr
    stream.write(f"cpfleet: warning: {text}\n")


def _terminate(signum: int, frame: FrameType | None) -> None:
    """SIGTERM outside a solve: stop like Ctrl-C."""
    raise KeyboardInterrupt


def _run(argv: Sequence[str] | None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if getattr(args, "func", None) is None:
        parser.print_help()
        return 2
    status: int = args.func(args)
    return status


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``cpfleet`` command; returns the exit status."""
    saved_streams = sys.stdout, sys.stderr
    saved_term = None
    saved_int = None
    interrupted = False

    def on_interrupt(signum: int, frame: object) -> None:
        nonlocal interrupted
        interrupted = True
        raise KeyboardInterrupt

    if sys.stdout is not None:
        sys.stdout = _QuietPipe(sys.stdout)
    if sys.stderr is not None:
        sys.stderr = _QuietPipe(sys.stderr)
    try:
        if threading.current_thread() is threading.main_thread():
            saved_term = signal.signal(signal.SIGTERM, _terminate)
            if signal.getsignal(signal.SIGINT) is signal.default_int_handler:
                # Python's own behaviour, and a record of it: an extension
                # module's import turns the KeyboardInterrupt into another error
                saved_int = signal.signal(signal.SIGINT, on_interrupt)
        with warnings.catch_warnings():
            warnings.showwarning = _show_warning
            try:
                return _run(argv)
            except CpfleetInputError as exc:
                print(f"cpfleet: error: {exc}", file=sys.stderr)
                return 2
            except FileNotFoundError as exc:
                name = exc.filename if exc.filename is not None else str(exc)
                print(f"cpfleet: error: file not found: {name}", file=sys.stderr)
                return 2
            except OSError as exc:  # a file that cannot be read or written
                name = f"{exc.filename}: " if exc.filename is not None else ""
                print(f"cpfleet: error: {name}{exc.strerror or exc}", file=sys.stderr)
                return 2
            except KeyboardInterrupt:
                print("cpfleet: interrupted", file=sys.stderr)
                return 130
            except (RuntimeError, ImportError) as exc:
                # Ctrl-C during an import reaches us wrapped: "Error calling
                # __set_name__ ..." while a class body is set up, "initialization
                # failed" from an extension module
                if not (interrupted or isinstance(exc.__cause__, KeyboardInterrupt)):
                    raise
                print("cpfleet: interrupted", file=sys.stderr)
                return 130
    except KeyboardInterrupt:  # a second signal while reporting the first
        return 130
    finally:
        for stream in (sys.stdout, sys.stderr):
            if isinstance(stream, _QuietPipe):
                stream.flush()
        sys.stdout, sys.stderr = saved_streams
        if saved_term is not None:
            signal.signal(signal.SIGTERM, saved_term)
        if saved_int is not None:
            signal.signal(signal.SIGINT, saved_int)


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
