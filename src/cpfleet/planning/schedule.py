"""Route-level solutions: what every planner of cpfleet produces.

A :class:`Schedule` fixes, per AUV, the ordered :class:`Step` s of its route
(goal visits, transmissions, refuels, pure navigations, fills) and, optionally,
a planned start time per step.  The planned times are only used to order the steps that share a
resource (the ASV serves refuels one at a time; the TC channel carries one send
at a time); the exporter (:mod:`cpfleet.planning.export`) recomputes exact
earliest start times from the orders, so a schedule built with integer ticks or
by a heuristic always yields a plan whose durations equal the domain's.
"""

from __future__ import annotations

from collections.abc import Iterator, Mapping
from dataclasses import dataclass, field
from fractions import Fraction
from types import MappingProxyType

from cpfleet.planning.instance import StepKind

__all__ = ["Schedule", "Step"]


@dataclass(frozen=True, slots=True)
class Step:
    """One step of an AUV's route.

    Attributes
    ----------
    kind
        Goal visit, transmission, refuel, pure navigation or fill.
    waypoint
        Where the step's actions take place: the observation point's waypoint,
        the transmission centre, the dock refuelled at, where a pure
        navigation ends, or where a fill takes its extra images and samples.
    group
        Index of the visit group (goal visits only).
    send_image, send_sample
        Which stores a transmission sends (at least one).
    fill_image, fill_sample
        Extra takes of a fill (at least one of them positive), each one
        ``rexrov_take_image`` or ``rexrov_take_sample_data`` of the observation
        point :meth:`~cpfleet.planning.instance.PlanningInstance.fill_unit`
        names.
    start
        Planned start time of the step's first action (seconds), if known.
    """

    kind: StepKind
    waypoint: str
    group: int | None = None
    send_image: bool = False
    send_sample: bool = False
    fill_image: int = 0
    fill_sample: int = 0
    start: Fraction | None = field(default=None, compare=False)

    def __post_init__(self) -> None:
        if self.kind is StepKind.GOAL and self.group is None:
            raise ValueError("a goal step needs its visit group")
        if self.kind is not StepKind.GOAL and self.group is not None:
            raise ValueError(f"a {self.kind.value} step has no visit group")
        if self.kind is StepKind.TRANSMIT and not (self.send_image or self.send_sample):
            raise ValueError("a transmit step must send images, samples or both")
        if self.kind is not StepKind.TRANSMIT and (self.send_image or self.send_sample):
            raise ValueError(f"a {self.kind.value} step sends nothing")
        if self.fill_image < 0 or self.fill_sample < 0:
            raise ValueError("a fill step takes a non-negative number of images and samples")
        if self.kind is StepKind.FILL and not (self.fill_image or self.fill_sample):
            raise ValueError("a fill step must take at least one image or sample")
        if self.kind is not StepKind.FILL and (self.fill_image or self.fill_sample):
            raise ValueError(f"a {self.kind.value} step takes no extra images or samples")

    @classmethod
    def goal(cls, group: int, waypoint: str, start: Fraction | None = None) -> Step:
        return cls(StepKind.GOAL, waypoint, group=group, start=start)

    @classmethod
    def transmit(
        cls, waypoint: str, *, image: bool, sample: bool, start: Fraction | None = None
    ) -> Step:
        return cls(StepKind.TRANSMIT, waypoint, send_image=image, send_sample=sample, start=start)

    @classmethod
    def refuel(cls, dock: str, start: Fraction | None = None) -> Step:
        return cls(StepKind.REFUEL, dock, start=start)

    @classmethod
    def navigate(cls, waypoint: str, start: Fraction | None = None) -> Step:
        return cls(StepKind.NAVIGATE, waypoint, start=start)

    @classmethod
    def fill(
        cls, waypoint: str, *, image: int = 0, sample: int = 0, start: Fraction | None = None
    ) -> Step:
        return cls(StepKind.FILL, waypoint, fill_image=image, fill_sample=sample, start=start)

    def __str__(self) -> str:
        if self.kind is StepKind.GOAL:
            return f"goal#{self.group}@{self.waypoint}"
        if self.kind is StepKind.TRANSMIT:
            sent = (("image", self.send_image), ("sample", self.send_sample))
            what = "+".join(name for name, on in sent if on)
            return f"send[{what}]@{self.waypoint}"
        if self.kind is StepKind.NAVIGATE:
            return f"navigate@{self.waypoint}"
        if self.kind is StepKind.FILL:
            taken = (("image", self.fill_image), ("sample", self.fill_sample))
            what = "+".join(f"{n} {name}" for name, n in taken if n)
            return f"fill[{what}]@{self.waypoint}"
        return f"refuel@{self.waypoint}"


@dataclass(frozen=True)
class Schedule:
    """Routes of every AUV (AUVs without work have an empty route)."""

    routes: Mapping[str, tuple[Step, ...]]

    def __post_init__(self) -> None:
        object.__setattr__(
            self, "routes", MappingProxyType({k: tuple(v) for k, v in self.routes.items()})
        )

    def steps(self) -> Iterator[tuple[str, int, Step]]:
        """Every ``(auv, position, step)``."""
        for auv, route in self.routes.items():
            for i, s in enumerate(route):
                yield auv, i, s

    def allocation(self) -> dict[str, list[int]]:
        """Visit groups per AUV, in route order."""
        return {
            auv: [s.group for s in route if s.group is not None]
            for auv, route in self.routes.items()
        }

    def count(self, kind: StepKind) -> int:
        return sum(1 for _, _, s in self.steps() if s.kind is kind)
