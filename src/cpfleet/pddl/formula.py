"""PDDL formulas: numeric expressions, conditions and effects, and their parser.

The classes here are the shared vocabulary of :mod:`cpfleet.pddl.domain` (action
conditions, effects and durations) and :mod:`cpfleet.pddl.task` (goals, numeric
initial values, metrics).  Every node is immutable, prints back as PDDL text
(``str(node)``) and keeps the line of its opening parenthesis.

Terms are plain strings: a variable is written with its ``?`` (``"?rov"``), an
object by its lower-case name (``"rexrov1"``).  Numbers are exact
:class:`fractions.Fraction` values read from their decimal text, so ``0.33``
is ``33/100``.

The parser accepts the PDDL2.1 fragment cpfleet supports:

* numeric expressions with ``+ - * /`` (``+`` and ``*`` n-ary, unary ``-``),
  numbers, fluents, ``?duration`` (inside durative actions) and
  ``total-time`` (in metrics);
* conditions with ``and or not imply forall exists``, comparisons
  ``< <= = >= >`` and equality ``=`` between objects;
* effects: atoms, ``not``, ``assign increase decrease scale-up scale-down``.

Anything else (conditional effects ``when``, quantified effects, preferences,
continuous effects ``#t`` ...) raises
:class:`~cpfleet.exceptions.UnsupportedPddlError` naming the construct and its
line; references to undeclared predicates, functions, objects or variables
raise :class:`~cpfleet.exceptions.PddlSyntaxError`.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from fractions import Fraction
from typing import TypeAlias

from cpfleet.exceptions import PddlSyntaxError, UnsupportedPddlError
from cpfleet.pddl.sexpr import SExpr, SList, Symbol

__all__ = [
    "COMPARISON_OPERATORS",
    "NUMERIC_EFFECT_OPERATORS",
    "And",
    "Arithmetic",
    "Atom",
    "Comparison",
    "Condition",
    "DurationRef",
    "Effect",
    "Equality",
    "Exists",
    "FluentTerm",
    "Forall",
    "FormulaContext",
    "FunctionDecl",
    "Imply",
    "Literal",
    "Not",
    "NumExpr",
    "Number",
    "NumericEffect",
    "Or",
    "Parameter",
    "PredicateDecl",
    "TotalTime",
    "conjuncts",
    "parse_condition",
    "parse_effect",
    "parse_number",
    "parse_numeric_expression",
    "parse_typed_list",
    "split_typed_symbols",
]

#: Comparison operators of numeric conditions.
COMPARISON_OPERATORS = ("<", "<=", "=", ">=", ">")
#: Operators of numeric effects.
NUMERIC_EFFECT_OPERATORS = ("assign", "increase", "decrease", "scale-up", "scale-down")
_ARITHMETIC = ("+", "-", "*", "/")


def _fmt_number(value: Fraction) -> str:
    """PDDL text of an exact number (decimal when it has one, else ``(/ p q)``)."""
    if value.denominator == 1:
        return str(value.numerator)
    den = value.denominator
    twos = fives = 0
    while den % 2 == 0:
        den //= 2
        twos += 1
    while den % 5 == 0:
        den //= 5
        fives += 1
    if den != 1:
        return f"(/ {value.numerator} {value.denominator})"
    digits = max(twos, fives)
    scaled = abs(value) * 10**digits
    whole, frac = divmod(scaled.numerator, 10**digits)
    sign = "-" if value < 0 else ""
    return f"{sign}{whole}.{frac:0{digits}d}"


# ---------------------------------------------------------------------------
# Declarations
# ---------------------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class Parameter:
    """A typed variable or object name: ``?rov - rexrov``.

    ``types`` holds one type, or several for ``(either t1 t2)``.
    """

    name: str
    types: tuple[str, ...]
    line: int = field(default=0, compare=False)

    def __str__(self) -> str:
        if len(self.types) == 1:
            return f"{self.name} - {self.types[0]}"
        return f"{self.name} - (either {' '.join(self.types)})"


@dataclass(frozen=True, slots=True)
class PredicateDecl:
    """A declared predicate and the types of its arguments (names do not matter)."""

    name: str
    parameters: tuple[Parameter, ...]
    line: int = field(default=0, compare=False)

    @property
    def arity(self) -> int:
        return len(self.parameters)


@dataclass(frozen=True, slots=True)
class FunctionDecl:
    """A declared numeric function (fluent) and the types of its arguments."""

    name: str
    parameters: tuple[Parameter, ...]
    line: int = field(default=0, compare=False)

    @property
    def arity(self) -> int:
        return len(self.parameters)


# ---------------------------------------------------------------------------
# Numeric expressions
# ---------------------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class Number:
    """An exact numeric constant."""

    value: Fraction
    line: int = field(default=0, compare=False)

    def __str__(self) -> str:
        return _fmt_number(self.value)


@dataclass(frozen=True, slots=True)
class FluentTerm:
    """A function applied to terms: ``(rexrov_energy ?rov)``; 0-ary: ``(circle-perimeter)``."""

    name: str
    args: tuple[str, ...]
    line: int = field(default=0, compare=False)

    def __str__(self) -> str:
        return "(" + " ".join((self.name, *self.args)) + ")"


@dataclass(frozen=True, slots=True)
class Arithmetic:
    """``(op e1 e2 ...)``: ``+`` and ``*`` over two or more operands, ``-`` and ``/``
    over two, ``-`` over one (negation)."""

    op: str
    operands: tuple[NumExpr, ...]
    line: int = field(default=0, compare=False)

    def __str__(self) -> str:
        return "(" + " ".join((self.op, *(str(o) for o in self.operands))) + ")"


@dataclass(frozen=True, slots=True)
class DurationRef:
    """``?duration``: the duration of the durative action being executed."""

    line: int = field(default=0, compare=False)

    def __str__(self) -> str:
        return "?duration"


@dataclass(frozen=True, slots=True)
class TotalTime:
    """``total-time``: the makespan of the plan (metrics only)."""

    line: int = field(default=0, compare=False)

    def __str__(self) -> str:
        return "(total-time)"


NumExpr: TypeAlias = Number | FluentTerm | Arithmetic | DurationRef | TotalTime

# ---------------------------------------------------------------------------
# Conditions
# ---------------------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class Atom:
    """A predicate applied to terms: ``(rexrov_at ?rov ?wp)``."""

    predicate: str
    args: tuple[str, ...]
    line: int = field(default=0, compare=False)

    def __str__(self) -> str:
        return "(" + " ".join((self.predicate, *self.args)) + ")"


@dataclass(frozen=True, slots=True)
class Equality:
    """Equality of two objects: ``(= ?from ?to)``."""

    left: str
    right: str
    line: int = field(default=0, compare=False)

    def __str__(self) -> str:
        return f"(= {self.left} {self.right})"


@dataclass(frozen=True, slots=True)
class Comparison:
    """A numeric comparison ``(op left right)`` with ``op`` in :data:`COMPARISON_OPERATORS`."""

    op: str
    left: NumExpr
    right: NumExpr
    line: int = field(default=0, compare=False)

    def __str__(self) -> str:
        return f"({self.op} {self.left} {self.right})"


@dataclass(frozen=True, slots=True)
class Not:
    """Negation of a condition."""

    operand: Condition
    line: int = field(default=0, compare=False)

    def __str__(self) -> str:
        return f"(not {self.operand})"


@dataclass(frozen=True, slots=True)
class And:
    """Conjunction (``(and)`` is true)."""

    operands: tuple[Condition, ...]
    line: int = field(default=0, compare=False)

    def __str__(self) -> str:
        return "(and" + "".join(" " + str(o) for o in self.operands) + ")"


@dataclass(frozen=True, slots=True)
class Or:
    """Disjunction (``(or)`` is false)."""

    operands: tuple[Condition, ...]
    line: int = field(default=0, compare=False)

    def __str__(self) -> str:
        return "(or" + "".join(" " + str(o) for o in self.operands) + ")"


@dataclass(frozen=True, slots=True)
class Imply:
    """``(imply antecedent consequent)``."""

    antecedent: Condition
    consequent: Condition
    line: int = field(default=0, compare=False)

    def __str__(self) -> str:
        return f"(imply {self.antecedent} {self.consequent})"


@dataclass(frozen=True, slots=True)
class Forall:
    """``(forall (?x - t ...) body)``: ``body`` holds for every binding of the variables."""

    variables: tuple[Parameter, ...]
    body: Condition
    line: int = field(default=0, compare=False)

    def __str__(self) -> str:
        return f"(forall ({' '.join(str(v) for v in self.variables)}) {self.body})"


@dataclass(frozen=True, slots=True)
class Exists:
    """``(exists (?x - t ...) body)``: ``body`` holds for some binding of the variables."""

    variables: tuple[Parameter, ...]
    body: Condition
    line: int = field(default=0, compare=False)

    def __str__(self) -> str:
        return f"(exists ({' '.join(str(v) for v in self.variables)}) {self.body})"


Condition: TypeAlias = Atom | Equality | Comparison | Not | And | Or | Imply | Forall | Exists

# ---------------------------------------------------------------------------
# Effects
# ---------------------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class Literal:
    """An add effect (``positive``) or a delete effect ``(not atom)``."""

    atom: Atom
    positive: bool
    line: int = field(default=0, compare=False)

    def __str__(self) -> str:
        return str(self.atom) if self.positive else f"(not {self.atom})"


@dataclass(frozen=True, slots=True)
class NumericEffect:
    """``(op fluent value)`` with ``op`` in :data:`NUMERIC_EFFECT_OPERATORS`."""

    op: str
    fluent: FluentTerm
    value: NumExpr
    line: int = field(default=0, compare=False)

    def __str__(self) -> str:
        return f"({self.op} {self.fluent} {self.value})"


Effect: TypeAlias = Literal | NumericEffect


def conjuncts(condition: Condition) -> tuple[Condition, ...]:
    """The top-level conjuncts of ``condition`` (nested ``and`` flattened)."""
    if isinstance(condition, And):
        out: list[Condition] = []
        for operand in condition.operands:
            out.extend(conjuncts(operand))
        return tuple(out)
    return (condition,)


# ---------------------------------------------------------------------------
# Parsing helpers
# ---------------------------------------------------------------------------


@dataclass(frozen=True)
class FormulaContext:
    """What the formula parser needs to resolve names.

    Parameters
    ----------
    source
        File name (or ``"<string>"``) for error messages.
    predicates, functions
        Declared predicates and functions by name.
    objects
        Names of the objects (domain constants, plus problem objects) a formula
        may mention.
    types
        Declared type names (for quantified variables).
    allow_duration
        Whether ``?duration`` may appear (inside durative actions).
    allow_total_time
        Whether ``total-time`` may appear (in metrics).
    """

    source: str
    predicates: Mapping[str, PredicateDecl]
    functions: Mapping[str, FunctionDecl]
    objects: frozenset[str] | Mapping[str, object]
    types: frozenset[str]
    allow_duration: bool = False
    allow_total_time: bool = False

    def syntax_error(self, message: str, node: SExpr) -> PddlSyntaxError:
        return PddlSyntaxError(message, source=self.source, line=node.line, column=node.column)

    def unsupported(self, message: str, node: SExpr) -> UnsupportedPddlError:
        return UnsupportedPddlError(message, source=self.source, line=node.line, column=node.column)


def _is_number_text(text: str) -> bool:
    try:
        Fraction(text)
    except (ValueError, ZeroDivisionError):
        return False
    return True


def parse_number(symbol: Symbol, source: str) -> Fraction:
    """The exact value of a number symbol (``0.33`` is ``33/100``).

    Raises
    ------
    PddlSyntaxError
        When the symbol is not a number.
    """
    try:
        return Fraction(symbol.value)
    except (ValueError, ZeroDivisionError):
        raise PddlSyntaxError(
            f"expected a number, got {symbol.text!r}",
            source=source,
            line=symbol.line,
            column=symbol.column,
        ) from None


def split_typed_symbols(items: Sequence[SExpr], source: str) -> list[SExpr]:
    """Items of a typed list with a dash glued to a type split off.

    ``?asv_wamv -robot-surface`` is read as ``?asv_wamv - robot-surface``, as
    VAL's lexer does (a name cannot start with ``-``, so ``-`` is a token of its
    own); numbers such as ``-5`` are left alone.
    """
    out: list[SExpr] = []
    for item in items:
        if (
            isinstance(item, Symbol)
            and len(item.value) > 1
            and item.value.startswith("-")
            and not _is_number_text(item.value)
        ):
            out.append(Symbol("-", item.line, item.column, "-"))
            out.append(Symbol(item.value[1:], item.line, item.column + 1, item.text[1:]))
        else:
            out.append(item)
    return out


def _parse_type_ref(node: SExpr, source: str) -> tuple[str, ...]:
    if isinstance(node, Symbol):
        if node.is_variable or node.value == "-":
            raise PddlSyntaxError(
                f"expected a type name after '-', got {node.text!r}",
                source=source,
                line=node.line,
                column=node.column,
            )
        return (node.value,)
    if node.head() != "either" or len(node) < 2:
        raise PddlSyntaxError(
            f"expected a type name or (either type ...), got {str(node)[:40]!r}",
            source=source,
            line=node.line,
            column=node.column,
        )
    names: list[str] = []
    for item in node.items[1:]:
        if not isinstance(item, Symbol) or item.is_variable:
            raise PddlSyntaxError(
                "expected type names inside (either ...)",
                source=source,
                line=item.line,
                column=item.column,
            )
        names.append(item.value)
    return tuple(names)


def parse_typed_list(
    items: Sequence[SExpr], source: str, *, variables: bool, what: str
) -> list[Parameter]:
    """Parse ``a b - t1 c - (either t2 t3) d`` into parameters (untyped ones are ``object``).

    Parameters
    ----------
    items
        The list items.
    source
        File name for error messages.
    variables
        Whether the names must be variables (``?x``) or must not be.
    what
        What the list declares, for error messages (``"parameters of rexrov_navigate"``).

    Raises
    ------
    PddlSyntaxError
        On a misplaced ``-``, a missing type or a wrong kind of name.
    """
    out: list[Parameter] = []
    pending: list[Symbol] = []
    tokens = split_typed_symbols(items, source)
    i = 0
    while i < len(tokens):
        tok = tokens[i]
        if isinstance(tok, Symbol) and tok.value == "-":
            if not pending:
                raise PddlSyntaxError(
                    f"{what}: '-' without a name before it",
                    source=source,
                    line=tok.line,
                    column=tok.column,
                )
            if i + 1 >= len(tokens):
                raise PddlSyntaxError(
                    f"{what}: '-' must be followed by a type",
                    source=source,
                    line=tok.line,
                    column=tok.column,
                )
            types = _parse_type_ref(tokens[i + 1], source)
            out.extend(Parameter(p.value, types, p.line) for p in pending)
            pending = []
            i += 2
            continue
        if not isinstance(tok, Symbol):
            raise PddlSyntaxError(
                f"{what}: expected a name, got a list {str(tok)[:40]!r}",
                source=source,
                line=tok.line,
                column=tok.column,
            )
        if variables and not tok.is_variable:
            raise PddlSyntaxError(
                f"{what}: expected a variable (?name), got {tok.text!r}",
                source=source,
                line=tok.line,
                column=tok.column,
            )
        if not variables and tok.is_variable:
            raise PddlSyntaxError(
                f"{what}: expected a name, got the variable {tok.text!r}",
                source=source,
                line=tok.line,
                column=tok.column,
            )
        if len(tok.value) < (2 if variables else 1) or tok.is_keyword:
            raise PddlSyntaxError(
                f"{what}: invalid name {tok.text!r}",
                source=source,
                line=tok.line,
                column=tok.column,
            )
        pending.append(tok)
        i += 1
    out.extend(Parameter(p.value, ("object",), p.line) for p in pending)
    return out


def _expect_list(node: SExpr, what: str, ctx: FormulaContext) -> SList:
    if not isinstance(node, SList):
        raise ctx.syntax_error(f"expected {what}, got {node.text!r}", node)
    if not node.items:
        raise ctx.syntax_error(f"expected {what}, got '()'", node)
    if not isinstance(node.items[0], Symbol):
        raise ctx.syntax_error(f"expected {what}, got a list starting with a list", node)
    return node


def _term(node: SExpr, scope: Mapping[str, tuple[str, ...]], ctx: FormulaContext) -> str:
    if not isinstance(node, Symbol):
        raise ctx.syntax_error(f"expected a variable or an object, got {str(node)[:40]!r}", node)
    if node.is_variable:
        if node.value not in scope:
            if node.value == "?duration":
                raise ctx.syntax_error("?duration is a number, not an object", node)
            raise ctx.syntax_error(f"unknown variable {node.text!r}", node)
        return node.value
    if node.value not in ctx.objects:
        raise ctx.syntax_error(f"unknown object or constant {node.text!r}", node)
    return node.value


def _fluent(node: SList, scope: Mapping[str, tuple[str, ...]], ctx: FormulaContext) -> FluentTerm:
    head = node.items[0]
    assert isinstance(head, Symbol)
    decl = ctx.functions.get(head.value)
    if decl is None:
        raise ctx.syntax_error(f"unknown function {head.text!r}", head)
    args = tuple(_term(a, scope, ctx) for a in node.items[1:])
    if len(args) != decl.arity:
        raise ctx.syntax_error(
            f"function {decl.name} takes {decl.arity} argument(s), got {len(args)}", node
        )
    return FluentTerm(decl.name, args, node.line)


def parse_numeric_expression(
    node: SExpr, scope: Mapping[str, tuple[str, ...]], ctx: FormulaContext
) -> NumExpr:
    """Parse a numeric expression (see the module docstring for the fragment).

    Raises
    ------
    PddlSyntaxError, UnsupportedPddlError
        On malformed or unsupported expressions, naming the line.
    """
    if isinstance(node, Symbol):
        if node.value == "?duration" and node.value not in scope:
            if not ctx.allow_duration:
                raise ctx.syntax_error("?duration is only allowed in durative actions", node)
            return DurationRef(node.line)
        if node.value == "total-time":
            if not ctx.allow_total_time:
                raise ctx.syntax_error("total-time is only allowed in the metric", node)
            return TotalTime(node.line)
        if node.value == "#t":
            raise ctx.unsupported("continuous effects (#t) are not supported", node)
        if _is_number_text(node.value):
            return Number(parse_number(node, ctx.source), node.line)
        decl = ctx.functions.get(node.value)
        if decl is not None and decl.arity == 0:
            return FluentTerm(decl.name, (), node.line)
        raise ctx.syntax_error(
            f"expected a number or a numeric expression, got {node.text!r}", node
        )
    lst = _expect_list(node, "a numeric expression", ctx)
    head = lst.items[0]
    assert isinstance(head, Symbol)
    op = head.value
    if op in _ARITHMETIC:
        operands = tuple(parse_numeric_expression(x, scope, ctx) for x in lst.items[1:])
        if op == "-" and len(operands) == 1:
            return Arithmetic("-", operands, lst.line)
        if op in ("-", "/") and len(operands) != 2:
            raise ctx.syntax_error(f"'{op}' takes two operands, got {len(operands)}", lst)
        if len(operands) < 2:
            raise ctx.syntax_error(f"'{op}' takes two or more operands, got {len(operands)}", lst)
        return Arithmetic(op, operands, lst.line)
    if op == "total-time" and len(lst) == 1:
        if not ctx.allow_total_time:
            raise ctx.syntax_error("total-time is only allowed in the metric", lst)
        return TotalTime(lst.line)
    if op in ("#t", "is-violated"):
        raise ctx.unsupported(f"'{head.text}' expressions are not supported", lst)
    return _fluent(lst, scope, ctx)


def _is_object_term(node: SExpr, scope: Mapping[str, tuple[str, ...]], ctx: FormulaContext) -> bool:
    if not isinstance(node, Symbol):
        return False
    if node.is_variable:
        return node.value in scope
    if _is_number_text(node.value) or node.value == "total-time":
        return False
    return not (node.value in ctx.functions and ctx.functions[node.value].arity == 0)


def _quantified_variables(
    node: SExpr, scope: Mapping[str, tuple[str, ...]], ctx: FormulaContext, what: str
) -> tuple[tuple[Parameter, ...], dict[str, tuple[str, ...]]]:
    if not isinstance(node, SList):
        raise ctx.syntax_error(f"{what}: expected a list of variables", node)
    params = parse_typed_list(node.items, ctx.source, variables=True, what=what)
    if not params:
        raise ctx.syntax_error(f"{what}: no variables", node)
    inner = dict(scope)
    for p in params:
        for t in p.types:
            if t not in ctx.types:
                raise PddlSyntaxError(
                    f"{what}: unknown type {t!r} of {p.name}", source=ctx.source, line=p.line
                )
        inner[p.name] = p.types
    return tuple(params), inner


def parse_condition(
    node: SExpr, scope: Mapping[str, tuple[str, ...]], ctx: FormulaContext
) -> Condition:
    """Parse a goal description (a condition without timing).

    Parameters
    ----------
    node
        The s-expression.
    scope
        Variables in scope and their types.
    ctx
        Declarations to resolve names.

    Raises
    ------
    PddlSyntaxError, UnsupportedPddlError
        On malformed or unsupported conditions, naming the line.
    """
    lst = _expect_list(node, "a condition", ctx)
    head = lst.items[0]
    assert isinstance(head, Symbol)
    op = head.value
    args = lst.items[1:]
    if op == "and":
        return And(tuple(parse_condition(a, scope, ctx) for a in args), lst.line)
    if op == "or":
        return Or(tuple(parse_condition(a, scope, ctx) for a in args), lst.line)
    if op == "not":
        if len(args) != 1:
            raise ctx.syntax_error(f"'not' takes one condition, got {len(args)}", lst)
        return Not(parse_condition(args[0], scope, ctx), lst.line)
    if op == "imply":
        if len(args) != 2:
            raise ctx.syntax_error(f"'imply' takes two conditions, got {len(args)}", lst)
        return Imply(
            parse_condition(args[0], scope, ctx), parse_condition(args[1], scope, ctx), lst.line
        )
    if op in ("forall", "exists"):
        if len(args) != 2:
            raise ctx.syntax_error(f"'{op}' takes a variable list and a condition", lst)
        variables, inner = _quantified_variables(args[0], scope, ctx, f"'{op}'")
        body = parse_condition(args[1], inner, ctx)
        if op == "forall":
            return Forall(variables, body, lst.line)
        return Exists(variables, body, lst.line)
    if op in COMPARISON_OPERATORS:
        if len(args) != 2:
            raise ctx.syntax_error(f"'{op}' takes two operands, got {len(args)}", lst)
        if (
            op == "="
            and _is_object_term(args[0], scope, ctx)
            and _is_object_term(args[1], scope, ctx)
        ):
            return Equality(_term(args[0], scope, ctx), _term(args[1], scope, ctx), lst.line)
        return Comparison(
            op,
            parse_numeric_expression(args[0], scope, ctx),
            parse_numeric_expression(args[1], scope, ctx),
            lst.line,
        )
    if op in ("at", "over") and op not in ctx.predicates:
        raise ctx.syntax_error(f"timed condition '{head.text} ...' is not allowed here", lst)
    if op in ("preference", "when", "always", "sometime", "within", "at-most-once"):
        raise ctx.unsupported(f"'{head.text}' is not supported", lst)
    decl = ctx.predicates.get(op)
    if decl is None:
        if op in ctx.functions:
            raise ctx.syntax_error(f"{head.text!r} is a function, not a predicate", lst)
        raise ctx.syntax_error(f"unknown predicate {head.text!r}", lst)
    terms = tuple(_term(a, scope, ctx) for a in args)
    if len(terms) != decl.arity:
        raise ctx.syntax_error(
            f"predicate {decl.name} takes {decl.arity} argument(s), got {len(terms)}", lst
        )
    return Atom(decl.name, terms, lst.line)


def parse_effect(
    node: SExpr, scope: Mapping[str, tuple[str, ...]], ctx: FormulaContext
) -> list[Effect]:
    """Parse an untimed effect (a conjunction of literals and numeric effects).

    Raises
    ------
    PddlSyntaxError, UnsupportedPddlError
        On malformed or unsupported effects (``when``, ``forall``), naming the line.
    """
    lst = _expect_list(node, "an effect", ctx)
    head = lst.items[0]
    assert isinstance(head, Symbol)
    op = head.value
    args = lst.items[1:]
    if op == "and":
        out: list[Effect] = []
        for a in args:
            out.extend(parse_effect(a, scope, ctx))
        return out
    if op in ("when", "forall"):
        raise ctx.unsupported(f"'{head.text}' effects are not supported", lst)
    if op == "at" and op not in ctx.predicates:
        raise ctx.syntax_error(f"timed effect '{head.text} ...' is not allowed here", lst)
    if op in NUMERIC_EFFECT_OPERATORS:
        if len(args) != 2:
            raise ctx.syntax_error(f"'{op}' takes a fluent and a value, got {len(args)} items", lst)
        target = args[0]
        if isinstance(target, Symbol):
            decl = ctx.functions.get(target.value)
            if decl is None or decl.arity != 0:
                raise ctx.syntax_error(f"'{op}' needs a fluent, got {target.text!r}", target)
            fluent = FluentTerm(decl.name, (), target.line)
        else:
            fluent = _fluent(_expect_list(target, "a fluent", ctx), scope, ctx)
        value = parse_numeric_expression(args[1], scope, ctx)
        return [NumericEffect(op, fluent, value, lst.line)]
    if op == "not":
        if len(args) != 1:
            raise ctx.syntax_error(f"'not' takes one atom, got {len(args)}", lst)
        atom = parse_condition(args[0], scope, ctx)
        if not isinstance(atom, Atom):
            raise ctx.syntax_error("a delete effect must be (not (predicate ...))", lst)
        return [Literal(atom, False, lst.line)]
    atom = parse_condition(lst, scope, ctx)
    if not isinstance(atom, Atom):
        raise ctx.syntax_error(f"expected an effect, got {str(lst)[:40]!r}", lst)
    return [Literal(atom, True, lst.line)]
