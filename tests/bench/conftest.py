"""Fixtures of the benchmark tests: a tiny mission and cpfleet's plan for it."""

from __future__ import annotations

import pytest

from cpfleet.bench.runs import CpfleetRun, run_cpfleet
from cpfleet.mission import Mission
from cpfleet.scenarios import load_preset

#: Goals of the tiny mission: two goals of the demo preset, one AUV.
TINY_GOALS = ("explore(ob_1)", "image(ob_2)")


@pytest.fixture(scope="session")
def tiny_mission() -> Mission:
    demo = load_preset("demo", 1)
    goals = tuple(g for g in demo.goals if str(g) in TINY_GOALS)
    assert len(goals) == len(TINY_GOALS)
    return demo.replace(goals=goals, name="tiny")


@pytest.fixture(scope="session")
def tiny_run(tiny_mission: Mission) -> CpfleetRun:
    return run_cpfleet(tiny_mission, time_limit=1.0, workers=1)
