"""A lower bound from a routing relaxation: travel, transmissions and refuels.

The CP-SAT model's own bound is weak because time, battery and storage only
propagate through enforced constraints.  This module bounds the makespan from
below by a separate computation that keeps what dominates the missions (the
travel between goals, the round trips to the transmission centre forced by
the stores, the refuels forced by the battery) and drops everything else.

Walks
-----
Write an AUV's route as the walk of the waypoints where its steps happen:
its start, then for every step the waypoint of the step (a goal visit's
waypoint, the TC for a transmission, the dock for a refuel).  Every leg of the
walk is a navigation or the travel part of a ``rexrov_refuelling``, both at
the AUV's speed, so the route lasts at least

.. math:: T \\ge \\sigma L + A + S\\,t_{send} + R\\,(t_{recharge} + t_{undock})

with ``sigma`` the seconds per metre (``time_addition_factor / speed``),
``L`` the walk's length, ``A`` the visits' action durations, ``S`` the sends
and ``R`` the refuels (waits and separations only add time).

Lengths are measured in the *metric closure* ``d*`` of the mission's
distances (shortest paths), which is never longer than a leg and satisfies
the triangle inequality, so removing a node from a walk never lengthens it.

**Removing the docks.**  The routes covered are cpfleet's: a refuel comes
after a goal visit, a send or the start, possibly after one pure navigation
to the waypoint ``w`` it starts from, and is followed by a visit or a send
(refuelling needs ``e <= threshold * capacity`` and leaves ``capacity -
undock``; an optimal route never ends with a refuel, dropping it keeps the
route valid).  So every dock occurrence, with its navigation, sits between two
other nodes ``p`` and ``q``; removing both shortens the walk by at least
``min_w d*(p, w) + d*(w, k(w)) + d*(k(w), q) - d*(p, q) >= delta``, the least
such detour over every ``p`` the AUV may come from (its start, its goals'
waypoints, the TC), every ``q`` (its goals' waypoints, the TC) and every
waypoint ``w`` a refuel may start from.  A refuel may also follow a refuel
(a *hop*: a pure navigation from the dock to another dock's window), which
cpfleet's routes do only where the battery a refuel leaves cannot reach some
step from a dock (:func:`hops_possible`).  Such a pool's ``p`` include the
docks: removing a chain ``p, k_1, ..., k_j, q`` of refuels saves at least the
first one's detour towards ``q`` plus, for each later one, a detour from the
dock before it, so ``j delta`` still holds; its refuels on the legs are not
bounded (two refuels may share a leg).  Where no hop is possible, a domain
plan that refuels twice between two visits is not covered.

**Runs at the TC.**  After the docks are removed, call a *run* a maximal
sequence of TC occurrences with no goal visit in between; merging each run
into one node never lengthens the walk.  A send needs its store exactly full
and empties it, so a store of capacity ``C`` and initial level ``l_0`` that
collects ``U`` units is sent at least ``r = ceil((l_0 + U - C) / C)^+``
times, and at most one of its sends has no later visit collecting that kind
(after such a send the store stays empty).  Within a run each store is sent
at most once, so at least ``N = max(r_image, r_sample)`` runs are followed by
a goal visit; at most ``N`` runs are kept (removing a run never lengthens the
walk) and a run cannot come first unless a store starts full.

What is left is a walk from the start through every visit group once (groups
at one waypoint are ``d* = 0`` apart) and through ``N`` TC nodes, no two
adjacent and none last: a travelling-salesman path with copies, solved (or
bounded) by CP-SAT with a circuit constraint, whose proven bound ``L_0``
gives

.. math:: L \\ge L_0 + R\\,\\delta

**Refuels.**  A refuel from ``p`` needs ``e >= d(p, dock) rate`` and leaves
``after = capacity - undock``, so it returns at most ``after - rate
d(p, dock)``; navigations drain ``rate`` per metre, visits and sends their
actions' drain ``W``, and the battery ends at ``E_f >= 0`` (at least
``min(reserve, after)`` less the drain of the steps at one waypoint, when the
route navigates: the last navigation leaves ``reserve``).  Summing,

.. math:: e_0 + R\\,\\mathit{after} \\ge \\mathit{rate}\\,L + W + E_f, \\qquad
          R \\ge \\left\\lceil \\frac{\\mathit{rate}\\,(L_0 + R\\,\\delta) + W
          + E_f - e_0}{\\mathit{after}} \\right\\rceil^+

whose least solution is found by iterating from ``R = 0``.  ``T`` grows with
``L`` and ``R``, so these lower values give a lower bound on ``T``.

**The battery at a refuel.**  ``rexrov_refuelling`` sets the battery to its
capacity whatever it held, so the energy ``e_r`` it starts with is lost.
Navigations and circles (``rexrov_explore_ob``) keep the navigation reserve
``rho``; since the last of them (or the start, or the previous refuel, which
leaves ``after >= rho``) only actions that do not keep it drained the
battery, at one waypoint: at most ``m``, the most the pool's visits at one
waypoint drain with such actions (largest options; two sends at the TC).
Actions repeated only to drain the battery drain as much as they lower
``e_r``, so they cancel in the balance.  Hence

.. math:: e_r \\ge \\max(\\mathit{rate}\\, d^*(w, k(w)),\\ F), \\qquad
          F = \\max(0, \\min(\\rho, e_0, \\mathit{after}) - m)

and a refuel costs the battery its detour with the dock leg counted at least
``F / rate`` metres (:func:`refuel_detours`' ``dock_leg_floor``): ``rate
(d*(p, w) + max(d*(w, k), F / rate) + d*(k, q) - d*(p, q)) >= 0``.  The
least such battery detour replaces ``rate delta`` in the balance above (its
time stays ``delta``'s), and each leg's in the walks with refuels on the legs.

Fleet
-----
For the whole fleet (``K`` AUVs with work, each route a walk from its own
start) the same argument applies to the union of the walks: one circuit
through every start, every group and ``N`` TC nodes, where the arcs back to
a start cost nothing (each start begins one AUV's walk).  With stores of
capacity at most ``C``, ``sum_a r_a >= ceil((sum_a l_0 + U) / C) - K``.
The AUVs' times add up, the smallest speed, drain and recharge factors are
taken, and

.. math:: \\mathit{makespan} \\ge \\frac{1}{K} \\sum_a T_a

when every AUV works (the *busy* pool: every walk visits a group); when at
most ``K - 1`` do (the *free* pool: walks may be empty) the sum is divided by
``K - 1`` instead, and the fleet's bound is the smaller of the two.  Where
the free pool's plain walk already puts its bound well above the busy
pool's, the busy pool has the free pool's budget too.

Per AUV, the groups only that AUV may perform (in ``ga`` mode: its whole
allocation) give ``makespan >= T_a``.

**The data goal.**  A ``data`` goal asks some AUV to transmit once, and an
AUV's own ``T_a`` counts a send only where its stores force one.  Where
every AUV that may transmit has forced groups, let ``S_a`` be ``T_a`` of a
walk through its forced groups and the TC once more, maybe last (the send;
first only where the AUV may do other groups before, or a store starts
full), with the send's time and energy; ``S_a = T_a`` where a send is
forced already.  Whichever AUV ``a`` sends, the others still do their
forced groups, so

.. math:: \\mathit{makespan} \\ge \\min_a \\max\\big(S_a,\\ \\max_{b \\ne a} T_b\\big)

On the bundled ``demo`` mission in ``ga`` mode (where neither AUV's stores
force a send) this raises the bound from 5 595 s to 6 203 s.

Stores on the walk
------------------
The ``N`` runs above may sit anywhere on the walk; in a route they come where
the stores fill.  Cut a walk at its runs: every *segment* but the first
starts at the TC, every one but the last ends there, and since a store only
rises at visits, falls only at sends and never exceeds its capacity, a
segment collects at most ``C - l_0`` units of a kind (the first) or ``C``
(the others).  A domain plan may take a visit's units at several visits of
its waypoint with sends between them, so each group's node counts one unit
of one kind (of the store that fills the more often, where the group
collects it), placed where that unit is taken; the other occurrences are
removed as above.  The shortest walks whose segments keep both stores so
counted (:func:`store_walk_bound`, a capacitated vehicle routing problem
with the depot at the TC, which CP-SAT's routes constraint bounds with
capacity cuts) replace ``L_0`` where some store must be sent, in what the
plain walk left of the budget.  On the paper's problems with one AUV this
adds 110 to 300 m in 1.5 deterministic seconds (a run placed where the count
allows, not where the TC is nearest).

Refuels on the legs
-------------------
``R delta`` charges every refuel the least detour anywhere.  A second walk
relaxation puts the refuels on the legs instead: a refuel from ``p`` sails to
its dock ``k(p)``, so on a leg ``p -> q`` it costs
``d*(p, k) + d*(k, q) - d*(p, q)``, and one between two sends of a run at the
TC costs ``2 d*(tc, k(tc))``.  Nothing is removed from the walk but the docks
(runs are kept whole, up to the most sends the stores allow, the surplus
ones optional and allowed last), so every route of the mission maps to one of
these walks with its refuels on their legs.  The walks minimise
``L + R (t_recharge + t_undock) / sigma`` subject to the battery balance
``after R >= rate L + W + E_f - e_0`` with ``L`` the detours included (in
the balance, the battery's detours above); CP-SAT proves it, in what the
plain walk left of its budget and with the plain walk's proven length as a
floor, and the larger of the two totals is the pool's bound.

The ASV
-------
The one ASV serves every refuel of the fleet one after another: it is
deployed at the dock before a refuel starts and sails on once it has ended,
and the AUV undocks after.  With ``R`` the least refuels of the fleet (the
AUVs' own least counts added up, or the fleet's), ``t_0`` the least sailing
from the ASV's start to a dock, ``t_1`` the least between two refuels (the
redeploy round trip when both are at one dock) and ``r`` the least refuel,

.. math:: \\mathit{makespan} \\ge t_0 + R\\,r + (R - 1)\\,t_1 + t_{undock}

Exported plans round each duration to the nearest millisecond, so the bound
is lowered by one millisecond per action the route may hold.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Collection, Mapping, Sequence
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field, replace
from fractions import Fraction
from functools import partial

import numpy as np
from ortools.sat.python import cp_model

from cpfleet.planning.instance import (
    ENERGY_MARGIN,
    PlanningInstance,
    VisitOption,
    least_sends,
)
from cpfleet.solvers.ortools.cpsat import new_solver, run_solver
from cpfleet.vocabulary import to_fraction

__all__ = [
    "RefuelTerms",
    "RelaxationBound",
    "StoreTerms",
    "WalkBound",
    "asv_bound",
    "least_sends",
    "metric_closure",
    "refuel_floor",
    "relaxation_bound",
    "store_walk_bound",
    "walk_bound",
]

#: Walk lengths are bounded in integer centimetres (each leg rounded down).
_CM = 100


def metric_closure(instance: PlanningInstance) -> tuple[dict[str, int], np.ndarray]:
    """Shortest-path distances between every pair of waypoints (index, read-only matrix)."""
    index = {w: i for i, w in enumerate(instance.mission.waypoint_names)}
    return index, instance.distance_closure


@dataclass(frozen=True)
class WalkBound:
    """A lower bound on the length of the relaxed walks.

    Attributes
    ----------
    length
        Metres: no walk of the relaxation is shorter.  With refuel terms, the
        walk's metres plus ``refuel_metres`` per refuel (the refuels' own time
        in metres of travel), refuel detours included.
    optimal
        Whether CP-SAT proved it is the shortest such walk.
    deterministic_time
        CP-SAT's deterministic time spent.
    refuels
        With refuel terms: the least refuels of the relaxation (the optimum's
        when ``optimal``, else the energy balance's least count).
    """

    length: Fraction
    optimal: bool
    deterministic_time: float = 0.0
    refuels: int | None = None


@dataclass(frozen=True)
class RefuelTerms:
    """Refuels placed on the relaxed walk's legs, tied to the battery.

    A refuel from waypoint ``w`` sails to its dock ``k(w)`` (``close_to``), and
    the AUV may first navigate from the walk's node ``p`` to any ``w`` (a pure
    navigation), so on a leg ``p -> q`` of the walk it costs at least the detour
    ``min_w d*(p, w) + d*(w, k(w)) + d*(k(w), q) - d*(p, q)`` (``w = p``: the
    refuel from ``p`` itself); between two sends of one run at the TC the same
    with ``p = q = tc``.  With ``R`` refuels and ``L`` metres in all
    (detours included) the battery balance of the module docstring reads
    ``after * R >= rate * L + rest``, where with a ``floor`` each refuel's
    detour in ``L`` counts its dock leg at least ``floor / rate`` metres.

    Attributes
    ----------
    stops
        ``(w, k(w))`` waypoint indices: every waypoint a refuel may start from
        and its dock.
    after
        Most energy a refuel leaves (``capacity - undock``).
    rate
        Least energy per metre.
    rest
        Energy the visits and sends drain and the battery keeps at the end,
        less the initial energy.
    refuel_metres
        A refuel's own time (recharge and undock) in metres of travel:
        ``(t_recharge + t_undock) / sigma``.
    floor
        Energy every refuel starts with at least (see "The battery at a
        refuel" in the module docstring): the refuel returns at most
        ``after - max(rate d*(w, k(w)), floor)``, so the battery's detour of a
        refuel counts its dock leg at least ``floor / rate`` metres (its
        length in the walk stays the detour's).
    """

    stops: tuple[tuple[int, int], ...]
    after: Fraction
    rate: Fraction
    rest: Fraction
    refuel_metres: Fraction
    floor: Fraction = Fraction(0)

    @property
    def dock_leg_floor(self) -> float:
        """``floor / rate``: metres of the dock leg the battery counts at least."""
        return float(self.floor / self.rate) if self.rate > 0 else 0.0


#: From this many nodes on, :func:`store_walk_bound` bounds one AUV's walk
#: without CP-SAT's generic cut families (:data:`_GENERIC_CUTS`; its routing
#: cuts stay).  Measured on the paper's problems (deterministic seconds):
#: without them problem_6 with one AUV (62 nodes) is proven in 1.4, not
#: within 3, and problem_4 and problem_5 gain 530 and 1 020 s of bound in a
#: 30 s solve; but with them the root bound is stronger sooner, and the walks
#: of 2 or 3 AUVs and the 30-odd nodes of one of 2 AUVs (problem_6 in ga
#: mode: proven in 0.6, not 1.0) come out higher.
_LEAN_LP_NODES = 40

#: CP-SAT's generic cut families (see :data:`_LEAN_LP_NODES`).
_GENERIC_CUTS = (
    "add_mir_cuts",
    "add_zero_half_cuts",
    "add_cg_cuts",
    "add_clique_cuts",
    "add_rlt_cuts",
)

#: The largest subset CP-SAT's routing cuts bound exactly by binary relations
#: (its ``routing_cut_subset_size_for_exact_binary_relation_bound``, 8 by
#: default).  Those cuts take wall time that CP-SAT's deterministic clock does
#: not count, so a walk with many starts outlasted its backstop (``10 *
#: budget + 1`` s) before its deterministic budget: the fleet of 8 AUVs in 10
#: regions' store walk ran 6.5 s for 0.52 deterministic s, and the default
#: solve in ``joint`` mode was cut in ``bound``.  Measured on 336 walk models
#: of the paper cells and 8 generated missions (``ga`` and ``joint``): the same
#: deterministic time in every one and the same bound in 328 (the other 8,
#: unproven store walks of 3 to 6 AUVs in ``joint`` mode, within 32 m either
#: way), in 83 s of wall time against 123.
_EXACT_SUBSET_CUTS = 0

#: How far above the busy pool's plain bound (every AUV works, ``sum / K``)
#: the free pool's (``sum / (K - 1)``) must lie for the busy pool to have the
#: free pool's budget too (see :func:`relaxation_bound`).  Measured with the
#: budget of a 30 s solve on the 12 paper cells with 2 and 3 AUVs and 8
#: generated missions: the busy pool's store and leg walks raised its plain
#: bound by 0 to 10.5 %, so it stays below the free pool's plain bound; that
#: lay 1.23 to 1.89 times above on the paper cells (0.89 to 1.92 on the
#: generated missions).
_FREE_POOL_MARGIN = Fraction(6, 5)

#: Energy balance coefficients are scaled to integers by this factor.
_ENERGY_SCALE = 10_000


class _WalkModel:
    """A walk relaxation's CP-SAT model: arc lengths, refuels on the legs, the solve.

    :func:`walk_bound` and :func:`store_walk_bound` build their arcs through
    it and differ only in their graphs.  The objective is the walks' metres
    ``L`` (the arcs' lengths, with ``refuel`` the refuels' detours too), or
    with ``refuel`` ``L + refuel_metres * R`` subject to the battery balance
    ``after * R >= rate * L' + rest``, ``L'`` with the battery's detours
    (:attr:`RefuelTerms.floor`; coefficients rounded so that every true walk
    stays feasible).
    """

    def __init__(
        self,
        refuel: RefuelTerms | None,
        detour_cm: Callable[[int, int], tuple[int, int] | None],
    ):
        self.model = cp_model.CpModel()
        self.refuel = refuel
        self.detour_cm = detour_cm
        self.length: list[tuple[int, cp_model.IntVar]] = []
        self.detours: list[tuple[int, cp_model.IntVar]] = []
        # the refuels' detours as the battery counts them (RefuelTerms.floor)
        self.battery: list[tuple[int, cp_model.IntVar]] = []
        self.stops: list[cp_model.IntVar] = []

    def leg(self, lit: cp_model.IntVar, i: int, j: int, a: int, b: int, metres: float) -> None:
        """Arc ``i -> j`` (literal ``lit``), waypoint ``a`` to ``b``: its metres, maybe a refuel."""
        if c := math.floor(metres * _CM):
            self.length.append((c, lit))
        if self.refuel is None:
            return
        detour = self.detour_cm(a, b)
        if detour is None:
            return
        y = self.model.new_bool_var(f"refuel_{i}_{j}")
        self.model.add_implication(y, lit)
        self.stops.append(y)
        if detour[0]:
            self.detours.append((detour[0], y))
        if detour[1]:
            self.battery.append((detour[1], y))

    def inside_runs(self, tc: int, runs: Sequence[cp_model.LinearExprT]) -> None:
        """At most one refuel between the sends of each run (``runs``: 1 where a run is)."""
        if self.refuel is None or not runs:
            return
        loop = self.detour_cm(tc, tc)
        if loop is None:
            return
        inside = self.model.new_int_var(0, len(runs), "refuels_inside_runs")
        self.model.add(inside <= cp_model.LinearExpr.sum(runs))
        self.stops.append(inside)
        if loop[0]:
            self.detours.append((loop[0], inside))
        if loop[1]:
            self.battery.append((loop[1], inside))

    def solve(
        self,
        time_limit: float,
        seed: int,
        at_least: Fraction,
        lean: bool = False,
        objective_at_least: Fraction = Fraction(0),
    ) -> WalkBound | None:
        """Minimise, and return CP-SAT's proven bound (``None``: no walk exists).

        ``at_least`` is a floor on ``L`` without refuels, ``objective_at_least``
        one on the objective (metres); ``lean`` turns CP-SAT's generic cuts off
        (:data:`_GENERIC_CUTS`).
        """
        model, refuel = self.model, self.refuel

        def total(terms: list[tuple[int, cp_model.IntVar]]) -> cp_model.LinearExpr:
            return cp_model.LinearExpr.weighted_sum([x for _, x in terms], [c for c, _ in terms])

        if at_least > 0:
            model.add(total(self.length) >= math.floor(at_least * _CM))
        total_length = total(self.length + self.detours)
        refuels = cp_model.LinearExpr.sum(self.stops)
        objective = total_length
        if refuel is not None:
            a = math.ceil(refuel.after * _ENERGY_SCALE)
            b = math.floor(refuel.rate * _ENERGY_SCALE / _CM)
            c0 = math.floor(refuel.rest * _ENERGY_SCALE)
            model.add(a * refuels >= b * total(self.length + self.battery) + c0)
            objective = total_length + math.floor(refuel.refuel_metres * _CM) * refuels
        if objective_at_least > 0:
            model.add(objective >= math.floor(objective_at_least * _CM))
        model.minimize(objective)
        solver = new_solver(time_limit, seed=seed, deterministic=True)
        solver.parameters.linearization_level = 2
        solver.parameters.routing_cut_subset_size_for_exact_binary_relation_bound = (
            _EXACT_SUBSET_CUTS
        )
        if lean:
            for cuts in _GENERIC_CUTS:
                setattr(solver.parameters, cuts, False)
        if refuel is not None:
            # measured: presolve spends the whole budget on the refuel terms before
            # the first bound, while the search alone proves them in a fraction of it
            solver.parameters.cp_model_presolve = False
        status = run_solver(solver, model)
        dtime = float(solver.deterministic_time)
        if status == cp_model.INFEASIBLE:
            return None
        if status == cp_model.OPTIMAL:
            found = round(solver.objective_value)
            r = int(solver.value(refuels)) if refuel is not None else None
            return WalkBound(Fraction(found, _CM), True, dtime, r)
        bound = max(0, math.ceil(solver.best_objective_bound - 1e-6))
        return WalkBound(Fraction(bound, _CM), False, dtime)


def walk_bound(
    starts: Sequence[int],
    nodes: Sequence[int],
    tc: int | None,
    runs: int,
    first_run: Sequence[bool],
    closure: np.ndarray,
    *,
    time_limit: float,
    seed: int = 0,
    nonempty: bool = False,
    extra_runs: int = 0,
    send: bool = False,
    send_first: bool = False,
    refuel: RefuelTerms | None = None,
    at_least: Fraction = Fraction(0),
    objective_at_least: Fraction = Fraction(0),
) -> WalkBound | None:
    """Shortest set of walks, one from each start, through ``nodes`` and ``runs`` TC nodes.

    ``starts`` and ``nodes`` are waypoint indices into ``closure`` (a node per
    visit group); the TC nodes (waypoint ``tc``) are never adjacent, never
    last, and never first unless ``first_run`` holds for that start.  With
    ``nonempty`` every walk visits a node.  ``extra_runs`` more TC nodes are
    optional and may come last.  With ``send`` one more TC node is
    mandatory and may come last (a transmission the data goal asks for), but
    never first unless ``send_first`` or ``first_run`` holds for that start.
    Returns ``None`` when no such walks exist (TC nodes needed without a TC).

    With ``refuel`` every leg into a node may carry a refuel at its detour,
    every TC node one refuel at ``2 d*(tc, k(tc))`` (between its sends), and
    the walks minimise ``L + refuel_metres * R`` subject to the battery
    balance ``after * R >= rate * L + rest`` (see :class:`RefuelTerms`;
    coefficients rounded so that every true walk stays feasible).
    ``at_least`` is a proven bound on the walks' metres without the refuels,
    which gives the relaxation a floor to start from; ``objective_at_least``
    one on the objective (a relaxation of this model's proven optimum).

    CP-SAT solves the circuit through every start, node and TC node in
    which an arc into a start ends the previous walk at no cost; it runs one
    worker for at most ``time_limit`` deterministic seconds, so the bound is
    reproducible, and its proven objective bound is returned.
    """
    if (runs > 0 and (tc is None or not nodes)) or (send and tc is None):
        return None
    if tc is None or not nodes:
        extra_runs = 0
    k = len(starts)
    if k == 0:
        return WalkBound(Fraction(0), True) if not nodes and runs == 0 and not send else None
    if not nodes and runs == 0 and not send:
        return WalkBound(Fraction(0), True, refuels=0 if refuel is not None else None)
    if nonempty and len(nodes) < k:
        return None
    sends = 1 if send else 0
    labels = [*starts, *nodes, *([tc] * (runs + extra_runs + sends) if tc is not None else [])]
    walks = _WalkModel(refuel, _detour_table(refuel, closure, labels))
    model = walks.model
    kinds = ["s"] * k + ["g"] * len(nodes) + ["t"] * runs + ["o"] * extra_runs + ["m"] * sends
    arcs: list[tuple[int, int, cp_model.LiteralT]] = []
    tc_present: list[cp_model.LinearExprT] = []
    for i, ki in enumerate(kinds):
        if ki == "o":
            skip = model.new_bool_var(f"skip_tc_{i}")
            arcs.append((i, i, skip))
            tc_present.append(1 - skip)
        elif ki == "t":
            tc_present.append(1)
        for j, kj in enumerate(kinds):
            if i == j:
                continue
            d = 0.0
            if kj == "s":
                if ki == "t":
                    continue  # a kept run is followed by a goal visit
                if ki == "s" and nonempty:
                    continue
            elif ki in "tom" and kj in "tom":
                continue  # adjacent TC nodes are one run
            elif ki == "s" and kj in "to" and not first_run[i]:
                continue  # nothing to send before the first visit
            elif ki == "s" and kj == "m" and not (first_run[i] or send_first):
                continue
            else:
                d = float(closure[labels[i], labels[j]])
                if not math.isfinite(d):
                    continue
            lit = model.new_bool_var(f"x_{i}_{j}")
            arcs.append((i, j, lit))
            if kj == "s":
                continue  # no refuel ends a walk (dropping it keeps the route valid)
            walks.leg(lit, i, j, labels[i], labels[j], d)
    model.add_circuit(arcs)
    if tc is not None:
        walks.inside_runs(tc, tc_present)
    return walks.solve(time_limit, seed, at_least, objective_at_least=objective_at_least)


@dataclass(frozen=True)
class StoreTerms:
    """The stores of the AUVs whose walks :func:`store_walk_bound` bounds.

    Attributes
    ----------
    image, sample
        Units each node (visit group) collects at least.
    image_capacity, sample_capacity
        The largest capacity ``C`` of either store among the AUVs.
    initial_image, initial_sample
        Each walk's store levels ``l_0`` at its start (one per start).
    """

    image: Sequence[int]
    sample: Sequence[int]
    image_capacity: int
    sample_capacity: int
    initial_image: Sequence[int]
    initial_sample: Sequence[int]


def store_walk_bound(
    starts: Sequence[int],
    nodes: Sequence[int],
    tc: int,
    stores: StoreTerms,
    closure: np.ndarray,
    *,
    time_limit: float,
    seed: int = 0,
    nonempty: bool = False,
    refuel: RefuelTerms | None = None,
    at_least: Fraction = Fraction(0),
) -> WalkBound | None:
    """Shortest walks, one from each start, through ``nodes`` whose runs at the TC keep the stores.

    Cut an AUV's walk (docks removed, each run at the TC merged into one TC
    node, as in the module docstring) at its runs: a *segment* before the
    first run starts at the AUV's start, every other one at the TC, and every
    one but the last ends at the TC.  A store only rises at a visit and only
    falls at a send, and never exceeds its capacity, so a segment collects at
    most ``C - l_0`` units of a kind (the first) or ``C`` (the others):

    .. math:: \\sum_{j \\in \\mathrm{segment}} u_j \\le C \\quad
              \\text{for the images and for the samples.}

    (Runs after an AUV's last visit are dropped: that never lengthens the
    walk and keeps the last segment within the store.)  The walks of the
    module docstring are such sets of segments, one first and one last per
    start, so the shortest set is a lower bound on their total length.  It is
    a capacitated vehicle routing problem with the depot at the TC: CP-SAT's
    routes constraint, with arcs ``TC -> start`` and ``end -> TC`` at no cost
    for the first and the last segments, and loads ``l_j >= l_i + u_j`` on the
    arcs taken, from whose bounds CP-SAT derives capacity cuts.  ``starts``
    and ``nodes`` are waypoint indices into ``closure``; a run comes first
    only when a store starts full, and with ``nonempty`` no walk is empty.

    With ``refuel`` every leg (from a start, a node or the TC, into a node or
    the TC) may carry a refuel at its detour and every run one at ``2 d*(tc,
    k(tc))``, tied to the battery as in :func:`walk_bound`; ``at_least`` is a
    proven bound on the walks' metres without refuels, a floor.  CP-SAT runs
    one worker for at most ``time_limit`` deterministic seconds; its proven
    objective bound is returned (``None``: no walks keep the stores).
    """
    k = len(starts)
    if len(stores.image) != len(nodes) or len(stores.sample) != len(nodes):
        raise ValueError("store_walk_bound: one image and one sample count per node")
    if len(stores.initial_image) != k or len(stores.initial_sample) != k:
        raise ValueError("store_walk_bound: one initial image and sample level per start")
    caps = (stores.image_capacity, stores.sample_capacity)
    firsts = (list(stores.initial_image), list(stores.initial_sample))
    units = (list(stores.image), list(stores.sample))
    for cap, levels in zip(caps, firsts, strict=True):
        if cap < 0 or any(f < 0 or f > cap for f in levels):
            raise ValueError("store_walk_bound: store levels must lie within 0 and the capacity")
    if any(u < 0 for kind in units for u in kind):
        raise ValueError("store_walk_bound: units must not be negative")
    if any(u > cap for cap, kind in zip(caps, units, strict=True) for u in kind):
        return None  # a visit that no store holds
    if k == 0:
        return None if nodes else WalkBound(Fraction(0), True)
    if nonempty and len(nodes) < k:
        return None
    if not nodes:
        return WalkBound(Fraction(0), True, refuels=0 if refuel is not None else None)
    # nodes: 0 the TC (the depot), then the starts, the walks' ends, the visits
    depot = 0
    first = range(1, k + 1)
    end = range(k + 1, 2 * k + 1)
    visits = range(2 * k + 1, 2 * k + 1 + len(nodes))
    labels: list[int | None] = [tc, *starts, *([None] * k), *nodes]
    walks = _WalkModel(refuel, _detour_table(refuel, closure, [w for w in labels if w is not None]))
    model = walks.model
    arcs: list[tuple[int, int, cp_model.LiteralT]] = []
    into: dict[int, list[tuple[int, cp_model.LiteralT]]] = {j: [] for j in range(len(labels))}
    runs: list[cp_model.LinearExprT] = []

    def arc(i: int, j: int) -> None:
        lit = model.new_bool_var(f"x_{i}_{j}")
        arcs.append((i, j, lit))
        into[j].append((i, lit))
        if j == depot and i not in end:
            runs.append(lit)
        if i in end or j in end or (i == depot and j in first):
            return  # the first and the last segments' ends cost nothing
        a, b = labels[i], labels[j]
        assert a is not None and b is not None
        d = float(closure[a, b])
        if not math.isfinite(d):
            model.add(lit == 0)
            return
        walks.leg(lit, i, j, a, b, d)

    for s, e in zip(first, end, strict=True):
        arc(depot, s)  # a first segment starts at its start
        arc(e, depot)  # and a last one ends anywhere
        if not nonempty:
            for f in end:
                arc(s, f)  # no visit at all
        if any(levels[s - 1] >= cap for cap, levels in zip(caps, firsts, strict=True)):
            arc(s, depot)  # a full store may be sent first
    for j in visits:
        arc(depot, j)
        arc(j, depot)
        for s in first:
            arc(s, j)
        for e in end:
            arc(j, e)
        for i in visits:
            if i != j:
                arc(i, j)
    model.add_multiple_circuit(arcs)
    # the loads after each node, one per kind (measured: CP-SAT proves the
    # walks several times faster with the loads carried into the ends too)
    for kind in (0, 1):
        load = [model.new_int_var(0, caps[kind], f"load{kind}_{j}") for j in range(len(labels))]
        model.add(load[depot] == 0)
        for s in first:
            model.add(load[s] == firsts[kind][s - 1])
        for j in (*end, *visits):
            u = units[kind][j - visits.start] if j in visits else 0
            for i, lit in into[j]:
                model.add(load[j] >= load[i] + u).only_enforce_if(lit)
    walks.inside_runs(tc, runs)
    return walks.solve(time_limit, seed, at_least, lean=k == 1 and len(nodes) >= _LEAN_LP_NODES)


def refuel_detours(
    stops: Sequence[tuple[int, int]],
    closure: np.ndarray,
    froms: Sequence[int],
    tos: Sequence[int],
    dock_leg_floor: float = 0.0,
) -> np.ndarray:
    """Least refuel detours (metres) on the legs ``froms[i] -> tos[j]``.

    ``D[i, j] = min_w d*(p, w) + max(d*(w, k(w)), f) + d*(k(w), q) - d*(p, q)``
    over the ``stops`` ``(w, k(w))``: sail to ``w`` (or stay, ``w = p``),
    refuel there, go on from the dock; ``f`` is ``dock_leg_floor`` (0: the
    detour's length; the battery's detour of :class:`RefuelTerms` counts the
    dock leg at least ``floor / rate``).  ``inf`` where no stop is reachable.
    """
    out = np.full((len(froms), len(tos)), np.inf)
    if not stops or not froms or not tos:
        return out
    ws = np.array([w for w, _ in stops], dtype=np.intp)
    ks = np.array([k for _, k in stops], dtype=np.intp)
    p = np.asarray(froms, dtype=np.intp)
    q = np.asarray(tos, dtype=np.intp)
    dock_legs = np.maximum(closure[ws, ks], dock_leg_floor)
    into = closure[np.ix_(p, ws)] + dock_legs[None, :]  # p -> w -> k(w)
    onward = closure[np.ix_(ks, q)]  # k(w) -> q
    for i in range(len(p)):
        out[i] = np.min(into[i][:, None] + onward, axis=0)
    with np.errstate(invalid="ignore"):
        out = out - closure[np.ix_(p, q)]
    out[np.isnan(out)] = np.inf
    clipped: np.ndarray = np.maximum(out, 0.0)
    return clipped


def _detour_table(
    refuel: RefuelTerms | None, closure: np.ndarray, labels: Sequence[int]
) -> Callable[[int, int], tuple[int, int] | None]:
    """``(p, q) -> `` least refuel detour and battery detour (:class:`RefuelTerms`)
    in centimetres rounded down (``None``: no refuel on that leg)."""
    points = sorted(set(labels))
    where = {w: i for i, w in enumerate(points)}
    none = np.full((len(points), len(points)), np.inf)
    table = refuel_detours(refuel.stops, closure, points, points) if refuel is not None else none
    battery = (
        refuel_detours(refuel.stops, closure, points, points, refuel.dock_leg_floor)
        if refuel is not None and refuel.floor > 0
        else table
    )

    def centimetres(metres: float) -> int:
        # less one centimetre for the floating-point sums
        return max(0, math.floor(metres * _CM) - 1)

    def detour(p: int, q: int) -> tuple[int, int] | None:
        best = float(table[where[p], where[q]])
        if not math.isfinite(best):
            return None
        return centimetres(best), centimetres(float(battery[where[p], where[q]]))

    return detour


@dataclass(frozen=True)
class RelaxationBound:
    """Lower bounds (seconds) from the routing relaxation (see the module docstring).

    Attributes
    ----------
    makespan
        The bound on the makespan: the largest of the others.
    fleet
        The fleet bound ``sum_a T_a / K``.
    per_auv
        ``T_a`` over the groups only AUV ``a`` may perform.
    walks
        The walk length bounds used, by AUV name and ``"fleet"``.
    refuels, runs
        Least refuels and TC runs used, by the same keys.
    deterministic_time
        CP-SAT's deterministic time spent on the walks.
    asv
        The ASV's bound (:func:`asv_bound`) for ``fleet_refuels``.
    fleet_refuels
        Least refuels of the whole fleet.
    sender
        The data goal's bound (see "The data goal" in the module
        docstring); 0 without a data goal or where an AUV that may send has
        no forced groups.
    """

    makespan: Fraction
    fleet: Fraction
    per_auv: Mapping[str, Fraction] = field(default_factory=dict)
    walks: Mapping[str, WalkBound] = field(default_factory=dict)
    refuels: Mapping[str, int] = field(default_factory=dict)
    runs: Mapping[str, int] = field(default_factory=dict)
    deterministic_time: float = 0.0
    asv: Fraction = Fraction(0)
    fleet_refuels: int = 0
    sender: Fraction = Fraction(0)


@dataclass(frozen=True)
class _Pool:
    """One or more AUVs treated together, with their groups."""

    auvs: tuple[str, ...]
    groups: tuple[int, ...]


#: A pool's search in :func:`relaxation_bound`: the pool, every AUV busy, the
#: deterministic seconds, the plain walk alone, and its plain walk if searched.
_Job = tuple[_Pool, bool, float, bool, WalkBound | None]


def refuel_stops(
    instance: PlanningInstance, auvs: Collection[str], index: Mapping[str, int]
) -> tuple[tuple[int, int], ...]:
    """``(w, k(w))`` waypoint indices: every waypoint any of ``auvs`` may refuel from."""
    found: set[tuple[int, int]] = set()
    for a in auvs:
        for w in instance.mission.waypoint_names:
            dock = instance.refuel_dock(a, w)
            if dock is not None:
                found.add((index[w], index[dock]))
    return tuple(sorted(found))


def hops_possible(
    instance: PlanningInstance, auvs: Collection[str], needs: Mapping[str, Fraction]
) -> bool:
    """Whether a route of ``auvs`` may refuel twice in a row (a hop from dock to dock).

    cpfleet's routes refuel again right after a refuel (a pure navigation
    from the dock, then a refuel at another dock's window) only where even the
    energy a refuel leaves cannot reach the next step from the dock: a target
    waypoint (a visit's, or the TC) without a leg from it, or with
    ``after < d * rate + max(reserve, need)``, ``need`` the most energy a
    step there requires (``needs``), less a few of the planners' energy
    margins (theirs, on the other side).  Otherwise no route holds a hop.
    """
    slack = 8 * ENERGY_MARGIN
    for a in auvs:
        after = instance.energy_after_refuel(a)
        reserve = instance.nav_reserve(a)
        docks = {d for w in instance.mission.waypoint_names
                 if (d := instance.refuel_dock(a, w)) is not None}  # fmt: skip
        for dock in docks:
            for q, need in needs.items():
                if q == dock:
                    continue
                if not instance.mission.has_distance(dock, q):
                    return True
                if after < instance.nav_energy(a, dock, q) + max(reserve, need) + slack:
                    return True
    return False


def _pool_hops(instance: PlanningInstance, auvs: tuple[str, ...]) -> bool:
    """:func:`hops_possible` for a pool's AUVs, once per mission and pool.

    Every visit the AUVs may make counts, not only the pool's groups (a hop
    towards a visit outside the pool leaves two docks side by side once that
    visit is removed from the walk), with the most energy any of their options
    there requires; the TC with the most a send requires.
    """
    key = ("pool_hops", auvs)
    cached = instance._memo.get(key)
    if isinstance(cached, bool):
        return cached
    needs: dict[str, Fraction] = {}
    for group in instance.groups:
        for a in auvs:
            if (o := instance.option(a, group.index)) is not None:
                needs[group.waypoint] = max(
                    needs.get(group.waypoint, Fraction(0)), o.energy_required
                )
    tc = instance.transmission_centre
    if tc is not None:
        needs[tc] = max(
            (
                instance.transmit_energy(a, image, sample)[0]
                for a in auvs
                for image, sample in ((True, False), (False, True), (True, True))
            ),
            default=Fraction(0),
        )
    found = instance._memo[key] = hops_possible(instance, auvs, needs)
    return found


def _refuel_detour(
    stops: Sequence[tuple[int, int]],
    froms: Collection[str],
    tos: Collection[str],
    index: Mapping[str, int],
    closure: np.ndarray,
    dock_leg_floor: float = 0.0,
) -> tuple[bool, Fraction]:
    """Whether any refuel is possible, and the least detour (metres) on a leg
    ``froms -> tos`` (a pure navigation to the refuel's start included; the
    dock leg at least ``dock_leg_floor``, see :func:`refuel_detours`)."""
    if not stops:
        return False, Fraction(0)
    table = refuel_detours(
        stops, closure, [index[p] for p in froms], [index[q] for q in tos], dock_leg_floor
    )
    best = float(table.min()) if table.size else math.inf
    if not math.isfinite(best):
        return False, Fraction(0)
    # rounded down to the centimetre, less one for the floating-point sums
    return True, Fraction(max(0, math.floor(best * _CM) - 1), _CM)


def _most_at_one_waypoint(
    instance: PlanningInstance,
    auvs: Collection[str],
    groups: Collection[int],
    drain: Callable[[VisitOption], Fraction],
) -> Fraction:
    """The most the steps at one waypoint drain: the groups there (each with its
    largest ``drain`` over the AUVs' options), and two sends at the TC."""
    at: dict[str, Fraction] = {}
    for g in groups:
        w = instance.groups[g].waypoint
        most = max(
            (drain(o) for a in auvs if (o := instance.option(a, g)) is not None),
            default=Fraction(0),
        )
        at[w] = at.get(w, Fraction(0)) + most
    tc = instance.transmission_centre
    if tc is not None:
        at[tc] = at.get(tc, Fraction(0)) + 2 * to_fraction(instance.mission.constants.send_energy)
    return max(at.values(), default=Fraction(0))


def refuel_floor(
    instance: PlanningInstance, auvs: Collection[str], groups: Collection[int]
) -> Fraction:
    """Energy every refuel of ``auvs`` doing ``groups`` starts with at least.

    ``max(0, min(reserve, e_0, after) - m)`` (see "The battery at a refuel"
    in the module docstring): ``m`` the most the steps at one waypoint drain
    with actions that do not keep the navigation reserve (the visits of the
    groups there with their largest options, two sends at the TC), ``e_0``
    and ``after`` the least initial energy and energy after a refuel of the
    AUVs.
    """
    mission = instance.mission
    reserve = to_fraction(mission.constants.navigation_reserve)
    if reserve <= 0 or not auvs:
        return Fraction(0)

    def loose(option: VisitOption) -> Fraction:
        return sum(
            (x.energy for x in option.actions if x.min_energy < x.energy + reserve), Fraction(0)
        )

    most = _most_at_one_waypoint(instance, auvs, groups, loose)
    # the start, or a refuel (which leaves ``after``), may be the last check
    start = min(
        min(to_fraction(mission.auv(a).energy), instance.energy_after_refuel(a)) for a in auvs
    )
    return max(Fraction(0), min(reserve, start) - most)


def _floor_binds(terms: RefuelTerms, closure: np.ndarray) -> bool:
    """Whether the battery's floor lengthens some refuel's dock leg (see :class:`RefuelTerms`)."""
    least = terms.dock_leg_floor
    return terms.floor > 0 and any(float(closure[w, k]) < least for w, k in terms.stops)


def _pool_bound(
    instance: PlanningInstance,
    pool: _Pool,
    index: Mapping[str, int],
    closure: np.ndarray,
    time_limit: float,
    seed: int,
    nonempty: bool = False,
    refuel_legs: bool = True,
    plain_only: bool = False,
    plain: WalkBound | None = None,
    sender: bool = False,
    send_first: bool = False,
) -> tuple[Fraction, WalkBound, int, int] | None:
    """``(sum_a T_a, walk bound, least refuels, runs)`` of a pool, ``None`` without walks.

    The walk bound is the plain walk's, or the store walk's
    (:func:`store_walk_bound`) when that is longer.

    With ``nonempty`` every AUV of the pool has a goal visit.  With
    ``refuel_legs`` the refuels sit on the walk's legs (:class:`RefuelTerms`);
    otherwise each costs the least detour ``delta`` of the module docstring.
    With ``plain_only`` only the plain walk is searched (no store walk, no
    refuels on the legs); ``plain`` is the plain walk's result of an earlier
    search of this pool, taken instead of searching it again (its time
    counts in ``time_limit``).  With ``sender`` (one AUV whose stores force
    no send) the AUV transmits once, as the data goal asks of some AUV: its
    walk passes the TC once more, maybe last (first only with
    ``send_first``), and no store walk is searched.
    """
    mission = instance.mission
    c = mission.constants
    vehicles = [mission.auv(a) for a in pool.auvs]
    k = len(vehicles)
    tc = instance.transmission_centre
    # stores and sends
    cap_img = max(v.image_capacity for v in vehicles)
    cap_smp = max(v.sample_capacity for v in vehicles)
    floor_img = min(v.image_capacity for v in vehicles)
    floor_smp = min(v.sample_capacity for v in vehicles)
    units_img = units_smp = most_img = most_smp = 0
    actions = Fraction(0)
    drain = Fraction(0)
    for g in pool.groups:
        options = [o for a in pool.auvs if (o := instance.option(a, g)) is not None]
        if not options:
            return None
        units_img += min(o.image_units for o in options)
        units_smp += min(o.sample_units for o in options)
        most_img += max(o.image_units for o in options)
        most_smp += max(o.sample_units for o in options)
        actions += min(o.duration for o in options)
        drain += min(o.energy_used for o in options)
    init_img = sum(v.initial_image_data for v in vehicles)
    init_smp = sum(v.initial_sample_data for v in vehicles)
    if k == 1:
        sends_img = least_sends(init_img, units_img, cap_img)
        sends_smp = least_sends(init_smp, units_smp, cap_smp)
    else:
        sends_img = max(0, -(-(init_img + units_img) // cap_img) - k) if cap_img else 0
        sends_smp = max(0, -(-(init_smp + units_smp) // cap_smp) - k) if cap_smp else 0
    runs = max(sends_img, sends_smp)
    sends = sends_img + sends_smp
    if k > 1 and sends == 0 and instance.needs_transmission:
        sends = 1  # someone sends once (possibly as the last step: no run needed)
    sender = sender and k == 1 and sends == 0 and tc is not None
    if sender:
        sends = 1  # this AUV sends once (the walk's TC node below)
    # every send empties a full store, so a pool sends at most this often
    most_sends = (init_img + most_img) // floor_img if floor_img > 0 else 0
    most_sends += (init_smp + most_smp) // floor_smp if floor_smp > 0 else 0
    # vehicle factors: the least of the pool
    taf = to_fraction(c.time_addition_factor)
    sigma = min(taf / to_fraction(v.speed) for v in vehicles)
    rate = min(to_fraction(v.consumption_rate) for v in vehicles)
    after = max(instance.energy_after_refuel(v.name) for v in vehicles)
    e0 = sum((to_fraction(v.energy) for v in vehicles), Fraction(0))
    send_drain = to_fraction(c.send_energy)
    work_energy = drain + send_drain * sends
    # a refuel's duration less its leg (a leg from a waypoint to itself takes no time)
    recharge = min(instance.refuel_duration(v.name, v.start, v.start) for v in vehicles)
    per_refuel = recharge + instance.undock_duration()
    # final energy (one AUV only: the last navigation leaves the reserve)
    final = Fraction(0)
    froms = {v.start for v in vehicles} | {instance.groups[g].waypoint for g in pool.groups}
    tos = {instance.groups[g].waypoint for g in pool.groups}
    if tc is not None:
        # a route may transmit more often than the stores force, and refuel from the TC
        froms.add(tc)
        tos.add(tc)
    if k == 1:
        v = vehicles[0]
        navigates = any(
            instance.groups[g].waypoint != v.start or (o is not None and o.must_navigate_in)
            for g in pool.groups
            for o in [instance.option(v.name, g)]
        ) or ((runs > 0 or sender) and tc != v.start)
        if navigates:
            most = _most_at_one_waypoint(instance, pool.auvs, pool.groups, lambda o: o.energy_used)
            final = max(
                Fraction(0),
                min(to_fraction(c.navigation_reserve), instance.energy_after_refuel(v.name)) - most,
            )
    stops = refuel_stops(instance, pool.auvs, index)
    # a refuel may follow a refuel (a hop) where a dock's full battery cannot
    # reach a step: such a refuel's detour starts at a dock, and two refuels
    # may share a leg, which the refuels on the legs do not price
    hop = _pool_hops(instance, pool.auvs)
    if hop:
        froms |= {instance.mission.waypoint_names[k] for _, k in stops}
    can_refuel, delta = _refuel_detour(stops, froms, tos, index, closure)
    # what every refuel leaves in the battery, and the least detour the
    # battery pays for a refuel (its dock leg at least floor / rate metres)
    floor = refuel_floor(instance, pool.auvs, pool.groups)
    battery_delta = delta
    if can_refuel and floor > 0 and rate > 0:
        _, battery_delta = _refuel_detour(stops, froms, tos, index, closure, float(floor / rate))
    terms: RefuelTerms | None = None
    if refuel_legs and can_refuel and after > 0 and not hop:
        terms = RefuelTerms(
            stops=stops,
            after=after,
            rate=rate,
            rest=work_energy + final - e0,
            refuel_metres=per_refuel / sigma,
            floor=floor,
        )
    # walks
    starts = [index[v.start] for v in vehicles]
    nodes = [index[instance.groups[g].waypoint] for g in pool.groups]
    first = [
        v.initial_image_data >= v.image_capacity or v.initial_sample_data >= v.sample_capacity
        for v in vehicles
    ]
    tc_index = index[tc] if tc is not None else None
    # the pool's walks through its starts, groups and runs
    walks_of = partial(
        walk_bound,
        starts,
        nodes,
        tc_index,
        runs,
        first,
        closure,
        seed=seed,
        nonempty=nonempty,
        send=sender,
        send_first=send_first,
    )
    walk = plain if plain is not None else walks_of(time_limit=time_limit)
    if walk is None:
        return None
    proven = walk.optimal
    stores = (
        _store_terms(instance, pool)
        if proven and tc_index is not None and not plain_only and not sender
        else None
    )
    if stores is not None and tc_index is not None:
        # each AUV's own stores: its runs come where they fill, in what the
        # plain walk left (the legs below get what this leaves, from its
        # length as a floor; measured: a floor here slows the search down)
        kept = store_walk_bound(
            starts,
            nodes,
            tc_index,
            stores,
            closure,
            time_limit=max(0.01, time_limit - walk.deterministic_time),
            seed=seed,
            nonempty=nonempty,
        )
        spent = walk.deterministic_time + (kept.deterministic_time if kept else 0.0)
        if kept is not None and kept.length > walk.length:
            walk = kept
        walk = replace(walk, deterministic_time=spent)
    # the energy balance's least refuels, each with the least detour
    refuels = 0
    if can_refuel and after > 0:
        for _ in range(1000):
            need = rate * (walk.length + refuels * battery_delta) + work_energy + final - e0
            least = max(0, math.ceil(need / after))
            if least <= refuels:
                break
            refuels = least
    length = walk.length + refuels * delta
    total = sigma * length + actions + sends * instance.send_duration() + refuels * per_refuel
    left = time_limit - walk.deterministic_time
    if terms is not None and proven and left > 0.01 and not plain_only:
        # the refuels on the legs, in the budget the walks left (when the plain
        # walk could not be proven, neither can these), from the walk's proven
        # length as a floor: the walk's length holds their detours and own time
        proven_length = walk.length

        def on_legs(refuel: RefuelTerms, budget: float, optimum: Fraction) -> WalkBound | None:
            return walks_of(
                time_limit=budget,
                at_least=proven_length,
                # without runs removed, every run of a route has its TC node
                extra_runs=max(0, min(most_sends, len(nodes) + k) - runs),
                refuel=refuel,
                objective_at_least=optimum,
            )

        # first without the battery's floor at the refuels, whose model CP-SAT
        # proves faster (measured: problem_6 with 3 AUVs in ga mode, 0.31
        # against 0.45 deterministic s, the same optimum); then, in what that
        # left, with it and from that optimum (its walks are among those)
        legs = on_legs(replace(terms, floor=Fraction(0)), left, Fraction(0))
        if legs is not None:
            spent = legs.deterministic_time
            rest = left - spent
            if legs.optimal and rest > 0.01 and _floor_binds(terms, closure):
                floored = on_legs(terms, rest, legs.length)
                if floored is not None:
                    spent += floored.deterministic_time
                    if floored.length > legs.length:
                        legs = floored
            walk = replace(
                walk, deterministic_time=walk.deterministic_time + spent, refuels=legs.refuels
            )
            total = max(total, sigma * legs.length + actions + sends * instance.send_duration())
    # exported durations are rounded to the ms: one ms per action the routes may hold
    steps = 6 * len(pool.groups) + 3 * refuels + sends + runs + 2 * k
    total -= Fraction(steps, 1000)
    return max(Fraction(0), total), walk, refuels, runs


def _store_terms(instance: PlanningInstance, pool: _Pool) -> StoreTerms | None:
    """The stores of a pool whose walks must run to the TC (``None`` if none must).

    A node per group, at its waypoint, where a domain plan may take the
    group's units at several visits, with sends between them: so a node
    counts the units of one kind only (and at most one), the kind whose
    store needs the more sends, and the walk then keeps that store exactly
    where the unit is taken and the other one only with fewer units.  The
    units are the least of the pool's options and the capacities the largest
    of the pool's AUVs, so that every walk of every AUV keeps these stores.
    """
    vehicles = [instance.mission.auv(a) for a in pool.auvs]
    least: list[tuple[int, int]] = []
    for g in pool.groups:
        options = [o for a in pool.auvs if (o := instance.option(a, g)) is not None]
        if not options:
            return None
        least.append((min(o.image_units for o in options), min(o.sample_units for o in options)))
    caps = (max(v.image_capacity for v in vehicles), max(v.sample_capacity for v in vehicles))
    initial = (
        [v.initial_image_data for v in vehicles],
        [v.initial_sample_data for v in vehicles],
    )
    totals = [sum(u[kind] for u in least) + sum(initial[kind]) for kind in (0, 1)]
    if all(totals[kind] <= len(vehicles) * caps[kind] for kind in (0, 1)):
        return None  # the walks may never need a run
    # the kind whose store fills the more often (images on a tie)
    first = 0 if totals[0] * max(caps[1], 1) >= totals[1] * max(caps[0], 1) else 1
    image: list[int] = []
    sample: list[int] = []
    for u in least:
        keep = first if u[first] else 1 - first
        image.append(min(u[0], 1) if keep == 0 else 0)
        sample.append(min(u[1], 1) if keep == 1 else 0)
    return StoreTerms(
        image=image,
        sample=sample,
        image_capacity=caps[0],
        sample_capacity=caps[1],
        initial_image=initial[0],
        initial_sample=initial[1],
    )


def relaxation_bound(
    instance: PlanningInstance,
    allowed: Mapping[str, Collection[int]],
    *,
    time_limit: float = 2.0,
    seed: int = 0,
    refuel_legs: bool = True,
    workers: int = 1,
) -> RelaxationBound:
    """Lower bounds on the makespan when AUV ``a`` may only do ``allowed[a]``.

    See the module docstring for the relaxation and why it is valid.

    Parameters
    ----------
    instance
        The compiled mission.
    allowed
        Visit groups each AUV may perform (groups it has no option for are
        ignored).
    time_limit
        Deterministic seconds for all the walk relaxations together, in equal
        shares to each AUV with forced groups and to the fleet's two (free
        and every AUV busy; only when some group is shared).  When the plain
        walk is proven, the walk that keeps the stores (where some store must
        be sent) has what it left of its share, and with ``refuel_legs`` the
        walk with refuels on its legs has what is left then.  The fleet's two
        pools search their plain walks first; when the free pool's bound
        (``sum / (K - 1)``) is :data:`_FREE_POOL_MARGIN` times the busy
        pool's (``sum / K``) or more, the busy pool's further walks have what
        both plain walks left of the two shares, and the free pool keeps its
        plain walk's bound.
    seed
        CP-SAT's random seed.
    refuel_legs
        Also bound the walks with the refuels on their legs
        (:class:`RefuelTerms`); ``False`` keeps the least detour per refuel
        only (for comparison).
    workers
        Pools bounded at once, each by a one-worker CP-SAT search in its
        own thread.  Each pool's search is the same whatever the number, so
        the bounds are too; only the wall time changes.

    Returns
    -------
    RelaxationBound
        The bounds in seconds; 0 where the relaxation has no walks (an
        infeasible mission).
    """
    index, closure = metric_closure(instance)
    who: dict[int, list[str]] = {}
    for vehicle in instance.auvs:
        for g in sorted(set(allowed.get(vehicle.name, ()))):
            if instance.option(vehicle.name, g) is not None:
                who.setdefault(g, []).append(vehicle.name)
    working = tuple(v.name for v in instance.auvs if any(v.name in w for w in who.values()))
    forced: dict[str, list[int]] = {a: [] for a in working}
    for g, names in sorted(who.items()):
        if len(names) == 1:
            forced[names[0]].append(g)
    with_work = [a for a in working if forced[a]]
    # with every group forced on one AUV (ga mode) the per-AUV bounds dominate
    # the fleet's (its factors are the least of the fleet, its sum is over K)
    pooled = len(working) > 1 and any(len(names) > 1 for names in who.values())
    shares = len(with_work) + (2 if pooled else 0)
    budget = time_limit / max(shares, 1)
    per_auv: dict[str, Fraction] = {}
    walks: dict[str, WalkBound] = {}
    refuels: dict[str, int] = {}
    runs: dict[str, int] = {}
    # the pools: each AUV's forced groups, then (every AUV works, or at most
    # K - 1 do: sum / K, sum / (K - 1)) the fleet's, free and busy, by their
    # plain walks first (the rest of their search below)
    pools: list[_Job] = [(_Pool((a,), tuple(forced[a])), False, budget, False, None)
                        for a in with_work]  # fmt: skip
    if pooled:
        fleet_pool = _Pool(working, tuple(sorted(who)))
        pools += [(fleet_pool, False, budget, True, None), (fleet_pool, True, budget, True, None)]

    def bound(job: _Job) -> tuple[Fraction, WalkBound, int, int] | None:
        pool, nonempty, limit, plain_only, plain = job
        return _pool_bound(
            instance,
            pool,
            index,
            closure,
            limit,
            seed,
            nonempty=nonempty,
            refuel_legs=refuel_legs,
            plain_only=plain_only,
            plain=plain,
        )

    def bound_all(jobs: list[_Job]) -> list[tuple[Fraction, WalkBound, int, int] | None]:
        if workers > 1 and len(jobs) > 1:
            with ThreadPoolExecutor(
                max_workers=min(workers, len(jobs)), thread_name_prefix="cpfleet-relaxation"
            ) as pool_threads:
                return list(pool_threads.map(bound, jobs))
        return [bound(job) for job in jobs]

    bounded = bound_all(pools)
    if pooled:
        # the fleet's store and leg walks: where the free pool's plain bound
        # (sum / (K - 1)) lies _FREE_POOL_MARGIN above the busy pool's (sum /
        # K), the busy pool's is the fleet's bound whatever the free pool's
        # walks add, and the busy pool has both pools' budgets; otherwise each
        # has its own, as it would without the plain walks first
        k = len(working)
        plain_free, plain_busy = bounded[len(with_work) :]
        if plain_free is not None and plain_busy is not None:
            free_walk, busy_walk = plain_free[1], plain_busy[1]
            if plain_free[0] * k >= _FREE_POOL_MARGIN * plain_busy[0] * (k - 1):
                rest: list[_Job] = [(fleet_pool, True, 2 * budget - free_walk.deterministic_time,
                         False, busy_walk)]  # fmt: skip
                bounded[-1:] = bound_all(rest)
            else:
                rest = [(fleet_pool, False, budget, False, free_walk),
                        (fleet_pool, True, budget, False, busy_walk)]  # fmt: skip
                bounded[-2:] = bound_all(rest)
    spent = sum((found[1].deterministic_time for found in bounded if found is not None), 0.0)
    for a, found in zip(with_work, bounded, strict=False):
        if found is None:
            continue
        total, walk, r, n = found
        per_auv[a], walks[a], refuels[a], runs[a] = total, walk, r, n
    fleet = Fraction(0)
    free: tuple[Fraction, WalkBound, int, int] | None = None
    if pooled:
        k = len(working)
        free, busy = bounded[len(with_work) :]
        if free is not None:
            fleet = free[0] / (k - 1)
            walks["fleet"], refuels["fleet"], runs["fleet"] = free[1], free[2], free[3]
            if busy is not None and busy[0] / k < fleet:
                fleet = busy[0] / k
                walks["fleet"], refuels["fleet"], runs["fleet"] = busy[1], busy[2], busy[3]
    elif working and working[0] in per_auv:
        fleet = per_auv[working[0]]
    # the one ASV serves every refuel of the fleet, one after another
    least = sum(refuels[a] for a in per_auv)
    if pooled and free is not None:
        least = max(least, free[2])
    elif working and working[0] in refuels:
        least = max(least, refuels[working[0]])
    asv = asv_bound(instance, least)
    sender = Fraction(0)
    capable = [v.name for v in instance.auvs if instance.can_transmit(v.name)]
    if instance.needs_transmission and capable and all(a in per_auv for a in capable):
        # some AUV sends (an AUV without forced groups bounds nothing here):
        # the AUVs whose own bound has no send search their walks with one in
        # what is left of the budget (one-AUV walks, most of a handful of nodes)
        senders = [a for a in capable if not runs[a]]
        left = max(0.01, time_limit - spent) / max(1, len(senders))
        with_send = {a: per_auv[a] for a in capable}
        for a in senders:
            found_send = _pool_bound(
                instance, _Pool((a,), tuple(forced[a])), index, closure, left, seed,
                nonempty=False, refuel_legs=refuel_legs, plain_only=False, plain=None,
                sender=True,
                # an AUV that may do more than its forced groups may send after those
                send_first=any(a in names and len(names) > 1 for names in who.values()),
            )  # fmt: skip
            if found_send is None:
                with_send[a] = Fraction(0)  # no bound from it
                continue
            spent += found_send[1].deterministic_time
            with_send[a] = max(with_send[a], found_send[0])
        # whichever AUV sends, the others still do their own groups
        sender = min(
            max([with_send[a], *(t for b, t in per_auv.items() if b != a)]) for a in capable
        )
    best = max([fleet, asv, sender, *per_auv.values()], default=Fraction(0))
    return RelaxationBound(
        makespan=best,
        fleet=fleet,
        per_auv=per_auv,
        walks=walks,
        refuels=refuels,
        runs=runs,
        deterministic_time=spent,
        asv=asv,
        fleet_refuels=least,
        sender=sender,
    )


def asv_bound(instance: PlanningInstance, refuels: int) -> Fraction:
    """Least makespan of the ASV serving ``refuels`` refuels (seconds).

    The single ASV must be deployed at a refuel's dock before it starts and
    may only sail on once it has ended; the AUV undocks after its refuel.
    With ``t_0`` the least sailing from the ASV's start to a dock, ``t_1``
    the least between two refuels (the redeploy round trip at one dock),
    ``r`` the least refuel duration and ``u`` the undock,

    .. math:: \\mathit{makespan} \\ge t_0 + R\\,r + (R - 1)\\,t_1 + u

    less one millisecond per rounded duration.  0 without an ASV or refuels.
    """
    mission = instance.mission
    if mission.asv is None or refuels <= 0 or not instance.auvs:
        return Fraction(0)
    docks = sorted(
        {
            dock
            for v in instance.auvs
            for w in mission.waypoint_names
            if (dock := instance.refuel_dock(v.name, w)) is not None
        }
    )
    if not docks:
        return Fraction(0)

    def sail(frm: str | None, dock: str) -> Fraction | None:
        try:
            return instance.asv_transfer(frm, dock)
        except (KeyError, ValueError):
            return None  # no leg (or no redeploy waypoint) there

    firsts = [t for d in docks if (t := sail(None, d)) is not None]
    between = [t for a in docks for b in docks if (t := sail(a, b)) is not None]
    if not firsts or (refuels > 1 and not between):
        return Fraction(0)
    recharge = min(instance.refuel_duration(v.name, v.start, v.start) for v in instance.auvs)
    total = min(firsts) + refuels * recharge + instance.undock_duration()
    if refuels > 1:
        total += (refuels - 1) * min(between)
    total -= Fraction(3 * refuels + 1, 1000)
    return max(Fraction(0), total)
