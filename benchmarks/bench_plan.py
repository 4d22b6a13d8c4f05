"""Benchmark: colift's planning stages against toppra's seidel TOPP on the same rows.

Run:  .venv/bin/python benchmarks/bench_plan.py [--repeat 7] [--grids 101,1001,10001]

Prints one table. Times are the best of ``--repeat`` runs in this process, on one
core. toppra gets exactly the stage rows colift's ``none`` strategy produces, so
the ratio compares one whole colift plan (kinematics, dynamics, MVC, TOPP and
evaluation) with toppra's TOPP alone. ``plan ms`` is the plan as a user gets it: the
continuous-time check and any refinement included (``check ms``, ``refine ms``,
``rounds``); ``no-check ms`` is the same plan with ``check=False``.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))

from oracles import toppra_time  # noqa: E402

from colift import load_scenario, plan  # noqa: E402
from colift.problem.boxes import torque_box  # noqa: E402
from colift.problem.problem import build_problem  # noqa: E402
from colift.strategies import applicable_strategies  # noqa: E402
from colift.topp.rows import fix_eta  # noqa: E402


def best_of(fn, repeat: int) -> tuple[float, object]:
    """Best wall time of ``repeat`` calls, and the result of that fastest call."""
    best, out = np.inf, None
    for _ in range(repeat):
        t0 = time.perf_counter()
        res = fn()
        el = time.perf_counter() - t0
        if el < best:
            best, out = el, res
    return best, out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=7)
    ap.add_argument("--grids", default="101,1001,10001")
    ap.add_argument("--scenario", default="paper")
    args = ap.parse_args()
    grids = [int(g) for g in args.grids.split(",")]
    base = load_scenario(args.scenario)
    strategies = applicable_strategies(len(base.robots))

    header = (
        f"{'N':>6} {'strategy':>9} {'kin ms':>7} {'dyn ms':>7} {'strat ms':>8} "
        f"{'mvc ms':>7} {'topp ms':>8} {'check ms':>8} {'refine ms':>9} {'rounds':>6} "
        f"{'plan ms':>8} {'no-check ms':>11} {'toppra ms':>9} {'ratio':>6} {'ratio nc':>8} "
        f"{'T [s]':>8} {'T toppra':>8}"
    )
    print(f"scenario {base.name!r}; best of {args.repeat}; ratio = whole plan / toppra TOPP")
    print(header)
    print("-" * len(header))
    per_iter: list[tuple[int, int, float, float]] = []
    for N in grids:
        sc = base.with_grid(N)
        pb = build_problem(sc)
        rows = fix_eta(torque_box(pb), None)
        t_toppra, T_ref = best_of(lambda rows=rows, pb=pb: toppra_time(rows, pb.s), args.repeat)
        for name in strategies:
            t_plan, res = best_of(lambda sc=sc, name=name: plan(sc, name), args.repeat)
            t_nc, _ = best_of(lambda sc=sc, name=name: plan(sc, name, check=False), args.repeat)
            tm = res.timings
            T = res.traversal_time if res.traversal_time is not None else float("nan")
            cc = res.continuous_check
            rounds = cc.refinements if cc is not None else 0
            print(
                f"{N:>6} {name:>9} {tm['kinematics'] * 1e3:>7.2f} {tm['dynamics'] * 1e3:>7.2f} "
                f"{tm['strategy'] * 1e3:>8.2f} {tm['mvc'] * 1e3:>7.2f} "
                f"{tm['topp'] * 1e3:>8.2f} {tm.get('check', 0) * 1e3:>8.2f} "
                f"{tm.get('refine', 0) * 1e3:>9.2f} {rounds:>6} {t_plan * 1e3:>8.2f} "
                f"{t_nc * 1e3:>11.2f} {t_toppra * 1e3:>9.2f} {t_plan / t_toppra:>6.2f} "
                f"{t_nc / t_toppra:>8.2f} {T:>8.4f} {T_ref:>8.4f}"
            )
            if name == "fuzzy":
                it = int(np.max(res.extras["iterations"]))
                per_iter.append((N, it, tm["strategy"] / max(it, 1), t_plan))
    _print_fuzzy(per_iter)


def _print_fuzzy(per_iter: list[tuple[int, int, float, float]]) -> None:
    if per_iter:
        print("\nfuzzy: strategy stage (§4.4 iterations) per iteration, and the whole plan")
        print(f"{'N':>6} {'iterations':>10} {'ms/iter':>8} {'plan ms':>8}")
        for N, it, per, tot in per_iter:
            print(f"{N:>6} {it:>10} {per * 1e3:>8.2f} {tot * 1e3:>8.2f}")


if __name__ == "__main__":
    main()
