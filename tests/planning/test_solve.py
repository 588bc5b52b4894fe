"""solve(): end to end, infeasibility reasons, the reference problem."""

from __future__ import annotations

import json
import math
import warnings
from dataclasses import replace
from pathlib import Path

from missions import line_mission, send_and_refuel_mission, transit_mission

from cpfleet.cli import main
from cpfleet.mission import AUV, Goal, GoalKind, Mission
from cpfleet.pddl.problem_reader import read_problem
from cpfleet.pddl.problem_writer import problem_to_pddl
from cpfleet.pipeline import solve
from cpfleet.plan.timed_plan import read_plan
from cpfleet.planning.instance import compile_instance
from cpfleet.resources import domain_path
from cpfleet.result import Status
from cpfleet.val import val_check_plan


def test_small_mission_end_to_end() -> None:
    m = line_mission(capacity=40, auvs=2)
    events = []
    r = solve(m, time_limit=10, seed=0, workers=1, deterministic=True, progress=events.append)
    assert r.status in (Status.FEASIBLE, Status.OPTIMAL)
    assert r.plan is not None and r.plan_valid is True
    assert r.makespan == float(r.plan.makespan)
    assert r.lower_bound <= r.plan.makespan
    assert 0 <= r.gap < 1
    assert r.total_distance == float(r.plan.total_distance(m))
    assert r.first_solution_seconds is not None
    assert events and events[-1].objective == r.makespan
    report = r.to_dict()
    for key in (
        "status",
        "makespan",
        "lower_bound",
        "gap",
        "total_distance",
        "solve_seconds",
        "first_solution_seconds",
        "goals",
        "actions",
        "plan_valid",
    ):
        assert key in report
    assert report["goals"] == len(m.goals) and report["actions"] == len(r.plan)
    json.loads(r.to_json())


def test_capability_nobody_has_is_infeasible() -> None:
    m = line_mission()
    m = m.replace(auvs=(AUV("rexrov1", "wp0"),))  # no camera
    r = solve(m, time_limit=5)
    assert r.status is Status.INFEASIBLE
    assert r.plan is None and math.isinf(r.makespan)
    assert "lacks camera" in (r.reason or "")


def _split_sensors(*, perception: bool = True) -> Mission:
    """``line_mission`` with 2 AUVs, a sample goal at ob_1 and ob_3, rexrov1 with a
    camera only, rexrov2 with a perception sensor only (or none)."""
    m = line_mission(auvs=2)
    one = replace(m.auvs[0], perception_sensor=None)
    two = replace(
        m.auvs[1], camera=None, perception_sensor="rexrov2_perception" if perception else None
    )
    sampled = ("ob_1", "ob_3")
    obs = tuple(replace(o, sample_data=1) if o.name in sampled else o for o in m.observation_points)
    goals = (*m.goals, *(Goal(GoalKind.SAMPLE, ob) for ob in sampled))
    return m.replace(auvs=(one, two), observation_points=obs, goals=goals)


def test_goals_of_one_point_split_between_auvs_with_different_sensors() -> None:
    # no AUV carries both sensors: ob_1's explore and image go to the camera, its
    # sample to the perception sensor (the domain's takes need no own exploration)
    m = _split_sensors()
    instance = compile_instance(m)
    names = {g.name for g in instance.groups}
    assert {"ob_1[explore+image]", "ob_1[sample]", "ob_3[sample]"} <= names
    assert "ob_1[explore+image+sample]" not in names
    r = solve(m, time_limit=5, workers=1, seed=0)
    assert r.status in (Status.FEASIBLE, Status.OPTIMAL)
    assert r.plan is not None and r.plan_valid
    assert {a.args[0] for a in r.plan if a.name == "rexrov_take_sample_data"} == {"rexrov2"}
    assert {a.args[0] for a in r.plan if a.name == "rexrov_take_image"} == {"rexrov1"}
    verdict = val_check_plan(domain_path().read_text(), problem_to_pddl(m), r.plan.to_text())
    assert verdict.valid, verdict.output


def test_a_sensor_split_still_needs_every_sensor_on_some_auv() -> None:
    m = _split_sensors(perception=False)
    r = solve(m, time_limit=5, workers=1, seed=0)
    assert r.status is Status.INFEASIBLE
    assert "ob_1[sample]" in (r.reason or "") and "lacks perception" in (r.reason or "")


def test_a_fleet_with_both_sensors_keeps_one_group_per_point() -> None:
    m = _split_sensors()
    both = replace(m.auvs[0], perception_sensor="rexrov1_perception")
    names = {g.name for g in compile_instance(m.replace(auvs=(both, m.auvs[1]))).groups}
    assert "ob_1[explore+image+sample]" in names and "ob_1[sample]" not in names


def test_goal_out_of_battery_reach_is_infeasible() -> None:
    # a capacity of 20 cannot even fly the 40 m to wp21 and explore (4 + 15.024)
    m = line_mission(capacity=15)
    r = solve(m, time_limit=5)
    assert r.status is Status.INFEASIBLE
    assert "battery" in (r.reason or "")


def test_no_asv_and_not_enough_energy() -> None:
    m = line_mission(capacity=33, asv=False)
    r = solve(m, time_limit=5)
    assert r.status is Status.INFEASIBLE and "no ASV" in (r.reason or "")


def test_reference_problem_within_its_can_act(reference_dir: Path, validate_binary: Path) -> None:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        m = read_problem(reference_dir / "icaps2019_problem.pddl")
    domain = reference_dir / "icaps2019_domain.pddl"
    r = solve(m, time_limit=10, seed=0, workers=1, deterministic=True, domain=domain)
    assert r.plan is not None and r.plan_valid is True
    assert m.can_act is not None
    for a in r.plan:
        if a.name == "rexrov_navigate":
            assert a.args[2] in m.can_act[a.args[0]]
    verdict = val_check_plan(
        domain.read_text(), problem_to_pddl(m, flavour="icaps2019"), r.plan_text()
    )
    assert verdict.valid, verdict.reason


def test_cli_writes_plan_report_and_problem(tmp_path: Path, validate_binary: Path) -> None:
    plan, report, problem = tmp_path / "p.txt", tmp_path / "r.json", tmp_path / "p.pddl"
    status = main(
        [
            "solve",
            "demo",
            "--time-limit",
            "5",
            "--workers",
            "1",
            "--deterministic",
            "--plan-out",
            str(plan),
            "--report-out",
            str(report),
            "--problem-out",
            str(problem),
            "--quiet",
        ]
    )
    assert status == 0
    data = json.loads(report.read_text())
    assert data["plan_valid"] is True
    assert float(read_plan(plan).makespan) == data["makespan"]
    verdict = val_check_plan(
        (Path(__file__).parents[2] / "pddl" / "cpfleet_domain.pddl").read_text(),
        problem.read_text(),
        plan.read_text(),
    )
    assert verdict.valid, verdict.reason


def test_a_mission_wider_than_a_charge_is_solved_with_refuels_in_a_row(
    validate_binary: Path,
) -> None:
    """The transit of ``missions.transit_mission`` (two refuels in a row) through
    the whole pipeline: a valid plan, where before its verdict was unknown."""
    m = transit_mission()
    r = solve(m, mode="ga", time_limit=4, seed=0, workers=1, energy_model="domain")
    assert r.status is Status.FEASIBLE, r.reason
    assert r.plan is not None and r.plan_valid
    assert r.lower_bound <= r.makespan
    verdict = val_check_plan(domain_path().read_text(), problem_to_pddl(m), r.plan.to_text())
    assert verdict.valid, verdict.reason


def test_a_mission_whose_send_strands_the_auv_but_for_a_refuel_is_solved(
    validate_binary: Path,
) -> None:
    """``missions.send_and_refuel_mission`` (a send, then a refuel from the TC)
    through the whole pipeline: a valid plan, where before its verdict was
    unknown."""
    m = send_and_refuel_mission()
    r = solve(m, mode="ga", time_limit=4, seed=0, workers=1)
    assert r.status is Status.FEASIBLE, r.reason
    assert r.plan is not None and r.plan_valid
    assert r.lower_bound <= r.makespan
    verdict = val_check_plan(domain_path().read_text(), problem_to_pddl(m), r.plan.to_text())
    assert verdict.valid, verdict.reason
