"""Sea currents for planning: a current field, and the mission as the current makes it.

Current fields
--------------
A :class:`CurrentField` is the forecast current ``c(x, y) = (u, v)`` in m/s
over the mission's plane (its coordinates, in metres), given on a rectilinear
grid of nodes ``x_0 < ... < x_{m-1}`` by ``y_0 < ... < y_{n-1}`` and
interpolated bilinearly: inside the cell ``[x_i, x_{i+1}] x [y_j, y_{j+1}]``
with ``s = (x - x_i) / (x_{i+1} - x_i)`` and ``t = (y - y_j) / (y_{j+1} - y_j)``

.. math::

    c(x, y) = (1-s)(1-t)\\,c_{ij} + s(1-t)\\,c_{i+1,j} + (1-s)\\,t\\,c_{i,j+1}
              + s\\,t\\,c_{i+1,j+1}.

Outside the grid the nearest edge value holds (each coordinate is clamped to
the grid); a grid of one column (row) is constant along x (y), and
:meth:`CurrentField.uniform` is the one-node grid.

File formats (:meth:`CurrentField.from_file`), one grid node per record, every
combination of the distinct ``x`` and ``y`` values exactly once:

* CSV (``.csv``): a header naming the columns ``x,y,u,v`` (in any order),
  then one node per line; blank lines and lines starting with ``#`` are
  skipped::

      # x,y in the mission's metres; u,v in m/s
      x,y,u,v
      0,0,0.15,0.10
      500,0,0.20,0.10
      0,500,0.10,0.05
      500,500,0.15,0.05

* JSON (``.json``): ``{"points": [{"x": 0, "y": 0, "u": 0.15, "v": 0.1}, ...]}``
  (or the list alone); each point may also be the array ``[x, y, u, v]``.

A malformed file raises :class:`~cpfleet.exceptions.CpfleetInputError`
naming the file, the line (CSV, JSON syntax) or the point, and the field.

The current-aware mission
-------------------------
:func:`current_aware_mission` turns a mission into the mission the current
makes of it.  A vehicle of water speed ``s`` that holds the straight track
``a -> b`` (direction ``u``) has the ground speed ``g = c . u + sqrt(s^2 -
|c|^2 + (c . u)^2)`` (:func:`cpfleet.simulator.kinematics.ground_speeds`, the
relation the simulator moves vehicles with) and flies ``s / g`` metres of water
per metre of ground, so the leg of ground length ``d`` costs the time and
energy of its *water distance*

.. math::

    d_w(a, b) = d \\cdot \\frac{1}{K} \\sum_{k=1}^{K} \\frac{s}{g(p_k)},
    \\qquad p_k = a + \\frac{k - 1/2}{K}(b - a),

the midpoint rule over ``K`` pieces of the leg
(:data:`~cpfleet.simulator.kinematics.LEG_SAMPLES`, as the simulator moves a
leg in a field; in a uniform current every term is the same:
``d_w = d s / g``).  It depends on the
direction: ``d_w(a, b) != d_w(b, a)``.  A leg on which some piece has no
positive ground speed (the cross current at least the water speed, or a head
current at least the speed) is no leg: the mission has no distance for it, so
no plan uses it.

One ``distance`` fluent serves every vehicle (the AUVs and the ASV, each
with its own speed), in cpfleet's domain as in the published one.  Each leg's
distance is the **largest** water distance over the AUVs' speeds, and at
least the ASV's water distance divided by ``time_addition_factor``
(``tau``), rounded *up* to :data:`~cpfleet.mission.DISTANCE_DECIMALS`
decimals:

.. math::

    D(a, b) = \\max\\Big(\\max_{auv} d_w^{auv}(a, b),\\; d_w^{asv}(a, b) / \\tau\\Big).

So no AUV's energy (``D * rate``) or time (``D / s * tau``) is ever
under-estimated (the AUV with the largest ratio ``s / g`` on the leg gets its
exact figure, the others a safe over-estimate), and the ASV, which spends no
energy in the domain, is planned at least its travel time ``d / g``
(``D / s_asv * tau >= d / g_asv``).  A leg any vehicle cannot make is no leg.
The exploration circle is treated alike: ``circle-perimeter`` becomes the
largest, over the AUVs' speeds and the explored observation points, of the
water length of the circle, ``P / N sum_k s / g(theta_k)`` over ``N``
(:data:`CIRCLE_SAMPLES`) headings.  The waypoints keep their coordinates
(plots, the simulator's geometry), the refuelling allocation is the nearest
dock by water distance unless the mission fixes ``close_to``, and the mission
reads its table with PDDL's semantics (``symmetric_distances`` false).

A plan made for the current-aware mission is valid for it (its PDDL problem
carries the direction-dependent distances) and is executed with the original
mission in the same current (:func:`cpfleet.simulator.simulate`).
"""

from __future__ import annotations

import csv
import dataclasses
import json
import math
import os
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from cpfleet.exceptions import CpfleetInputError
from cpfleet.mission import DISTANCE_DECIMALS, MAX_DISTANCE, GoalKind, Mission

# The simulator's kinematics are imported where they are used: the simulator
# imports this module (its current fields), so this one must not import it first.
FloatArray = NDArray[np.float64]

__all__ = [
    "CIRCLE_SAMPLES",
    "MIN_GROUND_SPEED",
    "CurrentField",
    "SeaCurrent",
    "as_current_field",
    "current_aware_mission",
    "water_factors",
]

#: Headings over which an exploration circle's water length is averaged.
CIRCLE_SAMPLES = 360

#: Slowest ground speed (m/s) counted as headway; below it a leg is no leg.
MIN_GROUND_SPEED = 1e-6

_COLUMNS = ("x", "y", "u", "v")


@dataclass(frozen=True, slots=True)
class SeaCurrent:
    """A constant, uniform sea current ``(u, v)`` in m/s (x and y components)."""

    u: float = 0.0
    v: float = 0.0

    def __post_init__(self) -> None:
        for name in ("u", "v"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int | float):
                raise CpfleetInputError(f"SeaCurrent: {name} must be a number, got {value!r}")
            if not math.isfinite(value):
                raise CpfleetInputError(f"SeaCurrent: {name} must be finite, got {value!r}")

    @property
    def vector(self) -> FloatArray:
        return np.array([float(self.u), float(self.v)])

    @property
    def speed(self) -> float:
        return math.hypot(self.u, self.v)


@dataclass(frozen=True, eq=False)
class CurrentField:
    """A current ``(u, v)`` on a rectilinear grid, interpolated bilinearly.

    See the module docstring.  Build it with :meth:`uniform`,
    :meth:`from_points` or :meth:`from_file`.

    Attributes
    ----------
    xs, ys
        ``(m,)`` and ``(n,)`` strictly increasing grid coordinates (m).
    u, v
        ``(n, m)`` components (m/s) at the nodes: ``u[j, i]`` at ``(xs[i], ys[j])``.
    source
        Where the field came from (a file name), for messages.
    """

    xs: FloatArray
    ys: FloatArray
    u: FloatArray
    v: FloatArray
    source: str | None = None

    def __post_init__(self) -> None:
        shape = (len(self.ys), len(self.xs))
        if self.u.shape != shape or self.v.shape != shape:
            raise CpfleetInputError(
                f"current field: u and v must have shape {shape}, got {self.u.shape} and "
                f"{self.v.shape}",
                source=self.source,
            )
        for name, axis in (("x", self.xs), ("y", self.ys)):
            if axis.size == 0 or (axis.size > 1 and not np.all(np.diff(axis) > 0)):
                raise CpfleetInputError(
                    f"current field: the {name} coordinates must be strictly increasing",
                    source=self.source,
                    field=name,
                )
        for name, values in (("u", self.u), ("v", self.v)):
            if not np.all(np.isfinite(values)):
                raise CpfleetInputError(
                    f"current field: every {name} must be finite", source=self.source, field=name
                )

    @classmethod
    def uniform(cls, u: float, v: float) -> CurrentField:
        """The same current ``(u, v)`` everywhere."""
        for name, value in (("u", u), ("v", v)):
            if isinstance(value, bool) or not isinstance(value, int | float):
                raise CpfleetInputError(f"current: {name} must be a number, got {value!r}")
            if not math.isfinite(value):
                raise CpfleetInputError(f"current: {name} must be finite, got {value!r}")
        return cls(np.zeros(1), np.zeros(1), np.full((1, 1), float(u)), np.full((1, 1), float(v)))

    @classmethod
    def from_points(
        cls,
        points: Sequence[tuple[float, float, float, float]],
        source: str | None = None,
        where: Sequence[str] | None = None,
    ) -> CurrentField:
        """The field of grid nodes ``(x, y, u, v)``; every ``(x, y)`` of the grid once.

        ``where`` names each point for messages (``"line 4"``, ``"points[2]"``).

        Raises
        ------
        CpfleetInputError
            When there is no point, a node is given twice, or the nodes do not
            fill the grid of their distinct ``x`` and ``y`` values.
        """
        names = list(where) if where is not None else [f"point {i}" for i in range(len(points))]
        if not points:
            raise CpfleetInputError("current field: no grid node given", source=source)
        xs = np.array(sorted({p[0] for p in points}), dtype=float)
        ys = np.array(sorted({p[1] for p in points}), dtype=float)
        u = np.full((len(ys), len(xs)), np.nan)
        v = np.full((len(ys), len(xs)), np.nan)
        ix = {x: i for i, x in enumerate(xs.tolist())}
        iy = {y: j for j, y in enumerate(ys.tolist())}
        seen: dict[tuple[int, int], str] = {}
        for (x, y, pu, pv), name in zip(points, names, strict=True):
            key = (iy[y], ix[x])
            if key in seen:
                raise CpfleetInputError(
                    f"current field: {name}: node ({x:g}, {y:g}) is also given at {seen[key]}",
                    source=source,
                )
            seen[key] = name
            u[key] = pu
            v[key] = pv
        if len(seen) != u.size:
            j, i = (int(k[0]) for k in np.nonzero(np.isnan(u)))
            raise CpfleetInputError(
                f"current field: the nodes must fill a grid (every x with every y); "
                f"({xs[i]:g}, {ys[j]:g}) is missing ({len(seen)} of {u.size} nodes given)",
                source=source,
            )
        return cls(xs, ys, u, v, source)

    @classmethod
    def from_file(cls, path: str | os.PathLike[str]) -> CurrentField:
        """Read a CSV or JSON grid of ``(x, y, u, v)`` (see the module docstring).

        Raises
        ------
        CpfleetInputError
            When the file cannot be read, has another suffix, or is malformed
            (naming the line or point and the field).
        """
        file = Path(path)
        try:
            text = file.read_text(encoding="utf-8")
        except FileNotFoundError:
            raise CpfleetInputError("current field: no such file", source=file) from None
        except (OSError, UnicodeDecodeError) as exc:
            raise CpfleetInputError(f"current field: cannot read it ({exc})", source=file) from None
        suffix = file.suffix.lower()
        if suffix == ".csv":
            points, where = _read_csv(text, str(file))
        elif suffix == ".json":
            points, where = _read_json(text, str(file))
        else:
            raise CpfleetInputError(
                f"current field: expected a .csv or .json file, got {file.suffix or 'no suffix'!r}",
                source=file,
            )
        return cls.from_points(points, str(file), where)

    def __str__(self) -> str:
        if self.is_uniform:
            return f"uniform current ({self.u.flat[0]:g}, {self.v.flat[0]:g}) m/s"
        where = f" from {self.source}" if self.source else ""
        return (
            f"current field{where}: {len(self.xs)} x {len(self.ys)} nodes, "
            f"up to {self.max_speed:.3g} m/s"
        )

    @property
    def is_uniform(self) -> bool:
        """Whether the current is the same at every node."""
        return bool(np.all(self.u == self.u.flat[0]) and np.all(self.v == self.v.flat[0]))

    @property
    def max_speed(self) -> float:
        """The fastest current at a node (m/s); bilinear values never exceed it."""
        return float(np.max(np.hypot(self.u, self.v)))

    def at(self, x: FloatArray | float, y: FloatArray | float) -> FloatArray:
        """The current at points ``(x, y)``: an array of shape ``x.shape + (2,)``."""
        px = np.asarray(x, dtype=float)
        py = np.asarray(y, dtype=float)
        px, py = np.broadcast_arrays(px, py)
        i, s = _cell(self.xs, px)
        j, t = _cell(self.ys, py)
        i1 = np.minimum(i + 1, len(self.xs) - 1)
        j1 = np.minimum(j + 1, len(self.ys) - 1)
        out = np.empty((*px.shape, 2))
        for k, grid in enumerate((self.u, self.v)):
            out[..., k] = (
                (1 - s) * (1 - t) * grid[j, i]
                + s * (1 - t) * grid[j, i1]
                + (1 - s) * t * grid[j1, i]
                + s * t * grid[j1, i1]
            )
        return out


def _cell(axis: FloatArray, p: FloatArray) -> tuple[Any, FloatArray]:
    """Cell index and fraction along one axis (clamped to the grid)."""
    if len(axis) == 1:
        return np.zeros(p.shape, dtype=int), np.zeros(p.shape)
    q = np.clip(p, axis[0], axis[-1])
    i = np.clip(np.searchsorted(axis, q, side="right") - 1, 0, len(axis) - 2)
    frac = (q - axis[i]) / (axis[i + 1] - axis[i])
    return i, frac


def _number(text: str, source: str, line: int, name: str) -> float:
    try:
        value = float(text)
    except ValueError:
        value = math.nan
    if not math.isfinite(value):
        raise CpfleetInputError(
            f"current field: {name} must be a finite number, got {text.strip()!r}",
            source=source,
            line=line,
            field=name,
        )
    return value


def _read_csv(text: str, source: str) -> tuple[list[tuple[float, float, float, float]], list[str]]:
    header: list[str] | None = None
    points: list[tuple[float, float, float, float]] = []
    where: list[str] = []
    for number, row in enumerate(csv.reader(text.splitlines()), start=1):
        if not row or not "".join(row).strip() or row[0].lstrip().startswith("#"):
            continue
        cells = [c.strip() for c in row]
        if header is None:
            header = [c.lower() for c in cells]
            if sorted(header) != sorted(_COLUMNS):
                raise CpfleetInputError(
                    f"current field: the header must name the columns x,y,u,v, got "
                    f"{','.join(cells)!r}",
                    source=source,
                    line=number,
                )
            continue
        if len(cells) != len(header):
            raise CpfleetInputError(
                f"current field: expected {len(header)} values (x,y,u,v), got {len(cells)}",
                source=source,
                line=number,
            )
        value = {
            name: _number(c, source, number, name) for name, c in zip(header, cells, strict=True)
        }
        points.append((value["x"], value["y"], value["u"], value["v"]))
        where.append(f"line {number}")
    if header is None:
        raise CpfleetInputError(
            "current field: the file is empty (no x,y,u,v header)", source=source
        )
    return points, where


def _read_json(text: str, source: str) -> tuple[list[tuple[float, float, float, float]], list[str]]:
    try:
        data = json.loads(text)
    except json.JSONDecodeError as exc:
        raise CpfleetInputError(
            f"current field: not JSON ({exc.msg})", source=source, line=exc.lineno, column=exc.colno
        ) from None
    if isinstance(data, dict):
        if set(data) != {"points"}:
            raise CpfleetInputError(
                'current field: expected {"points": [...]}, got the keys '
                f"{', '.join(sorted(map(str, data)))}",
                source=source,
                field="points",
            )
        data = data["points"]
    if not isinstance(data, list):
        raise CpfleetInputError(
            "current field: points must be a list", source=source, field="points"
        )
    points: list[tuple[float, float, float, float]] = []
    where: list[str] = []
    for k, item in enumerate(data):
        at = f"points[{k}]"
        if isinstance(item, list) and len(item) == 4:
            item = dict(zip(_COLUMNS, item, strict=True))
        if not isinstance(item, dict) or set(item) != set(_COLUMNS):
            raise CpfleetInputError(
                f"current field: {at} must be an object with x, y, u, v (or [x, y, u, v]), "
                f"got {json.dumps(item)[:80]}",
                source=source,
                field=at,
            )
        values = []
        for name in _COLUMNS:
            value = item[name]
            ok = (
                not isinstance(value, bool)
                and isinstance(value, int | float)
                and math.isfinite(value)
            )
            if not ok:
                raise CpfleetInputError(
                    f"current field: {at}.{name} must be a finite number, got {value!r}",
                    source=source,
                    field=f"{at}.{name}",
                )
            values.append(float(value))
        points.append((values[0], values[1], values[2], values[3]))
        where.append(at)
    return points, where


def as_current_field(current: object) -> CurrentField | None:
    """``current`` as a :class:`CurrentField`, or ``None`` for still water.

    Accepts ``None``, a :class:`CurrentField`, a :class:`SeaCurrent` or a
    pair ``(u, v)`` (a sequence or a numpy array).

    Raises
    ------
    CpfleetInputError
        For a pair that is not two finite numbers.
    TypeError
        For anything else.
    """
    if current is None or isinstance(current, CurrentField):
        return current
    if isinstance(current, SeaCurrent):
        return CurrentField.uniform(current.u, current.v)
    if isinstance(current, np.ndarray):
        current = [float(x) for x in current.ravel()]
    if isinstance(current, Sequence) and not isinstance(current, str):
        if len(current) != 2:
            raise CpfleetInputError(
                f"current must be (u, v) in m/s, got {current!r}", field="current"
            )
        return CurrentField.uniform(current[0], current[1])
    raise TypeError(
        "current must be None, (u, v), a cpfleet.simulator.SeaCurrent or a "
        f"cpfleet.currents.CurrentField, got {type(current).__name__}"
    )


def water_factors(
    starts: FloatArray,
    ends: FloatArray,
    speeds: FloatArray,
    field: CurrentField,
    samples: int | None = None,
) -> FloatArray:
    """Water metres per ground metre of each straight leg, for each speed.

    Parameters
    ----------
    starts, ends
        ``(L, 2)`` ends of the legs.
    speeds
        ``(V,)`` water speeds.
    field
        The current.
    samples
        Pieces of each leg (the midpoint rule of the module docstring; default
        :data:`~cpfleet.simulator.kinematics.LEG_SAMPLES`, as the simulator
        moves a leg in a field); 1 in a uniform field.

    Returns
    -------
    numpy.ndarray
        ``(V, L)`` mean of ``s / g`` along each leg; ``inf`` where a piece
        has no ground speed of at least :data:`MIN_GROUND_SPEED`.
    """
    from cpfleet.simulator.kinematics import LEG_SAMPLES, ground_speeds

    n = len(starts)
    k = 1 if field.is_uniform else (LEG_SAMPLES if samples is None else samples)
    delta = ends - starts
    norm = np.hypot(delta[:, 0], delta[:, 1])
    unit = np.zeros_like(delta)
    ok = norm > 1e-12
    unit[ok] = delta[ok] / norm[ok, None]
    frac = (np.arange(k) + 0.5) / k
    pts = starts[:, None, :] + frac[None, :, None] * delta[:, None, :]  # (L, K, 2)
    cur = field.at(pts[..., 0], pts[..., 1]).reshape(n * k, 2)
    dirs = np.repeat(unit, k, axis=0)
    out = np.empty((len(speeds), n))
    for row, s in enumerate(np.asarray(speeds, dtype=float)):
        g = ground_speeds(dirs, np.full(n * k, s), cur)
        ratio = np.where(
            np.isfinite(g) & (g >= MIN_GROUND_SPEED), s / np.maximum(g, 1e-300), np.inf
        )
        out[row] = ratio.reshape(n, k).mean(axis=1)
    return out


def _round_up(values: FloatArray) -> FloatArray:
    scale = 10.0**DISTANCE_DECIMALS
    # the smallest 4-decimal value >= each (1e-9 keeps exact values from rising a step)
    result: FloatArray = np.ceil(values * scale - 1e-9) / scale
    return result


def current_aware_mission(mission: Mission, current: object) -> Mission:
    """The mission with the water distances the current makes (see the module docstring).

    Parameters
    ----------
    mission
        The mission in still water.
    current
        ``None`` (the mission itself is returned), a pair ``(u, v)`` in m/s, a
        :class:`SeaCurrent` or a
        :class:`CurrentField` in the mission's coordinates.

    Returns
    -------
    Mission
        A copy whose distance table holds every leg the fleet can make, each
        the largest water distance over the AUVs' speeds (at least the ASV's
        over ``time_addition_factor``), with
        ``symmetric_distances`` false, and whose ``circle_perimeter`` is the
        largest water length of an exploration circle.

    Raises
    ------
    CpfleetInputError
        When the current is malformed, or when at an observation point to
        explore the current is at least an AUV's speed (the AUV could not fly
        the exploration circle).
    """
    field = as_current_field(current)
    if field is None:
        return mission
    names = mission.waypoint_names
    coords = np.array([(w.x, w.y) for w in mission.waypoints], dtype=float)
    index = {w: i for i, w in enumerate(names)}
    legs = [(a, b) for a in names for b in names if a != b and mission.has_distance(a, b)]
    ground = np.array([mission.distance(a, b) for a, b in legs], dtype=float)
    speeds = sorted({float(v.speed) for v in mission.auvs})
    table: dict[tuple[str, str], float] = {
        (w, w): mission.distance(w, w) for w in names if mission.has_distance(w, w)
    }
    if legs:
        ia = np.array([index[a] for a, _ in legs])
        ib = np.array([index[b] for _, b in legs])
        factor = water_factors(coords[ia], coords[ib], np.array(speeds), field).max(axis=0)
        if mission.asv is not None:
            # the ASV's travel time d / g is at most its planned d_w / s * factor
            asv = water_factors(coords[ia], coords[ib], np.array([mission.asv.speed]), field)[0]
            factor = np.maximum(factor, asv / float(mission.constants.time_addition_factor))
        water = _round_up(ground * factor)
        for (a, b), d in zip(legs, water.tolist(), strict=True):
            if math.isfinite(d) and d <= MAX_DISTANCE:  # else no leg: the fleet cannot make it
                table[(a, b)] = d
    perimeter = _circle_length(mission, field)
    return mission.replace(
        distance_table=table,
        symmetric_distances=False,
        constants=dataclasses.replace(mission.constants, circle_perimeter=perimeter),
        description=(mission.description + " " if mission.description else "")
        + f"(water distances for a current of at most {field.max_speed:.3g} m/s)",
    )


def _circle_length(mission: Mission, field: CurrentField) -> float:
    """Largest water length of the exploration circle over AUV speeds and observation points."""
    from cpfleet.simulator.kinematics import ground_speeds

    perimeter = float(mission.constants.circle_perimeter)
    explored = {g.target for g in mission.goals if g.kind is GoalKind.EXPLORE}
    wps = sorted({o.waypoint for o in mission.observation_points if o.name in explored})
    if not wps or perimeter <= 0:
        return perimeter
    theta = 2.0 * math.pi * (np.arange(CIRCLE_SAMPLES) + 0.5) / CIRCLE_SAMPLES
    dirs = np.column_stack((np.cos(theta), np.sin(theta)))
    worst = 1.0
    for w in wps:
        p = mission.waypoint(w)
        c = field.at(np.array([p.x]), np.array([p.y]))[0]
        for v in mission.auvs:
            g = ground_speeds(dirs, np.full(CIRCLE_SAMPLES, float(v.speed)), c)
            if not np.all(np.isfinite(g) & (g >= MIN_GROUND_SPEED)):
                raise CpfleetInputError(
                    f"the current at {w} ({float(np.hypot(*c)):.3g} m/s) is at least the speed "
                    f"of AUV {v.name} ({v.speed:g} m/s): it cannot fly the exploration circle",
                    field="current",
                )
            worst = max(worst, float(np.mean(v.speed / g)))
    return float(_round_up(np.array([perimeter * worst]))[0])
