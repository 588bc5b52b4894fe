"""Stopping a solve early: Ctrl-C, SIGTERM, or a request from the caller.

A :class:`StopRequest` is a thread-safe flag.  While a solve runs,
:func:`stop_on_signals` makes the first SIGINT (Ctrl-C) or SIGTERM set it; the
planner's stages poll :func:`stop_requested` and every running CP-SAT search
registered with :meth:`StopRequest.watch` is stopped at once
(:meth:`~ortools.sat.python.cp_model.CpSolver.stop_search`), so the solve ends
within a fraction of a second with the best plan found so far.  The same
request carries the solve's search deadline (:meth:`StopRequest.set_deadline`,
set by :class:`cpfleet.budget.Budget`): past it, the searches stop as if
asked to, so that no stage overruns the user's time limit.  A second
signal while the solve is winding down raises :class:`KeyboardInterrupt` as
usual.

CP-SAT's own SIGINT handler is switched off (``catch_sigint_signal = False``)
and each search runs in a worker thread (see
:func:`cpfleet.solvers.ortools.cpsat.run_solver`): a Python signal handler only
runs in the main thread between bytecodes, never while the main thread is
inside CP-SAT's C++ search.
"""

from __future__ import annotations

import contextlib
import math
import signal
import threading
from collections.abc import Callable, Iterator
from types import FrameType
from typing import Any, Protocol

__all__ = [
    "STOP_SIGNALS",
    "StopRequest",
    "active_request",
    "stop_on_signals",
    "stop_requested",
]

#: The signals that stop a solve: Ctrl-C and the polite termination request.
STOP_SIGNALS = (signal.SIGINT, signal.SIGTERM)


class _Stoppable(Protocol):
    def stop_search(self) -> None: ...


class StopRequest:
    """A request to stop searching, set once and never cleared."""

    def __init__(self) -> None:
        self._event = threading.Event()
        self._lock = threading.Lock()
        self._watched: list[_Stoppable] = []
        self._deadline: tuple[float, Callable[[], float]] | None = None
        self._work_only = False
        self._cuts = 0

    @property
    def cuts(self) -> int:
        """CP-SAT searches the deadline ended before their own budget (:meth:`note_cut`)."""
        return self._cuts

    def note_cut(self) -> None:
        """Count a search that the deadline ended before its own budget did.

        :func:`cpfleet.solvers.ortools.cpsat.run_solver` calls it; the
        pipeline reads :attr:`cuts` around its stages to report which ones
        the solve's ceiling cut short (their results then depend on the
        machine's speed and load).
        """
        with self._lock:
            self._cuts += 1

    @property
    def work_only(self) -> bool:
        """Whether the solve has no ceiling (:meth:`count_work_only`)."""
        return self._work_only

    def count_work_only(self) -> None:
        """Let every search that counts its work end by its work alone.

        Only :class:`cpfleet.budget.Budget` calls it, without a ceiling: a
        CP-SAT search with a deterministic limit then has no wall-clock
        backstop either, so that its result does not depend on the load.
        """
        self._work_only = True

    @property
    def is_set(self) -> bool:
        """Whether a stop was requested (a signal or :meth:`set`; not the deadline)."""
        return self._event.is_set()

    def set_deadline(self, at: float | None, clock: Callable[[], float]) -> None:
        """Make the searches stop once ``clock() >= at`` (``None``: no deadline).

        Only :class:`cpfleet.budget.Budget` sets it: the searches then end at
        the solve's ceiling without reading a clock of their own.
        """
        self._deadline = None if at is None else (at, clock)

    def seconds_left(self) -> float:
        """Seconds to the deadline (``inf`` without one; 0 once stopped)."""
        if self.is_set:
            return 0.0
        if self._deadline is None:
            return math.inf
        at, clock = self._deadline
        return max(0.0, at - clock())

    def due(self) -> bool:
        """Whether the searches must stop now: a stop was requested or the deadline passed."""
        return self.seconds_left() <= 0.0

    def set(self) -> None:
        """Request the stop and stop every watched search."""
        with self._lock:
            self._event.set()
            watched = list(self._watched)
        for solver in watched:
            solver.stop_search()

    @contextlib.contextmanager
    def watch(self, solver: _Stoppable) -> Iterator[None]:
        """Stop ``solver`` when the request is set while the ``with`` block runs."""
        with self._lock:
            self._watched.append(solver)
        try:
            yield
        finally:
            with self._lock:
                self._watched.remove(solver)


_stack: list[StopRequest] = []
_stack_lock = threading.Lock()


def active_request() -> StopRequest | None:
    """The request of the innermost running :func:`stop_on_signals` block, if any."""
    with _stack_lock:
        return _stack[-1] if _stack else None


def stop_requested() -> bool:
    """Whether the running solve must stop: asked to, or past its search deadline."""
    request = active_request()
    return request is not None and request.due()


@contextlib.contextmanager
def stop_on_signals(request: StopRequest | None = None) -> Iterator[StopRequest]:
    """Turn the first SIGINT or SIGTERM into a stop request for the ``with`` block.

    In the main thread the previous handlers are saved and restored on exit;
    the first signal sets the request, a second one raises
    :class:`KeyboardInterrupt`.  A signal the process ignores (``nohup``, a
    background job of a non-interactive shell) stays ignored.  In another
    thread (where Python cannot
    install signal handlers) only the request's :meth:`~StopRequest.set` stops
    the solve.  Blocks nest: an inner solve (a replan) has its own request,
    and a signal sets the innermost and every enclosing request.

    Parameters
    ----------
    request
        The request to use (a new one by default); a caller may keep it and
        call :meth:`StopRequest.set` from another thread.
    """
    request = request if request is not None else StopRequest()
    with _stack_lock:
        enclosing = list(_stack)
        _stack.append(request)
    saved: dict[int, Any] = {}
    if threading.current_thread() is threading.main_thread():

        def handler(signum: int, frame: FrameType | None) -> None:
            if request.is_set:
                raise KeyboardInterrupt
            request.set()
            for outer in enclosing:
                outer.set()

        for sig in STOP_SIGNALS:
            if signal.getsignal(sig) is signal.SIG_IGN:
                continue  # ignored on purpose (nohup, a background job): keep it so
            saved[sig] = signal.signal(sig, handler)
    try:
        yield request
    finally:
        for number, previous in saved.items():
            signal.signal(number, previous)
        with _stack_lock:
            _stack.remove(request)
