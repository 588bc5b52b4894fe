"""The CP-SAT model on tiny missions: optima, refuels, transmissions, the ASV, bounds."""

from __future__ import annotations

import math
from fractions import Fraction
from pathlib import Path

import pytest
from tiny import assert_plan_valid, brute_force_goal_orders, tiny_mission

from cpfleet.planning.export import export_schedule
from cpfleet.planning.heuristic import construct_schedule
from cpfleet.planning.instance import PlanningInstance, StepKind, compile_instance
from cpfleet.planning.routes import coverage_problems, evaluate_schedule
from cpfleet.planning.schedule import Schedule, Step
from cpfleet.solvers.ortools import CpOutcome, ProgressEvent, build_model, check_hint, solve_cp
from cpfleet.solvers.ortools.assignment import hint_pairs
from cpfleet.solvers.ortools.network import TICKS_PER_SECOND


def _everyone(instance: PlanningInstance) -> dict[str, list[int]]:
    return {
        a.name: [g.index for g in instance.groups if instance.option(a.name, g.index)]
        for a in instance.auvs
    }


def _solve(instance: PlanningInstance, **kw: object) -> CpOutcome:
    args: dict[str, object] = {
        "allowed": _everyone(instance),
        "hint": None,
        "time_limit": 5.0,
        "seed": 0,
        "workers": 1,
        "deterministic": True,
    }
    args.update(kw)
    return solve_cp(instance, **args)  # type: ignore[arg-type]


def _check_outcome(instance: PlanningInstance, out: CpOutcome) -> Fraction:
    """The schedule is complete, its routes feasible, its plan valid; returns its makespan."""
    assert out.schedule is not None and out.objective_makespan is not None
    assert coverage_problems(instance, out.schedule) == []
    for ev in evaluate_schedule(instance, out.schedule).values():
        assert ev.feasible, ev.reason
    ex = export_schedule(instance, out.schedule)
    # durations rounded up in the model: the exported plan is never longer
    assert ex.makespan <= out.objective_makespan
    assert out.lower_bound <= ex.makespan
    assert out.total_distance == ex.plan.total_distance(instance.mission)
    assert_plan_valid(instance.mission, ex.plan)
    return ex.makespan


def test_one_auv_optimum_matches_brute_force(validate_binary: Path) -> None:
    goals = (("explore", 1), ("explore", 2), ("explore", 3), ("image", 4))
    inst = compile_instance(tiny_mission(goals=goals))
    out = _solve(inst)
    assert out.status == "optimal"
    best = brute_force_goal_orders(inst, [{"rexrov1": [0, 1, 2, 3]}])
    makespan = _check_outcome(inst, out)
    assert makespan == best
    # the bound is proven and only the tick rounding is subtracted
    assert best - Fraction(1, 100) <= out.lower_bound <= best


def test_two_auvs_joint_optimum_matches_brute_force(validate_binary: Path) -> None:
    goals = (("explore", 1), ("explore", 2), ("explore", 3))
    inst = compile_instance(tiny_mission(goals=goals, auvs=2))
    out = _solve(inst)
    assert out.status == "optimal"
    allocations = []
    for mask in range(8):
        mine = [g for g in range(3) if mask >> g & 1]
        allocations.append({"rexrov1": mine, "rexrov2": [g for g in range(3) if g not in mine]})
    best = brute_force_goal_orders(inst, allocations)
    assert _check_outcome(inst, out) == best
    assert out.lower_bound <= best


def test_mission_needing_a_refuel(validate_binary: Path) -> None:
    inst = compile_instance(tiny_mission(initial_energy=25.0))
    out = _solve(inst)
    assert out.status == "optimal"
    assert out.schedule is not None
    assert out.schedule.count(StepKind.REFUEL) == 1
    _check_outcome(inst, out)


def test_mission_needing_a_transmission(validate_binary: Path) -> None:
    goals = (("image", 1), ("image", 2), ("image", 3), ("data", 0))
    inst = compile_instance(tiny_mission(goals=goals, image_capacity=2))
    out = _solve(inst)
    assert out.status == "optimal"
    assert out.schedule is not None
    route = out.schedule.routes["rexrov1"]
    sends = [i for i, s in enumerate(route) if s.kind is StepKind.TRANSMIT]
    # three units in a store of two: one send of a full store, between visits
    assert len(sends) == 1 and 0 < sends[0] < len(route) - 1
    assert route[sends[0]].send_image
    _check_outcome(inst, out)


def test_asv_serves_two_auvs_at_one_dock(validate_binary: Path) -> None:
    goals = (("explore", 1), ("explore", 2), ("explore", 3), ("explore", 4))
    m = tiny_mission(goals=goals, auvs=2, initial_energy=25.0)
    inst = compile_instance(m)
    out = _solve(inst)
    assert out.status in ("optimal", "feasible")
    assert out.schedule is not None
    refuels = [(a, s) for a, _, s in out.schedule.steps() if s.kind is StepKind.REFUEL]
    assert {a for a, _ in refuels} == {"rexrov1", "rexrov2"}
    assert {s.waypoint for _, s in refuels} == {"wp9"}
    _check_outcome(inst, out)
    # the second refuel at the dock needs the ASV's redeploy round trip
    plan = export_schedule(inst, out.schedule).plan
    legs = [a.args[1:] for a in plan.actions if a.name == "asv_wamv_navigate"]
    via = inst.redeploy_waypoint("wp9")
    assert legs == [("wp0", "wp9"), ("wp9", via), (via, "wp9")]
    # and the planned refuel starts leave room for it
    starts = sorted(s.start for _, s in refuels if s.start is not None)
    gap = inst.asv_transfer("wp9", "wp9")
    assert starts[1] - starts[0] >= gap


def test_deterministic_runs_give_the_same_schedule() -> None:
    goals = (("explore", 1), ("image", 2), ("explore", 3), ("sample", 4), ("data", 0))
    inst = compile_instance(
        tiny_mission(goals=goals, auvs=2, initial_energy=30.0, image_capacity=1)
    )
    kw = {"time_limit": 1.0, "seed": 7, "workers": 2, "deterministic": True}
    first, second = _solve(inst, **kw), _solve(inst, **kw)
    assert first.schedule is not None and second.schedule is not None
    assert first.status == second.status
    assert first.objective_makespan == second.objective_makespan
    for a in first.schedule.routes:
        r1, r2 = first.schedule.routes[a], second.schedule.routes[a]
        assert r1 == r2
        assert [s.start for s in r1] == [s.start for s in r2]


def test_group_allowed_to_nobody_is_infeasible() -> None:
    inst = compile_instance(tiny_mission())
    out = _solve(inst, allowed={"rexrov1": [0, 1]})
    assert out.status == "infeasible" and out.schedule is None
    assert out.infeasibility_reason is not None and "visit group 2" in out.infeasibility_reason


def test_unreachable_goal_is_infeasible_with_reason() -> None:
    # 17 energy units: the explore needs 15.024, navigating to wp4 8.4 + 10
    inst = compile_instance(tiny_mission(goals=(("explore", 4),), capacity=17.0, asv=False))
    out = _solve(inst)
    assert out.status == "infeasible"
    assert out.infeasibility_reason is not None and "cannot be reached" in out.infeasibility_reason


def test_energy_infeasibility_found_by_arc_pruning() -> None:
    # each visit is reachable on its own; after either one, the other is out of
    # reach even with a full battery (no ASV), so no arc links them
    goals = (("explore", 2), ("explore", 5))
    inst = compile_instance(tiny_mission(goals=goals, capacity=25.0, asv=False))
    out = _solve(inst)
    assert out.status == "infeasible" and out.schedule is None
    assert out.infeasibility_reason is not None and "energy" in out.infeasibility_reason


def test_energy_infeasibility_is_proven_and_named_by_the_diagnosis() -> None:
    # every step is possible with a full battery, the three visits in a row are not
    goals = (("explore", 1), ("explore", 2), ("explore", 3))
    inst = compile_instance(tiny_mission(goals=goals, capacity=34.0, asv=False))
    out = _solve(inst)
    assert out.status == "infeasible"
    assert out.infeasibility_reason is not None
    assert out.infeasibility_reason.startswith("infeasible because of: energy")
    # with a little more battery it is feasible
    roomy = compile_instance(tiny_mission(goals=goals, capacity=36.0, asv=False))
    assert _solve(roomy).status == "optimal"


def test_data_goal_without_a_fillable_store_is_infeasible() -> None:
    goals = (("explore", 1), ("data", 0))
    inst = compile_instance(tiny_mission(goals=goals))
    out = _solve(inst)
    assert out.status == "infeasible"
    assert out.infeasibility_reason is not None and "data goal" in out.infeasibility_reason


def test_heuristic_hint_is_complete_and_feasible() -> None:
    goals = (("explore", 1), ("image", 2), ("explore", 3), ("sample", 4), ("data", 0))
    inst = compile_instance(
        tiny_mission(goals=goals, auvs=2, initial_energy=30.0, image_capacity=1)
    )
    hint = construct_schedule(inst, {"rexrov1": [0, 1], "rexrov2": [2, 3]}).schedule
    allowed = hint.allocation()
    assert check_hint(inst, allowed, hint) == "OPTIMAL"
    built, assignment = build_model(inst, allowed, hint)
    assert assignment is not None and assignment.feasible
    # every variable that is not a constant gets a hint
    hinted = {v.index for v, _ in hint_pairs(assignment, built.network, built.variables)}
    proto = built.model.proto
    free = {
        i
        for i, v in enumerate(proto.variables)
        if not (len(v.domain) == 2 and v.domain[0] == v.domain[1])
    }
    assert free <= hinted
    out = _solve(inst, allowed=allowed, hint=hint)
    assert out.hint_used and out.hint_feasible
    assert out.objective_makespan is not None
    assert out.objective_makespan <= export_schedule(inst, hint).makespan + Fraction(1, 100)


def test_infeasible_hint_is_reported_and_repaired() -> None:
    inst = compile_instance(tiny_mission(initial_energy=25.0))
    # no refuel: the route runs out of energy
    bad = Schedule({"rexrov1": tuple(Step.goal(g.index, g.waypoint) for g in inst.groups)})
    out = _solve(inst, hint=bad)
    assert out.hint_used and out.hint_feasible is False
    assert any("hint breaks" in n for n in out.notes)
    assert out.status == "optimal"


def test_progress_events_and_trace() -> None:
    inst = compile_instance(tiny_mission(initial_energy=25.0))
    events: list[ProgressEvent] = []
    out = _solve(inst, progress=events.append)
    assert events and out.trace
    for e in events:  # the pipeline's one progress type: no plan yet is an infinite objective
        assert e.phase == "cp-sat" and e.bound >= 0
        if math.isfinite(e.objective):
            assert e.bound <= e.objective
            assert 0 <= e.gap <= 1
        else:
            assert math.isinf(e.gap)
    assert out.first_solution_seconds is not None
    assert out.first_solution_seconds <= out.solve_seconds
    assert out.trace[-1].objective == float(out.objective_makespan)


def test_times_are_whole_ticks_and_ordered() -> None:
    goals = (("explore", 1), ("explore", 2), ("data", 0), ("image", 3))
    inst = compile_instance(tiny_mission(goals=goals, image_capacity=1))
    out = _solve(inst)
    assert out.schedule is not None
    for route in out.schedule.routes.values():
        starts = [s.start for s in route if s.start is not None]
        assert len(starts) == len(route)
        assert all((s * TICKS_PER_SECOND).denominator == 1 for s in starts)
        assert starts == sorted(starts)


def test_misuse_raises() -> None:
    inst = compile_instance(tiny_mission())
    with pytest.raises(ValueError, match="time_limit"):
        _solve(inst, time_limit=0.0)
    with pytest.raises(ValueError, match="workers"):
        _solve(inst, workers=0)
    with pytest.raises(ValueError, match="unknown AUV"):
        _solve(inst, allowed={"nobody": [0]})


def test_copy_caps_never_fall_below_what_the_stores_and_one_dock_force() -> None:
    from cpfleet.solvers.ortools.bounds import copy_counts

    # 4 image goals with 1-unit stores force 3 sends before the data goal's
    goals = (("image", 1), ("image", 2), ("image", 3), ("image", 4), ("data", 0))
    inst = compile_instance(tiny_mission(goals=goals, image_capacity=1, initial_energy=25.0))
    allowed = _everyone(inst)
    counts = copy_counts(inst, allowed, max_tc_copies=1, max_dock_copies=1)
    assert counts.tcs["rexrov1"] >= 3
    assert any("TC copies capped at 3" in n for n in counts.notes)
    roomy = copy_counts(inst, allowed)
    # a single dock takes every estimated refuel even under a cap of 1 per dock
    assert sum(counts.docks["rexrov1"].values()) == sum(roomy.docks["rexrov1"].values())


def test_infeasible_model_with_capped_copies_is_unknown_not_infeasible(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    import cpfleet.solvers.ortools.solve as cp_solve
    from cpfleet.solvers.ortools.bounds import CopyCounts, copy_counts

    inst = compile_instance(tiny_mission(initial_energy=25.0))  # needs a refuel

    def without_docks(note: str) -> object:
        """``copy_counts`` with no dock copies, reporting ``note`` as a cap."""

        def counts(instance: PlanningInstance, allowed: object, hint: object) -> CopyCounts:
            real = copy_counts(instance, allowed, hint)  # type: ignore[arg-type]
            docks = {a: dict.fromkeys(ds, 0) for a, ds in real.docks.items()}
            return CopyCounts(docks=docks, tcs=real.tcs, notes=(note,) if note else ())

        return counts

    # no cap reported: an infeasible model is a proof for the route model
    monkeypatch.setattr(cp_solve, "copy_counts", without_docks(""))
    assert _solve(inst).status == "infeasible"
    # a cap that bites: no proof, the outcome is unknown and says why
    monkeypatch.setattr(cp_solve, "copy_counts", without_docks("dock copies capped at 0"))
    out = _solve(inst)
    assert out.status == "unknown"
    assert out.schedule is None
    assert out.infeasibility_reason is not None
    assert "capped" in out.infeasibility_reason
    assert "none is ruled out" in out.infeasibility_reason
