"""Visit orders from a storage-aware routing relaxation, for better hints.

CP-SAT's full model struggles to find good routes: a route's quality is
mostly its travel, which is tied up with energy and timing constraints that
only propagate along the arcs.  This module drops the battery (refuels are
counted, not placed) and the timing, and keeps what shapes a good order:

* one circuit per AUV through its start, its visit groups and optional TC
  copies (each sending at least one store), lengths in the metric closure of
  the mission's distances (:func:`~cpfleet.solvers.ortools.relaxation.metric_closure`);
* the image and sample stores as dimensions along the arcs: a visit adds its
  units, a send needs its store exactly full and empties it, a store never
  exceeds its capacity (so the sends land where the stores fill up);
* the least number of refuels ``R`` from the energy balance of
  :mod:`~cpfleet.solvers.ortools.relaxation`,
  ``after * R >= rate * L + W + E_f - e_0``;
* the objective: ``sigma * L + sends * t_send + R * (t_recharge + t_undock)``
  plus the fixed action time, in milliseconds.

Each TC copy ``c`` is the ``c``-th transmission of the route (a counter
along the arcs), which removes the copies' symmetry.  The visit order of the
best solution found is handed to the constructive heuristic
(:func:`~cpfleet.planning.heuristic.construct_schedule` with ``orders``),
whose dynamic programme inserts the refuels and the sends exactly.
"""

from __future__ import annotations

import itertools
import math
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np
from ortools.sat.python import cp_model

from cpfleet.planning.instance import PlanningInstance, StepKind, VisitOption
from cpfleet.planning.schedule import Step
from cpfleet.solvers.ortools.cpsat import new_solver, run_solver
from cpfleet.solvers.ortools.relaxation import metric_closure
from cpfleet.vocabulary import TICKS_PER_SECOND, to_fraction

__all__ = [
    "ORDER_MAX_BUILD_SHARE",
    "ORDER_SECONDS_PER_ARC",
    "OrderResult",
    "order_arcs",
    "relaxed_orders",
]

#: Energies of the relaxation in thousandths (rounded in the relaxation's favour).
_MILLI = 1000

#: Seconds building one AUV's relaxed-route model takes per arc (measured on a
#: 2-core machine: 1.6 s for the ~37 000 arcs of 150 groups and 42 TC copies).
ORDER_SECONDS_PER_ARC = 4.5e-5

#: An AUV's relaxed route is skipped when building its model would take more
#: than this share of its time (too little would be left to solve it).
ORDER_MAX_BUILD_SHARE = 0.5


@dataclass(frozen=True)
class OrderResult:
    """One AUV's relaxed route.

    Attributes
    ----------
    auv
        The AUV's name.
    order
        Visit groups in route order (empty when nothing was found).
    sends
        Transmissions of the relaxed route, as ``(position, image, sample)``:
        the send happens after the ``position``-th visit.
    objective
        The relaxed route's time (seconds), ``None`` without a solution.
    optimal
        Whether CP-SAT proved it optimal.
    deterministic_time
        CP-SAT's deterministic time spent.
    """

    auv: str
    order: tuple[int, ...]
    sends: tuple[tuple[int, bool, bool], ...]
    objective: float | None
    optimal: bool
    deterministic_time: float


def _tc_copies(instance: PlanningInstance, auv: str, opts: Sequence[VisitOption]) -> int:
    """TC copies of an AUV's relaxed route: the sends its stores can force,
    ``floor((l_i + u_i) / c_i) + floor((l_s + u_s) / c_s)``."""
    if instance.transmission_centre is None or not instance.can_transmit(auv):
        return 0
    v = instance.mission.auv(auv)
    ui = sum(o.image_units for o in opts)
    us = sum(o.sample_units for o in opts)
    return (v.initial_image_data + ui) // max(v.image_capacity, 1) + (
        v.initial_sample_data + us
    ) // max(v.sample_capacity, 1)


def order_arcs(instance: PlanningInstance, auv: str, groups: Sequence[int]) -> int:
    """Arcs of an AUV's relaxed-route model, at most ``(n + 1 + copies)^2``."""
    opts = [o for g in groups if (o := instance.option(auv, g)) is not None]
    size = len(groups) + 1 + _tc_copies(instance, auv, opts)
    return size * (size - 1)


def _route_order(
    instance: PlanningInstance,
    auv: str,
    groups: Sequence[int],
    index: Mapping[str, int],
    closure: np.ndarray,
    hint: Sequence[Step],
    *,
    time_limit: float,
    seed: int,
    workers: int,
    deterministic: bool,
) -> OrderResult:
    mission = instance.mission
    c = mission.constants
    v = mission.auv(auv)
    tc = instance.transmission_centre
    options = [instance.option(auv, g) for g in groups]
    if any(o is None for o in options) or not groups:
        return OrderResult(auv, tuple(groups), (), None, False, 0.0)
    opts = [o for o in options if o is not None]
    ci, cs = v.image_capacity, v.sample_capacity
    li, ls = v.initial_image_data, v.initial_sample_data
    copies = _tc_copies(instance, auv, opts)
    n = len(groups)
    tc_nodes = range(n + 1, n + 1 + copies)
    waypoints = [v.start, *(o.waypoint for o in opts), *([tc] * copies if tc else [])]
    labels = [index[w] for w in waypoints]
    sigma = float(to_fraction(c.time_addition_factor) / to_fraction(v.speed))
    rate = float(v.consumption_rate)

    model = cp_model.CpModel()
    present = {j: model.new_bool_var(f"tc_c{j - n - 1}_present") for j in tc_nodes}
    arcs: dict[tuple[int, int], cp_model.IntVar] = {}
    first_ok = li >= ci or ls >= cs
    for i in range(n + 1 + copies):
        for j in range(n + 1 + copies):
            if i == j:
                continue
            if j and not math.isfinite(float(closure[labels[i], labels[j]])):
                continue
            if i == 0 and j in present and not first_ok:
                continue
            if i in present and j in present and j < i:
                continue
            arcs[(i, j)] = model.new_bool_var(f"arc_{i}_{j}")
    model.add_circuit(
        [(i, j, x) for (i, j), x in arcs.items()] + [(j, j, ~p) for j, p in present.items()]
    )
    image: dict[int, cp_model.IntVar | int] = {0: li}
    sample: dict[int, cp_model.IntVar | int] = {0: ls}
    count: dict[int, cp_model.IntVar | int] = {0: 0}
    for j in range(1, n + 1 + copies):
        image[j] = model.new_int_var(0, ci, f"image_{j}")
        sample[j] = model.new_int_var(0, cs, f"sample_{j}")
        count[j] = model.new_int_var(0, copies, f"count_{j}")
    send_i: dict[int, cp_model.IntVar] = {}
    send_s: dict[int, cp_model.IntVar] = {}
    for j, p in present.items():
        send_i[j] = model.new_bool_var(f"tc_c{j - n - 1}_send_image")
        send_s[j] = model.new_bool_var(f"tc_c{j - n - 1}_send_sample")
        model.add_implication(send_i[j], p)
        model.add_implication(send_s[j], p)
        model.add_bool_or([~p, send_i[j], send_s[j]])
        model.add(image[j] == 0).only_enforce_if(send_i[j])
        model.add(sample[j] == 0).only_enforce_if(send_s[j])
        model.add(count[j] == j - n).only_enforce_if(p)
        for var in (image[j], sample[j], count[j]):
            model.add(var == 0).only_enforce_if(~p)
    for a, b in itertools.pairwise(tc_nodes):
        model.add_implication(present[b], present[a])
    for (i, j), x in arcs.items():
        if j == 0:
            continue
        if j <= n:
            o = opts[j - 1]
            model.add(image[j] == image[i] + o.image_units).only_enforce_if(x)
            model.add(sample[j] == sample[i] + o.sample_units).only_enforce_if(x)
            model.add(count[j] == count[i]).only_enforce_if(x)
        else:
            model.add(image[i] == ci).only_enforce_if([x, send_i[j]])
            model.add(image[j] == image[i]).only_enforce_if([x, ~send_i[j]])
            model.add(sample[i] == cs).only_enforce_if([x, send_s[j]])
            model.add(sample[j] == sample[i]).only_enforce_if([x, ~send_s[j]])
            model.add(count[j] == count[i] + 1).only_enforce_if(x)
    sends = sum(send_i.values()) + sum(send_s.values())
    # objective (ms) and the energy balance (thousandths), both rounded down
    travel = []
    drain = []
    for (i, j), x in arcs.items():
        if j == 0:
            continue
        d = float(closure[labels[i], labels[j]])
        if d > 0:
            travel.append(math.floor(d * sigma * TICKS_PER_SECOND) * x)
            drain.append(math.floor(d * rate * _MILLI) * x)
    refuels = model.new_int_var(0, 4 * (n + 2), "refuels")
    after = math.ceil(float(instance.energy_after_refuel(auv)) * _MILLI)
    work = math.floor(float(sum(o.energy_used for o in opts)) * _MILLI)
    send_e = math.floor(float(c.send_energy) * _MILLI)
    e0 = math.ceil(float(v.energy) * _MILLI)
    can_refuel = any(
        instance.refuel_dock(auv, w) is not None for w in {v.start, *(o.waypoint for o in opts)}
    )
    if can_refuel:
        model.add(after * refuels >= sum(drain) + work + send_e * sends - e0)
    else:
        model.add(refuels == 0)
    per_refuel = math.floor(
        float(instance.refuel_duration(auv, v.start, v.start) + instance.undock_duration()) * 1000
    )
    send_ms = math.floor(float(instance.send_duration()) * TICKS_PER_SECOND)
    model.minimize(sum(travel) + send_ms * sends + per_refuel * refuels)

    # hint: the given route's visits and sends (its refuels dropped)
    node_of = {g: k + 1 for k, g in enumerate(groups)}
    seq: list[tuple[int, bool, bool]] = []
    used_tc = 0
    for step in hint:
        if step.kind is StepKind.GOAL and step.group in node_of:
            seq.append((node_of[step.group], False, False))
        elif step.kind is StepKind.TRANSMIT and used_tc < copies:
            seq.append((n + 1 + used_tc, step.send_image, step.send_sample))
            used_tc += 1
    if len([s for s in seq if s[0] <= n]) == n:
        chain = [0, *(s[0] for s in seq), 0]
        on = set(itertools.pairwise(chain))
        for key, x in arcs.items():
            model.add_hint(x, int(key in on))
        flags = {s[0]: s for s in seq}
        for j, p in present.items():
            model.add_hint(p, int(j in flags))
            model.add_hint(send_i[j], int(j in flags and flags[j][1]))
            model.add_hint(send_s[j], int(j in flags and flags[j][2]))

    solver = new_solver(time_limit, seed=seed, workers=workers, deterministic=deterministic)
    status = run_solver(solver, model)
    dtime = float(solver.deterministic_time)
    if status not in (cp_model.OPTIMAL, cp_model.FEASIBLE):
        return OrderResult(auv, (), (), None, False, dtime)
    succ = {i: j for (i, j), x in arcs.items() if solver.value(x)}
    order: list[int] = []
    sent: list[tuple[int, bool, bool]] = []
    cur = succ.get(0, 0)
    while cur != 0 and len(order) + len(sent) <= n + copies:
        if cur <= n:
            order.append(groups[cur - 1])
        else:
            sent.append(
                (len(order), bool(solver.value(send_i[cur])), bool(solver.value(send_s[cur])))
            )
        cur = succ.get(cur, 0)
    fixed = float(sum(o.duration for o in opts))
    return OrderResult(
        auv,
        tuple(order),
        tuple(sent),
        solver.objective_value / 1000 + fixed,
        status == cp_model.OPTIMAL,
        dtime,
    )


def relaxed_orders(
    instance: PlanningInstance,
    allocation: Mapping[str, Sequence[int]],
    hint_routes: Mapping[str, Sequence[Step]],
    *,
    time_limit: float,
    seed: int,
    workers: int,
    deterministic: bool,
    first: Sequence[str] = (),
) -> list[OrderResult]:
    """Relaxed routes (see the module docstring) of every AUV with work.

    The AUVs in ``first`` go first with twice the share of the others;
    the time left by an AUV solved early goes to the next ones.  An AUV
    whose model would take more than ``ORDER_MAX_BUILD_SHARE`` of its share
    to build (``order_arcs * ORDER_SECONDS_PER_ARC``) is skipped: its result
    has an empty order and uses no time.
    """
    index, closure = metric_closure(instance)
    working = [a for a, gs in allocation.items() if gs]
    working.sort(key=lambda a: (a not in first, list(first).index(a) if a in first else 0))
    weights = [2.0 if a in first else 1.0 for a in working]
    left = time_limit
    out: list[OrderResult] = []
    for k, auv in enumerate(working):
        share = left * weights[k] / sum(weights[k:])
        groups = list(allocation[auv])
        if order_arcs(instance, auv, groups) * ORDER_SECONDS_PER_ARC > (
            ORDER_MAX_BUILD_SHARE * share
        ):
            out.append(OrderResult(auv, (), (), None, False, 0.0))
            continue
        t0 = time.perf_counter()
        result = _route_order(
            instance,
            auv,
            groups,
            index,
            closure,
            hint_routes.get(auv, ()),
            time_limit=share,
            seed=seed,
            workers=workers,
            deterministic=deterministic,
        )
        out.append(result)
        used = result.deterministic_time if deterministic else time.perf_counter() - t0
        left = max(0.0, left - used)
    return out
