"""A constructive heuristic: complete, valid schedules in a fraction of a second.

For every AUV and its assigned visit groups the heuristic

1. **orders** the visits: nearest neighbour from the AUV's start on navigation
   times, improved by 2-opt and or-opt moves on the open path; alternative
   orders (visits grouped by refuelling dock, by region, the reversed tail) are tried as
   well, since the refuel window may fall better in one of them.  A preferred
   order (a warm start, e.g. the rest of an old plan) is tried first, with the
   groups it does not mention inserted where they lengthen it least;
2. **inserts stations** into the order by dynamic programming over the gaps
   between visits.  In each gap the AUV may transmit (``T``), refuel (``R``),
   both in either order, or ``R T R`` (a TC far from the docks: the battery
   a refuel leaves may make the send but not the next visit).  The state
   after visit ``k`` is the energy left, the elapsed time, the two store
   levels and whether anything was sent.  The rules are the domain's: a
   refuel only from a waypoint with a dock, with
   ``d * rate + m <= e <= threshold * capacity - m`` (so the route must burn
   energy down before refuelling), a navigation needs
   ``d * rate + reserve + m``, a visit its ``energy_required + m``; a store
   must be sent exactly when full and before more data of its kind are taken.
   Without fills the store levels along a fixed order are forced (a send
   empties a full store), so only the send positions are choices; a *fill*
   (extra takes at the waypoint just visited, :data:`_FILL_MOST` units at
   most per store, or any number when the route would otherwise never send)
   tops a store up so that it can be sent there and then, so the state also
   holds both store levels.  Fills come in only for the send the data goal
   needs when no AUV's visits can give it (and in every programme of the
   improvement stage's odd chains).  When no route fits the
   order, a state too full to refuel where it is may refuel after one *pure
   navigation* that burns the surplus (to any waypoint ``w`` with ``d(p, w) *
   rate + reserve <= e`` and ``e - d(p, w) * rate`` in ``w``'s refuel window;
   the fastest per dock, and of more than :data:`_BURN_DOCKS` docks the ones
   from which the next visit is reached soonest, and fullest), so an AUV in
   the dead zone below is not stuck for want of a visit to burn on.  Where
   even the refuel's full battery cannot reach the next visit (or make the
   send due) from the dock, the refuel may be followed by another one after a
   pure navigation, up to :data:`_HOPS` in a row: a transit from dock to dock
   across a platform wider than one charge;
3. makes sure some AUV **transmits** when the mission has a data goal: the
   AUV whose route grows least sends a full store once (groups are moved to
   an AUV first when no AUV would fill a store, and only when that fails a
   store is topped up with extra takes);
4. **times** the routes with the exporter's dispatch (the ASV and the channel
   serve whoever can start first), so the planned start times include the
   waits for the ASV and the channel.

Dominance in the dynamic programme
----------------------------------
More energy is not always better: the refuel needs ``e <= threshold *
capacity``.  A state with more energy in no more time dominates another only
when its energy is itself within the refuel bound (then every later energy of
it is too); above the bound, a state with less energy may be the only one
that can refuel before a long leg (the *dead zone* between the refuel bound
and the energy the next leg needs), so such states are kept side by side.

Order repair
------------
When every candidate order fails, the order is repaired at the first visit
the programme cannot reach (:func:`_reorder`): a nearby later visit is tried
first there, or that visit later, or an earlier visit postponed to the end,
keeping the move that gets furthest.  This finds routes for AUVs whose energy
sits between the refuel bound and the needs of the next leg (e.g. replanning
states with a high observed consumption rate).  At the end of a route a
refuel is allowed just before the final send, when only that leaves energy
for the trip to the transmission centre.

Time budget
-----------
With a ``time_limit``, once the budget is spent the remaining routes are
planned with their first candidate order only and without improvement moves,
so a complete schedule is still returned as soon as one is found.

Every route is verified exactly with :func:`~cpfleet.planning.routes.evaluate_route`.
Groups an AUV cannot fit (energy, storage) are moved to another capable AUV;
when none can take them the heuristic fails with the reason.
"""

from __future__ import annotations

import math
import time
from bisect import bisect_left, bisect_right
from collections.abc import Callable, Collection, Mapping, Sequence
from dataclasses import dataclass, field, replace
from fractions import Fraction

from cpfleet.exceptions import CpfleetError
from cpfleet.mission import GoalKind
from cpfleet.plan.timed_plan import TimedPlan
from cpfleet.planning.export import export_schedule
from cpfleet.planning.instance import (
    ENERGY_MARGIN,
    SEPARATION,
    PlanningInstance,
    StepKind,
    VisitOption,
)
from cpfleet.planning.routes import evaluate_route
from cpfleet.planning.schedule import Schedule, Step
from cpfleet.stopping import stop_requested
from cpfleet.vocabulary import Action

__all__ = [
    "AsvTimetable",
    "HeuristicError",
    "HeuristicResult",
    "RoutePlanner",
    "StationPlan",
    "construct_schedule",
    "hint_schedule",
    "order_visits",
]

#: Margin used by the floating-point dynamic programme; routes are re-checked exactly.
_FLOAT_MARGIN = float(ENERGY_MARGIN) * 4
_SEP = float(SEPARATION)
_FRONT_LIMIT = 16
_UNREACHABLE = 1e12


class HeuristicError(CpfleetError):
    """The heuristic found no valid schedule; the message says what blocked it."""


@dataclass(frozen=True)
class HeuristicResult:
    """A schedule built by :func:`construct_schedule`.

    Attributes
    ----------
    schedule
        Routes with planned start times (the exported ones).
    makespan
        Makespan of the exported plan (seconds).
    seconds
        Wall-clock time spent.
    moved
        Visit groups moved away from the AUV they were assigned to.
    budget_exhausted
        Whether the time budget ran out before the construction ended (the
        rest was then planned with the first candidate order only).
    programmes
        Station programmes run (one per candidate order or repair trial).
    legs
        Navigation legs computed (each ordered pair of waypoints at most once
        per AUV, then cached).  With ``programmes``, the construction's work,
        independent of the machine's speed.
    """

    schedule: Schedule
    makespan: Fraction
    seconds: float
    moved: tuple[int, ...] = ()
    budget_exhausted: bool = False
    programmes: int = 0
    legs: int = 0


# ---------------------------------------------------------------------------
# per-AUV numbers in floating point
# ---------------------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class _Burn:
    """A refuel after a pure navigation ``p -> waypoint`` (from ``p``'s point of view).

    ``time`` is the navigation's plus the refuel's (undock included), ``drain``
    the navigation's energy, and ``low <= e <= high`` the energy at ``p`` that
    allows both: the navigation's ``drain + reserve`` and the refuel's window
    shifted by ``drain``.
    """

    waypoint: str
    dock: str
    time: float
    drain: float
    low: float
    high: float
    navigate: Step
    refuel: Step


class _Vehicle:
    """Floating-point travel data of one AUV (cached per leg and per visit)."""

    def __init__(self, instance: PlanningInstance, auv: str) -> None:
        self.instance = instance
        self.name = auv
        mission = instance.mission
        v = mission.auv(auv)
        self.start = v.start
        assert v.initial_energy is not None
        self.energy0 = float(v.initial_energy)
        self.rate = float(v.consumption_rate)
        self.reserve = float(instance.nav_reserve(auv))  # reserve + energy margin
        self.refuel_top = float(instance.refuel_max_energy(auv))
        self.after_refuel = float(instance.energy_after_refuel(auv))
        self.undock = float(instance.undock_duration()) + _SEP
        self.image_cap = v.image_capacity
        self.sample_cap = v.sample_capacity
        self.image0 = v.initial_image_data
        self.sample0 = v.initial_sample_data
        self.tc = instance.transmission_centre if instance.can_transmit(auv) else None
        # the legs, shared by the planners of every AUV whose legs are the same
        legs = instance.leg_class(auv)
        self._leg: dict[tuple[str, str], tuple[float, float] | None] = instance.shared(
            ("heuristic legs", *legs)
        )
        self._time: dict[tuple[str, str], float] = instance.shared(("heuristic times", *legs))
        self._refuel: dict[str, tuple[str, float, float, float] | None] = {}
        self._visit: dict[int, tuple[float, float, float]] = {}
        self._burns: dict[str, tuple[_Burn, ...]] = {}
        self._parts: dict[str, tuple[float, float]] = {}
        self._fill: dict[tuple[str, int, int], tuple[Step, float, float, float] | None] = {}
        self._refuel_steps: dict[str, Step] = {}
        self._goal_steps: dict[int, Step] = {}
        self._burn_windows: dict[str, tuple[list[float], list[float]]] = {}
        self._burn_choices: dict[tuple[str, int, int], tuple[_Burn, ...]] = {}

    def leg(self, a: str, b: str) -> tuple[float, float] | None:
        """``(time, energy)`` of navigating ``a -> b``, ``None`` when impossible."""
        key = (a, b)
        try:
            return self._leg[key]
        except KeyError:
            pass
        inst = self.instance
        value: tuple[float, float] | None
        if a == b:
            value = (0.0, 0.0)
        elif not inst.can_navigate(self.name, a, b):
            value = None
        else:
            d = float(inst.distance(a, b))
            value = (float(inst.nav_duration(self.name, a, b)) + _SEP, d * self.rate)
        self._leg[key] = value
        return value

    def travel_time(self, a: str, b: str) -> float:
        key = (a, b)
        t = self._time.get(key)
        if t is None:
            leg = self.leg(a, b)
            t = leg[0] if leg is not None else _UNREACHABLE
            self._time[key] = t
        return t

    def refuel(self, p: str) -> tuple[str, float, float, float] | None:
        """``(dock, least and most energy at the start, duration incl. undock)`` of a
        refuel from ``p``."""
        try:
            return self._refuel[p]
        except KeyError:
            pass
        inst = self.instance
        dock = inst.refuel_dock(self.name, p)
        value: tuple[str, float, float, float] | None = None
        if dock is not None:
            legs = inst.refuel_leg_durations(self.name, p, dock)
            duration = float(sum(legs, Fraction(0))) + _SEP * len(legs)
            value = (
                dock,
                float(inst.refuel_min_energy(self.name, p, dock)),
                float(inst.refuel_start_max_energy(self.name, p, dock)),
                duration + self.undock,
            )
            self._parts[p] = (
                float(sum(legs[:-1], Fraction(0))) + _SEP * (len(legs) - 1),
                float(legs[-1]),
            )
        self._refuel[p] = value
        return value

    def refuel_step(self, dock: str) -> Step:
        """The refuel step at ``dock`` (one shared object per dock: steps are immutable)."""
        step = self._refuel_steps.get(dock)
        if step is None:
            step = self._refuel_steps[dock] = Step.refuel(dock)
        return step

    def goal_step(self, option: VisitOption) -> Step:
        """The goal step of a visit (one shared object per group)."""
        step = self._goal_steps.get(option.group.index)
        if step is None:
            step = self._goal_steps[option.group.index] = Step.goal(
                option.group.index, option.waypoint
            )
        return step

    def burn_choices(self, p: str, e: float) -> tuple[_Burn, ...]:
        """The fastest refuel of :meth:`burns` per dock that energy ``e`` at ``p`` allows
        (``low + m <= e <= high - m``, ``m`` the float margin), fastest first.

        Which burns allow ``e`` depends only on how many of the windows' lower ends
        lie at or below ``e`` and how many upper ends below it, so the choice is
        cached per those two counts: the same as scanning :meth:`burns` for every
        ``e``, without the scan.
        """
        windows = self._burn_windows.get(p)
        if windows is None:
            burns = self.burns(p)
            m = _FLOAT_MARGIN
            windows = self._burn_windows[p] = (
                sorted(b.low + m for b in burns),
                sorted(b.high - m for b in burns),
            )
        key = (p, bisect_right(windows[0], e), bisect_left(windows[1], e))
        chosen = self._burn_choices.get(key)
        if chosen is None:
            m = _FLOAT_MARGIN
            docks: set[str] = set()
            found: list[_Burn] = []
            for b in self.burns(p):
                if b.dock in docks or not b.low + m <= e <= b.high - m:
                    continue
                docks.add(b.dock)
                found.append(b)
            chosen = self._burn_choices[key] = tuple(found)
        return chosen

    def refuel_parts(self, p: str) -> tuple[float, float]:
        """``(sailing before, refuel action)`` of a refuel from ``p``, in seconds: the ASV
        must be deployed at the dock when the action starts, after the sailing."""
        info = self.refuel(p)
        assert info is not None
        return self._parts[p]

    def burns(self, p: str) -> tuple[_Burn, ...]:
        """Refuels after a pure navigation from ``p``, fastest first (see :class:`_Burn`)."""
        cached = self._burns.get(p)
        if cached is not None:
            return cached
        inst = self.instance
        found: list[_Burn] = []
        for w in inst.mission.waypoint_names:
            if w == p:
                continue
            leg = self.leg(p, w)
            info = self.refuel(w)
            if leg is None or info is None:
                continue
            dock, least, most, duration = info
            t, drain = leg
            low = drain + max(self.reserve, least)
            high = drain + most
            if low < high:
                found.append(
                    _Burn(
                        w,
                        dock,
                        t + duration,
                        drain,
                        low,
                        high,
                        Step.navigate(w),
                        self.refuel_step(dock),
                    )
                )
        found.sort(key=lambda b: (b.time, b.waypoint))
        value = tuple(found)
        self._burns[p] = value
        return value

    def fill(self, pos: str, image: int, sample: int) -> tuple[Step, float, float, float] | None:
        """``(step, energy required, energy used, time)`` of a fill at ``pos`` that adds
        exactly ``image`` and ``sample`` units, ``None`` when no fill does."""
        key = (pos, image, sample)
        try:
            return self._fill[key]
        except KeyError:
            pass
        inst = self.instance
        takes: list[int] = []
        for units, is_image in ((image, True), (sample, False)):
            unit = inst.fill_unit(self.name, pos, is_image) if units else None
            if units and (unit is None or units % unit[1]):
                self._fill[key] = None
                return None
            takes.append(units // unit[1] if unit is not None else 0)
        actions = inst.fill_actions(self.name, pos, takes[0], takes[1])
        required, used = inst.fill_energy(self.name, pos, takes[0], takes[1])
        value = (
            Step.fill(pos, image=takes[0], sample=takes[1]),
            float(required),
            float(used),
            float(sum(a.duration for a in actions)) + _SEP * len(actions),
        )
        self._fill[key] = value
        return value

    def visit(self, option: VisitOption) -> tuple[float, float, float]:
        """``(energy required, energy used, time)`` of a visit, in floating point."""
        key = option.group.index
        cached = self._visit.get(key)
        if cached is None:
            cached = (
                float(option.energy_required),
                float(option.energy_used),
                float(option.duration) + _SEP * len(option.actions),
            )
            self._visit[key] = cached
        return cached


@dataclass(frozen=True)
class _Route:
    steps: tuple[Step, ...]
    estimate: float


class _Search:
    """What one construction shares: per-AUV data, planned routes and the budget."""

    def __init__(self, instance: PlanningInstance, time_limit: float | None) -> None:
        self.instance = instance
        self.deadline = None if time_limit is None else time.perf_counter() + time_limit
        self.exhausted = False
        self.programmes = 0
        self._vehicles: dict[str, _Vehicle] = {}
        self._routes: dict[
            tuple[str, frozenset[int], bool, tuple[int, ...], bool], _Route | None
        ] = {}

    def vehicle(self, auv: str) -> _Vehicle:
        v = self._vehicles.get(auv)
        if v is None:
            v = _Vehicle(self.instance, auv)
            self._vehicles[auv] = v
        return v

    def expired(self) -> bool:
        if self.exhausted:
            return True
        if (self.deadline is not None and time.perf_counter() > self.deadline) or stop_requested():
            self.exhausted = True
        return self.exhausted


# ---------------------------------------------------------------------------
# ordering
# ---------------------------------------------------------------------------


def _improve(
    vehicle: _Vehicle, order: list[VisitOption], search: _Search | None = None
) -> list[VisitOption]:
    """2-opt and or-opt on the open path from the AUV's start (first improvement).

    Works on a local matrix of the travel times between the path's waypoints;
    stops early when the search's budget is spent.
    """
    n = len(order)
    if n < 3:
        return order
    names: dict[str, int] = {vehicle.start: 0}
    for o in order:
        names.setdefault(o.waypoint, len(names))
    labels = list(names)
    tt = vehicle.travel_time
    t = [[tt(a, b) for b in labels] for a in labels]
    start = 0
    route = list(order)
    wi = [names[o.waypoint] for o in route]
    improved = True
    passes = 0
    while improved and passes < 50:
        if search is not None and search.expired():
            break
        improved = False
        passes += 1
        nodes = [start, *wi]
        # 2-opt: reverse route[i..j] (nodes i+1..j+1)
        for i in range(n - 1):
            a, b = nodes[i], nodes[i + 1]
            for j in range(i + 1, n):
                c = nodes[j + 1]
                if j + 2 <= n:
                    d = nodes[j + 2]
                    before = t[a][b] + t[c][d]
                    after = t[a][c] + t[b][d]
                else:
                    before = t[a][b] + 0.0
                    after = t[a][c] + 0.0
                if after < before - 1e-9:
                    route[i : j + 1] = reversed(route[i : j + 1])
                    wi[i : j + 1] = reversed(wi[i : j + 1])
                    nodes = [start, *wi]
                    improved = True
                    a, b = nodes[i], nodes[i + 1]
        # or-opt: move one visit elsewhere
        for i in range(n):
            nodes = [start, *wi]
            prev, cur = nodes[i], nodes[i + 1]
            if i + 2 <= n:
                nxt = nodes[i + 2]
                removal = t[prev][cur] + (t[cur][nxt] - t[prev][nxt])
            else:
                removal = t[prev][cur] + 0.0
            best_gain, best_j = 1e-9, -1
            rest_w = wi[:i] + wi[i + 1 :]
            rest_nodes = [start, *rest_w]
            m = len(rest_nodes)
            row_cur = t[cur]
            for j in range(m):
                p = rest_nodes[j]
                if j + 1 < m:
                    q = rest_nodes[j + 1]
                    insertion = t[p][cur] + (row_cur[q] - t[p][q])
                else:
                    insertion = t[p][cur] + 0.0
                gain = removal - insertion
                if gain > best_gain:
                    best_gain, best_j = gain, j
            if best_j >= 0:
                rest = route[:i] + route[i + 1 :]
                rest.insert(best_j, route[i])
                rest_w.insert(best_j, wi[i])
                route = rest
                wi = rest_w
                improved = True
    return route


def _nearest_neighbour(
    vehicle: _Vehicle, start: str, options: list[VisitOption]
) -> list[VisitOption]:
    left = list(options)
    out: list[VisitOption] = []
    here = start
    tt = vehicle.travel_time
    while left:
        best = min(left, key=lambda o: (tt(here, o.waypoint), o.group.index))
        left.remove(best)
        out.append(best)
        here = best.waypoint
    return out


def _avoid_unexplored_start(vehicle: _Vehicle, order: list[VisitOption]) -> None:
    """Move exploring visits at the start waypoint after the first visit elsewhere.

    An AUV that never navigated into its start waypoint cannot explore there
    (``rexrov_point_inspected``), so it must leave and come back.
    """
    stuck = []
    while order and order[0].waypoint == vehicle.start and order[0].must_navigate_in:
        stuck.append(order.pop(0))
    if not stuck:
        return
    # skip other visits at the start waypoint as well, then re-insert after the first move
    i = 0
    while i < len(order) and order[i].waypoint == vehicle.start:
        i += 1
    if i >= len(order):
        order[:0] = stuck
        return
    # the AUV comes back to its start right after the first visit elsewhere
    order[i + 1 : i + 1] = stuck


def _insert_cheapest(
    vehicle: _Vehicle, order: list[VisitOption], extra: list[VisitOption]
) -> list[VisitOption]:
    """``order`` with each of ``extra`` inserted where it adds the least travel time."""
    route = list(order)
    tt = vehicle.travel_time
    for o in extra:
        w = o.waypoint
        best: tuple[float, int] | None = None
        here = vehicle.start
        for j in range(len(route) + 1):
            nxt = route[j].waypoint if j < len(route) else None
            cost = tt(here, w) + (tt(w, nxt) - tt(here, nxt) if nxt is not None else 0.0)
            if best is None or cost < best[0] - 1e-9:
                best = (cost, j)
            if nxt is not None:
                here = nxt
        assert best is not None
        route.insert(best[1], o)
    return route


def _candidate_orders(
    search: _Search,
    auv: str,
    groups: Collection[int],
    preferred: Sequence[int] = (),
) -> list[list[VisitOption]]:
    """Candidate visit orders (see :func:`order_visits`), the preferred one first."""
    instance = search.instance
    vehicle = search.vehicle(auv)
    options = [o for g in sorted(groups) if (o := instance.option(auv, g)) is not None]
    candidates: list[list[VisitOption]] = []
    if preferred:
        wanted = set(groups)
        head: list[VisitOption] = []
        seen_groups: set[int] = set()
        for g in preferred:
            o = instance.option(auv, g)
            if g in wanted and g not in seen_groups and o is not None:
                head.append(o)
                seen_groups.add(g)
        extra = [o for o in options if o.group.index not in seen_groups]
        candidates.append(_insert_cheapest(vehicle, head, extra))
    first = _improve(vehicle, _nearest_neighbour(vehicle, vehicle.start, options), search)
    candidates.append(first)
    mission = instance.mission
    by_dock: dict[str | None, list[VisitOption]] = {}
    by_region: dict[str | None, list[VisitOption]] = {}
    for o in options:
        by_dock.setdefault(mission.refuel_dock(o.waypoint), []).append(o)
        region = mission.waypoint(o.waypoint).region
        by_region.setdefault(None if region is None else str(region), []).append(o)
    for areas in (by_dock, by_region):
        if len(areas) > 1:
            candidates.append(_area_by_area(vehicle, areas))
    if len(first) > 2:
        half = len(first) // 2
        candidates.append(first[:half] + list(reversed(first[half:])))
    for c in candidates:
        _avoid_unexplored_start(vehicle, c)
    unique: list[list[VisitOption]] = []
    seen: set[tuple[int, ...]] = set()
    for c in candidates:
        signature = tuple(o.group.index for o in c)
        if signature not in seen:
            seen.add(signature)
            unique.append(c)
    return unique


def _area_by_area(
    vehicle: _Vehicle, areas: Mapping[str | None, list[VisitOption]]
) -> list[VisitOption]:
    """The visits area by area, nearest area first, nearest neighbour inside each."""
    here = vehicle.start
    out: list[VisitOption] = []
    left = dict(areas)
    tt = vehicle.travel_time
    while left:
        key = min(left, key=lambda k: (min(tt(here, o.waypoint) for o in left[k]), str(k)))
        part = _nearest_neighbour(vehicle, here, left.pop(key))
        out.extend(part)
        here = part[-1].waypoint
    return out


def order_visits(
    instance: PlanningInstance, auv: str, groups: Collection[int]
) -> list[list[VisitOption]]:
    """Candidate visit orders for ``auv`` over ``groups``, best travel time first.

    The first is nearest neighbour + 2-opt/or-opt; then the groups dock by
    dock and region by region (each when there are several such areas:
    nearest area first, nearest neighbour inside); the last is the first with
    its tail reversed.  Duplicates are removed.
    """
    return _candidate_orders(_Search(instance, None), auv, groups)


# ---------------------------------------------------------------------------
# station insertion (dynamic programme)
# ---------------------------------------------------------------------------


@dataclass(frozen=True)
class AsvTimetable:
    """The ASV's refuel bookings by the other AUVs, for planning one AUV's refuels.

    The station programme plans one AUV's route alone; with a timetable it
    also charges each refuel the wait for the ASV that the other AUVs'
    refuels cause, so that it can place the refuel where the ASV is free.
    The wait is an estimate (the bookings stay where they are, and the AUV's
    own earlier refuels are not booked); the exact makespan is the
    dispatch's.

    A refuel whose action would start at ``t`` at dock ``k`` and last ``r``
    starts at the first

    .. math:: s = \\max(t, f_p + \\sigma(k_p, k), \\rho_k)

    over the gaps between consecutive bookings ``p`` and ``q`` (before the
    first one, the ASV is at its start, free at 0) that fits before ``q``:
    ``s + r + \\epsilon + \\sigma(k, k_q) <= s_q``, and when ``q`` is at
    ``k`` as well, ``s + r + \\epsilon + u <= s_q``; after the last booking
    it always fits.  ``f_p`` is when the ASV is free after ``p``, ``\\sigma``
    the ASV's sailing to being deployed (a redeployment at the same dock),
    ``\\rho_k`` the latest release of dock ``k`` by an earlier booking,
    ``\\epsilon`` the separation and ``u`` the undocking.  ``s`` grows with
    ``t``, so an earlier state still dominates a later one.

    Attributes
    ----------
    bookings
        ``(start, free, release, dock)`` per refuel of the other AUVs, by
        start, in seconds from the mission's start: the action starts at
        ``start`` with the ASV deployed at ``dock``; the ASV is free at
        ``free`` and the dock at ``release`` (its AUV has undocked).
    sail
        ASV seconds from a dock (``None``: the ASV's start) to being deployed
        at a dock.
    undock
        The undocking's seconds, separation included.
    """

    bookings: tuple[tuple[float, float, float, str], ...]
    sail: Callable[[str | None, str], float] = field(compare=False, repr=False)
    undock: float = field(compare=False, default=0.0)

    def earliest(self, t: float, dock: str, action: float) -> float:
        """When a refuel action at ``dock`` that could start at ``t`` starts."""
        at: str | None = None
        free = 0.0
        released = 0.0
        for start, free_q, release_q, dock_q in self.bookings:
            s = max(t, free + self.sail(at, dock), released)
            end = s + action + _SEP
            if end + self.sail(dock, dock_q) <= start and (
                dock_q != dock or end + self.undock <= start
            ):
                return s
            at, free = dock_q, free_q
            if dock_q == dock:
                released = max(released, release_q)
        return max(t, free + self.sail(at, dock), released)


@dataclass(slots=True)
class _Trail:
    """A route's steps as a persistent linked list (shared prefixes).

    Never changed once made, but not frozen: the programme makes millions of
    trails and states, and a frozen dataclass takes four times as long to make.
    """

    previous: _Trail | None
    step: Step


def _unwind(trail: _Trail | None) -> tuple[Step, ...]:
    out: list[Step] = []
    while trail is not None:
        out.append(trail.step)
        trail = trail.previous
    out.reverse()
    return tuple(out)


@dataclass(slots=True)
class _State:
    """A state of the programme (never changed once made; see :class:`_Trail`)."""

    energy: float
    time: float
    image: int  # the store levels
    sample: int
    sent_any: bool
    trail: _Trail | None


def _overflow(vehicle: _Vehicle, order: Sequence[VisitOption]) -> int | None:
    """The (0-based) position of the first visit of ``order`` that overflows a store
    not exactly full, each full store sent just before it (no fills); ``None`` if none."""
    li, ls = vehicle.image0, vehicle.sample0
    for k, o in enumerate(order):
        if o.image_units:
            if li + o.image_units > vehicle.image_cap:
                if li != vehicle.image_cap:
                    return k
                li = 0
            li += o.image_units
        if o.sample_units:
            if ls + o.sample_units > vehicle.sample_cap:
                if ls != vehicle.sample_cap:
                    return k
                ls = 0
            ls += o.sample_units
    return None


def _thin(front: list[_State]) -> list[_State]:
    """At most ``_FRONT_LIMIT`` states, evenly spread over ``front`` (ends kept)."""
    if len(front) <= _FRONT_LIMIT:
        return front
    step = (len(front) - 1) / (_FRONT_LIMIT - 1)
    return [front[round(i * step)] for i in range(_FRONT_LIMIT)]


def _prune(states: list[_State], top: float) -> list[_State]:
    """The states worth keeping (see "Dominance" in the module docstring).

    States with energy at most ``top`` (the refuel bound less the margin) form
    a Pareto front on (more energy, less time).  Above it the Pareto front is
    kept as well, plus the states it dominates with less energy (the fastest
    of each energy level), since less energy may be what lets a refuel happen
    in time.  Each of the three sets is thinned to ``_FRONT_LIMIT`` states.
    """
    states.sort(key=lambda s: (s.time, -s.energy))
    low: list[_State] = []
    front: list[_State] = []
    extra: list[_State] = []
    best_low = -1.0
    best_high = -1.0
    for s in states:
        if s.energy <= top:
            if s.energy > best_low + 1e-12:
                low.append(s)
                best_low = s.energy
        elif s.energy > best_high + 1e-12:
            front.append(s)
            best_high = s.energy
        else:
            extra.append(s)
    if not extra:
        return _thin(low) + _thin(front)
    # the fastest state per energy level, levels distinct from the front's
    levels = sorted(s.energy for s in front)
    kept: list[_State] = []
    for s in sorted(extra, key=lambda s: (s.energy, s.time)):
        if kept and s.energy - kept[-1].energy <= 1e-9:
            continue
        if _close_to_any(s.energy, levels):
            continue
        kept.append(s)
    return _thin(low) + _thin(front) + _thin(kept)


def _close_to_any(value: float, sorted_values: list[float]) -> bool:
    i = bisect_left(sorted_values, value)
    for j in (i - 1, i):
        if 0 <= j < len(sorted_values) and abs(sorted_values[j] - value) <= 1e-9:
            return True
    return False


@dataclass(frozen=True, slots=True)
class _Outcome:
    """What the station programme gives for one order.

    Attributes
    ----------
    route
        ``(steps, estimated duration)``, ``None`` when no route fits.
    failed
        Position of the first visit no state could perform (``len(order)``
        when only the final send was missing); ``-1`` on success.
    layers
        The states at the start of each gap ``k`` (before its stations), as
        far as the programme got; ``layers[k]`` depends on ``order[:k]`` only.
    work
        States expanded (summed over the gaps the programme went through, in
        every run of it), plus one per :data:`_SCANS_PER_WORK` targets of pure
        navigations scanned: a machine-free measure of its cost.
    free
        The first gap where a state may refuel: ``layers[:free + 1]`` hold no
        refuelled state, so they are the same for any ASV timetable.
    wide
        The layers (and ``free``) of the wider tries with pure navigations
        that ran, by their ``burns`` (1, 2); like ``layers``, ``wide[b][0][k]``
        depends on ``order[:k]`` only.
    """

    route: tuple[tuple[Step, ...], float] | None
    failed: int
    layers: list[list[_State]]
    work: int = 0
    free: int = 0
    wide: dict[int, tuple[list[list[_State]], int]] = field(default_factory=dict)


def _insert_stations(
    instance: PlanningInstance,
    vehicle: _Vehicle,
    order: Sequence[VisitOption],
    must_send: bool,
    fills: bool = False,
) -> tuple[tuple[Step, ...], float] | None:
    """Best route (steps, estimated duration) for ``order``, or ``None`` when none fits."""
    return _station_programme(instance, vehicle, order, must_send, fills=fills).route


#: Most units a fill adds to one store (unless the route would otherwise never
#: send): every unit filled brings the next send of that store forward.
_FILL_MOST = 2
#: Work units one filled state counts (it is sent, refuelled and carried on
#: like a state of the layer): measured on problem_3 with one AUV (30 s, no
#: ceiling, fills in every programme), 1 unit took the solve from 18.5 s
#: without fills to 35.7 s, 3 units to 22.8 s.
_FILL_WORK = 3

#: Refuels after a pure navigation the programme tries from one state at most
#: (one per dock; see :func:`_burns_toward`).  Above the paper's missions'
#: three docks, so that their plans are those of a programme that tries every
#: dock.  With 30 docks (a generated 271-goal mission, 4 AUVs) trying every
#: dock made up to 30 such states per state, most of them pruned after the
#: next visit; with 6, five generated missions of 8 to 30 docks got the same
#: plans in both modes (30 s, no ceiling, 2 workers, seed 0), and the
#: 271-goal mission's solves took 17 % (``ga``) and 27 % (``joint``) less time.
_BURN_DOCKS = 6

#: Refuels in a row the programme tries after a refuel from whose dock even a
#: full battery cannot reach the next visit (see :func:`_programme`'s
#: ``hops``): a transit across docks that each lie within one charge.
_HOPS = 3


def _burns_toward(
    vehicle: _Vehicle, burns: Sequence[tuple[_Burn, float]], toward: str | None
) -> list[tuple[_Burn, float]]:
    r"""At most :data:`_BURN_DOCKS` + 1 of ``burns`` (refuels after a pure
    navigation, each with its wait for the ASV), in their order.

    With ``t_b`` the refuel's time (navigation, wait and refuel) and
    ``\ell(w_b, v)`` the leg from its waypoint to ``toward`` (``v``; 0 when it
    is the same waypoint or ``None``), the :data:`_BURN_DOCKS` with the least
    ``t_b + \ell_t(w_b, v)`` (the earliest arrival at ``v``), ties by order, and
    the one with the least drain ``\ell_e(w_b, v)`` (the most energy on
    arrival, the other end of the front the programme keeps).  A heuristic
    cut, not a dominance: a dropped refuel may still have suited a later
    visit or a send.
    """

    def leg(b: _Burn) -> tuple[float, float]:
        if toward is None or toward == b.waypoint:
            return (0.0, 0.0)
        found = vehicle.leg(b.waypoint, toward)
        return (math.inf, math.inf) if found is None else found

    legs = [leg(b) for b, _ in burns]
    soonest = sorted(
        range(len(burns)), key=lambda i: (burns[i][0].time + burns[i][1] + legs[i][0], i)
    )
    kept = set(soonest[:_BURN_DOCKS])
    kept.add(min(range(len(burns)), key=lambda i: (legs[i][1], i)))
    return [burns[i] for i in sorted(kept)]


#: Targets of pure navigations the programme scans per unit of its work (one
#: unit: one state expanded); measured on a 2-core machine, a scan takes
#: 0.25-0.5 microseconds and a state about 12.5 (``benchmarks/improve.py --calibrate``).
_SCANS_PER_WORK = 24


def _station_programme(
    instance: PlanningInstance,
    vehicle: _Vehicle,
    order: Sequence[VisitOption],
    must_send: bool,
    resume: tuple[int, list[list[_State]], int] | None = None,
    fallback: bool = True,
    asv: AsvTimetable | None = None,
    wide_resume: Mapping[int, tuple[int, list[list[_State]], int]] | None = None,
    fills: bool = False,
) -> _Outcome:
    """The dynamic programme of :func:`_insert_stations`, with its failure point.

    ``resume = (k, layers, free)`` starts at gap ``k`` from ``layers[k]``,
    the layers of an order with the same first ``k`` visits (their outcome's
    ``free``), planned against the same timetable unless ``k <= free``.

    Pure navigations come in only when no route fits without them, and then
    in two widening tries from the start (when ``fallback`` holds): a refuel
    after one for the states that cannot go on to the next visit, then for
    every state too full to refuel (an earlier burn may be what avoids a later
    dead end).  So an order with a route that needs none gets that route.
    Each try keeps its own layers (``_Outcome.layers`` are always the first
    try's), and ``wide_resume[b]`` resumes the try with ``burns = b`` as
    ``resume`` does the first, so resuming never changes a result.  With
    ``asv``, each refuel also waits for the ASV as the timetable has it (the
    layers then hold for that timetable only).

    With ``fills`` every try may top a store up before a send (see the module
    docstring).
    """
    outcome = _programme(instance, vehicle, order, must_send, resume, burns=0, asv=asv, fills=fills)
    if outcome.route is not None or not fallback:
        return outcome
    work = outcome.work
    wide: dict[int, tuple[list[list[_State]], int]] = {}
    for burns in (1, 2):
        again = wide_resume.get(burns) if wide_resume is not None else None
        wider = _programme(
            instance, vehicle, order, must_send, again, burns=burns, asv=asv, fills=fills
        )
        work += wider.work
        wide[burns] = (wider.layers, wider.free)
        if wider.route is not None:
            return replace(outcome, route=wider.route, failed=wider.failed, work=work, wide=wide)
    return replace(outcome, work=work, wide=wide)


def _programme(
    instance: PlanningInstance,
    vehicle: _Vehicle,
    order: Sequence[VisitOption],
    must_send: bool,
    resume: tuple[int, list[list[_State]], int] | None,
    *,
    burns: int,
    asv: AsvTimetable | None = None,
    fills: bool = False,
) -> _Outcome:
    """One run of :func:`_station_programme`'s dynamic programme (``burns``: 0 no
    pure navigations, 1 for states that cannot go on, 2 for every state;
    ``asv``: the other AUVs' bookings of the ASV, which refuels wait for;
    ``fills``: whether a store may be topped up before a send)."""
    n = len(order)
    positions = [vehicle.start] + [o.waypoint for o in order]
    fillable = [
        fills and vehicle.tc is not None and instance.can_fill(vehicle.name, p) for p in positions
    ]
    overflow = _overflow(vehicle, order)
    if overflow is not None and not any(fillable[: overflow + 1]):
        return _Outcome(None, overflow, [])  # a store overflows before any fill could help
    due_i = [o.image_units > 0 for o in order] + [False]
    due_s = [o.sample_units > 0 for o in order] + [False]
    cap_i, cap_s = vehicle.image_cap, vehicle.sample_cap
    m = _FLOAT_MARGIN
    top = vehicle.refuel_top - m  # the dominance split (refuels that sail first reach above)
    tc = vehicle.tc
    send_time = float(instance.send_duration()) + _SEP
    send_req: dict[tuple[bool, bool], tuple[float, float]] = {}
    send_steps: dict[tuple[bool, bool], Step] = {}
    if tc is not None:
        for combo in ((True, False), (False, True), (True, True)):
            req, drain = instance.transmit_energy(vehicle.name, *combo)
            send_req[combo] = (float(req), float(drain))
            send_steps[combo] = Step.transmit(tc, image=combo[0], sample=combo[1])

    work = 0  # states expanded
    scanned = [0]  # targets of pure navigations scanned, _SCANS_PER_WORK to a unit

    def spent() -> int:
        return work + scanned[0] // _SCANS_PER_WORK

    def asv_wait(pos: str, t: float, dock: str) -> float:
        """The wait for the ASV of a refuel from ``pos`` that starts at ``t``."""
        if asv is None:
            return 0.0
        before, action = vehicle.refuel_parts(pos)
        return asv.earliest(t + before, dock, action) - t - before

    def refuel(pos: str, e: float) -> tuple[str, float, float] | None:
        info = vehicle.refuel(pos)
        if info is None:
            return None
        dock, least, most, duration = info
        if e < least + m or e > most - m:
            return None
        return dock, vehicle.after_refuel, duration

    def transmit(pos: str, e: float, image: bool, sample: bool) -> tuple[float, float] | None:
        assert tc is not None
        leg = vehicle.leg(pos, tc)
        if leg is None:
            return None
        t, drain = leg
        if pos != tc:
            if e < drain + vehicle.reserve + m:
                return None
            e -= drain
        req, used = send_req[(image, sample)]
        if e < req + m:
            return None
        return e - used, t + send_time * (int(image) + int(sample))

    def with_send(st: _State, pos: str, ci: bool, cs: bool) -> tuple[_State, str] | None:
        assert tc is not None
        out = transmit(pos, st.energy, ci, cs)
        if out is None:
            return None
        e2, dt = out
        return (
            _State(
                e2,
                st.time + dt,
                0 if ci else st.image,
                0 if cs else st.sample,
                True,
                _Trail(st.trail, send_steps[(ci, cs)]),
            ),
            tc,
        )

    def with_fill(st: _State, pos: str, fi: int, fs: int) -> _State | None:
        """``st`` after a fill at ``pos`` of ``fi`` image and ``fs`` sample units."""
        out = vehicle.fill(pos, fi, fs)
        if out is None or st.energy < out[1] + m:
            return None
        step, _, used, dt = out
        return _State(
            st.energy - used,
            st.time + dt,
            st.image + fi,
            st.sample + fs,
            st.sent_any,
            _Trail(st.trail, step),
        )

    def with_refuel(st: _State, pos: str, burn: bool) -> list[tuple[_State, str]]:
        """The refuel from ``pos``, or when ``st`` is too full for it and ``burn``,
        the fastest refuel per dock after one pure navigation that burns the surplus."""
        out = refuel(pos, st.energy)
        if out is not None:
            refuelled[0] = min(refuelled[0], gap[0])
            dock, e2, dt = out
            return [
                (
                    _State(
                        e2,
                        st.time + dt + asv_wait(pos, st.time, dock),
                        st.image,
                        st.sample,
                        st.sent_any,
                        _Trail(st.trail, vehicle.refuel_step(dock)),
                    ),
                    dock,
                )
            ]
        info = vehicle.refuel(pos)
        e = st.energy
        if not burn or (info is not None and e < info[2] - m):
            return []  # too empty: a navigation would only drain more
        found: list[tuple[_State, str]] = []
        refuelled[0] = min(refuelled[0], gap[0])
        # the work counts a scan of every burn, which the choice's cache saves
        scanned[0] += len(vehicle.burns(pos))
        burns: list[tuple[_Burn, float]] = []
        for b in vehicle.burn_choices(pos, e):
            wait = 0.0
            if asv is not None:
                info = vehicle.refuel(b.waypoint)
                assert info is not None
                wait = asv_wait(b.waypoint, st.time + b.time - info[3], b.dock)
            burns.append((b, wait))
        if len(burns) > _BURN_DOCKS:
            # many docks: the refuels from which the next visit (the TC at the
            # end) is reached soonest, and the one that reaches it fullest
            burns = _burns_toward(vehicle, burns, order[gap[0]].waypoint if gap[0] < n else tc)
        for b, wait in burns:
            state = _State(
                vehicle.after_refuel,
                st.time + b.time + wait,
                st.image,
                st.sample,
                st.sent_any,
                _Trail(_Trail(st.trail, b.navigate), b.refuel),
            )
            found.append((state, b.dock))
        return found

    first = 0
    layers: list[list[_State]] = [
        [_State(vehicle.energy0, 0.0, vehicle.image0, vehicle.sample0, False, None)]
    ]
    if resume is not None:
        first = resume[0]
        layers = resume[1][: first + 1]
    layer = layers[first]
    gap = [first]  # the gap being expanded
    # the first gap with a refuel option: this run's, or the resumed layers'
    refuelled = [n if resume is None or first <= resume[2] else resume[2]]
    inspected_before = [False] * (n + 1)
    entered: set[str] = set()
    for k in range(1, n + 1):
        inspected_before[k] = positions[k] in entered
        entered.add(positions[k])

    def stuck(e: float, pos: str, k: int) -> bool:
        """Whether a state at ``pos`` in gap ``k`` may refuel after a pure navigation
        (with ``burns == 1``: when it cannot go on to the next visit)."""
        if burns == 0:
            return False
        if k == n or burns == 2:
            return True
        return blocked(e, pos, k)

    def blocked(e: float, pos: str, k: int) -> bool:
        """Whether a state at ``pos`` with ``e`` cannot go on to visit ``k + 1``."""
        nxt = order[k]
        required = vehicle.visit(nxt)[0]
        if pos == nxt.waypoint:
            return (nxt.must_navigate_in and not inspected_before[k + 1]) or e < required + m
        leg = vehicle.leg(pos, nxt.waypoint)
        return leg is None or e < leg[1] + vehicle.reserve + m or e - leg[1] < required + m

    def hops(
        found: list[tuple[_State, str]],
        k: int,
        send: Sequence[tuple[bool, bool]] = (),
    ) -> list[tuple[_State, str]]:
        """Refuels after ``found``'s refuels: from a dock whence even a full battery
        cannot reach the next visit (with ``send``: cannot make any of those
        sends at the TC), a pure navigation and a refuel at another dock's
        window, up to :data:`_HOPS` times in a row (a transit from dock to
        dock; only where pure navigations are planned)."""
        if burns == 0 or not found or (k >= n and not send):
            return []

        def blocked_at(e: float, dock: str) -> bool:
            if send:
                return dock != tc and all(transmit(dock, e, ci, cs) is None for ci, cs in send)
            return dock != order[k].waypoint and blocked(e, dock, k)

        # every refuel of ``found`` and every hop leaves the same energy and
        # stores, so of the states at one dock only the earliest counts
        known: dict[str, float] = {}
        for st, dock in found:
            known[dock] = min(known.get(dock, math.inf), st.time)
        soonest: dict[str, _State] = {}
        frontier = found
        for _ in range(_HOPS):
            reached: dict[str, _State] = {}
            for st, dock in frontier:
                if not blocked_at(st.energy, dock):
                    continue
                for hop, to in with_refuel(st, dock, True):
                    if hop.time < known.get(to, math.inf):
                        known[to] = hop.time
                        reached[to] = hop
            soonest.update(reached)
            frontier = [(st, dock) for dock, st in reached.items()]
        return [(st, dock) for dock, st in soonest.items()]

    def send_and_go_on(
        options: list[tuple[_State, str]],
        base: _State,
        pos: str,
        ci: bool,
        cs: bool,
        k: int,
        needed: bool = False,
    ) -> None:
        """Add the send from ``pos`` to ``options``, then the refuels after it and
        their hops (before the last visit; with ``needed``, only when the send
        leaves the AUV unable to go on to the next visit)."""
        sent = with_send(base, pos, ci, cs)
        if sent is None:
            return
        options.append(sent)
        if k < n and (not needed or blocked(sent[0].energy, sent[1], k)):
            after_send = with_refuel(*sent, stuck(sent[0].energy, sent[1], k))
            options.extend(after_send)
            options.extend(hops(after_send, k))

    for k in range(first, n + 1):
        here = positions[k]
        gap[0] = k
        expanded: list[tuple[_State, str]] = []
        work += len(layer)
        for s in layer:
            # gap actions: sends of full stores, and of stores a fill tops up here
            options: list[tuple[_State, str]] = [(s, here)]
            combos: list[tuple[bool, bool]] = []
            filled: list[tuple[bool, bool, _State]] = []
            if tc is not None:
                useful_any = must_send and not s.sent_any
                for ci, cs in ((True, False), (False, True), (True, True)):
                    fi = cap_i - s.image if ci else 0
                    fs = cap_s - s.sample if cs else 0
                    if not (fi or fs):
                        if (ci and due_i[k]) or (cs and due_s[k]) or useful_any:
                            combos.append((ci, cs))
                        continue
                    # a fill tops one store up by a little where the other,
                    # full, is sent as due (or any store, when a send is missing)
                    riding = ci and cs and ((not fi and due_i[k]) or (not fs and due_s[k]))
                    if not fillable[k] or (
                        not useful_any and (not riding or fi > _FILL_MOST or fs > _FILL_MOST)
                    ):
                        continue
                    topped = with_fill(s, here, fi, fs)
                    if topped is not None:
                        filled.append((ci, cs, topped))

            work += _FILL_WORK * len(filled)
            for ci, cs, base in [(ci, cs, s) for ci, cs in combos] + filled:
                send_and_go_on(options, base, here, ci, cs, k)
            if k < n or combos:
                # at the end a refuel only serves a send that needs the energy
                refuels = with_refuel(s, here, stuck(s.energy, here, k))
                for r in refuels:
                    if k < n:
                        options.append(r)
                    # refuel, send, and refuel again where the send leaves
                    # the next visit out of reach (a TC far from the docks)
                    for ci, cs in combos:
                        send_and_go_on(options, r[0], r[1], ci, cs, k, needed=True)
                if k < n:
                    options.extend(hops(refuels, k))
                # refuels in a row towards the TC, then the send due
                for r in hops(refuels, k, combos) if combos else ():
                    for ci, cs in combos:
                        send_and_go_on(options, r[0], r[1], ci, cs, k)
            for ci, cs, base in filled:  # fill, refuel, then send
                for r in with_refuel(base, here, stuck(base.energy, here, k)):
                    sent = with_send(r[0], r[1], ci, cs)
                    if sent is not None:
                        options.append(sent)
            expanded.extend(options)

        if k == n:
            finals = [st for st, _ in expanded if st.sent_any or not must_send]
            if not finals:
                return _Outcome(None, n, layers, spent(), refuelled[0])
            best = min(finals, key=lambda st: st.time)
            return _Outcome((_unwind(best.trail), best.time), -1, layers, spent(), refuelled[0])

        nxt = order[k]
        target = nxt.waypoint
        required, used, duration = vehicle.visit(nxt)
        explores_fresh = nxt.must_navigate_in and not inspected_before[k + 1]
        goal_step = vehicle.goal_step(nxt)
        u_i, u_s = nxt.image_units, nxt.sample_units
        new_states: list[_State] = []
        for st, pos in expanded:
            # stores: a full store must be sent before more data of its kind
            if st.image + u_i > cap_i or st.sample + u_s > cap_s:
                continue
            e, t = st.energy, st.time
            if pos != target:
                leg = vehicle.leg(pos, target)
                if leg is None or e < leg[1] + vehicle.reserve + m:
                    continue
                t += leg[0]
                e -= leg[1]
            elif explores_fresh:
                continue
            if e < required + m:
                continue
            e -= used
            t += duration
            new_states.append(
                _State(
                    e,
                    t,
                    st.image + u_i,
                    st.sample + u_s,
                    st.sent_any,
                    _Trail(st.trail, goal_step),
                )
            )
        if not new_states:
            return _Outcome(None, k, layers, spent(), refuelled[0])
        by_levels: dict[tuple[int, int, bool], list[_State]] = {}
        for st in new_states:
            by_levels.setdefault((st.image, st.sample, st.sent_any), []).append(st)
        layer = [st for group in by_levels.values() for st in _prune(group, top)]
        layers.append(layer)
    raise AssertionError("unreachable")


#: Reordering rounds of :func:`_reorder`, per visit of the order.
_REORDER_ROUNDS = 2
#: Later visits tried at a failure point (the nearest ones).
_REORDER_WIDTH = 6


def _reorder(
    search: _Search, auv: str, order: list[VisitOption], must_send: bool
) -> tuple[tuple[Step, ...], float] | None:
    """Repair an order the station programme rejects, by local moves at its failure point.

    A fixed order can strand an AUV: its energy is above the refuel bound
    but below what the next leg and visit need (or a full store must be sent
    first and the trip leaves it so).  At the first visit ``k`` no state can
    perform, the moves tried are: one of the nearest later visits first
    (burning energy on a cheap visit, or one that needs no send), and visit
    ``k`` itself a few places later.  The move that gets the programme
    furthest is kept, until a route fits or no move helps.
    """
    instance = search.instance
    vehicle = search.vehicle(auv)
    outcome = _station_programme(instance, vehicle, order, must_send)
    search.programmes += 1
    current = list(order)
    n = len(current)
    tt = vehicle.travel_time
    for _ in range(_REORDER_ROUNDS * n + 1):
        if outcome.route is not None:
            return outcome.route
        k = outcome.failed
        if not 0 <= k <= n or n == 0:
            return None
        here = current[k - 1].waypoint if k > 0 else vehicle.start
        later = sorted(range(k + 1, n), key=lambda j: (tt(here, current[j].waypoint), j))
        trials: list[list[VisitOption]] = []
        for j in range(k + 1, min(n, k + 1 + _REORDER_WIDTH // 2)):
            trials.append(current[:k] + current[k + 1 : j + 1] + [current[k]] + current[j + 1 :])
        for j in later:
            trials.append([*current[:k], current[j], *current[k:j], *current[j + 1 :]])
        # earlier visits postponed to the end: the AUV leaves with more energy
        postponed = [
            (r, current[:r] + current[r + 1 :] + [current[r]])
            for r in range(min(k, n - 1) - 1, max(-1, k - 1 - _REORDER_WIDTH), -1)
        ]
        if k == n:
            # only the final send failed: end on another visit
            postponed += [
                (j, [*current[:j], current[n - 1], *current[j : n - 1]])
                for j in range(n - 2, max(-1, n - 2 - _REORDER_WIDTH), -1)
            ]
        best: tuple[int, list[VisitOption], _Outcome] | None = None
        progressing = 0
        for at, trial in [(k, t) for t in trials] + postponed:
            if trial[0].waypoint == vehicle.start and trial[0].must_navigate_in:
                continue
            resume = (at, outcome.layers, outcome.free) if len(outcome.layers) > at else None
            result = _station_programme(instance, vehicle, trial, must_send, resume)
            search.programmes += 1
            if result.route is not None:
                if evaluate_route(instance, auv, result.route[0]).feasible:
                    return result.route
                continue
            progress = result.failed if result.failed >= 0 else n
            if progress <= k:
                continue
            if best is None or progress > best[0]:
                best = (progress, trial, result)
            progressing += 1
            if progressing >= _REORDER_WIDTH and at == k:
                break
        if best is None:
            return None
        _, current, outcome = best
    return None


def _plan_route(
    search: _Search,
    auv: str,
    groups: Collection[int],
    must_send: bool,
    preferred: Sequence[int] = (),
    fills: bool = False,
) -> _Route | None:
    """Best exact-feasible route of ``auv`` over ``groups`` (``None`` when none is found).

    Results are cached per search.  Once the budget is spent the first
    feasible candidate order is taken.  With ``fills``, when no candidate
    order has a route (repairs included), the orders are tried again with
    fills, and the first route found is taken.
    """
    key = (auv, frozenset(groups), must_send, tuple(preferred), fills)
    if key in search._routes:
        return search._routes[key]
    instance = search.instance
    vehicle = search.vehicle(auv)
    best: _Route | None = None
    if not groups and not must_send:
        best = _Route((), 0.0)
    else:
        orders = _candidate_orders(search, auv, groups, preferred) if groups else [[]]
        for order in orders:
            found = _insert_stations(instance, vehicle, order, must_send)
            search.programmes += 1
            if found is not None:
                steps, estimate = found
                if evaluate_route(instance, auv, steps).feasible and (
                    best is None or estimate < best.estimate
                ):
                    best = _Route(steps, estimate)
            if best is not None and search.expired():
                break
        if best is None and groups:
            for order in orders:
                repaired = _reorder(search, auv, order, must_send)
                if repaired is not None:
                    best = _Route(*repaired)
                    break
        if best is None and fills:
            # the stores may be what no route fits: fills, in the same orders
            for order in orders:
                found = _insert_stations(instance, vehicle, order, must_send, fills=True)
                search.programmes += 1
                if found is not None and evaluate_route(instance, auv, found[0]).feasible:
                    best = _Route(*found)
                    break
    search._routes[key] = best
    return best


# ---------------------------------------------------------------------------
# fleet level
# ---------------------------------------------------------------------------


def _data_potential(instance: PlanningInstance, auv: str, groups: Collection[int]) -> bool:
    """Whether ``auv`` may send and its groups (in any order) make a store exactly full."""
    return instance.can_transmit(auv) and instance.visits_fill_a_store(auv, groups)


def construct_schedule(
    instance: PlanningInstance,
    assignment: Mapping[str, Collection[int]],
    *,
    time_limit: float | None = None,
    orders: Mapping[str, Sequence[int]] | None = None,
) -> HeuristicResult:
    """Build a complete, valid, timed schedule for ``instance``.

    Parameters
    ----------
    instance
        The compiled mission.
    assignment
        Visit groups per AUV (e.g. :meth:`Allocation.groups`); every group of
        the instance must be assigned to exactly one AUV able to perform it.
    time_limit
        Seconds the construction should take at most (``None``: no limit).
        When they run out the remaining routes are planned with their first
        candidate order only (see the module docstring), so the first
        complete schedule is returned.
    orders
        Preferred visit orders per AUV (group indices, e.g. from
        :func:`hint_schedule`), tried first; groups an AUV is assigned but
        its preferred order does not list are inserted where they add the
        least travel, and listed groups it is not assigned are ignored.

    Returns
    -------
    HeuristicResult
        The timed schedule and its exported makespan.

    Raises
    ------
    HeuristicError
        When no valid schedule was found, with the reason.
    """
    t0 = time.perf_counter()
    if time_limit is not None and not time_limit >= 0:
        raise HeuristicError(f"time_limit must be >= 0, got {time_limit!r}")
    search = _Search(instance, time_limit)
    names = [a.name for a in instance.auvs]
    owner: dict[int, str] = {}
    for auv, groups in assignment.items():
        if auv not in names:
            raise HeuristicError(f"assignment names unknown AUV {auv!r}")
        for g in groups:
            if g in owner:
                raise HeuristicError(f"visit group {g} is assigned to {owner[g]} and {auv}")
            if instance.option(auv, g) is None:
                raise HeuristicError(f"{auv} cannot perform visit group {g}")
            owner[g] = auv
    missing = [g.index for g in instance.groups if g.index not in owner]
    if missing:
        raise HeuristicError(f"visit groups {missing} are assigned to no AUV")
    preferred = {a: tuple(orders.get(a, ())) if orders is not None else () for a in names}
    work: dict[str, set[int]] = {a: set() for a in names}
    for g, a in owner.items():
        work[a].add(g)
    moved: list[int] = []

    routes: dict[str, _Route] = {}
    for auv in names:
        route = _plan_route(search, auv, work[auv], False, preferred[auv])
        if route is None:
            route = _repair(search, auv, work, routes, moved, preferred)
        routes[auv] = route

    if instance.needs_transmission and not any(
        s.kind is StepKind.TRANSMIT for r in routes.values() for s in r.steps
    ):
        _add_transmission(search, work, routes, moved, preferred)

    schedule = Schedule({a: routes[a].steps for a in names})
    exported = export_schedule(instance, schedule, order="dispatch")
    timed = exported.timed_schedule(schedule)
    return HeuristicResult(
        schedule=timed,
        makespan=exported.makespan,
        seconds=time.perf_counter() - t0,
        moved=tuple(moved),
        budget_exhausted=search.exhausted,
        programmes=search.programmes,
        legs=sum(len(v._leg) for v in search._vehicles.values()),
    )


def _repair(
    search: _Search,
    auv: str,
    work: dict[str, set[int]],
    routes: dict[str, _Route],
    moved: list[int],
    preferred: Mapping[str, Sequence[int]],
) -> _Route:
    """Move groups off ``auv`` until its route fits; the receivers must still fit."""
    instance = search.instance
    vehicle = search.vehicle(auv)
    # hardest first: farthest from the AUV's start
    ranked = sorted(
        work[auv],
        key=lambda g: -vehicle.travel_time(vehicle.start, instance.groups[g].waypoint),
    )
    for g in ranked:
        # the receiver whose route stays shortest (first in fleet order on ties)
        receiver: tuple[float, str, _Route] | None = None
        for other in (a.name for a in instance.auvs):
            if other == auv or instance.option(other, g) is None:
                continue
            trial = _plan_route(search, other, work[other] | {g}, False, preferred[other])
            if trial is None:
                continue
            if receiver is None or trial.estimate < receiver[0]:
                receiver = (trial.estimate, other, trial)
            if search.expired():
                break
        if receiver is None:
            continue
        _, other, trial = receiver
        work[auv].discard(g)
        work[other].add(g)
        moved.append(g)
        if other in routes:
            routes[other] = trial
        route = _plan_route(search, auv, work[auv], False, preferred[auv])
        if route is not None:
            return route
    blocked = sorted(work[auv])
    names = ", ".join(instance.groups[g].name for g in blocked[:5])
    raise HeuristicError(
        f"no valid route found for {auv} over visit groups {names}"
        f"{' ...' if len(blocked) > 5 else ''} (energy or storage), and no other AUV can take "
        "them"
    )


def _add_transmission(
    search: _Search,
    work: dict[str, set[int]],
    routes: dict[str, _Route],
    moved: list[int],
    preferred: Mapping[str, Sequence[int]],
) -> None:
    """Make one AUV send a full store (the data goal), as cheaply as possible.

    First an AUV whose visits fill a store exactly, then groups moved to
    the AUV able to collect the most, and last a store topped up with extra
    takes (a fill) where an AUV's visits are.
    """
    instance = search.instance
    longest = max((r.estimate for r in routes.values()), default=0.0)

    def send_where_cheapest(fills: bool) -> bool:
        """The AUV whose route grows least sends (by its visits' stores, or
        with ``fills`` one topped up); whether one can."""
        best: tuple[float, str, _Route] | None = None
        for auv in sorted(routes):
            able = (
                instance.can_transmit(auv) and instance.fills_a_store(auv, work[auv])
                if fills
                else _data_potential(instance, auv, work[auv])
            )
            if not able:
                continue
            trial = _plan_route(search, auv, work[auv], True, preferred[auv], fills=fills)
            if trial is None:
                continue
            score = max(longest, trial.estimate)
            if best is None or (score, trial.estimate) < (best[0], best[2].estimate):
                best = (score, auv, trial)
        if best is not None:
            routes[best[1]] = best[2]
        return best is not None

    if send_where_cheapest(fills=False):
        return
    # move data-carrying groups to the AUV able to collect the most
    for auv in sorted(routes, key=lambda a: -_potential_units(instance, a, work[a])):
        if not instance.can_transmit(auv):
            continue
        taken = set(work[auv])
        donors: list[tuple[float, int, str]] = []
        vehicle = search.vehicle(auv)
        for other in routes:
            if other == auv:
                continue
            for g in work[other]:
                o = instance.option(auv, g)
                if o is not None and (o.image_units or o.sample_units):
                    donors.append((vehicle.travel_time(vehicle.start, o.waypoint), g, other))
        donors.sort()
        taken_from: dict[int, str] = {}
        for _, g, other in donors:
            taken.add(g)
            taken_from[g] = other
            if not _data_potential(instance, auv, taken):
                continue
            trial = _plan_route(search, auv, taken, True, preferred[auv])
            if trial is None:
                continue
            new_routes: dict[str, _Route] = {}
            ok = True
            for donor in set(taken_from.values()):
                rest = work[donor] - set(taken_from)
                r = _plan_route(search, donor, rest, False, preferred[donor])
                if r is None:
                    ok = False
                    break
                new_routes[donor] = r
            if not ok:
                continue
            for moved_g, donor in taken_from.items():
                work[donor].discard(moved_g)
                work[auv].add(moved_g)
                moved.append(moved_g)
            routes.update(new_routes)
            routes[auv] = trial
            return
    # last, a store topped up with extra takes where the AUV's visits are
    if send_where_cheapest(fills=True):
        return
    raise HeuristicError(
        "the data goal needs a transmission, but no AUV can fill a store exactly (by its "
        "visits or with extra takes where they are) and reach the transmission centre with "
        "the visits available"
    )


def _potential_units(instance: PlanningInstance, auv: str, groups: Collection[int]) -> int:
    v = instance.mission.auv(auv)
    total = v.initial_image_data + v.initial_sample_data
    for g in groups:
        o = instance.option(auv, g)
        if o is not None:
            total += o.image_units + o.sample_units
    return total


# ---------------------------------------------------------------------------
# warm starts
# ---------------------------------------------------------------------------

_GOAL_ACTIONS: dict[str, tuple[GoalKind, int]] = {
    Action.EXPLORE: (GoalKind.EXPLORE, 2),
    Action.TAKE_IMAGE: (GoalKind.IMAGE, 1),
    Action.TAKE_SAMPLE: (GoalKind.SAMPLE, 1),
    Action.APPROACH: (GoalKind.TARGET, 1),
    Action.IDENTIFY: (GoalKind.TARGET, 1),
}


def hint_schedule(instance: PlanningInstance, hint: TimedPlan | Schedule) -> Schedule:
    """The steps of ``hint`` that still apply to ``instance``, as a schedule without times.

    ``hint`` may plan a different version of the mission (e.g. the rest of an
    old plan after replanning): goal visits are kept for the goals the
    instance still has, each visit group once (its first visit), in the
    hint's order; transmissions and refuels are kept as they are; steps of
    AUVs the instance does not have are dropped.

    Parameters
    ----------
    instance
        The compiled mission.
    hint
        A timed plan (goal actions are mapped to the instance's visit groups
        by their goals), or a schedule of this instance (its visit groups are
        kept when the instance has them at the same waypoint).

    Returns
    -------
    Schedule
        A route per AUV of the instance (possibly empty); the routes need not
        be feasible (see :func:`~cpfleet.planning.routes.evaluate_route`).
    """
    names = {a.name.lower(): a.name for a in instance.auvs}
    routes: dict[str, list[Step]] = {a.name: [] for a in instance.auvs}
    used: set[int] = set()
    if isinstance(hint, Schedule):
        for auv, route in hint.routes.items():
            target = names.get(auv.lower())
            if target is None:
                continue
            for step in route:
                if step.kind is StepKind.GOAL:
                    g = step.group
                    if (
                        g is None
                        or not 0 <= g < instance.group_count
                        or instance.groups[g].waypoint != step.waypoint
                        or g in used
                    ):
                        continue
                    used.add(g)
                    routes[target].append(Step.goal(g, step.waypoint))
                elif step.kind is StepKind.TRANSMIT:
                    routes[target].append(
                        Step.transmit(step.waypoint, image=step.send_image, sample=step.send_sample)
                    )
                elif step.kind is StepKind.NAVIGATE:
                    routes[target].append(Step.navigate(step.waypoint))
                elif step.kind is StepKind.FILL:
                    routes[target].append(replace(step, start=None))
                else:
                    routes[target].append(Step.refuel(step.waypoint))
        return Schedule({a: tuple(r) for a, r in routes.items()})

    group_of: dict[tuple[GoalKind, str], int] = {}
    for group in instance.groups:
        for goal in group.goals:
            group_of[(goal.kind, goal.target.lower())] = group.index
    waypoints = {w.lower(): w for w in instance.mission.waypoint_names}
    tc = instance.transmission_centre
    for action in hint.actions:
        if action.name == Action.REFUEL:
            if len(action.args) < 4:
                continue
            refueller = names.get(action.args[1])
            origin = waypoints.get(action.args[2])
            dock = waypoints.get(action.args[3])
            if refueller is not None and dock is not None:
                trail = routes[refueller]
                here = trail[-1].waypoint if trail else instance.mission.auv(refueller).start
                sails_first = (
                    origin == dock
                    and instance.refuel_dock(refueller, here) == dock
                    and instance.refuel_sails_first(refueller, here, dock)
                )
                if origin is not None and origin != here and not sails_first:
                    # the AUV sailed to the refuel's origin for nothing else
                    trail.append(Step.navigate(origin))
                trail.append(Step.refuel(dock))
            continue
        if not action.args:
            continue
        actor = names.get(action.args[0])
        if actor is None:
            continue
        trail = routes[actor]
        if action.name in (Action.SEND_IMAGE, Action.SEND_SAMPLE):
            if tc is None:
                continue
            image = action.name == Action.SEND_IMAGE
            last = trail[-1] if trail else None
            if (
                last is not None
                and last.kind is StepKind.TRANSMIT
                and not (last.send_image if image else last.send_sample)
            ):
                trail[-1] = Step.transmit(
                    tc, image=last.send_image or image, sample=last.send_sample or not image
                )
            else:
                trail.append(Step.transmit(tc, image=image, sample=not image))
            continue
        spec = _GOAL_ACTIONS.get(action.name)
        if spec is None or len(action.args) <= spec[1]:
            continue
        kind, position = spec
        g = group_of.get((kind, action.args[position]))
        if g is None:
            continue
        last = trail[-1] if trail else None
        if last is not None and last.kind is StepKind.GOAL and last.group == g:
            continue
        if g in used:
            continue
        used.add(g)
        trail.append(Step.goal(g, instance.groups[g].waypoint))
    return Schedule({a: tuple(r) for a, r in routes.items()})


# ---------------------------------------------------------------------------
# public access to one AUV's station programme (for improvement stages)
# ---------------------------------------------------------------------------


@dataclass(frozen=True, eq=False)
class StationPlan:
    """What the refuel/send programme gives one visit order (:meth:`RoutePlanner.stations`).

    Attributes
    ----------
    groups
        The visit order (group indices).
    must_send
        Whether the route had to transmit at least once.
    steps
        The route: the visits with the refuel and transmission steps the
        programme inserted; ``None`` when no route fits the order.  Found in
        floating point: check it with :func:`~cpfleet.planning.routes.evaluate_route`.
    estimate
        Its duration in floating point, without waits for the ASV or the
        channel (``inf`` when no route fits).
    failed
        Position of the first visit no state could perform (``len(groups)``
        when only the final send was missing); ``-1`` on success.
    work
        States the programme expanded for it and targets of pure navigations
        it scanned (a machine-free cost).
    timetable
        The other AUVs' bookings of the ASV it was planned against (``None``:
        none); ``estimate`` includes the waits it predicts.
    """

    groups: tuple[int, ...]
    must_send: bool
    steps: tuple[Step, ...] | None
    estimate: float
    failed: int
    _layers: list[list[_State]]
    work: int = 0
    timetable: AsvTimetable | None = None
    _free: int = 0
    _wide: dict[int, tuple[list[list[_State]], int]] = field(default_factory=dict)

    def resumable(self, shared: int) -> bool:
        """Whether an order sharing its first ``shared`` visits with this one can resume."""
        return 0 < shared < len(self._layers)

    def resume_gap(self, shared: int, timetable: AsvTimetable | None) -> int:
        """The gap an order sharing its first ``shared`` visits resumes at when planned
        against ``timetable`` (0: from the start): another timetable resumes
        only before the first gap where a state may refuel."""
        if timetable != self.timetable:
            shared = min(shared, self._free)
        return shared if self.resumable(shared) else 0


class RoutePlanner:
    """The station programme of one AUV (the heuristic's step 2), with its leg caches.

    A planner keeps the AUV's floating-point travel data between calls, so
    that an improvement stage can re-plan many visit orders cheaply.

    Parameters
    ----------
    instance
        The compiled mission.
    auv
        The AUV's name.
    fallback
        Whether an order no route fits without them is tried again with a
        pure navigation open to every state too full to refuel (see
        :func:`_station_programme`; the first try has them only where a
        state cannot go on).
    fills
        Whether the programme may top a store up before a send.
    """

    def __init__(
        self, instance: PlanningInstance, auv: str, *, fallback: bool = True, fills: bool = False
    ) -> None:
        self.instance = instance
        self.auv = auv
        self.fallback = fallback
        self.fills = fills
        self._vehicle = _Vehicle(instance, auv)

    @property
    def start(self) -> str:
        """The AUV's start waypoint."""
        return self._vehicle.start

    def travel_time(self, a: str, b: str) -> float:
        """Navigation time ``a -> b`` plus one separation (``1e12`` when impossible)."""
        return self._vehicle.travel_time(a, b)

    def _options(self, groups: Sequence[int]) -> list[VisitOption]:
        out = []
        for g in groups:
            o = self.instance.option(self.auv, g)
            if o is None:
                raise ValueError(f"{self.auv} cannot perform visit group {g}")
            out.append(o)
        return out

    def stations(
        self,
        groups: Sequence[int],
        must_send: bool,
        *,
        resume: StationPlan | None = None,
        shared: int = 0,
        asv: AsvTimetable | None = None,
        fallback: bool | None = None,
    ) -> StationPlan:
        """Insert the refuel and transmission steps into the visit order ``groups``.

        Parameters
        ----------
        groups
            Visit groups in order; each must have an option for the AUV.
        must_send
            Whether the route must transmit at least once (the data goal).
        resume, shared
            A plan of an order with the same first ``shared`` visits (and the
            same ``must_send``): the programme restarts from its states at
            that gap instead of from the AUV's start (same result, less work);
            only a plan made against the same timetable resumes.
        asv
            The other AUVs' bookings of the ASV: each refuel waits for the ASV
            as they leave it free (``None``: no waits).
        fallback
            Overrides the planner's ``fallback`` for this order.

        Returns
        -------
        StationPlan
            The route, or the position where the order failed.
        """
        order = self._options(groups)
        restart = None
        wide_restart: dict[int, tuple[int, list[list[_State]], int]] = {}
        if (
            resume is not None
            and resume.must_send == must_send
            and resume.groups[:shared] == tuple(groups[:shared])
        ):
            at = resume.resume_gap(shared, asv)
            if at:
                restart = (at, resume._layers, resume._free)
            if resume.timetable == asv:
                wide_restart = {
                    burns: (shared, layers, free)
                    for burns, (layers, free) in resume._wide.items()
                    if 0 < shared < len(layers)
                }
        outcome = _station_programme(
            self.instance,
            self._vehicle,
            order,
            must_send,
            restart,
            self.fallback if fallback is None else fallback,
            asv,
            wide_restart,
            self.fills,
        )
        steps, estimate = outcome.route if outcome.route is not None else (None, float("inf"))
        return StationPlan(
            tuple(groups),
            must_send,
            steps,
            estimate,
            outcome.failed,
            outcome.layers,
            outcome.work,
            asv,
            outcome.free,
            outcome.wide,
        )

    def improve_order(self, groups: Sequence[int]) -> list[int]:
        """``groups`` improved by 2-opt and or-opt on travel times (the heuristic's step 1)."""
        return [o.group.index for o in _improve(self._vehicle, self._options(groups))]
