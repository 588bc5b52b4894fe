"""Turn a route-level :class:`~cpfleet.planning.schedule.Schedule` into a timed plan.

Actions
-------
Each AUV's route becomes the domain's actions: ``rexrov_navigate`` between steps
at different waypoints (none into a refuel, whose action carries the AUV to the
dock; a pure navigation step is only that action), the visit's actions
(:attr:`VisitOption.actions`), the send actions of a transmission, and
``rexrov_refuelling (asv, auv, from, dock)`` followed by
``rexrov_undock (auv, dock)`` (a refuel that sails first navigates to the dock
and refuels from there: :meth:`~PlanningInstance.refuel_legs`).  The ASV serves
the refuels one at a time: before each one it sails to the dock
(``asv_wamv_navigate``), through
:meth:`~PlanningInstance.redeploy_waypoint` and back when it is already there
(every refuel consumes ``robot_surface_deployed`` at its end), and it leaves a
dock only once the refuel there has ended.

Times
-----
Durations are the domain's expressions rounded to the nearest ``10**-3`` s.
Start times are the earliest ones that respect, with ``s =`` :data:`SEPARATION`
between every pair of interfering happenings,

.. math::

    \\text{start}(b) \\ge \\text{end}(a) + s

for every precedence ``a -> b`` of the graph made of

* each AUV's chain of actions;
* the ASV's chain: ``refuel_{k-1} -> asv legs of k -> refuel_k`` (the refuel
  starts ``s`` after the ASV's arrival; the ASV leaves ``s`` after the refuel ended);
* the transmission channel: sends one at a time;
* at one dock, the next refuel starts after the previous AUV's undock ended
  (``rexrov_dock_at`` is a fact of the dock, not of the AUV).

The orders on the ASV and on the channel are the schedule's: steps sorted by
their planned start times (ties by AUV name and position).  A schedule without
planned times for its refuels and transmissions is ordered by *dispatch*
instead: whenever several AUVs wait for the ASV or the channel, the one that
could start first is served first.  All starts are rounded up to the
``10**-3`` grid, so every time in the plan is an exact decimal.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field, replace
from fractions import Fraction
from typing import Literal

from cpfleet.exceptions import CpfleetError
from cpfleet.plan.timed_plan import TimedAction, TimedPlan
from cpfleet.planning.instance import SEPARATION, PlanningInstance, StepKind
from cpfleet.planning.routes import evaluate_route
from cpfleet.planning.schedule import Schedule, Step
from cpfleet.vocabulary import TIME_GRID, Action, grid_nearest, grid_up

__all__ = [
    "Export",
    "OrderMode",
    "ScheduleError",
    "export_schedule",
    "round_duration",
    "round_up",
    "schedule_to_plan",
]

OrderMode = Literal["auto", "planned", "dispatch"]

_GRID = TIME_GRID
_ASV = "asv"
_TC = "tc"


class ScheduleError(CpfleetError, ValueError):
    """A schedule that cannot be turned into a valid plan (the message says why)."""


def round_up(value: Fraction) -> Fraction:
    """``value`` rounded up to the time grid (:func:`cpfleet.vocabulary.grid_up`)."""
    return grid_up(value)


def round_duration(value: Fraction) -> Fraction:
    """``value`` rounded to the nearest multiple of ``10**-TIME_DECIMALS`` (at least one)."""
    rounded = grid_nearest(value)
    return rounded if rounded > 0 or value <= 0 else _GRID


@dataclass(frozen=True, slots=True)
class _Item:
    name: str
    args: tuple[str, ...]
    duration: Fraction
    step: int
    resource: str | None = None
    dock: str | None = None


@dataclass(frozen=True)
class Export:
    """A schedule exported as a timed plan, with the times of its steps.

    Attributes
    ----------
    plan
        The timed plan.
    step_times
        ``{(auv, position): (start, end)}``: the start of the step's first own
        action (after the navigation into it) and the end of its last one.
    asv_order, send_order
        ``(auv, position)`` of the refuels in ASV service order and of the
        transmissions in channel order.
    """

    plan: TimedPlan
    step_times: Mapping[tuple[str, int], tuple[Fraction, Fraction]]
    asv_order: tuple[tuple[str, int], ...] = field(default=())
    send_order: tuple[tuple[str, int], ...] = field(default=())

    @property
    def makespan(self) -> Fraction:
        return self.plan.makespan

    def timed_schedule(self, schedule: Schedule) -> Schedule:
        """``schedule`` with every step's planned start set to its exported start."""
        return Schedule(
            {
                auv: tuple(
                    replace(s, start=self.step_times[(auv, i)][0])
                    if (auv, i) in self.step_times
                    else s
                    for i, s in enumerate(route)
                )
                for auv, route in schedule.routes.items()
            }
        )


def _expand(instance: PlanningInstance, auv: str, route: tuple[Step, ...]) -> list[_Item]:
    """The AUV's actions along ``route`` (without times)."""
    mission = instance.mission
    asv = mission.asv
    items: list[_Item] = []
    position = mission.auv(auv).start
    for index, step in enumerate(route):
        if step.kind is StepKind.REFUEL:
            assert asv is not None
            dock = step.waypoint
            legs = zip(
                instance.refuel_legs(auv, position, dock),
                instance.refuel_leg_durations(auv, position, dock),
                strict=True,
            )
            for (name, frm, to), duration in legs:
                if name == Action.NAVIGATE:  # the refuel sails first
                    items.append(_Item(name, (auv, frm, to), duration, index))
                    continue
                items.append(
                    _Item(
                        name,
                        (asv.name, auv, frm, to),
                        duration,
                        index,
                        resource=_ASV,
                        dock=to,
                    )
                )
            items.append(_Item(Action.UNDOCK, (auv, dock), instance.undock_duration(), index))
            position = dock
            continue
        if position != step.waypoint:
            items.append(
                _Item(
                    Action.NAVIGATE,
                    (auv, position, step.waypoint),
                    instance.nav_duration(auv, position, step.waypoint),
                    index,
                )
            )
            position = step.waypoint
        if step.kind is StepKind.GOAL:
            assert step.group is not None
            option = instance.option(auv, step.group)
            assert option is not None
            items.extend(_Item(a.name, a.args, a.duration, index) for a in option.actions)
        elif step.kind is StepKind.TRANSMIT:
            for a in instance.send_actions(auv, step.send_image, step.send_sample):
                items.append(_Item(a.name, a.args, a.duration, index, resource=_TC))
        elif step.kind is StepKind.FILL:
            actions = instance.fill_actions(auv, step.waypoint, step.fill_image, step.fill_sample)
            items.extend(_Item(a.name, a.args, a.duration, index) for a in actions)
    return items


def _planned_orders(
    schedule: Schedule,
) -> tuple[list[tuple[str, int]], list[tuple[str, int]]] | None:
    """ASV and channel orders from planned starts, or ``None`` when some start is missing."""
    refuels: list[tuple[Fraction, str, int]] = []
    sends: list[tuple[Fraction, str, int]] = []
    for auv, i, step in schedule.steps():
        if step.kind in (StepKind.GOAL, StepKind.NAVIGATE, StepKind.FILL):
            continue
        if step.start is None:
            return None
        target = refuels if step.kind is StepKind.REFUEL else sends
        target.append((step.start, auv, i))
    return (
        [(a, i) for _, a, i in sorted(refuels)],
        [(a, i) for _, a, i in sorted(sends)],
    )


def export_schedule(
    instance: PlanningInstance,
    schedule: Schedule,
    *,
    order: OrderMode = "auto",
    validate: bool = True,
) -> Export:
    """Export ``schedule`` as a timed plan with exact earliest start times.

    Parameters
    ----------
    instance
        The compiled mission.
    schedule
        Routes per AUV, with planned start times when ``order`` is ``"planned"``.
    order
        ``"planned"``: the ASV and the channel serve the steps in order of
        planned start; ``"dispatch"``: first come, first served (see the module
        docstring); ``"auto"``: planned when every refuel and transmission has a
        planned start, dispatch otherwise.
    validate
        Check every route with :func:`~cpfleet.planning.routes.evaluate_route`
        first.

    Raises
    ------
    ScheduleError
        When a route breaks a rule, when a refuel is planned without an ASV, or
        when the planned orders contradict the routes (a cycle of precedences).
    """
    mission = instance.mission
    names = [a.name for a in instance.auvs]
    routes = {a: tuple(schedule.routes.get(a, ())) for a in names}
    unknown = sorted(set(schedule.routes) - set(names))
    if unknown:
        raise ScheduleError(f"the schedule has a route for unknown AUV {unknown[0]!r}")
    if validate:
        for auv in names:
            ev = evaluate_route(instance, auv, routes[auv])
            if not ev.feasible:
                raise ScheduleError(f"route of {auv}: {ev.reason}")
    if any(s.kind is StepKind.REFUEL for r in routes.values() for s in r) and mission.asv is None:
        raise ScheduleError("the schedule refuels but the mission has no ASV")

    queues: dict[str, list[tuple[str, int]]] | None = None
    if order != "dispatch":
        planned = _planned_orders(schedule)
        if planned is None and order == "planned":
            raise ScheduleError("order='planned' needs a planned start on every refuel and send")
        if planned is not None:
            queues = {_ASV: planned[0], _TC: planned[1]}

    items = {a: _expand(instance, a, routes[a]) for a in names}
    ptr = dict.fromkeys(names, 0)
    ready = dict.fromkeys(names, Fraction(0))
    actions: list[TimedAction] = []
    step_times: dict[tuple[str, int], tuple[Fraction, Fraction]] = {}
    asv_order: list[tuple[str, int]] = []
    send_order: list[tuple[str, int]] = []
    heads = {_ASV: 0, _TC: 0}
    tc_free = Fraction(0)
    asv_free = Fraction(0)
    asv_position: str | None = None
    dock_release: dict[str, Fraction] = {}

    def record(auv: str, item: _Item, start: Fraction) -> Fraction:
        duration = round_duration(item.duration)
        actions.append(TimedAction(start, item.name, item.args, duration))
        end = start + duration
        key = (auv, item.step)
        if item.name != Action.NAVIGATE or routes[auv][item.step].kind is StepKind.NAVIGATE:
            previous = step_times.get(key)
            step_times[key] = (previous[0] if previous is not None else start, end)
        ready[auv] = end + SEPARATION
        return end

    def advance(auv: str) -> None:
        seq = items[auv]
        while ptr[auv] < len(seq) and seq[ptr[auv]].resource is None:
            record(auv, seq[ptr[auv]], round_up(ready[auv]))
            ptr[auv] += 1

    def asv_legs(dock: str) -> list[tuple[str, str, Fraction]]:
        assert mission.asv is not None
        origin = mission.asv.start if asv_position is None else asv_position
        if origin != dock:
            legs = [(origin, dock)]
        else:
            via = instance.redeploy_waypoint(dock)
            legs = [(dock, via), (via, dock)]
        for a, b in legs:
            if not mission.has_distance(a, b):  # e.g. a distance the problem gives one way
                raise ScheduleError(f"the ASV cannot sail {a} -> {b}: no distance is defined")
        return [(a, b, instance.asv_nav_duration(a, b)) for a, b in legs]

    def asv_arrival(dock: str) -> Fraction:
        t = asv_free
        for _, _, d in asv_legs(dock):
            t = round_up(t) + round_duration(d) + SEPARATION
        return t

    def would_start(auv: str) -> Fraction:
        item = items[auv][ptr[auv]]
        if item.resource == _TC:
            return round_up(max(ready[auv], tc_free))
        assert item.dock is not None
        return round_up(
            max(ready[auv], asv_arrival(item.dock), dock_release.get(item.dock, Fraction(0)))
        )

    def serve(auv: str) -> None:
        nonlocal tc_free, asv_free, asv_position
        item = items[auv][ptr[auv]]
        if item.resource == _TC:
            send_order.append((auv, item.step))
            seq = items[auv]
            while ptr[auv] < len(seq) and seq[ptr[auv]].step == item.step:
                current = seq[ptr[auv]]
                end = record(auv, current, round_up(max(ready[auv], tc_free)))
                tc_free = end + SEPARATION
                ptr[auv] += 1
            return
        assert item.dock is not None and mission.asv is not None
        asv_order.append((auv, item.step))
        t = asv_free
        for frm, to, d in asv_legs(item.dock):
            start = round_up(t)
            duration = round_duration(d)
            actions.append(
                TimedAction(start, Action.ASV_NAVIGATE, (mission.asv.name, frm, to), duration)
            )
            t = start + duration + SEPARATION
        start = round_up(max(ready[auv], t, dock_release.get(item.dock, Fraction(0))))
        end = record(auv, item, start)
        asv_free = end + SEPARATION
        asv_position = item.dock
        ptr[auv] += 1
        undock = items[auv][ptr[auv]]
        assert undock.name == Action.UNDOCK
        undock_end = record(auv, undock, round_up(ready[auv]))
        dock_release[item.dock] = undock_end + SEPARATION
        ptr[auv] += 1

    while True:
        for auv in names:
            advance(auv)
        blocked = [a for a in names if ptr[a] < len(items[a])]
        if not blocked:
            break
        if queues is not None:
            chosen: str | None = None
            for auv in blocked:
                item = items[auv][ptr[auv]]
                assert item.resource is not None
                queue = queues[item.resource]
                head = heads[item.resource]
                if head < len(queue) and queue[head] == (auv, item.step):
                    chosen = auv
                    heads[item.resource] += 1
                    break
            if chosen is None:
                waiting = ", ".join(f"{a} step {items[a][ptr[a]].step}" for a in blocked)
                raise ScheduleError(
                    "the planned orders of the ASV and the transmission channel contradict the "
                    f"routes (waiting: {waiting})"
                )
        else:
            chosen = min(blocked, key=lambda a: (would_start(a), a))
        serve(chosen)

    return Export(
        plan=TimedPlan(tuple(actions)),
        step_times=step_times,
        asv_order=tuple(asv_order),
        send_order=tuple(send_order),
    )


def schedule_to_plan(instance: PlanningInstance, schedule: Schedule) -> TimedPlan:
    """The timed plan of ``schedule`` (see :func:`export_schedule`, ``order="auto"``)."""
    return export_schedule(instance, schedule).plan
