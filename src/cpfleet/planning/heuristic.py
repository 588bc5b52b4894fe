"""A constructive heuristic: complete, valid schedules in a fraction of a second.

For every AUV and its assigned visit groups the heuristic

1. **orders** the visits: nearest neighbour from the AUV's start on navigation
   times, improved by 2-opt and or-opt moves on the open path; alternative
   orders (visits grouped by refuelling dock, the reversed tail) are tried as
   well, since the refuel window may fall better in one of them;
2. **inserts stations** into the order by dynamic programming over the gaps
   between visits.  In each gap the AUV may transmit (``T``), refuel (``R``),
   or both in either order.  The state after visit ``k`` is the energy left,
   the elapsed time and which full stores were sent; a state dominates another
   with at least the energy in no more time (a Pareto front per gap and flag
   combination).  The rules are the domain's: a refuel only from a waypoint
   with a dock, with ``d * rate + m <= e <= threshold * capacity - m`` (so the
   route must burn energy down before refuelling), a navigation needs
   ``d * rate + reserve + m``, a visit its ``energy_required + m``; a store
   must be sent exactly when full and before more data of its kind are taken.
   The store levels along a fixed order are forced (a send empties a full
   store), so only the send positions are choices;
3. makes sure some AUV **transmits** when the mission has a data goal: the
   AUV whose route grows least sends a full store once (groups are moved to
   an AUV first when no AUV would fill a store);
4. **times** the routes with the exporter's dispatch (the ASV and the channel
   serve whoever can start first), so the planned start times include the
   waits for the ASV and the channel.

Every route is verified exactly with :func:`~cpfleet.planning.routes.evaluate_route`.
Groups an AUV cannot fit (energy, storage) are moved to another capable AUV;
when none can take them the heuristic fails with the reason.
"""

from __future__ import annotations

import time
from collections.abc import Collection, Mapping, Sequence
from dataclasses import dataclass
from fractions import Fraction

from cpfleet.exceptions import CpfleetError
from cpfleet.planning.export import export_schedule
from cpfleet.planning.instance import (
    ENERGY_MARGIN,
    SEPARATION,
    PlanningInstance,
    VisitOption,
)
from cpfleet.planning.routes import evaluate_route
from cpfleet.planning.schedule import Schedule, Step

__all__ = ["HeuristicError", "HeuristicResult", "construct_schedule", "order_visits"]

#: Margin used by the floating-point dynamic programme; routes are re-checked exactly.
_FLOAT_MARGIN = float(ENERGY_MARGIN) * 4
_SEP = float(SEPARATION)
_FRONT_LIMIT = 16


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
    """

    schedule: Schedule
    makespan: Fraction
    seconds: float
    moved: tuple[int, ...] = ()


# ---------------------------------------------------------------------------
# per-AUV numbers in floating point
# ---------------------------------------------------------------------------


class _Vehicle:
    """Floating-point travel data of one AUV (cached per leg)."""

    def __init__(self, instance: PlanningInstance, auv: str) -> None:
        self.instance = instance
        self.name = auv
        mission = instance.mission
        v = mission.auv(auv)
        self.start = v.start
        assert v.initial_energy is not None
        self.energy0 = float(v.initial_energy)
        self.rate = float(v.consumption_rate)
        self.reserve = float(mission.constants.navigation_reserve)
        self.refuel_top = float(instance.refuel_max_energy(auv))
        self.after_refuel = float(instance.energy_after_refuel(auv))
        self.undock = float(instance.undock_duration()) + _SEP
        self.image_cap = v.image_capacity
        self.sample_cap = v.sample_capacity
        self.image0 = v.initial_image_data
        self.sample0 = v.initial_sample_data
        self.tc = instance.transmission_centre if instance.can_transmit(auv) else None
        self._leg: dict[tuple[str, str], tuple[float, float] | None] = {}
        self._dock: dict[str, str | None] = {}

    def leg(self, a: str, b: str) -> tuple[float, float] | None:
        """``(time, energy)`` of navigating ``a -> b``, ``None`` when impossible."""
        key = (a, b)
        if key not in self._leg:
            inst = self.instance
            if a == b:
                self._leg[key] = (0.0, 0.0)
            elif not inst.can_navigate(self.name, a, b):
                self._leg[key] = None
            else:
                d = float(inst.distance(a, b))
                self._leg[key] = (
                    float(inst.nav_duration(self.name, a, b)) + _SEP,
                    d * self.rate,
                )
        return self._leg[key]

    def dock(self, p: str) -> str | None:
        if p not in self._dock:
            self._dock[p] = self.instance.refuel_dock(self.name, p)
        return self._dock[p]

    def travel_time(self, a: str, b: str) -> float:
        leg = self.leg(a, b)
        return leg[0] if leg is not None else 1e12


# ---------------------------------------------------------------------------
# ordering
# ---------------------------------------------------------------------------


def _path_cost(vehicle: _Vehicle, start: str, wps: Sequence[str]) -> float:
    total = 0.0
    here = start
    for w in wps:
        total += vehicle.travel_time(here, w)
        here = w
    return total


def _improve(vehicle: _Vehicle, order: list[VisitOption]) -> list[VisitOption]:
    """2-opt and or-opt on the open path from the AUV's start (first improvement)."""
    n = len(order)
    if n < 3:
        return order
    t = vehicle.travel_time
    nodes = [vehicle.start] + [o.waypoint for o in order]
    route = list(order)
    improved = True
    passes = 0
    while improved and passes < 50:
        improved = False
        passes += 1
        nodes = [vehicle.start] + [o.waypoint for o in route]
        # 2-opt: reverse route[i..j] (nodes i+1..j+1)
        for i in range(n - 1):
            a, b = nodes[i], nodes[i + 1]
            for j in range(i + 1, n):
                c = nodes[j + 1]
                d = nodes[j + 2] if j + 2 <= n else None
                before = t(a, b) + (t(c, d) if d is not None else 0.0)
                after = t(a, c) + (t(b, d) if d is not None else 0.0)
                if after < before - 1e-9:
                    route[i : j + 1] = reversed(route[i : j + 1])
                    nodes = [vehicle.start] + [o.waypoint for o in route]
                    improved = True
                    a, b = nodes[i], nodes[i + 1]
        # or-opt: move one visit elsewhere
        for i in range(n):
            nodes = [vehicle.start] + [o.waypoint for o in route]
            prev, cur = nodes[i], nodes[i + 1]
            nxt = nodes[i + 2] if i + 2 <= n else None
            removal = t(prev, cur) + (t(cur, nxt) - t(prev, nxt) if nxt is not None else 0.0)
            best_gain, best_j = 1e-9, -1
            rest = route[:i] + route[i + 1 :]
            rest_nodes = [vehicle.start] + [o.waypoint for o in rest]
            for j in range(len(rest) + 1):
                p = rest_nodes[j]
                q = rest_nodes[j + 1] if j + 1 < len(rest_nodes) else None
                insertion = t(p, cur) + (t(cur, q) - t(p, q) if q is not None else 0.0)
                gain = removal - insertion
                if gain > best_gain:
                    best_gain, best_j = gain, j
            if best_j >= 0:
                rest.insert(best_j, route[i])
                route = rest
                improved = True
    return route


def _nearest_neighbour(
    vehicle: _Vehicle, start: str, options: list[VisitOption]
) -> list[VisitOption]:
    left = list(options)
    out: list[VisitOption] = []
    here = start
    while left:
        best = min(left, key=lambda o: (vehicle.travel_time(here, o.waypoint), o.group.index))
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


def order_visits(
    instance: PlanningInstance, auv: str, groups: Collection[int]
) -> list[list[VisitOption]]:
    """Candidate visit orders for ``auv`` over ``groups``, best travel time first.

    The first is nearest neighbour + 2-opt/or-opt; the second visits the groups
    dock by dock (nearest dock area first); the third is the first with its
    tail reversed.  Duplicates are removed.
    """
    vehicle = _Vehicle(instance, auv)
    options = [o for g in sorted(groups) if (o := instance.option(auv, g)) is not None]
    first = _improve(vehicle, _nearest_neighbour(vehicle, vehicle.start, options))
    candidates = [first]
    by_dock: dict[str | None, list[VisitOption]] = {}
    for o in options:
        by_dock.setdefault(instance.mission.refuel_dock(o.waypoint), []).append(o)
    if len(by_dock) > 1:
        here = vehicle.start
        clustered: list[VisitOption] = []
        areas = dict(by_dock)
        while areas:
            key = min(
                areas,
                key=lambda k: (
                    min(vehicle.travel_time(here, o.waypoint) for o in areas[k]),
                    str(k),
                ),
            )
            part = _nearest_neighbour(vehicle, here, areas.pop(key))
            clustered.extend(part)
            here = part[-1].waypoint
        candidates.append(clustered)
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


# ---------------------------------------------------------------------------
# station insertion (dynamic programme)
# ---------------------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class _State:
    energy: float
    time: float
    sent_image: bool
    sent_sample: bool
    sent_any: bool
    steps: tuple[Step, ...]


def _windows(
    vehicle: _Vehicle, order: Sequence[VisitOption]
) -> tuple[list[bool], list[bool], list[bool], list[bool]] | None:
    """Per gap ``k = 0..n``: whether each store is full, and whether a send there is due.

    ``full_x[k]`` says the store of kind ``x`` is full after visit ``k``;
    ``due_x[k]`` that visit ``k + 1`` adds data of that kind (so a full store
    must have been sent by then).  ``None`` when the order overflows a store
    that is not exactly full.
    """
    n = len(order)
    full_i = [False] * (n + 1)
    full_s = [False] * (n + 1)
    due_i = [False] * (n + 1)
    due_s = [False] * (n + 1)
    li, ls = vehicle.image0, vehicle.sample0
    full_i[0] = li == vehicle.image_cap
    full_s[0] = ls == vehicle.sample_cap
    for k, o in enumerate(order, start=1):
        if o.image_units:
            due_i[k - 1] = True
            if li + o.image_units > vehicle.image_cap:
                if li != vehicle.image_cap:
                    return None
                li = 0
            li += o.image_units
        if o.sample_units:
            due_s[k - 1] = True
            if ls + o.sample_units > vehicle.sample_cap:
                if ls != vehicle.sample_cap:
                    return None
                ls = 0
            ls += o.sample_units
        full_i[k] = li == vehicle.image_cap
        full_s[k] = ls == vehicle.sample_cap
    return full_i, full_s, due_i, due_s


def _prune(states: list[_State]) -> list[_State]:
    """Pareto front on (more energy, less time), at most ``_FRONT_LIMIT`` states."""
    states.sort(key=lambda s: (s.time, -s.energy))
    front: list[_State] = []
    best_energy = -1.0
    for s in states:
        if s.energy > best_energy + 1e-12:
            front.append(s)
            best_energy = s.energy
    if len(front) > _FRONT_LIMIT:
        step = (len(front) - 1) / (_FRONT_LIMIT - 1)
        front = [front[round(i * step)] for i in range(_FRONT_LIMIT)]
    return front


def _insert_stations(
    instance: PlanningInstance,
    vehicle: _Vehicle,
    order: Sequence[VisitOption],
    must_send: bool,
) -> tuple[tuple[Step, ...], float] | None:
    """Best route (steps, estimated duration) for ``order``, or ``None`` when none fits."""
    windows = _windows(vehicle, order)
    if windows is None:
        return None
    full_i, full_s, due_i, due_s = windows
    n = len(order)
    m = _FLOAT_MARGIN
    tc = vehicle.tc
    send_time = float(instance.send_duration()) + _SEP
    send_req: dict[tuple[bool, bool], tuple[float, float]] = {}
    if tc is not None:
        for combo in ((True, False), (False, True), (True, True)):
            req, drain = instance.transmit_energy(vehicle.name, *combo)
            send_req[combo] = (float(req), float(drain))

    def refuel(pos: str, e: float) -> tuple[str, float, float] | None:
        dock = vehicle.dock(pos)
        if dock is None:
            return None
        d = float(instance.distance(pos, dock))
        if e < d * vehicle.rate + m or e > vehicle.refuel_top - m:
            return None
        duration = float(instance.refuel_duration(vehicle.name, pos, dock)) + _SEP
        return dock, vehicle.after_refuel, duration + vehicle.undock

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

    # states: key (sent_image, sent_sample, sent_any) -> list of states, at gap k
    init = _State(vehicle.energy0, 0.0, False, False, False, ())
    layer: list[_State] = [init]
    positions = [vehicle.start] + [o.waypoint for o in order]
    inspected_before = [False] * (n + 1)
    for k in range(1, n + 1):
        inspected_before[k] = any(positions[j] == positions[k] for j in range(1, k))

    for k in range(n + 1):
        here = positions[k]
        expanded: list[tuple[_State, str]] = []
        for s in layer:
            # gap actions
            options: list[tuple[_State, str]] = [(s, here)]
            open_i = full_i[k] and not s.sent_image
            open_s = full_s[k] and not s.sent_sample
            combos: list[tuple[bool, bool]] = []
            if tc is not None and (open_i or open_s):
                useful_any = must_send and not s.sent_any
                for ci, cs in ((True, False), (False, True), (True, True)):
                    if (ci and not open_i) or (cs and not open_s):
                        continue
                    if not ((ci and due_i[k]) or (cs and due_s[k]) or useful_any):
                        continue
                    combos.append((ci, cs))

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
                        st.sent_image or ci,
                        st.sent_sample or cs,
                        True,
                        (*st.steps, Step.transmit(tc, image=ci, sample=cs)),
                    ),
                    tc,
                )

            def with_refuel(st: _State, pos: str) -> tuple[_State, str] | None:
                out = refuel(pos, st.energy)
                if out is None:
                    return None
                dock, e2, dt = out
                return (
                    _State(
                        e2,
                        st.time + dt,
                        st.sent_image,
                        st.sent_sample,
                        st.sent_any,
                        (*st.steps, Step.refuel(dock)),
                    ),
                    dock,
                )

            for ci, cs in combos:
                sent = with_send(s, here, ci, cs)
                if sent is not None:
                    options.append(sent)
                    if k < n:
                        r = with_refuel(*sent)
                        if r is not None:
                            options.append(r)
            if k < n:
                r = with_refuel(s, here)
                if r is not None:
                    options.append(r)
                    for ci, cs in combos:
                        sent = with_send(r[0], r[1], ci, cs)
                        if sent is not None:
                            options.append(sent)
            expanded.extend(options)

        if k == n:
            finals = [st for st, _ in expanded if st.sent_any or not must_send]
            if not finals:
                return None
            best = min(finals, key=lambda st: st.time)
            return best.steps, best.time

        nxt = order[k]
        target = nxt.waypoint
        new_states: list[_State] = []
        for st, pos in expanded:
            # stores: a full store must be sent before more data of its kind
            if full_i[k] and due_i[k] and not st.sent_image:
                continue
            if full_s[k] and due_s[k] and not st.sent_sample:
                continue
            e, t = st.energy, st.time
            if pos != target:
                leg = vehicle.leg(pos, target)
                if leg is None or e < leg[1] + vehicle.reserve + m:
                    continue
                t += leg[0]
                e -= leg[1]
            elif nxt.must_navigate_in and not inspected_before[k + 1]:
                continue
            if e < float(nxt.energy_required) + m:
                continue
            e -= float(nxt.energy_used)
            t += float(nxt.duration) + _SEP * len(nxt.actions)
            # data of a kind end the store's full window (a new one may start)
            si = st.sent_image and not nxt.image_units
            ss = st.sent_sample and not nxt.sample_units
            new_states.append(
                _State(e, t, si, ss, st.sent_any, (*st.steps, Step.goal(nxt.group.index, target)))
            )
        if not new_states:
            return None
        by_flags: dict[tuple[bool, bool, bool], list[_State]] = {}
        for st in new_states:
            by_flags.setdefault((st.sent_image, st.sent_sample, st.sent_any), []).append(st)
        layer = [st for group in by_flags.values() for st in _prune(group)]
    raise AssertionError("unreachable")


@dataclass(frozen=True)
class _Route:
    steps: tuple[Step, ...]
    estimate: float


def _plan_route(
    instance: PlanningInstance, auv: str, groups: Collection[int], must_send: bool
) -> _Route | None:
    """Best exact-feasible route of ``auv`` over ``groups`` (``None`` when none is found)."""
    vehicle = _Vehicle(instance, auv)
    if not groups and not must_send:
        return _Route((), 0.0)
    best: _Route | None = None
    for order in order_visits(instance, auv, groups) if groups else [[]]:
        found = _insert_stations(instance, vehicle, order, must_send)
        if found is None:
            continue
        steps, estimate = found
        if not evaluate_route(instance, auv, steps).feasible:
            continue
        if best is None or estimate < best.estimate:
            best = _Route(steps, estimate)
    return best


# ---------------------------------------------------------------------------
# fleet level
# ---------------------------------------------------------------------------


def _data_potential(instance: PlanningInstance, auv: str, groups: Collection[int]) -> bool:
    """Whether ``auv``'s groups (in any order) can make one of its stores exactly full."""
    v = instance.mission.auv(auv)
    if not instance.can_transmit(auv):
        return False
    for cap, start, attr in (
        (v.image_capacity, v.initial_image_data, "image_units"),
        (v.sample_capacity, v.initial_sample_data, "sample_units"),
    ):
        reachable = {start}
        for g in groups:
            o = instance.option(auv, g)
            if o is None or not getattr(o, attr):
                continue
            u = getattr(o, attr)
            reachable |= {r + u for r in reachable if r + u <= cap}
        if cap in reachable:
            return True
    return False


def construct_schedule(
    instance: PlanningInstance,
    assignment: Mapping[str, Collection[int]],
) -> HeuristicResult:
    """Build a complete, valid, timed schedule for ``instance``.

    Parameters
    ----------
    instance
        The compiled mission.
    assignment
        Visit groups per AUV (e.g. :meth:`Allocation.groups`); every group of
        the instance must be assigned to exactly one AUV able to perform it.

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
    work: dict[str, set[int]] = {a: set() for a in names}
    for g, a in owner.items():
        work[a].add(g)
    moved: list[int] = []

    routes: dict[str, _Route] = {}
    for auv in names:
        route = _plan_route(instance, auv, work[auv], False)
        if route is None:
            route = _repair(instance, auv, work, routes, moved)
        routes[auv] = route

    if instance.needs_transmission and not any(
        s.kind.value == "transmit" for r in routes.values() for s in r.steps
    ):
        _add_transmission(instance, work, routes, moved)

    schedule = Schedule({a: routes[a].steps for a in names})
    exported = export_schedule(instance, schedule, order="dispatch")
    timed = exported.timed_schedule(schedule)
    return HeuristicResult(
        schedule=timed,
        makespan=exported.makespan,
        seconds=time.perf_counter() - t0,
        moved=tuple(moved),
    )


def _repair(
    instance: PlanningInstance,
    auv: str,
    work: dict[str, set[int]],
    routes: dict[str, _Route],
    moved: list[int],
) -> _Route:
    """Move groups off ``auv`` until its route fits; the receivers must still fit."""
    vehicle = _Vehicle(instance, auv)
    # hardest first: farthest from the AUV's start
    ranked = sorted(
        work[auv],
        key=lambda g: -vehicle.travel_time(vehicle.start, instance.groups[g].waypoint),
    )
    for g in ranked:
        for other in (a.name for a in instance.auvs):
            if other == auv or instance.option(other, g) is None:
                continue
            trial = _plan_route(instance, other, work[other] | {g}, False)
            if trial is None:
                continue
            work[auv].discard(g)
            work[other].add(g)
            moved.append(g)
            if other in routes:
                routes[other] = trial
            route = _plan_route(instance, auv, work[auv], False)
            if route is not None:
                return route
            break
    blocked = sorted(work[auv])
    names = ", ".join(instance.groups[g].name for g in blocked[:5])
    raise HeuristicError(
        f"no valid route found for {auv} over visit groups {names}"
        f"{' ...' if len(blocked) > 5 else ''} (energy or storage), and no other AUV can take "
        "them"
    )


def _add_transmission(
    instance: PlanningInstance,
    work: dict[str, set[int]],
    routes: dict[str, _Route],
    moved: list[int],
) -> None:
    """Make one AUV send a full store (the data goal), as cheaply as possible."""
    best: tuple[float, str, _Route] | None = None
    longest = max((r.estimate for r in routes.values()), default=0.0)
    for auv in sorted(routes):
        if not _data_potential(instance, auv, work[auv]):
            continue
        trial = _plan_route(instance, auv, work[auv], True)
        if trial is None:
            continue
        score = max(longest, trial.estimate)
        if best is None or (score, trial.estimate) < (best[0], best[2].estimate):
            best = (score, auv, trial)
    if best is not None:
        routes[best[1]] = best[2]
        return
    # move data-carrying groups to the AUV able to collect the most
    for auv in sorted(routes, key=lambda a: -_potential_units(instance, a, work[a])):
        if not instance.can_transmit(auv):
            continue
        taken = set(work[auv])
        donors: list[tuple[float, int, str]] = []
        vehicle = _Vehicle(instance, auv)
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
            trial = _plan_route(instance, auv, taken, True)
            if trial is None:
                continue
            new_routes: dict[str, _Route] = {}
            ok = True
            for donor in set(taken_from.values()):
                rest = work[donor] - set(taken_from)
                r = _plan_route(instance, donor, rest, False)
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
    raise HeuristicError(
        "the data goal needs a transmission, but no AUV can fill a store exactly and reach "
        "the transmission centre with the visits available"
    )


def _potential_units(instance: PlanningInstance, auv: str, groups: Collection[int]) -> int:
    v = instance.mission.auv(auv)
    total = v.initial_image_data + v.initial_sample_data
    for g in groups:
        o = instance.option(auv, g)
        if o is not None:
            total += o.image_units + o.sample_units
    return total
