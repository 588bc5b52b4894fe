"""The CP-SAT variables of the mission model, with readable names.

Names follow ``<vehicle>_<node>_<quantity>``: ``rexrov1_G12_start``,
``rexrov1_dock_wp11_c2_present``, ``rexrov1_arc_G3_to_tc_c0``,
``wamv1_arc_rexrov1_dock_wp6_c0_to_rexrov2_dock_wp7_c1``, ``makespan``, so a
model dump or an infeasibility report can be read without a key.

Per AUV node ``i`` (depot excluded, its values are constants):

* ``present_i`` (optional nodes only; mandatory nodes are always on the route);
* ``start_i``: ticks at which the node's first action starts;
* ``duration_i`` (dock copies: refuel, separation and undock, set by the arc in);
* ``energy_i``: energy when leaving the node (scaled);
* ``image_i``, ``sample_i``: store levels after the node;
* ``send_image_i``, ``send_sample_i`` (TC copies);
* ``inspected_i`` (nodes at waypoints with an exploring visit): the AUV has
  navigated into the node's waypoint since it arrived there.

The ``end_i`` of a node is an expression: ``start_i + duration_i`` (TC copies:
``start_i + n_i * (send + sep) - sep`` with ``n_i`` sends).
"""

from __future__ import annotations

from dataclasses import dataclass, field

from ortools.sat.python import cp_model

from cpfleet.solvers.ortools.network import SEP_TICKS, AuvNetwork, Network, NodeKind

__all__ = ["AsvVariables", "AuvVariables", "Expr", "IntVar", "ModelVariables", "create_variables"]

IntVar = cp_model.IntVar
Expr = cp_model.LinearExpr | int


@dataclass
class AuvVariables:
    """Variables of one AUV's route (see the module docstring)."""

    network: AuvNetwork
    present: dict[int, IntVar] = field(default_factory=dict)
    arcs: dict[tuple[int, int], IntVar] = field(default_factory=dict)
    idle: IntVar | None = None
    start: dict[int, IntVar] = field(default_factory=dict)
    duration: dict[int, IntVar] = field(default_factory=dict)
    size: dict[int, IntVar] = field(default_factory=dict)
    finish: dict[int, IntVar] = field(default_factory=dict)
    energy: dict[int, IntVar] = field(default_factory=dict)
    image: dict[int, IntVar] = field(default_factory=dict)
    sample: dict[int, IntVar] = field(default_factory=dict)
    send_image: dict[int, IntVar] = field(default_factory=dict)
    send_sample: dict[int, IntVar] = field(default_factory=dict)
    inspected: dict[int, IntVar] = field(default_factory=dict)
    intervals: dict[int, cp_model.IntervalVar] = field(default_factory=dict)
    channel: dict[int, cp_model.IntervalVar] = field(default_factory=dict)

    def when(self, node: int) -> list[IntVar]:
        """Enforcement literals of ``node``'s presence (empty when mandatory)."""
        lit = self.present.get(node)
        return [] if lit is None else [lit]

    def sends(self, node: int) -> Expr:
        """Number of sends of TC copy ``node``."""
        return self.send_image[node] + self.send_sample[node]

    def end(self, node: int) -> Expr:
        """Ticks at which ``node``'s last action ends (0 for the depot)."""
        if node == 0:
            return 0
        n = self.network.nodes[node]
        if n.kind is NodeKind.TC:
            return self.finish[node] - SEP_TICKS
        if n.kind is NodeKind.DOCK:
            return self.finish[node]
        return self.start[node] + n.duration

    def present_expr(self, node: int) -> Expr:
        lit = self.present.get(node)
        return 1 if lit is None else lit

    def energy_expr(self, node: int) -> Expr:
        return self.network.initial_energy if node == 0 else self.energy[node]

    def image_expr(self, node: int) -> Expr:
        return self.network.initial_image if node == 0 else self.image[node]

    def sample_expr(self, node: int) -> Expr:
        return self.network.initial_sample if node == 0 else self.sample[node]


@dataclass
class AsvVariables:
    """The ASV's circuit: arc literals over its start (node 0) and the dock copies."""

    arcs: dict[tuple[int, int], IntVar] = field(default_factory=dict)
    idle: IntVar | None = None


@dataclass
class ModelVariables:
    """Every variable of the model."""

    auvs: dict[str, AuvVariables]
    asv: AsvVariables | None
    makespan: IntVar
    gates: dict[str, IntVar] = field(default_factory=dict)


def _auv_variables(model: cp_model.CpModel, net: AuvNetwork, horizon: int) -> AuvVariables:
    v = AuvVariables(net)
    a = net.auv
    nodes = net.nodes
    for n in nodes[1:]:
        if not n.mandatory:
            v.present[n.index] = model.new_bool_var(f"{a}_{n.label}_present")
    if all(not n.mandatory for n in nodes[1:]):
        v.idle = model.new_bool_var(f"{a}_idle")
    for arc in net.arcs:
        t, h = nodes[arc.tail].label, nodes[arc.head].label
        name = f"{a}_arc_{t}_to_{h}" if arc.head != 0 else f"{a}_arc_{t}_to_end"
        v.arcs[(arc.tail, arc.head)] = model.new_bool_var(name)
    for n in nodes[1:]:
        i = n.index
        v.start[i] = model.new_int_var(0, horizon, f"{a}_{n.label}_start")
        if n.kind is NodeKind.DOCK:
            durs = [arc.dock_duration for arc in net.incoming(i)] or [0]
            v.duration[i] = model.new_int_var(min(durs), max(durs), f"{a}_{n.label}_duration")
            v.finish[i] = model.new_int_var(min(durs), horizon + max(durs), f"{a}_{n.label}_end")
            model.add(v.finish[i] == v.start[i] + v.duration[i])
        if n.kind is NodeKind.DOCK:
            v.energy[i] = model.new_constant(net.after_refuel)
        else:
            v.energy[i] = model.new_int_var(
                n.energy_floor, max(n.max_leave, n.energy_floor), f"{a}_{n.label}_energy"
            )
        if net.track_image:
            v.image[i] = model.new_int_var(
                min(n.image_units, net.image_capacity), net.image_capacity, f"{a}_{n.label}_image"
            )
        if net.track_sample:
            v.sample[i] = model.new_int_var(
                min(n.sample_units, net.sample_capacity),
                net.sample_capacity,
                f"{a}_{n.label}_sample",
            )
        if n.kind is NodeKind.TC:
            v.send_image[i] = model.new_bool_var(f"{a}_{n.label}_send_image")
            v.send_sample[i] = model.new_bool_var(f"{a}_{n.label}_send_sample")
            step = net.send_duration + SEP_TICKS
            v.size[i] = model.new_int_var(0, 2 * step, f"{a}_{n.label}_size")
            model.add(v.size[i] == step * v.sends(i))
            v.finish[i] = model.new_int_var(0, horizon + 2 * step, f"{a}_{n.label}_end")
            model.add(v.finish[i] == v.start[i] + v.size[i])
        if i in net.inspect_nodes:
            v.inspected[i] = model.new_bool_var(f"{a}_{n.label}_inspected")
    sep = SEP_TICKS
    for n in nodes[1:]:
        i = n.index
        lit = v.present.get(i)
        size: Expr
        end: Expr
        if n.kind is NodeKind.TC:
            size, end = v.size[i], v.finish[i]
        elif n.kind is NodeKind.DOCK:
            size, end = v.duration[i] + sep, v.finish[i] + sep
        else:
            size, end = n.duration + sep, v.start[i] + n.duration + sep
        name = f"{a}_{n.label}_interval"
        if lit is None:
            v.intervals[i] = model.new_interval_var(v.start[i], size, end, name)
        else:
            v.intervals[i] = model.new_optional_interval_var(v.start[i], size, end, lit, name)
        if n.kind is NodeKind.TC:
            assert lit is not None
            v.channel[i] = v.intervals[i]
    return v


def create_variables(
    model: cp_model.CpModel, network: Network, makespan_low: int = 0
) -> ModelVariables:
    """Create every variable of the model for ``network``."""
    auvs = {a: _auv_variables(model, net, network.horizon) for a, net in network.auvs.items()}
    asv: AsvVariables | None = None
    if network.asv is not None:
        asv = AsvVariables()
        name = network.instance.mission.asv.name if network.instance.mission.asv else "asv"
        labels = ["start"] + [
            f"{auv}_{network.auvs[auv].nodes[i].label}" for auv, i in network.asv.copies
        ]
        asv.idle = model.new_bool_var(f"{name}_idle")
        for arc in network.asv.arcs:
            head = "end" if arc.head == 0 else labels[arc.head]
            asv.arcs[(arc.tail, arc.head)] = model.new_bool_var(
                f"{name}_arc_{labels[arc.tail]}_to_{head}"
            )
    makespan = model.new_int_var(min(makespan_low, network.horizon), network.horizon, "makespan")
    return ModelVariables(auvs=auvs, asv=asv, makespan=makespan)
