"""Tiny hand-made missions for the CP-SAT model tests, and a plan-validity helper."""

from __future__ import annotations

import itertools
from collections.abc import Sequence
from fractions import Fraction

from cpfleet.checker import check_plan
from cpfleet.mission import (
    ASV,
    AUV,
    DockingPoint,
    Goal,
    GoalKind,
    Mission,
    ObservationPoint,
    TransmissionCentre,
    Waypoint,
)
from cpfleet.pddl.problem_writer import problem_to_pddl
from cpfleet.plan.timed_plan import TimedPlan
from cpfleet.planning.export import export_schedule
from cpfleet.planning.instance import PlanningInstance, StepKind
from cpfleet.planning.routes import evaluate_route
from cpfleet.planning.schedule import Schedule, Step
from cpfleet.resources import domain_path
from cpfleet.val import val_check_plan

#: Observation waypoints ``wp1..wp5`` (x, y), a dock ``wp9`` and the TC ``wp8``.
POINTS = ((30.0, 0.0), (60.0, 5.0), (45.0, 30.0), (80.0, 25.0), (20.0, 40.0))


def tiny_mission(
    *,
    goals: Sequence[tuple[str, int]] = (("explore", 1), ("explore", 2), ("explore", 3)),
    auvs: int = 1,
    initial_energy: float | None = None,
    capacity: float = 100.0,
    image_capacity: int = 5,
    asv: bool = True,
    dock: tuple[float, float] = (45.0, 10.0),
    starts: Sequence[str] | None = None,
) -> Mission:
    """AUVs at ``wp0`` (origin), observation points ``ob_k`` at ``wp_k`` (see ``POINTS``).

    ``goals`` are ``(kind, k)``; a ``("data", 0)`` goal asks for one transmission.
    """
    waypoints = [Waypoint("wp0", 0.0, 0.0)]
    waypoints += [Waypoint(f"wp{k}", x, y) for k, (x, y) in enumerate(POINTS, start=1)]
    waypoints += [Waypoint("wp8", -30.0, 0.0), Waypoint("wp9", *dock)]
    obs = [ObservationPoint(f"ob_{k}", f"wp{k}") for k in range(1, len(POINTS) + 1)]
    goal_list = [
        Goal(GoalKind.DATA, "wp8") if kind == "data" else Goal(GoalKind(kind), f"ob_{k}")
        for kind, k in goals
    ]
    fleet = tuple(
        AUV(
            f"rexrov{i}",
            starts[i - 1] if starts else "wp0",
            energy_capacity=capacity,
            initial_energy=initial_energy,
            image_capacity=image_capacity,
            camera=f"rexrov{i}_camera",
            perception_sensor=f"rexrov{i}_perception",
        )
        for i in range(1, auvs + 1)
    )
    return Mission(
        name="tiny",
        waypoints=tuple(waypoints),
        observation_points=tuple(obs),
        docks=(DockingPoint("wp9"),),
        transmission_centre=TransmissionCentre("wp8"),
        auvs=fleet,
        asv=ASV("wamv1", "wp0") if asv else None,
        goals=tuple(goal_list),
    )


def assert_plan_valid(mission: Mission, plan: TimedPlan) -> None:
    """The plan passes cpfleet's checker and VAL under cpfleet's domain."""
    problem = problem_to_pddl(mission)
    result = check_plan(domain_path(), problem, plan)
    assert result.valid, result.report(5)
    verdict = val_check_plan(domain_path().read_text(), problem, plan.to_text(3))
    assert verdict.valid, verdict.reason


def brute_force_goal_orders(
    instance: PlanningInstance, allocations: Sequence[dict[str, list[int]]]
) -> Fraction:
    """Least exported makespan over every order of every allocation (goal steps only)."""
    best: Fraction | None = None
    for alloc in allocations:
        per_auv = [
            [
                tuple(Step.goal(g, instance.groups[g].waypoint) for g in order)
                for order in itertools.permutations(groups)
            ]
            for groups in alloc.values()
        ]
        for combo in itertools.product(*per_auv):
            schedule = Schedule(dict(zip(alloc, combo, strict=True)))
            try:
                makespan = export_schedule(instance, schedule).makespan
            except ValueError:
                continue
            if best is None or makespan < best:
                best = makespan
    assert best is not None
    return best


def brute_force_routes(
    instance: PlanningInstance, auv: str, groups: Sequence[int], *, transmits: bool = False
) -> Fraction:
    """Least exported makespan of one AUV over every route of ``groups``.

    Every order of the visits, and in every gap (after a visit) nothing, a
    transmission (of the image store, the sample store or both), a refuel, or
    a transmission and a refuel in either order; the route must pass
    :func:`~cpfleet.planning.routes.evaluate_route`.  Only for a handful of
    groups (the routes grow as ``n! * 11**n``).  With ``transmits`` only the
    routes with a transmission count.
    """
    tc = instance.transmission_centre
    vehicle = instance.mission.auv(auv)
    best: Fraction | None = None
    for order in itertools.permutations(groups):
        sends = ("I", "S", "B")
        choices = ("", "R", *sends, *(t + "R" for t in sends), *("R" + t for t in sends))
        for gaps in itertools.product(choices, repeat=len(order)):
            route: list[Step] = []
            image, sample = vehicle.initial_image_data, vehicle.initial_sample_data
            here = vehicle.start
            ok = True
            for g, gap in zip(order, gaps, strict=True):
                option = instance.option(auv, g)
                assert option is not None
                route.append(Step.goal(g, option.waypoint))
                here = option.waypoint
                image += option.image_units
                sample += option.sample_units
                for station in gap:
                    if station != "R":
                        send_i, send_s = station in "IB", station in "SB"
                        if (
                            tc is None
                            or (send_i and image != vehicle.image_capacity)
                            or (send_s and sample != vehicle.sample_capacity)
                        ):
                            ok = False
                            break
                        route.append(Step.transmit(tc, image=send_i, sample=send_s))
                        image = 0 if send_i else image
                        sample = 0 if send_s else sample
                        here = tc
                    else:
                        dock = instance.refuel_dock(auv, here)
                        if dock is None:
                            ok = False
                            break
                        route.append(Step.refuel(dock))
                        here = dock
                if not ok:
                    break
            if not ok or not evaluate_route(instance, auv, route).feasible:
                continue
            if transmits and not any(s.kind is StepKind.TRANSMIT for s in route):
                continue
            schedule = Schedule(
                {a.name: (tuple(route) if a.name == auv else ()) for a in instance.auvs}
            )
            makespan = export_schedule(instance, schedule).makespan
            if best is None or makespan < best:
                best = makespan
    assert best is not None
    return best
