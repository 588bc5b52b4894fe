"""PDDL problems (planning tasks) as written: an immutable AST and its parser.

This is the generic reader the plan checker uses: it keeps the problem exactly
as written (objects with their types, initial facts, numeric initial values,
the goal formula and the metric), resolved against a
:class:`~cpfleet.pddl.domain.Domain`.  (:mod:`cpfleet.pddl.problem_reader`
turns a problem of the oil-platform family into a cpfleet
:class:`~cpfleet.mission.Mission` instead.)

The problem must be consistent with its domain: an object of a type the domain
does not declare, a fact about an undeclared predicate, an argument of the
wrong type or arity, an unknown object or a fluent given two values raises
:class:`~cpfleet.exceptions.PddlSyntaxError` naming the file and line.  This
is VAL's verdict too ("Type problem in problem specification"): the
published ICAPS 2019 problem, whose ``heron1 - heron`` has a type the domain
lacks, is rejected with the line of that declaration.

A problem naming another domain than the one given is accepted (as VAL
does, so that a problem can be checked against a compatible domain);
:attr:`Problem.domain_name` keeps the name written.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from fractions import Fraction
from pathlib import Path
from types import MappingProxyType

from cpfleet.exceptions import PddlSyntaxError, UnsupportedPddlError
from cpfleet.pddl.domain import SUPPORTED_REQUIREMENTS, Domain
from cpfleet.pddl.formula import (
    And,
    Atom,
    Condition,
    Exists,
    Forall,
    FormulaContext,
    Imply,
    Not,
    NumExpr,
    Or,
    parse_condition,
    parse_number,
    parse_numeric_expression,
    parse_typed_list,
)
from cpfleet.pddl.sexpr import SExpr, SList, Symbol, parse_sexprs, read_pddl_text

__all__ = [
    "InitValue",
    "Metric",
    "ObjectDecl",
    "Problem",
    "parse_problem",
    "read_problem",
]


@dataclass(frozen=True, slots=True)
class ObjectDecl:
    """An object of the problem and its type."""

    name: str
    type: str
    line: int = field(default=0, compare=False)


@dataclass(frozen=True, slots=True)
class InitValue:
    """A numeric initial value ``(= (function args...) value)``."""

    function: str
    args: tuple[str, ...]
    value: Fraction
    line: int = field(default=0, compare=False)

    def __str__(self) -> str:
        return "(" + " ".join((self.function, *self.args)) + ")"


@dataclass(frozen=True, slots=True)
class Metric:
    """``(:metric minimize|maximize expression)``."""

    direction: str
    expression: NumExpr
    line: int = field(default=0, compare=False)

    def __str__(self) -> str:
        return f"(:metric {self.direction} {self.expression})"


@dataclass(frozen=True)
class Problem:
    """A parsed PDDL problem.

    Attributes
    ----------
    name, domain_name
        The problem's name and the domain name it declares.
    objects
        Problem objects in source order (domain constants are not repeated here).
    init
        Initial facts (ground atoms), in source order, duplicates removed.
    values
        Numeric initial values, in source order.
    goal
        The goal condition (``None`` when the problem has none).
    metric
        The metric, if any.
    source
        The file it was read from (or ``"<string>"``).
    """

    name: str
    domain_name: str
    objects: tuple[ObjectDecl, ...]
    init: tuple[Atom, ...]
    values: tuple[InitValue, ...]
    goal: Condition | None
    metric: Metric | None
    source: str = "<string>"
    object_types: Mapping[str, str] = field(default_factory=dict, compare=False)


class _ProblemParser:
    def __init__(self, domain: Domain, source: str) -> None:
        self.domain = domain
        self.source = source

    def error(self, message: str, node: SExpr) -> PddlSyntaxError:
        return PddlSyntaxError(message, source=self.source, line=node.line, column=node.column)

    def unsupported(self, message: str, node: SExpr) -> UnsupportedPddlError:
        return UnsupportedPddlError(message, source=self.source, line=node.line, column=node.column)

    def parse(self, text: str) -> Problem:
        nodes = parse_sexprs(text, self.source)
        if not nodes:
            raise PddlSyntaxError(
                "empty file: expected (define (problem ...) ...)", source=self.source
            )
        if len(nodes) > 1:
            raise self.error("unexpected text after the problem definition", nodes[1])
        root = nodes[0]
        if not isinstance(root, SList) or root.head() != "define" or len(root) < 2:
            raise self.error("expected (define (problem NAME) ...)", root)
        header = root.items[1]
        if not isinstance(header, SList) or header.head() != "problem" or len(header) != 2:
            if isinstance(header, SList) and header.head() == "domain":
                raise self.error("this is a domain file, expected a problem", header)
            raise self.error("expected (problem NAME) after 'define'", header)
        name_sym = header.items[1]
        if not isinstance(name_sym, Symbol):
            raise self.error("expected a problem name", name_sym)

        sections: dict[str, SList] = {}
        for node in root.items[2:]:
            if (
                not isinstance(node, SList)
                or not node.items
                or not isinstance(node.items[0], Symbol)
            ):
                raise self.error("expected a problem section such as (:init ...)", node)
            key = node.items[0].value
            if key in (":domain", ":requirements", ":objects", ":init", ":goal", ":metric"):
                if key in sections:
                    raise self.error(f"section {key} appears twice", node)
                sections[key] = node
            elif key in (":constraints", ":length"):
                raise self.unsupported(f"{key} is not supported", node)
            else:
                raise self.error(f"unknown problem section {node.items[0].text!r}", node)

        if ":domain" not in sections:
            raise self.error("the problem has no (:domain NAME)", root)
        dom = sections[":domain"]
        if len(dom) != 2 or not isinstance(dom.items[1], Symbol):
            raise self.error("expected (:domain NAME)", dom)
        domain_name = dom.items[1].value

        if ":requirements" in sections:
            for item in sections[":requirements"].items[1:]:
                if not isinstance(item, Symbol) or not item.is_keyword:
                    raise self.error("expected requirement flags such as :typing", item)
                if item.value not in SUPPORTED_REQUIREMENTS:
                    raise self.unsupported(f"requirement {item.text} is not supported", item)

        objects = self._objects(sections.get(":objects"))
        object_types: dict[str, str] = dict(self.domain.constants)
        for o in objects:
            object_types[o.name] = o.type
        ctx = FormulaContext(
            source=self.source,
            predicates=self.domain.predicates,
            functions=self.domain.functions,
            objects=object_types,
            types=frozenset(self.domain.types),
        )
        init, values = self._init(sections.get(":init"), ctx, object_types)
        goal: Condition | None = None
        if ":goal" in sections:
            g = sections[":goal"]
            if len(g) != 2:
                raise self.error("expected (:goal CONDITION)", g)
            goal = parse_condition(g.items[1], {}, ctx)
            self._check_condition_types(goal, object_types)
        metric = self._metric(sections.get(":metric"), ctx)
        return Problem(
            name=name_sym.value,
            domain_name=domain_name,
            objects=tuple(objects),
            init=tuple(init),
            values=tuple(values),
            goal=goal,
            metric=metric,
            source=self.source,
            object_types=MappingProxyType(object_types),
        )

    def _objects(self, node: SList | None) -> list[ObjectDecl]:
        if node is None:
            return []
        out: list[ObjectDecl] = []
        seen: dict[str, int] = {}
        for p in parse_typed_list(node.items[1:], self.source, variables=False, what=":objects"):
            if len(p.types) != 1:
                raise UnsupportedPddlError(
                    f"object {p.name!r}: (either ...) types are not supported for objects",
                    source=self.source,
                    line=p.line,
                )
            t = p.types[0]
            if t not in self.domain.types:
                raise PddlSyntaxError(
                    f"object {p.name!r} has type {t!r}, which domain {self.domain.name!r} "
                    "does not declare",
                    source=self.source,
                    line=p.line,
                )
            if p.name in seen:
                raise PddlSyntaxError(
                    f"object {p.name!r} is declared twice (first on line {seen[p.name]})",
                    source=self.source,
                    line=p.line,
                )
            if p.name in self.domain.constants:
                raise PddlSyntaxError(
                    f"object {p.name!r} is already a constant of the domain",
                    source=self.source,
                    line=p.line,
                )
            seen[p.name] = p.line
            out.append(ObjectDecl(p.name, t, p.line))
        return out

    def _check_args(
        self,
        what: str,
        args: tuple[str, ...],
        types: tuple[tuple[str, ...], ...],
        object_types: Mapping[str, str],
        line: int,
    ) -> None:
        for i, (arg, expected) in enumerate(zip(args, types, strict=True), start=1):
            actual = object_types.get(arg)
            if actual is None:  # a variable bound by a quantifier: typed by construction
                continue
            if not self.domain.is_subtype(actual, expected):
                want = expected[0] if len(expected) == 1 else "(either " + " ".join(expected) + ")"
                raise PddlSyntaxError(
                    f"{what}: argument {i} {arg!r} has type {actual!r}, expected {want!r}",
                    source=self.source,
                    line=line,
                )

    def _check_condition_types(self, cond: Condition, object_types: Mapping[str, str]) -> None:
        if isinstance(cond, Atom):
            decl = self.domain.predicates[cond.predicate]
            self._check_args(
                str(cond),
                cond.args,
                tuple(p.types for p in decl.parameters),
                object_types,
                cond.line,
            )
        elif isinstance(cond, (And, Or)):
            for c in cond.operands:
                self._check_condition_types(c, object_types)
        elif isinstance(cond, Not):
            self._check_condition_types(cond.operand, object_types)
        elif isinstance(cond, Imply):
            self._check_condition_types(cond.antecedent, object_types)
            self._check_condition_types(cond.consequent, object_types)
        elif isinstance(cond, (Forall, Exists)):
            self._check_condition_types(cond.body, object_types)

    def _init(
        self, node: SList | None, ctx: FormulaContext, object_types: Mapping[str, str]
    ) -> tuple[list[Atom], list[InitValue]]:
        atoms: list[Atom] = []
        seen_atoms: set[Atom] = set()
        values: list[InitValue] = []
        seen_values: dict[tuple[str, tuple[str, ...]], InitValue] = {}
        if node is None:
            return atoms, values
        for item in node.items[1:]:
            if (
                not isinstance(item, SList)
                or not item.items
                or not isinstance(item.items[0], Symbol)
            ):
                raise self.error("expected an initial fact such as (p a b) or (= (f a) 1)", item)
            head = item.items[0].value
            if head == "at" and "at" not in self.domain.predicates:
                raise self.unsupported("timed initial literals (at T ...) are not supported", item)
            if head == "=":
                values.append(self._init_value(item, ctx, object_types, seen_values))
                continue
            if head == "not":
                raise self.unsupported(
                    "negative initial facts are not supported (absent facts are false)", item
                )
            cond = parse_condition(item, {}, ctx)
            if not isinstance(cond, Atom):
                raise self.error(f"expected a ground atom, got {str(item)[:50]!r}", item)
            self._check_condition_types(cond, object_types)
            if cond not in seen_atoms:
                seen_atoms.add(cond)
                atoms.append(cond)
        return atoms, values

    def _init_value(
        self,
        item: SList,
        ctx: FormulaContext,
        object_types: Mapping[str, str],
        seen: dict[tuple[str, tuple[str, ...]], InitValue],
    ) -> InitValue:
        if len(item) != 3:
            raise self.error("expected (= (function args...) number)", item)
        target, value_node = item.items[1], item.items[2]
        args: tuple[str, ...] = ()
        if isinstance(target, Symbol):
            decl = self.domain.functions.get(target.value)
            if decl is None or decl.arity != 0:
                raise self.error(f"expected a fluent such as (f a), got {target.text!r}", target)
            fname = decl.name
        else:
            if not target.items or not isinstance(target.items[0], Symbol):
                raise self.error("expected a fluent such as (f a)", target)
            fsym = target.items[0]
            decl = self.domain.functions.get(fsym.value)
            if decl is None:
                if fsym.value in self.domain.predicates:
                    raise self.error(f"{fsym.text!r} is a predicate, not a function", target)
                raise self.error(f"unknown function {fsym.text!r}", target)
            arg_syms = target.items[1:]
            names: list[str] = []
            for a in arg_syms:
                if not isinstance(a, Symbol) or a.is_variable:
                    raise self.error("expected object names as function arguments", a)
                if a.value not in object_types:
                    raise self.error(f"unknown object {a.text!r}", a)
                names.append(a.value)
            if len(names) != decl.arity:
                raise self.error(
                    f"function {decl.name} takes {decl.arity} argument(s), got {len(names)}", target
                )
            fname, args = decl.name, tuple(names)
            self._check_args(
                f"({fname} {' '.join(args)})",
                args,
                tuple(p.types for p in decl.parameters),
                object_types,
                target.line,
            )
        if not isinstance(value_node, Symbol):
            raise self.unsupported(
                "initial values must be numbers (expressions and object fluents are not supported)",
                value_node,
            )
        value = parse_number(value_node, self.source)
        key = (fname, args)
        previous = seen.get(key)
        iv = InitValue(fname, args, value, item.line)
        if previous is not None:
            if previous.value != value:
                raise self.error(
                    f"{iv} is given two values ({previous.value} on line {previous.line}, "
                    f"and {value})",
                    item,
                )
            return previous
        seen[key] = iv
        return iv

    def _metric(self, node: SList | None, ctx: FormulaContext) -> Metric | None:
        if node is None:
            return None
        if len(node) != 3 or not isinstance(node.items[1], Symbol):
            raise self.error("expected (:metric minimize|maximize EXPRESSION)", node)
        direction = node.items[1].value
        if direction not in ("minimize", "maximize"):
            raise self.error(f"expected minimize or maximize, got {node.items[1].text!r}", node)
        mctx = FormulaContext(
            source=ctx.source,
            predicates=ctx.predicates,
            functions=ctx.functions,
            objects=ctx.objects,
            types=ctx.types,
            allow_total_time=True,
        )
        expr = parse_numeric_expression(node.items[2], {}, mctx)
        return Metric(direction, expr, node.line)


def parse_problem(text: str, domain: Domain, source: str = "<string>") -> Problem:
    """Parse PDDL problem text against ``domain``.

    Raises
    ------
    PddlSyntaxError
        On malformed text or on anything inconsistent with the domain (unknown
        types, predicates, functions or objects, wrong arity or types), naming
        the line.
    UnsupportedPddlError
        On constructs outside the supported fragment (timed initial literals,
        constraints, preferences).
    """
    return _ProblemParser(domain, source).parse(text)


def read_problem(path: str | Path, domain: Domain) -> Problem:
    """Read and parse a PDDL problem file (see :func:`parse_problem`)."""
    p = Path(path)
    text = read_pddl_text(p)
    return parse_problem(text, domain, str(p))
