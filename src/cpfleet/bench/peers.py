"""Other temporal planners on cpfleet's PDDL: runners, output converters, the race.

Peers
-----
:class:`KairosPeer`
    The ``kairos`` command (package ``kairos-planner``), anytime by default:
    ``kairos solve DOMAIN PROBLEM --timeout S --output FILE`` writes its plans
    to ``FILE.1``, ``FILE.2``, ... in the PDDL2.1 timed-plan format; with
    ``-v`` it logs when each plan was found (``[  11.554s] [search] plan 0
    with 52 actions``), which gives the time of each plan.
:class:`LpgPeer`
    LPG-td's binary as shipped by the ``up_lpg`` package, run directly:
    ``lpg -o DOMAIN -f PROBLEM -n N -out BASE -cputime S`` writes solution
    ``i`` to ``BASE_i.SOL``, whose header has the time it took (``; Time
    9.96``).  Its plan lines carry upper-case names and a stray closing
    parenthesis (``0.0002:   (REXROV_NAVIGATE REXROV1 WP1 WP12) [3287.5283])``);
    :func:`convert_lpg_plan` turns them into the timed-plan format, changing
    nothing else (times and durations are kept as LPG printed them).

A peer that is not installed is reported as such, never run.

The race
--------
:func:`race` writes each mission's problem in two settings (the planner
alone: ``rexrov_can_act`` everywhere; the paper's GA+TP: ``rexrov_can_act``
facts from cpfleet's goal allocation), solves it with cpfleet (``joint``
mode alone, ``ga`` mode for GA+TP) and runs every peer with the same budget
on the same files.  Every plan, cpfleet's and the peers', is checked by
cpfleet's checker and by VAL; a plan either rejects counts as unsolved.
With a sea current (:attr:`RaceConfig.current`) every mission is first made
current-aware (:func:`cpfleet.currents.current_aware_mission`): its problem
files carry the direction-dependent water distances, so every planner plans
for the same current.
"""

from __future__ import annotations

import contextlib
import importlib.util
import math
import os
import re
import shutil
import signal
import subprocess
import sys
import time
from abc import ABC, abstractmethod
from collections import Counter
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from fractions import Fraction
from pathlib import Path
from typing import Any, Literal

from cpfleet.bench.runs import Verdict, verify_plan
from cpfleet.bench.tables import Row, Table
from cpfleet.exceptions import MissionError, PlanFormatError
from cpfleet.mission import Mission
from cpfleet.plan.timed_plan import TimedAction, TimedPlan, parse_plan
from cpfleet.result import Result

__all__ = [
    "PEER_NAMES",
    "PEER_TABLE_COLUMNS",
    "KairosPeer",
    "LpgPeer",
    "Peer",
    "PeerPlan",
    "PeerRun",
    "RaceConfig",
    "RaceReport",
    "convert_lpg_plan",
    "make_peers",
    "race",
    "run_peer_checked",
]

#: Peers the race knows, by name.
PEER_NAMES: tuple[str, ...] = ("kairos", "lpg")

Setting = Literal["alone", "ga+tp"]
SETTINGS: tuple[Setting, ...] = ("alone", "ga+tp")

#: Extra wall-clock seconds a peer gets past its budget before it is killed.
GRACE_SECONDS = 5.0


# ---------------------------------------------------------------------------
# results
# ---------------------------------------------------------------------------


@dataclass
class PeerPlan:
    """One plan a peer wrote.

    Attributes
    ----------
    index
        1 for the first plan of the run, 2 for the next, ...
    source
        The file the peer wrote.
    seconds
        When the peer found it, from the peer's own log (``None`` if unknown).
    plan
        The plan in cpfleet's form (``None`` when it could not be read).
    path
        The plan converted to the timed-plan format (what was checked).
    parse_error
        Why the file could not be read.
    verdict
        The checker's and VAL's verdicts (``None`` until checked).
    """

    index: int
    source: Path
    seconds: float | None
    plan: TimedPlan | None = None
    path: Path | None = None
    parse_error: str = ""
    verdict: Verdict | None = None

    @property
    def makespan(self) -> float | None:
        return float(self.plan.makespan) if self.plan is not None else None

    @property
    def accepted(self) -> bool:
        return self.plan is not None and self.verdict is not None and self.verdict.accepted


@dataclass
class PeerRun:
    """One run of a peer on one problem.

    Attributes
    ----------
    planner
        The peer's name.
    command
        The command line run.
    time_limit
        The budget (s).
    returncode
        The process's exit status (``None`` when it was killed).
    wall_s
        Wall-clock seconds the process ran.
    killed
        The process overran its budget by :data:`GRACE_SECONDS` and was killed.
    outcome
        The peer's own word on the run (Kairos's exit-code meaning, LPG's
        last message).
    plans
        Every plan it wrote, in order.
    log_tail
        The last lines of its output, for the report.
    """

    planner: str
    command: list[str]
    time_limit: float
    returncode: int | None
    wall_s: float
    killed: bool
    outcome: str
    plans: list[PeerPlan] = field(default_factory=list)
    log_tail: str = ""

    @property
    def accepted(self) -> list[PeerPlan]:
        return [p for p in self.plans if p.accepted]

    @property
    def solved(self) -> bool:
        return bool(self.accepted)

    @property
    def first_plan_s(self) -> float | None:
        """When the first accepted plan was found (``None`` without one)."""
        times = [p.seconds for p in self.accepted]
        known = [t for t in times if t is not None]
        if known:
            return min(known)
        return self.wall_s if times else None

    @property
    def first_written_s(self) -> float | None:
        """When the first plan, accepted or not, was found (``None`` without one)."""
        known = [p.seconds for p in self.plans if p.seconds is not None]
        return min(known) if known else None

    @property
    def best_makespan(self) -> float | None:
        """Least makespan of an accepted plan."""
        spans = [p.makespan for p in self.accepted if p.makespan is not None]
        return min(spans) if spans else None

    @property
    def status(self) -> str:
        """``solved``, ``invalid plans``, ``parse error``, ``killed``, or the peer's outcome."""
        if self.solved:
            return "solved"
        if any(p.plan is not None for p in self.plans):
            return "invalid plans"
        if any(p.parse_error for p in self.plans):
            return "parse error"
        if self.killed:
            return "killed"
        return self.outcome or "no plan"


# ---------------------------------------------------------------------------
# running a process
# ---------------------------------------------------------------------------


def _run_process(
    command: Sequence[str], *, cwd: Path, limit: float
) -> tuple[int | None, float, bool, str]:
    """Run ``command`` in ``cwd`` for at most ``limit`` seconds; returns code, time, killed, log.

    The process runs in its own session; on overrun that session (the process
    and its children, nothing else) is killed.
    """
    t0 = time.perf_counter()
    log_path = cwd / "planner.log"
    with log_path.open("w", encoding="utf-8", errors="replace") as log:
        proc = subprocess.Popen(
            list(command),
            cwd=cwd,
            stdout=log,
            stderr=subprocess.STDOUT,
            stdin=subprocess.DEVNULL,
            start_new_session=True,
        )
        killed = False
        try:
            code: int | None = proc.wait(timeout=limit)
        except subprocess.TimeoutExpired:
            killed = True
            with contextlib.suppress(ProcessLookupError):
                os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()
            code = None
    wall = time.perf_counter() - t0
    text = log_path.read_text(encoding="utf-8", errors="replace")
    return code, wall, killed, text


def _tail(text: str, lines: int = 12) -> str:
    return "\n".join(text.rstrip().splitlines()[-lines:])


def _read_plan(peer_plan: PeerPlan, text: str, converted: Path) -> None:
    try:
        plan = parse_plan(text, str(peer_plan.source))
    except PlanFormatError as exc:
        peer_plan.parse_error = str(exc)
        return
    if len(plan) == 0:
        peer_plan.parse_error = "the plan file holds no action"
        return
    peer_plan.plan = plan
    converted.write_text(plan.to_text(), encoding="utf-8")
    peer_plan.path = converted


# ---------------------------------------------------------------------------
# peers
# ---------------------------------------------------------------------------


class Peer(ABC):
    """A temporal planner run as an external process."""

    #: Name in tables.
    name: str = ""

    @abstractmethod
    def executable(self) -> Path | None:
        """The planner's program, or ``None`` when it is not installed."""

    def available(self) -> bool:
        """Whether the planner is installed."""
        return self.executable() is not None

    @abstractmethod
    def version(self) -> str:
        """The planner's version text (empty when unknown)."""

    @abstractmethod
    def run(
        self,
        domain: Path,
        problem: Path,
        *,
        time_limit: float,
        workdir: Path,
        anytime: bool = True,
        threads: int = 1,
        seed: int = 0,
    ) -> PeerRun:
        """Run the planner on ``domain`` and ``problem``; plans are read, not checked.

        Raises
        ------
        FileNotFoundError
            When the planner is not installed.
        """


def _venv_program(name: str) -> Path | None:
    which = shutil.which(name)
    if which:
        return Path(which)
    sibling = Path(sys.executable).parent / name
    return sibling if sibling.is_file() and os.access(sibling, os.X_OK) else None


#: Kairos's exit codes.
KAIROS_EXIT_CODES: dict[int, str] = {
    0: "solved",
    10: "unsolvable (proved)",
    11: "timeout",
    12: "memory limit",
    13: "unsupported",
    14: "no plan found",
    2: "invalid input",
    1: "internal error",
}

_KAIROS_PLAN_RE = re.compile(r"^\[\s*([0-9.]+)s\]\s*\[search\]\s*plan\s+(\d+)\s+with", re.M)


class KairosPeer(Peer):
    """Kairos (``kairos solve``), anytime unless ``anytime=False``.

    Parameters
    ----------
    program
        The ``kairos`` program (default: found on ``PATH`` or next to the
        Python interpreter).
    epsilon
        Kairos's separation of interfering happenings (``--epsilon``);
        ``None`` keeps Kairos's default.
    """

    name = "kairos"

    def __init__(self, program: str | Path | None = None, epsilon: float | None = None) -> None:
        self._program = Path(program) if program is not None else None
        self.epsilon = epsilon

    def executable(self) -> Path | None:
        if self._program is not None:
            return self._program if self._program.is_file() else None
        return _venv_program("kairos")

    def version(self) -> str:
        exe = self.executable()
        if exe is None:
            return ""
        proc = subprocess.run([str(exe), "--version"], capture_output=True, text=True, check=False)
        return proc.stdout.strip() or proc.stderr.strip()

    def run(
        self,
        domain: Path,
        problem: Path,
        *,
        time_limit: float,
        workdir: Path,
        anytime: bool = True,
        threads: int = 1,
        seed: int = 0,
    ) -> PeerRun:
        exe = self.executable()
        if exe is None:
            raise FileNotFoundError("kairos")
        workdir.mkdir(parents=True, exist_ok=True)
        base = workdir / "kairos.plan"
        for old in workdir.glob("kairos.plan*"):
            old.unlink()
        command = [
            str(exe),
            "solve",
            str(domain.resolve()),
            str(problem.resolve()),
            "--timeout",
            f"{time_limit:g}",
            "--output",
            str(base),
            "--format",
            "ipc",
            "--threads",
            str(threads),
            "--seed",
            str(seed),
            "--anytime" if anytime else "--no-anytime",
            "-v",
        ]
        if self.epsilon is not None:
            command += ["--epsilon", f"{self.epsilon:g}"]
        code, wall, killed, log = _run_process(
            command, cwd=workdir, limit=time_limit + GRACE_SECONDS
        )
        found = {int(m.group(2)): float(m.group(1)) for m in _KAIROS_PLAN_RE.finditer(log)}
        files = sorted(
            (p for p in workdir.glob("kairos.plan*") if p.suffix.lstrip(".").isdigit()),
            key=lambda p: int(p.suffix.lstrip(".")),
        )
        if base.is_file():  # without --anytime the plan is FILE itself
            files.insert(0, base)
        plans = []
        for i, f in enumerate(files, start=1):
            pp = PeerPlan(i, f, found.get(i - 1))
            _read_plan(
                pp,
                f.read_text(encoding="utf-8", errors="replace"),
                workdir / f"kairos_{i}.plan.txt",
            )
            plans.append(pp)
        outcome = KAIROS_EXIT_CODES.get(code, f"exit {code}") if code is not None else "killed"
        return PeerRun(
            self.name, command, time_limit, code, wall, killed, outcome, plans, _tail(log)
        )


_LPG_LINE_RE = re.compile(
    r"^\s*(?P<start>[0-9]+(?:\.[0-9]*)?)\s*:\s*\((?P<body>[^()]*)\)\s*"
    r"\[\s*(?:D\s*:\s*)?(?P<dur>[0-9]+(?:\.[0-9]*)?)(?:\s*;\s*C\s*:\s*[0-9.]+)?\s*\]\s*\)?\s*$",
    re.IGNORECASE,
)
_LPG_TIME_RE = re.compile(r"^;\s*Time\s+([0-9.]+)", re.M)


def convert_lpg_plan(text: str, source: str = "<lpg>") -> TimedPlan:
    """Read an LPG-td ``.SOL`` plan: its comments, upper-case names and stray ``)``.

    Times and durations are kept exactly as printed.

    Raises
    ------
    PlanFormatError
        On a line that is neither blank, a comment nor an LPG plan line.
    """
    actions = []
    for lineno, raw in enumerate(text.splitlines(), start=1):
        line = raw.strip()
        if not line or line.startswith(";"):
            continue
        m = _LPG_LINE_RE.match(line)
        if m is None:
            raise PlanFormatError(
                f"not an LPG plan line: {line[:60]!r}", source=source, line=lineno
            )
        words = m.group("body").lower().split()
        if not words:
            raise PlanFormatError("empty action '()'", source=source, line=lineno)
        actions.append(
            TimedAction(
                Fraction(m.group("start")),
                words[0],
                tuple(words[1:]),
                Fraction(m.group("dur")),
                line=lineno,
            )
        )
    return TimedPlan(tuple(actions))


def _lpg_binary() -> Path | None:
    spec = importlib.util.find_spec("up_lpg")
    if spec is None or not spec.submodule_search_locations:
        return None
    for folder in spec.submodule_search_locations:
        candidate = Path(folder) / "lpg"
        if candidate.is_file() and os.access(candidate, os.X_OK):
            return candidate
    return None


class LpgPeer(Peer):
    """LPG-td 1.4 (the ``up_lpg`` package's binary), run directly.

    ``anytime`` asks for up to :attr:`ANYTIME_SOLUTIONS` improving solutions
    within the CPU budget, otherwise for the first one (``-n 1``).
    """

    name = "lpg"
    ANYTIME_SOLUTIONS = 10

    def __init__(self, program: str | Path | None = None) -> None:
        self._program = Path(program) if program is not None else None

    def executable(self) -> Path | None:
        if self._program is not None:
            return self._program if self._program.is_file() else None
        return _lpg_binary()

    def version(self) -> str:
        return "LPG-td-1.4" if self.available() else ""

    def run(
        self,
        domain: Path,
        problem: Path,
        *,
        time_limit: float,
        workdir: Path,
        anytime: bool = True,
        threads: int = 1,
        seed: int = 0,
    ) -> PeerRun:
        exe = self.executable()
        if exe is None:
            raise FileNotFoundError("lpg")
        workdir.mkdir(parents=True, exist_ok=True)
        for old in workdir.glob("lpg*"):
            old.unlink()
        n = self.ANYTIME_SOLUTIONS if anytime else 1
        command = [
            str(exe),
            "-o",
            str(domain.resolve()),
            "-f",
            str(problem.resolve()),
            "-n",
            str(n),
            "-out",
            "lpg",
            "-cputime",
            f"{max(1, math.ceil(time_limit))}",
            "-seed",
            str(seed),
        ]
        code, wall, killed, log = _run_process(
            command, cwd=workdir, limit=time_limit + GRACE_SECONDS
        )
        files = sorted(
            workdir.glob("lpg_*.SOL"),
            key=lambda p: (
                int(p.stem.rsplit("_", 1)[1]) if p.stem.rsplit("_", 1)[1].isdigit() else 0
            ),
        )
        plans = []
        for i, f in enumerate(files, start=1):
            text = f.read_text(encoding="utf-8", errors="replace")
            tm = _LPG_TIME_RE.search(text)
            pp = PeerPlan(i, f, float(tm.group(1)) if tm else None)
            try:
                plan = convert_lpg_plan(text, str(f))
            except PlanFormatError as exc:
                pp.parse_error = str(exc)
            else:
                _read_plan(pp, plan.to_text(), workdir / f"lpg_{i}.plan.txt")
            plans.append(pp)
        outcome = _lpg_outcome(log, code)
        return PeerRun(
            self.name, command, time_limit, code, wall, killed, outcome, plans, _tail(log)
        )


def _lpg_outcome(log: str, code: int | None) -> str:
    if code is None:
        return "killed"
    if "Max time exceeded" in log:
        return "timeout" if "Solution number" not in log else "solved (time exhausted)"
    if "Solution number" in log:
        return "solved"
    for marker in ("Goals of the planning problem can not be reached", "unreachable"):
        if marker in log:
            return "goals unreachable"
    if code != 0:
        return f"exit {code}"
    return "no plan"


def make_peers(
    names: Sequence[str] = PEER_NAMES, *, kairos_epsilon: float | None = None
) -> list[Peer]:
    """Peer runners by name (``kairos_epsilon``: Kairos's ``--epsilon``, default its own).

    Raises
    ------
    ValueError
        On an unknown name.
    """
    out: list[Peer] = []
    for name in names:
        if name == "kairos":
            out.append(KairosPeer(epsilon=kairos_epsilon))
        elif name == "lpg":
            out.append(LpgPeer())
        else:
            raise ValueError(f"unknown peer {name!r}; expected one of {', '.join(PEER_NAMES)}")
    return out


def run_peer_checked(
    peer: Peer,
    domain: Path,
    problem: Path,
    *,
    time_limit: float,
    workdir: Path,
    anytime: bool = True,
    threads: int = 1,
    seed: int = 0,
    use_val: bool = True,
) -> PeerRun:
    """Run ``peer`` and check every plan it wrote with cpfleet's checker and VAL."""
    run = peer.run(
        domain,
        problem,
        time_limit=time_limit,
        workdir=workdir,
        anytime=anytime,
        threads=threads,
        seed=seed,
    )
    for p in run.plans:
        if p.plan is not None:
            p.verdict = verify_plan(domain, problem, p.path or p.plan, use_val=use_val)
    return run


# ---------------------------------------------------------------------------
# the race
# ---------------------------------------------------------------------------


@dataclass(frozen=True)
class RaceConfig:
    """Settings of :func:`race`.

    Attributes
    ----------
    missions
        ``(preset, AUVs)`` pairs.
    time_limit
        The budget of every planner run (s).
    workers
        cpfleet's CP-SAT workers and Kairos's threads.
    seed
        Seed of every run.
    peers
        Peer names.
    published_domain
        The published ICAPS 2019 domain file; when given, every mission is also
        raced on it (problems in the ``icaps2019`` flavour).
    settings
        ``alone`` and/or ``ga+tp``.
    anytime
        Peers keep improving after their first plan.
    use_val
        Check plans with VAL too.
    kairos_epsilon
        Kairos's ``--epsilon`` (``None``: Kairos's default).
    current
        A sea current (``(u, v)`` in m/s or a
        :class:`~cpfleet.currents.CurrentField`) every mission is made
        current-aware for (``None``: still water).
    """

    missions: tuple[tuple[str, int], ...] = (
        ("problem_1", 1),
        ("problem_1", 2),
        ("problem_1", 3),
        ("problem_3", 3),
        ("problem_6", 3),
    )
    time_limit: float = 60.0
    workers: int = 1
    seed: int = 0
    peers: tuple[str, ...] = PEER_NAMES
    published_domain: Path | None = None
    settings: tuple[Setting, ...] = SETTINGS
    anytime: bool = True
    use_val: bool = True
    kairos_epsilon: float | None = None
    current: object = None

    @classmethod
    def quick(cls, **changes: Any) -> RaceConfig:
        """Two small missions, a 10 s budget."""
        values: dict[str, Any] = {
            "missions": (("demo", 1), ("demo", 2)),
            "time_limit": 10.0,
        }
        values.update(changes)
        return cls(**values)


#: Columns of the race table.
PEER_TABLE_COLUMNS: tuple[str, ...] = (
    "domain",
    "problem",
    "robots",
    "setting",
    "planner",
    "status",
    "solved",
    "first_plan_s",
    "first_written_s",
    "best_makespan_s",
    "lower_bound_s",
    "time_ratio",
    "makespan_ratio",
    "plans",
    "rejected",
    "wall_s",
    "outcome",
    "reason",
)


@dataclass
class RaceReport:
    """What :func:`race` measured and wrote."""

    table: Table
    runs: list[tuple[Row, PeerRun | None]]
    markdown: Path
    csv: Path
    not_installed: list[str]
    seconds: float
    skipped: list[str] = field(default_factory=list)


def _short(text: str, limit: int = 240) -> str:
    flat = " ".join(text.split())
    return flat if len(flat) <= limit else flat[: limit - 3] + "..."


def _ratio(a: float | None, b: float | None) -> float | None:
    if a is None or b is None or b <= 0:
        return None
    return a / b


def _domain_entries(config: RaceConfig) -> list[tuple[str, Path, Literal["cpfleet", "icaps2019"]]]:
    from cpfleet.resources import domain_path

    entries: list[tuple[str, Path, Literal["cpfleet", "icaps2019"]]] = [
        ("cpfleet", domain_path(), "cpfleet")
    ]
    if config.published_domain is not None:
        entries.append(("icaps2019", Path(config.published_domain), "icaps2019"))
    return entries


def race(
    config: RaceConfig,
    out: str | Path,
    *,
    progress: Callable[[str], None] | None = None,
    peers: Sequence[Peer] | None = None,
    missions: Sequence[Mission] | None = None,
) -> RaceReport:
    """Race cpfleet and the peers on the same PDDL files; write CSV and markdown into ``out``.

    Parameters
    ----------
    config
        Missions, budget and peers.
    out
        Output folder: ``peers.csv``, ``peers.md``, ``peers.png``, and
        ``problems/``, ``plans/`` with every file the planners were given and
        wrote.
    progress
        Called with a line of text per finished run.
    peers
        Peer runners (default: :func:`make_peers` of ``config.peers``).
    missions
        Missions to race instead of ``config.missions`` (labelled by their
        name and fleet size).

    Returns
    -------
    RaceReport
        The table and every run.
    """
    from cpfleet.bench.runs import run_cpfleet
    from cpfleet.pddl.problem_writer import problem_to_pddl
    from cpfleet.planning.instance import compile_instance

    t0 = time.perf_counter()
    folder = Path(out)
    folder.mkdir(parents=True, exist_ok=True)
    runners = (
        list(peers)
        if peers is not None
        else make_peers(config.peers, kairos_epsilon=config.kairos_epsilon)
    )
    missing = [p.name for p in runners if not p.available()]

    def say(text: str) -> None:
        if progress is not None:
            progress(text)

    rows: list[tuple[Row, PeerRun | None]] = []
    skipped: list[str] = []
    for domain_label, domain, flavour in _domain_entries(config):
        for preset, robots, mission in _missions(config, missions):
            tag = f"{preset}_a{robots}"
            pdir = folder / "problems" / domain_label
            pdir.mkdir(parents=True, exist_ok=True)
            alone = pdir / f"{tag}_alone.pddl"
            try:
                alone.write_text(problem_to_pddl(mission, flavour=flavour), encoding="utf-8")
            except MissionError as exc:  # the flavour cannot express the mission
                skipped.append(f"[{domain_label}] {tag}: {exc}")
                say(f"[{domain_label}] {tag}: skipped ({exc})")
                continue
            labels: Row = {
                "domain": domain_label,
                "problem": preset,
                "robots": robots,
            }
            for setting in config.settings:
                # cpfleet first: in ga mode its allocation gives the GA+TP problem
                mode: Literal["ga", "joint"] = "joint" if setting == "alone" else "ga"
                try:
                    run = run_cpfleet(
                        mission,
                        mode=mode,
                        time_limit=config.time_limit,
                        seed=config.seed,
                        workers=config.workers,
                        domain=domain,
                        check=False,
                    )
                except Exception as exc:  # a crashing solve is a measured failure
                    error = f"{type(exc).__name__}: {exc}"
                    skipped.append(f"[{domain_label}] {tag} {setting}: cpfleet failed ({error})")
                    say(f"[{domain_label}] {tag} {setting}: cpfleet failed ({error})")
                    rows.append(({**labels, "setting": setting, **_error_row(error)}, None))
                    continue
                problem = alone
                if setting == "ga+tp":
                    allocation = run.result.allocation
                    if allocation is None:
                        skipped.append(f"[{domain_label}] {tag} ga+tp: cpfleet made no allocation")
                        say(f"[{domain_label}] {tag}: no allocation, GA+TP skipped")
                        continue
                    facts = allocation.can_act_facts(compile_instance(mission))
                    problem = pdir / f"{tag}_gatp.pddl"
                    problem.write_text(
                        problem_to_pddl(mission, flavour=flavour, can_act=facts),
                        encoding="utf-8",
                    )
                pldir = folder / "plans" / domain_label / f"{tag}_{_slug(setting)}"
                pldir.mkdir(parents=True, exist_ok=True)
                cp_row = _cpfleet_row(
                    run.result, domain, problem, pldir, use_val=config.use_val, mode=mode
                )
                cp_row.update(labels, setting=setting)
                rows.append((cp_row, None))
                say(_row_line(cp_row))
                for peer in runners:
                    row: Row = {**labels, "setting": setting}
                    if not peer.available():
                        row.update(
                            planner=peer.name,
                            lower_bound_s=cp_row["lower_bound_s"],
                            status="not installed",
                            solved=False,
                            plans=0,
                            rejected=0,
                            outcome="not installed",
                        )
                        rows.append((row, None))
                        continue
                    try:
                        pr = run_peer_checked(
                            peer,
                            domain,
                            problem,
                            time_limit=config.time_limit,
                            workdir=pldir / peer.name,
                            anytime=config.anytime,
                            threads=config.workers,
                            seed=config.seed,
                            use_val=config.use_val,
                        )
                    except (OSError, subprocess.SubprocessError) as exc:
                        row.update(_error_row(f"{type(exc).__name__}: {exc}"), planner=peer.name)
                        rows.append((row, None))
                        say(_row_line(row))
                        continue
                    row.update(_peer_row(pr, cp_row))
                    rows.append((row, pr))
                    say(_row_line(row))
    table = Table(
        name="peers",
        title="Peers on the same PDDL: first plan, best makespan within the budget",
        columns=PEER_TABLE_COLUMNS,
        rows=[r for r, _ in rows],
        shown=(
            "domain",
            "problem",
            "robots",
            "setting",
            "planner",
            "status",
            "first_plan_s",
            "best_makespan_s",
            "lower_bound_s",
            "time_ratio",
            "makespan_ratio",
            "plans",
            "rejected",
        ),
        headers={
            "robots": "AUVs",
            "first_plan_s": "first plan (s)",
            "best_makespan_s": "best makespan (s)",
            "lower_bound_s": "cpfleet bound (s)",
            "time_ratio": "time / cpfleet",
            "makespan_ratio": "makespan / cpfleet",
            "plans": "plans",
            "rejected": "rejected",
        },
        digits={"first_plan_s": 2, "time_ratio": 2, "makespan_ratio": 3},
    )
    csv_path, _md = table.write(folder)
    md = _race_markdown(config, table, rows, runners, missing, time.perf_counter() - t0)
    if skipped:
        md += "\n## Not raced\n\n" + "".join(f"- {s}\n" for s in skipped)
    md_path = folder / "peers.md"
    md_path.write_text(md, encoding="utf-8")
    try:
        from cpfleet.bench.plots import save_experiment_figures

        save_experiment_figures("peers", table, folder)
    except ImportError:  # matplotlib is a dependency; tolerate a broken install
        pass
    return RaceReport(table, rows, md_path, csv_path, missing, time.perf_counter() - t0, skipped)


def _cpfleet_row(
    result: Result,
    domain: Path,
    problem: Path,
    folder: Path,
    *,
    use_val: bool,
    mode: str,
) -> Row:
    """Race row of cpfleet's run, its plan checked against ``problem`` and kept in ``folder``."""
    verdict = None
    if result.plan is not None:
        verdict = verify_plan(domain, problem, result.plan, use_val=use_val)
        result.write_plan(folder / "cpfleet.plan.txt")
    solved = result.plan is not None and verdict is not None and verdict.accepted
    reason = ""
    if not solved:
        reason = verdict.reason if verdict is not None else (result.reason or "no plan")
    status = "solved" if solved else "invalid plans"
    if verdict is None:
        status = result.status.value
    return {
        "planner": "cpfleet",
        "status": status,
        "solved": solved,
        "first_plan_s": result.first_solution_seconds if solved else None,
        "first_written_s": result.first_solution_seconds,
        "best_makespan_s": result.makespan if solved else None,
        "lower_bound_s": float(result.lower_bound),
        "time_ratio": 1.0 if solved else None,
        "makespan_ratio": 1.0 if solved else None,
        "plans": 1 if result.plan is not None else 0,
        "rejected": 1 if (result.plan is not None and not solved) else 0,
        "wall_s": result.solve_seconds,
        "outcome": f"{result.status.value} ({mode} mode)",
        "reason": _short(reason),
    }


def _error_row(error: str) -> Row:
    """The race row of a run that could not be made (``planner`` set by the caller)."""
    return {
        "planner": "cpfleet",
        "status": "error",
        "solved": False,
        "plans": 0,
        "rejected": 0,
        "outcome": "error",
        "reason": _short(error),
    }


def _peer_row(run: PeerRun, cpfleet_row: Row) -> Row:
    """The race row of a peer's checked run, with its ratios to cpfleet's row."""
    rejected = [p for p in run.plans if not p.accepted]
    reasons = [p.parse_error or (p.verdict.reason if p.verdict else "") for p in rejected]
    first, span = cpfleet_row.get("first_plan_s"), cpfleet_row.get("best_makespan_s")
    cp_first = first if isinstance(first, float) else None
    cp_span = span if isinstance(span, float) else None
    return {
        "planner": run.planner,
        "status": run.status,
        "solved": run.solved,
        "first_plan_s": run.first_plan_s,
        "first_written_s": run.first_written_s,
        "best_makespan_s": run.best_makespan,
        "lower_bound_s": cpfleet_row.get("lower_bound_s"),
        "time_ratio": _ratio(run.first_plan_s, cp_first),
        "makespan_ratio": _ratio(run.best_makespan, cp_span),
        "plans": len(run.plans),
        "rejected": len(rejected),
        "wall_s": run.wall_s,
        "outcome": run.outcome,
        "reason": _short(reasons[0]) if reasons and not run.solved else "",
    }


def _missions(
    config: RaceConfig, missions: Sequence[Mission] | None
) -> list[tuple[str, int, Mission]]:
    from cpfleet.currents import current_aware_mission
    from cpfleet.scenarios import load_preset

    if missions is not None:
        found = [(m.name, len(m.auvs), m) for m in missions]
    else:
        found = [(name, robots, load_preset(name, robots)) for name, robots in config.missions]
    if config.current is None:
        return found
    return [(n, r, current_aware_mission(m, config.current)) for n, r, m in found]


def _current_text(current: object) -> str:
    from cpfleet.currents import as_current_field

    field = as_current_field(current)
    return str(field) if field is not None else "still water"


def _slug(setting: str) -> str:
    return "gatp" if setting == "ga+tp" else setting


def _row_line(row: Row) -> str:
    first = row.get("first_plan_s")
    span = row.get("best_makespan_s")
    first_text = f"{first:.2f} s" if isinstance(first, float) else "-"
    span_text = f"{span:.1f} s" if isinstance(span, float) else "-"
    return (
        f"[{row['domain']}] {row['problem']} {row['robots']} AUV {row['setting']:6s} "
        f"{row['planner']:8s} {row['status']}: first {first_text}, best {span_text}"
    )


def _race_markdown(
    config: RaceConfig,
    table: Table,
    rows: Sequence[tuple[Row, PeerRun | None]],
    runners: Sequence[Peer],
    missing: Sequence[str],
    seconds: float,
) -> str:
    versions = ", ".join(
        f"{p.name} ({p.version() or 'version unknown'})"
        if p.available()
        else f"{p.name} (not installed)"
        for p in runners
    )
    lines = [
        "# cpfleet and other temporal planners on the same PDDL",
        "",
        f"Budget {config.time_limit:g} s per planner run, {config.workers} worker(s)/thread(s), "
        f"seed {config.seed}, peers {'anytime' if config.anytime else 'first plan'}; "
        f"planners: {versions}. Total {seconds:.1f} s."
        + (
            f" Missions made current-aware for {_current_text(config.current)}."
            if config.current is not None
            else ""
        ),
        "",
        "Settings: *alone* = problems with `rexrov_can_act` everywhere (cpfleet in joint "
        "mode); *ga+tp* = problems carrying cpfleet's goal allocation as `rexrov_can_act` "
        "facts (cpfleet in ga mode), the paper's GA+TP. Every plan is checked by cpfleet's "
        "checker and by VAL (`-t 0.001`); a plan either rejects counts as unsolved. "
        "Ratios are peer / cpfleet in the same setting (time to the first accepted plan, "
        "best accepted makespan). cpfleet's bound holds for plans of its route model "
        "(ga+tp: within its allocation).",
        "",
        table.to_markdown(level=2),
        "## Failure modes observed",
        "",
    ]
    lines.extend(_failure_notes(rows, missing))
    return "\n".join(lines) + "\n"


def _example(examples: list[str], text: str, most: int = 3) -> None:
    """Add ``text`` to ``examples`` unless it is there or there are ``most`` already."""
    if len(examples) < most and text not in examples:
        examples.append(text)


def _failure_notes(rows: Sequence[tuple[Row, PeerRun | None]], missing: Sequence[str]) -> list[str]:
    notes: list[str] = []
    by_planner: dict[str, list[tuple[Row, PeerRun | None]]] = {}
    for row, run in rows:
        by_planner.setdefault(str(row["planner"]), []).append((row, run))
    for planner, items in by_planner.items():
        if planner in missing:
            notes.append(f"- **{planner}**: not installed; not run.")
            continue
        n = len(items)
        solved = sum(1 for r, _ in items if r.get("solved"))
        plans = sum(int(r.get("plans") or 0) for r, _ in items)
        rejected = sum(int(r.get("rejected") or 0) for r, _ in items)
        statuses = Counter(str(r.get("status")) for r, _ in items)
        checker_kinds: Counter[str] = Counter()
        val_rejects = 0
        parse_errors = 0
        examples: list[str] = []
        killed = 0
        outcomes: Counter[str] = Counter()
        for _r, run in items:
            if run is None:
                continue
            outcomes[run.outcome] += 1
            killed += int(run.killed)
            for p in run.plans:
                if p.parse_error:
                    parse_errors += 1
                    _example(examples, f"parse error: {_short(p.parse_error, 160)}")
                elif p.verdict is not None and not p.verdict.accepted:
                    if p.verdict.checker_valid is not True:
                        kind = p.verdict.checker_reason.split("]", 1)[0].lstrip("[")
                        checker_kinds[kind or "unreadable"] += 1
                    if p.verdict.val_valid is False:
                        val_rejects += 1
                    _example(examples, _short(p.verdict.reason, 220))
        line = (
            f"- **{planner}**: {solved}/{n} runs solved; {plans} plan(s) written, "
            f"{rejected} rejected"
        )
        if checker_kinds:
            line += " (checker: " + ", ".join(f"{k} x{v}" for k, v in checker_kinds.items()) + ")"
        if val_rejects:
            line += f", {val_rejects} rejected by VAL"
        if parse_errors:
            line += f", {parse_errors} unreadable"
        if killed:
            line += f", {killed} run(s) killed past the budget"
        line += ". Statuses: " + ", ".join(f"{k} x{v}" for k, v in statuses.items())
        if outcomes:
            line += "; the planner's own outcome: " + ", ".join(
                f"{k} x{v}" for k, v in outcomes.items()
            )
        notes.append(line + ".")
        notes.extend(f"  - e.g. {e}" for e in examples)
    return notes
