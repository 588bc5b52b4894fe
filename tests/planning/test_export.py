"""Exported plans of hand-made schedules are valid (checker and VAL, both domains)."""

from __future__ import annotations

import dataclasses
import itertools
from pathlib import Path

import pytest
from missions import assert_valid_cpfleet, assert_valid_published, line_mission

from cpfleet.planning.export import ScheduleError, export_schedule, schedule_to_plan
from cpfleet.planning.instance import SEPARATION, compile_instance
from cpfleet.planning.schedule import Schedule, Step


def refuel_route() -> tuple[Step, ...]:
    return (
        Step.goal(0, "wp21"),
        Step.goal(1, "wp22"),
        Step.goal(2, "wp22"),
        Step.goal(3, "wp23"),
        Step.refuel("wp11"),
        Step.goal(4, "wp24"),
        Step.transmit("wp20", image=True, sample=False),
    )


def test_single_auv_with_refuel_and_send(validate_binary: Path, reference_dir: Path) -> None:
    m = line_mission(capacity=40)
    inst = compile_instance(m)
    plan = schedule_to_plan(inst, Schedule({"rexrov1": refuel_route()}))
    names = [a.name for a in plan]
    assert names.count("asv_wamv_navigate") == 1
    assert names.count("rexrov_refuelling") == 1 and names.count("rexrov_undock") == 1
    refuel = next(a for a in plan if a.name == "rexrov_refuelling")
    asv = next(a for a in plan if a.name == "asv_wamv_navigate")
    assert refuel.start >= asv.end + SEPARATION
    assert refuel.args == ("wamv1", "rexrov1", "wp23", "wp11")
    for a in plan:
        assert (a.start * 1000).denominator == 1 and (a.duration * 1000).denominator == 1
    assert_valid_cpfleet(m, plan)
    assert_valid_published(m, plan, reference_dir)


def test_second_refuel_at_a_dock_redeploys_the_asv(validate_binary: Path) -> None:
    m = line_mission(capacity=40, auvs=2, data_goal=False)
    m = m.replace(auvs=(m.auvs[0], dataclasses.replace(m.auvs[1], initial_energy=33.0)))
    inst = compile_instance(m)
    # both AUVs burn their battery below 30 % and refuel at wp11
    s = Schedule(
        {
            "rexrov1": (
                Step.goal(0, "wp21"),
                Step.goal(1, "wp22"),
                Step.goal(2, "wp22"),
                Step.goal(3, "wp23"),
                Step.refuel("wp11"),
            ),
            "rexrov2": (Step.goal(4, "wp24"), Step.refuel("wp11")),
        }
    )
    ex = export_schedule(inst, s, order="dispatch")
    navs = [a for a in ex.plan if a.name == "asv_wamv_navigate"]
    assert len(navs) == 3  # to the dock, then away and back
    assert navs[1].args[1] == "wp11" and navs[2].args[2] == "wp11"
    refuels = sorted((a for a in ex.plan if a.name == "rexrov_refuelling"), key=lambda a: a.start)
    assert navs[1].start >= refuels[0].end + SEPARATION
    assert refuels[1].start >= navs[2].end + SEPARATION
    assert_valid_cpfleet(m, ex.plan)


def test_channel_serves_one_send_at_a_time(validate_binary: Path) -> None:
    m = line_mission(auvs=2, image_capacity=1, data_goal=True)
    inst = compile_instance(m)
    s = Schedule(
        {
            "rexrov1": (Step.goal(0, "wp21"), Step.transmit("wp20", image=True, sample=False)),
            "rexrov2": (
                Step.goal(4, "wp24"),
                Step.transmit("wp20", image=True, sample=False),
                Step.goal(3, "wp23"),
                Step.transmit("wp20", image=True, sample=False),
                Step.goal(1, "wp22"),
                Step.transmit("wp20", image=True, sample=False),
                Step.goal(2, "wp22"),
            ),
        }
    )
    s = Schedule(
        {
            "rexrov1": (Step.goal(0, "wp21"), Step.transmit("wp20", image=True, sample=False)),
            "rexrov2": (
                Step.goal(4, "wp24"),
                Step.transmit("wp20", image=True, sample=False),
                Step.goal(3, "wp23"),
                Step.transmit("wp20", image=True, sample=False),
                Step.goal(1, "wp22"),
                Step.transmit("wp20", image=True, sample=False),
                Step.goal(2, "wp22"),
                Step.transmit("wp20", image=True, sample=False),
            ),
        }
    )
    ex = export_schedule(inst, s)
    sends = sorted((a for a in ex.plan if a.name.startswith("rexrov_send")), key=lambda a: a.start)
    assert len(sends) == 5
    for a, b in itertools.pairwise(sends):
        assert b.start >= a.end + SEPARATION
    assert_valid_cpfleet(m, ex.plan)


def test_planned_orders_are_followed_and_contradictions_reported() -> None:
    m = line_mission(auvs=2, image_capacity=1)
    inst = compile_instance(m)
    r1 = (Step.goal(0, "wp21"), Step.transmit("wp20", image=True, sample=False, start=900))
    r2 = (Step.goal(3, "wp23"), Step.transmit("wp20", image=True, sample=False, start=100))
    ex = export_schedule(inst, Schedule({"rexrov1": r1, "rexrov2": r2}), order="planned")
    assert ex.send_order == (("rexrov2", 1), ("rexrov1", 1))
    # a planned order that contradicts a route: rexrov2 sends twice, planned in reverse
    r2 = (
        Step.goal(3, "wp23"),
        Step.transmit("wp20", image=True, sample=False, start=500),
        Step.goal(4, "wp24"),
        Step.transmit("wp20", image=True, sample=False, start=100),
    )
    with pytest.raises(ScheduleError, match="contradict"):
        export_schedule(inst, Schedule({"rexrov1": r1, "rexrov2": r2}), order="planned")


def test_invalid_route_is_refused() -> None:
    inst = compile_instance(line_mission(capacity=40))
    with pytest.raises(ScheduleError, match="rexrov1"):
        schedule_to_plan(inst, Schedule({"rexrov1": (Step.refuel("wp11"),)}))
    inst = compile_instance(line_mission(asv=False))
    with pytest.raises(ScheduleError):
        schedule_to_plan(inst, Schedule({"rexrov1": (Step.refuel("wp11"),)}))
