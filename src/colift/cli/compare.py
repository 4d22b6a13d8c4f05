"""``colift compare``: one table row per strategy (and the strategies on one axes)."""

from __future__ import annotations

import argparse
import dataclasses

from ..planning.analysis import TIME_RTOL, CompareRow, compare
from ..planning.smooth import needs_smooth
from ..results.document import result_to_dict, write_json
from ..scenario import Scenario
from ..strategies import strategy_names
from ._args import EXIT_FAILED, EXIT_OK, Output, add_scenario, load

NAME = "compare"
HELP = "one table row per strategy"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    add_scenario(parser)
    parser.add_argument("--output", "-o", default=None, help="write the table as JSON")
    parser.add_argument(
        "--plots", default=None, help="write the strategies-on-one-axes figures to this directory"
    )
    parser.add_argument(
        "--smooth",
        action="store_true",
        help="set each strategy's smooth plan (the scenario's jerk_limits, torque_rate_limits,"
        " smooth_ends) beside its time-optimal one: T, torque step per 1 ms, peak jerk",
    )


def outputs(args: argparse.Namespace) -> tuple[Output, ...]:
    # --plots is made (and so checked) by run, once the scenario has loaded
    return () if args.output is None else (Output(args.output, "--output"),)


def run(args: argparse.Namespace) -> int:
    sc = load(args)
    if args.plots:  # fail before planning if the directory cannot be made
        from ..output.plot import ensure_dir

        ensure_dir(args.plots, "plots")
    if args.smooth:
        return _run_smooth(sc, args)
    rows, results = compare(sc)
    print(f"colift compare: scenario {sc.name!r}, {sc.grid_points} grid points")
    robust = len(sc.payloads) > 1
    _print_table(rows, robust)
    _print_notes(sc, rows)
    if args.output is not None:
        write_json(
            args.output,
            {
                "scenario": sc.name,
                "grid": sc.grid_points,
                "rows": [_row_doc(r, robust) for r in rows],
            },
            "--output",
        )
        print(f"wrote {args.output}")
    if args.plots:
        from ..output.plot import write_compare_figures

        paths = write_compare_figures(
            {n: result_to_dict(r) for n, r in results.items()}, args.plots
        )
        print(f"wrote {len(paths)} files to {args.plots}")
    return EXIT_OK if all(r.status == "ok" for r in rows) else EXIT_FAILED


def _row_doc(r: CompareRow, robust: bool) -> dict:
    """A row of ``--output``: the nominal time and the cost only for a payload set."""
    d = dataclasses.asdict(r)
    if not robust:
        del d["t_nominal"], d["robust_cost"]
    return d


def _nominal_cells(r: CompareRow) -> str:
    """The ``T nominal`` and ``cost`` cells of a plan of a payload set."""
    tn = f"{r.t_nominal:.4f}" if r.t_nominal is not None else "-"
    cost = f"{r.robust_cost:+.1f}" if r.robust_cost is not None else "-"
    return f" {tn:>9} {cost:>7}"


def _print_table(rows: list[CompareRow], robust: bool = False) -> None:
    """The table; with a payload set ``robust``, each strategy's T for the nominal panel
    alone and the cost of holding every payload follow its robust T."""
    nominal = f" {'T nom [s]':>9} {'cost %':>7}" if robust else ""
    head = (
        f"{'strategy':<9} {'status':<10} {'T [s]':>8}{nominal} {'speed-up':>8} {'MVC area':>9} "
        f"{'mean |e|':>8} {'ṡ/MVC %':>7} {'int F [N]':>10} {'int n [N·m]':>11} {'torque %':>8} "
        f"{'vel %':>6} {'time [ms]':>9}"
    )
    print(head)
    print("-" * len(head))
    for r in rows:
        T = f"{r.traversal_time:.4f}" if r.traversal_time is not None else "-"
        sp = f"{r.speedup:.3f}x" if r.speedup is not None else "-"
        cells = _nominal_cells(r) if robust else ""
        mvc, force, moment, torque, vel = (
            "-" if v is None else f"{v:.1f}"
            for v in (
                r.peak_mvc_use,
                r.peak_internal_force,
                r.peak_internal_moment,
                r.peak_torque_use,
                r.peak_velocity_use,
            )
        )
        print(
            f"{r.strategy:<9} {r.status:<10} {T:>8}{cells} {sp:>8} {r.mvc_area:>9.3f} "
            f"{r.mean_abs_e:>8.3f} {mvc:>7} {force:>10} {moment:>11} {torque:>8} {vel:>6} "
            f"{r.compute_time * 1e3:>9.1f}"
        )


def _print_notes(sc: Scenario, rows: list[CompareRow]) -> None:
    """What the table cannot say: the payload set, slower strategies, failures, warnings,
    skipped ones."""
    if len(sc.payloads) > 1:
        print(
            f"note: T holds all {len(sc.payloads)} payloads of the scenario; T nom plans the "
            "nominal panel alone, cost % = T / T nom - 1"
        )
    for r in rows:
        if r.comparison == "slower":
            print(
                f"note: {r.strategy!r} is SLOWER than 'none' on this scenario "
                f"({r.traversal_time:.6g} s against {rows[0].traversal_time:.6g} s)"
            )
        elif r.comparison == "equal" and r.strategy != "none":
            print(
                f"note: {r.strategy!r} takes as long as 'none' (equal within {100 * TIME_RTOL:g} %)"
            )
        if r.status != "ok" and r.traversal_time is not None:
            print(f"note: {r.strategy!r} is {r.status}: its peaks are not computed (-)")
        if r.status != "ok":
            print(f"note: {r.strategy!r} failed: {r.message}")
        for w in r.warnings:
            print(f"note: {r.strategy!r}: {w}")
    for name in (n for n in strategy_names() if n not in {r.strategy for r in rows}):
        if name == "fuzzy" and needs_smooth(sc):
            print("note: 'fuzzy' not run: it does not plan smooth motions (jerk or torque-rate")
            print("      limits, planner.smooth_ends)")
            continue
        print(
            f"note: {name!r} not run: it does not apply to {len(sc.robots)} robots "
            "(the paper's fuzzy rules compare two robots)"
            if name == "fuzzy"
            else f"note: {name!r} not run on this scenario"
        )


def _run_smooth(sc: Scenario, args: argparse.Namespace) -> int:
    """``--smooth``: the table of :func:`colift.output.smooth_compare.smooth_compare`."""
    from ..errors import ScenarioError
    from ..output.smooth_compare import CONTROL_RATE, smooth_compare

    if not needs_smooth(sc):
        raise ScenarioError(
            "--smooth",
            f"scenario {sc.name!r} sets no jerk_limits, torque_rate_limits or "
            "planner.smooth_ends: nothing to smooth",
        )
    rows, _ = smooth_compare(sc)
    print(f"colift compare --smooth: scenario {sc.name!r}, {sc.grid_points} grid points")
    head = (
        f"{'strategy':<9} {'plan':<12} {'status':<16} {'T [s]':>8} "
        f"{'Δτ/U per 1 ms':>13} {'joint':>16} {'|Δq̈/Δt| [rad/s³]':>18}"
    )
    print(head)
    print("-" * len(head))
    cell = lambda v, f: "-" if v is None else format(v, f)  # noqa: E731
    for r in rows:
        for i, label in enumerate(("time-optimal", "smooth")):
            print(
                f"{r.strategy:<9} {label:<12} {r.status[i]:<16} "
                f"{cell(r.traversal_time[i], '.4f'):>8} {cell(r.torque_step[i], '.1f') + ' %':>13} "
                f"{r.step_joint[i] or '-':>16} {cell(r.peak_jerk[i], '.1f'):>18}"
            )
    print(f"(sampled at {CONTROL_RATE:g} Hz on each plan's own motion, as colift export does)")
    if args.output is not None:
        write_json(
            args.output,
            {
                "scenario": sc.name,
                "grid": sc.grid_points,
                "smooth_rows": [dataclasses.asdict(r) for r in rows],
            },
            "--output",
        )
        print(f"wrote {args.output}")
    return EXIT_OK if all(r.status == ("ok", "ok") for r in rows) else EXIT_FAILED
