"""Would a case split on the TC runs raise ``joint`` mode's bound?  A probe.

``joint`` mode's bound is the routing relaxation's fleet bound: one circuit
through every start, every group and the ``N`` TC runs the fleet's pooled
stores force, its time shared by the ``K`` AUVs (``sum_a T_a / K``).  On
problem_2 with 3 AUVs the fleet needs ``N = 2`` runs, but plans run 3 times
(each AUV fills its own store).  With ``r = floor(N / K) + 1`` (the runs each
AUV would make with the fleet's shared evenly, one more where they share
exactly), every plan falls in one of two cases:

* **every AUV makes at least r runs**: the union of the walks holds at least
  ``max(N, r K)`` runs, each with a send:

  .. math:: M \\ge S_1 = (\\sigma L_{\\max(N, rK)} + A + \\max(s, N_1)\\,t_{send}) / K

  with ``L_n`` the fleet's plain walk with ``n`` runs (CP-SAT's proven
  bound), ``N_1 = max(N, r K)``, ``A`` the groups' least action time and
  ``s`` the fleet's sends;
* **some AUV b makes fewer**: ``b`` collects at most ``r C - l_0`` units of
  each kind (the groups ``D`` it does; each run empties a full store once),
  its walk is taken without its runs (removing a node never lengthens a
  walk), and the others make at least ``N - r + 1`` runs.  Then
  ``M >= T_b(D)`` and ``(K - 1) M >= T_{others}(V \\ D)``:

  .. math:: M \\ge S_2 = \\min_b \\min_D \\max\\big(T_b(D),\\ T(V \\setminus D) / (K - 1)\\big)

  a two-part walk model per ``b`` (CP-SAT: a circuit for ``b`` through the
  groups it takes, one through the other starts, the other groups and their
  runs; objective ``M``).  It assumes nothing of the others, so it covers
  plans where several AUVs make fewer runs.

Refuels are left out of both cases (fewer terms keep each a lower bound;
the millisecond rounding of exported durations, which the relaxation
subtracts, is not: a probe).
The split's bound is the least of the cases.  The script prints, per cell,
the fleet bound of :func:`~cpfleet.solvers.ortools.relaxation.relaxation_bound`
(every group open to every AUV, ``--relaxation-time`` deterministic
seconds, as a 30 s solve has), ``S_1``, ``S_2`` (CP-SAT's proven bound and
its best solution: no proof of this model can exceed that solution) and the
split's bound ``min(S_1, S_2)``.  With ``--weights w ...`` S2 is also bounded
by a Lagrangian split of its maximum, ``w T_b + (1 - w) T_others / (K - 1)``
(a min-sum, for each weight), and the larger bound is taken.  Every figure comes from
deterministic budgets (one CP-SAT worker), so it does not depend on the
machine's speed.

    python benchmarks/joint_bound_cases.py [--problems 1 2 ...] [--robots 2 3]
                                           [--case-time 2] [--relaxation-time 1.4]
                                           [--runs-each R] [--weights W ...]
"""

from __future__ import annotations

import argparse
import math
from collections.abc import Sequence
from fractions import Fraction

from _machine import describe
from ortools.sat.python import cp_model

from cpfleet.planning.instance import PlanningInstance, compile_instance
from cpfleet.scenarios import load_preset
from cpfleet.solvers.ortools.relaxation import metric_closure, relaxation_bound, walk_bound
from cpfleet.vocabulary import to_fraction

#: Walk lengths in integer centimetres, times in centimetres of travel.
_CM = 100


class _Fleet:
    """What the cases need of a mission: factors, the groups' least terms, the runs."""

    def __init__(self, instance: PlanningInstance) -> None:
        mission = instance.mission
        self.instance = instance
        self.index, self.closure = metric_closure(instance)
        self.vehicles = [mission.auv(v.name) for v in instance.auvs]
        self.k = len(self.vehicles)
        taf = to_fraction(mission.constants.time_addition_factor)
        self.sigma = min(taf / to_fraction(v.speed) for v in self.vehicles)
        self.groups = range(instance.group_count)
        options = [
            [o for v in self.vehicles if (o := instance.option(v.name, g)) is not None]
            for g in self.groups
        ]
        self.image = [min(o.image_units for o in opts) for opts in options]
        self.sample = [min(o.sample_units for o in opts) for opts in options]
        self.action = [min(o.duration for o in opts) for opts in options]
        self.able = [
            {v.name for v in self.vehicles if instance.option(v.name, g) is not None}
            for g in self.groups
        ]
        cap_img = max(v.image_capacity for v in self.vehicles)
        cap_smp = max(v.sample_capacity for v in self.vehicles)
        init_img = sum(v.initial_image_data for v in self.vehicles)
        init_smp = sum(v.initial_sample_data for v in self.vehicles)
        sends_img = max(0, -(-(init_img + sum(self.image)) // cap_img) - self.k)
        sends_smp = max(0, -(-(init_smp + sum(self.sample)) // cap_smp) - self.k)
        self.runs = max(sends_img, sends_smp)
        self.sends = sends_img + sends_smp
        tc = instance.transmission_centre
        if tc is None:
            raise ValueError(f"{mission.name}: the cases need a transmission centre")
        self.tc = self.index[tc]
        self.send = instance.send_duration()

    def room(self, auv: str, runs: int) -> tuple[int, int]:
        """Images and samples ``auv`` collects at most with ``runs - 1`` runs (each run
        empties a full store once, the sends after the last visit empty nothing that
        is collected again)."""
        v = self.instance.mission.auv(auv)
        return (
            runs * v.image_capacity - v.initial_image_data,
            runs * v.sample_capacity - v.initial_sample_data,
        )

    def full(self, auv: str) -> bool:
        """Whether a store of ``auv`` starts full (its walk may start with a run)."""
        v = self.instance.mission.auv(auv)
        return v.initial_image_data >= v.image_capacity or (
            v.initial_sample_data >= v.sample_capacity
        )

    def action_cm(self, g: int) -> int:
        """Group ``g``'s least action time in centimetres of travel (rounded down)."""
        return math.floor(self.action[g] / self.sigma * _CM)


def every_auv_runs(fleet: _Fleet, each: int, time_limit: float) -> Fraction | None:
    """``S_1``: the fleet's plain walk with ``max(N, r K)`` runs and sends (``r = each``)."""
    inst = fleet.instance
    starts = [fleet.index[v.start] for v in fleet.vehicles]
    nodes = [fleet.index[inst.groups[g].waypoint] for g in fleet.groups]
    runs = max(fleet.runs, each * fleet.k)
    first = [fleet.full(v.name) for v in fleet.vehicles]  # a run may come first
    walk = walk_bound(
        starts, nodes, fleet.tc, runs, first, fleet.closure,
        time_limit=time_limit, seed=0, nonempty=True,
    )  # fmt: skip
    if walk is None:
        return None
    total = fleet.sigma * walk.length + sum(fleet.action, Fraction(0))
    total += max(fleet.sends, runs) * fleet.send
    return total / fleet.k


def _circuit(
    model: cp_model.CpModel,
    starts: Sequence[int],
    nodes: Sequence[int],
    present: Sequence[cp_model.LiteralT | None],
    runs: int,
    fleet: _Fleet,
    name: str,
    nonempty: bool = False,
    full: Sequence[bool] = (),
) -> cp_model.LinearExpr:
    """Walks from ``starts`` through the ``nodes`` whose ``present`` literal holds
    (``None``: always) and ``runs`` TC nodes (never adjacent nor last, first only
    from a start whose ``full`` holds, a store full from the start; with
    ``nonempty`` every walk visits a node); the metres in centimetres."""
    labels = [*starts, *nodes, *([fleet.tc] * runs)]
    kinds = ["s"] * len(starts) + ["g"] * len(nodes) + ["t"] * runs
    arcs: list[tuple[int, int, cp_model.LiteralT]] = []
    length: list[cp_model.LinearExpr] = []
    for i, ki in enumerate(kinds):
        if ki == "g" and (lit := present[i - len(starts)]) is not None:
            arcs.append((i, i, ~lit))
        for j, kj in enumerate(kinds):
            if i == j or (kj == "s" and ki == "t") or (ki == "t" and kj == "t"):
                continue
            if ki == "s" and kj == "t" and not (i < len(full) and full[i]):
                continue
            if ki == "s" and kj == "s" and nonempty:
                continue
            d = 0 if kj == "s" else math.floor(float(fleet.closure[labels[i], labels[j]]) * _CM)
            x = model.new_bool_var(f"{name}_x_{i}_{j}")
            arcs.append((i, j, x))
            if d:
                length.append(d * x)
    if len(starts) == 1:
        # an empty walk leaves the start out of the circuit: only with no node in it
        empty = model.new_bool_var(f"{name}_empty")
        arcs.append((0, 0, empty))
        if runs or nonempty or any(lit is None for lit in present):
            model.add(empty == 0)
        for lit in present:
            if lit is not None:
                model.add_implication(empty, ~lit)
    model.add_circuit(arcs)
    return cp_model.LinearExpr.sum(length)


def _solve(model: cp_model.CpModel, time_limit: float) -> tuple[float, float | None]:
    """CP-SAT's proven bound and its best objective (``None``: none found; an
    infeasible model bounds at infinity)."""
    solver = cp_model.CpSolver()
    solver.parameters.max_deterministic_time = time_limit
    solver.parameters.num_workers = 1
    solver.parameters.random_seed = 0
    solver.parameters.linearization_level = 2
    status = solver.solve(model)
    if status == cp_model.INFEASIBLE:
        return math.inf, None
    found = solver.objective_value if status in (cp_model.OPTIMAL, cp_model.FEASIBLE) else None
    return solver.best_objective_bound, found


def fewer_runs(
    fleet: _Fleet, b: str, each: int, time_limit: float, weight: float | None = None
) -> tuple[float, float | None]:
    """``S_2`` for AUV ``b`` with fewer than ``each`` runs: CP-SAT's proven bound and
    best solution (seconds; ``None``: none found), the least over two sub-cases:
    every other AUV visits a group (their walks are not empty), or some other AUV
    ``c`` visits none (the rest share the work, over ``K - 2``).  With ``weight``
    ``w`` each sub-case minimises ``w T_b + (1 - w) T_others / n`` instead of the
    larger of the two (a Lagrangian split of the maximum: a lower bound for any
    ``w`` in ``[0, 1]``)."""
    names = [v.name for v in fleet.vehicles if v.name != b]
    found = [_fewer_runs(fleet, b, each, names, True, time_limit, weight)]
    found += [
        _fewer_runs(fleet, b, each, [n for n in names if n != c], False, time_limit, weight)
        for c in names
    ]
    solutions = [x for _, x in found if x is not None]
    return min(bound for bound, _ in found), min(solutions) if solutions else None


def _fewer_runs(
    fleet: _Fleet,
    b: str,
    each: int,
    others: list[str],
    busy: bool,
    time_limit: float,
    weight: float | None = None,
) -> tuple[float, float | None]:
    """One sub-case of :func:`fewer_runs`: ``others`` share the groups ``b`` does not
    take (every one of them visiting one where ``busy``).  ``b``'s walk leaves its
    runs out (removing a node never lengthens a walk); the others make
    ``N - each + 1`` runs at least and every send ``b`` cannot make.  An
    impossible sub-case bounds at infinity."""
    inst = fleet.instance
    model = cp_model.CpModel()
    groups = list(fleet.groups)
    drop = {g: model.new_bool_var(f"drop_{g}") for g in groups if b in fleet.able[g]}
    keep = [None if g not in drop else ~drop[g] for g in groups]
    if not others and len(drop) < len(groups):
        return math.inf, None  # b cannot do every group alone
    nodes = [fleet.index[inst.groups[g].waypoint] for g in groups]
    runs = max(0, fleet.runs - (each - 1))
    sends = max(0, fleet.sends - 2 * (each - 1))  # a run sends each store once at most
    if others:
        starts = [fleet.index[inst.mission.auv(n).start] for n in others]
        full = [fleet.full(n) for n in others]
        walked = _circuit(
            model, starts, nodes, keep, runs, fleet, "others", nonempty=busy, full=full
        )
        kept = sum(fleet.action_cm(g) * (1 if k is None else k) for g, k in enumerate(keep))
        sends_cm = math.floor(sends * fleet.send / fleet.sigma * _CM)
    else:
        if runs or sends:
            return math.inf, None  # b alone would have to run
        for d in drop.values():
            model.add(d == 1)
    own = _circuit(
        model, [fleet.index[inst.mission.auv(b).start]], [nodes[g] for g in drop],
        list(drop.values()), 0, fleet, "b",
    )  # fmt: skip
    room_img, room_smp = fleet.room(b, each)
    model.add(sum(fleet.image[g] * d for g, d in drop.items()) <= room_img)
    model.add(sum(fleet.sample[g] * d for g, d in drop.items()) <= room_smp)
    own_time = own + sum(fleet.action_cm(g) * d for g, d in drop.items())
    scale = 1  # the objective's unit, in centimetres of travel
    if weight is not None and others:
        # w T_b + (1 - w) T_others / n, times 1000 n to keep it integral
        n, w = len(others), round(weight * 1000)
        model.minimize(w * n * own_time + (1000 - w) * (walked + kept + sends_cm))
        scale = 1000 * n
    else:
        makespan = model.new_int_var(0, 10**12, "makespan")
        if others:
            model.add(len(others) * makespan >= walked + kept + sends_cm)
        model.add(makespan >= own_time)
        model.minimize(makespan)
    bound, found = _solve(model, time_limit)
    if bound == math.inf:
        return bound, None
    seconds = float(fleet.sigma) / _CM / scale
    return bound * seconds, None if found is None else found * seconds


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--problems", type=int, nargs="+", default=[1, 2, 3, 4, 5, 6])
    parser.add_argument("--robots", type=int, nargs="+", default=[2, 3])
    parser.add_argument("--case-time", type=float, default=2.0)
    parser.add_argument("--relaxation-time", type=float, default=1.4)
    parser.add_argument("--runs-each", type=int, default=None)
    parser.add_argument("--weights", type=float, nargs="*", default=[])
    args = parser.parse_args(argv)
    if min(args.robots) < 2:
        parser.error("--robots: the cases need at least 2 AUVs")
    print(describe())
    print(
        f"each case's CP-SAT {args.case_time} deterministic s (one worker, seed 0); "
        f"the fleet bound {args.relaxation_time} deterministic s; energy model: domain"
    )
    print(
        "| cell | runs N | r | fleet bound | S1: every AUV r runs | S2 bound | S2 best solution | "
        "split's bound | above the fleet bound |"
    )
    print("|---|---|---|---|---|---|---|---|---|")
    for p in args.problems:
        for robots in args.robots:
            instance = compile_instance(load_preset(f"problem_{p}", robots), "domain")
            fleet = _Fleet(instance)
            every = {v.name: list(fleet.groups) for v in instance.auvs}
            bound = relaxation_bound(
                instance, every, time_limit=args.relaxation_time, seed=0
            ).makespan
            # r: the fewest runs each AUV would make with the fleet's runs shared evenly,
            # one more than that where they share exactly
            each = args.runs_each or fleet.runs // fleet.k + 1
            s1 = every_auv_runs(fleet, each, args.case_time)
            cases = [fewer_runs(fleet, v.name, each, args.case_time) for v in fleet.vehicles]
            s2 = min(c[0] for c in cases)
            found = [c[1] for c in cases if c[1] is not None]
            # a Lagrangian split of S2's maximum: the best weight's least sub-case
            weighted = [
                min(fewer_runs(fleet, v.name, each, args.case_time, w)[0] for v in fleet.vehicles)
                for w in args.weights
            ]
            s2 = max([s2, *weighted])
            split = s2 if s1 is None else min(float(s1), s2)
            print(
                f"| problem_{p} {robots} AUV | {fleet.runs} | {each} | {float(bound):.0f} | "
                f"{'-' if s1 is None else f'{float(s1):.0f}'} | {float(s2):.0f} | "
                f"{f'{float(min(found)):.0f}' if found else '-'} | "
                f"{float(split):.0f} | "
                f"{'yes' if split > bound else 'no'} |",
                flush=True,
            )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
