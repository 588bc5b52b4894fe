"""Kinematic simulation of timed plans, and their execution with replanning.

* :func:`simulate` -- execute a timed plan in continuous time: vehicles follow
  straight tracks and exploration circles at their speeds, through a sea
  current, with acceleration limits; energy drains per metre of water and per
  action as the domain says; the events of the execution are reported.
* :func:`execute` -- the dispatch loop: actions start when their time comes
  and their conditions hold, overruns push what depends on them, and the
  remaining goals are replanned when the world deviates from the plan.
* :func:`replay_plan` -- the energy and storage a plan predicts (domain effects).
* :func:`monte_carlo` -- many seeded executions of a plan in random currents
  and faults, on Dask (:mod:`cpfleet.simulator.montecarlo`, the ``sim`` extra).
"""

from cpfleet.currents import SeaCurrent
from cpfleet.simulator.actions import ActionKind, GroundAction, ground_action
from cpfleet.simulator.config import DEFAULT_STEP, SimulationConfig
from cpfleet.simulator.dispatcher import Dispatcher, ReplanPolicy
from cpfleet.simulator.disturbances import (
    BatteryFault,
    DelayFault,
    Disturbances,
    Fault,
    Perturbation,
    parse_current,
    parse_fault,
)
from cpfleet.simulator.events import Event, EventKind, Severity
from cpfleet.simulator.montecarlo import (
    MonteCarloResult,
    MonteCarloRun,
    RandomFault,
    monte_carlo,
    parse_random_fault,
)
from cpfleet.simulator.replanning import (
    AuvState,
    Planner,
    PlanRequest,
    default_planner,
    heuristic_planner,
    state_mission,
)
from cpfleet.simulator.replay import DomainProfile, replay_plan
from cpfleet.simulator.report import (
    ActionStatus,
    ExecutedAction,
    ExecutionReport,
    ReplanRecord,
    SimulationResult,
    VehicleTrace,
)
from cpfleet.simulator.simulator import execute, make_disturbances, simulate
from cpfleet.simulator.vehicles import VehicleDynamics, VehicleKind

__all__ = [
    "DEFAULT_STEP",
    "ActionKind",
    "ActionStatus",
    "AuvState",
    "BatteryFault",
    "DelayFault",
    "Dispatcher",
    "Disturbances",
    "DomainProfile",
    "Event",
    "EventKind",
    "ExecutedAction",
    "ExecutionReport",
    "Fault",
    "GroundAction",
    "MonteCarloResult",
    "MonteCarloRun",
    "Perturbation",
    "PlanRequest",
    "Planner",
    "RandomFault",
    "ReplanPolicy",
    "ReplanRecord",
    "SeaCurrent",
    "Severity",
    "SimulationConfig",
    "SimulationResult",
    "VehicleDynamics",
    "VehicleKind",
    "VehicleTrace",
    "default_planner",
    "execute",
    "ground_action",
    "heuristic_planner",
    "make_disturbances",
    "monte_carlo",
    "parse_current",
    "parse_fault",
    "parse_random_fault",
    "replay_plan",
    "simulate",
    "state_mission",
]
