"""``colift sweep``: plan a scenario over a grid (or samples) of its fields, one Parquet
row per point and strategy (docs/cli.md, "Sweeps")."""

from __future__ import annotations

import argparse
import sys

from ..errors import ColiftError
from ..study.cluster import machine_workers
from ..study.run import prepare, run_sweep
from ..study.specs import METHODS, parse_vary
from ._args import EXIT_OK, Output, add_scenario, interrupted_by_term, load

NAME = "sweep"
HELP = "plan the scenario over a grid or samples of its fields (Parquet rows)"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    add_scenario(parser)
    parser.add_argument(
        "--vary",
        action="append",
        required=True,
        metavar="FIELD=SPEC",
        help="a dotted field (object.mass, robots.right.base.0, limits.internal_force, "
        "grid.points) and its values: lo:hi:n (a grid), a,b,c (a list), or lo:hi with "
        "--samples; several --vary make the product",
    )
    add_study_options(parser)
    parser.add_argument(
        "--samples", type=int, default=None, help="N quasi-random points over the lo:hi ranges"
    )
    parser.add_argument(
        "--method", choices=METHODS, default="sobol", help="sampling of --samples (default sobol)"
    )
    parser.add_argument("--seed", type=int, default=0, help="scrambling seed of --samples (0)")
    parser.add_argument("--out", required=True, help="the Parquet file of the rows")
    parser.add_argument(
        "--resume", action="store_true", help="keep the rows already in --out; plan the rest"
    )
    parser.add_argument(
        "--batch", type=int, default=None, help="points per task (default: about 0.5 s of work)"
    )


def add_study_options(parser: argparse.ArgumentParser) -> None:
    """``--strategy`` (a list), ``--workers`` and ``--scheduler``: shared with ``layout``."""
    parser.add_argument(
        "--strategy",
        default="none",
        help="comma-separated strategies, each point planned with every one (default none)",
    )
    parser.add_argument(
        "--workers",
        type=int,
        default=None,
        help=f"local Dask worker processes (default {machine_workers()}, this machine's "
        "cores); 0 plans in this process, without Dask",
    )
    parser.add_argument(
        "--scheduler",
        default=None,
        metavar="ADDRESS",
        help="run on the Dask cluster of this scheduler (tcp://host:8786), as it is",
    )


def study_workers(args: argparse.Namespace) -> int:
    """``--workers`` checked (default: this machine's cores)."""
    if args.workers is None:
        return 0 if args.scheduler is not None else machine_workers()
    if args.workers < 0:
        raise ColiftError(f"--workers: expected 0 or more, got {args.workers}")
    if args.workers and args.scheduler is not None:
        raise ColiftError("--workers: a --scheduler's cluster has its own workers; give one")
    return int(args.workers)


def outputs(args: argparse.Namespace) -> tuple[Output, ...]:
    return (Output(args.out, "--out"),)


def run(args: argparse.Namespace) -> int:
    sc = load(args)
    workers = study_workers(args)
    if args.batch is not None and args.batch < 1:
        raise ColiftError(f"--batch: expected 1 or more, got {args.batch}")
    axes = [parse_vary(v) for v in args.vary]
    strategies = [s.strip() for s in args.strategy.split(",")]
    prep = prepare(sc, axes, strategies, args.samples, args.method, args.seed)
    where = (
        f"the cluster at {args.scheduler}"
        if args.scheduler
        else (f"{workers} local workers" if workers else "this process")
    )
    n = len(prep.points)
    print(
        f"colift sweep: scenario {sc.name!r}, {n} points x {len(strategies)} strategies "
        f"({', '.join(strategies)}) on {where}"
    )
    try:
        with interrupted_by_term():
            s = run_sweep(
                prep,
                args.out,
                resume=args.resume,
                workers=workers,
                scheduler=args.scheduler,
                batch=args.batch,
            )
    except KeyboardInterrupt:
        print(
            f"colift sweep: {args.out} holds the rows so far; add --resume to plan the rest",
            file=sys.stderr,
        )
        raise
    if s.skipped:
        print(f"resumed: {s.skipped} points already in {args.out}")
    rate = f", {s.planned / s.seconds:.3g} points/s" if s.planned and s.seconds > 0 else ""
    print(
        f"planned {s.planned} points in {s.seconds:.1f} s{rate} ({s.tasks} tasks of up to "
        f"{s.batch} points); {s.rows} rows, {s.rows - s.failed} ok, {s.failed} not ok"
    )
    print(f"wrote {args.out}")
    return EXIT_OK
