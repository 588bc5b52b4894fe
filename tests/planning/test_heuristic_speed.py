"""Heuristic speed: cached exact leg data, the time budget, determinism."""

from __future__ import annotations

from fractions import Fraction
from typing import Any

import pytest

from cpfleet.plan.timed_plan import to_fraction
from cpfleet.planning.allocation import allocate
from cpfleet.planning.export import schedule_to_plan
from cpfleet.planning.heuristic import HeuristicError, construct_schedule
from cpfleet.planning.instance import compile_instance
from cpfleet.planning.routes import coverage_problems, evaluate_route
from cpfleet.scenarios import load_preset, sweep_mission


def test_cached_leg_numbers_equal_the_domain_expressions() -> None:
    m = load_preset("problem_3", 2)
    inst = compile_instance(m)
    c = m.constants
    names = m.waypoint_names[:8]
    for auv in m.auvs:
        for a in names:
            for b in names:
                d = to_fraction(m.distance(a, b))
                assert inst.distance(a, b) == d
                expected = d / to_fraction(auv.speed) * to_fraction(c.time_addition_factor)
                assert inst.nav_duration(auv.name, a, b) == expected
                assert inst.nav_duration(auv.name, a, b) == expected  # cached
                assert inst.nav_energy(auv.name, a, b) == d * to_fraction(auv.consumption_rate)
                assert inst.nav_min_energy(auv.name, a, b) == d * to_fraction(
                    auv.consumption_rate
                ) + to_fraction(c.navigation_reserve)
        dock = m.dock_waypoints[0]
        assert inst.refuel_duration(auv.name, names[1], dock) == inst.nav_duration(
            auv.name, names[1], dock
        ) + to_fraction(c.recharge_amount) / to_fraction(auv.recharge_rate)
        assert inst.refuel_max_energy(auv.name) == Fraction(3, 10) * to_fraction(
            auv.energy_capacity
        )
        assert inst.energy_after_refuel(auv.name) == to_fraction(auv.energy_capacity) - to_fraction(
            c.undock_energy
        )


@pytest.mark.parametrize("robots", [1, 2, 3])
def test_largest_preset_is_fast_and_deterministic(robots: int) -> None:
    # fast in work, not seconds (benchmarks/heuristic_speed.py times it: about
    # 0.1 s on one core): a few station programmes per AUV, each leg computed once
    m = load_preset("problem_6", robots)
    runs = []
    for _ in range(2):
        inst = compile_instance(m)
        groups = allocate(inst).groups
        runs.append(construct_schedule(inst, groups))
    first, second = runs
    assert dict(first.schedule.routes) == dict(second.schedule.routes)
    assert first.makespan == second.makespan
    assert (first.programmes, first.legs) == (second.programmes, second.legs)
    assert 0 < first.programmes <= 8 * robots
    waypoints = len(m.waypoints)
    assert 0 < first.legs <= robots * waypoints * (waypoints - 1)
    assert not first.budget_exhausted


def test_zero_budget_still_returns_a_complete_valid_schedule() -> None:
    m = sweep_mission(30, 6)
    inst = compile_instance(m)
    groups = allocate(inst).groups
    res = construct_schedule(inst, groups, time_limit=0.0)
    assert res.budget_exhausted
    assert coverage_problems(inst, res.schedule) == []
    for auv, route in res.schedule.routes.items():
        assert evaluate_route(inst, auv, route).feasible
    assert schedule_to_plan(inst, res.schedule).makespan == res.makespan
    full = construct_schedule(inst, groups)
    assert not full.budget_exhausted
    # the spent budget cuts the work (benchmarks/heuristic_speed.py times both)
    assert res.programmes < full.programmes


def test_negative_budget_is_misuse() -> None:
    inst = compile_instance(load_preset("demo", 1))
    with pytest.raises(HeuristicError, match="time_limit"):
        construct_schedule(inst, allocate(inst).groups, time_limit=-1.0)


class _Legs:
    """A vehicle whose legs from ``wN`` to ``goal`` take ``N`` s and drain ``10 - N``."""

    def leg(self, a: str, b: str) -> tuple[float, float] | None:
        assert b == "goal"
        n = int(a[1:])
        return None if n == 99 else (float(n), 10.0 - n)


def _burn(index: int, time: float) -> Any:
    from cpfleet.planning.heuristic import _Burn

    return _Burn(f"w{index}", f"dock{index}", time, 0.0, 0.0, 1.0, None, None)  # type: ignore[arg-type]


def test_with_many_docks_the_programme_tries_the_refuels_that_reach_the_next_visit_soonest() -> (
    None
):
    from cpfleet.planning import heuristic

    assert heuristic._BURN_DOCKS == 6
    # refuel i: time 10 - i (+ wait 0.5 for the even ones), leg i s, drain 10 - i:
    # arrival 10 - i + i (+ 0.5) = 10 (10.5), so the odd ones arrive first; w9
    # drains least, w99 has no leg to the goal
    burns = [(_burn(i, 10.0 - i), 0.5 * (i % 2 == 0)) for i in range(1, 10)]
    burns.append((_burn(99, 0.0), 0.0))
    kept = heuristic._burns_toward(_Legs(), burns, "goal")  # type: ignore[arg-type]
    names = [b.waypoint for b, _ in kept]
    # the five odd ones (arrival 10) and w2 (10.5, first of the even ones by
    # order), then w9 is among them already: drains least
    assert names == ["w1", "w2", "w3", "w5", "w7", "w9"]
    assert [w for _, w in kept] == [0.0, 0.5, 0.0, 0.0, 0.0, 0.0]
    # toward the waypoint itself or nowhere: by time alone, plus the least drain
    kept = heuristic._burns_toward(_Legs(), burns[:9], None)  # type: ignore[arg-type]
    assert [b.waypoint for b, _ in kept] == ["w1", "w4", "w5", "w6", "w7", "w8", "w9"]
