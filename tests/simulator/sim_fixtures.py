"""Test data of the simulator and plotting tests: a small mission and a valid plan.

The mission has one AUV (speed 0.5 m/s, so durations are short decimals), one
observation point, one dock, the transmission centre and the ASV.  The plan
navigates to the point, explores and images it, refuels at the dock served by
the ASV, undocks, navigates to the TC and sends the image: every action kind
that involves energy, storage, the ASV and the channel.
"""

from __future__ import annotations

from cpfleet.mission import (
    ASV,
    AUV,
    DockingPoint,
    Goal,
    GoalKind,
    Mission,
    ObservationPoint,
    TransmissionCentre,
    Waypoint,
)
from cpfleet.plan.timed_plan import TimedPlan, parse_plan

__all__ = ["SMALL_PLAN", "small_mission_factory", "small_plan"]

SMALL_PLAN = """\
0.000: (asv_wamv_navigate wamv1 wp4 wp2) [90.000]
0.000: (rexrov_navigate rexrov1 wp0 wp1) [180.000]
180.002: (rexrov_explore_ob rexrov1 wp1 ob1) [200.960]
380.964: (rexrov_take_image rexrov1 ob1 wp1 cam1) [20.000]
400.966: (rexrov_refuelling wamv1 rexrov1 wp1 wp2) [404.558]
805.526: (rexrov_undock rexrov1 wp2) [10.000]
815.528: (rexrov_navigate rexrov1 wp2 wp3) [216.333]
1031.863: (rexrov_send_image_data rexrov1 wp3) [30.000]
"""


def small_mission_factory(**auv_changes: object) -> Mission:
    """The small mission; ``auv_changes`` override fields of its AUV."""
    fields: dict[str, object] = {
        "name": "rexrov1",
        "start": "wp0",
        "speed": 0.5,
        "energy_capacity": 100.0,
        "initial_energy": 35.0,
        "consumption_rate": 0.1,
        "recharge_rate": 0.2,
        "image_capacity": 1,
        "sample_capacity": 1,
        "camera": "cam1",
        "perception_sensor": "per1",
    }
    fields.update(auv_changes)
    auv = AUV(**fields)  # type: ignore[arg-type]
    return Mission(
        name="small",
        waypoints=(
            Waypoint("wp0", 0.0, 0.0),
            Waypoint("wp1", 30.0, 0.0, region=1),
            Waypoint("wp2", 0.0, 30.0, region=1),
            Waypoint("wp3", -20.0, 0.0),
            Waypoint("wp4", 0.0, 60.0),
        ),
        observation_points=(ObservationPoint("ob1", "wp1"),),
        docks=(DockingPoint("wp2"),),
        transmission_centre=TransmissionCentre("wp3"),
        auvs=(auv,),
        asv=ASV("wamv1", "wp4", speed=1.0),
        goals=(
            Goal(GoalKind.EXPLORE, "ob1"),
            Goal(GoalKind.IMAGE, "ob1"),
            Goal(GoalKind.DATA, "wp3"),
        ),
    )


def small_plan() -> TimedPlan:
    """The valid plan of the small mission."""
    return parse_plan(SMALL_PLAN)
