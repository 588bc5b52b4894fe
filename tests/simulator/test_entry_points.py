"""The simulator's entry points take what users pass and reject bad seeds without a traceback."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pytest
from sim_fixtures import SMALL_PLAN, small_mission_factory

from cpfleet.cli import main
from cpfleet.exceptions import CpfleetInputError
from cpfleet.jsonio import write_mission
from cpfleet.mission import Mission
from cpfleet.pipeline import MAX_SEED
from cpfleet.plan.timed_plan import TimedPlan
from cpfleet.simulator import execute, make_disturbances, simulate


@pytest.fixture
def files(tmp_path: Path) -> tuple[Path, Path]:
    mission = tmp_path / "small.json"
    write_mission(small_mission_factory(), mission)
    plan = tmp_path / "plan.txt"
    plan.write_text(SMALL_PLAN, encoding="utf-8")
    return mission, plan


def test_execute_and_simulate_read_a_plan_and_mission_path(
    files: tuple[Path, Path], small_mission: Mission, small_plan: TimedPlan
) -> None:
    mission_path, plan_path = files
    expected = simulate(small_mission, small_plan).executed_makespan
    for plan in (plan_path, str(plan_path)):
        report = execute(small_mission, plan, replan=False)
        assert report.simulation.executed_makespan == pytest.approx(expected)
    sim = simulate(str(mission_path), plan_path)
    assert sim.executed_makespan == pytest.approx(expected)


@pytest.mark.parametrize("plan", [42, b"plan.txt"], ids=repr)
def test_execute_says_what_a_plan_must_be(small_mission: Mission, plan: Any) -> None:
    with pytest.raises(TypeError, match=r"plan must be a cpfleet\.plan\.timed_plan\.TimedPlan"):
        execute(small_mission, plan, replan=False)
    with pytest.raises(TypeError, match=r"plan must be a cpfleet\.plan\.timed_plan\.TimedPlan"):
        simulate(small_mission, plan)


def test_simulate_says_what_a_mission_must_be(small_plan: TimedPlan) -> None:
    with pytest.raises(TypeError, match=r"mission must be a cpfleet\.mission\.Mission"):
        simulate(None, small_plan)  # type: ignore[arg-type]


def test_a_missing_plan_file_is_an_input_error(small_mission: Mission, tmp_path: Path) -> None:
    with pytest.raises(CpfleetInputError, match="file not found"):
        execute(small_mission, tmp_path / "absent.txt", replan=False)


@pytest.mark.parametrize("seed", [-1, 10**23, MAX_SEED + 1, True], ids=repr)
def test_simulator_seeds_outside_the_range_are_input_errors(
    small_mission: Mission, small_plan: TimedPlan, seed: Any
) -> None:
    for call in (
        lambda: simulate(small_mission, small_plan, seed=seed),
        lambda: execute(small_mission, small_plan, seed=seed, replan=False),
        lambda: make_disturbances(seed=seed),
    ):
        with pytest.raises(CpfleetInputError) as info:
            call()
        assert info.value.field == "seed"


def test_cli_simulate_rejects_a_bad_seed_in_one_line(
    files: tuple[Path, Path], capsys: pytest.CaptureFixture[str]
) -> None:
    mission, plan = files
    assert main(["simulate", str(mission), str(plan), "--seed", "-1", "--quiet"]) == 2
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1 and "Traceback" not in err
    assert err.startswith("cpfleet: error: ") and "seed" in err
