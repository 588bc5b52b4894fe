"""Timed plans: exact round trips, what planners print, malformed lines, and the views."""

from __future__ import annotations

from fractions import Fraction
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from cpfleet.exceptions import PlanFormatError
from cpfleet.plan import (
    TimedAction,
    TimedPlan,
    format_decimal,
    parse_plan,
    read_plan,
    to_fraction,
    write_plan,
)
from cpfleet.plan.timed_plan import Number


def _act(start: Number, name: str, args: tuple[str, ...], duration: Number) -> TimedAction:
    return TimedAction(to_fraction(start), name, args, to_fraction(duration))


def _decimal(max_decimals: int) -> st.SearchStrategy[Fraction]:
    return st.builds(
        lambda n, d: Fraction(n, 10**d),
        st.integers(0, 10**12),
        st.integers(0, max_decimals),
    )


_names = st.from_regex(r"[a-z][a-z0-9_\-]{0,12}", fullmatch=True)


@settings(max_examples=100, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    st.lists(
        st.tuples(_decimal(9), _names, st.lists(_names, max_size=4), _decimal(9)),
        max_size=12,
    )
)
def test_round_trip_is_exact(rows: list[tuple[Fraction, str, list[str], Fraction]]) -> None:
    plan = TimedPlan(tuple(TimedAction(s, n, tuple(a), d) for s, n, a, d in rows))
    again = parse_plan(plan.to_text())
    assert again == plan
    assert [a.start for a in again] == [a.start for a in plan]


def test_round_trip_through_a_file(tmp_path: Path) -> None:
    plan = TimedPlan(
        (
            _act(Fraction("181.818"), "rexrov_explore_ob", ("rexrov1", "wp21", "ob_1"), "304.485"),
            _act(0, "rexrov_navigate", ("rexrov1", "wp1", "wp21"), "181.818"),
        )
    )
    path = tmp_path / "plan.txt"
    write_plan(plan, path, decimals=3)
    assert path.read_text() == (
        "0.000: (rexrov_navigate rexrov1 wp1 wp21) [181.818]\n"
        "181.818: (rexrov_explore_ob rexrov1 wp21 ob_1) [304.485]\n"
    )
    assert read_plan(path) == plan
    plan.write(path, header=["made by a test"])
    assert path.read_text().startswith("; made by a test\n0.000: ")


def test_fractions_are_read_from_their_decimal_text() -> None:
    (action,) = parse_plan("0.1: (a) [0.33]")
    assert action.start == Fraction(1, 10)
    assert action.duration == Fraction(33, 100)
    assert to_fraction(0.1) == Fraction(1, 10)  # a float goes through its shortest text
    assert to_fraction("  2.5 ") == Fraction(5, 2)
    with pytest.raises(TypeError):
        to_fraction(True)
    with pytest.raises(TypeError):
        to_fraction(None)  # type: ignore[arg-type]


@pytest.mark.parametrize(
    ("text", "expected"),
    [
        # OPTIC / POPF
        (
            "; Plan found with metric 80.240\n; States evaluated so far: 12\n"
            "0.000: (rexrov_navigate rexrov1 wp1 wp21)  [181.818]\n",
            ("0", "rexrov_navigate", "181.818"),
        ),
        # Temporal Fast Downward: 8 decimals
        (
            "0.00000000: (rexrov_navigate rexrov1 wp1 wp21) [181.81818182]\n",
            ("0", "rexrov_navigate", "181.81818182"),
        ),
        # LPG-td: upper case, [D:...; C:...], a Time line
        (
            "; Version LPG-td-1.0\n; Seed 5\n\nTime 0.52\n\n"
            "0.0003:   (REXROV_NAVIGATE REXROV1 WP1 WP21) [D:181.8182; C:0.1000]\n",
            ("0.0003", "rexrov_navigate", "181.8182"),
        ),
        # start:/time: prefixes, a trailing comment, an exponent, no space before [
        (
            "start: 1.5e2: (rexrov_navigate rexrov1 wp1 wp21)[10] ; first leg\n",
            ("150", "rexrov_navigate", "10"),
        ),
        (
            "time: 7 : (rexrov_navigate rexrov1 wp1 wp21) [ 10.5 ]\n",
            ("7", "rexrov_navigate", "10.5"),
        ),
        # no duration: an instantaneous action
        ("\ufeff3.000: (rexrov_navigate rexrov1 wp1 wp21)\r\n", ("3", "rexrov_navigate", "0")),
    ],
)
def test_what_planners_print(text: str, expected: tuple[str, str, str]) -> None:
    (action,) = parse_plan(text)
    assert (action.start, action.name, action.duration) == (
        Fraction(expected[0]),
        expected[1],
        Fraction(expected[2]),
    )
    assert action.args == ("rexrov1", "wp1", "wp21")


@pytest.mark.parametrize(
    ("text", "line", "message"),
    [
        ("0.000: (a) [1]\n(b c) [2]\n", 2, "expected 'TIME: (action args...) [DURATION]'"),
        ("\n\n0.000: () [1]\n", 3, "empty action"),
        ("0.000: (a) [1\n", 1, "expected 'TIME"),
        ("-1.000: (a) [1]\n", 1, "start must be >= 0"),
        ("0.000: (a) [-1]\n", 1, "duration must be >= 0"),
        ("0.000: (a (b)) [1]\n", 1, "expected 'TIME"),
        ("Time abc\n", 1, "expected 'TIME"),
        ("0.000: (a) [D:1; X:2]\n", 1, "expected 'TIME"),
    ],
)
def test_malformed_lines_name_the_line(text: str, line: int, message: str) -> None:
    with pytest.raises(PlanFormatError) as info:
        parse_plan(text, source="plan.txt")
    assert info.value.line == line
    assert message in str(info.value)
    assert str(info.value).startswith(f"plan.txt:{line}: ")


def test_read_plan_errors(tmp_path: Path) -> None:
    with pytest.raises(PlanFormatError, match="file not found"):
        read_plan(tmp_path / "none.txt")
    (tmp_path / "bin.txt").write_bytes(b"\xff\xfe\x00\x01")
    with pytest.raises(PlanFormatError, match="cannot read"):
        read_plan(tmp_path / "bin.txt")


def test_format_decimal() -> None:
    assert format_decimal(Fraction(1, 8)) == "0.125"
    assert format_decimal(Fraction(1, 16)) == "0.0625"
    assert format_decimal(Fraction(3)) == "3.000"
    assert format_decimal(Fraction(-5, 2), 1) == "-2.5"
    assert format_decimal(Fraction(7), 0) == "7"
    with pytest.raises(ValueError, match="no exact decimal text"):
        format_decimal(Fraction(1, 3))
    with pytest.raises(ValueError, match="with 2 decimals"):
        format_decimal(Fraction(1, 8), 2)


def test_rounded_plan_prints_with_three_decimals() -> None:
    plan = TimedPlan((TimedAction(Fraction(2000, 11), "a", (), Fraction(1, 3)),))
    with pytest.raises(ValueError):
        plan.to_text(decimals=3)
    assert plan.rounded(3).to_text(decimals=3) == "181.818: (a) [0.333]\n"
    assert str(plan[0]) == "181.818: (a) [0.333]"  # falls back to a rounded text


def test_actions_are_sorted_stably_and_validated() -> None:
    plan = TimedPlan(
        (
            _act(5, "b", (), 1),
            _act(0, "a", ("x",), 2),
            _act(5, "c", (), 1),
        )
    )
    assert [a.name for a in plan] == ["a", "b", "c"]
    assert len(plan) == 3 and plan[0].signature == "(a x)"
    assert plan[0].end == 2
    with pytest.raises(ValueError, match="start must be >= 0"):
        _act(-1, "a", (), 0)
    assert _act(0, "A", ("X",), 0) == _act(0, "a", ("x",), 0)


PAIR = TimedPlan(
    (
        _act(0, "rexrov_navigate", ("rexrov1", "wp1", "wp21"), "181.818"),
        _act(0, "asv_wamv_navigate", ("wamv1", "wp0", "wp11"), 120),
        _act(0, "rexrov_navigate", ("rexrov2", "wp2", "wp22"), "136.364"),
        _act("181.819", "rexrov_explore_ob", ("rexrov1", "wp21", "ob_1"), "304.485"),
        _act("486.305", "rexrov_refuelling", ("wamv1", "rexrov1", "wp21", "wp11"), "222.727"),
    )
)


def test_makespan() -> None:
    assert PAIR.makespan == Fraction("486.305") + Fraction("222.727")
    assert TimedPlan().makespan == 0


def test_timeline_per_vehicle() -> None:
    timeline = PAIR.timeline()
    assert set(timeline) == {"rexrov1", "rexrov2", "wamv1"}
    assert [a.name for a in timeline["rexrov1"]] == [
        "rexrov_navigate",
        "rexrov_explore_ob",
        "rexrov_refuelling",  # the AUV and the ASV both take part
    ]
    assert [a.name for a in timeline["wamv1"]] == ["asv_wamv_navigate", "rexrov_refuelling"]
    assert [a.name for a in timeline["rexrov2"]] == ["rexrov_navigate"]
    # with the vehicles named, an action belongs to every vehicle among its arguments
    named = PAIR.timeline(["rexrov2", "wp21"])
    assert [a.name for a in named["wp21"]] == [
        "rexrov_navigate",
        "rexrov_explore_ob",
        "rexrov_refuelling",
    ]
    assert [a.name for a in named["rexrov2"]] == ["rexrov_navigate"]
    assert set(named) == {"rexrov2", "wp21"}


def test_total_distance_with_a_table() -> None:
    table = {("wp1", "wp21"): 20, ("wp0", "wp11"): 40, ("wp2", "wp22"): 15, ("wp21", "wp11"): 8}
    assert PAIR.total_distance(lambda a, b: table[(a, b)]) == 20 + 40 + 15 + 8


def test_total_distance_with_a_mission() -> None:
    from cpfleet.scenarios import load_preset

    mission = load_preset("demo")
    a, b, c = (w.name for w in list(mission.waypoints)[:3])
    auv = mission.auvs[0].name
    plan = TimedPlan(
        (
            _act(0, "rexrov_navigate", (auv, a, b), 1),
            _act(2, "rexrov_explore_ob", (auv, b, "ob"), 1),
            _act(4, "rexrov_navigate", (auv, b, c), 1),
        )
    )
    expected = (
        to_fraction(mission.distance(a, b))
        + to_fraction(mission.distance(b, c))
        + to_fraction(mission.constants.circle_perimeter)
    )
    assert plan.total_distance(mission) == expected
