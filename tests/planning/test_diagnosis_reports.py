"""Diagnoses and no-plan reasons that say the right thing, briefly.

Regression tests of the reliability issue's second family: a goal without a
path reported as a battery shortage, kilobytes of repeated sentences when
every battery is empty, ``ga`` mode failing on a feasible mission with two
waypoints at the same coordinates, and the "does not fit" message of a
skipped CP-SAT run.
"""

from __future__ import annotations

import dataclasses

import pytest
from missions import line_mission

import cpfleet.planning.allocation as allocation_module
from cpfleet.mission import Mission
from cpfleet.pipeline import solve
from cpfleet.planning.allocation import allocate
from cpfleet.planning.diagnosis import (
    REASON_LIMIT,
    Diagnosis,
    Finding,
    diagnose,
    shortcut,
    unreachable_by_walks,
)
from cpfleet.planning.heuristic import construct_schedule
from cpfleet.planning.instance import compile_instance
from cpfleet.result import Status
from cpfleet.scenarios import apply_variant, generate, load_preset, with_static_refuelling
from cpfleet.solvers.ortools import solve_cp


def _without_legs_into(mission: Mission, waypoint: str) -> Mission:
    """``mission`` with a distance table of every leg but those into and out of ``waypoint``."""
    names = mission.waypoint_names
    table = {
        (a, b): mission.distance(a, b)
        for a in names
        for b in names
        if a != b and waypoint not in (a, b)
    }
    return mission.replace(distance_table=table)


def _coincident(mission: Mission, keep: str, move: str) -> Mission:
    """``mission`` with waypoint ``move`` at the coordinates of ``keep``."""
    w = mission.waypoint(keep)
    return mission.replace(
        waypoints=tuple(
            dataclasses.replace(p, x=w.x, y=w.y) if p.name == move else p for p in mission.waypoints
        )
    )


# ---------------------------------------------------------------------------
# no path
# ---------------------------------------------------------------------------


def test_a_goal_without_a_path_is_reported_as_such() -> None:
    base = load_preset("demo")
    wp = base.observation_points[0].waypoint
    mission = _without_legs_into(base, wp)
    result = solve(mission, time_limit=1, seed=0, workers=1)
    assert result.status is Status.INFEASIBLE
    assert result.reason is not None
    assert f"has no path to {wp}" in result.reason
    assert "battery" not in result.reason
    assert [f.kind for f in result.findings] == ["no_path"]
    assert result.to_dict()["findings"][0]["kind"] == "no_path"


# ---------------------------------------------------------------------------
# grouped and capped reasons
# ---------------------------------------------------------------------------


def test_empty_batteries_give_one_line_per_cause() -> None:
    base = load_preset("demo")
    mission = base.replace(
        auvs=tuple(dataclasses.replace(a, initial_energy=0.0) for a in base.auvs)
    )
    result = solve(mission, time_limit=1, seed=0, workers=1)
    assert result.status is Status.INFEASIBLE
    reason = result.reason
    assert reason is not None and len(reason) <= REASON_LIMIT
    for auv in mission.auvs:
        # each AUV's stranding is told once, not once per goal
        assert reason.count(f"{auv.name} is stranded at {auv.start}") == 1
    groups = compile_instance(mission).group_count
    assert f"any of {groups} visit groups" in reason
    # the full list stays in the report
    findings = result.to_dict()["findings"]
    assert len(findings) == len(result.findings) > len(reason.splitlines())
    assert sum(f["kind"] == "stranded" for f in findings) == groups
    assert all(f["message"] for f in findings)
    # the summary keeps the reason's lines under its label
    summary = result.summary().splitlines()
    start = next(i for i, line in enumerate(summary) if line.startswith("reason    "))
    assert all(line.startswith(" " * 10) for line in summary[start + 1 :])


def test_the_reason_is_capped_and_says_what_was_left_out() -> None:
    findings = tuple(
        Finding("unassignable", f"cause number {i}: " + "x" * 100, groups=(i,)) for i in range(60)
    )
    reason = Diagnosis(findings).reason
    assert reason is not None
    assert len(reason) <= REASON_LIMIT
    assert "cause number 0:" in reason
    assert "more causes" in reason and "all 60 findings" in reason


def test_repeated_findings_of_one_cause_share_a_line() -> None:
    same = [
        Finding.about("stranded", "every AUV able to perform {subject}", f"g{i}", "c", (i,))
        for i in range(5)
    ]
    reason = Diagnosis((*same, Finding("energy", "another cause"))).reason
    assert reason == (
        "every AUV able to perform any of 5 visit groups (g0, g1, g2 and 2 more): c\nanother cause"
    )


# ---------------------------------------------------------------------------
# ga mode and coincident waypoints
# ---------------------------------------------------------------------------


@pytest.fixture(scope="module")
def coincident() -> Mission:
    # two goal waypoints of the demo at the same coordinates: a feasible mission
    return _coincident(load_preset("demo"), "wp9", "wp10")


def test_the_allocation_lets_a_sender_fill_a_store(coincident: Mission) -> None:
    instance = compile_instance(coincident)
    assert instance.needs_transmission
    alloc = allocate(instance, seed=0)

    def fills(auv: str) -> bool:
        v = coincident.auv(auv)
        for attr, level, cap in (
            ("image_units", v.initial_image_data, v.image_capacity),
            ("sample_units", v.initial_sample_data, v.sample_capacity),
        ):
            sums = {level}
            for g in alloc.groups[auv]:
                option = instance.option(auv, g)
                assert option is not None
                u = getattr(option, attr)
                sums |= {s + u for s in sums if s + u <= cap}
            if cap in sums:
                return True
        return False

    assert any(fills(a.name) for a in instance.auvs if instance.can_transmit(a.name))


def test_ga_mode_plans_a_mission_with_coincident_waypoints(coincident: Mission) -> None:
    result = solve(coincident, mode="ga", time_limit=3, seed=0, workers=1)
    assert result.has_plan and result.plan_valid is True
    assert result.mode == "ga"


def test_ga_mode_falls_back_to_joint_when_its_allocation_has_no_plan(
    coincident: Mission, monkeypatch: pytest.MonkeyPatch
) -> None:
    # without the allocation's store step, no AUV of the allocation can fill a
    # store, so cpfleet's route model has no plan within it
    monkeypatch.setattr(allocation_module, "_fill_a_store", lambda instance, result: None)
    result = solve(coincident, mode="ga", time_limit=3, seed=0, workers=1)
    assert result.reason is not None
    assert "no plan within the goal allocation" in result.reason
    assert "solved in joint mode" in result.reason
    assert result.mode == "joint"
    assert result.has_plan and result.plan_valid is True


# ---------------------------------------------------------------------------
# a skipped CP-SAT run says what budget its model did not fit
# ---------------------------------------------------------------------------


def test_skipped_cp_sat_says_which_share_of_which_time_its_build_exceeds() -> None:
    mission = load_preset("problem_1", 1)
    inst = compile_instance(mission)
    groups = allocate(inst, seed=0).groups
    hint = construct_schedule(inst, groups)
    out = solve_cp(
        inst,
        allowed={a: sorted(gs) for a, gs in groups.items()},
        hint=hint.schedule,
        time_limit=0.05,
        seed=0,
        workers=1,
        deterministic=True,
    )
    reason = out.infeasibility_reason
    assert reason is not None and reason.startswith("CP-SAT skipped")
    assert "does not fit" not in reason
    assert "more than the 50% of CP-SAT's" in reason and "the rest is for the search" in reason


def test_a_margin_that_closes_every_refuel_window_is_the_reason_given() -> None:
    # reserve 10 + margin 20 % of 100 leave nothing under the 30 % refuel bound
    mission = load_preset("problem_1", 1)
    instance = compile_instance(mission, energy_model="safe", energy_margin=0.2)
    diagnosis = diagnose(instance)
    assert diagnosis.infeasible
    assert diagnosis.reason is not None and "no refuel window" in diagnosis.reason
    assert "energy margin 0.2" in diagnosis.reason
    result = solve(mission, time_limit=2.0, workers=1, energy_margin=0.2)
    assert result.status is Status.INFEASIBLE
    assert result.reason is not None and "no refuel window" in result.reason
    # a smaller margin leaves a window
    assert not diagnose(compile_instance(mission, energy_margin=0.1)).infeasible


def test_a_closed_refuel_window_is_named_even_when_it_proves_nothing() -> None:
    # three batteries might cover the goals' least energy: not a proof, but the cause
    mission = load_preset("problem_1", 3)
    instance = compile_instance(mission, energy_model="safe", energy_margin=0.2)
    diagnosis = diagnose(instance)
    assert not diagnosis.infeasible
    closed = [f for f in diagnosis.findings if "no refuel window" in f.message]
    assert closed and not closed[0].definite
    result = solve(mission, time_limit=2.0, workers=1, energy_margin=0.2, check=False)
    assert result.plan is None and result.status is Status.UNKNOWN
    assert result.reason is not None and "no refuel window" in result.reason


def test_a_visit_out_of_reach_of_every_walk_is_definite_despite_rounding_shortcuts() -> None:
    """A generated platform with the paper's ``consumption-0.5`` variant and one
    dock: ob_1's exploration needs 35.12 on arrival at wp11, 181 m from the
    dock, which a full battery leaves 9.4.  The distance table has chains of
    legs that beat a leg by a rounding error (collinear waypoints), so the
    single-leg test alone proved nothing; the walks' reach proves it."""
    m = with_static_refuelling(
        apply_variant(generate(5, regions=4, robots=1, seed=19508), "consumption-0.5")
    )
    instance = compile_instance(m)
    assert shortcut(instance) is not None
    group = next(g for g in instance.groups if g.name == "ob_1[explore]")
    assert unreachable_by_walks(instance, "rexrov1", group)
    diagnosis = diagnose(instance)
    assert diagnosis.infeasible
    found = next(f for f in diagnosis.findings if group.index in f.groups)
    assert found.kind == "unreachable" and found.definite


def test_a_visit_a_chain_of_legs_reaches_stays_open() -> None:
    """The line mission with the leg wp0 -> wp24 made 1 000 m long: a leg from
    the start or the dock cannot reach ob_4, the chain along the other points
    can, so the finding is not definite (the visit is planned on the way)."""
    m = line_mission()
    legs = {(a.name, b.name): m.euclidean_distance(a.name, b.name)
            for a in m.waypoints for b in m.waypoints if a.name != b.name}  # fmt: skip
    for pair in (("wp0", "wp24"), ("wp24", "wp0"), ("wp11", "wp24"), ("wp24", "wp11")):
        legs[pair] = 1000.0
    m = dataclasses.replace(m, distance_table=legs)
    instance = compile_instance(m)
    assert shortcut(instance) is not None
    group = next(g for g in instance.groups if g.waypoint == "wp24")
    assert not unreachable_by_walks(instance, "rexrov1", group)
    diagnosis = diagnose(instance)
    assert not diagnosis.infeasible


def _isolated_dock_mission(rate: float = 0.5) -> Mission:
    """A generated platform (problem_2's mix, 6 regions, 6 AUVs) with the
    paper's ``consumption-0.5`` variant: dock wp11 lies 186 m from the nearest
    other dock and 532 m from the starts, beyond a full battery's leg (90 over
    the reserve, at 0.5 a metre: 180 m), and ob_30 at wp43 lies 32 m from
    wp11 and 198 m or more from every other dock.  With ``rate`` the AUVs'
    consumption rate instead."""
    m = apply_variant(generate(2, regions=6, robots=6, seed=6), "consumption-0.5")
    return m.replace(auvs=tuple(dataclasses.replace(a, consumption_rate=rate) for a in m.auvs))


def test_a_visit_only_a_dock_out_of_reach_serves_is_definite() -> None:
    """A full battery at wp11 reaches ob_30, but no walk from a start or from
    another dock enters wp11's refuel window, so no AUV ever has that battery."""
    instance = compile_instance(_isolated_dock_mission())
    group = next(g for g in instance.groups if g.name == "ob_30[image+sample]")
    diagnosis = diagnose(instance)
    assert diagnosis.infeasible
    found = next(f for f in diagnosis.findings if group.index in f.groups)
    assert found.kind == "unreachable" and found.definite
    assert "no walk enters the refuel window of wp11" in found.message
    result = solve(_isolated_dock_mission(), time_limit=2.0, workers=1, seed=0)
    assert result.status is Status.INFEASIBLE and "wp11" in (result.reason or "")


def test_a_dock_a_full_battery_reaches_keeps_its_visits_open() -> None:
    """At 0.45 a metre a full battery sails the 186 m from wp6 to wp11, so
    ob_30 is within reach and nothing is proven about it."""
    instance = compile_instance(_isolated_dock_mission(rate=0.45))
    group = next(g for g in instance.groups if g.name == "ob_30[image+sample]")
    assert not unreachable_by_walks(instance, "rexrov1", group)
    assert not any(group.index in f.groups for f in diagnose(instance).findings)
