"""Replanning: the mission that remains from an execution state, and the planner call.

:func:`state_mission` builds the :class:`~cpfleet.mission.Mission` a planner
solves when the dispatcher replans at time ``t``: every AUV that can still act
starts at the waypoint where its executing actions leave it, with the energy
and store levels they leave it with; the ASV starts where its executing action
leaves it; the goals are those neither achieved nor being achieved.  An AUV
whose battery ran dry is left out, so its goals go to the others.

With consumption adaptation an AUV's ``consumption_rate`` is replaced by the
rate observed during the execution (rounded up to ``10**-4``), so the new plan
budgets energy for the current and the faults the world has shown so far.

Planners
--------
A planner is any callable ``(mission, PlanRequest) -> TimedPlan | None``
(``None``: no plan found).  :func:`default_planner` calls :func:`cpfleet.solve`
with the request's limits (a GA-mode solve whose greedy heuristic answers in a
fraction of a second, improved by CP-SAT while time remains).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field, replace

from cpfleet.mission import AUV, Goal, Mission
from cpfleet.plan.timed_plan import TimedPlan

__all__ = [
    "AuvState",
    "PlanRequest",
    "Planner",
    "default_planner",
    "heuristic_planner",
    "state_mission",
]


@dataclass(frozen=True, slots=True)
class AuvState:
    """Where an AUV will be, and with what, once its committed actions end.

    Attributes
    ----------
    waypoint
        Its waypoint.
    energy
        Its battery level.
    image, sample
        Its store levels.
    consumption_rate
        The consumption rate to plan with (``None``: the mission's).
    """

    waypoint: str
    energy: float
    image: int
    sample: int
    consumption_rate: float | None = None


@dataclass(frozen=True, slots=True)
class PlanRequest:
    """What the dispatcher asks of a planner.

    Attributes
    ----------
    time_limit
        Seconds the planner may use.
    seed
        Random seed.
    workers
        Solver threads.
    hint
        The part of the previous plan that is being replaced, in the new plan's
        time frame (for planners that accept a starting solution).
    cuts
        Where a planner that knows them adds the stages its time limit cut
        short (:attr:`cpfleet.result.Result.clock_cuts`: the plan then depends
        on the machine's speed); the dispatcher records them with the replan.
        :func:`default_planner` and :func:`heuristic_planner` do.
    """

    time_limit: float
    seed: int = 0
    workers: int = 1
    hint: TimedPlan | None = None
    cuts: list[str] = field(default_factory=list, compare=False)


Planner = Callable[[Mission, PlanRequest], TimedPlan | None]


def _ceil4(value: float) -> float:
    return math.ceil(value * 10_000 - 1e-9) / 10_000


def state_mission(
    mission: Mission,
    auvs: Mapping[str, AuvState],
    asv_waypoint: str | None,
    goals: tuple[Goal, ...],
    *,
    name: str | None = None,
) -> Mission:
    """The mission of the remaining goals from an execution state.

    Parameters
    ----------
    mission
        The original mission (places, constants, fleet parameters).
    auvs
        State of every AUV that can still act; AUVs not listed are left out.
    asv_waypoint
        Where the ASV starts (``None``: where the mission says).
    goals
        The goals still to achieve.
    name
        Name of the new mission (default: the original name).

    Raises
    ------
    MissionError
        When no AUV is left, or a state is invalid for the mission.
    """
    fleet: list[AUV] = []
    for auv in mission.auvs:
        st = auvs.get(auv.name)
        if st is None:
            continue
        rate = auv.consumption_rate
        if st.consumption_rate is not None:
            rate = _ceil4(max(st.consumption_rate, 0.0))
        energy = min(float(auv.energy_capacity), max(0.0, math.floor(st.energy * 1e6) / 1e6))
        fleet.append(
            replace(
                auv,
                start=st.waypoint,
                initial_energy=energy,
                initial_image_data=min(max(st.image, 0), auv.image_capacity),
                initial_sample_data=min(max(st.sample, 0), auv.sample_capacity),
                consumption_rate=rate,
            )
        )
    asv = mission.asv
    if asv is not None and asv_waypoint is not None:
        asv = replace(asv, start=asv_waypoint)
    can_act = mission.can_act
    if can_act is not None:
        kept = {a.name for a in fleet}
        can_act = {k: v for k, v in can_act.items() if k in kept}
    return mission.replace(
        name=name or mission.name,
        auvs=tuple(fleet),
        asv=asv,
        goals=tuple(goals),
        can_act=can_act,
    )


def default_planner(mission: Mission, request: PlanRequest) -> TimedPlan | None:
    """Plan with :func:`cpfleet.solve` (GA mode, the request's limits, no checking).

    The request's hint (the rest of the old plan) is passed to
    ``cpfleet.solve`` as its warm start.
    """
    from cpfleet.pipeline import solve

    result = solve(
        mission,
        mode="ga",
        time_limit=max(request.time_limit, 0.1),
        seed=request.seed,
        workers=max(1, request.workers),
        check=False,
        hint=request.hint,
    )
    request.cuts.extend(result.clock_cuts)
    if result.plan is None or len(result.plan) == 0:
        return None
    return result.plan


def heuristic_planner(mission: Mission, request: PlanRequest) -> TimedPlan | None:
    """Plan with the greedy heuristic alone: :func:`cpfleet.solve` without its search stages.

    Goal allocation, construction and export (``stages=()``, no checking);
    the request's hint, when there is one, gives the AUVs' preferred visit
    orders, and the request's time limit is the budget.
    """
    from cpfleet.pipeline import solve

    result = solve(
        mission,
        mode="ga",
        time_limit=max(request.time_limit, 0.1),
        seed=request.seed,
        workers=1,
        check=False,
        hint=request.hint,
        stages=(),
    )
    request.cuts.extend(result.clock_cuts)
    if result.plan is None or len(result.plan) == 0:
        return None
    return result.plan
