"""Regression: the allocation a Result reports is the one its plan follows.

The heuristic may move visit groups away from the k-means allocation (to fill a
store for the data goal, or to fit the battery).  ``Result.allocation`` and its
``rexrov_can_act`` facts must then describe the plan, so that the GA+TP problem
written from them accepts cpfleet's own plan.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from cpfleet.checker import check_plan
from cpfleet.pddl.problem_writer import problem_to_pddl
from cpfleet.pipeline import solve
from cpfleet.planning.instance import compile_instance
from cpfleet.resources import domain_path
from cpfleet.scenarios import load_preset
from cpfleet.val import run_val


@pytest.mark.parametrize(("preset", "robots"), [("demo", 2), ("problem_1", 2)])
def test_reported_allocation_is_followed_by_the_plan(
    preset: str, robots: int, tmp_path: Path, validate_binary: Path
) -> None:
    mission = load_preset(preset, robots)
    result = solve(mission, mode="ga", time_limit=3, seed=0, workers=1)
    assert result.plan is not None and result.allocation is not None
    assert result.schedule is not None
    followed = result.schedule.allocation()
    for auv, groups in result.allocation.groups.items():
        assert sorted(followed.get(auv, [])) == list(groups)

    instance = compile_instance(mission)
    problem = problem_to_pddl(mission, can_act=result.allocation.can_act_facts(instance))
    assert check_plan(domain_path(), problem, result.plan).valid
    problem_file = tmp_path / "problem.pddl"
    plan_file = tmp_path / "plan.txt"
    problem_file.write_text(problem, encoding="utf-8")
    result.write_plan(plan_file)
    assert run_val(domain_path(), problem_file, plan_file).valid
