"""The generic PDDL problem parser used by the checker."""

from __future__ import annotations

import re
from fractions import Fraction
from pathlib import Path

import pytest

from cpfleet.checker import FailureKind, check_plan
from cpfleet.exceptions import PddlSyntaxError, UnsupportedPddlError
from cpfleet.pddl.domain import Domain, parse_domain, read_domain
from cpfleet.pddl.formula import And, Atom
from cpfleet.pddl.task import parse_problem, read_problem
from cpfleet.val import run_val


@pytest.fixture(scope="module")
def published(reference_dir: Path) -> Domain:
    return read_domain(reference_dir / "icaps2019_domain.pddl")


def _without_heron(text: str) -> str:
    return "\n".join(line for line in text.splitlines() if "heron" not in line)


def _val_output(reference_dir: Path, problem: Path, plan: str, tmp_path: Path) -> str:
    plan_file = tmp_path / "plan.txt"
    plan_file.write_text(plan)
    return run_val(reference_dir / "icaps2019_domain.pddl", problem, plan_file).output


NAVIGATE_AND_IMAGE = (
    "0.000: (rexrov_navigate rexrov1 wp1 wp22) [456.451]\n"  # 50.2096 m / 0.33 m/s * 3
    "456.452: (rexrov_take_image rexrov1 ob_2 wp22 rexrov1_camera) [20.000]\n"
)


def test_reference_problem_is_rejected_at_its_undeclared_type(
    published: Domain, reference_dir: Path, tmp_path: Path, validate_binary: Path
) -> None:
    path = reference_dir / "icaps2019_problem.pddl"
    with pytest.raises(PddlSyntaxError) as info:
        read_problem(path, published)
    assert info.value.line == 8
    assert str(info.value) == (
        f"{path}:8: object 'heron1' has type 'heron', which domain 'domain_surface_auvs' "
        "does not declare"
    )
    with pytest.raises(PddlSyntaxError):
        check_plan(published, path, NAVIGATE_AND_IMAGE)
    # VAL rejects the problem too
    assert "Type problem" in _val_output(reference_dir, path, NAVIGATE_AND_IMAGE, tmp_path)


def test_reference_problem_without_heron(
    published: Domain, reference_dir: Path, tmp_path: Path, validate_binary: Path
) -> None:
    lines = (reference_dir / "icaps2019_problem.pddl").read_text().splitlines()
    text = "\n".join(line for line in lines if "heron" not in line)
    problem = parse_problem(text, published, "no-heron.pddl")
    types = [o.type for o in problem.objects]
    assert (types.count("rexrov"), types.count("waypoint"), types.count("observation_point")) == (
        3,
        40,
        30,
    )
    assert isinstance(problem.goal, And) and len(problem.goal.operands) == 7
    values = {(v.function, v.args): v.value for v in problem.values}
    assert values[("rexrov_avg_forward_speed", ("rexrov1",))] == Fraction(33, 100)
    assert values[("distance", ("wp1", "wp22"))] == Fraction("50.2096")
    assert ("ob_image_capture", ("ob_2",)) not in values
    # the navigation is fine; the image reads the undefined (ob_image_capture ob_2)
    problem_file = tmp_path / "no_heron.pddl"
    problem_file.write_text(text)
    result = check_plan(published, problem, NAVIGATE_AND_IMAGE)
    first = result.failures[0]
    assert (first.kind, first.time) == (FailureKind.NUMERIC_UNDEFINED, Fraction("456.452"))
    assert first.detail.endswith("(ob_image_capture ob_2) has no value")
    val = _val_output(reference_dir, problem_file, NAVIGATE_AND_IMAGE, tmp_path)
    assert "Attempt to access undefined expression: (ob_image_capture ob_2)" in val


PROBLEM = """(define (problem p)
  (:domain d)
  (:objects a b - thing c - other)
  (:init (p a) (p a) (q) (= (f a) 1) (= (g) 0.5))
  (:goal (and (p a) (forall (?x - thing) (p ?x))))
  (:metric maximize (+ (f a) (total-time))))
"""

DOMAIN = parse_domain(
    """(define (domain d)
  (:requirements :strips :typing :fluents)
  (:types thing other)
  (:predicates (p ?x - thing) (q) (r ?x - other))
  (:functions (f ?x - thing) (g)))"""
)


def test_problem_ast() -> None:
    problem = parse_problem(PROBLEM, DOMAIN, "p.pddl")
    assert problem.name == "p" and problem.domain_name == "d"
    assert [(o.name, o.type, o.line) for o in problem.objects] == [
        ("a", "thing", 3),
        ("b", "thing", 3),
        ("c", "other", 3),
    ]
    assert problem.init == (Atom("p", ("a",)), Atom("q", ()))  # the duplicate is dropped
    assert [(v.function, v.args, v.value) for v in problem.values] == [
        ("f", ("a",), Fraction(1)),
        ("g", (), Fraction(1, 2)),
    ]
    assert str(problem.goal) == "(and (p a) (forall (?x - thing) (p ?x)))"
    assert str(problem.metric) == "(:metric maximize (+ (f a) (total-time)))"
    assert dict(problem.object_types) == {"a": "thing", "b": "thing", "c": "other"}


@pytest.mark.parametrize(
    ("old", "new", "error", "line", "message"),
    [
        ("c - other", "c - another", PddlSyntaxError, 3, "type 'another', which domain 'd'"),
        ("(q) (=", "(s) (=", PddlSyntaxError, 4, "unknown predicate 's'"),
        ("(p a) (p a)", "(p c) (p a)", PddlSyntaxError, 4, "argument 1 'c' has type 'other'"),
        ("(p a) (p a)", "(p z) (p a)", PddlSyntaxError, 4, "unknown object or constant 'z'"),
        ("(= (f a) 1)", "(= (f c) 1)", PddlSyntaxError, 4, "has type 'other', expected 'thing'"),
        ("(= (f a) 1)", "(= (f a) 1) (= (f a) 2)", PddlSyntaxError, 4, "given two values"),
        ("(= (f a) 1)", "(= (h a) 1)", PddlSyntaxError, 4, "unknown function 'h'"),
        ("(= (f a) 1)", "(= (f a) (g))", UnsupportedPddlError, 4, "must be numbers"),
        ("(= (f a) 1)", "(at 5 (q))", UnsupportedPddlError, 4, "timed initial literals"),
        ("(= (f a) 1)", "(not (q))", UnsupportedPddlError, 4, "negative initial facts"),
        ("a b - thing", "a a - thing", PddlSyntaxError, 3, "declared twice"),
        ("(:goal (and (p a)", "(:goal (and (p x)", PddlSyntaxError, 5, "unknown object"),
        ("(:metric maximize", "(:metric optimize", PddlSyntaxError, 6, "minimize or maximize"),
        ("(problem p)", "(domain p)", PddlSyntaxError, 1, "this is a domain file"),
        ("  (:domain d)\n", "", PddlSyntaxError, 1, "no (:domain NAME)"),
        (
            "  (:domain d)\n",
            "  (:domain d)\n  (:constraints (q))\n",
            UnsupportedPddlError,
            3,
            ":constraints",
        ),
        ("(:objects", "(:objectz", PddlSyntaxError, 3, "unknown problem section"),
    ],
)
def test_malformed_problems(
    old: str, new: str, error: type[Exception], line: int, message: str
) -> None:
    assert old in PROBLEM
    with pytest.raises(error) as info:
        parse_problem(PROBLEM.replace(old, new, 1), DOMAIN, "bad.pddl")
    assert message in str(info.value), str(info.value)
    assert getattr(info.value, "line", None) == line, str(info.value)


def test_read_problem_errors(tmp_path: Path) -> None:
    with pytest.raises(PddlSyntaxError, match="file not found"):
        read_problem(tmp_path / "none.pddl", DOMAIN)
    path = tmp_path / "p.pddl"
    path.write_text(PROBLEM)
    assert read_problem(path, DOMAIN).source == str(path)
    assert re.match(r".*p\.pddl$", read_problem(path, DOMAIN).source)
