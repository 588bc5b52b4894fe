"""How fast cpfleet's plan checker checks a ~500-action valid plan.

The script generates a problem for cpfleet's domain (``--auvs`` AUVs, each
with a chain of ``--targets`` observation points 10 m apart) and a valid
timed plan: every AUV explores its first observation point, then navigates
to each point in turn, approaches the target and identifies it.  It checks
that the plan is valid, then times :func:`cpfleet.checker.check_plan`
(``--repeat`` runs, best and median), both from texts (parsing included) and
from parsed inputs.  With ``--val`` it also times VAL on the same files.

Usage::

    python benchmarks/check_speed.py [--auvs 5] [--targets 33] [--repeat 5] [--val]
"""

from __future__ import annotations

import argparse
import itertools
import statistics
import sys
import tempfile
import time
from collections.abc import Callable
from fractions import Fraction
from pathlib import Path

from cpfleet.checker import check_plan, load_domain, load_plan, load_problem
from cpfleet.plan import TimedAction, TimedPlan
from cpfleet.resources import domain_path

SPEED = Fraction(33, 100)
LEG = 10
PERIMETER = Fraction("50.24")
CONSTANTS = {
    "time-addition-factor": 3,
    "explore-time-factor": 2,
    "navigation-energy-reserve": 10,
    "refuel-energy-threshold": "0.3",
    "recharge-amount": 30,
    "undock-duration": 10,
    "send-duration": 30,
    "take-image-duration": 20,
    "take-sample-duration": 30,
    "target-approach-duration": 50,
    "target-id-duration": 50,
    "undock-energy": "0.1",
    "send-energy": "0.2",
    "action-energy": "0.2",
    "action-min-energy": 2,
    "send-image-min-energy": 10,
    "send-sample-min-energy": 2,
}


def _three_decimals(value: Fraction) -> Fraction:
    return Fraction(round(value * 1000), 1000)


def generate(auvs: int, targets: int) -> tuple[str, TimedPlan]:
    """A problem for cpfleet's domain and a valid plan with ``auvs * (3 * targets + 1)`` actions."""
    objects: list[str] = []
    init: list[str] = ["(robot_surface_at wamv1 wp0)", "(robot_surface_available wamv1)"]
    goals: list[str] = []
    actions: list[TimedAction] = []
    gap = Fraction(1, 1000)
    nav = _three_decimals(LEG / SPEED * 3)
    explore = _three_decimals(PERIMETER / SPEED * 2)
    for r in range(1, auvs + 1):
        rov, cam = f"rexrov{r}", f"rexrov{r}_camera"
        wps = [f"wp{r}_{k}" for k in range(targets + 1)]
        obs = [f"ob{r}_{k}" for k in range(targets + 1)]  # ob{r}_k is at wp{r}_k
        objects += [f"{w} - waypoint" for w in wps]
        objects += [f"{o} - observation_point" for o in obs]
        objects += [f"{rov} - rexrov", f"{cam} - sensors"]
        init += [
            f"(rexrov_at {rov} {wps[0]})",
            f"(rexrov_available {rov})",
            f"(rexrov_capable {rov})",
            f"(rexrov_undocked {rov})",
            f"(rexrov_camera_free {cam})",
            f"(rexrov_on_board {cam} {rov})",
            f"(rexrov_point_inspected {wps[0]})",
            f"(= (rexrov_energy {rov}) 100)",
            f"(= (rexrov_energy_capacity {rov}) 100)",
            f"(= (rexrov_consumption_rate {rov}) 0.1)",
            f"(= (rexrov_recharge_rate {rov}) 0.2)",
            f"(= (rexrov_avg_forward_speed {rov}) 0.33)",
            f"(= (rexrov_image_data {rov}) 0)",
            f"(= (rexrov_image_data_capacity {rov}) 1000)",
            f"(= (rexrov_sample_data {rov}) 0)",
            f"(= (rexrov_sample_data_capacity {rov}) 1000)",
        ]
        init += [f"(rexrov_can_act {rov} {w})" for w in wps]
        init += [f"(observation_at {o} {w})" for o, w in zip(obs, wps, strict=True)]
        init += [f"(= (distance {a} {b}) {LEG})" for a, b in itertools.pairwise(wps)]
        t = Fraction(0)
        actions.append(TimedAction(t, "rexrov_explore_ob", (rov, wps[0], obs[0]), explore))
        t += explore + gap
        goals.append(f"(rexrov_ob_explored {wps[0]} {obs[0]})")
        for k, o in enumerate(obs[1:], start=1):
            actions.append(TimedAction(t, "rexrov_navigate", (rov, wps[k - 1], wps[k]), nav))
            t += nav + gap
            actions.append(TimedAction(t, "rexrov_target_approach", (rov, o, wps[k]), Fraction(50)))
            t += 50 + gap
            actions.append(TimedAction(t, "rexrov_target_id", (rov, o, wps[k], cam), Fraction(50)))
            t += 50 + gap
            goals.append(f"(rexrov_target_inquired {wps[k]} {o})")
    init += [f"(= ({name}) {value})" for name, value in CONSTANTS.items()]
    init += ["(= (circle-perimeter) 50.24)", "(= (total-distance) 0)"]
    problem = "\n".join(
        [
            "(define (problem check-speed)",
            "  (:domain cpfleet_surface_auvs)",
            "  (:objects wp0 - waypoint wamv1 - robot-surface",
            *(f"    {o}" for o in objects),
            "  )",
            "  (:init",
            *(f"    {f}" for f in init),
            "  )",
            "  (:goal (and " + " ".join(goals) + "))",
            "  (:metric minimize (total-distance)))",
        ]
    )
    return problem, TimedPlan(tuple(actions))


def _time(fn: Callable[[], object], repeat: int) -> list[float]:
    out = []
    for _ in range(repeat):
        start = time.perf_counter()
        fn()
        out.append(time.perf_counter() - start)
    return out


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--auvs", type=int, default=5)
    parser.add_argument("--targets", type=int, default=33)
    parser.add_argument("--repeat", type=int, default=5)
    parser.add_argument("--val", action="store_true", help="also time VAL (Validate -t 0.001)")
    args = parser.parse_args(argv)

    domain_file = domain_path()
    problem_text, plan = generate(args.auvs, args.targets)
    plan_text = plan.to_text(decimals=3)
    domain = load_domain(domain_file)
    problem = load_problem(problem_text, domain)
    parsed_plan = load_plan(plan_text)

    result = check_plan(domain, problem, parsed_plan)
    if not result.valid:
        print(result.report(), file=sys.stderr)
        return 1
    texts = _time(lambda: check_plan(domain_file, problem_text, plan_text), args.repeat)
    parsed = _time(lambda: check_plan(domain, problem, parsed_plan), args.repeat)
    print(
        f"plan: {len(plan)} actions, {2 * len(plan)} happenings, makespan "
        f"{float(result.makespan):.3f} s; problem: {len(problem.objects)} objects, "
        f"{len(problem.init)} facts, {len(problem.values)} numeric values"
    )
    print(
        f"check_plan from texts (parsing included): best {min(texts):.3f} s, "
        f"median {statistics.median(texts):.3f} s over {args.repeat} runs"
    )
    print(
        f"check_plan from parsed inputs:            best {min(parsed):.3f} s, "
        f"median {statistics.median(parsed):.3f} s over {args.repeat} runs"
    )
    if args.val:
        from cpfleet.val import run_val

        with tempfile.TemporaryDirectory(prefix="cpfleet-bench-") as tmp:
            p, pl = Path(tmp, "problem.pddl"), Path(tmp, "plan.txt")
            p.write_text(problem_text, encoding="utf-8")
            pl.write_text(plan_text, encoding="utf-8")
            val_times = _time(lambda: run_val(domain_file, p, pl), args.repeat)
            verdict = run_val(domain_file, p, pl).valid
        print(
            f"VAL (Validate -t 0.001), valid={verdict}:    best {min(val_times):.3f} s, "
            f"median {statistics.median(val_times):.3f} s over {args.repeat} runs"
        )
    return 0


if __name__ == "__main__":
    sys.exit(main())
