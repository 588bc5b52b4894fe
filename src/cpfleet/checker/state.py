"""World states of the plan checker: ground facts and numeric fluent values.

A :class:`State` holds the facts that are true (indexed by predicate) and the
values of the numeric fluents that are defined; a fluent without a value is
*undefined*, as PDDL2.1 says, and reading it is an error the checker reports.
A :class:`Universe` holds the typed objects of a problem (domain constants
included) for argument checks and quantifiers.
"""

from __future__ import annotations

from collections.abc import Iterator, Mapping
from fractions import Fraction
from types import MappingProxyType

from cpfleet.pddl.domain import Domain
from cpfleet.pddl.task import Problem

__all__ = ["GroundAtom", "GroundFluent", "State", "Universe", "format_atom"]

#: A ground atom ``(predicate, (arg, ...))``.
GroundAtom = tuple[str, tuple[str, ...]]
#: A ground fluent ``(function, (arg, ...))``.
GroundFluent = tuple[str, tuple[str, ...]]


def format_atom(item: GroundAtom | GroundFluent) -> str:
    """PDDL text of a ground atom or fluent: ``(rexrov_at rexrov1 wp1)``."""
    name, args = item
    return "(" + " ".join((name, *args)) + ")"


class Universe:
    """The typed objects of a problem, with the domain's type hierarchy.

    Parameters
    ----------
    domain
        The domain (for its constants and type hierarchy).
    problem
        The problem (for its objects).
    """

    def __init__(self, domain: Domain, problem: Problem) -> None:
        self.domain = domain
        types: dict[str, str] = dict(domain.constants)
        for o in problem.objects:
            types[o.name] = o.type
        self._types = types
        self._by_type: dict[tuple[str, ...], tuple[str, ...]] = {}

    @property
    def object_types(self) -> Mapping[str, str]:
        """Every object and its declared type."""
        return MappingProxyType(self._types)

    def type_of(self, name: str) -> str | None:
        """The declared type of object ``name`` (``None`` for an unknown name)."""
        return self._types.get(name)

    def has_type(self, name: str, types: tuple[str, ...]) -> bool:
        """Whether object ``name`` exists and belongs to one of ``types`` (or a subtype)."""
        t = self._types.get(name)
        return t is not None and self.domain.is_subtype(t, types)

    def objects_of(self, types: tuple[str, ...]) -> tuple[str, ...]:
        """All objects belonging to one of ``types`` (or a subtype), in declaration order."""
        cached = self._by_type.get(types)
        if cached is None:
            cached = tuple(n for n, t in self._types.items() if self.domain.is_subtype(t, types))
            self._by_type[types] = cached
        return cached


class State:
    """A world state: true ground facts and defined fluent values.

    Facts are indexed by predicate, so membership tests touch one small set.
    """

    __slots__ = ("_facts", "_values")

    def __init__(
        self,
        facts: Mapping[str, set[tuple[str, ...]]] | None = None,
        values: Mapping[GroundFluent, Fraction] | None = None,
    ) -> None:
        self._facts: dict[str, set[tuple[str, ...]]] = (
            {p: set(a) for p, a in facts.items()} if facts else {}
        )
        self._values: dict[GroundFluent, Fraction] = dict(values) if values else {}

    @classmethod
    def initial(cls, problem: Problem) -> State:
        """The initial state of ``problem``."""
        state = cls()
        for atom in problem.init:
            state.add((atom.predicate, atom.args))
        for iv in problem.values:
            state.assign((iv.function, iv.args), iv.value)
        return state

    # -- queries --------------------------------------------------------

    def holds(self, predicate: str, *args: str) -> bool:
        """Whether ``(predicate args...)`` is true."""
        return self.contains((predicate, tuple(args)))

    def contains(self, atom: GroundAtom) -> bool:
        """Whether the ground atom ``(predicate, args)`` is true."""
        bucket = self._facts.get(atom[0])
        return bucket is not None and atom[1] in bucket

    def value(self, function: str, *args: str) -> Fraction | None:
        """The value of ``(function args...)``, or ``None`` when undefined."""
        return self._values.get((function, tuple(args)))

    def get(self, fluent: GroundFluent) -> Fraction | None:
        """The value of the ground fluent ``(function, args)``, or ``None`` when undefined."""
        return self._values.get(fluent)

    def facts(self, predicate: str | None = None) -> Iterator[GroundAtom]:
        """The true facts (of one predicate, or all), in no particular order."""
        if predicate is not None:
            for args in self._facts.get(predicate, ()):
                yield (predicate, args)
            return
        for p, bucket in self._facts.items():
            for args in bucket:
                yield (p, args)

    def values(self) -> Mapping[GroundFluent, Fraction]:
        """The defined fluents and their values (read-only view)."""
        return MappingProxyType(self._values)

    def __len__(self) -> int:
        return sum(len(b) for b in self._facts.values())

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, State):
            return NotImplemented
        mine = {p: b for p, b in self._facts.items() if b}
        theirs = {p: b for p, b in other._facts.items() if b}
        return mine == theirs and self._values == other._values

    __hash__ = None  # type: ignore[assignment]

    def __repr__(self) -> str:
        return f"State({len(self)} facts, {len(self._values)} fluent values)"

    # -- updates ----------------------------------------------------------

    def add(self, atom: GroundAtom) -> None:
        """Make ``atom`` true."""
        self._facts.setdefault(atom[0], set()).add(atom[1])

    def delete(self, atom: GroundAtom) -> None:
        """Make ``atom`` false."""
        bucket = self._facts.get(atom[0])
        if bucket is not None:
            bucket.discard(atom[1])

    def assign(self, fluent: GroundFluent, value: Fraction) -> None:
        """Set ``fluent`` to ``value``."""
        self._values[fluent] = value

    def copy(self) -> State:
        """An independent copy."""
        return State(self._facts, self._values)
