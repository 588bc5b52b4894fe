"""The CP-SAT model builder: variables, constraint families in a fixed order, objective."""

from __future__ import annotations

from dataclasses import dataclass

from ortools.sat.python import cp_model

from cpfleet.solvers.ortools.bounds import add_redundant_constraints, static_lower_bound
from cpfleet.solvers.ortools.constraints import GATED_FAMILIES, Constraints
from cpfleet.solvers.ortools.network import Network
from cpfleet.solvers.ortools.objective import minimise_makespan
from cpfleet.solvers.ortools.variables import ModelVariables, create_variables

__all__ = ["BuiltModel", "CpModelBuilder"]


@dataclass
class BuiltModel:
    """A built model with its variables and the static lower bound used (ticks)."""

    model: cp_model.CpModel
    variables: ModelVariables
    network: Network
    static_bound: int


class CpModelBuilder:
    """Builds the CP-SAT model of a :class:`~cpfleet.solvers.ortools.network.Network`.

    Parameters
    ----------
    network
        The vehicles' graphs and integer data.
    diagnose
        Gate the families of :data:`GATED_FAMILIES` with assumption literals,
        for an infeasibility diagnosis (no objective, no redundant constraints).
    redundant
        Add the redundant lower-bound constraints of
        :mod:`~cpfleet.solvers.ortools.bounds`.
    makespan_low
        A known lower bound (ticks) on the makespan, e.g. the decomposition's.
    """

    def __init__(
        self,
        network: Network,
        *,
        diagnose: bool = False,
        redundant: bool = True,
        makespan_low: int = 0,
    ) -> None:
        self.network = network
        self.diagnose = diagnose
        self.redundant = redundant and not diagnose
        self.makespan_low = makespan_low

    def build(self) -> BuiltModel:
        model = cp_model.CpModel()
        low = max(static_lower_bound(self.network), self.makespan_low)
        variables = create_variables(model, self.network, makespan_low=low)
        if self.diagnose:
            for family in GATED_FAMILIES:
                variables.gates[family] = model.new_bool_var(f"family_{family}")
            model.add_assumptions(list(variables.gates.values()))
        c = Constraints(model, self.network, variables)

        # 1. Route structure: circuits, who visits what, fixed values off the
        #    routes, copy order (symmetry breaking).  Everything below refers
        #    to the arc and presence literals made here.
        c.route_circuits()
        c.visit_assignment()
        c.absent_nodes()
        c.copy_order()

        # 2. Quantities propagated along the arcs: time, energy, storage,
        #    inspection, and the transmissions that reset the stores.
        c.time_propagation()
        c.energy_propagation()
        c.storage_propagation()
        c.inspection()
        c.transmissions()

        # 3. Shared resources: the TC channel, each AUV (redundant), the ASV's
        #    own circuit and timing over the dock copies, one AUV per dock.
        c.channel_no_overlap()
        c.vehicle_no_overlap()
        c.asv_circuit()
        c.asv_timing()
        c.dock_no_overlap()

        # 4. The makespan, then the redundant bounds that are stated on it,
        #    then the first phase's objective.
        c.makespan_definition()
        if self.redundant:
            add_redundant_constraints(model, self.network, variables)
        if not self.diagnose:
            minimise_makespan(model, variables)
        return BuiltModel(model, variables, self.network, low)
