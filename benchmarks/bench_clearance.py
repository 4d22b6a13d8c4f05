"""The clearance check's cost against the plan's (issue 21 §4).

    PYTHONPATH=src python benchmarks/bench_clearance.py [--scenario ur5-pair]
        [--points 1001] [--repeat 7]

Columns (best of ``--repeat`` rounds, wall and CPU time; CPU time is steadier on a
loaded machine; each round times the plan and then the check, so a burst of load
elsewhere falls on both, and ``median round`` is the median of the rounds' ratios):

- ``plan``: ``plan(sc)`` with ``[planner] collision_check = false``: the problem, the
  TOPP, the continuous-time check at its samples and any refinement;
- ``clearance``: the check itself (:func:`colift.planning.clearance.with_clearance`) on
  that plan: the grid points and the check's samples (their joint paths taken from the
  continuous-time check, as :func:`~colift.planning.plan.plan` does), every pair;
- ``of which place``: the bodies' poses at every point (Pinocchio forward kinematics);
- ``pairs``, ``points``: what is checked; ``exact``: the distances coal computed (the
  rest were pruned by the broad phase), against ``pairs × points``.

The target is ``clearance / plan ≤ 1``.
"""

from __future__ import annotations

import argparse
import time
from dataclasses import dataclass

import numpy as np

from colift.planning.clearance import pairs_of, with_clearance
from colift.planning.continuous import interval_points
from colift.planning.plan import plan
from colift.problem.points import build_points
from colift.problem.problem import build_problem
from colift.scenario import load_scenario


@dataclass(frozen=True)
class Angles:
    q: np.ndarray


def timed(fn):  # noqa: ANN001, ANN201
    """``(wall time, CPU time, result)`` of one call."""
    t0, c0 = time.perf_counter(), time.process_time()
    out = fn()
    return time.perf_counter() - t0, time.process_time() - c0, out


def best(fn, repeat):  # noqa: ANN001, ANN201
    """``(best wall time, best CPU time, result)`` of ``repeat`` calls."""
    runs = [timed(fn) for _ in range(repeat)]
    return min(r[0] for r in runs), min(r[1] for r in runs), runs[-1][2]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scenario", default="ur5-pair")
    ap.add_argument("--points", type=int, default=1001)
    ap.add_argument("--repeat", type=int, default=7)
    args = ap.parse_args()
    sc = load_scenario(args.scenario).with_grid(args.points)
    off = sc.with_planner(collision_check=False)
    res = plan(off)
    pb = build_problem(sc, res.s)  # the plan's final grid, as the check sees it
    sq = interval_points(pb.s, sc.planner.check_samples)[0]
    cache = {sq.tobytes(): build_points(pb, sq)}  # what the continuous-time check left
    with_clearance(res, pb, cache, True)  # (warm: the URDFs' collision meshes read once)
    rounds = [
        (timed(lambda: plan(off)), timed(lambda: with_clearance(res, pb, cache, True)))
        for _ in range(args.repeat)
    ]
    t_plan, c_plan = (min(r[0][i] for r in rounds) for i in (0, 1))
    t_clr, c_clr = (min(r[1][i] for r in rounds) for i in (0, 1))
    checked = rounds[-1][1][2]
    ratio = [np.median([r[1][i] / r[0][i] for r in rounds]) for i in (0, 1)]
    c = checked.clearance
    world = sc.kind.collision_world(sc)
    s_all = np.concatenate([pb.s, sq])
    q_all = tuple(
        Angles(np.concatenate([a.q, b.q]))
        for a, b in zip(pb.joints, cache[sq.tobytes()].joints, strict=True)
    )
    t_place, c_place, _ = best(lambda: world.place(s_all, q_all), args.repeat)
    P = pairs_of(sc, world.bodies).a.size
    print(f"{args.scenario}, {args.points} grid points, {sc.planner.check_samples} samples")
    print(f"{'':24}{'wall [s]':>10}{'CPU [s]':>10}")
    print(f"{'plan (no clearance)':24}{t_plan:>10.3f}{c_plan:>10.3f}")
    print(f"{'clearance':24}{t_clr:>10.3f}{c_clr:>10.3f}")
    print(f"{'  of which place':24}{t_place:>10.3f}{c_place:>10.3f}")
    print(f"{'clearance / plan':24}{t_clr / t_plan:>10.2f}{c_clr / c_plan:>10.2f}")
    print(f"{'  median round':24}{ratio[0]:>10.2f}{ratio[1]:>10.2f}")
    print(
        f"pairs {P}, points {c.points}, exact {c.exact} of {P * c.points} "
        f"({100 * c.exact / (P * c.points):.1f} %)"
    )
    print(f"smallest {c.min:.4f} m ({c.pair[0]} – {c.pair[1]}) at s = {c.s:.4f}")


if __name__ == "__main__":
    main()
