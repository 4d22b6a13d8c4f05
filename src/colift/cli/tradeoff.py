"""``colift tradeoff``: traversal time against the internal-force limit (CSV and JSON)."""

from __future__ import annotations

import argparse
import dataclasses
import math

from ..files import atomic_write_text, check_writable
from ..planning.analysis import TradeoffPoint, fmt_limit, tradeoff
from ..results.document import write_json
from ._args import EXIT_FAILED, EXIT_OK, Output, add_scenario, floats, load

NAME = "tradeoff"
HELP = "traversal time against the internal-force limit"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    add_scenario(parser)
    parser.add_argument(
        "--internal-force",
        type=floats,
        default=[0, 25, 50, 100, 200, math.inf],
        help="comma-separated limits [N] (default 0,25,50,100,200,inf)",
    )
    parser.add_argument(
        "--output",
        "-o",
        default=None,
        help="basename of the .csv and .json written (default SCENARIO-tradeoff)",
    )


def outputs(args: argparse.Namespace) -> tuple[Output, ...]:
    """``BASE.csv`` and ``BASE.json`` of a base name given (an empty one is refused as
    such); the default base is the scenario's name, checked by :func:`run`."""
    if args.output is None:
        return ()
    if args.output == "":
        return (Output(args.output, "--output"),)
    return tuple(Output(f"{args.output}.{ext}", "--output") for ext in ("csv", "json"))


def run(args: argparse.Namespace) -> int:
    sc = load(args)
    base = f"{sc.name}-tradeoff" if args.output is None else args.output
    for ext in ("csv", "json"):  # before the work, also for the default base name
        check_writable(f"{base}.{ext}", "--output")
    pts = tradeoff(sc, args.internal_force)
    print(
        f"colift tradeoff: scenario {sc.name!r}, strategy 'optimal', {sc.grid_points} grid points"
    )
    head = f"{'internal_force [N]':>18} {'status':<10} {'T [s]':>8} {'peak int F [N]':>14}"
    print(head)
    print("-" * len(head))
    for p in pts:
        T = f"{p.traversal_time:.4f}" if p.traversal_time is not None else "-"
        print(
            f"{fmt_limit(p.internal_force):>18} {p.status:<10} {T:>8} "
            f"{p.peak_internal_force:>14.1f}"
        )
    atomic_write_text(f"{base}.csv", _csv(pts), "--output")
    write_json(
        f"{base}.json",
        {
            "scenario": sc.name,
            "grid": sc.grid_points,
            "strategy": "optimal",
            "points": [dataclasses.asdict(p) for p in pts],
        },
        "--output",
    )
    print(f"wrote {base}.csv and {base}.json")
    return EXIT_OK if all(p.status == "ok" for p in pts) else EXIT_FAILED


def _csv(pts: list[TradeoffPoint]) -> str:
    lines = [
        "internal_force_N,status,traversal_time_s,peak_internal_force_N,peak_internal_moment_Nm"
    ]
    lines += [
        f"{fmt_limit(p.internal_force)},{p.status},"
        f"{'' if p.traversal_time is None else repr(p.traversal_time)},"
        f"{p.peak_internal_force!r},{p.peak_internal_moment!r}"
        for p in pts
    ]
    return "\n".join(lines) + "\n"
