"""Energy and storage of each AUV over time, from a simulation or from a plan alone.

From a simulation the profiles are the recorded ones (energy drains
continuously along each move); from a plan they are the domain's effects
replayed at the ends of the actions (:func:`~cpfleet.simulator.replay.replay_plan`),
drawn as step functions.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Literal

import numpy as np
from matplotlib.axes import Axes

from cpfleet.mission import Mission
from cpfleet.plan.timed_plan import TimedPlan
from cpfleet.plotting._common import auv_colours, get_axes, plan_of, simulation_of
from cpfleet.simulator.kinematics import FloatArray
from cpfleet.simulator.replay import replay_plan
from cpfleet.simulator.report import ExecutionReport, SimulationResult

if TYPE_CHECKING:
    from cpfleet.result import Result

__all__ = ["CAPACITY_GID", "RESERVE_GID", "plot_energy", "plot_storage"]

#: ``gid`` of the reserve line.
RESERVE_GID = "reserve"
#: ``gid`` of the capacity lines.
CAPACITY_GID = "capacity"


def _mission_of(source: object, mission: Mission | None) -> Mission:
    sim = simulation_of(source)
    if mission is not None:
        return mission
    if sim is not None:
        return sim.mission
    raise ValueError("a mission is needed to replay a plan's profiles")


def _end_time(source: object) -> float:
    sim = simulation_of(source)
    if sim is not None:
        return sim.executed_makespan
    return float(plan_of(source).makespan)  # type: ignore[arg-type]


def _extend(t: FloatArray, v: FloatArray, end: float) -> tuple[FloatArray, FloatArray]:
    if t.size and end > t[-1]:
        return np.append(t, end), np.append(v, v[-1])
    return t, v


def plot_energy(
    source: TimedPlan | SimulationResult | ExecutionReport | Result,
    mission: Mission | None = None,
    *,
    ax: Axes | None = None,
    reserve: float | None = None,
    legend: bool = True,
) -> Axes:
    """Plot each AUV's energy over time with the reserve and capacity lines.

    Parameters
    ----------
    source
        A simulation (recorded profiles) or a plan / result (replayed domain effects).
    mission
        The mission (needed for a plan; a simulation carries its own).
    ax
        Axes to draw on (default: a new figure's).
    reserve
        The reserve line (default: the simulation's reserve, or the domain's
        navigation reserve).
    legend
        Draw a legend.

    Returns
    -------
    Axes
        The axes drawn on.
    """
    ax = get_axes(ax)
    m = _mission_of(source, mission)
    colours = auv_colours(m)
    sim = simulation_of(source)
    end = _end_time(source)
    if sim is not None:
        for a in m.auvs:
            tr = sim.traces.get(a.name)
            if tr is None or tr.energy is None:
                continue
            ax.plot(tr.t, tr.energy, color=colours[a.name], linewidth=1.1, label=a.name)
        level = sim.reserve if reserve is None else reserve
    else:
        profiles = replay_plan(m, plan_of(source))
        for a in m.auvs:
            p = profiles[a.name]
            t, e = _extend(p.t, p.energy, end)
            ax.step(t, e, where="post", color=colours[a.name], linewidth=1.1, label=a.name)
        level = float(m.constants.navigation_reserve) if reserve is None else reserve
    line = ax.axhline(level, color="#777777", linestyle="--", linewidth=0.9, label="reserve")
    line.set_gid(RESERVE_GID)
    for i, cap in enumerate(sorted({float(a.energy_capacity) for a in m.auvs})):
        cl = ax.axhline(
            cap,
            color="#333333",
            linestyle=":",
            linewidth=0.9,
            label="capacity" if i == 0 else "_nolegend_",
        )
        cl.set_gid(CAPACITY_GID)
    ax.set_xlabel("time (s)")
    ax.set_ylabel("energy")
    ax.set_title("Energy per AUV")
    ax.set_ylim(bottom=min(0.0, ax.get_ylim()[0]))
    if legend:
        ax.legend(loc="best", fontsize=7)
    return ax


def plot_storage(
    source: TimedPlan | SimulationResult | ExecutionReport | Result,
    mission: Mission | None = None,
    *,
    ax: Axes | None = None,
    store: Literal["image", "sample", "both"] = "both",
    legend: bool = True,
) -> Axes:
    """Plot each AUV's store levels over time with the capacity lines.

    Image stores are solid lines, sample stores dashed, in the AUV's colour.

    Parameters
    ----------
    source
        A simulation or a plan / result.
    mission
        The mission (needed for a plan).
    ax
        Axes to draw on (default: a new figure's).
    store
        Which stores to draw.
    legend
        Draw a legend.

    Returns
    -------
    Axes
        The axes drawn on.

    Raises
    ------
    ValueError
        On an unknown ``store``.
    """
    if store not in ("image", "sample", "both"):
        raise ValueError(f"store must be 'image', 'sample' or 'both', got {store!r}")
    ax = get_axes(ax)
    m = _mission_of(source, mission)
    colours = auv_colours(m)
    sim = simulation_of(source)
    end = _end_time(source)
    series: dict[str, tuple[FloatArray, FloatArray, FloatArray]] = {}
    if sim is not None:
        for a in m.auvs:
            tr = sim.traces.get(a.name)
            if tr is None or tr.storage_t is None or tr.image is None or tr.sample is None:
                continue
            series[a.name] = (tr.storage_t, tr.image, tr.sample)
    else:
        for name, p in replay_plan(m, plan_of(source)).items():
            series[name] = (p.t, p.image, p.sample)
    for a in m.auvs:
        if a.name not in series:
            continue
        t, im, sa = series[a.name]
        if store in ("image", "both"):
            tt, vv = _extend(t, im, end)
            ax.step(
                tt, vv, where="post", color=colours[a.name], linewidth=1.1, label=f"{a.name} image"
            )
        if store in ("sample", "both"):
            tt, vv = _extend(t, sa, end)
            ax.step(
                tt,
                vv,
                where="post",
                color=colours[a.name],
                linewidth=1.1,
                linestyle="--",
                label=f"{a.name} sample",
            )
    caps: set[float] = set()
    for a in m.auvs:
        if store in ("image", "both"):
            caps.add(float(a.image_capacity))
        if store in ("sample", "both"):
            caps.add(float(a.sample_capacity))
    for i, cap in enumerate(sorted(caps)):
        cl = ax.axhline(
            cap,
            color="#333333",
            linestyle=":",
            linewidth=0.9,
            label="capacity" if i == 0 else "_nolegend_",
        )
        cl.set_gid(CAPACITY_GID)
    ax.set_xlabel("time (s)")
    ax.set_ylabel("stored units")
    ax.set_title("Storage per AUV")
    if legend:
        ax.legend(loc="best", fontsize=7)
    return ax
