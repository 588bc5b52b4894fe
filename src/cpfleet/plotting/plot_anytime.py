"""The anytime curve of a solve: best makespan and lower bound against time."""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from typing import TYPE_CHECKING, Any

from matplotlib.axes import Axes

from cpfleet.plotting._common import get_axes

if TYPE_CHECKING:
    from cpfleet.result import Result

__all__ = ["plot_anytime", "trace_points"]


def trace_points(source: Result | Iterable[Any]) -> list[tuple[float, float, float]]:
    """``(seconds, objective, bound)`` of a result's trace or of a sequence of points.

    Points may be :class:`~cpfleet.result.TracePoint` s or triples.

    Raises
    ------
    ValueError
        When a point is neither.
    """
    points: Iterable[Any] = source.trace if hasattr(source, "trace") else source
    out: list[tuple[float, float, float]] = []
    for i, p in enumerate(points):
        if hasattr(p, "seconds") and hasattr(p, "objective") and hasattr(p, "bound"):
            out.append((float(p.seconds), float(p.objective), float(p.bound)))
        elif isinstance(p, Sequence) and len(p) == 3:
            out.append((float(p[0]), float(p[1]), float(p[2])))
        else:
            raise ValueError(f"trace point {i}: expected (seconds, objective, bound), got {p!r}")
    out.sort(key=lambda p: p[0])
    return out


def plot_anytime(
    source: Result | Iterable[Any],
    *,
    ax: Axes | None = None,
    end: float | None = None,
    legend: bool = True,
) -> Axes:
    """Plot the best objective and the lower bound found over the solve time.

    Both are step functions (a value holds until the next improvement); points
    before the first plan (infinite objective) draw only the bound.

    Parameters
    ----------
    source
        A :class:`~cpfleet.result.Result` (its ``trace``) or the points themselves.
    ax
        Axes to draw on (default: a new figure's).
    end
        Time to extend the last values to (default: a result's solve time, or
        the last point).
    legend
        Draw a legend.

    Returns
    -------
    Axes
        The axes drawn on: the objective line, then the bound line.
    """
    ax = get_axes(ax)
    pts = trace_points(source)
    if end is None:
        solve_seconds = getattr(source, "solve_seconds", None)
        end = float(solve_seconds) if solve_seconds is not None else None
    obj_t = [p[0] for p in pts if math.isfinite(p[1])]
    obj_v = [p[1] for p in pts if math.isfinite(p[1])]
    bnd_t = [p[0] for p in pts]
    bnd_v = [p[2] for p in pts]
    if end is not None:
        if obj_t and end > obj_t[-1]:
            obj_t.append(end)
            obj_v.append(obj_v[-1])
        if bnd_t and end > bnd_t[-1]:
            bnd_t.append(end)
            bnd_v.append(bnd_v[-1])
    ax.step(
        obj_t,
        obj_v,
        where="post",
        color="#4c72b0",
        linewidth=1.4,
        marker="o",
        markersize=3,
        label="best makespan",
    )
    ax.step(
        bnd_t,
        bnd_v,
        where="post",
        color="#c44e52",
        linewidth=1.2,
        linestyle="--",
        label="lower bound",
    )
    ax.set_xlabel("solve time (s)")
    ax.set_ylabel("makespan (s)")
    ax.set_title("Anytime behaviour")
    ax.grid(linewidth=0.3, alpha=0.6)
    if legend:
        ax.legend(loc="best", fontsize=8)
    return ax
