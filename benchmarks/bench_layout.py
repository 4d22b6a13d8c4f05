"""Layout search: which local search finds the optimum with fewer plans (issue 22 §3).
Prints one table; takes about a minute, serially.

    .venv/bin/python benchmarks/bench_layout.py [--grid 61]

For each case, a dense grid sweep gives the reference optimum; each method then starts
from the same Sobol' samples (8 per free field) and searches locally from the best
``--starts`` of them. ``plans`` counts the local search's plans (the samples are the
same for every method); ``T - T_dense`` below 0 means the search beat every grid point.
"""

from __future__ import annotations

import argparse
import time

from colift.scenario import load_scenario
from colift.study.layout import LOCAL_METHODS, search_layout
from colift.study.run import prepare, sweep_rows
from colift.study.specs import parse_vary

#: (strategy, free fields with their ranges, dense points per field)
CASES = (
    ("none", ("robots.left.grasp.0=-1.0:-0.2",), 81),
    ("optimal", ("robots.right.base.0=2.3:2.9",), 61),
    ("optimal", ("robots.left.grasp.0=-1.0:-0.2", "robots.right.base.0=2.3:2.9"), 21),
)


def _dense(sc, strategy, free, n) -> float:
    axes = []
    for f in free:
        field, _, rng = f.partition("=")
        axes.append(parse_vary(f"{field}={rng}:{n}"))
    rows = sweep_rows(prepare(sc, axes, [strategy]))
    return min(r["traversal_time"] for r in rows if r["status"] == "ok")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--grid", type=int, default=61)
    ap.add_argument("--starts", type=int, default=1)
    args = ap.parse_args()
    sc = load_scenario("paper").with_grid(args.grid)
    print(f"paper, grid {args.grid}, {args.starts} start(s) per search, serial")
    head = (
        f"{'strategy':<8} {'free fields':<42} {'method':<11} {'samples':>7} {'plans':>5} "
        f"{'T [s]':>9} {'T - T_dense':>11} {'s':>5}"
    )
    print(head)
    print("-" * len(head))
    for strategy, free, n in CASES:
        t_dense = _dense(sc, strategy, free, n)
        name = ", ".join(f.split("=")[0] for f in free)
        for method in LOCAL_METHODS:
            t0 = time.perf_counter()
            res = search_layout(
                sc, [parse_vary(f) for f in free], strategy, method=method, starts=args.starts
            )
            sec = time.perf_counter() - t0
            print(
                f"{strategy:<8} {name:<42} {method:<11} {res.sampled:>7} {res.local_plans:>5} "
                f"{res.traversal_time:>9.6f} {res.traversal_time - t_dense:>+11.2e} {sec:>5.1f}"
            )
        print(
            f"{'':<8} {'(dense grid: ' + str(n) + ' per field)':<42} {'grid':<11} "
            f"{n ** len(free):>7} {'':>5} {t_dense:>9.6f}"
        )


if __name__ == "__main__":
    main()
