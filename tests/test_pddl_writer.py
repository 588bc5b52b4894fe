"""The PDDL problem writer: content, flavours, exact numbers, and parsing by unified-planning."""

from __future__ import annotations

import re
from fractions import Fraction
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from unified_planning.io import PDDLReader

from cpfleet.exceptions import MissionError
from cpfleet.mission import (
    ASV,
    AUV,
    DockingPoint,
    DomainConstants,
    Goal,
    GoalKind,
    Mission,
    ObservationPoint,
    TransmissionCentre,
    Waypoint,
)
from cpfleet.pddl.problem_writer import (
    CONSTANT_FUNCTIONS,
    DOMAIN_NAMES,
    domain_file,
    format_number,
    problem_to_pddl,
    write_problem,
)
from cpfleet.resources import domain_path


def small_mission(**changes: object) -> Mission:
    """Two AUVs (one camera-only and not capable), two docks, three observation points."""
    mission = Mission(
        name="small",
        waypoints=(
            Waypoint("wp0", 0.0, 0.0, region=0),
            Waypoint("wp1", 30.5, 40.25, depth=2.0, region=1),
            Waypoint("wp2", -10.0, 5.0),
            Waypoint("wp3", 60.0, 1e-05),
            Waypoint("wp4", 55.0, 70.0),
        ),
        observation_points=(
            ObservationPoint("ob1", "wp1"),
            ObservationPoint("ob2", "wp3", image_data=None),
            ObservationPoint("ob3", "wp4", image_data=2, sample_data=None),
        ),
        docks=(DockingPoint("wp2"), DockingPoint("wp4")),
        transmission_centre=TransmissionCentre("wp0"),
        auvs=(
            AUV("r1", "wp0", camera="cam1", perception_sensor="per1", initial_energy=80.5),
            AUV("r2", "wp2", speed=0.5, camera="cam2", capable=False, image_capacity=3),
        ),
        asv=ASV("asv1", "wp0", speed=1.5),
        goals=(
            Goal(GoalKind.IMAGE, "ob1"),
            Goal(GoalKind.EXPLORE, "ob2"),
            Goal(GoalKind.SAMPLE, "ob1"),
            Goal(GoalKind.TARGET, "ob3"),
            Goal(GoalKind.DATA, "wp0"),
        ),
    )
    return mission.replace(**changes) if changes else mission


def _facts(text: str, predicate: str) -> list[tuple[str, ...]]:
    return [tuple(m.split()) for m in re.findall(rf"\({predicate} ([^()]*)\)", text)]


def _fluents(text: str, function: str) -> dict[tuple[str, ...], str]:
    pattern = rf"\(= \({re.escape(function)}((?: [^()]+)?)\) ([^()\s]+)\)"
    return {tuple(args.split()): value for args, value in re.findall(pattern, text)}


# ---------------------------------------------------------------------------
# numbers
# ---------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("value", "text"),
    [
        (5, "5"),
        (0, "0"),
        (0.0, "0.0"),
        (-0.0, "0.0"),
        (100.0, "100.0"),
        (0.1, "0.1"),
        (1e-05, "0.00001"),
        (1e16, "10000000000000000.0"),
        (-2.5, "-2.5"),
        (50.24, "50.24"),
    ],
)
def test_format_number(value: float, text: str) -> None:
    assert format_number(value) == text


@settings(deadline=None, suppress_health_check=[HealthCheck.too_slow])  # no time limits
@given(st.floats(allow_nan=False, allow_infinity=False))
def test_format_number_round_trips_every_float(value: float) -> None:
    text = format_number(value)
    assert re.fullmatch(r"-?[0-9]+\.[0-9]+", text)
    assert float(text) == value


@pytest.mark.parametrize("value", [float("inf"), float("nan")])
def test_format_number_rejects_non_finite(value: float) -> None:
    with pytest.raises(ValueError, match="finite"):
        format_number(value)


# ---------------------------------------------------------------------------
# content
# ---------------------------------------------------------------------------


def test_header_objects_and_vehicles() -> None:
    text = problem_to_pddl(small_mission())
    assert "(define (problem small)" in text
    assert f"(:domain {DOMAIN_NAMES['cpfleet']})" in text
    assert "    wp0 wp1 wp2 wp3 wp4 - waypoint\n" in text
    assert "    ob1 ob2 ob3 - observation_point\n" in text
    assert "    r1 r2 - rexrov\n" in text
    assert "    asv1 - robot-surface\n" in text
    assert "    cam1 per1 cam2 - sensors\n" in text
    assert _facts(text, "rexrov_at") == [("r1", "wp0"), ("r2", "wp2")]
    assert _facts(text, "rexrov_available") == [("r1",), ("r2",)]
    assert _facts(text, "rexrov_undocked") == [("r1",), ("r2",)]
    assert _facts(text, "rexrov_capable") == [("r1",)]
    assert _facts(text, "rexrov_on_board") == [("cam1", "r1"), ("per1", "r1"), ("cam2", "r2")]
    assert _facts(text, "rexrov_camera_free") == [("cam1",), ("cam2",)]
    assert _facts(text, "rexrov_perception_sensor_free") == [("per1",)]
    assert _facts(text, "robot_surface_at") == [("asv1", "wp0")]
    assert _facts(text, "robot_surface_available") == [("asv1",)]
    assert _fluents(text, "rexrov_energy") == {("r1",): "80.5", ("r2",): "100.0"}
    assert _fluents(text, "rexrov_avg_forward_speed") == {("r1",): "0.33", ("r2",): "0.5"}
    assert _fluents(text, "rexrov_image_data_capacity") == {("r1",): "5", ("r2",): "3"}
    assert _fluents(text, "robot_surface_avg_forward_speed") == {("asv1",): "1.5"}
    for function in (
        "rexrov_energy_capacity",
        "rexrov_consumption_rate",
        "rexrov_recharge_rate",
        "rexrov_sample_data",
        "rexrov_sample_data_capacity",
        "rexrov_image_data",
    ):
        assert set(_fluents(text, function)) == {("r1",), ("r2",)}, function


def test_places_docks_and_observation_data() -> None:
    text = problem_to_pddl(small_mission())
    assert _facts(text, "control_centre_at") == [("wp0",)]
    assert _facts(text, "channel_free") == [("wp0",)]
    assert _facts(text, "observation_at") == [("ob1", "wp1"), ("ob2", "wp3"), ("ob3", "wp4")]
    assert _fluents(text, "ob_image_capture") == {("ob1",): "1", ("ob3",): "2"}
    assert _fluents(text, "ob_sample_inspection") == {("ob1",): "1", ("ob2",): "1"}
    assert _facts(text, "docking_point") == [("wp2",), ("wp4",)]
    assert _facts(text, "dock_pos1") == [("wp2",)]
    assert _facts(text, "dock_pos2") == [("wp4",)]
    assert _facts(text, "dock_pos3") == []


def test_distances_every_ordered_pair_exactly() -> None:
    mission = small_mission()
    distances = _fluents(problem_to_pddl(mission), "distance")
    names = mission.waypoint_names
    assert set(distances) == {(a, b) for a in names for b in names}
    for (a, b), text in distances.items():
        assert float(text) == mission.distance(a, b)


def test_distances_from_a_partial_table_skip_undefined_legs() -> None:
    table = {("wp0", "wp1"): 12.25, ("wp1", "wp2"): 1 / 3, ("wp2", "wp3"): 7.0, ("wp3", "wp4"): 1.0}
    table[("wp2", "wp4")] = 4.0
    mission = small_mission(distance_table=table)
    distances = _fluents(problem_to_pddl(mission), "distance")
    assert distances[("wp1", "wp0")] == "12.25"
    assert float(distances[("wp2", "wp1")]) == 1 / 3
    assert ("wp0", "wp3") not in distances
    assert ("wp0", "wp0") in distances


def test_close_to_is_the_dynamic_nearest_dock_allocation() -> None:
    mission = small_mission()
    close_to = {wp: dock for wp, dock in _facts(problem_to_pddl(mission), "close_to")}
    assert close_to == mission.refuel_allocation()
    assert close_to["wp1"] == "wp4" and close_to["wp0"] == "wp2"


def test_close_to_static_variant_single_dock_at_the_centre() -> None:
    mission = small_mission(docks=(DockingPoint("wp0"),))
    close_to = _facts(problem_to_pddl(mission), "close_to")
    assert close_to == [(wp, "wp0") for wp in mission.waypoint_names]


def test_close_to_explicit_table() -> None:
    mission = small_mission(close_to={"wp1": "wp2", "wp3": "wp2"})
    assert _facts(problem_to_pddl(mission), "close_to") == [("wp1", "wp2"), ("wp3", "wp2")]


def test_can_act_everywhere_by_default() -> None:
    mission = small_mission()
    facts = _facts(problem_to_pddl(mission), "rexrov_can_act")
    assert facts == [(a.name, wp) for a in mission.auvs for wp in mission.waypoint_names]


def test_can_act_from_the_mission() -> None:
    mission = small_mission(can_act={"r1": {"wp1", "wp0"}})
    facts = _facts(problem_to_pddl(mission), "rexrov_can_act")
    assert facts == [("r1", "wp0"), ("r1", "wp1")]


def test_can_act_argument_overrides_the_mission() -> None:
    mission = small_mission(can_act={"r1": {"wp1"}})
    text = problem_to_pddl(mission, can_act={"r2": ["wp4", "wp3"], "r1": []})
    assert _facts(text, "rexrov_can_act") == [("r2", "wp3"), ("r2", "wp4")]
    (derived,) = [line for line in text.splitlines() if line.startswith("; cpfleet-derived")]
    assert derived == "; cpfleet-derived distance close_to"


@pytest.mark.parametrize(
    ("can_act", "message"),
    [({"r9": ["wp0"]}, "unknown AUV 'r9'"), ({"r1": ["wp0", "wp9"]}, "unknown waypoint 'wp9'")],
)
def test_can_act_argument_is_checked(can_act: dict[str, list[str]], message: str) -> None:
    with pytest.raises(MissionError, match=message):
        problem_to_pddl(small_mission(), can_act=can_act)


def test_goals_in_mission_order() -> None:
    text = problem_to_pddl(small_mission())
    goal = text[text.index("(:goal") :]
    assert re.findall(r"\((rexrov_\w+) ([^()]*)\)", goal) == [
        ("rexrov_image_observed", "wp1 ob1"),
        ("rexrov_ob_explored", "wp3 ob2"),
        ("rexrov_samples_adquired", "wp1 ob1"),
        ("rexrov_target_inquired", "wp4 ob3"),
        ("rexrov_data_transmitted", "wp0"),
    ]


def test_constants_in_cpfleet_flavour() -> None:
    constants = DomainConstants(time_addition_factor=2.5, navigation_reserve=0.0)
    text = problem_to_pddl(small_mission(constants=constants))
    for field, function in CONSTANT_FUNCTIONS.items():
        assert _fluents(text, function) == {(): format_number(getattr(constants, field))}
    assert _fluents(text, "circle-perimeter") == {(): "50.24"}
    assert _fluents(text, "total-distance") == {(): "0"}


@pytest.mark.parametrize(
    ("metric", "line"),
    [
        ("makespan", "(:metric minimize (total-time))"),
        ("total-distance", "(:metric minimize (total-distance))"),
        (None, None),
    ],
)
def test_metric(metric: str | None, line: str | None) -> None:
    text = problem_to_pddl(small_mission(), metric=metric)  # type: ignore[arg-type]
    if line is None:
        assert ":metric" not in text
    else:
        assert line in text


def test_name_override_and_checks() -> None:
    assert "(define (problem other-name_2)" in problem_to_pddl(small_mission(), name="other-name_2")
    with pytest.raises(MissionError, match="problem name"):
        problem_to_pddl(small_mission(), name="2bad")
    with pytest.raises(MissionError, match="problem name"):
        problem_to_pddl(small_mission(), name="has space")


def test_unknown_flavour_and_metric() -> None:
    with pytest.raises(ValueError, match="flavour"):
        problem_to_pddl(small_mission(), flavour="pddl3")  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="metric"):
        problem_to_pddl(small_mission(), metric="energy")  # type: ignore[arg-type]


def test_structured_comments() -> None:
    text = problem_to_pddl(small_mission(description='two "AUVs"\nand a surface vehicle'))
    assert '; cpfleet-description "two \\"AUVs\\"\\nand a surface vehicle"\n' in text
    assert "; cpfleet-derived distance close_to rexrov_can_act\n" in text
    assert "; cpfleet-coordinates wp1 30.5 40.25 depth=2.0 region=1\n" in text
    assert "; cpfleet-coordinates wp3 60.0 0.00001\n" in text


def test_write_problem(tmp_path: Path) -> None:
    path = tmp_path / "p.pddl"
    write_problem(small_mission(), path, metric="total-distance", name="file")
    expected = problem_to_pddl(small_mission(), metric="total-distance", name="file")
    assert path.read_text(encoding="utf-8") == expected


# ---------------------------------------------------------------------------
# flavours
# ---------------------------------------------------------------------------


def test_icaps2019_flavour() -> None:
    text = problem_to_pddl(small_mission(), flavour="icaps2019")
    assert f"(:domain {DOMAIN_NAMES['icaps2019']})" in text
    assert "docking_point" not in text
    for function in CONSTANT_FUNCTIONS.values():
        assert f"({function})" not in text
    assert _facts(text, "dock_pos1") == [("wp2",)] and _facts(text, "dock_pos2") == [("wp4",)]
    assert _fluents(text, "circle-perimeter") == {(): "50.24"}


def test_icaps2019_flavour_keeps_a_custom_circle_perimeter() -> None:
    mission = small_mission(constants=DomainConstants(circle_perimeter=31.4))
    text = problem_to_pddl(mission, flavour="icaps2019")
    assert _fluents(text, "circle-perimeter") == {(): "31.4"}


def test_icaps2019_flavour_rejects_custom_constants() -> None:
    mission = small_mission(constants=DomainConstants(send_duration=25.0, undock_energy=0.5))
    with pytest.raises(MissionError, match=r"send_duration=25\.0.*undock_energy=0\.5"):
        problem_to_pddl(mission, flavour="icaps2019")


def test_icaps2019_flavour_rejects_a_fourth_dock() -> None:
    docks = tuple(DockingPoint(w) for w in ("wp1", "wp2", "wp3", "wp4"))
    mission = small_mission(docks=docks)
    assert _facts(problem_to_pddl(mission), "docking_point") == [(d.waypoint,) for d in docks]
    with pytest.raises(MissionError, match="at most 3 docks"):
        problem_to_pddl(mission, flavour="icaps2019")


def test_domain_file() -> None:
    assert domain_file("cpfleet") == domain_path()
    with pytest.raises(ValueError, match="not bundled"):
        domain_file("icaps2019")
    with pytest.raises(ValueError, match="unknown PDDL flavour"):
        domain_file("strips")  # type: ignore[arg-type]


# ---------------------------------------------------------------------------
# unified-planning reads what the writer writes
# ---------------------------------------------------------------------------


@pytest.mark.parametrize(
    "mission",
    [
        small_mission(),
        small_mission(asv=None, transmission_centre=None, goals=(Goal(GoalKind.EXPLORE, "ob1"),)),
        small_mission(can_act={"r1": {"wp0", "wp1"}}, goals=()),
        small_mission(distance_table={("wp0", "wp1"): 3.5, ("wp1", "wp3"): 0.1}),
    ],
    ids=["small", "no-asv-no-centre", "restricted-no-goals", "partial-table"],
)
def test_unified_planning_parses_written_problems(mission: Mission, tmp_path: Path) -> None:
    path = tmp_path / "problem.pddl"
    write_problem(mission, path)
    problem = PDDLReader().parse_problem(str(domain_path()), str(path))
    assert {o.name for o in problem.all_objects} == {n for n, _ in mission.iter_objects()}
    distance = problem.fluent("distance")
    initial = problem.explicit_initial_values
    for a in mission.waypoint_names:
        for b in mission.waypoint_names:
            key = distance(problem.object(a), problem.object(b))
            if mission.has_distance(a, b):
                value = initial[key].constant_value()
                assert Fraction(value) == Fraction(format_number(mission.distance(a, b)))
            else:
                assert key not in initial
