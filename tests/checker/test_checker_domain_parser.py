"""The PDDL2.1 domain parser: the published and cpfleet domains, types, and errors."""

from __future__ import annotations

from pathlib import Path

import pytest
from checker_catalogue import CPFLEET_DOMAIN, TOY_DOMAIN

from cpfleet.exceptions import PddlSyntaxError, UnsupportedPddlError
from cpfleet.pddl.domain import (
    Domain,
    DurativeAction,
    InstantAction,
    Timing,
    parse_domain,
    read_domain,
)
from cpfleet.pddl.formula import (
    Comparison,
    FormulaContext,
    Literal,
    NumericEffect,
    parse_condition,
    parse_effect,
)
from cpfleet.pddl.sexpr import parse_sexprs


@pytest.fixture(scope="module")
def published(reference_dir: Path) -> Domain:
    return read_domain(reference_dir / "icaps2019_domain.pddl")


def test_published_domain(published: Domain) -> None:
    assert published.name == "domain_surface_auvs"
    assert set(published.types) == {
        "object",
        "waypoint",
        "observation_point",
        "rexrov",
        "robot-surface",
        "sensors",
    }
    assert len(published.predicates) == 28
    assert len(published.functions) == 19
    assert list(published.actions) == [
        "asv_wamv_navigate",
        "rexrov_navigate",
        "rexrov_refuelling",
        "rexrov_undock",
        "rexrov_explore_ob",
        "rexrov_send_sample_data",
        "rexrov_send_image_data",
        "rexrov_take_image",
        "rexrov_target_approach",
        "rexrov_target_id",
        "rexrov_take_sample_data",
    ]
    assert all(isinstance(a, DurativeAction) for a in published.actions.values())


def test_published_quirks_are_read_as_val_reads_them(published: Domain) -> None:
    # (close_to ?wp - waypoint ?wp - waypoint): a repeated name, two waypoint arguments
    close_to = published.predicates["close_to"]
    assert [p.name for p in close_to.parameters] == ["?wp", "?wp"]
    assert [p.types for p in close_to.parameters] == [("waypoint",), ("waypoint",)]
    # ?asv_wamv -robot-surface: the dash glued to the type
    deployed = published.predicates["robot_surface_deployed"]
    assert [p.types for p in deployed.parameters] == [("robot-surface",), ("waypoint",)]
    assert published.functions["rexrov_image_data_capacity"].parameters[0].types == ("rexrov",)
    assert published.functions["ob_image_capture"].parameters[0].types == ("observation_point",)


def test_refuelling_schema(published: Domain) -> None:
    refuel = published.actions["rexrov_refuelling"]
    assert isinstance(refuel, DurativeAction)
    assert [p.name for p in refuel.parameters] == ["?asv_wamv", "?rov", "?from", "?to"]
    assert str(refuel.duration[0]) == (
        "(= ?duration (+ (* (/ (distance ?from ?to) (rexrov_avg_forward_speed ?rov)) 3) "
        "(/ 30 (rexrov_recharge_rate ?rov))))"
    )
    assert [str(c.condition) for c in refuel.conditions_at(Timing.OVER_ALL)] == [
        "(close_to ?from ?to)",
        "(rexrov_can_act ?rov ?to)",
    ]
    threshold = refuel.conditions_at(Timing.START)[-1].condition
    assert isinstance(threshold, Comparison)
    assert str(threshold) == "(<= (rexrov_energy ?rov) (* (rexrov_energy_capacity ?rov) 0.3))"
    end = refuel.effects_at(Timing.END)
    assert isinstance(end[-1], NumericEffect) and end[-1].op == "assign"
    assert sum(isinstance(e, Literal) and not e.positive for e in end) == 1


def test_cpfleet_domain_matches_the_published_one(published: Domain) -> None:
    ours = read_domain(CPFLEET_DOMAIN)
    assert list(ours.actions) == list(published.actions)
    for name, action in ours.actions.items():
        theirs = published.actions[name]
        assert [p.types for p in action.parameters] == [p.types for p in theirs.parameters]
    assert set(published.predicates) <= set(ours.predicates)
    assert set(published.functions) <= set(ours.functions)


def test_formulas_print_back_as_pddl(published: Domain) -> None:
    """Every condition and effect of the published domain re-parses from its own text."""
    ctx = FormulaContext(
        source="<roundtrip>",
        predicates=published.predicates,
        functions=published.functions,
        objects=frozenset(),
        types=frozenset(published.types),
        allow_duration=True,
    )
    for action in published.actions.values():
        assert isinstance(action, DurativeAction)
        scope = {p.name: p.types for p in action.parameters}
        for tc in action.conditions:
            (node,) = parse_sexprs(str(tc.condition))
            assert parse_condition(node, scope, ctx) == tc.condition
        for te in action.effects:
            (node,) = parse_sexprs(str(te.effect))
            assert parse_effect(node, scope, ctx) == [te.effect]


def test_toy_domain_features() -> None:
    toy = read_domain(TOY_DOMAIN)
    assert toy.types["rover"] == "vehicle"
    assert toy.ancestors("drone") == ("drone", "vehicle", "object")
    assert toy.is_subtype("rover", "vehicle")
    assert toy.is_subtype("rover", ("place", "vehicle"))
    assert not toy.is_subtype("place", "vehicle")
    assert dict(toy.constants) == {"base": "place"}
    finish = toy.actions["finish"]
    assert isinstance(finish, InstantAction)
    assert finish.parameters[0].types == ("rover", "drone")
    assert len(finish.precondition) == 3
    move = toy.actions["move"]
    assert isinstance(move, DurativeAction)
    assert [d.op for d in move.duration] == [">=", "<="]


def test_types_declared_after_use_and_untyped_relisting() -> None:
    domain = parse_domain(
        "(define (domain t) (:requirements :typing) (:types a - b b c - object a) "
        "(:predicates (p ?x - a)))"
    )
    assert dict(domain.types) == {"object": None, "a": "b", "b": "object", "c": "object"}


MINIMAL = """(define (domain d)
  (:requirements :strips :typing :fluents :durative-actions)
  (:types thing)
  (:predicates (p ?x - thing) (q))
  (:functions (f ?x - thing))
  (:durative-action act
    :parameters (?x - thing)
    :duration (= ?duration 1)
    :condition (and (at start (p ?x)))
    :effect (and (at end (q)))))
"""


def test_minimal_domain_parses() -> None:
    domain = parse_domain(MINIMAL)
    assert domain.name == "d"
    assert domain.requirements == (":strips", ":typing", ":fluents", ":durative-actions")


@pytest.mark.parametrize(
    ("old", "new", "error", "line", "message"),
    [
        ("(q))\n", "(q)\n", PddlSyntaxError, 1, "never closed"),
        ("(at start (p ?x))", "(at start (r ?x))", PddlSyntaxError, 9, "unknown predicate 'r'"),
        ("(at start (p ?x))", "(at start (p ?x ?x))", PddlSyntaxError, 9, "takes 1 argument"),
        ("(at start (p ?x))", "(at start (p ?y))", PddlSyntaxError, 9, "unknown variable '?y'"),
        ("(at start (p ?x))", "(at start (p obj))", PddlSyntaxError, 9, "unknown object"),
        (
            "(at start (p ?x))",
            "(at start (> (g ?x) 1))",
            PddlSyntaxError,
            9,
            "unknown function 'g'",
        ),
        ("(at start (p ?x))", "(p ?x)", PddlSyntaxError, 9, "must be (at start ...)"),
        ("(at end (q))", "(at end (when (q) (q)))", UnsupportedPddlError, 10, "'when' effects"),
        (
            "(at end (q))",
            "(forall (?y - thing) (at end (q)))",
            UnsupportedPddlError,
            10,
            "'forall'",
        ),
        ("(at end (q))", "(over all (q))", UnsupportedPddlError, 10, "continuous effects"),
        (
            "(at end (q))",
            "(at end (increase (f ?x) (* #t 2)))",
            UnsupportedPddlError,
            10,
            "continuous effects (#t)",
        ),
        (
            "?x - thing)\n    :dur",
            "?x - thang)\n    :dur",
            PddlSyntaxError,
            7,
            "unknown type 'thang'",
        ),
        (
            "(?x - thing)\n    :dur",
            "(?x ?x - thing)\n    :dur",
            PddlSyntaxError,
            7,
            "appears twice",
        ),
        (":duration (= ?duration 1)", "", PddlSyntaxError, 6, "has no :duration"),
        (
            ":duration (= ?duration 1)",
            ":duration (= ?x 1)",
            PddlSyntaxError,
            8,
            "must constrain ?duration",
        ),
        (
            ":duration (= ?duration 1)",
            ":duration (at start (= ?duration 1))",
            UnsupportedPddlError,
            8,
            "timed duration constraints",
        ),
        (
            ":durative-actions)",
            ":durative-actions :timed-initial-literals)",
            UnsupportedPddlError,
            2,
            ":timed-initial-literals",
        ),
        (
            ":durative-actions)",
            ":durative-actions :teleportation)",
            UnsupportedPddlError,
            2,
            "unknown requirement",
        ),
        (
            "(:functions (f ?x - thing))",
            "(:functions (f ?x - thing) - thing)",
            UnsupportedPddlError,
            5,
            "object fluents",
        ),
        (
            "(:types thing)",
            "(:types thing)\n  (:derived (q) (p x))",
            UnsupportedPddlError,
            4,
            ":derived",
        ),
        ("(:types thing)", "(:types thing - thing)", PddlSyntaxError, 3, "cycle"),
        ("(:types thing)", "(:types thing - a thing - b)", PddlSyntaxError, 3, "two parents"),
        (
            "(:predicates (p ?x - thing) (q))",
            "(:predicates (p ?x - thing) (p))",
            PddlSyntaxError,
            4,
            "declared twice",
        ),
        ("(domain d)", "(problem d)", PddlSyntaxError, 1, "this is a problem file"),
        (
            "(= ?duration 1)",
            "(= ?duration (+ ?duration 1))",
            PddlSyntaxError,
            8,
            "?duration is only allowed",
        ),
        (
            "(:types thing)",
            "(:types thing)\n  (:action a :parameters () :effect (q) :duration 3)",
            PddlSyntaxError,
            4,
            ":duration is not allowed",
        ),
        ("(:predicates", "(:predicatez", PddlSyntaxError, 4, "unknown domain section"),
        (
            "(at end (q))",
            "(at end (assign (f ?x)))",
            PddlSyntaxError,
            10,
            "takes a fluent and a value",
        ),
        ("(at start (p ?x))", "(at start (imply (p ?x)))", PddlSyntaxError, 9, "'imply' takes two"),
    ],
)
def test_malformed_or_unsupported_domains(
    old: str, new: str, error: type[Exception], line: int, message: str
) -> None:
    assert old in MINIMAL
    text = MINIMAL.replace(old, new, 1)
    with pytest.raises(error) as info:
        parse_domain(text, source="bad.pddl")
    assert message in str(info.value)
    assert getattr(info.value, "line", None) == line, str(info.value)
    assert str(info.value).startswith("bad.pddl:")


def test_read_domain_errors(tmp_path: Path) -> None:
    with pytest.raises(PddlSyntaxError, match="file not found"):
        read_domain(tmp_path / "none.pddl")
    (tmp_path / "empty.pddl").write_text("; nothing\n")
    with pytest.raises(PddlSyntaxError, match="empty file"):
        read_domain(tmp_path / "empty.pddl")
    (tmp_path / "binary.pddl").write_bytes(b"\xff\xfe\x00")
    with pytest.raises(PddlSyntaxError, match="not a UTF-8"):
        read_domain(tmp_path / "binary.pddl")
    (tmp_path / "bom.pddl").write_text("\ufeff" + MINIMAL, encoding="utf-8")
    assert read_domain(tmp_path / "bom.pddl").name == "d"
