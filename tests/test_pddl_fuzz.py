"""Fuzzing the problem reader: any text reads to a mission or raises a located input error."""

from __future__ import annotations

import dataclasses
import re
import warnings

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from cpfleet.exceptions import CpfleetInputError
from cpfleet.mission import (
    ASV,
    AUV,
    DockingPoint,
    Goal,
    GoalKind,
    Mission,
    ObservationPoint,
    TransmissionCentre,
    Waypoint,
)
from cpfleet.pddl.problem_reader import parse_problem
from cpfleet.pddl.problem_writer import problem_to_pddl

FUZZ = settings(
    max_examples=200, deadline=None, suppress_health_check=[HealthCheck.too_slow], database=None
)


def _mission() -> Mission:
    return Mission(
        name="fuzz",
        waypoints=(
            Waypoint("wp0", 0.0, 0.0, region=0),
            Waypoint("wp1", 12.5, 3.25, depth=1.5),
            Waypoint("wp2", -4.0, 9.0),
        ),
        observation_points=(
            ObservationPoint("ob1", "wp1"),
            ObservationPoint("ob2", "wp2", 2, None),
        ),
        docks=(DockingPoint("wp2"),),
        transmission_centre=TransmissionCentre("wp0"),
        auvs=(
            AUV("r1", "wp0", camera="cam1", perception_sensor="per1"),
            AUV("r2", "wp2", camera="cam2", capable=False, initial_energy=40.0),
        ),
        asv=ASV("asv1", "wp0"),
        goals=(
            Goal(GoalKind.IMAGE, "ob1"),
            Goal(GoalKind.EXPLORE, "ob2"),
            Goal(GoalKind.DATA, "wp0"),
        ),
        description="fuzzing seed",
    )


SEEDS = [
    problem_to_pddl(_mission()),
    problem_to_pddl(_mission(), flavour="icaps2019", metric="total-distance"),
    problem_to_pddl(_mission().replace(can_act={"r1": {"wp1"}}, close_to={"wp1": "wp2"})),
]

_TOKEN_RE = re.compile(r"\(|\)|[^\s()]+|\s+")


def _tokens(text: str) -> list[str]:
    return _TOKEN_RE.findall(text)


@st.composite
def mutated_problems(draw: st.DrawFn) -> str:
    """A valid problem text with one to three token-level edits, or truncated."""
    tokens = _tokens(draw(st.sampled_from(SEEDS)))
    for _ in range(draw(st.integers(1, 3))):
        solid = [i for i, t in enumerate(tokens) if not t.isspace()]
        i = draw(st.sampled_from(solid))
        operation = draw(
            st.sampled_from(["delete", "duplicate", "swap", "open", "close", "replace", "truncate"])
        )
        if operation == "delete":
            del tokens[i]
        elif operation == "duplicate":
            tokens[i:i] = [tokens[i], " "]
        elif operation == "swap":
            j = draw(st.sampled_from(solid))
            tokens[i], tokens[j] = tokens[j], tokens[i]
        elif operation == "open":
            tokens.insert(i, "(")
        elif operation == "close":
            tokens.insert(i, ")")
        elif operation == "replace":
            tokens[i] = tokens[draw(st.sampled_from(solid))]
        else:
            tokens = tokens[:i]
            break
        if not any(not t.isspace() for t in tokens):
            break
    return "".join(tokens)


PDDL_ALPHABET = "()-=:;?. \n\tabcdefghijklmnopqrstuvwxyz_0123456789"


def _check(text: str) -> None:
    """The property: a mission that writes and reads back equal, or a located input error."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        try:
            mission = parse_problem(text, "fuzz.pddl")
        except CpfleetInputError as exc:
            assert exc.source == "fuzz.pddl"
            assert exc.line is not None, exc
            assert 1 <= exc.line <= max(1, text.count("\n") + 1), exc
            return
        again = parse_problem(problem_to_pddl(mission), "again.pddl")
    for field in dataclasses.fields(Mission):
        if field.name != "distance_table":
            assert getattr(again, field.name) == getattr(mission, field.name), field.name
    for a in mission.waypoint_names:
        for b in mission.waypoint_names:
            assert again.has_distance(a, b) == mission.has_distance(a, b)
            if mission.has_distance(a, b):
                assert again.distance(a, b) == mission.distance(a, b)


def test_seeds_are_valid() -> None:
    for seed in SEEDS:
        assert parse_problem(seed).name == "fuzz"


@FUZZ
@given(mutated_problems())
def test_mutated_problems(text: str) -> None:
    _check(text)


@FUZZ
@given(st.text(alphabet=PDDL_ALPHABET, max_size=400))
def test_pddl_like_text(text: str) -> None:
    _check(text)


@FUZZ
@given(st.text(max_size=200))
def test_arbitrary_text(text: str) -> None:
    _check(text)


@FUZZ
@given(
    st.lists(
        st.sampled_from(sorted({t for seed in SEEDS for t in _tokens(seed) if not t.isspace()})),
        max_size=80,
    )
)
def test_shuffled_problem_tokens(tokens: list[str]) -> None:
    _check("(define (problem fuzz) " + " ".join(tokens) + ")")
