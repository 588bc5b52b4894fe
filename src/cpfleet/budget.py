"""The time budget of a solve: its clock, its ceiling and its stages' shares.

The user's time limit is a contract: a solve returns within it (within 10 %
or 1 s, whichever is larger), whatever the machine's load.  A :class:`Budget`
keeps it:

* it reads the clock, from the moment the limit starts counting
  (``started``: the command line passes the moment it began loading the
  mission, so that reading and parsing a PDDL file count);
* it sets the *search deadline*, ``ceiling - reserve``, on the solve's
  :class:`~cpfleet.stopping.StopRequest`: the heuristic's loops and every
  CP-SAT search (:func:`cpfleet.solvers.ortools.cpsat.run_solver`, which caps
  each search's wall-clock limit at the seconds left) stop there by
  themselves, without a clock of their own;
* it hands a stage its share of the time limit (:meth:`Budget.share`), never
  more than what is left before the search deadline.

The reserve is what export and check of the final plan need after the
search; the check's expensive part (reading and parsing the problem) is
prepared beside the search, so only the plan's simulation is left for the end.

Without a ceiling (``ceiling=False``) the time limit only sizes the stages'
work: no deadline is set, :meth:`Budget.search_left` is infinite and
:meth:`Budget.share` the nominal share, so no stage is cut by the clock and the
plan does not depend on the machine's speed or load; the solve then takes as
long as its work does, which on a slow or busy machine is longer than the
limit.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field

from cpfleet.stopping import StopRequest

__all__ = ["Budget"]


def _perf_counter() -> float:
    return time.perf_counter()


@dataclass
class Budget:
    """A solve's time limit, counted on one clock.

    Parameters
    ----------
    time_limit
        Seconds for the whole solve (> 0).
    request
        The solve's stop request; the budget sets its search deadline.
    started
        The clock reading the limit counts from (default: now).
    clock
        The clock (default :func:`time.perf_counter`, looked up at each
        reading; tests pass or patch in a fake one).
    ceiling
        Whether the time limit is a ceiling the searches stop at (the
        default); ``False``: it only sizes their work (see the module
        docstring).
    """

    time_limit: float
    request: StopRequest = field(default_factory=StopRequest)
    started: float | None = None
    clock: Callable[[], float] = field(default_factory=lambda: _perf_counter)
    ceiling: bool = True

    def __post_init__(self) -> None:
        if not (math.isfinite(self.time_limit) and self.time_limit > 0):
            raise ValueError(f"time_limit must be a number > 0, got {self.time_limit!r}")
        if self.started is None:
            self.started = self.clock()
        self.reserve = 0.0
        if not self.ceiling:
            self.request.count_work_only()

    @property
    def due_at(self) -> float:
        """The clock reading at which the solve must have returned (``inf`` without a ceiling)."""
        assert self.started is not None
        return self.started + self.time_limit if self.ceiling else math.inf

    def elapsed(self) -> float:
        """Seconds since the limit started counting."""
        assert self.started is not None
        return self.clock() - self.started

    def left(self) -> float:
        """Seconds to the ceiling (``inf`` without one)."""
        return max(0.0, self.due_at - self.clock())

    def search_left(self) -> float:
        """Seconds to the search deadline (0 once a stop was requested)."""
        return self.request.seconds_left()

    def keep(self, reserve: float) -> None:
        """Keep ``reserve`` seconds before the ceiling for export and check.

        Sets the search deadline ``ceiling - reserve`` on the stop request
        (none without a ceiling).
        """
        self.reserve = max(0.0, reserve)
        at = self.due_at - self.reserve
        self.request.set_deadline(at if math.isfinite(at) else None, self.clock)

    def until(self, seconds: float) -> Callable[[], float]:
        """Seconds left, at each call, of a stage given ``seconds`` from now
        (always ``inf`` without a ceiling)."""
        if not self.ceiling:
            return lambda: math.inf
        end = self.elapsed() + seconds
        return lambda: end - self.elapsed()

    def limit_left(self) -> float:
        """The time limit a nested solve has: what is left of this one's, or
        this one's whole limit without a ceiling (so that its work does not
        depend on the clock)."""
        return self.time_limit - self.elapsed() if self.ceiling else self.time_limit

    def share(self, fraction: float) -> float:
        """``fraction`` of the time limit less the reserve, capped at :meth:`search_left`."""
        nominal = fraction * max(0.0, self.time_limit - self.reserve)
        return max(0.0, min(nominal, self.search_left()))
