"""Planned against executed mission time for several runs (the paper's Fig. 8)."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from matplotlib.axes import Axes

from cpfleet.plotting._common import get_axes
from cpfleet.simulator.report import ExecutionReport, SimulationResult

__all__ = ["EXECUTED_COLOUR", "PLANNED_COLOUR", "plot_execution"]

#: Bar colours of the planned and executed times.
PLANNED_COLOUR = "#4c72b0"
EXECUTED_COLOUR = "#dd8452"

Run = ExecutionReport | SimulationResult | tuple[str, float, float]

_UNITS = {"s": 1.0, "min": 60.0, "h": 3600.0}


def _triple(run: Run, i: int) -> tuple[str, float, float]:
    if isinstance(run, ExecutionReport):
        return run.simulation.mission.name, run.planned_makespan, run.executed_makespan
    if isinstance(run, SimulationResult):
        return run.mission.name, run.planned_makespan, run.executed_makespan
    if isinstance(run, tuple) and len(run) == 3:
        return str(run[0]), float(run[1]), float(run[2])
    raise ValueError(
        f"run {i}: expected an ExecutionReport, a SimulationResult or (label, planned, executed)"
    )


def plot_execution(
    runs: Sequence[Run],
    *,
    labels: Sequence[str] | None = None,
    unit: str = "min",
    ax: Axes | None = None,
    legend: bool = True,
) -> Axes:
    """Plot planned and executed mission time side by side for each run.

    Parameters
    ----------
    runs
        Execution reports, simulations, or ``(label, planned, executed)`` in seconds.
    labels
        Tick labels (default: the missions' names, or the tuples' labels).
    unit
        ``"s"``, ``"min"`` or ``"h"``.
    ax
        Axes to draw on (default: a new figure's).
    legend
        Draw a legend.

    Returns
    -------
    Axes
        The axes drawn on: two bar containers, ``planned`` then ``executed``.

    Raises
    ------
    ValueError
        On an unknown unit, a malformed run, or labels of the wrong length.
    """
    if unit not in _UNITS:
        raise ValueError(f"unit must be one of {', '.join(_UNITS)}, got {unit!r}")
    triples = [_triple(r, i) for i, r in enumerate(runs)]
    if labels is not None and len(labels) != len(triples):
        raise ValueError(f"expected {len(triples)} labels, got {len(labels)}")
    ax = get_axes(ax)
    scale = _UNITS[unit]
    names = list(labels) if labels is not None else [t[0] for t in triples]
    x = np.arange(len(triples), dtype=float)
    width = 0.38
    planned = [t[1] / scale for t in triples]
    executed = [t[2] / scale for t in triples]
    ax.bar(x - width / 2, planned, width, color=PLANNED_COLOUR, label="planned makespan")
    ax.bar(x + width / 2, executed, width, color=EXECUTED_COLOUR, label="executed")
    ax.set_xticks(
        x, names, rotation=30 if len(names) > 4 else 0, ha="right" if len(names) > 4 else "center"
    )
    ax.set_ylabel(f"mission time ({unit})")
    ax.set_title("Planned vs executed mission time")
    ax.grid(axis="y", linewidth=0.3, alpha=0.6)
    if legend:
        ax.legend(loc="best", fontsize=8)
    return ax
