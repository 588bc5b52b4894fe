"""``cpfleet simulate``."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from sim_fixtures import SMALL_PLAN, small_mission_factory

from cpfleet.cli import main
from cpfleet.jsonio import write_mission


@pytest.fixture
def files(tmp_path: Path) -> tuple[Path, Path]:
    mission = tmp_path / "small.json"
    write_mission(small_mission_factory(), mission)
    plan = tmp_path / "plan.txt"
    plan.write_text(SMALL_PLAN, encoding="utf-8")
    return mission, plan


def test_simulate_writes_the_report(
    files: tuple[Path, Path], tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    mission, plan = files
    out = tmp_path / "report.json"
    status = main(["simulate", str(mission), str(plan), "--report-out", str(out)])
    assert status == 0
    data = json.loads(out.read_text(encoding="utf-8"))
    assert data["planned_makespan"] == pytest.approx(1061.863)
    assert data["executed_makespan"] == pytest.approx(1061.863, abs=0.5)
    assert data["replans"] == 0
    assert data["goals_achieved"] == 3 and data["goals_lost"] == 0
    assert data["min_energy_margin"] == pytest.approx(22.5335 - 10.0, abs=1e-3)
    assert "executed 1061.9 s" in capsys.readouterr().out


def test_simulate_reports_a_failure(files: tuple[Path, Path], tmp_path: Path) -> None:
    mission, plan = files
    out = tmp_path / "report.json"
    status = main(
        [
            "simulate",
            str(mission),
            str(plan),
            "--fault",
            "battery:rexrov1:8",
            "--current",
            "0.05,0",
            "--report-out",
            str(out),
            "--quiet",
        ]
    )
    assert status == 1
    data = json.loads(out.read_text(encoding="utf-8"))
    assert data["goals_lost"] > 0
    assert any(e["kind"] == "energy_depleted" for e in data["events"])
    assert data["faults"] == ["battery:rexrov1:8@0"]
    assert data["current"] == [0.05, 0.0]


def test_simulate_with_replanning_and_plots(files: tuple[Path, Path], tmp_path: Path) -> None:
    mission, plan = files
    out = tmp_path / "report.json"
    plots = tmp_path / "plots"
    status = main(
        [
            "simulate",
            str(mission),
            str(plan),
            "--replan",
            "--time-limit",
            "0.5",
            "--fault",
            "delay:rexrov_take_image:10",
            "--report-out",
            str(out),
            "--plot-out",
            str(plots),
            "--quiet",
        ]
    )
    assert status == 0
    data = json.loads(out.read_text(encoding="utf-8"))
    assert data["replans"] >= 1 and data["goals_lost"] == 0
    names = sorted(p.name for p in plots.iterdir())
    assert names == [
        "small_energy.png",
        "small_execution.png",
        "small_gantt.png",
        "small_map.png",
        "small_storage.png",
    ]


@pytest.mark.parametrize(
    ("extra", "message"),
    [
        (["--fault", "battery:nobody:2"], "unknown vehicle"),
        (["--fault", "wobble"], "fault"),
        (["--current", "1"], "current"),
        (["--time-limit", "0"], "time-limit"),
        (["--step", "-1"], "step"),
    ],
)
def test_bad_input_exits_2_with_one_line(
    files: tuple[Path, Path], capsys: pytest.CaptureFixture[str], extra: list[str], message: str
) -> None:
    mission, plan = files
    assert main(["simulate", str(mission), str(plan), *extra]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("cpfleet: error:") and message in err[0]


def test_bad_files_exit_2(
    files: tuple[Path, Path], tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    mission, _plan = files
    assert main(["simulate", str(mission), str(tmp_path / "none.txt")]) == 2
    bad = tmp_path / "bad.txt"
    bad.write_text("0.000: (rexrov_navigate rexrov1 wp0 wp77) [1.0]\n", encoding="utf-8")
    assert main(["simulate", str(mission), str(bad)]) == 2
    assert "wp77" in capsys.readouterr().err
    empty = tmp_path / "empty.txt"
    empty.write_text("; nothing\n", encoding="utf-8")
    assert main(["simulate", str(mission), str(empty)]) == 2
