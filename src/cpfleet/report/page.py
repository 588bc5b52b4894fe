"""The mission report: one self-contained HTML page.

The page holds, top to bottom: the header (:class:`~cpfleet.report.data.Headline`),
the map with the time slider (:func:`~cpfleet.report.map.map_figure`), the
timeline (:func:`~cpfleet.report.timeline.timeline_figure`) and, for an
execution, the planned-vs-executed panel, the replans, the lost goals and
the events.  plotly.js is inlined once, in the first figure (or, given a
bundle of its own, in the page's head), so the page needs no network access;
nothing else is loaded from anywhere.  The page is
deterministic: the same inputs give the same bytes.
"""

from __future__ import annotations

import html
import re
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

from cpfleet.exceptions import CpfleetInputError
from cpfleet.mission import Mission
from cpfleet.plan.timed_plan import TimedPlan
from cpfleet.plotting._common import allocation_of
from cpfleet.report._plotly import plotly_io
from cpfleet.report.data import Execution, Headline, plan_legs
from cpfleet.report.execution import execution_figure
from cpfleet.report.map import map_figure
from cpfleet.report.timeline import timeline_figure
from cpfleet.result import CUT_ADVICE, cut_text
from cpfleet.simulator.report import ExecutionReport, SimulationResult

if TYPE_CHECKING:
    from cpfleet.result import Result

__all__ = ["FIGURE_IDS", "build_report", "plotly_bundle", "write_report"]

#: ``id`` of each figure's element in the page.
FIGURE_IDS = {
    "map": "cpfleet-map",
    "timeline": "cpfleet-timeline",
    "execution": "cpfleet-execution",
}

#: Most events listed in the page (errors first).
_EVENTS = 200

#: plotly.js options: the mouse wheel scrolls the page (it does not zoom a figure).
_PLOTLY_CONFIG = {"displaylogo": False, "responsive": True, "scrollZoom": False}

_CSS = """
body { font-family: system-ui, -apple-system, "Segoe UI", Roboto, sans-serif; margin: 0;
       color: #1f2328; background: #f6f8fa; }
header { background: #0b3d5c; color: white; padding: 14px 24px; }
header h1 { margin: 0 0 4px 0; font-size: 22px; }
header p { margin: 0; opacity: 0.85; font-size: 13px; }
main { padding: 12px 24px 40px 24px; }
section { background: white; border: 1px solid #d0d7de; border-radius: 6px; margin: 12px 0;
          padding: 8px 12px; }
section h2 { font-size: 16px; margin: 6px 0 8px 0; }
table.facts { border-collapse: collapse; font-size: 13px; }
table.facts th { text-align: left; font-weight: 600; padding: 3px 16px 3px 0; color: #57606a;
                 white-space: nowrap; vertical-align: top; }
table.facts td { padding: 3px 12px 3px 0; }
table.list { border-collapse: collapse; font-size: 12px; width: 100%; }
table.list th, table.list td { border-bottom: 1px solid #eaeef2; padding: 3px 8px;
                               text-align: left; }
.valid { color: #1a7f37; font-weight: 600; }
.invalid { color: #cf222e; font-weight: 600; }
.muted { color: #57606a; font-size: 12px; }
pre { background: #f6f8fa; padding: 8px; font-size: 12px; overflow-x: auto; }
"""


def _e(value: object) -> str:
    return html.escape(str(value), quote=True)


def _seconds(value: float | None) -> str:
    return "-" if value is None else f"{value:.3f} s"


def _header_rows(h: Headline) -> list[tuple[str, str]]:
    if h.plan_valid is None:
        verdict = '<span class="muted">not checked</span>'
    else:
        cls = "valid" if h.plan_valid else "invalid"
        verdict = f'<span class="{cls}">{_e(h.verdict)}</span> (cpfleet plan checker)'
    rows = [
        ("mission", f"{_e(h.mission)} ({h.goals} goals, {h.actions} actions)"),
        ("status", _e(h.status or "unknown") + (f" ({_e(h.solver)})" if h.solver else "")),
        ("mode", _e(h.mode or "unknown")),
        ("makespan", _seconds(h.makespan)),
        ("lower bound", _seconds(h.bound)),
        ("gap", "-" if h.gap is None else f"{h.gap:.2%}"),
        ("bound holds", _e(h.bound_scope) if h.bound is not None else "-"),
        ("plan", verdict),
    ]
    if h.checked_problem:
        rows.append(("checked against", _e(h.checked_problem)))
    if h.cut:
        rows.append(
            (
                "cut by the time limit",
                f'<span class="invalid">{_e(h.cut)}</span>: {_e(CUT_ADVICE)}',
            )
        )
    return rows


def _table(rows: Sequence[tuple[str, str]]) -> str:
    body = "".join(f"<tr><th>{k}</th><td>{v}</td></tr>" for k, v in rows)
    return f'<table class="facts">{body}</table>'


def _list_table(head: Sequence[str], rows: Sequence[Sequence[object]]) -> str:
    th = "".join(f"<th>{_e(h)}</th>" for h in head)
    body = "".join("<tr>" + "".join(f"<td>{_e(c)}</td>" for c in r) + "</tr>" for r in rows)
    return f'<table class="list"><thead><tr>{th}</tr></thead><tbody>{body}</tbody></table>'


def _execution_sections(execution: Execution, figure: str) -> list[str]:
    margin = execution.min_energy_margin
    facts = [
        ("source", _e(execution.source)),
        ("planned makespan", _seconds(execution.planned_makespan)),
        ("executed makespan", _seconds(execution.executed_makespan)),
        (
            "goals",
            f"{execution.goals_achieved} achieved, {len(execution.lost_goals)} lost"
            + (f" of {execution.goals_total}" if execution.goals_total else ""),
        ),
        (
            "replans",
            f"{len(execution.replans)} "
            f"({sum(1 for r in execution.replans if r.get('status') == 'adopted')} adopted)",
        ),
        ("min energy margin", "-" if margin is None else f"{margin:.2f}"),
    ]
    if execution.traces is None:
        facts.append(
            (
                "trajectories",
                '<span class="muted">not in this report file: the markers follow the plan '
                "(cpfleet simulate --report-html records them)</span>",
            )
        )
    if not execution.actions:
        facts.append(
            ("executed actions", '<span class="muted">not recorded in this report file</span>')
        )
    out = [f'<section id="execution"><h2>Execution</h2>{_table(facts)}{figure}</section>']
    replans = [
        (
            f"{float(r['time']):.1f}",
            r.get("cause", ""),
            r.get("status", ""),
            r.get("goals", ""),
            str(r.get("detail", ""))
            + (f" ({cut_text([str(c) for c in r['clock_cuts']])})" if r.get("clock_cuts") else ""),
        )
        for r in execution.replans
    ]
    if replans:
        table = _list_table(("time (s)", "cause", "status", "goals", "detail"), replans)
        out.append(f'<section id="replans"><h2>Replans</h2>{table}</section>')
    lost = "".join(f"<li>{_e(g)}</li>" for g in execution.lost_goals) or "<li>none</li>"
    out.append(f'<section id="lost-goals"><h2>Goals lost</h2><ul>{lost}</ul></section>')
    rank = {"error": 0, "warning": 1, "info": 2}
    events = sorted(
        execution.events,
        key=lambda e: (rank.get(str(e.get("severity")), 3), float(e.get("time", 0.0))),
    )
    if events:
        rows = [
            (
                f"{float(e.get('time', 0.0)):.1f}",
                e.get("severity", ""),
                e.get("kind", ""),
                e.get("vehicle") or "-",
                e.get("message", ""),
            )
            for e in events[:_EVENTS]
        ]
        more = (
            f'<p class="muted">{len(events) - _EVENTS} more events not listed</p>'
            if len(events) > _EVENTS
            else ""
        )
        table = _list_table(("time (s)", "severity", "kind", "vehicle", "message"), rows)
        out.append(f'<section id="events"><h2>Events</h2>{table}{more}</section>')
    return out


def _as_execution(simulation: object) -> Execution | None:
    if simulation is None or isinstance(simulation, Execution):
        return simulation
    if isinstance(simulation, ExecutionReport | SimulationResult):
        return Execution.from_report(simulation)
    if isinstance(simulation, Mapping):
        return Execution.from_dict(simulation)
    raise TypeError(
        "simulation must be an ExecutionReport, a SimulationResult, an Execution or the "
        f"dictionary of cpfleet simulate --report-out, got {type(simulation).__name__}"
    )


#: The banner at the top of a plotly.js bundle, with its version.
_BANNER = re.compile(r"plotly\.js(?: \([^)]*\))? v(\d+\.\d+\.\d+)")


def plotly_bundle(path: str | Path) -> str:
    """The text of the plotly.js bundle ``path``, to inline instead of plotly.py's.

    It must be the plotly.js version plotly.py writes figures for
    (:func:`plotly.offline.get_plotlyjs_version`): a partial bundle of that
    version with the scatter and bar traces (npm's ``plotly.js-basic-dist-min``)
    is a quarter of the full bundle's size, and a browser reads it in a
    quarter of the time.

    Raises
    ------
    CpfleetInputError
        When the file is not a plotly.js bundle, or of another version.
    """
    import plotly.offline

    text = Path(path).read_text(encoding="utf-8")
    found = _BANNER.search(text[:4000])
    if found is None:
        raise CpfleetInputError(
            "not a plotly.js bundle (no 'plotly.js vX.Y.Z' banner)", source=path, field="plotly_js"
        )
    expected = plotly.offline.get_plotlyjs_version()
    if found[1] != expected:
        raise CpfleetInputError(
            f"plotly.js {found[1]}, but plotly {plotly.__version__} writes figures for "
            f"plotly.js {expected}",
            source=path,
            field="plotly_js",
        )
    if "</script" in text.lower():
        raise CpfleetInputError("the bundle cannot be inlined ('</script')", source=path)
    return text


def build_report(
    mission: Mission,
    solution: TimedPlan | Result | ExecutionReport | SimulationResult,
    *,
    simulation: ExecutionReport | SimulationResult | Execution | Mapping[str, Any] | None = None,
    headline: Headline | None = None,
    frames: int = 101,
    plotly_js: str | Path | None = None,
) -> str:
    """The HTML text of the mission report (see the module docstring).

    Parameters
    ----------
    mission
        The mission.
    solution
        A :func:`cpfleet.solve` result (its plan, status and bound), a timed
        plan, or an execution (its first plan, and the execution itself).
    simulation
        An execution of the plan: in memory (with its trajectories), or the
        dictionary of ``cpfleet simulate --report-out``.
    headline
        The header's facts (default: from the result, or from the plan alone).
    frames
        Positions of the time slider.
    plotly_js
        A plotly.js bundle to inline instead of plotly.py's full one
        (:func:`plotly_bundle`).

    Returns
    -------
    str
        A complete HTML document.

    Raises
    ------
    CpfleetInputError
        When the result has no plan, a plan action does not fit the mission,
        or the simulation is malformed or of another mission.
    MissingExtraError
        When plotly (the ``report`` extra) is not installed.
    """
    pio = plotly_io()
    bundle = plotly_bundle(plotly_js) if plotly_js is not None else None
    if isinstance(solution, ExecutionReport | SimulationResult):
        simulation = solution if simulation is None else simulation
        sim = solution.simulation if isinstance(solution, ExecutionReport) else solution
        solution = sim.plan
    if isinstance(solution, TimedPlan):
        plan = solution
        head = headline or Headline.from_plan(mission, plan)
    else:
        head = headline or Headline.from_result(solution, mission)
        if solution.plan is None:  # pragma: no cover - from_result raised already
            raise CpfleetInputError("the result has no plan")
        plan = solution.plan
    if len(plan) == 0:
        raise CpfleetInputError("the plan has no actions: there is nothing to report")
    execution = _as_execution(simulation)
    if execution is not None:
        execution.check_mission(mission)
    legs = plan_legs(mission, plan)
    end = float(plan.makespan)
    if execution is not None:
        end = max(end, execution.executed_makespan)
    allocation = allocation_of(mission, plan)

    def div(fig: Any, key: str, first: bool = False) -> str:
        text: str = pio.to_html(
            fig,
            include_plotlyjs=first and bundle is None,
            full_html=False,
            div_id=FIGURE_IDS[key],
            config=_PLOTLY_CONFIG,
            auto_play=False,
        )
        return text

    body = [
        f'<section id="summary"><h2>Summary</h2>{_table(_header_rows(head))}'
        + (f"<pre>{_e(head.check_report)}</pre>" if head.check_report else "")
        + "</section>",
        '<section id="map"><p class="muted">Hover a stop or the middle of a move for '
        "its details; drag the slider (or press ▶) to move the vehicles; drag a box to zoom, "
        "double-click to zoom out.</p>"
        + div(
            map_figure(mission, legs, allocation, execution=execution, end=end, frames=frames),
            "map",
            first=True,
        )
        + "</section>",
        '<section id="timeline"><p class="muted">Drag to zoom into a time window (it zooms '
        "the Gantt chart and the profiles together); double-click to zoom out.</p>"
        + div(timeline_figure(mission, plan, legs, execution=execution), "timeline")
        + "</section>",
    ]
    if execution is not None:
        body += _execution_sections(
            execution, div(execution_figure(mission, legs, execution), "execution")
        )
    if head.notes:
        notes = _e("\n".join(head.notes))
        body.append(
            f'<section id="plan-file"><h2>Plan file header</h2><pre>{notes}</pre></section>'
        )
    subtitle = f"{head.status or 'plan'} · makespan {head.makespan:.1f} s · plan {head.verdict}"
    return (
        '<!DOCTYPE html>\n<html lang="en">\n<head>\n<meta charset="utf-8">\n'
        '<meta name="viewport" content="width=device-width, initial-scale=1">\n'
        f"<title>cpfleet report: {_e(head.mission)}</title>\n<style>{_CSS}</style>\n"
        + (
            "<script>window.PlotlyConfig = {MathJaxConfig: 'local'};</script>\n"
            f"<script>{bundle}</script>\n"
            if bundle is not None
            else ""
        )
        + "</head>\n"
        f"<body>\n<header><h1>Mission report: {_e(head.mission)}</h1>"
        f"<p>{_e(subtitle)}</p></header>\n"
        "<main>\n" + "\n".join(body) + "\n</main>\n</body>\n</html>\n"
    )


def write_report(
    path: str | Path,
    mission: Mission,
    solution: TimedPlan | Result | ExecutionReport | SimulationResult,
    **options: Any,
) -> Path:
    """Write :func:`build_report` to ``path`` atomically; returns the path.

    ``options`` are those of :func:`build_report`.
    """
    from cpfleet.files import write_text_atomic

    text = build_report(mission, solution, **options)
    write_text_atomic(path, text)
    return Path(path)
