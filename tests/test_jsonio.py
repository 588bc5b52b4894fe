"""Mission JSON: round trips, strict reading, error locations, fuzzing."""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path
from typing import Any

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from cpfleet.exceptions import CpfleetInputError, MissionError
from cpfleet.jsonio import (
    SCHEMA,
    SCHEMA_VERSION,
    MissionFormatError,
    mission_from_dict,
    mission_from_json,
    mission_to_dict,
    mission_to_json,
    read_mission,
    write_mission,
)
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
from cpfleet.scenarios import build_preset, preset_names

BAD_DIR = Path(__file__).parent / "data" / "json_bad"


@pytest.fixture(scope="module")
def complete_mission() -> Mission:
    """A mission using every field the JSON format has."""
    return Mission(
        name="complete-1",
        waypoints=(
            Waypoint("wp0", 0.0, 0.0),
            Waypoint("wp1", 10.5, -3.25, depth=12.0, region=0),
            Waypoint("wp2", 1e-3, 250.0, depth=0.0, region=2),
            Waypoint("wp3", -40.0, 7.0),
        ),
        observation_points=(
            ObservationPoint("ob_1", "wp1", image_data=2, sample_data=None),
            ObservationPoint("ob_2", "wp2", image_data=None, sample_data=3),
        ),
        docks=(DockingPoint("wp0"), DockingPoint("wp3")),
        transmission_centre=TransmissionCentre("wp2"),
        auvs=(
            AUV(
                "rexrov1",
                "wp0",
                speed=0.5,
                energy_capacity=120.0,
                initial_energy=80.5,
                consumption_rate=0.15,
                recharge_rate=0.3,
                image_capacity=4,
                sample_capacity=6,
                initial_image_data=1,
                initial_sample_data=2,
                camera="rexrov1_camera",
                perception_sensor="rexrov1_perception",
            ),
            AUV("rexrov2", "wp3", camera="cam2", capable=False),
        ),
        asv=ASV("wamv1", "wp0", speed=1.5, energy_capacity=90.0),
        goals=(
            Goal(GoalKind.EXPLORE, "ob_1"),
            Goal(GoalKind.IMAGE, "ob_1"),
            Goal(GoalKind.SAMPLE, "ob_2"),
            Goal(GoalKind.TARGET, "ob_2"),
            Goal(GoalKind.DATA, "wp2"),
        ),
        constants=DomainConstants(circle_perimeter=40.0, navigation_reserve=5.0),
        distance_table={("wp0", "wp1"): 11.0, ("wp1", "wp0"): 11.5, ("wp0", "wp0"): 0.0},
        close_to={"wp1": "wp0", "wp2": "wp3"},
        can_act={"rexrov1": frozenset({"wp1", "wp2", "wp0"}), "rexrov2": frozenset()},
        description='Every field: "quotes", unicode é and a newline\nhere.',
    )


def minimal_mission(**changes: Any) -> Mission:
    fields: dict[str, Any] = {
        "name": "minimal",
        "waypoints": (Waypoint("wp0", 0.0, 0.0),),
        "observation_points": (),
        "docks": (),
        "transmission_centre": None,
        "auvs": (AUV("rexrov1", "wp0"),),
        "asv": None,
        "goals": (),
    }
    fields.update(changes)
    return Mission(**fields)


# ---------------------------------------------------------------------------
# round trips
# ---------------------------------------------------------------------------


def test_complete_mission_round_trips(complete_mission: Mission) -> None:
    text = mission_to_json(complete_mission)
    back = mission_from_json(text)
    assert back == complete_mission
    for f in dataclasses.fields(Mission):
        assert getattr(back, f.name) == getattr(complete_mission, f.name), f.name
    assert back.distance("wp1", "wp0") == 11.5
    assert back.refuel_dock("wp2") == "wp3"
    assert not back.may_act("rexrov2", "wp0")


def test_minimal_mission_round_trips_with_nothing_optional() -> None:
    mission = minimal_mission()
    data = mission_to_dict(mission)
    assert data["transmission_centre"] is None and data["asv"] is None
    for absent in ("distance_table", "close_to", "can_act"):
        assert absent not in data
    assert mission_from_dict(data) == mission


@pytest.mark.parametrize("name", preset_names())
def test_presets_round_trip(name: str) -> None:
    mission = build_preset(name)
    assert mission_from_json(mission_to_json(mission)) == mission


def test_dict_is_plain_json(complete_mission: Mission) -> None:
    data = mission_to_dict(complete_mission)
    assert data["schema"] == SCHEMA and data["schema_version"] == SCHEMA_VERSION
    assert json.loads(json.dumps(data)) == data
    assert mission_from_dict(json.loads(json.dumps(data))) == complete_mission


def test_writer_is_deterministic_and_sorts_permissions(complete_mission: Mission) -> None:
    text = mission_to_json(complete_mission)
    assert text == mission_to_json(mission_from_json(text))
    assert mission_to_dict(complete_mission)["can_act"]["rexrov1"] == ["wp0", "wp1", "wp2"]
    assert text.endswith("}\n")


def test_none_fields_with_none_default_are_left_out(complete_mission: Mission) -> None:
    data = mission_to_dict(complete_mission)
    assert data["waypoints"][0] == {"name": "wp0", "x": 0.0, "y": 0.0}
    assert "perception_sensor" not in data["auvs"][1]
    assert data["observation_points"][0]["sample_data"] is None  # default 1, so kept


def test_optional_keys_take_their_defaults() -> None:
    data = mission_to_dict(minimal_mission())
    del data["constants"], data["description"]
    data["auvs"] = [{"name": "rexrov1", "start": "wp0"}]
    mission = mission_from_dict(data)
    assert mission.constants == DomainConstants()
    assert mission.auvs[0] == AUV("rexrov1", "wp0")
    assert mission.description == ""


def test_file_round_trip_and_bom(tmp_path: Path, complete_mission: Mission) -> None:
    path = tmp_path / "mission.json"
    write_mission(complete_mission, path)
    assert read_mission(path) == complete_mission
    assert read_mission(str(path)) == complete_mission
    path.write_bytes(b"\xef\xbb\xbf" + path.read_bytes())
    assert read_mission(path) == complete_mission


def test_missing_file_raises_file_not_found(tmp_path: Path) -> None:
    with pytest.raises(FileNotFoundError):
        read_mission(tmp_path / "absent.json")


def test_non_utf8_file_is_a_format_error(tmp_path: Path) -> None:
    path = tmp_path / "latin1.json"
    path.write_bytes(b'{"name": "caf\xe9"}')
    with pytest.raises(MissionFormatError, match="not UTF-8") as info:
        read_mission(path)
    assert info.value.source == str(path)


# ---------------------------------------------------------------------------
# errors
# ---------------------------------------------------------------------------

# (file, error class, field path, line, message substring)
BAD_FILES = [
    ("syntax_trailing_comma", MissionFormatError, None, 14, "invalid JSON"),
    ("truncated", MissionFormatError, None, 13, "invalid JSON"),
    ("empty", MissionFormatError, None, 1, "invalid JSON: Expecting value"),
    ("not_an_object", MissionFormatError, None, None, "must be a JSON object"),
    ("wrong_schema", MissionFormatError, "schema", 2, "not a cpfleet mission"),
    ("newer_version", MissionFormatError, "schema_version", 3, "newer than this cpfleet"),
    ("version_as_string", MissionFormatError, "schema_version", 3, "must be an integer"),
    ("missing_name", MissionFormatError, "name", 1, "missing key 'name'"),
    ("unknown_top_key", MissionFormatError, "comment", 5, "unknown key 'comment'"),
    ("waypoints_not_array", MissionFormatError, "waypoints", 5, "must be an array"),
    ("waypoint_duplicate_key", MissionFormatError, "waypoints[1].x", 7, "more than once"),
    ("waypoint_duplicate_name", MissionError, "waypoints[2].name", 8, "already used"),
    ("waypoint_nan", MissionError, "waypoints[0].x", 6, "finite number"),
    ("waypoint_bad_name", MissionError, "waypoints[2].name", 8, "must be a PDDL name"),
    ("observation_unknown_waypoint", MissionError, "observation_points[0].waypoint", 11, "wp7"),
    ("auv_speed_negative", MissionError, "auvs[1].speed", 17, "speed must be > 0"),
    ("auv_speed_string", MissionFormatError, "auvs[1].speed", 17, 'a string ("fast")'),
    ("auv_unknown_key", MissionFormatError, "auvs[1].sped", 17, "unknown key 'sped'"),
    ("auv_missing_start", MissionFormatError, "auvs[1].start", 17, "missing key 'start'"),
    ("capacity_not_integer", MissionFormatError, "auvs[1].image_capacity", 17, "an integer"),
    ("sensor_name_clash", MissionError, "auvs[0].camera", 16, "already used by waypoints[1]"),
    ("goal_unknown_kind", MissionError, "goals[0].kind", 21, "got 'survey'"),
    ("goal_unknown_target", MissionError, "goals[0]", 21, "unknown observation point 'ob_9'"),
    ("data_goal_not_at_centre", MissionError, "goals[1]", 22, "transmission centre"),
    ("distance_negative", MissionError, "distance_table[1][2]", 20, "must be >= 0"),
    ("distance_duplicate", MissionError, "distance_table[1]", 20, "more than once"),
    ("distance_bad_entry", MissionFormatError, "distance_table[0]", 20, "[from, to, distance]"),
    ("close_to_not_a_dock", MissionError, "close_to.wp2", 20, "not a docking point"),
    ("can_act_unknown_auv", MissionError, "can_act.rexrov9", 20, "unknown AUV"),
    ("can_act_repeated_waypoint", MissionError, "can_act.rexrov1[2]", 20, "listed twice"),
    ("constants_unknown_key", MissionFormatError, "constants.speed_of_sound", 5, "unknown key"),
    ("constants_out_of_range", MissionError, "constants.refuel_threshold", 5, "must be <= 1"),
    # numbers outside cpfleet's supported ranges (cpfleet.mission's MIN_* and MAX_*)
    ("waypoint_coordinate_too_large", MissionError, "waypoints[1].x", 7, "in [-1e7, 1e7] m"),
    ("auv_speed_too_small", MissionError, "auvs[1].speed", 17, "in [0.001, 1000] m/s"),
    ("auv_consumption_rate_too_large", MissionError, "auvs[1].consumption_rate", 17, "<= 1000"),
    ("auv_recharge_rate_too_small", MissionError, "auvs[1].recharge_rate", 17, "in [0.01, 1e9]"),
    ("capacity_too_large", MissionError, "auvs[1].image_capacity", 17, "<= 1000000"),
    (
        "constants_factor_too_large",
        MissionError,
        "constants.time_addition_factor",
        5,
        "in [0.001, 10]",
    ),
    ("distance_too_long", MissionError, "distance_table[1][2]", 22, "<= 30,000,000 m"),
]


def test_every_bad_file_is_tested() -> None:
    assert sorted(p.stem for p in BAD_DIR.glob("*.json")) == sorted(row[0] for row in BAD_FILES)


@pytest.mark.parametrize(
    ("stem", "cls", "field", "line", "text"), BAD_FILES, ids=[r[0] for r in BAD_FILES]
)
def test_bad_file_raises(
    stem: str, cls: type[CpfleetInputError], field: str | None, line: int | None, text: str
) -> None:
    path = BAD_DIR / f"{stem}.json"
    with pytest.raises(cls) as info:
        read_mission(path)
    err = info.value
    assert type(err) is cls
    assert err.source == str(path)
    assert err.field == field
    assert err.line == line
    assert text in str(err)
    assert str(err).startswith(str(path))


def test_error_in_text_names_line_and_column() -> None:
    text = mission_to_json(minimal_mission()).replace('"speed": 0.33', '"speed": 0')
    with pytest.raises(MissionError) as info:
        mission_from_json(text, source="m.json")
    err = info.value
    line = next(i for i, t in enumerate(text.splitlines(), start=1) if '"speed": 0,' in t)
    assert (err.field, err.line) == ("auvs[0].speed", line)
    assert err.column == text.splitlines()[line - 1].index('"speed"') + len('"speed": ') + 1
    assert str(err).startswith(f"m.json:{line}:{err.column}: auvs[0].speed: ")


def test_dict_errors_have_fields_but_no_lines() -> None:
    data = mission_to_dict(minimal_mission())
    data["auvs"][0]["image_capacity"] = 0
    with pytest.raises(MissionError) as info:
        mission_from_dict(data, source="api")
    assert info.value.field == "auvs[0].image_capacity"
    assert info.value.line is None and info.value.source == "api"


def test_duplicate_top_level_key_is_rejected() -> None:
    text = mission_to_json(minimal_mission()).replace(
        '"name": "minimal",', '"name": "minimal",\n  "name": "other",'
    )
    with pytest.raises(MissionFormatError, match="'name' is given more than once"):
        mission_from_json(text)


def test_deep_nesting_and_huge_numbers_are_input_errors() -> None:
    with pytest.raises(MissionFormatError, match="invalid JSON"):
        mission_from_json("[" * 100_000 + "]" * 100_000)
    with pytest.raises(MissionFormatError, match="invalid JSON"):
        mission_from_json("1" * 5000)
    data = mission_to_dict(minimal_mission())
    data["waypoints"][0]["x"] = 10**400
    with pytest.raises(MissionFormatError, match="too large"):
        mission_from_dict(data)


@pytest.mark.parametrize("version", [0, -1])
def test_old_or_invalid_versions_are_rejected(version: int) -> None:
    data = mission_to_dict(minimal_mission())
    data["schema_version"] = version
    with pytest.raises(MissionFormatError, match=f"unknown schema_version {version}"):
        mission_from_dict(data)


def test_dict_may_hold_tuples(complete_mission: Mission) -> None:
    data = mission_to_dict(complete_mission)
    data["waypoints"] = tuple(data["waypoints"])
    data["distance_table"] = [tuple(entry) for entry in data["distance_table"]]
    assert mission_from_dict(data) == complete_mission


def test_boolean_is_not_a_number() -> None:
    data = mission_to_dict(minimal_mission())
    data["auvs"][0]["image_capacity"] = True
    with pytest.raises(MissionFormatError, match="must be an integer, got a boolean"):
        mission_from_dict(data)


# ---------------------------------------------------------------------------
# fuzzing: the reader raises CpfleetInputError or returns a Mission, nothing else
# ---------------------------------------------------------------------------

DEMO_TEXT = mission_to_json(build_preset("demo"))
DEMO_DICT = json.loads(DEMO_TEXT)

json_values = st.recursive(
    st.none()
    | st.booleans()
    | st.integers(min_value=-(10**6), max_value=10**6)
    | st.floats(allow_nan=True, allow_infinity=True)
    | st.text(max_size=12)
    | st.sampled_from(["wp0", "wp1", "ob_1", "rexrov1", "explore", "data", "wamv1"]),
    lambda children: (
        st.lists(children, max_size=4) | st.dictionaries(st.text(max_size=8), children, max_size=4)
    ),
    max_leaves=8,
)


def _paths(value: Any, prefix: tuple[Any, ...] = ()) -> list[tuple[Any, ...]]:
    out = [prefix]
    if isinstance(value, dict):
        for key, item in value.items():
            out += _paths(item, (*prefix, key))
    elif isinstance(value, list):
        for i, item in enumerate(value):
            out += _paths(item, (*prefix, i))
    return out


DEMO_PATHS = _paths(DEMO_DICT)[1:]


def _read_or_input_error(text: str) -> None:
    try:
        mission = mission_from_json(text, source="fuzz")
    except CpfleetInputError as exc:
        assert exc.source == "fuzz"
        assert str(exc)
    else:
        assert isinstance(mission, Mission)


@settings(max_examples=200, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.text(max_size=200))
def test_fuzz_arbitrary_text(text: str) -> None:
    _read_or_input_error(text)


@settings(max_examples=200, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    st.lists(
        st.tuples(
            st.integers(min_value=0, max_value=len(DEMO_TEXT) - 1),
            st.sampled_from(["delete", "insert", "replace"]),
            st.sampled_from(list('{}[]",:0123456789.-eE \nabtrufnl')),
        ),
        min_size=1,
        max_size=4,
    )
)
def test_fuzz_mutated_valid_text(edits: list[tuple[int, str, str]]) -> None:
    text = DEMO_TEXT
    for position, action, char in edits:
        i = min(position, len(text) - 1)
        if action == "delete":
            text = text[:i] + text[i + 1 :]
        elif action == "insert":
            text = text[:i] + char + text[i:]
        else:
            text = text[:i] + char + text[i + 1 :]
    _read_or_input_error(text)


@settings(max_examples=200, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.sampled_from(DEMO_PATHS), json_values, st.booleans())
def test_fuzz_mutated_valid_document(path: tuple[Any, ...], value: Any, delete: bool) -> None:
    data = json.loads(DEMO_TEXT)
    parent = data
    for step in path[:-1]:
        parent = parent[step]
    if delete:
        del parent[path[-1]]
    else:
        parent[path[-1]] = value
    _read_or_input_error(json.dumps(data))


def test_one_way_distances_survive_a_json_round_trip(tmp_path: Path) -> None:
    from cpfleet.jsonio import read_mission, write_mission
    from cpfleet.pddl.problem_reader import parse_problem
    from cpfleet.pddl.problem_writer import problem_to_pddl
    from cpfleet.scenarios import load_preset

    text = problem_to_pddl(load_preset("demo"))
    lines = [line for line in text.splitlines() if "(= (distance wp1 wp2)" not in line]
    with pytest.warns(UserWarning):
        mission = parse_problem("\n".join(lines))
    assert not mission.symmetric_distances and not mission.has_distance("wp1", "wp2")
    write_mission(mission, tmp_path / "m.json")
    back = read_mission(tmp_path / "m.json")
    assert back.symmetric_distances is False
    assert not back.has_distance("wp1", "wp2") and back.has_distance("wp2", "wp1")
