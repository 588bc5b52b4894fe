"""The mission map (the paper's Fig. 7): places, allocation and trajectories."""

from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING

import numpy as np
from matplotlib.axes import Axes
from matplotlib.patches import Polygon

from cpfleet.mission import Mission
from cpfleet.plan.timed_plan import TimedPlan
from cpfleet.plotting._common import (
    ASV_COLOUR,
    DOCK_COLOUR,
    UNALLOCATED_COLOUR,
    allocation_of,
    auv_colours,
    get_axes,
    simulation_of,
)
from cpfleet.simulator.kinematics import FloatArray
from cpfleet.simulator.report import ExecutionReport, SimulationResult
from cpfleet.simulator.vehicles import VehicleKind

if TYPE_CHECKING:
    from cpfleet.result import Result

__all__ = ["convex_hull", "plot_mission"]

#: Keys of the observation points drawn grey (AUV names never contain spaces).
_UNALLOCATED = "not allocated"
_NO_GOAL = "no goal"

_REGION_FILL = ("#e8f1fa", "#fbeee6", "#eaf6ea", "#f6e8f6", "#fbf7e2", "#eeeeee")


def convex_hull(points: FloatArray) -> FloatArray:
    """Vertices of the convex hull of ``points`` (``(n, 2)``), counter-clockwise.

    Andrew's monotone chain; collinear and repeated points are dropped.
    """
    pts = np.unique(np.asarray(points, dtype=float), axis=0)
    if len(pts) <= 2:
        return pts
    order = np.lexsort((pts[:, 1], pts[:, 0]))
    pts = pts[order]

    def cross(o: FloatArray, a: FloatArray, b: FloatArray) -> float:
        return float((a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0]))

    lower: list[FloatArray] = []
    for p in pts:
        while len(lower) >= 2 and cross(lower[-2], lower[-1], p) <= 0:
            lower.pop()
        lower.append(p)
    upper: list[FloatArray] = []
    for p in pts[::-1]:
        while len(upper) >= 2 and cross(upper[-2], upper[-1], p) <= 0:
            upper.pop()
        upper.append(p)
    return np.array(lower[:-1] + upper[:-1])


def _padded(hull: FloatArray, pad: float) -> FloatArray:
    centre = hull.mean(axis=0)
    vec = hull - centre
    norm = np.hypot(vec[:, 0], vec[:, 1])
    norm[norm == 0] = 1.0
    result: FloatArray = hull + vec / norm[:, None] * pad
    return result


def plot_mission(
    mission: Mission,
    solution: TimedPlan
    | Result
    | SimulationResult
    | ExecutionReport
    | Mapping[str, str]
    | None = None,
    *,
    trajectories: SimulationResult | ExecutionReport | None = None,
    ax: Axes | None = None,
    annotate: bool = False,
    legend: bool = True,
) -> Axes:
    """Plot the mission's map.

    Draws the operation regions (padded convex hulls of the waypoints of each
    region), the observation points coloured by the AUV allocated to them,
    the refuelling points (magenta squares), the transmission centre (star),
    the vehicles' starts (triangles) and, optionally, the simulated
    trajectories on top.

    Parameters
    ----------
    mission
        The mission.
    solution
        Where the allocation comes from: ``{observation point: AUV}``, a plan,
        a result, or a simulation (``None``: points are not allocated).  A
        simulation given here also provides the trajectories.
    trajectories
        A simulation whose trajectories to draw.
    ax
        Axes to draw on (default: a new figure's).
    annotate
        Label observation points with their names.
    legend
        Draw a legend.

    Returns
    -------
    Axes
        The axes drawn on.
    """
    ax = get_axes(ax)
    colours = auv_colours(mission)
    if trajectories is None:
        trajectories = simulation_of(solution)
    alloc = allocation_of(mission, solution)

    regions: dict[int, list[tuple[float, float]]] = {}
    for w in mission.waypoints:
        if w.region is not None:
            regions.setdefault(w.region, []).append((w.x, w.y))
    for i, (region, pts) in enumerate(sorted(regions.items())):
        hull = convex_hull(np.array(pts))
        if len(hull) >= 3:
            patch = Polygon(
                _padded(hull, 12.0),
                closed=True,
                facecolor=_REGION_FILL[i % len(_REGION_FILL)],
                edgecolor="#9aa5b1",
                linewidth=0.8,
                zorder=0,
                label=f"region {region}",
            )
            ax.add_patch(patch)
        cx, cy = np.mean(np.array(pts), axis=0)
        ax.annotate(
            f"region {region}",
            (cx, cy),
            ha="center",
            va="center",
            fontsize=8,
            color="#5a6570",
            alpha=0.8,
            zorder=1,
        )

    wx = [w.x for w in mission.waypoints]
    wy = [w.y for w in mission.waypoints]
    ax.scatter(wx, wy, s=6, c="#c8c8c8", zorder=1, label="_waypoints")

    with_goals = {g.target for g in mission.goals if g.needs_observation_point}
    groups: dict[str, list[tuple[float, float, str]]] = {}
    for ob in mission.observation_points:
        w = mission.waypoint(ob.waypoint)
        owner = alloc.get(ob.name)
        if owner in colours:
            key = owner
        elif ob.name in with_goals:
            key = _UNALLOCATED
        else:
            key = _NO_GOAL
        groups.setdefault(key, []).append((w.x, w.y, ob.name))
    for key in [a.name for a in mission.auvs] + [_UNALLOCATED, _NO_GOAL]:
        pts3 = groups.get(key)
        if not pts3:
            continue
        xs = [p[0] for p in pts3]
        ys = [p[1] for p in pts3]
        if key == _NO_GOAL:
            ax.scatter(
                xs,
                ys,
                s=40,
                facecolors="none",
                edgecolors=UNALLOCATED_COLOUR,
                zorder=3,
                label="no goal",
            )
        elif key == _UNALLOCATED:
            ax.scatter(
                xs,
                ys,
                s=40,
                c=UNALLOCATED_COLOUR,
                edgecolors="black",
                linewidths=0.5,
                zorder=3,
                label="goals not allocated",
            )
        else:
            ax.scatter(
                xs,
                ys,
                s=40,
                c=colours[key],
                edgecolors="white",
                linewidths=0.5,
                zorder=3,
                label=f"goals of {key}",
            )
        if annotate:
            for x, y, name in pts3:
                ax.annotate(name, (x, y), xytext=(3, 3), textcoords="offset points", fontsize=6)

    if mission.docks:
        dx = [mission.waypoint(d.waypoint).x for d in mission.docks]
        dy = [mission.waypoint(d.waypoint).y for d in mission.docks]
        ax.scatter(dx, dy, marker="s", s=60, c=DOCK_COLOUR, zorder=4, label="refuelling point")
    if mission.transmission_centre is not None:
        tc = mission.waypoint(mission.transmission_centre.waypoint)
        ax.scatter(
            [tc.x],
            [tc.y],
            marker="*",
            s=160,
            c="#f2c12e",
            edgecolors="#6b5500",
            zorder=4,
            label="transmission centre",
        )
    for a in mission.auvs:
        w = mission.waypoint(a.start)
        ax.scatter(
            [w.x],
            [w.y],
            marker="^",
            s=70,
            c=colours[a.name],
            edgecolors="black",
            linewidths=0.6,
            zorder=5,
            label=f"start {a.name}",
        )
    if mission.asv is not None:
        w = mission.waypoint(mission.asv.start)
        ax.scatter(
            [w.x],
            [w.y],
            marker="v",
            s=70,
            c=ASV_COLOUR,
            zorder=5,
            label=f"start {mission.asv.name}",
        )

    if trajectories is not None:
        sim = simulation_of(trajectories)
        assert sim is not None
        for name, tr in sim.traces.items():
            if tr.kind is VehicleKind.ASV:
                ax.plot(
                    tr.x,
                    tr.y,
                    color=ASV_COLOUR,
                    linestyle="--",
                    linewidth=0.9,
                    zorder=2,
                    label=f"track {name}",
                )
            else:
                ax.plot(
                    tr.x,
                    tr.y,
                    color=colours.get(name, "black"),
                    linewidth=1.1,
                    zorder=2,
                    label=f"track {name}",
                )

    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_title(f"Mission {mission.name}")
    if legend:
        ax.legend(loc="best", fontsize=7, framealpha=0.8)
    return ax
