"""``cpfleet bench paper`` and ``cpfleet bench peers`` from the command line."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pytest

from cpfleet.bench.tables import read_csv
from cpfleet.cli import main
from cpfleet.cli.bench_cmd import parse_axis, parse_current, parse_mission_spec
from cpfleet.exceptions import CpfleetInputError


def test_parse_axis() -> None:
    assert parse_axis("1..3,5") == (1, 2, 3, 5)
    assert parse_axis("2-4") == (2, 3, 4)
    assert parse_axis("7") == (7,)
    for bad in ("3..1", "0", "a", "1,,2"):
        with pytest.raises(CpfleetInputError):
            parse_axis(bad)


def test_parse_mission_spec_and_current() -> None:
    assert parse_mission_spec("problem_2:3") == ("problem_2", 3)
    for bad in ("problem_2", "nope:1", "demo:x", "demo:0"):
        with pytest.raises(CpfleetInputError):
            parse_mission_spec(bad)
    assert parse_current("0.1,-0.2") == (0.1, -0.2)
    for bad in ("0.1", "a,b", "inf,0"):
        with pytest.raises(CpfleetInputError):
            parse_current(bad)


def test_bench_without_a_benchmark_prints_help(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["bench"]) == 2
    assert "paper" in capsys.readouterr().err


@pytest.mark.parametrize(
    "argv",
    [
        ["bench", "paper", "--only", "table9"],
        ["bench", "paper", "--regions", "0"],
        ["bench", "paper", "--time-limit", "0"],
        ["bench", "paper", "--problems", "problem_9"],
        ["bench", "paper", "--current", "1"],
        ["bench", "paper", "--no-ceiling", "--no-deterministic"],
        ["bench", "peers", "--missions", "nope:1"],
        ["bench", "peers", "--peers", "optic"],
        ["bench", "peers", "--published-domain", "/no/such/domain.pddl"],
        ["bench", "peers", "--workers", "0"],
    ],
)
def test_bad_input_exits_2(argv: list[str], capsys: pytest.CaptureFixture[str]) -> None:
    assert main(argv) == 2
    assert capsys.readouterr().err.startswith("cpfleet: error:")


def test_bench_paper_table2_and_fig4(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "paper"
    argv = [
        "bench",
        "paper",
        "--only",
        "table2,fig4",
        "--problems",
        "demo",
        "--robots",
        "1",
        "--time-limit",
        "0.5",
        "--workers",
        "1",
        "--regions",
        "1",
        "--sweep-robots",
        "1",
        "--sweep-time-limit",
        "0.5",
        "--threads",
        "--no-plots",
        "--out",
        str(out),
    ]
    assert main(argv) == 0
    printed = capsys.readouterr().out
    assert "## Table 2" in printed and "## Fig. 4" in printed
    assert len(read_csv(out / "table2.csv")) == 1
    sweep = read_csv(out / "fig4_sweep.csv")
    assert sorted(r["refuelling"] for r in sweep) == ["dynamic", "static"]
    assert not list(out.glob("*.png"))
    # the rerun finds the sweep's points in the CSV
    assert main(argv) == 0
    assert "ran 0, skipped 2" in capsys.readouterr().out
    assert len(read_csv(out / "fig4_sweep.csv")) == 2


def test_bench_peers_runs_or_reports_missing(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "peers"
    argv = [
        "bench",
        "peers",
        "--missions",
        "demo:1",
        "--peers",
        "kairos",
        "--time-limit",
        "0.5",
        "--out",
        str(out),
    ]
    assert main(argv) == 0
    printed = capsys.readouterr().out
    assert "## Failure modes observed" in printed
    rows = read_csv(out / "peers.csv")
    assert [(r["setting"], r["planner"]) for r in rows] == [
        ("alone", "cpfleet"),
        ("alone", "kairos"),
        ("ga+tp", "cpfleet"),
        ("ga+tp", "kairos"),
    ]
    assert all(r["solved"] == "true" for r in rows if r["planner"] == "cpfleet")


def test_bench_paper_without_a_ceiling_solves_every_run_without_one(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    import cpfleet.pipeline

    real = cpfleet.pipeline.solve
    ceilings: list[object] = []

    def spy(*args: Any, **kwargs: Any) -> Any:
        ceilings.append(kwargs.get("ceiling", True))
        return real(*args, **kwargs)

    monkeypatch.setattr(cpfleet.pipeline, "solve", spy)
    out = tmp_path / "paper"
    argv = ["bench", "paper", "--only", "table2", "--problems", "demo", "--robots", "1"]
    argv += ["--time-limit", "0.5", "--workers", "1", "--no-plots", "--no-val"]
    assert main([*argv, "--no-ceiling", "--out", str(out)]) == 0
    assert ceilings == [False, False]  # the dynamic and the static run
    notes = (out / "table2.md").read_text()
    assert "Budget 0.5 s of work (no ceiling) per run" in notes
    assert "no ceiling" in (out / "paper.md").read_text()
    assert [r["ceiling"] for r in read_csv(out / "runs.csv")] == ["false", "false"]
    capsys.readouterr()
    ceilings.clear()
    assert main([*argv, "--out", str(tmp_path / "with")]) == 0
    assert ceilings == [True, True]
    assert "no ceiling" not in (tmp_path / "with" / "table2.md").read_text()
    assert [r["ceiling"] for r in read_csv(tmp_path / "with" / "runs.csv")] == ["true", "true"]
