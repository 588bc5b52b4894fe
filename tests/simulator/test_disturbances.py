"""Fault specifications, the current, and their validation."""

from __future__ import annotations

from fractions import Fraction

import numpy as np
import pytest

from cpfleet.exceptions import CpfleetInputError
from cpfleet.plan.timed_plan import TimedAction
from cpfleet.simulator import (
    BatteryFault,
    DelayFault,
    Disturbances,
    Perturbation,
    SeaCurrent,
    parse_current,
    parse_fault,
)


def test_parse_battery_fault() -> None:
    assert parse_fault("battery:rexrov1:2.5@300") == BatteryFault("rexrov1", 2.5, 300.0)
    assert parse_fault("battery:rexrov1:2") == BatteryFault("rexrov1", 2.0, 0.0)


def test_parse_delay_fault() -> None:
    f = parse_fault("delay:rexrov_take_image,rexrov1:3")
    assert isinstance(f, DelayFault)
    assert f.words == ("rexrov_take_image", "rexrov1") and f.factor == 3.0 and f.count is None
    g = parse_fault("delay:#12:2:1")
    assert isinstance(g, DelayFault) and g.index == 12 and g.count == 1
    h = parse_fault("delay:(rexrov_navigate rexrov2 wp1 wp2):1.5")
    assert isinstance(h, DelayFault) and h.words == ("rexrov_navigate", "rexrov2", "wp1", "wp2")


@pytest.mark.parametrize(
    "spec",
    [
        "",
        "battery",
        "battery:rexrov1",
        "battery:rexrov1:x",
        "battery:rexrov1:-2",
        "battery:rexrov1:2@-5",
        "battery::2",
        "delay:#x:2",
        "delay:#-1:2",
        "delay::2",
        "delay:rexrov_navigate:0",
        "delay:rexrov_navigate:2:0",
        "speed:rexrov1:2",
    ],
)
def test_bad_fault_specs_raise(spec: str) -> None:
    with pytest.raises(CpfleetInputError):
        parse_fault(spec)


@pytest.mark.parametrize("text", ["x", "1", "1,2,3", "a,b", "nan,0", "inf,0"])
def test_bad_currents_raise(text: str) -> None:
    with pytest.raises(CpfleetInputError, match="current"):
        parse_current(text)


def test_parse_current() -> None:
    c = parse_current(" 0.05 , -0.02 ")
    assert c == SeaCurrent(0.05, -0.02)
    assert c.speed == pytest.approx(np.hypot(0.05, 0.02))


def test_validation_raises() -> None:
    with pytest.raises(CpfleetInputError, match="factor"):
        BatteryFault("rexrov1", 0.0)
    with pytest.raises(CpfleetInputError, match="sigma"):
        Perturbation(speed_sigma=-0.1)
    with pytest.raises(CpfleetInputError, match="must be"):
        SeaCurrent(float("nan"), 0.0)


def test_delay_matching_and_count() -> None:
    nav = TimedAction(Fraction(0), "rexrov_navigate", ("rexrov1", "wp0", "wp1"), Fraction(10))
    img = TimedAction(
        Fraction(0), "rexrov_take_image", ("rexrov1", "ob1", "wp1", "cam1"), Fraction(20)
    )
    d = Disturbances(faults=[DelayFault("rexrov_navigate rexrov1", 3.0, count=1)])
    assert d.delay_factor(img, 1) == 1.0
    assert d.delay_factor(nav, 0) == 3.0
    assert d.delay_factor(nav, 0) == 1.0  # count used up
    by_index = Disturbances(faults=[DelayFault("#1", 2.0)])
    assert by_index.delay_factor(img, 1) == 2.0
    assert by_index.delay_factor(img, None) == 1.0


def test_battery_drain_factor_from_onset() -> None:
    d = Disturbances(
        faults=[BatteryFault("rexrov1", 2.0, 100.0), BatteryFault("rexrov1", 1.5, 200.0)]
    )
    np.testing.assert_allclose(d.drain_factor("rexrov1", np.array([50.0, 150.0, 250.0])), [1, 2, 3])
    assert d.drain_factor_at("rexrov2", 500.0) == 1.0
    with pytest.raises(CpfleetInputError, match="unknown vehicle"):
        d.check_vehicles(["rexrov2"])


def test_perturbation_is_seeded() -> None:
    a = Disturbances(perturbation=Perturbation(0.1, 0.1, 0.02), seed=7)
    b = Disturbances(perturbation=Perturbation(0.1, 0.1, 0.02), seed=7)
    assert [a.speed_factor() for _ in range(5)] == [b.speed_factor() for _ in range(5)]
    np.testing.assert_array_equal(a.current_vector(), b.current_vector())
    assert Disturbances().speed_factor() == 1.0
