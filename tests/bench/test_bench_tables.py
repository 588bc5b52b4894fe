"""CSV and markdown tables of the benchmarks."""

from __future__ import annotations

import math
from pathlib import Path

import pytest

from cpfleet.bench.tables import (
    CsvSink,
    Row,
    Table,
    as_bool,
    as_float,
    as_int,
    format_cell,
    markdown_table,
    read_csv,
    write_csv,
)


def test_csv_round_trip_keeps_numbers_exactly(tmp_path: Path) -> None:
    rows: list[Row] = [
        {"a": 0.1 + 0.2, "b": True, "c": None, "d": "x, y", "e": 3},
        {"a": math.inf, "b": False, "c": 1e-9, "d": 'say "hi"', "e": -1},
    ]
    path = write_csv(tmp_path / "sub" / "t.csv", ("a", "b", "c", "d", "e"), rows)
    back = read_csv(path)
    assert as_float(back[0]["a"]) == 0.1 + 0.2
    assert as_bool(back[0]["b"]) is True
    assert as_float(back[0]["c"]) is None
    assert back[0]["d"] == "x, y"
    assert as_int(back[0]["e"]) == 3
    assert as_float(back[1]["a"]) == math.inf
    assert as_bool(back[1]["b"]) is False
    assert as_float(back[1]["c"]) == 1e-9
    assert back[1]["d"] == 'say "hi"'


def test_read_csv_of_missing_file_is_empty(tmp_path: Path) -> None:
    assert read_csv(tmp_path / "none.csv") == []


def test_as_bool_rejects_other_text() -> None:
    with pytest.raises(ValueError, match="true or false"):
        as_bool("maybe")


def test_format_cell() -> None:
    assert format_cell(None) == "-"
    assert format_cell(True) == "yes"
    assert format_cell(2.345, 2) == "2.35"
    assert format_cell(math.inf) == "inf"
    assert format_cell("a|b") == "a\\|b"


def test_markdown_table_headers_and_digits() -> None:
    text = markdown_table(
        ("p", "t"),
        [{"p": "problem_1", "t": 1.23456}, {"p": "problem_2"}],
        headers={"t": "time (s)"},
        digits={"t": 3},
    )
    lines = text.splitlines()
    assert lines[0] == "| p | time (s) |"
    assert lines[1] == "|---|---|"
    assert lines[2] == "| problem_1 | 1.235 |"
    assert lines[3] == "| problem_2 | - |"


def test_table_writes_csv_and_markdown(tmp_path: Path) -> None:
    table = Table(
        name="t",
        title="A table",
        columns=("x", "y", "hidden"),
        rows=[{"x": 1, "y": 2.0, "hidden": "h"}],
        shown=("x", "y"),
        notes=["a note"],
    )
    csv_path, md_path = table.write(tmp_path)
    assert read_csv(csv_path) == [{"x": "1", "y": "2.0", "hidden": "h"}]
    md = md_path.read_text()
    assert md.startswith("## A table\n")
    assert "hidden" not in md and "a note" in md
    assert table.column("y") == [2.0]
    with pytest.raises(KeyError, match="no column"):
        table.column("z")


def test_csv_sink_appends_and_knows_its_keys(tmp_path: Path) -> None:
    path = tmp_path / "s.csv"
    with CsvSink(path, ("k", "v")) as sink:
        sink.append({"k": 1, "v": 0.5})
        assert sink.keys(("k",)) == {("1",)}
    with CsvSink(path, ("k", "v")) as sink:  # reopening appends, no second header
        sink.append({"k": 2})
        assert sink.keys(("k",)) == {("1",), ("2",)}
        assert sink.written == 1
        with pytest.raises(KeyError, match="unknown column"):
            sink.append({"w": 1})
    assert path.read_text().splitlines() == ["k,v", "1,0.5", "2,"]
    assert CsvSink.key_of({"k": 2.0}, ("k",)) == ("2.0",)


def test_csv_sink_refuses_other_columns(tmp_path: Path) -> None:
    path = tmp_path / "s.csv"
    write_csv(path, ("a", "b"), [])
    with pytest.raises(ValueError, match="has columns a, b"):
        CsvSink(path, ("a", "c"))
