"""Energy and storage of each AUV along a plan, by replaying the domain's effects.

This is what a plan *says* will happen, with no simulation: every numeric
effect of the domain applies at the end of its action (``at end`` effects),
so each profile is a step function.  For an AUV with energy ``e`` and stores
``(i, s)``::

    navigate d / explore:   e -= d * rate  (d = P for an exploration)
    refuel:                 e := capacity
    undock:                 e -= undock_energy
    take / target / send:   e -= action_energy / send_energy
    take image / target id: i += units          take sample:  s += units
    send image:             i := 0              send sample:  s := 0
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from cpfleet.mission import Mission
from cpfleet.plan.timed_plan import TimedPlan
from cpfleet.simulator.actions import ActionKind, ground_action
from cpfleet.simulator.kinematics import FloatArray

__all__ = ["DomainProfile", "replay_plan"]


@dataclass(frozen=True)
class DomainProfile:
    """An AUV's energy and stores along a plan (step functions).

    Attributes
    ----------
    auv
        The AUV.
    t
        Times of the steps: 0, then each end of one of its actions.
    energy, image, sample
        The levels holding from each time on.
    capacity, image_capacity, sample_capacity
        The AUV's capacities.
    """

    auv: str
    t: FloatArray
    energy: FloatArray
    image: FloatArray
    sample: FloatArray
    capacity: float
    image_capacity: int
    sample_capacity: int

    @property
    def min_energy(self) -> float:
        return float(self.energy.min())


def replay_plan(mission: Mission, plan: TimedPlan) -> dict[str, DomainProfile]:
    """The :class:`DomainProfile` of every AUV of ``mission`` along ``plan``.

    Raises
    ------
    CpfleetInputError
        When an action of the plan does not fit the mission.
    """
    grounded = [(a, ground_action(a, mission)) for a in plan.actions]
    out: dict[str, DomainProfile] = {}
    for auv in mission.auvs:
        mine = sorted(((a, g) for a, g in grounded if g.auv == auv.name), key=lambda ag: ag[0].end)
        t = [0.0]
        e = [auv.energy]
        im = [float(auv.initial_image_data)]
        sa = [float(auv.initial_sample_data)]
        for a, g in mine:
            energy, image, sample = e[-1], im[-1], sa[-1]
            if g.kind is ActionKind.REFUEL:
                energy = float(auv.energy_capacity)
            else:
                energy -= g.energy_drain(mission)
            if g.kind is ActionKind.SEND_IMAGE:
                image = 0.0
            elif g.kind is ActionKind.SEND_SAMPLE:
                sample = 0.0
            image += g.image_units(mission)
            sample += g.sample_units(mission)
            t.append(float(a.end))
            e.append(energy)
            im.append(image)
            sa.append(sample)
        out[auv.name] = DomainProfile(
            auv.name,
            np.array(t),
            np.array(e),
            np.array(im),
            np.array(sa),
            float(auv.energy_capacity),
            auv.image_capacity,
            auv.sample_capacity,
        )
    return out
