"""Vehicle dynamics and the mutable state of each vehicle during a simulation.

Dynamics
--------
The domain states each vehicle's *average* forward speed ``v`` (its cruise
speed through the water, the PDDL ``*_avg_forward_speed``); the published
domain notes a maximum of 1.5 times that (0.5 m/s for 1/3 m/s).  A vehicle
cruises at ``v``, speeds up to at most ``v_max = max_speed_factor * v`` only to
keep a ground speed of ``min_headway * v`` against a cross or head current, and
changes speed at most at ``acceleration`` (m/s^2).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from enum import StrEnum

from cpfleet.exceptions import CpfleetInputError

__all__ = ["VehicleDynamics", "VehicleKind", "VehicleState"]


class VehicleKind(StrEnum):
    AUV = "auv"
    ASV = "asv"


@dataclass(frozen=True, slots=True)
class VehicleDynamics:
    """Kinematic limits of a class of vehicles (see the module docstring).

    Parameters
    ----------
    max_speed_factor
        ``v_max / v``, >= 1.
    acceleration
        Acceleration and braking limit in m/s^2, > 0 (``inf``: none).
    min_headway
        Least ground speed, as a fraction of ``v``, the vehicle keeps by speeding
        up; in ``(0, 1]``.
    """

    max_speed_factor: float = 1.5
    acceleration: float = 0.1
    min_headway: float = 0.25

    def __post_init__(self) -> None:
        if not (math.isfinite(self.max_speed_factor) and self.max_speed_factor >= 1.0):
            raise CpfleetInputError(
                f"VehicleDynamics: max_speed_factor must be >= 1, got {self.max_speed_factor!r}"
            )
        if not self.acceleration > 0:
            raise CpfleetInputError(
                f"VehicleDynamics: acceleration must be > 0, got {self.acceleration!r}"
            )
        if not (0.0 < self.min_headway <= 1.0):
            raise CpfleetInputError(
                f"VehicleDynamics: min_headway must be in (0, 1], got {self.min_headway!r}"
            )


@dataclass(slots=True)
class VehicleState:
    """What one vehicle is and holds at the current simulation time.

    Attributes
    ----------
    name, kind
        The vehicle.
    x, y
        Position in metres.
    heading
        Direction of the last move (radians from the x axis).
    waypoint
        The waypoint the vehicle is at, or ``None`` while it moves or after it
        stopped between waypoints.
    energy, capacity
        Battery level and capacity (AUVs; the ASV's are not used by the domain).
    image, sample
        Store levels (AUVs).
    docked
        Whether an AUV is docked to the ASV (between a refuel and its undock).
    deployed
        Waypoints where the ASV counts as deployed for a refuel (the domain's
        ``robot_surface_deployed``: set when it arrives, cleared by the refuel
        it serves; a navigation away does not clear it, so it may be stale).
    inspected
        Waypoints the AUV has navigated to (the domain's ``rexrov_point_inspected``).
    approached
        Observation points the AUV has approached (``rexrov_approached``).
    stranded
        Whether the vehicle stopped for good (its battery ran dry, or it could not
        make headway): it executes nothing more.
    busy
        The identifier of the action the vehicle is executing, if any.
    """

    name: str
    kind: VehicleKind
    x: float
    y: float
    waypoint: str | None
    energy: float = 0.0
    capacity: float = 0.0
    image: int = 0
    sample: int = 0
    heading: float = math.pi / 2
    docked: bool = False
    deployed: set[str] | None = None
    inspected: set[str] | None = None
    approached: set[str] | None = None
    stranded: bool = False
    busy: int | None = None
    below_reserve: bool = False

    def __post_init__(self) -> None:
        if self.inspected is None:
            self.inspected = set()
        if self.approached is None:
            self.approached = set()
        if self.deployed is None:
            self.deployed = set()

    @property
    def position(self) -> tuple[float, float]:
        return (self.x, self.y)
