"""The oil-platform domain's actions, grounded against a mission.

:func:`ground_action` reads one :class:`~cpfleet.plan.timed_plan.TimedAction`
of a timed plan (name and arguments as the domain orders them) into a
:class:`GroundAction` that names its vehicles and places, and states the
action's numeric semantics as the domain defines them:

================================  ==========================  ==================================
action                            energy at start             effect at end
================================  ==========================  ==================================
``rexrov_navigate  d``            ``e >= d * rate + reserve``  ``e -= d * rate``
``rexrov_explore_ob``             ``e >= P * rate + reserve``  ``e -= P * rate``
``rexrov_refuelling  d``          ``d * rate <= e <= th * C``  ``e := C``
``rexrov_undock``                 --                           ``e -= undock_energy``
take image / sample, target       ``e >= action_min_energy``   ``e -= action_energy``
``rexrov_send_image_data``        ``e >= send_image_min``      ``e -= send_energy``, image := 0
``rexrov_send_sample_data``       ``e >= send_sample_min``     ``e -= send_energy``, sample := 0
================================  ==========================  ==================================

where ``d`` is the leg's distance (:meth:`Mission.distance`), ``P`` the circle
perimeter, ``C`` the AUV's capacity and ``th`` the refuel threshold.  Takes add
``ob_image_capture`` / ``ob_sample_inspection`` units (``rexrov_target_id``
adds one image unit) and need a store below capacity; sends need a full store.
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import StrEnum

from cpfleet.exceptions import CpfleetInputError
from cpfleet.mission import AUV, GoalKind, Mission
from cpfleet.plan.timed_plan import TimedAction
from cpfleet.vocabulary import Action

__all__ = ["ActionKind", "GroundAction", "ground_action", "ground_plan"]


class ActionKind(StrEnum):
    """The durative actions of the oil-platform domain."""

    NAVIGATE = Action.NAVIGATE
    ASV_NAVIGATE = Action.ASV_NAVIGATE
    REFUEL = Action.REFUEL
    UNDOCK = Action.UNDOCK
    EXPLORE = Action.EXPLORE
    TAKE_IMAGE = Action.TAKE_IMAGE
    TAKE_SAMPLE = Action.TAKE_SAMPLE
    TARGET_APPROACH = Action.APPROACH
    TARGET_ID = Action.IDENTIFY
    SEND_IMAGE = Action.SEND_IMAGE
    SEND_SAMPLE = Action.SEND_SAMPLE

    @property
    def is_motion(self) -> bool:
        """Whether the action moves its vehicle along a track."""
        return self in _MOTION

    @property
    def label(self) -> str:
        """A short name for legends (``navigate``, ``refuel``, ...)."""
        return _LABELS[self]


_MOTION = frozenset(
    {ActionKind.NAVIGATE, ActionKind.ASV_NAVIGATE, ActionKind.REFUEL, ActionKind.EXPLORE}
)

_LABELS = {
    ActionKind.NAVIGATE: "navigate",
    ActionKind.ASV_NAVIGATE: "ASV navigate",
    ActionKind.REFUEL: "refuel",
    ActionKind.UNDOCK: "undock",
    ActionKind.EXPLORE: "explore",
    ActionKind.TAKE_IMAGE: "take image",
    ActionKind.TAKE_SAMPLE: "take sample",
    ActionKind.TARGET_APPROACH: "target approach",
    ActionKind.TARGET_ID: "target id",
    ActionKind.SEND_IMAGE: "send image",
    ActionKind.SEND_SAMPLE: "send sample",
}

#: Arity of each action (the domain's parameter lists).
_ARITY = {
    ActionKind.NAVIGATE: 3,
    ActionKind.ASV_NAVIGATE: 3,
    ActionKind.REFUEL: 4,
    ActionKind.UNDOCK: 2,
    ActionKind.EXPLORE: 3,
    ActionKind.TAKE_IMAGE: 4,
    ActionKind.TAKE_SAMPLE: 4,
    ActionKind.TARGET_APPROACH: 3,
    ActionKind.TARGET_ID: 4,
    ActionKind.SEND_IMAGE: 2,
    ActionKind.SEND_SAMPLE: 2,
}


@dataclass(frozen=True, slots=True)
class GroundAction:
    """One plan action with its roles named.

    Attributes
    ----------
    kind
        The domain action.
    auv
        The AUV performing it (``None`` for ``asv_wamv_navigate``).
    asv
        The ASV involved (navigation of the ASV, refuelling), else ``None``.
    origin
        Where a move starts (navigations and refuels), else ``None``.
    waypoint
        Where the action leaves its vehicle: a move's destination, otherwise
        the waypoint the action takes place at.
    observation
        The observation point, for explore, take and target actions.
    sensor
        The sensor object, for take and target-identification actions.
    """

    kind: ActionKind
    auv: str | None
    asv: str | None
    origin: str | None
    waypoint: str
    observation: str | None = None
    sensor: str | None = None

    @property
    def vehicles(self) -> tuple[str, ...]:
        """The vehicles the action occupies (the AUV first)."""
        return tuple(v for v in (self.auv, self.asv) if v is not None)

    @property
    def vehicle(self) -> str:
        """The vehicle that moves or acts (the AUV, or the ASV for its navigation)."""
        name = self.auv if self.auv is not None else self.asv
        assert name is not None
        return name

    # -- the domain's numbers ---------------------------------------------------

    def distance(self, mission: Mission) -> float:
        """Ground distance of the action's track: ``d(origin, waypoint)``, ``P`` or 0."""
        if self.kind is ActionKind.EXPLORE:
            return float(mission.constants.circle_perimeter)
        if self.origin is not None:
            return float(mission.distance(self.origin, self.waypoint))
        return 0.0

    def energy_drain(self, mission: Mission, auv: AUV | None = None) -> float:
        """Energy the domain subtracts at the action's end (0 for a refuel and the ASV).

        ``auv`` overrides the mission's AUV record (e.g. with an estimated rate).
        """
        if self.auv is None or self.kind is ActionKind.REFUEL:
            return 0.0
        a = auv if auv is not None else mission.auv(self.auv)
        c = mission.constants
        if self.kind in (ActionKind.NAVIGATE, ActionKind.EXPLORE):
            return self.distance(mission) * a.consumption_rate
        if self.kind is ActionKind.UNDOCK:
            return float(c.undock_energy)
        if self.kind in (ActionKind.SEND_IMAGE, ActionKind.SEND_SAMPLE):
            return float(c.send_energy)
        return float(c.action_energy)

    def min_energy(self, mission: Mission, auv: AUV | None = None) -> float:
        """Least energy the domain requires at the action's start (0 when unconstrained)."""
        if self.auv is None:
            return 0.0
        a = auv if auv is not None else mission.auv(self.auv)
        c = mission.constants
        if self.kind in (ActionKind.NAVIGATE, ActionKind.EXPLORE):
            return self.distance(mission) * a.consumption_rate + c.navigation_reserve
        if self.kind is ActionKind.REFUEL:
            return self.distance(mission) * a.consumption_rate
        if self.kind is ActionKind.UNDOCK:
            return 0.0
        if self.kind is ActionKind.SEND_IMAGE:
            return float(c.send_image_min_energy)
        if self.kind is ActionKind.SEND_SAMPLE:
            return float(c.send_sample_min_energy)
        return float(c.action_min_energy)

    def max_energy(self, mission: Mission) -> float | None:
        """Most energy allowed at the start (a refuel's ``th * C``), else ``None``."""
        if self.kind is not ActionKind.REFUEL or self.auv is None:
            return None
        return mission.constants.refuel_threshold * mission.auv(self.auv).energy_capacity

    def image_units(self, mission: Mission) -> int:
        """Image-store units the action adds at its end."""
        if self.kind is ActionKind.TARGET_ID:
            return 1
        if self.kind is ActionKind.TAKE_IMAGE and self.observation is not None:
            return mission.observation_point(self.observation).image_data or 0
        return 0

    def sample_units(self, mission: Mission) -> int:
        """Sample-store units the action adds at its end."""
        if self.kind is ActionKind.TAKE_SAMPLE and self.observation is not None:
            return mission.observation_point(self.observation).sample_data or 0
        return 0

    def achieves(self) -> tuple[GoalKind, str] | None:
        """The goal ``(kind, target)`` whose predicate the action makes true, if any."""
        if self.kind is ActionKind.EXPLORE and self.observation is not None:
            return (GoalKind.EXPLORE, self.observation)
        if self.kind is ActionKind.TAKE_IMAGE and self.observation is not None:
            return (GoalKind.IMAGE, self.observation)
        if self.kind is ActionKind.TAKE_SAMPLE and self.observation is not None:
            return (GoalKind.SAMPLE, self.observation)
        if self.kind is ActionKind.TARGET_ID and self.observation is not None:
            return (GoalKind.TARGET, self.observation)
        if self.kind in (ActionKind.SEND_IMAGE, ActionKind.SEND_SAMPLE):
            return (GoalKind.DATA, self.waypoint)
        return None


def _fail(action: TimedAction, message: str) -> CpfleetInputError:
    where = f"line {action.line}: " if action.line is not None else ""
    return CpfleetInputError(f"{where}action {action.signature}: {message}")


def ground_action(action: TimedAction, mission: Mission) -> GroundAction:
    """Name the roles of ``action`` and check them against ``mission``.

    Raises
    ------
    CpfleetInputError
        For an action the domain does not have, a wrong number of arguments, or
        an argument that is not an object of the right type in the mission.
    """
    try:
        kind = ActionKind(action.name)
    except ValueError:
        raise _fail(action, "is not an action of the oil-platform domain") from None
    args = action.args
    if len(args) != _ARITY[kind]:
        raise _fail(action, f"expects {_ARITY[kind]} arguments, got {len(args)}")
    waypoints = set(mission.waypoint_names)
    auvs = {a.name for a in mission.auvs}
    asv = mission.asv.name if mission.asv is not None else None
    obs = {o.name for o in mission.observation_points}

    def need(value: str, allowed: set[str] | None, what: str) -> str:
        if allowed is None or value not in allowed:
            raise _fail(action, f"{value!r} is not a {what} of mission {mission.name!r}")
        return value

    asv_set = {asv} if asv is not None else None
    if kind is ActionKind.ASV_NAVIGATE:
        ground = GroundAction(
            kind,
            None,
            need(args[0], asv_set, "surface vehicle"),
            need(args[1], waypoints, "waypoint"),
            need(args[2], waypoints, "waypoint"),
        )
    elif kind is ActionKind.REFUEL:
        ground = GroundAction(
            kind,
            need(args[1], auvs, "AUV"),
            need(args[0], asv_set, "surface vehicle"),
            need(args[2], waypoints, "waypoint"),
            need(args[3], waypoints, "waypoint"),
        )
    elif kind is ActionKind.NAVIGATE:
        ground = GroundAction(
            kind,
            need(args[0], auvs, "AUV"),
            None,
            need(args[1], waypoints, "waypoint"),
            need(args[2], waypoints, "waypoint"),
        )
    elif kind in (ActionKind.UNDOCK, ActionKind.SEND_IMAGE, ActionKind.SEND_SAMPLE):
        ground = GroundAction(
            kind, need(args[0], auvs, "AUV"), None, None, need(args[1], waypoints, "waypoint")
        )
    elif kind is ActionKind.EXPLORE:
        ground = GroundAction(
            kind,
            need(args[0], auvs, "AUV"),
            None,
            None,
            need(args[1], waypoints, "waypoint"),
            observation=need(args[2], obs, "observation point"),
        )
    else:  # take image / sample, target approach / id: (rov, o, wp[, s])
        ground = GroundAction(
            kind,
            need(args[0], auvs, "AUV"),
            None,
            None,
            need(args[2], waypoints, "waypoint"),
            observation=need(args[1], obs, "observation point"),
            sensor=args[3] if len(args) == 4 else None,
        )
    if ground.origin is not None and not mission.has_distance(ground.origin, ground.waypoint):
        raise _fail(action, f"mission has no distance {ground.origin} -> {ground.waypoint}")
    return ground


def ground_plan(actions: tuple[TimedAction, ...], mission: Mission) -> tuple[GroundAction, ...]:
    """:func:`ground_action` of every action, in order."""
    return tuple(ground_action(a, mission) for a in actions)
