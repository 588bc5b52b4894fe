"""The HTML mission report: contents, self-containment, data extraction and bad inputs."""

from __future__ import annotations

import json
import re
import sys
from dataclasses import replace
from fractions import Fraction
from pathlib import Path

import numpy as np
import pytest
from report_cases import Solved

from cpfleet.cli import main
from cpfleet.exceptions import CpfleetInputError
from cpfleet.plan.timed_plan import TimedAction, TimedPlan
from cpfleet.report import (
    FIGURE_IDS,
    Execution,
    Headline,
    MissingExtraError,
    build_report,
    plan_legs,
    positions_at,
)
from cpfleet.simulator.actions import ActionKind

#: A ``<script src=...>`` or ``<link href=...>`` loading anything from anywhere.
_EXTERNAL = re.compile(r"<(script|link|img|iframe)\b[^>]*\b(src|href)\s*=", re.IGNORECASE)


def _assert_self_contained(page: str) -> None:
    assert page.startswith("<!DOCTYPE html>")
    assert _EXTERNAL.search(page) is None, _EXTERNAL.search(page)
    assert "Plotly.newPlot" in page
    # plotly.js itself is inlined: its bundle announces its version in a comment
    assert re.search(r"plotly\.js v\d+\.\d+\.\d+", page) is not None
    for key in ("map", "timeline"):
        assert f'id="{FIGURE_IDS[key]}"' in page


def test_page_is_self_contained_and_has_the_header(solved: Solved) -> None:
    page = build_report(solved.mission, solved.result)
    _assert_self_contained(page)
    r = solved.result
    assert f"Mission report: {r.mission}" in page
    assert f"{r.makespan:.3f} s" in page
    assert f"{float(r.lower_bound):.3f} s" in page
    assert f"{r.gap:.2%}" in page
    assert r.status.value in page
    assert "within the chosen goal allocation" in page  # ga mode: the bound's scope
    assert "valid under domain cpfleet_surface_auvs" in page
    assert FIGURE_IDS["execution"] not in page  # no execution given


def test_page_is_deterministic(solved: Solved) -> None:
    assert build_report(solved.mission, solved.result) == build_report(
        solved.mission, solved.result
    )


def test_joint_bound_holds_for_every_allocation(solved: Solved) -> None:
    joint = replace(solved.result, mode="joint")
    head = Headline.from_result(joint, solved.mission)
    assert "every goal allocation" in head.bound_scope
    assert "every goal allocation" in build_report(solved.mission, joint)


def test_plan_file_header_gives_status_mode_and_bound(solved: Solved) -> None:
    r = solved.result
    assert r.plan is not None
    head = Headline.from_plan(solved.mission, r.plan, header=r.header())
    assert head.mode == "ga"
    assert head.solver == r.solver
    assert head.bound == pytest.approx(float(r.lower_bound), abs=1e-3)
    assert head.gap == pytest.approx(r.gap, abs=1e-6)
    assert head.scope == "allocation"
    bare = Headline.from_plan(solved.mission, r.plan)
    assert bare.bound is None and "unknown" in bare.bound_scope


def test_a_cut_solve_says_so_in_the_summary(solved: Solved) -> None:
    # the fixture's solve may itself be cut on a slow machine: set both ways
    r = replace(solved.result, clock_cuts=())
    assert r.plan is not None
    assert "cut by the time limit" not in build_report(solved.mission, r)
    cut = replace(r, clock_cuts=("improve", "cp-sat"))
    assert Headline.from_result(cut, solved.mission).cut == "improve, cp-sat"
    # from the plan file's header too
    head = Headline.from_plan(solved.mission, r.plan, header=cut.header())
    assert head.cut == "improve, cp-sat"
    assert Headline.from_plan(solved.mission, r.plan, header=r.header()).cut is None
    page = build_report(solved.mission, cut)
    _assert_self_contained(page)
    assert "<th>cut by the time limit</th>" in page
    assert "improve, cp-sat</span>: another run may give another plan" in page


def test_execution_page_has_the_execution(solved: Solved) -> None:
    assert solved.result.plan is not None
    page = build_report(solved.mission, solved.result.plan, simulation=solved.execution)
    _assert_self_contained(page)
    assert f'id="{FIGURE_IDS["execution"]}"' in page
    assert "executed makespan" in page
    assert f"{solved.execution.executed_makespan:.3f} s" in page
    assert "Goals lost" in page


def test_legs_and_positions_follow_the_plan(solved: Solved) -> None:
    assert solved.result.plan is not None
    legs = plan_legs(solved.mission, solved.result.plan)
    # a refuel is a leg of the AUV and one of the ASV
    refuels = [g for g in legs if g.kind is ActionKind.REFUEL]
    assert len(refuels) == 2 * sum(
        1 for a in solved.result.plan if a.name == ActionKind.REFUEL.value
    )
    move = next(g for g in legs if g.kind is ActionKind.NAVIGATE and g.moves)
    assert move.origin is not None
    a, b = solved.mission.waypoint(move.origin), solved.mission.waypoint(move.waypoint)
    times = np.array([move.start, (move.start + move.end) / 2, move.end])
    xs, ys = positions_at(solved.mission, legs, times)[move.vehicle]
    assert xs.tolist() == pytest.approx([a.x, (a.x + b.x) / 2, b.x])
    assert ys.tolist() == pytest.approx([a.y, (a.y + b.y) / 2, b.y])
    # the domain's energy: a navigation drains d * rate
    auv = solved.mission.auv(move.vehicle)
    assert move.energy_before is not None and move.energy_after is not None
    drain = solved.mission.distance(move.origin, move.waypoint) * auv.consumption_rate
    assert move.energy_before - move.energy_after == pytest.approx(drain, abs=1e-6)


def test_execution_from_the_simulate_json(solved: Solved) -> None:
    data = json.loads(json.dumps(solved.execution.to_dict(events=True, actions=False)))
    ex = Execution.from_dict(data, "sim.json")
    assert ex.executed_makespan == pytest.approx(solved.execution.executed_makespan, abs=1e-5)
    assert ex.actions == () and ex.traces is None
    full = Execution.from_report(solved.execution)
    assert full.traces is not None and len(full.actions) == len(solved.execution.simulation.actions)


@pytest.mark.parametrize(
    ("change", "field"),
    [
        ({"mission": None}, "mission"),
        ({"planned_makespan": "soon"}, "planned_makespan"),
        ({"executed_makespan": None}, "executed_makespan"),
        ({"replan_log": {"time": 1}}, "replan_log"),
        ({"events": [{"kind": "replan"}]}, "time"),
        (
            {"actions": [{"action": "navigate", "planned_start": 0, "planned_duration": 1}]},
            "action",
        ),
    ],
)
def test_malformed_simulation_is_refused_naming_the_field(
    solved: Solved, change: dict[str, object], field: str
) -> None:
    data = solved.execution.to_dict(events=True, actions=True)
    data.update(change)
    with pytest.raises(CpfleetInputError, match=field) as err:
        Execution.from_dict(data, "sim.json")
    assert "sim.json" in str(err.value)


def test_simulation_of_another_mission_is_refused(solved: Solved) -> None:
    data = solved.execution.to_dict()
    data["mission"] = "problem_3"
    assert solved.result.plan is not None
    with pytest.raises(CpfleetInputError, match="problem_3"):
        build_report(solved.mission, solved.result.plan, simulation=data)


def test_plan_that_does_not_fit_the_mission_is_refused(solved: Solved) -> None:
    plan = TimedPlan(
        (TimedAction(Fraction(0), "rexrov_navigate", ("rexrov9", "wp0", "wp1"), Fraction(5), 3),)
    )
    with pytest.raises(CpfleetInputError, match=r"line 3: .*rexrov9"):
        build_report(solved.mission, plan)
    with pytest.raises(CpfleetInputError, match="no actions"):
        build_report(solved.mission, TimedPlan(()))


def _hide_plotly(monkeypatch: pytest.MonkeyPatch) -> None:
    """Make ``import plotly...`` fail as it does where the report extra is not installed."""
    for name in ("plotly", "plotly.graph_objects", "plotly.io"):
        monkeypatch.setitem(sys.modules, name, None)


def test_missing_plotly_names_the_extra(solved: Solved, monkeypatch: pytest.MonkeyPatch) -> None:
    _hide_plotly(monkeypatch)
    with pytest.raises(MissingExtraError, match=r"cpfleet\[report\]"):
        build_report(solved.mission, solved.result)


# -- the command line ------------------------------------------------------------


def test_cli_report_round_trip(
    solved: Solved, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "report.html"
    assert main(["report", "demo", str(solved.plan_file), "--out", str(out)]) == 0
    page = out.read_text(encoding="utf-8")
    _assert_self_contained(page)
    assert f"{solved.result.makespan:.3f} s" in page
    assert "within the chosen goal allocation" in page  # from the plan file's header
    assert "Plan file header" in page
    assert f"report    written to {out}" in capsys.readouterr().out


def test_cli_simulate_json_and_html(solved: Solved, tmp_path: Path) -> None:
    sim, html_out, out = tmp_path / "sim.json", tmp_path / "sim.html", tmp_path / "r.html"
    args = ["simulate", "demo", str(solved.plan_file), "--current", "0.05,0.02", "--seed", "0"]
    status = main([*args, "--report-out", str(sim), "--report-html", str(html_out), "--quiet"])
    assert status in (0, 1)
    page = html_out.read_text(encoding="utf-8")
    _assert_self_contained(page)
    assert "executed makespan" in page and "not in this report file" not in page
    assert (
        main(
            [
                "report",
                "demo",
                str(solved.plan_file),
                "--simulation",
                str(sim),
                "--out",
                str(out),
                "--quiet",
            ]
        )
        == 0
    )
    page = out.read_text(encoding="utf-8")
    _assert_self_contained(page)
    assert "executed makespan" in page
    assert "not in this report file" in page  # the JSON has no trajectories


def test_cli_solve_report_html(tmp_path: Path) -> None:
    out = tmp_path / "solve.html"
    args = ["solve", "demo", "--time-limit", "1", "--seed", "0", "--quiet"]
    assert main([*args, "--plan-out", str(tmp_path / "p.txt"), "--report-html", str(out)]) == 0
    _assert_self_contained(out.read_text(encoding="utf-8"))


def _error(capsys: pytest.CaptureFixture[str]) -> str:
    err = capsys.readouterr().err
    assert err.startswith("cpfleet: error: ") and "Traceback" not in err
    return err


def test_cli_bad_inputs(solved: Solved, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    plan = str(solved.plan_file)
    missing = tmp_path / "nowhere" / "r.html"
    assert main(["report", "demo", plan, "--out", str(missing)]) == 2
    assert "--out" in _error(capsys) and not missing.exists()
    assert main(["report", "demo", plan, "--out", plan]) == 2
    assert "same file as PLAN" in _error(capsys)
    bad = tmp_path / "bad.json"
    bad.write_text('{"mission": "demo",\n "planned_makespan": }', encoding="utf-8")
    assert (
        main(["report", "demo", plan, "--simulation", str(bad), "--out", str(tmp_path / "x.html")])
        == 2
    )
    assert f"{bad}:2:" in _error(capsys)
    other = tmp_path / "other.json"
    data = solved.execution.to_dict()
    data["mission"] = "problem_3"
    other.write_text(json.dumps(data), encoding="utf-8")
    assert (
        main(
            ["report", "demo", plan, "--simulation", str(other), "--out", str(tmp_path / "y.html")]
        )
        == 2
    )
    assert "problem_3" in _error(capsys)
    stray = tmp_path / "stray.txt"
    stray.write_text("0.000: (rexrov_navigate rexrov9 wp0 wp1) [5.000]\n", encoding="utf-8")
    assert main(["report", "demo", str(stray), "--out", str(tmp_path / "z.html")]) == 2
    assert f"{stray}: line 1: " in _error(capsys)
    assert main(["report", "demo", str(tmp_path), "--out", str(tmp_path / "w.html")]) == 2
    assert "is a directory" in _error(capsys)
    for name in ("x.html", "y.html", "z.html", "w.html"):
        assert not (tmp_path / name).exists()


def test_cli_report_html_outputs_are_checked_before_any_work(
    solved: Solved, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    plan_out = tmp_path / "p.txt"
    nowhere = str(tmp_path / "nodir" / "x.html")
    solve = ["solve", "demo", "--time-limit", "1", "--plan-out", str(plan_out)]
    assert main([*solve, "--report-html", nowhere]) == 2
    assert "--report-html" in _error(capsys) and not plan_out.exists()
    plan = str(solved.plan_file)
    assert main(["simulate", "demo", plan, "--report-html", plan]) == 2
    assert "same file as PLAN" in _error(capsys)
    assert main(["simulate", "demo", plan, "--runs", "2", "--report-html", nowhere]) == 2
    assert "--runs" in _error(capsys)


def test_cli_without_plotly_names_the_extra(
    solved: Solved,
    tmp_path: Path,
    monkeypatch: pytest.MonkeyPatch,
    capsys: pytest.CaptureFixture[str],
) -> None:
    _hide_plotly(monkeypatch)
    out = tmp_path / "r.html"
    assert main(["report", "demo", str(solved.plan_file), "--out", str(out)]) == 2
    assert "pip install 'cpfleet[report]'" in _error(capsys) and not out.exists()
    plan_out = tmp_path / "p.txt"
    solve = ["solve", "demo", "--time-limit", "1", "--plan-out", str(plan_out)]
    assert main([*solve, "--report-html", str(out)]) == 2
    assert "cpfleet[report]" in _error(capsys) and not plan_out.exists()


def test_another_plotly_bundle_of_the_same_version_is_inlined(
    solved: Solved, tmp_path: Path
) -> None:
    import plotly.offline

    version = plotly.offline.get_plotlyjs_version()
    bundle = tmp_path / "plotly-basic.min.js"
    bundle.write_text(f"/**\n* plotly.js (basic - minified) v{version}\n*/\nvar P = 1;\n")
    page = build_report(solved.mission, solved.result, plotly_js=bundle)
    head, body = page.split("</head>", 1)
    assert "var P = 1;" in head and "var P = 1;" not in body
    assert re.search(r"plotly\.js v\d", page) is None  # the full bundle is not there
    assert _EXTERNAL.search(page) is None
    old = tmp_path / "old.js"
    old.write_text("/** plotly.js v1.0.0 */\n")
    with pytest.raises(CpfleetInputError, match=rf"plotly\.js 1\.0\.0, but .* {version}"):
        build_report(solved.mission, solved.result, plotly_js=old)
    other = tmp_path / "other.js"
    other.write_text("console.log('hello');\n")
    with pytest.raises(CpfleetInputError, match=r"not a plotly\.js bundle"):
        build_report(solved.mission, solved.result, plotly_js=other)


def test_replans_are_in_the_gantt_chart_and_listed(solved: Solved) -> None:
    from cpfleet.report.timeline import DISPATCHER_ROW, timeline_figure
    from cpfleet.simulator import execute, heuristic_planner

    plan = solved.result.plan
    assert plan is not None
    when = float(plan.makespan) / 3
    report = execute(solved.mission, plan, replan_at=[when], planner=heuristic_planner)
    assert report.replans, "the requested replan did not happen"
    ex = Execution.from_report(report)
    fig = timeline_figure(solved.mission, plan, plan_legs(solved.mission, plan), execution=ex)
    marks = [t for t in fig.data if t.name == "replans"]
    assert len(marks) == 1 and list(marks[0].y) == [DISPATCHER_ROW] * len(report.replans)
    assert list(marks[0].x) == pytest.approx([r.time for r in report.replans])
    page = build_report(solved.mission, plan, simulation=report)
    assert 'id="replans"' in page and report.replans[0].cause in page


def test_a_replan_its_limit_cut_says_so_in_the_list(solved: Solved) -> None:
    from dataclasses import replace

    from cpfleet.simulator import execute, heuristic_planner

    plan = solved.result.plan
    assert plan is not None
    report = execute(
        solved.mission, plan, replan_at=[float(plan.makespan) / 3], planner=heuristic_planner
    )
    assert report.replans and not report.replans[0].clock_cuts
    page = build_report(solved.mission, plan, simulation=report)
    assert "the time limit cut" not in page
    cut = replace(report, replans=(replace(report.replans[0], clock_cuts=("improve",)),))
    page = build_report(solved.mission, plan, simulation=cut)
    assert "(the time limit cut improve short)" in page
