"""Fixtures of the plotting tests: headless matplotlib and the simulator's test data."""

from __future__ import annotations

import sys
from collections.abc import Iterator
from pathlib import Path

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "simulator"))

from sim_fixtures import small_mission_factory, small_plan

from cpfleet.mission import Mission
from cpfleet.plan.timed_plan import TimedPlan
from cpfleet.scenarios import load_preset
from cpfleet.simulator import PlanRequest, heuristic_planner


@pytest.fixture(autouse=True)
def _close_figures() -> Iterator[None]:
    yield
    plt.close("all")


@pytest.fixture
def small() -> tuple[Mission, TimedPlan]:
    return small_mission_factory(), small_plan()


@pytest.fixture(scope="session")
def demo() -> tuple[Mission, TimedPlan]:
    mission = load_preset("demo")
    plan = heuristic_planner(mission, PlanRequest(1.0))
    assert plan is not None
    return mission, plan
