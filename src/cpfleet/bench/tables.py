"""Benchmark tables: rows of cells, written as CSV (for machines) and markdown (for people).

A row is a ``{column: cell}`` dictionary; a cell is a string, a number, a
boolean or ``None`` (an empty CSV field, ``-`` in markdown).  Floats are
written to CSV with :func:`repr`, so reading a CSV back gives the same
numbers; infinite values are written ``inf``.

:class:`CsvSink` appends rows to a CSV file one at a time, flushing after each
row, so a long sweep can be interrupted and resumed: :meth:`CsvSink.keys`
tells which rows the file already holds.
"""

from __future__ import annotations

import csv
import io
import math
from collections.abc import Iterable, Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from types import TracebackType

__all__ = [
    "Cell",
    "CsvSink",
    "Row",
    "Table",
    "as_bool",
    "as_float",
    "as_int",
    "csv_text",
    "format_cell",
    "markdown_table",
    "read_csv",
    "write_csv",
]

Cell = str | int | float | bool | None
Row = dict[str, Cell]


def _csv_value(value: Cell) -> str:
    if value is None:
        return ""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        if math.isnan(value):
            return "nan"
        if math.isinf(value):
            return "inf" if value > 0 else "-inf"
        return repr(value)
    return str(value)


def csv_text(columns: Sequence[str], rows: Iterable[Mapping[str, Cell]]) -> str:
    """CSV text with a header line; cells missing from a row are empty."""
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(columns)
    for row in rows:
        writer.writerow([_csv_value(row.get(c)) for c in columns])
    return buffer.getvalue()


def write_csv(path: str | Path, columns: Sequence[str], rows: Iterable[Mapping[str, Cell]]) -> Path:
    """Write ``rows`` to ``path`` as CSV (parent folders are created); returns the path."""
    target = Path(path)
    target.parent.mkdir(parents=True, exist_ok=True)
    target.write_text(csv_text(columns, rows), encoding="utf-8")
    return target


def read_csv(path: str | Path) -> list[dict[str, str]]:
    """The rows of a CSV file as ``{column: text}`` (an absent file has none)."""
    source = Path(path)
    if not source.is_file():
        return []
    with source.open(encoding="utf-8", newline="") as handle:
        return [dict(r) for r in csv.DictReader(handle)]


def as_float(text: str | None) -> float | None:
    """A CSV field as a float (``None`` for an empty field)."""
    if text is None or text.strip() == "":
        return None
    return float(text)


def as_int(text: str | None) -> int | None:
    """A CSV field as an integer (``None`` for an empty field)."""
    if text is None or text.strip() == "":
        return None
    return int(float(text))


def as_bool(text: str | None) -> bool | None:
    """A CSV field as a boolean (``true``/``false``; ``None`` for an empty field).

    Raises
    ------
    ValueError
        On any other text.
    """
    if text is None or text.strip() == "":
        return None
    value = text.strip().lower()
    if value in ("true", "1", "yes"):
        return True
    if value in ("false", "0", "no"):
        return False
    raise ValueError(f"expected true or false, got {text!r}")


def format_cell(value: Cell, digits: int = 1) -> str:
    """Markdown text of a cell: ``-`` for ``None``, floats with ``digits`` decimals."""
    if value is None:
        return "-"
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, float):
        if math.isnan(value):
            return "-"
        if math.isinf(value):
            return "inf"
        return f"{value:.{digits}f}"
    return str(value).replace("|", "\\|").replace("\n", " ")


def markdown_table(
    columns: Sequence[str],
    rows: Iterable[Mapping[str, Cell]],
    *,
    headers: Mapping[str, str] | None = None,
    digits: Mapping[str, int] | None = None,
) -> str:
    """A GitHub-flavoured markdown table.

    Parameters
    ----------
    columns
        The columns shown, in order.
    rows
        The rows; cells missing from a row show as ``-``.
    headers
        Header text per column (default: the column name).
    digits
        Decimals per float column (default 1).
    """
    names = [(headers or {}).get(c, c) for c in columns]
    lines = ["| " + " | ".join(names) + " |"]
    lines.append("|" + "|".join("---" for _ in columns) + "|")
    for row in rows:
        cells = [format_cell(row.get(c), (digits or {}).get(c, 1)) for c in columns]
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


@dataclass
class Table:
    """A titled table: the rows, the columns shown and how to show them.

    Attributes
    ----------
    name
        File stem of the table's outputs (``table2`` gives ``table2.csv``).
    title
        Heading of the markdown table.
    columns
        Columns, in order (the CSV holds them all, the markdown those of
        :attr:`shown`).
    rows
        The rows.
    shown
        Columns of the markdown table (default: all).
    headers, digits
        Markdown header text and float decimals per column.
    notes
        Lines printed under the markdown table.
    """

    name: str
    title: str
    columns: tuple[str, ...]
    rows: list[Row] = field(default_factory=list)
    shown: tuple[str, ...] | None = None
    headers: dict[str, str] = field(default_factory=dict)
    digits: dict[str, int] = field(default_factory=dict)
    notes: list[str] = field(default_factory=list)

    def __len__(self) -> int:
        return len(self.rows)

    def __iter__(self) -> Iterator[Row]:
        return iter(self.rows)

    def column(self, name: str) -> list[Cell]:
        """The cells of column ``name``, row by row.

        Raises
        ------
        KeyError
            When the table has no such column.
        """
        if name not in self.columns:
            raise KeyError(f"table {self.name!r} has no column {name!r}")
        return [r.get(name) for r in self.rows]

    def to_csv(self) -> str:
        """The table as CSV text."""
        return csv_text(self.columns, self.rows)

    def to_markdown(self, level: int = 2) -> str:
        """The table as a markdown section: heading, table and notes."""
        text = f"{'#' * level} {self.title}\n\n"
        text += markdown_table(
            self.shown or self.columns, self.rows, headers=self.headers, digits=self.digits
        )
        if self.notes:
            text += "\n" + "\n".join(self.notes) + "\n"
        return text

    def write(self, folder: str | Path) -> tuple[Path, Path]:
        """Write ``<name>.csv`` and ``<name>.md`` into ``folder``; returns both paths."""
        out = Path(folder)
        out.mkdir(parents=True, exist_ok=True)
        csv_path = write_csv(out / f"{self.name}.csv", self.columns, self.rows)
        md_path = out / f"{self.name}.md"
        md_path.write_text(self.to_markdown(), encoding="utf-8")
        return csv_path, md_path


class CsvSink:
    """Append rows to a CSV file as they come, flushing after each one.

    The header is written when the file is new or empty; an existing file must
    have the same columns.

    Parameters
    ----------
    path
        The CSV file.
    columns
        Its columns.

    Raises
    ------
    ValueError
        When an existing file has other columns.
    """

    def __init__(self, path: str | Path, columns: Sequence[str]) -> None:
        self.path = Path(path)
        self.columns = tuple(columns)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        existing = self._existing_header()
        if existing is not None and existing != self.columns:
            raise ValueError(
                f"{self.path} has columns {', '.join(existing)}; expected {', '.join(self.columns)}"
            )
        self._handle = self.path.open("a", encoding="utf-8", newline="")
        self._writer = csv.writer(self._handle, lineterminator="\n")
        if existing is None:
            self._writer.writerow(self.columns)
            self._handle.flush()
        self.written = 0

    def _existing_header(self) -> tuple[str, ...] | None:
        if not self.path.is_file() or self.path.stat().st_size == 0:
            return None
        with self.path.open(encoding="utf-8", newline="") as handle:
            header = next(csv.reader(handle), None)
        return tuple(header) if header else None

    def keys(self, key_columns: Sequence[str]) -> set[tuple[str, ...]]:
        """The ``key_columns`` values (as CSV text) of every row already in the file."""
        return {tuple(r.get(c, "") for c in key_columns) for r in read_csv(self.path)}

    def append(self, row: Mapping[str, Cell]) -> None:
        """Write one row and flush it to disk.

        Raises
        ------
        KeyError
            When ``row`` has a column the file does not.
        """
        unknown = set(row) - set(self.columns)
        if unknown:
            raise KeyError(f"unknown column(s) {', '.join(sorted(unknown))} for {self.path}")
        self._writer.writerow([_csv_value(row.get(c)) for c in self.columns])
        self._handle.flush()
        self.written += 1

    def close(self) -> None:
        """Close the file."""
        if not self._handle.closed:
            self._handle.close()

    def __enter__(self) -> CsvSink:
        return self

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        self.close()

    @staticmethod
    def key_of(row: Mapping[str, Cell], key_columns: Sequence[str]) -> tuple[str, ...]:
        """The key of ``row`` as :meth:`keys` spells it (CSV text)."""
        return tuple(_csv_value(row.get(c)) for c in key_columns)
