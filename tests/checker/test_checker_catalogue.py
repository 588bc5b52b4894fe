"""The catalogue: every plan gets its verdict from cpfleet's checker and from VAL.

Each case runs under each of its domains: the published ICAPS 2019 domain
(skipped without ../shared/reference), cpfleet's own domain and the toy
domain.  Where VAL's verdict differs from cpfleet's, the case says so in
catalogue.toml (``val`` and ``why``); the analysis is tested below.
"""

from __future__ import annotations

import subprocess
from pathlib import Path

import pytest
from checker_catalogue import (
    CATALOGUE_DIR,
    CPFLEET_DOMAIN,
    PUBLISHED_CONSTANTS,
    Case,
    cpfleet_problem_text,
    domain_and_problem,
    load_cases,
    val_failure_kinds,
)

from cpfleet.checker import FailureKind, check_plan, format_value
from cpfleet.pddl.domain import read_domain
from cpfleet.val import run_val

CASES = load_cases()
PARAMS = [pytest.param(c, d, id=f"{c.name}-{d}") for c in CASES for d in c.domains]


def _files(
    case: Case, domain: str, request: pytest.FixtureRequest, tmp_path: Path
) -> tuple[Path, Path]:
    reference = request.getfixturevalue("reference_dir") if domain == "published" else None
    return domain_and_problem(case, domain, reference, tmp_path)


@pytest.mark.parametrize(("case", "domain"), PARAMS)
def test_catalogue_verdict(
    case: Case, domain: str, request: pytest.FixtureRequest, tmp_path: Path
) -> None:
    domain_file, problem_file = _files(case, domain, request, tmp_path)
    result = check_plan(domain_file, problem_file, case.plan)
    if case.valid:
        assert result.valid, result.report()
        assert result.failures == []
        if case.metric is not None:
            assert result.metric == case.metric
        return
    assert not result.valid
    first = result.failures[0]
    assert first.kind is case.kind, result.report()
    if case.condition is not None:
        assert case.condition in first.condition, result.report()
    if case.time is not None:
        assert first.time == case.time, result.report()
    if first.kind is not FailureKind.GOAL:
        assert first.action is not None
        assert str(first).startswith(f"t={format_value(first.time)} {first.action.name} ")


@pytest.mark.parametrize(("case", "domain"), PARAMS)
def test_catalogue_agrees_with_val(
    case: Case,
    domain: str,
    request: pytest.FixtureRequest,
    tmp_path: Path,
    validate_binary: Path,
) -> None:
    domain_file, problem_file = _files(case, domain, request, tmp_path)
    val = run_val(domain_file, problem_file, case.plan)
    assert val.valid is case.val_valid, val.output
    ours = check_plan(domain_file, problem_file, case.plan)
    if case.val is None:
        assert ours.valid is val.valid
    if not val.valid:
        verbose = subprocess.run(
            [
                str(validate_binary),
                "-v",
                "-t",
                "0.001",
                str(domain_file),
                str(problem_file),
                str(case.plan),
            ],
            capture_output=True,
            text=True,
            timeout=60,
            check=False,
        )
        kinds = val_failure_kinds(verbose.stdout + verbose.stderr)
        assert ours.failures[0].kind in kinds, (ours.report(), verbose.stdout[-2000:])


def test_every_plan_file_is_in_the_catalogue() -> None:
    listed = {c.plan.resolve() for c in CASES}
    on_disk = {p.resolve() for p in CATALOGUE_DIR.rglob("*.plan")}
    assert on_disk == listed


def test_catalogue_covers_the_required_failures() -> None:
    names = {c.name for c in CASES}
    for needle in (
        "energy_below_reserve",
        "refuel_without_asv",
        "refuel_above_threshold",
        "send_without_full_storage",
        "channel_busy",
        "target_id_before_approach",
        "refuel_during_image",  # over-all invariant broken by a concurrent action
        "wrong_navigation_duration",
        "data_never_sent",  # goal missing
        "start_within_epsilon",
    ):
        assert any(needle in n for n in names), needle
    kinds = {c.kind for c in CASES if not c.valid}
    assert kinds == set(FailureKind)


def test_file_names_carry_the_expected_kind() -> None:
    for case in CASES:
        tag = case.name.split("__")[1]
        assert tag == case.expect.lower(), case.name


# ---------------------------------------------------------------------------
# The documented disagreements with VAL, pinned
# ---------------------------------------------------------------------------


def test_val_groups_steps_within_a_tenth_of_its_tolerance(
    reference_dir: Path, tmp_path: Path, validate_binary: Path
) -> None:
    """VAL merges steps at most tolerance/10 apart into one happening; further apart
    it executes them in turn without an epsilon check (Plan.h, struct ``after``)."""
    domain = reference_dir / "icaps2019_domain.pddl"
    problem = CATALOGUE_DIR / "single.pddl"
    base = (CATALOGUE_DIR / "plans/single__valid__explore_identify_send.plan").read_text()
    verdicts = {}
    for start in ("181.818", "181.8180999", "181.8181001", "181.8185", "181.819"):
        plan = tmp_path / f"p{start}.plan"
        plan.write_text(base.replace("181.819: (rexrov_explore_ob", f"{start}: (rexrov_explore_ob"))
        ours = check_plan(domain, problem, plan)
        verdicts[start] = (run_val(domain, problem, plan).valid, ours.valid)
    assert verdicts == {
        "181.818": (False, False),  # same happening: the start's precondition is false
        "181.8180999": (False, False),  # merged by VAL (< 0.0001 apart); epsilon here
        "181.8181001": (True, False),  # VAL runs them in turn; PDDL2.1's epsilon rule
        "181.8185": (True, False),
        "181.819": (True, True),  # exactly epsilon apart: allowed
    }


def test_val_compares_numbers_with_a_fixed_slack(
    reference_dir: Path, validate_binary: Path
) -> None:
    """VAL's 0.0001 comparison slack is what numeric_tolerance reproduces."""
    domain = reference_dir / "icaps2019_domain.pddl"
    problem = CATALOGUE_DIR / "single.pddl"
    plan = CATALOGUE_DIR / "plans/single__precondition__image_storage_full.plan"
    assert run_val(domain, problem, plan).valid
    assert not check_plan(domain, problem, plan).valid
    assert check_plan(domain, problem, plan, numeric_tolerance="0.0001").valid


def test_cpfleet_conversion_sets_every_constant_function(reference_dir: Path) -> None:
    """Every function cpfleet's domain adds to the published one gets a value."""
    ours = read_domain(CPFLEET_DOMAIN)
    published = read_domain(reference_dir / "icaps2019_domain.pddl")
    added = set(ours.functions) - set(published.functions)
    assert added == set(PUBLISHED_CONSTANTS)
    text = cpfleet_problem_text((CATALOGUE_DIR / "single.pddl").read_text())
    assert "(:domain cpfleet_surface_auvs)" in text
    assert "(= (time-addition-factor) 3)" in text
