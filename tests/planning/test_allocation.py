"""Goal allocation: capabilities, can_act, splitting, determinism."""

from __future__ import annotations

import dataclasses

from missions import line_mission

from cpfleet.mission import Capability
from cpfleet.planning.allocation import allocate
from cpfleet.planning.instance import compile_instance
from cpfleet.scenarios import load_preset


def test_every_group_to_a_capable_auv() -> None:
    m = load_preset("problem_2", 3)
    # rexrov2 loses its camera: image and target goals must go elsewhere
    a2 = dataclasses.replace(m.auvs[1], camera=None)
    m = m.replace(auvs=(m.auvs[0], a2, m.auvs[2]))
    inst = compile_instance(m)
    alloc = allocate(inst)
    seen = sorted(g for gs in alloc.groups.values() for g in gs)
    assert seen == [g.index for g in inst.groups]
    for auv, gs in alloc.groups.items():
        for g in gs:
            assert inst.option(auv, g) is not None
    assert any(
        Capability.CAMERA not in inst.groups[g].capabilities for g in alloc.groups["rexrov2"]
    )
    assert all(
        Capability.CAMERA not in inst.groups[g].capabilities for g in alloc.groups["rexrov2"]
    )


def test_more_robots_than_regions_all_get_work() -> None:
    m = load_preset("demo", 4)  # two regions, four AUVs
    inst = compile_instance(m)
    alloc = allocate(inst)
    assert all(alloc.groups[a.name] for a in m.auvs)


def test_respects_existing_can_act() -> None:
    m = line_mission(auvs=2)
    everywhere = frozenset(m.waypoint_names)
    m = m.replace(can_act={"rexrov1": frozenset({"wp24", "wp11", "wp20"}), "rexrov2": everywhere})
    inst = compile_instance(m)
    alloc = allocate(inst)
    assert {inst.groups[g].waypoint for g in alloc.groups["rexrov1"]} <= {"wp24"}
    facts = alloc.can_act_facts(inst)
    assert {"wp11", "wp20"} <= facts["rexrov1"] <= {"wp24", "wp11", "wp20"}
    assert {"wp21", "wp22", "wp23", "wp11", "wp20"} <= facts["rexrov2"]
    # the data goal needs a full store of 5 images, which only all five image
    # visits give: the store step (6) leaves wp24's visit with rexrov2 as well
    assert not alloc.groups["rexrov1"]
    assert len(alloc.groups["rexrov2"]) == 5


def test_deterministic() -> None:
    inst = compile_instance(load_preset("problem_4", 3))
    assert allocate(inst, seed=3).groups == allocate(inst, seed=3).groups


def test_three_regions_three_robots_one_region_each() -> None:
    m = load_preset("problem_1", 3)
    inst = compile_instance(m)
    alloc = allocate(inst)
    for gs in alloc.groups.values():
        regions = {m.waypoint(inst.groups[g].waypoint).region for g in gs}
        assert len(regions) == 1


def test_the_workload_estimate_may_count_the_runs_the_stores_force() -> None:
    from cpfleet.planning.allocation import estimate_workload

    m = load_preset("problem_2", 1)
    inst = compile_instance(m)
    groups = [g.index for g in inst.groups]
    v = m.auv("rexrov1")
    c = m.constants
    options = [o for g in groups if (o := inst.option("rexrov1", g)) is not None]
    images = sum(o.image_units for o in options)
    samples = sum(o.sample_units for o in options)
    sends = [max(0, -(-(images - v.image_capacity) // v.image_capacity)),
             max(0, -(-(samples - v.sample_capacity) // v.sample_capacity))]  # fmt: skip
    assert max(sends) >= 1  # the case the estimate is about
    xy = [(m.waypoint(inst.groups[g].waypoint).x, m.waypoint(inst.groups[g].waypoint).y)
          for g in groups]  # fmt: skip
    tc = m.waypoint(inst.transmission_centre)
    centre = (sum(x for x, _ in xy) / len(xy), sum(y for _, y in xy) / len(xy))
    d_tc = ((centre[0] - tc.x) ** 2 + (centre[1] - tc.y) ** 2) ** 0.5
    plain = estimate_workload(inst, "rexrov1", groups)
    with_runs = estimate_workload(inst, "rexrov1", groups, transmissions=True)
    # the round trips and the sends, and refuels never fewer for the energy they use
    extra = 2 * max(sends) * d_tc / v.speed * c.time_addition_factor + sum(sends) * c.send_duration
    assert with_runs >= plain + extra - 1e-6
    # groups that collect nothing force no run
    quiet = [g for g in groups if (o := inst.option("rexrov1", g)) is not None
             and not o.image_units and not o.sample_units]  # fmt: skip
    assert quiet
    assert estimate_workload(inst, "rexrov1", quiet, transmissions=True) == estimate_workload(
        inst, "rexrov1", quiet
    )


def test_by_regions_each_region_goes_to_one_auv_largest_first() -> None:
    from cpfleet.scenarios import generate

    m = generate(regions=6, robots=4, seed=4)
    inst = compile_instance(m)
    alloc = allocate(inst, by_regions=True, balance=False)
    seen = sorted(g for gs in alloc.groups.values() for g in gs)
    assert seen == [g.index for g in inst.groups]
    owners: dict[str, set[str]] = {}
    for auv, gs in alloc.groups.items():
        for g in gs:
            owners.setdefault(str(m.waypoint(inst.groups[g].waypoint).region), set()).add(auv)
    assert len(owners) == 6 and all(len(a) == 1 for a in owners.values())
    # six regions on four AUVs: two AUVs take a second region, none a third
    counts = sorted(sum(1 for a in owners.values() if auv in a) for auv in alloc.groups)
    assert counts == [1, 1, 2, 2]


def test_by_regions_no_group_leaves_its_region_to_balance() -> None:
    from cpfleet.scenarios import generate

    # 3 AUVs in 6 regions: the balance of single groups would move one group
    # of a region to another region's AUV (measured: the constructed plan then
    # 10 390 s, 6 689 without)
    m = generate(regions=6, robots=3, seed=6)
    inst = compile_instance(m)
    alloc = allocate(inst, by_regions=True, transmissions=True)
    assert alloc.groups == allocate(inst, by_regions=True, transmissions=True, balance=False).groups
    owners: dict[str, set[str]] = {}
    for auv, gs in alloc.groups.items():
        for g in gs:
            owners.setdefault(str(m.waypoint(inst.groups[g].waypoint).region), set()).add(auv)
    assert len(owners) == 6 and all(len(a) == 1 for a in owners.values())
    assert sorted(g for gs in alloc.groups.values() for g in gs) == [g.index for g in inst.groups]


def test_by_regions_without_regions_is_the_k_means_allocation() -> None:
    inst = compile_instance(line_mission(auvs=2))
    assert all(inst.mission.waypoint(g.waypoint).region is None for g in inst.groups)
    assert allocate(inst, by_regions=True).groups == allocate(inst).groups
