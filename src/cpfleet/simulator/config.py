"""Settings of a simulation: the time step, vehicle dynamics and event tolerances."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from cpfleet.exceptions import CpfleetInputError
from cpfleet.simulator.vehicles import VehicleDynamics

__all__ = ["DEFAULT_STEP", "SimulationConfig"]

#: Default sampling step of trajectories and profiles, in seconds.
DEFAULT_STEP = 0.5


@dataclass(frozen=True, slots=True)
class SimulationConfig:
    """How the simulator samples the world and when it reports deviations.

    Parameters
    ----------
    step
        Fixed time step (s) on which trajectories and energy profiles are sampled
        and at which threshold crossings are located; action starts and ends are
        exact (continuous time).
    auv, asv
        Dynamics of the AUVs and of the ASV.
    reserve
        Energy reserve for the ``energy_below_reserve`` event and the energy
        margins; ``None`` uses the domain's ``navigation_reserve``.
    arrival_tolerance, arrival_tolerance_rel
        A move arrives early (late) when its travel time is below (above) the
        nominal ``d / v`` by more than ``arrival_tolerance + arrival_tolerance_rel * d / v``.
    late_tolerance
        An action is late when it ends more than this after its planned end;
        ``None`` uses ``step``.
    asv_wait_limit
        How long (s) an AUV waits at its dock for an absent ASV before its
        refuel fails.
    circle_segments
        Chords of an exploration circle.
    """

    step: float = DEFAULT_STEP
    auv: VehicleDynamics = field(default_factory=VehicleDynamics)
    asv: VehicleDynamics = field(
        default_factory=lambda: VehicleDynamics(max_speed_factor=1.5, acceleration=0.2)
    )
    reserve: float | None = None
    arrival_tolerance: float = 5.0
    arrival_tolerance_rel: float = 0.1
    late_tolerance: float | None = None
    asv_wait_limit: float = 3600.0
    circle_segments: int = 72

    def __post_init__(self) -> None:
        def positive(name: str, value: float, strict: bool) -> None:
            ok = math.isfinite(value) and (value > 0 if strict else value >= 0)
            if isinstance(value, bool) or not ok:
                relation = ">" if strict else ">="
                raise CpfleetInputError(
                    f"SimulationConfig: {name} must be a finite number {relation} 0, got {value!r}",
                    field=name,
                )

        positive("step", self.step, True)
        positive("arrival_tolerance", self.arrival_tolerance, False)
        positive("arrival_tolerance_rel", self.arrival_tolerance_rel, False)
        positive("asv_wait_limit", self.asv_wait_limit, False)
        if self.reserve is not None:
            positive("reserve", self.reserve, False)
        if self.late_tolerance is not None:
            positive("late_tolerance", self.late_tolerance, False)
        if not isinstance(self.circle_segments, int) or self.circle_segments < 3:
            raise CpfleetInputError(
                f"SimulationConfig: circle_segments must be an integer >= 3, "
                f"got {self.circle_segments!r}",
                field="circle_segments",
            )

    @property
    def lateness_tolerance(self) -> float:
        """The effective ``late_tolerance``."""
        return self.step if self.late_tolerance is None else self.late_tolerance
