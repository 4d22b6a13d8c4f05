"""Layout search: which local search finds the optimum with fewer plans (issue 22 §3).
Prints one table; takes about a minute, serially.

    .venv/bin/python benchmarks/bench_layout.py [--grid 61]

For each case, a dense grid sweep gives the reference optimum; each method then starts
from the same Sobol' samples (8 per free field) and searches locally from the best
``--starts`` of them. ``plans`` counts the local search's plans (the samples are the
same for every method); ``T - T_dense`` below 0 means the search beat every grid point.

The row ``optuna-tpe`` (when Optuna is installed: ``pip install optuna``; it is not a
colift dependency) is Optuna's TPE sampler over the same ranges with no Sobol' samples
first: ``plans`` is the number of its trials until its best T first comes within
``--tol`` of the dense grid's best (``>N`` if it did not within ``--trials``).
"""

from __future__ import annotations

import argparse
import time

from colift.planning.plan import plan
from colift.scenario import load_scenario
from colift.study.layout import LOCAL_METHODS, search_layout
from colift.study.paths import scenario_with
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


def _optuna(sc, strategy, free, t_dense, trials, tol):
    """Trials of Optuna's TPE until its best T is within ``tol`` of ``t_dense``; its best T;
    seconds. ``None`` without Optuna."""
    try:
        import optuna
    except ImportError:
        return None
    optuna.logging.set_verbosity(optuna.logging.WARNING)
    ranges = []
    for f in free:
        field, _, rng = f.partition("=")
        lo, hi = (float(v) for v in rng.split(":"))
        ranges.append((field, lo, hi))

    def objective(trial):
        values = {f: trial.suggest_float(f, lo, hi) for f, lo, hi in ranges}
        try:
            res = plan(scenario_with(sc, values), strategy)
        except Exception:
            return 10.0  # an unplannable point: worse than any plan
        return res.traversal_time if res.ok else 10.0

    study = optuna.create_study(sampler=optuna.samplers.TPESampler(seed=0))
    t0, hit = time.perf_counter(), None
    for k in range(1, trials + 1):
        study.optimize(objective, n_trials=1)
        if hit is None and study.best_value <= t_dense + tol:
            hit = k
            break
    return hit, study.best_value, time.perf_counter() - t0


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--grid", type=int, default=61)
    ap.add_argument("--starts", type=int, default=1)
    ap.add_argument("--trials", type=int, default=120, help="Optuna's trial budget")
    ap.add_argument("--tol", type=float, default=1e-4, help="[s] of the dense grid's best")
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
        opt = _optuna(sc, strategy, free, t_dense, args.trials, args.tol)
        if opt is not None:
            hit, best, sec = opt
            plans = f">{args.trials}" if hit is None else str(hit)
            print(
                f"{strategy:<8} {name:<42} {'optuna-tpe':<11} {0:>7} {plans:>5} "
                f"{best:>9.6f} {best - t_dense:>+11.2e} {sec:>5.1f}"
            )
        print(
            f"{'':<8} {'(dense grid: ' + str(n) + ' per field)':<42} {'grid':<11} "
            f"{n ** len(free):>7} {'':>5} {t_dense:>9.6f}"
        )


if __name__ == "__main__":
    main()
