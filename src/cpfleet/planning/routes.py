"""Exact evaluation of one AUV's route under the domain's rules.

A route is a tuple of :class:`~cpfleet.planning.schedule.Step` s.  Walking it
from the AUV's initial state (start waypoint, initial energy and storage)
applies the rules of :mod:`cpfleet.planning.instance` with the planners'
:data:`~cpfleet.planning.instance.ENERGY_MARGIN` ``m`` on every energy
inequality:

* **navigation** ``p -> w`` (between steps at different waypoints, except into a
  refuel, and for a pure navigation step, which does nothing else): a distance
  must exist, ``rexrov_can_act(auv, w)``, the duration must be
  positive, and ``e >= d(p, w) * rate + reserve + m``; then ``e -= d(p, w) * rate``
  and ``w`` becomes inspected;
* **goal visit**: the AUV must have an option for the group; if the visit
  explores, the AUV must have navigated into the waypoint at some point of the
  route (``rexrov_point_inspected``); ``e >= energy_required + m``; the stores
  must hold ``level + units <= capacity``; then ``e -= energy_used``;
* **transmission** at the TC: ``rexrov_can_act(auv, TC)``; each sent store must be
  exactly full (``level == capacity``) and reset to 0; energy as for a visit with
  the send actions;
* **fill** at a waypoint (after a navigation there when the AUV is elsewhere):
  the AUV must be able to take data of each kind there
  (:meth:`~cpfleet.planning.instance.PlanningInstance.fill_unit`), each take
  needs ``level < capacity`` at its start and the stores must end at
  ``level + takes * units <= capacity``; energy as for a visit with the takes;
* **refuel** from the current waypoint ``p``: the step's dock must be
  ``refuel_dock(auv, p)`` and ``d(p, dock) * rate + m <= e <= threshold * capacity - m``
  (when the refuel sails first, ``d * rate + reserve + m <= e <= threshold *
  capacity + d * rate - m``); then ``e = capacity - undock_energy`` and the AUV
  is at the dock.

The route's distance is the AUV's share of the plan's travelled distance
(:meth:`~cpfleet.plan.timed_plan.TimedPlan.total_distance`): navigation legs,
refuelling legs and the circle of every exploration.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from fractions import Fraction

from cpfleet.planning.instance import ENERGY_MARGIN, PlanningInstance, StepKind
from cpfleet.planning.schedule import Schedule, Step
from cpfleet.vocabulary import to_fraction

__all__ = ["RouteEvaluation", "coverage_problems", "evaluate_route", "evaluate_schedule"]


@dataclass(frozen=True, slots=True)
class RouteEvaluation:
    """What walking a route through the domain's rules gives.

    Attributes
    ----------
    auv
        The AUV's name.
    feasible
        Whether every rule holds along the route.
    reason
        Why not (``None`` when feasible), naming the step.
    failed_step
        Index of the first step that breaks a rule (``None`` when feasible).
    energy_before, energy_after
        Energy when each step begins (before its navigation) and when its last
        action ends; evaluated steps only (up to the failing one, excluded).
    image_levels, sample_levels
        Store levels after each evaluated step.
    distance
        Travelled distance of the evaluated steps (see the module docstring).
    energy_used
        Total energy drained by the evaluated steps' actions (refuels excluded).
    min_margin
        Smallest slack of an energy inequality over the evaluated steps
        (``energy - bound`` for lower bounds, ``bound - energy`` for the refuel's
        upper bound, without the planners' margin); ``None`` when no inequality
        was met.
    final_energy, final_image, final_sample, final_waypoint
        The AUV's state after the evaluated steps.
    """

    auv: str
    feasible: bool
    reason: str | None
    failed_step: int | None
    energy_before: tuple[Fraction, ...]
    energy_after: tuple[Fraction, ...]
    image_levels: tuple[int, ...]
    sample_levels: tuple[int, ...]
    distance: Fraction
    energy_used: Fraction
    min_margin: Fraction | None
    final_energy: Fraction
    final_image: int
    final_sample: int
    final_waypoint: str


class _RuleError(Exception):
    def __init__(self, index: int, message: str) -> None:
        super().__init__(message)
        self.index = index
        self.message = message


def evaluate_route(instance: PlanningInstance, auv: str, route: Sequence[Step]) -> RouteEvaluation:
    """Walk ``route`` of ``auv`` through the domain's rules (see the module docstring).

    Parameters
    ----------
    instance
        The compiled mission.
    auv
        Name of the AUV flying the route.
    route
        Its steps, in order.

    Returns
    -------
    RouteEvaluation
        Feasibility, the first broken rule and the energy and storage profile.
    """
    mission = instance.mission
    vehicle = mission.auv(auv)
    perimeter = to_fraction(mission.constants.circle_perimeter)
    assert vehicle.initial_energy is not None
    energy = to_fraction(vehicle.initial_energy)
    image = vehicle.initial_image_data
    sample = vehicle.initial_sample_data
    position = vehicle.start
    inspected: set[str] = set()
    distance = Fraction(0)
    used = Fraction(0)
    margins: list[Fraction] = []
    before: list[Fraction] = []
    after: list[Fraction] = []
    images: list[int] = []
    samples: list[int] = []

    def need(index: int, have: Fraction, bound: Fraction, what: str) -> None:
        slack = have - bound
        margins.append(slack)
        if slack < ENERGY_MARGIN:
            raise _RuleError(
                index,
                f"{what} needs energy >= {float(bound):.6g} (+ margin {float(ENERGY_MARGIN):g}), "
                f"has {float(have):.6g}",
            )

    def navigate(index: int, to: str) -> None:
        nonlocal energy, position, distance, used
        if not instance.can_navigate(auv, position, to):
            if not mission.may_act(auv, to):
                raise _RuleError(index, f"{auv} may not act at {to} (rexrov_can_act)")
            raise _RuleError(index, f"no distance from {position} to {to}")
        if instance.nav_duration(auv, position, to) <= 0:
            raise _RuleError(index, f"navigation {position} -> {to} would last 0 s")
        need(
            index, energy, instance.nav_min_energy(auv, position, to), f"navigate {position}->{to}"
        )
        drain = instance.nav_energy(auv, position, to)
        energy -= drain
        used += drain
        distance += instance.distance(position, to)
        position = to
        inspected.add(to)

    index = -1
    try:
        for index, step in enumerate(route):
            before.append(energy)
            label = f"step {index} ({step})"
            if step.kind is StepKind.GOAL:
                assert step.group is not None
                option = instance.option(auv, step.group)
                if option is None:
                    raise _RuleError(
                        index, f"{label}: {auv} cannot perform visit group {step.group}"
                    )
                if option.waypoint != step.waypoint:
                    raise _RuleError(
                        index, f"{label}: visit group {step.group} is at {option.waypoint}"
                    )
                if position != step.waypoint:
                    navigate(index, step.waypoint)
                if option.must_navigate_in and step.waypoint not in inspected:
                    raise _RuleError(
                        index,
                        f"{label}: exploring needs rexrov_point_inspected({step.waypoint}); "
                        f"{auv} never navigated into it",
                    )
                need(index, energy, option.energy_required, label)
                cap_i, cap_s = vehicle.image_capacity, vehicle.sample_capacity
                if image + option.image_units > cap_i:
                    raise _RuleError(
                        index,
                        f"{label}: image store {image}/{cap_i} cannot take "
                        f"{option.image_units} more",
                    )
                if sample + option.sample_units > cap_s:
                    raise _RuleError(
                        index,
                        f"{label}: sample store {sample}/{cap_s} cannot take "
                        f"{option.sample_units} more",
                    )
                energy -= option.energy_used
                used += option.energy_used
                image += option.image_units
                sample += option.sample_units
                if option.must_navigate_in:
                    distance += perimeter
            elif step.kind is StepKind.TRANSMIT:
                tc = instance.transmission_centre
                if tc is None or step.waypoint != tc:
                    raise _RuleError(
                        index, f"{label}: {step.waypoint} is not the transmission centre"
                    )
                if not instance.can_transmit(auv):
                    raise _RuleError(index, f"{label}: {auv} may not act at {tc} (rexrov_can_act)")
                if position != tc:
                    navigate(index, tc)
                if step.send_image and image != vehicle.image_capacity:
                    raise _RuleError(
                        index,
                        f"{label}: sending images needs a full store, has "
                        f"{image}/{vehicle.image_capacity}",
                    )
                if step.send_sample and sample != vehicle.sample_capacity:
                    raise _RuleError(
                        index,
                        f"{label}: sending samples needs a full store, has "
                        f"{sample}/{vehicle.sample_capacity}",
                    )
                required, drain = instance.transmit_energy(auv, step.send_image, step.send_sample)
                need(index, energy, required, label)
                energy -= drain
                used += drain
                if step.send_image:
                    image = 0
                if step.send_sample:
                    sample = 0
            elif step.kind is StepKind.FILL:
                if position != step.waypoint:
                    navigate(index, step.waypoint)
                for of_images, takes in ((True, step.fill_image), (False, step.fill_sample)):
                    if not takes:
                        continue
                    kind = "image" if of_images else "sample"
                    unit = instance.fill_unit(auv, step.waypoint, of_images)
                    if unit is None:
                        raise _RuleError(
                            index, f"{label}: {auv} cannot take {kind}s at {step.waypoint}"
                        )
                    level, cap = (
                        (image, vehicle.image_capacity)
                        if of_images
                        else (sample, vehicle.sample_capacity)
                    )
                    if level + takes * unit[1] > cap:
                        raise _RuleError(
                            index,
                            f"{label}: {kind} store {level}/{cap} cannot take "
                            f"{takes * unit[1]} more",
                        )
                required, drain = instance.fill_energy(
                    auv, step.waypoint, step.fill_image, step.fill_sample
                )
                need(index, energy, required, label)
                energy -= drain
                used += drain
                for spec in instance.fill_actions(
                    auv, step.waypoint, step.fill_image, step.fill_sample
                ):
                    image += spec.image_units
                    sample += spec.sample_units
            elif step.kind is StepKind.NAVIGATE:
                if position == step.waypoint:
                    raise _RuleError(index, f"{label}: {auv} is already at {step.waypoint}")
                navigate(index, step.waypoint)
            else:
                dock = instance.refuel_dock(auv, position)
                if dock is None:
                    raise _RuleError(
                        index,
                        f"{label}: {auv} cannot refuel from {position} (no close_to dock, no "
                        "ASV, or no rexrov_can_act at the dock)",
                    )
                if dock != step.waypoint:
                    raise _RuleError(
                        index,
                        f"{label}: from {position} {auv} refuels at {dock}, not {step.waypoint}",
                    )
                need(index, energy, instance.refuel_min_energy(auv, position, dock), label)
                top = instance.refuel_start_max_energy(auv, position, dock)
                slack = top - energy
                margins.append(slack)
                if slack < ENERGY_MARGIN:
                    raise _RuleError(
                        index,
                        f"{label}: refuelling needs energy <= {float(top):.6g} (bound - margin "
                        f"{float(ENERGY_MARGIN):g}), has {float(energy):.6g}",
                    )
                distance += instance.distance(position, dock)
                used += to_fraction(mission.constants.undock_energy)
                energy = instance.energy_after_refuel(auv)
                position = dock
            after.append(energy)
            images.append(image)
            samples.append(sample)
    except _RuleError as failure:
        return RouteEvaluation(
            auv=auv,
            feasible=False,
            reason=failure.message,
            failed_step=failure.index,
            energy_before=tuple(before[: failure.index]),
            energy_after=tuple(after),
            image_levels=tuple(images),
            sample_levels=tuple(samples),
            distance=distance,
            energy_used=used,
            min_margin=min(margins) if margins else None,
            final_energy=energy,
            final_image=image,
            final_sample=sample,
            final_waypoint=position,
        )
    return RouteEvaluation(
        auv=auv,
        feasible=True,
        reason=None,
        failed_step=None,
        energy_before=tuple(before),
        energy_after=tuple(after),
        image_levels=tuple(images),
        sample_levels=tuple(samples),
        distance=distance,
        energy_used=used,
        min_margin=min(margins) if margins else None,
        final_energy=energy,
        final_image=image,
        final_sample=sample,
        final_waypoint=position,
    )


def evaluate_schedule(instance: PlanningInstance, schedule: Schedule) -> dict[str, RouteEvaluation]:
    """:func:`evaluate_route` of every AUV of the mission (missing routes are empty)."""
    return {
        a.name: evaluate_route(instance, a.name, schedule.routes.get(a.name, ()))
        for a in instance.auvs
    }


def coverage_problems(instance: PlanningInstance, schedule: Schedule) -> list[str]:
    """What keeps ``schedule`` from achieving the mission's goals, route rules aside.

    Every visit group must be visited exactly once (by any AUV), and a mission
    with a ``data`` goal needs at least one transmission.  Routes of AUVs the
    mission does not have are reported too.

    Returns
    -------
    list of str
        One message per problem; empty when the goals are covered.
    """
    problems: list[str] = []
    names = {a.name for a in instance.auvs}
    for auv in schedule.routes:
        if auv not in names:
            problems.append(f"route of unknown AUV {auv!r}")
    seen: dict[int, list[str]] = {}
    for auv, _, step in schedule.steps():
        if step.group is not None:
            seen.setdefault(step.group, []).append(auv)
    for group in instance.groups:
        who = seen.get(group.index, [])
        if not who:
            problems.append(f"visit group {group.index} ({group.name}) is not visited")
        elif len(who) > 1:
            problems.append(
                f"visit group {group.index} ({group.name}) is visited {len(who)} times "
                f"({', '.join(who)})"
            )
    for index in seen:
        if not 0 <= index < instance.group_count:
            problems.append(f"unknown visit group {index}")
    if instance.needs_transmission and schedule.count(StepKind.TRANSMIT) == 0:
        problems.append("the data goal needs at least one transmission")
    return problems
