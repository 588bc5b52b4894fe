"""Sampling of trajectories and profiles on the simulator's fixed time grid.

Samples are taken at the multiples of the step ``h`` inside each phase of an
action, plus the phase's exact start and end, so a trajectory is exact at every
action boundary and at most ``h`` apart elsewhere.
"""

from __future__ import annotations

import math

import numpy as np

from cpfleet.simulator.kinematics import FloatArray
from cpfleet.simulator.report import VehicleTrace
from cpfleet.simulator.vehicles import VehicleKind, VehicleState

__all__ = ["Recorder", "time_grid"]


def time_grid(t0: float, t1: float, step: float) -> FloatArray:
    """``t0``, the multiples of ``step`` strictly inside ``(t0, t1)``, and ``t1``."""
    if t1 <= t0:
        return np.array([t0, t0]) if t1 == t0 else np.array([t0])
    k0 = math.floor(t0 / step) + 1
    k1 = math.ceil(t1 / step) - 1
    inner = np.arange(k0, k1 + 1, dtype=float) * step if k1 >= k0 else np.empty(0)
    eps = 1e-9 * max(1.0, abs(t1))
    inner = inner[(inner > t0 + eps) & (inner < t1 - eps)]
    return np.concatenate(([t0], inner, [t1]))


class Recorder:
    """Chunks of samples of one vehicle, assembled into a :class:`VehicleTrace`."""

    def __init__(
        self, state: VehicleState, step: float, image_capacity: int = 0, sample_capacity: int = 0
    ) -> None:
        self.name = state.name
        self.kind = state.kind
        self.step = step
        self.capacity = state.capacity
        self.image_capacity = image_capacity
        self.sample_capacity = sample_capacity
        self._t: list[FloatArray] = [np.array([0.0])]
        self._x: list[FloatArray] = [np.array([state.x])]
        self._y: list[FloatArray] = [np.array([state.y])]
        self._e: list[FloatArray] = [np.array([state.energy])]
        self._storage: list[tuple[float, int, int]] = [(0.0, state.image, state.sample)]
        self.last_time = 0.0

    def append(self, t: FloatArray, x: FloatArray, y: FloatArray, e: FloatArray) -> None:
        """Add samples (times must not precede the last recorded one)."""
        self._t.append(t)
        self._x.append(x)
        self._y.append(y)
        self._e.append(e)
        self.last_time = float(t[-1])

    def hold(self, state: VehicleState, until: float) -> None:
        """Record the vehicle standing still with constant energy up to ``until``."""
        if until <= self.last_time:
            return
        t = time_grid(self.last_time, until, self.step)[1:]
        n = len(t)
        self.append(t, np.full(n, state.x), np.full(n, state.y), np.full(n, state.energy))

    def storage(self, time: float, image: int, sample: int) -> None:
        """Record new store levels from ``time`` on."""
        self._storage.append((time, image, sample))

    def trace(self) -> VehicleTrace:
        """The assembled trace."""
        t = np.concatenate(self._t)
        x = np.concatenate(self._x)
        y = np.concatenate(self._y)
        if self.kind is VehicleKind.ASV:
            return VehicleTrace(self.name, self.kind, t, x, y)
        e = np.concatenate(self._e)
        st = np.array([s[0] for s in self._storage], dtype=float)
        im = np.array([s[1] for s in self._storage], dtype=float)
        sa = np.array([s[2] for s in self._storage], dtype=float)
        return VehicleTrace(
            self.name,
            self.kind,
            t,
            x,
            y,
            energy=e,
            storage_t=st,
            image=im,
            sample=sa,
            capacity=self.capacity,
            image_capacity=self.image_capacity,
            sample_capacity=self.sample_capacity,
        )
