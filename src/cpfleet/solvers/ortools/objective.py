"""The objective: makespan first, total distance second, solved lexicographically.

Why lexicographic and not weighted
----------------------------------
A weighted objective ``W * makespan + distance`` needs ``W`` above the largest
possible distance in scaled units (distances have 4 decimals), which makes
coefficients of 10**12 and more: CP-SAT's LP then loses precision and its
bound on the makespan becomes hard to read off.  Two phases keep each
objective small and the makespan bound clean:

1. minimise ``makespan`` (ticks);
2. add ``makespan <= best`` and minimise the total distance, hinted with the
   first phase's solution (so it starts feasible and can only improve).

The makespan bound reported is the first phase's.

Total distance
--------------
As the plan's ``total-distance``: AUV navigations and refuelling legs, the
circle of every exploration, and the ASV's navigations (redeploy round trips
included), each arc's distance scaled by :attr:`Network.distance_factor`.
"""

from __future__ import annotations

from ortools.sat.python import cp_model

from cpfleet.solvers.ortools.network import Network
from cpfleet.solvers.ortools.variables import Expr, ModelVariables
from cpfleet.vocabulary import to_fraction

__all__ = ["distance_expression", "minimise_distance", "minimise_makespan"]


def minimise_makespan(model: cp_model.CpModel, variables: ModelVariables) -> None:
    """Phase 1: ``min makespan``."""
    model.clear_objective()  # type: ignore[no-untyped-call]
    model.minimize(variables.makespan)


def distance_expression(network: Network, variables: ModelVariables) -> Expr:
    """Scaled total distance of a solution (see the module docstring).

    .. math::

        \\sum_a \\sum_{ij} \\delta_{ij} x_{ij} + \\pi \\sum_{j \\text{ explores}} p_j
        + \\sum_{pq} \\delta_{pq} y_{pq}
    """
    f = network.distance_factor
    perimeter = to_fraction(network.instance.mission.constants.circle_perimeter)
    terms: list[Expr] = []
    for v in variables.auvs.values():
        net = v.network
        for arc in net.arcs:
            if arc.distance:
                terms.append(round(arc.distance * f) * v.arcs[(arc.tail, arc.head)])
        for n in net.nodes:
            if n.must_navigate_in:
                terms.append(round(perimeter * f) * v.present_expr(n.index))
    if variables.asv is not None and network.asv is not None:
        for asv_arc in network.asv.arcs:
            if asv_arc.distance:
                terms.append(
                    round(asv_arc.distance * f) * variables.asv.arcs[(asv_arc.tail, asv_arc.head)]
                )
    return sum(terms) if terms else 0


def minimise_distance(
    model: cp_model.CpModel, network: Network, variables: ModelVariables, makespan: int
) -> None:
    """Phase 2: keep ``makespan <= best`` and ``min`` the total distance."""
    model.add(variables.makespan <= makespan)
    model.clear_objective()  # type: ignore[no-untyped-call]
    expr = distance_expression(network, variables)
    if isinstance(expr, int):
        model.minimize(variables.makespan)
    else:
        model.minimize(expr)
