"""Heuristic schedules are valid plans, fast, for small missions and every preset."""

from __future__ import annotations

from fractions import Fraction
from pathlib import Path

import pytest
from missions import (
    assert_valid_cpfleet,
    assert_valid_published,
    line_mission,
    send_and_refuel_mission,
    transit_mission,
)

from cpfleet.planning import heuristic
from cpfleet.planning.allocation import allocate
from cpfleet.planning.export import schedule_to_plan
from cpfleet.planning.heuristic import HeuristicError, construct_schedule
from cpfleet.planning.instance import StepKind, compile_instance
from cpfleet.planning.routes import coverage_problems
from cpfleet.scenarios import load_preset
from cpfleet.solvers.ortools.relaxation import hops_possible, relaxation_bound


def test_small_mission_needs_refuel_and_send(validate_binary: Path) -> None:
    m = line_mission(capacity=40)
    inst = compile_instance(m)
    res = construct_schedule(inst, {"rexrov1": [g.index for g in inst.groups]})
    route = res.schedule.routes["rexrov1"]
    kinds = [s.kind for s in route]
    assert StepKind.REFUEL in kinds and StepKind.TRANSMIT in kinds
    assert all(s.start is not None for s in route)
    assert coverage_problems(inst, res.schedule) == []
    plan = schedule_to_plan(inst, res.schedule)
    assert plan.makespan == res.makespan
    assert_valid_cpfleet(m, plan)


def test_full_store_is_sent_before_more_images(validate_binary: Path) -> None:
    m = line_mission(image_capacity=2)
    inst = compile_instance(m)
    res = construct_schedule(inst, {"rexrov1": [g.index for g in inst.groups]})
    assert res.schedule.count(StepKind.TRANSMIT) >= 2
    assert_valid_cpfleet(m, schedule_to_plan(inst, res.schedule))


def test_data_goal_moves_groups_to_one_sender() -> None:
    # five image units split 3/2: nobody fills a store of 5 by its visits, so
    # groups move (before any store is topped up with extra takes)
    m = line_mission(auvs=2)
    inst = compile_instance(m)
    res = construct_schedule(inst, {"rexrov1": [0, 1, 2], "rexrov2": [3, 4]})
    assert res.moved
    assert res.schedule.count(StepKind.TRANSMIT) == 1
    assert res.schedule.count(StepKind.FILL) == 0
    assert_valid_cpfleet(m, schedule_to_plan(inst, res.schedule), val=False)


def test_data_goal_moves_groups_to_a_sender_that_cannot_take_data() -> None:
    # only rexrov2 may act at the TC, and it may act at no goal's waypoint:
    # groups move to it so that it can fill a store
    m = line_mission(auvs=2)
    names = frozenset(m.waypoint_names)
    m = m.replace(can_act={"rexrov1": names - {"wp20"}, "rexrov2": names})
    inst = compile_instance(m)
    res = construct_schedule(inst, {"rexrov1": [0, 1, 2, 3, 4], "rexrov2": []})
    assert res.moved
    assert res.schedule.count(StepKind.TRANSMIT) == 1
    assert_valid_cpfleet(m, schedule_to_plan(inst, res.schedule), val=False)


def test_impossible_assignment_is_reported() -> None:
    inst = compile_instance(line_mission())
    with pytest.raises(HeuristicError, match="assigned to no AUV"):
        construct_schedule(inst, {"rexrov1": [0]})


@pytest.mark.parametrize("robots", [1, 2, 3])
@pytest.mark.parametrize(
    "preset", ["demo", "problem_1", "problem_2", "problem_3", "problem_4", "problem_5", "problem_6"]
)
def test_presets(preset: str, robots: int, validate_binary: Path) -> None:
    m = load_preset(preset, robots)
    inst = compile_instance(m)
    res = construct_schedule(inst, allocate(inst).groups)
    # its work, not its seconds (benchmarks/heuristic_speed.py times it): a few
    # candidate orders per AUV, repairs included (at most 5 per AUV measured)
    assert 0 < res.programmes <= 8 * robots
    assert coverage_problems(inst, res.schedule) == []
    # VAL on the small and the largest preset only (the checker on all)
    assert_valid_cpfleet(
        m, schedule_to_plan(inst, res.schedule), val=preset in ("demo", "problem_6")
    )


def test_preset_valid_under_published_domain(reference_dir: Path, validate_binary: Path) -> None:
    m = load_preset("problem_1", 2)
    inst = compile_instance(m)
    res = construct_schedule(inst, allocate(inst).groups)
    assert_valid_published(m, schedule_to_plan(inst, res.schedule), reference_dir)


def test_planners_of_auvs_alike_share_their_legs() -> None:
    from dataclasses import replace

    from cpfleet.planning.heuristic import RoutePlanner

    mission = load_preset("problem_2", 3)
    slow = replace(mission.auvs[2], speed=mission.auvs[2].speed / 2)
    mission = replace(mission, auvs=(*mission.auvs[:2], slow))
    inst = compile_instance(mission)
    one, two, three = (RoutePlanner(inst, a.name) for a in inst.auvs)
    a, b = mission.waypoint_names[0], mission.waypoint_names[5]
    assert one.travel_time(a, b) == two.travel_time(a, b) < three.travel_time(a, b)
    # the first two AUVs are alike: the second reads the first one's legs
    assert one._vehicle._leg is two._vehicle._leg
    assert three._vehicle._leg is not one._vehicle._leg
    # half the speed, twice the navigation (one separation each)
    assert three.travel_time(a, b) == pytest.approx(2 * one.travel_time(a, b), abs=0.01)
    assert one._vehicle.leg(b, a) == two._vehicle.leg(b, a)


def test_with_more_docks_than_it_tries_the_programme_still_plans_valid_routes(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    # eight docks: refuels after a pure navigation are cut to the ones that
    # reach the next visit soonest (heuristic._burns_toward); the routes built
    # so stay valid under the domain
    from cpfleet.scenarios import generate

    calls: list[int] = []
    real = heuristic._burns_toward

    def spy(vehicle: object, burns: list[object], toward: str | None) -> object:
        kept = real(vehicle, burns, toward)  # type: ignore[arg-type]
        assert len(burns) > heuristic._BURN_DOCKS >= len(kept) - 1
        calls.append(len(burns))
        return kept

    monkeypatch.setattr(heuristic, "_burns_toward", spy)
    m = generate(None, regions=8, robots=2, seed=1)
    assert len(m.docks) == 8
    inst = compile_instance(m)
    res = construct_schedule(inst, allocate(inst, seed=0).groups)
    assert calls, "the cut did not fire"
    assert coverage_problems(inst, res.schedule) == []
    assert_valid_cpfleet(m, schedule_to_plan(inst, res.schedule))


def test_a_visit_beyond_a_charge_of_every_dock_in_reach_is_planned_by_refuels_in_a_row(
    validate_binary: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """A refuel at wp10 leaves too little for the exploration at wp33: the route
    sails on to dock wp8's window and refuels again (a hop), and the plan is
    valid; without hops no route exists."""
    m = transit_mission()
    inst = compile_instance(m)
    groups = {"rexrov1": [g.index for g in inst.groups]}
    res = construct_schedule(inst, groups)
    route = res.schedule.routes["rexrov1"]
    kinds = [s.kind for s in route]
    hop = [StepKind.REFUEL, StepKind.NAVIGATE, StepKind.REFUEL]
    assert any(kinds[i : i + 3] == hop for i in range(len(kinds) - 2)), kinds
    assert [s.waypoint for s in route if s.kind is StepKind.REFUEL][-2:] == ["wp10", "wp8"]
    assert coverage_problems(inst, res.schedule) == []
    plan = schedule_to_plan(inst, res.schedule)
    assert_valid_cpfleet(m, plan)
    # the routing relaxation knows such routes and stays below this one
    assert hops_possible(inst, ["rexrov1"], {"wp33": Fraction(0)})
    assert relaxation_bound(inst, groups, time_limit=1.0).makespan <= plan.makespan
    monkeypatch.setattr(heuristic, "_HOPS", 0)
    with pytest.raises(HeuristicError):
        construct_schedule(inst, groups)


@pytest.mark.parametrize("energy_model", ["domain", "safe"])
def test_a_send_that_leaves_no_visit_in_reach_is_followed_by_a_refuel(
    energy_model: str, validate_binary: Path
) -> None:
    m = send_and_refuel_mission()
    inst = compile_instance(m, energy_model)
    res = construct_schedule(inst, {"rexrov1": [g.index for g in inst.groups]})
    route = res.schedule.routes["rexrov1"]
    kinds = [s.kind for s in route]
    # the store fills after five takes: refuel, send, refuel (from the TC), then the sixth
    i = kinds.index(StepKind.TRANSMIT)
    assert kinds[i - 1] is StepKind.REFUEL and kinds[i + 1] is StepKind.REFUEL, kinds
    assert StepKind.GOAL in kinds[i + 2 :]
    assert coverage_problems(inst, res.schedule) == []
    plan = schedule_to_plan(inst, res.schedule)
    assert_valid_cpfleet(m, plan)


@pytest.mark.parametrize("name", ["demo", *(f"problem_{i}" for i in range(1, 7))])
def test_no_paper_mission_needs_refuels_in_a_row(name: str) -> None:
    """A full battery reaches every visit and the TC from every dock of the
    paper's missions, so their routes and bounds are those without hops."""
    inst = compile_instance(load_preset(name, robots=3))
    needs = {g.waypoint: Fraction(40) for g in inst.groups}
    assert inst.transmission_centre is not None
    needs[inst.transmission_centre] = Fraction(40)
    assert not hops_possible(inst, [a.name for a in inst.auvs], needs)
