"""User errors never end in a traceback: seeds, out-of-range numbers, mission and plan arguments.

Regression tests of the reliability issue's first family: a seed scikit-learn
or CP-SAT rejects, JSON numbers whose arithmetic overflows (or reaches CP-SAT
as a too-large integer), and API calls with a preset name, a path or ``None``
where a mission or plan object was expected.
"""

from __future__ import annotations

import dataclasses
import shutil
from pathlib import Path
from typing import Any

import pytest

from cpfleet.cli import main
from cpfleet.exceptions import CpfleetInputError, MissionError
from cpfleet.jsonio import write_mission
from cpfleet.mission import (
    ASV,
    AUV,
    MAX_CONSUMPTION_RATE,
    MAX_COORDINATE,
    MAX_DISTANCE,
    MAX_DURATION,
    MAX_ENERGY,
    MAX_RECHARGE_RATE,
    MAX_SPEED,
    MAX_STORAGE,
    MAX_TIME_FACTOR,
    MIN_RECHARGE_RATE,
    MIN_SPEED,
    MIN_TIME_FACTOR,
    DomainConstants,
    Mission,
    ObservationPoint,
    Waypoint,
)
from cpfleet.pipeline import MAX_SEED, solve
from cpfleet.result import Result
from cpfleet.scenarios import load_preset

BAD_JSON = Path(__file__).parent / "data" / "json_bad"

#: the json_bad files whose only defect is a number outside the supported ranges
OUT_OF_RANGE_FILES = [
    "waypoint_coordinate_too_large",
    "auv_speed_too_small",
    "auv_consumption_rate_too_large",
    "auv_recharge_rate_too_small",
    "capacity_too_large",
    "constants_factor_too_large",
    "distance_too_long",
]

FAST = ["--time-limit", "1", "--workers", "1", "--quiet"]


def _one_line_error(capsys: pytest.CaptureFixture[str], *needles: str) -> str:
    err = capsys.readouterr().err
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert lines[0].startswith("cpfleet: error: ")
    assert "Traceback" not in err
    for needle in needles:
        assert needle in lines[0], lines[0]
    return lines[0]


# ---------------------------------------------------------------------------
# seeds
# ---------------------------------------------------------------------------

BAD_SEEDS: list[Any] = [-1, 10**23, MAX_SEED + 1, True, 1.5, "3"]


@pytest.mark.parametrize("seed", BAD_SEEDS, ids=repr)
def test_solve_rejects_a_seed_outside_its_range(seed: Any) -> None:
    with pytest.raises(CpfleetInputError) as info:
        solve(load_preset("demo"), time_limit=1, seed=seed, workers=1)
    assert info.value.field == "seed"
    assert str(MAX_SEED) in str(info.value)


@pytest.mark.parametrize("seed", ["-1", "100000000000000000000000"])
def test_cli_solve_rejects_a_bad_seed_in_one_line(
    seed: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    plan = tmp_path / "plan.txt"
    assert main(["solve", "--seed", seed, "--plan-out", str(plan), *FAST]) == 2
    _one_line_error(capsys, "seed", seed)
    assert not plan.exists()


def test_cli_no_ceiling_needs_deterministic_budgets(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    plan = tmp_path / "plan.txt"
    argv = ["solve", "--no-ceiling", "--no-deterministic", "--plan-out", str(plan), *FAST]
    assert main(argv) == 2
    _one_line_error(capsys, "--no-ceiling", "--deterministic")
    assert not plan.exists()


def test_cli_solve_without_a_ceiling_writes_a_valid_plan(tmp_path: Path) -> None:
    report = tmp_path / "report.json"
    argv = ["solve", "--no-ceiling", "--plan-out", str(tmp_path / "plan.txt")]
    assert main([*argv, "--report-out", str(report), *FAST]) == 0
    import json

    data = json.loads(report.read_text())
    assert data["parameters"]["ceiling"] is False
    assert data["plan_valid"] is True


def test_the_largest_seed_is_accepted() -> None:
    result = solve(load_preset("demo"), time_limit=2, seed=MAX_SEED, workers=1, check=False)
    assert result.has_plan


# ---------------------------------------------------------------------------
# numbers outside the supported ranges
# ---------------------------------------------------------------------------


@pytest.mark.parametrize("stem", OUT_OF_RANGE_FILES)
def test_cli_solve_rejects_out_of_range_numbers_in_one_line(
    stem: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    mission = tmp_path / f"{stem}.json"
    shutil.copy(BAD_JSON / f"{stem}.json", mission)
    assert main(["solve", str(mission), "--plan-out", str(tmp_path / "plan.txt"), *FAST]) == 2
    line = _one_line_error(capsys, str(mission), "supported range")
    assert f"{mission}:" in line  # file and line number


def _auv(**changes: Any) -> AUV:
    return AUV("rexrov1", "wp0", **changes)


def _asv(**changes: Any) -> ASV:
    return ASV("wamv1", "wp0", **changes)


# (constructor, field, a value just outside, the limit itself)
OUTSIDE: list[tuple[Any, str, Any, Any]] = [
    (lambda v: Waypoint("wp0", v, 0.0), "x", 1e160, MAX_COORDINATE),
    (lambda v: Waypoint("wp0", 0.0, v), "y", -MAX_COORDINATE * 1.5, -MAX_COORDINATE),
    (lambda v: Waypoint("wp0", 0.0, 0.0, depth=v), "depth", MAX_COORDINATE * 2, MAX_COORDINATE),
    (lambda v: _auv(speed=v), "speed", 1e-300, MIN_SPEED),
    (lambda v: _auv(speed=v), "speed", MAX_SPEED * 2, MAX_SPEED),
    (lambda v: _auv(energy_capacity=v), "energy_capacity", 1e300, MAX_ENERGY),
    (lambda v: _auv(consumption_rate=v), "consumption_rate", 1e308, MAX_CONSUMPTION_RATE),
    (lambda v: _auv(recharge_rate=v), "recharge_rate", 1e-308, MIN_RECHARGE_RATE),
    (lambda v: _auv(recharge_rate=v), "recharge_rate", 1e300, MAX_RECHARGE_RATE),
    (lambda v: _auv(image_capacity=v), "image_capacity", 10**30, MAX_STORAGE),
    (lambda v: _asv(speed=v), "speed", 1e-300, MIN_SPEED),
    (lambda v: _asv(consumption_rate=v), "consumption_rate", 1e308, MAX_CONSUMPTION_RATE),
    (lambda v: ObservationPoint("ob1", "wp0", image_data=v), "image_data", 10**30, MAX_STORAGE),
    (
        lambda v: DomainConstants(time_addition_factor=v),
        "time_addition_factor",
        1e-300,
        MIN_TIME_FACTOR,
    ),
    (
        lambda v: DomainConstants(explore_time_factor=v),
        "explore_time_factor",
        1e6,
        MAX_TIME_FACTOR,
    ),
    (lambda v: DomainConstants(send_duration=v), "send_duration", 1e300, MAX_DURATION),
    (lambda v: DomainConstants(recharge_amount=v), "recharge_amount", 1e300, MAX_ENERGY),
    (lambda v: DomainConstants(circle_perimeter=v), "circle_perimeter", 1e300, MAX_DISTANCE),
]


@pytest.mark.parametrize(
    ("make", "field", "outside", "limit"),
    OUTSIDE,
    ids=[f"{row[1]}={row[2]!r}" for row in OUTSIDE],
)
def test_components_reject_values_outside_the_supported_ranges(
    make: Any, field: str, outside: Any, limit: Any
) -> None:
    with pytest.raises(MissionError) as info:
        make(outside)
    assert info.value.field == field
    assert "supported range" in str(info.value)
    make(limit)  # the limit itself is in range


def test_a_distance_table_entry_beyond_the_longest_leg_is_rejected() -> None:
    mission = load_preset("demo")
    a, b = mission.waypoint_names[:2]
    with pytest.raises(MissionError, match="supported range"):
        mission.replace(distance_table={(a, b): MAX_DISTANCE * 10})
    mission.replace(distance_table={(a, b): MAX_DISTANCE})


def _with_all(mission: Mission, **changes: Any) -> Mission:
    """``mission`` with ``changes`` applied to every AUV and (the speed) to the ASV."""
    auvs = tuple(dataclasses.replace(a, **changes) for a in mission.auvs)
    asv = mission.asv
    if asv is not None and "speed" in changes:
        asv = dataclasses.replace(asv, speed=changes["speed"])
    return mission.replace(auvs=auvs, asv=asv)


def test_the_extremes_of_the_ranges_solve_without_an_exception() -> None:
    # the demo stretched to the coordinate limits, at the slowest speed and the
    # largest time factors: legs of ~1e7 m lasting ~1e11 s (1e14 ms ticks)
    base = load_preset("demo")
    span = max(max(abs(w.x), abs(w.y)) for w in base.waypoints)
    k = MAX_COORDINATE / span
    far = base.replace(
        waypoints=tuple(dataclasses.replace(w, x=w.x * k, y=w.y * k) for w in base.waypoints),
        constants=dataclasses.replace(
            base.constants,
            time_addition_factor=MAX_TIME_FACTOR,
            explore_time_factor=MAX_TIME_FACTOR,
            recharge_amount=MAX_ENERGY,
        ),
    )
    mission = _with_all(
        far,
        speed=MIN_SPEED,
        energy_capacity=MAX_ENERGY,
        initial_energy=None,
        consumption_rate=1e-3,
        recharge_rate=MIN_RECHARGE_RATE,
    )
    result = solve(mission, time_limit=2, seed=0, workers=1)
    assert result.reason is None or "Invoked with" not in result.reason
    assert result.reason is None or "Error" not in result.reason
    assert result.has_plan and result.plan_valid is True


# ---------------------------------------------------------------------------
# what users pass as a mission or a plan
# ---------------------------------------------------------------------------


def test_solve_accepts_a_preset_name_and_a_path(tmp_path: Path) -> None:
    by_name = solve("demo", time_limit=1, seed=0, workers=1, check=False)  # type: ignore[arg-type]
    assert isinstance(by_name, Result) and by_name.mission == "demo"
    path = tmp_path / "demo.json"
    write_mission(load_preset("demo"), path)
    for spec in (path, str(path)):
        by_path = solve(spec, time_limit=1, seed=0, workers=1, check=False)  # type: ignore[arg-type]
        assert by_path.mission == "demo"


@pytest.mark.parametrize("value", [None, 42, b"demo"], ids=repr)
def test_solve_says_what_a_mission_must_be(value: Any) -> None:
    with pytest.raises(TypeError, match=r"mission must be a cpfleet\.mission\.Mission, a preset"):
        solve(value, time_limit=1, workers=1)


def test_solve_names_an_unknown_preset() -> None:
    with pytest.raises(CpfleetInputError, match="unknown preset 'nonesuch'"):
        solve("nonesuch", time_limit=1, workers=1)  # type: ignore[arg-type]
