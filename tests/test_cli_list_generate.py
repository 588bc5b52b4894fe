"""``cpfleet list`` and ``cpfleet generate``, and the paper's Table 1 through written PDDL."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from cpfleet.cli import main
from cpfleet.jsonio import mission_to_json, read_mission
from cpfleet.mission import GoalKind
from cpfleet.pddl.problem_writer import DOMAIN_NAMES
from cpfleet.pddl.sexpr import SList, Symbol, parse_sexprs
from cpfleet.resources import models_dir
from cpfleet.scenarios import (
    TABLE1,
    apply_variant,
    generate,
    load_preset,
    preset_names,
    with_static_refuelling,
)


def _section(text: str, keyword: str) -> SList:
    (problem,) = parse_sexprs(text)
    assert isinstance(problem, SList)
    for item in problem.items:
        if isinstance(item, SList) and item.head() == keyword:
            return item
    raise AssertionError(f"no {keyword} section")


def pddl_goal_literals(text: str) -> int:
    goal = _section(text, ":goal")
    (conjunction,) = goal.items[1:]
    assert isinstance(conjunction, SList) and conjunction.head() == "and"
    literals = conjunction.items[1:]
    assert all(isinstance(lit, SList) and lit.head() != "and" for lit in literals)
    return len(literals)


def pddl_objects(text: str) -> dict[str, int]:
    """Number of declared objects per type."""
    objects = _section(text, ":objects").items[1:]
    counts: dict[str, int] = {}
    pending = 0
    i = 0
    while i < len(objects):
        item = objects[i]
        assert isinstance(item, Symbol)
        if item.value == "-":
            type_name = objects[i + 1]
            assert isinstance(type_name, Symbol)
            counts[type_name.value] = counts.get(type_name.value, 0) + pending
            pending = 0
            i += 2
        else:
            pending += 1
            i += 1
    assert pending == 0
    return counts


def run(argv: list[str], capsys: pytest.CaptureFixture[str]) -> tuple[int, str, str]:
    status = main(argv)
    out, err = capsys.readouterr()
    return status, out, err


# ---------------------------------------------------------------------------
# Table 1
# ---------------------------------------------------------------------------


@pytest.mark.parametrize("name", sorted(TABLE1))
@pytest.mark.parametrize("robots", [1, 2, 3])
def test_table1_from_the_written_pddl(
    name: str, robots: int, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    objects, goals = TABLE1[name]
    out = tmp_path / f"{name}.pddl"
    problem = name.removeprefix("problem_")
    status, _, err = run(
        ["generate", "--problem", problem, "--robots", str(robots), "--out", str(out)], capsys
    )
    assert status == 0, err
    text = out.read_text(encoding="utf-8")
    assert pddl_goal_literals(text) == goals
    counts = pddl_objects(text)
    platform = counts["waypoint"] + counts["observation_point"] + counts["robot-surface"]
    assert platform == objects
    assert (counts["rexrov"], counts["sensors"]) == (robots, 2 * robots)


# ---------------------------------------------------------------------------
# cpfleet list
# ---------------------------------------------------------------------------


def test_list_shows_every_preset_and_table1(capsys: pytest.CaptureFixture[str]) -> None:
    status, out, err = run(["list"], capsys)
    assert status == 0 and err == ""
    lines = out.splitlines()
    header = lines[0].split()
    assert header[:10] == [
        "preset",
        "regions",
        "AUVs",
        "objects",
        "goals",
        "explore",
        "image",
        "sample",
        "target",
        "data",
    ]
    rows = {line.split()[0]: line.split() for line in lines[1 : 1 + len(preset_names())]}
    assert list(rows) == preset_names()
    for name, row in rows.items():
        mission = load_preset(name)
        kinds = [sum(g.kind is k for g in mission.goals) for k in GoalKind]
        expected = [
            name,
            "3" if name != "demo" else "2",
            str(len(mission.auvs)),
            str(mission.platform_object_count),
            str(len(mission.goals)),
            *map(str, kinds),
            *(map(str, TABLE1[name]) if name in TABLE1 else ["-", "-"]),
        ]
        assert row == expected
    assert "each AUV adds 3 more" in out


# ---------------------------------------------------------------------------
# cpfleet generate
# ---------------------------------------------------------------------------


@pytest.mark.parametrize("n", range(1, 7))
def test_generate_json_equals_the_bundled_preset(
    n: int, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "p.json"
    status, stdout, _ = run(["generate", "--problem", str(n), "--out", str(out)], capsys)
    assert status == 0
    assert out.read_bytes() == (models_dir() / f"problem_{n}.json").read_bytes()
    assert stdout.startswith(f"wrote problem_{n} (3 regions, 3 AUVs, ")


def test_generate_to_stdout(capsys: pytest.CaptureFixture[str]) -> None:
    status, out, _ = run(
        ["generate", "--regions", "2", "--robots", "4", "--format", "json"], capsys
    )
    assert status == 0
    assert out == mission_to_json(generate(None, regions=2, robots=4))
    status, out, _ = run(["generate", "--problem", "1", "--format", "pddl", "--out", "-"], capsys)
    assert status == 0
    assert f"(:domain {DOMAIN_NAMES['cpfleet']})" in out


def test_generate_options_reach_the_mission(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "m.json"
    argv = ["generate", "--problem", "2", "--robots", "2", "--regions", "4", "--seed", "5"]
    argv += ["--variant", "consumption-0.5", "--static", "--format", "json", "--out", str(out)]
    status, _, err = run(argv, capsys)
    assert status == 0, err
    expected = with_static_refuelling(
        apply_variant(generate(2, regions=4, robots=2, seed=5), "consumption-0.5")
    )
    assert read_mission(out) == expected
    assert json.loads(out.read_text())["name"] == "problem_2_r4_s5"


def test_generate_icaps2019_flavour(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "p.pddl"
    status, _, err = run(
        ["generate", "--problem", "1", "--flavour", "icaps2019", "--out", str(out)], capsys
    )
    assert status == 0, err
    text = out.read_text()
    assert f"(:domain {DOMAIN_NAMES['icaps2019']})" in text
    assert pddl_goal_literals(text) == TABLE1["problem_1"][1]


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["--problem", "0"], "--problem must be between 1 and 6, got 0"),
        (["--problem", "7"], "--problem must be between 1 and 6, got 7"),
        (["--robots", "0"], "--robots must be between 1 and 30, got 0"),
        (["--robots", "31"], "--robots must be between 1 and 30, got 31"),
        (["--regions", "0"], "--regions must be between 1 and 30, got 0"),
        (["--regions", "31"], "--regions must be between 1 and 30, got 31"),
        (["--seed", "-1"], "--seed must be >= 0, got -1"),
        (["--problem", "1", "--regions", "16"], "--regions must be at most 15 for --problem 1"),
        (["--out", "{tmp}/m.txt"], "give --format json or --format pddl"),
        (["--format", "json", "--out", "{tmp}/m.pddl"], "does not match the --out file"),
        (["--out", "{tmp}/nowhere/m.json"], "folder"),
        (["--flavour", "icaps2019", "--out", "{tmp}/m.json"], "--flavour applies to --format pddl"),
        (["--regions", "4", "--flavour", "icaps2019", "--format", "pddl"], "at most 3 docks"),
        (["--robots", "two", "--format", "json"], "invalid int value: 'two'"),
        (["--variant", "fast", "--format", "json"], "invalid choice: 'fast'"),
        (["--format", "yaml"], "invalid choice: 'yaml'"),
    ],
)
def test_generate_bad_values_exit_2_with_one_line(
    argv: list[str], message: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    argv = [a.replace("{tmp}", str(tmp_path)) for a in argv]
    with pytest.raises(SystemExit) as info:  # argparse's own errors exit from parse_args
        status = main(["generate", *argv])
        raise SystemExit(status)
    assert info.value.code == 2
    out, err = capsys.readouterr()
    assert out == ""
    assert len(err.strip().splitlines()) == 1, err
    assert message in err
    assert list(tmp_path.iterdir()) == []
