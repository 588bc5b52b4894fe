"""The plan checker: PDDL2.1 semantics of durative actions, in exact arithmetic.

:func:`check_plan` interprets the domain it is given (cpfleet's own domain and
the published ICAPS 2019 domain alike) and simulates a timed plan on the
problem's initial state.  It shares no code with any planner.

Semantics
---------
Each plan action is bound to its schema (lazily: only the actions of the
plan are ever grounded); a durative action contributes two *happenings*, its
start at ``t`` and its end at ``t + d`` where ``d`` is the duration written in
the plan; a plain ``:action`` contributes one at ``t`` (a duration written for
it is ignored, as VAL ignores it, and noted).  Happenings with exactly the
same time form one step; steps are executed in time order:

1. every condition of the step is evaluated in the state *before* it: the
   duration constraints and ``at start`` conditions of starting actions, the
   ``at end`` conditions of ending ones, the preconditions of plain actions;
2. no two interfering happenings (see :mod:`cpfleet.checker.interference`)
   may be closer than ``epsilon``; simultaneous ones included;
3. all effects are applied at once: values are computed in the state before
   the step, deletes are applied before adds, then the numeric updates;
4. the ``over all`` conditions of every action running over the following
   open interval (started at or before this step, ending after it) must hold
   in the new state.  Over the open interval ``(start, end)`` of an action
   the state only changes at steps, so this checks the invariant at every
   instant of the interval.

Finally the goal must hold in the last state.  Checking continues after a
failure (effects applied as written), so every independent failure is
listed; later ones may be consequences of the first.

Tolerances
----------
``epsilon`` (default 0.001, as VAL's ``-t 0.001``) is the least separation of
interfering happenings: two happenings ``delta`` apart must not interfere
when ``0 <= delta < epsilon`` (exact arithmetic, so ``delta = 0.001`` is
allowed).

``duration_tolerance`` (default: ``epsilon``, as VAL's single ``-t``) bounds
how far a written duration ``d`` may be from the exact value ``v`` of the
duration expression, by VAL's rules (``DurativeActionElement``):
``(= ?duration e)`` holds when ``|d - v| < tol`` (``d = v`` when ``tol`` is
0), ``(<= ?duration e)`` when ``d - v <= tol``, ``(>= ?duration e)`` when
``v - d <= tol``; the strict forms ``<`` and ``>`` get no tolerance.  A
duration printed with three decimals is off by at most 0.0005, so it always
passes.  Exactly at the boundary (``|d - v| = tol``) VAL's verdict depends on
floating-point rounding (it accepts 9.999 for ``(= ?duration 10)`` yet
rejects 4.001 for ``(<= ?duration 4)``); this checker decides it exactly
(the first is rejected, the second accepted).

``numeric_tolerance`` (default 0: exact) relaxes numeric comparisons in
conditions; VAL relaxes them by a fixed 0.0001 (see
:mod:`cpfleet.checker.expressions`).

How VAL differs
---------------
VAL merges plan steps whose times are within ``tol / 10`` of the first one
into one happening (evaluated against the state before it) and checks
interference only inside a happening; happenings further apart are executed
one after the other with no epsilon check.  So a plan whose interfering
happenings are ``tol / 10 < delta < epsilon`` apart is valid for VAL and
invalid here (PDDL2.1's epsilon-separation rule).  Plans printed with three
decimals and ``epsilon = 0.001`` never fall in that window.  VAL also
accepts ``(> x 0)`` for ``x = 0`` and ``(< x c)`` for ``x = c`` because of
its 0.0001 comparison slack; this checker does not (unless
``numeric_tolerance`` is set).
"""

from __future__ import annotations

from collections import deque
from collections.abc import Iterable
from dataclasses import dataclass, field
from fractions import Fraction
from itertools import groupby
from pathlib import Path
from typing import TypeAlias

from cpfleet.checker.expressions import Evaluator, UndefinedValueError
from cpfleet.checker.interference import Footprint, interference
from cpfleet.checker.result import CheckResult, Failure, FailureKind, TraceStep, format_value
from cpfleet.checker.state import GroundAtom, GroundFluent, State, Universe, format_atom
from cpfleet.exceptions import PddlSyntaxError
from cpfleet.pddl.domain import (
    ActionSchema,
    Domain,
    DurativeAction,
    InstantAction,
    Timing,
    parse_domain,
    read_domain,
)
from cpfleet.pddl.formula import (
    Comparison,
    Condition,
    Effect,
    Literal,
    Not,
    NumericEffect,
    conjuncts,
)
from cpfleet.pddl.task import Problem, parse_problem, read_problem
from cpfleet.plan.timed_plan import TimedAction, TimedPlan, parse_plan, read_plan
from cpfleet.vocabulary import Number, to_fraction

__all__ = [
    "DomainInput",
    "PlanInput",
    "ProblemInput",
    "check_plan",
    "load_domain",
    "load_plan",
    "load_problem",
]

DomainInput: TypeAlias = Domain | str | Path
ProblemInput: TypeAlias = Problem | str | Path
PlanInput: TypeAlias = TimedPlan | str | Path

_START, _END, _INSTANT = "start", "end", "instant"


def _is_text(value: str) -> bool:
    return "(" in value or "\n" in value or not value.strip()


def load_domain(domain: DomainInput) -> Domain:
    """A :class:`Domain` from an AST, a path or PDDL text (text contains ``(``)."""
    if isinstance(domain, Domain):
        return domain
    if isinstance(domain, str) and _is_text(domain):
        return parse_domain(domain)
    return read_domain(domain)


def load_problem(problem: ProblemInput, domain: Domain) -> Problem:
    """A :class:`Problem` resolved against ``domain`` from an AST, a path or PDDL text.

    Raises
    ------
    PddlSyntaxError
        When a parsed problem mentions types, predicates or functions ``domain``
        does not declare.
    """
    if isinstance(problem, Problem):
        _check_problem_matches(problem, domain)
        return problem
    if isinstance(problem, str) and _is_text(problem):
        return parse_problem(problem, domain)
    return read_problem(problem, domain)


def load_plan(plan: PlanInput) -> TimedPlan:
    """A :class:`TimedPlan` from a plan, a path or timed-plan text."""
    if isinstance(plan, TimedPlan):
        return plan
    if isinstance(plan, str) and _is_text(plan):
        return parse_plan(plan)
    return read_plan(plan)


def _check_problem_matches(problem: Problem, domain: Domain) -> None:
    for o in problem.objects:
        if o.type not in domain.types:
            raise PddlSyntaxError(
                f"object {o.name!r} has type {o.type!r}, which domain {domain.name!r} "
                "does not declare",
                source=problem.source,
                line=o.line,
            )
    for atom in problem.init:
        if atom.predicate not in domain.predicates:
            raise PddlSyntaxError(
                f"predicate {atom.predicate!r} is not declared in domain {domain.name!r}",
                source=problem.source,
                line=atom.line,
            )
    for iv in problem.values:
        if iv.function not in domain.functions:
            raise PddlSyntaxError(
                f"function {iv.function!r} is not declared in domain {domain.name!r}",
                source=problem.source,
                line=iv.line,
            )


def _tolerance(value: Number, name: str) -> Fraction:
    try:
        tol = to_fraction(value)
    except (TypeError, ValueError, ZeroDivisionError):
        raise ValueError(f"{name} must be a number, got {value!r}") from None
    if tol < 0:
        raise ValueError(f"{name} must be >= 0, got {value!r}")
    return tol


@dataclass(eq=False)
class _Step:
    """A plan action bound to its schema."""

    index: int
    action: TimedAction
    schema: ActionSchema
    env: dict[str, str]
    label: str
    footprints: dict[str, Footprint] = field(default_factory=dict)

    @property
    def durative(self) -> bool:
        return isinstance(self.schema, DurativeAction)

    @property
    def start(self) -> Fraction:
        return self.action.start

    @property
    def end(self) -> Fraction:
        return self.action.end if self.durative else self.action.start


@dataclass(frozen=True, eq=False)
class _Event:
    """One happening of a step: its start, its end, or the instant of a plain action."""

    time: Fraction
    phase: str
    step: _Step

    def describe(self) -> str:
        if self.phase == _INSTANT:
            return self.step.label
        return f"the {self.phase} of {self.step.label}"


class _Checker:
    def __init__(
        self,
        domain: Domain,
        problem: Problem,
        epsilon: Fraction,
        duration_tolerance: Fraction,
        numeric_tolerance: Fraction,
        trace: bool,
    ) -> None:
        self.domain = domain
        self.problem = problem
        self.epsilon = epsilon
        self.duration_tolerance = duration_tolerance
        self.universe = Universe(domain, problem)
        self.ev = Evaluator(self.universe, numeric_tolerance)
        self.want_trace = trace
        self.failures: list[Failure] = []
        self.notes: list[str] = []

    # -- failures ---------------------------------------------------------

    def fail(
        self,
        time: Fraction,
        action: TimedAction | None,
        kind: FailureKind,
        condition: str,
        detail: str,
        values: tuple[tuple[str, Fraction], ...] = (),
        other: TimedAction | None = None,
    ) -> None:
        self.failures.append(Failure(time, action, kind, condition, detail, values, other))

    # -- binding plan actions to schemas ------------------------------------

    def bind(self, index: int, action: TimedAction) -> _Step | None:
        label = action.signature
        schema = self.domain.actions.get(action.name)
        if schema is None:
            self.fail(
                action.start,
                action,
                FailureKind.UNKNOWN_ACTION,
                "",
                f"domain {self.domain.name!r} has no action {action.name!r}",
            )
            return None
        params = schema.parameters
        if len(action.args) != len(params):
            self.fail(
                action.start,
                action,
                FailureKind.BAD_ARGUMENT,
                "",
                f"{action.name} takes {len(params)} argument(s) "
                f"({' '.join(p.name for p in params)}), got {len(action.args)}",
            )
            return None
        env: dict[str, str] = {}
        for i, (param, arg) in enumerate(zip(params, action.args, strict=True), start=1):
            actual = self.universe.type_of(arg)
            if actual is None:
                self.fail(
                    action.start,
                    action,
                    FailureKind.BAD_ARGUMENT,
                    "",
                    f"argument {i} ({param.name}) {arg!r} is not an object of the problem",
                )
                return None
            if not self.domain.is_subtype(actual, param.types):
                want = " or ".join(param.types)
                self.fail(
                    action.start,
                    action,
                    FailureKind.BAD_ARGUMENT,
                    "",
                    f"argument {i} ({param.name}) {arg!r} has type {actual!r}, expected {want!r}",
                )
                return None
            env[param.name] = arg
        if isinstance(schema, InstantAction) and action.duration != 0:
            where = f" (line {action.line})" if action.line is not None else ""
            self.notes.append(
                f"the duration [{format_value(action.duration)}] of instantaneous action "
                f"{label}{where} is ignored"
            )
        return _Step(index, action, schema, env, label)

    # -- formulas of a happening --------------------------------------------

    @staticmethod
    def conditions(event: _Event) -> tuple[tuple[Condition, str, FailureKind], ...]:
        schema = event.step.schema
        if isinstance(schema, InstantAction):
            return tuple((c, "precondition", FailureKind.PRECONDITION) for c in schema.precondition)
        if event.phase == _START:
            return tuple(
                (tc.condition, "at start", FailureKind.PRECONDITION)
                for tc in schema.conditions_at(Timing.START)
            )
        return tuple(
            (tc.condition, "at end", FailureKind.END_CONDITION)
            for tc in schema.conditions_at(Timing.END)
        )

    @staticmethod
    def effects(event: _Event) -> tuple[Effect, ...]:
        schema = event.step.schema
        if isinstance(schema, InstantAction):
            return schema.effects
        return schema.effects_at(Timing.START if event.phase == _START else Timing.END)

    def footprint(self, event: _Event) -> Footprint:
        step = event.step
        cached = step.footprints.get(event.phase)
        if cached is not None:
            return cached
        fp = Footprint()
        env = step.env
        for cond, _, _ in self.conditions(event):
            fp.reads_atoms.update(self.ev.atoms_read(cond, env))
            fp.reads_fluents.update(self.ev.fluents_read(cond, env))
        if event.phase == _START and isinstance(step.schema, DurativeAction):
            for dc in step.schema.duration:
                fp.reads_fluents.update(self.ev.fluents_read(dc.value, env))
        for eff in self.effects(event):
            if isinstance(eff, Literal):
                (fp.adds if eff.positive else fp.deletes).add(self.ev.atom(eff.atom, env))
            else:
                fp.reads_fluents.update(self.ev.fluents_read(eff.value, env))
                target = self.ev.fluent(eff.fluent, env)
                (fp.additive if eff.op in ("increase", "decrease") else fp.assigns).add(target)
        step.footprints[event.phase] = fp
        return fp

    # -- checks -------------------------------------------------------------

    def check_condition(
        self,
        cond: Condition,
        step: _Step,
        state: State,
        time: Fraction,
        timing: str,
        kind: FailureKind,
        suffix: str = "",
        other: TimedAction | None = None,
    ) -> bool:
        env = step.env
        duration = step.action.duration if step.durative else None
        try:
            if self.ev.holds(cond, env, state, duration):
                return True
        except UndefinedValueError as exc:
            text = self.ev.render(cond, env)
            self.fail(
                time,
                step.action,
                FailureKind.NUMERIC_UNDEFINED,
                text,
                f"{timing} {text} cannot be evaluated: {exc.reason}",
                self.ev.involved_values(cond, env, state),
            )
            return False
        text = self.ev.render(cond, env)
        detail = f"{timing} {text} is false"
        comparison = cond.operand if isinstance(cond, Not) else cond
        if isinstance(comparison, Comparison):
            left = self.ev.value(comparison.left, env, state, duration)
            right = self.ev.value(comparison.right, env, state, duration)
            verdict = "holds" if isinstance(cond, Not) else "does not hold"
            detail += f" ({format_value(left)} {comparison.op} {format_value(right)} {verdict})"
        self.fail(
            time,
            step.action,
            kind,
            text,
            detail + suffix,
            self.ev.involved_values(cond, env, state),
            other,
        )
        return False

    def check_duration(self, step: _Step, state: State) -> None:
        schema = step.schema
        assert isinstance(schema, DurativeAction)
        d = step.action.duration
        tol = self.duration_tolerance
        for dc in schema.duration:
            text = f"({dc.op} ?duration {self.ev.render(dc.value, step.env)})"
            try:
                v = self.ev.value(dc.value, step.env, state)
            except UndefinedValueError as exc:
                self.fail(
                    step.start,
                    step.action,
                    FailureKind.NUMERIC_UNDEFINED,
                    text,
                    f"duration constraint {text} cannot be evaluated: {exc.reason}",
                    self.ev.involved_values(dc.value, step.env, state),
                )
                continue
            if dc.op == "=":
                ok = abs(d - v) < tol if tol else d == v
                why = f"differs from {format_value(v)} by {format_value(abs(d - v))}"
            elif dc.op == "<=":
                ok = d - v <= tol
                why = f"exceeds {format_value(v)} by {format_value(d - v)}"
            elif dc.op == ">=":
                ok = v - d <= tol
                why = f"falls short of {format_value(v)} by {format_value(v - d)}"
            elif dc.op == "<":
                ok = d < v
                why = f"is not below {format_value(v)}"
            else:
                ok = d > v
                why = f"is not above {format_value(v)}"
            if ok:
                continue
            if dc.op in ("=", "<=", ">="):
                why += f", more than the tolerance {format_value(tol)}"
            self.fail(
                step.start,
                step.action,
                FailureKind.DURATION,
                text,
                f"duration {format_value(d)} violates {text}: it {why}",
                self.ev.involved_values(dc.value, step.env, state),
            )

    def check_mutex(self, event: _Event, others: Iterable[_Event]) -> None:
        fp = self.footprint(event)
        this = (
            "this start"
            if event.phase == _START
            else ("this end" if event.phase == _END else "this action")
        )
        for other in others:
            # A durative action's own start and end interfere like any two
            # happenings (VAL agrees): a zero-length action whose end undoes
            # what its start required is a mutex violation.
            if other is event or (other.step is event.step and not event.step.durative):
                continue
            reason = interference(self.footprint(other), fp, other.describe(), this)
            if reason is None:
                continue
            delta = event.time - other.time
            where = f"at {event.phase}" if event.phase != _INSTANT else "as it happens"
            if delta == 0:
                when = "at the same time"
            else:
                when = (
                    f"at t={format_value(other.time)}, {format_value(delta)} earlier "
                    f"(closer than epsilon {format_value(self.epsilon)})"
                )
            self.fail(
                event.time,
                event.step.action,
                FailureKind.MUTEX_EPSILON,
                "",
                f"{where}, interferes with {other.describe()} {when}: {reason}",
                other=other.step.action,
            )

    # -- effects ------------------------------------------------------------

    def apply(
        self, events: list[_Event], state: State, time: Fraction
    ) -> tuple[
        list[GroundAtom], list[GroundAtom], list[tuple[GroundFluent, Fraction | None, Fraction]]
    ]:
        adds: list[GroundAtom] = []
        dels: list[GroundAtom] = []
        updates: list[tuple[GroundFluent, str, Fraction]] = []
        for event in events:
            step = event.step
            duration = step.action.duration if step.durative else None
            for eff in self.effects(event):
                if isinstance(eff, Literal):
                    (adds if eff.positive else dels).append(self.ev.atom(eff.atom, step.env))
                    continue
                assert isinstance(eff, NumericEffect)
                target = self.ev.fluent(eff.fluent, step.env)
                try:
                    value = self.ev.value(eff.value, step.env, state, duration)
                    if eff.op != "assign" and state.get(target) is None:
                        raise UndefinedValueError(f"{format_atom(target)} has no value")
                    if eff.op == "scale-down" and value == 0:
                        raise UndefinedValueError("scale-down by zero")
                except UndefinedValueError as exc:
                    effect_text = (
                        f"({eff.op} {self.ev.render(eff.fluent, step.env)} "
                        f"{self.ev.render(eff.value, step.env)})"
                    )
                    when = "" if event.phase == _INSTANT else f"at {event.phase} "
                    self.fail(
                        time,
                        step.action,
                        FailureKind.NUMERIC_UNDEFINED,
                        effect_text,
                        f"effect {when}{effect_text} cannot be applied: {exc.reason}",
                        self.ev.involved_values(eff.value, step.env, state),
                    )
                    continue
                updates.append((target, eff.op, value))
        before_atoms = {a: state.contains(a) for a in (*dels, *adds)} if self.want_trace else {}
        before_values = {u[0]: state.get(u[0]) for u in updates}
        for atom in dels:
            state.delete(atom)
        for atom in adds:
            state.add(atom)
        for target, op, value in updates:
            current = state.get(target)
            if op == "assign":
                new = value
            else:
                assert current is not None
                if op == "increase":
                    new = current + value
                elif op == "decrease":
                    new = current - value
                elif op == "scale-up":
                    new = current * value
                else:
                    new = current / value
            state.assign(target, new)
        added = [
            a for a in dict.fromkeys(adds) if not before_atoms.get(a, True) and state.contains(a)
        ]
        deleted = [
            a for a in dict.fromkeys(dels) if before_atoms.get(a, False) and not state.contains(a)
        ]
        changed: list[tuple[GroundFluent, Fraction | None, Fraction]] = []
        for target, old in before_values.items():
            new_value = state.get(target)
            if new_value is not None and new_value != old:
                changed.append((target, old, new_value))
        return added, deleted, changed

    # -- main loop ------------------------------------------------------------

    def run(self, plan: TimedPlan) -> CheckResult:
        if self.problem.domain_name != self.domain.name:
            self.notes.append(
                f"the problem names domain {self.problem.domain_name!r}; "
                f"it was checked against domain {self.domain.name!r}"
            )
        steps = [s for i, a in enumerate(plan) if (s := self.bind(i, a)) is not None]
        events: list[_Event] = []
        for step in steps:
            if step.durative:
                events.append(_Event(step.start, _START, step))
                events.append(_Event(step.end, _END, step))
            else:
                events.append(_Event(step.start, _INSTANT, step))
        order = {_END: 0, _INSTANT: 1, _START: 2}
        events.sort(key=lambda e: (e.time, e.step.index, order[e.phase]))

        state = State.initial(self.problem)
        trace: list[TraceStep] | None = [] if self.want_trace else None
        window: deque[_Event] = deque()
        active: dict[int, _Step] = {}
        reported_invariants: set[tuple[int, int]] = set()

        for time, group_iter in groupby(events, key=lambda e: e.time):
            group = list(group_iter)
            while window and time - window[0].time >= self.epsilon:
                window.popleft()
            # 1. conditions, in the state before the happening
            for event in group:
                step = event.step
                if event.phase == _START:
                    self.check_duration(step, state)
                for cond, timing, kind in self.conditions(event):
                    self.check_condition(cond, step, state, time, timing, kind)
            # 2. interference with happenings closer than epsilon (simultaneous included)
            for k, event in enumerate(group):
                self.check_mutex(event, (*window, *group[:k]))
            window.extend(group)
            # 3. effects
            added, deleted, changed = self.apply(group, state, time)
            # 4. invariants over the following open interval
            self.update_active(group, active, time)
            self.check_invariants(group, active, state, time, reported_invariants)
            if trace is not None:
                trace.append(_trace_step(time, group, added, deleted, changed, state))

        makespan = max(
            (
                a.end if not isinstance(self.domain.actions.get(a.name), InstantAction) else a.start
                for a in plan
            ),
            default=Fraction(0),
        )
        self.check_goal(state, makespan)
        metric = self.metric(state, makespan)
        failures = sorted(self.failures, key=lambda f: f.time)
        return CheckResult(
            valid=not failures,
            makespan=makespan,
            failures=failures,
            plan=plan,
            metric=metric,
            notes=self.notes,
            trace=trace,
            epsilon=self.epsilon,
            duration_tolerance=self.duration_tolerance,
        )

    @staticmethod
    def update_active(group: list[_Event], active: dict[int, _Step], time: Fraction) -> None:
        """Remove the actions ending at ``time`` and add those starting (and lasting)."""
        for event in group:
            if event.phase == _END:
                active.pop(event.step.index, None)
        for event in group:
            if event.phase == _START and event.step.end > time:
                active[event.step.index] = event.step

    def check_invariants(
        self,
        group: list[_Event],
        active: dict[int, _Step],
        state: State,
        time: Fraction,
        reported: set[tuple[int, int]],
    ) -> None:
        """Check the over-all conditions of the running actions in the state after ``group``.

        Each invariant of an action is reported once, with the happenings of
        other actions that made it false when the action was already running.
        """
        starting = {e.step.index for e in group if e.phase == _START}
        for step in sorted(active.values(), key=lambda s: s.index):
            schema = step.schema
            assert isinstance(schema, DurativeAction)
            others = [e for e in group if e.step is not step]
            suffix = ""
            culprit: TimedAction | None = None
            if step.index not in starting and others:
                suffix = f", after {', '.join(e.describe() for e in others)}"
                culprit = others[0].step.action
            for i, tc in enumerate(schema.conditions_at(Timing.OVER_ALL)):
                if (step.index, i) in reported:
                    continue
                ok = self.check_condition(
                    tc.condition,
                    step,
                    state,
                    time,
                    "over all",
                    FailureKind.INVARIANT,
                    suffix,
                    culprit,
                )
                if not ok:
                    reported.add((step.index, i))

    def check_goal(self, state: State, time: Fraction) -> None:
        goal = self.problem.goal
        if goal is None:
            return
        for cond in conjuncts(goal):
            text = self.ev.render(cond, {})
            try:
                ok = self.ev.holds(cond, {}, state)
            except UndefinedValueError as exc:
                self.fail(
                    time,
                    None,
                    FailureKind.NUMERIC_UNDEFINED,
                    text,
                    f"{text} cannot be evaluated: {exc.reason}",
                    self.ev.involved_values(cond, {}, state),
                )
                continue
            if not ok:
                self.fail(
                    time,
                    None,
                    FailureKind.GOAL,
                    text,
                    f"{text} is false at the end of the plan",
                    self.ev.involved_values(cond, {}, state),
                )

    def metric(self, state: State, makespan: Fraction) -> Fraction | None:
        metric = self.problem.metric
        if metric is None:
            return None
        try:
            return self.ev.value(metric.expression, {}, state, total_time=makespan)
        except UndefinedValueError as exc:
            self.notes.append(f"the metric {metric.expression} has no value: {exc.reason}")
            return None


def _trace_step(
    time: Fraction,
    group: list[_Event],
    added: list[GroundAtom],
    deleted: list[GroundAtom],
    changed: list[tuple[GroundFluent, Fraction | None, Fraction]],
    state: State,
) -> TraceStep:
    return TraceStep(
        time=time,
        events=tuple(
            e.step.label if e.phase == _INSTANT else f"{e.phase} {e.step.label}" for e in group
        ),
        added=tuple(format_atom(a) for a in added),
        deleted=tuple(format_atom(a) for a in deleted),
        changed=tuple((format_atom(f), old, new) for f, old, new in changed),
        state=state.copy(),
    )


def check_plan(
    domain: DomainInput,
    problem: ProblemInput,
    plan: PlanInput,
    *,
    epsilon: Number = Fraction(1, 1000),
    duration_tolerance: Number | None = None,
    numeric_tolerance: Number = Fraction(0),
    trace: bool = False,
) -> CheckResult:
    """Check a timed plan against a PDDL2.1 domain and problem.

    Parameters
    ----------
    domain
        A parsed :class:`~cpfleet.pddl.domain.Domain`, a path, or PDDL text.
    problem
        A parsed :class:`~cpfleet.pddl.task.Problem` (of the same domain), a
        path, or PDDL text.
    plan
        A :class:`~cpfleet.plan.TimedPlan`, a path, or timed-plan text.
    epsilon
        Least separation of interfering happenings (see the module docstring).
    duration_tolerance
        Tolerance of duration constraints; ``None`` uses ``epsilon``.
    numeric_tolerance
        Slack of numeric comparisons in conditions (0: exact).
    trace
        Record every happening and the state after it in :attr:`CheckResult.trace`.

    Returns
    -------
    CheckResult
        The verdict; an invalid plan is a result, not an exception.

    Raises
    ------
    CpfleetInputError
        When the domain, problem or plan cannot be read (a
        :class:`~cpfleet.exceptions.PddlSyntaxError`,
        :class:`~cpfleet.exceptions.UnsupportedPddlError` or
        :class:`~cpfleet.exceptions.PlanFormatError` naming file and line).
    ValueError
        When a tolerance is negative or not a number.
    """
    eps = _tolerance(epsilon, "epsilon")
    dur_tol = (
        eps if duration_tolerance is None else _tolerance(duration_tolerance, "duration_tolerance")
    )
    num_tol = _tolerance(numeric_tolerance, "numeric_tolerance")
    dom = load_domain(domain)
    prob = load_problem(problem, dom)
    timed = load_plan(plan)
    return _Checker(dom, prob, eps, dur_tol, num_tol, trace).run(timed)
