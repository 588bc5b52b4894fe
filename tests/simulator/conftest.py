"""Fixtures of the simulator tests (see :mod:`sim_fixtures`)."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")

import pytest
from sim_fixtures import small_mission_factory
from sim_fixtures import small_plan as make_small_plan

from cpfleet.mission import Mission
from cpfleet.plan.timed_plan import TimedPlan
from cpfleet.scenarios import load_preset
from cpfleet.simulator import PlanRequest, heuristic_planner


@pytest.fixture
def small_mission() -> Mission:
    return small_mission_factory()


@pytest.fixture
def small_plan() -> TimedPlan:
    return make_small_plan()


@pytest.fixture(scope="session")
def demo_mission() -> Mission:
    return load_preset("demo")


@pytest.fixture(scope="session")
def demo_plan(demo_mission: Mission) -> TimedPlan:
    plan = heuristic_planner(demo_mission, PlanRequest(1.0))
    assert plan is not None
    return plan
