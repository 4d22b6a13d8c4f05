"""Benchmark: plans robust to the panel carried (issue 19), against the nominal plan and
toppra, in one run; then how near random payloads inside the box come to the limits.

Run:  .venv/bin/python benchmarks/bench_payloads.py [--repeat 5] [--samples 200]

Table 1: ``paper`` at N = 1001 holding 1, 3, 9 and 27 payloads (the nominal; the mass
interval's ends; the 8 corners of mass × COM x × inertia scale; 16 corners with COM y
and 10 cases), each strategy's best wall time with the continuous-time check over
``--repeat`` runs (wall, and CPU time of this process: less sensitive to a loaded
machine), T (every digit), the stage solver (``optimal_method``: ``eliminate``,
``cuts`` or ``lp``), the scheme (``interpolation`` or ``collocation``) and the ratio to
the nominal plan of the strategy (issue 19's target: the robust ``optimal`` of 9
payloads within 3x). Each row's runs alternate with as many runs of the nominal plan of
its strategy, and the row is divided by the best of those: both see the same phases of
a machine whose speed moves (on the 2-core machine used, by up to 2x within minutes).
Up to 9 payloads ``optimal`` also runs with ``optimal_method = "lp"``, the stage LPs the
cutting planes replace; they have one η per stage and plan with collocation and a
refinement round (the cuts, with ``discretization = "collocation"``, give their T to the
last digits). toppra's TOPP on the nominal ``none`` rows in the same run is the
yardstick.

Table 2: the robust plans of ``paper-uncertain`` (its 9 payloads) evaluated for
``--samples`` payloads drawn uniformly inside its box (mass, COM, inertia scale): the
largest joint torque ``|τ|/U`` at the grid points. The corners bound the box's convex
hull in the inertial parameters, not the box itself (the parallel-axis term), so the
samples may exceed 1 by a little: this measures by how much.
"""

from __future__ import annotations

import argparse
import sys
import time
from dataclasses import replace
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
sys.path.insert(0, str(Path(__file__).resolve().parent))

from bench_plan import best_of  # noqa: E402
from oracles import toppra_time  # noqa: E402

from colift import build_problem, load_scenario, plan  # noqa: E402
from colift.problem.boxes import torque_box  # noqa: E402
from colift.scenario import Uncertainty  # noqa: E402
from colift.topp.rows import fix_eta  # noqa: E402

SETS = {
    1: {},
    3: {"uncertainty": Uncertainty(mass=(17.0, 26.0))},
    9: {"uncertainty": Uncertainty((17.0, 26.0), ((-0.06, 0.06), (0.0, 0.0)), (0.9, 1.25))},
    27: {
        "uncertainty": Uncertainty((17.0, 26.0), ((-0.06, 0.06), (-0.02, 0.02)), (0.9, 1.25)),
        "cases": tuple({"mass": 18.0 + 0.7 * i} for i in range(10)),
    },
}


def _timed(fn) -> tuple[float, float, object]:
    t0, c0 = time.perf_counter(), time.process_time()
    res = fn()
    return time.perf_counter() - t0, time.process_time() - c0, res


def best_of_cpu(fn, repeat: int, other=None) -> tuple[float, float, object, float, float]:
    """Best wall time and best CPU time of this process (less sensitive to other
    processes on the machine) of ``repeat`` calls, the result of the fastest call, and
    the best wall and CPU times of ``other``, called after each (``inf`` without)."""
    best, cpu, out = np.inf, np.inf, None
    o_best = o_cpu = np.inf
    for _ in range(repeat):
        el, cp, res = _timed(fn)
        cpu = min(cpu, cp)
        if el < best:
            best, out = el, res
        if other is not None:
            el, cp, _ = _timed(other)
            o_best, o_cpu = min(o_best, el), min(o_cpu, cp)
    return best, cpu, out, o_best, o_cpu


def growth(repeat: int) -> None:
    base = load_scenario("paper")
    pb = build_problem(base)
    t_tp, _ = best_of(lambda: toppra_time(fix_eta(torque_box(pb), None), pb.s), repeat)
    print(
        f"paper, N = 1001, best of {repeat}, with the continuous-time check; "
        f"toppra TOPP on the nominal none rows: {t_tp * 1e3:.1f} ms"
    )
    print(
        f"{'payloads':>8} {'strategy':>8} {'solver':>9} {'scheme':>13} {'T [s]':>20} "
        f"{'plan ms':>8} {'nominal':>7} {'x nominal':>9} {'cpu ms':>7} {'x nominal':>9} "
        f"{'x toppra':>8} {'rounds':>6}"
    )
    for fields in SETS.values():
        sc = replace(base, **fields)
        runs = [("none", sc), ("optimal", sc)]
        if sc.payloads[1:] and len(sc.payloads) <= 9:
            # the stage LPs on the same set: the solver the cutting planes replace
            runs.append(("optimal", sc.with_planner(optimal_method="lp")))
        for st, s in runs:
            nominal = None if not sc.payloads[1:] else (lambda st=st: plan(base, st))
            t, c, res, tn, cn = best_of_cpu(lambda s=s, st=st: plan(s, st), repeat, nominal)
            tn, cn = (t, c) if nominal is None else (tn, cn)
            cc = res.continuous_check
            how = res.extras.get("optimal_method", "rows")
            scheme = res.extras.get("discretization", "-")
            print(
                f"{len(sc.payloads):>8} {st:>8} {how:>9} {scheme:>13} "
                f"{res.traversal_time!r:>20} {t * 1e3:>8.1f} {tn * 1e3:>7.1f} {t / tn:>9.2f} "
                f"{c * 1e3:>7.1f} {c / cn:>9.2f} {t / t_tp:>8.2f} {cc.refinements if cc else 0:>6}"
            )


def inside_the_box(samples: int, seed: int = 1) -> None:
    sc = load_scenario("paper-uncertain")
    unc = sc.uncertainty
    rng = np.random.default_rng(seed)
    print(f"\npaper-uncertain: {samples} random payloads inside the box, along the robust plans")
    print(f"{'strategy':>8} {'corners max |τ|/U':>18} {'samples max':>12} {'samples > 1':>12}")
    for st in ("none", "optimal"):
        res = plan(sc, st)
        u = np.append(res.sddot, res.sddot_end)
        x = res.sdot**2
        F_int = np.concatenate(list(res.internal), axis=1)
        worst, over = 0.0, 0
        for _ in range(samples):
            m = rng.uniform(*unc.mass)
            com = tuple(rng.uniform(lo, hi) for lo, hi in unc.com)
            f = rng.uniform(*unc.inertia_scale)
            p = replace(sc, mass=m, com=com, inertia=sc.inertia * f, uncertainty=None, cases=())
            pb = build_problem(p, res.s)
            eta = np.einsum("nik,ni->nk", pb.grasp.B, F_int)
            tau = pb.a * u[:, None] + pb.b * x[:, None] + pb.c
            tau += np.einsum("njk,nk->nj", pb.d, eta)
            use = float((np.abs(tau) / pb.limits).max())
            worst = max(worst, use)
            over += use > 1.0 + 1e-9
        corners = max(pk.grid for pk in res.payloads)
        print(f"{st:>8} {corners:>18.5f} {worst:>12.5f} {over:>12d}")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--samples", type=int, default=200)
    a = ap.parse_args()
    growth(a.repeat)
    inside_the_box(a.samples)


if __name__ == "__main__":
    main()
