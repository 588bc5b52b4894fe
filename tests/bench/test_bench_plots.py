"""The benchmark figures: every series keeps its own colour, drawn or missing."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")

from matplotlib.colors import to_hex
from matplotlib.lines import Line2D

from cpfleet.bench.plots import plot_table3
from cpfleet.bench.tables import Table


def test_a_variant_without_any_plan_keeps_its_own_colour() -> None:
    # Table 3 with the consumption rate 0.5 infeasible everywhere: its legend
    # entry and its x marks must not take the baseline's colour
    rows = [
        {"problem": f"problem_{p}", "v0_makespan_s": 600.0 * p, "v1_makespan_s": None,
         "v2_makespan_s": 900.0 * p}
        for p in (1, 2)
    ]  # fmt: skip
    table = Table(
        name="table3",
        title="t",
        columns=("problem", "v0_makespan_s", "v1_makespan_s", "v2_makespan_s"),
        rows=rows,
        headers={"v0_cell": "rate 0.1: x", "v1_cell": "rate 0.5: x", "v2_cell": "capacity 3: x"},
    )
    ax = plot_table3(table)
    handles, labels = ax.get_legend_handles_labels()
    assert sorted(labels) == ["capacity 3", "rate 0.1", "rate 0.5 (no plan)"]
    by_label = dict(zip(labels, handles, strict=True))
    base = to_hex(by_label["rate 0.1"].patches[0].get_facecolor())
    other = to_hex(by_label["capacity 3"].patches[0].get_facecolor())
    missing = by_label["rate 0.5 (no plan)"]  # no bar: in the legend by its x marks
    assert isinstance(missing, Line2D) and missing.get_marker() == "x"
    assert len({base, other, to_hex(missing.get_color())}) == 3
    assert list(missing.get_ydata()) == [0.0, 0.0]
    legend = ax.get_legend()
    assert legend is not None  # in the variants' order
    assert [t.get_text() for t in legend.get_texts()] == [
        "rate 0.1",
        "rate 0.5 (no plan)",
        "capacity 3",
    ]
