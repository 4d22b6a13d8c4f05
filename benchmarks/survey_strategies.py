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
from colift.planning.analysis import peak_mvc_use  # noqa: E402
from colift.problem.problem import build_problem  # noqa: E402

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
    times, skipped = [], 0
    failed: dict[str, dict[str, int]] = {k: {} for k in STRATEGIES}  # status -> count
    for seed in range(lo, hi):
        try:
            sc = scenario_from_dict(rng_scenario_dict(seed, points=args.grid))
            pb = build_problem(sc)
            res = {k: plan(sc, k, problem=pb) for k in STRATEGIES}
        except ColiftError:
            skipped += 1
            continue
        for k, r in res.items():
            if not r.ok:
                failed[k][r.status] = failed[k].get(r.status, 0) + 1
        T = [res[k].traversal_time if res[k].ok else np.nan for k in STRATEGIES]
        use = peak_mvc_use(res["none"]) if res["none"].ok else np.nan
        times.append((*T, use))
        status = (
            ""
            if all(r.ok for r in res.values())
            else "  " + ", ".join(f"{k} {r.status}" for k, r in res.items() if not r.ok)
        )
        print(
            f"{seed:>5} {T[0]:>8.4f} {T[1]:>9.4f} {T[2]:>8.4f} "
            f"{100 * (T[2] / T[0] - 1):>+9.1f}% {use:>9.0f}%{status}"
        )
    a = np.array(times)
    print(
        f"\ncells planned: {len(a)}; skipped as bad input: {skipped}; not ok: "
        + "; ".join(
            f"{k} " + (", ".join(f"{n} {s}" for s, n in sorted(v.items())) or "none")
            for k, v in failed.items()
        )
    )
    if not len(a):
        return
    both = np.isfinite(a[:, 0]) & np.isfinite(a[:, 2])
    ch = 100 * (a[both, 2] / a[both, 0] - 1)
    if ch.size:
        print(
            f"fuzzy vs none ({ch.size} cells where both are ok): faster in "
            f"{int((ch < 0).sum())}, slower in {int((ch > 0).sum())}; change median "
            f"{np.median(ch):+.2f} %, best {ch.min():+.1f} %, worst {ch.max():+.1f} %"
        )
    on = np.isfinite(a[:, 0]) & np.isfinite(a[:, 1])
    sp = a[on, 0] / a[on, 1]
    if sp.size:
        print(
            f"optimal vs none ({sp.size} cells): speed-up median {np.median(sp):.2f}x, "
            f"range {sp.min():.2f}x to {sp.max():.2f}x; never slower: "
            f"{bool(np.all(sp >= 1 - 1e-9))}"
        )
    of = np.isfinite(a[:, 1]) & np.isfinite(a[:, 2])
    print(
        f"fuzzy never faster than optimal ({int(of.sum())} cells): "
        f"{bool(np.all(a[of, 1] <= a[of, 2] * (1 + 1e-9)))}; cells where none touches "
        f"its MVC: {int(np.sum(a[np.isfinite(a[:, 3]), 3] > 99.99))}"
    )


if __name__ == "__main__":
    main()
