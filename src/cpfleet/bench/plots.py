"""Figures of the benchmarks, drawn from their tables with matplotlib.

Every ``plot_*`` function draws on the axes it is given (or on new ones) and
returns them; :func:`save_experiment_figures` writes an experiment's PNG
files.  Missing values (unsolved runs) are left out of bars and lines and
marked with an ``x`` on the axis.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

from cpfleet.bench.tables import Cell, Table

__all__ = [
    "plot_fig4",
    "plot_fig8",
    "plot_makespan",
    "plot_peers",
    "plot_planning_time",
    "plot_table2",
    "plot_table3",
    "save_experiment_figures",
]

Axes = Any


def _axes(ax: Axes | None) -> Axes:
    if ax is not None:
        return ax
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    _fig, new = plt.subplots(figsize=(6.4, 4.0))
    return new


def _num(value: Cell) -> float | None:
    if isinstance(value, str):
        try:
            return float(value)
        except ValueError:
            return None
    if value is None or isinstance(value, bool):
        return None
    return float(value)


def _minutes(seconds: float | None) -> float | None:
    return seconds / 60.0 if seconds is not None else None


def _grouped_bars(
    ax: Axes,
    labels: Sequence[str],
    series: Sequence[tuple[str, Sequence[float | None]]],
    *,
    markers: Sequence[tuple[str, Sequence[float | None]]] = (),
    hatched: Sequence[Sequence[bool]] | None = None,
) -> None:
    """Bars of each series side by side per label; ``None`` values are an ``x`` on the axis.

    Series ``i`` has colour ``C{i}`` (its bars and its ``x`` marks); a series
    with no value at all is in the legend by its ``x``, as ``"<name> (no
    plan)"``.  ``markers`` draw a tick
    over the bars of the series whose name they start with; ``hatched[i][j]``
    hatches the bar of series ``i`` at label ``j``.
    """
    n = max(1, len(series))
    width = 0.8 / n
    xs = list(range(len(labels)))
    for i, (name, values) in enumerate(series):
        offset = (i - (n - 1) / 2) * width
        bx = [x + offset for x, v in zip(xs, values, strict=True) if v is not None]
        bv = [v for v in values if v is not None]
        color = f"C{i % 10}"
        bars = ax.bar(bx, bv, width=width * 0.95, label=name if bv else None, color=color)
        if hatched is not None:
            flags = [h for h, v in zip(hatched[i], values, strict=True) if v is not None]
            for patch, flag in zip(bars.patches, flags, strict=True):
                if flag:
                    patch.set_hatch("//")
                    patch.set_edgecolor("black")
        missing = [x + offset for x, v in zip(xs, values, strict=True) if v is None]
        if missing:
            ax.plot(
                missing, [0.0] * len(missing), "x", color=color, markersize=8, clip_on=False,
                label=None if bv else f"{name} (no plan)",
            )  # fmt: skip
        for mname, mvalues in markers:
            if mname.startswith(name):
                mx = [x + offset for x, v in zip(xs, mvalues, strict=True) if v is not None]
                mv = [v for v in mvalues if v is not None]
                ax.plot(mx, mv, "_", color="black", markersize=14, markeredgewidth=2)
    ax.set_xticks(xs)
    ax.set_xticklabels(labels, rotation=0)


def plot_makespan(table: Table, robots: int, ax: Axes | None = None) -> Axes:
    """Fig. 5 panel: best makespan per problem and mode for ``robots`` AUVs, bounds as ticks.

    Parameters
    ----------
    table
        The ``fig5_6`` table of :func:`cpfleet.bench.paper.fig5_6`.
    robots
        The fleet size of the panel.
    ax
        Axes to draw on (default: new ones).
    """
    ax = _axes(ax)
    rows = [r for r in table.rows if r.get("robots") == robots]
    modes = [
        c.removesuffix("_makespan_s")
        for c in table.columns
        if c.endswith("_makespan_s") and not c.endswith("first_makespan_s")
    ]
    labels = [str(r["problem"]).replace("problem_", "p") for r in rows]
    series = [(m, [_num(r.get(f"{m}_makespan_s")) for r in rows]) for m in modes]
    bounds = [(f"{m} bound", [_num(r.get(f"{m}_lower_bound_s")) for r in rows]) for m in modes]
    _grouped_bars(ax, labels, series, markers=bounds)
    ax.set_ylabel("makespan (s)")
    ax.set_title(f"{robots} AUV{'s' if robots != 1 else ''}")
    ax.legend(fontsize="small", title="mode (tick: lower bound)", title_fontsize="small")
    return ax


def plot_planning_time(table: Table, robots: int, ax: Axes | None = None) -> Axes:
    """Fig. 6 panel: seconds to the first plan per problem and mode, log scale."""
    ax = _axes(ax)
    rows = [r for r in table.rows if r.get("robots") == robots]
    modes = [c.removesuffix("_first_plan_s") for c in table.columns if c.endswith("_first_plan_s")]
    labels = [str(r["problem"]).replace("problem_", "p") for r in rows]
    series = [(m, [_num(r.get(f"{m}_first_plan_s")) for r in rows]) for m in modes]
    _grouped_bars(ax, labels, series)
    ax.set_yscale("log")
    ax.set_ylabel("time to first plan (s)")
    ax.set_title(f"{robots} AUV{'s' if robots != 1 else ''}")
    ax.legend(fontsize="small", title="mode", title_fontsize="small")
    return ax


def plot_table2(table: Table, ax: Axes | None = None) -> Axes:
    """Table 2 as a grid: problems x (fleet, refuelling), green when solved, with the time."""
    ax = _axes(ax)
    cols = [c.removesuffix("_solved") for c in table.columns if c.endswith("_solved")]
    import numpy as np

    grid = np.zeros((len(table.rows), len(cols)))
    for i, row in enumerate(table.rows):
        for j, c in enumerate(cols):
            grid[i, j] = 1.0 if row.get(f"{c}_solved") else 0.0
            t = _num(row.get(f"{c}_first_plan_s"))
            ax.text(
                j,
                i,
                f"{t:.2f}" if t is not None else "-",
                ha="center",
                va="center",
                fontsize="small",
            )
    ax.imshow(grid, cmap="RdYlGn", vmin=-1.0, vmax=2.0, aspect="auto")
    ax.set_xticks(range(len(cols)))
    ax.set_xticklabels(
        [c.replace("a", "", 1).replace("_", " AUV ") for c in cols],
        rotation=30,
        ha="right",
        fontsize="small",
    )
    ax.set_yticks(range(len(table.rows)))
    ax.set_yticklabels([str(r["problem"]) for r in table.rows])
    ax.set_title("time to first plan (s); green: solved")
    return ax


def plot_table3(table: Table, ax: Axes | None = None) -> Axes:
    """Table 3 as bars: best makespan (min) per problem for each variant."""
    ax = _axes(ax)
    variants = sorted({c.split("_", 1)[0] for c in table.columns if c.endswith("_makespan_s")})
    names = {v: table.headers.get(f"{v}_cell", v).split(":")[0] for v in variants}
    labels = [str(r["problem"]).replace("problem_", "p") for r in table.rows]
    series = [
        (names[v], [_minutes(_num(r.get(f"{v}_makespan_s"))) for r in table.rows]) for v in variants
    ]
    _grouped_bars(ax, labels, series)
    ax.set_ylabel("makespan (min)")
    # the legend in the variants' order (a variant without plans is a line, which
    # matplotlib would list before the bars)
    order = [name for name, _ in series]
    handles, texts = ax.get_legend_handles_labels()
    ranked = sorted(
        zip(texts, handles, strict=True), key=lambda p: order.index(p[0].split(" (")[0])
    )
    ax.legend([h for _, h in ranked], [t for t, _ in ranked], fontsize="small")
    return ax


def plot_fig4(table: Table, ax: Axes | None = None) -> Axes:
    """Fig. 4: most regions solved per fleet size, dynamic vs static refuelling."""
    ax = _axes(ax)
    robots = [_num(r.get("robots")) for r in table.rows]
    for ref, style in (("dynamic", "o-"), ("static", "s--")):
        ys = [_num(r.get(f"{ref}_max_regions")) for r in table.rows]
        ax.plot(robots, ys, style, label=f"{ref} refuelling")
    ax.set_xlabel("AUVs")
    ax.set_ylabel("most regions solved")
    ax.legend(fontsize="small")
    ax.grid(True, alpha=0.3)
    return ax


def plot_fig8(table: Table, ax: Axes | None = None) -> Axes:
    """Fig. 8: planned and executed mission time per problem, for each sea current."""
    ax = _axes(ax)
    problems = list(dict.fromkeys(str(r["problem"]) for r in table.rows))
    currents = list(dict.fromkeys(str(r["current"]) for r in table.rows))
    labels = [p.replace("problem_", "p") for p in problems]

    def value(problem: str, current: str | None, column: str) -> float | None:
        for r in table.rows:
            if r.get("problem") == problem and (current is None or r.get("current") == current):
                return _num(r.get(column))
        return None

    def failed(problem: str, current: str) -> bool:
        for r in table.rows:
            if r.get("problem") == problem and r.get("current") == current:
                return r.get("success") is False
        return False

    series = [("planned", [value(p, None, "planned_makespan_s") for p in problems])]
    series += [
        (f"executed, current {c}", [value(p, c, "executed_makespan_s") for p in problems])
        for c in currents
    ]
    hatched = [[False] * len(problems)] + [[failed(p, c) for p in problems] for c in currents]
    _grouped_bars(ax, labels, series, hatched=hatched)
    ax.set_ylabel("mission time (s)")
    ax.set_title("hatched: the execution failed (goals lost or an error)", fontsize="small")
    ax.legend(fontsize="small")
    return ax


def plot_peers(table: Table, ax: Axes | None = None) -> Axes:
    """Peers' best makespan over cpfleet's, per problem and setting (1: as good as cpfleet)."""
    ax = _axes(ax)
    rows = [r for r in table.rows if r.get("planner") != "cpfleet"]
    labels = list(dict.fromkeys(f"{r['problem']}\n{r['setting']}" for r in rows))
    planners = list(dict.fromkeys(str(r["planner"]) for r in rows))

    def ratio(label: str, planner: str) -> float | None:
        for r in rows:
            if f"{r['problem']}\n{r['setting']}" == label and r["planner"] == planner:
                return _num(r.get("makespan_ratio"))
        return None

    _grouped_bars(ax, labels, [(p, [ratio(lab, p) for lab in labels]) for p in planners])
    ax.axhline(1.0, color="black", linewidth=0.8)
    ax.set_ylabel("best makespan / cpfleet's")
    if planners:
        ax.legend(fontsize="small")
    for tick in ax.get_xticklabels():
        tick.set_fontsize("x-small")
    return ax


def _save(ax: Axes, path: Path) -> Path:
    fig = ax.figure
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    import matplotlib.pyplot as plt

    plt.close(fig)
    return path


def _panels(n: int, width: float = 4.6) -> tuple[Any, list[Axes]]:
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, n, figsize=(width * n, 4.0), squeeze=False)
    return fig, list(axes[0])


def save_experiment_figures(
    name: str, table: Table, out: str | Path, *, robots: Sequence[int] = (1, 2, 3)
) -> list[Path]:
    """Write the PNG figures of experiment ``name`` (from its main table) into ``out``.

    Returns the written paths (none for an experiment without a figure or
    without rows).
    """
    folder = Path(out)
    folder.mkdir(parents=True, exist_ok=True)
    if not table.rows:
        return []
    if name == "fig5_6":
        paths = []
        for fig_name, fn in (("fig5", plot_makespan), ("fig6", plot_planning_time)):
            _fig, axes = _panels(len(robots))
            for ax, r in zip(axes, robots, strict=True):
                fn(table, r, ax=ax)
            paths.append(_save(axes[0], folder / f"{fig_name}.png"))
        return paths
    single = {
        "table2": plot_table2,
        "table3": plot_table3,
        "fig4": plot_fig4,
        "fig8": plot_fig8,
        "peers": plot_peers,
    }
    fn1 = single.get(name)
    if fn1 is None:
        return []
    return [_save(fn1(table), folder / f"{name}.png")]
