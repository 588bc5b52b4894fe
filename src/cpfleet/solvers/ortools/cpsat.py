"""CP-SAT solvers: one place that sets their parameters and runs them.

Every CP-SAT search of the back end is made by :func:`new_solver` and run by
:func:`run_solver`:

* seed, workers and limits: a deterministic run uses one worker and counts
  CP-SAT's deterministic time, with a wall-clock backstop of three times the
  budget plus one second; otherwise the budget is wall-clock seconds on
  ``workers`` workers.  (CP-SAT's interleaved multi-worker search is
  deterministic too, but measured here it keeps its batch running after a
  proof until the wall-clock backstop, even on models solved in
  milliseconds.)
* stopping: CP-SAT's own SIGINT handler is off; the search runs in a worker
  thread while the calling thread waits, so that a stop request
  (:mod:`cpfleet.stopping`, set by Ctrl-C or SIGTERM) stops it within
  :data:`POLL_SECONDS`.
"""

from __future__ import annotations

import math
import threading
from typing import Any

from ortools.sat.python import cp_model

from cpfleet.stopping import active_request

__all__ = ["BACKSTOP_FACTOR", "POLL_SECONDS", "new_solver", "run_solver"]

#: How often a waiting caller looks at the stop request (seconds).
POLL_SECONDS = 0.05


#: Wall-clock seconds a deterministic search may take per deterministic
#: second before its backstop stops it.  Well above what a slow moment needs
#: (the routing relaxation of problem_4 with 3 AUVs took 4.2 s, its model
#: built, for a 1.4 s deterministic budget on this kind of machine; the
#: factor was 3), so that the deterministic budget, not the machine's speed,
#: ends the search; the solve's deadline still caps it, and a solve without a
#: ceiling lifts it (:func:`run_solver`).
BACKSTOP_FACTOR = 10


def new_solver(
    budget: float,
    *,
    seed: int = 0,
    workers: int = 1,
    deterministic: bool = False,
) -> cp_model.CpSolver:
    """A CP-SAT solver with seed, workers and limits set.

    Parameters
    ----------
    budget
        Seconds (deterministic seconds when ``deterministic``); at least 0.01.
    seed
        CP-SAT's ``random_seed``.
    workers
        Search workers (ignored, 1, when ``deterministic``).
    deterministic
        Count ``budget`` in CP-SAT's deterministic time on one worker, with a
        wall-clock backstop of :data:`BACKSTOP_FACTOR` ``* budget + 1`` s
        (:func:`run_solver` caps it further at the solve's deadline).
    """
    solver = cp_model.CpSolver()
    p = solver.parameters
    p.random_seed = seed
    p.catch_sigint_signal = False
    budget = max(budget, 0.01)
    if deterministic:
        p.num_workers = 1
        p.max_deterministic_time = budget
        p.max_time_in_seconds = BACKSTOP_FACTOR * budget + 1
    else:
        p.num_workers = workers
        p.max_time_in_seconds = budget
    return solver


def run_solver(
    solver: cp_model.CpSolver,
    model: cp_model.CpModel,
    callback: cp_model.CpSolverSolutionCallback | None = None,
) -> Any:
    """``solver.solve(model, callback)``, stoppable by the active stop request.

    Without an active request (:func:`cpfleet.stopping.active_request`) the
    search runs in the calling thread.  With one, it runs in a worker thread
    and the caller polls the request every :data:`POLL_SECONDS`, stopping the
    search (:meth:`~ortools.sat.python.cp_model.CpSolver.stop_search`) once it
    is set or its deadline has passed; CP-SAT then returns its best solution
    so far, as at a time limit.  A request already set when the search starts
    stops it right away, and the search's wall-clock limit is capped at the
    seconds left to the request's deadline.  A request that counts work only
    (a solve without a ceiling) lifts the wall-clock backstop of a search
    with a deterministic limit instead.  A search that a wall-clock limit or
    the deadline ended before its own budget (its deterministic limit, or for
    a timed search its own seconds) is counted on the request
    (:meth:`~cpfleet.stopping.StopRequest.note_cut`).

    Returns
    -------
    CP-SAT's status.
    """
    solver.parameters.catch_sigint_signal = False
    request = active_request()
    if request is None:
        return solver.solve(model, callback)
    left = request.seconds_left()
    p = solver.parameters
    # whether the ceiling, not the search's own budget, may end it
    capped = math.isfinite(left) and left < p.max_time_in_seconds
    if math.isfinite(left):
        # the solve's ceiling caps every search, whatever its own budget says
        p.max_time_in_seconds = max(0.0, min(p.max_time_in_seconds, left))
    elif request.work_only and math.isfinite(p.max_deterministic_time):
        # no ceiling: a search that counts its work ends by its work alone
        p.max_time_in_seconds = math.inf
    outcome: dict[str, Any] = {}

    def search() -> None:
        try:
            outcome["status"] = solver.solve(model, callback)
        except BaseException as exc:  # re-raised in the calling thread
            outcome["error"] = exc

    worker = threading.Thread(target=search, name="cpfleet-cp-sat", daemon=True)
    with request.watch(solver):
        worker.start()
        while worker.is_alive():
            if request.due():
                # repeated: a stop before CP-SAT has set up its search is lost
                solver.stop_search()
            worker.join(POLL_SECONDS)
    if "error" in outcome:
        raise outcome["error"]
    status = outcome["status"]
    # a search counting its work (a finite deterministic limit) is cut by any
    # wall-clock end before that limit, its backstop's too; a timed one only
    # by the ceiling's cap
    if (
        (capped or math.isfinite(p.max_deterministic_time))
        and not request.is_set
        and status not in (cp_model.OPTIMAL, cp_model.INFEASIBLE, cp_model.MODEL_INVALID)
        and solver.deterministic_time < p.max_deterministic_time
        and (request.due() or solver.wall_time >= p.max_time_in_seconds - POLL_SECONDS)
    ):
        request.note_cut()  # the ceiling ended it, before its own budget
    return status
