"""Goal allocation (the paper's GA, Algorithm 1, made stronger).

:func:`allocate` splits the visit groups of a mission among the AUVs:

1. **Regions**: k-means (scikit-learn, fixed ``random_state``) on the
   coordinates of the groups' waypoints, with ``k`` = the number of AUVs that
   can do some group (at most the number of distinct points).  Running k-means
   with one cluster per AUV means that more AUVs than natural regions split
   the large regions instead of idling.
2. **Assignment**: regions go to AUVs by a minimum-cost assignment
   (:func:`scipy.optimize.linear_sum_assignment`) whose cost is the distance
   from the AUV's start to the region's centre plus a large penalty per group
   of the region the AUV cannot perform.

   With ``by_regions`` (and a region on every group's waypoint) steps 1 and
   2 take the mission's own regions instead, largest first, each to the AUV
   that can perform most of it and whose estimated workload it raises the
   least (a bin-packing rule: an AUV may take several regions, and a region
   is never split here); step 5 is then left out (see
   :func:`_regions_to_auvs`).
3. **Capability condition**: the groups an AUV cannot perform (capability,
   ``rexrov_can_act``, undefined capture fluent) are clustered again over the
   AUVs that can (k-means with ``k`` = the number of capable AUVs) and assigned
   to them by minimum cost from their current centres, as Algorithm 1
   re-clusters over ``n_c`` capable robots.
4. **No idle AUV**: an AUV left without work takes the half nearest to it of
   the largest workload it can share (2-means split).
5. **Balance**: groups move from the AUV with the largest estimated workload
   (visit durations + a nearest-neighbour tour + refuel stops from the energy
   used; with ``transmissions``, the runs to the transmission centre that the
   stores force too) to another capable AUV while that lowers the largest
   workload.
6. **A store to send**: a data goal needs a send, and a send an exactly full
   store (filled by the visits or topped up by extra takes).  When no AUV
   that may act at the transmission centre can fill its image or sample
   store with the groups it was given, the fewest groups
   (nearest first) that let one do so move to it from the other AUVs.
   Without this step an allocation could be infeasible for the data goal
   alone, which ``ga`` mode would then report as "no plan within the
   allocation" although the mission has plans.

Everything is deterministic for a given ``seed``.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from types import MappingProxyType

import numpy as np
from numpy.typing import NDArray
from scipy.optimize import linear_sum_assignment
from sklearn.cluster import KMeans

from cpfleet.planning.instance import PlanningInstance, least_sends

__all__ = ["Allocation", "allocate", "estimate_workload"]

_PENALTY = 1e9
_BALANCE_ROUNDS = 40


@dataclass(frozen=True)
class Allocation:
    """Visit groups per AUV.

    Attributes
    ----------
    groups
        ``{auv: group indices}`` for every AUV of the mission (possibly empty).
    unassigned
        Groups no AUV can perform (see :attr:`PlanningInstance.unassignable`).
    workloads
        Estimated workload per AUV in seconds (:func:`estimate_workload`).
    """

    groups: Mapping[str, tuple[int, ...]]
    unassigned: tuple[int, ...] = ()
    workloads: Mapping[str, float] = field(default_factory=dict)

    def __post_init__(self) -> None:
        object.__setattr__(
            self, "groups", MappingProxyType({k: tuple(v) for k, v in self.groups.items()})
        )
        object.__setattr__(self, "workloads", MappingProxyType(dict(self.workloads)))

    def owner(self, group: int) -> str | None:
        """The AUV ``group`` is allocated to."""
        for auv, groups in self.groups.items():
            if group in groups:
                return auv
        return None

    def allowed(self) -> dict[str, tuple[int, ...]]:
        """``{auv: groups}`` as the CP-SAT model's ``allowed`` argument."""
        return dict(self.groups)

    def can_act_facts(self, instance: PlanningInstance) -> dict[str, frozenset[str]]:
        """``rexrov_can_act`` waypoints per AUV for PDDL export.

        The AUV's goal waypoints, every dock and the transmission centre, kept
        only where the mission itself lets the AUV act.
        """
        mission = instance.mission
        shared = set(mission.dock_waypoints)
        if mission.transmission_centre is not None:
            shared.add(mission.transmission_centre.waypoint)
        out: dict[str, frozenset[str]] = {}
        for auv in instance.auvs:
            wps = {instance.groups[g].waypoint for g in self.groups.get(auv.name, ())} | shared
            out[auv.name] = frozenset(w for w in wps if mission.may_act(auv.name, w))
        return out


def _xy(instance: PlanningInstance, waypoint: str) -> tuple[float, float]:
    w = instance.mission.waypoint(waypoint)
    return (w.x, w.y)


def _kmeans(points: NDArray[np.float64], k: int, seed: int) -> NDArray[np.int64]:
    """Cluster labels of ``points`` (k-means, ``k`` clamped to the distinct points)."""
    distinct = len({(float(p[0]), float(p[1])) for p in points})
    k = max(1, min(k, distinct))
    if k == 1:
        return np.zeros(len(points), dtype=np.int64)
    model = KMeans(n_clusters=k, random_state=seed, n_init=10)
    labels: NDArray[np.int64] = model.fit_predict(points).astype(np.int64)
    return labels


def estimate_workload(
    instance: PlanningInstance, auv: str, groups: list[int], *, transmissions: bool = False
) -> float:
    """Rough duration (s) of ``auv`` doing ``groups`` alone.

    .. math:: W = \\sum_g \\text{duration}_g + \\frac{(L + 2 N d_{tc})\\,\\tau}{v}
              + S\\,t_{send}
              + \\left\\lfloor \\frac{E}{C} \\right\\rfloor t_{refuel}

    where ``L`` is the length of a nearest-neighbour tour from the AUV's start
    over the groups' waypoints (coordinates), ``tau`` the time-addition factor,
    ``v`` the speed, ``E`` the energy the tour, the runs to the transmission
    centre and the visits use, ``C`` the usable battery (capacity minus the
    navigation reserve) and ``t_refuel`` the recharge time plus the
    undocking.  With ``transmissions`` the stores force ``S`` sends, ``ceil((l_0 + U - C_s) /
    C_s)^+`` of each kind (a store of capacity ``C_s`` starting at ``l_0``
    that collects ``U`` units), in ``N`` runs to the transmission centre (the
    larger of the two counts), each a round trip from the groups' centre at
    ``d_tc`` from it; without, ``N = S = 0``.
    """
    if not groups:
        return 0.0
    mission = instance.mission
    v = mission.auv(auv)
    c = mission.constants
    pts = np.array([_xy(instance, instance.groups[g].waypoint) for g in groups], dtype=float)
    here = np.array(_xy(instance, v.start), dtype=float)
    left = np.ones(len(groups), dtype=bool)
    length = 0.0
    for _ in range(len(groups)):
        d = np.hypot(pts[:, 0] - here[0], pts[:, 1] - here[1])
        d[~left] = np.inf
        i = int(np.argmin(d))
        length += float(d[i])
        left[i] = False
        here = pts[i]
    options = [o for g in groups if (o := instance.option(auv, g)) is not None]
    work = sum(float(o.duration) for o in options)
    send_drain = 0.0
    tc = instance.transmission_centre
    if transmissions and tc is not None:
        # the runs to the transmission centre the stores force
        images = sum(o.image_units for o in options)
        samples = sum(o.sample_units for o in options)
        sends = (
            least_sends(v.initial_image_data, images, v.image_capacity),
            least_sends(v.initial_sample_data, samples, v.sample_capacity),
        )
        if runs := max(sends):
            centre = pts.mean(axis=0) - np.array(_xy(instance, tc))
            length += 2 * runs * float(np.hypot(*centre))
            work += sum(sends) * c.send_duration
            send_drain = sum(sends) * c.send_energy
    energy = length * v.consumption_rate + send_drain
    for o in options:
        energy += float(o.energy_used)
    travel = length / v.speed * c.time_addition_factor
    usable = max(v.energy_capacity - c.navigation_reserve, 1e-9)
    refuels = math.floor(max(energy - (v.energy - c.navigation_reserve), 0.0) / usable + 0.999)
    refuel_time = c.recharge_amount / v.recharge_rate + c.undock_duration
    return work + travel + refuels * refuel_time


def allocate(
    instance: PlanningInstance,
    *,
    seed: int = 0,
    balance: bool = True,
    transmissions: bool = False,
    by_regions: bool = False,
) -> Allocation:
    """Allocate the visit groups of ``instance`` to its AUVs (see the module docstring).

    Parameters
    ----------
    instance
        The compiled mission.
    seed
        ``random_state`` of k-means.
    balance
        Run the balancing step (5); never with the allocation by regions.
    transmissions
        Estimate the workloads with the runs to the transmission centre the
        stores force (:func:`estimate_workload`).
    by_regions
        Steps 1 and 2 from the mission's regions instead (see
        :func:`_regions_to_auvs`), when every group's waypoint has one;
        otherwise as without.

    Returns
    -------
    Allocation
        Groups per AUV; every assignable group goes to an AUV able to perform it.
    """
    names = [a.name for a in instance.auvs]
    unassigned = tuple(sorted(g.index for g, _ in instance.unassignable))
    assignable = [g.index for g in instance.groups if instance.candidates(g.index)]
    result: dict[str, list[int]] = {a: [] for a in names}
    if not assignable:
        return Allocation({a: () for a in names}, unassigned, dict.fromkeys(names, 0.0))

    usable = [a for a in names if any(instance.option(a, g) is not None for g in assignable)]
    regions = _mission_regions(instance, assignable) if by_regions else None
    if regions is not None:
        orphans = _regions_to_auvs(instance, usable, regions, result, transmissions)
    else:
        orphans = _clusters_to_auvs(instance, usable, assignable, result, seed)

    # step 3: capability condition, re-cluster the orphans over the capable AUVs
    by_candidates: dict[tuple[str, ...], list[int]] = {}
    for g in orphans:
        by_candidates.setdefault(instance.candidates(g), []).append(g)
    for capable, gs in sorted(by_candidates.items()):
        _assign_subclusters(instance, list(capable), gs, result, seed)

    # step 4: no idle AUV while some workload can be shared
    _feed_idle(instance, result, seed, transmissions)

    # step 5: balance the estimated workloads (not by regions: moving single
    # groups between the regions' AUVs lengthened plans, see _regions_to_auvs)
    if balance and len(usable) > 1 and regions is None:
        _balance(instance, result, transmissions)

    # step 6: some AUV able to send can fill a store
    _fill_a_store(instance, result)

    workloads = {
        a: estimate_workload(instance, a, result[a], transmissions=transmissions) for a in names
    }
    return Allocation({a: tuple(sorted(result[a])) for a in names}, unassigned, workloads)


def _clusters_to_auvs(
    instance: PlanningInstance,
    usable: list[str],
    assignable: list[int],
    result: dict[str, list[int]],
    seed: int,
) -> list[int]:
    """Steps 1 and 2: k-means regions to AUVs by minimum cost; returns the orphans
    (groups of a region that its AUV cannot perform)."""
    points = np.array([_xy(instance, instance.groups[g].waypoint) for g in assignable])
    labels = _kmeans(points, len(usable), seed)
    clusters = sorted(set(int(x) for x in labels))
    members = {
        c: [g for g, lab in zip(assignable, labels, strict=True) if lab == c] for c in clusters
    }
    cost = np.zeros((len(usable), len(clusters)))
    for i, auv in enumerate(usable):
        start = np.array(_xy(instance, instance.mission.auv(auv).start))
        for j, c in enumerate(clusters):
            centre = points[labels == c].mean(axis=0)
            missing = sum(1 for g in members[c] if instance.option(auv, g) is None)
            cost[i, j] = float(np.hypot(*(centre - start))) + _PENALTY * missing
    rows, cols = linear_sum_assignment(cost)
    orphans: list[int] = []
    for i, j in zip(rows, cols, strict=True):
        auv = usable[int(i)]
        for g in members[clusters[int(j)]]:
            (result[auv] if instance.option(auv, g) is not None else orphans).append(g)
    return orphans


def _mission_regions(instance: PlanningInstance, groups: list[int]) -> list[list[int]] | None:
    """``groups`` by the region of their waypoint (in region order); ``None`` when
    some waypoint has no region."""
    by: dict[str, list[int]] = {}
    for g in groups:
        region = instance.mission.waypoint(instance.groups[g].waypoint).region
        if region is None:
            return None
        by.setdefault(str(region), []).append(g)
    return [by[r] for r in sorted(by)]


def _regions_to_auvs(
    instance: PlanningInstance,
    usable: list[str],
    regions: list[list[int]],
    result: dict[str, list[int]],
    transmissions: bool,
) -> list[int]:
    """Steps 1 and 2 by the mission's regions, largest first (a bin-packing rule).

    Regions go in decreasing order of the least estimated workload any AUV
    would have doing one alone, each to the AUV that can perform the most of
    its groups and, among those, whose estimated workload with it is the
    least (:func:`estimate_workload`, its current groups and the region's),
    so that an AUV takes a second region only where that keeps the largest
    workload down.  The balance of single groups (step 5) is left out after
    it: on a generated mission of 3 AUVs in 6 regions it moved one group of a
    region to another region's AUV, which lowered the largest estimate (with
    the runs to the TC) by 17 s and lengthened the plan constructed from the
    allocation from 6 689 to 10 390 s.  A local search moving and swapping
    whole regions between AUVs did not pay either (measured: with the runs
    in the estimate the start was already its local optimum on 13 missions;
    without, it lowered the estimate on 4 and lengthened each one's
    constructed plan, by 3 to 17 %).  Returns the orphans (groups its AUV
    cannot perform).
    """

    def estimate(auv: str, groups: list[int]) -> float:
        return estimate_workload(instance, auv, groups, transmissions=transmissions)

    able = {
        (a, r): [g for g in groups if instance.option(a, g) is not None]
        for a in usable
        for r, groups in enumerate(regions)
    }
    order = sorted(range(len(regions)), key=lambda r: -min(estimate(a, able[a, r]) for a in usable))
    orphans: list[int] = []
    for r in order:
        auv = min(
            usable,
            key=lambda a: (-len(able[a, r]), estimate(a, [*result[a], *able[a, r]]), a),
        )
        result[auv].extend(able[auv, r])
        orphans.extend(g for g in regions[r] if g not in able[auv, r])
    return orphans


def _centre(instance: PlanningInstance, auv: str, groups: list[int]) -> NDArray[np.float64]:
    if not groups:
        return np.array(_xy(instance, instance.mission.auv(auv).start), dtype=float)
    pts = np.array([_xy(instance, instance.groups[g].waypoint) for g in groups], dtype=float)
    centre: NDArray[np.float64] = pts.mean(axis=0)
    return centre


def _assign_subclusters(
    instance: PlanningInstance,
    capable: list[str],
    groups: list[int],
    result: dict[str, list[int]],
    seed: int,
) -> None:
    points = np.array([_xy(instance, instance.groups[g].waypoint) for g in groups], dtype=float)
    labels = _kmeans(points, len(capable), seed)
    clusters = sorted(set(int(x) for x in labels))
    cost = np.zeros((len(capable), len(clusters)))
    for i, auv in enumerate(capable):
        here = _centre(instance, auv, result[auv])
        for j, c in enumerate(clusters):
            centre = points[labels == c].mean(axis=0)
            cost[i, j] = float(np.hypot(*(centre - here)))
    rows, cols = linear_sum_assignment(cost)
    for i, j in zip(rows, cols, strict=True):
        c = clusters[int(j)]
        result[capable[int(i)]].extend(g for g, lab in zip(groups, labels, strict=True) if lab == c)


def _feed_idle(
    instance: PlanningInstance, result: dict[str, list[int]], seed: int, transmissions: bool
) -> None:
    while True:
        fed = False
        for idle in [a for a, gs in result.items() if not gs]:
            best: tuple[float, str, list[int]] | None = None
            for donor, gs in result.items():
                shareable = [g for g in gs if instance.option(idle, g) is not None]
                if len(shareable) < 2:
                    continue
                load = estimate_workload(instance, donor, gs, transmissions=transmissions)
                if best is None or load > best[0]:
                    best = (load, donor, shareable)
            if best is None:
                continue
            _, donor, shareable = best
            points = np.array(
                [_xy(instance, instance.groups[g].waypoint) for g in shareable], dtype=float
            )
            labels = _kmeans(points, 2, seed)
            if len(set(int(x) for x in labels)) < 2:
                half = len(shareable) // 2
                labels = np.array([0] * half + [1] * (len(shareable) - half))
            start = np.array(_xy(instance, instance.mission.auv(idle).start))
            near = min(
                (0, 1),
                key=lambda c: float(np.hypot(*(points[labels == c].mean(axis=0) - start))),
            )
            taken = [g for g, lab in zip(shareable, labels, strict=True) if lab == near]
            result[donor] = [g for g in result[donor] if g not in taken]
            result[idle] = taken
            fed = True
        if not fed:
            return


def _spread(instance: PlanningInstance, g: int, centre: NDArray[np.float64]) -> float:
    """Distance from ``centre`` to group ``g``'s waypoint."""
    return float(np.hypot(*(np.array(_xy(instance, instance.groups[g].waypoint)) - centre)))


def _store_sums(level: int, units: list[int], capacity: int) -> set[int]:
    """Store levels reachable from ``level`` by adding some of ``units`` (at most ``capacity``)."""
    sums = {level}
    for u in units:
        if u:
            sums |= {s + u for s in sums if s + u <= capacity}
    return sums


def _fill_a_store(instance: PlanningInstance, result: dict[str, list[int]]) -> None:
    """Step 6: move the fewest groups that let some sender fill a store exactly.

    A store of capacity ``C`` at level ``l_0`` is full after the visits of a
    subset of the AUV's groups whose units sum to ``C - l_0``.  When no move
    does that, a sender may still top a store up with extra takes where its
    groups are
    (:meth:`~cpfleet.planning.instance.PlanningInstance.fills_a_store`): then
    nothing moves, or the nearest group where it could moves to it.  Nothing moves
    when some AUV able to send can already do so, or when none can even with
    every group it may perform (the diagnosis reports that).
    """
    if not instance.needs_transmission or instance.transmission_centre is None:
        return
    senders = [a.name for a in instance.auvs if instance.can_transmit(a.name)]

    def units(auv: str, groups: list[int], attr: str) -> list[int]:
        return [getattr(o, attr) for g in groups if (o := instance.option(auv, g)) is not None]

    def levels(auv: str) -> tuple[tuple[str, int, int], ...]:
        v = instance.mission.auv(auv)
        return (
            ("image_units", v.initial_image_data, v.image_capacity),
            ("sample_units", v.initial_sample_data, v.sample_capacity),
        )

    for auv in senders:
        for attr, level, cap in levels(auv):
            if cap in _store_sums(level, units(auv, result[auv], attr), cap):
                return
    best: tuple[int, float, str, tuple[int, ...]] | None = None
    # failing that, the nearest group where a sender could top a store up
    fill_move: tuple[int, float, str, tuple[int, ...]] | None = None
    for auv in senders:
        centre = _centre(instance, auv, result[auv])
        foreign = [
            g
            for other, gs in result.items()
            if other != auv
            for g in gs
            if instance.option(auv, g) is not None
        ]
        distance = {g: _spread(instance, g, centre) for g in foreign}
        foreign.sort(key=lambda g: (distance[g], g))
        fillers = (g for g in foreign if instance.can_fill(auv, instance.groups[g].waypoint))
        if (g := next(fillers, None)) is not None:
            nearest: tuple[int, float, str, tuple[int, ...]] = (1, distance[g], auv, (g,))
            if fill_move is None or nearest < fill_move:
                fill_move = nearest
        for attr, level, cap in levels(auv):
            # fewest moved groups reaching each level, own groups first (free)
            reach: dict[int, tuple[int, ...]] = dict.fromkeys(
                _store_sums(level, units(auv, result[auv], attr), cap), ()
            )
            for g in foreign:
                option = instance.option(auv, g)
                assert option is not None
                u = getattr(option, attr)
                if not u:
                    continue
                for s, moved in list(reach.items()):
                    t = s + u
                    if t <= cap and (t not in reach or len(moved) + 1 < len(reach[t])):
                        reach[t] = (*moved, g)
            if cap not in reach:
                continue
            moved = reach[cap]
            key = (len(moved), sum(distance[g] for g in moved), auv, moved)
            if best is None or key < best:
                best = key
    if best is None:
        # no move fills a store by visits alone: a sender that can top one up
        # with extra takes where its groups are needs nothing
        if any(instance.fills_a_store(auv, result[auv]) for auv in senders):
            return
        best = fill_move
    if best is None:
        return
    _, _, auv, moved = best
    for other in result:
        if other != auv:
            result[other] = [g for g in result[other] if g not in moved]
    result[auv].extend(moved)


def _balance(instance: PlanningInstance, result: dict[str, list[int]], transmissions: bool) -> None:
    def estimate(auv: str, groups: list[int]) -> float:
        return estimate_workload(instance, auv, groups, transmissions=transmissions)

    loads = {a: estimate(a, gs) for a, gs in result.items()}
    for _ in range(_BALANCE_ROUNDS):
        worst = max(loads, key=lambda a: (loads[a], a))
        if len(result[worst]) <= 1:
            return
        best: tuple[float, int, str, float, float] | None = None
        # candidate groups: those nearest to another AUV's centre
        centres = {a: _centre(instance, a, gs) for a, gs in result.items()}
        for other in result:
            if other == worst:
                continue
            movable = [g for g in result[worst] if instance.option(other, g) is not None]
            if not movable:
                continue
            movable.sort(
                key=lambda g: float(
                    np.hypot(
                        *(np.array(_xy(instance, instance.groups[g].waypoint)) - centres[other])
                    )
                )
            )
            for g in movable[:6]:
                rest = [x for x in result[worst] if x != g]
                w_from = estimate(worst, rest)
                w_to = estimate(other, [*result[other], g])
                new_max = max(w_from, w_to)
                if new_max < loads[worst] - 1e-6 and (best is None or new_max < best[0]):
                    best = (new_max, g, other, w_from, w_to)
        if best is None:
            return
        _, g, other, w_from, w_to = best
        result[worst].remove(g)
        result[other].append(g)
        loads[worst], loads[other] = w_from, w_to
