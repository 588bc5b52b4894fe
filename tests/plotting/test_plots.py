"""Plots, drawn headless, checked through the artists they create."""

from __future__ import annotations

from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
import pytest
from matplotlib.axes import Axes
from matplotlib.collections import PathCollection
from matplotlib.colors import to_hex
from matplotlib.lines import Line2D
from matplotlib.patches import Polygon, Rectangle

from cpfleet.mission import Mission
from cpfleet.plan.timed_plan import TimedPlan
from cpfleet.plotting import (
    ACTION_COLOURS,
    auv_colours,
    plot_anytime,
    plot_energy,
    plot_execution,
    plot_gantt,
    plot_mission,
    plot_storage,
    save_solution_plots,
)
from cpfleet.plotting._common import DOCK_COLOUR, allocation_of
from cpfleet.plotting.plot_execution import EXECUTED_COLOUR, PLANNED_COLOUR
from cpfleet.plotting.plot_gantt import RENDEZVOUS_GID
from cpfleet.plotting.plot_mission import convex_hull
from cpfleet.plotting.plot_profiles import CAPACITY_GID, RESERVE_GID
from cpfleet.simulator import (
    ActionKind,
    ExecutionReport,
    SimulationResult,
    execute,
    simulate,
)


def _collections(ax: Axes) -> dict[str, PathCollection]:
    return {str(c.get_label()): c for c in ax.collections if isinstance(c, PathCollection)}


def _count(coll: PathCollection) -> int:
    return int(np.asarray(coll.get_offsets()).shape[0])


def _face(coll: PathCollection) -> str:
    rgba = np.asarray(coll.get_facecolor(), dtype=float)[0]
    return to_hex((float(rgba[0]), float(rgba[1]), float(rgba[2]), float(rgba[3])))


def test_mission_map_colours_points_by_auv(demo: tuple[Mission, TimedPlan]) -> None:
    mission, plan = demo
    _fig, ax = plt.subplots()
    assert plot_mission(mission, plan, ax=ax) is ax
    cols = _collections(ax)
    colours = auv_colours(mission)
    alloc = allocation_of(mission, plan)
    for auv in mission.auvs:
        mine = [ob for ob, a in alloc.items() if a == auv.name]
        coll = cols[f"goals of {auv.name}"]
        assert _count(coll) == len(mine)
        assert _face(coll) == colours[auv.name]
    # every observation point is drawn once
    drawn = sum(_count(c) for k, c in cols.items() if k.startswith("goals") or k == "no goal")
    assert drawn == len(mission.observation_points)
    docks = cols["refuelling point"]
    assert _count(docks) == len(mission.docks)
    assert _face(docks) == DOCK_COLOUR
    assert "transmission centre" in cols
    for auv in mission.auvs:
        assert f"start {auv.name}" in cols
    regions = {w.region for w in mission.waypoints if w.region is not None}
    assert len([p for p in ax.patches if isinstance(p, Polygon)]) == len(regions)
    assert not ax.get_lines()  # no trajectories without a simulation


def test_mission_map_draws_trajectories(small: tuple[Mission, TimedPlan]) -> None:
    mission, plan = small
    sim = simulate(mission, plan)
    ax = plot_mission(mission, sim)
    lines = {str(line.get_label()): line for line in ax.get_lines()}
    assert set(lines) == {"track rexrov1", "track wamv1"}
    x, _y = lines["track rexrov1"].get_data()
    np.testing.assert_allclose(np.asarray(x), sim.traces["rexrov1"].x)
    assert to_hex(lines["track rexrov1"].get_color()) == auv_colours(mission)["rexrov1"]
    cols = _collections(ax)
    assert "goals of rexrov1" in cols  # allocation read from the executed actions


def test_mission_map_without_allocation(demo: tuple[Mission, TimedPlan]) -> None:
    mission, _ = demo
    cols = _collections(plot_mission(mission, None, annotate=True))
    assert "goals not allocated" in cols
    assert not any(k.startswith("goals of") for k in cols)


def test_gantt_bars_rows_and_rendezvous(small: tuple[Mission, TimedPlan]) -> None:
    mission, plan = small
    ax = plot_gantt(plan, mission)
    bars = [p for p in ax.patches if isinstance(p, Rectangle)]
    refuels = sum(1 for a in plan if a.name == "rexrov_refuelling")
    assert len(bars) == len(plan) + refuels  # a refuel shows on the AUV and on the ASV
    assert [t.get_text() for t in ax.get_yticklabels()] == ["rexrov1", "wamv1"]
    rendezvous = [line for line in ax.get_lines() if line.get_gid() == RENDEZVOUS_GID]
    assert len(rendezvous) == refuels == 1
    xs, ys = rendezvous[0].get_data()
    assert list(np.asarray(xs, dtype=float)) == pytest.approx([90.0, 400.966])
    assert list(np.asarray(ys, dtype=float)) == [1.0, 0.0]
    legend = ax.get_legend()
    assert legend is not None
    labels = {t.get_text() for t in legend.get_texts()}
    kinds = {ActionKind(a.name).label for a in plan}
    assert kinds <= labels
    # bar colours follow the action kind
    nav = next(
        b for b in bars if b.get_x() == pytest.approx(0.0) and b.get_y() == pytest.approx(-0.3)
    )
    assert to_hex(nav.get_facecolor()) == ACTION_COLOURS[ActionKind.NAVIGATE]


def test_gantt_of_an_execution_uses_actual_times(small: tuple[Mission, TimedPlan]) -> None:
    mission, plan = small
    sim = simulate(mission, plan, faults=["delay:rexrov_take_image:10"])
    ax = plot_gantt(sim)
    bars = [p for p in ax.patches if isinstance(p, Rectangle)]
    widths = sorted(round(b.get_width(), 3) for b in bars)
    assert 200.0 in widths  # the slowed image


def test_energy_from_plan_and_from_simulation(small: tuple[Mission, TimedPlan]) -> None:
    mission, plan = small
    ax = plot_energy(plan, mission)
    auv_lines = [line for line in ax.get_lines() if line.get_label() == "rexrov1"]
    assert len(auv_lines) == 1
    _x, y = auv_lines[0].get_data()
    assert float(np.asarray(y)[0]) == pytest.approx(35.0)
    assert float(np.max(np.asarray(y))) == pytest.approx(100.0)
    assert [line.get_gid() for line in ax.get_lines() if line.get_gid()] == [
        RESERVE_GID,
        CAPACITY_GID,
    ]
    reserve = next(line for line in ax.get_lines() if line.get_gid() == RESERVE_GID)
    assert float(np.asarray(reserve.get_ydata())[0]) == pytest.approx(10.0)

    sim = simulate(mission, plan, current=(0.05, 0.0))
    ax2 = plot_energy(sim)
    line = next(line for line in ax2.get_lines() if line.get_label() == "rexrov1")
    assert len(np.asarray(line.get_xdata())) == len(sim.traces["rexrov1"].t)
    assert to_hex(line.get_color()) == auv_colours(mission)["rexrov1"]
    with pytest.raises(ValueError, match="mission"):
        plot_energy(plan)


def test_storage_lines(demo: tuple[Mission, TimedPlan]) -> None:
    mission, plan = demo
    ax = plot_storage(plan, mission)
    labels = [str(line.get_label()) for line in ax.get_lines()]
    for auv in mission.auvs:
        assert f"{auv.name} image" in labels and f"{auv.name} sample" in labels
    assert sum(1 for line in ax.get_lines() if line.get_gid() == CAPACITY_GID) == 1
    only = plot_storage(plan, mission, store="image")
    assert not any("sample" in str(line.get_label()) for line in only.get_lines())
    with pytest.raises(ValueError, match="store"):
        plot_storage(plan, mission, store="video")  # type: ignore[arg-type]


def test_execution_bars(small: tuple[Mission, TimedPlan]) -> None:
    mission, plan = small
    runs: list[ExecutionReport | SimulationResult | tuple[str, float, float]] = [
        simulate(mission, plan),
        execute(mission, plan, replan=False, faults=["delay:rexrov_take_image:10"]),
        ("paper", 3000.0, 3300.0),
    ]
    ax = plot_execution(runs)
    assert len(ax.containers) == 2
    planned, executed = ax.containers
    assert [to_hex(b.get_facecolor()) for b in planned] == [PLANNED_COLOUR] * 3
    assert [to_hex(b.get_facecolor()) for b in executed] == [EXECUTED_COLOUR] * 3
    heights = [b.get_height() for b in executed]
    assert heights[0] == pytest.approx(1061.863 / 60, abs=0.01)
    assert heights[1] > heights[0]
    assert heights[2] == pytest.approx(55.0)
    assert [t.get_text() for t in ax.get_xticklabels()] == ["small", "small", "paper"]
    with pytest.raises(ValueError, match="unit"):
        plot_execution(runs, unit="days")
    with pytest.raises(ValueError, match="labels"):
        plot_execution(runs, labels=["a"])


def test_anytime_curve() -> None:
    points = [(0.1, float("inf"), 50.0), (0.5, 200.0, 60.0), (2.0, 150.0, 80.0)]
    ax = plot_anytime(points, end=3.0)
    objective, bound = ax.get_lines()
    assert list(np.asarray(objective.get_xdata(), dtype=float)) == [0.5, 2.0, 3.0]
    assert list(np.asarray(objective.get_ydata(), dtype=float)) == [200.0, 150.0, 150.0]
    assert list(np.asarray(bound.get_ydata(), dtype=float)) == [50.0, 60.0, 80.0, 80.0]
    assert objective.get_label() == "best makespan" and bound.get_label() == "lower bound"
    with pytest.raises(ValueError, match="trace point"):
        plot_anytime([(1.0, 2.0)])


def test_convex_hull() -> None:
    pts = np.array([[0, 0], [2, 0], [1, 1], [2, 2], [0, 2], [1, 0]], dtype=float)
    hull = convex_hull(pts)
    assert {tuple(p) for p in hull} == {(0.0, 0.0), (2.0, 0.0), (2.0, 2.0), (0.0, 2.0)}


def test_save_solution_plots(small: tuple[Mission, TimedPlan], tmp_path: Path) -> None:
    mission, plan = small
    written = save_solution_plots(mission, plan, tmp_path / "a")
    assert [p.name for p in written] == [
        "small_map.png",
        "small_gantt.png",
        "small_energy.png",
        "small_storage.png",
    ]
    for p in written:
        assert p.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    sim = simulate(mission, plan)
    written = save_solution_plots(mission, plan, tmp_path / "b", simulation=sim, fmt="svg")
    assert [p.suffix for p in written] == [".svg"] * 5
    assert written[-1].name == "small_execution.svg"
    with pytest.raises(ValueError, match="fmt"):
        save_solution_plots(mission, plan, tmp_path, fmt="bmp")
    assert not plt.get_fignums()  # nothing left open in pyplot


def test_save_solution_plots_of_a_result(demo: tuple[Mission, TimedPlan], tmp_path: Path) -> None:
    from cpfleet.pipeline import solve

    mission, _ = demo
    result = solve(mission, time_limit=1.0, workers=1, seed=0, check=False)
    written = save_solution_plots(mission, result, tmp_path)
    names = [p.name for p in written]
    assert names[:4] == ["demo_map.png", "demo_gantt.png", "demo_energy.png", "demo_storage.png"]
    assert ("demo_anytime.png" in names) == bool(result.trace)
    ax = plot_anytime(result)
    assert len(ax.get_lines()) == 2
    assert all(isinstance(line, Line2D) for line in ax.get_lines())
