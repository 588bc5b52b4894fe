"""The domain's vocabulary and numbers, in one place.

The planner, the CP-SAT model, the exporter, the plan format and the
simulator all speak of the same actions and measure time on the same grid;
they read both from here.

Time grid
    Exported start times and durations are multiples of
    :data:`TIME_GRID` ``= 10**-TIME_DECIMALS`` s (a millisecond);
    CP-SAT's integer times count :data:`TICKS_PER_SECOND` ticks a second on
    the same grid.  :func:`grid_up`, :func:`grid_nearest` and
    :func:`grid_down` round onto it.
Exact numbers
    :func:`to_fraction` turns a number or its text into an exact
    :class:`~fractions.Fraction` (floats through their shortest decimal text),
    the arithmetic of plans, the exporter and the checker.
Actions
    :class:`Action` names the domain's durative actions (those of the
    published ``domain_surface_auvs`` and of cpfleet's domain alike).
"""

from __future__ import annotations

import math
from enum import StrEnum
from fractions import Fraction

__all__ = [
    "TICKS_PER_SECOND",
    "TIME_DECIMALS",
    "TIME_GRID",
    "Action",
    "Number",
    "grid_down",
    "grid_nearest",
    "grid_up",
    "to_fraction",
]

Number = int | float | str | Fraction

#: Decimals of exported start times and durations.
TIME_DECIMALS = 3

#: Ticks per second of the integer time grid (CP-SAT's times, the improver's
#: milliseconds): ``10**TIME_DECIMALS``.
TICKS_PER_SECOND = 1000
assert TICKS_PER_SECOND == 10**TIME_DECIMALS

#: The time grid's step in seconds.
TIME_GRID = Fraction(1, TICKS_PER_SECOND)


class Action(StrEnum):
    """The domain's durative actions (the PDDL names)."""

    NAVIGATE = "rexrov_navigate"
    REFUEL = "rexrov_refuelling"
    UNDOCK = "rexrov_undock"
    EXPLORE = "rexrov_explore_ob"
    TAKE_IMAGE = "rexrov_take_image"
    TAKE_SAMPLE = "rexrov_take_sample_data"
    APPROACH = "rexrov_target_approach"
    IDENTIFY = "rexrov_target_id"
    SEND_IMAGE = "rexrov_send_image_data"
    SEND_SAMPLE = "rexrov_send_sample_data"
    ASV_NAVIGATE = "asv_wamv_navigate"


def to_fraction(value: Number) -> Fraction:
    """Exact conversion: strings and floats go through their shortest decimal text."""
    if isinstance(value, Fraction):
        return value
    if isinstance(value, bool):
        raise TypeError("a boolean is not a time")
    if isinstance(value, int):
        return Fraction(value)
    if isinstance(value, float):
        return Fraction(repr(value))
    if not isinstance(value, str):
        raise TypeError(f"expected a number, got {value!r}")
    return Fraction(value.strip())


def grid_up(value: Fraction) -> Fraction:
    """``value`` rounded up onto the time grid: ``ceil(v / g) * g``."""
    return Fraction(math.ceil(value / TIME_GRID)) * TIME_GRID


def grid_nearest(value: Fraction) -> Fraction:
    """``value`` rounded to the nearest grid point: ``round(v / g) * g``."""
    return Fraction(round(value / TIME_GRID)) * TIME_GRID


def grid_down(value: Fraction) -> Fraction:
    """``value`` rounded down onto the time grid: ``floor(v / g) * g``."""
    return Fraction(math.floor(value / TIME_GRID)) * TIME_GRID
