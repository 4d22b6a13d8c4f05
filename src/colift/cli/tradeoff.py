"""``colift tradeoff``: traversal time against the internal-force limit (CSV, JSON and
the figure as PNG and SVG)."""

from __future__ import annotations

import argparse
import dataclasses
import math

from ..files import atomic_write_text, check_writable
from ..planning.analysis import TradeoffPoint, fmt_limit, tradeoff
from ..results.document import write_json
from ..scenario import Scenario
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
        help="basename of the .csv, .json, .png and .svg written (default SCENARIO-tradeoff)",
    )


def outputs(args: argparse.Namespace) -> tuple[Output, ...]:
    """``BASE.csv``, ``BASE.json``, ``BASE.png`` and ``BASE.svg`` of a base name given (an
    empty one is refused as such); the default base is the scenario's name, checked by
    :func:`run`."""
    if args.output is None:
        return ()
    if args.output == "":
        return (Output(args.output, "--output"),)
    return tuple(Output(f"{args.output}.{ext}", "--output") for ext in EXTENSIONS)


#: the files written, ``BASE.<ext>``
EXTENSIONS = ("csv", "json", "png", "svg")


def run(args: argparse.Namespace) -> int:
    sc = load(args)
    base = f"{sc.name}-tradeoff" if args.output is None else args.output
    for ext in EXTENSIONS:  # before the work, also for the default base name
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
    _write_figure(sc, pts, base)
    print(f"wrote {base}.csv, {base}.json, {base}.png and {base}.svg")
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


def _write_figure(sc: Scenario, pts: list[TradeoffPoint], base: str) -> None:
    """The trade-off figure with the other strategies' T and the scenario's own plan
    (planned here when its own limit is not among the points)."""
    from ..files import atomic_write_bytes
    from ..output.plot_compare import scenario_tradeoff
    from ..output.plot_style import figure_bytes
    from ..planning.plan import plan
    from ..strategies import applicable_strategies

    others = [n for n in applicable_strategies(len(sc.robots)) if n != "optimal"]
    refs = {n: plan(sc, n).traversal_time for n in others}
    own = sc.limits.internal_force
    drawn = list(pts)
    if math.isfinite(own) and not any(p.internal_force == own for p in pts):
        drawn += tradeoff(sc, [own])
    drawn.sort(key=lambda p: p.internal_force)
    fig = scenario_tradeoff(sc, drawn, refs)
    for ext in ("png", "svg"):
        atomic_write_bytes(f"{base}.{ext}", figure_bytes(fig, ext), "--output")
    import matplotlib.pyplot as plt

    plt.close(fig)
