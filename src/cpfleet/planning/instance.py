"""The planning instance: a mission compiled into visits, stations and exact action data.

Every planner of cpfleet (the constructive heuristic, the CP-SAT model) and the
plan exporter work on a :class:`PlanningInstance`, never on the raw mission, so
they agree on what each step of a route means in the domain's action language.

Route vocabulary
----------------
An AUV's route is a sequence of *steps*, each one of

* a **goal visit** (:class:`VisitOption`): the AUV navigates to the waypoint of
  an observation point and performs a fixed sequence of actions there
  (``rexrov_explore_ob``, ``rexrov_take_image``, ``rexrov_take_sample_data``,
  ``rexrov_target_approach`` then ``rexrov_target_id``);
* a **transmission** at the transmission centre (TC): ``rexrov_send_image_data``
  and/or ``rexrov_send_sample_data``, each allowed only with a full store;
* a **fill**: extra ``rexrov_take_image`` or ``rexrov_take_sample_data``
  actions at the waypoint of an observation point that tops a store up to
  exactly its capacity, so that it can be sent (the domain lets a take
  repeat; :meth:`PlanningInstance.fill_actions`);
* a **refuel** at a dock: ``rexrov_refuelling`` from the current waypoint ``p`` to
  the dock ``refuel_dock(p)`` (the travel is part of that action), then
  ``rexrov_undock``.  When ``p`` is so far from its dock that the action's
  energy window ``d(p, dock) * rate <= e <= threshold * capacity`` is empty
  (``d * rate > threshold * capacity``), the refuel *sails first*:
  ``rexrov_navigate p -> dock``, then ``rexrov_refuelling`` from the dock to
  itself (distance 0), then ``rexrov_undock``.

Between two steps at different waypoints the AUV navigates (``rexrov_navigate``),
except into a refuel, whose actions carry the AUV to the dock themselves.

Visit groups
------------
Goals at one observation point are grouped into at most two visit groups so that
each visit adds at most one image unit (with the default one-unit captures):
the *main* group holds explore, image and sample goals; a target goal gets its
own group (approach then identification) when the point also has an image goal.
Where no AUV carries both sensors a group needs (and may act at its waypoint),
the group is split by sensor: the camera's goals (with the exploration) and the
perception sensor's, since the domain lets different AUVs achieve the goals of
one point (no take needs the taker's own exploration).
With one-unit steps an image or sample store can always be filled exactly, which
the domain requires before sending (``>= capacity``), by the visits or by a
fill.

Energy rules (exact, per the domain)
------------------------------------
For an action with energy threshold ``m`` (the minimum at its start) and drain
``c``, a visit with actions ``a_1..a_n`` needs on arrival

.. math:: e_{in} \\ge \\max_k \\left(m_k + \\sum_{l<k} c_l\\right)

and leaves ``e_out = e_in - sum_k c_k``.  A navigation over distance ``d`` needs
``e >= d * rate + reserve`` and drains ``d * rate``; a refuel from ``p`` needs
``d(p, dock) * rate <= e <= threshold * capacity`` and sets ``e = capacity``,
after which the undock drains ``undock_energy``; a refuel that sails first
needs ``d * rate + reserve <= e <= threshold * capacity + d * rate``.

Energy models
-------------
The rules above are the domain's (:attr:`EnergyModel.DOMAIN`).  The published
``rexrov_refuelling`` carries the AUV to its dock at no energy cost, so a plan
valid under the domain may reach a dock (or end its route) below the
navigation reserve.  The default :attr:`EnergyModel.SAFE` keeps every level of
a route at or above the reserve ``r`` in still water: an action with minimum
``m_k`` and drain ``c_k`` needs ``e >= max(m_k, c_k + r)`` at its start (so a
visit needs ``e_in >= max(required, sum_k c_k + r)``), and a refuel from ``p``
needs ``d(p, dock) * rate + r`` at its start.  Such a refuel sails first
whenever the dock refuels at itself: ``rexrov_navigate p -> dock`` needs the
same ``d * rate + r`` and takes the same time as the refuel's own travel, and
the step then allows up to ``threshold * capacity + d * rate`` at its start
instead of ``threshold * capacity``.  Both models only add conditions to the
domain's, so their plans are valid under the domain.

The *energy margin* ``F`` (:attr:`PlanningInstance.energy_margin`, a fraction
of the capacity ``C``) holds back ``F * C`` more in every minimum-energy
condition the planners enforce (navigations, actions, visits, sends and
refuels); the refuel's upper bound ``threshold * C`` is the domain's and stays.
With ``F * C + r + d * rate > threshold * C`` no direct refuel from ``p`` fits
and the refuel sails first.

All quantities are :class:`fractions.Fraction` built from the decimal text of
the mission's numbers, so they equal what a validator computes from the PDDL.
"""

from __future__ import annotations

import math
from collections.abc import Collection, Mapping
from dataclasses import dataclass, field, fields
from enum import StrEnum
from fractions import Fraction
from functools import cached_property
from typing import Any

import numpy as np
from numpy.typing import NDArray

from cpfleet.exceptions import CpfleetInputError
from cpfleet.geometry import shortest_path_lengths
from cpfleet.mission import AUV, Capability, Goal, GoalKind, Mission
from cpfleet.vocabulary import TIME_DECIMALS, Action, to_fraction

__all__ = [
    "ENERGY_MARGIN",
    "SEPARATION",
    "TIME_DECIMALS",
    "ActionSpec",
    "EnergyModel",
    "PlanningInstance",
    "StepKind",
    "VisitGroup",
    "VisitOption",
    "check_energy_options",
    "compile_instance",
    "least_sends",
]


#: Gap left between two happenings that interfere (one's effect, the other's
#: condition), in seconds: twice the epsilon of 0.001 that planners and VAL use,
#: so that decimal times compared in floating point never fall inside epsilon.
SEPARATION = Fraction(1, 500)


#: Safety margin kept on every energy inequality by the planners, so that a
#: validator computing in floating point never sees a bound met with equality.
ENERGY_MARGIN = Fraction(1, 10**6)


class EnergyModel(StrEnum):
    """Which energy rules the planners enforce (see the module docstring)."""

    #: Every level of a route stays at or above the navigation reserve in still water.
    SAFE = "safe"
    #: The domain's conditions as published (a refuel may start nearly empty).
    DOMAIN = "domain"


class StepKind(StrEnum):
    """Kinds of route steps."""

    GOAL = "goal"
    TRANSMIT = "transmit"
    REFUEL = "refuel"
    #: a pure navigation: the AUV sails to the step's waypoint and acts nowhere
    #: there (to burn energy into a refuel's window, or to reach another dock)
    NAVIGATE = "navigate"
    #: extra takes at the step's waypoint that fill a store exactly, so that it
    #: can be sent (the domain lets ``rexrov_take_image`` and
    #: ``rexrov_take_sample_data`` repeat at any observation point)
    FILL = "fill"


@dataclass(frozen=True, slots=True)
class ActionSpec:
    """One grounded domain action performed by an AUV at a visit.

    Attributes
    ----------
    name, args
        The PDDL action and its arguments.
    duration
        Exact duration (the domain's duration expression).
    min_energy
        Energy the action requires at its start.
    energy
        Energy the action drains (at its end).
    image_units, sample_units
        Storage units the action adds.
    """

    name: str
    args: tuple[str, ...]
    duration: Fraction
    min_energy: Fraction
    energy: Fraction
    image_units: int = 0
    sample_units: int = 0


@dataclass(frozen=True, slots=True)
class VisitGroup:
    """Goals achieved together in one visit to an observation point.

    Attributes
    ----------
    index
        Position in :attr:`PlanningInstance.groups`.
    observation_point, waypoint
        Where the visit happens.
    goals
        The goals this visit achieves.
    capabilities
        What an AUV needs to perform it.
    """

    index: int
    observation_point: str
    waypoint: str
    goals: tuple[Goal, ...]
    capabilities: frozenset[Capability]

    @property
    def name(self) -> str:
        kinds = "+".join(g.kind.value for g in self.goals)
        return f"{self.observation_point}[{kinds}]"


@dataclass(frozen=True, slots=True)
class VisitOption:
    """A visit group as performed by one AUV: its grounded actions and totals.

    Attributes
    ----------
    group
        The visit group.
    auv
        The AUV's name.
    actions
        Actions in execution order.
    duration
        Sum of the action durations (without the separations between them).
    energy_required
        Least energy on arrival that lets every action start,
        ``max_k (m_k + sum_{l<k} c_l)`` (``m_k`` the action's floor under the
        instance's energy model and margin, :meth:`PlanningInstance.action_floor`).
    energy_used
        Total drain ``sum_k c_k``.
    image_units, sample_units
        Storage added; the store must hold ``level + units <= capacity``
        (each take needs ``level < capacity`` at its start).
    must_navigate_in
        True when the visit explores its waypoint: ``rexrov_explore_ob`` needs
        ``rexrov_point_inspected``, set only by navigating *to* the waypoint.
    """

    group: VisitGroup
    auv: str
    actions: tuple[ActionSpec, ...]
    duration: Fraction
    energy_required: Fraction
    energy_used: Fraction
    image_units: int
    sample_units: int
    must_navigate_in: bool

    @property
    def waypoint(self) -> str:
        return self.group.waypoint


def _action_floor(action: ActionSpec, reserve: Fraction | None, held_back: Fraction) -> Fraction:
    """Least energy the planners require at ``action``'s start.

    ``m + F * C``, or with the safe model's ``reserve`` ``r``:
    ``max(m, c + r) + F * C`` (the action leaves at least ``r``).
    """
    if reserve is None:
        return action.min_energy + held_back
    return max(action.min_energy, action.energy + reserve) + held_back


def _energy_profile(
    actions: tuple[ActionSpec, ...],
    reserve: Fraction | None = None,
    held_back: Fraction = Fraction(0),
) -> tuple[Fraction, Fraction]:
    """``(required on arrival, total drain)`` of an action sequence.

    ``required = max_k (floor_k + sum_{l<k} c_l)`` with ``floor_k`` of
    :func:`_action_floor`.
    """
    required = Fraction(0)
    drained = Fraction(0)
    for a in actions:
        required = max(required, _action_floor(a, reserve, held_back) + drained)
        drained += a.energy
    return required, drained


@dataclass(frozen=True, slots=True)
class _VehicleNumbers:
    """Exact per-AUV factors of the duration and energy expressions."""

    seconds_per_metre: Fraction
    rate: Fraction
    recharge_time: Fraction
    refuel_top: Fraction
    after_refuel: Fraction
    held_back: Fraction


@dataclass(frozen=True)
class PlanningInstance:
    """A mission compiled for planning (see the module docstring).

    Build it with :func:`compile_instance`.  ``energy_model`` and
    ``energy_margin`` (the fraction ``F`` of each AUV's capacity held back)
    say which energy rules every planner, the diagnosis and the bounds read
    from it (the module docstring's "Energy models").
    """

    mission: Mission
    groups: tuple[VisitGroup, ...]
    options: Mapping[str, tuple[VisitOption, ...]]
    unassignable: tuple[tuple[VisitGroup, str], ...] = field(default=())
    energy_model: EnergyModel = EnergyModel.DOMAIN
    energy_margin: Fraction = Fraction(0)

    # -- vehicles ------------------------------------------------------------

    @property
    def auvs(self) -> tuple[AUV, ...]:
        return self.mission.auvs

    def option(self, auv: str, group: int) -> VisitOption | None:
        """The option of ``auv`` for group ``group``, or ``None`` when it cannot do it."""
        return self._option_index.get((auv, group))

    @cached_property
    def _option_index(self) -> dict[tuple[str, int], VisitOption]:
        return {(o.auv, o.group.index): o for opts in self.options.values() for o in opts}

    def candidates(self, group: int) -> tuple[str, ...]:
        """AUVs able to perform group ``group``."""
        return tuple(a.name for a in self.auvs if (a.name, group) in self._option_index)

    # -- exact numbers ------------------------------------------------------------
    #
    # Every number below is derived from the mission's decimals once and cached
    # per instance: a mission is immutable, and planners ask for the same legs
    # many thousands of times.

    @cached_property
    def _constants(self) -> dict[str, Fraction]:
        """The domain constants as exact fractions, by field name."""
        c = self.mission.constants
        return {f.name: to_fraction(getattr(c, f.name)) for f in fields(c)}

    @cached_property
    def _vehicle_numbers(self) -> dict[str, _VehicleNumbers]:
        c = self._constants
        out: dict[str, _VehicleNumbers] = {}
        for v in self.mission.auvs:
            speed = to_fraction(v.speed)
            capacity = to_fraction(v.energy_capacity)
            recharge = to_fraction(v.recharge_rate)
            out[v.name] = _VehicleNumbers(
                seconds_per_metre=c["time_addition_factor"] / speed,
                rate=to_fraction(v.consumption_rate),
                recharge_time=c["recharge_amount"] / recharge,
                refuel_top=c["refuel_threshold"] * capacity,
                after_refuel=capacity - c["undock_energy"],
                held_back=self.energy_margin * capacity,
            )
        return out

    @cached_property
    def _alike(self) -> dict[tuple[str, str], str]:
        """``(quantity, auv)`` -> the first AUV with the same factor (``"t"``: seconds
        per metre, ``"e"``: consumption rate), so that AUVs alike share their legs' memo."""
        numbers = self._vehicle_numbers
        out: dict[tuple[str, str], str] = {}
        for quantity, factor in (("t", "seconds_per_metre"), ("e", "rate")):
            first: dict[Fraction, str] = {}
            for name, n in numbers.items():
                out[quantity, name] = first.setdefault(getattr(n, factor), name)
        return out

    def leg_class(self, auv: str) -> tuple[object, ...]:
        """A key equal for AUVs whose navigation legs are the same: the same seconds
        per metre, consumption rate and waypoints they may act at (so that
        planners may share what they derive from the legs)."""
        can_act = self.mission.can_act
        acts = None if can_act is None else can_act.get(auv, frozenset())
        return (self._alike["t", auv], self._alike["e", auv], acts)

    def shared(self, key: tuple[object, ...]) -> dict[Any, Any]:
        """A dict kept on the instance under ``key``, for data that planners derive
        from the immutable mission and share (created empty on first use)."""
        return self._shared.setdefault(key, {})

    @cached_property
    def _shared(self) -> dict[tuple[object, ...], dict[Any, Any]]:
        return {}

    @property
    def safe_reserve(self) -> Fraction | None:
        """The reserve every action must leave (the safe model), ``None`` for the domain's."""
        if self.energy_model is EnergyModel.SAFE:
            return self._constants["navigation_reserve"]
        return None

    def held_back(self, auv: str) -> Fraction:
        """Energy the margin holds back in every minimum-energy condition: ``F * capacity``."""
        return self._vehicle_numbers[auv].held_back

    def nav_reserve(self, auv: str) -> Fraction:
        """What a navigation must leave: ``reserve + F * capacity``."""
        return self._constants["navigation_reserve"] + self._vehicle_numbers[auv].held_back

    def action_floor(self, auv: str, action: ActionSpec) -> Fraction:
        """Least energy the planners require at the start of ``action`` of ``auv``.

        ``min_energy + F * C``; in the safe model ``max(min_energy, energy +
        reserve) + F * C``.
        """
        return _action_floor(action, self.safe_reserve, self._vehicle_numbers[auv].held_back)

    @cached_property
    def leg_lengths(self) -> NDArray[np.float64]:
        """Leg lengths between the mission's waypoints, in ``waypoint_names`` order.

        ``inf`` where the mission has no leg, 0 on the diagonal; read-only.
        """
        mission = self.mission
        names = list(mission.waypoint_names)
        legs = np.full((len(names), len(names)), np.inf)
        for i, a in enumerate(names):
            legs[i, i] = 0.0
            for j, b in enumerate(names):
                if i != j and mission.has_distance(a, b):
                    legs[i, j] = mission.distance(a, b)
        legs.setflags(write=False)
        return legs

    @cached_property
    def distance_closure(self) -> NDArray[np.float64]:
        """The metric closure ``d*`` of :attr:`leg_lengths` (shortest paths); read-only."""
        closure = shortest_path_lengths(self.leg_lengths)
        closure.setflags(write=False)
        return closure

    @cached_property
    def _memo(self) -> dict[tuple[object, ...], object]:
        """Cache of derived leg data, keyed by ``(quantity, *arguments)``."""
        return {}

    def distance(self, a: str, b: str) -> Fraction:
        """Exact distance between waypoints (the decimal the PDDL problem states)."""
        key = ("d", a, b)
        memo = self._memo
        value = memo.get(key)
        if value is None:
            value = to_fraction(self.mission.distance(a, b))
            memo[key] = value
        assert isinstance(value, Fraction)
        return value

    def nav_duration(self, auv: str, a: str, b: str) -> Fraction:
        """``rexrov_navigate`` duration: ``d(a, b) / speed * time_addition_factor``."""
        key = ("t", self._alike["t", auv], a, b)
        memo = self._memo
        value = memo.get(key)
        if value is None:
            value = self.distance(a, b) * self._vehicle_numbers[auv].seconds_per_metre
            memo[key] = value
        assert isinstance(value, Fraction)
        return value

    def nav_energy(self, auv: str, a: str, b: str) -> Fraction:
        """Energy ``rexrov_navigate`` drains: ``d(a, b) * consumption_rate``."""
        key = ("e", self._alike["e", auv], a, b)
        memo = self._memo
        value = memo.get(key)
        if value is None:
            value = self.distance(a, b) * self._vehicle_numbers[auv].rate
            memo[key] = value
        assert isinstance(value, Fraction)
        return value

    def nav_min_energy(self, auv: str, a: str, b: str) -> Fraction:
        """Energy ``rexrov_navigate`` requires at its start: ``d * rate + reserve``
        (plus the margin ``F * capacity``)."""
        return self.nav_energy(auv, a, b) + self.nav_reserve(auv)

    def can_navigate(self, auv: str, a: str, b: str) -> bool:
        """Whether ``auv`` may navigate ``a -> b``: a distance exists and ``can_act(auv, b)``."""
        key = ("n", auv, a, b)
        memo = self._memo
        value = memo.get(key)
        if value is None:
            value = self.mission.has_distance(a, b) and self.mission.may_act(auv, b)
            memo[key] = value
        return bool(value)

    def refuel_dock(self, auv: str, waypoint: str) -> str | None:
        """The dock ``auv`` refuels at from ``waypoint`` (``close_to``), if it may act there."""
        key = ("r", auv, waypoint)
        memo = self._memo
        if key in memo:
            cached = memo[key]
            assert cached is None or isinstance(cached, str)
            return cached
        dock = self.mission.refuel_dock(waypoint)
        if dock is not None and (
            self.mission.asv is None
            or not self.mission.may_act(auv, dock)
            or not self.mission.has_distance(waypoint, dock)
        ):
            dock = None
        if (
            dock is not None
            and self.refuel_sails_first(auv, waypoint, dock)
            and (
                self.mission.refuel_dock(dock) != dock
                or not self.mission.has_distance(dock, dock)  # a one-way PDDL table
            )
        ):
            dock = None  # the AUV could sail to the dock, but not refuel from there
        memo[key] = dock
        return dock

    def refuel_sails_first(self, auv: str, frm: str, dock: str) -> bool:
        """Whether a refuel from ``frm`` at ``dock`` sails to the dock first.

        It does when ``rexrov_refuelling`` from ``frm`` can never start:
        ``d(frm, dock) * rate > threshold * capacity`` (the domain's model;
        the least energy of :meth:`refuel_min_energy` on the left in general).
        The step is then ``rexrov_navigate frm -> dock`` and
        ``rexrov_refuelling dock -> dock``.

        In the safe model it always does when the dock refuels at itself
        (``close_to(dock, dock)`` and ``d(dock, dock)`` defined): both forms
        then need ``d * rate + reserve`` at the start and take the same time
        (but a separation), and sailing first allows up to ``threshold *
        capacity + d * rate`` instead of ``threshold * capacity``.
        """
        if frm == dock:
            return False
        if self._direct_refuel_min(auv, frm, dock) > self.refuel_max_energy(auv):
            return True
        m = self.mission
        return (
            self.energy_model is EnergyModel.SAFE
            and m.refuel_dock(dock) == dock
            and m.has_distance(dock, dock)
        )

    def _direct_refuel_min(self, auv: str, frm: str, dock: str) -> Fraction:
        """Least energy of ``rexrov_refuelling frm -> dock``: ``d * rate`` (safe: ``+ reserve``),
        plus ``F * capacity``."""
        low = self.nav_energy(auv, frm, dock) + self._vehicle_numbers[auv].held_back
        reserve = self.safe_reserve
        return low if reserve is None else low + reserve

    def refuel_legs(self, auv: str, frm: str, dock: str) -> tuple[tuple[str, str, str], ...]:
        """The refuel step's moves before the undock, as ``(action, from, to)``.

        ``((Action.REFUEL, frm, dock),)``, or when it sails first
        ``((Action.NAVIGATE, frm, dock), (Action.REFUEL, dock, dock))``.
        """
        if self.refuel_sails_first(auv, frm, dock):
            return ((Action.NAVIGATE, frm, dock), (Action.REFUEL, dock, dock))
        return ((Action.REFUEL, frm, dock),)

    def refuel_leg_durations(self, auv: str, frm: str, dock: str) -> tuple[Fraction, ...]:
        """Durations of :meth:`refuel_legs` (their sum is :meth:`refuel_duration` either way)."""
        return tuple(
            self.nav_duration(auv, a, b)
            if name == Action.NAVIGATE
            else self.refuel_duration(auv, a, b)
            for name, a, b in self.refuel_legs(auv, frm, dock)
        )

    def refuel_duration(self, auv: str, frm: str, dock: str) -> Fraction:
        """``rexrov_refuelling`` duration: ``d / speed * taf + recharge_amount / recharge_rate``."""
        return self.nav_duration(auv, frm, dock) + self._vehicle_numbers[auv].recharge_time

    def refuel_min_energy(self, auv: str, frm: str, dock: str) -> Fraction:
        """Least energy at the refuel step's start: ``d(frm, dock) * rate``
        (plus the navigation reserve when it sails first, or always in the
        safe model), plus the margin ``F * capacity``."""
        if self.refuel_sails_first(auv, frm, dock):
            return self.nav_min_energy(auv, frm, dock)
        return self._direct_refuel_min(auv, frm, dock)

    def refuel_max_energy(self, auv: str) -> Fraction:
        """Most energy at the start of ``rexrov_refuelling``: ``refuel_threshold * capacity``."""
        return self._vehicle_numbers[auv].refuel_top

    def refuel_start_max_energy(self, auv: str, frm: str, dock: str) -> Fraction:
        """Most energy at the refuel step's start: ``refuel_threshold * capacity``
        (plus ``d(frm, dock) * rate`` when it sails first)."""
        top = self.refuel_max_energy(auv)
        if self.refuel_sails_first(auv, frm, dock):
            return top + self.nav_energy(auv, frm, dock)
        return top

    def energy_after_refuel(self, auv: str) -> Fraction:
        """Energy once refuelled and undocked: ``capacity - undock_energy``."""
        return self._vehicle_numbers[auv].after_refuel

    def undock_duration(self) -> Fraction:
        return self._constants["undock_duration"]

    def send_duration(self) -> Fraction:
        return self._constants["send_duration"]

    def send_actions(self, auv: str, image: bool, sample: bool) -> tuple[ActionSpec, ...]:
        """The send actions of a transmission step (image first: it needs more energy)."""
        key = ("s", auv, image, sample)
        memo = self._memo
        cached = memo.get(key)
        if cached is not None:
            assert isinstance(cached, tuple)
            return cached
        tc = self._tc
        c = self._constants
        out = []
        if image:
            out.append(
                ActionSpec(
                    Action.SEND_IMAGE,
                    (auv, tc),
                    c["send_duration"],
                    c["send_image_min_energy"],
                    c["send_energy"],
                )
            )
        if sample:
            out.append(
                ActionSpec(
                    Action.SEND_SAMPLE,
                    (auv, tc),
                    c["send_duration"],
                    c["send_sample_min_energy"],
                    c["send_energy"],
                )
            )
        actions = tuple(out)
        memo[key] = actions
        return actions

    def fill_unit(self, auv: str, waypoint: str, image: bool) -> tuple[str, int] | None:
        """The observation point whose repeated takes fill a store of ``auv`` at ``waypoint``.

        ``(point, units per take)``: among the observation points at
        ``waypoint`` that capture data of the kind (``ob_image_capture > 0`` or
        ``ob_sample_inspection > 0``), the one with the fewest units per take
        (then the first by name).  ``None`` when ``auv`` cannot take there: it
        must be capable, carry the camera (images) or the perception sensor
        (samples) and may act at ``waypoint``.
        """
        key = ("fill", auv, waypoint, image)
        memo = self._memo
        if key in memo:
            cached = memo[key]
            assert cached is None or isinstance(cached, tuple)
            return cached
        v = self.mission.auv(auv)
        sensor = v.camera if image else v.perception_sensor
        found: tuple[str, int] | None = None
        if v.capable and sensor is not None and self.mission.may_act(auv, waypoint):
            for ob in sorted(self.mission.observation_points, key=lambda o: o.name):
                units = ob.image_data if image else ob.sample_data
                if ob.waypoint == waypoint and units and (found is None or units < found[1]):
                    found = (ob.name, units)
        memo[key] = found
        return found

    def can_fill(self, auv: str, waypoint: str) -> bool:
        """Whether ``auv`` can take images or samples at ``waypoint`` (:meth:`fill_unit`)."""
        return any(self.fill_unit(auv, waypoint, image) is not None for image in (True, False))

    def fills_a_store(self, auv: str, groups: Collection[int]) -> bool:
        """Whether ``auv`` can make one of its stores exactly full with ``groups``.

        A store of capacity ``C`` at level ``l_0`` is full after the visits of
        a subset of the groups whose units sum to ``C - l_0``, or after a fill
        at the waypoint of one of the groups (or at the AUV's start).
        """
        v = self.mission.auv(auv)
        waypoints = {v.start, *(o.waypoint for g in groups if (o := self.option(auv, g)))}
        return any(self.can_fill(auv, w) for w in waypoints) or self.visits_fill_a_store(
            auv, groups
        )

    def visits_fill_a_store(self, auv: str, groups: Collection[int]) -> bool:
        """Whether the visits of some of ``groups`` make a store of ``auv`` exactly full."""
        v = self.mission.auv(auv)
        options = [o for g in groups if (o := self.option(auv, g)) is not None]
        for cap, start, attr in (
            (v.image_capacity, v.initial_image_data, "image_units"),
            (v.sample_capacity, v.initial_sample_data, "sample_units"),
        ):
            reachable = {start}
            for o in options:
                u = getattr(o, attr)
                if u:
                    reachable |= {r + u for r in reachable if r + u <= cap}
            if cap in reachable:
                return True
        return False

    def fill_actions(
        self, auv: str, waypoint: str, image_takes: int, sample_takes: int
    ) -> tuple[ActionSpec, ...]:
        """The takes of a fill step: ``image_takes`` images, then ``sample_takes`` samples.

        Each take is the domain's ``rexrov_take_image`` (or
        ``rexrov_take_sample_data``) of :meth:`fill_unit`'s observation point:
        it needs ``e >= action_min_energy`` at its start and drains
        ``action_energy``.

        Raises
        ------
        ValueError
            When ``auv`` cannot take data of a requested kind at ``waypoint``.
        """
        key = ("fa", auv, waypoint, image_takes, sample_takes)
        memo = self._memo
        cached = memo.get(key)
        if cached is not None:
            assert isinstance(cached, tuple)
            return cached
        c = self._constants
        v = self.mission.auv(auv)
        out: list[ActionSpec] = []
        for image, takes in ((True, image_takes), (False, sample_takes)):
            if not takes:
                continue
            unit = self.fill_unit(auv, waypoint, image)
            sensor = v.camera if image else v.perception_sensor
            if unit is None or sensor is None:
                kind = "images" if image else "samples"
                raise ValueError(f"{auv} cannot take {kind} at {waypoint}")
            ob, units = unit
            spec = ActionSpec(
                Action.TAKE_IMAGE if image else Action.TAKE_SAMPLE,
                (auv, ob, waypoint, sensor),
                c["take_image_duration" if image else "take_sample_duration"],
                c["action_min_energy"],
                c["action_energy"],
                image_units=units if image else 0,
                sample_units=0 if image else units,
            )
            out.extend([spec] * takes)
        actions = tuple(out)
        memo[key] = actions
        return actions

    def fill_energy(
        self, auv: str, waypoint: str, image_takes: int, sample_takes: int
    ) -> tuple[Fraction, Fraction]:
        """``(required on arrival, drain)`` of a fill step (under the energy model)."""
        return _energy_profile(
            self.fill_actions(auv, waypoint, image_takes, sample_takes),
            self.safe_reserve,
            self._vehicle_numbers[auv].held_back,
        )

    def transmit_energy(self, auv: str, image: bool, sample: bool) -> tuple[Fraction, Fraction]:
        """``(required on arrival, drain)`` of a transmission step (under the energy model)."""
        return _energy_profile(
            self.send_actions(auv, image, sample),
            self.safe_reserve,
            self._vehicle_numbers[auv].held_back,
        )

    def send_floor(self, auv: str, image: bool) -> Fraction:
        """Least energy at the start of one send (:meth:`action_floor` of it)."""
        (action,) = self.send_actions(auv, image, not image)
        return self.action_floor(auv, action)

    @property
    def _tc(self) -> str:
        tc = self.mission.transmission_centre
        if tc is None:
            raise ValueError("the mission has no transmission centre")
        return tc.waypoint

    @property
    def transmission_centre(self) -> str | None:
        tc = self.mission.transmission_centre
        return tc.waypoint if tc is not None else None

    def can_transmit(self, auv: str) -> bool:
        """Whether ``auv`` may act at the transmission centre."""
        tc = self.transmission_centre
        return tc is not None and self.mission.may_act(auv, tc)

    @property
    def needs_transmission(self) -> bool:
        """Whether the mission has a ``data`` goal (some AUV must send once)."""
        return any(g.kind is GoalKind.DATA for g in self.mission.goals)

    # -- the ASV --------------------------------------------------------------

    def asv_nav_duration(self, a: str, b: str) -> Fraction:
        """``asv_wamv_navigate`` duration: ``d(a, b) / asv_speed * time_addition_factor``."""
        key = ("asv", a, b)
        memo = self._memo
        value = memo.get(key)
        if value is None:
            asv = self.mission.asv
            if asv is None:
                raise ValueError("the mission has no ASV")
            factor = self._constants["time_addition_factor"] / to_fraction(asv.speed)
            value = self.distance(a, b) * factor
            memo[key] = value
        assert isinstance(value, Fraction)
        return value

    def redeploy_waypoint(self, dock: str) -> str:
        """The waypoint the ASV sails to and back from to be deployed again at ``dock``.

        The domain consumes ``robot_surface_deployed`` at the end of each refuel
        and a navigation from a waypoint to itself has zero duration, which VAL
        rejects; so a second refuel at the same dock needs a real round trip.
        The nearest other waypoint (by distance, then name) is used.
        """
        return self._redeploy[dock]

    @cached_property
    def _redeploy(self) -> dict[str, str]:
        out: dict[str, str] = {}
        m = self.mission
        # Distances are compared as the mission's floats: the exact value of a
        # float is its shortest decimal text, a strictly increasing map, so the
        # order (and the choice) is that of the exact distances.
        for d in m.dock_waypoints:
            best: tuple[float, str] | None = None
            for w in m.waypoint_names:
                if w == d or not m.has_distance(d, w) or not m.has_distance(w, d):
                    continue
                dist = m.distance(d, w)
                if dist <= 0:
                    continue
                if best is None or (dist, w) < best:
                    best = (dist, w)
            if best is not None:
                out[d] = best[1]
        return out

    def asv_transfer(self, frm: str | None, dock: str) -> Fraction:
        """ASV sailing time to be deployed at ``dock`` coming from ``frm``.

        ``frm`` is the previous dock served, or ``None`` for the ASV's start.
        From a different waypoint this is one navigation; from the same
        waypoint (or the start at that dock) a round trip via
        :meth:`redeploy_waypoint` (separations between the legs excluded).
        """
        asv = self.mission.asv
        if asv is None:
            raise ValueError("the mission has no ASV")
        origin = asv.start if frm is None else frm
        if origin != dock:
            return self.asv_nav_duration(origin, dock)
        w = self.redeploy_waypoint(dock)
        return self.asv_nav_duration(dock, w) + self.asv_nav_duration(w, dock)

    # -- summaries ------------------------------------------------------------

    @property
    def group_count(self) -> int:
        return len(self.groups)


def _visit_actions(mission: Mission, auv: AUV, group: VisitGroup) -> tuple[ActionSpec, ...]:
    c = mission.constants
    speed = to_fraction(auv.speed)
    rate = to_fraction(auv.consumption_rate)
    ob = mission.observation_point(group.observation_point)
    wp = group.waypoint
    kinds = {g.kind for g in group.goals}
    act_energy = to_fraction(c.action_energy)
    act_min = to_fraction(c.action_min_energy)
    out: list[ActionSpec] = []
    if GoalKind.EXPLORE in kinds:
        perimeter = to_fraction(c.circle_perimeter)
        out.append(
            ActionSpec(
                Action.EXPLORE,
                (auv.name, wp, ob.name),
                perimeter / speed * to_fraction(c.explore_time_factor),
                perimeter * rate + to_fraction(c.navigation_reserve),
                perimeter * rate,
            )
        )
    if GoalKind.IMAGE in kinds:
        assert auv.camera is not None and ob.image_data is not None
        out.append(
            ActionSpec(
                Action.TAKE_IMAGE,
                (auv.name, ob.name, wp, auv.camera),
                to_fraction(c.take_image_duration),
                act_min,
                act_energy,
                image_units=ob.image_data,
            )
        )
    if GoalKind.SAMPLE in kinds:
        assert auv.perception_sensor is not None and ob.sample_data is not None
        out.append(
            ActionSpec(
                Action.TAKE_SAMPLE,
                (auv.name, ob.name, wp, auv.perception_sensor),
                to_fraction(c.take_sample_duration),
                act_min,
                act_energy,
                sample_units=ob.sample_data,
            )
        )
    if GoalKind.TARGET in kinds:
        assert auv.camera is not None
        out.append(
            ActionSpec(
                Action.APPROACH,
                (auv.name, ob.name, wp),
                to_fraction(c.target_approach_duration),
                act_min,
                act_energy,
            )
        )
        out.append(
            ActionSpec(
                Action.IDENTIFY,
                (auv.name, ob.name, wp, auv.camera),
                to_fraction(c.target_id_duration),
                act_min,
                act_energy,
                image_units=1,
            )
        )
    return tuple(out)


def _group_goals(mission: Mission) -> list[VisitGroup]:
    by_ob: dict[str, list[Goal]] = {}
    for g in mission.goals:
        if g.kind is GoalKind.DATA:
            continue
        by_ob.setdefault(g.target, []).append(g)
    groups: list[VisitGroup] = []
    for ob_name, goals in by_ob.items():
        kinds = {g.kind for g in goals}
        wp = mission.observation_point(ob_name).waypoint
        split_target = GoalKind.TARGET in kinds and GoalKind.IMAGE in kinds
        parts: list[list[Goal]]
        if split_target:
            parts = [
                [g for g in goals if g.kind is not GoalKind.TARGET],
                [g for g in goals if g.kind is GoalKind.TARGET],
            ]
        else:
            parts = [goals]
        parts = [piece for part in parts for piece in _by_sensor(mission, wp, part)]
        for part in parts:
            caps: set[Capability] = set()
            for g in part:
                caps |= g.kind.capabilities
            order = [GoalKind.EXPLORE, GoalKind.IMAGE, GoalKind.SAMPLE, GoalKind.TARGET]
            part_sorted = tuple(sorted(part, key=lambda g: order.index(g.kind)))
            groups.append(VisitGroup(len(groups), ob_name, wp, part_sorted, frozenset(caps)))
    return groups


def _by_sensor(mission: Mission, waypoint: str, goals: list[Goal]) -> list[list[Goal]]:
    """``goals`` as one group, or split by sensor where no AUV that may act at
    ``waypoint`` carries every sensor they need: the camera's goals with the
    exploration (which needs no sensor), then the perception sensor's."""
    needed: set[Capability] = set()
    for g in goals:
        needed |= g.kind.capabilities
    if len(needed) < 2 or any(
        needed <= a.capabilities and mission.may_act(a.name, waypoint) for a in mission.auvs
    ):
        return [goals]
    camera = [g for g in goals if Capability.PERCEPTION not in g.kind.capabilities]
    perception = [g for g in goals if Capability.PERCEPTION in g.kind.capabilities]
    return [part for part in (camera, perception) if part]


def _infeasible_reason(mission: Mission, auv: AUV, group: VisitGroup) -> str | None:
    if not group.capabilities <= auv.capabilities:
        missing = ", ".join(sorted(c.value for c in group.capabilities - auv.capabilities))
        return f"lacks {missing}"
    if not mission.may_act(auv.name, group.waypoint):
        return f"may not act at {group.waypoint} (rexrov_can_act)"
    ob = mission.observation_point(group.observation_point)
    kinds = {g.kind for g in group.goals}
    if GoalKind.IMAGE in kinds and ob.image_data is None:
        return f"ob_image_capture of {ob.name} is undefined"
    if GoalKind.SAMPLE in kinds and ob.sample_data is None:
        return f"ob_sample_inspection of {ob.name} is undefined"
    return None


def check_energy_options(
    energy_model: object, energy_margin: object
) -> tuple[EnergyModel, Fraction]:
    """``(model, margin)`` as :class:`EnergyModel` and an exact fraction.

    Raises
    ------
    CpfleetInputError
        When the model is not ``"safe"`` or ``"domain"``, or the margin is not
        a finite number in ``[0, 1)``.
    """
    try:
        model = EnergyModel(str(energy_model) if isinstance(energy_model, str) else "")
    except ValueError:
        choices = ", ".join(m.value for m in EnergyModel)
        raise CpfleetInputError(
            f"energy_model must be one of {choices}, got {energy_model!r}", field="energy_model"
        ) from None
    ok = (
        not isinstance(energy_margin, bool)
        and isinstance(energy_margin, int | float | Fraction)
        and math.isfinite(energy_margin)
        and 0 <= energy_margin < 1
    )
    if not ok:
        raise CpfleetInputError(
            f"energy_margin must be a number in [0, 1) (a fraction of the capacity), "
            f"got {energy_margin!r}",
            field="energy_margin",
        )
    assert isinstance(energy_margin, int | float | Fraction)
    return model, to_fraction(energy_margin)


def least_sends(initial: int, units: int, capacity: int) -> int:
    """Sends a store needs at least: ``ceil((initial + units - capacity) / capacity)^+``.

    A send needs the store exactly full and empties it, and the store may end
    full, so a store of ``capacity`` starting at ``initial`` that collects
    ``units`` is sent at least this often (0 for a store of no capacity).
    """
    if capacity <= 0:
        return 0
    return max(0, -(-(initial + units - capacity) // capacity))


def compile_instance(
    mission: Mission,
    energy_model: EnergyModel | str = EnergyModel.DOMAIN,
    energy_margin: float | Fraction = 0.0,
) -> PlanningInstance:
    """Compile ``mission`` into a :class:`PlanningInstance`.

    Visit groups no AUV can perform (capability, ``rexrov_can_act``, undefined
    capture fluents) are listed in :attr:`PlanningInstance.unassignable` with
    the reason per AUV, so callers can report the mission infeasible.

    ``energy_model`` (``"safe"`` or ``"domain"``) and ``energy_margin`` (a
    fraction ``F`` of the capacity in ``[0, 1)``) fix the energy rules (the
    module docstring's "Energy models"); :func:`check_energy_options` says
    what it raises on bad values.  This low-level default is the domain's
    model, the rules as published; :func:`cpfleet.solve` and the command
    line plan with the safe model unless told otherwise.
    """
    model, margin = check_energy_options(energy_model, energy_margin)
    reserve = (
        to_fraction(mission.constants.navigation_reserve) if model is EnergyModel.SAFE else None
    )
    groups = _group_goals(mission)
    options: dict[str, list[VisitOption]] = {a.name: [] for a in mission.auvs}
    unassignable: list[tuple[VisitGroup, str]] = []
    for group in groups:
        reasons = []
        for auv in mission.auvs:
            why = _infeasible_reason(mission, auv, group)
            if why is not None:
                reasons.append(f"{auv.name} {why}")
                continue
            actions = _visit_actions(mission, auv, group)
            held_back = margin * to_fraction(auv.energy_capacity)
            required, used = _energy_profile(actions, reserve, held_back)
            options[auv.name].append(
                VisitOption(
                    group=group,
                    auv=auv.name,
                    actions=actions,
                    duration=sum((a.duration for a in actions), Fraction(0)),
                    energy_required=required,
                    energy_used=used,
                    image_units=sum(a.image_units for a in actions),
                    sample_units=sum(a.sample_units for a in actions),
                    must_navigate_in=any(a.name == Action.EXPLORE for a in actions),
                )
            )
        if not any(o.group is group for opts in options.values() for o in opts):
            unassignable.append((group, "; ".join(reasons)))
    return PlanningInstance(
        mission=mission,
        groups=tuple(groups),
        options={k: tuple(v) for k, v in options.items()},
        unassignable=tuple(unassignable),
        energy_model=model,
        energy_margin=margin,
    )
