"""An independent plan checker for PDDL2.1 temporal plans.

:func:`check_plan` interprets the PDDL domain it is given and checks a timed
plan against a problem by the semantics of durative actions, in exact
arithmetic; it returns a :class:`CheckResult` listing every
:class:`Failure` with its :class:`FailureKind`.  It shares no code with any
planner, so it can certify their plans.
"""

from cpfleet.checker.checker import check_plan, load_domain, load_plan, load_problem
from cpfleet.checker.result import CheckResult, Failure, FailureKind, TraceStep, format_value
from cpfleet.checker.state import State, Universe

__all__ = [
    "CheckResult",
    "Failure",
    "FailureKind",
    "State",
    "TraceStep",
    "Universe",
    "check_plan",
    "format_value",
    "load_domain",
    "load_plan",
    "load_problem",
]
