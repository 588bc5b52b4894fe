"""Single mutations of valid plans: cpfleet's checker and VAL give the same verdict.

A mutation shifts one start, shortens one duration, drops one action or
replaces one argument.  Times stay on the plans' 0.001 grid, so two
happenings are either simultaneous or at least epsilon apart, and VAL's way
of grouping happenings (within tolerance / 10) coincides with PDDL2.1's
epsilon rule.  Two differences are tolerated, both analysed in
test_checker_catalogue.py: VAL's fixed 0.0001 slack in numeric comparisons,
and VAL's floating-point verdict on a duration exactly ``tolerance`` away from
its exact value.  When the verdicts differ, cpfleet's checker with that slack
(``numeric_tolerance``) or with the duration tolerance nudged by 1e-9 must
agree with VAL.

Every rejection must also name the right kind of failure: one VAL's own
explanation allows, and for each kind of mutation one it can cause.
"""

from __future__ import annotations

import subprocess
from dataclasses import dataclass
from fractions import Fraction
from pathlib import Path

from checker_catalogue import Case, domain_and_problem, load_cases, val_failure_kinds
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from cpfleet.checker import CheckResult, FailureKind, check_plan, load_domain, load_problem
from cpfleet.plan import TimedAction, TimedPlan, read_plan
from cpfleet.val import run_val

VALID = [c for c in load_cases() if c.valid]
MILLI = Fraction(1, 1000)

#: The failure kinds each mutation can cause as the first failure.
ALLOWED = {
    "shift": {
        FailureKind.PRECONDITION,
        FailureKind.INVARIANT,
        FailureKind.END_CONDITION,
        FailureKind.MUTEX_EPSILON,
        FailureKind.GOAL,
        FailureKind.NUMERIC_UNDEFINED,
    },
    "shorten": {FailureKind.DURATION},
    "drop": {
        FailureKind.PRECONDITION,
        FailureKind.INVARIANT,
        FailureKind.END_CONDITION,
        FailureKind.GOAL,
        FailureKind.NUMERIC_UNDEFINED,
    },
    "argument": set(FailureKind) - {FailureKind.UNKNOWN_ACTION},
}


@dataclass(frozen=True)
class Setting:
    case: Case
    domain_file: Path
    problem_file: Path
    objects: tuple[str, ...]
    plan: TimedPlan


def _settings(domain: str, reference_dir: Path | None, folder: Path) -> list[Setting]:
    out = []
    for case in VALID:
        if domain not in case.domains:
            continue
        domain_file, problem_file = domain_and_problem(case, domain, reference_dir, folder)
        dom = load_domain(domain_file)
        problem = load_problem(problem_file, dom)
        objects = (*dom.constants, *(o.name for o in problem.objects))
        out.append(Setting(case, domain_file, problem_file, objects, read_plan(case.plan)))
    return out


@st.composite
def mutations(draw: st.DrawFn, settings_: list[Setting]) -> tuple[Setting, str, TimedPlan]:
    setting = draw(st.sampled_from(settings_))
    actions = list(setting.plan)
    i = draw(st.integers(0, len(actions) - 1))
    a = actions[i]
    kind = draw(st.sampled_from(sorted(ALLOWED)))
    if kind == "shift":
        steps = draw(st.integers(-5000, 5000).filter(lambda k: k != 0))
        start = max(Fraction(0), a.start + steps * MILLI)
        actions[i] = TimedAction(start, a.name, a.args, a.duration)
    elif kind == "shorten" and a.duration > MILLI:
        steps = draw(st.integers(1, int(a.duration / MILLI) - 1))
        actions[i] = TimedAction(a.start, a.name, a.args, a.duration - steps * MILLI)
    elif kind == "shorten":  # an instantaneous action has no duration to shorten
        kind = "drop"
        del actions[i]
    elif kind == "drop":
        del actions[i]
    else:
        j = draw(st.integers(0, len(a.args) - 1)) if a.args else 0
        if not a.args:
            kind = "drop"
            del actions[i]
        else:
            new = draw(st.sampled_from([o for o in setting.objects if o != a.args[j]]))
            args = (*a.args[:j], new, *a.args[j + 1 :])
            actions[i] = TimedAction(a.start, a.name, args, a.duration)
    return setting, kind, TimedPlan(tuple(actions))


def _val_verbose(binary: Path, s: Setting, plan_file: Path) -> str:
    proc = subprocess.run(
        [str(binary), "-v", "-t", "0.001", str(s.domain_file), str(s.problem_file), str(plan_file)],
        capture_output=True,
        text=True,
        timeout=60,
        check=False,
    )
    return proc.stdout + proc.stderr


def _same_verdict(s: Setting, kind: str, plan: TimedPlan, folder: Path, binary: Path) -> None:
    plan_file = folder / "mutant.plan"
    plan_file.write_text(plan.to_text(), encoding="utf-8")
    val = run_val(s.domain_file, s.problem_file, plan_file)
    ours: CheckResult = check_plan(s.domain_file, s.problem_file, plan)
    if ours.valid != val.valid:
        explanations = (
            {"numeric_tolerance": Fraction(1, 10000)},
            {"duration_tolerance": MILLI + Fraction(1, 10**9)},
            {"duration_tolerance": MILLI - Fraction(1, 10**9)},
        )
        assert any(
            check_plan(s.domain_file, s.problem_file, plan, **options).valid == val.valid  # type: ignore[arg-type]
            for options in explanations
        ), (kind, plan.to_text(), ours.report(), val.output)
        return
    if ours.valid:
        return
    first = ours.failures[0]
    assert first.kind in ALLOWED[kind], (kind, plan.to_text(), ours.report())
    kinds = val_failure_kinds(_val_verbose(binary, s, plan_file))
    assert first.kind in kinds, (kind, plan.to_text(), ours.report(), kinds)
    if kind == "shorten":
        changed = [a for a in plan if a not in s.plan]
        assert first.time == changed[0].start


def _run(domain: str, reference_dir: Path | None, tmp: Path, binary: Path) -> None:
    pool = _settings(domain, reference_dir, tmp)
    assert pool

    @settings(
        max_examples=60,
        deadline=None,
        derandomize=True,
        suppress_health_check=[HealthCheck.too_slow],
    )
    @given(mutations(pool))
    def check(mutant: tuple[Setting, str, TimedPlan]) -> None:
        setting, kind, plan = mutant
        _same_verdict(setting, kind, plan, tmp, binary)

    check()


def test_mutations_published_domain(
    reference_dir: Path, tmp_path: Path, validate_binary: Path
) -> None:
    _run("published", reference_dir, tmp_path, validate_binary)


def test_mutations_cpfleet_domain(tmp_path: Path, validate_binary: Path) -> None:
    _run("cpfleet", None, tmp_path, validate_binary)


def test_mutations_toy_domain(tmp_path: Path, validate_binary: Path) -> None:
    _run("toy", None, tmp_path, validate_binary)


def test_val_duration_boundary_depends_on_rounding(tmp_path: Path, validate_binary: Path) -> None:
    """A duration exactly the tolerance away from its exact value: VAL's doubles
    decide it (it accepts 9.999 for (= ?duration 10) and rejects 4.001 for
    (<= ?duration 4)); cpfleet decides it exactly: |d - v| < tol for =, and
    d - v <= tol for <=."""
    single = next(c for c in VALID if c.name.startswith("lowenergy"))
    domain_file, problem_file = domain_and_problem(single, "cpfleet", None, tmp_path)
    undock = TimedPlan(
        tuple(
            TimedAction(a.start, a.name, a.args, Fraction("9.999"))
            if a.name == "rexrov_undock"
            else a
            for a in read_plan(single.plan)
        )
    )
    plan_file = tmp_path / "undock.plan"
    plan_file.write_text(undock.to_text(), encoding="utf-8")
    assert run_val(domain_file, problem_file, plan_file).valid
    assert check_plan(domain_file, problem_file, undock).kinds() == [FailureKind.DURATION]

    toy = next(c for c in VALID if c.name.startswith("tour"))
    domain_file, problem_file = domain_and_problem(toy, "toy", None, tmp_path)
    slow = TimedPlan(
        tuple(
            TimedAction(a.start, a.name, a.args, Fraction("4.001")) if a.args[0] == "d1" else a
            for a in read_plan(toy.plan)
        )
    )
    plan_file = tmp_path / "slow.plan"
    plan_file.write_text(slow.to_text(), encoding="utf-8")
    assert not run_val(domain_file, problem_file, plan_file).valid
    assert check_plan(domain_file, problem_file, slow).valid
