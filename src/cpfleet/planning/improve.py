"""Improving a complete schedule by adaptive large-neighbourhood search (ALNS).

:func:`improve_schedule` takes a complete, valid :class:`~cpfleet.planning.schedule.Schedule`
(e.g. the constructive heuristic's) and returns one at least as good, after a
fixed amount of work.  It searches over the *visit orders* of the routes; the
refuel and transmission steps are never moved by hand but re-planned for every
order by the heuristic's refuel/send programme
(:class:`~cpfleet.planning.heuristic.RoutePlanner`), so each candidate is a
complete route.

Contract
--------
* **Input**: the instance, a complete valid schedule, the visit groups each AUV
  may do (``allowed``: in ``ga`` mode the allocation, in ``joint`` mode every
  capable AUV), a seed, a work budget in *iterations* and an optional
  ``should_stop`` callable.
* **Moves between AUVs** only within ``allowed``: a visit group stays with the
  AUV the start schedule gives it, or moves to an AUV ``a`` with the group in
  ``allowed[a]`` (and an option for it).  ``allowed=None`` keeps every group
  with its AUV.
* **Deterministic**: the budget counts iterations, never seconds; two runs
  with the same schedule, seed, budget and ``workers`` return the same
  schedule.  ``should_stop`` is polled once per iteration (a wall-clock
  ceiling, Ctrl-C); when it returns true the best schedule so far is
  returned, and the run is then not reproducible.
* **Output**: an :class:`ImproveResult`.  Its schedule has the exported start
  times of its steps (so :func:`~cpfleet.planning.export.export_schedule`
  reproduces the plan in ``"auto"`` order), exports, and is valid under the
  domain (every route passes :func:`~cpfleet.planning.routes.evaluate_route`
  and the goals are covered as in the start).  Its makespan is never above
  the start's: when nothing better is found the start schedule itself is
  returned.

Iteration
---------
Each iteration removes ``q`` visits (``q`` uniform in ``[min_remove,
max_remove]``, at most ``max_remove_fraction`` of the visits) with a *destroy*
operator, reinserts them with a *repair* operator, re-plans the stations of
every route that changed, and evaluates the result exactly.

Destroy operators
    ``random`` (any ``q`` visits), ``worst`` (the visits whose removal saves the
    most travel time, randomised by ``worst_power``), ``related`` (a random
    visit and the visits spatially nearest to it, randomised by
    ``related_power``, across all routes), ``segment`` (``q`` consecutive
    visits of one route), ``refuel`` (the visits around a refuel step of one
    route, where the energy window binds) and ``area`` (the visits of one
    region of one route, or of one refuelling dock when the mission has one
    region; at most ``max_remove``, as a run in route order).
Repair operators
    ``greedy`` (the removed visits in random order, each where it adds the
    least travel time), ``greedy-noise`` (the same with each cost multiplied
    by ``1 + noise * u``, ``u`` uniform in ``[-1, 1]``), ``regret`` (regret-2:
    the visit whose best and second-best insertions differ most first) and
    ``exact`` (the removed visits in random order, each at the best of its
    ``exact_positions`` cheapest positions by travel, as the station
    programme times the route: its estimate, with several AUVs the larger of
    it and the other routes' estimated lengths).  ``exact`` costs a few
    programmes per visit, so it is drawn only in searches without pure
    navigations or moves between AUVs and with routes of at most
    ``exact_max_visits`` visits.  Measured (16 s of work, one chain, ga
    mode): problem_1 with 2 AUVs 12 671 to 12 196 s, problem_2 with 1 AUV
    30 551 to 29 442; with 51 to 62 visits (problem_4 to problem_6 with one
    AUV) the search did 145-795 iterations, and across AUVs (problem_4 with
    3 AUVs) it ended 5 % longer.  The
    travel time is measured along the current route, its refuel and
    transmission steps included (the AUV is at the dock after a refuel).  With
    several AUVs the cost of an insertion is ``travel_weight`` times the added
    travel time plus the amount by which it lengthens the longest route's
    estimate.
Stations
    The changed routes' refuel, transmission and pure navigation steps are
    dropped and re-planned by :meth:`RoutePlanner.stations` (restarting from
    the states of the unchanged prefix of the order; the wider search for pure
    navigations only when the start schedule has one).  An order the programme cannot serve
    (energy, storage) is rejected.
ASV timetable
    The programme plans one route alone, so with several AUVs it may put a
    refuel where the ASV is serving another AUV, and the dispatch then makes
    one of them wait.  When a candidate's dispatch has a refuel that waited
    for the ASV (or its dock), each changed route is planned once more
    against the other AUVs' bookings of the ASV in the current solution
    (:class:`~cpfleet.planning.heuristic.AsvTimetable`: each refuel charged
    the wait the bookings cause), without pure navigations, resuming from
    the plain plan's states before its first possible refuel; the better of
    the two candidates by the exact dispatch is kept.  Before the first
    iteration each route of the start is planned so once, in fleet order
    (kept when the dispatch is shorter).  Measured on problem_1 with 2 AUVs
    in ga mode (16 s of work, one chain): 12 871 to 12 671 s.
Sender
    A mission with a data goal needs one send.  The AUV that makes it stays
    the one the start gives it while it can (its orders are re-planned with
    the send), and another AUV's changed route takes it over only when that
    one's can no longer send.  So where only one AUV sends, with
    ``hand_send`` each chain first tries the send on each other AUV in fleet
    order (both routes re-planned, timed by the exact dispatch) and keeps
    the first that shortens the plan.  An AUV whose visits fill no store
    exactly needs a fill to send: a chain that plans without fills then
    plans that AUV's route with them, and from then on all its orders.
    Measured on the bundled ``demo`` mission (``ga`` mode, 30 s), where
    neither AUV's stores force a send: rexrov1 sending after a fill instead
    of rexrov2, 7 111.4 s to 6 263.5 s.
Evaluation
    The objective is the exact makespan of the exported plan: an integer
    millisecond replica of :func:`~cpfleet.planning.export.export_schedule`'s
    dispatch (durations rounded as the exporter does, the separations, the
    ASV sailing to each refuel one at a time, the channel) over all routes,
    which couples the AUVs through the ASV.  Candidates are compared on
    ``makespan + 0.1 * mean route end`` (the second term only with several
    AUVs, to break the plateaus of a makespan objective).  A new best is
    checked with the exact route rules (:func:`evaluate_route`) before it is
    kept; the returned schedule is exported once more at the end.
Acceptance
    Simulated annealing: a candidate no worse than the current solution is
    accepted; a worse one with probability ``exp(-(c - c_current) / T)``.
    ``T`` falls geometrically over a cooling cycle of ``cycle`` iterations
    from ``T0`` to ``T0 * end_temperature / start_temperature``, where a
    candidate ``start_temperature`` (a fraction of the start's makespan) worse
    is accepted with probability 1/2 at the start; each new cycle restarts
    from the best solution.  Nothing depends on the budget itself, so a run
    with budget ``n`` is the first ``n`` iterations of any longer run with the
    same seed: more budget never gives a worse schedule.
Rounds
    With a work budget (``max_work``) and ``patience``, a chain whose search
    goes ``patience`` iterations without a new best while a tenth of its work
    or more is left starts again from the start schedule, with a seed derived
    from ``(seed, round)`` and the work left: independent restarts, the best
    round winning.  Measured on problem_1 with one AUV (30 s solve, one
    worker): each of four rounds stops after about a quarter of the work,
    and the third one's plan is 1.0 % shorter than the first's (24 361 to
    24 123 s).  Each round is a prefix
    of the same round under a larger budget, so more budget never gives a
    worse best round (the descent below starts from it, and its result need
    not fall with every larger budget).
Descent
    With a work budget (``max_work``) and ``descent_share > 0``, the rounds
    have ``1 - descent_share`` of it, and the chain ends with a
    first-improvement descent from the best round's best solution in what
    they leave (``descent_share=1``: the descent alone, from the start
    schedule, in chain 0, while the other chains run the destroy-repair
    search from that start: the pipeline's polish): each visit in turn, in route order,
    the AUVs latest end first (only the last route's moves can shorten the
    plan at once; ties in fleet order), is moved to each position up to
    ``descent_window`` places either side in its own route (nearest first)
    and, where ``allowed`` lets it move, to the positions around the visit
    nearest to it in each other route; every candidate is re-planned by the
    station programme and timed by the exact dispatch like a destroy-repair
    candidate, and the first that lowers ``(makespan, cost)`` is taken.  The
    passes repeat until one takes nothing (or the work is spent).  It finds
    the single moves the travel-priced insertions miss: a visit moved before
    a refuel so that the refuel comes earlier and frees the ASV for another
    AUV.  Measured from the ALNS's 30 s plans of the paper's cells (domain
    energy model, window 8, the descent to its end): problem_3 with 2 AUVs 16 962.5 to 16 908.4 s
    in 1 018 candidates, problem_5 with 2 AUVs 25 630.4 to 25 147.3 s
    (2 940), problem_6 with 2 AUVs in joint mode 25 331.0 to 25 126.1 s
    (11 209); problem_1 to problem_4 with one AUV are already at a local
    optimum of it.
Adaptive weights
    Destroy and repair operators are drawn by roulette wheel on their weights;
    a pair scores 33 for a new best, 9 for an improvement of the current
    solution and 13 for an accepted worse solution (improvement and
    acceptance only for visit orders not seen before); every ``segment``
    iterations each weight moves towards its mean score per use by
    ``reaction`` (standard ALNS scoring, Ropke and Pisinger 2006).
Local search
    When ``local_search`` is on, each new best's changed routes are improved
    by 2-opt and or-opt on travel times (:meth:`RoutePlanner.improve_order`)
    and the result evaluated exactly as one more candidate.  Off by default:
    on problem_2 and problem_4 it never gave a new best (orders good for
    travel alone break the refuel windows the search has found).

Workers
-------
``workers = k > 1`` runs ``k`` independent chains: chain 0 in the calling
process (it reports its new bests to ``progress``), the others each in a fresh
interpreter running :mod:`cpfleet.planning.chain_process` (not a
:mod:`multiprocessing` child, so the caller's main module is not imported
again and a script needs no ``if __name__ == "__main__":`` guard).  Each has
the full budget and its own seed (chain 0 uses ``seed`` itself, so it is the
``workers=1`` run; chain ``i`` a seed derived from ``(seed, i)`` by
:class:`numpy.random.SeedSequence`).  The chains are a portfolio: the odd
ones plan every route with fills (``ImproveParameters.fills``: a store
topped up with extra takes and sent along with a full one), the even ones
only where the start needs them, as ``workers=1`` does.  Fills let sends fall
where the route passes the TC, but the programme with them is slower per
visit order; measured on the paper's cells (30 s, 2 workers), fills in every
chain gave one-AUV plans up to 5.6 % shorter but several multi-AUV plans up
to 7 % longer, where fills in chain 1 only leave chain 0's plan as the
floor.  With ``odd_start`` the odd chains also start from another schedule
(the pipeline's search across the AUVs: chain 0 from the constructive plan,
chain 1 from the best plan so far); with ``descent_share=1`` only chain 0
descends and the others search (see "Descent").  The best chain wins, ties
going to the lowest chain index, so the result depends only on the
schedules, seed, budget and ``workers``.  A process starts by importing cpfleet and compiling the
mission again (a :class:`~cpfleet.planning.instance.PlanningInstance` does
not pickle; the mission is passed by its fields), about 0.4 s on a 2-core
machine, so more workers pay off only for budgets of seconds.
``should_stop`` is polled by the calling process, which then tells every
other chain to stop.  A chain whose process fails is left out, with the
reason in :attr:`ImproveResult.failures`.

Use in the pipeline
-------------------
The caller passes ``allowed`` as for CP-SAT (``Allocation.allowed()`` in ``ga``
mode, every capable AUV in ``joint`` mode) and a ``should_stop`` combining its
deadline with :func:`cpfleet.stopping.stop_requested`; the returned schedule
can be exported directly or handed to CP-SAT as a hint.
"""

from __future__ import annotations

import contextlib
import math
import os
import pickle
import random
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable, Collection, Mapping, Sequence
from dataclasses import dataclass, fields, replace
from fractions import Fraction
from pathlib import Path
from types import MappingProxyType
from typing import Any

import numpy as np

from cpfleet.mission import Mission
from cpfleet.planning.export import ScheduleError, export_schedule, round_duration
from cpfleet.planning.heuristic import AsvTimetable, RoutePlanner, StationPlan
from cpfleet.planning.instance import (
    SEPARATION,
    PlanningInstance,
    StepKind,
    compile_instance,
)
from cpfleet.planning.routes import evaluate_route
from cpfleet.planning.schedule import Schedule, Step
from cpfleet.vocabulary import TIME_GRID

__all__ = [
    "DESTROY_OPERATORS",
    "REPAIR_OPERATORS",
    "ImproveParameters",
    "ImproveResult",
    "OperatorStats",
    "improve_schedule",
    "schedule_makespan_ms",
]

#: Destroy operators, in the order of their weights.
DESTROY_OPERATORS = ("random", "worst", "related", "segment", "refuel", "area")
#: Repair operators, in the order of their weights.
REPAIR_OPERATORS = ("greedy", "greedy-noise", "regret", "exact")

_GRID = TIME_GRID
_SEP_MS = int(SEPARATION / _GRID)
_INF = 1e18


@dataclass(frozen=True)
class ImproveParameters:
    """Tuning of :func:`improve_schedule` (see the module docstring).

    Attributes
    ----------
    min_remove, max_remove, max_remove_fraction
        Visits removed per iteration: uniform in ``[min_remove, max(min_remove,
        min(max_remove, max_remove_fraction * visits))]``.
    start_temperature, end_temperature
        Fractions of the start makespan a worse candidate may be and still be
        accepted with probability 1/2, at the first and at the last iteration
        of a cooling cycle.
    cycle
        Iterations per cooling cycle; each cycle after the first starts from
        the best solution so far.
    segment, reaction, scores
        Weight adaptation: iterations per segment, reaction factor, and the
        scores of a new best, an improvement and an accepted worse solution.
    worst_power, related_power
        Randomisation of the worst and related removals (higher: greedier).
    noise
        Relative noise of the ``greedy-noise`` repair.
    travel_weight
        With several AUVs, the weight of the added travel time in an
        insertion's cost, next to the amount it lengthens the longest route.
    local_search
        Improve each new best by 2-opt / or-opt (see the module docstring).
    exact_positions, exact_max_visits
        The ``exact`` repair: positions per removed visit and AUV it times,
        and the longest route it is drawn for (see "Repair operators").
    asv_timetable
        With several AUVs that refuel, plan each changed route's refuels
        around the ASV's bookings by the other AUVs in the current solution
        (see "Stations" in the module docstring).
    cache_size
        Station plans remembered per chain (visit orders seen again are not
        re-planned).
    patience
        End a round of a chain after this many iterations without a new best
        (``None``: never); counted in iterations, so the stop is
        reproducible.  With ``max_work``, a chain whose round ended so while
        a tenth of the work or more is left restarts from the start
        schedule with a new seed (another round), until the work is spent.
    target
        Stop a chain once its best makespan (seconds) is at most this, e.g. a
        proven lower bound (``None``: never).
    max_work
        Stop a chain once its work (:attr:`ImproveResult.work`) reaches this
        (``None``: never); machine-free, so the stop is reproducible.
    descent_share, descent_window
        The relocation descent that ends each chain (see "Descent" in the
        module docstring): the share of ``max_work`` kept for it (``0``: no
        descent), and how many positions either side of a visit (or of the
        nearest visit of another route) it tries.
    fills
        Whether the station programme may top a store up before any send
        (:class:`~cpfleet.planning.heuristic.RoutePlanner`'s ``fills``).
        Without, only where the start schedule has fills.
    hand_send
        Whether each chain first tries the data goal's send on the other
        AUVs where only one sends (see "Sender" in the module docstring).
    """

    min_remove: int = 2
    max_remove: int = 20
    max_remove_fraction: float = 0.25
    start_temperature: float = 0.01
    end_temperature: float = 0.0002
    cycle: int = 2000
    segment: int = 100
    reaction: float = 0.1
    scores: tuple[float, float, float] = (33.0, 9.0, 13.0)
    worst_power: float = 3.0
    related_power: float = 6.0
    noise: float = 0.1
    travel_weight: float = 0.25
    local_search: bool = False
    asv_timetable: bool = True
    exact_positions: int = 4
    exact_max_visits: int = 45
    cache_size: int = 4096
    patience: int | None = None
    target: float | None = None
    max_work: int | None = None
    descent_share: float = 0.0
    descent_window: int = 8
    fills: bool = False
    hand_send: bool = True


@dataclass(frozen=True)
class OperatorStats:
    """How one operator fared.

    Attributes
    ----------
    used
        Iterations that drew it.
    accepted
        Of these, candidates accepted as the current solution.
    improved
        Of these, candidates better than the current solution.
    best
        Of these, new best solutions (of their round).
    weight
        Its final weight.
    """

    used: int = 0
    accepted: int = 0
    improved: int = 0
    best: int = 0
    weight: float = 1.0


@dataclass(frozen=True)
class ImproveResult:
    """The outcome of :func:`improve_schedule`.

    Attributes
    ----------
    schedule
        The best schedule, with its exported start times.
    makespan
        Its exported makespan (seconds).
    start_makespan
        The start schedule's exported makespan (``schedule``'s; with
        ``odd_start`` the odd chains' start may be shorter).
    iterations
        Iterations done (of the winning chain).
    evaluations
        Station programmes run (of the winning chain).
    work
        The winning chain's work, machine-free: the states its station
        programmes expanded and the targets of pure navigations they scanned,
        plus :data:`ITERATION_WORK` per visit and
        iteration (twice that when visits may move between AUVs), what its
        seconds grow with.
    operators
        Per operator (``"destroy:<name>"``, ``"repair:<name>"``, and
        ``"local-search"``), of the winning chain: counts over all its
        rounds, the weight at the end of its last round.
    trace
        ``(iteration, best makespan)`` at the winning chain's start and at
        every new best.
    chain, chains
        The winning chain and how many ran to the end.
    rounds
        Rounds the winning chain ran (restarts after ``patience`` while work
        was left, see :class:`ImproveParameters`).
    failures
        Why chains in other processes failed (their outcomes are left out;
        the result is then not the one ``workers`` promises).
    stopped
        Whether ``should_stop`` ended the search before the budget.
    seconds
        Wall-clock time spent (for information only).
    """

    schedule: Schedule
    makespan: Fraction
    start_makespan: Fraction
    iterations: int
    evaluations: int
    operators: Mapping[str, OperatorStats]
    trace: tuple[tuple[int, Fraction], ...]
    work: int = 0
    chain: int = 0
    chains: int = 1
    rounds: int = 1
    failures: tuple[str, ...] = ()
    stopped: bool = False
    seconds: float = 0.0

    @property
    def improved(self) -> bool:
        """Whether the makespan went down."""
        return self.makespan < self.start_makespan


# ---------------------------------------------------------------------------
# exact timing (the exporter's dispatch, in integer milliseconds)
# ---------------------------------------------------------------------------

# An item of a route's timeline: (kind, advance, extra, dock).
#   kind 0: a run of the AUV's own actions; the AUV is ready ``advance`` ms later.
#   kind 1: a transmission (the channel is busy until the AUV is ready again).
#   kind 2: a refuel of ``advance`` ms served by the ASV at ``dock``, then the
#           undock (``extra`` ms including its separation).
_Item = tuple[int, int, int, str]
# A refuel as the dispatch served it, in ms: (AUV index, AUV ready, start, ASV free,
# dock released, dock); the AUV waited for the ASV or the dock when start > ready.
_Booking = tuple[int, int, int, int, int, str]


#: Work units an iteration costs per visit beyond its station programmes (the
#: destroy, the repair's insertion scan, the exact dispatch), twice that when
#: visits may move between AUVs; one unit is one state the station programme
#: expands.  Fitted by least squares on the 30 ALNS searches of the paper's
#: presets, 1 500 iterations each, on a 2-core machine: 15 microseconds per
#: state, 22 per visit and iteration (45 across AUVs); ``benchmarks/improve.py
#: --calibrate`` checks the resulting seconds per unit.
ITERATION_WORK = 1.5


def _ms(value: Fraction) -> int:
    """A duration as the exporter rounds it, in milliseconds."""
    return int(round_duration(value) / _GRID)


class _Clock:
    """Exact makespans of schedules, as :func:`export_schedule` (dispatch order) times them."""

    def __init__(self, instance: PlanningInstance) -> None:
        self.instance = instance
        mission = instance.mission
        self.asv_start = mission.asv.start if mission.asv is not None else None
        self.names = [a.name for a in instance.auvs]
        self.starts = {a.name: a.start for a in instance.auvs}
        self.undock = _ms(instance.undock_duration()) + _SEP_MS
        self._nav: dict[tuple[str, str, str], int] = {}
        self._visit: dict[tuple[str, int], int] = {}
        self._send: dict[tuple[str, bool, bool], int] = {}
        self._fill: dict[tuple[str, str, int, int], int] = {}
        self._refuel: dict[tuple[str, str, str], tuple[int, int]] = {}
        self._asv: dict[tuple[str | None, str], int] = {}

    def nav(self, auv: str, a: str, b: str) -> int:
        key = (auv, a, b)
        v = self._nav.get(key)
        if v is None:
            v = _ms(self.instance.nav_duration(auv, a, b)) + _SEP_MS
            self._nav[key] = v
        return v

    def visit(self, auv: str, group: int) -> int:
        key = (auv, group)
        v = self._visit.get(key)
        if v is None:
            option = self.instance.option(auv, group)
            assert option is not None
            v = sum(_ms(a.duration) + _SEP_MS for a in option.actions)
            self._visit[key] = v
        return v

    def send(self, auv: str, image: bool, sample: bool) -> int:
        key = (auv, image, sample)
        v = self._send.get(key)
        if v is None:
            actions = self.instance.send_actions(auv, image, sample)
            v = sum(_ms(a.duration) + _SEP_MS for a in actions)
            self._send[key] = v
        return v

    def fill(self, auv: str, step: Step) -> int:
        """A fill step's takes in ms."""
        key = (auv, step.waypoint, step.fill_image, step.fill_sample)
        v = self._fill.get(key)
        if v is None:
            actions = self.instance.fill_actions(auv, *key[1:])
            v = sum(_ms(a.duration) + _SEP_MS for a in actions)
            self._fill[key] = v
        return v

    def refuel(self, auv: str, frm: str, dock: str) -> tuple[int, int]:
        """``(sailing before, refuelling)`` in ms (sailing 0 unless the refuel sails first)."""
        key = (auv, frm, dock)
        v = self._refuel.get(key)
        if v is None:
            inst = self.instance
            if inst.refuel_sails_first(auv, frm, dock):
                v = (self.nav(auv, frm, dock), _ms(inst.refuel_duration(auv, dock, dock)))
            else:
                v = (0, _ms(inst.refuel_duration(auv, frm, dock)))
            self._refuel[key] = v
        return v

    def asv_sail(self, frm: str | None, dock: str) -> int:
        """ASV time from ``frm`` (``None``: its start) to being deployed at ``dock``."""
        key = (frm, dock)
        v = self._asv.get(key)
        if v is None:
            inst = self.instance
            origin = self.asv_start if frm is None else frm
            assert origin is not None
            if origin != dock:
                v = _ms(inst.asv_nav_duration(origin, dock)) + _SEP_MS
            else:
                w = inst.redeploy_waypoint(dock)
                v = (
                    _ms(inst.asv_nav_duration(dock, w))
                    + _ms(inst.asv_nav_duration(w, dock))
                    + 2 * _SEP_MS
                )
            self._asv[key] = v
        return v

    def items(self, auv: str, route: Sequence[Step]) -> list[_Item]:
        """The timeline of ``route`` (see ``_Item``)."""
        out: list[_Item] = []
        position = self.starts[auv]
        run = 0
        for step in route:
            if step.kind is StepKind.REFUEL:
                dock = step.waypoint
                sail, duration = self.refuel(auv, position, dock)
                run += sail
                if run:
                    out.append((0, run, 0, ""))
                    run = 0
                out.append((2, duration, self.undock, dock))
                position = dock
                continue
            if position != step.waypoint:
                run += self.nav(auv, position, step.waypoint)
                position = step.waypoint
            if step.kind is StepKind.GOAL:
                assert step.group is not None
                run += self.visit(auv, step.group)
            elif step.kind is StepKind.FILL:
                run += self.fill(auv, step)
            elif step.kind is StepKind.TRANSMIT:
                if run:
                    out.append((0, run, 0, ""))
                    run = 0
                out.append((1, self.send(auv, step.send_image, step.send_sample), 0, ""))
        if run:
            out.append((0, run, 0, ""))
        return out

    def dispatch(
        self, timelines: Sequence[list[_Item]], bookings: list[_Booking] | None = None
    ) -> tuple[int, list[int]]:
        """``(makespan, end per AUV)`` in ms of the timelines (in fleet order).

        With ``bookings``, each refuel is appended to it as ``(AUV index,
        AUV ready, start, ASV free, dock released, dock)`` (ms), in the ASV's
        order.
        """
        n = len(timelines)
        ready = [0] * n
        ptr = [0] * n
        tc_free = 0
        asv_free = 0
        asv_at: str | None = None
        release: dict[str, int] = {}
        names = self.names
        while True:
            blocked: list[int] = []
            for i in range(n):
                seq = timelines[i]
                p = ptr[i]
                r = ready[i]
                while p < len(seq) and seq[p][0] == 0:
                    r += seq[p][1]
                    p += 1
                ptr[i] = p
                ready[i] = r
                if p < len(seq):
                    blocked.append(i)
            if not blocked:
                break
            chosen = blocked[0]
            if len(blocked) > 1:
                best: tuple[int, str] | None = None
                for i in blocked:
                    kind, _, _, dock = timelines[i][ptr[i]]
                    if kind == 1:
                        start = max(ready[i], tc_free)
                    else:
                        start = max(
                            ready[i], asv_free + self.asv_sail(asv_at, dock), release.get(dock, 0)
                        )
                    key = (start, names[i])
                    if best is None or key < best:
                        best = key
                        chosen = i
            kind, advance, extra, dock = timelines[chosen][ptr[chosen]]
            if kind == 1:
                start = max(ready[chosen], tc_free)
                ready[chosen] = tc_free = start + advance
            else:
                arrival = asv_free + self.asv_sail(asv_at, dock)
                start = max(ready[chosen], arrival, release.get(dock, 0))
                waited = ready[chosen]
                asv_free = start + advance + _SEP_MS
                asv_at = dock
                ready[chosen] = release[dock] = start + advance + _SEP_MS + extra
                if bookings is not None:
                    bookings.append((chosen, waited, start, asv_free, ready[chosen], dock))
            ptr[chosen] += 1
        ends = [r - _SEP_MS if timelines[i] else 0 for i, r in enumerate(ready)]
        return max(ends, default=0), ends


def _transmits(route: Sequence[Step]) -> bool:
    """Whether ``route`` sends at the transmission centre."""
    return any(s.kind is StepKind.TRANSMIT for s in route)


def schedule_makespan_ms(instance: PlanningInstance, schedule: Schedule) -> int:
    """Makespan in milliseconds of ``schedule`` exported in dispatch order.

    The same number as ``export_schedule(instance, schedule, order="dispatch")
    .makespan * 1000``, without building the plan (the routes are not checked).
    """
    clock = _Clock(instance)
    timelines = [clock.items(a, schedule.routes.get(a, ())) for a in clock.names]
    return clock.dispatch(timelines)[0]


# ---------------------------------------------------------------------------
# one chain
# ---------------------------------------------------------------------------


@dataclass
class _Solution:
    orders: dict[str, tuple[int, ...]]
    routes: dict[str, tuple[Step, ...]]
    timelines: dict[str, list[_Item]]
    plans: dict[str, StationPlan | None]
    must: dict[str, bool]
    makespan: int
    ends: list[int]
    cost: float = 0.0
    bookings: tuple[_Booking, ...] = ()


@dataclass
class _Stats:
    used: int = 0
    accepted: int = 0
    improved: int = 0
    best: int = 0
    weight: float = 1.0
    score: float = 0.0
    uses: int = 0

    def frozen(self) -> OperatorStats:
        return OperatorStats(self.used, self.accepted, self.improved, self.best, self.weight)


@dataclass(frozen=True)
class _ChainOutcome:
    """What a chain hands back (picklable)."""

    routes: dict[str, tuple[Step, ...]] | None  # None: the start is the best
    makespan: int
    iterations: int
    evaluations: int
    operators: dict[str, OperatorStats]
    trace: tuple[tuple[int, int], ...]
    stopped: bool
    work: int = 0
    rounds: int = 1


class _Chain:
    """One ALNS run (see the module docstring)."""

    def __init__(
        self,
        instance: PlanningInstance,
        routes: Mapping[str, Sequence[Step]],
        start_makespan: int,
        allowed: Mapping[str, Collection[int]] | None,
        seed: int,
        params: ImproveParameters,
    ) -> None:
        self.instance = instance
        self.params = params
        self.rng = random.Random(seed)
        self.np_rng = np.random.default_rng(seed)
        self.names = [a.name for a in instance.auvs]
        self.clock = _Clock(instance)
        # the wide search for pure navigations only where the start needs them
        # (elsewhere it lets the search wander into routes with detours)
        wide = any(s.kind is StepKind.NAVIGATE for r in routes.values() for s in r)
        self.wide = wide
        # fills everywhere when asked, or when the start needs them
        fills = params.fills or any(s.kind is StepKind.FILL for r in routes.values() for s in r)
        self.planners = {
            a: RoutePlanner(instance, a, fallback=wide, fills=fills) for a in self.names
        }
        self.evaluations = 0
        self.work = 0
        self.cache: dict[
            tuple[str, tuple[int, ...], bool, AsvTimetable | None],
            tuple[tuple[Step, ...] | None, float],
        ]
        self.cache = {}
        self.verified: set[tuple[str, tuple[Step, ...]]] = set()
        self.seen: set[tuple[tuple[int, ...], ...]] = set()
        start_routes = {a: tuple(routes.get(a, ())) for a in self.names}
        orders = {
            a: tuple(s.group for s in r if s.group is not None) for a, r in start_routes.items()
        }
        # where each group may go: its start AUV, and the AUVs allowed it
        allowed_sets = {b: set(gs) for b, gs in allowed.items()} if allowed is not None else {}
        self.hosts: dict[int, tuple[str, ...]] = {}
        for a, order in orders.items():
            for g in order:
                self.hosts[g] = tuple(
                    b
                    for b in self.names
                    if b == a
                    or (g in allowed_sets.get(b, ()) and instance.option(b, g) is not None)
                )
        self._matrices(orders)
        across = any(len(h) > 1 for h in self.hosts.values())
        self.iteration_work = math.ceil(
            ITERATION_WORK * (2 if across else 1) * max(1, len(self.hosts))
        )
        needs = instance.needs_transmission
        first_sender = next(
            (a for a in self.names if _transmits(start_routes[a])),
            None,
        )
        must = {a: needs and a == first_sender for a in self.names}
        # the ASV's timetable for the station programme, with several AUVs
        self.timetables = (
            params.asv_timetable and instance.mission.asv is not None and len(self.names) > 1
        )
        self._asv_sail: dict[tuple[str | None, str], float] = {}
        timelines = {a: self.clock.items(a, start_routes[a]) for a in self.names}
        bookings: list[_Booking] | None = [] if self.timetables else None
        makespan, ends = self.clock.dispatch([timelines[a] for a in self.names], bookings)
        self.current = _Solution(
            orders=orders,
            routes=start_routes,
            timelines=timelines,
            plans=dict.fromkeys(self.names),
            must=must,
            makespan=makespan,
            ends=ends,
            bookings=tuple(bookings or ()),
        )
        self.current.cost = self._cost(makespan, ends)
        self.start = self.current
        for a in self.names:
            self.verified.add((a, start_routes[a]))
        self.seen.add(self._signature(orders))
        # the best so far: the start itself, at its own (exported) makespan
        self.best: _Solution | None = None
        self.best_key: tuple[int, float] = (start_makespan, -1.0)
        if makespan < start_makespan:  # dispatch beats the start's planned order
            self.best = self.current
            self.best_key = (makespan, self.current.cost)
        self.trace: list[tuple[int, int]] = [(0, self.best_key[0])]
        self.destroy = {name: _Stats() for name in DESTROY_OPERATORS}
        # the exact repair only where its station programmes are cheap: no
        # pure navigations, no moves between AUVs and short routes
        longest = max((len(o) for o in orders.values()), default=0)
        exact = not wide and not across and longest <= params.exact_max_visits
        self.repair = {name: _Stats() for name in REPAIR_OPERATORS if name != "exact" or exact}
        self.local = _Stats()
        self.descent = _Stats()
        self.visits = sum(len(o) for o in orders.values())

    # -- data ------------------------------------------------------------------

    def _matrices(self, orders: Mapping[str, tuple[int, ...]]) -> None:
        """Travel-time matrices per AUV over its start and the waypoints it may visit."""
        inst = self.instance
        groups = sorted(self.hosts)
        self.waypoint = {g: inst.groups[g].waypoint for g in groups}
        self.index: dict[str, dict[str, int]] = {}
        self.matrix: dict[str, np.ndarray] = {}
        self.service: dict[str, dict[int, float]] = {}
        for a in self.names:
            planner = self.planners[a]
            mine = [g for g in groups if a in self.hosts[g]]
            labels = [planner.start]
            stations = [*inst.mission.dock_waypoints]
            if inst.can_transmit(a) and inst.transmission_centre is not None:
                stations.append(inst.transmission_centre)
            for w in [*(self.waypoint[g] for g in mine), *stations]:
                if w not in labels:
                    labels.append(w)
            self.index[a] = {w: i for i, w in enumerate(labels)}
            self.matrix[a] = np.array(
                [[planner.travel_time(x, y) for y in labels] for x in labels], dtype=float
            )
            self.service[a] = {g: self.clock.visit(a, g) / 1000 for g in mine}
        # spatial relatedness between groups (exact distances as floats)
        self.group_list = groups
        self.group_pos = {g: i for i, g in enumerate(groups)}
        mission = inst.mission
        dist = np.full((len(groups), len(groups)), _INF)
        for i, g in enumerate(groups):
            for j, h in enumerate(groups):
                wg, wh = self.waypoint[g], self.waypoint[h]
                if wg == wh:
                    dist[i, j] = 0.0
                elif mission.has_distance(wg, wh):
                    dist[i, j] = float(inst.distance(wg, wh))
        self.distance = dist
        self.region: dict[int, str] = {}
        regions = {mission.waypoint(self.waypoint[g]).region for g in groups}
        for g in groups:
            w = self.waypoint[g]
            if len(regions) > 1:
                self.region[g] = f"region {mission.waypoint(w).region}"
            else:
                self.region[g] = f"dock {mission.refuel_dock(w)}"
        self.starts_at = {
            a: {
                g
                for g in groups
                if self.waypoint[g] == self.planners[a].start
                and (o := inst.option(a, g)) is not None
                and o.must_navigate_in
            }
            for a in self.names
        }

    def _signature(self, orders: Mapping[str, tuple[int, ...]]) -> tuple[tuple[int, ...], ...]:
        return tuple(orders[a] for a in self.names)

    def _cost(self, makespan: int, ends: Sequence[int]) -> float:
        if len(ends) <= 1:
            return float(makespan)
        return makespan + 0.1 * sum(ends) / len(ends)

    def _skeleton(self, a: str, removed: Collection[int]) -> list[tuple[int, int]]:
        """The current route of ``a`` without ``removed``, as ``(group or -1, waypoint index)``.

        Refuel and transmission steps stay as fixed nodes, so that insertion
        costs see where the AUV really is (the stations are re-planned later).
        """
        index = self.index[a]
        out: list[tuple[int, int]] = []
        for step in self.current.routes[a]:
            if step.group is None:
                w = index.get(step.waypoint)
                if w is not None:
                    out.append((-1, w))
            elif step.group not in removed:
                out.append((step.group, index[step.waypoint]))
        return out

    def _nodes(self, skeleton: Sequence[tuple[int, int]]) -> np.ndarray:
        return np.array([0, *(w for _, w in skeleton)], dtype=np.intp)

    # -- destroy ---------------------------------------------------------------

    def _removal_size(self) -> int:
        p = self.params
        top = max(p.min_remove, min(p.max_remove, int(p.max_remove_fraction * self.visits)))
        return min(self.visits, self.rng.randint(p.min_remove, top))

    def _visits(self, orders: Mapping[str, Sequence[int]]) -> list[tuple[str, int]]:
        return [(a, g) for a in self.names for g in orders[a]]

    def _destroy(self, name: str, q: int) -> set[int]:
        orders = self.current.orders
        visits = self._visits(orders)
        rng = self.rng
        if not visits:
            return set()
        if name == "random":
            return {g for _, g in rng.sample(visits, q)}
        if name == "worst":
            savings: list[float] = []
            owners: list[int] = []
            for a in self.names:
                skeleton = self._skeleton(a, ())
                if not skeleton:
                    continue
                nodes = self._nodes(skeleton)
                t = self.matrix[a]
                s = t[nodes[:-1], nodes[1:]].copy()
                s[:-1] += t[nodes[1:-1], nodes[2:]] - t[nodes[:-2], nodes[2:]]
                for (g, _), saving in zip(skeleton, s.tolist(), strict=True):
                    if g >= 0:
                        savings.append(saving)
                        owners.append(g)
            ranked = [owners[i] for i in np.argsort(-np.array(savings), kind="stable")]
            return self._biased_pick(ranked, q, self.params.worst_power)
        if name == "related":
            _, seed = rng.choice(visits)
            row = self.distance[self.group_pos[seed]]
            others = [g for _, g in visits if g != seed]
            others.sort(key=lambda g: (row[self.group_pos[g]], g))
            return {seed} | self._biased_pick(others, q - 1, self.params.related_power)
        # operators on one route
        routes = [a for a in self.names if orders[a]]
        weights = [len(orders[a]) for a in routes]
        a = rng.choices(routes, weights=weights)[0]
        order = orders[a]
        n = len(order)
        q = min(q, n)
        if name == "segment":
            i = rng.randrange(n - q + 1)
            return set(order[i : i + q])
        if name == "refuel":
            route = self.current.routes[a]
            marks = []  # visits before each refuel
            k = 0
            for step in route:
                if step.kind is StepKind.GOAL:
                    k += 1
                elif step.kind is StepKind.REFUEL:
                    marks.append(k)
            if not marks:
                i = rng.randrange(n - q + 1)
            else:
                centre = rng.choice(marks)
                i = min(max(0, centre - q // 2), n - q)
            return set(order[i : i + q])
        # area: a run of the visits of one region (or dock) of the route
        seed = rng.choice(order)
        members = [g for g in order if self.region[g] == self.region[seed]]
        cap = max(q, self.params.max_remove)
        if len(members) > cap:
            i = min(max(0, members.index(seed) - cap // 2), len(members) - cap)
            members = members[i : i + cap]
        return set(members)

    def _biased_pick(self, ranked: list[int], q: int, power: float) -> set[int]:
        """``q`` of ``ranked``, the first ones most likely (``floor(len * u**power)``)."""
        left = list(ranked)
        out: set[int] = set()
        while left and len(out) < q:
            i = int(len(left) * self.rng.random() ** power)
            out.add(left.pop(min(i, len(left) - 1)))
        return out

    # -- repair ----------------------------------------------------------------

    def _repair(self, name: str, removed: Collection[int]) -> dict[str, tuple[int, ...]]:
        """Reinsert ``removed`` into the current routes (see "Repair operators")."""
        skeletons = {a: self._skeleton(a, removed) for a in self.names}
        node_arrays = {a: self._nodes(skeletons[a]) for a in self.names}
        multi = len(self.names) > 1
        length: dict[str, float] = {}
        if multi:
            cur = self.current
            for i, a in enumerate(self.names):
                full = self._travel(a, self._skeleton(a, ()))
                gone = sum(self.service[a][g] for g in cur.orders[a] if g in removed)
                length[a] = cur.ends[i] / 1000 - full + self._travel(a, skeletons[a]) - gone
        noise = self.params.noise if name == "greedy-noise" else 0.0
        names = self.names

        def options(g: int, best: int = 1) -> list[tuple[float, int, int]]:
            """Cost, AUV (position in the fleet) and skeleton position of the
            ``best`` cheapest insertions of ``g`` per AUV (the two best for
            regret), cheapest first."""
            out: list[tuple[float, int, int]] = []
            top = max(length.values()) if multi else 0.0
            for a in self.hosts[g]:
                skeleton = skeletons[a]
                nodes = node_arrays[a]
                v = self.index[a][self.waypoint[g]]
                t = self.matrix[a]
                d = t[nodes, v].copy()
                if skeleton:
                    d[:-1] += t[v, nodes[1:]] - t[nodes[:-1], nodes[1:]]
                if g in self.starts_at[a]:
                    d[0] = _INF  # exploring needs navigating into the waypoint first
                cost = d
                if multi:
                    lengthen = np.maximum(0.0, length[a] + d + self.service[a][g] - top)
                    cost = self.params.travel_weight * d + lengthen
                if noise:
                    cost = cost * (1.0 + noise * self.np_rng.uniform(-1.0, 1.0, len(cost)))
                k = names.index(a)
                if best > 1:
                    for j in np.argsort(cost, kind="stable")[:best].tolist():
                        out.append((float(cost[j]), k, j))
                    continue
                j = int(np.argmin(cost))
                out.append((float(cost[j]), k, j))
                if name == "regret" and len(cost) > 1:
                    cost[j] = _INF
                    j2 = int(np.argmin(cost))
                    out.append((float(cost[j2]), k, j2))
            out.sort()
            return out

        def insert(g: int, k: int, j: int) -> None:
            a = names[k]
            v = self.index[a][self.waypoint[g]]
            nodes = node_arrays[a]
            if multi:
                t = self.matrix[a]
                added = t[nodes[j], v]
                if j + 1 < len(nodes):
                    added += t[v, nodes[j + 1]] - t[nodes[j], nodes[j + 1]]
                length[a] += float(added) + self.service[a][g]
            skeletons[a].insert(j, (g, v))
            node_arrays[a] = np.insert(nodes, j + 1, v)

        # the removed visits in route order, then shuffled for the greedy repairs
        left = [g for a in names for g in self.current.orders[a] if g in removed]
        if name == "regret":
            while left:
                best: tuple[float, float, int, int, int] | None = None
                for g in left:
                    opts = options(g)
                    regret = (opts[1][0] - opts[0][0]) if len(opts) > 1 else _INF
                    key = (-regret, opts[0][0], g, opts[0][1], opts[0][2])
                    if best is None or key < best:
                        best = key
                assert best is not None
                _, _, g, k, j = best
                insert(g, k, j)
                left.remove(g)
        elif name == "exact":
            self.rng.shuffle(left)
            for g in left:
                chosen: tuple[tuple[float, float], int, int] | None = None
                for _, k, j in options(g, self.params.exact_positions):
                    a = names[k]
                    groups = [h for h, _ in skeletons[a] if h >= 0]
                    groups.insert(sum(1 for h, _ in skeletons[a][:j] if h >= 0), g)
                    steps, estimate, _ = self._plan(a, tuple(groups), self.current.must[a])
                    if steps is None:
                        continue
                    rank = (estimate, 0.0)
                    if multi:
                        others = max((length[b] for b in names if b != a), default=0.0)
                        rank = (max(estimate, others), estimate)
                    if chosen is None or rank < chosen[0]:
                        chosen = (rank, k, j)
                if chosen is None:  # no position the programme serves: the cheapest
                    _, k, j = options(g)[0]
                else:
                    _, k, j = chosen
                insert(g, k, j)
        else:
            self.rng.shuffle(left)
            for g in left:
                _, k, j = options(g)[0]
                insert(g, k, j)
        return {a: tuple(g for g, _ in skeletons[a] if g >= 0) for a in names}

    def _travel(self, a: str, skeleton: Sequence[tuple[int, int]]) -> float:
        if not skeleton:
            return 0.0
        nodes = self._nodes(skeleton)
        return float(self.matrix[a][nodes[:-1], nodes[1:]].sum())

    # -- evaluation ------------------------------------------------------------

    def _sail(self, frm: str | None, dock: str) -> float:
        """The ASV's seconds from ``frm`` to being deployed at ``dock`` (as the dispatch)."""
        key = (frm, dock)
        v = self._asv_sail.get(key)
        if v is None:
            v = self._asv_sail[key] = self.clock.asv_sail(frm, dock) / 1000
        return v

    def _timetable(self, a: str) -> AsvTimetable | None:
        """The other AUVs' bookings of the ASV in the current solution (``None``: none)."""
        if not self.timetables:
            return None
        i = self.names.index(a)
        bookings = tuple(
            (start / 1000, free / 1000, release / 1000, dock)
            for j, _, start, free, release, dock in self.current.bookings
            if j != i
        )
        if not bookings:
            return None
        return AsvTimetable(bookings, self._sail, self.clock.undock / 1000)

    def _plan(
        self,
        a: str,
        order: tuple[int, ...],
        must: bool,
        timetable: AsvTimetable | None = None,
        resume: StationPlan | None = None,
    ) -> tuple[tuple[Step, ...] | None, float, StationPlan | None]:
        """The route of ``order`` by the station programme (cached), resuming from
        ``resume`` (a plan of the same order) or the current solution's plan."""
        key = (a, order, must, timetable)
        hit = self.cache.get(key)
        if hit is not None:
            return hit[0], hit[1], None
        if resume is None:
            resume = self.current.plans[a]
        shared = 0
        for x, y in zip(resume.groups if resume is not None else (), order, strict=False):
            if x != y:
                break
            shared += 1
        # around a timetable, no wider search for pure navigations (without
        # resume layers it costs many times the plain programme)
        plan = self.planners[a].stations(
            order,
            must,
            resume=resume,
            shared=shared,
            asv=timetable,
            fallback=False if timetable is not None else None,
        )
        self.evaluations += 1
        self.work += plan.work
        if len(self.cache) >= self.params.cache_size:
            self.cache.pop(next(iter(self.cache)))
        self.cache[key] = (plan.steps, plan.estimate)
        return plan.steps, plan.estimate, plan

    def _evaluate(self, orders: Mapping[str, tuple[int, ...]]) -> _Solution | None:
        cur = self.current
        changed = [a for a in self.names if orders[a] != cur.orders[a]]
        if not changed:
            return None
        must = dict(cur.must)
        routes = dict(cur.routes)
        plans = dict(cur.plans)
        for a in changed:
            steps, _, plan = self._plan(a, orders[a], must[a])
            if steps is None and must[a]:
                steps, _, plan = self._plan(a, orders[a], False)
                must[a] = False
            if steps is None:
                return None
            routes[a] = steps
            plans[a] = plan
        if self.instance.needs_transmission and not any(_transmits(routes[a]) for a in self.names):
            chosen: tuple[float, str, tuple[Step, ...], StationPlan | None] | None = None
            for a in changed:
                if not self.instance.can_transmit(a):
                    continue
                steps, estimate, plan = self._plan(a, orders[a], True)
                if steps is not None and (chosen is None or estimate < chosen[0]):
                    chosen = (estimate, a, steps, plan)
            if chosen is None:
                return None
            _, a, steps, plan = chosen
            routes[a], plans[a], must[a] = steps, plan, True
        out = self._dispatched(orders, routes, plans, must, changed)
        if self.timetables and any(b[2] > b[1] for b in out.bookings):
            # a refuel waited for the ASV: the changed routes again, each with
            # its refuels planned around the other AUVs' bookings (the plain
            # plans stay the ones later orders resume from)
            routes = dict(routes)
            replanned = False
            for a in changed:
                timetable = self._timetable(a)
                if timetable is None:
                    continue
                steps, _, _ = self._plan(a, orders[a], must[a], timetable, plans[a])
                if steps is not None and steps != routes[a]:
                    routes[a] = steps
                    replanned = True
            if replanned:
                other = self._dispatched(orders, routes, plans, must, changed)
                if (other.makespan, other.cost) < (out.makespan, out.cost):
                    out = other
        return out

    def _dispatched(
        self,
        orders: Mapping[str, tuple[int, ...]],
        routes: dict[str, tuple[Step, ...]],
        plans: dict[str, StationPlan | None],
        must: dict[str, bool],
        changed: Sequence[str],
    ) -> _Solution:
        """The solution of ``routes``, timed by the exact dispatch."""
        timelines = dict(self.current.timelines)
        for a in changed:
            timelines[a] = self.clock.items(a, routes[a])
        bookings: list[_Booking] | None = [] if self.timetables else None
        makespan, ends = self.clock.dispatch([timelines[a] for a in self.names], bookings)
        out = _Solution(
            dict(orders), routes, timelines, plans, must, makespan, ends,
            bookings=tuple(bookings or ()),
        )  # fmt: skip
        out.cost = self._cost(makespan, ends)
        return out

    def _exact(self, solution: _Solution) -> bool:
        """Whether every route of ``solution`` passes the exact route rules."""
        for a in self.names:
            key = (a, solution.routes[a])
            if key in self.verified:
                continue
            if not evaluate_route(self.instance, a, solution.routes[a]).feasible:
                return False
            self.verified.add(key)
        return True

    def _offer(self, candidate: _Solution, temperature: float, iteration: int) -> tuple[int, bool]:
        """Accept or reject ``candidate``: ``(score index or -1, new best)``."""
        signature = self._signature(candidate.orders)
        fresh = signature not in self.seen
        self.seen.add(signature)
        key = (candidate.makespan, candidate.cost)
        if key < self.best_key:
            if not self._exact(candidate):
                return -1, False
            self.best = candidate
            self.best_key = key
            self.current = candidate
            self.trace.append((iteration, candidate.makespan))
            return 0, True
        delta = candidate.cost - self.current.cost
        if delta < 0:
            self.current = candidate
            return (1 if fresh else -2), False
        if delta == 0 or (temperature > 0 and self.rng.random() < math.exp(-delta / temperature)):
            self.current = candidate
            return (2 if fresh else -2), False
        return -1, False

    # -- the loop ----------------------------------------------------------------

    def _draw(self, stats: Mapping[str, _Stats]) -> str:
        names = list(stats)
        return self.rng.choices(names, weights=[stats[n].weight for n in names])[0]

    def _adapt(self) -> None:
        r = self.params.reaction
        for table in (self.destroy, self.repair):
            for s in table.values():
                if s.uses:
                    s.weight = max(0.05, s.weight * (1 - r) + r * s.score / s.uses)
                s.score = 0.0
                s.uses = 0

    def run(
        self,
        iterations: int,
        should_stop: Callable[[], bool] | None,
        on_best: Callable[[int, int], None] | None = None,
    ) -> _ChainOutcome:
        p = self.params
        if self.timetables and self.visits:
            self._coordinate()
        if self.visits and p.hand_send:
            self._hand_send()
        base = float(self.best_key[0])
        t0 = p.start_temperature * base / math.log(2)
        t1 = p.end_temperature * base / math.log(2)
        done = 0
        stopped = False
        cycle = max(1, p.cycle)
        target_ms = None if p.target is None else math.floor(p.target * 1000)
        for it in range(iterations):
            if should_stop is not None and should_stop():
                stopped = True
                break
            if target_ms is not None and self.best_key[0] <= target_ms:
                break  # nothing shorter exists
            if p.patience is not None and self.trace and it - self.trace[-1][0] >= p.patience:
                break  # no new best for `patience` iterations
            if p.max_work is not None and self.work >= p.max_work:
                break  # the work budget is spent
            done = it + 1
            self.work += self.iteration_work
            if self.visits == 0:
                continue
            phase = it % cycle
            if phase == 0 and it > 0:  # a new cooling cycle starts from the best
                self.current = self.best if self.best is not None else self.start
            frac = phase / max(1, cycle - 1)
            temperature = t0 * (t1 / t0) ** frac if t0 > 0 else 0.0
            dname = self._draw(self.destroy)
            rname = self._draw(self.repair)
            removed = self._destroy(dname, self._removal_size())
            candidate = self._evaluate(self._repair(rname, removed))
            d, r = self.destroy[dname], self.repair[rname]
            d.used += 1
            r.used += 1
            d.uses += 1
            r.uses += 1
            if candidate is not None:
                previous = self.current.cost
                before = self.current.orders
                outcome, new_best = self._offer(candidate, temperature, done)
                if new_best and on_best is not None:
                    on_best(done, self.best_key[0])
                if outcome != -1:
                    for s in (d, r):
                        s.accepted += 1
                        if candidate.cost < previous:
                            s.improved += 1
                        if new_best:
                            s.best += 1
                        if outcome >= 0:
                            s.score += p.scores[outcome]
                if new_best and p.local_search:
                    moved = [a for a in self.names if candidate.orders[a] != before[a]]
                    self._local_search(done, moved)
            if done % p.segment == 0:
                self._adapt()
        routes = None if self.best is None else dict(self.best.routes)
        operators = {f"destroy:{k}": v.frozen() for k, v in self.destroy.items()}
        operators.update({f"repair:{k}": v.frozen() for k, v in self.repair.items()})
        operators["local-search"] = self.local.frozen()
        operators["descent"] = self.descent.frozen()
        return _ChainOutcome(
            routes=routes,
            makespan=self.best_key[0],
            iterations=done,
            evaluations=self.evaluations,
            operators=operators,
            trace=tuple(self.trace),
            stopped=stopped,
            work=self.work,
        )

    def _coordinate(self) -> None:
        """Each route of the start again, in fleet order, with its refuels planned
        around the other AUVs' bookings of the ASV; kept when the dispatch
        is shorter (see "ASV timetable" in the module docstring)."""
        for a in self.names:
            cur = self.current
            timetable = self._timetable(a)
            if timetable is None or not cur.orders[a]:
                continue
            steps, _, _ = self._plan(a, cur.orders[a], cur.must[a], timetable, cur.plans[a])
            if steps is None or steps == cur.routes[a]:
                continue
            candidate = self._dispatched(
                cur.orders, {**cur.routes, a: steps}, dict(cur.plans), dict(cur.must), [a]
            )
            if candidate.cost < cur.cost:
                self._offer(candidate, 0.0, 0)

    def _hand_send(self) -> None:
        """The data goal's send by each other AUV in turn, where only one AUV
        sends; the first that shortens the plan is kept (the search keeps
        which AUV sends, see "Sender" in the module docstring)."""
        cur = self.current
        sending = [a for a in self.names if _transmits(cur.routes[a])]
        if len(sending) != 1 or not cur.must[sending[0]]:
            return
        a = sending[0]
        for b in self.names:
            if b == a or not cur.orders[b] or not self.instance.can_transmit(b):
                continue
            must = {**cur.must, a: False, b: True}
            routes, plans = dict(cur.routes), dict(cur.plans)
            filling: RoutePlanner | None = None  # b's planner with fills, where needed
            for c in (a, b):
                steps, _, plan = self._plan(c, cur.orders[c], must[c])
                if steps is None and c == b and not self.planners[b].fills:
                    # b's visits may fill no store exactly: a fill lets it send
                    filling = RoutePlanner(self.instance, b, fallback=self.wide, fills=True)
                    plan = filling.stations(cur.orders[b], True)
                    self.evaluations += 1
                    self.work += plan.work
                    steps = plan.steps
                if steps is None:
                    break
                routes[c], plans[c] = steps, plan
            else:
                candidate = self._dispatched(cur.orders, routes, plans, must, [a, b])
                if (candidate.makespan, candidate.cost) < (cur.makespan, cur.cost):
                    outcome, _ = self._offer(candidate, 0.0, 0)
                    if outcome != -1 and filling is not None:
                        # b's route has a fill: its orders are planned with fills on
                        self.planners[b] = filling
                        self.cache = {k: v for k, v in self.cache.items() if k[0] != b}
                    return

    def _local_search(self, iteration: int, auvs: list[str]) -> None:
        """2-opt / or-opt on travel times of the best's routes, evaluated exactly."""
        orders = dict(self.current.orders)
        changed = False
        for a in auvs:
            better = tuple(self.planners[a].improve_order(orders[a]))
            if better != orders[a]:
                orders[a] = better
                changed = True
        if not changed:
            return
        self.local.used += 1
        candidate = self._evaluate(orders)
        if candidate is None:
            return
        _, new_best = self._offer(candidate, 0.0, iteration)
        if new_best:
            self.local.accepted += 1
            self.local.improved += 1
            self.local.best += 1

    def _relocations(self, a: str, i: int) -> list[tuple[str, int]]:
        """Where the descent tries the visit at position ``i`` of ``a``'s order:
        ``(AUV, position in its order without the visit)``, nearest first."""
        w = self.params.descent_window
        order = self.current.orders[a]
        g = order[i]
        out = [
            (a, j)
            for d in range(1, w + 1)
            for j in (i - d, i + d)
            if 0 <= j < len(order)  # the gaps of the order without the visit
        ]
        for b in self.hosts[g]:
            if b == a:
                continue
            other = self.current.orders[b]
            if not other:
                out.append((b, 0))
                continue
            index, matrix = self.index[b], self.matrix[b]
            here = index[self.waypoint[g]]
            near = min(
                range(len(other)), key=lambda k: matrix[index[self.waypoint[other[k]]], here]
            )
            lo, hi = max(0, near - w // 2), min(len(other), near + w // 2 + 1)
            out.extend((b, j) for j in range(lo, hi + 1))
        return out

    def descend(
        self,
        max_work: int,
        should_stop: Callable[[], bool] | None,
        on_best: Callable[[int, int], None] | None,
        iteration: int,
    ) -> bool:
        """First-improvement relocation descent from the best solution (see
        "Descent" in the module docstring); whether ``should_stop`` ended it."""
        stats = self.descent
        target_ms = None if self.params.target is None else math.floor(self.params.target * 1000)
        self.current = self.best if self.best is not None else self.start
        moved = True
        while moved:
            moved = False
            # the AUV whose route ends last first: only its moves can shorten
            # the plan at once (ties in fleet order)
            ends = dict(zip(self.names, self.current.ends, strict=True))
            for a in sorted(self.names, key=lambda name: -ends[name]):
                i = 0
                while i < len(self.current.orders[a]):
                    cur = self.current
                    order = cur.orders[a]
                    g = order[i]
                    rest = order[:i] + order[i + 1 :]
                    for b, j in self._relocations(a, i):
                        if should_stop is not None and should_stop():
                            return True
                        if self.work >= max_work:
                            return False
                        if target_ms is not None and self.best_key[0] <= target_ms:
                            return False
                        orders = dict(cur.orders)
                        if b == a:
                            orders[a] = (*rest[:j], g, *rest[j:])
                        else:
                            orders[a] = rest
                            orders[b] = (*cur.orders[b][:j], g, *cur.orders[b][j:])
                        stats.used += 1
                        candidate = self._evaluate(orders)
                        if candidate is None or (candidate.makespan, candidate.cost) >= (
                            cur.makespan,
                            cur.cost,
                        ):
                            continue
                        if not self._exact(candidate):
                            continue
                        stats.accepted += 1
                        stats.improved += 1
                        self.current = candidate
                        key = (candidate.makespan, candidate.cost)
                        if key < self.best_key:
                            stats.best += 1
                            self.best = candidate
                            self.best_key = key
                            self.trace.append((iteration, candidate.makespan))
                            if on_best is not None:
                                on_best(iteration, candidate.makespan)
                        moved = True
                        break
                    i += 1
        return False


# ---------------------------------------------------------------------------
# processes
# ---------------------------------------------------------------------------


def _mission_fields(mission: Mission) -> dict[str, Any]:
    """The mission's fields, read-only mappings as dicts (so that they pickle)."""
    out: dict[str, Any] = {}
    for f in fields(mission):
        value = getattr(mission, f.name)
        if isinstance(value, MappingProxyType):
            value = dict(value)
        out[f.name] = value
    return out


def run_chain(
    *,
    mission: dict[str, Any],
    routes: dict[str, tuple[Step, ...]],
    start_makespan: int,
    allowed: dict[str, tuple[int, ...]] | None,
    seed: int,
    params: ImproveParameters,
    iterations: int,
    energy: tuple[str, Fraction],
    should_stop: Callable[[], bool] | None,
) -> _ChainOutcome:
    """One chain from picklable arguments (what :mod:`cpfleet.planning.chain_process` runs).

    The mission comes as its fields and the energy model as ``(name,
    margin)``, since a :class:`~cpfleet.planning.instance.PlanningInstance`
    does not pickle; it is compiled again here.
    """
    instance = compile_instance(Mission(**mission), *energy)
    return _run_rounds(instance, routes, start_makespan, allowed, seed, params, iterations,
                       should_stop)  # fmt: skip


def _spawned_seed(entropy: list[int]) -> int:
    """A 64-bit seed drawn by :class:`numpy.random.SeedSequence` from ``entropy``."""
    state = np.random.SeedSequence(entropy).generate_state(2)
    return int(state[0]) << 32 | int(state[1])


def _chain_seed(seed: int, chain: int) -> int:
    return seed if chain == 0 else _spawned_seed([seed & 0xFFFFFFFF, chain])


#: A chain restarts (another round) only while this share of its work is left.
_RESTART_SHARE = 0.1


def _round_seed(seed: int, round_: int) -> int:
    return seed if round_ == 0 else _spawned_seed([seed & 0xFFFFFFFFFFFFFFFF, 0x5EED, round_])


def _run_rounds(
    instance: PlanningInstance,
    routes: Mapping[str, Sequence[Step]],
    start_makespan: int,
    allowed: Mapping[str, Collection[int]] | None,
    seed: int,
    params: ImproveParameters,
    iterations: int,
    should_stop: Callable[[], bool] | None,
    on_best: Callable[[int, int], None] | None = None,
) -> _ChainOutcome:
    """One chain's search: rounds of ALNS from the start schedule until the work is spent.

    Round 0 is the chain with ``seed``.  A round that ends by ``patience``
    (not by the work budget, the target, ``should_stop`` or the iteration
    count) while at least :data:`_RESTART_SHARE` of the work is left starts another from the
    start schedule with a seed derived from ``(seed, round)`` and the work
    left, so that the budget is spent on independent restarts rather than
    left over.  The outcome is the best round's (ties to the earliest), with
    the iterations, evaluations, work and operator counts of all rounds (the
    weights are the last round's) and a trace of the
    chain's new bests over its cumulated iterations; ``on_best`` hears only
    those.

    With ``max_work`` and ``descent_share > 0`` the rounds have ``1 -
    descent_share`` of the work, and the relocation descent from the best
    round's best solution what they leave; it is skipped when
    ``should_stop`` ended a round or the best reached ``target``.
    """
    # the whole work when a descent follows the rounds (None: no descent)
    total = params.max_work if params.descent_share > 0 else None
    if total is not None:
        params = replace(params, max_work=total - math.floor(total * params.descent_share))
    done = evaluations = work = 0
    best: _ChainOutcome | None = None
    best_chain: _Chain | None = None
    trace: list[tuple[int, int]] = []
    operators: dict[str, OperatorStats] = {}
    round_ = 0
    while True:
        offset = done
        floor_now = [start_makespan if best is None else best.makespan]

        def heard(
            iteration: int, makespan: int, offset: int = offset, floor_now: list[int] = floor_now
        ) -> None:
            if makespan < floor_now[0]:  # a new best of the chain, not only of the round
                floor_now[0] = makespan
                assert on_best is not None
                on_best(offset + iteration, makespan)

        left = None if params.max_work is None else params.max_work - work
        chain = _Chain(
            instance, routes, start_makespan, allowed, _round_seed(seed, round_),
            replace(params, max_work=left),
        )  # fmt: skip
        outcome = chain.run(iterations - done, should_stop, heard if on_best else None)
        done += outcome.iterations
        evaluations += outcome.evaluations
        work += outcome.work
        for name, stats in outcome.operators.items():
            before = operators.get(name, OperatorStats())
            operators[name] = OperatorStats(
                before.used + stats.used,
                before.accepted + stats.accepted,
                before.improved + stats.improved,
                before.best + stats.best,
                stats.weight,
            )
        for it, makespan in outcome.trace:
            if not trace or makespan < trace[-1][1]:
                trace.append((offset + it, makespan))
        if best is None or outcome.makespan < best.makespan:
            best = outcome
            best_chain = chain
        patience_ended = (
            params.patience is not None
            and outcome.iterations < iterations - offset
            and not outcome.stopped
            and (left is None or outcome.work < left)
            and (params.target is None or best.makespan > math.floor(params.target * 1000))
        )
        if (
            not patience_ended
            or params.max_work is None
            or params.max_work - work < params.max_work * _RESTART_SHARE
            or done >= iterations
        ):
            break
        round_ += 1
    stopped = outcome.stopped
    reached = params.target is not None and best.makespan <= math.floor(params.target * 1000)
    if (
        total is not None
        and best_chain is not None
        and best_chain.visits
        and not (stopped or reached)
    ):
        before_work, before_evaluations = best_chain.work, best_chain.evaluations
        limit = before_work + max(0, total - work)
        descent_floor = best.makespan

        def descent_best(iteration: int, makespan: int) -> None:
            nonlocal descent_floor
            if makespan < descent_floor:
                descent_floor = makespan
                trace.append((iteration, makespan))
                if on_best is not None:
                    on_best(iteration, makespan)

        stopped = best_chain.descend(limit, should_stop, descent_best, done)
        work += best_chain.work - before_work
        evaluations += best_chain.evaluations - before_evaluations
        operators["descent"] = best_chain.descent.frozen()
        if best_chain.best is not None and best_chain.best_key[0] < best.makespan:
            best = replace(
                best, routes=dict(best_chain.best.routes), makespan=best_chain.best_key[0]
            )
    return replace(
        best,
        iterations=done,
        evaluations=evaluations,
        operators=operators,
        trace=tuple(trace),
        stopped=stopped,
        work=work,
        rounds=round_ + 1,
    )


class _ChainProcess:
    """A chain in a fresh interpreter (:mod:`cpfleet.planning.chain_process`)."""

    def __init__(self, index: int, arguments: dict[str, Any]) -> None:
        self.index = index
        # files, not pipes, so that nothing can block; closed by close()
        self.out = tempfile.TemporaryFile()  # noqa: SIM115
        self.err = tempfile.TemporaryFile()  # noqa: SIM115
        env = dict(os.environ)
        # the child imports the very cpfleet this process runs
        here = str(Path(__file__).resolve().parents[2])
        env["PYTHONPATH"] = os.pathsep.join(p for p in (here, env.get("PYTHONPATH")) if p)
        self.process = subprocess.Popen(
            [sys.executable, "-m", "cpfleet.planning.chain_process"],
            stdin=subprocess.PIPE,
            stdout=self.out,
            stderr=self.err,
            env=env,
            start_new_session=True,  # Ctrl-C reaches this process only; it stops the child
        )
        payload = pickle.dumps(arguments, protocol=pickle.HIGHEST_PROTOCOL)
        stdin = self.process.stdin
        assert stdin is not None
        self.stopped = False
        try:
            stdin.write(len(payload).to_bytes(8, "big") + payload)
            stdin.flush()
        except OSError:  # the process ended at once: outcome() says why
            self.stopped = True

    def stop(self) -> None:
        """Ask the chain to return its best so far (closing its stdin)."""
        if not self.stopped:
            self.stopped = True
            stdin = self.process.stdin
            assert stdin is not None
            with contextlib.suppress(OSError):  # the child may have ended
                stdin.close()

    def done(self) -> bool:
        return self.process.poll() is not None

    def outcome(self) -> _ChainOutcome:
        """The chain's outcome, once it has ended.

        Raises
        ------
        RuntimeError
            When the process failed (with the end of its stderr).
        """
        code = self.process.wait()
        self.stop()
        self.out.seek(0)
        data = self.out.read()
        if code == 0 and data:
            outcome: _ChainOutcome = pickle.loads(data)
            return outcome
        self.err.seek(0)
        tail = self.err.read().decode(errors="replace").strip().splitlines()[-5:]
        raise RuntimeError(
            f"improvement chain {self.index} failed (exit status {code}): "
            + (" / ".join(tail) or "no output")
        )

    def close(self) -> None:
        self.stop()
        if self.process.poll() is None:
            self.process.kill()
            self.process.wait()
        self.out.close()
        self.err.close()


def _run_chains(
    instance: PlanningInstance,
    routes: dict[str, tuple[Step, ...]],
    start_makespan: int,
    allowed: dict[str, tuple[int, ...]] | None,
    seed: int,
    params: ImproveParameters,
    iterations: int,
    workers: int,
    should_stop: Callable[[], bool] | None,
    on_best: Callable[[int, int], None] | None = None,
    odd_start: tuple[dict[str, tuple[Step, ...]], int] | None = None,
) -> tuple[list[_ChainOutcome], list[str]]:
    """Chain 0 in this process (it reports its new bests to ``on_best``), the
    others in ``workers - 1`` processes; every chain stops when ``should_stop``
    returns true.  The odd chains plan with fills; with ``descent_share=1``
    (the descent alone) only chain 0 descends, the others run the
    destroy-repair search from the same start in the same work.  With
    ``odd_start`` (routes, makespan) the odd chains start from it.  The
    outcomes of the chains that ran (chain 0 first), and why any other failed."""
    arguments = {
        "mission": _mission_fields(instance.mission),
        "routes": routes,
        "start_makespan": start_makespan,
        "allowed": allowed,
        "params": params,
        "iterations": iterations,
        "energy": (instance.energy_model.value, instance.energy_margin),
    }
    children: list[_ChainProcess] = []
    try:
        for i in range(1, workers):
            # a portfolio: the odd chains plan with fills, the even ones without
            chain = {**arguments, "seed": _chain_seed(seed, i)}
            chain_params = params
            if i % 2 == 1:
                chain_params = replace(chain_params, fills=True)
                if odd_start is not None:
                    chain["routes"], chain["start_makespan"] = odd_start
            if params.descent_share >= 1:
                # the descent draws nothing at random, so another would repeat
                # chain 0's: the other chains search from the same start instead
                chain_params = replace(chain_params, descent_share=0.0)
            chain["params"] = chain_params
            children.append(_ChainProcess(i, chain))

        def stop_here() -> bool:
            return should_stop is not None and should_stop()

        outcomes = [
            _run_rounds(
                instance,
                routes,
                start_makespan,
                allowed,
                seed,
                params,
                iterations,
                stop_here,
                on_best,
            )
        ]
        while not all(child.done() for child in children):
            if should_stop is not None and should_stop():
                for child in children:
                    child.stop()
            time.sleep(0.02)
        failures: list[str] = []
        for i, child in enumerate(children, start=1):
            try:
                outcome = child.outcome()
            except RuntimeError as exc:
                failures.append(str(exc))
                continue
            if odd_start is not None and i % 2 == 1 and outcome.routes is None:
                outcome = replace(outcome, routes=odd_start[0])  # its start is its best
            outcomes.append(outcome)
        return outcomes, failures
    finally:  # e.g. KeyboardInterrupt: the children end at once
        for child in children:
            child.close()


# ---------------------------------------------------------------------------
# entry point
# ---------------------------------------------------------------------------


def _start_of(
    instance: PlanningInstance, schedule: Schedule, names: Sequence[str]
) -> tuple[dict[str, tuple[Step, ...]], Fraction]:
    """A chain's start: ``schedule``'s routes per AUV and its exported makespan."""
    makespan = export_schedule(instance, schedule).makespan
    return {a: tuple(schedule.routes.get(a, ())) for a in names}, makespan


def improve_schedule(
    instance: PlanningInstance,
    schedule: Schedule,
    *,
    allowed: Mapping[str, Collection[int]] | None = None,
    seed: int = 0,
    iterations: int = 1000,
    workers: int = 1,
    should_stop: Callable[[], bool] | None = None,
    params: ImproveParameters | None = None,
    progress: Callable[[int, Fraction], None] | None = None,
    odd_start: Schedule | None = None,
) -> ImproveResult:
    """Improve ``schedule`` by adaptive large-neighbourhood search (see the module docstring).

    Parameters
    ----------
    instance
        The compiled mission.
    schedule
        A complete schedule whose routes are valid (every group visited once,
        a transmission when the mission needs one); planned start times, when
        every refuel and transmission has one, give the start's own makespan
        (its ``"auto"`` export).
    allowed
        Visit groups each AUV may do; a group moves only to an AUV allowed it.
        ``None``: every group stays with its AUV.
    seed
        Seed of the random choices.
    iterations
        The work budget: destroy-repair iterations per chain (``>= 0``).
    workers
        Independent chains: chain 0 here, the others in as many processes
        (the odd ones with fills, see "Workers" in the module docstring).
    should_stop
        Polled once per iteration; when it returns true the best schedule so
        far is returned.
    params
        Tuning (:class:`ImproveParameters`).
    progress
        Called with ``(iteration, makespan)`` at every new best of the chain
        (chain 0, which runs in this process; the others report at the end).
        The makespan is the search's exact replica of the export's.
    odd_start
        A complete schedule the odd chains start from instead of ``schedule``
        (e.g. the best plan so far, while chain 0 searches from another
        start); with one worker it is not used.

    Returns
    -------
    ImproveResult
        The best schedule (never worse than ``schedule``), with statistics.

    Raises
    ------
    ValueError
        For a negative budget or fewer than one worker.
    ScheduleError
        When ``schedule`` itself does not export.
    """
    t0 = time.perf_counter()
    if iterations < 0:
        raise ValueError(f"iterations must be >= 0, got {iterations!r}")
    if workers < 1:
        raise ValueError(f"workers must be >= 1, got {workers!r}")
    params = params if params is not None else ImproveParameters()
    names = [a.name for a in instance.auvs]
    routes, start_makespan = _start_of(instance, schedule, names)
    start_ms = int(start_makespan / _GRID)
    allowed_t = None if allowed is None else {a: tuple(sorted(g)) for a, g in allowed.items()}

    report = None
    if progress is not None:
        callback = progress

        def report(iteration: int, makespan_ms: int) -> None:
            callback(iteration, Fraction(makespan_ms) * _GRID)

    odd = None
    if odd_start is not None and workers > 1:
        odd_routes, odd_makespan = _start_of(instance, odd_start, names)
        odd = (odd_routes, int(odd_makespan / _GRID))
    if workers == 1 or iterations == 0:
        outcomes = [
            _run_rounds(
                instance, routes, start_ms, allowed_t, seed, params, iterations, should_stop, report
            )
        ]
        failures: list[str] = []
    else:
        outcomes, failures = _run_chains(
            instance,
            routes,
            start_ms,
            allowed_t,
            seed,
            params,
            iterations,
            workers,
            should_stop,
            report,
            odd,
        )
    winner = min(range(len(outcomes)), key=lambda i: (outcomes[i].makespan, i))
    outcome = outcomes[winner]
    best_schedule = schedule
    makespan = start_makespan
    if outcome.routes is not None:
        candidate = Schedule(outcome.routes)
        try:
            exported = export_schedule(instance, candidate, order="dispatch")
        except ScheduleError:  # pragma: no cover - every best route is checked exactly
            exported = None
        if exported is not None and exported.makespan < start_makespan:
            best_schedule = exported.timed_schedule(candidate)
            makespan = exported.makespan
    trace = tuple((i, Fraction(ms) * _GRID) for i, ms in outcome.trace)
    return ImproveResult(
        schedule=best_schedule,
        makespan=makespan,
        start_makespan=start_makespan,
        iterations=outcome.iterations,
        evaluations=outcome.evaluations,
        operators=MappingProxyType(dict(outcome.operators)),
        trace=trace,
        work=outcome.work,
        chain=winner,
        chains=len(outcomes),
        rounds=outcome.rounds,
        failures=tuple(failures),
        stopped=any(o.stopped for o in outcomes),
        seconds=time.perf_counter() - t0,
    )
