"""Gantt chart of a plan: one row per vehicle, one bar per action, refuel rendezvous linked."""

from __future__ import annotations

from typing import TYPE_CHECKING

from matplotlib.axes import Axes

from cpfleet.mission import Mission
from cpfleet.plan.timed_plan import TimedPlan
from cpfleet.plotting._common import ACTION_COLOURS, DOCK_COLOUR, get_axes, plan_of
from cpfleet.simulator.actions import ActionKind
from cpfleet.simulator.report import ExecutionReport, SimulationResult

if TYPE_CHECKING:
    from cpfleet.result import Result

__all__ = ["RENDEZVOUS_GID", "plot_gantt"]

#: ``gid`` of the lines linking an ASV arrival to the refuel it serves.
RENDEZVOUS_GID = "rendezvous"


def _rows(plan: TimedPlan, mission: Mission | None) -> list[str]:
    if mission is not None:
        rows = [a.name for a in mission.auvs]
        if mission.asv is not None:
            rows.append(mission.asv.name)
        return rows
    auvs: list[str] = []
    asvs: list[str] = []
    for a in plan.actions:
        if a.name == ActionKind.ASV_NAVIGATE.value and a.args:
            if a.args[0] not in asvs:
                asvs.append(a.args[0])
        elif a.name == ActionKind.REFUEL.value and len(a.args) >= 2:
            if a.args[0] not in asvs:
                asvs.append(a.args[0])
            if a.args[1] not in auvs:
                auvs.append(a.args[1])
        elif a.args and a.args[0] not in auvs:
            auvs.append(a.args[0])
    return sorted(auvs) + asvs


def plot_gantt(
    solution: TimedPlan | Result | SimulationResult | ExecutionReport,
    mission: Mission | None = None,
    *,
    ax: Axes | None = None,
    rendezvous: bool = True,
    legend: bool = True,
) -> Axes:
    """Plot the actions of each vehicle over time.

    Each action is a bar on the row of its vehicle, coloured by its kind; a
    refuel appears on both the AUV's and the ASV's rows, and a dashed line
    links the end of the ASV's navigation to the dock with the start of the
    refuel it serves.

    Parameters
    ----------
    solution
        A plan, a result, or a simulation (then the actions as executed).
    mission
        The mission, to order the rows as its fleet (default: AUVs by name,
        then the ASV).
    ax
        Axes to draw on (default: a new figure's).
    rendezvous
        Draw the rendezvous links.
    legend
        Draw a legend of the action kinds.

    Returns
    -------
    Axes
        The axes drawn on.
    """
    ax = get_axes(ax)
    plan = plan_of(solution)
    rows = _rows(plan, mission)
    y = {name: i for i, name in enumerate(rows)}
    bars: dict[ActionKind, tuple[list[float], list[float], list[float]]] = {}

    def add(kind: ActionKind, row: str, start: float, dur: float) -> None:
        if row not in y:
            return
        ys, lefts, widths = bars.setdefault(kind, ([], [], []))
        ys.append(y[row])
        lefts.append(start)
        widths.append(dur)

    asv_arrivals: dict[tuple[str, str], list[float]] = {}
    refuels: list[tuple[str, str, str, float]] = []
    for a in plan.actions:
        try:
            kind = ActionKind(a.name)
        except ValueError:
            continue
        start, dur = float(a.start), float(a.duration)
        if kind is ActionKind.REFUEL and len(a.args) == 4:
            asv, auv, _, dock = a.args
            add(kind, auv, start, dur)
            add(kind, asv, start, dur)
            refuels.append((asv, auv, dock, start))
        elif a.args:
            add(kind, a.args[0], start, dur)
            if kind is ActionKind.ASV_NAVIGATE and len(a.args) == 3:
                asv_arrivals.setdefault((a.args[0], a.args[2]), []).append(start + dur)

    for kind in ActionKind:
        if kind not in bars:
            continue
        ys, lefts, widths = bars[kind]
        ax.barh(
            ys,
            widths,
            left=lefts,
            height=0.6,
            color=ACTION_COLOURS[kind],
            edgecolor="white",
            linewidth=0.3,
            label=kind.label,
        )
    if rendezvous:
        first = True
        for asv, auv, dock, start in refuels:
            if asv not in y or auv not in y:
                continue
            arrivals = [t for t in asv_arrivals.get((asv, dock), []) if t <= start + 1e-6]
            if not arrivals:
                continue
            arrival = max(arrivals)
            (line,) = ax.plot(
                [arrival, start],
                [y[asv], y[auv]],
                linestyle="--",
                color=DOCK_COLOUR,
                linewidth=0.9,
                marker="o",
                markersize=2.5,
                label="refuel rendezvous" if first else "_nolegend_",
            )
            line.set_gid(RENDEZVOUS_GID)
            first = False
    ax.set_yticks(range(len(rows)), rows)
    ax.set_ylim(len(rows) - 0.5, -0.5)
    ax.set_xlabel("time (s)")
    ax.set_title("Plan per vehicle")
    ax.grid(axis="x", linewidth=0.3, alpha=0.6)
    if legend and bars:
        ax.legend(
            loc="upper center", bbox_to_anchor=(0.5, -0.15), ncol=4, fontsize=7, frameon=False
        )
    return ax
