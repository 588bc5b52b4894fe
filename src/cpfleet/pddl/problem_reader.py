"""Read a PDDL problem of the oil-platform domain family into a :class:`~cpfleet.mission.Mission`.

Problems of the published ICAPS 2019 domain (``domain_surface_auvs``) and of
cpfleet's own domain (see :mod:`cpfleet.pddl.problem_writer`) are read alike:

* objects by type (``waypoint``, ``observation_point``, ``rexrov``,
  ``robot-surface``, ``sensors``); objects of types the domain does not declare
  (``known_types``) are ignored with an :class:`~cpfleet.exceptions.IgnoredInputWarning`,
  together with every fact and fluent that mentions them;
* the AUVs (``rexrov_at``, their nine numeric fluents, ``rexrov_capable``),
  their sensors (a sensor initialised ``rexrov_camera_free`` is a camera, one
  initialised ``rexrov_perception_sensor_free`` a perception sensor, attached
  by ``rexrov_on_board``), the single ASV, the transmission centre
  (``control_centre_at``), docks (``dock_pos1..3``, ``docking_point`` and every
  ``close_to`` target, in order of first mention), observation points
  (``observation_at``, ``ob_image_capture``, ``ob_sample_inspection``; an
  uninitialised or zero fluent is ``None``, which makes the action impossible
  exactly as in PDDL);
* explicit ``distance`` facts become :attr:`Mission.distance_table`,
  ``close_to`` facts :attr:`Mission.close_to`, ``rexrov_can_act`` facts
  :attr:`Mission.can_act`;
* ``(circle-perimeter)`` and cpfleet's constant functions become
  :class:`~cpfleet.mission.DomainConstants`;
* goals: the five goal predicates, checked against the observation points.

Missing fluents
---------------
Under PDDL an uninitialised fluent makes every action that reads it
inapplicable, so the reader never fills one in silently.  Per fluent:

* ``(circle-perimeter)`` and ``(total-distance)`` (read by the explorations,
  and increased by every navigation, refuel and exploration, of both domains):
  missing, they raise :class:`MissingFluentError`;
* cpfleet's constant functions (``(time-addition-factor)``...): missing in a
  problem of ``cpfleet_surface_auvs``, whose actions read them, they raise
  :class:`MissingFluentError`; a problem of ``domain_surface_auvs`` has none
  (that domain hard-codes the published values, which the mission then holds);
  a problem naming another domain (or none) gets the published values with one
  :class:`~cpfleet.exceptions.CpfleetWarning` naming them;
* an AUV's nine fluents and the ASV's speed: missing, they raise
  :class:`MissingFluentError`; the ASV's energy, consumption and recharge
  fluents are read by no action of either domain and keep the
  :class:`~cpfleet.mission.ASV` defaults when missing;
* ``ob_image_capture`` and ``ob_sample_inspection``: missing (or zero), the
  observation point's data is ``None``, which makes the action impossible
  exactly as in PDDL;
* ``distance``: a leg is defined by its own fact only.  A problem that gives a
  distance in one direction only, or lacks a waypoint's distance to itself,
  is read with ``Mission.symmetric_distances = False``: those legs are
  undefined and cpfleet plans without them (with one warning for the one-way
  distances); a pair without any fact is no leg either way;
* ``rexrov_can_act``: no such fact at all means that no AUV may act anywhere,
  as in PDDL (with a warning).

Coordinates come from cpfleet's structured comments when present
(``; cpfleet-coordinates wp21 12.5 40.0 depth=3.0 region=1``); otherwise they
are recovered from the distances by classical multidimensional scaling
(:func:`cpfleet.geometry.recover_coordinates`) and travel keeps the given
distances.  A ``; cpfleet-derived ...`` comment tells which fact families the
writer derived from a mission's defaults; when the facts still equal those
defaults the reader restores ``None`` for them, so that a written mission reads
back equal.  The ``:metric`` is checked but is not part of a mission.

Malformed input raises :class:`~cpfleet.exceptions.PddlSyntaxError`, a wrong
value or reference :class:`~cpfleet.exceptions.MissionError` (a missing fluent
:class:`MissingFluentError`), and a construct a
:class:`~cpfleet.mission.Mission` cannot express
:class:`~cpfleet.exceptions.UnsupportedPddlError`; each names the source, line
and column and what was expected.

Checking plans against the file
-------------------------------
The objects the reader ignores (and the facts, fluents and goals that mention
them) make the file unreadable to a plan checker that knows the domain, as
VAL and ``cpfleet check`` are.  :func:`clean_problem` and
:func:`read_clean_problem` return the user's text without exactly that ignored
input (everything else, comments and layout included, is kept), which is what
``cpfleet solve`` checks its plan against and writes with ``--problem-out``.
"""

from __future__ import annotations

import json
import math
import re
import warnings
from collections.abc import Collection, Iterator, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, NoReturn

from cpfleet.exceptions import (
    CpfleetWarning,
    IgnoredInputWarning,
    MissingFluentError,
    MissionError,
    PddlSyntaxError,
    UnsupportedPddlError,
)
from cpfleet.geometry import recover_coordinates
from cpfleet.mission import (
    ASV,
    AUV,
    DockingPoint,
    DomainConstants,
    Goal,
    GoalKind,
    Mission,
    ObservationPoint,
    TransmissionCentre,
    Waypoint,
)
from cpfleet.pddl.problem_writer import COMMENT_PREFIX, CONSTANT_FUNCTIONS, DOMAIN_NAMES
from cpfleet.pddl.sexpr import SExpr, SList, Symbol, parse_sexprs, read_pddl_text

__all__ = [
    "CPFLEET_TYPES",
    "FUNCTIONS",
    "PREDICATES",
    "CleanProblem",
    "MissingFluentError",
    "clean_problem",
    "parse_problem",
    "read_clean_problem",
    "read_problem",
]


#: The object types of the domain family.
CPFLEET_TYPES: tuple[str, ...] = (
    "waypoint",
    "observation_point",
    "rexrov",
    "robot-surface",
    "sensors",
)

_WP, _OB, _ROV, _ASV, _SENSOR = CPFLEET_TYPES

#: Predicate -> parameter types, for every predicate of the domain family.
PREDICATES: dict[str, tuple[str, ...]] = {
    "robot_surface_at": (_ASV, _WP),
    "robot_surface_available": (_ASV,),
    "robot_surface_deployed": (_ASV, _WP),
    "rexrov_at": (_ROV, _WP),
    "rexrov_available": (_ROV,),
    "rexrov_capable": (_ROV,),
    "rexrov_camera_free": (_SENSOR,),
    "rexrov_can_act": (_ROV, _WP),
    "rexrov_perception_sensor_free": (_SENSOR,),
    "rexrov_point_inspected": (_WP,),
    "rexrov_docked": (_ROV,),
    "rexrov_undocked": (_ROV,),
    "rexrov_data_transmitted": (_WP,),
    "rexrov_rotated": (_ROV, _OB),
    "rexrov_approached": (_ROV, _OB),
    "rexrov_ob_explored": (_WP, _OB),
    "rexrov_image_observed": (_WP, _OB),
    "rexrov_target_inquired": (_WP, _OB),
    "rexrov_samples_adquired": (_WP, _OB),
    "rexrov_on_board": (_SENSOR, _ROV),
    "close_to": (_WP, _WP),
    "control_centre_at": (_WP,),
    "observation_at": (_OB, _WP),
    "channel_free": (_WP,),
    "rexrov_dock_at": (_WP,),
    "dock_pos1": (_WP,),
    "dock_pos2": (_WP,),
    "dock_pos3": (_WP,),
    "docking_point": (_WP,),
}

#: Function -> parameter types, for every numeric function of the domain family.
FUNCTIONS: dict[str, tuple[str, ...]] = {
    "robot_surface_energy_capacity": (_ASV,),
    "robot_surface_consumption_rate": (_ASV,),
    "robot_surface_recharge_rate": (_ASV,),
    "robot_surface_avg_forward_speed": (_ASV,),
    "robot_surface_energy": (_ASV,),
    "rexrov_energy_capacity": (_ROV,),
    "rexrov_consumption_rate": (_ROV,),
    "rexrov_recharge_rate": (_ROV,),
    "rexrov_avg_forward_speed": (_ROV,),
    "rexrov_energy": (_ROV,),
    "rexrov_sample_data": (_ROV,),
    "rexrov_sample_data_capacity": (_ROV,),
    "rexrov_image_data": (_ROV,),
    "rexrov_image_data_capacity": (_ROV,),
    "distance": (_WP, _WP),
    "circle-perimeter": (),
    "total-distance": (),
    "ob_sample_inspection": (_OB,),
    "ob_image_capture": (_OB,),
    **{function: () for function in CONSTANT_FUNCTIONS.values()},
}

# Facts a mission cannot hold in its initial state (every mission starts with
# AUVs undocked and available, nothing inspected, explored or transmitted).
_STATE_PREDICATES = frozenset(
    {
        "robot_surface_deployed",
        "rexrov_point_inspected",
        "rexrov_docked",
        "rexrov_data_transmitted",
        "rexrov_rotated",
        "rexrov_approached",
        "rexrov_ob_explored",
        "rexrov_image_observed",
        "rexrov_target_inquired",
        "rexrov_samples_adquired",
        "rexrov_dock_at",
    }
)

_DOCK_MARKERS = ("dock_pos1", "dock_pos2", "dock_pos3", "docking_point")

_AUV_FLUENTS: dict[str, str] = {
    "speed": "rexrov_avg_forward_speed",
    "energy_capacity": "rexrov_energy_capacity",
    "initial_energy": "rexrov_energy",
    "consumption_rate": "rexrov_consumption_rate",
    "recharge_rate": "rexrov_recharge_rate",
    "image_capacity": "rexrov_image_data_capacity",
    "sample_capacity": "rexrov_sample_data_capacity",
    "initial_image_data": "rexrov_image_data",
    "initial_sample_data": "rexrov_sample_data",
}
_AUV_INT_FIELDS = frozenset(
    {"image_capacity", "sample_capacity", "initial_image_data", "initial_sample_data"}
)

_ASV_FLUENTS: dict[str, str] = {
    "speed": "robot_surface_avg_forward_speed",
    "energy_capacity": "robot_surface_energy_capacity",
    "consumption_rate": "robot_surface_consumption_rate",
    "recharge_rate": "robot_surface_recharge_rate",
}

_CONSTANT_FLUENTS: dict[str, str] = {"circle_perimeter": "circle-perimeter", **CONSTANT_FUNCTIONS}

_GOAL_ARITY = {kind: (1 if kind is GoalKind.DATA else 2) for kind in GoalKind}

_NAME_RE = re.compile(r"[A-Za-z][A-Za-z0-9_\-]*")
_NUMBER_RE = re.compile(r"-?(?:[0-9]+(?:\.[0-9]*)?|\.[0-9]+)")
_INTEGER_RE = re.compile(r"[0-9]+")
_DERIVED_FAMILIES = frozenset({"distance", "close_to", "rexrov_can_act"})
_METRIC_FLUENTS = frozenset({"total-time", "total-distance"})
_SECTIONS = (":domain", ":requirements", ":objects", ":init", ":goal", ":metric")


def parse_problem(
    text: str, source: str = "<string>", *, known_types: Collection[str] | None = None
) -> Mission:
    """Read the PDDL problem ``text`` into a mission.

    Parameters
    ----------
    text
        The problem file's text.
    source
        Name of the text's origin, quoted by errors and warnings.
    known_types
        Object types the problem's domain declares (default: the five types of
        the domain family, :data:`CPFLEET_TYPES`).  Objects of other types are
        ignored with a warning, and so is every fact and fluent about them.

    Raises
    ------
    PddlSyntaxError
        Malformed PDDL: unbalanced parentheses, a missing section, a fact of
        the wrong arity, a non-numeric fluent value...
    MissionError
        A wrong reference or value: an unknown object, an argument of the wrong
        type, an AUV without speed, a goal at the wrong waypoint...
    UnsupportedPddlError
        A construct a mission cannot express (several surface vehicles, a
        docked AUV in the initial state, a disjunctive goal...).
    """
    return _parse(text, str(source), known_types)


def read_problem(path: str | Path, *, known_types: Collection[str] | None = None) -> Mission:
    """Read the PDDL problem file ``path`` (UTF-8); see :func:`parse_problem`."""
    p = Path(path)
    text = read_pddl_text(p)
    return _parse(text, str(p), known_types)


@dataclass(frozen=True, slots=True)
class CleanProblem:
    """A problem text without the input the reader ignores, for checking plans against.

    Attributes
    ----------
    source
        Where the text came from (a path, or ``"<string>"``).
    text
        The text as given, less the declarations of :attr:`ignored_objects`
        and every ``:init`` fact and fluent that mentions one of them or uses a
        predicate or function of :attr:`ignored_symbols` (a line left empty is
        dropped; everything else, comments included, is kept).
    ignored_objects
        The objects of types the domain lacks, as declared.
    ignored_symbols
        Predicates and functions outside the domain whose facts were dropped.
    removed
        Number of ``:init`` items dropped.
    """

    source: str
    text: str
    ignored_objects: tuple[str, ...] = ()
    ignored_symbols: tuple[str, ...] = ()
    removed: int = 0

    @property
    def changed(self) -> bool:
        """Whether anything was left out."""
        return bool(self.ignored_objects or self.ignored_symbols)

    def description(self) -> str:
        """What a plan checked against :attr:`text` was checked against, in words."""
        if not self.changed:
            return self.source
        parts = []
        if self.ignored_objects:
            parts.append(f"the ignored objects {', '.join(self.ignored_objects)}")
        if self.ignored_symbols:
            parts.append(f"the ignored symbols {', '.join(self.ignored_symbols)}")
        return (
            f"{self.source} without {' and '.join(parts)} "
            f"({self.removed} fact(s) and fluent(s) mentioning them)"
        )


def clean_problem(
    text: str, source: str = "<string>", *, known_types: Collection[str] | None = None
) -> CleanProblem:
    """``text`` without the objects, facts and fluents :func:`parse_problem` ignores.

    A plan cpfleet makes for the mission :func:`parse_problem` reads from
    ``text`` is checked against :attr:`CleanProblem.text`: the user's problem
    as given, less only what the mission leaves out (objects of types the
    domain lacks and the facts about them, facts of unknown predicates and
    functions), which a plan checker knowing the domain would refuse.  The
    reader's warnings are not issued again.

    Raises
    ------
    CpfleetInputError
        As :func:`parse_problem`, when ``text`` is not a readable problem.
    """
    reader = _ProblemReader(text, str(source), known_types)
    reader.read()
    removals = reader.removals
    if not removals:
        return CleanProblem(str(source), text)
    starts = _line_offsets(text)

    def offset(node: SExpr) -> int:
        return starts[node.line - 1] + node.column - 1

    spans: list[tuple[int, int]] = []
    for first, last in removals:
        begin = offset(first)
        if isinstance(last, Symbol):
            end = offset(last) + len(last.text)
        else:
            end = _close(text, offset(last))
        # drop the whole line when nothing but blanks remains on it
        line_begin = text.rfind("\n", 0, begin) + 1
        line_end = text.find("\n", end)
        line_end = len(text) if line_end < 0 else line_end
        if not text[end:line_end].strip():
            if not text[line_begin:begin].strip():
                begin, end = line_begin, min(len(text), line_end + 1)
            else:  # no blanks left at the end of the line
                while begin > line_begin and text[begin - 1] in " \t":
                    begin -= 1
        spans.append((begin, end))
    spans.sort()
    pieces: list[str] = []
    position = 0
    for begin, end in spans:
        if begin < position:  # overlapping spans: a line already dropped
            begin = position
        pieces.append(text[position:begin])
        position = max(position, end)
    pieces.append(text[position:])
    objects = tuple(
        (record.what.split("'")[1] if "'" in record.what else record.what)
        for record in reader.ignored_objects.values()
    )
    symbols = tuple(
        (record.what.split("'")[1] if "'" in record.what else record.what)
        for record in reader.unknown_symbols.values()
    )
    items = sum(1 for first, last in removals if first is last)
    return CleanProblem(str(source), "".join(pieces), objects, symbols, items)


def read_clean_problem(
    path: str | Path, *, known_types: Collection[str] | None = None
) -> CleanProblem:
    """:func:`clean_problem` of the problem file ``path`` (UTF-8)."""
    p = Path(path)
    return clean_problem(read_pddl_text(p), str(p), known_types=known_types)


def _line_offsets(text: str) -> list[int]:
    """Offset of the first character of each line of ``text``."""
    starts = [0]
    for i, ch in enumerate(text):
        if ch == "\n":
            starts.append(i + 1)
    return starts


def _close(text: str, begin: int) -> int:
    """Offset just after the ``)`` closing the list that opens at ``begin``."""
    depth = 0
    i = begin
    while i < len(text):
        ch = text[i]
        if ch == ";":
            newline = text.find("\n", i)
            i = len(text) if newline < 0 else newline
            continue
        if ch == "(":
            depth += 1
        elif ch == ")":
            depth -= 1
            if depth == 0:
                return i + 1
        i += 1
    return len(text)


def _parse(text: str, source: str, known_types: Collection[str] | None) -> Mission:
    """Read ``text``; warnings are issued at the end, attributed to the public caller."""
    reader = _ProblemReader(text, source, known_types)
    try:
        return reader.read()
    finally:
        for message, category in reader.notes:
            # 1: here, 2: parse_problem or read_problem, 3: their caller
            warnings.warn(message, category, stacklevel=3)


# ---------------------------------------------------------------------------
# internal records
# ---------------------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class _Object:
    name: str  # as declared
    type: str
    symbol: Symbol


@dataclass(frozen=True, slots=True)
class _Fact:
    predicate: str
    args: tuple[str, ...]  # declared object names
    node: SList


@dataclass(frozen=True, slots=True)
class _Value:
    value: float
    node: SList


@dataclass(slots=True)
class _Ignored:
    """Input left out, reported once: an object of an unknown type or an unknown symbol."""

    what: str
    line: int
    count: int = 0


@dataclass(frozen=True, slots=True)
class _Coordinates:
    x: float
    y: float
    depth: float | None
    region: int | None
    line: int


@dataclass(slots=True)
class _Comments:
    """What cpfleet's structured comments say."""

    coordinates: dict[str, _Coordinates] = field(default_factory=dict)
    derived: set[str] = field(default_factory=set)
    description: str = ""


def _is_number(token: str) -> bool:
    return _NUMBER_RE.fullmatch(token) is not None


# ---------------------------------------------------------------------------
# the reader
# ---------------------------------------------------------------------------


class _ProblemReader:
    """One reading of one problem text (see :func:`parse_problem`)."""

    def __init__(self, text: str, source: str, known_types: Collection[str] | None) -> None:
        self.text = text
        self.source = source
        if known_types is None:
            self.known_types = frozenset(CPFLEET_TYPES)
        else:
            self.known_types = frozenset(t.lower() for t in known_types)
        self.objects: dict[str, _Object] = {}  # lower-cased name -> object
        self.by_type: dict[str, list[_Object]] = {t: [] for t in CPFLEET_TYPES}
        self.ignored_objects: dict[str, _Ignored] = {}
        self.unknown_symbols: dict[str, _Ignored] = {}
        self.facts: dict[str, list[_Fact]] = {p: [] for p in PREDICATES}
        self.fluents: dict[tuple[str, tuple[str, ...]], _Value] = {}
        self.notes: list[tuple[str, type[Warning]]] = []  # warnings to issue, in order
        self.domain_name: str | None = None  # the problem's (:domain NAME), lower-cased
        self.init_node: SList | None = None
        self.removals: list[tuple[SExpr, SExpr]] = []  # ignored input: first and last node
        self.deferred: list[tuple[str, type[Warning]]] = []  # issued once the mission is built

    # -- errors and warnings --------------------------------------------------

    def syntax_error(self, message: str, node: SExpr | None = None) -> PddlSyntaxError:
        return PddlSyntaxError(
            message,
            source=self.source,
            line=node.line if node is not None else None,
            column=node.column if node is not None else None,
        )

    def mission_error(
        self, message: str, node: SExpr | None = None, *, line: int | None = None
    ) -> MissionError:
        return MissionError(
            message,
            source=self.source,
            line=node.line if node is not None else line,
            column=node.column if node is not None else None,
        )

    def missing_fluent(self, fluent: str, message: str) -> MissingFluentError:
        """``fluent`` is not initialised: the error points at the ``(:init`` section."""
        node = self.init_node
        return MissingFluentError(
            f"{fluent} is not initialised in :init; {message}",
            source=self.source,
            line=node.line if node is not None else None,
            column=node.column if node is not None else None,
            field=fluent,
        )

    def unsupported(self, message: str, node: SExpr | None = None) -> UnsupportedPddlError:
        return UnsupportedPddlError(
            message,
            source=self.source,
            line=node.line if node is not None else None,
            column=node.column if node is not None else None,
        )

    def warn(
        self, message: str, line: int | None, category: type[Warning], *, deferred: bool = False
    ) -> None:
        """Note a warning naming the source and line (issued when reading ends).

        A ``deferred`` warning is about the mission read and is only issued when
        the mission is built (not together with an error).
        """
        where = f"{self.source}:{line}" if line is not None else self.source
        (self.deferred if deferred else self.notes).append((f"{where}: {message}", category))

    # -- top level ----------------------------------------------------------------

    def read(self) -> Mission:
        comments = self.read_comments()
        sections = self.read_define()
        self.read_objects(sections[":objects"])
        self.init_node = sections[":init"]
        for item in sections[":init"].items[1:]:
            self.read_init_item(item)
        goals = self.read_goals(sections[":goal"])
        if ":metric" in sections:
            self.check_metric(sections[":metric"])
        self.report_ignored()
        return self.build(sections["problem-name"], comments, goals)

    def read_define(self) -> dict[str, SList]:
        """The sections of ``(define (problem ...) ...)`` by keyword (``problem-name``: head)."""
        top = parse_sexprs(self.text, self.source)
        if not top:
            last_line = max(1, self.text.count("\n") + (0 if self.text.endswith("\n") else 1))
            raise PddlSyntaxError(
                "expected (define (problem NAME) ...), found no PDDL expression",
                source=self.source,
                line=last_line,
            )
        define = top[0]
        if not (isinstance(define, SList) and define.head() == "define"):
            raise self.syntax_error("expected (define (problem NAME) ...)", define)
        if len(top) > 1:
            raise self.syntax_error("unexpected text after the problem's (define ...)", top[1])
        if len(define) < 2:
            raise self.syntax_error("expected (problem NAME) after 'define'", define)
        head = define.items[1]
        if not (isinstance(head, SList) and head.head() == "problem"):
            raise self.syntax_error("expected (problem NAME) after 'define'", head)
        if len(head) != 2 or not isinstance(head.items[1], Symbol):
            raise self.syntax_error("expected (problem NAME) with one name", head)
        sections: dict[str, SList] = {"problem-name": head}
        for item in define.items[2:]:
            if not isinstance(item, SList):
                raise self.syntax_error(
                    f"expected a section such as (:init ...), got {item.text!r}", item
                )
            keyword = item.head()
            if keyword not in _SECTIONS:
                if keyword is not None and keyword.startswith(":"):
                    raise self.unsupported(
                        f"problem section {keyword!r} is not supported "
                        f"(expected one of {', '.join(_SECTIONS)})",
                        item,
                    )
                raise self.syntax_error(
                    f"expected a section ({', '.join(_SECTIONS)}), got {str(item)[:40]!r}", item
                )
            if keyword in sections:
                raise self.syntax_error(f"section {keyword} is given twice", item)
            sections[keyword] = item
        for keyword in (":objects", ":init", ":goal"):
            if keyword not in sections:
                raise self.syntax_error(f"missing ({keyword} ...) section in the problem", define)
        if ":domain" in sections:
            self.check_domain(sections[":domain"])
        return sections

    def check_domain(self, node: SList) -> None:
        if len(node) != 2 or not isinstance(node.items[1], Symbol):
            raise self.syntax_error("expected (:domain NAME)", node)
        name = node.items[1].value
        self.domain_name = name
        if name not in DOMAIN_NAMES.values():
            self.warn(
                f"domain {node.items[1].text!r} is not one of the oil-platform domains "
                f"({', '.join(sorted(DOMAIN_NAMES.values()))}); reading it as one",
                node.line,
                CpfleetWarning,
            )

    # -- structured comments --------------------------------------------------------

    def read_comments(self) -> _Comments:
        comments = _Comments()
        for number, line in enumerate(self.text.splitlines(), start=1):
            position = line.find(";")
            if position < 0:
                continue
            body = line[position:].lstrip(";").strip()
            if not body.startswith(COMMENT_PREFIX):
                continue
            kind, _, rest = body[len(COMMENT_PREFIX) :].partition(" ")
            rest = rest.strip()
            if kind == "coordinates":
                self.read_coordinate_comment(rest, number, comments)
            elif kind == "derived":
                for family in rest.split():
                    if family in _DERIVED_FAMILIES:
                        comments.derived.add(family)
                    else:
                        self.warn(
                            f"unknown fact family {family!r} in a cpfleet-derived comment "
                            f"(expected {', '.join(sorted(_DERIVED_FAMILIES))}); ignored",
                            number,
                            IgnoredInputWarning,
                        )
            elif kind == "description":
                try:
                    value = json.loads(rest)
                except (ValueError, RecursionError):
                    value = None
                if not isinstance(value, str):
                    raise PddlSyntaxError(
                        "expected a JSON string after cpfleet-description",
                        source=self.source,
                        line=number,
                    )
                comments.description = value
            elif kind != "problem":
                self.warn(
                    f"unknown structured comment {COMMENT_PREFIX}{kind}; ignored",
                    number,
                    IgnoredInputWarning,
                )
        return comments

    def read_coordinate_comment(self, rest: str, line: int, comments: _Comments) -> None:
        def fail(what: str) -> PddlSyntaxError:
            return PddlSyntaxError(
                f"malformed cpfleet-coordinates comment: {what} (expected "
                "'NAME X Y [depth=D] [region=R]')",
                source=self.source,
                line=line,
            )

        tokens = rest.split()
        if len(tokens) < 3:
            raise fail("too few values")
        name, x_text, y_text = tokens[:3]
        if not _is_number(x_text) or not _is_number(y_text):
            raise fail(f"coordinates {x_text!r} {y_text!r} are not numbers")
        x, y = float(x_text), float(y_text)
        depth: float | None = None
        region: int | None = None
        for token in tokens[3:]:
            key, sep, value = token.partition("=")
            if key == "depth" and sep and _is_number(value) and depth is None:
                depth = float(value)
            elif key == "region" and sep and _INTEGER_RE.fullmatch(value) and region is None:
                region = int(value)
            else:
                raise fail(f"unexpected {token!r}")
        if not all(math.isfinite(v) for v in (x, y, depth if depth is not None else 0.0)):
            raise fail("coordinates out of range")
        key_name = name.lower()
        if key_name in comments.coordinates:
            raise fail(f"waypoint {name!r} is given coordinates twice")
        comments.coordinates[key_name] = _Coordinates(x, y, depth, region, line)

    # -- objects ------------------------------------------------------------------

    def read_objects(self, section: SList) -> None:
        pending: list[Symbol] = []
        items = section.items[1:]
        i = 0
        while i < len(items):
            item = items[i]
            if not isinstance(item, Symbol):
                raise self.syntax_error(
                    f"expected an object name or '- TYPE' in :objects, got {str(item)[:40]!r}",
                    item,
                )
            if item.value == "-":
                if i + 1 >= len(items):
                    raise self.syntax_error("expected a type after '-' in :objects", item)
                type_node = items[i + 1]
                if isinstance(type_node, SList):
                    raise self.unsupported("(either ...) object types are not supported", type_node)
                if not pending:
                    raise self.syntax_error(
                        f"expected object names before '- {type_node.text}'", item
                    )
                self.declare(pending, type_node)
                pending = []
                i += 2
                continue
            pending.append(item)
            i += 1
        if pending:
            self.declare(pending, None)

    def declare(self, names: list[Symbol], type_node: Symbol | None) -> None:
        type_name = type_node.value if type_node is not None else "object"
        if type_node is not None and not _NAME_RE.fullmatch(type_node.text):
            raise self.syntax_error(f"expected a type name, got {type_node.text!r}", type_node)
        for symbol in names:
            if not _NAME_RE.fullmatch(symbol.text):
                raise self.syntax_error(
                    f"object name {symbol.text!r} is not a PDDL name (a letter, then letters, "
                    "digits, '_' or '-')",
                    symbol,
                )
            key = symbol.value
            if key in self.objects or key in self.ignored_objects:
                previous = self.objects.get(key)
                line = previous.symbol.line if previous else self.ignored_objects[key].line
                raise self.mission_error(
                    f"object {symbol.text!r} is declared twice (first at line {line})", symbol
                )
            if type_name in self.known_types and type_name not in CPFLEET_TYPES:
                raise self.unsupported(
                    f"object {symbol.text!r} has type {type_name!r}, which cpfleet does not "
                    f"model (supported: {', '.join(CPFLEET_TYPES)})",
                    symbol,
                )
            if type_name not in self.known_types:
                self.ignored_objects[key] = _Ignored(
                    f"object {symbol.text!r} of type {type_name!r}", symbol.line
                )
                if symbol is names[0]:  # the group shares the type: all of it is ignored
                    last = type_node if type_node is not None else names[-1]
                    self.removals.append((symbol, last))
                continue
            if type_name == _ASV and self.by_type[_ASV]:
                raise self.unsupported(
                    f"a second robot-surface {symbol.text!r}: cpfleet missions have one surface "
                    f"vehicle ({self.by_type[_ASV][0].name!r})",
                    symbol,
                )
            obj = _Object(symbol.text, type_name, symbol)
            self.objects[key] = obj
            self.by_type[type_name].append(obj)

    # -- init ---------------------------------------------------------------------

    def read_init_item(self, item: SExpr) -> None:
        if not isinstance(item, SList):
            raise self.syntax_error(f"expected a fact (PREDICATE ARGS...), got {item.text!r}", item)
        head = item.head()
        if head is None:
            raise self.syntax_error("expected a fact (PREDICATE ARGS...)", item)
        if head == "=":
            self.read_fluent(item)
        elif head == "not":
            raise self.syntax_error("negative literals are not allowed in :init", item)
        elif head == "at" and len(item) >= 2 and isinstance(item.items[1], Symbol):
            if _is_number(item.items[1].value):
                raise self.unsupported("timed initial literals are not supported", item)
            self.read_fact(item)
        else:
            self.read_fact(item)

    def resolve(self, nodes: tuple[SExpr, ...], what: str) -> tuple[tuple[str, ...], bool]:
        """Declared names of ``nodes`` and whether one of them is an ignored object."""
        names: list[str] = []
        ignored = False
        for node in nodes:
            if not isinstance(node, Symbol):
                raise self.syntax_error(
                    f"expected an object name in {what}, got a list {str(node)[:40]!r}", node
                )
            if node.value in self.ignored_objects:
                self.ignored_objects[node.value].count += 1
                ignored = True
                names.append(node.text)
                continue
            obj = self.objects.get(node.value)
            if obj is None:
                raise self.mission_error(
                    f"unknown object {node.text!r} in {what} (not declared in :objects)", node
                )
            names.append(obj.name)
        return tuple(names), ignored

    def check_signature(
        self, kind: str, name: str, signature: tuple[str, ...], node: SList, args: tuple[SExpr, ...]
    ) -> None:
        if len(args) != len(signature):
            expected = " ".join([name, *(f"?{t}" for t in signature)])
            raise self.syntax_error(
                f"{kind} {name} takes {len(signature)} argument(s), got {len(args)} "
                f"(expected ({expected}))",
                node,
            )

    def check_types(self, name: str, signature: tuple[str, ...], args: tuple[SExpr, ...]) -> None:
        for position, (expected, node) in enumerate(zip(signature, args, strict=True), start=1):
            assert isinstance(node, Symbol)
            obj = self.objects[node.value]
            if obj.type != expected:
                raise self.mission_error(
                    f"argument {position} of ({name} ...) must be a {expected}, "
                    f"but {obj.name!r} is a {obj.type}",
                    node,
                )

    def read_fact(self, item: SList) -> None:
        predicate_symbol = item.items[0]
        assert isinstance(predicate_symbol, Symbol)
        predicate = predicate_symbol.value
        args = item.items[1:]
        signature = PREDICATES.get(predicate)
        if signature is not None:
            self.check_signature("predicate", predicate, signature, item, args)
        names, ignored = self.resolve(args, f"fact ({predicate_symbol.text} ...)")
        if ignored:
            self.removals.append((item, item))
            return
        if signature is None:
            self.note_unknown(f"predicate {predicate_symbol.text!r}", predicate, item)
            return
        self.check_types(predicate, signature, args)
        if predicate in _STATE_PREDICATES:
            raise self.unsupported(
                f"initial fact ({predicate} ...) is not supported: cpfleet missions start with "
                "every AUV undocked and available and nothing inspected, explored, approached "
                "or transmitted, and the surface vehicle not deployed",
                item,
            )
        self.facts[predicate].append(_Fact(predicate, names, item))

    def read_fluent(self, item: SList) -> None:
        if len(item) != 3:
            raise self.syntax_error("expected (= (FUNCTION ARGS...) NUMBER)", item)
        term, value_node = item.items[1], item.items[2]
        if not isinstance(term, SList) or term.head() is None:
            raise self.syntax_error("expected (= (FUNCTION ARGS...) NUMBER)", term)
        function_symbol = term.items[0]
        assert isinstance(function_symbol, Symbol)
        function = function_symbol.value
        if not isinstance(value_node, Symbol) or not _is_number(value_node.value):
            shown = value_node.text if isinstance(value_node, Symbol) else str(value_node)[:40]
            raise self.syntax_error(
                f"the value of ({function_symbol.text} ...) must be a number, got {shown!r}",
                value_node,
            )
        value = float(value_node.value)
        if not math.isfinite(value):
            shown = value_node.text if len(value_node.text) <= 24 else value_node.text[:20] + "..."
            raise self.syntax_error(f"number {shown!r} is out of range", value_node)
        args = term.items[1:]
        signature = FUNCTIONS.get(function)
        if signature is not None:
            self.check_signature("function", function, signature, term, args)
        names, ignored = self.resolve(args, f"fluent ({function_symbol.text} ...)")
        if ignored:
            self.removals.append((item, item))
            return
        if signature is None:
            self.note_unknown(f"function {function_symbol.text!r}", function, item)
            return
        self.check_types(function, signature, args)
        key = (function, names)
        previous = self.fluents.get(key)
        if previous is not None and previous.value != value:
            raise self.mission_error(
                f"({' '.join((function, *names))}) is set twice with different values "
                f"(line {previous.node.line}: {previous.value!r}, here: {value!r})",
                item,
            )
        self.fluents[key] = _Value(value, item)

    def note_unknown(self, what: str, key: str, item: SList) -> None:
        record = self.unknown_symbols.setdefault(key, _Ignored(what, item.line))
        record.count += 1
        self.removals.append((item, item))

    def report_ignored(self) -> None:
        for record in self.ignored_objects.values():
            self.warn(
                f"{record.what} is ignored (the domain declares no such type), with "
                f"{record.count} fact(s) and fluent(s) that mention it",
                record.line,
                IgnoredInputWarning,
            )
        for record in self.unknown_symbols.values():
            self.warn(
                f"{record.what} is not part of the oil-platform domain; "
                f"{record.count} initial fact(s) or fluent(s) using it ignored",
                record.line,
                IgnoredInputWarning,
            )

    # -- goals and metric ---------------------------------------------------------

    def read_goals(self, section: SList) -> list[tuple[Goal, SList]]:
        if len(section) != 2:
            raise self.syntax_error("expected (:goal CONDITION) with one condition", section)
        goals: list[tuple[Goal, SList]] = []
        seen: dict[tuple[GoalKind, str], SList] = {}
        for atom in self.goal_atoms(section.items[1]):
            goal = self.read_goal_atom(atom)
            key = (goal.kind, goal.target)
            if key in seen:
                self.warn(
                    f"goal {atom} repeats the goal of line {seen[key].line}; counted once",
                    atom.line,
                    IgnoredInputWarning,
                )
                continue
            seen[key] = atom
            goals.append((goal, atom))
        return goals

    def goal_atoms(self, node: SExpr) -> Iterator[SList]:
        stack: list[SExpr] = [node]
        while stack:
            current = stack.pop()
            if not isinstance(current, SList) or current.head() is None:
                raise self.syntax_error(
                    "expected a goal (PREDICATE ARGS...) or (and GOALS...)", current
                )
            if current.head() == "and":
                stack.extend(reversed(current.items[1:]))
                continue
            if current.head() in {"or", "not", "imply", "forall", "exists", "preference", "at"}:
                raise self.unsupported(
                    f"goal connective {current.head()!r} is not supported: goals must be a "
                    "conjunction of positive facts",
                    current,
                )
            yield current

    def read_goal_atom(self, atom: SList) -> Goal:
        predicate = atom.head()
        assert predicate is not None
        try:
            kind = GoalKind.from_predicate(predicate)
        except KeyError:
            goal_predicates = ", ".join(k.predicate for k in GoalKind)
            raise self.unsupported(
                f"goal predicate {predicate!r} is not supported (expected one of "
                f"{goal_predicates})",
                atom,
            ) from None
        args = atom.items[1:]
        self.check_signature("predicate", predicate, PREDICATES[predicate], atom, args)
        names, ignored = self.resolve(args, f"goal ({predicate} ...)")
        if ignored:
            raise self.mission_error(
                f"goal {atom} mentions an ignored object (of a type the domain lacks)", atom
            )
        self.check_types(predicate, PREDICATES[predicate], args)
        assert len(names) == _GOAL_ARITY[kind]
        return Goal(kind, names[-1])

    def check_metric(self, section: SList) -> None:
        items = section.items[1:]
        if len(items) != 2 or not isinstance(items[0], Symbol):
            raise self.syntax_error("expected (:metric minimize (total-time))", section)
        direction, expression = items[0], items[1]
        assert isinstance(direction, Symbol)
        if isinstance(expression, SList) and len(expression) == 1:
            fluent = expression.head()
        elif isinstance(expression, Symbol):
            fluent = expression.value
        else:
            fluent = None
        if direction.value != "minimize" or fluent not in _METRIC_FLUENTS:
            raise self.unsupported(
                f"metric {section} is not supported (expected (:metric minimize (total-time)) "
                "or (:metric minimize (total-distance)))",
                section,
            )

    # -- building the mission ---------------------------------------------------

    def fluent(self, function: str, *args: str) -> _Value | None:
        return self.fluents.get((function, args))

    def facts_about(self, predicate: str, name: str, position: int = 0) -> list[_Fact]:
        return [f for f in self.facts[predicate] if f.args[position] == name]

    def build(self, head: SList, comments: _Comments, goals: list[tuple[Goal, SList]]) -> Mission:
        name_symbol = head.items[1]
        assert isinstance(name_symbol, Symbol)
        if not _NAME_RE.fullmatch(name_symbol.text):
            raise self.syntax_error(
                f"problem name {name_symbol.text!r} is not a PDDL name", name_symbol
            )
        waypoints = self.build_waypoints(comments)
        observation_points = self.build_observation_points()
        auvs = self.build_auvs()
        asv = self.build_asv()
        centre = self.build_centre()
        docks = self.build_docks()
        close_to = self.build_close_to(docks)
        can_act = self.build_can_act()
        distance_table = {
            (args[0], args[1]): value.value
            for (function, args), value in self.fluents.items()
            if function == "distance"
        }
        for (a, b), d in distance_table.items():
            if d < 0:
                value_node = self.fluents[("distance", (a, b))].node
                raise self.mission_error(f"(distance {a} {b}) must be >= 0, got {d!r}", value_node)
        if not comments.coordinates:
            coordinates = recover_coordinates([w.name for w in waypoints], distance_table)
            waypoints = [
                Waypoint(w.name, coordinates[w.name][0], coordinates[w.name][1]) for w in waypoints
            ]
        symmetric = self.distances_symmetric(distance_table, [w.name for w in waypoints])
        self.check_goals(goals, observation_points, centre)
        constants = self.build_constants()
        total = self.fluent("total-distance")
        if total is None:
            raise self.missing_fluent(
                "(total-distance)",
                "every navigation, refuel and exploration increases it, so none of them "
                "could be applied; add (= (total-distance) 0)",
            )
        if total.value != 0:
            self.warn(
                f"(total-distance) starts at {total.value!r}, not 0; a mission's "
                "travelled distance starts at 0, the initial value is ignored",
                total.node.line,
                IgnoredInputWarning,
            )
        try:
            mission = Mission(
                name=name_symbol.text,
                waypoints=tuple(waypoints),
                observation_points=tuple(observation_points),
                docks=tuple(DockingPoint(d) for d in docks),
                transmission_centre=centre,
                auvs=tuple(auvs),
                asv=asv,
                goals=tuple(goal for goal, _ in goals),
                constants=constants,
                distance_table=distance_table,
                close_to=close_to,
                can_act=can_act,
                description=comments.description,
                symmetric_distances=symmetric,
            )
        except MissionError as exc:
            raise self.mission_error(exc.message, head) from None
        self.notes.extend(self.deferred)
        return self.restore_derived(mission, comments)

    def distances_symmetric(
        self, table: Mapping[tuple[str, str], float], waypoints: list[str]
    ) -> bool:
        """Whether ``table`` may be mirrored: every leg's reverse and every ``(w, w)`` given.

        When not, the mission keeps PDDL's meaning (``symmetric_distances`` false:
        only the given legs exist), and one-way distances are reported once.
        """
        one_way = sorted(
            ((a, b) for (a, b) in table if a != b and (b, a) not in table),
            key=lambda leg: self.fluents[("distance", leg)].node.line,
        )
        if one_way:
            a, b = one_way[0]
            shown = ", ".join(f"(distance {y} {x})" for x, y in one_way[:3])
            more = f" and {len(one_way) - 3} more" if len(one_way) > 3 else ""
            self.warn(
                f"{len(one_way)} distance(s) are given in one direction only, so under PDDL "
                f"the reverse legs are undefined ({shown}{more} not initialised); cpfleet "
                "plans without those legs",
                self.fluents[("distance", (a, b))].node.line,
                CpfleetWarning,
                deferred=True,
            )
        lacking = [w for w in self.build_docks() if w in waypoints and (w, w) not in table]
        if table and lacking:
            self.warn(
                f"(distance {lacking[0]} {lacking[0]}) is not initialised"
                + (f" (nor for docks {', '.join(lacking[1:])})" if lacking[1:] else "")
                + ", so under PDDL no AUV can refuel from the dock itself; cpfleet plans "
                "without that refuel",
                self.init_node.line if self.init_node is not None else None,
                CpfleetWarning,
                deferred=True,
            )
        return not one_way and all((w, w) in table for w in waypoints)

    def build_waypoints(self, comments: _Comments) -> list[Waypoint]:
        result: list[Waypoint] = []
        names = {obj.symbol.value for obj in self.by_type[_WP]}
        for key, coordinates in comments.coordinates.items():
            if key not in names:
                self.warn(
                    f"cpfleet-coordinates names {key!r}, which is not a waypoint; ignored",
                    coordinates.line,
                    IgnoredInputWarning,
                )
        for obj in self.by_type[_WP]:
            if not comments.coordinates:
                result.append(Waypoint(obj.name, 0.0, 0.0))
                continue
            found = comments.coordinates.get(obj.symbol.value)
            if found is None:
                raise self.syntax_error(
                    f"waypoint {obj.name!r} has no cpfleet-coordinates comment, but other "
                    "waypoints have one (give every waypoint coordinates, or none)",
                    obj.symbol,
                )
            try:
                result.append(Waypoint(obj.name, found.x, found.y, found.depth, found.region))
            except MissionError as exc:
                raise self.mission_error(exc.message, line=found.line) from None
        return result

    def build_observation_points(self) -> list[ObservationPoint]:
        result: list[ObservationPoint] = []
        for obj in self.by_type[_OB]:
            located = self.facts_about("observation_at", obj.name)
            if not located:
                raise self.mission_error(
                    f"observation point {obj.name!r} has no (observation_at {obj.name} WAYPOINT) "
                    "fact",
                    obj.symbol,
                )
            waypoints = {f.args[1] for f in located}
            if len(waypoints) > 1:
                raise self.unsupported(
                    f"observation point {obj.name!r} is at several waypoints "
                    f"({', '.join(sorted(waypoints))}); a mission places it at one",
                    located[1].node,
                )
            image = self.storage_units("ob_image_capture", obj.name)
            sample = self.storage_units("ob_sample_inspection", obj.name)
            result.append(ObservationPoint(obj.name, located[0].args[1], image, sample))
        return result

    def storage_units(self, function: str, name: str) -> int | None:
        value = self.fluent(function, name)
        if value is None or value.value == 0:
            return None
        if value.value < 0 or not value.value.is_integer():
            raise self.mission_error(
                f"({function} {name}) must be a whole number >= 0, got {value.value!r}",
                value.node,
            )
        return int(value.value)

    def required_fact(self, predicate: str, obj: _Object) -> None:
        if not self.facts_about(predicate, obj.name):
            raise self.unsupported(
                f"{obj.type} {obj.name!r} lacks the initial fact ({predicate} {obj.name}); "
                "cpfleet missions start every vehicle available and every AUV undocked",
                obj.symbol,
            )

    def position(self, predicate: str, obj: _Object) -> str:
        facts = self.facts_about(predicate, obj.name)
        if not facts:
            raise self.mission_error(
                f"{obj.type} {obj.name!r} has no ({predicate} {obj.name} WAYPOINT) fact",
                obj.symbol,
            )
        places = {f.args[1] for f in facts}
        if len(places) > 1:
            raise self.mission_error(
                f"{obj.type} {obj.name!r} is at several waypoints ({', '.join(sorted(places))})",
                facts[1].node,
            )
        return facts[0].args[1]

    def vehicle_fields(
        self, obj: _Object, fluents: Mapping[str, str], required: bool
    ) -> dict[str, Any]:
        fields: dict[str, Any] = {}
        for field_name, function in fluents.items():
            value = self.fluent(function, obj.name)
            if value is None:
                if required:
                    raise self.mission_error(
                        f"{obj.type} {obj.name!r} has no ({function} {obj.name}) value",
                        obj.symbol,
                    )
                continue
            number: float | int = value.value
            if field_name in _AUV_INT_FIELDS and value.value.is_integer():
                number = int(value.value)
            fields[field_name] = number
        return fields

    def vehicle_error(
        self, exc: MissionError, obj: _Object, fluents: Mapping[str, str]
    ) -> NoReturn:
        """Re-raise ``exc`` at the line of the fluent that set the offending field."""
        function = fluents.get(exc.field or "")
        value = self.fluent(function, obj.name) if function else None
        if value is not None:
            raise self.mission_error(exc.message, value.node) from None
        raise self.mission_error(exc.message, obj.symbol) from None

    def build_sensors(self) -> dict[str, dict[str, str]]:
        """``{auv: {"camera": sensor, "perception_sensor": sensor}}`` from the sensor facts."""
        owner: dict[str, _Fact] = {}
        for fact in self.facts["rexrov_on_board"]:
            sensor, auv = fact.args
            if sensor in owner and owner[sensor].args[1] != auv:
                raise self.unsupported(
                    f"sensor {sensor!r} is on board two AUVs ({owner[sensor].args[1]!r} and "
                    f"{auv!r}); a mission gives each sensor one AUV",
                    fact.node,
                )
            owner.setdefault(sensor, fact)
        cameras = {f.args[0]: f for f in self.facts["rexrov_camera_free"]}
        perception = {f.args[0]: f for f in self.facts["rexrov_perception_sensor_free"]}
        result: dict[str, dict[str, str]] = {}
        for obj in self.by_type[_SENSOR]:
            sensor = obj.name
            on_board = owner.get(sensor)
            if on_board is None:
                self.warn(
                    f"sensor {sensor!r} is on board no AUV (no rexrov_on_board fact), so no "
                    "action can use it; ignored",
                    obj.symbol.line,
                    IgnoredInputWarning,
                )
                continue
            if sensor in cameras and sensor in perception:
                raise self.unsupported(
                    f"sensor {sensor!r} is both a camera and a perception sensor; a mission "
                    "needs two sensor objects for that",
                    perception[sensor].node,
                )
            if sensor in cameras:
                kind, fact = "camera", cameras[sensor]
            elif sensor in perception:
                kind, fact = "perception_sensor", perception[sensor]
            else:
                self.warn(
                    f"sensor {sensor!r} is neither rexrov_camera_free nor "
                    "rexrov_perception_sensor_free, so no action can use it; ignored",
                    on_board.node.line,
                    IgnoredInputWarning,
                )
                continue
            slots = result.setdefault(on_board.args[1], {})
            if kind in slots:
                raise self.unsupported(
                    f"AUV {on_board.args[1]!r} carries two {kind.replace('_', ' ')}s "
                    f"({slots[kind]!r} and {sensor!r}); a mission gives an AUV at most one",
                    fact.node,
                )
            slots[kind] = sensor
        return result

    def build_auvs(self) -> list[AUV]:
        sensors = self.build_sensors()
        capable = {f.args[0] for f in self.facts["rexrov_capable"]}
        result: list[AUV] = []
        for obj in self.by_type[_ROV]:
            start = self.position("rexrov_at", obj)
            self.required_fact("rexrov_available", obj)
            self.required_fact("rexrov_undocked", obj)
            fields = self.vehicle_fields(obj, _AUV_FLUENTS, required=True)
            try:
                auv = AUV(
                    name=obj.name,
                    start=start,
                    capable=obj.name in capable,
                    camera=sensors.get(obj.name, {}).get("camera"),
                    perception_sensor=sensors.get(obj.name, {}).get("perception_sensor"),
                    **fields,
                )
            except MissionError as exc:
                self.vehicle_error(exc, obj, _AUV_FLUENTS)
            result.append(auv)
        return result

    def build_asv(self) -> ASV | None:
        if not self.by_type[_ASV]:
            return None
        obj = self.by_type[_ASV][0]
        start = self.position("robot_surface_at", obj)
        self.required_fact("robot_surface_available", obj)
        if self.fluent("robot_surface_avg_forward_speed", obj.name) is None:
            raise self.mission_error(
                f"robot-surface {obj.name!r} has no (robot_surface_avg_forward_speed "
                f"{obj.name}) value",
                obj.symbol,
            )
        fields = self.vehicle_fields(obj, _ASV_FLUENTS, required=False)
        try:
            asv = ASV(name=obj.name, start=start, **fields)
        except MissionError as exc:
            self.vehicle_error(exc, obj, _ASV_FLUENTS)
        energy = self.fluent("robot_surface_energy", obj.name)
        if energy is not None and energy.value != asv.energy_capacity:
            self.warn(
                f"(robot_surface_energy {obj.name}) = {energy.value!r} differs from the "
                "capacity; no action uses the surface vehicle's energy, the value is ignored",
                energy.node.line,
                IgnoredInputWarning,
            )
        return asv

    def build_centre(self) -> TransmissionCentre | None:
        centres = self.facts["control_centre_at"]
        places = list(dict.fromkeys(f.args[0] for f in centres))
        if len(places) > 1:
            raise self.unsupported(
                f"several transmission centres ({', '.join(places)}); a mission has one",
                centres[[f.args[0] for f in centres].index(places[1])].node,
            )
        free = {f.args[0]: f for f in self.facts["channel_free"]}
        for wp, fact in free.items():
            if wp not in places:
                self.warn(
                    f"(channel_free {wp}) is not at the transmission centre, so no action "
                    "can use it; ignored",
                    fact.node.line,
                    IgnoredInputWarning,
                )
        if not places:
            return None
        if places[0] not in free:
            raise self.unsupported(
                f"the transmission centre {places[0]!r} lacks (channel_free {places[0]}); "
                "cpfleet missions start with the channel free",
                centres[0].node,
            )
        return TransmissionCentre(places[0])

    def build_docks(self) -> list[str]:
        marked = sorted(
            (f for marker in _DOCK_MARKERS for f in self.facts[marker]),
            key=lambda f: (f.node.line, f.node.column),
        )
        docks = [f.args[0] for f in marked]
        docks += [f.args[1] for f in self.facts["close_to"]]
        return list(dict.fromkeys(docks))

    def build_close_to(self, docks: list[str]) -> dict[str, str] | None:
        facts = self.facts["close_to"]
        if not facts:
            return {} if docks else None
        table: dict[str, _Fact] = {}
        for fact in facts:
            wp, dock = fact.args
            if wp in table and table[wp].args[1] != dock:
                raise self.unsupported(
                    f"waypoint {wp!r} is close_to two docks ({table[wp].args[1]!r} and "
                    f"{dock!r}); a mission refuels each waypoint at one dock",
                    fact.node,
                )
            table.setdefault(wp, fact)
        return {wp: fact.args[1] for wp, fact in table.items()}

    def build_can_act(self) -> dict[str, frozenset[str]]:
        """``{auv: waypoints}``; without any fact no AUV may act anywhere, as in PDDL."""
        facts = self.facts["rexrov_can_act"]
        if not facts and self.by_type[_ROV]:
            self.warn(
                "no (rexrov_can_act AUV WAYPOINT) fact: under PDDL no AUV may navigate "
                "or act anywhere",
                self.init_node.line if self.init_node is not None else None,
                CpfleetWarning,
                deferred=True,
            )
        table: dict[str, set[str]] = {obj.name: set() for obj in self.by_type[_ROV]}
        for fact in facts:
            table[fact.args[0]].add(fact.args[1])
        return {auv: frozenset(wps) for auv, wps in table.items()}

    def build_constants(self) -> DomainConstants:
        """The domain constants; a missing one is an error or a warned default (module doc)."""
        fields: dict[str, float] = {}
        for field_name, function in _CONSTANT_FLUENTS.items():
            value = self.fluent(function)
            if value is not None:
                fields[field_name] = value.value
        if "circle_perimeter" not in fields:
            raise self.missing_fluent(
                "(circle-perimeter)",
                "rexrov_explore_ob reads it, so no observation point could be explored; "
                f"add (= (circle-perimeter) {DomainConstants().circle_perimeter!r}) "
                "(the published value)",
            )
        missing = [f for f, function in CONSTANT_FUNCTIONS.items() if f not in fields]
        if missing and self.domain_name == DOMAIN_NAMES["cpfleet"]:
            first = CONSTANT_FUNCTIONS[missing[0]]
            others = ", ".join(f"({CONSTANT_FUNCTIONS[f]})" for f in missing[1:])
            raise self.missing_fluent(
                f"({first})",
                f"the actions of domain {DOMAIN_NAMES['cpfleet']} read it, so they could "
                f"never be applied; add e.g. (= ({first}) "
                f"{getattr(DomainConstants(), missing[0])!r}), the published value"
                + (f" (also missing: {others})" if others else ""),
            )
        if missing and self.domain_name != DOMAIN_NAMES["icaps2019"]:
            self.warn(
                "domain constants not initialised, using the published values: "
                + ", ".join(f"({CONSTANT_FUNCTIONS[f]})" for f in missing)
                + f" (a plan is still checked against this file, which domain "
                f"{DOMAIN_NAMES['cpfleet']} needs them in)",
                self.init_node.line if self.init_node is not None else None,
                CpfleetWarning,
                deferred=True,
            )
        try:
            return DomainConstants(**fields)
        except MissionError as exc:
            value = self.fluent(_CONSTANT_FLUENTS.get(exc.field or "", ""))
            raise self.mission_error(exc.message, value.node if value else None) from None

    def check_goals(
        self,
        goals: list[tuple[Goal, SList]],
        observation_points: list[ObservationPoint],
        centre: TransmissionCentre | None,
    ) -> None:
        located = {o.name: o.waypoint for o in observation_points}
        for goal, atom in goals:
            if goal.kind is GoalKind.DATA:
                if centre is None or goal.target != centre.waypoint:
                    where = f"{centre.waypoint!r}" if centre else "none (no control_centre_at)"
                    raise self.mission_error(
                        f"goal {atom} must name the transmission centre; it is {where}", atom
                    )
                continue
            wp_node = atom.items[1]
            assert isinstance(wp_node, Symbol)
            wp = self.objects[wp_node.value].name
            if located[goal.target] != wp:
                raise self.mission_error(
                    f"goal {atom} names waypoint {wp!r}, but observation point "
                    f"{goal.target!r} is at {located[goal.target]!r}",
                    atom,
                )

    def restore_derived(self, mission: Mission, comments: _Comments) -> Mission:
        """Turn fact families the writer derived from defaults back into ``None``."""
        if "distance" in comments.derived and comments.coordinates:
            candidate = mission.replace(distance_table=None, symmetric_distances=True)
            table = mission.distance_table or {}
            names = mission.waypoint_names
            pairs = {(a, b) for a in names for b in names}  # (w, w) included
            try:
                derived = pairs <= table.keys() and all(
                    d == candidate.distance(a, b) for (a, b), d in table.items()
                )
            except OverflowError:  # coordinates too large for Euclidean distances
                derived = False
            if derived:
                mission = candidate
        if "close_to" in comments.derived and mission.docks:
            candidate = mission.replace(close_to=None)
            if candidate.refuel_allocation() == dict(mission.close_to or {}):
                mission = candidate
        if "rexrov_can_act" in comments.derived and mission.can_act is not None:
            every = frozenset(mission.waypoint_names)
            if all(mission.can_act.get(a.name) == every for a in mission.auvs):
                mission = mission.replace(can_act=None)
        return mission
