"""The checker's verdict on a plan for the mission a command was given.

``cpfleet simulate`` and ``cpfleet report`` both say whether the plan they
read is valid before they use it; this module is the one place that decides
which problem the plan is checked against.
"""

from __future__ import annotations

from pathlib import Path

from cpfleet.mission import Mission
from cpfleet.plan.timed_plan import TimedPlan

__all__ = ["plan_verdict"]


def plan_verdict(
    domain: Path, mission: Mission, plan: TimedPlan, spec: str | None
) -> tuple[bool | None, str | None]:
    """The checker's verdict on ``plan`` under ``domain`` (``None`` when unavailable).

    For a ``.pddl`` MISSION ``spec`` the plan is checked against that file as
    given, less only the objects cpfleet ignores and the facts about them
    (:func:`~cpfleet.pddl.problem_reader.read_clean_problem`); otherwise
    against the problem written from ``mission``.

    Returns
    -------
    tuple
        ``(valid, report)``: the verdict (``None`` without the checker) and,
        when the plan is not valid or cannot be checked, the checker's report
        (its first five findings) or why there is none.
    """
    try:
        from cpfleet.checker import check_plan
        from cpfleet.loading import problem_file
        from cpfleet.pddl.problem_reader import read_clean_problem
        from cpfleet.pddl.problem_writer import problem_to_pddl
        from cpfleet.pipeline import domain_flavour
    except ImportError:
        return None, "the plan checker is not available"
    user_problem = problem_file(spec)
    if user_problem is not None:
        problem = read_clean_problem(user_problem).text
    else:
        problem = problem_to_pddl(mission, flavour=domain_flavour(domain))
    result = check_plan(domain, problem, plan)
    return bool(result.valid), None if result.valid else result.report(5)
