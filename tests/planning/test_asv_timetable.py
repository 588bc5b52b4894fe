"""The ASV timetable: refuels planned around the other AUVs' bookings of the ASV."""

from __future__ import annotations

import pytest

from cpfleet.planning.allocation import allocate
from cpfleet.planning.export import export_schedule
from cpfleet.planning.heuristic import AsvTimetable, RoutePlanner, construct_schedule
from cpfleet.planning.improve import (
    ImproveParameters,
    _Clock,
    improve_schedule,
    schedule_makespan_ms,
)
from cpfleet.planning.instance import PlanningInstance, StepKind, compile_instance
from cpfleet.planning.schedule import Schedule, Step
from cpfleet.scenarios import load_preset

#: Seconds between the programme's floating-point times and the exporter's
#: millisecond-rounded ones over a route.
TOLERANCE = 0.05


def _sail(frm: str | None, to: str) -> float:
    """ASV seconds: 10 from its start, 50 between two docks, 20 to redeploy."""
    if frm is None:
        return 10.0
    return 20.0 if frm == to else 50.0


def _table(*bookings: tuple[float, float, float, str]) -> AsvTimetable:
    return AsvTimetable(tuple(bookings), _sail, undock=5.0)


def test_no_booking_waits_for_the_sail_from_the_start_only() -> None:
    table = _table()
    assert table.earliest(0.0, "A", 30.0) == 10.0
    assert table.earliest(40.0, "A", 30.0) == 40.0


def test_a_refuel_fits_in_the_gap_before_a_booking() -> None:
    # the other AUV's refuel at B: 200 to 300 (ASV free at 300, dock at 310)
    table = _table((200.0, 300.0, 310.0, "B"))
    # 10 + 30 + sep + 50 to B <= 200: served first
    assert table.earliest(0.0, "A", 30.0) == 10.0
    # 130 + 30 + sep + 50 > 200: after the booking, 300 + 50 to A
    assert table.earliest(130.0, "A", 30.0) == 350.0
    # long after: no wait
    assert table.earliest(500.0, "A", 30.0) == 500.0


def test_the_same_dock_waits_for_its_release_and_the_redeployment() -> None:
    table = _table((200.0, 300.0, 310.0, "B"))
    # before: 10 + 30 + sep + 20 (redeploy) <= 200 and the undock (5) too
    assert table.earliest(0.0, "B", 30.0) == 10.0
    # after: max(ASV free 300 + redeploy 20, dock released 310)
    assert table.earliest(190.0, "B", 30.0) == 320.0
    late = _table((200.0, 300.0, 400.0, "B"))
    assert late.earliest(190.0, "B", 30.0) == 400.0


def test_a_gap_between_two_bookings() -> None:
    table = _table((100.0, 150.0, 160.0, "B"), (400.0, 450.0, 460.0, "B"))
    # after the first: 150 + 50 = 200; 200 + 30 + sep + 50 <= 400
    assert table.earliest(120.0, "A", 30.0) == 200.0
    # too long for the gap: after the second
    assert table.earliest(120.0, "A", 200.0) == 500.0


@pytest.mark.parametrize("dock", ["A", "B"])
def test_the_start_never_precedes_the_request_and_grows_with_it(dock: str) -> None:
    table = _table((100.0, 150.0, 160.0, "B"), (300.0, 380.0, 390.0, "A"))
    starts = [table.earliest(t / 2, dock, 40.0) for t in range(0, 1200)]
    assert all(s >= t / 2 for t, s in enumerate(starts))
    assert starts == sorted(starts)


def test_the_timetable_compares_by_its_bookings() -> None:
    assert _table((1.0, 2.0, 3.0, "A")) == AsvTimetable(((1.0, 2.0, 3.0, "A"),), lambda f, t: 0.0)
    assert _table((1.0, 2.0, 3.0, "A")) != _table((1.0, 2.0, 3.0, "B"))


# ---------------------------------------------------------------------------
# the station programme with a timetable
# ---------------------------------------------------------------------------


@pytest.fixture(scope="module")
def fleet() -> tuple[PlanningInstance, Schedule]:
    instance = compile_instance(load_preset("problem_2", robots=2), "domain")
    start = construct_schedule(instance, allocate(instance, seed=0).groups).schedule
    return instance, start


def _refuelling(start: Schedule, auv: str = "rexrov2") -> tuple[str, tuple[Step, ...]]:
    """An AUV whose route refuels (problem_2's rexrov2 may refuel one visit later)."""
    route = tuple(start.routes.get(auv, ()))
    assert any(s.kind is StepKind.REFUEL for s in route)
    return auv, route


def _first_refuel(instance: PlanningInstance, auv: str, route: tuple[Step, ...]) -> float:
    """When the first refuel of ``route`` starts, the AUV alone (s)."""
    clock = _Clock(instance)
    timelines = [clock.items(a, route if a == auv else ()) for a in clock.names]
    bookings: list[tuple[int, int, int, int, int, str]] = []
    clock.dispatch(timelines, bookings)
    return bookings[0][2] / 1000


def test_a_booked_asv_moves_the_refuel_or_charges_its_wait(
    fleet: tuple[PlanningInstance, Schedule],
) -> None:
    instance, start = fleet
    auv, route = _refuelling(start)
    planner = RoutePlanner(instance, auv)
    order = [s.group for s in route if s.group is not None]
    must = any(s.kind is StepKind.TRANSMIT for s in route)
    plain = planner.stations(order, must)
    assert plain.steps is not None
    t = _first_refuel(instance, auv, plain.steps)
    clock = _Clock(instance)
    sail = lambda f, d: clock.asv_sail(f, d) / 1000  # noqa: E731
    undock = clock.undock / 1000
    dock = next(s.waypoint for s in plain.steps if s.kind is StepKind.REFUEL)
    before = next(
        route_step.waypoint
        for route_step, nxt in zip(plain.steps, plain.steps[1:], strict=False)
        if nxt.kind is StepKind.REFUEL
    )
    action = planner._vehicle.refuel_parts(before)[1]
    moved = 0
    for length in (50, 100, 200, 400, 800, 1600, 3200):
        # the ASV serves another AUV at the dock from just before the refuel on
        busy = AsvTimetable(((t - 1, t + length, t + length, dock),), sail, undock)
        planned = planner.stations(order, must, asv=busy)
        assert planned.steps is not None
        assert planned.timetable == busy and plain.timetable is None
        kept = busy.earliest(t, dock, action) - t  # the wait of the same route
        assert kept > length
        # (t is the exporter's, its durations rounded to the millisecond)
        assert plain.estimate - 1e-6 <= planned.estimate <= plain.estimate + kept + TOLERANCE
        if planned.steps == plain.steps:
            assert planned.estimate == pytest.approx(plain.estimate + kept, abs=TOLERANCE)
        else:
            assert planned.estimate < plain.estimate + kept - TOLERANCE
            moved += 1
    assert moved  # a long enough booking moves the refuel
    # a booking after the route's end changes nothing
    late = AsvTimetable(((1e7, 1e7 + 1, 1e7 + 2, dock),), sail, undock)
    same = planner.stations(order, must, asv=late)
    assert (same.steps, same.estimate) == (plain.steps, plain.estimate)


def test_resuming_across_timetables_gives_the_fresh_route(
    fleet: tuple[PlanningInstance, Schedule],
) -> None:
    instance, start = fleet
    auv, route = _refuelling(start)
    order = [s.group for s in route if s.group is not None]
    must = any(s.kind is StepKind.TRANSMIT for s in route)
    planner = RoutePlanner(instance, auv)
    plain = planner.stations(order, must)
    assert plain.steps is not None
    t = _first_refuel(instance, auv, plain.steps)
    dock = next(s.waypoint for s in plain.steps if s.kind is StepKind.REFUEL)
    busy = AsvTimetable(((t - 1, t + 2000, t + 2000, dock),), lambda f, d: 300.0, 1.0)
    fresh = RoutePlanner(instance, auv).stations(order, must, asv=busy)
    resumed = planner.stations(order, must, resume=plain, shared=len(order), asv=busy)
    assert (resumed.steps, resumed.estimate) == (fresh.steps, fresh.estimate)
    assert 0 < plain.resume_gap(len(order), busy) < len(order)
    assert plain.resume_gap(len(order), None) == len(order)
    # and back: a plan made against the timetable resumes a plain order as fresh
    back = planner.stations(order, must, resume=resumed, shared=len(order))
    assert (back.steps, back.estimate) == (plain.steps, plain.estimate)


def test_the_search_with_timetables_is_reproducible_valid_and_never_worse(
    fleet: tuple[PlanningInstance, Schedule],
) -> None:
    instance, start = fleet
    allowed = allocate(instance, seed=0).allowed()
    params = ImproveParameters(max_work=60_000)
    runs = [
        improve_schedule(instance, start, allowed=allowed, seed=3, iterations=10**6, params=params)
        for _ in range(2)
    ]
    assert runs[0].makespan == runs[1].makespan
    assert runs[0].schedule.routes == runs[1].schedule.routes
    assert runs[0].makespan <= runs[0].start_makespan
    assert schedule_makespan_ms(instance, runs[0].schedule) == runs[0].makespan * 1000


def test_the_start_is_coordinated_before_the_first_iteration(
    fleet: tuple[PlanningInstance, Schedule],
) -> None:
    """problem_2 with 2 AUVs: the start's refuels wait for the ASV; planning each
    route around the other's bookings shortens it at iteration 0."""
    instance, start = fleet
    allowed = allocate(instance, seed=0).allowed()
    on, off = (
        improve_schedule(
            instance,
            start,
            allowed=allowed,
            iterations=1,
            params=ImproveParameters(asv_timetable=flag),
        )
        for flag in (True, False)
    )
    assert on.start_makespan == off.start_makespan
    at_zero = [m for it, m in on.trace if it == 0]
    assert len(at_zero) == 2 and at_zero[1] < on.start_makespan
    assert [m for it, m in off.trace if it == 0] == [off.start_makespan]
    assert export_schedule(instance, on.schedule).makespan == on.makespan
