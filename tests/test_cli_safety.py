"""The command line never destroys a user's file, checks its inputs and outputs
before solving, writes atomically, stops on a signal and survives closed pipes.

Regression tests, one per defect: an output path equal to an input or to
another output (symbolic links included), outputs that cannot be written, a
bad ``--domain``, stale plan files after a failed solve, half-written files,
Ctrl-C and SIGTERM, closed pipes and warnings in Python's raw format.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from cpfleet.cli import main
from cpfleet.exceptions import CpfleetInputError
from cpfleet.files import (
    atomic_output,
    check_distinct_paths,
    check_output_folder,
    check_output_path,
    write_text_atomic,
)
from cpfleet.jsonio import write_mission
from cpfleet.mission import AUV
from cpfleet.resources import domain_path
from cpfleet.scenarios import load_preset

FAST = ["--time-limit", "2", "--workers", "1", "--quiet"]


@pytest.fixture
def no_solve(monkeypatch: pytest.MonkeyPatch) -> None:
    """Fail the test if the command gets as far as solving."""

    def refuse(*args: object, **kwargs: object) -> None:
        raise AssertionError("the command solved before checking its inputs and outputs")

    import cpfleet.pipeline  # noqa: F401

    monkeypatch.setattr(sys.modules["cpfleet.pipeline"], "solve", refuse)


def _one_error_line(err: str) -> str:
    lines = [line for line in err.splitlines() if line.strip()]
    assert len(lines) == 1, err
    assert lines[0].startswith("cpfleet: error: "), err
    assert "Traceback" not in err
    return lines[0]


def _mission_file(tmp_path: Path) -> Path:
    path = tmp_path / "x.json"
    write_mission(load_preset("demo"), path)
    return path


# -- no output may overwrite an input or another output ------------------------


def test_plan_out_equal_to_the_mission_is_refused(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], no_solve: None
) -> None:
    mission = _mission_file(tmp_path)
    before = mission.read_bytes()
    assert main(["solve", str(mission), "--plan-out", str(mission), *FAST]) == 2
    line = _one_error_line(capsys.readouterr().err)
    assert "--plan-out" in line and "MISSION" in line
    assert mission.read_bytes() == before


def test_problem_out_equal_to_the_domain_is_refused(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], no_solve: None
) -> None:
    domain = tmp_path / "dom.pddl"
    domain.write_text(domain_path().read_text(encoding="utf-8"), encoding="utf-8")
    before = domain.read_bytes()
    code = main(["solve", "--domain", str(domain), "--problem-out", str(domain), *FAST])
    assert code == 2
    assert "--domain" in _one_error_line(capsys.readouterr().err)
    assert domain.read_bytes() == before


def test_two_outputs_on_one_file_are_refused(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], no_solve: None
) -> None:
    out = tmp_path / "s.out"
    assert main(["solve", "--plan-out", str(out), "--report-out", str(out), *FAST]) == 2
    line = _one_error_line(capsys.readouterr().err)
    assert "--report-out" in line and "--plan-out" in line
    assert not out.exists()


def test_an_output_through_a_symlink_to_an_input_is_refused(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], no_solve: None
) -> None:
    mission = _mission_file(tmp_path)
    link = tmp_path / "link.json"
    link.symlink_to(mission)
    before = mission.read_bytes()
    assert main(["solve", str(mission), "--report-out", str(link), *FAST]) == 2
    _one_error_line(capsys.readouterr().err)
    assert mission.read_bytes() == before


def test_hard_links_count_as_the_same_file(tmp_path: Path) -> None:
    a = tmp_path / "a.txt"
    a.write_text("x", encoding="utf-8")
    b = tmp_path / "b.txt"
    os.link(a, b)
    with pytest.raises(CpfleetInputError, match="same file"):
        check_distinct_paths({"PLAN": a}, {"--report-out": b})
    # two inputs may be the same file; '-' and None are not files
    check_distinct_paths({"A": a, "B": b}, {"--plan-out": "-", "--x": None})


# -- every output location is checked before solving ---------------------------


@pytest.mark.parametrize(
    ("option", "value", "words"),
    [
        ("--plan-out", "", "empty"),
        ("--plan-out", "{tmp}/nodir/p.txt", "does not exist"),
        ("--plan-out", "{tmp}", "is a directory"),
        ("--plan-out", "{tmp}/afile.txt/p.txt", "is not a folder"),
        ("--report-out", "{tmp}/nodir/r.json", "does not exist"),
        ("--problem-out", "{tmp}", "is a directory"),
        ("--plot-out", "{tmp}/afile.txt", "is a file, not a folder"),
    ],
)
def test_unusable_outputs_are_refused_before_solving(
    tmp_path: Path,
    capsys: pytest.CaptureFixture[str],
    no_solve: None,
    option: str,
    value: str,
    words: str,
) -> None:
    (tmp_path / "afile.txt").write_text("keep", encoding="utf-8")
    argv = ["solve", option, value.format(tmp=tmp_path), *FAST]
    if option != "--plan-out":
        argv += ["--plan-out", str(tmp_path / "plan.txt")]
    assert main(argv) == 2
    line = _one_error_line(capsys.readouterr().err)
    assert option in line and words in line
    assert (tmp_path / "afile.txt").read_text(encoding="utf-8") == "keep"


def test_simulate_checks_its_outputs_before_simulating(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    def refuse(*args: object, **kwargs: object) -> None:
        raise AssertionError("simulated before checking the outputs")

    monkeypatch.setattr("cpfleet.simulator.execute", refuse)
    plan = tmp_path / "plan.txt"
    plan.write_text("0.000: (rexrov_navigate rexrov1 wp1 wp2) [10.000]\n", encoding="utf-8")
    for option, value in (
        ("--report-out", str(tmp_path / "nodir" / "r.json")),
        ("--plot-out", str(plan)),
        ("--report-out", str(plan)),
    ):
        assert main(["simulate", "demo", str(plan), option, value, "--quiet"]) == 2
        _one_error_line(capsys.readouterr().err)


@pytest.mark.parametrize("kind", ["missing", "binary", "truncated", "other-domain", "folder"])
def test_a_bad_domain_is_refused_before_solving(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], no_solve: None, kind: str
) -> None:
    domain = tmp_path / "d.pddl"
    text = domain_path().read_text(encoding="utf-8")
    if kind == "binary":
        domain.write_bytes(bytes(range(256)) * 4)
    elif kind == "truncated":
        domain.write_text(text[: text.index("(:durative-action") + 400], encoding="utf-8")
    elif kind == "other-domain":
        domain.write_text(
            "(define (domain blocks) (:requirements :strips) (:predicates (on ?x ?y))\n"
            "  (:action stack :parameters (?x ?y) :precondition (on ?x ?y) :effect (on ?y ?x)))\n",
            encoding="utf-8",
        )
    elif kind == "folder":
        domain = tmp_path
    assert main(["solve", "--domain", str(domain), "--plan-out", str(tmp_path / "p"), *FAST]) == 2
    line = _one_error_line(capsys.readouterr().err)
    assert str(domain) in line or domain.name in line


# -- atomic writes ---------------------------------------------------------------


def test_a_failed_write_leaves_the_old_file(tmp_path: Path) -> None:
    target = tmp_path / "plan.txt"
    target.write_text("old plan\n", encoding="utf-8")
    with pytest.raises(KeyboardInterrupt), atomic_output(target) as tmp:
        tmp.write_text("half a pl", encoding="utf-8")
        raise KeyboardInterrupt
    assert target.read_text(encoding="utf-8") == "old plan\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["plan.txt"]


def test_atomic_writes_keep_mode_and_symlinks(tmp_path: Path) -> None:
    target = tmp_path / "plan.txt"
    target.write_text("old\n", encoding="utf-8")
    target.chmod(0o640)
    link = tmp_path / "current.txt"
    link.symlink_to(target)
    write_text_atomic(link, "new\n")
    assert link.is_symlink() and target.read_text(encoding="utf-8") == "new\n"
    assert target.stat().st_mode & 0o777 == 0o640
    fresh = tmp_path / "fresh.txt"
    write_text_atomic(fresh, "x")
    mask = os.umask(0)
    os.umask(mask)
    assert fresh.stat().st_mode & 0o777 == 0o666 & ~mask


def test_output_checks_return_resolved_paths(tmp_path: Path) -> None:
    assert check_output_path(tmp_path / "a" / ".." / "p.txt", "--x") == tmp_path / "p.txt"
    assert check_output_folder(tmp_path / "new" / "deeper", "--plot-out") == (
        tmp_path / "new" / "deeper"
    )


# -- a failed solve leaves an old plan file alone, and says so ---------------------


def test_no_plan_leaves_the_old_plan_file_unchanged(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    demo = load_preset("demo")
    mission = demo.replace(auvs=tuple(AUV(a.name, a.start) for a in demo.auvs))  # no sensors
    path = tmp_path / "m.json"
    write_mission(mission, path)
    plan = tmp_path / "plan.txt"
    plan.write_text("; an old plan\n", encoding="utf-8")
    report = tmp_path / "r.json"
    code = main(["solve", str(path), "--plan-out", str(plan), "--report-out", str(report), *FAST])
    assert code == 1
    assert plan.read_text(encoding="utf-8") == "; an old plan\n"
    err = capsys.readouterr().err
    assert f"cpfleet: no plan: {plan} left unchanged" in err
    data = json.loads(report.read_text(encoding="utf-8"))
    assert data["plan_written"] is False and data["plan_file"] is None
    assert data["status"] == "infeasible"


def test_a_written_plan_is_recorded_in_the_report(tmp_path: Path) -> None:
    plan, report = tmp_path / "plan.txt", tmp_path / "r.json"
    assert main(["solve", "--plan-out", str(plan), "--report-out", str(report), *FAST]) == 0
    data = json.loads(report.read_text(encoding="utf-8"))
    assert data["plan_written"] is True and data["plan_file"] == str(plan)


# -- warnings are one line ---------------------------------------------------------


def test_warnings_print_as_one_line(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    import warnings

    from cpfleet.exceptions import IgnoredInputWarning

    def warn_then_fail(args: object) -> int:
        warnings.warn("p.pddl:8: object 'heron1' is ignored", IgnoredInputWarning, stacklevel=1)
        return 0

    from cpfleet.cli import build_parser

    parser = build_parser()
    args = parser.parse_args(["list"])
    args.func = warn_then_fail
    from cpfleet import cli

    original = cli.build_parser

    class _Parser:
        def parse_args(self, argv: object) -> object:
            return args

    cli.build_parser = lambda: _Parser()  # type: ignore[assignment,return-value]
    try:
        assert main(["list"]) == 0
    finally:
        cli.build_parser = original
    err = capsys.readouterr().err
    assert err == "cpfleet: warning: p.pddl:8: object 'heron1' is ignored\n"


# -- closed pipes and signals, in real processes -----------------------------------


def _cpfleet(*args: str) -> list[str]:
    return [sys.executable, "-m", "cpfleet", *args]


@pytest.mark.parametrize(
    "command",
    [
        ["list"],
        ["generate", "--problem", "6", "--robots", "3", "--format", "pddl", "--out", "-"],
    ],
)
def test_a_closed_pipe_ends_quietly_with_the_normal_status(command: list[str]) -> None:
    proc = subprocess.Popen(_cpfleet(*command), stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    assert proc.stdout is not None and proc.stderr is not None
    proc.stdout.close()  # the reader is gone before the command writes
    err = proc.stderr.read().decode()
    assert proc.wait(timeout=120) == 0, err
    assert err == "", err


def test_check_on_a_closed_pipe_keeps_its_verdict(tmp_path: Path) -> None:
    plan, problem = tmp_path / "plan.txt", tmp_path / "p.pddl"
    assert main(["solve", "--plan-out", str(plan), "--problem-out", str(problem), *FAST]) == 0
    proc = subprocess.Popen(
        _cpfleet("check", str(domain_path()), str(problem), str(plan)),
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
    )
    assert proc.stdout is not None and proc.stderr is not None
    proc.stdout.close()
    err = proc.stderr.read().decode()
    assert proc.wait(timeout=120) == 0, err
    assert err == ""


def _wait_for_plan(proc: subprocess.Popen[bytes]) -> str:
    """Read the progress lines until the first plan is reported."""
    assert proc.stderr is not None
    seen = ""
    for raw in proc.stderr:
        line = raw.decode()
        seen += line
        if "makespan" in line and "makespan -" not in line:
            return seen
    raise AssertionError(f"no plan reported before the process ended:\n{seen}")


@pytest.mark.parametrize("signum", [signal.SIGINT, signal.SIGTERM])
def test_a_signal_stops_the_search_and_writes_the_best_plan(tmp_path: Path, signum: int) -> None:
    plan, report = tmp_path / "plan.txt", tmp_path / "r.json"
    proc = subprocess.Popen(
        _cpfleet(
            "solve",
            "problem_3",
            "--robots",
            "1",
            "--time-limit",
            "60",
            "--workers",
            "1",
            "--plan-out",
            str(plan),
            "--report-out",
            str(report),
        ),
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
    )
    seen = _wait_for_plan(proc)
    proc.send_signal(signum)
    _out, err = proc.communicate(timeout=60)
    err = seen + err.decode()
    assert proc.returncode == 130, err
    assert "Traceback" not in err
    data = json.loads(report.read_text(encoding="utf-8"))
    assert data["status"] == "interrupted"
    assert data["plan_written"] is True and data["plan_valid"] is True
    assert "status interrupted" in plan.read_text(encoding="utf-8")


def test_ctrl_c_during_start_up_prints_no_traceback() -> None:
    proc = subprocess.Popen(
        _cpfleet("solve", "--time-limit", "30", "--plan-out", "-"),
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
    )
    time.sleep(0.3)  # while the interpreter imports cpfleet
    proc.send_signal(signal.SIGINT)
    _out, err = proc.communicate(timeout=60)
    assert proc.returncode in (130, -signal.SIGINT), err
    assert b"Traceback" not in err


@pytest.mark.skipif(not Path("/proc/self").is_dir(), reason="needs /proc (Linux)")
@pytest.mark.parametrize(
    "argv",
    [
        ["solve", "--report-out", "/proc/cpfleet-report.json", "--plan-out", "{tmp}/p.txt"],
        ["solve", "--plot-out", "/proc/cpfleet-plots", "--plan-out", "{tmp}/p.txt"],
        ["simulate", "demo", "{tmp}/plan.txt", "--report-out", "/proc/cpfleet-r.json"],
        ["simulate", "demo", "{tmp}/plan.txt", "--plot-out", "/proc/cpfleet-plots"],
        ["generate", "--out", "/proc/cpfleet-mission.json"],
    ],
)
def test_a_folder_nobody_may_write_is_refused_before_the_work(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], no_solve: None, argv: list[str]
) -> None:
    # /proc refuses new files even to root, whose permission bits say "writable"
    (tmp_path / "plan.txt").write_text(
        "0.000: (rexrov_navigate rexrov1 wp1 wp2) [10.000]\n", encoding="utf-8"
    )
    args = [a.format(tmp=tmp_path) for a in argv]
    if args[0] != "generate":
        args.append("--quiet")
    assert main(args) == 2
    line = _one_error_line(capsys.readouterr().err)
    assert "/proc" in line and "not writable" in line


def test_ctrl_c_inside_an_extension_module_import_exits_130(
    monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    # a C extension's init turns the KeyboardInterrupt into "initialization failed"
    import cpfleet.cli as cli

    def interrupted_import(argv: object) -> int:
        try:
            os.kill(os.getpid(), signal.SIGINT)
            time.sleep(1.0)
        except KeyboardInterrupt:
            raise ImportError("initialization failed") from None
        raise AssertionError("no SIGINT")

    monkeypatch.setattr(cli, "_run", interrupted_import)
    assert cli.main(["list"]) == 130
    assert "interrupted" in capsys.readouterr().err
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler
