"""The checker catalogue (tests/data/checker/catalogue.toml) and its domains.

Problems are written for the published domain ``domain_surface_auvs``.  For
cpfleet's own domain (pddl/cpfleet_domain.pddl) a problem is converted: its
``(:domain ...)`` is renamed and the domain-constant functions cpfleet's
domain adds get the values the published domain hard-codes.
"""

from __future__ import annotations

import re
import tomllib
from dataclasses import dataclass
from fractions import Fraction
from pathlib import Path

from cpfleet.checker import FailureKind

ROOT = Path(__file__).resolve().parents[2]
CATALOGUE_DIR = ROOT / "tests" / "data" / "checker"
CPFLEET_DOMAIN = ROOT / "pddl" / "cpfleet_domain.pddl"
TOY_DOMAIN = CATALOGUE_DIR / "toy" / "domain.pddl"

#: Values of cpfleet's domain-constant functions that reproduce the published domain.
PUBLISHED_CONSTANTS: dict[str, str] = {
    "time-addition-factor": "3",
    "explore-time-factor": "2",
    "navigation-energy-reserve": "10",
    "refuel-energy-threshold": "0.3",
    "recharge-amount": "30",
    "undock-duration": "10",
    "send-duration": "30",
    "take-image-duration": "20",
    "take-sample-duration": "30",
    "target-approach-duration": "50",
    "target-id-duration": "50",
    "undock-energy": "0.1",
    "send-energy": "0.2",
    "action-energy": "0.2",
    "action-min-energy": "2",
    "send-image-min-energy": "10",
    "send-sample-min-energy": "2",
}


@dataclass(frozen=True)
class Case:
    """One catalogue entry (see the header of catalogue.toml)."""

    plan: Path
    problem: Path
    domains: tuple[str, ...]
    expect: str
    condition: str | None = None
    time: Fraction | None = None
    metric: Fraction | None = None
    val: str | None = None
    why: str | None = None

    @property
    def valid(self) -> bool:
        return self.expect == "valid"

    @property
    def kind(self) -> FailureKind | None:
        return None if self.valid else FailureKind[self.expect]

    @property
    def val_valid(self) -> bool:
        """VAL's expected verdict."""
        if self.val is not None:
            return self.val == "valid"
        return self.valid

    @property
    def name(self) -> str:
        return self.plan.stem


def load_cases() -> list[Case]:
    """Every case of the catalogue, in file order."""
    data = tomllib.loads((CATALOGUE_DIR / "catalogue.toml").read_text(encoding="utf-8"))
    out: list[Case] = []
    for raw in data["case"]:
        out.append(
            Case(
                plan=CATALOGUE_DIR / raw["plan"],
                problem=CATALOGUE_DIR / raw["problem"],
                domains=tuple(raw["domains"]),
                expect=raw["expect"],
                condition=raw.get("condition"),
                time=Fraction(raw["time"]) if "time" in raw else None,
                metric=Fraction(raw["metric"]) if "metric" in raw else None,
                val=raw.get("val"),
                why=raw.get("why"),
            )
        )
    return out


def cpfleet_problem_text(published_problem: str) -> str:
    """A problem for the published domain, rewritten for cpfleet's domain."""
    text, n = re.subn(
        r"\(:domain\s+domain_surface_auvs\s*\)", "(:domain cpfleet_surface_auvs)", published_problem
    )
    if n != 1:
        raise ValueError("the problem does not declare (:domain domain_surface_auvs)")
    init = re.search(r"\(:init\b", text)
    if init is None:
        raise ValueError("the problem has no (:init ...)")
    lines = "".join(f"\n    (= ({name}) {value})" for name, value in PUBLISHED_CONSTANTS.items())
    pos = init.end()
    return text[:pos] + lines + text[pos:]


def domain_and_problem(
    case: Case, domain: str, reference_dir: Path | None, tmp_path: Path
) -> tuple[Path, Path]:
    """The domain file and problem file to check ``case`` under ``domain``."""
    if domain == "published":
        assert reference_dir is not None
        return reference_dir / "icaps2019_domain.pddl", case.problem
    if domain == "toy":
        return TOY_DOMAIN, case.problem
    if domain == "cpfleet":
        converted = tmp_path / f"{case.problem.stem}__cpfleet.pddl"
        converted.write_text(
            cpfleet_problem_text(case.problem.read_text(encoding="utf-8")), encoding="utf-8"
        )
        return CPFLEET_DOMAIN, converted
    raise ValueError(f"unknown catalogue domain {domain!r}")


def val_failure_kinds(output: str) -> set[FailureKind]:
    """The failure kinds compatible with VAL's explanation of an invalid plan."""
    kinds: set[FailureKind] = set()
    if "Bad plan description" in output:  # an unknown action, or an argument of a wrong type
        kinds |= {FailureKind.UNKNOWN_ACTION, FailureKind.BAD_ARGUMENT}
    if "Error in type-checking" in output:  # an argument that is not an object
        kinds.add(FailureKind.BAD_ARGUMENT)
    if "undefined" in output:
        kinds.add(FailureKind.NUMERIC_UNDEFINED)
    if "Mutex violation" in output:
        kinds.add(FailureKind.MUTEX_EPSILON)
    if "Failed duration constraint" in output:
        kinds.add(FailureKind.DURATION)
    if "Goal not satisfied" in output:
        kinds.add(FailureKind.GOAL)
    if "unsatisfied precondition" in output:
        if re.search(r"unsatisfied precondition in:\s*\n\s*Invariant for", output):
            kinds.add(FailureKind.INVARIANT)
        elif re.search(r"unsatisfied precondition in:\s*\n[^\n]*- end", output):
            kinds.add(FailureKind.END_CONDITION)
        else:
            kinds.add(FailureKind.PRECONDITION)
    return kinds
