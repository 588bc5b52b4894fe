"""Probe: a column-generation bound on ``joint`` mode's makespan, one walk per AUV.

The routing relaxation's ``joint`` bound (:mod:`cpfleet.solvers.ortools.relaxation`)
pools the fleet: one circuit through every start, group and forced TC run,
divided by the number of AUVs.  It lets the runs and refuels pool across the
AUVs and the work split evenly, which no plan does.  This probe bounds the
makespan over every allocation with one relaxed walk per AUV instead, by
Dantzig-Wolfe decomposition and a Lagrangian bound, and prints it beside the
fleet bound.  It is outside the package.

Columns
-------
A column ``c = (a, D, W)`` is an AUV ``a``, a set ``D`` of groups it may do and
a walk ``W`` from its start through ``D`` and ``n`` TC nodes (never adjacent,
never last, first only where a store starts full).  Its time is the one-AUV
relaxation of the module above, without the refuel detours and the final
energy (dropping terms keeps it a relaxation):

.. math:: T_c = \\sigma_a L(W) + \\sum_{g \\in D} A_{ag} + S\\,t_{send} + R\\,t_{refuel}
          - t_{ms}

with ``n >= least_sends`` of each store (``C (n + 1) >= l_0 + U(D)``),
``S = S_{img} + S_{smp}`` the stores' least sends, the least refuels ``R``
with ``after R >= rate L + W(D) + S e_{send} - e_0`` and ``t_ms`` the
millisecond rounding of the exported durations.  Every AUV's route in a plan
maps to a column no longer than the route.

Master
------
With ``lambda_c`` the weight of column ``c``,

.. math:: \\min M \\quad\\text{s.t.}\\quad \\sum_{c \\ni g} \\lambda_c \\ge 1\\ (\\pi_g),\\quad
          \\sum_{c \\in C_a} \\lambda_c = 1\\ (\\mu_a),\\quad
          M \\ge \\sum_{c \\in C_a} T_c \\lambda_c\\ (\\nu_a)

is a relaxation of the makespan over every allocation (a plan picks one
column per AUV).  For any ``pi >= 0`` and ``nu >= 0`` with ``sum_a nu_a = 1``,
``mu_a = min_c (nu_a T_c - sum_{g in c} pi_g)`` over *all* columns of ``a``
makes the dual feasible, so

.. math:: \\mathit{makespan} \\ge \\sum_g \\pi_g + \\sum_a \\underline{\\mu}_a

for any lower bound ``mu_a`` on that minimum (the *pricing* problem of
``a``).  The restricted master (GLOP, over the columns found so far) gives
the duals; each AUV's pricing is a prize-collecting walk, a CP-SAT circuit
with optional groups and TC nodes, whose proven objective bound is the
``mu_a`` of the Lagrangian bound and whose solutions are new columns.  The
best bound over the iterations is printed; the prices are smoothed towards
the best bound's (Wentges, 0.7), which any point keeps valid.

**The fleet's sends.**  Every allocation sends each kind ``k`` at least
``N_k = ceil((sum_a l_0 + U_k) / C) - K`` times in all (the pooled stores, as
the fleet bound counts them), so the master has
``sum_c S_{k,c} lambda_c >= N_k`` (dual ``rho_k``) and the pricing rewards
each send with ``rho_k``; a column sends kind ``k`` at least its least sends,
at most once per run and once at the end, each of a full store.

Cases (``--split``)
-------------------
Every plan has, for each AUV, no run (a TC node followed by a visit) or at
least one, so the least of the ``2^K`` bounds with each AUV's columns so
restricted is a bound too.  In a case an AUV without runs has no empty
column's alternative to mix with one that runs, which the master above may
do (its runs are fractional).

Integer master
--------------
The master as an integer programme over the columns found (one per AUV,
every group covered, CP-SAT): the best allocation of those columns.  It is an
upper bound on this relaxation's optimum over every allocation, not a bound
on the makespan: between it and the master's value lies what branching on
the columns could add to the bound.

Branching (``--branch N``)
--------------------------
Best-first branch-and-price (:func:`branch_and_price`) for ``N`` nodes: the
open node with the least bound is split on the group and AUV whose master
share lies nearest 1/2, one child barring the group from that AUV's columns
and the other from every other AUV's.  Every plan lies in one child, so the
least bound over the open nodes is a bound.
"""

from __future__ import annotations

import argparse
import heapq
import itertools
import math
from collections.abc import Collection, Mapping
from dataclasses import dataclass
from fractions import Fraction

from _machine import describe
from joint_starts import _search
from ortools.linear_solver import pywraplp
from ortools.sat.python import cp_model

from cpfleet.checker import check_plan
from cpfleet.pddl.problem_writer import problem_to_pddl
from cpfleet.planning.allocation import allocate
from cpfleet.planning.export import export_schedule
from cpfleet.planning.instance import PlanningInstance, compile_instance, least_sends
from cpfleet.resources import domain_path
from cpfleet.scenarios import load_preset
from cpfleet.solvers.ortools.relaxation import metric_closure, relaxation_bound
from cpfleet.vocabulary import to_fraction

#: Walk lengths in integer centimetres.
_CM = 100
#: The pricing objective in integer units of 1 / _SCALE seconds.
_SCALE = 100_000
#: Energies in integer units of 1 / _ENERGY of the mission's.
_ENERGY = 1000


@dataclass(frozen=True)
class Column:
    """One AUV's relaxed walk: its groups and its time ``T_c`` (seconds)."""

    auv: str
    groups: frozenset[int]
    time: float
    sends: tuple[int, int] = (0, 0)
    runs: int = 0


class Pricing:
    """The prize-collecting walk of one AUV: ``min nu T_c - sum pi_g`` over its columns."""

    def __init__(self, instance: PlanningInstance, auv: str, most_runs: int) -> None:
        mission = instance.mission
        c = mission.constants
        v = mission.auv(auv)
        index, closure = metric_closure(instance)
        self.auv = auv
        self.groups = [g for g in range(instance.group_count) if instance.option(auv, g)]
        options = [instance.option(auv, g) for g in self.groups]
        assert all(o is not None for o in options)
        self.sigma = to_fraction(c.time_addition_factor) / to_fraction(v.speed)
        self.action = [o.duration for o in options if o is not None]
        self.image = [o.image_units for o in options if o is not None]
        self.sample = [o.sample_units for o in options if o is not None]
        self.drain = [o.energy_used for o in options if o is not None]
        self.send = instance.send_duration()
        self.per_refuel = instance.refuel_duration(auv, v.start, v.start) + (
            instance.undock_duration()
        )
        tc = instance.transmission_centre
        self.tc = None if tc is None else index[tc]
        runs = most_runs if self.tc is not None else 0
        self.labels = [index[v.start], *(index[instance.groups[g].waypoint] for g in self.groups)]
        self.labels += [self.tc] * runs if self.tc is not None else []
        self.kinds = ["s"] + ["g"] * len(self.groups) + ["t"] * runs
        self.closure = closure
        self.vehicle = v
        self.after = instance.energy_after_refuel(auv)
        self.rate = to_fraction(v.consumption_rate)
        self.send_energy = to_fraction(c.send_energy)
        self.first = v.initial_image_data >= v.image_capacity or (
            v.initial_sample_data >= v.sample_capacity
        )

    def time(self, length_cm: int, chosen: list[int], runs: int, sends: int, refuels: int) -> float:
        """``T_c`` of a walk (seconds), with the millisecond rounding taken off."""
        t = self.sigma * Fraction(length_cm, _CM) + sum(
            (self.action[i] for i in chosen), Fraction(0)
        )
        t += sends * self.send + refuels * self.per_refuel
        t -= Fraction(6 * len(chosen) + 3 * refuels + sends + runs + 2, 1000)
        return float(max(Fraction(0), t))

    def solve(
        self,
        prizes: dict[int, float],
        nu: float,
        time_limit: float,
        seed: int,
        rewards: tuple[float, float] = (0.0, 0.0),
        runs_at_least: int = 0,
        runs_at_most: int | None = None,
        excluded: Collection[int] = (),
    ) -> tuple[float, list[Column]]:
        """``(lower bound on min nu T_c - sum pi_g, columns found)`` over the columns
        with ``runs_at_least`` to ``runs_at_most`` runs (``inf``: there are none)."""
        m = cp_model.CpModel()
        n = len(self.kinds)
        present = [m.new_constant(1)] + [m.new_bool_var(f"visit_{i}") for i in range(1, n)]
        arcs: list[tuple[int, int, cp_model.LiteralT]] = []
        length: list[tuple[int, cp_model.IntVar]] = []
        for i in range(1, n):
            arcs.append((i, i, ~present[i]))
        for i, ki in enumerate(self.kinds):
            for j, kj in enumerate(self.kinds):
                if i == j:
                    continue
                if kj == "s" and ki == "t":
                    continue  # a kept run is followed by a goal visit
                if ki == "t" and kj == "t":
                    continue  # adjacent TC nodes are one run
                if ki == "s" and kj == "t" and not self.first:
                    continue
                lit = m.new_bool_var(f"x_{i}_{j}")
                arcs.append((i, j, lit))
                if kj != "s":
                    d = float(self.closure[self.labels[i], self.labels[j]])
                    if not math.isfinite(d):
                        m.add(lit == 0)
                        continue
                    if cm := math.floor(d * _CM):
                        length.append((cm, lit))
        # symmetric TC copies: used in order
        tcs = [i for i, k in enumerate(self.kinds) if k == "t"]
        for a, b in itertools.pairwise(tcs):
            m.add_implication(present[b], present[a])
        m.add_circuit(arcs)
        g_lits = present[1 : 1 + len(self.groups)]
        for i, g in enumerate(self.groups):
            if g in excluded:
                m.add(g_lits[i] == 0)
        runs = cp_model.LinearExpr.sum([present[i] for i in tcs]) if tcs else 0
        if runs_at_least > len(tcs):
            return math.inf, []
        if tcs:
            m.add(runs >= runs_at_least)
            if runs_at_most is not None:
                m.add(runs <= runs_at_most)
        total_length = cp_model.LinearExpr.weighted_sum(
            [x for _, x in length], [cm for cm, _ in length]
        )
        v = self.vehicle
        sends: list[cp_model.IntVar] = []
        kind_sends: list[cp_model.LinearExprT] = []
        send_coeffs: list[int] = []
        for cap, init, units, name, reward in (
            (v.image_capacity, v.initial_image_data, self.image, "image", rewards[0]),
            (v.sample_capacity, v.initial_sample_data, self.sample, "sample", rewards[1]),
        ):
            if cap <= 0:
                kind_sends.append(0)
                continue
            collected = cp_model.LinearExpr.weighted_sum(g_lits, units)
            m.add(cap * (runs + 1) >= init + collected)
            # at least the store's least sends, at most one per run and one at the
            # end, each of a full store
            s = m.new_int_var(0, n, f"sends_{name}")
            m.add(cap * (s + 1) >= init + collected)
            m.add(cap * s <= init + collected)
            m.add(s <= runs + 1)
            sends.append(s)
            kind_sends.append(s)
            send_coeffs.append(math.floor((nu * (float(self.send) - 0.001) - reward) * _SCALE))
        sent = cp_model.LinearExpr.sum(sends) if sends else 0
        refuels = m.new_int_var(0, n, "refuels")
        if self.after > 0:
            a = math.ceil(self.after * _ENERGY)
            b = math.floor(self.rate * _ENERGY / _CM)
            w = [math.floor(x * _ENERGY) for x in self.drain]
            e0 = math.ceil(to_fraction(v.energy) * _ENERGY)
            se = math.floor(self.send_energy * _ENERGY)
            m.add(
                a * refuels
                >= b * total_length + cp_model.LinearExpr.weighted_sum(g_lits, w) + se * sent - e0
            )
        # objective: every coefficient rounded down, so the model's optimum is at
        # most _SCALE times the true one
        per_cm = math.floor(nu * float(self.sigma) * _SCALE / _CM)
        coeffs = [
            math.floor((nu * (float(self.action[i]) - 0.006) - prizes.get(g, 0.0)) * _SCALE)
            for i, g in enumerate(self.groups)
        ]
        objective = (
            per_cm * total_length
            + cp_model.LinearExpr.weighted_sum(g_lits, coeffs)
            + cp_model.LinearExpr.weighted_sum(sends, send_coeffs)
            + math.floor(nu * (float(self.per_refuel) - 0.003) * _SCALE) * refuels
            - math.floor(nu * 0.001 * _SCALE) * runs
            - math.ceil(nu * 0.002 * _SCALE)
        )
        m.minimize(objective)
        found: list[Column] = []
        keys: set[frozenset[int]] = set()

        class Collect(cp_model.CpSolverSolutionCallback):
            def on_solution_callback(cb) -> None:  # noqa: N805 (self is the pricing)
                chosen = [i for i, x in enumerate(g_lits) if cb.value(x)]
                key = frozenset(self.groups[i] for i in chosen)
                if key in keys:
                    return
                keys.add(key)
                t = self.time(
                    int(cb.value(total_length)),
                    chosen,
                    int(cb.value(runs)) if tcs else 0,
                    int(cb.value(sent)) if sends else 0,
                    int(cb.value(refuels)),
                )
                counts = tuple(
                    int(cb.value(x)) if not isinstance(x, int) else 0 for x in kind_sends
                )
                found.append(
                    Column(
                        self.auv, key, t, (counts[0], counts[1]), int(cb.value(runs)) if tcs else 0
                    )
                )

        solver = cp_model.CpSolver()
        solver.parameters.max_deterministic_time = time_limit
        solver.parameters.num_workers = 1
        solver.parameters.random_seed = seed
        solver.parameters.linearization_level = 2
        status = solver.solve(m, Collect())
        if status == cp_model.INFEASIBLE:
            return math.inf, found
        if status not in (cp_model.OPTIMAL, cp_model.FEASIBLE):
            return -math.inf, found
        return math.floor(solver.best_objective_bound + 1e-6) / _SCALE, found


def column_bound(
    instance: PlanningInstance,
    iterations: int,
    pricing_time: float,
    seed: int = 0,
    verbose: bool = False,
    smoothing: float = 0.7,
    case: dict[str, tuple[int, int | None]] | None = None,
    pool: list[Column] | None = None,
    excluded: Mapping[str, Collection[int]] | None = None,
    fractions: dict[tuple[int, str], float] | None = None,
) -> tuple[float, float, int]:
    """``(best Lagrangian bound, last master value, columns)`` after ``iterations``.

    With ``excluded`` no column of an AUV holds the groups listed for it (a
    node of :func:`branch_and_price`); ``fractions`` receives the last
    master's share of each group on each AUV.
    """
    excluded = excluded or {}
    auvs = [v.name for v in instance.auvs]
    groups = list(range(instance.group_count))
    # at most as many runs as one AUV could need for all groups
    most = 0
    for a in auvs:
        v = instance.mission.auv(a)
        img = sum(o.image_units for g in groups if (o := instance.option(a, g)) is not None)
        smp = sum(o.sample_units for g in groups if (o := instance.option(a, g)) is not None)
        most = max(
            most,
            least_sends(v.initial_image_data, img, v.image_capacity),
            least_sends(v.initial_sample_data, smp, v.sample_capacity),
        )
    pricings = {a: Pricing(instance, a, most) for a in auvs}
    # the fleet's least sends of each kind (pooled stores): every allocation's
    # columns send at least this often in all
    vehicles = [instance.mission.auv(a) for a in auvs]
    pooled = []
    for kind in ("image", "sample"):
        cap = max(getattr(v, f"{kind}_capacity") for v in vehicles)
        init = sum(getattr(v, f"initial_{kind}_data") for v in vehicles)
        units = sum(
            min(getattr(o, f"{kind}_units") for a in auvs if (o := instance.option(a, g)))
            for g in groups
        )
        pooled.append(max(0, -(-(init + units) // cap) - len(auvs)) if cap > 0 else 0)
    case = case or {}
    ranges = {a: case.get(a, (0, None)) for a in auvs}

    def fits(col: Column) -> bool:
        low, high = ranges[col.auv]
        if col.groups & set(excluded.get(col.auv, ())):
            return False
        return col.runs >= low and (high is None or col.runs <= high)

    # the empty column where a case allows no run, else an artificial one
    columns: list[Column] = [
        Column(a, frozenset(), 0.0) if ranges[a][0] == 0 else Column(a, frozenset(), 1e6)
        for a in auvs
    ]
    columns += [c for c in (pool or []) if fits(c) and c.groups]
    # a first allocation per AUV: every group it may do, priced with nu = 1, pi = 0
    big = 1e6
    best = -math.inf
    centre: tuple[dict[int, float], dict[str, float], list[float]] | None = None
    seen: dict[str, set[frozenset[int]]] = {a: {frozenset()} for a in auvs}
    for col in columns:
        seen[col.auv].add(col.groups)
    master = math.inf
    for it in range(iterations):
        lp = pywraplp.Solver.CreateSolver("GLOP")
        assert lp is not None
        mk = lp.NumVar(0, lp.infinity(), "M")
        lam = [lp.NumVar(0, lp.infinity(), f"l{i}") for i in range(len(columns))]
        slack = {g: lp.NumVar(0, lp.infinity(), f"u{g}") for g in groups}
        slack_sends = [lp.NumVar(0, lp.infinity(), f"v{k}") for k in range(2)]
        cover = {}
        for g in groups:
            cover[g] = lp.Constraint(1, lp.infinity())
            cover[g].SetCoefficient(slack[g], 1)
        conv = {a: lp.Constraint(1, 1) for a in auvs}
        fleet_sends = [lp.Constraint(pooled[k], lp.infinity()) for k in range(2)]
        for k in range(2):
            fleet_sends[k].SetCoefficient(slack_sends[k], 1)
        span = {a: lp.Constraint(0, lp.infinity()) for a in auvs}
        for a in auvs:
            span[a].SetCoefficient(mk, 1)
        for x, col in zip(lam, columns, strict=True):
            conv[col.auv].SetCoefficient(x, 1)
            span[col.auv].SetCoefficient(x, -col.time)
            for g in col.groups:
                cover[g].SetCoefficient(x, 1)
            for k in range(2):
                fleet_sends[k].SetCoefficient(x, col.sends[k])
        obj = lp.Objective()
        obj.SetCoefficient(mk, 1)
        for g in groups:
            obj.SetCoefficient(slack[g], big)
        for k in range(2):
            obj.SetCoefficient(slack_sends[k], big)
        obj.SetMinimization()
        assert lp.Solve() == pywraplp.Solver.OPTIMAL
        master = obj.Value()
        if fractions is not None:
            fractions.clear()
            for x, col in zip(lam, columns, strict=True):
                if (w := x.solution_value()) > 1e-9:
                    for g in col.groups:
                        key = (g, col.auv)
                        fractions[key] = fractions.get(key, 0.0) + w
        pi = {g: max(0.0, cover[g].dual_value()) for g in groups}
        nu = {a: max(0.0, span[a].dual_value()) for a in auvs}
        total = sum(nu.values())
        nu = (
            {a: x / total for a, x in nu.items()} if total > 0 else {a: 1 / len(auvs) for a in auvs}
        )
        mu = {a: conv[a].dual_value() for a in auvs}
        rho = [max(0.0, fleet_sends[k].dual_value()) for k in range(2)]
        # Wentges smoothing: price at a point between the best bound's duals and
        # the master's (any point gives a valid bound)
        if centre is not None:
            pi = {g: smoothing * centre[0][g] + (1 - smoothing) * pi[g] for g in groups}
            nu = {a: smoothing * centre[1][a] + (1 - smoothing) * nu[a] for a in auvs}
            rho = [smoothing * centre[2][k] + (1 - smoothing) * rho[k] for k in range(2)]
        lagrange = sum(pi.values()) + sum(r * n for r, n in zip(rho, pooled, strict=True))
        added = 0
        for a in auvs:
            low, found = pricings[a].solve(
                pi,
                nu[a],
                pricing_time,
                seed,
                (rho[0], rho[1]),
                ranges[a][0],
                ranges[a][1],
                excluded.get(a, ()),
            )
            if low == math.inf:
                return math.inf, math.inf, len(columns)  # the case has no plan
            lagrange += min(0.0, low) if ranges[a][0] == 0 else low
            for col in found:
                rc = nu[a] * col.time - sum(pi[g] for g in col.groups) - mu[a]
                rc -= sum(r * n for r, n in zip(rho, col.sends, strict=True))
                if col.groups not in seen[a] and fits(col):
                    seen[a].add(col.groups)
                    columns.append(col)
                    if pool is not None:
                        pool.append(col)
                    added += int(rc < -1e-6)
        if lagrange > best:
            best = lagrange
            centre = (pi, nu, rho)
        if verbose:
            print(
                f"  iteration {it}: master {master:.1f}, Lagrangian {lagrange:.1f}, "
                f"best {best:.1f}, columns {len(columns)} (+{added})",
                flush=True,
            )
        if added == 0 and master - best < 1e-3 * max(1.0, master):
            break
    return best, master, len(columns)


def branch_and_price(
    instance: PlanningInstance,
    nodes: int,
    iterations: int,
    pricing_time: float,
    pool: list[Column],
    root: float,
    verbose: bool = False,
) -> tuple[float, int]:
    """``(bound, nodes expanded)``: best-first branching on a group's AUV.

    A node excludes groups from AUVs' columns.  The open node with the least
    bound is expanded on the group and AUV whose master share lies nearest
    1/2: one child excludes the group from that AUV, the other from every
    other AUV (so every plan lies in one child).  A child's bound is its
    column generation's Lagrangian bound, at least its parent's; the least
    bound over the open nodes bounds the makespan.  ``root`` is the root's
    bound, from the columns in ``pool``.
    """
    auvs = [v.name for v in instance.auvs]
    fractions: dict[tuple[int, str], float] = {}
    column_bound(instance, 1, pricing_time, pool=pool, fractions=fractions)
    counter = 0
    heap: list[tuple[float, int, dict[str, frozenset[int]], dict[tuple[int, str], float]]] = [
        (root, counter, {a: frozenset() for a in auvs}, dict(fractions))
    ]
    expanded = 0
    while heap and expanded < nodes:
        low, _, excluded, shares = heapq.heappop(heap)
        split = [(abs(w - 0.5), g, a) for (g, a), w in shares.items() if 1e-6 < w < 1 - 1e-6]
        if not split:
            heapq.heappush(heap, (low, -1, excluded, shares))  # integral: its bound is exact
            break
        _, g, a = min(split)
        expanded += 1
        children = [
            {b: gs | {g} if b == a else gs for b, gs in excluded.items()},
            {b: gs if b == a else gs | {g} for b, gs in excluded.items()},
        ]
        for child in children:
            found: dict[tuple[int, str], float] = {}
            bound, _, _ = column_bound(
                instance, iterations, pricing_time, pool=pool, excluded=child, fractions=found
            )
            counter += 1
            heapq.heappush(heap, (max(bound, low), counter, child, found))
        if verbose:
            print(
                f"  node {expanded}: group {g} on {a} (share {shares[(g, a)]:.2f}), "
                f"parent {low:.1f}, children "
                f"{', '.join(f'{h[0]:.1f}' for h in heap if h[1] > counter - 2)}, "
                f"bound {heap[0][0]:.1f}, open {len(heap)}",
                flush=True,
            )
    return (heap[0][0] if heap else math.inf), expanded


def integer_master(
    instance: PlanningInstance, columns: list[Column], time_limit: float
) -> tuple[float, dict[str, list[int]] | None]:
    """The master as an integer programme over ``columns`` (CP-SAT, milliseconds),
    and its allocation (a group two columns cover goes to the first AUV's).

    One column per AUV, every group covered, ``M >= T_c``: the best
    allocation of these columns, an upper bound on the relaxation's
    optimum over every allocation (not a plan, and no bound on the makespan);
    ``inf`` when these columns cover no allocation.
    """
    columns = columns + [Column(v.name, frozenset(), 0.0) for v in instance.auvs]
    m = cp_model.CpModel()
    auvs = [v.name for v in instance.auvs]
    chosen = [m.new_bool_var(f"c{i}") for i in range(len(columns))]
    span = m.new_int_var(0, 10**12, "makespan")
    for a in auvs:
        m.add_exactly_one([x for x, c in zip(chosen, columns, strict=True) if c.auv == a])
    for g in range(instance.group_count):
        m.add_bool_or([x for x, c in zip(chosen, columns, strict=True) if g in c.groups])
    for x, c in zip(chosen, columns, strict=True):
        m.add(span >= math.ceil(c.time * 1000)).only_enforce_if(x)
    m.minimize(span)
    solver = cp_model.CpSolver()
    solver.parameters.max_deterministic_time = time_limit
    solver.parameters.num_workers = 1
    status = solver.solve(m)
    if status not in (cp_model.OPTIMAL, cp_model.FEASIBLE):
        return math.inf, None
    allocation: dict[str, list[int]] = {a: [] for a in auvs}
    taken: set[int] = set()
    for a in auvs:
        for x, c in zip(chosen, columns, strict=True):
            if c.auv == a and solver.value(x):
                allocation[a] = sorted(c.groups - taken)
                taken |= c.groups
    return solver.objective_value / 1000, allocation


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--problems", type=int, nargs="+", default=[2])
    parser.add_argument("--robots", type=int, nargs="+", default=[3])
    parser.add_argument("--iterations", type=int, default=40)
    parser.add_argument("--pricing-time", type=float, default=1.0)
    parser.add_argument("--relaxation-time", type=float, default=1.4)
    parser.add_argument("--verbose", action="store_true")
    parser.add_argument(
        "--search",
        type=int,
        default=0,
        help="iterations of joint_starts.py's searches from the first allocation and from "
        "the integer master's (0: none)",
    )
    parser.add_argument(
        "--split", action="store_true", help="also split the plans by which AUVs make no run"
    )
    parser.add_argument(
        "--branch", type=int, default=0, help="nodes of branch-and-price to expand (0: none)"
    )
    args = parser.parse_args(argv)
    print(describe())
    print(
        f"{args.iterations} iterations at most, each pricing {args.pricing_time} deterministic s "
        f"(one worker, seed 0); the fleet bound {args.relaxation_time} deterministic s; "
        "energy model: domain"
    )
    print(
        "| cell | fleet bound | column bound | master | columns | integer master | "
        "searched: first / integer master's allocation | split's bound (least case) | cases |"
    )
    print("|---|---|---|---|---|---|---|---|---|")
    domain = domain_path().read_text(encoding="utf-8")
    for p in args.problems:
        for robots in args.robots:
            instance = compile_instance(load_preset(f"problem_{p}", robots), "domain")
            every = {v.name: list(range(instance.group_count)) for v in instance.auvs}
            fleet = relaxation_bound(instance, every, time_limit=args.relaxation_time, seed=0)
            pool: list[Column] = []
            bound, master, n = column_bound(
                instance, args.iterations, args.pricing_time, verbose=args.verbose, pool=pool
            )
            whole, allocation = integer_master(instance, pool, 20.0)
            if args.branch:
                branched, expanded = branch_and_price(
                    instance, args.branch, args.iterations, args.pricing_time, pool, bound,
                    verbose=args.verbose,
                )  # fmt: skip
                print(f"  branch-and-price: {branched:.1f} after {expanded} nodes", flush=True)
            searched = "-"
            if args.search and allocation is not None:
                first = {k: list(v) for k, v in allocate(instance, seed=0).groups.items()}
                _, from_first, _ = _search(instance, first, args.search, 0)
                _, from_master, plan = _search(instance, allocation, args.search, 0)
                problem = problem_to_pddl(instance.mission)
                valid = check_plan(domain, problem, export_schedule(instance, plan).plan).valid
                searched = (
                    f"{from_first:.0f} / {from_master:.0f} ({'valid' if valid else 'INVALID'})"
                )
            split = "-"
            cases = "-"
            if args.split:
                names = [v.name for v in instance.auvs]
                found = []
                for runs in itertools.product((0, 1), repeat=len(names)):
                    case: dict[str, tuple[int, int | None]] = {
                        a: (0, 0) if r == 0 else (1, None) for a, r in zip(names, runs, strict=True)
                    }
                    low, _, _ = column_bound(
                        instance, args.iterations, args.pricing_time, case=case, pool=pool,
                        verbose=args.verbose,
                    )  # fmt: skip
                    found.append((low, runs))
                    if args.verbose:
                        print(f"  case {runs}: {low:.1f}", flush=True)
                least = min(found)
                split = f"{least[0]:.0f}"
                cases = ", ".join(
                    f"{''.join(map(str, r))}: {'none' if low == math.inf else f'{low:.0f}'}"
                    for low, r in found
                )
            print(
                f"| problem_{p} {robots} AUV | {float(fleet.makespan):.0f} | {bound:.0f} | "
                f"{master:.0f} | {n} | {whole:.0f} | {searched} | {split} | {cases} |",
                flush=True,
            )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
