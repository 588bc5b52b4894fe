"""cpfleet's PDDL domain: it parses, matches the published domain and VAL runs plans on it."""

from __future__ import annotations

from pathlib import Path

import pytest
from unified_planning.io import PDDLReader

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
from cpfleet.pddl.problem_reader import FUNCTIONS, PREDICATES
from cpfleet.pddl.problem_writer import (
    CONSTANT_FUNCTIONS,
    DOMAIN_NAMES,
    Flavour,
    domain_file,
    problem_to_pddl,
)
from cpfleet.pddl.sexpr import SExpr, SList, Symbol, parse_sexprs, read_sexprs
from cpfleet.resources import domain_path
from cpfleet.val import run_val

ACTIONS = {
    "asv_wamv_navigate",
    "rexrov_navigate",
    "rexrov_refuelling",
    "rexrov_undock",
    "rexrov_explore_ob",
    "rexrov_send_sample_data",
    "rexrov_send_image_data",
    "rexrov_take_image",
    "rexrov_target_approach",
    "rexrov_target_id",
    "rexrov_take_sample_data",
}


# ---------------------------------------------------------------------------
# reading a domain's declarations with cpfleet's s-expression reader
# ---------------------------------------------------------------------------


def _define(path: Path) -> SList:
    (top,) = read_sexprs(path)
    assert isinstance(top, SList) and top.head() == "define"
    return top


def _section(define: SList, keyword: str) -> SList:
    for item in define.items:
        if isinstance(item, SList) and item.head() == keyword:
            return item
    raise AssertionError(f"no {keyword} section")


def _typed(items: tuple[SExpr, ...]) -> list[str]:
    """Types of a typed variable list, one per variable; tolerates '-type' typos."""
    types: list[str] = []
    pending = 0
    i = 0
    while i < len(items):
        item = items[i]
        assert isinstance(item, Symbol)
        if item.value == "-":
            next_item = items[i + 1]
            assert isinstance(next_item, Symbol)
            types += [next_item.value] * pending
            pending = 0
            i += 2
        elif item.value.startswith("-"):  # the published '-robot-surface' typo
            types += [item.value[1:]] * pending
            pending = 0
            i += 1
        else:
            pending += 1
            i += 1
    assert pending == 0
    return types


def _declarations(define: SList, keyword: str) -> dict[str, tuple[str, ...]]:
    result: dict[str, tuple[str, ...]] = {}
    for item in _section(define, keyword).items[1:]:
        assert isinstance(item, SList)
        name = item.head()
        assert name is not None
        result[name] = tuple(_typed(item.items[1:]))
    return result


def _actions(define: SList) -> dict[str, dict[str, SExpr]]:
    result: dict[str, dict[str, SExpr]] = {}
    for item in define.items:
        if isinstance(item, SList) and item.head() == ":durative-action":
            name = item.items[1]
            assert isinstance(name, Symbol)
            parts = item.items[2:]
            fields: dict[str, SExpr] = {}
            for key, value in zip(parts[::2], parts[1::2], strict=True):
                assert isinstance(key, Symbol)
                fields[key.value] = value
            result[name.value] = fields
    return result


def _parameter_types(action: dict[str, SExpr]) -> tuple[str, ...]:
    params = action[":parameters"]
    assert isinstance(params, SList)
    return tuple(_typed(params.items))


def _variables(action: dict[str, SExpr]) -> list[str]:
    params = action[":parameters"]
    assert isinstance(params, SList)
    return [p.value for p in params.items if isinstance(p, Symbol) and p.is_variable]


_DEFAULTS = {
    function: getattr(DomainConstants(), field) for field, function in CONSTANT_FUNCTIONS.items()
}


def _canonical(node: SExpr) -> str:
    """``node`` with cpfleet's constants replaced by their published values.

    Numbers are normalised (``3`` and ``3.0`` agree) and ``(- X 0)`` becomes ``X``,
    so that the published domain and cpfleet's one compare equal when they mean
    the same thing.
    """
    if isinstance(node, Symbol):
        try:
            return repr(float(node.value))
        except ValueError:
            return node.value
    head = node.head()
    if head in _DEFAULTS and len(node) == 1:
        return repr(float(_DEFAULTS[head]))
    if head == "-" and len(node) == 3 and _canonical(node.items[2]) == "0.0":
        return _canonical(node.items[1])
    return "(" + " ".join(_canonical(i) for i in node.items) + ")"


def _conjuncts(node: SExpr) -> list[str]:
    if isinstance(node, SList) and node.head() == "and":
        return sorted(_canonical(i) for i in node.items[1:])
    return [_canonical(node)]


# ---------------------------------------------------------------------------
# the bundled file
# ---------------------------------------------------------------------------


def test_domain_is_bundled_under_its_name() -> None:
    path = domain_path()
    assert path.is_file()
    assert domain_file("cpfleet") == path
    name = _define(path).items[1]
    assert isinstance(name, SList) and str(name) == f"(domain {DOMAIN_NAMES['cpfleet']})"


def test_domain_declares_what_the_reader_knows() -> None:
    define = _define(domain_path())
    assert _declarations(define, ":predicates") == PREDICATES
    assert _declarations(define, ":functions") == FUNCTIONS
    assert set(_actions(define)) == ACTIONS


def test_unified_planning_parses_domain_and_written_problem(tmp_path: Path) -> None:
    problem = tmp_path / "problem.pddl"
    problem.write_text(problem_to_pddl(_val_mission()), encoding="utf-8")
    parsed = PDDLReader().parse_problem(str(domain_path()), str(problem))
    assert {a.name for a in parsed.actions} == ACTIONS
    assert len(parsed.all_objects) == _val_mission().object_count


# ---------------------------------------------------------------------------
# compatibility with the published domain
# ---------------------------------------------------------------------------


def test_same_signatures_as_published_domain(reference_dir: Path) -> None:
    ours = _define(domain_path())
    published = _define(reference_dir / "icaps2019_domain.pddl")
    our_actions, published_actions = _actions(ours), _actions(published)
    assert set(our_actions) == set(published_actions) == ACTIONS
    for name in ACTIONS:
        assert _variables(our_actions[name]) == _variables(published_actions[name]), name
        assert _parameter_types(our_actions[name]) == _parameter_types(published_actions[name])
    our_predicates = _declarations(ours, ":predicates")
    published_predicates = _declarations(published, ":predicates")
    assert set(our_predicates) - set(published_predicates) == {"docking_point"}
    for name, types in published_predicates.items():
        assert our_predicates[name] == types, name
    our_functions = _declarations(ours, ":functions")
    published_functions = _declarations(published, ":functions")
    assert set(our_functions) - set(published_functions) == set(CONSTANT_FUNCTIONS.values())
    for name, types in published_functions.items():
        assert our_functions[name] == types, name


#: Actions that rule out ``?from = ?to`` (deviation 6 of cpfleet's domain).
NO_SELF_NAVIGATION = {"asv_wamv_navigate", "rexrov_navigate"}


@pytest.mark.parametrize("action", sorted(ACTIONS))
def test_same_durations_conditions_effects_with_default_constants(
    reference_dir: Path, action: str
) -> None:
    ours = _actions(_define(domain_path()))[action]
    published = _actions(_define(reference_dir / "icaps2019_domain.pddl"))[action]
    assert _canonical(ours[":duration"]) == _canonical(published[":duration"])
    expected = _conjuncts(published[":condition"])
    if action in NO_SELF_NAVIGATION:
        # deviation 6: a zero-length navigation from a waypoint to itself is ruled out
        (extra,) = parse_sexprs("(at start (not (= ?from ?to)))")
        expected = sorted([*expected, _canonical(extra)])
    assert _conjuncts(ours[":condition"]) == expected
    assert _conjuncts(ours[":effect"]) == _conjuncts(published[":effect"])


def test_unified_planning_rejects_the_published_close_to_declaration(
    reference_dir: Path, tmp_path: Path
) -> None:
    """Why cpfleet's domain renames close_to's second parameter (deviation 1)."""
    problem = tmp_path / "problem.pddl"
    problem.write_text(problem_to_pddl(_val_mission(), flavour="icaps2019"), encoding="utf-8")
    with pytest.raises(Exception, match="close_to"):
        PDDLReader().parse_problem(str(reference_dir / "icaps2019_domain.pddl"), str(problem))


# ---------------------------------------------------------------------------
# VAL on a hand-written plan that uses every action
# ---------------------------------------------------------------------------


def _val_mission() -> Mission:
    """One AUV low on energy, a dock at wp2, an observation point at wp1, the centre at wp0."""
    return Mission(
        name="valcheck",
        waypoints=(Waypoint("wp0", 0, 0), Waypoint("wp1", 10, 0), Waypoint("wp2", 0, 10)),
        observation_points=(ObservationPoint("ob1", "wp1"),),
        docks=(DockingPoint("wp2"),),
        transmission_centre=TransmissionCentre("wp0"),
        auvs=(
            AUV(
                "r1",
                "wp0",
                speed=0.5,
                initial_energy=25.0,
                image_capacity=2,
                sample_capacity=1,
                camera="cam1",
                perception_sensor="per1",
            ),
        ),
        asv=ASV("asv1", "wp0", speed=1.0),
        goals=(
            Goal(GoalKind.EXPLORE, "ob1"),
            Goal(GoalKind.IMAGE, "ob1"),
            Goal(GoalKind.SAMPLE, "ob1"),
            Goal(GoalKind.TARGET, "ob1"),
            Goal(GoalKind.DATA, "wp0"),
        ),
    )


# Durations: navigate d / 0.5 * 3 (d(wp2, wp1) = 14.1421), refuel 10 / 0.5 * 3 + 30 / 0.2,
# explore 50.24 / 0.5 * 2; the ASV sails 10 m at 1 m/s, times 3.
VALID_PLAN = """\
0.000: (asv_wamv_navigate asv1 wp0 wp2) [30.000]
30.001: (rexrov_refuelling asv1 r1 wp0 wp2) [210.000]
240.002: (rexrov_undock r1 wp2) [10.000]
250.003: (rexrov_navigate r1 wp2 wp1) [84.8526]
334.857: (rexrov_explore_ob r1 wp1 ob1) [200.960]
535.818: (rexrov_take_image r1 ob1 wp1 cam1) [20.000]
555.819: (rexrov_target_approach r1 ob1 wp1) [50.000]
605.820: (rexrov_target_id r1 ob1 wp1 cam1) [50.000]
655.821: (rexrov_take_sample_data r1 ob1 wp1 per1) [30.000]
685.822: (rexrov_navigate r1 wp1 wp0) [60.000]
745.823: (rexrov_send_image_data r1 wp0) [30.000]
775.824: (rexrov_send_sample_data r1 wp0) [30.000]
"""

INVALID_PLANS = {
    # refuelling needs the ASV deployed at the dock when it starts
    "refuel before the ASV arrives": VALID_PLAN.replace(
        "30.001: (rexrov_refuelling", "10.000: (rexrov_refuelling"
    ),
    # sending images needs full image storage: without target_id it holds 1 of 2
    "send image data with storage not full": VALID_PLAN.replace(
        "605.820: (rexrov_target_id r1 ob1 wp1 cam1) [50.000]\n", ""
    ),
    # exploring needs the waypoint inspected by a navigate first
    "explore before navigating there": VALID_PLAN.replace(
        "250.003: (rexrov_navigate r1 wp2 wp1) [84.8526]\n", ""
    ),
    # a navigate whose duration is not the domain's
    "wrong navigate duration": VALID_PLAN.replace("[84.8526]", "[80.000]"),
}


@pytest.fixture(params=["cpfleet", "icaps2019"])
def domain_and_problem(
    request: pytest.FixtureRequest, tmp_path: Path, validate_binary: Path
) -> tuple[Path, Path]:
    """(domain, problem) files of :func:`_val_mission` for each flavour's own domain."""
    flavour: Flavour = request.param
    problem = tmp_path / f"{flavour}.pddl"
    problem.write_text(problem_to_pddl(_val_mission(), flavour=flavour), encoding="utf-8")
    if flavour == "cpfleet":
        return domain_path(), problem
    reference_dir: Path = request.getfixturevalue("reference_dir")
    return reference_dir / "icaps2019_domain.pddl", problem


def test_val_accepts_plan_using_every_action(
    domain_and_problem: tuple[Path, Path], tmp_path: Path
) -> None:
    domain, problem = domain_and_problem
    plan = tmp_path / "plan.txt"
    plan.write_text(VALID_PLAN, encoding="utf-8")
    result = run_val(domain, problem, plan)
    assert result.valid, result.output
    assert {line.split("(")[1].split()[0] for line in VALID_PLAN.splitlines()} == ACTIONS


@pytest.mark.parametrize("case", sorted(INVALID_PLANS))
def test_val_rejects_broken_plans(
    domain_and_problem: tuple[Path, Path], tmp_path: Path, case: str
) -> None:
    domain, problem = domain_and_problem
    plan = tmp_path / "plan.txt"
    plan.write_text(INVALID_PLANS[case], encoding="utf-8")
    assert not run_val(domain, problem, plan).valid
