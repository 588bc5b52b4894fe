"""What the plan checker returns: a verdict, the failures found and an optional trace.

An invalid plan is data, not an exception: :class:`CheckResult` says whether
the plan is valid and lists every :class:`Failure`, each with its time, the
action, a :class:`FailureKind`, the broken condition as PDDL text and the
values involved, rendered like::

    t=812.4 rexrov_navigate rexrov2 wp33 wp20: at start (>= (rexrov_energy rexrov2) \
(+ (* (distance wp33 wp20) (rexrov_consumption_rate rexrov2)) 10)) is false \
(24.7 >= 31.2 does not hold), (rexrov_energy rexrov2) = 24.7, ...
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from enum import StrEnum
from fractions import Fraction

from cpfleet.checker.state import State
from cpfleet.plan.timed_plan import TimedAction, TimedPlan

__all__ = ["CheckResult", "Failure", "FailureKind", "TraceStep", "format_value"]


class FailureKind(StrEnum):
    """Why a plan is invalid."""

    #: The plan names an action the domain does not define.
    UNKNOWN_ACTION = "unknown action"
    #: Wrong number of arguments, an unknown object or an argument of the wrong type.
    BAD_ARGUMENT = "bad argument"
    #: The duration written in the plan violates the action's duration constraint.
    DURATION = "duration"
    #: An ``at start`` condition (or a plain action's precondition) is false.
    PRECONDITION = "precondition"
    #: An ``over all`` condition is false at some time inside the action's interval.
    INVARIANT = "invariant"
    #: An ``at end`` condition is false.
    END_CONDITION = "end condition"
    #: A condition or effect reads a fluent that has no value (or divides by zero).
    NUMERIC_UNDEFINED = "undefined numeric value"
    #: Two interfering happenings are closer than epsilon (simultaneous included).
    MUTEX_EPSILON = "mutex within epsilon"
    #: A goal is false at the end of the plan.
    GOAL = "goal"


def format_value(value: Fraction) -> str:
    """Readable text of an exact number.

    Exact decimals print as such (``24.7``, ``181.818``); other values print
    rounded to six decimals with the exact fraction (``181.818182 (=2000/11)``).
    """
    if value.denominator == 1:
        return str(value.numerator)
    den = value.denominator
    for p in (2, 5):
        while den % p == 0:
            den //= p
    if den == 1:
        for digits in range(1, 10):
            scaled = abs(value) * 10**digits
            if scaled.denominator == 1:
                whole, frac = divmod(scaled.numerator, 10**digits)
                sign = "-" if value < 0 else ""
                return f"{sign}{whole}.{frac:0{digits}d}"
    return f"{float(value):.6f} (={value.numerator}/{value.denominator})"


def _action_label(action: TimedAction) -> str:
    return " ".join((action.name, *action.args))


@dataclass(frozen=True)
class Failure:
    """One reason why a plan is invalid.

    Attributes
    ----------
    time
        When it happens (for a goal: the end of the plan).
    action
        The plan action concerned (``None`` for goals).
    kind
        The kind of failure.
    condition
        The broken condition or duration constraint as ground PDDL text
        (empty when there is none, e.g. for an unknown action).
    detail
        The explanation, as :meth:`__str__` prints it after the action.
    values
        The fluents the condition reads and their values at that time.
    other
        The other action involved: the interfering one for
        :attr:`FailureKind.MUTEX_EPSILON`, the one whose effect broke an
        invariant for :attr:`FailureKind.INVARIANT` (when known).
    """

    time: Fraction
    action: TimedAction | None
    kind: FailureKind
    condition: str
    detail: str
    values: tuple[tuple[str, Fraction], ...] = ()
    other: TimedAction | None = None

    def __str__(self) -> str:
        who = _action_label(self.action) if self.action is not None else "goal"
        text = f"t={format_value(self.time)} {who}: {self.detail}"
        if self.values:
            text += "".join(f", {name} = {format_value(v)}" for name, v in self.values)
        return text


@dataclass(frozen=True)
class TraceStep:
    """One happening of the simulated plan and the state it leads to.

    Attributes
    ----------
    time
        The time of the happening.
    events
        The action end points it consists of (``"start (rexrov_navigate ...)"``).
    added, deleted
        Facts that became true or false (ground PDDL text).
    changed
        Fluents whose value changed: ``(fluent, old, new)``; ``old`` is
        ``None`` when the fluent was undefined.
    state
        A copy of the state after the happening.
    """

    time: Fraction
    events: tuple[str, ...]
    added: tuple[str, ...]
    deleted: tuple[str, ...]
    changed: tuple[tuple[str, Fraction | None, Fraction], ...]
    state: State


@dataclass
class CheckResult:
    """The verdict of :func:`cpfleet.checker.check_plan`.

    Attributes
    ----------
    valid
        ``True`` when the plan executes without failure and reaches the goal.
    makespan
        Latest end of an action of the plan.
    failures
        Every failure found, in time order.  Checking goes on after a failure
        (with the effects applied as written), so later failures may be
        consequences of earlier ones; :attr:`first_failure` is the primary one.
    plan
        The plan that was checked.
    metric
        The value of the problem's metric at the end (``None`` without a metric
        or when it reads an undefined fluent).
    notes
        Remarks that do not make the plan invalid (e.g. a problem naming another
        domain, a duration given to an instantaneous action).
    trace
        The happenings and states, when asked for (``trace=True``).
    epsilon, duration_tolerance
        The tolerances used.
    """

    valid: bool
    makespan: Fraction
    failures: list[Failure]
    plan: TimedPlan
    metric: Fraction | None = None
    notes: list[str] = field(default_factory=list)
    trace: list[TraceStep] | None = None
    epsilon: Fraction = Fraction(1, 1000)
    duration_tolerance: Fraction = Fraction(1, 1000)

    @property
    def first_failure(self) -> Failure | None:
        """The earliest failure (``None`` for a valid plan)."""
        return self.failures[0] if self.failures else None

    def kinds(self) -> list[FailureKind]:
        """The kinds of the failures, in order (duplicates kept)."""
        return [f.kind for f in self.failures]

    def report(self, max_failures: int | None = 50) -> str:
        """A human-readable report: verdict, figures, failures and notes.

        Parameters
        ----------
        max_failures
            Most failures listed (``None`` lists all).
        """
        lines: list[str] = []
        n_actions = len(self.plan)
        plural = "s" if n_actions != 1 else ""
        summary = f"{n_actions} action{plural}, makespan {format_value(self.makespan)}"
        if self.metric is not None:
            summary += f", metric {format_value(self.metric)}"
        if self.valid:
            lines.append(f"Plan valid ({summary}).")
        else:
            n = len(self.failures)
            lines.append(f"Plan invalid: {n} failure{'s' if n != 1 else ''} ({summary}).")
            shown: Sequence[Failure] = (
                self.failures if max_failures is None else self.failures[:max_failures]
            )
            for i, f in enumerate(shown, start=1):
                lines.append(f"  {i}. [{f.kind.value}] {f}")
            if len(shown) < n:
                lines.append(f"  ... and {n - len(shown)} more")
        for note in self.notes:
            lines.append(f"Note: {note}")
        return "\n".join(lines)
