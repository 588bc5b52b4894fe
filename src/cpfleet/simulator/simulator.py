"""The two entry points: :func:`simulate` a plan, :func:`execute` a mission with replanning.

:func:`simulate` executes a timed plan as it is (actions start at their plan
time, pushed only by what they depend on; nothing is replanned) and returns the
:class:`~cpfleet.simulator.report.SimulationResult`.  :func:`execute` runs the
dispatcher with replanning (solving the mission first when no plan is given)
and returns the :class:`~cpfleet.simulator.report.ExecutionReport`.

Both accept the disturbances of :mod:`cpfleet.simulator.disturbances`: a sea
current ``(u, v)`` in m/s, a seed (which turns on the default random
:class:`~cpfleet.simulator.disturbances.Perturbation` unless one is given), and
faults (objects or their text form, e.g. ``"battery:rexrov1:2@300"``).
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence

from cpfleet.exceptions import CpfleetError
from cpfleet.mission import Mission
from cpfleet.plan.timed_plan import TimedPlan
from cpfleet.simulator.config import DEFAULT_STEP, SimulationConfig
from cpfleet.simulator.dispatcher import Dispatcher, ReplanPolicy
from cpfleet.simulator.disturbances import (
    Disturbances,
    Fault,
    Perturbation,
    SeaCurrent,
    parse_fault,
)
from cpfleet.simulator.replanning import Planner, PlanRequest, default_planner
from cpfleet.simulator.report import ExecutionReport, SimulationResult

__all__ = ["CurrentLike", "FaultLike", "execute", "make_disturbances", "simulate"]

CurrentLike = SeaCurrent | tuple[float, float] | Sequence[float]
FaultLike = Fault | str


def make_disturbances(
    current: CurrentLike = (0.0, 0.0),
    faults: Iterable[FaultLike] = (),
    seed: int | None = None,
    perturbation: Perturbation | None = None,
) -> Disturbances:
    """The :class:`Disturbances` of the arguments of :func:`simulate` and :func:`execute`.

    A ``seed`` without a ``perturbation`` turns on the default perturbation.

    Raises
    ------
    CpfleetInputError
        On a current that is not two finite numbers or a malformed fault.
    """
    if isinstance(current, SeaCurrent):
        sea = current
    else:
        values = list(current)
        if len(values) != 2:
            from cpfleet.exceptions import CpfleetInputError

            raise CpfleetInputError(f"current must be (u, v) in m/s, got {current!r}")
        sea = SeaCurrent(values[0], values[1])
    parsed = [parse_fault(f) if isinstance(f, str) else f for f in faults]
    if perturbation is None and seed is not None:
        perturbation = Perturbation()
    return Disturbances(sea, perturbation, parsed, seed)


def _config(config: SimulationConfig | None, step: float | None) -> SimulationConfig:
    if config is None:
        return SimulationConfig(step=DEFAULT_STEP if step is None else step)
    if step is not None and step != config.step:
        from dataclasses import replace

        return replace(config, step=step)
    return config


def simulate(
    mission: Mission,
    plan: TimedPlan,
    *,
    current: CurrentLike = (0.0, 0.0),
    seed: int | None = None,
    faults: Iterable[FaultLike] = (),
    step: float | None = None,
    perturbation: Perturbation | None = None,
    config: SimulationConfig | None = None,
) -> SimulationResult:
    """Execute ``plan`` for ``mission`` in the kinematic simulator, without replanning.

    Parameters
    ----------
    mission
        The mission the plan was made for.
    plan
        The timed plan.
    current
        Sea current ``(u, v)`` in m/s.
    seed
        Seed of the random perturbation (``None``: deterministic).
    faults
        Injected faults.
    step
        Sampling step in seconds (default :data:`~cpfleet.simulator.config.DEFAULT_STEP`).
    perturbation
        The random perturbation (default: :class:`Perturbation` when ``seed`` is set).
    config
        Further settings (dynamics, tolerances).

    Returns
    -------
    SimulationResult
        Trajectories, profiles, events, executed makespan, goals achieved and lost.

    Raises
    ------
    CpfleetInputError
        When the plan does not fit the mission, or an argument is malformed.
    """
    dist = make_disturbances(current, faults, seed, perturbation)
    dispatcher = Dispatcher(
        mission, plan, config=_config(config, step), disturbances=dist, replan=False
    )
    return dispatcher.run().simulation


def execute(
    mission: Mission,
    plan: TimedPlan | None = None,
    *,
    replan: bool = True,
    current: CurrentLike = (0.0, 0.0),
    faults: Iterable[FaultLike] = (),
    seed: int | None = None,
    time_limit: float = 2.0,
    step: float | None = None,
    perturbation: Perturbation | None = None,
    config: SimulationConfig | None = None,
    policy: ReplanPolicy | None = None,
    planner: Planner | None = None,
    replan_at: Iterable[float] = (),
) -> ExecutionReport:
    """Execute ``mission`` with the dispatcher, replanning when the world deviates.

    Parameters
    ----------
    mission
        The mission.
    plan
        The plan to start with; ``None`` solves the mission first with
        ``planner`` and ``time_limit``.
    replan
        Whether to replan (``False``: execute and report, as :func:`simulate`).
    current, faults, seed, step, perturbation, config
        As for :func:`simulate`.
    time_limit
        Planner seconds for the first plan and for each replan (unless
        ``policy`` says otherwise).
    policy
        Replanning thresholds (default: :class:`ReplanPolicy` with ``time_limit``).
    planner
        The planner (default: :func:`cpfleet.solve` in GA mode).
    replan_at
        Times at which to replan on demand.

    Returns
    -------
    ExecutionReport
        Executed vs planned makespan, replans with cause and time, goals
        achieved and lost, energy margins, and the simulation itself.

    Raises
    ------
    CpfleetError
        When no plan is given and the planner finds none.
    CpfleetInputError
        When the plan does not fit the mission, or an argument is malformed.
    """
    chosen: Planner = planner if planner is not None else default_planner
    if policy is None:
        policy = ReplanPolicy(time_limit=time_limit, seed=seed or 0)
    if plan is None:
        plan = chosen(mission, PlanRequest(time_limit, seed or 0, policy.workers))
        if plan is None:
            raise CpfleetError(f"the planner found no plan for mission {mission.name!r}")
    dist = make_disturbances(current, faults, seed, perturbation)
    dispatcher = Dispatcher(
        mission,
        plan,
        config=_config(config, step),
        disturbances=dist,
        replan=replan,
        policy=policy,
        planner=chosen,
    )
    for t in replan_at:
        dispatcher.request_replan(float(t))
    return dispatcher.run()
