"""Complete assignments of the model's variables: from schedules (hints) and back.

:func:`assign_schedule` maps a :class:`~cpfleet.planning.schedule.Schedule`
onto the model's nodes (goal steps to visit nodes, the ``k``-th refuel at a
dock to that dock's copy ``k``, the ``k``-th transmission to TC copy ``k``) and
walks the routes with the model's own integer rules, which gives a value for
every variable: arcs, presences, starts, durations, energies, store levels,
send flags, inspection flags, the ASV's arcs and the makespan.  Start times
are the earliest ones for the orders of the ASV and of the TC channel given by
the schedule's planned starts (ties by AUV and route position), as the
exporter does; without planned starts, by the routes' own earliest times.

:func:`decode_solution` reads a solved model back into a schedule.
"""

from __future__ import annotations

import itertools
from collections.abc import Callable
from dataclasses import dataclass, field
from fractions import Fraction

from cpfleet.planning.instance import StepKind
from cpfleet.planning.schedule import Schedule, Step
from cpfleet.solvers.ortools.network import (
    TICKS_PER_SECOND,
    AuvNetwork,
    Inspection,
    Network,
    NodeKind,
    ticks_up,
)
from cpfleet.solvers.ortools.variables import IntVar, ModelVariables

__all__ = [
    "Assignment",
    "Visit",
    "assign_routes",
    "assign_schedule",
    "decode_solution",
    "hint_pairs",
]

_CONTRADICTION = "the planned orders of the ASV and the channel contradict the routes"


@dataclass(frozen=True, slots=True)
class Visit:
    """A node on a route, with the send flags of a TC copy."""

    node: int
    send_image: bool = False
    send_sample: bool = False


@dataclass
class Assignment:
    """Values of the model's variables for a set of routes.

    ``problems`` lists the model rules the routes break (an assignment with
    problems is still a usable, if infeasible, hint).
    """

    routes: dict[str, list[Visit]]
    start: dict[tuple[str, int], int] = field(default_factory=dict)
    duration: dict[tuple[str, int], int] = field(default_factory=dict)
    energy: dict[tuple[str, int], int] = field(default_factory=dict)
    image: dict[tuple[str, int], int] = field(default_factory=dict)
    sample: dict[tuple[str, int], int] = field(default_factory=dict)
    inspected: dict[tuple[str, int], bool] = field(default_factory=dict)
    asv_order: list[int] = field(default_factory=list)
    makespan: int = 0
    problems: list[str] = field(default_factory=list)

    @property
    def feasible(self) -> bool:
        return not self.problems

    def end(self, network: Network, auv: str, node: int) -> int:
        net = network.auvs[auv]
        kind = net.nodes[node].kind
        s = self.start[(auv, node)]
        if kind is NodeKind.TC:
            visit = next(v for v in self.routes[auv] if v.node == node)
            n = int(visit.send_image) + int(visit.send_sample)
            return s + n * (net.send_duration + network.sep) - network.sep
        return s + self.duration[(auv, node)]


def _map_steps(
    network: Network, schedule: Schedule
) -> tuple[dict[str, list[Visit]], dict[tuple[str, int], int], list[str]]:
    """Nodes of each step, the route position of each node, and mapping problems."""
    routes: dict[str, list[Visit]] = {}
    positions: dict[tuple[str, int], int] = {}
    problems: list[str] = []
    for auv, net in network.auvs.items():
        visits: list[Visit] = []
        used: dict[str, int] = {}
        tc_used = 0
        for pos, step in enumerate(schedule.routes.get(auv, ())):
            if step.kind is StepKind.GOAL:
                assert step.group is not None
                node = net.node_of_group(step.group)
                if node is None:
                    problems.append(f"{auv} step {pos}: visit group {step.group} is not allowed")
                    continue
                visit = Visit(node)
            elif step.kind is StepKind.NAVIGATE:
                problems.append(f"{auv} step {pos}: the route model has no pure navigation")
                continue
            elif step.kind is StepKind.FILL:
                problems.append(f"{auv} step {pos}: the route model has no fill")
                continue
            elif step.kind is StepKind.REFUEL:
                copies = net.docks.get(step.waypoint, ())
                k = used.get(step.waypoint, 0)
                if k >= len(copies):
                    problems.append(f"{auv} step {pos}: no copy left of dock {step.waypoint}")
                    continue
                used[step.waypoint] = k + 1
                visit = Visit(copies[k])
            else:
                if tc_used >= len(net.tcs):
                    problems.append(f"{auv} step {pos}: no TC copy left")
                    continue
                visit = Visit(net.tcs[tc_used], step.send_image, step.send_sample)
                tc_used += 1
            visits.append(visit)
            positions[(auv, visit.node)] = pos
        routes[auv] = visits
    extra = sorted(set(schedule.routes) - set(network.auvs))
    problems += [f"route of unknown AUV {a!r}" for a in extra]
    return routes, positions, problems


def assign_schedule(network: Network, schedule: Schedule) -> Assignment:
    """A complete assignment of the model's variables for ``schedule``."""
    routes, positions, problems = _map_steps(network, schedule)
    order_keys: dict[tuple[str, int], tuple[Fraction, str, int]] | None = {}
    for (auv, node), pos in positions.items():
        if network.auvs[auv].nodes[node].kind is NodeKind.VISIT:
            continue
        start = schedule.routes[auv][pos].start
        if start is None or order_keys is None:
            order_keys = None
            continue
        order_keys[(auv, node)] = (start, auv, pos)
    result = assign_routes(network, routes, order_keys)
    if order_keys is not None and any(_CONTRADICTION in p for p in result.problems):
        result = assign_routes(network, routes, None)
    result.problems = problems + result.problems
    return result


def _walk(network: Network, auv: str, route: list[Visit], out: Assignment) -> None:
    """Energies, levels, inspection flags and durations along one route."""
    net = network.auvs[auv]
    energy = net.initial_energy
    image, sample = net.initial_image, net.initial_sample
    inspected = False
    prev = 0
    for pos, visit in enumerate(route):
        node = net.nodes[visit.node]
        key = (auv, visit.node)
        arc = net.arc(prev, visit.node)
        where = f"{auv} step {pos} ({node.label})"
        if arc is None:
            out.problems.append(f"{where}: no arc from {net.nodes[prev].label}")
            out.duration[key] = node.duration
            out.energy[key] = max(node.energy_floor, 0)
            out.image[key] = image
            out.sample[key] = sample
            out.inspected[key] = False
            prev = visit.node
            continue
        if arc.needs_inspected and not inspected:
            out.problems.append(f"{where}: explores without navigating into {node.waypoint}")
        if arc.inspection is Inspection.NAVIGATES:
            inspected = True
        elif arc.inspection is Inspection.CLEARS:
            inspected = False
        if node.kind is NodeKind.DOCK:
            if not arc.min_leave <= energy <= (arc.max_leave or 0):
                out.problems.append(f"{where}: energy {energy} outside the refuel window")
            energy = net.after_refuel
            out.duration[key] = arc.dock_duration
        else:
            if arc.navigates and energy < arc.min_leave:
                out.problems.append(f"{where}: too little energy to navigate")
            energy -= arc.drain
            if node.kind is NodeKind.VISIT:
                energy -= node.energy_used
                if energy < node.energy_floor:
                    out.problems.append(f"{where}: too little energy for the visit")
                image += node.image_units
                sample += node.sample_units
                out.duration[key] = node.duration
            else:
                n = int(visit.send_image) + int(visit.send_sample)
                if n == 0:
                    out.problems.append(f"{where}: a transmission that sends nothing")
                energy -= net.send_drain * n
                if visit.send_image and energy + net.send_drain * n < net.send_image_floor:
                    out.problems.append(f"{where}: too little energy to send images")
                if visit.send_sample and (
                    energy + net.send_drain * int(visit.send_sample) < net.send_sample_floor
                ):
                    out.problems.append(f"{where}: too little energy to send samples")
                if visit.send_image:
                    if image != net.image_capacity:
                        out.problems.append(f"{where}: image store not full")
                    image = 0
                if visit.send_sample:
                    if sample != net.sample_capacity:
                        out.problems.append(f"{where}: sample store not full")
                    sample = 0
                out.duration[key] = 0
            if energy < 0:
                out.problems.append(f"{where}: negative energy")
        if image > net.image_capacity or sample > net.sample_capacity:
            out.problems.append(f"{where}: store overflow")
        out.energy[key] = energy
        out.image[key] = image
        out.sample[key] = sample
        out.inspected[key] = inspected and visit.node in net.inspect_nodes
        prev = visit.node


def _lag(net: AuvNetwork, tail: int, head: int) -> int:
    arc = net.arc(tail, head)
    return arc.lag if arc is not None else 0


def assign_routes(
    network: Network,
    routes: dict[str, list[Visit]],
    order_keys: dict[tuple[str, int], tuple[Fraction, str, int]] | None = None,
) -> Assignment:
    """A complete assignment for ``routes`` (node sequences per AUV).

    ``order_keys`` orders the refuels on the ASV and the sends on the channel
    (smallest key first); without it, the routes' earliest times without the
    ASV and the channel are used, which never contradicts the routes.
    """
    out = Assignment(routes={a: list(routes.get(a, [])) for a in network.auvs})
    for auv in network.auvs:
        _walk(network, auv, out.routes[auv], out)
    sep = network.sep
    undock = ticks_up(network.instance.undock_duration())

    def end_of(auv: str, node: int) -> int:
        return out.end(network, auv, node)

    # earliest times without shared resources, for a default order
    for auv, route in out.routes.items():
        net = network.auvs[auv]
        prev = 0
        t_end = 0
        for visit in route:
            out.start[(auv, visit.node)] = t_end + _lag(net, prev, visit.node)
            t_end = end_of(auv, visit.node)
            prev = visit.node
    if order_keys is None:
        order_keys = {
            (auv, v.node): (Fraction(out.start[(auv, v.node)]), auv, pos)
            for auv, route in out.routes.items()
            for pos, v in enumerate(route)
            if network.auvs[auv].nodes[v.node].kind is not NodeKind.VISIT
        }
    refuels = sorted(
        (k for k in order_keys if network.auvs[k[0]].nodes[k[1]].kind is NodeKind.DOCK),
        key=lambda k: order_keys[k],
    )
    sends = sorted(
        (k for k in order_keys if network.auvs[k[0]].nodes[k[1]].kind is NodeKind.TC),
        key=lambda k: order_keys[k],
    )
    asv_index: dict[tuple[str, int], int] = {}
    if network.asv is not None:
        asv_index = {c: k for k, c in enumerate(network.asv.copies, start=1)}
        out.asv_order = [asv_index[k] for k in refuels if k in asv_index]
    asv_lag: dict[tuple[int, int], int] = {}
    if network.asv is not None:
        asv_lag = {(a.tail, a.head): a.lag for a in network.asv.arcs}
        chain = [0, *out.asv_order]
        for p, q in itertools.pairwise(chain):
            if (p, q) not in asv_lag:
                out.problems.append(f"the ASV cannot go from node {p} to node {q}")

    # longest paths over routes + ASV order + channel order + per-dock order
    for _ in range(sum(len(r) for r in out.routes.values()) + 2):
        changed = False

        def push(key: tuple[str, int], value: int) -> None:
            nonlocal changed
            if value > out.start[key]:
                out.start[key] = value
                changed = True

        for auv, route in out.routes.items():
            net = network.auvs[auv]
            prev = 0
            for visit in route:
                base = 0 if prev == 0 else end_of(auv, prev)
                push((auv, visit.node), base + _lag(net, prev, visit.node))
                prev = visit.node
        if network.asv is not None:
            prev_key: tuple[str, int] | None = None
            for key in refuels:
                k = asv_index[key]
                if prev_key is None:
                    push(key, asv_lag.get((0, k), 0))
                else:
                    p = asv_index[prev_key]
                    refuel_end = end_of(*prev_key) - sep - undock
                    push(key, refuel_end + asv_lag.get((p, k), 0))
                prev_key = key
            last_at: dict[str, tuple[str, int]] = {}
            for key in refuels:
                dock = network.auvs[key[0]].nodes[key[1]].waypoint
                if dock in last_at:
                    push(key, end_of(*last_at[dock]) + sep)
                last_at[dock] = key
        for a_key, b_key in itertools.pairwise(sends):
            push(b_key, end_of(*a_key) + sep)
        if not changed:
            break
    else:
        out.problems.append(_CONTRADICTION)

    # values of the nodes off the routes, and the makespan
    for auv, net in network.auvs.items():
        on = {v.node for v in out.routes[auv]}
        for n in net.nodes[1:]:
            key = (auv, n.index)
            if n.index in on:
                continue
            out.start[key] = 0
            durs = [a.dock_duration for a in net.incoming(n.index)]
            out.duration[key] = (
                (min(durs) if durs else 0)
                if n.kind is NodeKind.DOCK
                else (n.duration if n.kind is NodeKind.VISIT else 0)
            )
            out.energy[key] = net.after_refuel if n.kind is NodeKind.DOCK else n.energy_floor
            out.image[key] = min(n.image_units, net.image_capacity)
            out.sample[key] = min(n.sample_units, net.sample_capacity)
            out.inspected[key] = False
        for v in out.routes[auv]:
            out.makespan = max(out.makespan, end_of(auv, v.node))
    if out.makespan > network.horizon:
        out.problems.append(f"makespan {out.makespan} beyond the horizon {network.horizon}")
    return out


def hint_pairs(
    assignment: Assignment, network: Network, variables: ModelVariables
) -> list[tuple[IntVar, int]]:
    """``(variable, value)`` for every variable of the model."""
    pairs: list[tuple[IntVar, int]] = []
    for auv, v in variables.auvs.items():
        net = network.auvs[auv]
        route = assignment.routes[auv]
        on = {x.node for x in route}
        used: set[tuple[int, int]] = set()
        chain = [0, *(x.node for x in route)]
        if route:
            used |= set(itertools.pairwise(chain))
            used.add((chain[-1], 0))
        for key, lit in v.arcs.items():
            pairs.append((lit, int(key in used)))
        for i, lit in v.present.items():
            pairs.append((lit, int(i in on)))
        if v.idle is not None:
            pairs.append((v.idle, int(not route)))
        sends = {x.node: x for x in route}
        for i in v.start:
            k = (auv, i)
            pairs.append((v.start[i], assignment.start[k]))
            kind = net.nodes[i].kind
            if kind is NodeKind.DOCK:
                pairs.append((v.duration[i], assignment.duration[k]))
                pairs.append((v.finish[i], assignment.start[k] + assignment.duration[k]))
            if kind is NodeKind.TC:
                x = sends.get(i)
                n = 0 if x is None else int(x.send_image) + int(x.send_sample)
                size = n * (net.send_duration + network.sep)
                pairs.append((v.size[i], size))
                pairs.append((v.finish[i], assignment.start[k] + size))
            if net.nodes[i].kind is not NodeKind.DOCK:
                pairs.append((v.energy[i], assignment.energy[k]))
            if i in v.image:
                pairs.append((v.image[i], assignment.image[k]))
            if i in v.sample:
                pairs.append((v.sample[i], assignment.sample[k]))
            if i in v.send_image:
                x = sends.get(i)
                pairs.append((v.send_image[i], int(x is not None and x.send_image)))
                pairs.append((v.send_sample[i], int(x is not None and x.send_sample)))
            if i in v.inspected:
                pairs.append((v.inspected[i], int(assignment.inspected[k])))
    if variables.asv is not None and network.asv is not None:
        chain = [0, *assignment.asv_order]
        used_asv: set[tuple[int, int]] = set()
        if assignment.asv_order:
            used_asv = set(itertools.pairwise(chain))
            used_asv.add((chain[-1], 0))
        for key, lit in variables.asv.arcs.items():
            pairs.append((lit, int(key in used_asv)))
        assert variables.asv.idle is not None
        pairs.append((variables.asv.idle, int(not assignment.asv_order)))
    pairs.append((variables.makespan, assignment.makespan))
    return pairs


def decode_solution(
    network: Network, variables: ModelVariables, value: Callable[[IntVar], int]
) -> tuple[Schedule, dict[str, list[Visit]]]:
    """The schedule of a solution (``value`` reads a variable's value)."""
    routes: dict[str, tuple[Step, ...]] = {}
    visits: dict[str, list[Visit]] = {}
    for auv, v in variables.auvs.items():
        net = network.auvs[auv]
        succ: dict[int, int] = {}
        for (t, h), lit in v.arcs.items():
            if value(lit):
                succ[t] = h
        steps: list[Step] = []
        seq: list[Visit] = []
        cur = succ.get(0, 0)
        guard = 0
        while cur != 0 and guard <= len(net.nodes):
            guard += 1
            node = net.nodes[cur]
            start = Fraction(value(v.start[cur]), TICKS_PER_SECOND)
            if node.kind is NodeKind.VISIT:
                assert node.group is not None
                steps.append(Step.goal(node.group, node.waypoint, start=start))
                seq.append(Visit(cur))
            elif node.kind is NodeKind.DOCK:
                steps.append(Step.refuel(node.waypoint, start=start))
                seq.append(Visit(cur))
            else:
                si, ss = bool(value(v.send_image[cur])), bool(value(v.send_sample[cur]))
                steps.append(Step.transmit(node.waypoint, image=si, sample=ss, start=start))
                seq.append(Visit(cur, si, ss))
            cur = succ.get(cur, 0)
        routes[auv] = tuple(steps)
        visits[auv] = seq
    return Schedule(routes), visits
