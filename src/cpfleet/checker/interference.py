"""Interference (mutex) between happenings of a plan.

PDDL2.1 forbids two *interfering* instantaneous happenings (the starts and
ends of durative actions, and plain actions) to be closer than epsilon in
time, simultaneous ones included.  Two happenings interfere when, as in VAL's
ownership rules,

* one adds or deletes an atom the other reads in its conditions,
* one adds an atom the other deletes,
* one changes a fluent the other reads (in a condition, in an effect's value
  or, for a start, in the duration constraint), or
* both change the same fluent, unless both only ``increase``/``decrease`` it
  (additive updates commute).

Over-all conditions are not part of a happening; the checker verifies them
separately on every state inside the action's interval.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from cpfleet.checker.state import GroundAtom, GroundFluent, format_atom

__all__ = ["Footprint", "interference"]


@dataclass
class Footprint:
    """What one happening reads and writes (all ground).

    Attributes
    ----------
    reads_atoms, reads_fluents
        Atoms and fluents its conditions, effect values and duration read.
    adds, deletes
        Atoms its effects make true or false.
    additive
        Fluents it only increases or decreases.
    assigns
        Fluents it assigns or scales.
    """

    reads_atoms: set[GroundAtom] = field(default_factory=set)
    reads_fluents: set[GroundFluent] = field(default_factory=set)
    adds: set[GroundAtom] = field(default_factory=set)
    deletes: set[GroundAtom] = field(default_factory=set)
    additive: set[GroundFluent] = field(default_factory=set)
    assigns: set[GroundFluent] = field(default_factory=set)

    @property
    def writes_atoms(self) -> set[GroundAtom]:
        return self.adds | self.deletes

    @property
    def writes_fluents(self) -> set[GroundFluent]:
        return self.additive | self.assigns


def _first(items: set[GroundAtom] | set[GroundFluent]) -> str:
    return format_atom(min(items))


def _one_way(a: Footprint, b: Footprint, a_name: str, b_name: str) -> str | None:
    touched = a.writes_atoms & b.reads_atoms
    if touched:
        verb = "adds" if (a.adds & touched) else "deletes"
        return f"{a_name} {verb} {_first(touched)}, which {b_name} requires"
    changed = a.writes_fluents & b.reads_fluents
    if changed:
        return f"{a_name} changes {_first(changed)}, which {b_name} reads"
    return None


def interference(
    a: Footprint, b: Footprint, a_name: str = "one", b_name: str = "the other"
) -> str | None:
    """Why happenings ``a`` and ``b`` interfere, or ``None`` when they do not.

    ``a_name`` and ``b_name`` name them in the returned explanation.
    """
    reason = _one_way(a, b, a_name, b_name) or _one_way(b, a, b_name, a_name)
    if reason is not None:
        return reason
    clash = (a.adds & b.deletes) | (a.deletes & b.adds)
    if clash:
        return f"{a_name} and {b_name} set {_first(clash)} to opposite values"
    both = (a.assigns & b.writes_fluents) | (b.assigns & a.writes_fluents)
    if both:
        return f"{a_name} and {b_name} both change {_first(both)} (not only additively)"
    return None
