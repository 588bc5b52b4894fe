"""Route evaluation catches each rule of the domain."""

from __future__ import annotations

from fractions import Fraction

import pytest
from missions import line_mission

from cpfleet.mission import AUV
from cpfleet.planning.instance import PlanningInstance, compile_instance
from cpfleet.planning.routes import coverage_problems, evaluate_route
from cpfleet.planning.schedule import Schedule, Step


@pytest.fixture
def inst() -> PlanningInstance:
    return compile_instance(line_mission(capacity=40))


def goal(inst: PlanningInstance, i: int) -> Step:
    return Step.goal(i, inst.groups[i].waypoint)


def test_feasible_route_profile(inst: PlanningInstance) -> None:
    route = (
        goal(inst, 0),
        goal(inst, 1),
        goal(inst, 2),
        goal(inst, 3),
        Step.refuel("wp11"),
        goal(inst, 4),
        Step.transmit("wp20", image=True, sample=False),
    )
    ev = evaluate_route(inst, "rexrov1", route)
    assert ev.feasible, ev.reason
    # 40 - 40 m * 0.1 - (5.024 + 0.2)
    assert ev.energy_after[0] == Fraction("30.776")
    assert ev.energy_after[4] == Fraction("39.9")  # capacity - undock energy
    assert ev.image_levels == (1, 2, 3, 4, 4, 5, 0)
    assert ev.min_margin is not None and ev.min_margin > 0
    # 4 legs of 40 m, refuel leg, leg to wp24, leg to the TC, four circles
    assert ev.distance > 4 * 40 + 4 * Fraction("50.24")
    assert coverage_problems(inst, Schedule({"rexrov1": route})) == []


def test_refuel_above_threshold_is_rejected(inst: PlanningInstance) -> None:
    ev = evaluate_route(inst, "rexrov1", (goal(inst, 0), Step.refuel("wp11")))
    assert not ev.feasible
    assert ev.failed_step == 1
    assert "<= 12" in (ev.reason or "")


def test_refuel_at_the_wrong_dock_is_rejected() -> None:
    m = line_mission(capacity=40)
    inst = compile_instance(m)
    ev = evaluate_route(inst, "rexrov1", (Step.refuel("wp20"),))
    assert not ev.feasible and "refuels at wp11" in (ev.reason or "")


def test_navigation_energy_is_checked() -> None:
    inst = compile_instance(line_mission(capacity=25))
    # 160 m to wp24 needs 16 + reserve 10 > 25
    ev = evaluate_route(inst, "rexrov1", (Step.goal(4, "wp24"),))
    assert not ev.feasible and ev.failed_step == 0
    assert "navigate wp0->wp24" in (ev.reason or "")


def test_send_needs_a_full_store(inst: PlanningInstance) -> None:
    ev = evaluate_route(
        inst, "rexrov1", (goal(inst, 0), Step.transmit("wp20", image=True, sample=False))
    )
    assert not ev.feasible and "full store" in (ev.reason or "")


def test_store_overflow_is_rejected() -> None:
    inst = compile_instance(line_mission(image_capacity=1))
    ev = evaluate_route(inst, "rexrov1", (Step.goal(0, "wp21"), Step.goal(1, "wp22")))
    assert not ev.feasible and ev.failed_step == 1
    assert "image store 1/1" in (ev.reason or "")


def test_can_act_is_checked() -> None:
    m = line_mission()
    m = m.replace(can_act={"rexrov1": frozenset({"wp21", "wp22"})})
    inst = compile_instance(m)
    ev = evaluate_route(
        inst, "rexrov1", (Step.goal(0, "wp21"), Step.transmit("wp20", image=True, sample=False))
    )
    assert not ev.feasible and "rexrov_can_act" in (ev.reason or "")


def test_explore_needs_navigating_in() -> None:
    m = line_mission()
    auv = m.auvs[0]
    m = m.replace(auvs=(AUV(auv.name, "wp21", camera=auv.camera),))
    inst = compile_instance(m)
    ev = evaluate_route(inst, "rexrov1", (Step.goal(0, "wp21"),))
    assert not ev.feasible and "rexrov_point_inspected" in (ev.reason or "")
    # leaving and coming back is fine
    ev = evaluate_route(inst, "rexrov1", (Step.goal(1, "wp22"), Step.goal(0, "wp21")))
    assert ev.feasible, ev.reason


def test_visit_without_option_is_rejected() -> None:
    m = line_mission()
    auv = m.auvs[0]
    m = m.replace(auvs=(AUV(auv.name, auv.start),))  # no camera
    inst = compile_instance(m)
    ev = evaluate_route(inst, "rexrov1", (Step.goal(0, "wp21"),))
    assert not ev.feasible and "cannot perform" in (ev.reason or "")


def test_coverage_problems() -> None:
    inst = compile_instance(line_mission(auvs=2))
    s = Schedule({"rexrov1": (Step.goal(0, "wp21"),), "rexrov2": (Step.goal(0, "wp21"),)})
    problems = coverage_problems(inst, s)
    assert any("visited 2 times" in p for p in problems)
    assert any("not visited" in p for p in problems)
    assert any("transmission" in p for p in problems)
