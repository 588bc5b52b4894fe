"""S-expression reader for PDDL text, keeping the source position of every token.

PDDL is case-insensitive; :func:`parse_sexprs` lower-cases symbols but keeps
the original text and position in each :class:`Symbol`, so errors can quote the
file, line and column.  Comments run from ``;`` to the end of the line.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from cpfleet.exceptions import PddlSyntaxError

__all__ = [
    "SExpr",
    "SList",
    "Symbol",
    "expect_list",
    "expect_symbol",
    "parse_sexprs",
    "read_pddl_text",
    "read_sexprs",
]


@dataclass(frozen=True, slots=True)
class Symbol:
    """An atom: a name, keyword, variable (``?x``) or number, with its position."""

    value: str  # lower-cased
    line: int
    column: int
    text: str  # as written

    def __str__(self) -> str:
        return self.text

    @property
    def is_variable(self) -> bool:
        return self.value.startswith("?")

    @property
    def is_keyword(self) -> bool:
        return self.value.startswith(":")


@dataclass(frozen=True, slots=True)
class SList:
    """A parenthesised list, with the position of its opening parenthesis."""

    items: tuple[SExpr, ...]
    line: int
    column: int

    def __len__(self) -> int:
        return len(self.items)

    def __getitem__(self, i: int) -> SExpr:
        return self.items[i]

    def head(self) -> str | None:
        """Lower-cased first symbol, or ``None`` when the list is empty or starts with a list."""
        if self.items and isinstance(self.items[0], Symbol):
            return self.items[0].value
        return None

    def __str__(self) -> str:
        return "(" + " ".join(str(i) for i in self.items) + ")"


SExpr = Symbol | SList


def parse_sexprs(text: str, source: str = "<string>") -> list[SExpr]:
    """Parse every top-level s-expression of ``text``.

    Raises
    ------
    PddlSyntaxError
        On unbalanced parentheses, naming the line and column.
    """
    stack: list[tuple[list[SExpr], int, int]] = []
    top: list[SExpr] = []
    line, col = 1, 1
    i, n = 0, len(text)
    while i < n:
        ch = text[i]
        if ch == "\n":
            line += 1
            col = 1
            i += 1
            continue
        if ch in " \t\r\f\v":
            i += 1
            col += 1
            continue
        if ch == ";":
            while i < n and text[i] != "\n":
                i += 1
            continue
        if ch == "(":
            stack.append(([], line, col))
            i += 1
            col += 1
            continue
        if ch == ")":
            if not stack:
                raise PddlSyntaxError(
                    "unexpected ')' with no matching '('", source=source, line=line, column=col
                )
            items, sl, sc = stack.pop()
            node = SList(tuple(items), sl, sc)
            (stack[-1][0] if stack else top).append(node)
            i += 1
            col += 1
            continue
        start, scol = i, col
        while i < n and text[i] not in " \t\r\n\f\v();":
            i += 1
            col += 1
        word = text[start:i]
        sym = Symbol(word.lower(), line, scol, word)
        (stack[-1][0] if stack else top).append(sym)
    if stack:
        _, sl, sc = stack[-1]
        raise PddlSyntaxError(
            "unbalanced parentheses: '(' is never closed (expected ')' before end of file)",
            source=source,
            line=sl,
            column=sc,
        )
    return top


def read_pddl_text(path: str | Path) -> str:
    """The text of a PDDL file (UTF-8, a byte-order mark tolerated).

    Raises
    ------
    PddlSyntaxError
        When the file is missing, unreadable or not UTF-8 text, naming it.
    """
    p = Path(path)
    try:
        return p.read_text(encoding="utf-8-sig")
    except FileNotFoundError:
        raise PddlSyntaxError("file not found", source=p) from None
    except UnicodeDecodeError as exc:
        raise PddlSyntaxError(f"not a UTF-8 text file ({exc.reason})", source=p) from None
    except OSError as exc:
        raise PddlSyntaxError(f"cannot read file ({exc.strerror})", source=p) from None


def read_sexprs(path: str | Path) -> list[SExpr]:
    """Read and parse a PDDL file (see :func:`parse_sexprs`)."""
    return parse_sexprs(read_pddl_text(path), str(path))


def expect_list(node: SExpr, what: str, source: str) -> SList:
    """``node`` as a list, or a :class:`PddlSyntaxError` saying ``what`` was expected."""
    if not isinstance(node, SList):
        raise PddlSyntaxError(
            f"expected {what}, got {node.text!r}", source=source, line=node.line, column=node.column
        )
    return node


def expect_symbol(node: SExpr, what: str, source: str) -> Symbol:
    """``node`` as a symbol, or a :class:`PddlSyntaxError` saying ``what`` was expected."""
    if not isinstance(node, Symbol):
        raise PddlSyntaxError(
            f"expected {what}, got a list {str(node)[:40]!r}",
            source=source,
            line=node.line,
            column=node.column,
        )
    return node
