"""Current fields, the current-aware mission, and plans made for a current.

The plans here are made with short deterministic solves (fixed seed, one
worker) and checked with cpfleet's checker and VAL under cpfleet's domain and
the published one; the simulator executes them in the current they were made
for.
"""

from __future__ import annotations

import dataclasses
import json
import math
import re
import warnings
from pathlib import Path

import numpy as np
import pytest

from cpfleet import solve
from cpfleet.checker import check_plan
from cpfleet.cli import main
from cpfleet.currents import CurrentField, as_current_field, current_aware_mission
from cpfleet.exceptions import CpfleetInputError, CpfleetWarning
from cpfleet.mission import AUV, Goal, GoalKind, Mission, ObservationPoint, Waypoint
from cpfleet.pddl.problem_reader import parse_problem, read_problem
from cpfleet.pddl.problem_writer import problem_to_pddl
from cpfleet.plan.timed_plan import TimedPlan, parse_plan, read_plan
from cpfleet.planning.instance import StepKind
from cpfleet.resources import domain_path
from cpfleet.scenarios import load_preset
from cpfleet.simulator import SeaCurrent, execute, simulate
from cpfleet.simulator.kinematics import ground_speeds
from cpfleet.simulator.montecarlo import ForecastPlanner
from cpfleet.val import val_check_plan

DATA = Path(__file__).parent / "data" / "currents"
ROOT = Path(__file__).resolve().parents[1]


def _valid(mission: Mission, plan: TimedPlan, reference: Path | None = None) -> None:
    """The plan is valid for ``mission`` under cpfleet's domain (and the published one)."""
    domains = [(domain_path(), "cpfleet")]
    if reference is not None:
        domains.append((reference / "icaps2019_domain.pddl", "icaps2019"))
    for domain, flavour in domains:
        problem = problem_to_pddl(mission, flavour=flavour)  # type: ignore[arg-type]
        result = check_plan(domain, problem, plan)
        assert result.valid, result.report(5)
        verdict = val_check_plan(domain.read_text(), problem, plan.to_text(3))
        assert verdict.valid, verdict.reason


# ---------------------------------------------------------------------------
# fields
# ---------------------------------------------------------------------------


def test_uniform_field_is_the_same_everywhere() -> None:
    field = CurrentField.uniform(0.15, -0.1)
    values = field.at(np.array([-1e6, 0.0, 3.5]), np.array([2.0, 0.0, 1e6]))
    assert values.shape == (3, 2)
    assert np.all(values == [0.15, -0.1])
    assert field.is_uniform and field.max_speed == pytest.approx(math.hypot(0.15, 0.1))
    assert str(field) == "uniform current (0.15, -0.1) m/s"


def test_bilinear_interpolation_is_exact_for_a_bilinear_field_and_clamps_outside() -> None:
    xs, ys = [0.0, 10.0, 30.0], [0.0, 20.0]

    def u(x: float, y: float) -> float:
        return 0.1 + 0.01 * x - 0.002 * y + 0.0001 * x * y

    points = [(x, y, u(x, y), -u(x, y)) for x in xs for y in ys]
    field = CurrentField.from_points(points)
    px = np.array([5.0, 17.0, 29.0, 0.0])
    py = np.array([3.0, 11.0, 19.5, 20.0])
    expected = np.array([u(x, y) for x, y in zip(px, py, strict=True)])
    got = field.at(px, py)
    assert np.allclose(got[:, 0], expected) and np.allclose(got[:, 1], -expected)
    # outside the grid the nearest edge value holds
    assert np.allclose(field.at(-50.0, 100.0), [u(0, 20), -u(0, 20)])
    assert not field.is_uniform


def test_csv_and_json_files_give_the_same_field() -> None:
    a = CurrentField.from_file(DATA / "field.csv")
    b = CurrentField.from_file(DATA / "field.json")
    x = np.linspace(-300, 300, 7)
    y = np.linspace(-200, 500, 7)
    assert np.array_equal(a.at(x, y), b.at(x, y))
    assert np.allclose(a.at(0.0, 150.0), [0.15, 0.075])
    assert str(a) == f"current field from {DATA / 'field.csv'}: 2 x 2 nodes, up to 0.224 m/s"


@pytest.mark.parametrize(
    ("name", "expected"),
    [
        (
            "bad_number.csv",
            r"bad_number\.csv:3: current field: v must be a finite number, got 'abc'",
        ),
        ("bad_header.csv", r"bad_header\.csv:1: .*columns x,y,u,v"),
        ("bad_columns.csv", r"bad_columns\.csv:3: .*expected 4 values"),
        ("bad_grid.csv", r"bad_grid\.csv: .*fill a grid.*\(1, 1\) is missing"),
        (
            "bad_duplicate.csv",
            r"bad_duplicate\.csv: .*line 3: node \(0, 0\) is also given at line 2",
        ),
        ("bad_empty.csv", r"bad_empty\.csv: .*empty"),
        (
            "bad_point.json",
            r"bad_point\.json: current field: points\[0\] must be an object with x, y, u, v",
        ),
        (
            "bad_value.json",
            r"bad_value\.json: current field: points\[0\]\.v must be a finite number, got 'fast'",
        ),
        ("bad_syntax.json", r"bad_syntax\.json:3:1: .*not JSON"),
        (
            "bad_key.json",
            r"bad_key\.json: current field: expected \{\"points\": \[\.\.\.\]\}, "
            "got the keys nodes",
        ),
    ],
)
def test_malformed_field_files_name_file_line_and_field(name: str, expected: str) -> None:
    with pytest.raises(CpfleetInputError) as info:
        CurrentField.from_file(DATA / name)
    assert re.search(expected, str(info.value)), str(info.value)


def test_field_file_errors_for_missing_file_and_suffix(tmp_path: Path) -> None:
    with pytest.raises(CpfleetInputError, match="no such file"):
        CurrentField.from_file(tmp_path / "none.csv")
    other = tmp_path / "field.txt"
    other.write_text("x,y,u,v\n0,0,0,0\n")
    with pytest.raises(CpfleetInputError, match=r"\.csv or \.json"):
        CurrentField.from_file(other)


def test_as_current_field_accepts_the_documented_forms() -> None:
    assert as_current_field(None) is None
    forms = ((0.1, 0.2), [0.1, 0.2], np.array([0.1, 0.2]), SeaCurrent(0.1, 0.2))
    for value in (*forms, CurrentField.uniform(0.1, 0.2)):
        field = as_current_field(value)
        assert field is not None and np.allclose(field.at(0.0, 0.0), [0.1, 0.2])
    with pytest.raises(CpfleetInputError, match=r"\(u, v\)"):
        as_current_field((0.1, 0.2, 0.3))
    with pytest.raises(CpfleetInputError, match="finite"):
        as_current_field((math.nan, 0.0))
    with pytest.raises(TypeError):
        as_current_field("0.1,0.2")


# ---------------------------------------------------------------------------
# the current-aware mission
# ---------------------------------------------------------------------------


def test_water_distances_are_the_auvs_largest_and_direction_dependent() -> None:
    m = load_preset("demo")
    m = m.replace(auvs=(m.auvs[0], dataclasses.replace(m.auvs[1], speed=0.25)))
    c = np.array([0.15, 0.1])
    cm = current_aware_mission(m, (0.15, 0.1))
    assert cm.symmetric_distances is False
    asv = m.asv
    assert asv is not None
    taf = m.constants.time_addition_factor

    def ratio(u: np.ndarray, s: float, current: np.ndarray) -> float:
        return s / float(ground_speeds(u[None, :], np.array([s]), current)[0])

    legs = (("wp0", "wp6"), ("wp6", "wp0"), ("wp10", "wp15"), ("wp15", "wp10"))
    for a, b in legs:
        pa, pb = m.waypoint(a), m.waypoint(b)
        u = np.array([pb.x - pa.x, pb.y - pa.y])
        u /= np.hypot(*u)
        auvs = max(ratio(u, 0.33, c), ratio(u, 0.25, c))
        assert auvs > ratio(u, asv.speed, c) / taf
        exact = m.distance(a, b) * auvs
        assert exact <= cm.distance(a, b) < exact + 1e-4  # rounded up to 4 decimals
    # a slow ASV's travel time through the current sets a head leg's distance
    slow = m.replace(asv=dataclasses.replace(asv, speed=0.05))
    weak = np.array([0.035, 0.025])
    sm = current_aware_mission(slow, (0.035, 0.025))
    asv_sets = 0
    for a, b in legs:
        pa, pb = m.waypoint(a), m.waypoint(b)
        u = np.array([pb.x - pa.x, pb.y - pa.y])
        u /= np.hypot(*u)
        auvs = max(ratio(u, 0.33, weak), ratio(u, 0.25, weak))
        boat = ratio(u, 0.05, weak) / taf
        asv_sets += boat > auvs
        exact = m.distance(a, b) * max(auvs, boat)
        assert exact <= sm.distance(a, b) < exact + 1e-4
    assert asv_sets > 0
    assert cm.distance("wp0", "wp6") != cm.distance("wp6", "wp0")
    assert cm.distance("wp0", "wp0") == 0.0
    # the exploration circle costs more water than in still water
    assert cm.constants.circle_perimeter > m.constants.circle_perimeter
    assert current_aware_mission(m, None) is m


def _triangle(current_ok: bool = True) -> Mission:
    """Three waypoints: start ``wpa``, ``wpn`` 86.6 m away at 30 degrees, ``wpf`` 100 m at 60.

    Still water visits the nearer ``wpn`` first (136.6 m against 150 m).  In
    a current of 0.36 m/s along x (faster than the AUV's 0.33 m/s) only legs
    within 66.4 degrees of the current can be held: ``wpn -> wpf`` (120
    degrees) cannot, ``wpf -> wpn`` (-60 degrees) can.
    """
    wps = (
        Waypoint("wpa", 0.0, 0.0),
        Waypoint("wpn", 75.0, 43.30127),
        Waypoint("wpf", 50.0, 86.60254),
    )
    obs = (
        ObservationPoint("ob_n", "wpn", image_data=1),
        ObservationPoint("ob_f", "wpf", image_data=1),
    )
    goals = (Goal(GoalKind.IMAGE, "ob_n"), Goal(GoalKind.IMAGE, "ob_f"))
    auv = AUV("rexrov1", "wpa", camera="rexrov1_camera", image_capacity=5)
    return Mission(
        name="triangle",
        waypoints=wps,
        observation_points=obs,
        docks=(),
        transmission_centre=None,
        auvs=(auv,),
        asv=None,
        goals=goals,
    )


def _visit_order(plan: TimedPlan) -> list[str]:
    return [a.args[2] for a in sorted(plan, key=lambda a: a.start) if a.name == "rexrov_navigate"]


def test_a_current_that_forbids_one_direction_makes_the_plan_go_the_other_way(
    reference_dir: Path, validate_binary: Path
) -> None:
    m = _triangle()
    still = solve(m, time_limit=3, seed=0, workers=1)
    assert still.plan is not None and _visit_order(still.plan) == ["wpn", "wpf"]
    cm = current_aware_mission(m, (0.36, 0.0))
    assert not cm.has_distance("wpn", "wpf") and cm.has_distance("wpf", "wpn")
    assert not cm.has_distance("wpn", "wpa") and cm.has_distance("wpa", "wpf")
    result = solve(m, time_limit=3, seed=0, workers=1, current=(0.36, 0.0))
    assert result.plan is not None and result.plan_valid is True
    assert _visit_order(result.plan) == ["wpf", "wpn"]
    _valid(cm, result.plan, reference_dir)
    run = simulate(m, result.plan, current=(0.36, 0.0))
    assert not run.goals_lost
    assert run.executed_makespan <= float(result.makespan) * 1.01


def test_pddl_round_trip_keeps_one_way_legs_and_the_checker_enforces_them() -> None:
    cm = current_aware_mission(_triangle(), (0.36, 0.0))
    text = problem_to_pddl(cm)
    with pytest.warns(CpfleetWarning, match="given in one direction only"):
        back = parse_problem(text)  # the reader keeps them one way, and says so
    assert back.symmetric_distances is False
    for a in cm.waypoint_names:
        for b in cm.waypoint_names:
            assert back.has_distance(a, b) == cm.has_distance(a, b), (a, b)
            if cm.has_distance(a, b):
                assert back.distance(a, b) == cm.distance(a, b)
    # a navigation over the leg the current forbids is not applicable
    d = 86.60254 / 0.33 * 3
    bad = parse_plan(
        f"0.000: (rexrov_navigate rexrov1 wpa wpn) [{d:.3f}]\n"
        f"{d + 0.01:.3f}: (rexrov_navigate rexrov1 wpn wpf) [10.000]\n"
    )
    assert not check_plan(domain_path(), text, bad).valid


def test_current_aware_plan_executes_within_one_percent(
    reference_dir: Path, validate_binary: Path
) -> None:
    m = load_preset("demo")
    current = (0.15, 0.1)
    result = solve(m, time_limit=4, seed=0, workers=1, current=current)
    assert result.plan is not None and result.plan_valid is True
    _valid(current_aware_mission(m, current), result.plan, reference_dir)
    run = simulate(m, result.plan, current=SeaCurrent(*current))
    assert not run.goals_lost
    assert abs(run.executed_makespan - float(result.makespan)) <= 0.01 * float(result.makespan)
    assert min(run.min_energy_margin.values()) >= 0.0


def test_plan_made_for_a_field_executes_in_that_field(validate_binary: Path) -> None:
    m = load_preset("demo")
    field = CurrentField.from_file(DATA / "field.csv")
    result = solve(m, time_limit=4, seed=0, workers=1, current=field)
    assert result.plan is not None and result.plan_valid is True
    _valid(current_aware_mission(m, field), result.plan)
    run = simulate(m, result.plan, current=field)
    assert not run.goals_lost
    assert abs(run.executed_makespan - float(result.makespan)) <= 0.01 * float(result.makespan)
    assert min(run.min_energy_margin.values()) >= 0.0
    # the field moves the vehicles differently from its mean
    uniform = simulate(m, result.plan, current=(0.15, 0.075))
    assert uniform.min_energy_margin != run.min_energy_margin


def test_uniform_field_plans_like_the_uniform_current() -> None:
    m = load_preset("demo")
    a = current_aware_mission(m, (0.1, -0.05))
    grid = [(x, y, 0.1, -0.05) for x in (-1000.0, 1000.0) for y in (-1000.0, 1000.0)]
    b = current_aware_mission(m, CurrentField.from_points(grid))
    assert a.distance_table == b.distance_table
    assert a.constants == b.constants


def test_an_explored_point_in_too_strong_a_current_is_an_error() -> None:
    with pytest.raises(CpfleetInputError, match="exploration circle"):
        current_aware_mission(load_preset("demo"), (0.4, 0.0))


# ---------------------------------------------------------------------------
# command line
# ---------------------------------------------------------------------------


def test_solve_and_simulate_read_a_negative_current_without_equals(
    tmp_path: Path, validate_binary: Path
) -> None:
    plan, problem, report = tmp_path / "p.txt", tmp_path / "p.pddl", tmp_path / "r.json"
    args = ["solve", "demo", "--current", "-0.05,0.1", "--time-limit", "3", "--workers", "1"]
    out = ["--plan-out", str(plan), "--problem-out", str(problem), "--quiet"]
    assert main([*args, *out, "--report-out", str(report)]) == 0
    cm = current_aware_mission(load_preset("demo"), (-0.05, 0.1))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        written = read_problem(problem)
    assert written.distance_table == cm.distance_table
    verdict = val_check_plan(domain_path().read_text(), problem.read_text(), plan.read_text())
    assert verdict.valid, verdict.reason
    assert json.loads(report.read_text())["current"] == "-0.05,0.1"
    sim_report = tmp_path / "s.json"
    simulate_args = ["simulate", "demo", str(plan), "--current", "-0.05,0.1", "--quiet"]
    status = main([*simulate_args, "--report-out", str(sim_report)])
    assert status == 0
    assert json.loads(sim_report.read_text())["current"] == [-0.05, 0.1]
    run = simulate("demo", read_plan(plan), current=(-0.05, 0.1))
    assert abs(run.executed_makespan - float(read_plan(plan).makespan)) <= 0.01 * float(
        read_plan(plan).makespan
    )


def test_cli_current_field_and_bad_currents(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    plan = tmp_path / "p.txt"
    base = ["solve", "demo", "--time-limit", "3", "--workers", "1", "--quiet", "--plan-out"]
    assert main([*base, str(plan), "--current-field", str(DATA / "field.json")]) == 0
    assert (
        main(
            ["simulate", "demo", str(plan), "--current-field", str(DATA / "field.json"), "--quiet"]
        )
        == 0
    )
    capsys.readouterr()
    assert main([*base, str(tmp_path / "q.txt"), "--current", "-0.05"]) == 2
    assert "current must be 'U,V'" in capsys.readouterr().err
    assert (
        main([*base, str(tmp_path / "q.txt"), "--current-field", str(DATA / "bad_number.csv")]) == 2
    )
    assert "bad_number.csv:3" in capsys.readouterr().err
    assert not (tmp_path / "q.txt").exists()
    both = ["simulate", "demo", str(plan), "--current", "0.1,0", "--quiet"]
    status = main([*both, "--current-field", str(DATA / "field.csv")])
    assert status == 2
    assert "either --current or --current-field" in capsys.readouterr().err


# ---------------------------------------------------------------------------
# README
# ---------------------------------------------------------------------------


def test_readme_planning_for_currents_snippet_runs() -> None:
    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    section = readme.split("## Planning for currents", 1)
    assert len(section) == 2, "the README has no 'Planning for currents' section"
    body = section[1].split("\n## ", 1)[0]
    snippet = re.search(r"```python\n(.*?)```", body, re.S)
    assert snippet is not None
    exec(compile(snippet.group(1), "README.md", "exec"), {})


def test_a_strong_current_is_planned_with_pure_navigations_and_executes_as_planned(
    reference_dir: Path, validate_binary: Path
) -> None:
    # at 0.25 m/s head legs cost about five times their length: an AUV above
    # the refuel bound may be unable to reach the next visit, so the routes
    # burn the surplus with one navigation before a refuel
    m = load_preset("problem_1", 3)
    current = (0.25, 0.1)
    result = solve(m, time_limit=30, seed=0, workers=1, current=current, stages=())
    assert result.plan is not None and result.plan_valid is True
    assert result.schedule is not None and result.schedule.count(StepKind.NAVIGATE) >= 1
    _valid(current_aware_mission(m, current), result.plan, reference_dir)
    run = simulate(m, result.plan, current=SeaCurrent(*current))
    assert not run.goals_lost
    assert abs(run.executed_makespan - float(result.makespan)) <= 0.01 * float(result.makespan)
    assert min(run.min_energy_margin.values()) >= 0.0


def test_replanning_for_the_forecast_expects_what_the_forecast_drains() -> None:
    # a current-aware plan in its own current: nothing departs from the forecast
    m = load_preset("demo")
    current = (0.15, 0.1)
    result = solve(m, time_limit=4, seed=0, workers=1, current=current)
    assert result.plan is not None
    planner = ForecastPlanner("heuristic", current)
    run = execute(m, result.plan, current=current, forecast=current, planner=planner)
    assert run.replans == ()
    assert run.simulation.executed_makespan == pytest.approx(float(result.makespan), abs=1e-6)
    # judged against still water, every head leg drains "too much" and triggers replans
    naive = execute(m, result.plan, current=current, planner=planner)
    assert any(r.cause == "consumption" for r in naive.replans)


def test_cli_single_run_replans_for_the_forecast(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    current = (0.15, 0.1)
    result = solve("demo", time_limit=4, seed=0, workers=1, current=current)
    assert result.plan is not None
    plan = tmp_path / "plan.txt"
    result.write_plan(plan)
    base = ["simulate", "demo", str(plan), "--current", "0.15,0.1", "--replan"]
    base += ["--replanner", "heuristic", "--time-limit", "1"]
    aware, naive = tmp_path / "aware.json", tmp_path / "naive.json"
    assert main([*base, "--replan-forecast", "--report-out", str(aware)]) == 0
    assert json.loads(aware.read_text(encoding="utf-8"))["replans"] == 0
    main([*base, "--report-out", str(naive)])
    assert json.loads(naive.read_text(encoding="utf-8"))["replans"] > 0
    capsys.readouterr()
    assert main(["simulate", "demo", str(plan), "--replan-forecast"]) == 2
    assert "--replan-forecast needs --replan" in capsys.readouterr().err
