"""Reasons why a mission cannot be planned, found before (or instead of) searching.

:func:`diagnose` runs cheap, *sound* tests: each finding marked ``definite``
proves that no plan exists within cpfleet's route model (visits, refuels,
transmissions), so a solver need not run.

* a visit group no AUV can perform (capability, ``rexrov_can_act``, undefined
  capture fluent): :attr:`PlanningInstance.unassignable`;
* a visit group whose waypoint no capable AUV has a path to: no chain of
  legs of the distance table (and of refuels, which carry an AUV to its dock)
  leads from its start there (kind ``"no_path"``);
* a visit group no capable AUV can reach with its battery: neither from its
  start with its initial energy nor from any dock it can refuel at with a full
  battery, with

  .. math:: e \\ge d \\cdot rate + reserve + m, \\qquad
            e - d \\cdot rate \\ge e_{required} + m

  (definite under the domain when the distance table is its own metric
  closure, or else when no walk of navigations from the start or a dock gets
  there with the energy any of its actions needs: :func:`unreachable_by_walks`,
  whose docks are those some walk from the start or such a dock enters the
  refuel window of).  Where some dock lies beyond a full battery's leg from
  every start and other dock, a visit a full battery reaches from that dock
  alone is proven out of reach the same way;

* an AUV that has goals only it can do but can neither do them from its start
  nor reach any refuel (the refuel window ``d * rate <= e <= threshold * C``
  needs the energy burnt down first, which is checked only as far as the
  start's own dock);
* an AUV *stranded* at its start: it cannot take any first step of a route.
  Its energy is above the refuel bound (or no refuel is possible from there)
  and too low to reach and perform any visit it could do, and it cannot
  transmit there and then, nor refuel after one pure navigation (which burns
  energy down to the refuel bound).  A cpfleet route navigates only into a
  visit, a send or a refuel, so such an AUV can do nothing, and only the other
  AUVs count for its goals (a replanning state with a high observed
  consumption rate can be such a state).  Under the domain an AUV that can
  still navigate may sail on first; the finding is definite only when no
  walk of navigations helps either (:func:`stranded_for_good`: the most
  energy it can arrive anywhere with reaches no refuel window and no action
  of any visit it could perform);
* more image (or sample) goals than the fleet can take when no AUV can refuel
  after a send, a target goal counting as an image (its identification stores
  one; :func:`_stores_findings`): before its first send an AUV takes no more
  than its empty store holds, and after it only what lies within its
  battery's reach of the TC;
* a data goal without a transmission centre the AUVs may act at, or with no
  AUV able to fill a store exactly (a send needs a full store), counting the
  data every goal it can perform would add and the extra takes it can make
  where those goals are (definite only when it can take data nowhere);
* no ASV (or no dock) while the fleet's energy cannot cover the least energy
  the goals need: ``sum_a e0_a < sum_g min_a energy_used(g) + sum_w min_{a,u} d(u, w) rate_a``
  (every goal waypoint no AUV starts at is entered by a navigation).

Reporting
---------
Many visit groups often fail for one cause (every battery empty strands every
AUV, whatever the goal).  :attr:`Diagnosis.reason` therefore gives one line
per distinct cause, naming how many visit groups it concerns and the first
few, and is capped at :data:`REASON_LIMIT` characters;
:attr:`Diagnosis.findings` keeps every finding (``cpfleet.solve`` puts them in
:attr:`cpfleet.result.Result.findings` and its JSON report).
"""

from __future__ import annotations

import heapq
import math
from dataclasses import dataclass, field
from fractions import Fraction
from typing import Any

import numpy as np

from cpfleet.mission import Capability, GoalKind
from cpfleet.planning.instance import ENERGY_MARGIN, PlanningInstance, VisitGroup
from cpfleet.vocabulary import to_fraction

__all__ = [
    "REASON_LIMIT",
    "Diagnosis",
    "Finding",
    "battery_reach",
    "burn_refuel",
    "can_move",
    "diagnose",
    "fill_gain",
    "navigation_gain",
    "reachable_waypoints",
    "shortcut",
    "stranded_for_good",
    "stranded_reason",
    "unreachable_by_walks",
]

#: Most characters of :attr:`Diagnosis.reason` (the full list is :attr:`Diagnosis.findings`).
REASON_LIMIT = 1200

#: Visit groups a grouped line of :attr:`Diagnosis.reason` names before "and N more".
_NAMED_GROUPS = 3

_SUBJECT = "{subject}"


@dataclass(frozen=True, slots=True)
class Finding:
    """One reason found by :func:`diagnose`.

    Attributes
    ----------
    kind
        A short tag (``"unassignable"``, ``"no_path"``, ``"unreachable"``,
        ``"stranded"``, ``"data"``, ``"energy"``).
    message
        A sentence naming the goal, vehicle and numbers.
    definite
        Whether the finding proves the mission has no plan.
    groups
        Visit groups concerned.
    template, subject, cause
        How findings of one cause are grouped: ``message`` is ``template``
        with ``{subject}`` replaced by ``subject`` (the visit group), then
        ``": "`` and ``cause``.  Findings with equal ``kind``, ``template``
        and ``cause`` share one line of :attr:`Diagnosis.reason`.  Empty for
        a finding that is not grouped.
    """

    kind: str
    message: str
    definite: bool = True
    groups: tuple[int, ...] = ()
    template: str = ""
    subject: str = ""
    cause: str = ""

    @classmethod
    def about(
        cls,
        kind: str,
        template: str,
        subject: str,
        cause: str,
        groups: tuple[int, ...],
        definite: bool = True,
    ) -> Finding:
        """A groupable finding: ``template`` (with ``{subject}``) about ``subject``, ``cause``."""
        message = f"{template.replace(_SUBJECT, subject)}: {cause}"
        return cls(kind, message, definite, groups, template, subject, cause)

    def to_dict(self) -> dict[str, Any]:
        """A JSON-ready record: kind, message, definite, groups."""
        return {
            "kind": self.kind,
            "message": self.message,
            "definite": self.definite,
            "groups": list(self.groups),
        }


@dataclass(frozen=True)
class Diagnosis:
    """The findings about a mission."""

    findings: tuple[Finding, ...] = field(default=())

    @property
    def infeasible(self) -> bool:
        """Whether some finding proves the mission infeasible."""
        return any(f.definite for f in self.findings)

    @property
    def reason(self) -> str | None:
        """The definite findings, one line per distinct cause (``None`` when there is none).

        Findings of one cause (equal kind, template and cause) share a line
        that counts the visit groups and names the first few; a cause shown
        on an earlier line is not repeated.  The text is capped at
        :data:`REASON_LIMIT` characters, ending with how many lines and
        findings were left out (:attr:`findings` has them all).
        """
        definite = [f for f in self.findings if f.definite]
        if not definite:
            return None
        order: list[tuple[str, str, str]] = []
        grouped: dict[tuple[str, str, str], list[Finding]] = {}
        for f in definite:
            key = (f.kind, f.template, f.cause) if f.template else (f.kind, f.message, "")
            if key not in grouped:
                order.append(key)
                grouped[key] = []
            grouped[key].append(f)
        lines: list[str] = []
        shown: set[str] = set()
        for key in order:
            same = grouped[key]
            first = same[0]
            if not first.template:
                lines.append(first.message)
                continue
            head = first.template.replace(_SUBJECT, _subjects([f.subject for f in same]))
            cause = "the cause given above" if first.cause in shown else first.cause
            shown.add(first.cause)
            lines.append(f"{head}: {cause}")
        return _capped(lines, len(definite))


def _subjects(names: list[str]) -> str:
    """``ob_1[explore]``, or ``3 visit groups (a, b and c)``, or ``12 ... (a, b, c and 9 more)``."""
    if len(names) == 1:
        return names[0]
    if len(names) <= _NAMED_GROUPS + 1:
        listed = f"{', '.join(names[:-1])} and {names[-1]}"
    else:
        listed = f"{', '.join(names[:_NAMED_GROUPS])} and {len(names) - _NAMED_GROUPS} more"
    return f"any of {len(names)} visit groups ({listed})"


def _capped(lines: list[str], findings: int) -> str:
    """``lines`` joined by newlines, at most :data:`REASON_LIMIT` characters in all."""
    text = "\n".join(lines)
    if len(text) <= REASON_LIMIT:
        return text
    kept: list[str] = []
    size = 0
    budget = REASON_LIMIT - 120  # room for the closing note
    for line in lines:
        if size + len(line) + 1 > budget:
            if not kept:
                kept.append(line[: max(budget - 3, 0)].rstrip() + "...")
            break
        kept.append(line)
        size += len(line) + 1
    left = len(lines) - len(kept)
    note = f"... and {left} more cause{'s' if left != 1 else ''}" if left else "... (shortened)"
    return "\n".join(kept) + f'\n{note} (all {findings} findings: the report\'s "findings")'


#: How :func:`stranded_reason` ends for an AUV that can still navigate.
_MAY_SAIL_FIRST = ", but a plan that begins with several navigations may exist"


def stranded_reason(instance: PlanningInstance, auv: str) -> str | None:
    """Why ``auv`` cannot take any first step of a route (``None`` when it can).

    The first step of a route is one of: a refuel from the start, which needs
    ``d(start, dock) * rate + m <= e0 <= threshold * capacity - m``; a visit
    of a group the AUV can do, reached by a navigation
    (``e0 >= d * rate + reserve + m`` and ``e0 - d * rate >= energy_required + m``)
    or at the start itself (no exploration there: the start is not
    inspected); or a transmission of a store that is full at the start.
    """
    mission = instance.mission
    v = mission.auv(auv)
    assert v.initial_energy is not None
    e0 = to_fraction(v.initial_energy)
    m = ENERGY_MARGIN
    start = v.start
    dock = instance.refuel_dock(auv, start)
    top = (
        instance.refuel_start_max_energy(auv, start, dock)
        if dock is not None
        else instance.refuel_max_energy(auv)
    )
    if dock is not None and instance.refuel_min_energy(auv, start, dock) + m <= e0 <= top - m:
        return None
    if burn_refuel(instance, auv) is not None:
        return None
    best_need: tuple[Fraction, str] | None = None

    def arrive(wp: str, required: Fraction) -> Fraction | None:
        """Least energy at the start that reaches ``wp`` with ``required`` left."""
        if wp == start:
            return required + m
        if not instance.can_navigate(auv, start, wp):
            return None
        return max(
            instance.nav_min_energy(auv, start, wp) + m,
            instance.nav_energy(auv, start, wp) + required + m,
        )

    for option in instance.options.get(auv, ()):
        if option.waypoint == start and option.must_navigate_in:
            continue
        need = arrive(option.waypoint, option.energy_required)
        if need is None:
            continue
        if e0 >= need:
            return None
        if best_need is None or (need, option.group.name) < best_need:
            best_need = (need, option.group.name)
    tc = instance.transmission_centre
    full_i = v.initial_image_data == v.image_capacity
    full_s = v.initial_sample_data == v.sample_capacity
    if tc is not None and instance.can_transmit(auv):
        for image, sample in ((True, False), (False, True)):
            if (image and not full_i) or (sample and not full_s):
                continue
            required, _ = instance.transmit_energy(auv, image, sample)
            need = arrive(tc, required)
            if need is not None and e0 >= need:
                return None
    if dock is None:
        refuel = f"cannot refuel from {start}"
    elif e0 > top - m:
        sail = (
            f" plus the {float(instance.nav_energy(auv, start, dock)):.4g} sailing to {dock} drains"
            if instance.refuel_sails_first(auv, start, dock)
            else ""
        )
        refuel = (
            f"is above the refuel bound {float(top):.4g} ({mission.constants.refuel_threshold:g} "
            f"of its capacity{sail})"
        )
    else:
        refuel = (
            f"is too little to reach the dock {dock} "
            f"({float(instance.refuel_min_energy(auv, start, dock)):.4g})"
        )
    nearest = (
        f"; the cheapest visit, {best_need[1]}, needs {float(best_need[0]):.4g} when leaving"
        if best_need is not None
        else ""
    )
    if can_move(instance, auv):
        return (
            f"{auv} is stranded at {start} with energy {float(e0):.4g}, which {refuel}, and it "
            f"can reach no visit it could perform{nearest}, nor a refuel after one pure "
            "navigation; cpfleet's routes navigate only into a visit, a send or a refuel, so "
            f"they have no first step{_MAY_SAIL_FIRST}"
        )
    return (
        f"{auv} is stranded at {start} with energy {float(e0):.4g}, which {refuel}, and it "
        f"can reach no visit it could perform{nearest} nor navigate anywhere: it can take no "
        "action at all"
    )


def burn_refuel(instance: PlanningInstance, auv: str) -> str | None:
    """A waypoint ``w`` that ``auv`` may navigate to from its start and refuel from.

    ``e0 >= d(start, w) * rate + reserve + m`` and ``e = e0 - d(start, w) *
    rate`` within the refuel window of ``w``: the first steps of a route that
    burns the energy above the refuel bound (``None`` when there is none).
    """
    v = instance.mission.auv(auv)
    assert v.initial_energy is not None
    e0 = to_fraction(v.initial_energy)
    m = ENERGY_MARGIN
    start = v.start
    for w in instance.mission.waypoint_names:
        if w == start or not instance.can_navigate(auv, start, w):
            continue
        if e0 < instance.nav_min_energy(auv, start, w) + m:
            continue
        dock = instance.refuel_dock(auv, w)
        if dock is None:
            continue
        e = e0 - instance.nav_energy(auv, start, w)
        low = instance.refuel_min_energy(auv, w, dock) + m
        if low <= e <= instance.refuel_start_max_energy(auv, w, dock) - m:
            return w
    return None


def shortcut(instance: PlanningInstance) -> str | None:
    """A pair of waypoints a chain of legs joins better than a leg (``None``: none).

    ``None`` means the distance table is its own metric closure ``d = d*``:
    every pair joined by some chain has a leg, and none is longer than a
    chain, so a navigation through other waypoints never saves energy or time.
    """
    memo = instance._memo
    key = ("shortcut",)
    if key in memo:
        cached = memo[key]
        assert cached is None or isinstance(cached, str)
        return cached
    names = list(instance.mission.waypoint_names)
    legs = instance.leg_lengths
    closure = instance.distance_closure
    reason: str | None = None
    shorter = np.argwhere(closure < legs - 1e-9)
    if len(shorter):
        i, j = (int(x) for x in shorter[0])
        if math.isfinite(legs[i, j]):
            reason = (
                f"the leg {names[i]} -> {names[j]} ({legs[i, j]:.6g} m) is longer than a chain "
                f"of legs ({closure[i, j]:.6g} m)"
            )
        else:
            reason = f"{names[j]} is reached from {names[i]} only through other waypoints"
    memo[key] = reason
    return reason


def navigation_gain(instance: PlanningInstance) -> str | None:
    """Why a plan with pure navigations between steps may beat every plan without.

    CP-SAT's route model has no pure navigations (the heuristic's routes have
    one before a refuel, and one between refuels in a row), so its optimum,
    bound and infeasibility proofs hold under the domain only when such
    navigations cannot help.  They cannot when

    * the distance table is its own metric closure ``d = d*`` (every pair has
      a leg, none longer than a chain through other waypoints), so no
      navigation shortens a leg or reaches a waypoint a leg does not;
    * and, when an AUV may refuel, it refuels at one dock only and no leg
      between waypoints it may act at needs more than its refuel bound
      ``d * rate + reserve <= threshold * capacity - m``: an AUV above the
      bound can always go on, so it never needs to burn energy into the
      window, and sailing elsewhere first cannot choose a better dock.

    Returns ``None`` when both hold, otherwise the first condition that fails.
    """
    memo = instance._memo
    key = ("navigation_gain",)
    if key in memo:
        cached = memo[key]
        assert cached is None or isinstance(cached, str)
        return cached
    mission = instance.mission
    names = list(mission.waypoint_names)
    legs = instance.leg_lengths
    reason = shortcut(instance)
    for vehicle in instance.auvs if reason is None else ():
        a = vehicle.name
        docks = {d for w in names if (d := instance.refuel_dock(a, w)) is not None}
        if not docks:
            continue
        if len(docks) > 1:
            reason = f"{a} may refuel at {len(docks)} docks"
            break
        acts = [i for i, w in enumerate(names) if mission.may_act(a, w)]
        sub = legs[np.ix_(acts, acts)]
        longest = float(np.max(sub[np.isfinite(sub)], initial=0.0))
        rate = to_fraction(vehicle.consumption_rate)
        need = to_fraction(longest) * rate + instance.nav_reserve(a)
        top = instance.refuel_max_energy(a) - ENERGY_MARGIN
        if need > top:
            reason = (
                f"{a}'s longest leg needs {float(need):.4g} energy, above its refuel bound "
                f"{float(top + ENERGY_MARGIN):.4g}"
            )
            break
    memo[key] = reason
    return reason


def fill_gain(instance: PlanningInstance) -> str | None:
    """Why a plan that tops a store up with extra takes (a fill) may beat every plan without.

    CP-SAT's route model sends a store only when the visits have filled it,
    so its optimum, bound and infeasibility proofs hold under the domain only
    when fills cannot help: no AUV that may act at the TC can take images or
    samples anywhere it may act, or the mission has no data goal and no store
    of an AUV can fill even with every visit it may make (no send is ever
    needed, and a send only adds time).

    Returns ``None`` when fills cannot help, otherwise a sentence naming an
    AUV and a waypoint where one may fill.
    """
    mission = instance.mission
    senders = [a.name for a in instance.auvs if instance.can_transmit(a.name)]
    if not instance.needs_transmission:
        forced = []
        for a in senders:
            v = mission.auv(a)
            options = [o for g in instance.groups if (o := instance.option(a, g.index)) is not None]
            images = v.initial_image_data + sum(o.image_units for o in options)
            samples = v.initial_sample_data + sum(o.sample_units for o in options)
            if images > v.image_capacity or samples > v.sample_capacity:
                forced.append(a)
        senders = forced
    for a in senders:
        for ob in mission.observation_points:
            if instance.can_fill(a, ob.waypoint):
                return (
                    f"{a} may top a store up with extra takes at {ob.waypoint} and send it "
                    "before the visits fill it"
                )
    return None


def can_move(instance: PlanningInstance, auv: str) -> bool:
    """Whether ``auv`` can start some navigation from its start with its initial energy.

    ``e0 >= d(start, w) * rate + reserve + m`` for some waypoint ``w`` it may
    navigate to.  A stranded AUV (:func:`stranded_reason`) that can move is
    stranded in cpfleet's route model only: under the domain it may navigate
    first, burning energy into a refuel window or getting within reach of a
    visit, so its findings do not prove the mission infeasible.
    """
    v = instance.mission.auv(auv)
    assert v.initial_energy is not None
    e0 = to_fraction(v.initial_energy)
    start = v.start
    return any(
        w != start
        and instance.can_navigate(auv, start, w)
        and e0 >= instance.nav_min_energy(auv, start, w) + ENERGY_MARGIN
        for w in instance.mission.waypoint_names
    )


def battery_reach(instance: PlanningInstance, auv: str) -> dict[str, Fraction]:
    """The most energy ``auv`` can have at each waypoint it can sail to without a refuel.

    The domain's ``rexrov_navigate u -> w`` needs ``e >= d(u, w) * rate +
    reserve`` at its start and leaves ``e - d(u, w) * rate``; the AUV's start
    keeps its initial energy.  Dijkstra's algorithm, largest energy first:

    .. math:: E(w) = \\max_{u:\\ E(u) \\ge d(u, w)\\,rate + reserve - m} E(u) - d(u, w)\\,rate

    over the legs it may take (:meth:`~PlanningInstance.can_navigate`; ``m``
    the float margin, given to the AUV).  Only a refuel raises the energy,
    the other actions drain it where the AUV is, and more energy never closes
    a leg, so no sequence of actions without a refuel arrives anywhere with
    more than ``E``.  Waypoints it cannot sail to are left out.
    """
    memo = instance._memo
    key = ("battery_reach", auv)
    cached = memo.get(key)
    if cached is not None:
        assert isinstance(cached, dict)
        return cached
    v = instance.mission.auv(auv)
    assert v.initial_energy is not None
    best = _walk_reach(instance, auv, {v.start: to_fraction(v.initial_energy)})
    memo[key] = best
    return best


def _walk_reach(
    instance: PlanningInstance, auv: str, origins: dict[str, Fraction]
) -> dict[str, Fraction]:
    """:func:`battery_reach` from ``origins`` (waypoint: energy there) instead of the start."""
    best: dict[str, Fraction] = dict(origins)
    heap: list[tuple[Fraction, str]] = [(-e, w) for w, e in origins.items()]
    heapq.heapify(heap)
    done: set[str] = set()
    while heap:
        negative, u = heapq.heappop(heap)
        if u in done:
            continue
        done.add(u)
        e = -negative
        for w in instance.mission.waypoint_names:
            if w == u or w in done:
                continue
            left = _after_leg(instance, auv, u, w, e)
            if left is not None and (w not in best or left > best[w]):
                best[w] = left
                heapq.heappush(heap, (-left, w))
    return best


def _after_leg(
    instance: PlanningInstance, auv: str, u: str, w: str, e: Fraction
) -> Fraction | None:
    """The energy the domain's ``rexrov_navigate u -> w`` leaves ``auv`` from ``e``:
    ``e - d(u, w) * rate`` when it may take the leg and ``e >= d(u, w) * rate +
    reserve - m`` (the float margin ``m`` given to the AUV), else ``None``."""
    if not instance.can_navigate(auv, u, w):
        return None
    drain = instance.nav_energy(auv, u, w)
    key = ("domain_reserve",)
    reserve = instance._memo.get(key)
    if reserve is None:
        reserve = instance._memo[key] = to_fraction(instance.mission.constants.navigation_reserve)
    assert isinstance(reserve, Fraction)
    if e < drain + reserve - ENERGY_MARGIN:
        return None
    return e - drain


def _refuel_gaps(
    instance: PlanningInstance, auv: str, reach: dict[str, Fraction]
) -> list[tuple[Fraction, str, str]]:
    """``(d(w, k) * rate - E(w), w, k)`` for every waypoint ``w`` of ``reach`` (``E``)
    whose dock ``k`` has a refuel window at all: the energy ``reach`` lacks to
    start that refuel, at most the float margin where it may start."""
    mission = instance.mission
    if mission.asv is None:
        return []
    top = instance.refuel_max_energy(auv)
    gaps: list[tuple[Fraction, str, str]] = []
    for w, e in reach.items():
        dock = mission.refuel_dock(w)
        if dock is None or not mission.may_act(auv, dock) or not mission.has_distance(w, dock):
            continue
        low = instance.nav_energy(auv, w, dock)  # the refuel sails there: d(w, k) * rate
        if low - ENERGY_MARGIN <= top:  # else an empty window
            gaps.append((low - e, w, dock))
    return gaps


def _may_refuel(instance: PlanningInstance, auv: str, reach: dict[str, Fraction]) -> bool:
    """Whether some refuel window may be entered from ``reach`` (see :func:`_refuel_gaps`)."""
    return any(gap <= ENERGY_MARGIN for gap, _, _ in _refuel_gaps(instance, auv, reach))


def stranded_for_good(instance: PlanningInstance, auv: str) -> str | None:
    """Why ``auv`` can take no action towards a goal under the domain, whatever it
    sails first (``None`` when it might): a clause for :func:`stranded_reason`.

    With ``E`` of :func:`battery_reach`: for every waypoint ``w`` it can sail
    to, ``E(w) < d(w, k) * rate - m`` for the dock ``k`` it refuels at from
    ``w`` (``close_to``; the domain's ``rexrov_refuelling`` needs ``d(w, k) *
    rate <= e <= threshold * capacity`` at its start), and for every visit
    group it has an option for, the energy it can arrive there with lies
    below what the option's cheapest action needs at its start (an
    exploration's waypoint entered by a leg).  Such an AUV never refuels, and
    its energy only falls, so it never performs a goal.
    """
    m = ENERGY_MARGIN
    reach = battery_reach(instance, auv)
    gaps = _refuel_gaps(instance, auv, reach)
    if any(gap <= m for gap, _, _ in gaps):
        return None  # a refuel may be possible
    closest = min(gaps, default=None)  # (energy short, waypoint, dock)

    def by_leg(wp: str) -> Fraction | None:
        """The most energy ``auv`` can enter ``wp`` with by a navigation."""
        found = [
            left
            for u, e in reach.items()
            if u != wp and (left := _after_leg(instance, auv, u, wp, e)) is not None
        ]
        return max(found, default=None)

    nearest: tuple[Fraction, str] | None = None  # (energy short, visit group)
    for option in instance.options.get(auv, ()):
        wp = option.waypoint
        arrive = by_leg(wp) if option.must_navigate_in else reach.get(wp)
        if arrive is None or not option.actions:
            continue
        need = min(a.min_energy for a in option.actions)
        if arrive >= need - m:
            return None
        if nearest is None or (need - arrive, option.group.name) < nearest:
            nearest = (need - arrive, option.group.name)
    refuel = (
        f"it arrives at {closest[1]} at least {float(closest[0]):.4g} short of the refuel to "
        f"{closest[2]}"
        if closest is not None
        else "no waypoint it can sail to has a refuel whose window it could enter"
    )
    visit = (
        f"at {nearest[1]} at least {float(nearest[0]):.4g} short of its cheapest action"
        if nearest is not None
        else "it can sail to no visit it could perform"
    )
    return f"however {auv} sails from {instance.mission.auv(auv).start}, {refuel}, and {visit}"


def _reachable(
    instance: PlanningInstance, auv: str, group: VisitGroup, stuck: str | None = None
) -> tuple[bool, str]:
    """Whether ``auv`` can reach and perform ``group`` with its battery; else why not.

    ``stuck`` is :func:`stranded_reason` of the AUV, when known: a stranded
    AUV reaches nothing, but when even a full charge would not do, that
    (state-independent) reason is given instead.
    """
    option = instance.option(auv, group.index)
    assert option is not None
    mission = instance.mission
    v = mission.auv(auv)
    assert v.initial_energy is not None
    m = ENERGY_MARGIN
    wp = group.waypoint

    def fits(frm: str, energy: Fraction) -> bool:
        if frm == wp:
            # (an exploring visit needs a detour and back; optimistic, hence sound)
            return energy >= option.energy_required + m
        if not instance.can_navigate(auv, frm, wp):
            return False
        if energy < instance.nav_min_energy(auv, frm, wp) + m:
            return False
        return energy - instance.nav_energy(auv, frm, wp) >= option.energy_required + m

    if stuck is None and fits(v.start, to_fraction(v.initial_energy)):
        return True, ""
    full = instance.energy_after_refuel(auv)
    docks = []
    if mission.asv is not None:
        for dock in mission.dock_waypoints:
            if mission.may_act(auv, dock):
                docks.append(dock)
                if fits(dock, full):
                    return (True, "") if stuck is None else (False, stuck)
    far = min(
        (instance.distance(d, wp) for d in [v.start, *docks] if mission.has_distance(d, wp)),
        default=None,
    )
    reserve = to_fraction(mission.constants.navigation_reserve)
    need = max(option.energy_required, reserve)
    where = f", the nearest start or dock is {float(far):.1f} m away" if far is not None else ""
    return False, (
        f"{auv} cannot reach {group.name} at {wp} with its battery (at most "
        f"{float(max(full, to_fraction(v.initial_energy))):.4g}; it needs "
        f"{float(need):.4g} on arrival plus {float(to_fraction(v.consumption_rate)):g} per metre"
        f"{where})"
    )


def _reach_with_refuels(
    instance: PlanningInstance, auv: str
) -> tuple[dict[str, Fraction], frozenset[str]]:
    """The most energy ``auv`` can have at each waypoint, refuels included, and
    the docks whose refuel window that reach enters.

    Every energy an AUV has lies on a walk of navigations from its start (its
    initial energy) or from a dock it refuelled at (at most its capacity: a
    refuel sets the battery to it, and the walk begins after the undock), and
    only refuels raise it.  A refuel at dock ``k`` starts from a waypoint
    ``w`` close to it with ``e >= d(w, k) * rate`` (:func:`_refuel_gaps`),
    so the docks it can ever refuel at are among the fixpoint of: the docks
    whose window the reach from the start and the docks so far enters
    (:func:`battery_reach` from all those origins).  Memoised per AUV.
    """
    key = ("reach_with_refuels", auv)
    cached = instance._memo.get(key)
    if cached is not None:
        assert isinstance(cached, tuple)
        return cached
    mission = instance.mission
    v = mission.auv(auv)
    assert v.initial_energy is not None
    origins = {v.start: to_fraction(v.initial_energy)}
    reach = _walk_reach(instance, auv, origins)
    capacity = to_fraction(v.energy_capacity)
    while True:
        usable = {d for gap, _, d in _refuel_gaps(instance, auv, reach) if gap <= ENERGY_MARGIN}
        docks = {d for d in usable if origins.get(d, Fraction(-1)) < capacity}
        if not docks:
            break
        origins.update(dict.fromkeys(docks, capacity))
        reach = _walk_reach(instance, auv, origins)
    out = (reach, frozenset(usable))
    instance._memo[key] = out
    return out


def _isolated_dock(instance: PlanningInstance, auv: str) -> bool:
    """Whether some dock ``auv`` may act at lies beyond a full battery's leg
    (with the navigation reserve) from every AUV start and other dock: where
    none does, :func:`_reach_with_refuels` finds no dock out of reach on a
    metric table, so :func:`diagnose` does not search its walks."""
    mission = instance.mission
    if mission.asv is None:
        return False
    v = mission.auv(auv)
    reserve = to_fraction(mission.constants.navigation_reserve)
    reach = max(to_fraction(v.energy_capacity), to_fraction(v.initial_energy or 0)) - reserve
    docks = [d for d in mission.dock_waypoints if mission.may_act(auv, d)]
    others = [*docks, *(a.start for a in mission.auvs)]
    for dock in docks:
        legs = [
            instance.nav_energy(auv, u, dock)
            for u in others
            if u != dock and instance.can_navigate(auv, u, dock)
        ]
        if not legs or min(legs) > reach:
            return True
    return False


def unreachable_by_walks(instance: PlanningInstance, auv: str, group: VisitGroup) -> bool:
    """Whether no sequence of domain actions lets ``auv`` start any action of ``group``.

    :func:`_reach_with_refuels` gives the most energy the AUV can have at each
    waypoint over every walk of navigations from its start or from a dock it
    can refuel at.  When that lies below the least ``min_energy`` of the
    group's actions at its waypoint, the AUV never performs any of the
    group's actions, chains of legs through other waypoints included.  The
    float margin is given to the AUV, so the test errs towards ``False``.
    """
    option = instance.option(auv, group.index)
    if option is None or not option.actions:
        return option is None
    reach, _ = _reach_with_refuels(instance, auv)
    # (the waypoint's own reach, not only by a leg, even for an exploration:
    # another AUV's navigation may inspect the point the AUV starts or docks at)
    arrive = reach.get(group.waypoint)
    if arrive is None:
        return True
    assert isinstance(arrive, Fraction)
    need = min(a.min_energy for a in option.actions)
    return arrive < need - ENERGY_MARGIN


def _walks_reason(instance: PlanningInstance, auv: str, group: VisitGroup) -> str:
    """Why :func:`unreachable_by_walks` holds: the docks the AUV can refuel at."""
    _, usable = _reach_with_refuels(instance, auv)
    mission = instance.mission
    never = [d for d in mission.dock_waypoints if mission.may_act(auv, d) and d not in usable]
    return (
        f"{auv} cannot reach {group.name} at {group.waypoint} with the energy its actions need "
        f"by any walk from its start or from the docks it can refuel at "
        f"({', '.join(d for d in mission.dock_waypoints if d in usable) or 'none'}; "
        f"no walk enters the refuel window of "
        f"{', '.join(never) or 'no other dock'})"
    )


def reachable_waypoints(instance: PlanningInstance, auv: str) -> frozenset[str]:
    """The waypoints a route of ``auv`` can ever be at, whatever its battery.

    Its start, and every waypoint a chain of navigations
    (:meth:`PlanningInstance.can_navigate`) and refuels (which carry it to
    :meth:`PlanningInstance.refuel_dock`) leads to from there.
    """
    names = instance.mission.waypoint_names
    start = instance.mission.auv(auv).start
    seen = {start}
    todo = [start]
    while todo:
        here = todo.pop()
        nexts = [w for w in names if w not in seen and instance.can_navigate(auv, here, w)]
        dock = instance.refuel_dock(auv, here)
        if dock is not None and dock not in seen:
            nexts.append(dock)
        for w in nexts:
            if w not in seen:
                seen.add(w)
                todo.append(w)
    return frozenset(seen)


def _no_path(
    instance: PlanningInstance, auv: str, group: VisitGroup, reach: frozenset[str]
) -> str | None:
    """Why no route of ``auv`` can get to ``group``'s waypoint (``None`` when one can).

    ``reach`` is :func:`reachable_waypoints` of the AUV.  A visit that must
    navigate in (an exploration) needs a navigation into the waypoint from a
    reachable waypoint; any other visit needs the waypoint reachable.
    """
    option = instance.option(auv, group.index)
    assert option is not None
    wp = group.waypoint
    start = instance.mission.auv(auv).start
    if option.must_navigate_in:
        if any(u != wp and instance.can_navigate(auv, u, wp) for u in reach):
            return None
    elif wp in reach:
        return None
    names = instance.mission.waypoint_names
    into = [u for u in names if u != wp and instance.can_navigate(auv, u, wp)]
    if not into:
        return f"{auv} has no path to {wp}: the mission has no leg into {wp} it may take"
    return (
        f"{auv} has no path from its start {start} to {wp}: no chain of legs and refuels leads "
        f"to {', '.join(into[:3])}{' or another waypoint' if len(into) > 3 else ''} with a leg "
        f"into {wp}"
    )


def diagnose(instance: PlanningInstance) -> Diagnosis:
    """Sound infeasibility tests on ``instance`` (see the module docstring)."""
    findings: list[Finding] = []
    mission = instance.mission
    for group, why in instance.unassignable:
        findings.append(
            Finding.about(
                "unassignable",
                "no AUV can perform {subject}",
                f"{group.name} ({', '.join(g.kind.value for g in group.goals)} at "
                f"{group.waypoint})",
                why,
                (group.index,),
            )
        )
    stranded = {a.name: stranded_reason(instance, a.name) for a in instance.auvs}
    for_good: dict[str, str | None] = {}  # stranded_for_good of the stranded AUVs that can move
    reach: dict[str, frozenset[str]] = {}
    isolated: dict[str, bool] = {}  # _isolated_dock, per AUV
    for group in instance.groups:
        candidates = instance.candidates(group.index)
        if not candidates:
            continue
        causes: list[tuple[str, str]] = []
        stranded_here: list[str] = []  # AUVs whose cause is being stranded at their start
        walks_may_help = False  # a chain of legs may reach the visit better than a leg
        for auv in candidates:
            if auv not in reach:
                reach[auv] = reachable_waypoints(instance, auv)
            lost = _no_path(instance, auv, group, reach[auv])
            if lost is not None:
                causes.append(("no_path", lost))
                continue
            ok, why = _reachable(instance, auv, group, stranded[auv])
            if ok and auv not in isolated:
                isolated[auv] = _isolated_dock(instance, auv)
            # a full battery reaches it from a dock, but maybe only from a dock
            # whose refuel window the AUV never enters
            if ok and isolated[auv] and unreachable_by_walks(instance, auv, group):
                ok, why = False, _walks_reason(instance, auv, group)
            if ok:
                break
            if why in stranded.values():
                stranded_here.append(auv)
                if can_move(instance, auv):
                    if auv not in for_good:
                        for_good[auv] = stranded_for_good(instance, auv)
                    if for_good[auv] is not None:
                        why = why.replace(
                            _MAY_SAIL_FIRST,
                            f", and no plan that sails first exists either: {for_good[auv]}",
                        )
                causes.append(("stranded", why))
                continue
            causes.append(("unreachable", why))
            if not unreachable_by_walks(instance, auv, group):
                walks_may_help = True
        else:
            kinds = {kind for kind, _ in causes}
            cause = "; ".join(why for _, why in causes)
            # a stranded AUV that can still navigate proves nothing under the
            # domain unless no walk of navigations helps it either, nor does a
            # battery's reach along single legs when a chain of legs is shorter
            # than a leg, unless the walks' reach proves it too
            definite = all(
                not can_move(instance, a) or for_good.get(a) is not None for a in stranded_here
            ) and ("unreachable" not in kinds or shortcut(instance) is None or not walks_may_help)
            if kinds == {"stranded"}:
                kind, template = "stranded", "every AUV able to perform {subject} is stranded"
            elif kinds == {"no_path"}:
                kind = "no_path"
                template = "no AUV able to perform {subject} has a path to its waypoint"
            elif "unreachable" in kinds:
                kind = "unreachable"
                template = (
                    "no AUV can reach {subject} and perform it with its battery, even from "
                    "a dock with a full charge"
                )
            else:  # stranded or without a path
                kind, template = "unreachable", "no AUV can get to {subject} and perform it"
            findings.append(
                Finding.about(kind, template, group.name, cause, (group.index,), definite)
            )

    if instance.needs_transmission:
        findings.extend(_data_findings(instance))
    findings.extend(_stores_findings(instance))

    usable_docks = mission.asv is not None and any(
        any(instance.refuel_dock(a.name, w) is not None for w in mission.waypoint_names)
        for a in instance.auvs
    )
    closed = _closed_window(instance) if usable_docks else None
    if not usable_docks or closed is not None:
        available = sum((_initial(instance, a.name) for a in instance.auvs), start=Fraction(0))
        needed = Fraction(0)
        for group in instance.groups:
            opts = [instance.option(a, group.index) for a in instance.candidates(group.index)]
            used = [o.energy_used for o in opts if o is not None]
            if used:
                needed += min(used)
        starts = {a.start for a in mission.auvs}
        for wp in {g.waypoint for g in instance.groups if instance.candidates(g.index)}:
            if wp in starts:
                continue
            legs = [
                instance.nav_energy(a, u, wp)
                for a in {
                    c
                    for g in instance.groups
                    if g.waypoint == wp
                    for c in instance.candidates(g.index)
                }
                for u in mission.waypoint_names
                if u != wp and mission.has_distance(u, wp)
            ]
            if legs:
                needed += min(legs)
        if needed > available:
            if closed is not None:
                what = closed
            else:
                what = "no ASV" if mission.asv is None else "no usable dock"
            findings.append(
                Finding(
                    "energy",
                    f"the mission has {what}, so no AUV can refuel, and the visits alone need "
                    f"at least {float(needed):.4g} energy while the fleet carries "
                    f"{float(available):.4g}",
                )
            )
        elif closed is not None:
            # not a proof (the batteries may cover the goals), but the cause to name
            findings.append(
                Finding(
                    "energy",
                    f"the mission has {closed}, so no AUV can refuel",
                    definite=False,
                )
            )
    return Diagnosis(tuple(findings))


def _stores_findings(instance: PlanningInstance) -> list[Finding]:
    """The goals of a store (images, samples) the fleet cannot all take when no AUV
    can refuel after a send.

    Each image goal needs a ``rexrov_take_image`` and each target goal a
    ``rexrov_target_id``, which stores an image too; each sample goal a
    ``rexrov_take_sample_data``.  Before an AUV's first send its store only
    fills: a take needs ``level < C`` and adds at least one unit, so at most
    ``C - l_0`` takes come first.  With ``E`` the most energy the AUV can
    arrive at the TC with (:func:`battery_reach` from its start and from a
    full charge at every dock it may act at), when no refuel window is within
    reach of ``(TC, E)``, the AUV never refuels after a send, so every take
    after its first send is at an observation point within that reach.  An
    AUV that cannot reach the TC never sends.  The ``N`` goals of the store
    need

    .. math:: \\sum_a \\big(\\max(0, C_a - l_{0,a}) + P_a\\big) \\ge N

    (``P_a`` those within reach after a send, 0 for an AUV that may refuel
    then, which makes the sum unbounded, or that never sends; AUVs without the
    camera, which target goals need too, or the perception sensor count
    nothing).  Each failing store is a definite finding.
    """
    mission = instance.mission
    tc = instance.transmission_centre
    kinds = (
        (GoalKind.IMAGE, Capability.CAMERA, "image", "images"),
        (GoalKind.SAMPLE, Capability.PERCEPTION, "sample", "samples"),
    )
    # the goals whose one action takes into a store: an image (``rexrov_take_image``)
    # or a target (``rexrov_target_id`` stores an image), a sample
    takes = {GoalKind.IMAGE: (GoalKind.IMAGE, GoalKind.TARGET), GoalKind.SAMPLE: (GoalKind.SAMPLE,)}
    wanted = {kind: [g for g in mission.goals if g.kind in takes[kind]] for kind, *_ in kinds}

    def room(sensor: Capability, image: bool) -> int:
        """The takes the empty stores of the AUVs with ``sensor`` hold."""
        return sum(
            max(0, v.image_capacity - v.initial_image_data)
            if image
            else max(0, v.sample_capacity - v.initial_sample_data)
            for v in mission.auvs
            if sensor in v.capabilities
        )

    if all(len(wanted[kind]) <= room(sensor, kind is GoalKind.IMAGE) for kind, sensor, *_ in kinds):
        return []  # the stores hold every goal before any send
    full_charge = {a.name: instance.energy_after_refuel(a.name) for a in instance.auvs}
    docks = mission.dock_waypoints if mission.asv is not None else ()
    after_send: dict[str, dict[str, Fraction]] = {}  # the reach after a send
    for vehicle in instance.auvs:
        a = vehicle.name
        v = mission.auv(a)
        assert v.initial_energy is not None
        if tc is None or not mission.may_act(a, tc):
            after_send[a] = {}
            continue
        origins = {d: full_charge[a] for d in docks if mission.may_act(a, d)}
        origins[v.start] = max(origins.get(v.start, Fraction(0)), to_fraction(v.initial_energy))
        # a single leg into the TC is a walk too: when the energy it leaves may start
        # a refuel from the TC, so may the most energy any walk leaves (no search)
        direct = [
            left
            for w, e in origins.items()
            if (left := e if w == tc else _after_leg(instance, a, w, tc, e)) is not None
        ]
        if direct and _may_refuel(instance, a, {tc: max(direct)}):
            return []
        at_tc = _walk_reach(instance, a, origins).get(tc)
        if at_tc is None:
            after_send[a] = {}  # it never gets to the TC, so it never sends
            continue
        reach = _walk_reach(instance, a, {tc: at_tc})
        if _may_refuel(instance, a, reach):
            return []  # this AUV may refuel after a send: nothing is proven
        after_send[a] = reach
    points = {
        k: [mission.observation_point(g.target).waypoint for g in gs] for k, gs in wanted.items()
    }
    found: list[Finding] = []
    for kind, sensor, one, many in kinds:
        goals = wanted[kind]
        if not goals:
            continue
        most = 0
        for vehicle in instance.auvs:
            a = vehicle.name
            v = mission.auv(a)
            if sensor not in v.capabilities:
                continue
            capacity = v.image_capacity if kind is GoalKind.IMAGE else v.sample_capacity
            level = v.initial_image_data if kind is GoalKind.IMAGE else v.initial_sample_data
            post = after_send[a]
            later = sum(1 for w in points[kind] if w in post and mission.may_act(a, w))
            most += max(0, capacity - level) + later
        if most < len(goals):
            where = f"the TC {tc}" if tc is not None else "no TC"
            named = f"{one} goals"
            if any(g.kind is GoalKind.TARGET for g in goals):
                named = f"{one} and target goals (identifying a target stores an image)"
            found.append(
                Finding(
                    "stores",
                    f"the fleet can take at most {most} of the mission's {len(goals)} {named}"
                    f": no AUV can refuel after a send (from the most energy it can arrive "
                    f"at {where} with, no refuel window is within reach), so before its first "
                    f"send each takes no more {many} than its empty {one} store holds, and "
                    f"after it only those within reach of the TC",
                )
            )
    return found


def _closed_window(instance: PlanningInstance) -> str | None:
    """Why no AUV can ever refuel although docks exist (``None``: some AUV can).

    A refuel from ``w`` needs ``refuel_min_energy <= e <= refuel_start_max_energy``
    (the sail to the dock, the reserve in the safe model and the margin ``F *
    capacity`` against the refuel bound); when that window is empty at every
    waypoint for every AUV, no refuel can happen.
    """
    m = ENERGY_MARGIN
    least: tuple[Fraction, Fraction, str] | None = None
    for vehicle in instance.auvs:
        a = vehicle.name
        for w in instance.mission.waypoint_names:
            dock = instance.refuel_dock(a, w)
            if dock is None:
                continue
            low = instance.refuel_min_energy(a, w, dock)
            high = instance.refuel_start_max_energy(a, w, dock)
            if low + m <= high - m:
                return None
            if least is None or (low - high, low) < (least[0] - least[1], least[0]):
                least = (low, high, a)
    if least is None:
        return None
    low, high, a = least
    margin = instance.energy_margin
    held = f", the energy margin {float(margin):g} of the capacity included" if margin else ""
    return (
        f"no refuel window (a refuel of {a} needs at least {float(low):.4g} energy{held}, "
        f"more than the refuel bound allows, {float(high):.4g})"
    )


def _initial(instance: PlanningInstance, auv: str) -> Fraction:
    v = instance.mission.auv(auv)
    assert v.initial_energy is not None
    return to_fraction(v.initial_energy)


def _data_findings(instance: PlanningInstance) -> list[Finding]:
    mission = instance.mission
    tc = instance.transmission_centre
    if tc is None:
        return [Finding("data", "the data goal needs a transmission centre, the mission has none")]
    senders = [a.name for a in instance.auvs if instance.can_transmit(a.name)]
    if not senders:
        return [
            Finding("data", f"the data goal needs an AUV that may act at the TC {tc}; none may")
        ]
    stuck = {a: why for a in senders if (why := stranded_reason(instance, a)) is not None}
    if len(stuck) == len(senders):
        return [
            Finding.about(
                "data",
                "the data goal needs a send, and every AUV that may act at the TC is stranded",
                "",
                "; ".join(stuck.values()),
                (),
                definite=not any(can_move(instance, a) for a in stuck),
            )
        ]
    senders = [a for a in senders if a not in stuck]
    for auv in senders:
        if instance.fills_a_store(auv, [g.index for g in instance.groups]):
            return []
    # a take elsewhere could still fill a store (cpfleet's routes fill only where they visit)
    elsewhere = any(
        instance.can_fill(a, ob.waypoint) for a in senders for ob in mission.observation_points
    )
    return [
        Finding(
            "data",
            "the data goal needs a send, a send needs an exactly full store, and no AUV able to "
            "act at the TC can fill its image or sample store with the goals it can perform, "
            "nor take images or samples where they are (capacities "
            + ", ".join(
                f"{a}: {mission.auv(a).image_capacity} images/{mission.auv(a).sample_capacity} "
                "samples"
                for a in senders
            )
            + ")",
            definite=not elsewhere,
        )
    ]
