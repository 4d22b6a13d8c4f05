"""Smooth plans (issue 20): cost and growth with N, the gap to IPOPT, torque steps.

    PYTHONPATH=src python benchmarks/bench_smooth.py [--points 501,1001]

(``--points 501,1001,2001,4001`` for the growth with N the issue asks for: minutes.)

The scenario is ``paper`` with joint jerk limits 200 rad/s³ and torque-rate limits
2500 N·m/s on every joint and ``[planner] smooth_ends = true``. Tables:

1. the smooth ``optimal`` plan at each N (wall time of ``plan()`` from the scenario, the
   best of ``--repeat`` runs and their median): the time-optimal T it is seeded by, its
   own T, the LPs solved (every sequential LP, tightenings included), their interior
   point iterations, how many HiGHS solved instead, the tightening rounds, the seconds in
   the LPs, in the continuous-time check and in all;
2. the gap of the smooth ``none`` plan at 301 points to an independent direct
   collocation in time (casadi + IPOPT, ``tests/oracles.py``, 61 time nodes);
3. the largest torque change in one 1 ms control period, as a fraction of the joint's
   limit, of the time-optimal and of the smooth plan (both ``optimal`` at 1001 points,
   sampled at 1 kHz by ``colift export``'s sampler), and their largest joint jerk there.
"""

from __future__ import annotations

import argparse
import dataclasses
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))

from colift import load_scenario, plan  # noqa: E402
from colift.output.export import sample_plan  # noqa: E402
from colift.problem.problem import build_problem  # noqa: E402

JERK, RATE = 200.0, 2500.0


def smooth_paper(points: int):  # noqa: ANN201
    sc = load_scenario("paper").with_grid(points)
    rob = tuple(
        dataclasses.replace(r, jerk_limits=(JERK,) * 3, torque_rate_limits=(RATE,) * 3)
        for r in sc.robots
    )
    return dataclasses.replace(sc, robots=rob).with_planner(smooth_ends=True)


def machine(repeat: int) -> None:
    """toppra's TOPP of `paper`'s nominal `none` rows at 1001 points, in the same run: how
    fast this machine is at the moment (the other benchmarks print the same)."""
    from bench_plan import best_of
    from oracles import toppra_time

    from colift.problem.boxes import torque_box
    from colift.topp.rows import fix_eta

    pb = build_problem(load_scenario("paper"))
    t_tp, _ = best_of(lambda: toppra_time(fix_eta(torque_box(pb), None), pb.s), repeat)
    print(f"toppra TOPP on paper's none rows at 1001 points, same run: {t_tp * 1e3:.1f} ms")


def growth(points: list[int], repeat: int) -> None:
    machine(max(repeat, 3))
    print("smooth optimal on paper (jerk 200 rad/s³, torque rate 2500 N·m/s, smooth ends)")
    print(f"(wall time of plan(): the best of {repeat} runs, and their median; 'LPs' counts the "
          "LPs of every sequential LP, 'ipm it' their interior point iterations)")
    print(f"{'N':>6} {'status':>8} {'T topp':>9} {'T smooth':>9} {'LPs':>4} {'ipm it':>6} "
          f"{'HiGHS':>5} {'tight':>5} {'LP s':>7} {'check s':>7} {'best s':>7} {'median':>7}")
    for n in points:
        walls, best = [], None
        for _ in range(repeat):
            t0 = time.perf_counter()
            res = plan(smooth_paper(n), "optimal")
            walls.append(time.perf_counter() - t0)
            if walls[-1] == min(walls):
                best = res
        res = best
        sm = res.extras["smooth"]
        T = res.traversal_time if res.traversal_time is not None else float("nan")
        print(f"{n:>6} {res.status:>8} {sm['T_time_optimal']:9.5f} {T:9.5f} "
              f"{len(sm['ipm_iterations']):>4} {sum(sm['ipm_iterations']):>6} "
              f"{sm['lp_fallbacks']:>5} {sm['tightenings']:>5} {res.timings.get('smooth', 0):7.2f} "
              f"{res.timings.get('check', 0):7.2f} {min(walls):7.2f} {np.median(walls):7.2f}")


def gap() -> None:
    from oracles import smooth_time_ipopt

    sc = smooth_paper(301)
    res = plan(sc, "none")
    pb = build_problem(sc, res.s)
    dq = np.concatenate([jp.dq for jp in pb.joints], axis=1)
    ddq = np.concatenate([jp.ddq for jp in pb.joints], axis=1)
    nq = dq.shape[1]
    t0 = time.perf_counter()
    T = smooth_time_ipopt(
        pb.s, pb.a, pb.b, pb.c, pb.limits, dq, ddq, np.full(nq, JERK), np.full(nq, RATE),
        (res.t, res.s, res.sdot, res.sddot_nodes), K=60,
    )
    t_ip = time.perf_counter() - t0
    print("\ngap to IPOPT (smooth none, paper at 301 points; IPOPT 61 time nodes)")
    print(f"{'T colift':>9} {'T IPOPT':>9} {'gap':>7} {'IPOPT s':>7}")
    pct = 100 * (res.traversal_time - T) / T
    print(f"{res.traversal_time:9.5f} {T:9.5f} {pct:+6.2f}% {t_ip:7.2f}")


def steps() -> None:
    print("\nlargest change in one 1 ms control period (optimal, paper at 1001 points, 1 kHz)")
    print(f"{'plan':>13} {'T':>8} {'peak Δτ/U':>9} {'joint':>12} {'peak |q⃛|':>10}")
    plain = load_scenario("paper").with_grid(1001)
    U = np.concatenate([r.torque_limits for r in plain.robots])
    for label, sc in (("time-optimal", plain), ("smooth", smooth_paper(1001))):
        res = plan(sc, "optimal")
        tr = sample_plan(res, 1000.0)
        tau = np.concatenate(list(tr.tau), axis=1)  # (M, nq)
        dtau = np.abs(np.diff(tau, axis=0)) / U[None, :]
        dtau = dtau[np.diff(tr.t) > 0.999e-3]  # whole periods only (not the last one)
        j = int(np.argmax(dtau.max(axis=0)))
        qdd = np.concatenate(list(tr.qdd), axis=1)
        jerk = np.abs(np.diff(qdd, axis=0)) / np.diff(tr.t)[:, None]
        name = sc.index.labels[j]
        print(f"{label:>13} {res.traversal_time:8.4f} {100 * dtau.max():8.1f}% {name:>12} "
              f"{jerk.max():10.1f}")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--points", default="501,1001")
    ap.add_argument("--repeat", type=int, default=3, help="runs per N (the best is shown)")
    args = ap.parse_args()
    if args.repeat < 1:
        ap.error(f"--repeat: at least 1, got {args.repeat}")
    growth([int(v) for v in args.points.split(",")], args.repeat)
    gap()
    steps()


if __name__ == "__main__":
    main()
