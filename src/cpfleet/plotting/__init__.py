"""Plots of missions, plans, executions and solves (matplotlib).

Every ``plot_x(..., ax=None)`` draws on ``ax`` (or on a new figure's axes)
and returns the axes; none calls ``show``.  :func:`save_solution_plots` writes
the standard set of figures for a solution to a folder, without pyplot, so it
works headless.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

from cpfleet.files import atomic_output
from cpfleet.mission import Mission
from cpfleet.plan.timed_plan import TimedPlan
from cpfleet.plotting._common import ACTION_COLOURS, auv_colours
from cpfleet.plotting.plot_anytime import plot_anytime, trace_points
from cpfleet.plotting.plot_execution import plot_execution
from cpfleet.plotting.plot_gantt import plot_gantt
from cpfleet.plotting.plot_mission import plot_mission
from cpfleet.plotting.plot_profiles import plot_energy, plot_storage
from cpfleet.simulator.report import ExecutionReport, SimulationResult

if TYPE_CHECKING:
    from cpfleet.result import Result

__all__ = [
    "ACTION_COLOURS",
    "auv_colours",
    "plot_anytime",
    "plot_energy",
    "plot_execution",
    "plot_gantt",
    "plot_mission",
    "plot_storage",
    "save_solution_plots",
    "trace_points",
]

_FORMATS = ("png", "pdf", "svg")


def save_solution_plots(
    mission: Mission,
    result_or_plan: Result | TimedPlan | SimulationResult | ExecutionReport,
    directory: str | Path,
    *,
    simulation: SimulationResult | ExecutionReport | None = None,
    fmt: str = "png",
    dpi: int = 120,
) -> list[Path]:
    """Write the map, Gantt chart, energy and storage profiles of a solution.

    Files are named ``<mission>_<plot>.<fmt>`` in ``directory`` (created if
    needed): ``map`` (with the trajectories, and the allocation as executed,
    when a simulation is given or is the solution), ``gantt``, ``energy``,
    ``storage``, plus ``anytime`` for a
    result with a trace and ``execution`` (planned vs executed) for a
    simulation.  A result without a plan yields the map and the anytime curve.

    Parameters
    ----------
    mission
        The mission.
    result_or_plan
        A :func:`cpfleet.solve` result, a timed plan, or a simulation / execution report.
    directory
        Output folder.
    simulation
        A simulation of the solution, for trajectories and recorded profiles.
    fmt
        ``png``, ``pdf`` or ``svg``.
    dpi
        Resolution of raster images.

    Returns
    -------
    list of Path
        The files written, in the order above.

    Raises
    ------
    ValueError
        On an unknown format.
    """
    from matplotlib.figure import Figure

    if fmt not in _FORMATS:
        raise ValueError(f"fmt must be one of {', '.join(_FORMATS)}, got {fmt!r}")
    out_dir = Path(directory)
    out_dir.mkdir(parents=True, exist_ok=True)
    sim_source: SimulationResult | ExecutionReport | None = simulation
    if sim_source is None and isinstance(result_or_plan, SimulationResult | ExecutionReport):
        sim_source = result_or_plan
    plan: TimedPlan | None
    if isinstance(result_or_plan, TimedPlan):
        plan = result_or_plan
    elif isinstance(result_or_plan, SimulationResult):
        plan = result_or_plan.plan
    elif isinstance(result_or_plan, ExecutionReport):
        plan = result_or_plan.simulation.plan
    else:
        plan = getattr(result_or_plan, "plan", None)
    trace = getattr(result_or_plan, "trace", None)
    written: list[Path] = []

    def save(fig: Figure, name: str) -> None:
        path = out_dir / f"{mission.name}_{name}.{fmt}"
        with atomic_output(path) as tmp:
            fig.savefig(tmp, dpi=dpi, bbox_inches="tight", format=fmt)
        written.append(path)

    fig = Figure(figsize=(8.0, 7.0))
    allocation_source = sim_source if sim_source is not None else plan
    plot_mission(mission, allocation_source, trajectories=sim_source, ax=fig.add_subplot())
    save(fig, "map")
    if plan is not None:
        fig = Figure(figsize=(11.0, 1.2 + 0.6 * (len(mission.auvs) + 1)))
        plot_gantt(sim_source if sim_source is not None else plan, mission, ax=fig.add_subplot())
        save(fig, "gantt")
        profile_source = sim_source if sim_source is not None else plan
        fig = Figure(figsize=(9.0, 4.5))
        plot_energy(profile_source, mission, ax=fig.add_subplot())
        save(fig, "energy")
        fig = Figure(figsize=(9.0, 4.5))
        plot_storage(profile_source, mission, ax=fig.add_subplot())
        save(fig, "storage")
    if trace:
        fig = Figure(figsize=(7.0, 4.5))
        plot_anytime(result_or_plan, ax=fig.add_subplot())  # type: ignore[arg-type]
        save(fig, "anytime")
    if sim_source is not None:
        fig = Figure(figsize=(5.0, 4.5))
        plot_execution([sim_source], ax=fig.add_subplot())
        save(fig, "execution")
    return written
