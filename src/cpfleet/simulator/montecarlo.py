"""Monte Carlo execution of a timed plan: many seeded runs in an uncertain sea.

:func:`monte_carlo` executes one plan ``N`` times with :func:`~cpfleet.simulator.execute`,
each run in a world drawn at random around a forecast, and summarises how
often the plan holds.  The runs are independent Dask tasks (a
:class:`~distributed.LocalCluster` by default, or an existing scheduler).

What run ``i`` draws
--------------------
* **Current.**  The forecast ``c_f(x, y)`` (uniform ``(u_f, v_f)``, or a
  :class:`~cpfleet.currents.CurrentField`) plus Gaussian noise per component:
  ``c_i(x, y) = c_f(x, y) + e_i + z_i(x, y)``, with the run's offset
  ``e_i ~ N(0, sigma^2 I_2)`` (``current_sigma``) and, when ``spatial_sigma
  = s > 0``, an independent ``N(0, s^2 I_2)`` at every node of a grid of
  spacing ``L`` (``spatial_scale``) over the waypoints' bounding box padded
  by ``L``, interpolated bilinearly between the nodes (so ``z_i`` varies over
  distances of about ``L``).  The run's current holds for the whole run and
  is what the simulator moves the vehicles through (a uniform
  :class:`~cpfleet.simulator.SeaCurrent`, or a field sampled along each
  track).  Variation in time comes from ``move_sigma = g > 0``: each move
  then sees ``c_i + N(0, g^2 I_2)`` (the simulator's
  :class:`~cpfleet.simulator.Perturbation`, which a ``perturbation`` gives
  in full, with speed and duration noise).
* **Faults.**  Each :class:`RandomFault` happens in a run with its
  probability ``p``; a battery fault on ``*`` strikes an AUV drawn uniformly,
  and one with an onset window ``[t0, t1]`` starts at a time drawn uniformly
  in it.  A plain fault (``battery:rexrov1:2@300``) happens in every run.
  Specifications (:func:`parse_random_fault`)::

      [p=PROB:]battery:VEHICLE|*:FACTOR[@TIME|@T0..T1]
      [p=PROB:]delay:PATTERN:FACTOR[:COUNT]

* **Seeds.**  ``numpy.random.SeedSequence(seed).spawn(N)[i]`` seeds run
  ``i``; its children seed the current, the faults, and the simulator's
  perturbation and replanner.  Every draw is made before the runs are
  submitted, and results are kept in run order, so the same seed gives the
  same runs whatever the number of Dask workers; and since a spawned child
  depends only on ``seed`` and ``i``, the first ``k`` runs of ``N`` are the
  ``k`` runs of ``k``.  With replanning, a run is as reproducible as the
  replanner: :func:`cpfleet.solve` counts its work deterministically, but on a
  loaded machine its wall-clock ceiling may cut a replan short.

Replanning
----------
With ``replan=True`` the dispatcher replans as in
:func:`~cpfleet.simulator.execute`, with ``planner`` (``"solve"`` or the much
faster ``"heuristic"``).  Those plan the remaining mission for still water
(the dispatcher's consumption adaptation budgets the energy per metre it has
observed); with ``replan_forecast`` they plan it for the forecast current
(:class:`ForecastPlanner`), as a current-aware first plan is made, and the
dispatcher expects each move to drain what it drains in the forecast, so
that only a run's departure from the forecast triggers a replan.

What a run reports
------------------
Goals lost, executed makespan (when the last action that ran ended, so a run
that loses goals may end early), replans, and the least energy margin
``m = min_a min_t (e_a(t) - reserve)`` over the AUVs ``a``.  A run is a
*success* when every goal is achieved, no battery ran dry and ``m >= 0``.

The summary (:class:`MonteCarloResult`): the success rate ``k / N`` with its
95 % Wilson score interval

.. math::

    \\frac{\\hat p + z^2/2N \\pm z \\sqrt{\\hat p (1 - \\hat p)/N + z^2/4N^2}}{1 + z^2/N},
    \\quad z = 1.96,

goals lost per run (mean, worst), executed makespan (mean, 95th percentile
by linear interpolation, worst), replans per run (mean, worst) and the least
energy margin over all runs.

Dask is the ``sim`` extra (``pip install "cpfleet[sim]"``); without it
:func:`monte_carlo` raises :class:`ModuleNotFoundError` saying so.
"""

from __future__ import annotations

import json
import math
import time
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np

from cpfleet.cluster import ProgressBar, distributed, open_client
from cpfleet.currents import CurrentField, SeaCurrent
from cpfleet.exceptions import CpfleetError, CpfleetInputError
from cpfleet.mission import Mission
from cpfleet.plan.timed_plan import TimedPlan
from cpfleet.simulator.config import DEFAULT_STEP, SimulationConfig
from cpfleet.simulator.dispatcher import Dispatcher, ReplanPolicy
from cpfleet.simulator.disturbances import (
    BatteryFault,
    DelayFault,
    Disturbances,
    Fault,
    Perturbation,
    parse_fault,
)
from cpfleet.simulator.events import EventKind
from cpfleet.simulator.replanning import (
    Planner,
    PlanRequest,
    default_planner,
    heuristic_planner,
)
from cpfleet.simulator.simulator import (
    CurrentLike,
    MissionLike,
    PlanLike,
    _plan_argument,
    execute,
)

__all__ = [
    "MAX_GRID_NODES",
    "MISSING_DASK",
    "PLANNERS",
    "ForecastPlanner",
    "MonteCarloProgress",
    "MonteCarloProgressLine",
    "MonteCarloResult",
    "MonteCarloRun",
    "RandomFault",
    "monte_carlo",
    "parse_random_fault",
]

#: The replanners :func:`monte_carlo` knows by name.
PLANNERS: dict[str, Planner] = {"solve": default_planner, "heuristic": heuristic_planner}

#: The message of the error raised when Dask is not installed.
MISSING_DASK = (
    'Monte Carlo execution runs on Dask, which is not installed: pip install "cpfleet[sim]"'
)

#: Energy margins above ``-_MARGIN_TOLERANCE`` count as not below the reserve.
_MARGIN_TOLERANCE = 1e-9

#: Normal quantile of the 95 % interval.
_Z95 = 1.959963984540054


# -- faults ---------------------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class RandomFault:
    """A fault that happens in a run with some probability (see the module docstring).

    Parameters
    ----------
    fault
        The fault when it happens.  For ``any_vehicle`` its vehicle is ignored.
    probability
        Chance that it happens in a run, in ``[0, 1]``.
    any_vehicle
        A battery fault strikes an AUV drawn uniformly among the mission's.
    window
        A battery fault starts at a time drawn uniformly in ``[t0, t1]``
        seconds (``None``: at the fault's own time).

    Raises
    ------
    CpfleetInputError
        On a probability outside ``[0, 1]``, a window that is not
        ``0 <= t0 <= t1`` (finite), or a window or ``any_vehicle`` on a delay fault.
    """

    fault: Fault
    probability: float = 1.0
    any_vehicle: bool = False
    window: tuple[float, float] | None = None

    def __post_init__(self) -> None:
        p = self.probability
        if isinstance(p, bool) or not isinstance(p, int | float) or not 0.0 <= p <= 1.0:
            raise CpfleetInputError(
                f"fault {self}: probability must be a number in [0, 1], got {p!r}",
                field="fault",
            )
        if not isinstance(self.fault, BatteryFault) and (self.any_vehicle or self.window):
            raise CpfleetInputError(
                f"fault {self.fault}: a vehicle '*' or an onset window T0..T1 applies to "
                "battery faults only",
                field="fault",
            )
        if self.window is not None:
            t0, t1 = self.window
            if not (math.isfinite(t0) and math.isfinite(t1) and 0.0 <= t0 <= t1):
                raise CpfleetInputError(
                    f"fault {self.fault}: onset window must be T0..T1 with 0 <= T0 <= T1, "
                    f"got {t0!r}..{t1!r}",
                    field="fault",
                )

    def draw(self, rng: np.random.Generator, auvs: Sequence[str]) -> Fault | None:
        """The fault of one run, or ``None`` when it does not happen.

        Three uniform variates are drawn whatever happens (occurrence, vehicle,
        onset), so the draws of the faults after this one do not depend on it.
        """
        occurs, which, onset = (float(x) for x in rng.random(3))
        if occurs >= self.probability:
            return None
        f = self.fault
        if not isinstance(f, BatteryFault):
            return f
        vehicle = f.vehicle
        if self.any_vehicle:
            if not auvs:
                raise CpfleetInputError(f"fault {self}: the mission has no AUV", field="fault")
            vehicle = auvs[min(int(which * len(auvs)), len(auvs) - 1)]
        start = f.time
        if self.window is not None:
            t0, t1 = self.window
            start = t0 + onset * (t1 - t0)
        return BatteryFault(vehicle, f.factor, start)

    def __str__(self) -> str:
        prefix = "" if self.probability == 1 else f"p={self.probability:g}:"
        f = self.fault
        if isinstance(f, BatteryFault):
            vehicle = "*" if self.any_vehicle else f.vehicle
            onset = (
                f"{self.window[0]:g}..{self.window[1]:g}"
                if self.window is not None
                else f"{f.time:g}"
            )
            return f"{prefix}battery:{vehicle}:{f.factor:g}@{onset}"
        return f"{prefix}{f}"


def parse_random_fault(spec: str) -> RandomFault:
    """Read ``[p=PROB:]SPEC`` (see the module docstring) into a :class:`RandomFault`.

    ``SPEC`` is a fault of :func:`~cpfleet.simulator.parse_fault`; a battery
    fault may name the vehicle ``*`` (any AUV) and an onset window ``@T0..T1``.

    Raises
    ------
    CpfleetInputError
        When the specification is malformed (the message names it).
    """
    text = spec.strip()
    probability = 1.0
    if text.lower().startswith("p="):
        head, sep, text = text[2:].partition(":")
        try:
            if not sep:
                raise ValueError
            probability = float(head)
        except ValueError:
            raise CpfleetInputError(
                f"fault {spec!r}: expected 'p=PROB:SPEC' with PROB a number in [0, 1]",
                field="fault",
            ) from None
        if not 0.0 <= probability <= 1.0:
            raise CpfleetInputError(
                f"fault {spec!r}: probability must be in [0, 1], got {probability:g}",
                field="fault",
            )
    kind, _, rest = text.partition(":")
    if kind.strip().lower() != "battery":
        return RandomFault(parse_fault(text), probability)
    vehicle, _, tail = rest.partition(":")
    any_vehicle = vehicle.strip() == "*"
    factor_text, at, onset = tail.partition("@")
    window: tuple[float, float] | None = None
    if ".." in onset:
        low, _, high = onset.partition("..")
        try:
            window = (float(low), float(high))
        except ValueError:
            raise CpfleetInputError(
                f"fault {spec!r}: onset window must be T0..T1 in seconds", field="fault"
            ) from None
        onset = low
    fault = parse_fault(f"battery:{'any' if any_vehicle else vehicle}:{factor_text}{at}{onset}")
    if any_vehicle and isinstance(fault, BatteryFault):
        fault = BatteryFault("*", fault.factor, fault.time)
    return RandomFault(fault, probability, any_vehicle, window)


def _random_fault(value: object) -> RandomFault:
    if isinstance(value, RandomFault):
        return value
    if isinstance(value, BatteryFault | DelayFault):
        return RandomFault(value)
    if isinstance(value, str):
        return parse_random_fault(value)
    raise TypeError(
        "faults must be RandomFault, BatteryFault, DelayFault or specification strings, "
        f"got {type(value).__name__} {value!r}"[:300]
    )


# -- runs and their summary -----------------------------------------------------------


@dataclass(frozen=True, slots=True)
class MonteCarloRun:
    """What one run of a Monte Carlo execution drew and produced.

    Attributes
    ----------
    index
        The run's index ``i`` (its seed is the ``i``-th child of the seed).
    current
        The current ``(u, v)`` of the run, in m/s (with a current field, its
        mean over the field's nodes).
    faults
        The faults that happened, as specifications.
    goals_lost
        Mission goals not achieved.
    executed_makespan
        When the last action that ran ended (s).
    replans, replans_adopted
        Replanning attempts, and those whose plan was adopted.
    min_energy_margin
        ``min_a min_t (e_a(t) - reserve)`` over the AUVs.
    energy_depleted
        Whether a battery ran dry.
    success
        Every goal achieved, no battery dry and ``min_energy_margin >= 0``.
    wall_time
        Seconds the run took to compute (not compared).
    """

    index: int
    current: tuple[float, float]
    faults: tuple[str, ...]
    goals_lost: int
    executed_makespan: float
    replans: int
    replans_adopted: int
    min_energy_margin: float
    energy_depleted: bool
    success: bool
    wall_time: float = field(default=0.0, compare=False)

    def to_dict(self) -> dict[str, Any]:
        return {
            "index": self.index,
            "current": [round(self.current[0], 9), round(self.current[1], 9)],
            "faults": list(self.faults),
            "goals_lost": self.goals_lost,
            "executed_makespan": round(self.executed_makespan, 6),
            "replans": self.replans,
            "replans_adopted": self.replans_adopted,
            "min_energy_margin": round(self.min_energy_margin, 6),
            "energy_depleted": self.energy_depleted,
            "success": self.success,
            "wall_time": round(self.wall_time, 6),
        }


def wilson_interval(successes: int, total: int, z: float = _Z95) -> tuple[float, float]:
    """Wilson score interval of a proportion ``successes / total`` (see the module docstring)."""
    if total <= 0:
        return (0.0, 1.0)
    p = successes / total
    denominator = 1.0 + z * z / total
    centre = (p + z * z / (2 * total)) / denominator
    half = z * math.sqrt(p * (1 - p) / total + z * z / (4 * total * total)) / denominator
    low = 0.0 if successes == 0 else max(0.0, centre - half)
    high = 1.0 if successes == total else min(1.0, centre + half)
    return (low, high)


@dataclass(frozen=True)
class MonteCarloResult:
    """The runs of :func:`monte_carlo` and their summary (see the module docstring).

    Attributes
    ----------
    mission
        The mission's name.
    planned_makespan
        The plan's makespan (s).
    goals_total
        Goals of the mission.
    runs
        Every run, in index order.
    settings
        What the runs were drawn from: forecast current, ``current_sigma``,
        fault specifications, replanning, replanner, seed, perturbation, step.
    wall_time
        Seconds the whole Monte Carlo execution took (not compared).
    """

    mission: str
    planned_makespan: float
    goals_total: int
    runs: tuple[MonteCarloRun, ...]
    settings: dict[str, Any]
    wall_time: float = field(default=0.0, compare=False)

    def _values(self, name: str) -> np.ndarray[Any, np.dtype[np.float64]]:
        return np.array([float(getattr(r, name)) for r in self.runs], dtype=float)

    @property
    def successes(self) -> int:
        return sum(1 for r in self.runs if r.success)

    @property
    def success_rate(self) -> float:
        """Fraction of the runs that succeeded."""
        return self.successes / len(self.runs) if self.runs else 0.0

    @property
    def success_interval(self) -> tuple[float, float]:
        """95 % Wilson score interval of the success rate."""
        return wilson_interval(self.successes, len(self.runs))

    @property
    def goals_lost_mean(self) -> float:
        return float(self._values("goals_lost").mean()) if self.runs else 0.0

    @property
    def goals_lost_worst(self) -> int:
        return max((r.goals_lost for r in self.runs), default=0)

    @property
    def makespans(self) -> np.ndarray[Any, np.dtype[np.float64]]:
        """The executed makespans, in run order."""
        return self._values("executed_makespan")

    @property
    def makespan_mean(self) -> float:
        return float(self.makespans.mean()) if self.runs else math.nan

    @property
    def makespan_p95(self) -> float:
        """95th percentile of the executed makespan (linear interpolation)."""
        return float(np.percentile(self.makespans, 95)) if self.runs else math.nan

    @property
    def makespan_worst(self) -> float:
        return float(self.makespans.max()) if self.runs else math.nan

    @property
    def replans_mean(self) -> float:
        return float(self._values("replans").mean()) if self.runs else 0.0

    @property
    def replans_worst(self) -> int:
        return max((r.replans for r in self.runs), default=0)

    @property
    def min_energy_margin(self) -> float:
        """The least energy margin over every run."""
        return min((r.min_energy_margin for r in self.runs), default=math.nan)

    def summary(self) -> dict[str, Any]:
        """The headline numbers as a JSON-compatible dictionary."""
        low, high = self.success_interval
        return {
            "runs": len(self.runs),
            "successes": self.successes,
            "success_rate": round(self.success_rate, 6),
            "success_interval_95": [round(low, 6), round(high, 6)],
            "goals_lost_per_run": round(self.goals_lost_mean, 6),
            "goals_lost_worst": self.goals_lost_worst,
            "runs_losing_goals": sum(1 for r in self.runs if r.goals_lost),
            "executed_makespan_mean": round(self.makespan_mean, 6),
            "executed_makespan_p95": round(self.makespan_p95, 6),
            "executed_makespan_worst": round(self.makespan_worst, 6),
            "replans_per_run": round(self.replans_mean, 6),
            "replans_worst": self.replans_worst,
            "min_energy_margin": round(self.min_energy_margin, 6),
            "runs_depleted": sum(1 for r in self.runs if r.energy_depleted),
        }

    def to_dict(self) -> dict[str, Any]:
        """A JSON-compatible dictionary: mission, settings, summary, then every run."""
        return {
            "mission": self.mission,
            "planned_makespan": round(self.planned_makespan, 6),
            "goals_total": self.goals_total,
            "settings": self.settings,
            "summary": self.summary(),
            "wall_time": round(self.wall_time, 6),
            "runs": [r.to_dict() for r in self.runs],
        }

    def to_json(self) -> str:
        return json.dumps(self.to_dict(), indent=2) + "\n"

    def write_json(self, path: str | Path) -> None:
        """Write :meth:`to_json` to ``path`` atomically (see :mod:`cpfleet.files`)."""
        from cpfleet.files import write_text_atomic

        write_text_atomic(path, self.to_json())

    def report(self) -> str:
        """A few lines for a terminal."""
        s = self.summary()
        low, high = s["success_interval_95"]
        return "\n".join(
            [
                f"mission {self.mission}: {s['runs']} runs, planned {self.planned_makespan:.1f} s",
                f"success {s['successes']}/{s['runs']} ({100 * s['success_rate']:.1f} %, "
                f"95 % interval {100 * low:.1f}-{100 * high:.1f} %)",
                f"goals lost per run {s['goals_lost_per_run']:.2f} (worst {s['goals_lost_worst']} "
                f"of {self.goals_total}); batteries dry in {s['runs_depleted']} runs",
                f"executed makespan mean {s['executed_makespan_mean']:.1f} s, "
                f"95th percentile {s['executed_makespan_p95']:.1f} s, "
                f"worst {s['executed_makespan_worst']:.1f} s",
                f"replans per run {s['replans_per_run']:.2f} (worst {s['replans_worst']}); "
                f"least energy margin {s['min_energy_margin']:.2f}",
            ]
        )


# -- progress ---------------------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class MonteCarloProgress:
    """Progress after one more run finished: ``done`` of ``total``, successes, seconds, the run."""

    done: int
    total: int
    successes: int
    elapsed: float
    run: MonteCarloRun


class MonteCarloProgressLine(ProgressBar):
    """A one-line progress bar on standard error, rewritten in place on a terminal.

    ``[#####.......] 37/100 runs, 35 successful  00:12 elapsed, ~00:20 left``;
    when the stream is not a terminal, a line every 10 % of the runs.
    """

    def __call__(self, p: MonteCarloProgress) -> None:
        step = max(1, p.total // 10)
        if not self.tty and p.done % step and p.done != p.total:
            return
        text = (
            f"{self.bar(p.done, p.total)} {p.done}/{p.total} runs, {p.successes} successful  "
            f"{self.times(p.done, p.total, p.elapsed)}"
        )
        self.show(text, last=p.done == p.total)


# -- the runs -------------------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class _RunSpec:
    """What run ``index`` executes in: its current, its faults and its simulator seed."""

    index: int
    current: tuple[float, float] | CurrentField
    faults: tuple[Fault, ...]
    seed: int

    @property
    def mean_current(self) -> tuple[float, float]:
        """The current, or its mean over the field's nodes."""
        c = self.current
        if isinstance(c, CurrentField):
            return (float(c.u.mean()), float(c.v.mean()))
        return c


@dataclass(frozen=True, slots=True)
class _Setup:
    """What every run shares (sent to the workers once)."""

    replan: bool
    perturbation: Perturbation
    config: SimulationConfig
    policy: ReplanPolicy
    planner: Planner
    forecast: tuple[float, float] | None = None


#: Most grid nodes per axis of the spatial variation.
MAX_GRID_NODES = 200


def _grid_axis(values: Sequence[float], scale: float) -> np.ndarray[Any, np.dtype[np.float64]]:
    """Nodes of spacing ``L`` from ``min(values) - L`` to at least ``max(values) + L``."""
    lo, hi = min(values) - scale, max(values) + scale
    n = math.ceil((hi - lo) / scale - 1e-9) + 1
    if n > MAX_GRID_NODES:
        raise CpfleetInputError(
            f"spatial_scale {scale:g} m gives {n} grid nodes across the mission "
            f"(at most {MAX_GRID_NODES}): choose a larger scale",
            field="spatial_scale",
        )
    return np.asarray(lo + scale * np.arange(n), dtype=float)


class _CurrentDraw:
    """Draws run currents: the forecast plus the offset and the spatial noise."""

    def __init__(
        self,
        forecast: SeaCurrent | CurrentField,
        sigma: float,
        spatial_sigma: float,
        spatial_scale: float,
        mission: Mission,
    ) -> None:
        self.forecast = forecast
        self.sigma = sigma
        self.spatial_sigma = spatial_sigma
        self.grid: tuple[Any, Any] | None = None
        self.base: Any = None
        if spatial_sigma > 0:
            xs = _grid_axis([w.x for w in mission.waypoints], spatial_scale)
            ys = _grid_axis([w.y for w in mission.waypoints], spatial_scale)
            gx, gy = np.meshgrid(xs, ys)
            self.grid = (xs, ys)
            if isinstance(forecast, CurrentField):
                self.base = forecast.at(gx, gy)
            else:
                self.base = np.broadcast_to(forecast.vector, (*gx.shape, 2))

    def __call__(self, rng: np.random.Generator) -> tuple[float, float] | CurrentField:
        offset = rng.normal(0.0, 1.0, size=2) * self.sigma
        f = self.forecast
        if self.grid is not None:
            xs, ys = self.grid
            z = rng.normal(0.0, 1.0, size=self.base.shape) * self.spatial_sigma
            c = self.base + offset + z
            return CurrentField(xs, ys, np.array(c[..., 0]), np.array(c[..., 1]))
        if isinstance(f, CurrentField):
            return CurrentField(f.xs, f.ys, f.u + offset[0], f.v + offset[1], f.source)
        return (float(f.u + offset[0]), float(f.v + offset[1]))


def _draw_runs(
    seed: int,
    runs: int,
    current: _CurrentDraw,
    faults: Sequence[RandomFault],
    auvs: Sequence[str],
) -> list[_RunSpec]:
    """Every run's draws, from ``SeedSequence(seed).spawn(runs)``."""
    from cpfleet.pipeline import MAX_SEED

    specs: list[_RunSpec] = []
    for i, child in enumerate(np.random.SeedSequence(seed).spawn(runs)):
        current_ss, fault_ss, sim_ss = child.spawn(3)
        fault_rng = np.random.default_rng(fault_ss)
        drawn = tuple(f for f in (rf.draw(fault_rng, auvs) for rf in faults) if f is not None)
        sim_seed = int(sim_ss.generate_state(1, np.uint32)[0]) % (MAX_SEED + 1)
        specs.append(_RunSpec(i, current(np.random.default_rng(current_ss)), drawn, sim_seed))
    return specs


def _execute_run(spec: _RunSpec, mission: Mission, plan: TimedPlan, setup: _Setup) -> MonteCarloRun:
    """Execute one run (a Dask task)."""
    t0 = time.perf_counter()
    report = execute(
        mission,
        plan,
        replan=setup.replan,
        current=spec.current,
        faults=spec.faults,
        seed=spec.seed,
        perturbation=setup.perturbation,
        config=setup.config,
        policy=replace(setup.policy, seed=spec.seed),
        planner=setup.planner,
        forecast=setup.forecast,
    )
    sim = report.simulation
    margins = sim.min_energy_margin
    margin = min(margins.values()) if margins else math.inf
    depleted = bool(sim.events_of(EventKind.ENERGY_DEPLETED))
    lost = len(sim.goals_lost)
    return MonteCarloRun(
        index=spec.index,
        current=spec.mean_current,
        faults=tuple(str(f) for f in spec.faults),
        goals_lost=lost,
        executed_makespan=float(sim.executed_makespan),
        replans=len(report.replans),
        replans_adopted=report.adopted_replans,
        min_energy_margin=float(margin),
        energy_depleted=depleted,
        success=lost == 0 and not depleted and margin >= -_MARGIN_TOLERANCE,
        wall_time=time.perf_counter() - t0,
    )


def _number(name: str, value: object, *, low: float = 0.0) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
        raise CpfleetInputError(f"{name} must be a finite number, got {value!r}", field=name)
    if value < low:
        raise CpfleetInputError(f"{name} must be >= {low:g}, got {value!r}", field=name)
    return float(value)


def _forecast(current: object) -> SeaCurrent | CurrentField:
    if isinstance(current, SeaCurrent):
        return current
    if isinstance(current, CurrentField):
        if current.is_uniform:
            return SeaCurrent(float(current.u.flat[0]), float(current.v.flat[0]))
        return current
    try:
        values = [float(x) for x in current]  # type: ignore[attr-defined]
        if len(values) != 2:
            raise ValueError
    except (TypeError, ValueError):
        raise CpfleetInputError(
            f"current must be (u, v) in m/s, got {current!r}"[:300], field="current"
        ) from None
    return SeaCurrent(values[0], values[1])


@dataclass(frozen=True, slots=True)
class ForecastPlanner:
    """A replanner that plans the remaining mission for the forecast current.

    ``"solve"`` calls :func:`cpfleet.solve` with ``current`` and
    ``energy_margin`` (GA mode, the request's limits, no checking);
    ``"heuristic"`` runs the greedy heuristic on
    :func:`cpfleet.currents.current_aware_mission` of the remaining mission
    (the margin is not applied there).  Picklable, for process workers.
    """

    base: str
    current: tuple[float, float]
    energy_margin: float = 0.0

    def __call__(self, mission: Mission, request: PlanRequest) -> TimedPlan | None:
        if self.base == "heuristic":
            from cpfleet.currents import current_aware_mission

            return heuristic_planner(current_aware_mission(mission, self.current), request)
        from cpfleet.pipeline import solve

        result = solve(
            mission,
            mode="ga",
            time_limit=max(request.time_limit, 0.1),
            seed=request.seed,
            workers=max(1, request.workers),
            check=False,
            hint=request.hint,
            current=self.current,
            energy_margin=self.energy_margin,
        )
        if result.plan is None or len(result.plan) == 0:
            return None
        return result.plan


def _planner(planner: str | Planner) -> tuple[Planner, str]:
    if isinstance(planner, str):
        if planner not in PLANNERS:
            raise CpfleetInputError(
                f"planner must be one of {', '.join(PLANNERS)} or a callable, got {planner!r}",
                field="planner",
            )
        return PLANNERS[planner], planner
    if not callable(planner):
        raise CpfleetInputError(
            f"planner must be one of {', '.join(PLANNERS)} or a callable, got {planner!r}",
            field="planner",
        )
    return planner, getattr(planner, "__name__", type(planner).__name__)


def monte_carlo(
    mission: MissionLike,
    plan: PlanLike,
    *,
    runs: int = 100,
    current: CurrentLike = (0.0, 0.0),
    current_sigma: float = 0.0,
    spatial_sigma: float = 0.0,
    spatial_scale: float = 1000.0,
    move_sigma: float = 0.0,
    faults: Iterable[RandomFault | Fault | str] = (),
    replan: bool = False,
    seed: int = 0,
    perturbation: Perturbation | None = None,
    planner: str | Planner = "solve",
    replan_forecast: bool = False,
    replan_margin: float = 0.0,
    time_limit: float = 2.0,
    policy: ReplanPolicy | None = None,
    step: float | None = None,
    config: SimulationConfig | None = None,
    scheduler: object = None,
    workers: int | None = None,
    processes: bool = True,
    progress: Callable[[MonteCarloProgress], None] | None = None,
) -> MonteCarloResult:
    """Execute ``plan`` ``runs`` times in seeded random worlds around a forecast, on Dask.

    Parameters
    ----------
    mission
        The mission, or a preset name or mission file path.
    plan
        The timed plan, or the path of a timed-plan file.
    runs
        Number of runs ``N`` (>= 1).
    current
        The forecast current: ``(u, v)`` in m/s, a
        :class:`~cpfleet.simulator.SeaCurrent` or a
        :class:`~cpfleet.currents.CurrentField`.
    current_sigma
        Standard deviation ``sigma`` (m/s) of each component of a run's current
        offset from the forecast (see the module docstring).
    spatial_sigma, spatial_scale
        Standard deviation (m/s) of the independent noise at the nodes of a
        grid of spacing ``spatial_scale`` (m), for a current varying in space.
    move_sigma
        Standard deviation (m/s) of each move's own variation of the current,
        for a current varying in time (not with ``perturbation``, which holds
        its own ``current_sigma``).
    faults
        :class:`RandomFault` objects, plain faults (in every run), or their
        specifications (:func:`parse_random_fault`).
    replan
        Whether the dispatcher replans when a run deviates from the plan.
    seed
        The Monte Carlo seed, an integer in ``[0, MAX_SEED]``.
    perturbation
        Further noise in every run (speeds, durations, the current per move),
        seeded by the run; ``None``: none.
    planner
        The replanner: ``"solve"`` (:func:`cpfleet.solve`), ``"heuristic"``
        (the greedy heuristic alone, much faster) or a
        :data:`~cpfleet.simulator.Planner` (picklable, for process workers).
    replan_forecast
        A named replanner plans the remaining mission for the forecast
        ``current`` (:class:`ForecastPlanner`), as the first plan may have been
        (``False``: for still water).
    replan_margin
        The energy margin of forecast-aware replans with ``"solve"`` (a fraction
        of the capacity, as :func:`cpfleet.solve`'s ``energy_margin``).
    time_limit
        Seconds per replan (unless ``policy`` says otherwise).
    policy
        Replanning thresholds; its seed is replaced by each run's.
    step, config
        As for :func:`~cpfleet.simulator.simulate`.
    scheduler
        ``None``: a :class:`~distributed.LocalCluster` of ``workers`` workers,
        closed at the end; the address of a running Dask scheduler
        (``tcp://host:8786``); or a ``distributed.Client`` to submit to.
    workers
        Workers of the local cluster (default: the machine's CPUs, at most ``runs``).
    processes
        Local workers are processes (``False``: threads of this process,
        which start faster but share its interpreter).
    progress
        Called after each finished run (e.g. :class:`MonteCarloProgressLine`).

    Returns
    -------
    MonteCarloResult
        The runs in index order and their summary.

    Raises
    ------
    CpfleetInputError
        On a bad argument (naming it), a plan that does not fit the mission,
        a fault naming an unknown vehicle, or an unreadable mission or plan file.
    ModuleNotFoundError
        When Dask (the ``sim`` extra) is not installed.
    CpfleetError
        When a run fails (naming it).
    TypeError
        When ``mission``, ``plan`` or a fault is of none of the accepted types.
    """
    from cpfleet.loading import as_mission
    from cpfleet.pipeline import check_seed

    if isinstance(runs, bool) or not isinstance(runs, int) or runs < 1:
        raise CpfleetInputError(f"runs must be an integer >= 1, got {runs!r}", field="runs")
    sigma = _number("current_sigma", current_sigma)
    spatial = _number("spatial_sigma", spatial_sigma)
    scale = _number("spatial_scale", spatial_scale)
    if not scale > 0:
        raise CpfleetInputError(
            f"spatial_scale must be > 0 (metres), got {spatial_scale!r}", field="spatial_scale"
        )
    gust = _number("move_sigma", move_sigma)
    seed = check_seed(seed)
    if workers is not None and (
        isinstance(workers, bool) or not isinstance(workers, int) or workers < 1
    ):
        raise CpfleetInputError(
            f"workers must be an integer >= 1, got {workers!r}", field="workers"
        )
    if not (isinstance(time_limit, int | float) and not isinstance(time_limit, bool)) or not (
        time_limit > 0 and math.isfinite(time_limit)
    ):
        raise CpfleetInputError(
            f"time_limit must be a finite number > 0, got {time_limit!r}", field="time_limit"
        )
    if perturbation is not None and not isinstance(perturbation, Perturbation):
        raise TypeError(f"perturbation must be a Perturbation, got {type(perturbation).__name__}")
    if perturbation is not None and gust > 0:
        raise CpfleetInputError(
            "move_sigma: give it as the perturbation's current_sigma", field="move_sigma"
        )
    if perturbation is None and gust > 0:
        perturbation = Perturbation(0.0, 0.0, gust)
    the_planner, planner_name = _planner(planner)
    forecast = _forecast(current)
    margin = _number("replan_margin", replan_margin)
    if margin >= 1:
        raise CpfleetInputError(
            f"replan_margin must be in [0, 1), got {replan_margin!r}", field="replan_margin"
        )
    if replan_forecast:
        if not isinstance(planner, str):
            raise CpfleetInputError(
                "replan_forecast needs a named planner ('solve' or 'heuristic')",
                field="replan_forecast",
            )
        if isinstance(forecast, CurrentField):
            raise CpfleetInputError(
                "replan_forecast: forecast-aware replanning takes a uniform forecast",
                field="replan_forecast",
            )
        the_planner = ForecastPlanner(planner, (forecast.u, forecast.v), margin)
        planner_name = f"{planner} for the forecast"
    random_faults = [_random_fault(f) for f in faults]
    the_mission = as_mission(mission)
    the_plan = _plan_argument(plan)
    if len(the_plan) == 0:
        raise CpfleetInputError("the plan has no actions", field="plan")
    if config is None:
        config = SimulationConfig(step=DEFAULT_STEP if step is None else step)
    elif step is not None and step != config.step:
        config = replace(config, step=step)
    auvs = [a.name for a in the_mission.auvs]
    # The plan must fit the mission and every named vehicle exist: found here, not in a task.
    Dispatcher(
        the_mission,
        the_plan,
        config=config,
        disturbances=Disturbances(
            forecast, None, [rf.fault for rf in random_faults if not rf.any_vehicle]
        ),
        replan=False,
    )
    setup = _Setup(
        replan=bool(replan),
        perturbation=perturbation if perturbation is not None else Perturbation(0.0, 0.0, 0.0),
        config=config,
        policy=policy if policy is not None else ReplanPolicy(time_limit=float(time_limit)),
        planner=the_planner,
        # replans for the forecast: the dispatcher expects what the forecast drains
        forecast=(float(forecast.u), float(forecast.v)) if replan and replan_forecast else None,
    )
    draw = _CurrentDraw(forecast, sigma, spatial, scale, the_mission)
    specs = _draw_runs(seed, runs, draw, random_faults, auvs)
    settings: dict[str, Any] = {
        "runs": runs,
        "seed": seed,
        "current": [forecast.u, forecast.v]
        if isinstance(forecast, SeaCurrent)
        else {"field": forecast.source, "nodes": int(forecast.u.size)},
        "current_sigma": sigma,
        "spatial_sigma": spatial,
        "spatial_scale": scale if spatial > 0 else None,
        "faults": [str(f) for f in random_faults],
        "replan": bool(replan),
        "planner": planner_name if replan else None,
        "replan_time_limit": setup.policy.time_limit if replan else None,
        "replan_margin": margin if replan and replan_forecast else None,
        "perturbation": None
        if perturbation is None
        else {
            "speed_sigma": perturbation.speed_sigma,
            "duration_sigma": perturbation.duration_sigma,
            "current_sigma": perturbation.current_sigma,
        },
        "step": config.step,
    }
    t0 = time.perf_counter()
    results = _run_on_dask(
        specs, the_mission, the_plan, setup, scheduler, workers, processes, progress, t0
    )
    return MonteCarloResult(
        mission=the_mission.name,
        planned_makespan=float(the_plan.makespan),
        goals_total=len(the_mission.goals),
        runs=tuple(results),
        settings=settings,
        wall_time=time.perf_counter() - t0,
    )


def _run_on_dask(
    specs: Sequence[_RunSpec],
    mission: Mission,
    plan: TimedPlan,
    setup: _Setup,
    scheduler: object,
    workers: int | None,
    processes: bool,
    progress: Callable[[MonteCarloProgress], None] | None,
    t0: float,
) -> list[MonteCarloRun]:
    """Submit one task per run; the runs in index order."""
    import os

    n = workers if workers is not None else min(len(specs), os.cpu_count() or 1)
    client, cluster, owned = open_client(scheduler, n, processes, MISSING_DASK)
    dist = distributed(MISSING_DASK)
    futures: list[Any] = []
    try:
        shared = client.scatter([mission, plan, setup], broadcast=True, hash=False)
        futures = client.map(
            _execute_run,
            list(specs),
            mission=shared[0],
            plan=shared[1],
            setup=shared[2],
            pure=False,
        )
        index = {f.key: s.index for f, s in zip(futures, specs, strict=True)}
        out: dict[int, MonteCarloRun] = {}
        successes = 0
        for done, future in enumerate(dist.as_completed(futures), start=1):
            i = index[future.key]
            try:
                run: MonteCarloRun = future.result()
            except Exception as exc:
                raise CpfleetError(
                    f"Monte Carlo run {i} failed: {type(exc).__name__}: {exc}"
                ) from exc
            out[i] = run
            successes += run.success
            if progress is not None:
                progress(
                    MonteCarloProgress(done, len(specs), successes, time.perf_counter() - t0, run)
                )
        return [out[s.index] for s in specs]
    finally:
        if futures:
            client.cancel(futures)
        if owned:
            client.close()
        if cluster is not None:
            cluster.close()
