"""``cpfleet check``: report on standard output, exit status 0 / 1 / 2."""

from __future__ import annotations

from pathlib import Path

import pytest
from checker_catalogue import CATALOGUE_DIR, TOY_DOMAIN

from cpfleet.cli import main

PROBLEM = CATALOGUE_DIR / "toy" / "tour.pddl"
PLANS = CATALOGUE_DIR / "toy" / "plans"


def test_valid_plan_exits_0(capsys: pytest.CaptureFixture[str]) -> None:
    status = main(
        ["check", str(TOY_DOMAIN), str(PROBLEM), str(PLANS / "tour__valid__two_vehicles.plan")]
    )
    out = capsys.readouterr().out
    assert status == 0
    assert out == "Plan valid (3 actions, makespan 7.501, metric 23).\n"


def test_invalid_plan_exits_1(capsys: pytest.CaptureFixture[str]) -> None:
    plan = PLANS / "tour__end_condition__target_closed.plan"
    status = main(["check", str(TOY_DOMAIN), str(PROBLEM), str(plan)])
    out = capsys.readouterr().out.splitlines()
    assert status == 1
    assert out[0] == "Plan invalid: 1 failure (4 actions, makespan 10.001, metric 23)."
    assert out[1] == "  1. [end condition] t=7.5 move r1 base p1: at end (free p1) is false"


def test_epsilon_option(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    plan = tmp_path / "plan.txt"
    plan.write_text(
        "0.000: (move r1 base p1) [7.500]\n0.000: (move d1 base p2) [4.000]\n7.501: (finish r1)\n"
    )
    args = ["check", str(TOY_DOMAIN), str(PROBLEM), str(plan)]
    assert main(args) == 0
    assert main([*args, "--epsilon", "0.002"]) == 1
    assert "closer than epsilon 0.002" in capsys.readouterr().out
    assert main([*args, "--epsilon", "0.002", "--duration-tolerance", "0.001"]) == 1


def test_trace_option(capsys: pytest.CaptureFixture[str]) -> None:
    plan = PLANS / "tour__valid__two_vehicles.plan"
    assert main(["check", str(TOY_DOMAIN), str(PROBLEM), str(plan), "--trace"]) == 0
    out = capsys.readouterr().out
    assert "Trace:\n  t=0: start (move r1 base p1); start (move d1 base p2)\n" in out
    assert "      - (at r1 base)\n" in out
    assert "      (fuel d1): 9 -> 1\n" in out


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--epsilon", "abc"], "argument --epsilon: expected a number, got 'abc'"),
        (["--epsilon", "-1"], "argument --epsilon: must be >= 0, got '-1'"),
    ],
)
def test_bad_options_exit_2(
    args: list[str], message: str, capsys: pytest.CaptureFixture[str]
) -> None:
    with pytest.raises(SystemExit) as info:
        main(
            [
                "check",
                str(TOY_DOMAIN),
                str(PROBLEM),
                str(PLANS / "tour__valid__two_vehicles.plan"),
                *args,
            ]
        )
    assert info.value.code == 2
    assert message in capsys.readouterr().err


def test_unreadable_input_exits_2(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    plan = tmp_path / "bad.plan"
    plan.write_text("0.000: (move r1 base p1) [7.500]\nthis is not a plan line\n")
    assert main(["check", str(TOY_DOMAIN), str(PROBLEM), str(plan)]) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"cpfleet: error: {plan}:2: expected 'TIME: (action args...) [DURATION]'")
    assert main(["check", str(tmp_path / "none.pddl"), str(PROBLEM), str(plan)]) == 2
    assert "file not found" in capsys.readouterr().err
