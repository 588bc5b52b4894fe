"""PDDL2.1 domains: an immutable AST and its parser.

:func:`parse_domain` reads a domain with typing (a type hierarchy, ``either``
in parameters), constants, predicates, numeric functions, durative actions
(``at start`` / ``over all`` / ``at end`` conditions, ``at start`` / ``at end``
effects, duration constraints ``(= ?duration e)``, ``<=``, ``>=``, ``<``,
``>`` and ``and`` of them) and plain ``:action`` definitions.  Formulas use
the classes of :mod:`cpfleet.pddl.formula`.

Two quirks of the published ICAPS 2019 domain are read as VAL reads them:

* a predicate declaration may repeat a parameter name
  (``(close_to ?wp - waypoint ?wp - waypoint)``): only the argument types of a
  predicate matter;
* a dash glued to a type (``?asv_wamv -robot-surface``) is the type marker
  followed by the type, since a PDDL name cannot start with ``-``.

Constructs outside the supported fragment (derived predicates, processes,
events, conditional or quantified effects, timed initial literals,
preferences, object fluents ...) raise
:class:`~cpfleet.exceptions.UnsupportedPddlError` naming the construct and
its line; malformed text raises :class:`~cpfleet.exceptions.PddlSyntaxError`.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from enum import StrEnum
from pathlib import Path
from types import MappingProxyType
from typing import TypeAlias

from cpfleet.exceptions import PddlSyntaxError, UnsupportedPddlError
from cpfleet.pddl.formula import (
    COMPARISON_OPERATORS,
    Condition,
    Effect,
    FormulaContext,
    FunctionDecl,
    NumExpr,
    Parameter,
    PredicateDecl,
    conjuncts,
    parse_condition,
    parse_effect,
    parse_numeric_expression,
    parse_typed_list,
    split_typed_symbols,
)
from cpfleet.pddl.sexpr import SExpr, SList, Symbol, parse_sexprs, read_pddl_text

__all__ = [
    "SUPPORTED_REQUIREMENTS",
    "ActionSchema",
    "Domain",
    "DurationConstraint",
    "DurativeAction",
    "InstantAction",
    "TimedCondition",
    "TimedEffect",
    "Timing",
    "parse_domain",
    "read_domain",
]

#: Requirement flags the parser accepts.  ``:adl`` and ``:conditional-effects``
#: are accepted as flags; a conditional effect itself is still unsupported.
SUPPORTED_REQUIREMENTS = frozenset(
    {
        ":strips",
        ":typing",
        ":negative-preconditions",
        ":disjunctive-preconditions",
        ":equality",
        ":existential-preconditions",
        ":universal-preconditions",
        ":quantified-preconditions",
        ":conditional-effects",
        ":adl",
        ":fluents",
        ":numeric-fluents",
        ":action-costs",
        ":durative-actions",
        ":duration-inequalities",
        ":time",
    }
)
_UNSUPPORTED_REQUIREMENTS = frozenset(
    {
        ":continuous-effects",
        ":derived-predicates",
        ":timed-initial-literals",
        ":timed-initial-fluents",
        ":preferences",
        ":constraints",
        ":object-fluents",
        ":supply-demand",
    }
)


class Timing(StrEnum):
    """When a condition or effect of a durative action applies."""

    START = "at start"
    OVER_ALL = "over all"
    END = "at end"


@dataclass(frozen=True, slots=True)
class TimedCondition:
    """A top-level conjunct of a durative action's condition: ``(at start (p ?x))``."""

    timing: Timing
    condition: Condition
    line: int = field(default=0, compare=False)

    def __str__(self) -> str:
        return f"({self.timing.value} {self.condition})"


@dataclass(frozen=True, slots=True)
class TimedEffect:
    """One effect of a durative action with its timing (``START`` or ``END``)."""

    timing: Timing
    effect: Effect
    line: int = field(default=0, compare=False)

    def __str__(self) -> str:
        return f"({self.timing.value} {self.effect})"


@dataclass(frozen=True, slots=True)
class DurationConstraint:
    """``(op ?duration value)`` with ``op`` one of ``= <= >= < >``."""

    op: str
    value: NumExpr
    line: int = field(default=0, compare=False)

    def __str__(self) -> str:
        return f"({self.op} ?duration {self.value})"


@dataclass(frozen=True)
class DurativeAction:
    """A durative action schema.

    Attributes
    ----------
    name
        Action name (lower case).
    parameters
        Typed parameters in order.
    duration
        Duration constraints, all of which must hold.
    conditions
        Top-level conjuncts of ``:condition``, each with its timing.
    effects
        Effects, each with its timing.
    line
        Line of the definition.
    """

    name: str
    parameters: tuple[Parameter, ...]
    duration: tuple[DurationConstraint, ...]
    conditions: tuple[TimedCondition, ...]
    effects: tuple[TimedEffect, ...]
    line: int = field(default=0, compare=False)

    def conditions_at(self, timing: Timing) -> tuple[TimedCondition, ...]:
        """The conditions with the given timing, in source order."""
        return tuple(c for c in self.conditions if c.timing is timing)

    def effects_at(self, timing: Timing) -> tuple[Effect, ...]:
        """The effects with the given timing, in source order."""
        return tuple(e.effect for e in self.effects if e.timing is timing)


@dataclass(frozen=True)
class InstantAction:
    """A plain (instantaneous) ``:action`` schema.

    ``precondition`` holds the top-level conjuncts of ``:precondition``.
    """

    name: str
    parameters: tuple[Parameter, ...]
    precondition: tuple[Condition, ...]
    effects: tuple[Effect, ...]
    line: int = field(default=0, compare=False)


ActionSchema: TypeAlias = DurativeAction | InstantAction


@dataclass(frozen=True)
class Domain:
    """A parsed PDDL domain.

    Attributes
    ----------
    name
        Domain name.
    requirements
        Requirement flags as written (lower case).
    types
        Every type and its parent (``object`` has parent ``None``).
    constants
        Domain constants and their types.
    predicates, functions, actions
        Declarations by name, in source order.
    source
        The file it was read from (or ``"<string>"``).
    """

    name: str
    requirements: tuple[str, ...]
    types: Mapping[str, str | None]
    constants: Mapping[str, str]
    predicates: Mapping[str, PredicateDecl]
    functions: Mapping[str, FunctionDecl]
    actions: Mapping[str, ActionSchema]
    source: str = "<string>"

    def ancestors(self, type_name: str) -> tuple[str, ...]:
        """``type_name`` and its ancestors up to ``object``."""
        out = [type_name]
        parent = self.types.get(type_name)
        while parent is not None:
            out.append(parent)
            parent = self.types.get(parent)
        return tuple(out)

    def is_subtype(self, type_name: str, of: str | tuple[str, ...]) -> bool:
        """Whether ``type_name`` is ``of`` or below it (any of them, for an ``either``)."""
        targets = (of,) if isinstance(of, str) else of
        ancestors = self.ancestors(type_name)
        return any(t in ancestors for t in targets)


# ---------------------------------------------------------------------------
# Parser
# ---------------------------------------------------------------------------


class _DomainParser:
    def __init__(self, source: str) -> None:
        self.source = source

    def error(self, message: str, node: SExpr) -> PddlSyntaxError:
        return PddlSyntaxError(message, source=self.source, line=node.line, column=node.column)

    def unsupported(self, message: str, node: SExpr) -> UnsupportedPddlError:
        return UnsupportedPddlError(message, source=self.source, line=node.line, column=node.column)

    # -- top level --------------------------------------------------------

    def parse(self, text: str) -> Domain:
        nodes = parse_sexprs(text, self.source)
        if not nodes:
            raise PddlSyntaxError(
                "empty file: expected (define (domain ...) ...)", source=self.source
            )
        if len(nodes) > 1:
            raise self.error("unexpected text after the domain definition", nodes[1])
        root = nodes[0]
        if not isinstance(root, SList) or root.head() != "define" or len(root) < 2:
            raise self.error("expected (define (domain NAME) ...)", root)
        header = root.items[1]
        if (
            not isinstance(header, SList)
            or header.head() != "domain"
            or len(header) != 2
            or not isinstance(header.items[1], Symbol)
        ):
            if isinstance(header, SList) and header.head() == "problem":
                raise self.error("this is a problem file, expected a domain", header)
            raise self.error("expected (domain NAME) after 'define'", header)
        name_sym = header.items[1]
        assert isinstance(name_sym, Symbol)
        name = name_sym.value

        sections: dict[str, SList] = {}
        action_nodes: list[SList] = []
        for node in root.items[2:]:
            if (
                not isinstance(node, SList)
                or not node.items
                or not isinstance(node.items[0], Symbol)
            ):
                raise self.error("expected a domain section such as (:predicates ...)", node)
            key = node.items[0].value
            if key in (":action", ":durative-action"):
                action_nodes.append(node)
            elif key in (":requirements", ":types", ":constants", ":predicates", ":functions"):
                if key in sections:
                    raise self.error(f"section {key} appears twice", node)
                sections[key] = node
            elif key in (":derived", ":process", ":event", ":constraints"):
                raise self.unsupported(f"{key} is not supported", node)
            else:
                raise self.error(f"unknown domain section {node.items[0].text!r}", node)

        requirements = self._requirements(sections.get(":requirements"))
        types = self._types(sections.get(":types"))
        constants = self._constants(sections.get(":constants"), types)
        predicates = self._predicates(sections.get(":predicates"), types)
        functions = self._functions(sections.get(":functions"), types)
        for fname, decl in functions.items():
            if fname in predicates:
                raise PddlSyntaxError(
                    f"{fname!r} is declared both as a predicate and as a function",
                    source=self.source,
                    line=decl.line,
                )
        base_ctx = FormulaContext(
            source=self.source,
            predicates=predicates,
            functions=functions,
            objects=frozenset(constants),
            types=frozenset(types),
        )
        actions: dict[str, ActionSchema] = {}
        for node in action_nodes:
            schema = self._action(node, base_ctx, types)
            if schema.name in actions:
                raise self.error(f"action {schema.name!r} is defined twice", node)
            actions[schema.name] = schema
        return Domain(
            name=name,
            requirements=requirements,
            types=MappingProxyType(types),
            constants=MappingProxyType(constants),
            predicates=MappingProxyType(predicates),
            functions=MappingProxyType(functions),
            actions=MappingProxyType(actions),
            source=self.source,
        )

    # -- declarations -----------------------------------------------------

    def _requirements(self, node: SList | None) -> tuple[str, ...]:
        if node is None:
            return ()
        out: list[str] = []
        for item in node.items[1:]:
            if not isinstance(item, Symbol) or not item.is_keyword:
                raise self.error("expected requirement flags such as :typing", item)
            if item.value in _UNSUPPORTED_REQUIREMENTS:
                raise self.unsupported(f"requirement {item.text} is not supported", item)
            if item.value not in SUPPORTED_REQUIREMENTS:
                raise self.unsupported(f"unknown requirement {item.text}", item)
            out.append(item.value)
        return tuple(out)

    def _types(self, node: SList | None) -> dict[str, str | None]:
        types: dict[str, str | None] = {"object": None}
        if node is None:
            return types
        lines: dict[str, int] = {}
        for p in parse_typed_list(node.items[1:], self.source, variables=False, what=":types"):
            if len(p.types) != 1:
                raise UnsupportedPddlError(
                    f"type {p.name!r}: (either ...) as a parent type is not supported",
                    source=self.source,
                    line=p.line,
                )
            if p.name == "number":
                raise PddlSyntaxError(
                    "'number' is reserved and cannot be declared as a type",
                    source=self.source,
                    line=p.line,
                )
            if p.name == "object":
                if p.types[0] != "object":
                    raise PddlSyntaxError(
                        "type 'object' cannot have a parent", source=self.source, line=p.line
                    )
                continue
            parent = p.types[0]
            old = types.get(p.name)
            if p.name in types and parent != "object" and old not in (parent, "object"):
                raise PddlSyntaxError(
                    f"type {p.name!r} declared with two parents "
                    f"({old!r} on line {lines.get(p.name, '?')} and {parent!r})",
                    source=self.source,
                    line=p.line,
                )
            if p.name not in types or parent != "object":
                types[p.name] = parent
            lines.setdefault(p.name, p.line)
            if parent not in types:
                types[parent] = "object"  # a parent used before (or without) its declaration
                lines.setdefault(parent, p.line)
        for t in types:
            seen = {t}
            up = types[t]
            while up is not None:
                if up in seen:
                    raise PddlSyntaxError(
                        f"the type hierarchy has a cycle through {t!r}",
                        source=self.source,
                        line=lines.get(t),
                    )
                seen.add(up)
                up = types.get(up)
        return types

    def _check_types(self, params: list[Parameter], types: Mapping[str, object], what: str) -> None:
        for p in params:
            for t in p.types:
                if t not in types:
                    raise PddlSyntaxError(
                        f"{what}: unknown type {t!r} of {p.name}", source=self.source, line=p.line
                    )

    def _constants(self, node: SList | None, types: Mapping[str, object]) -> dict[str, str]:
        if node is None:
            return {}
        params = parse_typed_list(node.items[1:], self.source, variables=False, what=":constants")
        self._check_types(params, types, ":constants")
        out: dict[str, str] = {}
        for p in params:
            if len(p.types) != 1:
                raise UnsupportedPddlError(
                    f"constant {p.name!r}: (either ...) types are not supported for objects",
                    source=self.source,
                    line=p.line,
                )
            if p.name in out:
                raise PddlSyntaxError(
                    f"constant {p.name!r} is declared twice", source=self.source, line=p.line
                )
            out[p.name] = p.types[0]
        return out

    def _skeleton(
        self, node: SExpr, what: str, types: Mapping[str, object]
    ) -> tuple[str, list[Parameter], SList]:
        if not isinstance(node, SList) or not node.items or not isinstance(node.items[0], Symbol):
            raise self.error(f"expected a {what} declaration such as (name ?x - type)", node)
        head = node.items[0]
        if head.is_variable or head.is_keyword or head.value == "-":
            raise self.error(f"invalid {what} name {head.text!r}", head)
        params = parse_typed_list(
            node.items[1:], self.source, variables=True, what=f"{what} {head.value}"
        )
        self._check_types(params, types, f"{what} {head.value}")
        return head.value, params, node

    def _predicates(
        self, node: SList | None, types: Mapping[str, object]
    ) -> dict[str, PredicateDecl]:
        out: dict[str, PredicateDecl] = {}
        if node is None:
            return out
        for item in node.items[1:]:
            name, params, lst = self._skeleton(item, "predicate", types)
            if name in out:
                raise self.error(f"predicate {name!r} is declared twice", lst)
            out[name] = PredicateDecl(name, tuple(params), lst.line)
        return out

    def _functions(
        self, node: SList | None, types: Mapping[str, object]
    ) -> dict[str, FunctionDecl]:
        out: dict[str, FunctionDecl] = {}
        if node is None:
            return out
        pending: list[FunctionDecl] = []
        items = split_typed_symbols(node.items[1:], self.source)
        i = 0
        while i < len(items):
            item = items[i]
            if isinstance(item, Symbol) and item.value == "-":
                if not pending or i + 1 >= len(items):
                    raise self.error("':functions': misplaced '-'", item)
                rtype = items[i + 1]
                if not isinstance(rtype, Symbol) or rtype.value != "number":
                    raise self.unsupported(
                        f"functions of type {str(rtype)!r} (object fluents) are not supported",
                        rtype,
                    )
                pending = []
                i += 2
                continue
            name, params, lst = self._skeleton(item, "function", types)
            if name in out:
                raise self.error(f"function {name!r} is declared twice", lst)
            decl = FunctionDecl(name, tuple(params), lst.line)
            out[name] = decl
            pending.append(decl)
            i += 1
        return out

    # -- actions ----------------------------------------------------------

    def _action(
        self, node: SList, base_ctx: FormulaContext, types: Mapping[str, object]
    ) -> ActionSchema:
        keyword = node.items[0]
        assert isinstance(keyword, Symbol)
        durative = keyword.value == ":durative-action"
        if len(node) < 2 or not isinstance(node.items[1], Symbol) or node.items[1].is_keyword:
            raise self.error(f"expected an action name after {keyword.text}", node)
        name_sym = node.items[1]
        assert isinstance(name_sym, Symbol)
        name = name_sym.value
        allowed = (
            (":parameters", ":duration", ":condition", ":effect")
            if durative
            else (":parameters", ":precondition", ":effect")
        )
        fields: dict[str, SExpr] = {}
        rest = node.items[2:]
        if len(rest) % 2 != 0:
            raise self.error(f"action {name}: expected ':keyword value' pairs", node)
        for key, value in zip(rest[::2], rest[1::2], strict=True):
            if not isinstance(key, Symbol) or not key.is_keyword:
                raise self.error(f"action {name}: expected a keyword such as :parameters", key)
            if key.value not in allowed:
                if key.value in (":condition", ":precondition", ":duration"):
                    raise self.error(
                        f"action {name}: {key.text} is not allowed in {keyword.text}", key
                    )
                raise self.error(f"action {name}: unknown keyword {key.text}", key)
            if key.value in fields:
                raise self.error(f"action {name}: {key.text} appears twice", key)
            fields[key.value] = value

        params: list[Parameter] = []
        if ":parameters" in fields:
            plist = fields[":parameters"]
            if not isinstance(plist, SList):
                raise self.error(f"action {name}: :parameters must be a list", plist)
            params = parse_typed_list(
                plist.items, self.source, variables=True, what=f"parameters of {name}"
            )
            self._check_types(params, types, f"parameters of {name}")
        scope: dict[str, tuple[str, ...]] = {}
        for p in params:
            if p.name in scope:
                raise PddlSyntaxError(
                    f"action {name}: parameter {p.name} appears twice",
                    source=self.source,
                    line=p.line,
                )
            scope[p.name] = p.types

        if not durative:
            ctx = base_ctx
            pre: tuple[Condition, ...] = ()
            if ":precondition" in fields and not _is_empty(fields[":precondition"]):
                pre = conjuncts(parse_condition(fields[":precondition"], scope, ctx))
            effs: list[Effect] = []
            if ":effect" in fields and not _is_empty(fields[":effect"]):
                effs = parse_effect(fields[":effect"], scope, ctx)
            return InstantAction(name, tuple(params), pre, tuple(effs), node.line)

        ctx = FormulaContext(
            source=base_ctx.source,
            predicates=base_ctx.predicates,
            functions=base_ctx.functions,
            objects=base_ctx.objects,
            types=base_ctx.types,
            allow_duration=True,
        )
        if ":duration" not in fields:
            raise self.error(f"durative action {name} has no :duration", node)
        duration = self._duration(fields[":duration"], scope, base_ctx, name)
        conditions: list[TimedCondition] = []
        if ":condition" in fields and not _is_empty(fields[":condition"]):
            conditions = self._timed_conditions(fields[":condition"], scope, ctx, name)
        effects: list[TimedEffect] = []
        if ":effect" in fields and not _is_empty(fields[":effect"]):
            effects = self._timed_effects(fields[":effect"], scope, ctx, name)
        return DurativeAction(
            name, tuple(params), duration, tuple(conditions), tuple(effects), node.line
        )

    def _duration(
        self,
        node: SExpr,
        scope: Mapping[str, tuple[str, ...]],
        ctx: FormulaContext,
        name: str,
    ) -> tuple[DurationConstraint, ...]:
        if not isinstance(node, SList) or not node.items or not isinstance(node.items[0], Symbol):
            raise self.error(
                f"action {name}: expected a duration constraint (= ?duration ...)", node
            )
        head = node.items[0].value
        if head == "and":
            out: list[DurationConstraint] = []
            for item in node.items[1:]:
                out.extend(self._duration(item, scope, ctx, name))
            return tuple(out)
        if head == "at":
            raise self.unsupported(
                f"action {name}: timed duration constraints (at start/at end) are not supported",
                node,
            )
        if head not in COMPARISON_OPERATORS or len(node) != 3:
            raise self.error(
                f"action {name}: expected (= ?duration value), (<= ?duration value) or "
                f"(>= ?duration value), got {str(node)[:50]!r}",
                node,
            )
        var = node.items[1]
        if not isinstance(var, Symbol) or var.value != "?duration":
            raise self.error(f"action {name}: a duration constraint must constrain ?duration", var)
        value = parse_numeric_expression(node.items[2], scope, ctx)
        return (DurationConstraint(head, value, node.line),)

    def _timed_conditions(
        self,
        node: SExpr,
        scope: Mapping[str, tuple[str, ...]],
        ctx: FormulaContext,
        name: str,
    ) -> list[TimedCondition]:
        if not isinstance(node, SList) or not node.items or not isinstance(node.items[0], Symbol):
            raise self.error(f"action {name}: expected a condition", node)
        head = node.items[0].value
        if head == "and":
            out: list[TimedCondition] = []
            for item in node.items[1:]:
                out.extend(self._timed_conditions(item, scope, ctx, name))
            return out
        timing = self._timing(node, name, "condition", allow_over_all=True)
        cond = parse_condition(node.items[2], scope, ctx)
        return [TimedCondition(timing, c, node.line) for c in conjuncts(cond)]

    def _timed_effects(
        self,
        node: SExpr,
        scope: Mapping[str, tuple[str, ...]],
        ctx: FormulaContext,
        name: str,
    ) -> list[TimedEffect]:
        if not isinstance(node, SList) or not node.items or not isinstance(node.items[0], Symbol):
            raise self.error(f"action {name}: expected an effect", node)
        head = node.items[0].value
        if head == "and":
            out: list[TimedEffect] = []
            for item in node.items[1:]:
                out.extend(self._timed_effects(item, scope, ctx, name))
            return out
        if head in ("forall", "when"):
            raise self.unsupported(f"action {name}: '{head}' effects are not supported", node)
        timing = self._timing(node, name, "effect", allow_over_all=False)
        return [TimedEffect(timing, e, node.line) for e in parse_effect(node.items[2], scope, ctx)]

    def _timing(self, node: SList, name: str, what: str, *, allow_over_all: bool) -> Timing:
        words = node.items[:2]
        if (
            len(node) == 3
            and all(isinstance(w, Symbol) for w in words)
            and isinstance(node.items[2], SList)
        ):
            key = f"{words[0].value} {words[1].value}"  # type: ignore[union-attr]
            if key == "at start":
                return Timing.START
            if key == "at end":
                return Timing.END
            if key == "over all":
                if allow_over_all:
                    return Timing.OVER_ALL
                raise self.unsupported(
                    f"action {name}: continuous effects (over all) are not supported", node
                )
        raise self.error(
            f"action {name}: each {what} of a durative action must be "
            f"(at start ...), {'(over all ...), ' if allow_over_all else ''}or (at end ...); "
            f"got {str(node)[:50]!r}",
            node,
        )


def _is_empty(node: SExpr) -> bool:
    return isinstance(node, SList) and (len(node) == 0 or (len(node) == 1 and node.head() == "and"))


def parse_domain(text: str, source: str = "<string>") -> Domain:
    """Parse PDDL domain text.

    Parameters
    ----------
    text
        The domain's PDDL text.
    source
        File name (or description) used in error messages.

    Raises
    ------
    PddlSyntaxError
        On malformed text or references to undeclared names, naming the line.
    UnsupportedPddlError
        On constructs outside the supported fragment, naming the construct and line.
    """
    return _DomainParser(source).parse(text)


def read_domain(path: str | Path) -> Domain:
    """Read and parse a PDDL domain file (see :func:`parse_domain`)."""
    p = Path(path)
    text = read_pddl_text(p)
    return parse_domain(text, str(p))
