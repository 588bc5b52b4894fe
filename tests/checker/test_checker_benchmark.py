"""The speed benchmark's generated plan is valid (timing itself is not tested)."""

from __future__ import annotations

import importlib.util
from pathlib import Path
from types import ModuleType

import pytest

from cpfleet.checker import check_plan
from cpfleet.resources import domain_path

SCRIPT = Path(__file__).resolve().parents[2] / "benchmarks" / "check_speed.py"


def _module() -> ModuleType:
    spec = importlib.util.spec_from_file_location("check_speed", SCRIPT)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_generated_plan_is_valid_and_sized() -> None:
    problem, plan = _module().generate(2, 5)
    assert len(plan) == 2 * (3 * 5 + 1)
    result = check_plan(domain_path(), problem, plan)
    assert result.valid, result.report()


def test_benchmark_runs(capsys: pytest.CaptureFixture[str]) -> None:
    assert _module().main(["--auvs", "2", "--targets", "3", "--repeat", "1"]) == 0
    out = capsys.readouterr().out
    assert out.startswith("plan: 20 actions, 40 happenings")
    assert "check_plan from parsed inputs" in out
