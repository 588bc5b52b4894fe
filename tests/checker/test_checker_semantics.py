"""PDDL2.1 semantics of the checker, one rule at a time, on a small inline domain."""

from __future__ import annotations

from fractions import Fraction
from pathlib import Path

import pytest

from cpfleet.checker import CheckResult, FailureKind, State, check_plan, format_value
from cpfleet.exceptions import PddlSyntaxError, PlanFormatError
from cpfleet.pddl.domain import parse_domain
from cpfleet.pddl.task import parse_problem
from cpfleet.plan import TimedAction, TimedPlan

DOMAIN = """
(define (domain unit)
  (:requirements :strips :typing :fluents :durative-actions :negative-preconditions
                 :equality :disjunctive-preconditions :universal-preconditions
                 :existential-preconditions :duration-inequalities)
  (:types item tool - object)
  (:predicates (ready ?i - item) (busy ?i - item) (flag) (holds ?t - tool ?i - item))
  (:functions (level ?i - item) (total) (rate))
  (:durative-action work
    :parameters (?i - item)
    :duration (= ?duration (/ 10 (rate)))
    :condition (and (at start (ready ?i)) (over all (flag)) (at end (>= (level ?i) 0)))
    :effect (and (at start (busy ?i))
                 (at start (decrease (level ?i) 1))
                 (at end (not (busy ?i)))
                 (at end (increase (total) (level ?i)))))
  (:durative-action toggle
    :parameters ()
    :duration (= ?duration 1)
    :condition (at start (flag))
    :effect (and (at start (not (flag))) (at end (flag))))
  (:durative-action wait
    :parameters (?i - item)
    :duration (and (> ?duration 1) (< ?duration 3))
    :condition (at start (ready ?i))
    :effect (at end (increase (total) ?duration)))
  (:durative-action grab
    :parameters (?t - tool ?i - (either item tool))
    :duration (= ?duration 1)
    :condition (at start (exists (?j - item) (ready ?j)))
    :effect (at end (holds ?t ?i)))
  (:action poke
    :parameters (?i - item)
    :precondition (ready ?i)
    :effect (and (not (ready ?i)) (scale-up (total) 2)))
  (:action halve
    :parameters ()
    :precondition (>= (total) 0)
    :effect (scale-down (total) (rate))))
"""

PROBLEM = """
(define (problem unit-1)
  (:domain unit)
  (:objects a b - item spanner - tool)
  (:init (ready a) (ready b) (flag)
         (= (level a) 3) (= (level b) 3) (= (total) 0) (= (rate) 4))
  (:goal (and (forall (?i - item) (not (busy ?i))) (>= (total) 0)))
  (:metric minimize (+ (total) (total-time))))
"""


def check(plan: str, problem: str = PROBLEM, **options: object) -> CheckResult:
    return check_plan(DOMAIN, problem, plan, **options)  # type: ignore[arg-type]


def kinds(result: CheckResult) -> list[FailureKind]:
    return result.kinds()


def test_valid_plan_and_metric() -> None:
    result = check("0.000: (work a) [2.500]\n0.000: (work b) [2.500]\n")
    assert result.valid, result.report()
    assert result.makespan == Fraction(5, 2)
    assert result.metric == 2 + 2 + Fraction(5, 2)  # levels 2 and 2, plus total-time
    assert result.report().startswith("Plan valid (2 actions, makespan 2.5, metric 6.5)")


def test_arithmetic_is_exact() -> None:
    problem = PROBLEM.replace("(= (rate) 4)", "(= (rate) 0.3)")  # 10 / 0.3 = 33.333...
    assert check("0: (work a) [33.333]", problem).valid
    assert check("0: (work a) [33.3339]", problem).valid
    result = check("0: (work a) [33.3323]", problem)  # 0.00103 off
    assert kinds(result) == [FailureKind.DURATION]
    assert "differs from 33.333333 (=100/3)" in result.failures[0].detail


def test_duration_tolerance_is_configurable() -> None:
    assert check("0: (work a) [2.504]", duration_tolerance="0.005").valid
    assert kinds(check("0: (work a) [2.504]")) == [FailureKind.DURATION]
    assert kinds(check("0: (work a) [2.5001]", duration_tolerance=0)) == [FailureKind.DURATION]
    assert check("0: (work a) [2.5]", duration_tolerance=0).valid
    # by default the duration tolerance is the epsilon
    assert check("0: (work a) [2.504]", epsilon="0.005").valid


def test_strict_duration_inequalities_get_no_tolerance() -> None:
    assert check("0: (wait a) [2]").valid
    for d in ("1", "3", "0.9999", "3.0001"):
        assert kinds(check(f"0: (wait a) [{d}]")) == [FailureKind.DURATION], d
    assert check("0: (wait a) [2.75]").metric == Fraction(11, 4) + Fraction(11, 4)


def test_at_start_condition_is_read_before_the_happening() -> None:
    result = check("0: (poke a)\n0: (poke a)\n")
    assert kinds(result) == [FailureKind.MUTEX_EPSILON]  # both see (ready a); both delete it
    result = check("0: (poke a)\n1: (poke a)\n")
    assert kinds(result) == [FailureKind.PRECONDITION]
    assert str(result.failures[0]) == "t=1 poke a: precondition (ready a) is false"


@pytest.mark.parametrize(
    ("delta", "epsilon", "interferes"),
    [
        ("0", "0.001", True),
        ("0.0009", "0.001", True),
        ("0.001", "0.001", False),
        ("0.0015", "0.002", True),
        ("0.0005", "0", False),
        ("0", "0", True),
    ],
)
def test_epsilon_separation(delta: str, epsilon: str, interferes: bool) -> None:
    """work's end increases (total); poke scales it: they must be epsilon apart."""
    t = Fraction(5, 2) + Fraction(delta)
    result = check(f"0: (work a) [2.5]\n{format_value(t)}: (poke b)\n", epsilon=epsilon)
    assert result.valid is not interferes, result.report()
    if interferes:
        failure = result.failures[0]
        assert failure.kind is FailureKind.MUTEX_EPSILON
        assert failure.action is not None and failure.action.name == "poke"
        assert failure.other is not None and failure.other.name == "work"
        assert "(total)" in failure.detail


def test_additive_updates_commute() -> None:
    result = check("0: (work a) [2.5]\n0: (work b) [2.5]\n")
    assert result.valid, result.report()  # both ends increase (total) at 2.5


def test_scaling_conflicts_with_additive_updates_and_reads() -> None:
    result = check("0: (work a) [2.5]\n2.5: (poke b)\n")
    assert kinds(result) == [FailureKind.MUTEX_EPSILON]
    assert result.failures[0].detail == (
        "as it happens, interferes with the end of (work a) at the same time: "
        "the end of (work a) and this action both change (total) (not only additively)"
    )
    result = check("0: (work a) [2.5]\n2.5: (halve)\n")
    assert kinds(result) == [FailureKind.MUTEX_EPSILON]
    assert "the end of (work a) changes (total), which this action reads" in (
        result.failures[0].detail
    )


def test_invariant_broken_by_a_concurrent_action() -> None:
    result = check("0: (work a) [2.5]\n1: (toggle) [1]\n")
    assert kinds(result) == [FailureKind.INVARIANT]
    failure = result.failures[0]
    assert failure.time == 1
    assert failure.condition == "(flag)"
    assert failure.other is not None and failure.other.name == "toggle"
    assert "over all (flag) is false, after the start of (toggle)" in failure.detail


def test_invariant_holds_over_the_open_interval_only() -> None:
    # toggle deletes (flag) exactly when work ends, and gives it back exactly when work starts
    assert check("0: (work a) [2.5]\n2.5: (toggle) [1]\n").valid
    assert check("0: (toggle) [1]\n1: (work a) [2.5]\n").valid
    # ... but not when work starts at the same time as toggle deletes it
    result = check("0: (toggle) [1]\n0: (work a) [2.5]\n")
    assert FailureKind.INVARIANT in kinds(result)


def test_an_invariant_is_reported_once() -> None:
    result = check("0: (work a) [2.5]\n0.5: (toggle) [1]\n1.6: (toggle) [1]\n")
    assert kinds(result) == [FailureKind.INVARIANT]


def test_end_condition() -> None:
    problem = PROBLEM.replace("(= (level b) 3)", "(= (level b) 0)")
    result = check("0: (work b) [2.5]", problem)
    assert kinds(result) == [FailureKind.END_CONDITION, FailureKind.GOAL]
    failure = result.failures[0]
    assert failure.time == Fraction(5, 2)
    assert str(failure) == (
        "t=2.5 work b: at end (>= (level b) 0) is false (-1 >= 0 does not hold), (level b) = -1"
    )


def test_goal_with_a_quantifier() -> None:
    problem = PROBLEM.replace("(:goal (and", "(:goal (and (not (ready a))")
    result = check("0: (work a) [2.5]", problem)
    assert kinds(result) == [FailureKind.GOAL]
    assert result.failures[0].condition == "(not (ready a))"
    assert result.failures[0].action is None
    assert str(result.failures[0]) == "t=2.5 goal: (not (ready a)) is false at the end of the plan"


def test_undefined_fluents() -> None:
    problem = PROBLEM.replace("(= (total) 0)", "")
    result = check("0: (work a) [2.5]", problem)
    assert kinds(result) == [FailureKind.NUMERIC_UNDEFINED, FailureKind.NUMERIC_UNDEFINED]
    assert "effect at end (increase (total) (level a))" in result.failures[0].detail
    assert str(result.failures[1]).startswith("t=2.5 goal: (>= (total) 0) cannot be evaluated")
    assert result.metric is None
    assert any("metric" in n for n in result.notes)


def test_division_by_zero_is_undefined() -> None:
    problem = PROBLEM.replace("(= (rate) 4)", "(= (rate) 0)")
    result = check("0: (halve)", problem)
    assert kinds(result) == [FailureKind.NUMERIC_UNDEFINED]
    assert "scale-down by zero" in result.failures[0].detail
    result = check("0: (work a) [1]", problem)
    assert result.kinds()[0] is FailureKind.NUMERIC_UNDEFINED
    assert "division by zero" in result.failures[0].detail


def test_instantaneous_actions_and_their_ignored_duration() -> None:
    result = check("0: (poke a) [5]\n")
    assert result.valid
    assert result.makespan == 0
    assert result.notes == ["the duration [5] of instantaneous action (poke a) (line 1) is ignored"]
    assert check("0: (work a) [2.5]\n2.501: (poke a)\n").metric == 4 + Fraction(2501, 1000)


def test_scale_effects() -> None:
    result = check("0: (work a) [2.5]\n2.501: (poke b)\n2.502: (halve)\n", trace=True)
    assert result.valid
    assert result.trace is not None
    assert result.trace[-1].state.value("total") == Fraction(2 * 2, 4)


def test_either_types_and_exists() -> None:
    assert check("0: (grab spanner a) [1]").valid
    assert check("0: (grab spanner spanner) [1]").valid
    problem = PROBLEM.replace("(ready a) (ready b)", "")
    result = check("0: (grab spanner a) [1]", problem)
    assert kinds(result) == [FailureKind.PRECONDITION]
    assert result.failures[0].condition == "(exists (?j - item) (ready ?j))"


@pytest.mark.parametrize(
    ("line", "detail"),
    [
        ("0: (fly a) [1]", "domain 'unit' has no action 'fly'"),
        ("0: (work) [2.5]", "work takes 1 argument(s) (?i), got 0"),
        ("0: (work c) [2.5]", "argument 1 (?i) 'c' is not an object of the problem"),
        ("0: (work spanner) [2.5]", "argument 1 (?i) 'spanner' has type 'tool', expected 'item'"),
        ("0: (grab a a) [1]", "argument 1 (?t) 'a' has type 'item', expected 'tool'"),
    ],
)
def test_unknown_actions_and_bad_arguments(line: str, detail: str) -> None:
    result = check(line)
    assert result.failures[0].detail == detail
    expected = FailureKind.UNKNOWN_ACTION if "fly" in line else FailureKind.BAD_ARGUMENT
    assert result.kinds() == [expected]


def test_checking_continues_after_a_failure() -> None:
    result = check("0: (work a) [9]\n1: (toggle) [1]\n20: (poke a)\n21: (poke a)\n")
    assert kinds(result) == [
        FailureKind.DURATION,
        FailureKind.INVARIANT,
        FailureKind.PRECONDITION,
    ]
    assert [f.time for f in result.failures] == [0, 1, 21]
    assert result.first_failure is result.failures[0]
    report = result.report()
    assert report.splitlines()[0] == "Plan invalid: 3 failures (4 actions, makespan 21, metric 29)."
    assert report.splitlines()[1].startswith("  1. [duration] t=0 work a: duration 9 violates")
    assert "... and 1 more" in result.report(max_failures=2)


def test_numeric_tolerance_relaxes_comparisons_like_val() -> None:
    problem = PROBLEM.replace("(= (level b) 3)", "(= (level b) 0.99995)")
    plan = "0: (work b) [2.5]"
    assert kinds(check(plan, problem)) == [FailureKind.END_CONDITION, FailureKind.GOAL]
    assert check(plan, problem, numeric_tolerance="0.0001").valid


def test_trace_records_every_happening() -> None:
    result = check("0: (work a) [2.5]\n1: (poke b)\n", trace=True)
    assert result.trace is not None
    assert [(s.time, s.events) for s in result.trace] == [
        (0, ("start (work a)",)),
        (1, ("(poke b)",)),
        (Fraction(5, 2), ("end (work a)",)),
    ]
    first, second, third = result.trace
    assert first.added == ("(busy a)",)
    assert first.changed == (("(level a)", Fraction(3), Fraction(2)),)
    assert second.deleted == ("(ready b)",)
    assert second.changed == ()  # 0 scaled up by 2 is still 0
    assert third.deleted == ("(busy a)",)
    assert third.changed == (("(total)", Fraction(0), Fraction(2)),)
    assert isinstance(third.state, State)
    assert third.state.holds("ready", "a") and not third.state.holds("ready", "b")
    assert check("0: (work a) [2.5]").trace is None


def test_inputs_as_paths_texts_and_asts(tmp_path: Path) -> None:
    domain_file, problem_file, plan_file = (
        tmp_path / "d.pddl",
        tmp_path / "p.pddl",
        tmp_path / "plan.txt",
    )
    domain_file.write_text(DOMAIN)
    problem_file.write_text(PROBLEM)
    plan_file.write_text("0: (work a) [2.5]\n")
    domain = parse_domain(DOMAIN)
    problem = parse_problem(PROBLEM, domain)
    plan = TimedPlan((TimedAction(Fraction(0), "work", ("a",), Fraction(5, 2)),))
    for d in (domain_file, str(domain_file), DOMAIN, domain):
        for p in (problem_file, str(problem_file), PROBLEM, problem):
            for pl in (plan_file, str(plan_file), "0: (work a) [2.5]\n", plan):
                assert check_plan(d, p, pl).valid
    assert check_plan(DOMAIN, PROBLEM, "").kinds() == []  # the empty plan reaches this goal


def test_unreadable_inputs_are_errors(tmp_path: Path) -> None:
    with pytest.raises(PddlSyntaxError, match="file not found"):
        check_plan(tmp_path / "missing.pddl", PROBLEM, "")
    with pytest.raises(PlanFormatError) as err:
        check_plan(DOMAIN, PROBLEM, "0: (work a) [2.5]\nwork a\n")
    assert err.value.line == 2
    other = parse_domain(DOMAIN.replace("(flag)", "(flag) (extra)", 1))
    problem = parse_problem(PROBLEM.replace("(flag)", "(flag) (extra)"), other)
    with pytest.raises(PddlSyntaxError, match="'extra' is not declared in domain 'unit'"):
        check_plan(DOMAIN, problem, "")


@pytest.mark.parametrize("bad", [-1, "-0.001", "x", None])
def test_tolerances_must_be_non_negative_numbers(bad: object) -> None:
    with pytest.raises(ValueError, match="epsilon"):
        check_plan(DOMAIN, PROBLEM, "", epsilon=bad)  # type: ignore[arg-type]


def test_problem_of_another_domain_is_noted() -> None:
    result = check("", PROBLEM.replace("(:domain unit)", "(:domain other)"))
    assert result.valid
    assert result.notes == [
        "the problem names domain 'other'; it was checked against domain 'unit'"
    ]
    assert result.report().endswith(
        "Note: the problem names domain 'other'; it was checked against domain 'unit'"
    )


def test_format_value() -> None:
    assert format_value(Fraction(247, 10)) == "24.7"
    assert format_value(Fraction(-1, 8)) == "-0.125"
    assert format_value(Fraction(12)) == "12"
    assert format_value(Fraction(2000, 11)) == "181.818182 (=2000/11)"
