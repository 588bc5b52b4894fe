"""The routing relaxation's lower bound and the storage-aware relaxed orders."""

from __future__ import annotations

import itertools
from dataclasses import replace
from fractions import Fraction
from typing import Any

import numpy as np
import pytest
from tiny import brute_force_goal_orders, brute_force_routes, tiny_mission

from cpfleet.pipeline import simple_lower_bound
from cpfleet.planning.heuristic import construct_schedule
from cpfleet.planning.instance import PlanningInstance, compile_instance
from cpfleet.planning.routes import evaluate_route
from cpfleet.solvers.ortools import solve_cp
from cpfleet.solvers.ortools.ordering import relaxed_orders
from cpfleet.solvers.ortools.relaxation import (
    RefuelTerms,
    StoreTerms,
    asv_bound,
    least_sends,
    metric_closure,
    refuel_detours,
    refuel_floor,
    refuel_stops,
    relaxation_bound,
    store_walk_bound,
    walk_bound,
)


def _everyone(instance: PlanningInstance) -> dict[str, list[int]]:
    return {
        a.name: [g.index for g in instance.groups if instance.option(a.name, g.index)]
        for a in instance.auvs
    }


def test_least_sends_is_the_store_arithmetic() -> None:
    assert least_sends(0, 5, 5) == 0  # filled exactly at the end: no send needed
    assert least_sends(0, 6, 5) == 1
    assert least_sends(0, 13, 5) == 2
    assert least_sends(3, 3, 5) == 1
    assert least_sends(0, 0, 5) == 0


def test_walk_bound_on_a_line() -> None:
    # waypoints on a line at 0, 10, 20 and a TC at -5
    xs = np.array([0.0, 10.0, 20.0, -5.0])
    closure = np.abs(xs[:, None] - xs[None, :])
    plain = walk_bound([0], [1, 2], None, 0, [False], closure, time_limit=1.0)
    assert plain is not None and plain.optimal and plain.length == 20
    # one run at the TC between the visits: 0 -> 10 -> TC -> 20 (10 + 15 + 25)
    one = walk_bound([0], [1, 2], 3, 1, [False], closure, time_limit=1.0)
    assert one is not None and one.length == 50
    # a run needs a visit after it, and two runs cannot be adjacent
    assert walk_bound([0], [1], 3, 1, [False], closure, time_limit=1.0) is None
    two = walk_bound([0], [1, 2, 2], 3, 2, [False], closure, time_limit=1.0)
    # 0 -> 10 -> TC -> 20 -> TC -> 20
    assert two is not None and two.length == 10 + 15 + 25 + 25 + 25
    # two walks from the same start: the second may stay empty, or not
    free = walk_bound([0, 0], [1, 2], None, 0, [False, False], closure, time_limit=1.0)
    busy = walk_bound(
        [0, 0], [1, 2], None, 0, [False, False], closure, time_limit=1.0, nonempty=True
    )
    assert free is not None and free.length == 20
    assert busy is not None and busy.length == 30


def _stores(image: list[int], capacity: int, starts: int = 1) -> StoreTerms:
    return StoreTerms(
        image=image,
        sample=[0] * len(image),
        image_capacity=capacity,
        sample_capacity=5,
        initial_image=[0] * starts,
        initial_sample=[0] * starts,
    )


def test_store_walk_bound_splits_a_cluster_the_store_cannot_hold() -> None:
    # start and TC at 0, three images at 100, one at -100, a store of two
    xs = np.array([0.0, 100.0, -100.0])
    closure = np.abs(xs[:, None] - xs[None, :])
    nodes = [1, 1, 1, 2]
    # one run is enough for the count: 0 -> 100 (x3) -> TC -> -100
    plain = walk_bound([0], nodes, 0, 1, [False], closure, time_limit=1.0)
    assert plain is not None and plain.optimal and plain.length == 300
    # but a segment holds two images: the cluster is split by the run, and
    # one of its visits is reached from the far side (0 -> 100 -> 0 -> 100 -> -100)
    kept = store_walk_bound([0], nodes, 0, _stores([1, 1, 1, 1], 2), closure, time_limit=2.0)
    assert kept is not None and kept.optimal and kept.length == 500
    # a store of four holds them all: no run, the plain path
    roomy = store_walk_bound([0], nodes, 0, _stores([1, 1, 1, 1], 4), closure, time_limit=2.0)
    assert roomy is not None and roomy.length == 300
    # two walks from 0 with a store of two each: 0 -> 100 -> 100 and
    # 0 -> 100 -> -100 without a run (100 + 300), or 0 -> -100 and the
    # cluster with a run (100 + 300); the plain walks take 200 (no run)
    two = store_walk_bound(
        [0, 0], nodes, 0, _stores([1, 1, 1, 1], 2, starts=2), closure, time_limit=2.0
    )
    assert two is not None and two.optimal and two.length == 400


def test_store_walk_bound_rejects_stores_that_do_not_fit_the_nodes() -> None:
    closure = np.zeros((2, 2))
    with pytest.raises(ValueError, match="one image and one sample count per node"):
        store_walk_bound([0], [1, 1], 0, _stores([1], 2), closure, time_limit=1.0)
    with pytest.raises(ValueError, match="one initial image and sample level per start"):
        store_walk_bound([0, 0], [1], 0, _stores([1], 2), closure, time_limit=1.0)
    # a visit no store holds: no walk
    assert store_walk_bound([0], [1], 0, _stores([3], 2), closure, time_limit=1.0) is None


def test_the_stores_raise_the_bound_to_the_brute_force_optimum() -> None:
    # four images in a store of two: the plain walk sends wherever it likes,
    # the store walk only after two images, which the optimum does too
    inst = compile_instance(tiny_mission(**CASES["stores"]))  # type: ignore[arg-type]
    groups = [g.index for g in inst.groups]
    best = brute_force_routes(inst, "rexrov1", groups)
    relax = relaxation_bound(inst, {"rexrov1": groups})
    index, closure = metric_closure(inst)
    vehicle = inst.mission.auv("rexrov1")
    nodes = [index[inst.groups[g].waypoint] for g in groups]
    tc = index["wp8"]
    plain = walk_bound([index[vehicle.start]], nodes, tc, 1, [False], closure, time_limit=1.0)
    assert plain is not None and relax.walks["rexrov1"].length > plain.length
    assert relax.makespan <= best
    # within the milliseconds the exported durations may lose to rounding
    assert best - relax.makespan < 1


def test_a_store_walk_node_counts_one_unit_of_the_store_that_fills_more_often() -> None:
    # ob_1 collects an image and a sample; a domain plan may send between the
    # two, so its node counts one of them: the images' (three in a store of
    # one fill more often than two samples in a store of five)
    from cpfleet.solvers.ortools.relaxation import _Pool, _store_terms

    goals = (("image", 1), ("sample", 1), ("image", 2), ("image", 3), ("sample", 3))
    inst = compile_instance(tiny_mission(goals=goals, image_capacity=1))
    groups = tuple(g.index for g in inst.groups)
    assert len(groups) == 3
    terms = _store_terms(inst, _Pool(("rexrov1",), groups))
    assert terms is not None
    assert list(terms.image) == [1, 1, 1] and list(terms.sample) == [0, 0, 0]
    assert all(i + s <= 1 for i, s in zip(terms.image, terms.sample, strict=True))
    # nothing fills (a store of five): no store walk
    roomy = compile_instance(tiny_mission(goals=goals, image_capacity=5))
    assert _store_terms(roomy, _Pool(("rexrov1",), groups)) is None


def test_metric_closure_is_shortest_paths() -> None:
    inst = compile_instance(tiny_mission())
    index, closure = metric_closure(inst)
    n = len(index)
    for i, j, k in itertools.product(range(n), repeat=3):
        assert closure[i, j] <= closure[i, k] + closure[k, j] + 1e-9
    assert closure[index["wp0"], index["wp1"]] == pytest.approx(30.0)


CASES = {
    "explores": {"goals": (("explore", 1), ("explore", 2), ("explore", 3))},
    "one refuel": {
        "goals": (("explore", 1), ("explore", 2), ("explore", 3)),
        "initial_energy": 25.0,
    },
    "transmissions": {
        "goals": (("image", 1), ("image", 2), ("image", 3), ("sample", 4)),
        "image_capacity": 1,
    },
    "both": {
        "goals": (("image", 1), ("explore", 2), ("image", 3)),
        "image_capacity": 1,
        "initial_energy": 30.0,
    },
    # four images in a store of two: the run must split them two and two
    "stores": {
        "goals": (("image", 1), ("image", 2), ("image", 4), ("image", 5)),
        "image_capacity": 2,
    },
}


@pytest.mark.parametrize("case", sorted(CASES))
def test_bound_is_at_most_the_brute_force_optimum(case: str) -> None:
    inst = compile_instance(tiny_mission(**CASES[case]))  # type: ignore[arg-type]
    groups = [g.index for g in inst.groups]
    best = brute_force_routes(inst, "rexrov1", groups)
    relax = relaxation_bound(inst, {"rexrov1": groups})
    assert 0 < relax.makespan <= best
    assert relax.per_auv["rexrov1"] == relax.makespan
    # and it is a real bound: above the simple one, within 10 % of the optimum
    assert relax.makespan >= simple_lower_bound(inst, {"rexrov1": groups})
    assert relax.makespan >= best * Fraction(9, 10)


def test_bound_counts_the_forced_transmissions_and_refuels() -> None:
    inst = compile_instance(tiny_mission(**CASES["both"]))  # type: ignore[arg-type]
    groups = [g.index for g in inst.groups]
    relax = relaxation_bound(inst, {"rexrov1": groups})
    # two image units in a store of one: one run at the TC; 30 % of the battery: a refuel
    assert relax.runs["rexrov1"] == 1
    assert relax.refuels["rexrov1"] == 1
    assert relax.walks["rexrov1"].optimal


def test_fleet_bound_is_at_most_the_joint_optimum() -> None:
    goals = (("explore", 1), ("explore", 2), ("explore", 3))
    inst = compile_instance(tiny_mission(goals=goals, auvs=2))
    allocations = []
    for mask in range(8):
        mine = [g for g in range(3) if mask >> g & 1]
        allocations.append({"rexrov1": mine, "rexrov2": [g for g in range(3) if g not in mine]})
    best = brute_force_goal_orders(inst, allocations)
    relax = relaxation_bound(inst, _everyone(inst))
    assert relax.per_auv == {}  # nobody is forced to do a group
    assert 0 < relax.fleet == relax.makespan <= best
    # with a fixed allocation the per-AUV bounds apply
    ga = {"rexrov1": [0], "rexrov2": [1, 2]}
    best_ga = brute_force_goal_orders(inst, [ga])
    relax_ga = relaxation_bound(inst, ga)
    assert relax_ga.makespan == max(relax_ga.per_auv.values()) <= best_ga


def test_the_data_goal_bounds_by_the_auv_whose_route_gains_least_by_sending() -> None:
    # neither AUV's store forces a send, but the data goal needs one: whichever
    # AUV sends sails to the TC, so the bound is the least over the AUVs of the
    # route with a send beside the others' routes (brute force over every route)
    goals = (("image", 1), ("explore", 2), ("image", 4), ("data", 0))
    inst = compile_instance(tiny_mission(goals=goals, auvs=2, image_capacity=1))
    ga = {"rexrov1": [0, 1], "rexrov2": [2]}
    route = {(a, sends): brute_force_routes(inst, a, gs, transmits=sends)
             for a, gs in ga.items() for sends in (False, True)}  # fmt: skip
    best = min(
        max(route["rexrov1", True], route["rexrov2", False]),
        max(route["rexrov2", True], route["rexrov1", False]),
    )
    relax = relaxation_bound(inst, ga)
    assert relax.runs == {"rexrov1": 0, "rexrov2": 0}  # no store forces a send
    assert max(relax.per_auv.values()) < route["rexrov1", True]
    assert relax.makespan == relax.sender <= best
    assert relax.sender >= best * Fraction(99, 100)
    # without a data goal no AUV need send
    plain = compile_instance(tiny_mission(goals=goals[:3], auvs=2, image_capacity=1))
    relax_plain = relaxation_bound(plain, ga)
    assert relax_plain.sender == 0
    assert relax_plain.makespan == max(relax_plain.per_auv.values())
    # with a group open to both AUVs, one without forced groups may send: no such bound
    open_ = relaxation_bound(inst, {"rexrov1": [0, 1, 2], "rexrov2": [2]})
    assert open_.sender == 0


def test_solve_cp_reports_at_least_the_relaxation_bound() -> None:
    inst = compile_instance(tiny_mission(**CASES["transmissions"]))  # type: ignore[arg-type]
    allowed = _everyone(inst)
    relax = relaxation_bound(inst, allowed)
    out = solve_cp(
        inst, allowed=allowed, hint=None, time_limit=3.0, seed=0, workers=1, deterministic=True
    )
    assert out.status == "optimal" and out.objective_makespan is not None
    assert relax.makespan <= out.lower_bound <= out.objective_makespan


def test_relaxed_orders_follow_the_stores() -> None:
    inst = compile_instance(tiny_mission(**CASES["transmissions"]))  # type: ignore[arg-type]
    groups = [g.index for g in inst.groups]
    hint = construct_schedule(inst, {"rexrov1": groups}).schedule
    (result,) = relaxed_orders(
        inst,
        {"rexrov1": groups},
        hint.routes,
        time_limit=2.0,
        seed=0,
        workers=1,
        deterministic=True,
    )
    assert sorted(result.order) == groups
    assert result.optimal and result.objective is not None
    # each send happens with its store exactly full, and the stores never overflow
    vehicle = inst.mission.auv("rexrov1")
    image = sample = 0
    sends = {position: (i, s) for position, i, s in result.sends}
    for position, g in enumerate(result.order, start=1):
        option = inst.option("rexrov1", g)
        assert option is not None
        image += option.image_units
        sample += option.sample_units
        assert image <= vehicle.image_capacity and sample <= vehicle.sample_capacity
        send_i, send_s = sends.get(position, (False, False))
        if send_i:
            assert image == vehicle.image_capacity
            image = 0
        if send_s:
            assert sample == vehicle.sample_capacity
            sample = 0
    # the heuristic completes the order into a valid route
    built = construct_schedule(inst, {"rexrov1": groups}, orders={"rexrov1": result.order})
    assert evaluate_route(inst, "rexrov1", built.schedule.routes["rexrov1"]).feasible


def test_relaxed_orders_skip_a_model_too_big_to_build_in_its_share(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    # The skip is asserted on the models built, not on the seconds taken
    # (benchmarks/skip_speed.py times it): a spy stands in for the model.
    import cpfleet.solvers.ortools.ordering as ordering
    from cpfleet.planning.allocation import allocate
    from cpfleet.scenarios import sweep_mission
    from cpfleet.solvers.ortools.ordering import (
        ORDER_MAX_BUILD_SHARE,
        ORDER_SECONDS_PER_ARC,
        OrderResult,
        order_arcs,
    )

    inst = compile_instance(sweep_mission(30, 1))
    groups = sorted(allocate(inst, seed=0).groups["rexrov1"])
    arcs = order_arcs(inst, "rexrov1", groups)
    assert arcs > 30_000  # 150 groups and the TC copies its stores force
    built: list[float] = []

    def spy(_inst: object, auv: str, *args: object, time_limit: float, **kw: object) -> object:
        built.append(time_limit)
        return OrderResult(auv, (), (), None, False, 0.0)

    monkeypatch.setattr(ordering, "_route_order", spy)
    threshold = arcs * ORDER_SECONDS_PER_ARC / ORDER_MAX_BUILD_SHARE

    def relaxed(share: float) -> OrderResult:
        (result,) = relaxed_orders(
            inst,
            {"rexrov1": groups},
            {},
            time_limit=share,
            seed=0,
            workers=1,
            deterministic=False,
        )
        return result

    result = relaxed(0.9 * threshold)
    assert built == []  # skipped: no model built
    assert result.order == () and result.objective is None and result.deterministic_time == 0
    relaxed(1.1 * threshold)
    assert built == [pytest.approx(1.1 * threshold)]  # a share that fits builds it


def test_deterministic_runs_with_a_hint_give_the_same_schedule() -> None:
    # the hint goes through the relaxed orders and the per-AUV subproblems
    goals = (("image", 1), ("explore", 2), ("image", 3), ("sample", 4), ("data", 0))
    inst = compile_instance(
        tiny_mission(goals=goals, auvs=2, initial_energy=30.0, image_capacity=1)
    )
    hint = construct_schedule(inst, {"rexrov1": [0, 1], "rexrov2": [2, 3]}).schedule
    runs = [
        solve_cp(
            inst,
            allowed=allowed,
            hint=hint,
            time_limit=1.0,
            seed=3,
            workers=2,
            deterministic=True,
        )
        for allowed in (_everyone(inst), _everyone(inst), hint.allocation(), hint.allocation())
    ]
    for first, second in (runs[:2], runs[2:]):
        assert first.schedule is not None and second.schedule is not None
        assert first.objective_makespan == second.objective_makespan
        assert first.lower_bound == second.lower_bound
        for a in first.schedule.routes:
            r1, r2 = first.schedule.routes[a], second.schedule.routes[a]
            assert r1 == r2
            assert [s.start for s in r1] == [s.start for s in r2]


@pytest.mark.parametrize("case", sorted(CASES))
def test_refuels_on_the_legs_bound_at_least_as_high_and_still_below_the_optimum(
    case: str,
) -> None:
    inst = compile_instance(tiny_mission(**CASES[case]))  # type: ignore[arg-type]
    groups = [g.index for g in inst.groups]
    best = brute_force_routes(inst, "rexrov1", groups)
    legs = relaxation_bound(inst, {"rexrov1": groups}, time_limit=4.0)
    least = relaxation_bound(inst, {"rexrov1": groups}, time_limit=4.0, refuel_legs=False)
    assert least.makespan <= legs.makespan <= best


def test_refuels_on_the_legs_pay_the_detour_to_the_dock() -> None:
    # a dock far off the tour: the least detour is still large, and the legs
    # bound charges it for the refuel the battery forces
    mission = tiny_mission(initial_energy=25.0, dock=(45.0, -60.0))
    inst = compile_instance(mission)
    groups = [g.index for g in inst.groups]
    legs = relaxation_bound(inst, {"rexrov1": groups}, time_limit=4.0)
    least = relaxation_bound(inst, {"rexrov1": groups}, time_limit=4.0, refuel_legs=False)
    assert legs.refuels["rexrov1"] >= 1
    assert legs.makespan >= least.makespan
    assert legs.makespan <= brute_force_routes(inst, "rexrov1", groups)


def test_walk_bound_with_refuel_terms_places_the_refuel_on_the_cheapest_leg() -> None:
    # waypoints on a line at 0, 10, 20; a dock at 12 serves every waypoint
    xs = np.array([0.0, 10.0, 20.0, 12.0])
    closure = np.abs(xs[:, None] - xs[None, :])
    terms = RefuelTerms(
        stops=((0, 3), (1, 3), (2, 3)),
        after=Fraction(12),
        rate=Fraction(1),
        rest=Fraction(0),  # 20 m of travel and a detour need two refuels of 12
        refuel_metres=Fraction(0),
    )
    walk = walk_bound([0], [1, 2], None, 0, [False], closure, time_limit=2.0, refuel=terms)
    assert walk is not None and walk.optimal and walk.refuels == 2
    # 0 -> 10 -> 20 (20 m) with two refuels: from 10 into 20 (detour 0) and
    # from 0 into 10 (detour 12 + 2 - 10 = 4, less a centimetre for round-off)
    assert walk.length == Fraction(2399, 100)
    plain = walk_bound([0], [1, 2], None, 0, [False], closure, time_limit=2.0)
    assert plain is not None and plain.length == 20


def test_asv_bound_is_its_chain_of_sailings_and_refuels() -> None:
    inst = compile_instance(tiny_mission(auvs=2, initial_energy=25.0))
    assert asv_bound(inst, 0) == 0
    one = asv_bound(inst, 1)
    two = asv_bound(inst, 2)
    first = inst.asv_transfer(None, "wp9")
    recharge = inst.refuel_duration("rexrov1", "wp0", "wp0")
    undock = inst.undock_duration()
    assert one == first + recharge + undock - Fraction(4, 1000)
    # a second refuel at the one dock: the redeploy round trip in between
    assert two == first + 2 * recharge + inst.asv_transfer("wp9", "wp9") + undock - Fraction(
        7, 1000
    )
    assert asv_bound(compile_instance(tiny_mission(asv=False)), 3) == 0


def test_asv_bound_holds_against_the_optimum_of_two_auvs_that_both_refuel() -> None:
    goals = (("explore", 1), ("explore", 2))
    inst = compile_instance(tiny_mission(goals=goals, auvs=2, initial_energy=10.0))
    ga = {"rexrov1": [0], "rexrov2": [1]}
    relax = relaxation_bound(inst, ga, time_limit=4.0)
    assert relax.fleet_refuels >= 2
    out = solve_cp(
        inst, allowed=ga, hint=None, time_limit=10.0, seed=0, workers=1, deterministic=True
    )
    assert out.status == "optimal" and out.objective_makespan is not None
    assert 0 < relax.asv <= relax.makespan <= out.objective_makespan


def test_a_refuel_after_a_pure_navigation_may_use_a_dock_on_the_way() -> None:
    # a line: p at 0, q at 20, p's dock at -10, w at 15 whose dock is at 16
    xs = np.array([0.0, 20.0, -10.0, 15.0, 16.0])
    closure = np.abs(xs[:, None] - xs[None, :])
    own = refuel_detours(((0, 2),), closure, [0], [1])
    # from p itself: 10 to its dock, 30 on to q, 20 saved
    assert own[0, 0] == pytest.approx(20.0)
    # sailing to w first reaches the dock between p and q: no detour at all
    via = refuel_detours(((0, 2), (3, 4)), closure, [0], [1])
    assert via[0, 0] == pytest.approx(0.0)
    # no stop at all: no refuel on the leg
    assert np.isinf(refuel_detours((), closure, [0], [1])[0, 0])


def test_the_battery_counts_a_dock_leg_at_least_its_floor() -> None:
    # the line of the test above: p at 0, q at 20, p's dock at -10, w at 15 (dock at 16)
    xs = np.array([0.0, 20.0, -10.0, 15.0, 16.0])
    closure = np.abs(xs[:, None] - xs[None, :])
    # from p: max(10, 25) + 30 - 20; via w: 15 + max(1, 25) + 4 - 20
    own = refuel_detours(((0, 2),), closure, [0], [1], dock_leg_floor=25.0)
    assert own[0, 0] == pytest.approx(35.0)
    via = refuel_detours(((0, 2), (3, 4)), closure, [0], [1], dock_leg_floor=25.0)
    assert via[0, 0] == pytest.approx(24.0)
    # a floor below every dock leg changes nothing
    assert refuel_detours(((0, 2),), closure, [0], [1], dock_leg_floor=5.0)[0, 0] == own[0, 0] - 15


def test_a_refuel_that_keeps_its_floor_needs_another_refuel() -> None:
    # waypoints on a line at 0, 10, 20, 30; a dock at 12 serves all of them
    xs = np.array([0.0, 10.0, 20.0, 30.0, 12.0])
    closure = np.abs(xs[:, None] - xs[None, :])
    stops = ((0, 4), (1, 4), (2, 4), (3, 4))
    terms = RefuelTerms(
        stops=stops,
        after=Fraction(37, 2),
        rate=Fraction(1),
        rest=Fraction(0),
        refuel_metres=Fraction(0),
    )
    plain = walk_bound([0], [1, 2, 3], None, 0, [False], closure, time_limit=2.0, refuel=terms)
    # 30 m; two refuels: from 10 into 20 (detour 0) and from 0 into 10 (4),
    # 34 m of battery within 2 x 18.5
    assert plain is not None and plain.optimal and plain.refuels == 2
    assert plain.length == Fraction(3399, 100)
    # every refuel starts with 6 left: the refuel from 10 costs the battery
    # max(2, 6) + 8 - 10 = 4, so 38 > 37 and a third refuel comes on 20 -> 30
    # (detour 8 + 18 - 10 = 16): 30 + 4 + 0 + 16 m
    kept = walk_bound(
        [0],
        [1, 2, 3],
        None,
        0,
        [False],
        closure,
        time_limit=2.0,
        refuel=replace(terms, floor=Fraction(6)),
    )
    assert kept is not None and kept.optimal and kept.refuels == 3
    assert kept.length == Fraction(4998, 100)  # 50 m, a centimetre off each detour


def test_a_refuel_starts_with_the_reserve_less_what_the_steps_at_one_waypoint_drain() -> None:
    inst = compile_instance(tiny_mission(**CASES["transmissions"]))  # type: ignore[arg-type]
    groups = [g.index for g in inst.groups]
    c = inst.mission.constants
    reserve = Fraction(str(c.navigation_reserve))
    # the circles keep the reserve; at the TC two sends drain the most
    assert refuel_floor(inst, ["rexrov1"], groups) == reserve - 2 * Fraction(str(c.send_energy))
    low = compile_instance(tiny_mission(**CASES["transmissions"], initial_energy=5.0))  # type: ignore[arg-type]
    assert refuel_floor(low, ["rexrov1"], groups) == 5 - 2 * Fraction(str(c.send_energy))


def test_the_relaxation_knows_every_waypoint_a_refuel_may_start_from() -> None:
    inst = compile_instance(tiny_mission(initial_energy=25.0))
    index, _ = metric_closure(inst)
    stops = refuel_stops(inst, ["rexrov1"], index)
    names = {w for w in inst.mission.waypoint_names if inst.refuel_dock("rexrov1", w)}
    assert {w for w, _ in stops} == {index[w] for w in names}
    assert all(inst.refuel_dock("rexrov1", n) is not None for n in names)


def test_pools_bounded_at_once_give_the_same_bound(monkeypatch: pytest.MonkeyPatch) -> None:
    import threading

    from cpfleet.scenarios import load_preset
    from cpfleet.solvers.ortools import relaxation

    inst = compile_instance(load_preset("problem_1", 3))
    everyone = _everyone(inst)
    # rexrov1's first groups are its own, the rest shared: per-AUV and fleet pools
    mine = everyone["rexrov1"][:6]
    allowed = {a: [g for g in gs if a == "rexrov1" or g not in mine] for a, gs in everyone.items()}
    threads: list[str] = []
    pool_bound = relaxation._pool_bound

    def spy(*args: object, **kwargs: object) -> object:
        threads.append(threading.current_thread().name)
        return pool_bound(*args, **kwargs)  # type: ignore[arg-type]

    monkeypatch.setattr(relaxation, "_pool_bound", spy)
    one = relaxation_bound(inst, allowed, time_limit=0.6, seed=0)
    # rexrov1's, the free and the busy pools' plain walks, then the fleet's rest
    assert len(threads) in (4, 5)
    assert set(threads) == {threading.current_thread().name}
    searches = len(threads)
    threads.clear()
    two = relaxation_bound(inst, allowed, time_limit=0.6, seed=0, workers=2)
    assert len(threads) == searches
    assert all(t.startswith("cpfleet-relaxation") for t in threads[:3])
    assert two == one
    assert one.per_auv and one.fleet > 0


def _pool_calls(
    monkeypatch: pytest.MonkeyPatch, mission: Any
) -> tuple[Any, list[tuple[bool, bool, float, float, bool]]]:
    """The relaxation's bound of ``mission`` (every group open to every AUV) and its
    pool searches: (busy, plain walk only, seconds, seconds spent, plain walk given)."""
    from cpfleet.solvers.ortools import relaxation

    inst = compile_instance(mission)
    calls: list[tuple[bool, bool, float, float, bool]] = []
    pool_bound = relaxation._pool_bound

    def spy(*args: Any, **kwargs: Any) -> Any:
        found = pool_bound(*args, **kwargs)
        spent = found[1].deterministic_time if found is not None else 0.0
        calls.append((kwargs["nonempty"], kwargs["plain_only"], args[4], spent,
                      kwargs["plain"] is not None))  # fmt: skip
        return found

    monkeypatch.setattr(relaxation, "_pool_bound", spy)
    return relaxation_bound(inst, _everyone(inst), time_limit=1.4, seed=0), calls


def test_the_busy_pool_has_the_free_pools_budget_when_the_free_one_lies_far_above(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    from cpfleet.scenarios import load_preset

    found, calls = _pool_calls(monkeypatch, load_preset("problem_2", 3))
    (free, busy, rest) = calls
    assert free[:3] == (False, True, 0.7) and busy[:3] == (True, True, 0.7)
    # the busy pool goes on from its plain walk, in what both plain walks left
    assert rest[0] is True and rest[1] is False and rest[4] is True
    assert rest[2] == pytest.approx(1.4 - free[3])
    assert found.deterministic_time == pytest.approx(free[3] + rest[3])
    assert found.deterministic_time <= 1.4 + 0.05
    assert found.fleet == found.makespan


def test_both_pools_keep_their_budgets_when_the_free_one_lies_close(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    from cpfleet.solvers.ortools import relaxation

    # no margin: the free pool's plain bound never lies far enough above
    monkeypatch.setattr(relaxation, "_FREE_POOL_MARGIN", Fraction(10**6))
    from cpfleet.scenarios import load_preset

    found, calls = _pool_calls(monkeypatch, load_preset("problem_2", 3))
    free, busy, *rest = calls
    assert [(c[0], c[1], c[2], c[4]) for c in rest] == [(False, False, 0.7, True),
                                                        (True, False, 0.7, True)]  # fmt: skip
    # each goes on from its own plain walk, whose time counts once
    assert rest[0][3] >= free[3] and rest[1][3] >= busy[3]
    assert found.deterministic_time == pytest.approx(rest[0][3] + rest[1][3])


def test_every_walk_search_leaves_out_the_exact_subset_routing_cuts(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    """Those cuts take wall time CP-SAT's deterministic clock does not count."""
    from cpfleet.solvers.ortools import relaxation

    inst = compile_instance(tiny_mission(**CASES["both"]))  # type: ignore[arg-type]
    seen: list[int] = []
    run_solver = relaxation.run_solver

    def spy(solver: object, model: object) -> object:
        params = solver.parameters  # type: ignore[attr-defined]
        seen.append(params.routing_cut_subset_size_for_exact_binary_relation_bound)
        assert params.num_workers == 1 and params.max_deterministic_time > 0
        return run_solver(solver, model)  # type: ignore[arg-type]

    monkeypatch.setattr(relaxation, "run_solver", spy)
    relaxation_bound(inst, _everyone(inst), time_limit=1.0, seed=0)
    assert len(seen) >= 2 and set(seen) == {0}  # plain and store walks at least
