"""Timed plans: data types and the PDDL2.1 timed-plan text format."""

from cpfleet.plan.timed_plan import (
    TimedAction,
    TimedPlan,
    format_decimal,
    parse_plan,
    read_plan,
    write_plan,
)
from cpfleet.vocabulary import to_fraction

__all__ = [
    "TimedAction",
    "TimedPlan",
    "format_decimal",
    "parse_plan",
    "read_plan",
    "to_fraction",
    "write_plan",
]
