"""What the world does to a plan: sea current, random perturbation and injected faults.

* :class:`SeaCurrent` -- a constant current vector ``c`` (m/s) added to every
  vehicle's velocity through the water (see :mod:`cpfleet.simulator.kinematics`).
* :class:`Perturbation` -- seeded random variation: each move's water speed is
  multiplied by ``max(0.5, N(1, speed_sigma))``, each static action's work time by
  ``max(0.5, N(1, duration_sigma))``, and each move sees the current plus
  ``N(0, current_sigma)`` per component.
* :class:`BatteryFault` -- from time ``t`` on, a vehicle's battery drains
  ``factor`` times faster: every energy drawn after ``t`` is multiplied by it.
* :class:`DelayFault` -- matching actions take ``factor`` times longer: moves go
  ``factor`` times slower, static work and recharging last ``factor`` times longer.

:func:`parse_fault` reads the command line's fault specifications::

    battery:VEHICLE:FACTOR[@TIME]     e.g. battery:rexrov1:2.5@300
    delay:PATTERN:FACTOR[:COUNT]      e.g. delay:rexrov_take_image,rexrov1:3
                                           delay:#12:2   (the plan's 13th action)

A delay pattern is a comma- or space-separated prefix of an action's name and
arguments; ``COUNT`` limits how many executions it slows (default: all).
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field

import numpy as np

from cpfleet.currents import CurrentField, SeaCurrent
from cpfleet.exceptions import CpfleetInputError
from cpfleet.plan.timed_plan import TimedAction
from cpfleet.simulator.kinematics import FloatArray

__all__ = [
    "BatteryFault",
    "DelayFault",
    "Disturbances",
    "Fault",
    "Perturbation",
    "parse_current",
    "parse_fault",
]


def _finite(owner: str, name: str, value: float, *, positive: bool = False) -> None:
    if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
        raise CpfleetInputError(f"{owner}: {name} must be a finite number, got {value!r}")
    if positive and not value > 0:
        raise CpfleetInputError(f"{owner}: {name} must be > 0, got {value!r}")
    if not positive and value < 0:
        raise CpfleetInputError(f"{owner}: {name} must be >= 0, got {value!r}")


@dataclass(frozen=True, slots=True)
class Perturbation:
    """Seeded random variation of speeds, durations and the current (see the module docstring)."""

    speed_sigma: float = 0.05
    duration_sigma: float = 0.05
    current_sigma: float = 0.0

    def __post_init__(self) -> None:
        for name in ("speed_sigma", "duration_sigma", "current_sigma"):
            _finite("Perturbation", name, getattr(self, name))


@dataclass(frozen=True, slots=True)
class BatteryFault:
    """From ``time`` on, ``vehicle``'s battery drains ``factor`` times faster."""

    vehicle: str
    factor: float
    time: float = 0.0

    def __post_init__(self) -> None:
        _finite("BatteryFault", "factor", self.factor, positive=True)
        _finite("BatteryFault", "time", self.time)

    def __str__(self) -> str:
        return f"battery:{self.vehicle}:{self.factor:g}@{self.time:g}"


@dataclass(frozen=True, slots=True)
class DelayFault:
    """Actions matching ``pattern`` take ``factor`` times longer.

    Parameters
    ----------
    pattern
        Either ``"#i"`` (the action at index ``i`` of the initial plan) or a
        prefix of the action's words ``name arg1 arg2 ...`` separated by spaces
        or commas (``"rexrov_take_image rexrov1"``).
    factor
        How many times longer (> 0; values below 1 speed the action up).
    count
        How many matching executions are slowed (``None``: all of them).
    """

    pattern: str
    factor: float
    count: int | None = None
    words: tuple[str, ...] = field(init=False, repr=False, compare=False)
    index: int | None = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        _finite("DelayFault", "factor", self.factor, positive=True)
        if self.count is not None and (not isinstance(self.count, int) or self.count < 1):
            raise CpfleetInputError(
                f"DelayFault: count must be an integer >= 1, got {self.count!r}"
            )
        text = self.pattern.strip()
        index: int | None = None
        words: tuple[str, ...] = ()
        if text.startswith("#"):
            try:
                index = int(text[1:])
            except ValueError:
                raise CpfleetInputError(
                    f"DelayFault: pattern {self.pattern!r} must be '#INDEX' or action words"
                ) from None
            if index < 0:
                raise CpfleetInputError(f"DelayFault: index must be >= 0, got {index}")
        else:
            words = tuple(w.lower() for w in text.replace(",", " ").replace("(", " ").split())
            words = tuple(w.rstrip(")") for w in words if w.rstrip(")"))
            if not words:
                raise CpfleetInputError("DelayFault: pattern must name an action")
        object.__setattr__(self, "words", words)
        object.__setattr__(self, "index", index)

    def matches(self, action: TimedAction, index: int | None) -> bool:
        """Whether the fault applies to ``action`` (at ``index`` of the initial plan, if so)."""
        if self.index is not None:
            return index is not None and index == self.index
        full = (action.name, *action.args)
        return full[: len(self.words)] == self.words

    def __str__(self) -> str:
        tail = f":{self.count}" if self.count is not None else ""
        return f"delay:{self.pattern}:{self.factor:g}{tail}"


Fault = BatteryFault | DelayFault


def parse_fault(spec: str) -> Fault:
    """Read a fault specification (see the module docstring).

    Raises
    ------
    CpfleetInputError
        When ``spec`` is not of one of the two forms.
    """
    text = spec.strip()
    kind, _, rest = text.partition(":")
    kind = kind.strip().lower()
    try:
        if kind == "battery":
            vehicle, _, tail = rest.partition(":")
            factor_text, _, time_text = tail.partition("@")
            if not vehicle.strip() or not factor_text.strip():
                raise ValueError
            return BatteryFault(
                vehicle.strip().lower(),
                float(factor_text),
                float(time_text) if time_text.strip() else 0.0,
            )
        if kind == "delay":
            parts = rest.rsplit(":", 2)
            if len(parts) == 3 and parts[2].strip().isdigit() and _is_float(parts[1]):
                pattern, factor_text, count_text = parts
                return DelayFault(pattern, float(factor_text), int(count_text))
            pattern, _, factor_text = rest.rpartition(":")
            if not pattern.strip():
                raise ValueError
            return DelayFault(pattern, float(factor_text))
    except ValueError:
        pass
    raise CpfleetInputError(
        f"fault {spec!r} must be 'battery:VEHICLE:FACTOR[@TIME]' or 'delay:PATTERN:FACTOR[:COUNT]'",
        field="fault",
    )


def _is_float(text: str) -> bool:
    try:
        float(text)
    except ValueError:
        return False
    return True


def parse_current(text: str) -> SeaCurrent:
    """Read ``"U,V"`` (m/s) into a :class:`SeaCurrent`.

    Raises
    ------
    CpfleetInputError
        When the text is not two comma-separated finite numbers.
    """
    parts = [p.strip() for p in text.split(",")]
    try:
        if len(parts) != 2:
            raise ValueError
        u, v = float(parts[0]), float(parts[1])
        return SeaCurrent(u, v)
    except ValueError:
        raise CpfleetInputError(
            f"current must be 'U,V' in m/s (e.g. 0.05,0.0), got {text!r}", field="current"
        ) from None


class Disturbances:
    """The disturbances of one execution, with the random generator they draw from.

    Parameters
    ----------
    current
        The sea current (``None``: still water), uniform or a
        :class:`~cpfleet.currents.CurrentField` (then :attr:`field`, and
        :attr:`current` is still water: moves read :meth:`current_at`).
    perturbation
        Random variation, or ``None`` for a deterministic world.
    faults
        Injected faults.
    seed
        Seed of the random generator (used only with a perturbation).
    """

    def __init__(
        self,
        current: SeaCurrent | CurrentField | None = None,
        perturbation: Perturbation | None = None,
        faults: Sequence[Fault] = (),
        seed: int | None = None,
    ) -> None:
        self.field: CurrentField | None = None
        if isinstance(current, CurrentField):
            if current.is_uniform:  # the uniform path, exactly as a SeaCurrent
                current = SeaCurrent(float(current.u.flat[0]), float(current.v.flat[0]))
            else:
                self.field, current = current, None
        self.current = current if current is not None else SeaCurrent()
        self.perturbation = perturbation
        self.faults = tuple(faults)
        self._rng = np.random.default_rng(seed)
        self._battery: dict[str, list[BatteryFault]] = {}
        self._delays = [f for f in self.faults if isinstance(f, DelayFault)]
        self._delay_used = [0] * len(self._delays)
        for f in self.faults:
            if isinstance(f, BatteryFault):
                self._battery.setdefault(f.vehicle, []).append(f)

    def check_vehicles(self, names: Iterable[str]) -> None:
        """Raise :class:`CpfleetInputError` when a battery fault names no vehicle of ``names``."""
        known = set(names)
        for f in self.faults:
            if isinstance(f, BatteryFault) and f.vehicle not in known:
                names = ", ".join(sorted(known))
                raise CpfleetInputError(
                    f"fault {f}: unknown vehicle {f.vehicle!r} (vehicles: {names})",
                    field="fault",
                )

    def drain_factor(self, vehicle: str, times: FloatArray) -> FloatArray:
        """Battery drain multiplier of ``vehicle`` at each of ``times``."""
        out = np.ones_like(times, dtype=float)
        for f in self._battery.get(vehicle, ()):
            out = np.where(times >= f.time, out * f.factor, out)
        return out

    def drain_factor_at(self, vehicle: str, time: float) -> float:
        """Battery drain multiplier of ``vehicle`` at ``time``."""
        factor = 1.0
        for f in self._battery.get(vehicle, ()):
            if time >= f.time:
                factor *= f.factor
        return factor

    def delay_factor(self, action: TimedAction, index: int | None) -> float:
        """How many times longer ``action`` takes (consumes the faults' counts)."""
        factor = 1.0
        for i, f in enumerate(self._delays):
            if f.count is not None and self._delay_used[i] >= f.count:
                continue
            if f.matches(action, index):
                self._delay_used[i] += 1
                factor *= f.factor
        return factor

    def speed_factor(self) -> float:
        """Random multiplier of a move's water speed (1 without perturbation)."""
        p = self.perturbation
        if p is None or p.speed_sigma == 0:
            return 1.0
        return max(0.5, float(self._rng.normal(1.0, p.speed_sigma)))

    def duration_factor(self) -> float:
        """Random multiplier of a static action's work time (1 without perturbation)."""
        p = self.perturbation
        if p is None or p.duration_sigma == 0:
            return 1.0
        return max(0.5, float(self._rng.normal(1.0, p.duration_sigma)))

    def current_at(self, x: FloatArray, y: FloatArray) -> FloatArray:
        """``(n, 2)`` current one move experiences at points ``(x, y)``.

        The field's value there (or the uniform current) plus the move's
        random variation (:meth:`current_vector`, drawn once per move).
        """
        base = np.broadcast_to(self.current_vector(), (len(x), 2))
        if self.field is None:
            return np.array(base)
        result: FloatArray = base + self.field.at(x, y)
        return result

    def current_vector(self) -> FloatArray:
        """The current one move experiences (the mean plus random variation)."""
        c = self.current.vector
        p = self.perturbation
        if p is None or p.current_sigma == 0:
            return c
        result: FloatArray = c + self._rng.normal(0.0, p.current_sigma, size=2)
        return result
