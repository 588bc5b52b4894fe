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
    """

    time_limit: float
    request: StopRequest = field(default_factory=StopRequest)
    started: float | None = None
    clock: Callable[[], float] = field(default_factory=lambda: _perf_counter)

    def __post_init__(self) -> None:
        if not (math.isfinite(self.time_limit) and self.time_limit > 0):
            raise ValueError(f"time_limit must be a number > 0, got {self.time_limit!r}")
        if self.started is None:
            self.started = self.clock()
        self.reserve = 0.0

    @property
    def ceiling(self) -> float:
        """The clock reading at which the solve must have returned."""
        assert self.started is not None
        return self.started + self.time_limit

    def elapsed(self) -> float:
        """Seconds since the limit started counting."""
        assert self.started is not None
        return self.clock() - self.started

    def left(self) -> float:
        """Seconds to the ceiling."""
        return max(0.0, self.ceiling - self.clock())

    def search_left(self) -> float:
        """Seconds to the search deadline (0 once a stop was requested)."""
        return self.request.seconds_left()

    def keep(self, reserve: float) -> None:
        """Keep ``reserve`` seconds before the ceiling for export and check.

        Sets the search deadline ``ceiling - reserve`` on the stop request.
        """
        self.reserve = max(0.0, reserve)
        self.request.set_deadline(self.ceiling - self.reserve, self.clock)

    def share(self, fraction: float) -> float:
        """``fraction`` of the time limit less the reserve, capped at :meth:`search_left`."""
        nominal = fraction * max(0.0, self.time_limit - self.reserve)
        return max(0.0, min(nominal, self.search_left()))
