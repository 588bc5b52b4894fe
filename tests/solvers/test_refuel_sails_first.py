"""Refuels from beyond a dock's reach sail to the dock first (regressions).

``rexrov_refuelling`` from ``p`` needs ``d(p, dock) * rate <= e <= 0.3 *
capacity``; from farther than ``0.3 * capacity / rate`` that window is empty,
so the route model used to have no refuel there, and a 1-AUV mission with one
dock at the TC and 20 or more regions had no plan.  Such a refuel now
navigates to the dock and refuels from the dock itself.
"""

from __future__ import annotations

from fractions import Fraction

import pytest
from tiny import assert_plan_valid, tiny_mission

from cpfleet import solve
from cpfleet.planning.allocation import allocate
from cpfleet.planning.export import export_schedule, schedule_to_plan
from cpfleet.planning.heuristic import construct_schedule, order_visits
from cpfleet.planning.instance import StepKind, compile_instance
from cpfleet.planning.routes import evaluate_route
from cpfleet.planning.schedule import Step
from cpfleet.result import Status
from cpfleet.scenarios import sweep_mission
from cpfleet.simulator import simulate

#: Five explorations, a 50-unit battery (refuel bound 15) and the dock 200 m
#: away: 20 energy to get there, more than the bound, from every waypoint.
FAR_DOCK = {
    "goals": tuple(("explore", k) for k in range(1, 6)),
    "capacity": 50.0,
    "dock": (45.0, 200.0),
}


def test_a_refuel_beyond_the_dock_s_reach_sails_first() -> None:
    inst = compile_instance(tiny_mission(**FAR_DOCK))  # type: ignore[arg-type]
    auv, dock = "rexrov1", "wp9"
    top = inst.refuel_max_energy(auv)
    assert top == 15
    for p in ("wp0", "wp1", "wp2", "wp3", "wp4", "wp5", "wp8"):
        d_rate = inst.nav_energy(auv, p, dock)
        assert d_rate > top  # rexrov_refuelling from p can never start
        assert inst.refuel_dock(auv, p) == dock
        assert inst.refuel_sails_first(auv, p, dock)
        assert inst.refuel_legs(auv, p, dock) == (
            ("rexrov_navigate", p, dock),
            ("rexrov_refuelling", dock, dock),
        )
        # the window: sail there with the reserve left, arrive at most at the bound
        assert inst.refuel_min_energy(auv, p, dock) == d_rate + 10
        assert inst.refuel_start_max_energy(auv, p, dock) == top + d_rate
        # the two legs last as long as the single refuel action would
        assert sum(inst.refuel_leg_durations(auv, p, dock), Fraction(0)) == (
            inst.refuel_duration(auv, p, dock)
        )
    assert not inst.refuel_sails_first(auv, dock, dock)


def test_a_refuel_within_reach_is_one_action() -> None:
    inst = compile_instance(tiny_mission())
    assert not inst.refuel_sails_first("rexrov1", "wp1", "wp9")
    assert inst.refuel_legs("rexrov1", "wp1", "wp9") == (("rexrov_refuelling", "wp1", "wp9"),)
    assert inst.refuel_min_energy("rexrov1", "wp1", "wp9") == inst.nav_energy(
        "rexrov1", "wp1", "wp9"
    )
    assert inst.refuel_start_max_energy("rexrov1", "wp1", "wp9") == inst.refuel_max_energy(
        "rexrov1"
    )


@pytest.mark.parametrize(
    ("before", "after", "reason"),
    [
        # 33.91 left at wp2: inside [19.56 + 10, 15 + 19.56] (d * rate = 19.56)
        ((0, 1), (4, 2, 3), None),
        # 41.98 left at wp1: above 15 + 20.06, it would reach the dock above the bound
        ((0,), (1, 4, 2, 3), "refuelling needs energy <= 35.0562"),
        # 25.97 left at wp3: below 17 + 10, it cannot sail to the dock
        ((0, 1, 2), (4, 3), "needs energy >= 27 "),
    ],
)
def test_route_evaluation_uses_the_sailing_window(
    before: tuple[int, ...], after: tuple[int, ...], reason: str | None
) -> None:
    inst = compile_instance(tiny_mission(**FAR_DOCK))  # type: ignore[arg-type]
    goals = [Step.goal(g.index, g.waypoint) for g in inst.groups]
    route = (*(goals[k] for k in before), Step.refuel("wp9"), *(goals[k] for k in after))
    ev = evaluate_route(inst, "rexrov1", route)
    assert ev.feasible is (reason is None), ev.reason
    if reason is not None:
        assert ev.reason is not None and reason in ev.reason
        assert ev.failed_step == len(before)


def test_solve_plans_the_far_dock_mission_and_the_plan_is_valid() -> None:
    mission = tiny_mission(**FAR_DOCK)  # type: ignore[arg-type]
    # CP-SAT alone (no improvement stage: on a slow machine its work budget can
    # run to the ceiling and leave CP-SAT no time, which is not this test's subject)
    result = solve(
        mission, time_limit=5, seed=0, workers=1, deterministic=True, stages=("bound", "cp-sat")
    )
    # CP-SAT proves its optimum, but its model has no pure navigations, which
    # may help here (a leg needs more than the refuel bound): not a proof
    assert result.status is Status.FEASIBLE
    assert result.reason is not None and "without pure navigations" in result.reason
    assert result.plan is not None and result.plan_valid is True
    assert result.lower_bound <= result.makespan
    actions = sorted(result.plan.actions, key=lambda a: a.start)
    mine = [a for a in actions if "rexrov1" in a.args[:2]]
    refuels = [i for i, a in enumerate(mine) if a.name == "rexrov_refuelling"]
    assert refuels
    for i in refuels:
        sail, refuel = mine[i - 1], mine[i]
        assert sail.name == "rexrov_navigate" and sail.args[2] == "wp9"
        assert refuel.args[2:] == ("wp9", "wp9")
        assert refuel.start >= sail.end
    assert_plan_valid(mission, result.plan)
    sim = simulate(mission, result.plan)
    assert not sim.errors and not sim.goals_lost


def test_one_auv_with_a_single_far_dock_gets_a_valid_route() -> None:
    # 25 regions, one dock at the TC: 311 m from the outer points
    mission = sweep_mission(25, 1, refuelling="static")
    inst = compile_instance(mission)
    found = construct_schedule(inst, allocate(inst, seed=0).groups)
    route = found.schedule.routes["rexrov1"]
    assert evaluate_route(inst, "rexrov1", route).feasible
    position, sails = mission.auv("rexrov1").start, 0
    for step in route:
        if step.kind is StepKind.REFUEL and inst.refuel_sails_first(
            "rexrov1", position, step.waypoint
        ):
            sails += 1
        position = step.waypoint
    assert sails >= 1
    plan = schedule_to_plan(inst, found.schedule)
    assert_plan_valid(mission, plan)


def test_candidate_orders_include_one_region_by_region() -> None:
    mission = sweep_mission(6, 1, refuelling="static")
    inst = compile_instance(mission)
    groups = [g.index for g in inst.groups]
    regions = [
        [mission.waypoint(o.waypoint).region for o in order]
        for order in order_visits(inst, "rexrov1", groups)
    ]
    # one dock, so the dock-by-dock order is absent; one order enters each region once
    entries = [sum(1 for k, x in enumerate(r) if k == 0 or x != r[k - 1]) for r in regions]
    assert 6 in entries


def test_cp_model_takes_the_heuristic_s_sailing_route_as_its_hint() -> None:
    from cpfleet.solvers.ortools import solve_cp

    inst = compile_instance(tiny_mission(**FAR_DOCK))  # type: ignore[arg-type]
    groups = allocate(inst, seed=0).groups
    hint = construct_schedule(inst, groups)
    assert hint.schedule.count(StepKind.REFUEL) == 1
    out = solve_cp(
        inst,
        allowed={a: sorted(gs) for a, gs in groups.items()},
        hint=hint.schedule,
        time_limit=3,
        seed=0,
        workers=1,
        deterministic=True,
    )
    # the route graph's arc into the dock carries the sail, so the hint fits the model
    assert out.hint_feasible is True and out.hint_used is True
    assert out.status == "optimal" and out.schedule is not None
    exported = export_schedule(inst, out.schedule)
    assert out.lower_bound <= exported.makespan <= hint.makespan
    assert_plan_valid(inst.mission, exported.plan)
