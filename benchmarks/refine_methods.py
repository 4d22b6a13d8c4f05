"""Which refinement converges faster: tightening the limits or inserting grid points.

For every embedded planar scenario and strategy, plans with ``[planner] refine_method``
``"tighten"`` and ``"insert"`` (and without refinement) and prints: the status, the
largest ``|value| / limit`` between grid points that the default check found, the same
from a check ten times denser (``colift.continuous.dense_check``, 20 samples per
interval), the rounds, the final grid, T and the wall time of the whole plan.

    .venv/bin/python benchmarks/refine_methods.py [--scenarios paper,curve,asym,stretch]
"""

from __future__ import annotations

import argparse
import time

from colift import load_scenario, plan
from colift.planning.continuous import dense_check


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scenarios", default="paper,curve,asym,stretch")
    ap.add_argument("--strategies", default="none,optimal,fuzzy")
    args = ap.parse_args()
    head = (
        f"{'scenario':<8} {'strategy':<8} {'method':<14} {'status':<16} {'max ratio':>10} "
        f"{'dense x10':>10} {'rounds':>6} {'grid':>6} {'T [s]':>9} {'time [s]':>8}"
    )
    print(head)
    print("-" * len(head))
    for name in args.scenarios.split(","):
        base = load_scenario(name)
        for strat in args.strategies.split(","):
            for method in ("none", "tighten", "insert"):
                sc = (
                    base.with_planner(refine=False)
                    if method == "none"
                    else base.with_planner(refine_method=method)
                )
                t0 = time.perf_counter()
                res = plan(sc, strat)
                wall = time.perf_counter() - t0
                c = res.continuous_check
                if c is None:  # infeasible
                    print(f"{name:<8} {strat:<8} {method:<14} {res.status:<16}")
                    continue
                dense = dense_check(res, 10 * sc.planner.check_samples)[0]
                print(
                    f"{name:<8} {strat:<8} {c.method:<14} {res.status:<16} {c.max_ratio:>10.5f} "
                    f"{dense:>10.5f} {c.refinements:>6} {c.grid_final:>6} "
                    f"{res.traversal_time:>9.5f} {wall:>8.3f}"
                )


if __name__ == "__main__":
    main()
