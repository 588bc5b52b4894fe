"""A plan's verdict is computed against the user's problem file, never a rewrite of it."""

from __future__ import annotations

import json
import re
import warnings
from pathlib import Path

import pytest
from missions import line_mission

from cpfleet.checker import check_plan
from cpfleet.cli import main
from cpfleet.exceptions import CpfleetWarning
from cpfleet.loading import load_mission, problem_file
from cpfleet.pddl.problem_reader import MissingFluentError, read_clean_problem
from cpfleet.pddl.problem_writer import problem_to_pddl
from cpfleet.pipeline import solve
from cpfleet.plan.timed_plan import read_plan
from cpfleet.resources import domain_path
from cpfleet.val import run_val

SOLVE = ["--time-limit", "2", "--workers", "1", "--seed", "0", "--quiet"]


def _line_problem(tmp_path: Path, name: str, edit: str = "", pattern: str = "") -> Path:
    """The line mission written as a problem, less the line ``edit`` (or the regex ``pattern``)."""
    text = problem_to_pddl(line_mission())
    if edit:
        assert edit in text
        text = text.replace(edit, "")
    if pattern:
        text, count = re.subn(pattern, "", text)
        assert count == 1
    path = tmp_path / f"{name}.pddl"
    path.write_text(text, encoding="utf-8")
    return path


@pytest.mark.parametrize(
    ("line", "fluent"),
    [
        ("    (= (time-addition-factor) 3.0)\n", "(time-addition-factor)"),
        ("    (= (total-distance) 0)\n", "(total-distance)"),
    ],
    ids=["time-addition-factor", "total-distance"],
)
def test_a_deleted_fluent_is_an_error_naming_it_and_the_file(
    tmp_path: Path, line: str, fluent: str, capsys: pytest.CaptureFixture[str]
) -> None:
    path = _line_problem(tmp_path, "deleted", edit=line)
    with pytest.raises(MissingFluentError) as caught:
        load_mission(path)
    assert caught.value.source == str(path) and caught.value.field == fluent
    assert caught.value.line is not None
    plan = tmp_path / "plan.txt"
    assert main(["solve", str(path), "--plan-out", str(plan), *SOLVE]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and str(path) in err[0] and f"{fluent} is not initialised" in err[0]
    assert not plan.exists()


def test_one_way_distance_is_never_travelled_the_missing_way(
    tmp_path: Path, validate_binary: Path
) -> None:
    # the line mission's AUV flies wp21 -> wp22 unless that leg is undefined
    path = _line_problem(tmp_path, "one_way", pattern=r"    \(= \(distance wp21 wp22\) [0-9.]+\)\n")
    with pytest.warns(CpfleetWarning, match=r"\(distance wp21 wp22\) not initialised"):
        mission = load_mission(path)
    assert not mission.has_distance("wp21", "wp22") and mission.has_distance("wp22", "wp21")
    plan, out = tmp_path / "plan.txt", tmp_path / "out.pddl"
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", CpfleetWarning)
        args = ["solve", str(path), "--plan-out", str(plan), "--problem-out", str(out)]
        status = main([*args, *SOLVE])
    assert status == 0
    legs = {(a.args[1], a.args[2]) for a in read_plan(plan) if a.name == "rexrov_navigate"}
    legs |= {(a.args[2], a.args[3]) for a in read_plan(plan) if a.name == "rexrov_refuelling"}
    assert ("wp21", "wp22") not in legs
    assert out.read_text(encoding="utf-8") == path.read_text(encoding="utf-8")
    report = check_plan(domain_path(), path, plan)
    assert report.valid, report.report()
    verdict = run_val(domain_path(), path, plan)
    assert verdict.valid, verdict.reason


def test_solve_checks_against_the_problem_file_it_is_given(tmp_path: Path) -> None:
    """A plan for the mirrored mission is not valid for a one-way file, and solve says so."""
    path = _line_problem(tmp_path, "one_way", pattern=r"    \(= \(distance wp21 wp22\) [0-9.]+\)\n")
    result = solve(line_mission(), time_limit=2, seed=0, workers=1, problem=path)
    assert result.plan is not None
    uses_leg = any(
        a.name == "rexrov_navigate" and (a.args[1], a.args[2]) == ("wp21", "wp22")
        for a in result.plan
    )
    assert result.plan_valid is (not uses_leg)
    assert result.checked_problem == str(path)
    assert f"against {path}" in result.summary()
    assert result.to_dict()["checked_problem"] == str(path)
    written = solve(line_mission(), time_limit=2, seed=0, workers=1)
    assert written.checked_problem == "the problem written from mission line"


def test_simulate_checks_against_the_mission_file(tmp_path: Path) -> None:
    """A problem of the published domain's flavour lacks the constants cpfleet's domain reads."""
    full = _line_problem(tmp_path, "full")
    plan = tmp_path / "plan.txt"
    assert main(["solve", str(full), "--plan-out", str(plan), *SOLVE]) == 0
    published_flavour = tmp_path / "icaps.pddl"
    published_flavour.write_text(problem_to_pddl(line_mission(), flavour="icaps2019"))
    for mission, valid in ((full, True), (published_flavour, False)):
        report = tmp_path / "sim.json"
        args = ["simulate", str(mission), str(plan), "--domain", str(domain_path())]
        assert main([*args, "--report-out", str(report), "--quiet"]) == 0
        assert json.loads(report.read_text())["plan_valid"] is valid, mission


def test_published_problem_is_checked_without_its_ignored_objects(
    tmp_path: Path, reference_dir: Path, validate_binary: Path
) -> None:
    problem = reference_dir / "icaps2019_problem.pddl"
    domain = reference_dir / "icaps2019_domain.pddl"
    assert problem_file(str(problem)) == problem and problem_file("demo") is None
    plan, report, out = tmp_path / "plan.txt", tmp_path / "r.json", tmp_path / "clean.pddl"
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", CpfleetWarning)
        status = main(
            [
                "solve",
                str(problem),
                "--domain",
                str(domain),
                "--plan-out",
                str(plan),
                "--report-out",
                str(report),
                "--problem-out",
                str(out),
                *SOLVE,
            ]
        )
    assert status == 0
    data = json.loads(report.read_text())
    assert data["plan_valid"] is True
    assert data["checked_problem"].startswith(f"{problem} without the ignored objects heron1")
    assert "without the ignored objects heron1" in plan.read_text(encoding="utf-8")
    cleaned = out.read_text(encoding="utf-8")
    assert "heron" not in cleaned.lower()
    assert cleaned == read_clean_problem(problem).text
    # everything but the heron lines is the user's text, unchanged
    kept = [ln for ln in problem.read_text().splitlines() if "heron" not in ln.lower()]
    assert [ln for ln in cleaned.splitlines() if ln.strip()] == [ln for ln in kept if ln.strip()]
    # cpfleet check refuses the published file itself, and accepts the cleaned one with the plan
    assert main(["check", str(domain), str(problem), str(plan)]) == 2
    assert main(["check", str(domain), str(out), str(plan)]) == 0
    verdict = run_val(domain, out, plan)
    assert verdict.valid, verdict.reason
