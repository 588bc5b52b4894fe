"""A min-max allocation of the visit groups from zone walks (for ``joint_starts.py``).

A probe, outside the package.  In ``joint`` mode the search across the AUVs
starts from plans whose groups mostly stay where k-means put them, region by
region.  Where the stores force every AUV that works a region to run to the
transmission centre (TC), a plan in which one AUV collects little and runs
less can be shorter, and those searches do not reach it.  This module
proposes an allocation from a small CP-SAT model of the fleet's makespan that
counts each AUV's runs, refuels and region entries.  It is an *estimate* of
where a search could start, not a lower bound (the bound is
:mod:`cpfleet.solvers.ortools.relaxation`'s; on the paper's cells this
model's optimum lies below it).

Zones
-----
The zones are the mission's regions of the groups' waypoints.  For zone
``z``, ``T_z`` is the length of a minimum spanning tree over its waypoints
(in the metric closure ``d*``) and ``e_z`` its longest edge; for point sets
``P`` and ``Q`` (a zone's waypoints, the TC, an AUV's start)
``D(P, Q) = min d*(p, q)``.

Zone walks
----------
Contract every stay of an AUV's walk in one zone to that zone: a sequence
from its start through zones and TC stops.  A stay covers a path of the
zone's waypoints, and ``c`` paths covering them are at least
``T_z - (c - 1) e_z`` long, so with ``c`` entries into ``z`` the zone needs
``T_z + e_z - c e_z``: ``T_z + e_z`` shared by the AUVs that enter it, and
``-e_z`` charged to every entry.  The zone walk of AUV ``a`` through the zones
``S`` with ``n`` runs (TC stops followed by a zone) is

.. math:: w_a(S, n) = \\min \\sum_i \\bigl(D(x_{i-1}, x_i) - [x_i \\text{ a zone}]\\,
          e_{x_i}\\bigr)

over the sequences ``x_0 = start_a, x_1, ...`` that visit every zone of ``S``
and stop ``n`` times at the TC (a shortest path over the states (position,
zones visited, runs), by Dijkstra's algorithm), made monotone: the least over
``S' >= S`` and ``n' >= n``.

Model
-----
``x_{g,a}`` (AUV ``a`` does group ``g``, only where it has an option) with
``sum_a x_{g,a} = 1``; one ``(S, n)`` per AUV, with ``x_{g,a} = 1`` only when
``zone(g)`` is in ``S``; sends ``s^I_a, s^S_a >= 0`` with
``C^I s^I_a >= l^I_0 + U^I_a - C^I`` (the images ``U^I_a`` its groups take;
samples alike) and ``n >= s^I_a, s^S_a``; shares ``h_{a,z} >= 0``, zero unless
``z`` is in ``S``, ``sum_a h_{a,z} >= T_z + e_z``; the walk
``L_a = w_a(S, n) + sum_z h_{a,z}``; refuels ``R_a >= 0`` with

.. math:: \\mathit{after}_a R_a + e_{0,a} \\ge \\mathit{rate}_a (L_a + \\delta R_a)
          + W_a + \\varepsilon (s^I_a + s^S_a)

(``W_a`` its visits' drain, ``delta`` the least refuel detour of the
relaxation), and the makespan

.. math:: M \\ge \\sigma_a (L_a + \\delta R_a) + A_a + t_{send} (s^I_a + s^S_a)
          + (t_{refuel} + t_{undock}) R_a

(``A_a`` its visits' durations), minimised.  The same model with ``x``
fixed gives an allocation's estimate (:func:`allocation_estimate`).
"""

from __future__ import annotations

import heapq
import math
from collections.abc import Collection, Mapping, Sequence
from dataclasses import dataclass, replace
from fractions import Fraction

import networkx as nx
import numpy as np
from ortools.sat.python import cp_model

from cpfleet.planning.instance import PlanningInstance
from cpfleet.solvers.ortools.cpsat import new_solver, run_solver
from cpfleet.solvers.ortools.relaxation import metric_closure, refuel_detours, refuel_stops
from cpfleet.vocabulary import to_fraction

__all__ = [
    "BalancedAllocation",
    "allocation_estimate",
    "balanced_allocation",
    "model_size",
    "zone_walks",
]

#: Lengths in the model are integer centimetres, times integer milliseconds.
_CM = 100
_MS = 1000
#: Energies in the model are integers of this fraction of a unit.
_ENERGY_SCALE = 10_000


@dataclass(frozen=True)
class BalancedAllocation:
    """An allocation from the model of the module docstring.

    Attributes
    ----------
    groups
        Visit groups per AUV (every AUV of the mission, possibly none).
    estimate
        The model's makespan for them (seconds).
    optimal
        Whether CP-SAT proved it the model's least.
    deterministic_time
        CP-SAT's deterministic seconds.
    values
        The value of every model variable, in the model's order.
    """

    groups: Mapping[str, tuple[int, ...]]
    estimate: Fraction
    optimal: bool
    deterministic_time: float
    values: tuple[int, ...] = ()


def _tree(points: Sequence[int], closure: np.ndarray) -> list[float]:
    """The edge lengths of a minimum spanning tree over ``points`` (networkx)."""
    nodes = sorted(set(points))
    graph = nx.Graph()
    graph.add_nodes_from(nodes)
    graph.add_weighted_edges_from(
        (p, q, float(closure[p, q])) for i, p in enumerate(nodes) for q in nodes[i + 1 :]
    )
    return [d["weight"] for _, _, d in nx.minimum_spanning_edges(graph, data=True)]


def zone_walks(
    start: Sequence[float], between: np.ndarray, entry: Sequence[float], most_runs: int
) -> np.ndarray:
    """``w(S, n)`` of the module docstring for one AUV, as a ``2^Z x (most_runs + 1)`` table.

    Parameters
    ----------
    start
        ``D(start, zone)`` per zone.
    between
        ``(Z + 1) x (Z + 1)`` distances ``D`` between the zones and (last) the TC.
    entry
        ``e_z`` per zone, charged to every entry into it.
    most_runs
        The most runs counted (``n`` beyond it is ``most_runs``).

    Returns
    -------
    numpy.ndarray
        ``w[S, n]`` (``inf`` where no sequence exists), the least over the
        supersets of the zone set ``S`` (a bit mask) and over ``n' >= n``.
    """
    zones = len(start)
    tc = zones
    dist: dict[tuple[int, int, int], float] = {}
    heap: list[tuple[float, tuple[int, int, int]]] = []

    def push(cost: float, state: tuple[int, int, int]) -> None:
        if cost < dist.get(state, math.inf):
            dist[state] = cost
            heapq.heappush(heap, (cost, state))

    for z in range(zones):
        push(start[z] - entry[z], (z, 1 << z, 0))
    while heap:
        cost, state = heapq.heappop(heap)
        if cost > dist.get(state, math.inf):
            continue
        here, seen, runs = state
        for z in range(zones):
            if z != here:
                push(cost + float(between[here, z]) - entry[z], (z, seen | 1 << z, runs))
        if here != tc and runs < most_runs:
            push(cost + float(between[here, tc]), (tc, seen, runs + 1))
    table = np.full((1 << zones, most_runs + 1), math.inf)
    table[0, 0] = 0.0
    for (here, seen, runs), cost in dist.items():
        if here != tc:
            table[seen, runs] = min(table[seen, runs], cost)
    for runs in range(most_runs - 1, -1, -1):
        table[:, runs] = np.minimum(table[:, runs], table[:, runs + 1])
    for seen in range((1 << zones) - 1, -1, -1):
        for z in range(zones):
            if not seen & 1 << z:
                table[seen] = np.minimum(table[seen], table[seen | 1 << z])
    return table


def _zones(instance: PlanningInstance) -> list[int] | None:
    """The zone (region) index of every group, ``None`` when a group's waypoint has none."""
    region = {w.name: w.region for w in instance.mission.waypoints}
    of = [region.get(instance.groups[g].waypoint) for g in range(instance.group_count)]
    if any(r is None for r in of):
        return None
    names = sorted({r for r in of if r is not None})
    return [names.index(r) for r in of if r is not None]


def _most_runs(instance: PlanningInstance) -> int:
    """The most runs a zone walk counts: every unit in the smallest store, plus one."""
    auvs = instance.auvs
    units = sum(
        max(
            (o.image_units + o.sample_units for a in auvs if (o := instance.option(a.name, g))),
            default=0,
        )
        for g in range(instance.group_count)
    )
    smallest = min(min(a.image_capacity, a.sample_capacity) for a in auvs)
    return units // max(smallest, 1) + 1


def model_size(instance: PlanningInstance) -> int:
    """The zone walks the model holds: per AUV, ``2^zones`` zone sets times the runs."""
    zone_of = _zones(instance)
    zones = max(zone_of, default=-1) + 1 if zone_of is not None else 0
    return len(instance.auvs) * (1 << zones) * (_most_runs(instance) + 1)


def _solve(
    instance: PlanningInstance,
    time_limit: float,
    seed: int,
    fixed: Mapping[str, Collection[int]] | None,
    hint: Sequence[int] = (),
) -> BalancedAllocation | None:
    """The model of the module docstring (``x`` fixed to ``fixed`` when given;
    ``hint`` a value for every variable, a solution of the model)."""
    auvs = list(instance.auvs)
    tc_name = instance.transmission_centre
    zone_of = _zones(instance)
    if len(auvs) < 2 or tc_name is None or zone_of is None or not instance.group_count:
        return None
    mission = instance.mission
    c = mission.constants
    index, closure = metric_closure(instance)
    zones = max(zone_of) + 1
    points = [
        [index[instance.groups[g].waypoint] for g in range(instance.group_count) if zone_of[g] == z]
        for z in range(zones)
    ]
    trees = [_tree(p, closure) for p in points]
    entry = [max(t, default=0.0) for t in trees]
    shared = [sum(t) + e for t, e in zip(trees, entry, strict=True)]
    sets = [*points, [index[tc_name]]]

    def near(a: Sequence[int], b: Sequence[int]) -> float:
        return float(closure[np.ix_(list(a), list(b))].min())

    between = np.array([[near(p, q) if p is not q else 0.0 for q in sets] for p in sets])
    most_runs = _most_runs(instance)
    # the least refuel detour, as the relaxation's (groups, starts, TC)
    names = [a.name for a in auvs]
    stops = refuel_stops(instance, names, index)
    froms = [index[a.start] for a in auvs] + [p for ps in sets for p in ps]
    tos = [p for ps in sets for p in ps]
    delta = 0.0
    if stops:
        table = refuel_detours(stops, closure, froms, tos)
        if table.size and math.isfinite(float(table.min())):
            delta = max(0.0, float(table.min()))

    model = cp_model.CpModel()
    makespan = model.new_int_var(0, 10**12, "makespan_ms")
    take: dict[tuple[int, str], cp_model.IntVar] = {}
    share_of: dict[tuple[str, int], cp_model.IntVar] = {}
    for a in auvs:
        for g in range(instance.group_count):
            if instance.option(a.name, g) is not None:
                take[g, a.name] = model.new_bool_var(f"take_{g}_{a.name}")
    for g in range(instance.group_count):
        doers = [take[g, a.name] for a in auvs if (g, a.name) in take]
        if not doers:
            return None
        model.add_exactly_one(doers)
    for a in auvs:
        vehicle = mission.auv(a.name)
        walks = zone_walks([near([index[a.start]], p) for p in points], between, entry, most_runs)
        # (S, n): one per AUV
        choice: dict[tuple[int, int], cp_model.IntVar] = {}
        for seen in range(1 << zones):
            for n in range(most_runs + 1):
                if math.isfinite(walks[seen, n]):
                    choice[seen, n] = model.new_bool_var(f"walk_{a.name}_{seen}_{n}")
        model.add_exactly_one(choice.values())
        enters = []
        for z in range(zones):
            inside = cp_model.LinearExpr.sum([v for (s, _), v in choice.items() if s & 1 << z])
            enters.append(inside)
            for g in range(instance.group_count):
                if zone_of[g] == z and (g, a.name) in take:
                    model.add(take[g, a.name] <= inside)
            share = model.new_int_var(0, math.ceil(shared[z] * _CM), f"share_{a.name}_{z}")
            model.add(share <= math.ceil(shared[z] * _CM) * inside)
            share_of[a.name, z] = share
        runs = cp_model.LinearExpr.weighted_sum(list(choice.values()), [n for (_, n) in choice])
        zone_walk = cp_model.LinearExpr.weighted_sum(
            list(choice.values()), [math.floor(walks[s, n] * _CM) for (s, n) in choice]
        )
        length = zone_walk + cp_model.LinearExpr.sum([share_of[a.name, z] for z in range(zones)])
        mine = [(g, instance.option(a.name, g)) for g in range(instance.group_count)]
        options = [(take[g, a.name], o) for g, o in mine if o is not None]
        sends = []
        for kind, capacity, initial in (
            ("image", vehicle.image_capacity, vehicle.initial_image_data),
            ("sample", vehicle.sample_capacity, vehicle.initial_sample_data),
        ):
            taken = cp_model.LinearExpr.weighted_sum(
                [x for x, _ in options], [getattr(o, f"{kind}_units") for _, o in options]
            )
            sent = model.new_int_var(0, most_runs, f"{kind}_sends_{a.name}")
            model.add(capacity * sent >= initial + taken - capacity)
            model.add(runs >= sent)
            sends.append(sent)
        refuels = model.new_int_var(0, 10 * most_runs + 10, f"refuels_{a.name}")
        sigma = to_fraction(c.time_addition_factor) / to_fraction(vehicle.speed)
        rate = to_fraction(vehicle.consumption_rate)
        after = instance.energy_after_refuel(a.name)
        drain = cp_model.LinearExpr.weighted_sum(
            [x for x, _ in options],
            [math.floor(o.energy_used * _ENERGY_SCALE) for _, o in options],
        )
        send_energy = math.floor(to_fraction(c.send_energy) * _ENERGY_SCALE)
        # after R + e0 >= rate (L + delta R) + W + send energy * sends
        model.add(
            math.ceil(after * _ENERGY_SCALE) * refuels
            + math.ceil(to_fraction(vehicle.energy) * _ENERGY_SCALE)
            >= math.floor(rate * _ENERGY_SCALE / _CM) * length
            + math.floor(rate * to_fraction(delta) * _ENERGY_SCALE) * refuels
            + drain
            + send_energy * (sends[0] + sends[1])
        )
        actions = cp_model.LinearExpr.weighted_sum(
            [x for x, _ in options], [math.floor(o.duration * _MS) for _, o in options]
        )
        per_refuel = instance.refuel_duration(a.name, a.start, a.start) + instance.undock_duration()
        # M >= sigma (L + delta R) + A + t_send sends + per_refuel R, all in ms (x _CM)
        model.add(
            _CM * makespan
            >= math.floor(sigma * _MS) * length
            + math.floor(sigma * to_fraction(delta) * _MS * _CM) * refuels
            + _CM * actions
            + math.floor(instance.send_duration() * _MS * _CM) * (sends[0] + sends[1])
            + math.floor(per_refuel * _MS * _CM) * refuels
        )
        for g, o in mine:
            if o is None:
                continue
            if fixed is not None:
                model.add(take[g, a.name] == int(g in fixed.get(a.name, ())))
    for z in range(zones):
        model.add(
            cp_model.LinearExpr.sum([share_of[a.name, z] for a in auvs])
            >= math.floor(shared[z] * _CM)
        )
    model.minimize(makespan)
    for i, value in enumerate(hint):
        model.add_hint(model.get_int_var_from_proto_index(i), value)
    solver = new_solver(time_limit, seed=seed, deterministic=True)
    status = run_solver(solver, model)
    if status not in (cp_model.OPTIMAL, cp_model.FEASIBLE):
        return None
    groups = {
        a.name: tuple(
            g
            for g in range(instance.group_count)
            if (g, a.name) in take and solver.boolean_value(take[g, a.name])
        )
        for a in auvs
    }
    return BalancedAllocation(
        groups=groups,
        estimate=Fraction(round(solver.objective_value), _MS),
        optimal=status == cp_model.OPTIMAL,
        deterministic_time=float(solver.deterministic_time),
        values=tuple(int(v) for v in solver.response_proto.solution),
    )


def balanced_allocation(
    instance: PlanningInstance,
    *,
    time_limit: float,
    seed: int = 0,
    hint: Mapping[str, Collection[int]] | None = None,
) -> BalancedAllocation | None:
    """The model's allocation (see the module docstring), in ``time_limit`` deterministic s.

    ``None`` with fewer than two AUVs, without a TC, when some group's
    waypoint has no region, or when CP-SAT finds no solution in its budget.
    CP-SAT runs one worker with seed ``seed``, so the allocation is
    reproducible.  With ``hint`` (an allocation, e.g. the first) the model is
    first solved with the groups fixed to it, in a quarter of the budget, and
    that solution is the search's first.
    """
    if hint is None:
        return _solve(instance, time_limit, seed, None)
    start = _solve(instance, time_limit / 4, seed, hint)
    if start is None:
        return _solve(instance, time_limit, seed, None)
    found = _solve(instance, time_limit - start.deterministic_time, seed, None, start.values)
    if found is None or found.estimate > start.estimate:
        return start  # the search did not keep its first solution
    return replace(found, deterministic_time=found.deterministic_time + start.deterministic_time)


def allocation_estimate(
    instance: PlanningInstance,
    groups: Mapping[str, Collection[int]],
    *,
    time_limit: float,
    seed: int = 0,
) -> Fraction | None:
    """The model's makespan for the allocation ``groups`` (seconds; ``None`` as above)."""
    found = _solve(instance, time_limit, seed, groups)
    return found.estimate if found is not None else None
