"""Resolve a MISSION argument (a preset name, a JSON or PDDL file) to a :class:`Mission`.

Every command that takes a mission accepts the same forms:

* nothing: the bundled default preset (``demo``);
* a preset name (``problem_3``, see :func:`~cpfleet.scenarios.preset_names`);
* a ``.json`` file written by :func:`~cpfleet.jsonio.write_mission`;
* a ``.pddl`` problem file of the oil-platform domain.

A mission read from a ``.pddl`` file does not remember the file: a
:class:`~cpfleet.mission.Mission` is a value (compared, hashed, written to
JSON, changed with :meth:`~cpfleet.mission.Mission.replace` or ``robots``),
and a path carried along would outlive the changes that make it no longer
describe the mission.  The file is named where it matters instead: a plan for
the file's mission must be valid for the file itself, so pass it to
:func:`cpfleet.pipeline.solve` as ``problem=`` (:func:`problem_file` gives it
for a MISSION argument, ``None`` for a preset or a JSON file)::

    mission = load_mission("problem.pddl")
    result = solve(mission, problem=problem_file("problem.pddl"))
"""

from __future__ import annotations

import os
from pathlib import Path

from cpfleet.exceptions import CpfleetInputError
from cpfleet.jsonio import read_mission
from cpfleet.mission import Mission
from cpfleet.scenarios import (
    DEFAULT_PRESET,
    apply_variant,
    first_auvs,
    load_preset,
    preset_names,
    with_static_refuelling,
)

__all__ = ["MISSION_SUFFIXES", "REFUELLING_MODES", "as_mission", "load_mission", "problem_file"]

#: File suffixes a mission file may have (compared case-insensitively).
MISSION_SUFFIXES = (".json", ".pddl")

#: Refuelling modes: ``dynamic`` keeps the mission's docks, ``static`` puts one at the TC.
REFUELLING_MODES = ("dynamic", "static")


def load_mission(
    spec: str | Path | None,
    *,
    robots: int | None = None,
    variant: str | None = None,
    refuelling: str = "dynamic",
) -> Mission:
    """The mission ``spec`` names.

    Parameters
    ----------
    spec
        ``None`` for the default preset, a preset name, or the path of a
        ``.json`` or ``.pddl`` mission file.  A :class:`~pathlib.Path` is always
        a file; a string is a preset name when it is one.
    robots
        Number of AUVs.  A preset keeps its first ``robots`` AUVs or gets more
        on generated start slots; a file's mission keeps its first ``robots``
        and cannot get more.  ``None`` keeps the mission's fleet.
    variant
        A Table 3 variant (see :data:`~cpfleet.scenarios.VARIANTS`), or ``None``.
    refuelling
        ``"dynamic"`` (as the mission says) or ``"static"`` (one dock at the
        transmission centre, :func:`~cpfleet.scenarios.with_static_refuelling`).

    Raises
    ------
    CpfleetInputError
        For an unknown preset (listing the valid names), a missing file (naming
        it), an unsupported file type, an invalid mission file, or an invalid
        ``robots``, ``variant`` or ``refuelling``.
    """
    if refuelling not in REFUELLING_MODES:
        raise CpfleetInputError(
            f"refuelling must be one of {', '.join(REFUELLING_MODES)}, got {refuelling!r}",
            field="refuelling",
        )
    if spec is None:
        mission = load_preset(DEFAULT_PRESET, robots)
    elif isinstance(spec, str) and spec in preset_names():
        mission = load_preset(spec, robots)
    else:
        mission = _read_file(spec)
        if robots is not None:
            _check_robots(robots, mission, spec)
            mission = first_auvs(mission, robots)
    mission = apply_variant(mission, variant)
    if refuelling == "static":
        mission = with_static_refuelling(mission)
    return mission


def problem_file(spec: str | Path | None) -> Path | None:
    """The PDDL problem file a MISSION argument names, or ``None``.

    ``None`` for nothing, a preset name or a ``.json`` file; the path of a
    ``.pddl`` file otherwise (resolved as :func:`load_mission` does: a string
    that is a preset name is the preset).  A plan for the mission must be
    valid for this file (see :func:`cpfleet.pipeline.solve`'s ``problem``).
    """
    if spec is None or (isinstance(spec, str) and spec in preset_names()):
        return None
    path = Path(spec)
    return path if path.suffix.lower() == ".pddl" else None


def _read_file(spec: str | Path) -> Mission:
    path = Path(spec)
    suffix = path.suffix.lower()
    if suffix not in MISSION_SUFFIXES:
        if isinstance(spec, str) and not path.suffix and not path.exists():
            raise CpfleetInputError(
                f"unknown preset {spec!r}; valid presets: {', '.join(preset_names())} "
                f"(or give a {' or '.join(MISSION_SUFFIXES)} mission file)"
            )
        raise CpfleetInputError(
            f"unsupported mission file type {path.suffix or '(none)'!r} for {str(path)!r}; "
            f"expected a preset name or a {' or '.join(MISSION_SUFFIXES)} file"
        )
    if not path.is_file():
        what = "is a directory, not a mission file" if path.is_dir() else "not found"
        raise CpfleetInputError(f"mission file {what}: {path}")
    if suffix == ".json":
        return read_mission(path)
    # imported here: the PDDL reader pulls in scikit-learn, which takes a second to load
    from cpfleet.pddl.problem_reader import read_problem

    return read_problem(path)


def _check_robots(robots: int, mission: Mission, spec: str | Path) -> None:
    if isinstance(robots, bool) or not isinstance(robots, int) or robots < 1:
        raise CpfleetInputError(f"robots must be an integer >= 1, got {robots!r}", field="robots")
    if robots > len(mission.auvs):
        raise CpfleetInputError(
            f"robots: {robots} AUVs asked for, but {str(spec)!r} has only "
            f"{len(mission.auvs)} ({', '.join(a.name for a in mission.auvs)})",
            field="robots",
        )


def as_mission(value: object) -> Mission:
    """The mission ``value`` is or names: a :class:`Mission`, a preset name or a file path.

    What the API's ``solve()``, ``simulate()`` and ``execute()`` accept as a
    mission; strings and :class:`os.PathLike` go through :func:`load_mission`.

    Raises
    ------
    TypeError
        For anything else (``None`` included), saying what is expected.
    """
    if isinstance(value, Mission):
        return value
    if isinstance(value, str | os.PathLike):
        return load_mission(value if isinstance(value, str) else Path(value))
    raise TypeError(
        "mission must be a cpfleet.mission.Mission, a preset name or the path of a .json or "
        f".pddl mission file, got {type(value).__name__} {value!r}"[:300]
    )
