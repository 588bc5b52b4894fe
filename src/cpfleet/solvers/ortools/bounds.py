"""Copy counts, static bounds and the redundant lower-bound constraints.

Copy counts
-----------
Too few optional copies make a feasible mission look unsolvable (CP-SAT then
answers UNKNOWN after the whole time limit), too many blow the model up.

**TC copies.**  A send needs a full store and empties it, so with ``U`` units
an AUV may collect, initial level ``l0`` and capacity ``C`` it sends that store

.. math:: \\left\\lceil \\frac{l_0 + U - C}{C} \\right\\rceil^+ \\;\\le\\; n
          \\;\\le\\; \\left\\lfloor \\frac{l_0 + U}{C} \\right\\rfloor

times; the two ends differ by at most one, the extra send being one of a
store filled exactly at the end, which only the data goal can want.  A TC
copy may send both stores, so ``r_image + r_sample + 1`` copies (``r`` the
left-hand side; the ``+ 1`` for the data goal, only when the data goal
exists) allow every sensible transmission pattern, and never more than
``n_image + n_sample`` are usable.  The count is raised to what the hint uses
and capped at ``max_tc_copies`` (noted in the outcome when the cap bites).

**Dock copies.**  Between two refuels an AUV drains at least
``after_refuel - threshold * capacity`` (it may only refuel at or below the
threshold), so a route draining ``D`` needs at most

.. math:: R = \\left\\lceil \\frac{D - (e_0 - \\mathit{threshold}\\cdot C)}
          {\\mathit{after} - \\mathit{threshold}\\cdot C} \\right\\rceil^+

refuels.  ``D`` is estimated from a nearest-neighbour tour of the groups the
AUV may perform (in joint mode their share ``1 / |fleet|``), the count raised
to the hint's refuels plus one, and every dock the AUV can reach gets
``min(R + 1, cap)`` copies, ``cap = max(max_dock_copies, ceil((R + 1) / n_docks))``
so that the copies of all docks together never fall below ``R + 1``.  The hint
always fits, so a mission with a feasible hint is never cut off.

The TC cap is likewise never below ``r_image + r_sample``, the sends the
stores force.  When a cap does bite, an infeasible model proves nothing about
the mission, and the solver reports it as unknown, not infeasible.

Lower bounds
------------
Redundant linear constraints, valid for every solution of the model, give the
LP relaxation something to bite on (time, battery and storage otherwise only
propagate through enforced constraints):

* route workload: an AUV's last end is at least the sum of its lags and
  durations along the route;
* energy balance: drains never exceed the initial energy plus what refuels
  return;
* ASV workload: the last refuel ends after every ASV leg and refuel before it.
"""

from __future__ import annotations

import math
from collections.abc import Collection, Mapping
from dataclasses import dataclass, field
from fractions import Fraction

from ortools.sat.python import cp_model

from cpfleet.planning.instance import PlanningInstance, StepKind
from cpfleet.planning.schedule import Schedule
from cpfleet.solvers.ortools.network import (
    AuvNetwork,
    Network,
    NodeKind,
    ticks_up,
    usable_docks,
)
from cpfleet.solvers.ortools.variables import Expr, ModelVariables

__all__ = [
    "CopyCounts",
    "add_redundant_constraints",
    "copy_counts",
    "rounding_error",
    "serial_horizon",
    "static_lower_bound",
]

#: Default caps on the copies per AUV (TC) and per AUV and dock.
MAX_TC_COPIES = 6
MAX_DOCK_COPIES = 4


@dataclass(frozen=True)
class CopyCounts:
    """Copies per AUV: ``docks[auv][dock]`` and ``tcs[auv]``, with notes on capped counts."""

    docks: Mapping[str, Mapping[str, int]]
    tcs: Mapping[str, int]
    notes: tuple[str, ...] = field(default=())


def _tour_drain(instance: PlanningInstance, auv: str, groups: Collection[int]) -> Fraction:
    """Energy a nearest-neighbour tour of ``groups`` from the AUV's start drains."""
    mission = instance.mission
    position = mission.auv(auv).start
    todo = sorted(groups)
    total = Fraction(0)
    while todo:
        best: tuple[Fraction, int] | None = None
        for g in todo:
            w = instance.groups[g].waypoint
            if w != position and not instance.can_navigate(auv, position, w):
                continue
            cost = instance.nav_energy(auv, position, w) if w != position else Fraction(0)
            if best is None or (cost, g) < best:
                best = (cost, g)
        if best is None:
            break
        cost, g = best
        option = instance.option(auv, g)
        assert option is not None
        total += cost + option.energy_used
        position = instance.groups[g].waypoint
        todo.remove(g)
    return total


def copy_counts(
    instance: PlanningInstance,
    allowed: Mapping[str, Collection[int]],
    hint: Schedule | None = None,
    *,
    max_tc_copies: int = MAX_TC_COPIES,
    max_dock_copies: int = MAX_DOCK_COPIES,
) -> CopyCounts:
    """Copies of the docks and of the TC per AUV (see the module docstring)."""
    mission = instance.mission
    fleet = max(1, sum(1 for a in mission.auvs if allowed.get(a.name)))
    shares: dict[int, int] = {}
    for gs in allowed.values():
        for g in gs:
            shares[g] = shares.get(g, 0) + 1
    notes: list[str] = []
    docks: dict[str, dict[str, int]] = {}
    tcs: dict[str, int] = {}
    tc = instance.transmission_centre
    for vehicle in mission.auvs:
        a = vehicle.name
        groups = [g for g in allowed.get(a, ()) if instance.option(a, g) is not None]
        hint_route = hint.routes.get(a, ()) if hint is not None else ()
        hint_refuels: dict[str, int] = {}
        hint_sends = 0
        for step in hint_route:
            if step.kind is StepKind.REFUEL:
                hint_refuels[step.waypoint] = hint_refuels.get(step.waypoint, 0) + 1
            elif step.kind is StepKind.TRANSMIT:
                hint_sends += 1
        # transmissions
        count = 0
        if tc is not None and instance.can_transmit(a):
            options = [instance.option(a, g) for g in groups]
            u_img = sum(o.image_units for o in options if o is not None)
            u_smp = sum(o.sample_units for o in options if o is not None)
            ci, cs = vehicle.image_capacity, vehicle.sample_capacity
            li, ls = vehicle.initial_image_data, vehicle.initial_sample_data
            most = (li + u_img) // ci + (ls + u_smp) // cs
            least = max(0, -(-(li + u_img - ci) // ci)) + max(0, -(-(ls + u_smp - cs) // cs))
            need = least + 1 if instance.needs_transmission else least
            count = min(need, most)
            # a cap below the sends the stores force would cut every solution off
            cap = max(max_tc_copies, min(least, most))
            if count > cap:
                notes.append(f"{a}: TC copies capped at {cap} (derived {count})")
                count = cap
            count = max(count, hint_sends)
        tcs[a] = count
        # refuels
        wps = {vehicle.start} | {instance.groups[g].waypoint for g in groups}
        if count and tc is not None:
            wps.add(tc)
        reach = usable_docks(instance, a, wps)
        dock_counts: dict[str, int] = {}
        if reach:
            drain = _tour_drain(instance, a, groups)
            if any(shares.get(g, 1) > 1 for g in groups):
                drain = drain / fleet
            threshold = instance.refuel_max_energy(a)
            per_cycle = instance.energy_after_refuel(a) - threshold
            first = vehicle.energy - threshold
            refuels = 0
            if drain > first and per_cycle > 0:
                refuels = math.ceil((drain - Fraction(first)) / per_cycle)
            refuels = max(refuels, sum(hint_refuels.values()))
            # the cap applies per dock, but never leaves fewer copies in all
            # than the estimated refuels need (one dock: the static case)
            cap = max(max_dock_copies, -(-(refuels + 1) // len(reach)))
            k = min(refuels + 1, cap)
            if refuels + 1 > cap:
                notes.append(
                    f"{a}: dock copies capped at {cap} per dock (estimated {refuels} refuels)"
                )
            for d in reach:
                dock_counts[d] = max(k, hint_refuels.get(d, 0))
        docks[a] = dock_counts
    return CopyCounts(docks=docks, tcs=tcs, notes=tuple(notes))


def static_lower_bound(network: Network) -> int:
    """A lower bound (ticks) on the model's makespan from node durations and least lags.

    Each node on a route is entered by exactly one arc, so an AUV's route lasts
    at least ``sum_j (d_j + min_i lag_ij)`` over its mandatory visits; groups
    several AUVs may perform contribute their cheapest option to the fleet
    total, which one of ``|fleet|`` AUVs carries at least ``1/|fleet|`` of.
    """
    best = 0
    total = 0
    shared: dict[int, int] = {}
    working = 0
    for net in network.auvs.values():
        own = 0
        has_work = False
        for n in net.nodes:
            if n.kind is not NodeKind.VISIT:
                continue
            has_work = True
            lags = [a.lag for a in net.incoming(n.index)]
            if not lags:
                continue
            cost = n.duration + min(lags)
            if n.mandatory:
                own += cost
            else:
                assert n.group is not None
                shared[n.group] = min(shared.get(n.group, cost), cost)
        working += 1 if has_work else 0
        best = max(best, own)
        total += own
    total += sum(shared.values())
    if working:
        best = max(best, -(-total // working))
    return best


def rounding_error(network: Network) -> Fraction:
    """Largest excess (ticks) of a chain of the tick model over the same chain exactly.

    A longest path through the precedence graph enters every node at most once,
    by one AUV arc or one ASV arc; each adds less than one tick per rounded
    duration.  The sum over all nodes of the largest error of their incoming
    arcs and of their own duration bounds the excess of any path.
    """
    err = Fraction(0)
    asv_in: dict[tuple[str, int], Fraction] = {}
    if network.asv is not None:
        for arc in network.asv.arcs:
            if arc.head == 0:
                continue
            key = network.asv.copies[arc.head - 1]
            asv_in[key] = max(asv_in.get(key, Fraction(0)), arc.error)
    for name, net in network.auvs.items():
        for n in net.nodes[1:]:
            arcs = net.incoming(n.index)
            worst = max((a.error for a in arcs), default=Fraction(0))
            own = n.duration_error * (2 if n.kind is NodeKind.TC else 1)
            err += worst + own + asv_in.get((name, n.index), Fraction(0))
    return err


def serial_horizon(network: Network) -> int:
    """An upper bound (ticks) on the makespan of an optimal schedule of the model.

    The earliest-start schedule of any solution has a critical path that
    enters every node at most once; summing each node's largest lag in, its
    largest duration and its largest ASV lag in bounds it.
    """
    total = 0
    asv_in: dict[tuple[str, int], int] = {}
    if network.asv is not None:
        for arc in network.asv.arcs:
            if arc.head:
                key = network.asv.copies[arc.head - 1]
                asv_in[key] = max(asv_in.get(key, 0), arc.lag)
    for name, net in network.auvs.items():
        for n in net.nodes[1:]:
            arcs = net.incoming(n.index)
            if not arcs:
                continue
            total += max(a.lag for a in arcs)
            if n.kind is NodeKind.DOCK:
                total += max(a.dock_duration for a in arcs)
            elif n.kind is NodeKind.TC:
                total += 2 * (net.send_duration + network.sep)
            else:
                total += n.duration
            total += asv_in.get((name, n.index), 0)
    return total + 1


def _least_refuels(net: AuvNetwork) -> int:
    """Refuels an AUV needs at least for its mandatory visits.

    Each mandatory visit ``j`` is entered by one arc, so the route drains at
    least ``D = sum_j (u_j + min_i c_ij)``; a refuel returns at most
    ``after - min E_before``, so ``R >= ceil((D - e_0) / gain)``.
    """
    dock_arcs = [a for a in net.arcs if a.head and net.nodes[a.head].kind is NodeKind.DOCK]
    if not dock_arcs:
        return 0
    gain = net.after_refuel - min(a.min_leave for a in dock_arcs)
    drain = 0
    for n in net.nodes:
        if n.kind is NodeKind.VISIT and n.mandatory:
            arcs = net.incoming(n.index)
            drain += n.energy_used + (min(a.drain for a in arcs) if arcs else 0)
    if drain <= net.initial_energy or gain <= 0:
        return 0
    return -(-(drain - net.initial_energy) // gain)


def add_redundant_constraints(
    model: cp_model.CpModel, network: Network, variables: ModelVariables
) -> None:
    """Valid redundant constraints that tighten CP-SAT's lower bound.

    **Route workload** (per AUV; ``w_ij = lag_ij + d_j``, a dock head's
    ``d_j`` the arc's refuel-and-undock duration, TC heads counted by sends):

    .. math::

        \\mathit{makespan} \\ge \\sum_{ij} w_{ij} x_{ij}
        + \\sum_{c} \\big((\\mathit{send} + sep)\\, n_c - sep\\, p_c\\big)

    since the route's last end is its lags and durations plus waiting.  Summed
    over the fleet it gives "total work over fleet size" to the LP.

    **Energy balance** (per AUV; ``c_ij`` navigation drains, ``u_j`` visit
    drains, a refuel from ``w_i`` at least ``d(w_i, dock) rate + m`` before):

    .. math::

        \\sum_{ij} c_{ij} x_{ij} + \\sum_j u_j p_j + \\mathit{send} \\sum_c n_c
        \\le e_0 + \\sum_{i \\to \\mathrm{dock}} (\\mathit{after} - \\underline{E}_{ij}) x_{ij}

    so energy-hungry allocations force refuels, whose durations the workload
    constraint then charges.

    **Storage balance** (per AUV and store): every send empties a full store,
    so the final level is what was collected minus ``C`` per send:

    .. math:: 0 \\le l_0 + \\sum_j \\mathit{units}_j\\, p_j - C \\sum_c si_c \\le C

    which makes the LP visit the TC as often as the data require; with the
    mandatory visits' units ``U`` it sends at least ``ceil((l_0 + U - C) / C)``
    times.

    **No final send of a store that cannot end empty**: with all units
    fixed and ``(l_0 + U) mod C != 0`` the store's last level is positive, so a
    TC copy sending it is never the last node: ``x_{c,end} + si_c <= 1``.

    **Least refuels**: ``sum_k p_k >= R`` with ``R`` from
    :func:`_least_refuels` (the LP alone would refuel fractionally).

    **ASV workload** (``r`` the least refuel duration into each copy):

    .. math::

        \\mathit{makespan} \\ge \\sum_{pq} (\\mathit{lag}_{pq} + r_q) y_{pq}
        + (sep + \\mathrm{undock})(1 - \\mathit{idle})
    """
    sep = network.sep
    undock = ticks_up(network.instance.undock_duration())
    for v in variables.auvs.values():
        net = v.network
        work: list[Expr] = []
        drains: list[Expr] = []
        gains: list[Expr] = []
        for arc in net.arcs:
            if arc.head == 0:
                continue
            x = v.arcs[(arc.tail, arc.head)]
            head = net.nodes[arc.head]
            if head.kind is NodeKind.DOCK:
                work.append((arc.lag + arc.dock_duration) * x)
                gains.append((net.after_refuel - arc.min_leave) * x)
            elif head.kind is NodeKind.VISIT:
                work.append((arc.lag + head.duration) * x)
            else:
                work.append(arc.lag * x)
            if arc.drain:
                drains.append(arc.drain * x)
        for n in net.nodes:
            if n.kind is NodeKind.VISIT and n.energy_used:
                drains.append(n.energy_used * v.present_expr(n.index))
        for i in net.tcs:
            work.append((net.send_duration + sep) * v.sends(i) - sep * v.present[i])
            drains.append(net.send_drain * v.sends(i))
        if work:
            model.add(variables.makespan >= sum(work))
        if drains:
            model.add(sum(drains) <= net.initial_energy + sum(gains))
        for tracked, init, cap, units_of, send in (
            (net.track_image, net.initial_image, net.image_capacity, "image_units", v.send_image),
            (
                net.track_sample,
                net.initial_sample,
                net.sample_capacity,
                "sample_units",
                v.send_sample,
            ),
        ):
            if not tracked:
                continue
            collected = init + sum(
                getattr(n, units_of) * v.present_expr(n.index)
                for n in net.nodes
                if n.kind is NodeKind.VISIT and getattr(n, units_of)
            )
            sent = cap * sum(send.values()) if send else 0
            model.add(collected - sent <= cap)
            model.add(collected - sent >= 0)
            fixed_units = init + sum(
                getattr(n, units_of) for n in net.nodes if n.kind is NodeKind.VISIT and n.mandatory
            )
            least_sends = max(0, -(-(fixed_units - cap) // cap))
            if least_sends and send:
                model.add(sum(send.values()) >= least_sends)
            all_fixed = all(
                n.mandatory or not getattr(n, units_of)
                for n in net.nodes
                if n.kind is NodeKind.VISIT
            )
            if all_fixed and fixed_units % cap:
                # the store never ends empty: a send of it is never the last step
                for i, s in send.items():
                    end = v.arcs.get((i, 0))
                    if end is not None:
                        model.add_bool_or([~end, ~s])
        refuels = [v.present[i] for idx in net.docks.values() for i in idx]
        least_refuels = _least_refuels(net)
        if refuels and least_refuels:
            model.add(sum(refuels) >= least_refuels)
    asv, anet = variables.asv, network.asv
    if asv is not None and anet is not None and asv.idle is not None:
        least: dict[int, int] = {}
        for k, (auv, i) in enumerate(anet.copies, start=1):
            durs = [a.dock_duration for a in network.auvs[auv].incoming(i)]
            least[k] = min(durs) - sep - undock if durs else 0
        terms = [
            (arc.lag + least[arc.head]) * asv.arcs[(arc.tail, arc.head)]
            for arc in anet.arcs
            if arc.head != 0
        ]
        if terms:
            model.add(variables.makespan >= sum(terms) + (sep + undock) * (1 - asv.idle))
