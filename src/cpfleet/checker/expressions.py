"""Exact evaluation of PDDL expressions and conditions in a state.

Formulas of an action schema are evaluated under a binding ``env`` of its
parameters to objects (grounding is lazy: only the actions of the plan are
ever bound).  Arithmetic is exact over :class:`fractions.Fraction`, so
``(* (/ 20 0.33) 3)`` is ``2000/11`` and no floating-point drift can make a
condition flip.  Reading an undefined fluent or dividing by zero raises
:class:`UndefinedValueError`, which the checker reports.

Comparisons are exact by default.  With a ``numeric_tolerance`` ``tol`` > 0
they are relaxed the way VAL relaxes them (VAL uses 0.0001, fixed):
``a >= b`` and ``a > b`` hold when ``a - b >= -tol`` and ``a - b > -tol``,
``a <= b`` and ``a < b`` when ``a - b <= tol`` and ``a - b < tol``, and
``a = b`` when ``|a - b| < tol``.
"""

from __future__ import annotations

from collections.abc import Iterator, Mapping
from fractions import Fraction
from itertools import product

from cpfleet.checker.state import GroundAtom, GroundFluent, State, Universe, format_atom
from cpfleet.pddl.formula import (
    And,
    Arithmetic,
    Atom,
    Comparison,
    Condition,
    DurationRef,
    Equality,
    Exists,
    FluentTerm,
    Forall,
    Imply,
    Not,
    Number,
    NumExpr,
    Or,
    Parameter,
    TotalTime,
)

__all__ = ["Env", "Evaluator", "UndefinedValueError"]

#: A binding of variables (``"?rov"``) to objects.
Env = Mapping[str, str]


class UndefinedValueError(Exception):
    """A numeric expression has no value: an undefined fluent or a division by zero."""

    def __init__(self, reason: str) -> None:
        super().__init__(reason)
        self.reason = reason


def _subst(term: str, env: Env) -> str:
    return env.get(term, term) if term.startswith("?") else term


class Evaluator:
    """Evaluates numeric expressions and conditions under variable bindings.

    Parameters
    ----------
    universe
        The typed objects (for quantifiers).
    numeric_tolerance
        Slack of numeric comparisons (0: exact; see the module docstring).
    """

    def __init__(self, universe: Universe, numeric_tolerance: Fraction = Fraction(0)) -> None:
        self.universe = universe
        self.tolerance = numeric_tolerance

    # -- grounding --------------------------------------------------------

    @staticmethod
    def atom(atom: Atom, env: Env) -> GroundAtom:
        """The ground atom of ``atom`` under ``env``."""
        return (atom.predicate, tuple(_subst(a, env) for a in atom.args))

    @staticmethod
    def fluent(fluent: FluentTerm, env: Env) -> GroundFluent:
        """The ground fluent of ``fluent`` under ``env``."""
        return (fluent.name, tuple(_subst(a, env) for a in fluent.args))

    def bindings(self, variables: tuple[Parameter, ...], env: Env) -> Iterator[dict[str, str]]:
        """Every extension of ``env`` binding ``variables`` to objects of their types."""
        domains = [self.universe.objects_of(v.types) for v in variables]
        for combo in product(*domains):
            inner = dict(env)
            for v, obj in zip(variables, combo, strict=True):
                inner[v.name] = obj
            yield inner

    # -- numbers ----------------------------------------------------------

    def value(
        self,
        expr: NumExpr,
        env: Env,
        state: State,
        duration: Fraction | None = None,
        total_time: Fraction | None = None,
    ) -> Fraction:
        """The exact value of ``expr``.

        Raises
        ------
        UndefinedValueError
            When it reads an undefined fluent or divides by zero.
        """
        if isinstance(expr, Number):
            return expr.value
        if isinstance(expr, FluentTerm):
            ground = self.fluent(expr, env)
            v = state.get(ground)
            if v is None:
                raise UndefinedValueError(f"{format_atom(ground)} has no value")
            return v
        if isinstance(expr, Arithmetic):
            vals = [self.value(o, env, state, duration, total_time) for o in expr.operands]
            if expr.op == "+":
                return sum(vals, Fraction(0))
            if expr.op == "-":
                return -vals[0] if len(vals) == 1 else vals[0] - vals[1]
            if expr.op == "*":
                out = Fraction(1)
                for v in vals:
                    out *= v
                return out
            if vals[1] == 0:
                raise UndefinedValueError(f"division by zero in {self.render(expr, env)}")
            return vals[0] / vals[1]
        if isinstance(expr, DurationRef):
            if duration is None:
                raise UndefinedValueError("?duration outside a durative action")
            return duration
        if isinstance(expr, TotalTime):
            if total_time is None:
                raise UndefinedValueError("total-time outside the metric")
            return total_time
        raise TypeError(f"not a numeric expression: {expr!r}")

    def compare(self, op: str, left: Fraction, right: Fraction) -> bool:
        """``left op right`` (relaxed by the numeric tolerance, if any)."""
        tol = self.tolerance
        diff = left - right
        if op == ">=":
            return diff >= -tol
        if op == ">":
            return diff > -tol if tol else diff > 0
        if op == "<=":
            return diff <= tol
        if op == "<":
            return diff < tol if tol else diff < 0
        if op == "=":
            return abs(diff) < tol if tol else diff == 0
        raise ValueError(f"unknown comparison {op!r}")

    # -- conditions -------------------------------------------------------

    def holds(
        self, cond: Condition, env: Env, state: State, duration: Fraction | None = None
    ) -> bool:
        """Whether ``cond`` is true in ``state``.

        Raises
        ------
        UndefinedValueError
            When a comparison reads an undefined fluent (or divides by zero).
        """
        if isinstance(cond, Atom):
            return state.contains(self.atom(cond, env))
        if isinstance(cond, Comparison):
            left = self.value(cond.left, env, state, duration)
            right = self.value(cond.right, env, state, duration)
            return self.compare(cond.op, left, right)
        if isinstance(cond, Not):
            return not self.holds(cond.operand, env, state, duration)
        if isinstance(cond, And):
            return all(self.holds(c, env, state, duration) for c in cond.operands)
        if isinstance(cond, Or):
            return any(self.holds(c, env, state, duration) for c in cond.operands)
        if isinstance(cond, Imply):
            return not self.holds(cond.antecedent, env, state, duration) or self.holds(
                cond.consequent, env, state, duration
            )
        if isinstance(cond, Equality):
            return _subst(cond.left, env) == _subst(cond.right, env)
        if isinstance(cond, Forall):
            return all(
                self.holds(cond.body, inner, state, duration)
                for inner in self.bindings(cond.variables, env)
            )
        if isinstance(cond, Exists):
            return any(
                self.holds(cond.body, inner, state, duration)
                for inner in self.bindings(cond.variables, env)
            )
        raise TypeError(f"not a condition: {cond!r}")

    # -- what a formula reads ----------------------------------------------

    def atoms_read(self, cond: Condition, env: Env) -> Iterator[GroundAtom]:
        """The ground atoms ``cond`` reads (quantifiers expanded)."""
        if isinstance(cond, Atom):
            yield self.atom(cond, env)
        elif isinstance(cond, Not):
            yield from self.atoms_read(cond.operand, env)
        elif isinstance(cond, (And, Or)):
            for c in cond.operands:
                yield from self.atoms_read(c, env)
        elif isinstance(cond, Imply):
            yield from self.atoms_read(cond.antecedent, env)
            yield from self.atoms_read(cond.consequent, env)
        elif isinstance(cond, (Forall, Exists)):
            for inner in self.bindings(cond.variables, env):
                yield from self.atoms_read(cond.body, inner)

    def fluents_read(self, node: Condition | NumExpr, env: Env) -> Iterator[GroundFluent]:
        """The ground fluents a condition or expression reads (quantifiers expanded)."""
        if isinstance(node, FluentTerm):
            yield self.fluent(node, env)
        elif isinstance(node, Arithmetic):
            for o in node.operands:
                yield from self.fluents_read(o, env)
        elif isinstance(node, Comparison):
            yield from self.fluents_read(node.left, env)
            yield from self.fluents_read(node.right, env)
        elif isinstance(node, Not):
            yield from self.fluents_read(node.operand, env)
        elif isinstance(node, (And, Or)):
            for c in node.operands:
                yield from self.fluents_read(c, env)
        elif isinstance(node, Imply):
            yield from self.fluents_read(node.antecedent, env)
            yield from self.fluents_read(node.consequent, env)
        elif isinstance(node, (Forall, Exists)):
            for inner in self.bindings(node.variables, env):
                yield from self.fluents_read(node.body, inner)

    def involved_values(
        self, node: Condition | NumExpr, env: Env, state: State
    ) -> tuple[tuple[str, Fraction], ...]:
        """The defined fluents ``node`` reads and their values, in reading order."""
        out: dict[str, Fraction] = {}
        for fl in self.fluents_read(node, env):
            v = state.get(fl)
            if v is not None:
                out.setdefault(format_atom(fl), v)
        return tuple(out.items())

    # -- rendering --------------------------------------------------------

    def render(self, node: Condition | NumExpr, env: Env) -> str:
        """PDDL text of ``node`` with the variables of ``env`` replaced by objects."""
        if isinstance(node, (Number, DurationRef, TotalTime)):
            return str(node)
        if isinstance(node, FluentTerm):
            return format_atom(self.fluent(node, env))
        if isinstance(node, Atom):
            return format_atom(self.atom(node, env))
        if isinstance(node, Arithmetic):
            return "(" + " ".join((node.op, *(self.render(o, env) for o in node.operands))) + ")"
        if isinstance(node, Comparison):
            return f"({node.op} {self.render(node.left, env)} {self.render(node.right, env)})"
        if isinstance(node, Equality):
            return f"(= {_subst(node.left, env)} {_subst(node.right, env)})"
        if isinstance(node, Not):
            return f"(not {self.render(node.operand, env)})"
        if isinstance(node, (And, Or)):
            word = "and" if isinstance(node, And) else "or"
            return "(" + word + "".join(" " + self.render(c, env) for c in node.operands) + ")"
        if isinstance(node, Imply):
            return (
                f"(imply {self.render(node.antecedent, env)} {self.render(node.consequent, env)})"
            )
        if isinstance(node, (Forall, Exists)):
            word = "forall" if isinstance(node, Forall) else "exists"
            inner = {k: v for k, v in env.items() if k not in {p.name for p in node.variables}}
            head = " ".join(str(p) for p in node.variables)
            return f"({word} ({head}) {self.render(node.body, inner)})"
        raise TypeError(f"cannot render {node!r}")
