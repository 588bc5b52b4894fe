"""unified-planning's time-triggered plan validator as a second opinion.

UP checks durations exactly, so each catalogue plan is given the exact
durations of its actions (e.g. 2000/11 for a 20 m leg at 0.33 m/s) before
both validators see it; UP has no epsilon-separation rule (it only rejects
conflicting effects at the very same time), so cpfleet's checker runs with
``epsilon=0`` for the comparison.  UP also refuses undefined numeric fluents,
so every fluent a problem leaves undefined is set to 0 on UP's side, and the
catalogue's undefined-fluent case is left out.  UP parses cpfleet's domain
only (the published one repeats a parameter name, which UP rejects).
"""

from __future__ import annotations

import itertools
from fractions import Fraction
from pathlib import Path
from typing import Any

import pytest
from checker_catalogue import CPFLEET_DOMAIN, Case, cpfleet_problem_text, load_cases

from cpfleet.checker import check_plan, load_domain, load_problem
from cpfleet.checker.expressions import Evaluator
from cpfleet.checker.state import State, Universe
from cpfleet.pddl.domain import DurativeAction
from cpfleet.plan import TimedAction, TimedPlan, read_plan

up_io = pytest.importorskip("unified_planning.io")
up_shortcuts = pytest.importorskip("unified_planning.shortcuts")
up_plans = pytest.importorskip("unified_planning.plans")

SKIPPED = {"UNKNOWN_ACTION", "BAD_ARGUMENT", "NUMERIC_UNDEFINED"}
CASES = [c for c in load_cases() if "cpfleet" in c.domains and c.expect not in SKIPPED]


@pytest.fixture(scope="module")
def up_problems(tmp_path_factory: pytest.TempPathFactory) -> dict[Path, tuple[Any, Path]]:
    """UP's problem (undefined fluents set to 0) and the converted file, per problem."""
    up_shortcuts.get_environment().credits_stream = None
    out: dict[Path, tuple[Any, Path]] = {}
    folder = tmp_path_factory.mktemp("up")
    for problem in sorted({c.problem for c in CASES}):
        converted = folder / f"{problem.stem}.pddl"
        converted.write_text(cpfleet_problem_text(problem.read_text()), encoding="utf-8")
        up_problem = up_io.PDDLReader().parse_problem(str(CPFLEET_DOMAIN), str(converted))
        explicit = up_problem.explicit_initial_values
        for fluent in up_problem.fluents:
            if not (fluent.type.is_real_type() or fluent.type.is_int_type()):
                continue
            domains = [list(up_problem.objects(p.type)) for p in fluent.signature]
            for combo in itertools.product(*domains):
                expr = fluent(*combo)
                if expr not in explicit:
                    up_problem.set_initial_value(expr, 0)
        out[problem] = (up_problem, converted)
    return out


def _exact_durations(case: Case, problem_file: Path) -> TimedPlan:
    domain = load_domain(CPFLEET_DOMAIN)
    problem = load_problem(problem_file, domain)
    ev = Evaluator(Universe(domain, problem))
    state = State.initial(problem)
    out = []
    for a in read_plan(case.plan):
        schema = domain.actions[a.name]
        assert isinstance(schema, DurativeAction)
        env = {p.name: arg for p, arg in zip(schema.parameters, a.args, strict=True)}
        exact = ev.value(schema.duration[0].value, env, state)
        out.append(TimedAction(a.start, a.name, a.args, exact))
    return TimedPlan(tuple(out))


@pytest.mark.parametrize("case", CASES, ids=[c.name for c in CASES])
def test_up_agrees_on_exact_duration_plans(
    case: Case, up_problems: dict[Path, tuple[Any, Path]]
) -> None:
    up_problem, converted = up_problems[case.problem]
    plan = _exact_durations(case, converted)
    items = [
        (
            a.start,
            up_plans.ActionInstance(
                up_problem.action(a.name), tuple(up_problem.object(x) for x in a.args)
            ),
            a.duration,
        )
        for a in plan
    ]
    up_plan = up_plans.TimeTriggeredPlan(items)
    with up_shortcuts.PlanValidator(problem_kind=up_problem.kind, plan_kind=up_plan.kind) as v:
        up_valid = v.validate(up_problem, up_plan).status.name == "VALID"
    ours = check_plan(CPFLEET_DOMAIN, converted, plan, epsilon=Fraction(0))
    assert ours.valid is up_valid, ours.report()
    if case.expect == "DURATION":
        assert ours.valid  # the exact durations repair the wrong one
    elif case.expect == "MUTEX_EPSILON" and "within_epsilon" in case.name:
        assert ours.valid  # with epsilon = 0 only simultaneous interference counts
    else:
        assert ours.valid is case.valid
