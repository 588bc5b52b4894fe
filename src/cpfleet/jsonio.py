"""Mission JSON: read and write a :class:`~cpfleet.mission.Mission` as a JSON document.

The document is one object::

    {
      "schema": "cpfleet-mission",
      "schema_version": 1,
      "name": "problem_1",
      "description": "...",
      "constants": {"circle_perimeter": 50.24, ...},
      "waypoints": [{"name": "wp0", "x": 0.0, "y": 0.0}, ...],
      "observation_points": [{"name": "ob_1", "waypoint": "wp10", ...}, ...],
      "docks": [{"waypoint": "wp6"}, ...],
      "transmission_centre": {"waypoint": "wp9"},
      "auvs": [{"name": "rexrov1", "start": "wp1", "speed": 0.33, ...}, ...],
      "asv": {"name": "wamv1", "start": "wp0", ...},
      "goals": [{"kind": "explore", "target": "ob_1"}, ...],
      "distance_table": [["wp0", "wp1", 10.3349], ...],
      "symmetric_distances": true,
      "close_to": {"wp20": "wp11", ...},
      "can_act": {"rexrov1": ["wp11", "wp21"], ...}
    }

The keys of each record are the fields of the matching dataclass of
:mod:`cpfleet.mission`.  A key may be left out exactly when the field has a
default (``constants`` as a whole may be left out too); the writer leaves out
the fields whose value is ``None`` and whose default is ``None``
(``distance_table``, ``close_to``, ``can_act``, a waypoint's ``depth`` and
``region``, a missing sensor), and ``symmetric_distances`` when it is
``true`` (its default: a leg missing from the table takes the reverse leg's
distance; ``false`` keeps PDDL's meaning, where a missing leg cannot be
travelled).  ``transmission_centre`` and ``asv`` are always
written, ``null`` when the mission has none.

Reading is strict: an unknown key, a duplicate key, a duplicate table entry
or a value of the wrong JSON type is an error, never dropped.  Errors name the
dotted path of the offending field (``auvs[1].speed``) and, when the document
came from text, the line and column in it.  Structural problems raise
:class:`MissionFormatError`; invalid values and references raise
:class:`~cpfleet.exceptions.MissionError`.  A number outside cpfleet's
supported range (a coordinate beyond ``MAX_COORDINATE``, a speed outside
``[MIN_SPEED, MAX_SPEED]``, ...: the value ranges of :mod:`cpfleet.mission`)
is an invalid value, reported with its path and line like any other.
"""

from __future__ import annotations

import dataclasses
import json
import math
import re
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any, TypeVar

from cpfleet.exceptions import CpfleetInputError, MissionError, MissionFormatError
from cpfleet.mission import (
    ASV,
    AUV,
    MAX_DISTANCE,
    DockingPoint,
    DomainConstants,
    Goal,
    GoalKind,
    Mission,
    ObservationPoint,
    TransmissionCentre,
    Waypoint,
)

__all__ = [
    "SCHEMA",
    "SCHEMA_VERSION",
    "MissionFormatError",
    "mission_from_dict",
    "mission_from_json",
    "mission_to_dict",
    "mission_to_json",
    "read_mission",
    "write_mission",
]

#: Value of the top-level ``"schema"`` key.
SCHEMA = "cpfleet-mission"

#: The document version this module reads and writes.
SCHEMA_VERSION = 1

_Path = tuple[str | int, ...]
_Record = TypeVar("_Record")

_TOP_KEYS = (
    "schema",
    "schema_version",
    "name",
    "description",
    "constants",
    "waypoints",
    "observation_points",
    "docks",
    "transmission_centre",
    "auvs",
    "asv",
    "goals",
    "distance_table",
    "symmetric_distances",
    "close_to",
    "can_act",
)
_TOP_REQUIRED = frozenset(
    {
        "schema",
        "schema_version",
        "name",
        "waypoints",
        "observation_points",
        "docks",
        "transmission_centre",
        "auvs",
        "asv",
        "goals",
    }
)


# ---------------------------------------------------------------------------
# Writing
# ---------------------------------------------------------------------------


def _record_to_dict(record: Any) -> dict[str, Any]:
    out: dict[str, Any] = {}
    for f in dataclasses.fields(record):
        value = getattr(record, f.name)
        if value is None and f.default is None:
            continue
        out[f.name] = value.value if isinstance(value, GoalKind) else value
    return out


def mission_to_dict(mission: Mission) -> dict[str, Any]:
    """The JSON-ready dictionary of ``mission`` (see the module docstring for its keys)."""
    data: dict[str, Any] = {
        "schema": SCHEMA,
        "schema_version": SCHEMA_VERSION,
        "name": mission.name,
        "description": mission.description,
        "constants": _record_to_dict(mission.constants),
        "waypoints": [_record_to_dict(w) for w in mission.waypoints],
        "observation_points": [_record_to_dict(o) for o in mission.observation_points],
        "docks": [_record_to_dict(d) for d in mission.docks],
        "transmission_centre": (
            None
            if mission.transmission_centre is None
            else _record_to_dict(mission.transmission_centre)
        ),
        "auvs": [_record_to_dict(a) for a in mission.auvs],
        "asv": None if mission.asv is None else _record_to_dict(mission.asv),
        "goals": [_record_to_dict(g) for g in mission.goals],
    }
    if mission.distance_table is not None:
        data["distance_table"] = [[a, b, d] for (a, b), d in mission.distance_table.items()]
    if not mission.symmetric_distances:
        data["symmetric_distances"] = False
    if mission.close_to is not None:
        data["close_to"] = dict(mission.close_to)
    if mission.can_act is not None:
        data["can_act"] = {auv: sorted(wps) for auv, wps in mission.can_act.items()}
    return data


def _compact(value: Any) -> str:
    return json.dumps(value, separators=(", ", ": "), allow_nan=False)


def mission_to_json(mission: Mission) -> str:
    """``mission`` as JSON text: one top-level key, list item or mapping entry per line.

    The text is deterministic, so a mission written twice gives the same file.
    """
    lines = ["{"]
    items = list(mission_to_dict(mission).items())
    for i, (key, value) in enumerate(items):
        comma = "," if i < len(items) - 1 else ""
        head = f"  {json.dumps(key)}: "
        if isinstance(value, list) and value:
            lines.append(head + "[")
            lines.extend(
                f"    {_compact(item)}{',' if j < len(value) - 1 else ''}"
                for j, item in enumerate(value)
            )
            lines.append(f"  ]{comma}")
        elif isinstance(value, dict) and value:
            lines.append(head + "{")
            entries = list(value.items())
            lines.extend(
                f"    {json.dumps(k)}: {_compact(v)}{',' if j < len(entries) - 1 else ''}"
                for j, (k, v) in enumerate(entries)
            )
            lines.append(f"  }}{comma}")
        else:
            lines.append(f"{head}{_compact(value)}{comma}")
    lines.append("}")
    return "\n".join(lines) + "\n"


def write_mission(mission: Mission, path: str | Path) -> None:
    """Write ``mission`` as JSON to ``path`` (UTF-8, atomically: see :mod:`cpfleet.files`)."""
    from cpfleet.files import write_text_atomic

    write_text_atomic(path, mission_to_json(mission))


# ---------------------------------------------------------------------------
# Reading
# ---------------------------------------------------------------------------


class _Object(dict[str, Any]):
    """A JSON object as read, remembering the keys that occurred more than once."""

    duplicates: tuple[str, ...] = ()


def _object_pairs(pairs: list[tuple[str, Any]]) -> dict[str, Any]:
    obj = _Object()
    duplicates = []
    for key, value in pairs:
        if key in obj:
            duplicates.append(key)
        obj[key] = value
    if duplicates:
        obj.duplicates = tuple(duplicates)
    return obj


def mission_from_json(text: str, source: str = "<string>") -> Mission:
    """Read a mission from JSON ``text``.

    Parameters
    ----------
    text
        The JSON document.
    source
        What the text is (a file name), quoted in error messages.

    Raises
    ------
    MissionFormatError
        On bad JSON syntax (with line and column) or a malformed document.
    MissionError
        On an invalid value or reference.
    """
    try:
        data = json.loads(text, object_pairs_hook=_object_pairs)
    except json.JSONDecodeError as exc:
        raise MissionFormatError(
            f"invalid JSON: {exc.msg}", source=source, line=exc.lineno, column=exc.colno
        ) from None
    except RecursionError:
        raise MissionFormatError("invalid JSON: nested too deeply", source=source) from None
    except ValueError as exc:  # e.g. an integer literal with too many digits
        raise MissionFormatError(f"invalid JSON: {exc}", source=source) from None
    return _Decoder(source, text).mission(data)


def mission_from_dict(data: Mapping[str, Any], source: str = "<dict>") -> Mission:
    """Build a mission from a dictionary as :func:`mission_to_dict` returns it.

    Raises
    ------
    MissionFormatError, MissionError
        As :func:`mission_from_json` (without line numbers).
    """
    return _Decoder(source, None).mission(data)


def read_mission(path: str | Path) -> Mission:
    """Read a mission JSON file.

    Raises
    ------
    FileNotFoundError
        When ``path`` does not exist.
    MissionFormatError, MissionError
        As :func:`mission_from_json`, naming the file.
    """
    raw = Path(path).read_bytes()
    try:
        text = raw.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        raise MissionFormatError(
            f"not UTF-8 text (bad byte at offset {exc.start})", source=str(path)
        ) from None
    return mission_from_json(text, source=str(path))


_KEY_RE = re.compile(r"^[A-Za-z_][A-Za-z0-9_\-]*$")


def _render_path(path: _Path) -> str:
    out = ""
    for step in path:
        if isinstance(step, int):
            out += f"[{step}]"
        elif _KEY_RE.match(step):
            out += f".{step}" if out else step
        else:
            out += f"[{json.dumps(step)}]"
    return out


_WHITESPACE = " \t\n\r"


def _skip_ws(text: str, i: int) -> int:
    while i < len(text) and text[i] in _WHITESPACE:
        i += 1
    return i


def _locate(text: str, path: _Path) -> tuple[int, int] | None:
    """Line and column of the value at ``path`` in the valid JSON ``text``.

    When the path does not exist in full, the position of its longest existing
    prefix; ``None`` when not even the top-level value can be found.
    """
    decoder = json.JSONDecoder()
    i = _skip_ws(text, 0)
    if i >= len(text):
        return None
    for step in path:
        found = None
        if text[i] == "{" and isinstance(step, str):
            j = _skip_ws(text, i + 1)
            while j < len(text) and text[j] == '"':
                key, j = decoder.raw_decode(text, j)
                j = _skip_ws(text, _skip_ws(text, j) + 1)  # the colon
                if key == step:
                    found = j
                    break
                _, j = decoder.raw_decode(text, j)
                j = _skip_ws(text, j)
                if j < len(text) and text[j] == ",":
                    j = _skip_ws(text, j + 1)
        elif text[i] == "[" and isinstance(step, int):
            j = _skip_ws(text, i + 1)
            index = 0
            while j < len(text) and text[j] != "]":
                if index == step:
                    found = j
                    break
                _, j = decoder.raw_decode(text, j)
                j = _skip_ws(text, j)
                if j < len(text) and text[j] == ",":
                    j = _skip_ws(text, j + 1)
                index += 1
        if found is None:
            break
        i = found
    line = text.count("\n", 0, i) + 1
    column = i - (text.rfind("\n", 0, i) + 1) + 1
    return line, column


def _json_type(value: object) -> str:
    if value is None:
        return "null"
    if isinstance(value, bool):
        return "a boolean"
    if isinstance(value, int | float):
        return "a number"
    if isinstance(value, str):
        return "a string"
    if isinstance(value, Mapping):
        return "an object"
    if isinstance(value, list | tuple):
        return "an array"
    return type(value).__name__


def _describe(value: object) -> str:
    """``a string ("fast")``: the JSON type of ``value`` and, for a scalar, the value."""
    if value is None or isinstance(value, Mapping | list | tuple):
        return _json_type(value)
    if isinstance(value, str | bool) or (isinstance(value, int | float) and math.isfinite(value)):
        shown = json.dumps(value)
    else:
        shown = repr(value)
    return f"{_json_type(value)} ({shown})"


_GOAL_KINDS = ", ".join(k.value for k in GoalKind)


class _Decoder:
    """Turns decoded JSON into a Mission, raising errors that name path and line."""

    def __init__(self, source: str, text: str | None) -> None:
        self.source = source
        self.text = text

    # -- errors ----------------------------------------------------------

    def error(
        self, message: str, path: _Path, cls: type[CpfleetInputError] = MissionFormatError
    ) -> CpfleetInputError:
        line = column = None
        if self.text is not None and path:
            position = _locate(self.text, path)
            if position is not None:
                line, column = position
        return cls(
            message,
            source=self.source,
            line=line,
            column=column,
            field=_render_path(path) or None,
        )

    def wrap(self, exc: MissionError, path: _Path) -> CpfleetInputError:
        """``exc`` (from a dataclass) re-raised with the field path, line and source."""
        full = path
        if exc.field:
            full = path + _parse_field(exc.field)
        return self.error(exc.message, full, type(exc))

    # -- JSON types ------------------------------------------------------

    def obj(
        self, value: object, path: _Path, keys: Sequence[str], required: frozenset[str]
    ) -> Mapping[str, Any]:
        if not isinstance(value, Mapping):
            raise self.error(f"must be an object, got {_describe(value)}", path)
        if isinstance(value, _Object) and value.duplicates:
            key = value.duplicates[0]
            raise self.error(f"key {key!r} is given more than once", (*path, key))
        for key in value:
            if key not in keys:
                raise self.error(
                    f"unknown key {key!r} (expected one of: {', '.join(keys)})", (*path, key)
                )
        for key in keys:
            if key in required and key not in value:
                raise self.error(f"missing key {key!r}", (*path, key))
        return value

    def array(self, value: object, path: _Path) -> list[Any]:
        if not isinstance(value, list | tuple):
            raise self.error(f"must be an array, got {_describe(value)}", path)
        return list(value)

    def string(self, value: object, path: _Path) -> str:
        if not isinstance(value, str):
            raise self.error(f"must be a string, got {_describe(value)}", path)
        return value

    def number(self, value: object, path: _Path) -> float:
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise self.error(f"must be a number, got {_describe(value)}", path)
        try:
            result = float(value)
        except OverflowError:
            raise self.error("number is too large", path) from None
        if not math.isfinite(result):
            raise self.error(f"must be a finite number, got {value!r}", path, MissionError)
        return result

    def integer(self, value: object, path: _Path) -> int:
        if isinstance(value, bool) or not isinstance(value, int):
            raise self.error(f"must be an integer, got {_describe(value)}", path)
        return value

    def boolean(self, value: object, path: _Path) -> bool:
        if not isinstance(value, bool):
            raise self.error(f"must be true or false, got {_describe(value)}", path)
        return value

    def goal_kind(self, value: object, path: _Path) -> GoalKind:
        text = self.string(value, path)
        try:
            return GoalKind(text)
        except ValueError:
            raise self.error(
                f"must be one of {_GOAL_KINDS}, got {text!r}", path, MissionError
            ) from None

    # -- records ---------------------------------------------------------

    def record(self, cls: type[_Record], value: object, path: _Path) -> _Record:
        """A dataclass of :mod:`cpfleet.mission` from its JSON object."""
        spec = _RECORD_SPECS[cls]
        obj = self.obj(value, path, spec.keys, spec.required)
        kwargs: dict[str, Any] = {}
        for key, item in obj.items():
            convert, optional = spec.converters[key]
            if item is None and optional:
                kwargs[key] = None
            else:
                kwargs[key] = convert(self, item, (*path, key))
        try:
            return cls(**kwargs)
        except MissionError as exc:
            raise self.wrap(exc, path) from None

    def records(self, cls: type[_Record], value: object, path: _Path) -> list[_Record]:
        return [
            self.record(cls, item, (*path, i)) for i, item in enumerate(self.array(value, path))
        ]

    # -- the mission -----------------------------------------------------

    def mission(self, data: object) -> Mission:
        if not isinstance(data, Mapping):
            raise self.error(f"a mission must be a JSON object, got {_describe(data)}", ())
        if "schema" not in data:
            raise self.error(f"missing key 'schema' (expected {SCHEMA!r})", ("schema",))
        if data["schema"] != SCHEMA:
            raise self.error(
                f"not a cpfleet mission: schema must be {SCHEMA!r}, "
                f"got {_describe(data['schema'])}",
                ("schema",),
            )
        if "schema_version" not in data:
            raise self.error("missing key 'schema_version'", ("schema_version",))
        version = self.integer(data["schema_version"], ("schema_version",))
        if version > SCHEMA_VERSION:
            raise self.error(
                f"schema_version {version} is newer than this cpfleet reads "
                f"(version {SCHEMA_VERSION}); upgrade cpfleet",
                ("schema_version",),
            )
        if version != SCHEMA_VERSION:
            raise self.error(
                f"unknown schema_version {version} (supported: {SCHEMA_VERSION})",
                ("schema_version",),
            )
        top = self.obj(data, (), _TOP_KEYS, _TOP_REQUIRED)

        name = self.string(top["name"], ("name",))
        description = self.string(top.get("description", ""), ("description",))
        constants = (
            self.record(DomainConstants, top["constants"], ("constants",))
            if "constants" in top
            else DomainConstants()
        )
        waypoints = self.records(Waypoint, top["waypoints"], ("waypoints",))
        observation_points = self.records(
            ObservationPoint, top["observation_points"], ("observation_points",)
        )
        docks = self.records(DockingPoint, top["docks"], ("docks",))
        tc_value = top["transmission_centre"]
        transmission_centre = (
            None
            if tc_value is None
            else self.record(TransmissionCentre, tc_value, ("transmission_centre",))
        )
        auvs = self.records(AUV, top["auvs"], ("auvs",))
        asv = None if top["asv"] is None else self.record(ASV, top["asv"], ("asv",))
        goals = self.records(Goal, top["goals"], ("goals",))

        self.unique_objects(waypoints, observation_points, auvs, asv)
        wp_names = {w.name for w in waypoints}
        for i, ob in enumerate(observation_points):
            self.need_waypoint(ob.waypoint, wp_names, ("observation_points", i, "waypoint"))
        for i, dock in enumerate(docks):
            self.need_waypoint(dock.waypoint, wp_names, ("docks", i, "waypoint"))
        self.unique_names("docking point", [d.waypoint for d in docks], "docks", "waypoint")
        if transmission_centre is not None:
            self.need_waypoint(
                transmission_centre.waypoint, wp_names, ("transmission_centre", "waypoint")
            )
        for i, auv in enumerate(auvs):
            self.need_waypoint(auv.start, wp_names, ("auvs", i, "start"))
        if asv is not None:
            self.need_waypoint(asv.start, wp_names, ("asv", "start"))

        distance_table = self.distance_table(top.get("distance_table"), wp_names)
        symmetric = True
        if "symmetric_distances" in top:
            symmetric = self.boolean(top["symmetric_distances"], ("symmetric_distances",))
        close_to = self.close_to(top.get("close_to"), wp_names, {d.waypoint for d in docks})
        can_act = self.can_act(top.get("can_act"), wp_names, {a.name for a in auvs})
        try:
            return Mission(
                name=name,
                waypoints=tuple(waypoints),
                observation_points=tuple(observation_points),
                docks=tuple(docks),
                transmission_centre=transmission_centre,
                auvs=tuple(auvs),
                asv=asv,
                goals=tuple(goals),
                constants=constants,
                distance_table=distance_table,
                symmetric_distances=symmetric,
                close_to=close_to,
                can_act=can_act,
                description=description,
            )
        except MissionError as exc:
            raise self.wrap(exc, ()) from None

    def unique_names(
        self, kind: str, names: list[str], list_key: str, field: str = "name"
    ) -> set[str]:
        seen: dict[str, int] = {}
        for i, name in enumerate(names):
            if name in seen:
                raise self.error(
                    f"duplicate {kind} {name!r} (also {list_key}[{seen[name]}])",
                    (list_key, i, field),
                    MissionError,
                )
            seen[name] = i
        return set(seen)

    def unique_objects(
        self,
        waypoints: list[Waypoint],
        observation_points: list[ObservationPoint],
        auvs: list[AUV],
        asv: ASV | None,
    ) -> None:
        """Every PDDL object name (waypoint, point, vehicle, sensor) is used once."""
        owners: dict[str, _Path] = {}
        named: list[tuple[str, _Path]] = [
            (w.name, ("waypoints", i, "name")) for i, w in enumerate(waypoints)
        ]
        named += [
            (o.name, ("observation_points", i, "name")) for i, o in enumerate(observation_points)
        ]
        for i, auv in enumerate(auvs):
            named.append((auv.name, ("auvs", i, "name")))
            named += [(s, ("auvs", i, f)) for f, s in _sensor_fields(auv)]
        if asv is not None:
            named.append((asv.name, ("asv", "name")))
        for name, path in named:
            if name in owners:
                raise self.error(
                    f"name {name!r} is already used by {_render_path(owners[name])}",
                    path,
                    MissionError,
                )
            owners[name] = path

    def need_waypoint(self, name: str, waypoints: set[str], path: _Path) -> None:
        if name not in waypoints:
            raise self.error(f"unknown waypoint {name!r}", path, MissionError)

    def distance_table(
        self, value: object, waypoints: set[str]
    ) -> dict[tuple[str, str], float] | None:
        if value is None:
            return None
        path: _Path = ("distance_table",)
        table: dict[tuple[str, str], float] = {}
        for i, entry in enumerate(self.array(value, path)):
            here = (*path, i)
            if not isinstance(entry, list | tuple) or len(entry) != 3:
                raise self.error(
                    f"must be an array [from, to, distance], got {_describe(entry)}"
                    + (f" of length {len(entry)}" if isinstance(entry, list | tuple) else ""),
                    here,
                )
            a = self.string(entry[0], (*here, 0))
            b = self.string(entry[1], (*here, 1))
            d = self.number(entry[2], (*here, 2))
            self.need_waypoint(a, waypoints, (*here, 0))
            self.need_waypoint(b, waypoints, (*here, 1))
            if d < 0:
                raise self.error(
                    f"distance must be >= 0, got {entry[2]!r}", (*here, 2), MissionError
                )
            if d > MAX_DISTANCE:
                raise self.error(
                    f"distance must be <= {MAX_DISTANCE:,.0f} m (cpfleet's supported range), "
                    f"got {entry[2]!r}",
                    (*here, 2),
                    MissionError,
                )
            if (a, b) in table:
                raise self.error(f"distance {a} -> {b} is given more than once", here, MissionError)
            table[(a, b)] = d
        return table

    def close_to(
        self, value: object, waypoints: set[str], docks: set[str]
    ) -> dict[str, str] | None:
        if value is None:
            return None
        path: _Path = ("close_to",)
        obj = self.obj(value, path, tuple(value) if isinstance(value, Mapping) else (), frozenset())
        result: dict[str, str] = {}
        for wp, dock in obj.items():
            here = (*path, wp)
            self.need_waypoint(wp, waypoints, here)
            name = self.string(dock, here)
            if name not in docks:
                raise self.error(f"{name!r} is not a docking point", here, MissionError)
            result[wp] = name
        return result

    def can_act(
        self, value: object, waypoints: set[str], auvs: set[str]
    ) -> dict[str, frozenset[str]] | None:
        if value is None:
            return None
        path: _Path = ("can_act",)
        obj = self.obj(value, path, tuple(value) if isinstance(value, Mapping) else (), frozenset())
        result: dict[str, frozenset[str]] = {}
        for auv, wps in obj.items():
            here = (*path, auv)
            if auv not in auvs:
                raise self.error(f"unknown AUV {auv!r}", here, MissionError)
            names: set[str] = set()
            for j, item in enumerate(self.array(wps, here)):
                wp = self.string(item, (*here, j))
                self.need_waypoint(wp, waypoints, (*here, j))
                if wp in names:
                    raise self.error(f"waypoint {wp!r} is listed twice", (*here, j), MissionError)
                names.add(wp)
            result[auv] = frozenset(names)
        return result


def _sensor_fields(auv: AUV) -> list[tuple[str, str]]:
    return [(f, s) for f in ("camera", "perception_sensor") if (s := getattr(auv, f)) is not None]


_FIELD_STEP_RE = re.compile(r"([^.\[\]]+)|\[(\d+)\]")


def _parse_field(field: str) -> _Path:
    """``"goals[3].target"`` -> ``("goals", 3, "target")``."""
    steps: list[str | int] = []
    for name, index in _FIELD_STEP_RE.findall(field):
        steps.append(int(index) if index else name)
    return tuple(steps)


# -- record specifications: derived from the dataclass fields ----------------

_Converter = Callable[[_Decoder, Any, _Path], Any]

_CONVERTERS: dict[str, tuple[_Converter, bool]] = {
    "str": (_Decoder.string, False),
    "float": (_Decoder.number, False),
    "int": (_Decoder.integer, False),
    "bool": (_Decoder.boolean, False),
    "GoalKind": (_Decoder.goal_kind, False),
    "str | None": (_Decoder.string, True),
    "float | None": (_Decoder.number, True),
    "int | None": (_Decoder.integer, True),
}


@dataclasses.dataclass(frozen=True)
class _RecordSpec:
    keys: tuple[str, ...]
    required: frozenset[str]
    converters: Mapping[str, tuple[_Converter, bool]]


def _record_spec(cls: type) -> _RecordSpec:
    keys = []
    required = set()
    converters = {}
    for f in dataclasses.fields(cls):
        annotation = f.type if isinstance(f.type, str) else getattr(f.type, "__name__", "")
        if annotation not in _CONVERTERS:
            raise TypeError(f"jsonio cannot convert {cls.__name__}.{f.name}: {annotation}")
        keys.append(f.name)
        converters[f.name] = _CONVERTERS[annotation]
        if f.default is dataclasses.MISSING and f.default_factory is dataclasses.MISSING:
            required.add(f.name)
    return _RecordSpec(tuple(keys), frozenset(required), converters)


_RECORD_SPECS: dict[type, _RecordSpec] = {
    cls: _record_spec(cls)
    for cls in (
        Waypoint,
        ObservationPoint,
        DockingPoint,
        TransmissionCentre,
        AUV,
        ASV,
        Goal,
        DomainConstants,
    )
}
