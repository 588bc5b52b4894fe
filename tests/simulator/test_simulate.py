"""Executing timed plans in the kinematic simulator."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from sim_fixtures import SMALL_PLAN, small_mission_factory

from cpfleet.checker import check_plan
from cpfleet.exceptions import CpfleetInputError
from cpfleet.mission import Mission
from cpfleet.pddl.problem_writer import problem_to_pddl
from cpfleet.plan.timed_plan import TimedPlan, parse_plan
from cpfleet.resources import domain_path
from cpfleet.scenarios import generate
from cpfleet.simulator import (
    ActionStatus,
    EventKind,
    PlanRequest,
    Severity,
    SimulationConfig,
    heuristic_planner,
    replay_plan,
    simulate,
)


def _valid(mission: Mission, plan: TimedPlan) -> bool:
    return bool(check_plan(domain_path(), problem_to_pddl(mission), plan).valid)


def test_fixture_plan_is_valid(small_mission: Mission, small_plan: TimedPlan) -> None:
    assert _valid(small_mission, small_plan)


def test_nominal_execution_matches_the_plan(small_mission: Mission, small_plan: TimedPlan) -> None:
    sim = simulate(small_mission, small_plan)
    assert sim.executed_makespan == pytest.approx(float(small_plan.makespan), abs=sim.config.step)
    assert not sim.goals_lost
    assert len(sim.goals_achieved) == 3
    assert [e for e in sim.events if e.severity is not Severity.INFO] == []
    assert all(a.status is ActionStatus.DONE for a in sim.actions)
    # every action starts at its plan time (nothing pushed it)
    for a in sim.actions:
        assert a.start == pytest.approx(float(a.action.start), abs=1e-9)


def test_energy_matches_the_domain_at_action_ends(
    small_mission: Mission, small_plan: TimedPlan
) -> None:
    sim = simulate(small_mission, small_plan)
    trace = sim.traces["rexrov1"]
    profile = replay_plan(small_mission, small_plan)["rexrov1"]
    # the domain applies effects at the ends of actions; the simulator drains along
    # the way, so at every action end both agree (still water, no faults)
    got = trace.energy_at(profile.t[1:])
    np.testing.assert_allclose(got, profile.energy[1:], atol=1e-6)
    assert trace.energy is not None
    assert float(trace.energy.min()) >= 0.0
    # the domain's numbers: 35 - 3 (30 m) - 5.024 (circle) - 0.2 = 26.776 before the refuel
    assert profile.energy[3] == pytest.approx(26.776)


def test_vehicles_follow_tracks_and_hold_when_early(
    small_mission: Mission, small_plan: TimedPlan
) -> None:
    sim = simulate(small_mission, small_plan)
    tr = sim.traces["rexrov1"]
    # 30 m at 0.5 m/s with 0.1 m/s^2 ramps: 65 s, then it holds at wp1 until 180 s
    x, y = tr.position_at(np.array([64.0, 66.0, 120.0, 179.9]))
    assert x[0] < 30.0
    np.testing.assert_allclose(x[1:], 30.0, atol=1e-9)
    np.testing.assert_allclose(y[1:], 0.0, atol=1e-9)
    # the exploration circle (perimeter 50.24) reaches 2r = 16 m from wp1
    mask = (tr.t > 180.002) & (tr.t < 380.96)
    d = np.hypot(tr.x[mask] - 30.0, tr.y[mask])
    assert float(d.max()) == pytest.approx(50.24 / math.pi, rel=1e-3)
    # samples are at most one step apart
    assert float(np.diff(tr.t).max()) <= sim.config.step + 1e-9
    # the ASV sails to the dock
    asv = sim.traces["wamv1"]
    ax, ay = asv.position_at(np.array([95.0]))
    assert (float(ax[0]), float(ay[0])) == pytest.approx((0.0, 30.0))


def test_step_does_not_change_the_execution(small_mission: Mission, small_plan: TimedPlan) -> None:
    fine = simulate(small_mission, small_plan, step=0.1)
    coarse = simulate(small_mission, small_plan, step=5.0)
    assert fine.executed_makespan == pytest.approx(coarse.executed_makespan, abs=1e-9)
    assert fine.min_energy["rexrov1"] == pytest.approx(coarse.min_energy["rexrov1"], abs=1e-6)
    assert len(fine.traces["rexrov1"].t) > 5 * len(coarse.traces["rexrov1"].t)


def _one_leg() -> tuple[Mission, TimedPlan]:
    mission = small_mission_factory(initial_energy=100.0)
    plan = parse_plan("0.000: (rexrov_navigate rexrov1 wp0 wp1) [180.000]\n")
    return mission, plan


def test_head_current_slows_and_costs_more_energy() -> None:
    mission, plan = _one_leg()
    still = simulate(mission, plan)
    head = simulate(mission, plan, current=(-0.1, 0.0))
    tail = simulate(mission, plan, current=(0.25, 0.0))
    drain = {
        k: 100.0 - s.min_energy["rexrov1"]
        for k, s in (("still", still), ("head", head), ("tail", tail))
    }
    # energy per metre of ground = rate * s / g
    assert drain["still"] == pytest.approx(30 * 0.1)
    assert drain["head"] == pytest.approx(30 * 0.1 * 0.5 / 0.4)
    assert drain["tail"] == pytest.approx(30 * 0.1 * 0.5 / 0.75)
    assert [e.kind for e in head.events if e.kind is EventKind.ARRIVAL_LATE]
    assert [e.kind for e in tail.events if e.kind is EventKind.ARRIVAL_EARLY]
    assert not still.events_of(EventKind.ARRIVAL_LATE)
    # the vehicle holds until the planned end: the makespan is the plan's
    assert head.executed_makespan == pytest.approx(180.0)


def test_cross_current_too_strong_is_reported() -> None:
    mission, plan = _one_leg()
    sim = simulate(mission, plan, current=(0.0, 0.9))
    assert sim.events_of(EventKind.NO_HEADWAY)
    assert sim.actions[0].status is ActionStatus.FAILED


def test_battery_fault_empties_the_battery_and_is_reported(
    small_mission: Mission, small_plan: TimedPlan
) -> None:
    sim = simulate(small_mission, small_plan, faults=["battery:rexrov1:8"])
    depleted = sim.events_of(EventKind.ENERGY_DEPLETED)
    assert len(depleted) == 1
    tr = sim.traces["rexrov1"]
    assert tr.energy is not None
    assert float(tr.energy.min()) == 0.0  # it stops at zero, never below
    assert sim.goals_lost
    statuses = [a.status for a in sim.actions if a.action.args[0] == "rexrov1"]
    assert ActionStatus.FAILED in statuses and ActionStatus.SKIPPED in statuses
    # it stopped on the exploration circle, off its waypoint, and stayed there
    x, y = tr.position_at(np.array([depleted[0].time, sim.executed_makespan]))
    assert x[0] == pytest.approx(x[1]) and y[0] == pytest.approx(y[1])
    assert math.hypot(x[0] - 30.0, y[0]) > 0.1
    assert not sim.success


def test_delay_fault_pushes_what_depends_on_it(
    small_mission: Mission, small_plan: TimedPlan
) -> None:
    sim = simulate(small_mission, small_plan, faults=["delay:rexrov_take_image:10"])
    by_name = {a.action.name: a for a in sim.actions}
    image = by_name["rexrov_take_image"]
    assert image.end is not None and image.start is not None
    assert image.end - image.start == pytest.approx(200.0)
    refuel = by_name["rexrov_refuelling"]
    assert refuel.start == pytest.approx(image.end)
    assert sim.executed_makespan == pytest.approx(float(small_plan.makespan) + 180.0, abs=0.01)
    late = sim.events_of(EventKind.ACTION_LATE)
    assert {e.action for e in late} >= {image.action.signature, refuel.action.signature}
    # the ASV does not depend on the AUV's imaging
    asv = by_name["asv_wamv_navigate"]
    assert asv.end == pytest.approx(90.0)
    assert not sim.goals_lost


def test_absent_asv_is_reported_and_waited_for(small_mission: Mission) -> None:
    # valid for the domain (robot_surface_deployed wp2 survives the ASV leaving),
    # but the ASV is physically elsewhere when the AUV reaches the dock
    text = SMALL_PLAN.replace(
        "0.000: (asv_wamv_navigate wamv1 wp4 wp2) [90.000]\n",
        "0.000: (asv_wamv_navigate wamv1 wp4 wp2) [90.000]\n"
        "100.000: (asv_wamv_navigate wamv1 wp2 wp4) [90.000]\n"
        "600.000: (asv_wamv_navigate wamv1 wp4 wp2) [90.000]\n",
    )
    plan = parse_plan(text)
    assert _valid(small_mission, plan)
    sim = simulate(small_mission, plan)
    absent = sim.events_of(EventKind.ASV_ABSENT)
    assert len(absent) == 1
    refuel = next(a for a in sim.actions if a.action.name == "rexrov_refuelling")
    assert refuel.status is ActionStatus.DONE
    # the AUV reaches the dock at 400.966 + 42.4264 / 0.5 + 0.5 / 0.1 s
    assert absent[0].time == pytest.approx(400.966 + 42.4264 / 0.5 + 5.0, abs=1e-3)
    # the ASV is back at 600 + 30 / 1 + 1 / 0.2 = 635 s: charging waits for it (150 s)
    e = sim.traces["rexrov1"].energy_at(np.array([634.0, 700.0, 786.0]))
    assert e[0] < 30.0
    assert e[0] < e[1] < 100.0
    assert e[2] == pytest.approx(100.0)
    assert not sim.goals_lost


def test_absent_asv_that_never_comes_fails_the_refuel(small_mission: Mission) -> None:
    text = SMALL_PLAN.replace(
        "0.000: (asv_wamv_navigate wamv1 wp4 wp2) [90.000]\n",
        "0.000: (asv_wamv_navigate wamv1 wp4 wp2) [90.000]\n"
        "100.000: (asv_wamv_navigate wamv1 wp2 wp4) [90.000]\n",
    )
    sim = simulate(small_mission, parse_plan(text), config=SimulationConfig(asv_wait_limit=100.0))
    refuel = next(a for a in sim.actions if a.action.name == "rexrov_refuelling")
    assert refuel.status is ActionStatus.FAILED
    assert sim.events_of(EventKind.ASV_ABSENT)
    assert sim.traces["rexrov1"].energy is not None
    assert float(sim.traces["rexrov1"].energy.max()) < 40.0  # never recharged


def test_storage_overflow_is_reported() -> None:
    mission = small_mission_factory(initial_energy=100.0)
    plan = parse_plan(
        "0.000: (rexrov_navigate rexrov1 wp0 wp1) [180.000]\n"
        "180.002: (rexrov_take_image rexrov1 ob1 wp1 cam1) [20.000]\n"
        "200.004: (rexrov_target_approach rexrov1 ob1 wp1) [50.000]\n"
        "250.006: (rexrov_target_id rexrov1 ob1 wp1 cam1) [50.000]\n"
    )
    sim = simulate(mission, plan)
    assert sim.events_of(EventKind.STORAGE_OVERFLOW)
    assert sim.events_of(EventKind.CONDITION_VIOLATED)  # the store was full at the start
    tr = sim.traces["rexrov1"]
    assert tr.image is not None and float(tr.image.max()) == 1.0


@pytest.mark.parametrize(
    ("line", "message"),
    [
        ("0.000: (rexrov_fly rexrov1 wp0 wp1) [1.000]", "not an action"),
        ("0.000: (rexrov_navigate rexrov1 wp0) [1.000]", "expects 3 arguments"),
        ("0.000: (rexrov_navigate rexrov9 wp0 wp1) [1.000]", "not a AUV"),
        ("0.000: (rexrov_navigate rexrov1 wp0 wp99) [1.000]", "not a waypoint"),
        ("0.000: (rexrov_take_image rexrov1 ob9 wp1 cam1) [1.000]", "not a observation point"),
        ("0.000: (asv_wamv_navigate boat wp4 wp2) [1.000]", "not a surface vehicle"),
    ],
)
def test_plans_that_do_not_fit_the_mission_raise(
    small_mission: Mission, line: str, message: str
) -> None:
    with pytest.raises(CpfleetInputError, match=message):
        simulate(small_mission, parse_plan(line + "\n"))


def test_fault_on_unknown_vehicle_raises(small_mission: Mission, small_plan: TimedPlan) -> None:
    with pytest.raises(CpfleetInputError, match="unknown vehicle"):
        simulate(small_mission, small_plan, faults=["battery:rexrov7:2"])
    with pytest.raises(CpfleetInputError, match="current"):
        simulate(small_mission, small_plan, current=(0.1,))


def test_seeded_perturbation_is_reproducible(small_mission: Mission, small_plan: TimedPlan) -> None:
    a = simulate(small_mission, small_plan, seed=3)
    b = simulate(small_mission, small_plan, seed=3)
    c = simulate(small_mission, small_plan, seed=4)
    np.testing.assert_array_equal(a.traces["rexrov1"].x, b.traces["rexrov1"].x)
    assert a.executed_makespan == b.executed_makespan
    assert not np.array_equal(a.traces["rexrov1"].t, c.traces["rexrov1"].t) or not np.array_equal(
        a.traces["rexrov1"].x, c.traces["rexrov1"].x
    )


@settings(
    max_examples=30,
    deadline=None,
    suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow],
)
@given(
    cu=st.floats(-0.2, 0.2),
    cv=st.floats(-0.2, 0.2),
    factor=st.floats(0.5, 12.0),
    onset=st.floats(0.0, 1000.0),
)
def test_energy_never_goes_below_zero_silently(
    small_mission: Mission, small_plan: TimedPlan, cu: float, cv: float, factor: float, onset: float
) -> None:
    sim = simulate(
        small_mission,
        small_plan,
        current=(cu, cv),
        faults=[f"battery:rexrov1:{factor!r}@{onset!r}"],
    )
    tr = sim.traces["rexrov1"]
    assert tr.energy is not None
    assert float(tr.energy.min()) >= 0.0
    emptied = bool(np.any(tr.energy <= 1e-12))
    assert emptied == bool(sim.events_of(EventKind.ENERGY_DEPLETED))
    if emptied:
        assert any(a.status is ActionStatus.FAILED for a in sim.actions)
        assert sim.goals_lost


def test_demo_plan_executes_as_planned(demo_mission: Mission, demo_plan: TimedPlan) -> None:
    sim = simulate(demo_mission, demo_plan)
    assert sim.executed_makespan == pytest.approx(float(demo_plan.makespan), abs=sim.config.step)
    assert not sim.goals_lost
    assert not sim.errors


def test_long_plan_is_simulated_quickly(monkeypatch: pytest.MonkeyPatch) -> None:
    # quickly in work, not seconds (benchmarks/simulate_speed.py times it): the
    # dispatcher jumps from event to event and the traces hold the step's samples
    from cpfleet.simulator.world import World

    mission = generate(None, regions=30, robots=6)
    plan = heuristic_planner(mission, PlanRequest(2.0))
    assert plan is not None and len(plan) >= 500
    rounds = [0]
    advance = World.advance

    def counted(self: World, t: float) -> object:
        rounds[0] += 1
        return advance(self, t)

    monkeypatch.setattr(World, "advance", counted)
    sim = simulate(mission, plan)
    assert 0 < rounds[0] <= 4 * len(plan)  # about 2.5 per action measured
    for trace in sim.traces.values():
        assert len(trace.t) <= sim.executed_makespan / sim.config.step + 4 * len(plan)
    assert not sim.goals_lost
    assert sim.executed_makespan == pytest.approx(float(plan.makespan), abs=sim.config.step)
