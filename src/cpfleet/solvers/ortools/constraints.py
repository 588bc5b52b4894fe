"""The constraint families of the CP-SAT mission model, one method each.

Notation (per AUV, ticks and scaled energies, see
:mod:`~cpfleet.solvers.ortools.network`): ``x_ij`` the arc literal, ``p_i`` the
presence of node ``i``, ``s_i`` / ``e_i`` its start / end, ``E_i`` its leaving
energy, ``I_i`` / ``S_i`` its image / sample level after it, ``lag_ij`` the
arc's lag, ``sep`` the separation.  ``[l] c`` reads "``c`` holds when the
literal(s) ``l`` hold" (``only_enforce_if``).

Families that a diagnosis can switch off carry an extra enforcement literal,
the family's *gate* (see :meth:`Constraints.gate`); CP-SAT's
``sufficient_assumptions_for_infeasibility`` then names the families that make
a mission infeasible.
"""

from __future__ import annotations

import itertools
from collections.abc import Sequence

from ortools.sat.python import cp_model

from cpfleet.solvers.ortools.network import Inspection, Network, NodeKind
from cpfleet.solvers.ortools.variables import IntVar, ModelVariables

__all__ = ["GATED_FAMILIES", "Constraints"]

#: Families a diagnosis may switch off, with what they stand for.
GATED_FAMILIES = {
    "energy": "battery levels (navigation reserve, action minima, refuel threshold)",
    "storage": "image and sample storage (capacities, full stores before sending)",
    "inspection": "exploring needs a navigation into the waypoint",
    "data": "the data goal (at least one transmission)",
    "asv": "the ASV sailing to each dock before the refuel there",
}


class Constraints:
    """Adds the constraint families to ``model`` (called in order by the builder)."""

    def __init__(
        self, model: cp_model.CpModel, network: Network, variables: ModelVariables
    ) -> None:
        self.model = model
        self.network = network
        self.vars = variables

    def gate(self, family: str) -> list[IntVar]:
        """The family's gate as an enforcement list (empty outside a diagnosis)."""
        lit = self.vars.gates.get(family)
        return [] if lit is None else [lit]

    # -- routes -------------------------------------------------------------------

    def route_circuits(self) -> None:
        """One circuit per AUV: an open route from the depot through its present nodes.

        .. math::

            \\mathrm{circuit}\\big(\\{(i, j, x_{ij})\\} \\cup \\{(i, i, \\lnot p_i)\\}
            \\cup \\{(0, 0, \\mathit{idle})\\}\\big)

        Arcs ``i -> 0`` end the route.  An AUV whose nodes are all optional is
        idle (the depot's self-loop) exactly when none is present:
        ``idle => not p_i`` and ``idle or OR_i p_i``.
        """
        m = self.model
        for v in self.vars.auvs.values():
            arcs: list[tuple[int, int, cp_model.LiteralT]] = [
                (t, h, lit) for (t, h), lit in v.arcs.items()
            ]
            for i, lit in v.present.items():
                arcs.append((i, i, ~lit))
            if v.idle is not None:
                arcs.append((0, 0, v.idle))
                for lit in v.present.values():
                    m.add_implication(v.idle, ~lit)
                m.add_bool_or([v.idle, *v.present.values()])
            m.add_circuit(arcs)

    def visit_assignment(self) -> None:
        """Every visit group is performed by exactly one AUV.

        .. math:: \\sum_{a \\in A(g)} p_{a,g} = 1

        (a group allowed to one AUV is a mandatory node of its route).
        """
        for members in self.network.groups.values():
            lits = [
                self.vars.auvs[a].present[i] for a, i in members if i in self.vars.auvs[a].present
            ]
            if len(lits) == len(members) and lits:
                self.model.add_exactly_one(lits)

    def absent_nodes(self) -> None:
        """An absent node takes fixed values (no symmetric garbage, complete hints).

        .. math::

            [\\lnot p_i]\\; s_i = 0,\\; E_i = \\underline{E}_i,\\; I_i = \\underline{I}_i,
            \\; S_i = \\underline{S}_i,\\; d_i = \\underline{d}_i,\\; \\text{sends} = 0,
            \\; \\mathit{inspected}_i = 0
        """
        m = self.model
        for v in self.vars.auvs.values():
            for i, lit in v.present.items():
                off = ~lit
                m.add(v.start[i] == 0).only_enforce_if(off)
                for table in (v.energy, v.image, v.sample, v.duration):
                    var = table.get(i)
                    if var is not None and not _is_constant(var):
                        m.add(var == var.proto.domain[0]).only_enforce_if(off)
                if i in v.send_image:
                    m.add_implication(off, ~v.send_image[i])
                    m.add_implication(off, ~v.send_sample[i])
                if i in v.inspected:
                    m.add_implication(off, ~v.inspected[i])

    def copy_order(self) -> None:
        """Copies of one dock (and of the TC) are used in copy order.

        .. math:: p_{c+1} \\Rightarrow p_c, \\qquad [p_{c+1}]\\; s_{c+1} \\ge e_c + sep
        """
        m = self.model
        sep = self.network.sep
        for v in self.vars.auvs.values():
            chains = [*v.network.docks.values(), v.network.tcs]
            for chain in chains:
                for a, b in itertools.pairwise(chain):
                    m.add_implication(v.present[b], v.present[a])
                    m.add(v.start[b] >= v.end(a) + sep).only_enforce_if(v.present[b])

    # -- quantities along the routes -------------------------------------------------

    def time_propagation(self) -> None:
        """Start times along the arcs; a dock copy's duration is set by its arc in.

        .. math::

            [x_{ij}]\\; s_j \\ge e_i + \\mathit{lag}_{ij}, \\qquad
            [x_{ij}]\\; d_j = \\lceil \\mathrm{refuel}(w_i, j) \\rceil + sep
            + \\lceil \\mathrm{undock} \\rceil \\;(j \\text{ a dock copy})

        ``lag_ij`` is ``sep + ceil(nav(w_i, w_j)) + sep`` when the waypoints
        differ and ``j`` is not a dock copy, ``sep`` otherwise (one ``sep``
        less from the depot, whose end is time 0); into a dock copy that
        sails first (:meth:`~cpfleet.planning.instance.PlanningInstance.refuel_sails_first`)
        the navigation is in the lag and the refuel is from the dock itself.
        """
        m = self.model
        for v in self.vars.auvs.values():
            net = v.network
            for arc in net.arcs:
                if arc.head == 0:
                    continue
                x = v.arcs[(arc.tail, arc.head)]
                m.add(v.start[arc.head] >= v.end(arc.tail) + arc.lag).only_enforce_if(x)
                if net.nodes[arc.head].kind is NodeKind.DOCK:
                    m.add(v.duration[arc.head] == arc.dock_duration).only_enforce_if(x)

    def energy_propagation(self) -> None:
        """Battery along the arcs, with the planners' margin on every inequality.

        Into a visit or TC copy ``j`` (``c_ij`` the navigation's drain, ``u_j``
        the visit's drain, ``n_j`` the sends):

        .. math::

            [x_{ij}]\\; E_j = E_i - c_{ij} - u_j - \\mathit{send}\\cdot n_j, \\qquad
            [x_{ij}]\\; E_i \\ge d_{ij}\\,\\mathit{rate} + \\mathit{reserve} + m
            \\text{ (with a navigation)}

        and ``E_j >= required_j + m - u_j`` is the visit's domain.  Into a dock
        copy (refuel from ``w_i``, then undock; ``E_j = capacity - undock``):

        .. math:: [x_{ij}]\\; d(w_i, j)\\,\\mathit{rate} + m \\le E_i \\le
                  \\mathit{threshold}\\cdot\\mathit{capacity} - m

        or, when the refuel sails to the dock first (``d(w_i, j) rate`` above
        the threshold), ``d(w_i, j) rate + reserve + m <= E_i <= threshold *
        capacity + d(w_i, j) rate - m``.

        At a TC copy the image send (first) needs ``E_arrive >= 10 + m``, the
        sample send ``E_arrive - send * si >= 2 + m``:

        .. math:: [si_j]\\; E_j + \\mathit{send}\\cdot n_j \\ge 10 + m, \\qquad
                  [ss_j]\\; E_j + \\mathit{send}\\cdot ss_j \\ge 2 + m
        """
        m = self.model
        g = self.gate("energy")
        for v in self.vars.auvs.values():
            net = v.network
            for arc in net.arcs:
                if arc.head == 0:
                    continue
                x = [v.arcs[(arc.tail, arc.head)], *g]
                head = net.nodes[arc.head]
                e_i = v.energy_expr(arc.tail)
                if head.kind is NodeKind.DOCK:
                    m.add(e_i >= arc.min_leave).only_enforce_if(x)
                    assert arc.max_leave is not None
                    m.add(e_i <= arc.max_leave).only_enforce_if(x)
                    continue
                if arc.navigates:
                    m.add(e_i >= arc.min_leave).only_enforce_if(x)
                if head.kind is NodeKind.VISIT:
                    m.add(v.energy[arc.head] == e_i - arc.drain - head.energy_used).only_enforce_if(
                        x
                    )
                else:
                    m.add(
                        v.energy[arc.head] == e_i - arc.drain - net.send_drain * v.sends(arc.head)
                    ).only_enforce_if(x)
            for i in net.tcs:
                si, ss = v.send_image[i], v.send_sample[i]
                m.add(
                    v.energy[i] + net.send_drain * v.sends(i) >= net.send_image_floor
                ).only_enforce_if([si, *g])
                m.add(v.energy[i] + net.send_drain * ss >= net.send_sample_floor).only_enforce_if(
                    [ss, *g]
                )

    def storage_propagation(self) -> None:
        """Image and sample stores along the arcs (shown for images).

        .. math::

            [x_{ij}]\\; I_j = I_i + \\mathit{units}_j \\;(\\text{visit}), \\qquad
            [x_{ij}]\\; I_j = I_i \\;(\\text{dock copy}), \\qquad
            0 \\le I_j \\le \\mathit{capacity}

        and at a TC copy ``j``, sending only a full store and emptying it:

        .. math::

            [x_{ij}, si_j]\\; I_i = \\mathit{capacity}, \\qquad [si_j]\\; I_j = 0, \\qquad
            [x_{ij}, \\lnot si_j]\\; I_j = I_i
        """
        m = self.model
        g = self.gate("storage")
        for v in self.vars.auvs.values():
            net = v.network
            stores = []
            if net.track_image:
                stores.append((v.image, v.image_expr, v.send_image, net.image_capacity, "image"))
            if net.track_sample:
                stores.append(
                    (v.sample, v.sample_expr, v.send_sample, net.sample_capacity, "sample")
                )
            for level, level_expr, send, capacity, kind in stores:
                for arc in net.arcs:
                    if arc.head == 0:
                        continue
                    x = v.arcs[(arc.tail, arc.head)]
                    head = net.nodes[arc.head]
                    before = level_expr(arc.tail)
                    after = level[arc.head]
                    if head.kind is NodeKind.VISIT:
                        units = head.image_units if kind == "image" else head.sample_units
                        m.add(after == before + units).only_enforce_if([x, *g])
                    elif head.kind is NodeKind.DOCK:
                        m.add(after == before).only_enforce_if([x, *g])
                    else:
                        s = send[arc.head]
                        m.add(before == capacity).only_enforce_if([x, s, *g])
                        m.add(after == before).only_enforce_if([x, ~s, *g])
                for i in net.tcs:
                    m.add(level[i] == 0).only_enforce_if([send[i], *g])

    def inspection(self) -> None:
        """Exploring needs ``rexrov_point_inspected``: the AUV navigated into the waypoint.

        For nodes at waypoints with an exploring visit, ``inspected_j`` may hold
        only if the AUV navigated into ``w_j`` (and has not left it since):

        .. math::

            [x_{ij}]\\; \\lnot\\mathit{ins}_j \\text{ (arrival without navigation)},
            \\qquad [x_{ij}, \\mathit{ins}_j]\\; \\mathit{ins}_i \\text{ (no move)},
            \\qquad [x_{ij}]\\; \\mathit{ins}_i \\text{ (j explores at } w_i)

        This is per AUV and so a little stricter than the domain, where
        another AUV's navigation, or one of this AUV's earlier in the route,
        also counts.
        """
        m = self.model
        g = self.gate("inspection")
        for v in self.vars.auvs.values():
            net = v.network
            for arc in net.arcs:
                if arc.head == 0:
                    continue
                x = v.arcs[(arc.tail, arc.head)]
                ins_j = v.inspected.get(arc.head)
                ins_i = v.inspected.get(arc.tail)
                if arc.needs_inspected:
                    if ins_i is None:
                        m.add_bool_or([~x]).only_enforce_if(g)
                    else:
                        m.add_implication(x, ins_i).only_enforce_if(g)
                if ins_j is None:
                    continue
                if arc.inspection is Inspection.CLEARS:
                    m.add_implication(x, ~ins_j).only_enforce_if(g)
                elif arc.inspection is Inspection.KEEPS:
                    if ins_i is None:
                        m.add_implication(x, ~ins_j).only_enforce_if(g)
                    else:
                        m.add_bool_or([~x, ~ins_j, ins_i]).only_enforce_if(g)

    def transmissions(self) -> None:
        """A TC copy is on the route exactly when it sends something; the data goal.

        .. math::

            si_c \\Rightarrow p_c, \\quad ss_c \\Rightarrow p_c, \\quad
            p_c \\Rightarrow si_c \\lor ss_c, \\qquad
            \\bigvee_{a, c} (si_{a,c} \\lor ss_{a,c}) \\text{ when a data goal exists}
        """
        m = self.model
        sends: list[IntVar] = []
        for v in self.vars.auvs.values():
            for i in v.network.tcs:
                si, ss, p = v.send_image[i], v.send_sample[i], v.present[i]
                m.add_implication(si, p)
                m.add_implication(ss, p)
                m.add_bool_or([~p, si, ss])
                sends += [si, ss]
        if self.network.needs_transmission:
            m.add_bool_or(sends).only_enforce_if(self.gate("data"))

    # -- shared resources ---------------------------------------------------------------

    def channel_no_overlap(self) -> None:
        """The TC channel carries one send at a time (with the separation).

        .. math:: \\mathrm{noOverlap}\\big([s_c, s_c + n_c\\,(\\mathit{send} + sep))\\big)
        """
        intervals = [iv for v in self.vars.auvs.values() for iv in v.channel.values()]
        if len(intervals) > 1:
            self.model.add_no_overlap(intervals)

    def vehicle_no_overlap(self) -> None:
        """Redundant: one AUV performs one node at a time.

        .. math:: \\mathrm{noOverlap}\\big([s_i, e_i + sep)\\big) \\text{ per AUV}

        Implied by the time propagation; it strengthens propagation and enables
        CP-SAT's scheduling neighbourhoods.
        """
        for v in self.vars.auvs.values():
            if len(v.intervals) > 1:
                self.model.add_no_overlap(list(v.intervals.values()))

    def asv_circuit(self) -> None:
        """The ASV serves every present dock copy once, in one open path from its start.

        .. math::

            \\mathrm{circuit}\\big(\\{(p, q, y_{pq})\\} \\cup \\{(k, k, \\lnot p_k)\\}
            \\cup \\{(0, 0, \\mathit{idle})\\}\\big), \\qquad
            \\mathit{idle} \\Leftrightarrow \\textstyle\\bigwedge_k \\lnot p_k

        reusing the dock copies' presence literals.
        """
        asv, net = self.vars.asv, self.network.asv
        if asv is None or net is None:
            return
        m = self.model
        assert asv.idle is not None
        arcs: list[tuple[int, int, cp_model.LiteralT]] = [
            (t, h, lit) for (t, h), lit in asv.arcs.items()
        ]
        presents = []
        for k, (auv, i) in enumerate(net.copies, start=1):
            p = self.vars.auvs[auv].present[i]
            presents.append(p)
            arcs.append((k, k, ~p))
            m.add_implication(asv.idle, ~p)
        arcs.append((0, 0, asv.idle))
        m.add_bool_or([asv.idle, *presents])
        m.add_circuit(arcs)

    def asv_timing(self) -> None:
        """The ASV sails to the dock before each refuel and leaves only after the last one.

        For an ASV arc ``p -> q`` (``r_p = e_p - sep - ceil(undock)``, the end of
        refuel ``p``):

        .. math::

            [y_{pq}]\\; s_q \\ge r_p + sep + \\sum_{\\mathrm{legs}} (\\lceil \\mathrm{leg}
            \\rceil + sep), \\qquad [y_{0q}]\\; s_q \\ge \\sum_{\\mathrm{legs}}
            (\\lceil \\mathrm{leg} \\rceil + sep)

        with one leg ``dock_p -> dock_q``, or the redeploy round trip when both
        refuels are at one dock.  This also makes the AUV wait for the ASV and
        serialises the refuels.
        """
        asv, net = self.vars.asv, self.network.asv
        if asv is None or net is None:
            return
        m = self.model
        g = self.gate("asv")
        sep = self.network.sep
        undock = self._undock_ticks()
        for arc in net.arcs:
            if arc.head == 0:
                continue
            y = asv.arcs[(arc.tail, arc.head)]
            aq, iq = net.copies[arc.head - 1]
            s_q = self.vars.auvs[aq].start[iq]
            if arc.tail == 0:
                m.add(s_q >= arc.lag).only_enforce_if([y, *g])
            else:
                ap, ip = net.copies[arc.tail - 1]
                vp = self.vars.auvs[ap]
                refuel_end = vp.end(ip) - sep - undock
                m.add(s_q >= refuel_end + arc.lag).only_enforce_if([y, *g])

    def dock_no_overlap(self) -> None:
        """At one dock the next refuel starts after the previous AUV's undock ended.

        ``rexrov_dock_at`` is a fact of the dock, so two AUVs must not be docked
        at once:

        .. math:: \\mathrm{noOverlap}\\big([s_k, e_k + sep)\\big) \\text{ over the copies
                  of dock } d \\text{ of all AUVs}
        """
        by_dock: dict[str, list[cp_model.IntervalVar]] = {}
        for v in self.vars.auvs.values():
            for d, idx in v.network.docks.items():
                by_dock.setdefault(d, []).extend(v.intervals[i] for i in idx)
        for intervals in by_dock.values():
            if len(intervals) > 1:
                self.model.add_no_overlap(intervals)

    # -- makespan -----------------------------------------------------------------------

    def makespan_definition(self) -> None:
        """The makespan is the end of the last action of any AUV.

        .. math:: [p_i]\\; \\mathit{makespan} \\ge e_i

        (the ASV's navigations end before the refuels they serve).
        """
        m = self.model
        mk = self.vars.makespan
        for v in self.vars.auvs.values():
            for i in v.start:
                m.add(mk >= v.end(i)).only_enforce_if(v.when(i))

    # -- helpers ----------------------------------------------------------------------

    def _undock_ticks(self) -> int:
        from cpfleet.solvers.ortools.network import ticks_up

        return ticks_up(self.network.instance.undock_duration())


def _is_constant(var: IntVar) -> bool:
    dom: Sequence[int] = var.proto.domain
    return len(dom) == 2 and dom[0] == dom[1]
