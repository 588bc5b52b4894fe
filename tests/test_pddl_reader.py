"""The PDDL problem reader: round trips, the published problem, warnings and malformed files."""

from __future__ import annotations

import math
import re
import warnings
from pathlib import Path

import pytest

from cpfleet.exceptions import (
    CpfleetInputError,
    CpfleetWarning,
    IgnoredInputWarning,
    MissionError,
    PddlSyntaxError,
    UnsupportedPddlError,
)
from cpfleet.geometry import complete_distance_matrix, recover_coordinates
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
from cpfleet.pddl.problem_reader import (
    MissingFluentError,
    clean_problem,
    parse_problem,
    read_clean_problem,
    read_problem,
)
from cpfleet.pddl.problem_writer import problem_to_pddl, write_problem


def base_mission() -> Mission:
    return Mission(
        name="base",
        waypoints=(
            Waypoint("wp0", 0.0, 0.0, region=0),
            Waypoint("wp1", 30.5, 40.25, depth=2.0, region=1),
            Waypoint("wp2", -10.0, 5.0, depth=0.5),
            Waypoint("wp3", 60.0, 1e-05),
            Waypoint("WP4", 55.0, -70.125, region=2),
        ),
        observation_points=(
            ObservationPoint("ob1", "wp1"),
            ObservationPoint("ob2", "wp3", image_data=None),
            ObservationPoint("ob3", "WP4", image_data=2, sample_data=None),
        ),
        docks=(DockingPoint("WP4"), DockingPoint("wp2")),
        transmission_centre=TransmissionCentre("wp0"),
        auvs=(
            AUV("r1", "wp0", camera="cam1", perception_sensor="per1", initial_energy=80.5),
            AUV(
                "r2",
                "wp2",
                speed=0.5,
                camera="cam2",
                capable=False,
                image_capacity=3,
                initial_image_data=1,
                consumption_rate=0.125,
            ),
            AUV("r3", "wp3", perception_sensor="per3", sample_capacity=2, initial_sample_data=2),
        ),
        asv=ASV("asv1", "wp0", speed=1.5, energy_capacity=80.0, consumption_rate=0.25),
        goals=(
            Goal(GoalKind.IMAGE, "ob1"),
            Goal(GoalKind.EXPLORE, "ob2"),
            Goal(GoalKind.SAMPLE, "ob1"),
            Goal(GoalKind.TARGET, "ob3"),
            Goal(GoalKind.DATA, "wp0"),
        ),
        description='a "base" mission\nover two lines',
    )


def catalogue() -> dict[str, Mission]:
    """Missions covering every feature the writer and reader exchange."""
    base = base_mission()
    return {
        "base": base,
        "explicit-table": base.replace(
            distance_table={
                ("wp0", "wp1"): 12.25,
                ("wp1", "wp0"): 12.5,
                ("wp1", "wp2"): 1 / 3,
                ("wp2", "wp3"): 7.0,
                ("wp3", "WP4"): 0.0,
                ("wp0", "wp0"): 0.0,
                ("wp2", "WP4"): 4.0,
            }
        ),
        "explicit-close-to": base.replace(close_to={"wp1": "wp2", "wp3": "wp2", "wp0": "WP4"}),
        "explicit-can-act": base.replace(
            can_act={"r1": {"wp0", "wp1"}, "r2": set(), "r3": {"wp3", "WP4", "wp0"}}
        ),
        "full-can-act-given": base.replace(
            can_act={a.name: set(base.waypoint_names) for a in base.auvs}
        ),
        "constants": base.replace(
            constants=DomainConstants(
                circle_perimeter=31.4,
                time_addition_factor=2.5,
                navigation_reserve=0.0,
                refuel_threshold=0.45,
                send_image_min_energy=7.5,
            )
        ),
        "bare": Mission(
            name="bare",
            waypoints=(Waypoint("a", 1.0, 2.0),),
            observation_points=(),
            docks=(),
            transmission_centre=None,
            auvs=(AUV("solo", "a"),),
            asv=None,
            goals=(),
        ),
        "many-docks": base.replace(
            docks=tuple(DockingPoint(w) for w in ("wp3", "wp1", "wp0", "WP4", "wp2"))
        ),
    }


def assert_same_mission(read: Mission, expected: Mission) -> None:
    """Field by field (distances over every pair), then as a whole."""
    for name in (
        "name",
        "waypoints",
        "observation_points",
        "docks",
        "transmission_centre",
        "auvs",
        "asv",
        "goals",
        "constants",
        "description",
        "close_to",
        "can_act",
    ):
        assert getattr(read, name) == getattr(expected, name), name
    names = expected.waypoint_names
    for a in names:
        for b in names:
            assert read.has_distance(a, b) == expected.has_distance(a, b), (a, b)
            if expected.has_distance(a, b):
                assert read.distance(a, b) == expected.distance(a, b), (a, b)
    if expected.distance_table is None:
        assert read.distance_table is None
        assert read == expected


@pytest.fixture(autouse=True)
def _no_warnings_unless_expected() -> None:
    """Reading cpfleet's own output must not warn: warnings become errors here."""
    warnings.simplefilter("error", CpfleetWarning)


# ---------------------------------------------------------------------------
# round trips
# ---------------------------------------------------------------------------


@pytest.mark.parametrize("case", sorted(catalogue()))
def test_round_trip_cpfleet_flavour(case: str) -> None:
    mission = catalogue()[case]
    assert_same_mission(parse_problem(problem_to_pddl(mission)), mission)


@pytest.mark.parametrize("case", ["base", "explicit-table", "explicit-can-act", "bare"])
def test_round_trip_icaps2019_flavour(case: str) -> None:
    mission = catalogue()[case]
    text = problem_to_pddl(mission, flavour="icaps2019", metric="total-distance")
    assert_same_mission(parse_problem(text), mission)


def test_round_trip_through_a_file(tmp_path: Path) -> None:
    mission = base_mission()
    path = tmp_path / "base.pddl"
    write_problem(mission, path)
    assert read_problem(path) == mission


def test_can_act_argument_is_read_back() -> None:
    mission = base_mission()
    read = parse_problem(problem_to_pddl(mission, can_act={"r3": ["wp1"]}))
    assert read.can_act == {"r1": frozenset(), "r2": frozenset(), "r3": frozenset({"wp1"})}
    assert read.replace(can_act=None) == mission


def test_edited_derived_facts_are_respected() -> None:
    """A derived family whose facts no longer match the default stays explicit."""
    mission = base_mission()
    text = problem_to_pddl(mission)
    text = text.replace("(= (distance wp0 wp1) 50.5006)", "(= (distance wp0 wp1) 49.0)")
    text = text.replace("(close_to wp3 wp2)", "(close_to wp3 WP4)")
    text = text.replace("    (rexrov_can_act r2 wp1)\n", "")
    read = parse_problem(text)
    assert read.distance("wp0", "wp1") == 49.0 and read.distance("wp1", "wp0") == 50.5006
    assert read.close_to is not None and read.close_to["wp3"] == "WP4"
    assert read.can_act is not None and "wp1" not in read.can_act["r2"]
    assert read.may_act("r1", "wp1")


def test_scenario_presets_round_trip() -> None:
    scenarios = pytest.importorskip("cpfleet.scenarios")
    for name in scenarios.preset_names():
        for robots in (1, 3):
            mission = scenarios.load_preset(name, robots)
            assert_same_mission(parse_problem(problem_to_pddl(mission)), mission)
    static = scenarios.with_static_refuelling(scenarios.load_preset("demo", 2))
    assert_same_mission(parse_problem(problem_to_pddl(static)), static)


# ---------------------------------------------------------------------------
# problems without coordinates
# ---------------------------------------------------------------------------


def _strip_structured_comments(text: str) -> str:
    return "\n".join(line for line in text.splitlines() if not line.startswith("; cpfleet-"))


def test_coordinates_recovered_from_planar_distances() -> None:
    planar = base_mission().replace(
        waypoints=tuple(
            Waypoint(w.name, w.x, w.y) for w in base_mission().waypoints
        ),  # no depth: the distances are planar
        description="",
    )
    read = parse_problem(_strip_structured_comments(problem_to_pddl(planar)))
    assert read.distance_table is not None
    assert all(w.depth is None and w.region is None for w in read.waypoints)
    for a in planar.waypoint_names:
        for b in planar.waypoint_names:
            assert read.distance(a, b) == planar.distance(a, b)
            wa, wb = read.waypoint(a), read.waypoint(b)
            recovered = math.dist((wa.x, wa.y), (wb.x, wb.y))
            assert recovered == pytest.approx(planar.distance(a, b), abs=1e-3)
    assert read.close_to == planar.refuel_allocation()
    assert read.can_act == {a.name: frozenset(planar.waypoint_names) for a in planar.auvs}


def test_distance_matrix_completion() -> None:
    names = ["a", "b", "c", "d"]
    table = {("a", "b"): 3.0, ("b", "a"): 5.0, ("b", "c"): 2.0, ("a", "a"): 7.0, ("x", "a"): 1.0}
    matrix = complete_distance_matrix(names, table)
    assert matrix[0, 1] == matrix[1, 0] == 4.0  # mean of the two directions
    assert matrix[0, 2] == 6.0  # shortest path a-b-c
    assert matrix[0, 0] == 0.0
    assert matrix[3, 0] == matrix[0, 3] == 12.0  # d is disconnected: twice the largest
    with pytest.raises(ValueError, match="finite number >= 0"):
        complete_distance_matrix(names, {("a", "b"): -1.0})
    with pytest.raises(ValueError, match="unique"):
        complete_distance_matrix(["a", "a"], {})


def test_recover_coordinates_small_cases() -> None:
    assert recover_coordinates([], {}) == {}
    assert recover_coordinates(["a"], {}) == {"a": (0.0, 0.0)}
    line = recover_coordinates(["a", "b", "c"], {("a", "b"): 1.0, ("b", "c"): 1.0})
    assert line == {"a": (1.0, 0.0), "b": (0.0, 0.0), "c": (-1.0, 0.0)}
    # not Euclidean (violates the triangle inequality): still finite coordinates
    odd = recover_coordinates(["a", "b", "c"], {("a", "b"): 1.0, ("b", "c"): 1.0, ("a", "c"): 9.0})
    assert all(math.isfinite(v) for xy in odd.values() for v in xy)


# ---------------------------------------------------------------------------
# the published problem
# ---------------------------------------------------------------------------


def test_reads_the_published_problem(reference_dir: Path) -> None:
    path = reference_dir / "icaps2019_problem.pddl"
    with pytest.warns(IgnoredInputWarning, match=r"icaps2019_problem\.pddl:8: object 'heron1'"):
        mission = read_problem(path)
    assert len(mission.auvs) == 3
    assert mission.asv is not None and mission.asv.name == "wamv1"
    assert mission.asv.start == "wp0" and mission.asv.speed == 1.0
    assert len(mission.waypoints) == 40
    assert len(mission.observation_points) == 30
    assert len(mission.goals) == 7
    assert {g.kind for g in mission.goals} == {GoalKind.TARGET}
    assert mission.goals[0] == Goal(GoalKind.TARGET, "ob_10")
    assert mission.dock_waypoints == ("wp11", "wp12", "wp13")
    assert mission.transmission_centre == TransmissionCentre("wp20")
    assert mission.object_count == 40 + 30 + 3 + 1 + 6
    for i, auv in enumerate(mission.auvs, start=1):
        assert auv.name == f"rexrov{i}" and auv.start == f"wp{i}"
        assert auv.camera == f"rexrov{i}_camera"
        assert auv.perception_sensor == f"rexrov{i}_perception"
        assert (auv.speed, auv.energy, auv.consumption_rate) == (0.33, 100.0, 0.1)
        assert (auv.image_capacity, auv.sample_capacity, auv.capable) == (5, 5, True)
    assert mission.can_act is not None
    assert mission.can_act["rexrov1"] == frozenset(
        {"wp11", "wp12", "wp13", "wp20", *(f"wp{n}" for n in range(21, 31))}
    )
    assert mission.may_act("rexrov2", "wp35") and not mission.may_act("rexrov2", "wp25")
    assert mission.close_to is not None and len(mission.close_to) == 31
    assert mission.refuel_dock("wp20") == "wp11" and mission.refuel_dock("wp45") == "wp13"
    assert mission.refuel_dock("wp0") is None
    image = [o.name for o in mission.observation_points if o.image_data is not None]
    assert len(image) == 18 and "ob_2" not in image
    assert mission.observation_point("ob_2").sample_data is None
    assert mission.distance("wp0", "wp1") == 10.3349
    assert mission.distance("wp8", "wp50") == 414.249
    assert mission.constants == DomainConstants()


def test_published_problem_coordinates_follow_its_distances(reference_dir: Path) -> None:
    with pytest.warns(IgnoredInputWarning):
        mission = read_problem(reference_dir / "icaps2019_problem.pddl")
    assert mission.distance_table is not None
    errors = []
    for (a, b), d in mission.distance_table.items():
        wa, wb = mission.waypoint(a), mission.waypoint(b)
        errors.append(abs(math.dist((wa.x, wa.y), (wb.x, wb.y)) - d))
    errors.sort()
    # The published distances are not exactly planar: the embedding keeps most within 2 m.
    assert errors[len(errors) // 2] < 2.0
    assert max(errors) < 60.0


def test_round_trip_of_the_published_problem(reference_dir: Path) -> None:
    with pytest.warns(IgnoredInputWarning):
        mission = read_problem(reference_dir / "icaps2019_problem.pddl")
    for flavour in ("cpfleet", "icaps2019"):
        again = parse_problem(problem_to_pddl(mission, flavour=flavour))
        assert_same_mission(again, mission)


# ---------------------------------------------------------------------------
# tolerated input
# ---------------------------------------------------------------------------


def _small_text() -> str:
    return problem_to_pddl(base_mission())


def test_objects_of_unknown_types_are_ignored_with_their_facts() -> None:
    text = _small_text().replace(
        "    asv1 - robot-surface\n", "    asv1 - robot-surface\n    heron1 heron2 - heron\n"
    )
    text = text.replace(
        "(robot_surface_available asv1)",
        "(robot_surface_available asv1)\n    (heron_at heron1 wp0)\n"
        "    (robot_surface_at heron2 wp1)\n    (= (heron_energy heron1) 100)",
    )
    with pytest.warns(IgnoredInputWarning) as record:
        read = parse_problem(text, "heron.pddl")
    messages = sorted(str(w.message) for w in record)
    assert len(messages) == 2
    assert re.search(
        r"heron\.pddl:\d+: object 'heron1' of type 'heron' is ignored .* 2 fact", messages[0]
    )
    assert "object 'heron2'" in messages[1] and "with 1 fact" in messages[1]
    assert read == base_mission()


def test_unknown_predicates_and_functions_about_known_objects_warn() -> None:
    text = _small_text().replace(
        "(rexrov_available r1)",
        "(rexrov_available r1)\n    (rexrov_happy r1)\n    (rexrov_happy r2)\n"
        "    (= (rexrov_mood r1) 3)",
    )
    with pytest.warns(IgnoredInputWarning) as record:
        read = parse_problem(text, "mood.pddl")
    messages = [str(w.message) for w in record]
    assert any("predicate 'rexrov_happy'" in m and "2 initial fact" in m for m in messages)
    assert any("function 'rexrov_mood'" in m and "1 initial fact" in m for m in messages)
    assert read == base_mission()


def test_known_types_restricts_the_domain() -> None:
    text = _small_text()
    with pytest.warns(IgnoredInputWarning) as record:
        read = parse_problem(
            text, known_types=["waypoint", "observation_point", "rexrov", "robot-surface"]
        )
    assert sorted(
        re.findall(r"object '(\w+)' of type 'sensors'", " ".join(str(w.message) for w in record))
    ) == ["cam1", "cam2", "per1", "per3"]
    assert all(not a.sensors for a in read.auvs)
    with pytest.raises(UnsupportedPddlError, match="type 'heron', which cpfleet does not model"):
        parse_problem(
            text.replace("    asv1 - robot-surface\n", "    asv1 - robot-surface\n    h - heron\n"),
            known_types=[
                "waypoint",
                "observation_point",
                "rexrov",
                "robot-surface",
                "sensors",
                "heron",
            ],
        )


def test_case_insensitive_names_keep_the_declared_spelling() -> None:
    text = _small_text()
    text = text.replace("(rexrov_at r1 wp0)", "(REXROV_AT R1 Wp0)")
    text = text.replace("(observation_at ob3 WP4)", "(Observation_At OB3 wp4)")
    read = parse_problem(text)
    assert read == base_mission()
    assert read.waypoint("WP4").name == "WP4"


def test_sensor_facts_define_the_sensor_kind() -> None:
    text = _small_text()
    text = text.replace("(rexrov_camera_free cam2)", "(rexrov_perception_sensor_free cam2)")
    read = parse_problem(text)
    assert read.auv("r2").camera is None and read.auv("r2").perception_sensor == "cam2"


def test_useless_sensors_are_ignored_with_a_warning() -> None:
    text = _small_text().replace("    (rexrov_camera_free cam2)\n", "")
    text = text.replace("    (rexrov_on_board per3 r3)\n", "")
    with pytest.warns(IgnoredInputWarning) as record:
        read = parse_problem(text)
    messages = " ".join(str(w.message) for w in record)
    assert "sensor 'cam2' is neither" in messages and "sensor 'per3' is on board no AUV" in messages
    assert read.auv("r2").sensors == () and read.auv("r3").sensors == ()


def test_zero_observation_data_means_none() -> None:
    text = _small_text().replace("(= (ob_image_capture ob1) 1)", "(= (ob_image_capture ob1) 0)")
    assert parse_problem(text).observation_point("ob1").image_data is None


def test_repeated_goal_warns_and_counts_once() -> None:
    text = _small_text().replace(
        "    (rexrov_data_transmitted wp0)\n",
        "    (rexrov_data_transmitted wp0)\n    (and (rexrov_data_transmitted wp0))\n",
    )
    with pytest.warns(IgnoredInputWarning, match="repeats the goal"):
        read = parse_problem(text)
    assert read.goals == base_mission().goals


def test_missing_circle_perimeter_is_an_error_naming_the_fluent() -> None:
    text = _small_text().replace("    (= (circle-perimeter) 50.24)\n", "")
    with pytest.raises(MissingFluentError, match=r"\(circle-perimeter\) is not initialised") as e:
        parse_problem(text, "p.pddl")
    assert e.value.source == "p.pddl" and e.value.field == "(circle-perimeter)"
    assert e.value.line is not None


def test_file_errors(tmp_path: Path) -> None:
    with pytest.raises(PddlSyntaxError, match="file not found"):
        read_problem(tmp_path / "absent.pddl")
    binary = tmp_path / "binary.pddl"
    binary.write_bytes(b"\xff\xfe(define")
    with pytest.raises(PddlSyntaxError, match="UTF-8"):
        read_problem(binary)


# ---------------------------------------------------------------------------
# malformed files: tests/data/pddl_bad/
# ---------------------------------------------------------------------------

BAD_CASES: list[tuple[str, type[CpfleetInputError], int, str]] = [
    ("auv_without_position", MissionError, 7, "has no (rexrov_at r1 WAYPOINT) fact"),
    ("auv_without_speed", MissionError, 7, "has no (rexrov_avg_forward_speed r1) value"),
    ("bad_coordinate_comment", PddlSyntaxError, 3, "'ten' '0' are not numbers"),
    ("bad_object_name", PddlSyntaxError, 5, "'wp#1' is not a PDDL name"),
    ("close_to_two_docks", UnsupportedPddlError, 29, "close_to two docks"),
    ("conflicting_fluent", MissionError, 33, "set twice with different values"),
    ("data_goal_not_centre", MissionError, 35, "must name the transmission centre"),
    ("disjunctive_goal", UnsupportedPddlError, 35, "goal connective 'or'"),
    ("docked_auv", UnsupportedPddlError, 14, "initial fact (rexrov_docked ...)"),
    ("domain_not_problem", PddlSyntaxError, 2, "expected (problem NAME)"),
    ("duplicate_object", MissionError, 6, "'wp1' is declared twice (first at line 5)"),
    ("empty_file", PddlSyntaxError, 2, "found no PDDL expression"),
    ("extra_close_paren", PddlSyntaxError, 37, "unexpected ')'"),
    ("fractional_capacity", MissionError, 25, "image_capacity must be an integer"),
    ("goal_wrong_waypoint", MissionError, 35, "names waypoint 'wp0', but observation point"),
    ("missing_goal", PddlSyntaxError, 2, "missing (:goal ...) section"),
    ("missing_init", PddlSyntaxError, 2, "missing (:init ...) section"),
    ("missing_objects", PddlSyntaxError, 2, "missing (:objects ...) section"),
    ("missing_type_after_dash", PddlSyntaxError, 8, "expected a type after '-'"),
    ("negative_distance", MissionError, 31, "(distance wp1 wp0) must be >= 0"),
    ("negative_init_literal", PddlSyntaxError, 28, "negative literals are not allowed"),
    ("negative_speed", MissionError, 20, "speed must be > 0"),
    ("non_numeric_fluent", PddlSyntaxError, 21, "must be a number, got 'full'"),
    ("number_out_of_range", PddlSyntaxError, 21, "is out of range"),
    ("observation_without_place", MissionError, 6, "has no (observation_at ob1 WAYPOINT)"),
    ("partial_coordinates", PddlSyntaxError, 7, "'wp1' has no cpfleet-coordinates comment"),
    ("sensor_on_two_auvs", UnsupportedPddlError, 17, "on board two AUVs"),
    ("speed_too_small", MissionError, 20, "speed must be in [0.001, 1000] m/s"),
    ("text_after_define", PddlSyntaxError, 38, "unexpected text after"),
    ("timed_initial_literal", UnsupportedPddlError, 28, "timed initial literals"),
    ("two_surface_vehicles", UnsupportedPddlError, 10, "a second robot-surface 'wamv2'"),
    ("unclosed_paren", PddlSyntaxError, 2, "is never closed"),
    ("uninitialised_energy_capacity", MissionError, 7, "(rexrov_energy_capacity r1)"),
    ("unknown_object", MissionError, 27, "unknown object 'wp9'"),
    ("unsupported_metric", UnsupportedPddlError, 37, "metric (:metric maximize"),
    ("unsupported_section", UnsupportedPddlError, 34, "section ':constraints'"),
    ("wrong_argument_type", MissionError, 11, "must be a rexrov, but 'wp0' is a waypoint"),
    ("wrong_arity", PddlSyntaxError, 11, "rexrov_at takes 2 argument(s), got 1"),
]


def test_every_bad_file_has_a_case(data_dir: Path) -> None:
    files = {p.stem for p in (data_dir / "pddl_bad").glob("*.pddl")}
    assert files == {case[0] for case in BAD_CASES}


@pytest.mark.parametrize(
    ("name", "error", "line", "message"), BAD_CASES, ids=[case[0] for case in BAD_CASES]
)
def test_bad_files_raise(
    data_dir: Path, name: str, error: type[CpfleetInputError], line: int, message: str
) -> None:
    path = data_dir / "pddl_bad" / f"{name}.pddl"
    with pytest.raises(error) as info:
        read_problem(path)
    assert type(info.value) is error
    assert info.value.source == str(path)
    assert info.value.line == line
    assert message in info.value.message
    assert str(info.value).startswith(f"{path}:{line}")
    marked = [
        number
        for number, text in enumerate(path.read_text(encoding="utf-8").splitlines(), start=1)
        if "; <- error" in text
    ]
    assert marked in ([], [line]), "the '; <- error' marker must sit on the reported line"


# ---------------------------------------------------------------------------
# missing fluents and the problem a plan is checked against
# ---------------------------------------------------------------------------


def test_missing_domain_constant_depends_on_the_problems_domain() -> None:
    text = _small_text().replace("    (= (time-addition-factor) 3.0)\n", "")
    with pytest.raises(MissingFluentError, match=r"\(time-addition-factor\) is not initialised"):
        parse_problem(text)
    other = text.replace("(:domain cpfleet_surface_auvs)", "(:domain my_domain)")
    with pytest.warns(CpfleetWarning) as record:
        read = parse_problem(other)
    assert any("(time-addition-factor)" in str(w.message) for w in record)
    assert read.constants.time_addition_factor == DomainConstants().time_addition_factor
    published = problem_to_pddl(base_mission(), flavour="icaps2019")
    assert "time-addition-factor" not in published
    assert parse_problem(published).constants == DomainConstants()


def test_missing_total_distance_is_an_error() -> None:
    text = _small_text().replace("    (= (total-distance) 0)\n", "")
    with pytest.raises(MissingFluentError, match=r"\(total-distance\)") as caught:
        parse_problem(text, "p.pddl")
    assert caught.value.field == "(total-distance)" and caught.value.source == "p.pddl"


def test_one_way_distances_keep_pddl_meaning() -> None:
    mission = base_mission().replace(distance_table={("wp0", "wp1"): 5.0, ("wp1", "wp0"): 5.0})
    text = problem_to_pddl(mission).replace("    (= (distance wp1 wp0) 5.0)\n", "")
    with pytest.warns(CpfleetWarning, match=r"\(distance wp1 wp0\) not initialised"):
        read = parse_problem(text)
    assert not read.symmetric_distances
    assert read.has_distance("wp0", "wp1") and not read.has_distance("wp1", "wp0")
    with pytest.raises(KeyError):
        read.distance("wp1", "wp0")
    assert read.has_distance("wp0", "wp0") and not read.has_distance("wp0", "wp2")


def test_missing_dock_self_distance_rules_out_refuelling_from_the_dock() -> None:
    text = _small_text()
    line = next(ln for ln in text.splitlines(True) if "(distance wp2 wp2)" in ln)
    with pytest.warns(CpfleetWarning, match=r"\(distance wp2 wp2\) is not initialised"):
        read = parse_problem(text.replace(line, ""))
    assert not read.symmetric_distances and not read.has_distance("wp2", "wp2")
    assert read.has_distance("wp0", "wp2") and read.has_distance("wp2", "wp0")


def test_no_can_act_fact_means_nobody_acts_anywhere() -> None:
    text = "".join(ln for ln in _small_text().splitlines(True) if "rexrov_can_act" not in ln)
    with pytest.warns(CpfleetWarning, match="no AUV may navigate or act anywhere"):
        read = parse_problem(text)
    assert read.can_act == {a.name: frozenset() for a in base_mission().auvs}


def test_clean_problem_drops_only_the_ignored_input(tmp_path: Path) -> None:
    text = _small_text().replace(
        "    asv1 - robot-surface\n", "    asv1 - robot-surface\n    h1 h2 - heron\n"
    )
    text = text.replace(
        "(robot_surface_available asv1)",
        "(robot_surface_available asv1) (heron_at h1 wp0)\n    (= (heron_speed h2) 1)",
    )
    path = tmp_path / "p.pddl"
    path.write_text(text, encoding="utf-8")
    with pytest.warns(IgnoredInputWarning):
        mission = read_problem(path)
    cleaned = read_clean_problem(path)
    assert cleaned.ignored_objects == ("h1", "h2") and cleaned.removed == 2
    assert cleaned.description() == (
        f"{path} without the ignored objects h1, h2 (2 fact(s) and fluent(s) mentioning them)"
    )
    assert "heron" not in cleaned.text and "h1" not in cleaned.text
    assert cleaned.text == _small_text()  # the rest, comments and layout, as given
    assert parse_problem(cleaned.text) == mission
    unchanged = clean_problem(_small_text(), "q.pddl")
    assert not unchanged.changed and unchanged.description() == "q.pddl"
