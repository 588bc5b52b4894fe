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

Both take the mission as a :class:`~cpfleet.mission.Mission` or as what
:func:`cpfleet.loading.load_mission` resolves (a preset name, a ``.json`` or
``.pddl`` file), and the plan as a :class:`~cpfleet.plan.timed_plan.TimedPlan`
or the path of a plan file (read with
:func:`~cpfleet.plan.timed_plan.read_plan`).  A seed is an integer in
``[0, MAX_SEED]`` (:data:`cpfleet.pipeline.MAX_SEED`: it also seeds the planner).
"""

from __future__ import annotations

import dataclasses
import os
from collections.abc import Iterable, Sequence
from pathlib import Path

from cpfleet.currents import CurrentField, SeaCurrent
from cpfleet.exceptions import CpfleetError
from cpfleet.loading import as_mission
from cpfleet.mission import Mission
from cpfleet.plan.timed_plan import TimedPlan, read_plan
from cpfleet.simulator.config import DEFAULT_STEP, SimulationConfig
from cpfleet.simulator.dispatcher import Dispatcher, ReplanPolicy
from cpfleet.simulator.disturbances import (
    Disturbances,
    Fault,
    Perturbation,
    parse_fault,
)
from cpfleet.simulator.replanning import Planner, PlanRequest, default_planner
from cpfleet.simulator.report import ExecutionReport, SimulationResult

__all__ = [
    "CurrentLike",
    "FaultLike",
    "MissionLike",
    "PlanLike",
    "execute",
    "make_disturbances",
    "simulate",
]

CurrentLike = SeaCurrent | CurrentField | tuple[float, float] | Sequence[float]
FaultLike = Fault | str
MissionLike = Mission | str | os.PathLike[str]
PlanLike = TimedPlan | str | os.PathLike[str]


def _plan_argument(value: object) -> TimedPlan:
    """The plan ``value`` is or names: a :class:`TimedPlan` or a plan file path."""
    if isinstance(value, TimedPlan):
        return value
    if isinstance(value, str | os.PathLike):
        return read_plan(value if isinstance(value, str) else Path(value))
    raise TypeError(
        "plan must be a cpfleet.plan.timed_plan.TimedPlan or the path of a timed-plan file, "
        f"got {type(value).__name__} {value!r}"[:300]
    )


def _seed_argument(seed: object) -> int | None:
    if seed is None:
        return None
    from cpfleet.pipeline import check_seed

    return check_seed(seed)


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
        On a current that is not two finite numbers, a malformed fault, or a
        seed that is not an integer in ``[0, MAX_SEED]``.
    """
    seed = _seed_argument(seed)
    sea: SeaCurrent | CurrentField
    if isinstance(current, SeaCurrent | CurrentField):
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
    mission: MissionLike,
    plan: PlanLike,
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
        The mission the plan was made for, or a preset name or mission file
        path (see the module docstring).
    plan
        The timed plan, or the path of a timed-plan file.
    current
        Sea current ``(u, v)`` in m/s, or a :class:`~cpfleet.currents.CurrentField`.
    seed
        Seed of the random perturbation (``None``: deterministic), an integer
        in ``[0, MAX_SEED]``.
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
        When the plan does not fit the mission, an argument is malformed, or
        a mission or plan file cannot be read.
    TypeError
        When ``mission`` or ``plan`` is of none of the accepted types.
    """
    the_mission = as_mission(mission)
    the_plan = _plan_argument(plan)
    dist = make_disturbances(current, faults, seed, perturbation)
    dispatcher = Dispatcher(
        the_mission, the_plan, config=_config(config, step), disturbances=dist, replan=False
    )
    return dispatcher.run().simulation


def execute(
    mission: MissionLike,
    plan: PlanLike | None = None,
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
    forecast: CurrentLike | None = None,
) -> ExecutionReport:
    """Execute ``mission`` with the dispatcher, replanning when the world deviates.

    Parameters
    ----------
    mission
        The mission, or a preset name or mission file path (see the module
        docstring).
    plan
        The plan to start with, or the path of a timed-plan file; ``None``
        solves the mission first with ``planner`` and ``time_limit``.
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
    forecast
        The current the plan and the replans are made for (``None``: still
        water).  The dispatcher then expects each move to drain what it drains
        in the forecast (the water distances of
        :func:`~cpfleet.currents.current_aware_mission`), so that only the
        departures of ``current`` from the forecast trigger replans and adapt
        the consumption rate; the replanner must plan for the forecast too
        (e.g. :class:`~cpfleet.simulator.montecarlo.ForecastPlanner`).

    Returns
    -------
    ExecutionReport
        Executed vs planned makespan, replans with cause and time, goals
        achieved and lost, energy margins, and the simulation itself; when it
        planned the first plan, the stages its time limit cut
        (``first_plan_cuts``).

    Raises
    ------
    CpfleetError
        When no plan is given and the planner finds none.
    CpfleetInputError
        When the plan does not fit the mission, an argument is malformed (a
        seed outside ``[0, MAX_SEED]``), or a mission or plan file cannot be read.
    TypeError
        When ``mission`` or ``plan`` is of none of the accepted types.
    """
    seed = _seed_argument(seed)
    the_mission = as_mission(mission)
    the_plan = None if plan is None else _plan_argument(plan)
    chosen: Planner = planner if planner is not None else default_planner
    if policy is None:
        policy = ReplanPolicy(time_limit=time_limit, seed=seed or 0)
    first_cuts: tuple[str, ...] = ()
    if the_plan is None:
        request = PlanRequest(time_limit, seed or 0, policy.workers)
        the_plan = chosen(the_mission, request)
        if the_plan is None:
            raise CpfleetError(f"the planner found no plan for mission {the_mission.name!r}")
        first_cuts = tuple(request.cuts)
    dist = make_disturbances(current, faults, seed, perturbation)
    expected = None
    if forecast is not None:
        from cpfleet.currents import current_aware_mission

        expected = current_aware_mission(the_mission, forecast)
    dispatcher = Dispatcher(
        the_mission,
        the_plan,
        config=_config(config, step),
        disturbances=dist,
        replan=replan,
        policy=policy,
        planner=chosen,
        expected=expected,
    )
    for t in replan_at:
        dispatcher.request_replan(float(t))
    report = dispatcher.run()
    if first_cuts:
        report = dataclasses.replace(report, first_plan_cuts=first_cuts)
    return report
