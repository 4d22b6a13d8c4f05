"""Survey: the three strategies on many random cells (not a test; prints a table).

Run:  .venv/bin/python benchmarks/survey_strategies.py [--seeds 0:100] [--grid 301]

Each seed perturbs the paper cell (panel mass and inertia, path, link masses, torque
limits) with the generator the property tests use (``tests/conftest.py``). Cells that
are bad input (unreachable, not holdable) are skipped and counted. For every other
cell it plans ``none``, ``optimal`` and ``fuzzy`` and reports the times, the fuzzy
change against ``none``, and how close ``none`` comes to its common MVC.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))

from conftest import rng_scenario_dict  # noqa: E402

from colift import ColiftError, plan, scenario_from_dict  # noqa: E402
from colift.analysis import peak_mvc_use  # noqa: E402
from colift.problem import build_problem  # noqa: E402

STRATEGIES = ("none", "optimal", "fuzzy")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", default="0:100", help="first:last (exclusive)")
    ap.add_argument("--grid", type=int, default=301)
    args = ap.parse_args()
    lo, hi = (int(v) for v in args.seeds.split(":"))
    print(
        f"{'seed':>5} {'T none':>8} {'T optimal':>9} {'T fuzzy':>8} {'fuzzy/none':>10} "
        f"{'ṡ/MVC none':>10}"
    )
    times, skipped, infeasible = [], 0, {k: 0 for k in STRATEGIES}
    for seed in range(lo, hi):
        try:
            sc = scenario_from_dict(rng_scenario_dict(seed, points=args.grid))
            pb = build_problem(sc)
            res = {k: plan(sc, k, problem=pb) for k in STRATEGIES}
        except ColiftError:
            skipped += 1
            continue
        for k, r in res.items():
            infeasible[k] += not r.ok
        if not all(r.ok for r in res.values()):
            print(f"{seed:>5} " + " ".join(f"{k} {r.status}" for k, r in res.items()))
            continue
        T = [res[k].traversal_time for k in STRATEGIES]
        use = peak_mvc_use(res["none"])
        times.append((*T, use))
        print(
            f"{seed:>5} {T[0]:>8.4f} {T[1]:>9.4f} {T[2]:>8.4f} {100 * (T[2] / T[0] - 1):>+9.1f}% "
            f"{use:>9.0f}%"
        )
    a = np.array(times)
    print(
        f"\ncells planned: {len(a)}; skipped as bad input: {skipped}; infeasible: "
        + ", ".join(f"{k} {v}" for k, v in infeasible.items())
    )
    if len(a):
        ch = 100 * (a[:, 2] / a[:, 0] - 1)
        sp = a[:, 0] / a[:, 1]
        print(
            f"fuzzy vs none: faster in {int((ch < 0).sum())} of {len(a)}, slower in "
            f"{int((ch > 0).sum())}; change median {np.median(ch):+.2f} %, best "
            f"{ch.min():+.1f} %, worst {ch.max():+.1f} %"
        )
        print(
            f"optimal vs none: speed-up median {np.median(sp):.2f}x, range "
            f"{sp.min():.2f}x to {sp.max():.2f}x; optimal never slower: "
            f"{bool(np.all(a[:, 1] <= a[:, 0] * (1 + 1e-9)))}"
        )
        print(
            f"fuzzy never faster than optimal: {bool(np.all(a[:, 1] <= a[:, 2] * (1 + 1e-9)))}; "
            f"cells where none touches its MVC: {int((a[:, 3] > 99.99).sum())}"
        )


if __name__ == "__main__":
    main()
