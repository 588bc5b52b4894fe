"""Small hand-made missions, validity assertions and spies shared by the planning tests."""

from __future__ import annotations

from pathlib import Path

import pytest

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
from cpfleet.planning import improve as improve_module
from cpfleet.resources import domain_path
from cpfleet.scenarios import apply_variant, generate
from cpfleet.val import val_check_plan


def line_mission(
    *,
    auvs: int = 1,
    capacity: float = 100.0,
    image_capacity: int = 5,
    data_goal: bool = True,
    asv: bool = True,
) -> Mission:
    """Four observation points in a row east of the start, one dock, the TC west.

    Goals: explore + image at ob_1..ob_4, a target at ob_2 and a data goal.
    AUVs have a camera and no perception sensor.
    """
    waypoints = (
        Waypoint("wp0", 0, 0),
        Waypoint("wp20", 100, -20),
        Waypoint("wp11", 60, 20),
        Waypoint("wp21", 40, 0),
        Waypoint("wp22", 80, 0),
        Waypoint("wp23", 120, 0),
        Waypoint("wp24", 160, 0),
    )
    obs = tuple(ObservationPoint(f"ob_{i}", f"wp2{i}") for i in range(1, 5))
    goals: list[Goal] = []
    for i in range(1, 5):
        goals.append(Goal(GoalKind.EXPLORE, f"ob_{i}"))
        goals.append(Goal(GoalKind.IMAGE, f"ob_{i}"))
    goals.append(Goal(GoalKind.TARGET, "ob_2"))
    if data_goal:
        goals.append(Goal(GoalKind.DATA, "wp20"))
    fleet = tuple(
        AUV(
            f"rexrov{k}",
            "wp0",
            energy_capacity=capacity,
            image_capacity=image_capacity,
            camera=f"rexrov{k}_camera",
        )
        for k in range(1, auvs + 1)
    )
    return Mission(
        name="line",
        waypoints=waypoints,
        observation_points=obs,
        docks=(DockingPoint("wp11"),),
        transmission_centre=TransmissionCentre("wp20"),
        auvs=fleet,
        asv=ASV("wamv1", "wp0") if asv else None,
        goals=tuple(goals),
    )


def assert_valid_cpfleet(mission: Mission, plan: TimedPlan, *, val: bool = True) -> None:
    """The plan is valid under cpfleet's domain (checker, and VAL when ``val``)."""
    problem = problem_to_pddl(mission)
    result = check_plan(domain_path(), problem, plan)
    assert result.valid, result.report(5)
    if val:
        verdict = val_check_plan(domain_path().read_text(), problem, plan.to_text(3))
        assert verdict.valid, verdict.reason


def assert_valid_published(mission: Mission, plan: TimedPlan, reference: Path) -> None:
    """The plan is valid under the published domain (checker and VAL)."""
    domain = reference / "icaps2019_domain.pddl"
    problem = problem_to_pddl(mission, flavour="icaps2019")
    result = check_plan(domain, problem, plan)
    assert result.valid, result.report(5)
    verdict = val_check_plan(domain.read_text(), problem, plan.to_text(3))
    assert verdict.valid, verdict.reason


def spy_chain_processes(monkeypatch: pytest.MonkeyPatch) -> dict[int, dict[str, object]]:
    """Replace the improvement search's chain processes by spies that run nothing.

    Returns the arguments each chain ``i >= 1`` was started with, by ``i``,
    filled in as :func:`~cpfleet.planning.improve.improve_schedule` starts them;
    every spied chain then fails, so the search's result is chain 0's.
    """
    started: dict[int, dict[str, object]] = {}

    class Spy:
        def __init__(self, index: int, arguments: dict[str, object]) -> None:
            started[index] = arguments

        def done(self) -> bool:
            return True

        def outcome(self) -> object:
            raise RuntimeError("not run")

        def close(self) -> None:
            pass

    monkeypatch.setattr(improve_module, "_ChainProcess", Spy)
    return started


def send_and_refuel_mission() -> Mission:
    """One AUV whose sixth image needs a send, and a refuel after it, first.

    A generated uniform platform (4 regions) with the paper's
    ``consumption-0.5`` variant, cut down to rexrov1 and the goals of ``ob_2``,
    ``ob_9``, ``ob_10``, ``ob_11`` and ``ob_12``: six takes into a store of
    five.  The TC ``wp10`` lies 85 to 93 m from every dock, so the AUV
    arrives there with at most 57.3 (from a full charge) and cannot sail
    from it to any visit (96 m and more, at 0.5 a metre over a reserve of 10);
    only a refuel that sails from the TC to dock ``wp6`` (its window) does.
    """
    mission = apply_variant(generate(None, regions=4, robots=3, seed=772806), "consumption-0.5")
    keep = {"ob_2", "ob_9", "ob_10", "ob_11", "ob_12"}
    return mission.replace(
        auvs=mission.auvs[:1], goals=tuple(g for g in mission.goals if g.target in keep)
    )


def transit_mission() -> Mission:
    """One AUV and one observation point beyond a charge of the dock before it.

    A generated platform (problem_3's task mix, 5 regions) with the paper's
    ``consumption-0.5`` variant, cut down to rexrov1 and the goals of ``ob_22``
    (explore and target at ``wp33``, region 3).  From the AUV's start region
    the only refuel in reach is at dock ``wp10``, 169 m from ``wp33``: a full
    battery arrives with 15.2, short of the 35.1 the exploration needs.  A
    pure navigation from ``wp10`` into the window of dock ``wp8`` (39 m from
    ``wp33``) and a second refuel there reach it.
    """
    mission = apply_variant(generate(3, regions=5, robots=4, seed=473780), "consumption-0.5")
    return mission.replace(
        auvs=mission.auvs[:1], goals=tuple(g for g in mission.goals if g.target == "ob_22")
    )
