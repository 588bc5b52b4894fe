"""Tracks, ground speed through a current, and acceleration-limited motion."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from cpfleet.simulator.kinematics import (
    MotionProfile,
    Track,
    ground_speeds,
    water_speeds_for_headway,
)


def test_line_track_is_scaled_to_the_given_length() -> None:
    track = Track.line((0.0, 0.0), (3.0, 4.0), length=10.0)
    assert track.length == pytest.approx(10.0)
    x, y = track.position(np.array([0.0, 5.0, 10.0, 12.0]))
    np.testing.assert_allclose(x, [0.0, 1.5, 3.0, 3.0])
    np.testing.assert_allclose(y, [0.0, 2.0, 4.0, 4.0])


def test_circle_track_has_the_perimeter_and_closes() -> None:
    track = Track.circle((5.0, 5.0), heading=0.0, perimeter=50.24, segments=72)
    assert track.length == pytest.approx(50.24)
    np.testing.assert_allclose(track.points[0], (5.0, 5.0))
    np.testing.assert_allclose(track.points[-1], (5.0, 5.0))
    r = 50.24 / (2 * math.pi)
    centre = np.array([5.0, 5.0 + r])  # left of heading 0 (east)
    dist = np.hypot(*(track.points - centre).T)
    np.testing.assert_allclose(dist, r, atol=1e-9)
    # it starts along the heading
    assert track.directions[0][0] > 0.99


def test_ground_speed_head_tail_and_cross_current() -> None:
    east = np.array([[1.0, 0.0]])
    s = np.array([0.5])
    assert ground_speeds(east, s, np.array([-0.1, 0.0]))[0] == pytest.approx(0.4)
    assert ground_speeds(east, s, np.array([0.1, 0.0]))[0] == pytest.approx(0.6)
    assert ground_speeds(east, s, np.array([0.0, 0.3]))[0] == pytest.approx(0.4)
    assert math.isnan(ground_speeds(east, s, np.array([0.0, 0.6]))[0])


@settings(deadline=None, suppress_health_check=[HealthCheck.too_slow])  # no time limits
@given(
    angle=st.floats(0, 2 * math.pi),
    cu=st.floats(-0.3, 0.3),
    cv=st.floats(-0.3, 0.3),
    g=st.floats(0.05, 1.0),
)
def test_headway_speed_gives_the_ground_speed(angle: float, cu: float, cv: float, g: float) -> None:
    u = np.array([[math.cos(angle), math.sin(angle)]])
    c = np.array([cu, cv])
    s = water_speeds_for_headway(u, c, g)
    got = ground_speeds(u, s, c)[0]
    # at least g; exactly g unless the along-track current alone exceeds it
    assert got >= g - 1e-9
    if g >= float(u[0] @ c) + 1e-9:
        assert got == pytest.approx(g, abs=1e-9)


def test_trapezoid_duration() -> None:
    # cruise 0.5 m/s, a = 0.1: 2.5 s and 1.25 m to accelerate and to brake
    p = MotionProfile.build(np.array([30.0]), np.array([0.5]), 0.1)
    assert p.duration == pytest.approx(30.0 / 0.5 + 0.5 / 0.1)
    assert p.arc_length(np.array([p.duration]))[0] == pytest.approx(30.0)


def test_triangle_duration_when_too_short_to_cruise() -> None:
    p = MotionProfile.build(np.array([1.0]), np.array([0.5]), 0.1)
    assert p.duration == pytest.approx(2 * math.sqrt(1.0 / 0.1))
    assert float(p.v_peak[0]) < 0.5


def test_unlimited_acceleration_is_pure_cruise() -> None:
    p = MotionProfile.build(np.array([10.0, 5.0]), np.array([0.5, 0.25]), math.inf)
    assert p.duration == pytest.approx(10.0 / 0.5 + 5.0 / 0.25)


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    lengths=st.lists(st.floats(0.0, 50.0), min_size=1, max_size=8),
    caps=st.lists(st.floats(0.05, 1.5), min_size=8, max_size=8),
    a=st.floats(0.01, 2.0),
)
def test_profile_respects_caps_and_acceleration(
    lengths: list[float], caps: list[float], a: float
) -> None:
    n = len(lengths)
    lens = np.array(lengths)
    g = np.array(caps[:n])
    p = MotionProfile.build(lens, g, a)
    t = np.linspace(0.0, p.duration, 400)
    s = p.arc_length(t)
    assert np.all(np.diff(s) >= -1e-9)
    assert s[-1] == pytest.approx(lens.sum(), abs=1e-6)
    assert np.all(p.v_in <= g + 1e-9) and np.all(p.v_out <= g + 1e-9)
    assert np.all(p.v_peak <= g + 1e-9)
    assert p.v_in[0] == 0.0 and p.v_out[-1] == 0.0
    # never faster than the fastest cap: covered distance bounded by cap * time
    assert np.all(np.diff(s) <= float(g.max()) * np.diff(t) + 1e-6)


def test_bad_profile_inputs_raise() -> None:
    with pytest.raises(ValueError, match="caps"):
        MotionProfile.build(np.array([1.0]), np.array([0.0]), 0.1)
    with pytest.raises(ValueError, match="acceleration"):
        MotionProfile.build(np.array([1.0]), np.array([0.5]), 0.0)
    with pytest.raises(ValueError, match="segments"):
        Track.circle((0.0, 0.0), 0.0, 10.0, segments=2)
