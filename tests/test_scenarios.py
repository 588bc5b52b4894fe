"""The oil-platform generator, the bundled presets, variants and static refuelling."""

from __future__ import annotations

import itertools
import math
from collections import Counter
from pathlib import Path

import pytest

from cpfleet.exceptions import CpfleetInputError
from cpfleet.jsonio import mission_to_json, read_mission
from cpfleet.mission import GoalKind, Mission, Waypoint
from cpfleet.resources import models_dir
from cpfleet.scenarios import (
    MAX_REGIONS,
    MAX_ROBOTS,
    PROBLEM_SPECS,
    TABLE1,
    VARIANTS,
    apply_variant,
    build_preset,
    first_auvs,
    generate,
    load_preset,
    main,
    preset_names,
    reach_violations,
    region_count,
    sweep_mission,
    variant_names,
    with_static_refuelling,
    write_presets,
)

PROBLEMS = [f"problem_{n}" for n in range(1, 7)]


def _xy(w: Waypoint) -> tuple[float, float]:
    return (w.x, w.y)


def _kinds(mission: Mission) -> Counter[GoalKind]:
    return Counter(g.kind for g in mission.goals)


# ---------------------------------------------------------------------------
# presets and Table 1
# ---------------------------------------------------------------------------


def test_preset_names() -> None:
    assert preset_names() == ["demo", *PROBLEMS]


@pytest.mark.parametrize("name", preset_names())
def test_bundled_json_equals_generator(name: str) -> None:
    path = models_dir() / f"{name}.json"
    generated = build_preset(name)
    assert path.read_text(encoding="utf-8") == mission_to_json(generated), (
        f"{path} is out of date: run python -m cpfleet.scenarios"
    )
    assert read_mission(path) == generated


def test_no_stray_files_in_models() -> None:
    assert sorted(p.name for p in models_dir().iterdir()) == sorted(
        f"{n}.json" for n in preset_names()
    )


@pytest.mark.parametrize("name", PROBLEMS)
@pytest.mark.parametrize("robots", [1, 2, 3])
def test_table1_objects_and_goals(name: str, robots: int) -> None:
    mission = load_preset(name, robots)
    objects, goals = TABLE1[name]
    assert mission.platform_object_count == objects
    assert len(mission.goals) == goals
    assert len(mission.auvs) == robots
    assert mission.object_count == objects + 3 * robots


@pytest.mark.parametrize("n", sorted(PROBLEM_SPECS))
def test_goal_mix_matches_spec(n: int) -> None:
    spec = PROBLEM_SPECS[n]
    kinds = _kinds(load_preset(f"problem_{n}"))
    assert kinds == {
        GoalKind.EXPLORE: spec.explore,
        GoalKind.IMAGE: spec.image,
        GoalKind.SAMPLE: spec.sample,
        GoalKind.TARGET: spec.target,
        GoalKind.DATA: 1,
    }
    assert len(load_preset(f"problem_{n}").observation_points) == spec.observation_points


def test_problem_size_grows() -> None:
    sizes = [(TABLE1[p], len(load_preset(p).observation_points)) for p in PROBLEMS]
    assert sizes == sorted(sizes)


def test_demo_is_small() -> None:
    demo = load_preset("demo")
    assert len(demo.auvs) == 2 and region_count(demo) == 2
    assert 12 <= len(demo.goals) <= 16
    assert {g.kind for g in demo.goals} == set(GoalKind)


@pytest.mark.parametrize("name", preset_names())
def test_data_goal_is_satisfiable(name: str) -> None:
    mission = load_preset(name)
    kinds = _kinds(mission)
    tc = mission.transmission_centre
    assert tc is not None
    assert [g.target for g in mission.goals if g.kind is GoalKind.DATA] == [tc.waypoint]
    for variant in [None, *variant_names()]:
        auv = apply_variant(mission, variant).auvs[0]
        # images and target identifications fill the image store; samples the sample store
        assert (
            kinds[GoalKind.IMAGE] + kinds[GoalKind.TARGET] >= auv.image_capacity
            or kinds[GoalKind.SAMPLE] >= auv.sample_capacity
        )
    assert all(o.image_data == 1 and o.sample_data == 1 for o in mission.observation_points)


@pytest.mark.parametrize("n", sorted(PROBLEM_SPECS))
def test_goals_are_spread_evenly_over_regions(n: int) -> None:
    mission = load_preset(f"problem_{n}")
    per_region: dict[GoalKind, Counter[int | None]] = {}
    for goal in mission.goals:
        if goal.kind is GoalKind.DATA:
            continue
        region = mission.waypoint(mission.goal_waypoint(goal)).region
        per_region.setdefault(goal.kind, Counter())[region] += 1
    for kind, counts in per_region.items():
        assert set(counts) == {1, 2, 3}, kind
        assert max(counts.values()) - min(counts.values()) <= 1, kind


# ---------------------------------------------------------------------------
# generator
# ---------------------------------------------------------------------------


@pytest.mark.parametrize("n", sorted(PROBLEM_SPECS))
def test_generate_gives_the_preset(n: int) -> None:
    assert generate(n) == load_preset(f"problem_{n}")
    assert generate(n, robots=1) == load_preset(f"problem_{n}", 1)
    assert generate(n, robots=5) == load_preset(f"problem_{n}", 5)


def test_generator_is_deterministic_and_seeded() -> None:
    assert generate(3, seed=7) == generate(3, seed=7)
    a, b = generate(3, seed=1), generate(3, seed=2)
    assert a.waypoints != b.waypoints and a.goals != b.goals
    assert _kinds(a) == _kinds(b)
    assert a.platform_object_count == b.platform_object_count == TABLE1["problem_3"][0]
    assert a.name == "problem_3_r3_s1"


def test_naming_scheme() -> None:
    mission = load_preset("problem_2")
    names = mission.waypoint_names
    assert names == tuple(f"wp{i}" for i in range(len(names)))
    assert mission.asv is not None and mission.asv.name == "wamv1" and mission.asv.start == "wp0"
    assert [(a.name, a.start, a.camera, a.perception_sensor) for a in mission.auvs] == [
        (f"rexrov{i}", f"wp{i}", f"rexrov{i}_camera", f"rexrov{i}_perception") for i in (1, 2, 3)
    ]
    assert mission.dock_waypoints == ("wp6", "wp7", "wp8")
    assert [mission.waypoint(d).region for d in mission.dock_waypoints] == [1, 2, 3]
    assert mission.transmission_centre is not None
    assert mission.transmission_centre.waypoint == "wp9"
    for name in ("wp0", "wp1", "wp2", "wp3", "wp4", "wp5", "wp9"):
        assert mission.waypoint(name).region is None
    obs = mission.observation_points
    assert [o.name for o in obs] == [f"ob_{i}" for i in range(1, len(obs) + 1)]
    indices = [int(o.waypoint[2:]) for o in obs]
    assert indices == sorted(indices) and indices[0] == 10
    assert all(mission.waypoint(o.waypoint).region in (1, 2, 3) for o in obs)
    # problem_2's one extra rig waypoint has no observation point
    rig_wps = {w.name for w in mission.waypoints if w.region is not None} - set(
        mission.dock_waypoints
    )
    assert len(rig_wps - {o.waypoint for o in obs}) == 1


def test_more_than_three_auvs_get_new_start_slots() -> None:
    base = load_preset("problem_1")
    mission = load_preset("problem_1", robots=5)
    assert [a.name for a in mission.auvs] == [f"rexrov{i}" for i in range(1, 6)]
    assert mission.waypoints[: len(base.waypoints)] == base.waypoints
    new = mission.waypoints[len(base.waypoints) :]
    assert [a.start for a in mission.auvs[3:]] == [w.name for w in new]
    assert all(w.region is None and math.dist(_xy(w), (0, 0)) < 60 for w in new)
    assert mission.auvs[4].perception_sensor == "rexrov5_perception"
    assert len({a.start for a in mission.auvs}) == 5
    demo3 = load_preset("demo", robots=3)
    assert demo3.auvs[2].start == "wp3"  # the fixed third slot, no new waypoint
    assert demo3.waypoints == load_preset("demo").waypoints


def test_paper_numbers() -> None:
    mission = load_preset("problem_1")
    for auv in mission.auvs:
        assert (auv.speed, auv.consumption_rate, auv.recharge_rate) == (0.33, 0.1, 0.2)
        assert (auv.image_capacity, auv.sample_capacity) == (5, 5)
        assert (auv.energy_capacity, auv.energy) == (100.0, 100.0)
        assert auv.capable and auv.camera and auv.perception_sensor
    asv = mission.asv
    assert asv is not None
    assert (asv.speed, asv.energy_capacity, asv.consumption_rate, asv.recharge_rate) == (
        1.0,
        100.0,
        0.5,
        0.2,
    )
    assert mission.constants.circle_perimeter == 50.24
    assert mission.distance_table is None and mission.close_to is None and mission.can_act is None


@pytest.mark.parametrize("n", sorted(PROBLEM_SPECS))
def test_distances_have_the_published_scale(n: int) -> None:
    mission = load_preset(f"problem_{n}")
    tc = mission.transmission_centre
    assert tc is not None
    assert 150 <= mission.distance("wp0", tc.waypoint) <= 250
    for region in (1, 2, 3):
        wps = [w.name for w in mission.waypoints if w.region == region]
        from_start = [mission.distance("wp0", w) for w in wps]
        assert min(from_start) >= 200 and max(from_start) <= 450
        dock = mission.dock_waypoints[region - 1]
        assert max(mission.distance(dock, w) for w in wps) < 90
    # rigs (observation points listed rig by rig, sizes as documented) are tens of metres across
    points = [o.waypoint for o in mission.observation_points]
    base, remainder = divmod(PROBLEM_SPECS[n].observation_points, 6)
    start = 0
    for rig in range(6):
        size = base + (1 if rig < remainder else 0)
        members = points[start : start + size]
        start += size
        assert len({mission.waypoint(w).region for w in members}) == 1
        span = max(mission.distance(a, b) for a, b in itertools.combinations(members, 2))
        assert 15 <= span <= 45
        others = [p for p in points if p not in members]
        assert min(mission.distance(a, b) for a in members for b in others) > span / 2


def _assert_layout_sound(mission: Mission) -> None:
    """Regions do not overlap one another, the start area or the TC."""
    regional = [w for w in mission.waypoints if w.region is not None]
    others = [w for w in mission.waypoints if w.region is None]
    for a, b in itertools.combinations(regional, 2):
        if a.region != b.region:
            assert math.dist(_xy(a), _xy(b)) >= 30, (a, b)
    for a in regional:
        for b in others:
            assert math.dist(_xy(a), _xy(b)) >= 60, (a, b)
    for a, b in itertools.combinations(mission.waypoints, 2):
        assert math.dist(_xy(a), _xy(b)) >= 7, (a, b)
    assert region_count(mission) == len(mission.docks)


@pytest.mark.parametrize("regions", range(1, MAX_REGIONS + 1))
def test_sweep_layout_never_overlaps(regions: int) -> None:
    mission = sweep_mission(regions, 1)
    _assert_layout_sound(mission)
    assert len(mission.observation_points) == 4 * regions
    assert len(mission.goals) == 9 * regions + 1


@pytest.mark.parametrize(("problem", "regions"), [(1, 1), (1, 15), (6, 1), (6, 10), (6, 29)])
def test_problem_layout_with_other_region_counts(problem: int, regions: int) -> None:
    mission = generate(problem, regions=regions)
    _assert_layout_sound(mission)
    assert region_count(mission) == regions
    assert len(mission.goals) == TABLE1[f"problem_{problem}"][1]
    assert not reach_violations(mission)


@pytest.mark.parametrize("name", preset_names())
def test_presets_are_within_energy_reach(name: str) -> None:
    for robots in (1, 3, 5):
        mission = load_preset(name, robots)
        assert reach_violations(mission) == []
        assert reach_violations(with_static_refuelling(mission)) == []
        assert reach_violations(apply_variant(mission, "capacity-3")) == []
        assert reach_violations(apply_variant(mission, "speed-0.2")) == []


@pytest.mark.parametrize(("regions", "robots"), [(1, 1), (2, 30), (7, 4), (16, 16), (30, 30)])
@pytest.mark.parametrize("refuelling", ["dynamic", "static"])
def test_sweep_is_within_energy_reach(regions: int, robots: int, refuelling: str) -> None:
    mission = sweep_mission(regions, robots, refuelling=refuelling)
    assert reach_violations(mission) == []
    assert len(mission.auvs) == robots


def test_consumption_half_puts_the_regions_out_of_reach() -> None:
    # With consumption 0.5 an AUV flies (100 - 10) / 0.5 = 180 m on a full battery:
    # the docks, 250-370 m from the start, cannot be reached.
    mission = load_preset("problem_1", variant="consumption-0.5")
    problems = reach_violations(mission)
    assert any("cannot reach dock" in p for p in problems)
    assert any("-> TC" in p for p in problems)
    assert not any("round-trip" in p for p in problems)


def test_reach_violations_reports_missing_docks() -> None:
    mission = load_preset("demo").replace(docks=())
    assert any("no refuelling dock" in p for p in reach_violations(mission))


# ---------------------------------------------------------------------------
# variants, refuelling, fleets
# ---------------------------------------------------------------------------


@pytest.mark.parametrize("variant", list(VARIANTS))
def test_variants(variant: str) -> None:
    base = load_preset("problem_2", 2)
    mission = load_preset("problem_2", 2, variant=variant)
    for before, after in zip(base.auvs, mission.auvs, strict=True):
        for key, value in VARIANTS[variant].items():
            assert getattr(after, key) == value
        untouched = {f: getattr(before, f) for f in ("speed", "consumption_rate", "image_capacity")}
        for key in VARIANTS[variant]:
            untouched.pop(key, None)
        assert all(getattr(after, f) == v for f, v in untouched.items())
    assert mission.replace(auvs=base.auvs, description=base.description) == base
    assert variant in mission.description


def test_variant_values() -> None:
    assert load_preset("demo", variant="consumption-0.5").auvs[0].consumption_rate == 0.5
    capacity = load_preset("demo", variant="capacity-3").auvs[0]
    assert (capacity.image_capacity, capacity.sample_capacity) == (3, 3)
    assert load_preset("demo", variant="speed-0.2").auvs[0].speed == 0.2
    assert apply_variant(load_preset("demo"), None) == load_preset("demo")


def test_unknown_variant_lists_valid_ones() -> None:
    with pytest.raises(CpfleetInputError, match=r"valid variants: consumption-0\.5, capacity-3"):
        load_preset("demo", variant="speed-9")


def test_static_refuelling() -> None:
    mission = with_static_refuelling(load_preset("problem_1"))
    tc = mission.transmission_centre
    assert tc is not None
    assert mission.dock_waypoints == (tc.waypoint,)
    assert mission.close_to is None
    assert {mission.refuel_dock(w) for w in mission.waypoint_names} == {tc.waypoint}
    assert len(mission.waypoints) == len(load_preset("problem_1").waypoints)
    with pytest.raises(CpfleetInputError, match="no transmission centre"):
        with_static_refuelling(mission.replace(transmission_centre=None, goals=mission.goals[:-1]))


def test_static_refuelling_clears_an_explicit_allocation() -> None:
    base = load_preset("demo")
    explicit = base.replace(close_to=base.refuel_allocation())
    assert with_static_refuelling(explicit).close_to is None


def test_sweep_names_and_refuelling() -> None:
    dynamic = sweep_mission(4, 2)
    static = sweep_mission(4, 2, refuelling="static", seed=3)
    assert dynamic.name == "sweep_r4_a2_dynamic" and len(dynamic.docks) == 4
    assert static.name == "sweep_r4_a2_static_s3" and len(static.docks) == 1
    assert generate(None, regions=4, robots=2).replace(name=dynamic.name) == dynamic
    with pytest.raises(CpfleetInputError, match="refuelling"):
        sweep_mission(4, 2, refuelling="sometimes")


def test_uniform_tasks_are_the_same_in_every_region() -> None:
    mission = sweep_mission(5, 3)
    per_region: dict[int | None, Counter[GoalKind]] = {}
    for goal in mission.goals:
        if goal.kind is not GoalKind.DATA:
            region = mission.waypoint(mission.goal_waypoint(goal)).region
            per_region.setdefault(region, Counter())[goal.kind] += 1
    assert len(per_region) == 5
    assert all(
        c == {GoalKind.EXPLORE: 2, GoalKind.IMAGE: 4, GoalKind.SAMPLE: 2, GoalKind.TARGET: 1}
        for c in per_region.values()
    )


def test_first_auvs_drops_permissions_of_removed_auvs() -> None:
    base = load_preset("demo", 3)
    mission = base.replace(can_act={a.name: frozenset({a.start}) for a in base.auvs})
    kept = first_auvs(mission, 2)
    assert [a.name for a in kept.auvs] == ["rexrov1", "rexrov2"]
    assert kept.can_act is not None and set(kept.can_act) == {"rexrov1", "rexrov2"}
    assert first_auvs(mission, 3) is mission
    with pytest.raises(CpfleetInputError, match="robots"):
        first_auvs(mission, 4)


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"problem": 7}, "problem must be one of 1, 2, 3, 4, 5, 6"),
        ({"problem": True}, "problem must be one of"),
        ({"problem": 1.0}, "problem must be one of"),
        ({"regions": 0}, "regions must be an integer in 1..30"),
        ({"regions": MAX_REGIONS + 1}, "regions must be"),
        ({"robots": 0}, "robots must be an integer in 1..30"),
        ({"robots": MAX_ROBOTS + 1}, "robots must be"),
        ({"seed": -1}, "seed must be an integer >= 0"),
        ({"problem": 1, "regions": 16}, "need at least 32 observation points"),
    ],
)
def test_generate_rejects_bad_arguments(kwargs: dict[str, object], message: str) -> None:
    with pytest.raises(CpfleetInputError, match=message):
        generate(**kwargs)  # type: ignore[arg-type]


def test_unknown_preset_lists_valid_names() -> None:
    with pytest.raises(CpfleetInputError, match=r"valid presets: demo, problem_1, .*problem_6"):
        load_preset("problem_7")
    with pytest.raises(CpfleetInputError, match="robots"):
        load_preset("demo", robots=0)


def test_write_presets_and_main(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    paths = write_presets(tmp_path / "a")
    assert [p.name for p in paths] == [f"{n}.json" for n in preset_names()]
    assert main([str(tmp_path / "b")]) == 0
    assert "problem_6.json" in capsys.readouterr().out
    for path in paths:
        assert path.read_bytes() == (tmp_path / "b" / path.name).read_bytes()
        assert path.read_bytes() == (models_dir() / path.name).read_bytes()
    assert main(["--help"]) == 2
