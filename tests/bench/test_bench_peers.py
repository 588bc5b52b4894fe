"""Peers: output conversion, process handling, checking every plan, the race table.

A stand-in for Kairos (a script with Kairos's command line and output files)
tests the runner without the real planner; the real Kairos and LPG-td run on
a tiny problem when they are installed and are skipped otherwise.
"""

from __future__ import annotations

import stat
import sys
from fractions import Fraction
from pathlib import Path

import pytest

from cpfleet.bench import peers as peers_module
from cpfleet.bench.peers import (
    KairosPeer,
    LpgPeer,
    PeerRun,
    RaceConfig,
    convert_lpg_plan,
    make_peers,
    race,
    run_peer_checked,
)
from cpfleet.bench.runs import CpfleetRun, problem_text
from cpfleet.currents import current_aware_mission
from cpfleet.exceptions import PlanFormatError
from cpfleet.mission import Mission
from cpfleet.pddl.problem_reader import read_problem
from cpfleet.plan.timed_plan import TimedAction, TimedPlan
from cpfleet.resources import domain_path

LPG_SOL = """
; Version LPG-td-1.4
; Seed 0
; Time 9.96
; MakeSpan 27400.19


0.0002:   (REXROV_NAVIGATE REXROV1 WP1 WP12) [3287.5283])
3287.5288:   (REXROV_EXPLORE_OB REXROV1 WP12 OB_4) [304.4848])
0.0002:   (ASV_WAMV_NAVIGATE WAMV1 WP0 WP7) [871.2660])
"""


def test_convert_lpg_plan_keeps_lpg_numbers() -> None:
    plan = convert_lpg_plan(LPG_SOL)
    assert [a.name for a in plan] == ["rexrov_navigate", "asv_wamv_navigate", "rexrov_explore_ob"]
    first = plan[0]
    assert first.args == ("rexrov1", "wp1", "wp12")
    assert first.start == Fraction("0.0002") and first.duration == Fraction("3287.5283")
    assert plan.makespan == Fraction("3287.5288") + Fraction("304.4848")


def test_convert_lpg_plan_reads_the_stdout_bracket_too() -> None:
    plan = convert_lpg_plan(" 15535.7139: (REXROV_UNDOCK REXROV1 WP6) [D:10.00; C:0.10]\n")
    assert plan[0].duration == 10 and plan[0].name == "rexrov_undock"


def test_convert_lpg_plan_rejects_other_lines() -> None:
    with pytest.raises(PlanFormatError, match="not an LPG plan line"):
        convert_lpg_plan("0.0: (A B) [1.0])\nSolution number: 1\n")


def test_make_peers_names() -> None:
    assert [p.name for p in make_peers()] == ["kairos", "lpg"]
    with pytest.raises(ValueError, match="unknown peer"):
        make_peers(["optic"])


def _fake_kairos(
    folder: Path, plans: list[str], *, sleep: float = 0.0, code: int = 0
) -> KairosPeer:
    """A program with Kairos's interface that writes ``plans`` as FILE.1, FILE.2, ...

    After its ``sleep`` it writes ``folder/finished``: a program killed before never does.
    """
    sources = []
    for i, text in enumerate(plans, start=1):
        src = folder / f"source_{i}.txt"
        src.write_text(text, encoding="utf-8")
        sources.append(str(src))
    script = folder / "fake-kairos"
    script.write_text(
        f"#!{sys.executable}\n"
        "import shutil, sys, time\n"
        "args = sys.argv[1:]\n"
        "assert args[0] == 'solve' and '--timeout' in args and '-v' in args\n"
        "out = args[args.index('--output') + 1]\n"
        f"for i, src in enumerate({sources!r}):\n"
        "    shutil.copy(src, f'{out}.{i + 1}')\n"
        "    print(f'[   {0.1 * (i + 1):.3f}s] [search] plan {i} with 3 actions, cost 1',"
        " file=sys.stderr)\n"
        f"time.sleep({sleep})\n"
        f"open({str(folder / 'finished')!r}, 'w').close()\n"
        f"sys.exit({code})\n",
        encoding="utf-8",
    )
    script.chmod(script.stat().st_mode | stat.S_IXUSR)
    return KairosPeer(program=script)


def _broken(plan: TimedPlan) -> TimedPlan:
    first, *rest = plan.actions
    return TimedPlan((TimedAction(first.start, first.name, first.args, first.duration / 2), *rest))


@pytest.fixture
def problem_file(tmp_path: Path, tiny_mission: Mission) -> Path:
    path = tmp_path / "tiny.pddl"
    path.write_text(problem_text(tiny_mission), encoding="utf-8")
    return path


def _run(
    peer: KairosPeer | LpgPeer, problem: Path, workdir: Path, budget: float, anytime: bool = True
) -> PeerRun:
    return run_peer_checked(
        peer, domain_path(), problem, time_limit=budget, workdir=workdir, anytime=anytime
    )


def test_every_plan_is_checked_and_the_valid_one_counts(
    tmp_path: Path, problem_file: Path, tiny_run: CpfleetRun
) -> None:
    good = tiny_run.result.plan
    assert good is not None
    peer = _fake_kairos(tmp_path, [good.to_text(3), _broken(good).to_text(3)])
    run = _run(peer, problem_file, tmp_path / "run", 5.0)
    assert run.outcome == "solved" and not run.killed
    assert [p.index for p in run.plans] == [1, 2]
    assert [p.seconds for p in run.plans] == [0.1, 0.2]
    assert all(p.verdict is not None for p in run.plans)
    assert run.plans[0].accepted and not run.plans[1].accepted
    assert run.solved and run.status == "solved"
    assert run.first_plan_s == 0.1
    assert run.best_makespan == pytest.approx(float(good.rounded(3).makespan))


def test_rejected_plans_count_as_unsolved(
    tmp_path: Path, problem_file: Path, tiny_run: CpfleetRun
) -> None:
    assert tiny_run.result.plan is not None
    peer = _fake_kairos(tmp_path, [_broken(tiny_run.result.plan).to_text(3)])
    run = _run(peer, problem_file, tmp_path / "run", 5.0)
    (only,) = run.plans
    assert only.verdict is not None and only.verdict.checker_valid is False
    assert only.verdict.val_valid is False
    assert not run.solved and run.status == "invalid plans"
    assert run.first_plan_s is None and run.best_makespan is None


def test_unreadable_plan_is_a_parse_error(tmp_path: Path, problem_file: Path) -> None:
    run = _run(_fake_kairos(tmp_path, ["this is not a plan\n"]), problem_file, tmp_path / "r", 5)
    assert run.status == "parse error"
    assert "expected 'TIME" in run.plans[0].parse_error


def test_exit_code_meaning_without_plans(tmp_path: Path, problem_file: Path) -> None:
    run = _run(_fake_kairos(tmp_path, [], code=11), problem_file, tmp_path / "r", 5)
    assert run.returncode == 11 and run.outcome == "timeout" and run.status == "timeout"
    assert (tmp_path / "finished").exists()  # a peer that ran to its end


def test_overrunning_peer_is_killed(
    tmp_path: Path, problem_file: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setattr(peers_module, "GRACE_SECONDS", 0.2)
    run = _run(_fake_kairos(tmp_path, [], sleep=30), problem_file, tmp_path / "r", 0.3)
    assert run.killed and run.returncode is None
    assert not (tmp_path / "finished").exists()  # killed during its 30 s sleep
    assert run.status == "killed"


def test_race_table_with_a_fake_and_a_missing_peer(
    tmp_path: Path, tiny_mission: Mission, tiny_run: CpfleetRun
) -> None:
    good = tiny_run.result.plan
    assert good is not None
    fake = _fake_kairos(tmp_path, [_broken(good).to_text(3)])
    missing = LpgPeer(program=tmp_path / "no-such-lpg")
    config = RaceConfig(time_limit=0.5, workers=1, use_val=True)
    lines: list[str] = []
    report = race(
        config,
        tmp_path / "out",
        peers=[fake, missing],
        missions=[tiny_mission],
        progress=lines.append,
    )
    rows = report.table.rows
    assert [(r["setting"], r["planner"]) for r in rows] == [
        ("alone", "cpfleet"),
        ("alone", "kairos"),
        ("alone", "lpg"),
        ("ga+tp", "cpfleet"),
        ("ga+tp", "kairos"),
        ("ga+tp", "lpg"),
    ]
    cp = [r for r in rows if r["planner"] == "cpfleet"]
    assert all(r["solved"] for r in cp)
    assert all(r["makespan_ratio"] == 1.0 for r in cp)
    kairos = [r for r in rows if r["planner"] == "kairos"]
    assert all(r["status"] == "invalid plans" and r["rejected"] == 1 for r in kairos)
    assert all(r["makespan_ratio"] is None for r in kairos)
    assert all(r["status"] == "not installed" for r in rows if r["planner"] == "lpg")
    assert report.not_installed == ["lpg"]
    assert len(lines) == 4  # cpfleet and the fake, per setting
    gatp = (tmp_path / "out" / "problems" / "cpfleet" / "tiny_a1_gatp.pddl").read_text()
    assert "(rexrov_can_act rexrov1" in gatp
    md = report.markdown.read_text()
    assert "## Failure modes observed" in md
    assert "**lpg**: not installed" in md
    assert "**kairos**: 0/2 runs solved; 2 plan(s) written, 2 rejected (checker: duration x2)" in md
    assert (tmp_path / "out" / "peers.csv").is_file()
    assert (tmp_path / "out" / "plans" / "cpfleet" / "tiny_a1_alone" / "cpfleet.plan.txt").is_file()


@pytest.mark.parametrize("peer", [KairosPeer(), LpgPeer()], ids=["kairos", "lpg"])
def test_real_peer_plans_are_checked(
    peer: KairosPeer | LpgPeer, tmp_path: Path, problem_file: Path
) -> None:
    if not peer.available():
        pytest.skip(f"{peer.name} is not installed")
    run = _run(peer, problem_file, tmp_path / peer.name, 5.0, anytime=False)
    assert not run.killed, run.log_tail
    assert run.plans, f"{peer.name} wrote no plan: {run.outcome}\n{run.log_tail}"
    for p in run.plans:
        assert p.parse_error == "", p.parse_error
        assert p.verdict is not None
        assert p.accepted == (p.verdict.checker_valid is True and p.verdict.val_valid is not False)
        if not p.accepted:
            assert p.verdict.reason
    assert run.solved == any(p.accepted for p in run.plans)
    assert run.status == ("solved" if run.solved else "invalid plans")


def test_race_on_the_published_domain(
    tmp_path: Path, tiny_mission: Mission, reference_dir: Path
) -> None:
    config = RaceConfig(time_limit=0.5, published_domain=reference_dir / "icaps2019_domain.pddl")
    report = race(config, tmp_path, peers=[], missions=[tiny_mission])
    rows = report.table.rows
    assert [(r["domain"], r["setting"]) for r in rows] == [
        ("cpfleet", "alone"),
        ("cpfleet", "ga+tp"),
        ("icaps2019", "alone"),
        ("icaps2019", "ga+tp"),
    ]
    assert all(r["solved"] for r in rows), [r["reason"] for r in rows]
    text = (tmp_path / "problems" / "icaps2019" / "tiny_a1_alone.pddl").read_text()
    assert "(:domain domain_surface_auvs)" in text


def test_kairos_epsilon_is_passed_on(tmp_path: Path, problem_file: Path) -> None:
    fake = _fake_kairos(tmp_path, [])
    peer = KairosPeer(program=fake.executable(), epsilon=0.0011)
    run = _run(peer, problem_file, tmp_path / "r", 5)
    assert run.command[-2:] == ["--epsilon", "0.0011"]
    assert "--epsilon" not in _run(fake, problem_file, tmp_path / "s", 5).command
    (kairos, _lpg) = make_peers(kairos_epsilon=0.002)
    assert isinstance(kairos, KairosPeer) and kairos.epsilon == 0.002


class _BrokenPeer(LpgPeer):
    """A peer whose process cannot be started."""

    name = "broken"

    def executable(self) -> Path | None:
        return Path("/bin/true")

    def run(self, domain: Path, problem: Path, **kwargs: object) -> PeerRun:
        raise OSError("cannot start")


def test_a_peer_that_cannot_start_is_an_error_row(tmp_path: Path, tiny_mission: Mission) -> None:
    config = RaceConfig(time_limit=0.3, settings=("alone",), use_val=False)
    report = race(config, tmp_path, peers=[_BrokenPeer()], missions=[tiny_mission])
    cp, broken = report.table.rows
    assert cp["planner"] == "cpfleet"
    assert broken["planner"] == "broken" and broken["status"] == "error"
    assert broken["reason"] == "OSError: cannot start"


def test_race_in_a_current_writes_current_aware_problems(
    tmp_path: Path, tiny_mission: Mission
) -> None:
    current = (0.15, 0.1)
    config = RaceConfig(time_limit=0.5, workers=1, current=current)
    report = race(config, tmp_path, peers=[], missions=[tiny_mission])
    rows = report.table.rows
    assert [r["setting"] for r in rows] == ["alone", "ga+tp"]
    assert all(r["solved"] for r in rows), [r["reason"] for r in rows]
    # the problem the planners got carries the water distances, one way and the other
    problem = read_problem(tmp_path / "problems" / "cpfleet" / "tiny_a1_alone.pddl")
    aware = current_aware_mission(tiny_mission, current)
    a, b = (
        "wp0",
        next(w for w in aware.waypoint_names if w != "wp0" and aware.has_distance("wp0", w)),
    )
    assert problem.distance(a, b) == pytest.approx(aware.distance(a, b), abs=1e-3)
    assert problem.distance(a, b) != pytest.approx(tiny_mission.distance(a, b), abs=1e-3)
    assert "current-aware for uniform current (0.15, 0.1) m/s" in report.markdown.read_text()


def test_bench_peers_takes_one_current(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    from cpfleet.cli import main

    field = tmp_path / "field.csv"
    field.write_text("x,y,u,v\n0,0,0.1,0\n", encoding="utf-8")
    args = ["bench", "peers", "--out", str(tmp_path), "--current", "-0.1,0"]
    assert main([*args, "--current-field", str(field)]) == 2
    assert "give --current or --current-field, not both" in capsys.readouterr().err
    assert main(["bench", "peers", "--out", str(tmp_path), "--current", "0.1"]) == 2
    assert "expected a current U,V" in capsys.readouterr().err
