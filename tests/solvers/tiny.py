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
from cpfleet.planning.instance import PlanningInstance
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
