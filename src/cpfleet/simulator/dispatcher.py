"""Plan execution with monitoring and replanning (the ROSPlan dispatch loop).

The :class:`Dispatcher` runs a timed plan against the :class:`~cpfleet.simulator.world.World`.

Dispatch
--------
The plan is read as a partial order: on every *resource* (each vehicle, and
the transmission channel at the TC) action ``b`` depends on action ``a`` when
``end(a) <= start(b)`` in the plan.  An action starts at the first instant
when (i) its plan time has come, (ii) every action it depends on has ended,
(iii) its vehicle is free, and (iv) its waitable conditions hold: the ASV is
deployed at the dock for a refuel (the domain's fact; whether the ASV is
physically there is seen when the AUV arrives), the channel is free for a send, the ASV
stays at a dock while it serves a refuel there.  So an action that overruns pushes what
depends on it (the same vehicle's next actions, the ASV's and the channel's
orders) and nothing else.  The domain's other conditions are checked at the
start: the vehicle at the right place (else the action is skipped), the
energy thresholds and the store levels (else ``condition_violated``).

Monitoring and replanning
-------------------------
With replanning on, the dispatcher expects each action to end at the time of
the schedule propagated through the partial order and with the energy the
domain's effects give (:mod:`cpfleet.simulator.replay`).  It replans when

* ``delay``: an action ends (or is still running) more than
  ``delay_threshold`` seconds after its expected end;
* ``energy``: an AUV ends an action with more than ``energy_threshold`` below
  the expected energy;
* ``consumption``: a move drained more than ``1 + consumption_threshold``
  times the energy per metre the current plan assumed;
* ``condition``: an action cannot start (wrong place, energy below the
  domain's threshold at the observed consumption);
* ``vehicle_lost``: a battery ran dry;
* ``blocked``: pending actions wait for something that cannot happen;
* ``request``: the user asked for it (:meth:`Dispatcher.request_replan`).

A replan keeps what is done and what is executing (executing actions finish;
an AUV refuelling or docked keeps its undock), builds the remaining mission
from the state those actions leave (:func:`~cpfleet.simulator.replanning.state_mission`),
plans it with short limits and continues with the new plan shifted to the
replan time.  When the planner finds nothing, the old plan goes on; an action
that would then empty the battery is withheld (``action_cancelled``) rather
than started.
"""

from __future__ import annotations

import heapq
import math
import time as _time
from collections import deque
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field, replace
from enum import StrEnum
from fractions import Fraction

from cpfleet.exceptions import CpfleetError, CpfleetInputError, MissionError
from cpfleet.mission import AUV, Goal, Mission
from cpfleet.plan.timed_plan import TimedAction, TimedPlan
from cpfleet.simulator.actions import ActionKind, GroundAction, ground_action
from cpfleet.simulator.config import SimulationConfig
from cpfleet.simulator.disturbances import Disturbances
from cpfleet.simulator.events import EventKind
from cpfleet.simulator.replanning import AuvState, Planner, PlanRequest, state_mission
from cpfleet.simulator.report import (
    ActionStatus,
    ExecutedAction,
    ExecutionReport,
    ReplanRecord,
    SimulationResult,
)
from cpfleet.simulator.vehicles import VehicleKind
from cpfleet.simulator.world import Completion, World
from cpfleet.vocabulary import to_fraction

__all__ = ["Dispatcher", "ReplanPolicy"]

_EPS = 1e-6


@dataclass(frozen=True, slots=True)
class ReplanPolicy:
    """When and how the dispatcher replans (see the module docstring).

    Parameters
    ----------
    delay_threshold
        Seconds of lateness against the expected schedule that trigger a replan.
    energy_threshold
        Energy below the expected level at an action's end that triggers a replan.
    consumption_threshold
        Relative excess of a move's energy per metre over the plan's assumption
        that triggers a replan.
    max_replans
        Most replans of one execution.
    time_limit
        Seconds given to the planner per replan.
    workers
        Solver threads per replan.
    seed
        Planner seed.
    adapt_consumption
        Plan with the consumption rate observed so far (the largest ratio of
        the last ``history`` moves, at least the nominal rate).
    history
        Moves remembered per AUV for the observed consumption.
    """

    delay_threshold: float = 120.0
    energy_threshold: float = 3.0
    consumption_threshold: float = 0.25
    max_replans: int = 20
    time_limit: float = 2.0
    workers: int = 1
    seed: int = 0
    adapt_consumption: bool = True
    history: int = 3

    def __post_init__(self) -> None:
        for name in ("delay_threshold", "energy_threshold", "consumption_threshold", "time_limit"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int | float) or not value > 0:
                raise CpfleetInputError(f"ReplanPolicy: {name} must be > 0, got {value!r}")
        for name in ("max_replans", "workers", "history"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int) or value < 0:
                raise CpfleetInputError(
                    f"ReplanPolicy: {name} must be an integer >= 0, got {value!r}"
                )


class _State(StrEnum):
    PENDING = "pending"
    RUNNING = "running"
    DONE = "done"
    FAILED = "failed"
    SKIPPED = "skipped"
    CANCELLED = "cancelled"
    SUPERSEDED = "superseded"
    BLOCKED = "blocked"


_FINAL_STATUS = {
    _State.DONE: ActionStatus.DONE,
    _State.FAILED: ActionStatus.FAILED,
    _State.SKIPPED: ActionStatus.SKIPPED,
    _State.CANCELLED: ActionStatus.CANCELLED,
    _State.SUPERSEDED: ActionStatus.SUPERSEDED,
    _State.BLOCKED: ActionStatus.BLOCKED,
}


@dataclass(slots=True)
class _Entry:
    key: int
    action: TimedAction
    ground: GroundAction
    plan: int
    index: int | None
    planned_start: float
    duration: float
    preds: list[int] = field(default_factory=list)
    succs: list[int] = field(default_factory=list)
    waiting: int = 0
    state: _State = _State.PENDING
    expected_end: float = 0.0
    expected_energy: float | None = None
    start: float | None = None
    end: float | None = None
    energy_at_start: float | None = None
    reason: str | None = None
    warned: bool = False


class _Verdict(StrEnum):
    START = "start"
    WAIT = "wait"
    SKIP = "skip"
    REPLAN = "replan"
    CANCEL = "cancel"


class Dispatcher:
    """Execute a plan for a mission, replanning when the world deviates from it.

    Parameters
    ----------
    mission
        The mission.
    plan
        The plan to execute.
    config
        Simulation settings.
    disturbances
        Current, perturbation and faults.
    replan
        Whether to replan (otherwise deviations and failures are only reported).
    policy
        Replanning thresholds and limits.
    planner
        The planner for replans (default:
        :func:`~cpfleet.simulator.replanning.default_planner`).
    expected
        The mission whose distances the dispatcher expects each move to
        drain, and the domain conditions it checks (default ``mission``): the
        current-aware mission of the forecast
        (:func:`~cpfleet.currents.current_aware_mission`) when the plan and the
        replans are made for it, so that only departures from the forecast
        count as deviations.  The world moves in ``mission``'s geometry either way.

    Raises
    ------
    CpfleetInputError
        When an action of the plan is not an action of the mission's domain
        (unknown action, arity or object), or a fault names an unknown vehicle.
    """

    def __init__(
        self,
        mission: Mission,
        plan: TimedPlan,
        *,
        config: SimulationConfig | None = None,
        disturbances: Disturbances | None = None,
        replan: bool = True,
        policy: ReplanPolicy | None = None,
        planner: Planner | None = None,
        expected: Mission | None = None,
    ) -> None:
        self.mission = mission
        self.expected = mission if expected is None else expected
        self.plan = plan
        self.config = config if config is not None else SimulationConfig()
        self.disturbances = disturbances if disturbances is not None else Disturbances()
        self.disturbances.check_vehicles(
            [a.name for a in mission.auvs] + ([mission.asv.name] if mission.asv else [])
        )
        self.replan_enabled = replan
        self.policy = policy if policy is not None else ReplanPolicy()
        if planner is None:
            from cpfleet.simulator.replanning import default_planner

            planner = default_planner
        self.planner: Planner = planner
        self.world = World(mission, self.config, self.disturbances)
        self._entries: dict[int, _Entry] = {}
        self._pending: set[int] = set()
        self._next_key = 0
        self._plans: list[TimedPlan] = []
        self._replans: list[ReplanRecord] = []
        self._requests: list[tuple[float, str]] = []
        self._overruns: list[tuple[float, int]] = []
        self._trigger: tuple[str, str] | None = None
        self._last_replan: float | None = None
        self._model: dict[str, AUV] = {a.name: a for a in mission.auvs}
        self._ratios: dict[str, deque[float]] = {
            a.name: deque(maxlen=max(1, self.policy.history)) for a in mission.auvs
        }
        self._ran = False
        grounded = [ground_action(a, mission) for a in plan.actions]
        self._adopt(plan, grounded, offset=0.0, plan_no=0, initial=True)

    # -- public API ------------------------------------------------------------

    def request_replan(self, at: float, reason: str = "requested by the user") -> None:
        """Replan at simulation time ``at`` (seconds), whatever the deviations.

        Requests are honoured even when automatic replanning is off.

        Raises
        ------
        CpfleetInputError
            When ``at`` is negative or not finite, or the execution has run.
        """
        if self._ran:
            raise CpfleetInputError("request_replan must be called before run()")
        if not (math.isfinite(at) and at >= 0):
            raise CpfleetInputError(f"replan time must be a finite number >= 0, got {at!r}")
        heapq.heappush(self._requests, (float(at), reason))

    def run(self) -> ExecutionReport:
        """Execute until nothing remains to do; the execution report."""
        if self._ran:
            raise CpfleetError("a Dispatcher runs once")
        self._ran = True
        wall0 = _time.perf_counter()
        t = 0.0
        while True:
            for c in self.world.advance(t):
                self._on_completion(c)
            self._check_overruns(t)
            while self._requests and self._requests[0][0] <= t + _EPS:
                _, reason = heapq.heappop(self._requests)
                self._replan(t, "request", reason, forced=True)
            if self._trigger is not None:
                cause, detail = self._trigger
                self._trigger = None
                self._replan(t, cause, detail)
            self._dispatch(t)
            if self._triggered() and self._can_replan(t):
                continue
            self._trigger = None
            nxt = self._next_time(t)
            if nxt is None:
                if self._pending and self._blocked(t):
                    continue
                break
            t = max(nxt, t)
        return self._report(_time.perf_counter() - wall0)

    def _triggered(self) -> bool:
        return self._trigger is not None

    # -- plans ------------------------------------------------------------------

    def _adopt(
        self,
        plan: TimedPlan,
        grounded: Sequence[GroundAction],
        *,
        offset: float,
        plan_no: int,
        initial: bool = False,
        committed: Iterable[int] = (),
    ) -> None:
        """Add ``plan`` (shifted by ``offset``) to the actions to dispatch."""
        shift = to_fraction(offset) if offset else Fraction(0)
        new: list[_Entry] = []
        for i, (a, g) in enumerate(zip(plan.actions, grounded, strict=True)):
            act = replace(a, start=a.start + shift) if shift else a
            e = _Entry(
                self._next_key,
                act,
                g,
                plan_no,
                i if initial else None,
                float(act.start),
                float(act.duration),
            )
            self._next_key += 1
            self._entries[e.key] = e
            self._pending.add(e.key)
            new.append(e)
        self._plans.append(TimedPlan(tuple(e.action for e in new)) if shift else plan)
        self._link(new, [self._entries[k] for k in committed])
        self._expect(new)

    def _resources(self, e: _Entry) -> list[str]:
        g = e.ground
        res = list(g.vehicles)
        if g.kind in (ActionKind.SEND_IMAGE, ActionKind.SEND_SAMPLE):
            res.append(f"channel:{g.waypoint}")
        return res

    def _link(self, new: list[_Entry], committed: list[_Entry]) -> None:
        """Precedences of the partial order (see the module docstring)."""
        lines: dict[str, list[_Entry]] = {}
        for e in new:
            for r in self._resources(e):
                lines.setdefault(r, []).append(e)
        held: dict[str, list[_Entry]] = {}
        for c in committed:
            for r in self._resources(c):
                held.setdefault(r, []).append(c)
        for r, line in lines.items():
            line.sort(key=lambda x: (x.planned_start, x.key))
            for j, b in enumerate(line):
                bs = b.planned_start + _EPS
                cands = [a for a in line[:j] if a.planned_start + a.duration <= bs]
                links: list[_Entry]
                if cands:
                    first = max(cands, key=lambda a: (a.planned_start + a.duration, a.key))
                    links = [first] + [
                        a
                        for a in cands
                        if a is not first
                        and a.planned_start + a.duration > first.planned_start + _EPS
                    ]
                else:
                    links = [
                        c for c in held.get(r, ()) if c.state in (_State.RUNNING, _State.PENDING)
                    ]
                for a in links:
                    if b.key in a.succs:
                        continue
                    a.succs.append(b.key)
                    b.preds.append(a.key)
                    if a.state in (_State.PENDING, _State.RUNNING):
                        b.waiting += 1

    def _pred_end(self, e: _Entry) -> float:
        """Best estimate of when ``e`` ends."""
        if e.end is not None:
            return e.end
        if e.state is _State.RUNNING:
            run = self.world.running.get(e.key)
            hold = run.hold_until if run is not None else e.expected_end
            return max(hold, self.world.time)
        return e.expected_end

    def _expect(self, new: list[_Entry]) -> None:
        """Expected ends (propagated schedule) and energies (domain replay).

        The pending actions that stay (committed undocks) are propagated with
        the new ones, before them.
        """
        known = {e.key for e in new}
        todo = [self._entries[k] for k in self._pending if k not in known] + new
        todo.sort(key=lambda x: (x.planned_start, x.key))
        for e in todo:
            start = e.planned_start
            for p in e.preds:
                start = max(start, self._pred_end(self._entries[p]))
            e.expected_end = start + e.duration
        energy: dict[str, float] = {}
        for name, v in self.world.vehicles.items():
            if v.kind is VehicleKind.AUV:
                energy[name] = v.energy
        for run in self.world.running.values():
            if run.ground.auv is not None and run.final_energy is not None:
                energy[run.ground.auv] = run.final_energy
        for name, level in energy.items():
            chain = sorted(
                (e for e in todo if e.ground.auv == name), key=lambda x: (x.expected_end, x.key)
            )
            for e in chain:
                level = self._after(e, level)
                e.expected_energy = level

    def _after(self, e: _Entry, level: float) -> float:
        g = e.ground
        if g.auv is None:
            return level
        if g.kind is ActionKind.REFUEL:
            return float(self.mission.auv(g.auv).energy_capacity)
        return level - g.energy_drain(self.expected, self._model[g.auv])

    # -- the dispatch loop ----------------------------------------------------------

    def _next_time(self, t: float) -> float | None:
        candidates: list[float] = []
        w = self.world.next_time()
        if w is not None:
            candidates.append(w)
        for k in self._pending:
            e = self._entries[k]
            if e.waiting == 0 and e.planned_start > t + _EPS:
                candidates.append(e.planned_start)
        if self._requests:
            candidates.append(max(self._requests[0][0], t))
        while self._overruns and self._entries[self._overruns[0][1]].state is not _State.RUNNING:
            heapq.heappop(self._overruns)
        if self._overruns:
            candidates.append(max(self._overruns[0][0], t))
        return min(candidates) if candidates else None

    def _dispatch(self, t: float) -> None:
        ready = sorted(
            (
                self._entries[k]
                for k in self._pending
                if self._entries[k].waiting == 0 and self._entries[k].planned_start <= t + _EPS
            ),
            key=lambda e: (e.planned_start, e.key),
        )
        for e in ready:
            if e.state is not _State.PENDING:
                continue
            verdict, why = self._conditions(e)
            if verdict is _Verdict.WAIT:
                continue
            if verdict is _Verdict.SKIP:
                self._drop(e, _State.SKIPPED, why, EventKind.ACTION_SKIPPED)
                if self.replan_enabled:
                    self._trigger = self._trigger or ("condition", f"{e.action.signature}: {why}")
                continue
            if verdict is _Verdict.REPLAN:
                if self._can_replan(t):
                    self._trigger = self._trigger or ("condition", f"{e.action.signature}: {why}")
                    return
                if self._unsafe(e):
                    self._drop(e, _State.CANCELLED, why, EventKind.ACTION_CANCELLED)
                    continue
            self._start(e, t)

    def _start(self, e: _Entry, t: float) -> None:
        g = e.ground
        v = self.world.vehicles[g.vehicle]
        e.energy_at_start = v.energy if v.kind is VehicleKind.AUV else None
        self._pending.discard(e.key)
        e.state = _State.RUNNING
        e.start = t
        self.world.start(e.key, e.action, g, e.index, due=e.expected_end)
        if self.replan_enabled:
            heapq.heappush(self._overruns, (e.expected_end + self.policy.delay_threshold, e.key))

    def _drop(self, e: _Entry, state: _State, why: str | None, kind: EventKind) -> None:
        self._pending.discard(e.key)
        e.state = state
        e.reason = why
        self.world.emit(
            self.world.time,
            kind,
            e.ground.vehicle,
            f"{e.action.signature} not executed: {why}",
            action=e.action,
        )
        self._release(e)

    def _release(self, e: _Entry) -> None:
        for s in e.succs:
            se = self._entries[s]
            if se.waiting > 0:
                se.waiting -= 1

    def _warn(self, e: _Entry, why: str) -> None:
        if not e.warned:
            e.warned = True
            self.world.emit(
                self.world.time,
                EventKind.CONDITION_VIOLATED,
                e.ground.vehicle,
                f"{e.action.signature}: {why}",
                action=e.action,
            )

    def _check_rate(self, auv: str) -> float:
        """Consumption rate the dispatcher checks energy with."""
        model = self._model[auv].consumption_rate
        if not self.replan_enabled:
            return model
        nominal = self.mission.auv(auv).consumption_rate
        ratios = self._ratios[auv]
        observed = nominal * max(ratios) if ratios else nominal
        return max(model, observed)

    def _conditions(self, e: _Entry) -> tuple[_Verdict, str | None]:
        g = e.ground
        w = self.world
        v = w.vehicles[g.vehicle]
        if v.stranded:
            return _Verdict.SKIP, f"{v.name} is out of action"
        if not w.is_free(v.name):
            return _Verdict.WAIT, None
        k = g.kind
        where = g.origin if g.origin is not None else g.waypoint
        if v.waypoint != where:
            at = v.waypoint if v.waypoint is not None else f"({v.x:.1f}, {v.y:.1f})"
            return _Verdict.SKIP, f"{v.name} is at {at}, not at {where}"
        if k is ActionKind.ASV_NAVIGATE:
            if w.refuels_with(v.name):
                return _Verdict.WAIT, None
            return _Verdict.START, None
        if k in (ActionKind.NAVIGATE, ActionKind.REFUEL) and v.docked:
            return _Verdict.SKIP, f"{v.name} is docked (no undock before the move)"
        if k is ActionKind.REFUEL:
            assert g.asv is not None
            if g.waypoint not in (w.vehicles[g.asv].deployed or set()):
                return _Verdict.WAIT, None
        if k in (ActionKind.SEND_IMAGE, ActionKind.SEND_SAMPLE) and g.waypoint in w.channel:
            return _Verdict.WAIT, None
        # conditions of the domain's model: reported, and a replan cause when unsafe
        m = self.expected
        model = self._model[v.name]
        need = g.min_energy(m, model)
        if v.energy < need - 1e-9:
            self._warn(e, f"energy {v.energy:.3f} below the required {need:.3f}")
            if self.replan_enabled:
                return _Verdict.REPLAN, f"energy {v.energy:.3f} below the required {need:.3f}"
        if self.replan_enabled and g.kind.is_motion:
            rate = self._check_rate(v.name)
            reserve = m.constants.navigation_reserve if k is not ActionKind.REFUEL else 0.0
            need_obs = g.distance(m) * rate + reserve
            if v.energy < need_obs - 1e-9:
                return (
                    _Verdict.REPLAN,
                    f"energy {v.energy:.3f} below {need_obs:.3f} at the observed consumption",
                )
        top = g.max_energy(m)
        if top is not None and v.energy > top + 1e-9:
            self._warn(e, f"energy {v.energy:.3f} above the refuel threshold {top:.3f}")
        auv = m.auv(v.name)
        if k is ActionKind.UNDOCK and not v.docked:
            self._warn(e, f"{v.name} is not docked")
        elif k is ActionKind.TARGET_ID and g.observation not in (v.approached or set()):
            self._warn(e, f"{v.name} has not approached {g.observation}")
        elif k in (ActionKind.TAKE_IMAGE, ActionKind.TARGET_ID) and v.image >= auv.image_capacity:
            self._warn(e, "the image store is full")
        elif k is ActionKind.TAKE_SAMPLE and v.sample >= auv.sample_capacity:
            self._warn(e, "the sample store is full")
        elif k is ActionKind.SEND_IMAGE and v.image < auv.image_capacity:
            self._warn(e, "the image store is not full")
        elif k is ActionKind.SEND_SAMPLE and v.sample < auv.sample_capacity:
            self._warn(e, "the sample store is not full")
        elif k is ActionKind.EXPLORE and g.waypoint not in (v.inspected or set()):
            self._warn(e, f"{g.waypoint} was not inspected (navigated to) first")
        return _Verdict.START, None

    def _unsafe(self, e: _Entry) -> bool:
        """Whether starting ``e`` would (at the observed consumption) empty the battery."""
        g = e.ground
        if g.auv is None or not g.kind.is_motion:
            return False
        v = self.world.vehicles[g.auv]
        return v.energy < g.distance(self.expected) * self._check_rate(g.auv)

    def _on_completion(self, c: Completion) -> None:
        e = self._entries[c.key]
        e.state = _State.DONE if c.ok else _State.FAILED
        e.end = c.end
        e.reason = c.reason
        self._release(e)
        g = e.ground
        if g.auv is None:
            if not c.ok and self.replan_enabled:
                self._trigger = self._trigger or ("condition", f"{e.action.signature} failed")
            return
        v = self.world.vehicles[g.auv]
        if not c.ok:
            if self.replan_enabled:
                cause = "vehicle_lost" if v.stranded else "condition"
                self._trigger = self._trigger or (cause, f"{e.action.signature}: {c.reason}")
            return
        if g.kind in (ActionKind.NAVIGATE, ActionKind.EXPLORE) and e.energy_at_start is not None:
            nominal = g.distance(self.expected) * self.mission.auv(g.auv).consumption_rate
            if nominal > 0:
                ratio = (e.energy_at_start - v.energy) / nominal
                self._ratios[g.auv].append(ratio)
                assumed = self._model[g.auv].consumption_rate / max(
                    self.mission.auv(g.auv).consumption_rate, 1e-12
                )
                if (
                    self.replan_enabled
                    and ratio > assumed * (1.0 + self.policy.consumption_threshold)
                    and (ratio - assumed) * nominal > 1e-3
                ):
                    self._trigger = self._trigger or (
                        "consumption",
                        f"{g.auv} drained {ratio:.2f}x the nominal energy per metre "
                        f"(plan assumed {assumed:.2f}x)",
                    )
        if not self.replan_enabled:
            return
        late = c.end - e.expected_end
        if late > self.policy.delay_threshold:
            self._trigger = self._trigger or (
                "delay",
                f"{e.action.signature} ended {late:.1f} s after its expected end",
            )
        if e.expected_energy is not None:
            short = e.expected_energy - v.energy
            if short > self.policy.energy_threshold:
                self._trigger = self._trigger or (
                    "energy",
                    f"{g.auv} has {v.energy:.2f} after {e.action.signature}, "
                    f"{short:.2f} below the expected {e.expected_energy:.2f}",
                )

    def _check_overruns(self, t: float) -> None:
        while self._overruns and self._overruns[0][0] <= t + _EPS:
            _, key = heapq.heappop(self._overruns)
            e = self._entries[key]
            if e.state is _State.RUNNING and self.replan_enabled:
                self._trigger = self._trigger or (
                    "delay",
                    f"{e.action.signature} still running {self.policy.delay_threshold:g} s "
                    "after its expected end",
                )

    def _blocked(self, t: float) -> bool:
        """Handle pending actions that can never start; whether to go on."""
        if self.replan_enabled and self._can_replan(t):
            self._replan(t, "blocked", f"{len(self._pending)} action(s) cannot start")
            if self._pending and self._next_time(t) is not None:
                return True
        for k in sorted(self._pending):
            e = self._entries[k]
            self._drop(e, _State.BLOCKED, "its conditions never held", EventKind.ACTION_BLOCKED)
        return False

    # -- replanning -------------------------------------------------------------------

    def _can_replan(self, t: float) -> bool:
        if not self.replan_enabled:
            return False
        if sum(1 for r in self._replans if r.cause != "request") >= self.policy.max_replans:
            return False
        return self._last_replan is None or t > self._last_replan + _EPS

    def _replan(self, t: float, cause: str, detail: str, *, forced: bool = False) -> None:
        if not forced and not self._can_replan(t):
            return
        self._last_replan = t
        w = self.world
        committed: list[int] = []
        for e in self._entries.values():
            if e.state is _State.RUNNING:
                committed.append(e.key)
        # an AUV refuelling or docked keeps its undock
        for auv in self.mission.auvs:
            v = w.vehicles[auv.name]
            run_refuel = any(
                self._entries[k].ground.kind is ActionKind.REFUEL
                and self._entries[k].ground.auv == auv.name
                for k in committed
            )
            if not (v.docked or run_refuel):
                continue
            undock = next(
                (
                    self._entries[k]
                    for k in sorted(self._pending, key=lambda k: self._entries[k].planned_start)
                    if self._entries[k].ground.auv == auv.name
                    and self._entries[k].ground.kind is ActionKind.UNDOCK
                ),
                None,
            )
            if undock is not None:
                committed.append(undock.key)
        keep = set(committed)
        states, asv_wp, lost = self._projected(keep)
        remaining = self._remaining_goals(keep)
        old = sorted(
            (self._entries[k] for k in self._pending if k not in keep),
            key=lambda e: (e.planned_start, e.key),
        )
        if not remaining:
            for e in old:
                self._pending.discard(e.key)
                e.state = _State.SUPERSEDED
                e.reason = "every goal is achieved"
                self._release(e)
            self._record(t, cause, detail, "done", 0.0, 0, 0, None)
            return
        hint = self._hint(old, t)
        t0 = _time.perf_counter()
        plan: TimedPlan | None = None
        failure = ""
        grounded: list[GroundAction] = []
        cuts: tuple[str, ...] = ()
        if not states:
            failure = "no AUV can act any more"
        else:
            try:
                sub = state_mission(
                    self.mission,
                    states,
                    asv_wp,
                    remaining,
                    name=f"{self.mission.name}_replan{len(self._plans)}",
                )
                request = PlanRequest(
                    self.policy.time_limit,
                    self.policy.seed,
                    max(1, self.policy.workers),
                    hint,
                )
                plan = self.planner(sub, request)
                cuts = tuple(request.cuts)
                if plan is None or len(plan) == 0:
                    failure = "the planner found no plan"
                    plan = None
                else:
                    grounded = [ground_action(a, self.mission) for a in plan.actions]
                    for st_name in states:
                        self._model[st_name] = replace(
                            self.mission.auv(st_name),
                            consumption_rate=sub.auv(st_name).consumption_rate,
                        )
            except MissionError as exc:
                failure = f"the remaining mission is invalid: {exc}"
                plan = None
            except CpfleetError as exc:
                failure = f"the planner failed: {exc}"
                plan = None
        spent = _time.perf_counter() - t0
        if plan is None:
            w.emit(t, EventKind.REPLAN_FAILED, None, f"replan ({cause}) failed: {failure}")
            self._record(
                t, cause, f"{detail}; {failure}", "failed", spent, len(remaining), 0, None, cuts
            )
            return
        for e in old:
            self._pending.discard(e.key)
            e.state = _State.SUPERSEDED
            e.reason = f"replaced by the plan of the replan at {t:.1f} s"
            self._release(e)
        plan_no = len(self._plans)
        self._adopt(plan, grounded, offset=t, plan_no=plan_no, committed=committed)
        end = t + float(plan.makespan)
        lost_note = f" ({', '.join(lost)} out of action)" if lost else ""
        w.emit(
            t,
            EventKind.REPLAN,
            None,
            f"replanned ({cause}): {len(plan)} actions for {len(remaining)} goals{lost_note}",
            value=end,
            cause=cause,
        )
        self._record(t, cause, detail, "adopted", spent, len(remaining), len(plan), end, cuts)

    def _record(
        self,
        t: float,
        cause: str,
        detail: str,
        status: str,
        spent: float,
        goals: int,
        actions: int,
        end: float | None,
        cuts: tuple[str, ...] = (),
    ) -> None:
        self._replans.append(
            ReplanRecord(t, cause, detail, status, spent, goals, actions, end, cuts)
        )

    def _projected(self, keep: set[int]) -> tuple[dict[str, AuvState], str | None, list[str]]:
        """AUV states after the committed actions, the ASV's waypoint, lost AUVs."""
        w = self.world
        m = self.mission
        states: dict[str, AuvState] = {}
        lost: list[str] = []
        asv_wp: str | None = None
        last: dict[str, _Entry] = {}
        for k in sorted(keep, key=lambda k: (self._entries[k].planned_start, k)):
            e = self._entries[k]
            last[e.ground.vehicle] = e
        for name, v in w.vehicles.items():
            if v.kind is VehicleKind.ASV:
                held = last.get(name)
                asv_wp = held.ground.waypoint if held is not None else v.waypoint
                continue
            if v.stranded:
                lost.append(name)
                continue
            energy, image, sample = v.energy, v.image, v.sample
            wp = v.waypoint
            auv = m.auv(name)
            for k in sorted(keep, key=lambda k: (self._entries[k].planned_start, k)):
                e = self._entries[k]
                if e.ground.auv != name:
                    continue
                g = e.ground
                wp = g.waypoint
                run = w.running.get(k)
                if run is not None and run.final_energy is not None:
                    energy = run.final_energy
                elif g.kind is ActionKind.REFUEL:
                    energy = float(auv.energy_capacity)
                else:
                    energy -= g.energy_drain(
                        self.expected, self._model[name]
                    ) * self.disturbances.drain_factor_at(name, w.time)
                if g.kind is ActionKind.SEND_IMAGE:
                    image = 0
                elif g.kind is ActionKind.SEND_SAMPLE:
                    sample = 0
                image += g.image_units(m)
                sample += g.sample_units(m)
            if wp is None:
                lost.append(name)
                continue
            rate: float | None = None
            if self.policy.adapt_consumption:
                ratios = self._ratios[name]
                if ratios:
                    rate = auv.consumption_rate * max(1.0, max(ratios))
                    rate = max(rate, self._model[name].consumption_rate)
            states[name] = AuvState(wp, max(0.0, energy), image, sample, rate)
        return states, asv_wp, lost

    def _remaining_goals(self, keep: set[int]) -> tuple[Goal, ...]:
        w = self.world
        coming = set()
        for k in keep:
            key = self._entries[k].ground.achieves()
            if key is not None:
                coming.add(key)
        return tuple(
            g
            for g in self.mission.goals
            if not w.goal_achieved(g) and (g.kind, g.target) not in coming
        )

    def _hint(self, old: list[_Entry], t: float) -> TimedPlan | None:
        if not old:
            return None
        shift = to_fraction(t)
        acts = []
        for e in old:
            start = max(Fraction(0), e.action.start - shift)
            acts.append(replace(e.action, start=start))
        return TimedPlan(tuple(acts))

    # -- the report ------------------------------------------------------------------

    def _report(self, wall: float) -> ExecutionReport:
        w = self.world
        ends = [e.end for e in self._entries.values() if e.end is not None]
        makespan = max(ends, default=0.0)
        traces = w.finish(makespan)
        actions = []
        for e in sorted(self._entries.values(), key=lambda x: (x.plan, x.planned_start, x.key)):
            status = _FINAL_STATUS.get(e.state, ActionStatus.BLOCKED)
            actions.append(ExecutedAction(e.action, status, e.start, e.end, e.plan, e.reason))
        achieved = sorted(
            ((g, w.achieved[(g.kind, g.target)]) for g in self.mission.goals if w.goal_achieved(g)),
            key=lambda x: x[1],
        )
        lost = tuple(g for g in self.mission.goals if not w.goal_achieved(g))
        events = tuple(sorted(w.events, key=lambda ev: ev.time))
        sim = SimulationResult(
            mission=self.mission,
            plan=self.plan,
            config=self.config,
            traces=traces,
            events=events,
            actions=tuple(actions),
            planned_makespan=float(self.plan.makespan),
            executed_makespan=makespan,
            goals_achieved=tuple(achieved),
            goals_lost=lost,
            reserve=w.reserve,
            wall_time=wall,
        )
        return ExecutionReport(
            simulation=sim,
            replans=tuple(self._replans),
            plans=tuple(self._plans),
            replan_enabled=self.replan_enabled,
        )
