"""Benchmark: the peak memory of a plan per grid point (the model of
:mod:`colift.planning.resources`).

Run:  .venv/bin/python benchmarks/bench_memory.py [--grids 501,2001] [--scenarios paper,...]

Each case runs in a fresh subprocess: the plan as ``colift plan SCENARIO --grid N
--strategy S --output r.json`` makes it (the plan with its continuous-time check and
refinement, the result document and its JSON text written to /dev/null; the strategy
``compare`` is ``colift compare``: every strategy, their results kept), once under
``tracemalloc`` (the traced peak) and once without it (how much the peak resident memory,
``ru_maxrss``, grows over what loading the scenario took, and the time). The per-point
costs are the slopes between the first and last grid, per point of the final grid.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys

CASE = r"""
import json, os, resource, sys, time, tracemalloc
from colift import load_scenario, plan
from colift.planning.analysis import compare, with_nominal
from colift.results.document import result_to_dict, write_json
name, strat, n, traced = sys.argv[1], sys.argv[2], int(sys.argv[3]), sys.argv[4] == "1"
sc = load_scenario(name).with_grid(n)
rss0 = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024
if traced:
    tracemalloc.start()
t0 = time.perf_counter()
if strat == "compare":  # colift compare: every strategy, the results kept
    rows, results = compare(sc)
    grid = max(r.s.size for r in results.values())
    status = ",".join(r.status for r in rows)
else:
    res = with_nominal(plan(sc, strat))
    write_json(os.devnull, result_to_dict(res))
    grid, status = res.s.size, res.status
el = time.perf_counter() - t0
peak = tracemalloc.get_traced_memory()[1] if traced else 0
rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024
print(json.dumps({"peak": peak, "rss": rss - rss0, "grid": grid, "status": status,
                  "time": el}))
"""


def _run(name: str, strat: str, n: int, traced: bool) -> dict:
    out = subprocess.run(
        [sys.executable, "-c", CASE, name, strat, str(n), "1" if traced else "0"],
        check=True,
        capture_output=True,
        text=True,
    ).stdout
    return json.loads(out.splitlines()[-1])


def measure(name: str, strat: str, n: int) -> dict:
    """The traced peak (with tracemalloc) and, in a second run without it, the growth of
    the peak resident memory over the scenario's load and the time."""
    traced, plain = _run(name, strat, n, True), _run(name, strat, n, False)
    return traced | {"rss": plain["rss"], "time": plain["time"]}


def _slopes(rows: list[dict]) -> str:
    """kB per final grid point between the first and the last grid: traced, resident."""
    dn = rows[-1]["grid"] - rows[0]["grid"]
    traced = (rows[-1]["peak"] - rows[0]["peak"]) / dn / 1e3
    rss = (rows[-1]["rss"] - rows[0]["rss"]) / dn / 1e3
    return f"{traced:9.2f} {rss:9.2f}"


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--grids", default="1001,4001")
    ap.add_argument("--scenarios", default="paper,trio,ur5-pair,ur10-trio")
    ap.add_argument("--strategies", default="none,optimal")
    a = ap.parse_args()
    grids = [int(g) for g in a.grids.split(",")]
    print(
        f"{'scenario':<10} {'strategy':<8} {'grid':>6} {'final':>6} {'peak MB':>8} "
        f"{'+RSS MB':>8} {'time s':>7} {'kB/pt':>9} {'RSS kB/pt':>9}"
    )
    for name in a.scenarios.split(","):
        for strat in a.strategies.split(","):
            rows = []
            for n in grids:
                r = measure(name, strat, n)
                rows.append(r)
                last = n == grids[-1] and len(rows) > 1
                print(
                    f"{name:<10} {strat:<8} {n:>6} {r['grid']:>6} {r['peak'] / 1e6:>8.1f} "
                    f"{r['rss'] / 1e6:>8.1f} {r['time']:>7.1f} {_slopes(rows) if last else ''}",
                    flush=True,
                )


if __name__ == "__main__":
    main()
