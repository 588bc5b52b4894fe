"""``cpfleet plan DOMAIN PROBLEM``: POPF/OPTIC's output, as ROSPlan and PlanSys2 parse it.

The two parsers are reimplemented in ``popf_rules.py`` from their sources, rule for rule:

* ROSPlan's ``POPFPlannerInterface::runPlanner`` (rosplan_planning_system,
  ``src/PlannerInterface/POPFPlannerInterface.cpp``) decides "solved" and
  keeps the lines after the last ``; Time`` line; its
  ``PDDLSimplePlanParser::preparePlan`` turns them into actions;
* PlanSys2's ``POPFPlanSolver::getPlan`` (plansys2_popf_plan_solver,
  ``src/plansys2_popf_plan_solver/popf_plan_solver.cpp``) reads every line
  after ``Solution Found`` that does not start with ``;``.
"""

from __future__ import annotations

import dataclasses
import functools
import math
import re
import types
from collections.abc import Iterator
from fractions import Fraction
from pathlib import Path
from typing import Any

import pytest
from popf_rules import (
    plansys2_popf_plan_solver,
    rosplan_planner_interface,
    rosplan_simple_plan_parser,
)

from cpfleet.cli import main
from cpfleet.integrations import anytime
from cpfleet.mission import AUV
from cpfleet.pddl.problem_writer import problem_to_pddl
from cpfleet.plan import TimedPlan, parse_plan
from cpfleet.plan.timed_plan import parse_plans
from cpfleet.resources import domain_path
from cpfleet.result import Result, Status
from cpfleet.scenarios import load_preset
from cpfleet.val import run_val

DOMAIN = str(domain_path())


@pytest.fixture(scope="module")
def demo_problem(tmp_path_factory: pytest.TempPathFactory) -> Path:
    path = tmp_path_factory.mktemp("plan") / "demo.pddl"
    path.write_text(problem_to_pddl(load_preset("demo")), encoding="utf-8")
    return path


def _plan(capsys: pytest.CaptureFixture[str], *args: str) -> tuple[int, str, str]:
    code = main(["plan", *args])
    out, err = capsys.readouterr()
    return code, out, err


def _check_parsers_agree(out: str, plan: TimedPlan) -> None:
    solved, output = rosplan_planner_interface(out)
    assert solved
    dispatched = rosplan_simple_plan_parser(output)
    expected = [(float(a.start), a.name, list(a.args), float(a.duration)) for a in plan]
    assert dispatched == expected
    items = plansys2_popf_plan_solver(out)
    assert items == [(float(a.start), a.signature, float(a.duration)) for a in plan]


@pytest.fixture(scope="module")
def oneshot(demo_problem: Path, tmp_path_factory: pytest.TempPathFactory) -> tuple[int, str, str]:
    import contextlib
    import io

    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        code = main(["plan", DOMAIN, str(demo_problem), "--time-limit", "3"])
    return code, out.getvalue(), err.getvalue()


def test_output_is_popf_format(oneshot: tuple[int, str, str]) -> None:
    code, out, err = oneshot
    assert code == 0, err
    lines = out.splitlines()
    assert lines[0] == ";;;; Solution Found"
    assert re.fullmatch(r"; Cost: \d+\.\d{3}", lines[1])
    assert re.fullmatch(r"; Time \d+\.\d{2}", lines[2])
    for line in lines[3:]:
        assert re.fullmatch(r"\d+\.\d{3}: \([a-z0-9_ ]+\)  \[\d+\.\d{3}\]", line), line
    assert out.endswith("]\n")
    plan = parse_plan(out)
    assert lines[1] == f"; Cost: {float(plan.makespan):.3f}"


def test_rosplan_and_plansys2_parse_it(oneshot: tuple[int, str, str]) -> None:
    _, out, _ = oneshot
    _check_parsers_agree(out, parse_plan(out))


def test_the_plan_is_val_valid(
    oneshot: tuple[int, str, str], demo_problem: Path, tmp_path: Path, validate_binary: Path
) -> None:
    _, out, _ = oneshot
    raw = tmp_path / "plan.pddl"  # what ROSPlan's data_path/plan.pddl holds
    raw.write_text(out, encoding="utf-8")
    result = run_val(DOMAIN, demo_problem, raw)
    assert result.valid, result.reason


@functools.cache
def _real_plan() -> TimedPlan:
    from cpfleet import solve

    real = solve(load_preset("demo"), time_limit=1.5, seed=0, workers=1)
    assert real.plan is not None
    return real.plan


def _results(makespans: list[str]) -> list[Result]:
    """Results with a real plan of the demo (7111.4 s), stretched to each of ``makespans``."""
    plan = _real_plan()
    out = []
    for m in makespans:
        # the real plan, stretched at the end to the given makespan
        last = max(plan, key=lambda a: a.end)
        stretch = Fraction(m) - plan.makespan
        assert stretch >= 0
        actions = [a for a in plan if a is not last]
        actions.append(type(last)(last.start, last.name, last.args, last.duration + stretch))
        out.append(
            Result(
                status=Status.FEASIBLE,
                mission="demo",
                mode="joint",
                plan=TimedPlan(tuple(actions)),
                plan_valid=True,
            )
        )
    return out


def test_anytime_prints_each_improvement_then_the_final_plan(
    capsys: pytest.CaptureFixture[str], demo_problem: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    fakes = _results(["8000", "7500.5", "7200.25"])

    def improving(*args: Any, **kwargs: Any) -> Iterator[Result]:
        yield from fakes

    monkeypatch.setattr(anytime, "improving_results", improving)
    code, out, _ = _plan(capsys, DOMAIN, str(demo_problem), "--anytime")
    assert code == 0
    metrics = re.findall(r"^; Plan found with metric (\S+)$", out, re.M)
    assert metrics == ["8000.000", "7500.500", "7200.250"]
    plans = parse_plans(out)
    assert [p.makespan for p in plans] == [Fraction(m) for m in ("8000", "7500.5", "7200.25")] + [
        Fraction("7200.25")
    ]
    assert out.count(";;;; Solution Found") == 1
    assert out.rindex(";;;; Solution Found") > out.rindex("; Plan found")
    # ROSPlan dispatches the last plan printed; PlanSys2 reads the final one
    _check_parsers_agree(out, plans[-1])
    # each improvement ends with a blank line (ROSPlan's end of a plan)
    assert "]\n\n; Plan found" in out and "]\n\n;;;; Solution Found" in out


@pytest.mark.parametrize("cuts", [(), ("improve",)])
def test_a_cut_final_plan_is_said_on_stderr_only(
    capsys: pytest.CaptureFixture[str],
    demo_problem: Path,
    monkeypatch: pytest.MonkeyPatch,
    cuts: tuple[str, ...],
) -> None:
    fakes = [dataclasses.replace(r, clock_cuts=cuts) for r in _results(["8000", "7500.5"])]

    def improving(*args: Any, **kwargs: Any) -> Iterator[Result]:
        yield from fakes

    monkeypatch.setattr(anytime, "improving_results", improving)
    code, out, err = _plan(capsys, DOMAIN, str(demo_problem), "--anytime")
    assert code == 0
    assert "cut" not in out and [p.makespan for p in parse_plans(out)][-1] == Fraction("7500.5")
    lines = [line for line in err.splitlines() if "time limit cut" in line]
    assert lines == ([f"cpfleet: {fakes[-1].cut_note}"] if cuts else [])
    if cuts:
        assert "improve" in lines[0] and "another run may give another plan" in lines[0]


def test_anytime_for_real(
    capsys: pytest.CaptureFixture[str],
    demo_problem: Path,
    tmp_path: Path,
    validate_binary: Path,
) -> None:
    code, out, err = _plan(
        capsys, DOMAIN, str(demo_problem), "--anytime", "--mode", "joint", "--time-limit", "4"
    )
    assert code == 0, err
    plans = parse_plans(out)
    assert len(plans) >= 2  # at least one improvement and the final plan
    spans = [p.makespan for p in plans[:-1]]
    assert spans == sorted(spans, reverse=True) and len(set(spans)) == len(spans)
    assert plans[-1] == plans[-2]
    _check_parsers_agree(out, plans[-1])
    for i, plan in enumerate(plans[:-1]):
        path = tmp_path / f"plan{i}.txt"
        path.write_text(plan.to_text(3), encoding="utf-8")
        result = run_val(DOMAIN, demo_problem, path)
        assert result.valid, result.reason


def test_no_plan_prints_what_popf_prints_and_why(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    demo = load_preset("demo")
    blind = demo.replace(auvs=tuple(AUV(a.name, a.start) for a in demo.auvs))  # no sensors
    problem = tmp_path / "blind.pddl"
    problem.write_text(problem_to_pddl(blind), encoding="utf-8")
    code, out, err = _plan(capsys, DOMAIN, str(problem), "--time-limit", "2")
    assert code == 1
    assert re.fullmatch(r";; Problem unsolvable!\n; Time \d+\.\d{2}\n", out)
    assert err.startswith("cpfleet: no plan: the mission is infeasible: ")
    assert "camera" in err
    solved, output = rosplan_planner_interface(out)
    assert not solved and output == ""
    assert plansys2_popf_plan_solver(out) == []


def test_bad_input_prints_nothing_on_stdout(
    capsys: pytest.CaptureFixture[str], tmp_path: Path, demo_problem: Path
) -> None:
    code, out, err = _plan(capsys, DOMAIN, str(tmp_path / "none.pddl"))
    assert (code, out) == (2, "")
    assert "file not found" in err
    code, out, err = _plan(capsys, DOMAIN, str(demo_problem), "--time-limit", "0")
    assert (code, out) == (2, "")
    assert "--time-limit must be > 0" in err
    bad = tmp_path / "domain.pddl"
    bad.write_text("(define (domain other) (:requirements :strips))", encoding="utf-8")
    code, out, err = _plan(capsys, str(bad), str(demo_problem))
    assert (code, out) == (2, "")
    assert "not an oil-platform domain" in err


class _Clock:
    def __init__(self) -> None:
        self.now = 0.0

    def __call__(self) -> float:
        return self.now


def test_improving_results_stages(monkeypatch: pytest.MonkeyPatch) -> None:
    """Stages double, warm-start from the best plan, and only better plans are yielded."""
    fakes = iter(_results(["9000", "9000", "8000", "8500"]))
    clock = _Clock()
    monkeypatch.setattr(anytime, "time", types.SimpleNamespace(perf_counter=clock))
    calls: list[tuple[float, float | None]] = []

    def fake_solve(mission: object, *, time_limit: float, hint: Any, **options: Any) -> Result:
        calls.append((time_limit, None if hint is None else float(hint.makespan)))
        clock.now += time_limit
        return next(fakes)

    monkeypatch.setattr("cpfleet.pipeline.solve", fake_solve)
    got = list(anytime.improving_results(load_preset("demo"), 16.0, mode="joint"))
    assert [float(r.plan.makespan) for r in got if r.plan] == [9000.0, 8000.0]
    assert calls == [(4.0, None), (8.0, 9000.0), (4.0, 9000.0)]


def test_improving_results_stops_at_an_optimum(monkeypatch: pytest.MonkeyPatch) -> None:
    (only,) = _results(["7200"])
    optimal = Result(**{**only.__dict__, "status": Status.OPTIMAL})
    calls: list[float] = []

    def fake_solve(mission: object, *, time_limit: float, **options: Any) -> Result:
        calls.append(time_limit)
        return optimal

    monkeypatch.setattr("cpfleet.pipeline.solve", fake_solve)
    got = list(anytime.improving_results(load_preset("demo"), 30.0))
    assert got == [optimal] and len(calls) == 1
    assert not math.isinf(got[0].makespan)


def test_the_published_domain_and_problem(
    capsys: pytest.CaptureFixture[str],
    reference_dir: Path,
    tmp_path: Path,
    validate_binary: Path,
) -> None:
    from cpfleet.pddl.problem_reader import read_clean_problem

    domain = reference_dir / "icaps2019_domain.pddl"
    problem = reference_dir / "icaps2019_problem.pddl"
    code, out, err = _plan(capsys, str(domain), str(problem), "--time-limit", "4")
    assert code == 0, err
    assert "cpfleet: warning:" in err and "heron1" in err  # warnings on stderr only
    plan = parse_plan(out)
    _check_parsers_agree(out, plan)
    # VAL reads the problem less the object of a type the domain lacks (heron1)
    cleaned = tmp_path / "problem.pddl"
    cleaned.write_text(read_clean_problem(problem).text, encoding="utf-8")
    raw = tmp_path / "plan.pddl"
    raw.write_text(out, encoding="utf-8")
    result = run_val(domain, cleaned, raw)
    assert result.valid, result.reason
