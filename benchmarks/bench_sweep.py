"""Sweep throughput: points per second serially, on Dask with 1 and 2 workers, and what
Dask costs (issue 22 §2). Prints one table; takes about a minute.
Each figure is the best of ``--repeat`` sweeps.

    .venv/bin/python benchmarks/bench_sweep.py [--points 64] [--grid 201] [--repeat 3]

Each Dask row runs on a cluster started beforehand (its start-up is its own column)
and warmed by a small sweep, so that ``points/s`` is the planning alone. ``overhead``
is ``1 - rate / (workers x serial rate)``: what scheduling, shipping rows and the
workers' own processes cost against planning in this process. The ``batch 1`` row
sends each point as its own task: the scheduling cost batching avoids. The last row
varies only the panel's mass, whose points reuse one geometry
(``Problem.with_payload``). The last line is the load-independent check of batching:
what a task costs beyond its points (100 empty tasks at once on the warm worker)
against the points a task holds.
"""

from __future__ import annotations

import argparse
import shutil
import tempfile
import time
from pathlib import Path

from colift.scenario import load_scenario
from colift.study.cluster import dask_client
from colift.study.point import plan_batch
from colift.study.run import prepare, run_sweep
from colift.study.specs import parse_vary


def _run(sc, vary: str, points: int, out: Path, repeat: int = 1, **kw) -> tuple[float, int, int]:
    """The best of ``repeat`` sweeps [s], its points per task and its tasks."""
    prep = prepare(sc, [parse_vary(vary.format(n=points))], ["none"])
    best = None
    for _ in range(repeat):
        out.unlink(missing_ok=True)
        t0 = time.perf_counter()
        s = run_sweep(prep, out, **kw)
        sec = time.perf_counter() - t0
        if best is None or sec < best[0]:
            best = (sec, s.batch, s.tasks)
    assert best is not None
    return best


def _empty_tasks(client, sc, n: int = 100) -> float:
    """Seconds per task of ``n`` empty batches sent at once: what a task costs beyond
    its points (scheduling, shipping, the result's return)."""
    spec = prepare(sc, [parse_vary("object.mass=20")], ["none"]).spec
    [remote] = client.scatter([spec], broadcast=True)
    best = float("inf")
    for _ in range(3):
        t0 = time.perf_counter()
        client.gather([client.submit(plan_batch, remote, [], pure=False) for _ in range(n)])
        best = min(best, (time.perf_counter() - t0) / n)
    return best


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--points", type=int, default=64)
    ap.add_argument("--repeat", type=int, default=3, help="best of this many sweeps")
    ap.add_argument("--grid", type=int, default=201)
    args = ap.parse_args()
    sc = load_scenario("paper").with_grid(args.grid)
    base = "robots.right.base.0=2.2:2.6:{n}"
    tmp = Path(tempfile.mkdtemp(prefix="bench-sweep-"))
    out = tmp / "rows.parquet"
    rows = []
    per_task = float("nan")
    try:
        _run(sc, base, 4, out)  # warm this process
        sec, batch, tasks = _run(sc, base, args.points, out, args.repeat)
        serial = args.points / sec
        rows.append(("serial", 0, "auto", batch, tasks, 0.0, sec, serial))
        for workers, batches in ((1, (None, 1)), (2, (None,))):
            t0 = time.perf_counter()
            with dask_client(workers) as client:
                start = time.perf_counter() - t0
                addr = client.scheduler.address
                _run(sc, base, 4 * workers, out, scheduler=addr, batch=1)  # warm workers
                if workers == 1:
                    per_task = _empty_tasks(client, sc)
                for b in batches:
                    sec, batch, tasks = _run(
                        sc, base, args.points, out, args.repeat, scheduler=addr, batch=b
                    )
                    rate = args.points / sec
                    rows.append(("dask", workers, b or "auto", batch, tasks, start, sec, rate))
        sec, batch, tasks = _run(sc, "object.mass=10:30:{n}", args.points, out, args.repeat)
        rows.append(("serial, mass only", 0, "auto", batch, tasks, 0.0, sec, args.points / sec))
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    print(
        f"paper, grid {args.grid}, strategy none, {args.points} points of {base[:19]}, "
        f"best of {args.repeat}"
    )
    head = (
        f"{'run':<18} {'workers':>7} {'batch':>5} {'pts/task':>8} {'tasks':>5} "
        f"{'start-up s':>10} {'sweep s':>8} {'points/s':>8} {'overhead':>8}"
    )
    print(head)
    print("-" * len(head))
    for name, w, b, batch, tasks, start, sec, rate in rows:
        over = f"{100 * (1 - rate / (w * serial)):.0f} %" if w else "-"
        print(
            f"{name:<18} {w:>7} {b!s:>5} {batch:>8} {tasks:>5} {start:>10.1f} {sec:>8.2f} "
            f"{rate:>8.1f} {over:>8}"
        )
    per_point = 1.0 / serial
    auto = rows[1][3]  # the points per task the 1-worker sweep chose
    print(
        f"a task beyond its points: {1e3 * per_task:.1f} ms (100 empty tasks, 1 worker); "
        f"a point: {1e3 * per_point:.1f} ms serially; at {auto} points per task "
        f"scheduling is {100 * per_task / (per_task + auto * per_point):.1f} % of a task"
    )


if __name__ == "__main__":
    main()
