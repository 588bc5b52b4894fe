"""The report's map: places, routes, rendezvous, and vehicles moving with a time slider.

Traces, bottom to top: the operation regions (padded convex hulls of their
waypoints, as in :func:`~cpfleet.plotting.plot_mission`), the waypoints, the
observation points coloured by the AUV allocated to them, the docks, the TC,
the starts, each vehicle's planned route (a line through its stops, with a
hover point at every stop -- waypoint, arrival time, energy, the actions done
there -- and at the middle of every move -- the action, its times, distance
and energy), the refuel rendezvous, the executed tracks, the lost goals, and
last the vehicles' markers.  The slider's frames move only the markers: frame
``k`` of ``n`` places every vehicle at ``t_k = k / (n - 1) * T`` with ``T``
the latest end (planned or executed), by :func:`~cpfleet.report.data.positions_at`.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from cpfleet.mission import Mission
from cpfleet.plotting._common import (
    ASV_COLOUR,
    DOCK_COLOUR,
    UNALLOCATED_COLOUR,
    auv_colours,
)
from cpfleet.plotting.plot_execution import LOST_COLOUR
from cpfleet.plotting.plot_mission import _padded, convex_hull
from cpfleet.report._plotly import graph_objects
from cpfleet.report.data import Execution, Leg, positions_at, vehicle_names
from cpfleet.simulator.actions import ActionKind

__all__ = ["MARKERS_NAME", "map_figure", "vehicle_colours"]

#: Name of the trace of the vehicles' moving markers (the page's tests look for it).
MARKERS_NAME = "vehicles"
#: Most points of an executed track drawn on the map.
_TRACK_POINTS = 2000
#: Most in-place actions listed in a stop's hover text.
_STOP_ACTIONS = 6
_REGION_FILL = "rgba(154, 165, 177, 0.14)"
#: Where each vehicle's name sits around its marker (vehicles often share a start).
_LABEL_POSITIONS = (
    "top left",
    "bottom right",
    "top right",
    "bottom left",
    "middle left",
    "middle right",
)


def vehicle_colours(mission: Mission) -> dict[str, str]:
    """A colour per vehicle: the AUVs' plot colours, the ASV's dark grey."""
    colours = auv_colours(mission)
    if mission.asv is not None:
        colours[mission.asv.name] = ASV_COLOUR
    return colours


@dataclass
class _Stop:
    """Where a vehicle is between two moves, and what it does there."""

    waypoint: str
    arrival: float
    energy: float | None
    via: str | None
    actions: list[Leg] = field(default_factory=list)


def _stops(
    mission: Mission, vehicle: str, start: str, legs: Sequence[Leg]
) -> tuple[list[_Stop], list[Leg]]:
    """The vehicle's stops in order, and its moves."""
    energy = mission.auv(vehicle).energy if any(a.name == vehicle for a in mission.auvs) else None
    stops = [_Stop(start, 0.0, energy, None)]
    moves: list[Leg] = []
    for leg in legs:
        if leg.vehicle != vehicle:
            continue
        if leg.moves:
            moves.append(leg)
            stops.append(_Stop(leg.waypoint, leg.end, leg.energy_after, leg.kind.label))
        else:
            stops[-1].actions.append(leg)
    return stops, moves


def _energy(value: float | None) -> str:
    return "" if value is None else f"<br>energy {value:.1f}"


def _stop_text(vehicle: str, stop: _Stop) -> str:
    if stop.via is None:
        head = f"<b>{stop.waypoint}</b><br>{vehicle} starts here"
    else:
        head = f"<b>{stop.waypoint}</b><br>{vehicle} arrives at {stop.arrival:.1f} s ({stop.via})"
    lines = [head + _energy(stop.energy)]
    for leg in stop.actions[:_STOP_ACTIONS]:
        lines.append(f"{leg.kind.label} {leg.start:.1f}–{leg.end:.1f} s")
    if len(stop.actions) > _STOP_ACTIONS:
        lines.append(f"... {len(stop.actions) - _STOP_ACTIONS} more actions")
    return "<br>".join(lines)


def _move_text(mission: Mission, leg: Leg) -> str:
    assert leg.origin is not None
    energy = ""
    if leg.energy_before is not None and leg.energy_after is not None:
        energy = f"<br>energy {leg.energy_before:.1f} → {leg.energy_after:.1f}"
    return (
        f"<b>{leg.vehicle}: {leg.kind.label}</b> {leg.origin} → {leg.waypoint}"
        f"<br>{leg.start:.1f}–{leg.end:.1f} s ({leg.end - leg.start:.1f} s)"
        f"<br>distance {mission.distance(leg.origin, leg.waypoint):.1f} m{energy}"
        f"<br>{leg.signature}"
    )


def _points(
    go: Any,
    x: Any,
    y: Any,
    texts: Sequence[str],
    marker: Mapping[str, Any],
    name: str,
    **extra: Any,
) -> Any:
    """Markers at ``(x, y)`` whose hover label is each point's text (HTML)."""
    return go.Scatter(
        x=x,
        y=y,
        mode="markers",
        text=list(texts),
        hovertemplate="%{text}<extra></extra>",
        marker=dict(marker),
        name=name,
        **extra,
    )


def _places(fig: Any, go: Any, mission: Mission, allocation: Mapping[str, str]) -> None:
    """Regions, waypoints, observation points, docks, TC and starts."""
    colours = auv_colours(mission)
    regions: dict[int, list[tuple[float, float]]] = {}
    for w in mission.waypoints:
        if w.region is not None:
            regions.setdefault(w.region, []).append((w.x, w.y))
    hx: list[float | None] = []
    hy: list[float | None] = []
    cx, cy, labels = [], [], []
    for region, pts in sorted(regions.items()):
        hull = convex_hull(np.array(pts))
        if len(hull) >= 3:
            ring = _padded(hull, 12.0)
            hx += [*ring[:, 0].tolist(), float(ring[0, 0]), None]
            hy += [*ring[:, 1].tolist(), float(ring[0, 1]), None]
        # the label sits above the region, clear of the points and routes inside it
        xy = np.array(pts)
        cx.append(float(xy[:, 0].mean()))
        cy.append(float(xy[:, 1].max()) + 22.0)
        labels.append(f"region {region}")
    if hx:
        fig.add_trace(
            go.Scatter(
                x=hx,
                y=hy,
                mode="lines",
                fill="toself",
                fillcolor=_REGION_FILL,
                line={"color": "#9aa5b1", "width": 0.8},
                hoverinfo="skip",
                name="regions",
            )
        )
        fig.add_trace(
            go.Scatter(
                x=cx,
                y=cy,
                mode="text",
                text=labels,
                textfont={"color": "#5a6570", "size": 11},
                hoverinfo="skip",
                showlegend=False,
                name="region labels",
            )
        )
    fig.add_trace(
        _points(
            go,
            [w.x for w in mission.waypoints],
            [w.y for w in mission.waypoints],
            [w.name for w in mission.waypoints],
            {"size": 3, "color": "#c8c8c8"},
            "waypoints",
            showlegend=False,
        )
    )
    goals: dict[str, list[str]] = {}
    for g in mission.goals:
        if g.needs_observation_point:
            goals.setdefault(g.target, []).append(g.kind.value)
    groups: dict[str, tuple[list[float], list[float], list[str]]] = {}
    for ob in mission.observation_points:
        w = mission.waypoint(ob.waypoint)
        owner = allocation.get(ob.name)
        key = owner if owner in colours else ("not allocated" if ob.name in goals else "no goal")
        xs, ys, texts = groups.setdefault(key, ([], [], []))
        xs.append(w.x)
        ys.append(w.y)
        texts.append(
            f"<b>{ob.name}</b> at {ob.waypoint}"
            f"<br>goals: {', '.join(goals.get(ob.name, [])) or 'none'}"
            f"<br>AUV: {owner or '-'}"
        )
    order = [a.name for a in mission.auvs] + ["not allocated", "no goal"]
    for key in [k for k in order if k in groups]:
        xs, ys, texts = groups[key]
        colour = colours.get(key, UNALLOCATED_COLOUR)
        hollow = key == "no goal"
        fig.add_trace(
            _points(
                go,
                xs,
                ys,
                texts,
                {
                    "size": 9,
                    "color": "white" if hollow else colour,
                    "line": {"color": colour if hollow else "white", "width": 1},
                },
                f"goals of {key}" if key in colours else key,
                legendgroup=key,
            )
        )
    if mission.docks:
        fig.add_trace(
            _points(
                go,
                [mission.waypoint(d.waypoint).x for d in mission.docks],
                [mission.waypoint(d.waypoint).y for d in mission.docks],
                [f"<b>dock {d.waypoint}</b>" for d in mission.docks],
                {"symbol": "square", "size": 10, "color": DOCK_COLOUR},
                "refuelling points",
            )
        )
    if mission.transmission_centre is not None:
        tc = mission.waypoint(mission.transmission_centre.waypoint)
        fig.add_trace(
            _points(
                go,
                [tc.x],
                [tc.y],
                [f"<b>transmission centre</b> {tc.name}"],
                {
                    "symbol": "star",
                    "size": 16,
                    "color": "#f2c12e",
                    "line": {"color": "#6b5500", "width": 1},
                },
                "transmission centre",
            )
        )


def _routes(
    fig: Any, go: Any, mission: Mission, legs: Sequence[Leg], colours: Mapping[str, str]
) -> None:
    """Each vehicle's route, with hover points at its stops and mid-moves."""
    for name in vehicle_names(mission):
        is_asv = mission.asv is not None and name == mission.asv.name
        start = mission.asv.start if is_asv and mission.asv is not None else mission.auv(name).start
        stops, moves = _stops(mission, name, start, legs)
        colour = colours[name]
        xs = [mission.waypoint(s.waypoint).x for s in stops]
        ys = [mission.waypoint(s.waypoint).y for s in stops]
        fig.add_trace(
            go.Scatter(
                x=xs,
                y=ys,
                mode="lines",
                hoverinfo="skip",
                legendgroup=name,
                line={"color": colour, "width": 1.6, "dash": "dash" if is_asv else "solid"},
                name=f"route {name}",
            )
        )
        hx = xs[:1] + [
            v
            for m, s in zip(moves, stops[1:], strict=True)
            for v in (_mid(mission, m)[0], mission.waypoint(s.waypoint).x)
        ]
        hy = ys[:1] + [
            v
            for m, s in zip(moves, stops[1:], strict=True)
            for v in (_mid(mission, m)[1], mission.waypoint(s.waypoint).y)
        ]
        texts = [_stop_text(name, stops[0])] + [
            t
            for m, s in zip(moves, stops[1:], strict=True)
            for t in (_move_text(mission, m), _stop_text(name, s))
        ]
        sizes = [9] + [s for _ in moves for s in (5, 7)]
        symbols = ["triangle-up" if not is_asv else "triangle-down"] + [
            s for _ in moves for s in ("circle-open", "circle")
        ]
        fig.add_trace(
            _points(
                go,
                hx,
                hy,
                texts,
                {"size": sizes, "symbol": symbols, "color": colour},
                f"stops {name}",
                legendgroup=name,
                showlegend=False,
                hoverlabel={"bgcolor": "white", "bordercolor": colour},
            )
        )


def _mid(mission: Mission, leg: Leg) -> tuple[float, float]:
    assert leg.origin is not None
    a, b = mission.waypoint(leg.origin), mission.waypoint(leg.waypoint)
    return (a.x + b.x) / 2, (a.y + b.y) / 2


def _rendezvous(fig: Any, go: Any, mission: Mission, legs: Sequence[Leg]) -> None:
    refuels = [
        g
        for g in legs
        if g.kind is ActionKind.REFUEL and g.partner is not None and g.origin is not None
    ]
    if not refuels:
        return
    fig.add_trace(
        _points(
            go,
            [mission.waypoint(r.waypoint).x for r in refuels],
            [mission.waypoint(r.waypoint).y for r in refuels],
            [
                f"<b>refuel rendezvous</b> at {r.waypoint}<br>{r.vehicle} with {r.partner}"
                f"<br>{r.start:.1f}–{r.end:.1f} s{_energy(r.energy_after)}"
                for r in refuels
            ],
            {"symbol": "diamond-open", "size": 16, "color": DOCK_COLOUR, "line": {"width": 2}},
            "refuel rendezvous",
        )
    )


def _tracks(fig: Any, go: Any, execution: Execution, colours: Mapping[str, str]) -> None:
    if not execution.traces:
        return
    for name, tr in execution.traces.items():
        if tr.t.size == 0:
            continue
        idx = np.unique(np.linspace(0, tr.t.size - 1, min(tr.t.size, _TRACK_POINTS)).astype(int))
        fig.add_trace(
            go.Scatter(
                x=tr.x[idx],
                y=tr.y[idx],
                mode="lines",
                hoverinfo="skip",
                line={"color": colours.get(name, "black"), "width": 1.0, "dash": "dot"},
                name=f"executed {name}",
                legendgroup=f"executed {name}",
            )
        )


def _lost(fig: Any, go: Any, mission: Mission, execution: Execution) -> None:
    obs = {o.name: o for o in mission.observation_points}
    xs, ys, texts = [], [], []
    for goal in execution.lost_goals:
        target = goal.split()[-1] if goal.split() else goal
        ob = obs.get(target)
        if ob is None:
            continue
        w = mission.waypoint(ob.waypoint)
        xs.append(w.x)
        ys.append(w.y)
        texts.append(f"<b>goal lost</b>: {goal}")
    if xs:
        fig.add_trace(
            _points(
                go,
                xs,
                ys,
                texts,
                {"symbol": "x", "size": 13, "color": LOST_COLOUR},
                "goals lost",
            )
        )


def _marker_trace(
    go: Any, names: Sequence[str], colours: Mapping[str, str], x: Any, y: Any, t: float
) -> Any:
    return go.Scatter(
        x=[float(v) for v in x],
        y=[float(v) for v in y],
        mode="markers+text",
        text=list(names),
        textposition=[_LABEL_POSITIONS[i % len(_LABEL_POSITIONS)] for i in range(len(names))],
        textfont={"size": 10},
        customdata=[[t]] * len(names),
        hovertemplate=(
            "<b>%{text}</b> at %{customdata[0]:.1f} s<br>(%{x:.1f}, %{y:.1f})<extra></extra>"
        ),
        marker={
            "size": 13,
            "color": [colours[n] for n in names],
            "line": {"color": "black", "width": 1.5},
        },
        name=MARKERS_NAME,
    )


def map_figure(
    mission: Mission,
    legs: Sequence[Leg],
    allocation: Mapping[str, str],
    *,
    execution: Execution | None = None,
    end: float,
    frames: int = 101,
) -> Any:
    """The map with every vehicle's route and a time slider (see the module docstring).

    Parameters
    ----------
    mission
        The mission.
    legs
        The plan's legs (:func:`~cpfleet.report.data.plan_legs`).
    allocation
        ``{observation point: AUV}``.
    execution
        An execution: its tracks, lost goals and, when recorded, the
        trajectories the markers follow.
    end
        The slider's last time, seconds.
    frames
        Number of slider positions (>= 2).

    Returns
    -------
    plotly.graph_objects.Figure
    """
    go = graph_objects()
    colours = vehicle_colours(mission)
    fig = go.Figure()
    _places(fig, go, mission, allocation)
    _routes(fig, go, mission, legs, colours)
    _rendezvous(fig, go, mission, legs)
    if execution is not None:
        _tracks(fig, go, execution, colours)
        _lost(fig, go, mission, execution)
    names = vehicle_names(mission)
    times = np.linspace(0.0, max(end, 0.0), max(frames, 2))
    traces = execution.traces if execution is not None else None
    where = positions_at(mission, legs, times, traces)
    marker_index = len(fig.data)
    fig.add_trace(
        _marker_trace(
            go,
            names,
            colours,
            [where[n][0][0] for n in names],
            [where[n][1][0] for n in names],
            0.0,
        )
    )
    fig.frames = [
        go.Frame(
            name=f"{k}",
            traces=[marker_index],
            data=[
                _marker_trace(
                    go,
                    names,
                    colours,
                    [where[n][0][k] for n in names],
                    [where[n][1][k] for n in names],
                    float(t),
                )
            ],
        )
        for k, t in enumerate(times)
    ]
    step_args = {
        "mode": "immediate",
        "frame": {"duration": 0, "redraw": False},
        "transition": {"duration": 0},
    }
    slider = {
        "active": 0,
        "currentvalue": {"prefix": "time ", "suffix": " s", "font": {"size": 13}},
        "pad": {"t": 40, "b": 10},
        "len": 0.92,
        "x": 0.08,
        "steps": [
            {"method": "animate", "label": f"{t:.0f}", "args": [[f"{k}"], step_args]}
            for k, t in enumerate(times)
        ],
    }
    play = {
        "type": "buttons",
        "direction": "left",
        "x": 0.0,
        "y": 0.0,
        "xanchor": "left",
        "yanchor": "top",
        "pad": {"t": 48, "r": 10},
        "showactive": False,
        "buttons": [
            {
                "label": "▶",
                "method": "animate",
                "args": [
                    None,
                    {
                        "mode": "immediate",
                        "fromcurrent": True,
                        "frame": {"duration": 80, "redraw": False},
                        "transition": {"duration": 0},
                    },
                ],
            },
            {"label": "❚❚", "method": "animate", "args": [[None], step_args]},
        ],
    }
    fig.update_layout(
        title={"text": f"Mission {mission.name}: routes and vehicles over time", "x": 0.01},
        height=760,
        margin={"l": 60, "r": 20, "t": 50, "b": 40},
        hovermode="closest",
        plot_bgcolor="white",
        legend={"orientation": "v", "x": 1.01, "y": 1.0, "font": {"size": 11}},
        sliders=[slider],
        updatemenus=[play],
        xaxis={"title": "x (m)", "showgrid": True, "gridcolor": "#eeeeee", "zeroline": False},
        yaxis={
            "title": "y (m)",
            "showgrid": True,
            "gridcolor": "#eeeeee",
            "zeroline": False,
            "scaleanchor": "x",
            "scaleratio": 1,
        },
    )
    return fig
