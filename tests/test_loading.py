"""Resolving a MISSION argument: presets, JSON and PDDL files, fleet size, variants."""

from __future__ import annotations

from pathlib import Path

import pytest

from cpfleet.exceptions import CpfleetInputError, PddlSyntaxError
from cpfleet.jsonio import MissionFormatError, write_mission
from cpfleet.loading import load_mission
from cpfleet.pddl.problem_writer import write_problem
from cpfleet.scenarios import load_preset, with_static_refuelling


def test_default_is_the_demo_preset() -> None:
    assert load_mission(None) == load_preset("demo")


@pytest.mark.parametrize("name", ["demo", "problem_1", "problem_6"])
def test_preset_names(name: str) -> None:
    assert load_mission(name) == load_preset(name)


def test_preset_options() -> None:
    assert load_mission("problem_2", robots=1) == load_preset("problem_2", 1)
    assert load_mission("problem_2", robots=4) == load_preset("problem_2", 4)
    assert load_mission(None, variant="capacity-3") == load_preset("demo", variant="capacity-3")
    static = load_mission("problem_3", refuelling="static")
    assert static == with_static_refuelling(load_preset("problem_3"))


def test_json_file(tmp_path: Path) -> None:
    mission = load_preset("problem_1", 2)
    path = tmp_path / "m.json"
    write_mission(mission, path)
    assert load_mission(path) == mission
    assert load_mission(str(path)) == mission
    assert load_mission(path, robots=1) == load_preset("problem_1", 1)
    upper = tmp_path / "M.JSON"
    upper.write_bytes(path.read_bytes())
    assert load_mission(upper) == mission


def test_pddl_file(tmp_path: Path) -> None:
    mission = load_preset("demo")
    path = tmp_path / "demo.pddl"
    write_problem(mission, path)
    loaded = load_mission(path)
    assert loaded == mission
    assert load_mission(str(path), robots=1, variant="speed-0.2").auvs[0].speed == 0.2
    assert len(load_mission(path, robots=1).auvs) == 1


def test_file_cannot_get_more_auvs(tmp_path: Path) -> None:
    path = tmp_path / "m.json"
    write_mission(load_preset("demo"), path)
    with pytest.raises(CpfleetInputError, match=r"3 AUVs asked for, .* has only 2 \(rexrov1"):
        load_mission(path, robots=3)
    with pytest.raises(CpfleetInputError, match="robots must be an integer >= 1"):
        load_mission(path, robots=0)


def test_unknown_preset_lists_the_valid_names() -> None:
    with pytest.raises(CpfleetInputError) as info:
        load_mission("problem_9")
    assert "unknown preset 'problem_9'" in str(info.value)
    assert "demo, problem_1, problem_2, problem_3, problem_4, problem_5, problem_6" in str(
        info.value
    )


@pytest.mark.parametrize("name", ["absent.json", "absent.pddl"])
def test_missing_file_is_named(tmp_path: Path, name: str) -> None:
    path = tmp_path / name
    with pytest.raises(CpfleetInputError) as info:
        load_mission(str(path))
    assert str(info.value) == f"mission file not found: {path}"


def test_unsupported_file_type(tmp_path: Path) -> None:
    path = tmp_path / "mission.yaml"
    path.write_text("name: demo\n")
    with pytest.raises(CpfleetInputError, match=r"unsupported mission file type '\.yaml'"):
        load_mission(path)
    with pytest.raises(CpfleetInputError, match="unsupported mission file type"):
        load_mission(tmp_path)
    folder = tmp_path / "folder.json"
    folder.mkdir()
    with pytest.raises(CpfleetInputError, match="is a directory"):
        load_mission(folder)


def test_bad_files_raise_their_own_errors(tmp_path: Path) -> None:
    bad_json = tmp_path / "bad.json"
    bad_json.write_text("{")
    with pytest.raises(MissionFormatError, match="invalid JSON"):
        load_mission(bad_json)
    bad_pddl = tmp_path / "bad.pddl"
    bad_pddl.write_text("(define (problem x)")
    with pytest.raises(PddlSyntaxError):
        load_mission(bad_pddl)


def test_bad_options() -> None:
    with pytest.raises(CpfleetInputError, match="refuelling must be one of dynamic, static"):
        load_mission(None, refuelling="mobile")
    with pytest.raises(CpfleetInputError, match="unknown variant"):
        load_mission(None, variant="fast")
