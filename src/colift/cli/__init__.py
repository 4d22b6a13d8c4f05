"""The ``colift`` command: a thin ``main(argv)`` over the library.

Every :class:`~colift.errors.ColiftError` becomes one line on stderr and exit
status 2; an infeasible plan is reported, written, and exits with status 1.
"""

from __future__ import annotations

import argparse
import dataclasses
import logging
import math
import os
import sys
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Literal, NoReturn, cast

import numpy as np

from ..errors import ColiftError
from ..files import atomic_write_text, check_writable, check_writable_dir
from ..planning.analysis import compare, fmt_limit, mvc_area, tradeoff
from ..planning.plan import plan
from ..planning.result import PlanResult
from ..results.document import read_result, result_to_dict, write_json
from ..scenario import (
    MAX_GRID_POINTS,
    Scenario,
    embedded_names,
    load_scenario,
    scenario_to_toml,
)
from ..strategies import strategy_names

__all__ = ["main"]

EXIT_OK, EXIT_FAILED, EXIT_ERROR = 0, 1, 2


class _ArgumentParser(argparse.ArgumentParser):
    def error(self, message: str) -> NoReturn:  # one line, no usage dump
        # the top-level parser's name is already the "colift: error:" prefix
        raise ColiftError(message if self.prog == "colift" else f"{self.prog}: {message}")


def _strategy(value: str) -> str:
    if value not in strategy_names():
        raise argparse.ArgumentTypeError(
            f"unknown strategy {value!r} (choose from: {', '.join(strategy_names())})"
        )
    return value


def _grid(value: str) -> int:
    try:
        n = int(value)
    except ValueError:
        raise argparse.ArgumentTypeError(f"grid must be an integer, got {value!r}") from None
    if n < 3:
        raise argparse.ArgumentTypeError(f"grid must be at least 3, got {n}")
    if n > MAX_GRID_POINTS:
        raise argparse.ArgumentTypeError(f"grid must be at most {MAX_GRID_POINTS}, got {n}")
    return n


def _load(name: str, grid: int | None, no_refine: bool = False) -> Scenario:
    sc = load_scenario(name)
    sc = sc.with_grid(grid) if grid is not None else sc
    return sc.with_planner(refine=False) if no_refine else sc


def _fmt_ms(sec: float) -> str:
    return f"{sec * 1e3:.1f} ms"


def scenario_line(sc: Scenario) -> str:
    """One line saying what the scenario is: the panel, the path, the robots."""
    rest = sc.planner.start_speed == 0 and sc.planner.end_speed == 0
    if sc.spatial:
        xyz, rpy = sc.spatial_path.xyz, sc.spatial_path.rpy
        pose = [
            f"({', '.join(f'{float(v):g}' for v in xyz[k])} | "
            f"{', '.join(f'{float(v):g}' for v in rpy[k])})"
            for k in (0, -1)
        ]
        via = f" through {len(xyz)} waypoints" if sc.path.kind == "spline" else ""
        models = ", ".join(
            f"{r.name}: {r.model or Path(str(r.urdf)).name}" for r in sc.spatial_robots
        )
        return (
            f"{sc.name}: panel {sc.mass:g} kg, {sc.path.kind} path{via} from (xyz | rpy) = "
            f"{pose[0]} to {pose[1]} [m | rad]{', rest to rest' if rest else ''}, "
            f"{len(sc.robots)} spatial robots ({models})"
        )
    wp = sc.path.waypoints
    pose = [f"({', '.join(f'{v:g}' for v in p)})" for p in (wp[0], wp[-1])]
    via = f" through {len(wp)} waypoints" if sc.path.kind == "spline" else ""
    return (
        f"{sc.name}: panel {sc.mass:g} kg, {sc.path.kind} path{via} from (x, y, θ) = "
        f"{pose[0]} to {pose[1]} [m, m, rad]{', rest to rest' if rest else ''}, "
        f"{len(sc.robots)} robots ({', '.join(sc.robot_names)})"
    )


def summary(res: PlanResult, source: str | None = None) -> str:
    """The short human summary printed by ``colift plan`` (``source``: the SCENARIO given)."""
    sc = res.scenario
    lines = [
        scenario_line(sc),
        f"colift plan: scenario {sc.name!r}, strategy {res.strategy!r}, "
        f"{res.s.shape[0]} grid points",
        f"  status          {res.status}" + ("" if res.ok else f" — {res.message}"),
    ]
    if res.continuous_check is not None:
        lines.append(f"  continuous      {res.continuous_check.line()}")
    disc = res.extras.get("discretization") if res.extras else None
    if disc:
        where = "both ends of every interval" if disc == "interpolation" else "the grid points"
        lines.append(f"  discretization  {disc} (every row enforced at {where})")
    lines.extend(f"  WARNING         {w}" for w in res.warnings)
    if res.traversal_time is not None:
        lines.append(f"  traversal time  {res.traversal_time:.4f} s")
    mv = "  ".join(f"{k} {v.mean():.3f}" for k, v in res.mvc_robots.items())
    low = np.min(np.array(list(res.mvc_robots.values())), axis=0)
    if np.any(res.mvc_common > low * (1 + 1e-6) + 1e-9):  # η chosen anew at each ṡ
        lines.append(
            f"  mean MVC [1/s]  common {res.mvc_common.mean():.3f} (η chosen at every ṡ); "
            f"each robot with η frozen to the plan's: {mv} (not bounds of the common MVC)"
        )
    else:
        lines.append(
            f"  mean MVC [1/s]  {mv}  common {res.mvc_common.mean():.3f} "
            f"(≤ {'both' if len(res.mvc_robots) == 2 else 'each'} at every s)"
        )
    ncap = int(np.count_nonzero(res.mvc_capped))
    if ncap:
        lines.append(
            f"  MVC capped      at {ncap} points (nothing bounds ṡ there; "
            f"cap {sc.planner.mvc_cap:g} 1/s)"
        )
    if res.ok:
        binding = ", ".join(res.binding_joints())
        if not binding:  # e.g. conservative friction leaves a little slack everywhere
            use = res.torque_use().max(axis=1)
            i, j = np.unravel_index(int(np.argmax(use)), use.shape)
            label = sc.index.labels[sc.index.offsets[int(i)] + int(j)]
            binding = f"(none at the limit; peak {100 * use[i, j]:.2f} % at {label})"
        lines.append(f"  binding joints  {binding}")
        sw = ", ".join(f"{p.kind}@{p.s:.3f}" for p in res.switching) or "(none)"
        lines.append(f"  switching       {sw}")
        broken = [
            k for k, v in res.limit_checks.items() if v["limit"] is not None and not v["satisfied"]
        ]
        set_ = [k for k, v in res.limit_checks.items() if v["limit"] is not None]
        if set_:
            lines.append(
                "  limits          "
                + (
                    "VIOLATED: " + ", ".join(broken)
                    if broken
                    else "all satisfied: " + ", ".join(set_)
                )
            )
    if res.strategy == "fuzzy" and res.extras:
        lines.extend(_fuzzy_lines(res))
    tm = res.timings
    stages = ", ".join(
        f"{k} {tm[k] * 1e3:.1f}" for k in ("kinematics", "dynamics", "mvc", "topp") if k in tm
    )
    lines.append(f"  compute time    {_fmt_ms(tm['total'])} ({stages} ms)")
    if res.strategy == "none":
        lines.append(
            f"  faster          colift plan {source or sc.name} --strategy optimal "
            "(exact optimal internal forces)"
        )
    return "\n".join(lines)


def _fuzzy_lines(res: PlanResult) -> list[str]:
    """What the fuzzy method achieved, said plainly."""
    x = res.extras
    eb, ea = x["mean_abs_e_before"], x["mean_abs_e_after"]
    it = np.asarray(x["iterations"])
    capped = sum(1 for v in x["stopped_by"] if v == "iteration_cap")
    out = [
        f"  fuzzy |e|       mean {eb:.3f} -> {ea:.3f} 1/s "
        f"({100 * (ea - eb) / eb:+.1f} %); iterations {it.min()}-{it.max()}, "
        f"{capped} of {it.size} points stopped by the cap, not the tolerance"
    ]
    area0 = mvc_area(res.s, np.asarray(x["mvc_before"]["common"]))
    area1 = mvc_area(res.s, res.mvc_common)
    out.append(
        f"  fuzzy MVC area  {area0:.3f} -> {area1:.3f} 1/s ({100 * (area1 / area0 - 1):+.1f} %)"
    )
    T0 = x.get("traversal_time_none")
    if res.ok and T0:
        verdict = "SLOWER than" if res.traversal_time > T0 else "faster than"
        out.append(
            f"  fuzzy vs none   {res.traversal_time:.4f} s vs {T0:.4f} s: "
            f"{verdict} the pseudo-inverse split"
        )
    scaled = int(np.sum(np.asarray(x["hold_scale"]) < 1.0))
    proj = int(np.sum(x.get("hold_projected", [])))
    if scaled or proj:
        out.append(
            f"  holdability     ζ scaled back at {scaled} points, projected onto the "
            f"holdable set at {proj} (the rules' ζ would not hold the panel at rest)"
        )
    driven = " and ".join(f"ζ{el}" for el in x["zeta_elements_driven"])
    if capped:
        out.append(
            "  note            the rules did not equalise the two MVCs (|e| above the "
            f"tolerance) with {driven} alone"
        )
    if x.get("variant", "paper") != "paper":
        out.append(f"  variant         {x['variant']}")
    return out


def _cmd_plan(args: argparse.Namespace) -> int:
    if args.feedback is not None and not args.simulate:
        raise ColiftError(
            f"--feedback {args.feedback}: only used with --simulate (add it or drop --feedback)"
        )
    sc = _load(args.scenario, args.grid, args.no_refine)
    res = plan(sc, args.strategy)
    print(summary(res, args.scenario))
    doc = result_to_dict(res)
    if args.output is not None:
        write_json(args.output, doc, "--output")
        print(f"  wrote           {args.output}")
    if not res.ok:
        return EXIT_FAILED
    if args.simulate:
        try:
            return _run_simulation(doc, args.feedback or "none", None)
        except ColiftError as exc:  # the plan is done (and written): not bad input
            print(f"colift: the plan was made, but it cannot be simulated: {exc}", file=sys.stderr)
            return EXIT_FAILED
    return EXIT_OK


def sim_report(sim) -> str:  # noqa: ANN001 - SimResult, imported lazily
    """The verdict table printed by ``colift simulate``."""
    lines = [
        f"colift simulate: MuJoCo {__import__('mujoco').__version__}, feedback "
        f"{sim.settings.feedback!r}, timestep {sim.settings.timestep * 1e3:g} ms",
        f"  {'check':<30} {'value':>12} {'limit':>10}  verdict",
    ]
    for name, c in sim.checks.items():
        lim = "-" if c["limit"] is None else f"{c['limit']:.6g}"
        verdict = ("ok" if c["ok"] else "FAIL") if c["limit"] is not None else "(reported)"
        extra = f"  ({c['saturated_steps']} saturated steps)" if "saturated_steps" in c else ""
        lines.append(f"  {name:<30} {c['value']:>12.6g} {lim:>10}  {verdict}{extra}")
    lines.extend(f"  WARNING (MuJoCo) {w}" for w in sim.warnings)
    f = sim.final_state
    lines.append(
        f"  final state at t={f['t']:.4f} s: position error {f['position_error_mm']:.3f} "
        f"mm, angle error {f['angle_error_deg']:.4f}°, panel speed "
        f"{f['panel_speed_mm_s']:.2f} mm/s, weld residual {f['weld_residual_mm']:.4f} mm"
    )
    lines.append("  verdict: " + ("PASS" if sim.passed else "FAIL"))
    return "\n".join(lines)


def _run_simulation(doc: dict, feedback: str, output: str | None, time_scale: float = 1.0) -> int:
    from ..output.simulate import SimSettings, simulate

    fb = cast(Literal["none", "pd"], feedback)
    sim = simulate(doc, SimSettings(feedback=fb, time_scale=time_scale))
    print(sim_report(sim))
    if output is not None:
        write_json(
            output,
            {
                "passed": sim.passed,
                "checks": sim.checks,
                "final_state": sim.final_state,
                "settings": dataclasses.asdict(sim.settings),
                "mujoco_warnings": list(sim.warnings),
                "series": sim.series,
            },
            "--output",
        )
        print(f"  wrote {output}")
    return EXIT_OK if sim.passed else EXIT_FAILED


def _cmd_simulate(args: argparse.Namespace) -> int:
    doc = read_result(args.result)
    return _run_simulation(doc, args.feedback, args.output, args.time_scale)


def _cmd_scenario_show(args: argparse.Namespace) -> int:
    sys.stdout.write(scenario_to_toml(load_scenario(args.scenario)))
    return EXIT_OK


def _floats(value: str) -> list[float]:
    out = []
    for part in value.split(","):
        try:
            v = float(part)
        except ValueError:
            raise argparse.ArgumentTypeError(
                f"expected comma-separated numbers, got {part!r}"
            ) from None
        if math.isnan(v) or v < 0:
            raise argparse.ArgumentTypeError(f"limits must be >= 0 or inf, got {part!r}")
        out.append(v)
    return out


def _cmd_compare(args: argparse.Namespace) -> int:
    sc = _load(args.scenario, args.grid, args.no_refine)
    if args.plots:  # fail before planning if the directory cannot be made
        from ..output.plot import ensure_dir

        ensure_dir(args.plots, "plots")
    rows, results = compare(sc)
    skipped = [n for n in strategy_names() if n not in {r.strategy for r in rows}]
    head = (
        f"{'strategy':<9} {'status':<10} {'T [s]':>8} {'speed-up':>8} {'MVC area':>9} "
        f"{'mean |e|':>8} {'ṡ/MVC %':>7} {'int F [N]':>10} {'int n [N·m]':>11} {'torque %':>8} "
        f"{'time [ms]':>9}"
    )
    print(f"colift compare: scenario {sc.name!r}, {sc.grid_points} grid points")
    print(head)
    print("-" * len(head))
    for r in rows:
        T = f"{r.traversal_time:.4f}" if r.traversal_time is not None else "-"
        sp = f"{r.speedup:.3f}x" if r.speedup is not None else "-"
        print(
            f"{r.strategy:<9} {r.status:<10} {T:>8} {sp:>8} {r.mvc_area:>9.3f} "
            f"{r.mean_abs_e:>8.3f} {r.peak_mvc_use:>7.1f} {r.peak_internal_force:>10.1f} "
            f"{r.peak_internal_moment:>11.1f} {r.peak_torque_use:>8.1f} "
            f"{r.compute_time * 1e3:>9.1f}"
        )
    for r in rows:
        if r.speedup is not None and r.speedup < 1.0:
            print(
                f"note: {r.strategy!r} is SLOWER than 'none' on this scenario "
                f"({r.traversal_time:.4f} s against {rows[0].traversal_time:.4f} s)"
            )
        if r.status != "ok":
            print(f"note: {r.strategy!r} failed: {r.message}")
        for w in r.warnings:
            print(f"note: {r.strategy!r}: {w}")
    for name in skipped:
        print(
            f"note: {name!r} not run: it does not apply to {len(sc.robots)} robots "
            "(the paper's fuzzy rules compare two robots)"
            if name == "fuzzy"
            else f"note: {name!r} not run on this scenario"
        )
    if args.output is not None:
        write_json(
            args.output,
            {
                "scenario": sc.name,
                "grid": sc.grid_points,
                "rows": [dataclasses.asdict(r) for r in rows],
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


def _cmd_tradeoff(args: argparse.Namespace) -> int:
    sc = _load(args.scenario, args.grid, args.no_refine)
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
    csv = ["internal_force_N,status,traversal_time_s,peak_internal_force_N,peak_internal_moment_Nm"]
    csv += [
        f"{fmt_limit(p.internal_force)},{p.status},"
        f"{'' if p.traversal_time is None else repr(p.traversal_time)},"
        f"{p.peak_internal_force!r},{p.peak_internal_moment!r}"
        for p in pts
    ]
    atomic_write_text(f"{base}.csv", "\n".join(csv) + "\n", "--output")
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


def _positive(name: str) -> Callable[[str], float]:
    """An argparse type: a positive, finite number."""

    def parse(value: str) -> float:
        try:
            v = float(value)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{name} must be a number, got {value!r}") from None
        if not (v > 0 and math.isfinite(v)):
            raise argparse.ArgumentTypeError(f"{name} must be positive, got {value!r}")
        return v

    return parse


def _fps(value: str) -> float:
    """An argparse type: a frame rate a GIF can show (:func:`colift.animate.check_fps`)."""
    from ..output.animate import check_fps

    try:
        v = float(value)
    except ValueError:
        raise argparse.ArgumentTypeError(f"fps must be a number, got {value!r}") from None
    try:
        return check_fps(v, given=repr(value))
    except ColiftError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None


def _cmd_plot(args: argparse.Namespace) -> int:
    from ..output.plot import write_figures

    doc = read_result(args.result)
    if doc["status"] != "ok":  # as simulate and animate: no figures of a failed plan
        raise ColiftError(
            f"result.status: only feasible plans can be plotted, got {doc['status']!r} "
            f"({doc.get('message', '')})"
        )
    paths = write_figures(doc, args.out)
    print(f"wrote {len(paths)} files to {args.out}: " + ", ".join(sorted({p.stem for p in paths})))
    return EXIT_OK


def _cmd_animate(args: argparse.Namespace) -> int:
    from ..files import atomic_write_bytes
    from ..output.animate import animation_gif

    if not str(args.out).lower().endswith(".gif") and Path(args.out).suffix:
        raise ColiftError(f"--out: an animation is a GIF: use a .gif name, got {args.out!r}")
    doc = read_result(args.result)
    atomic_write_bytes(args.out, animation_gif(doc, fps=args.fps, slow=args.slow), "--out")
    print(f"wrote {args.out}")
    return EXIT_OK


def _cmd_report(args: argparse.Namespace) -> int:
    from ..output.report import build_report

    sc = _load(args.scenario, args.grid, args.no_refine)
    atomic_write_text(args.out, build_report(sc, fps=args.fps), "--out")
    print(f"wrote {args.out}")
    return EXIT_OK


def _cmd_export(args: argparse.Namespace) -> int:
    from ..output.export import (
        PlanNotFeasibleError,
        check_rate,
        export_format,
        sample_plan,
        write_export,
    )

    export_format(args.out, "--out", args.format)
    rate = check_rate(args.rate, field="--rate")
    check_writable(args.out, "--out")
    doc = read_result(args.result)
    try:
        if doc["status"] == "ok":
            check_rate(rate, float(doc["traversal_time"]), field="--rate")
        traj = sample_plan(doc, rate)
    except PlanNotFeasibleError as exc:
        print(f"colift: {exc}", file=sys.stderr)
        return EXIT_FAILED
    fmt = write_export(args.out, traj, "--out", args.format)
    to_stdout = os.path.realpath(args.out) in (
        os.path.realpath("/dev/stdout"),
        os.path.realpath("/dev/fd/1"),
        "/proc/self/fd/1",
    )
    print(
        f"wrote {args.out}: {traj.samples} samples at {rate:g} Hz over "
        f"{traj.traversal_time:.6g} s ({fmt})",
        file=sys.stderr if to_stdout else sys.stdout,  # the data owns stdout then
    )
    return EXIT_OK


_FPS_HELP = "1, 2, 4, 5, 10, 20, 25 or 50 (GIF frames last whole 1/100 s)"


def _description() -> str:
    return (
        "colift plans the fastest motion of two or more robot arms carrying one panel together "
        "along a given path, within the arms' joint torque limits (Cho & Kim). It can "
        "check the plan in the MuJoCo physics simulator and draw figures, animations "
        "and an HTML report. Embedded scenarios: "
        + ", ".join(embedded_names())
        + "; any other scenario is a TOML file (colift scenario show paper prints one)."
    )


def build_parser() -> argparse.ArgumentParser:
    from ..version import __version__

    p = _ArgumentParser(prog="colift", description=_description())
    p.add_argument("--version", action="version", version=f"colift {__version__}")
    p.add_argument("-v", "--verbose", action="store_true", help="log progress to stderr")
    sub = p.add_subparsers(dest="command", required=True, parser_class=_ArgumentParser)

    pp = sub.add_parser("plan", help="plan the time-optimal motion of a scenario")
    pp.add_argument("scenario", help="embedded scenario name (e.g. paper) or a TOML path")
    pp.add_argument(
        "--strategy",
        type=_strategy,
        default="none",
        help=f"load distribution: {', '.join(strategy_names())} (default none)",
    )
    pp.add_argument("--grid", type=_grid, default=None, help="grid points (default: scenario)")
    pp.add_argument("--output", "-o", default=None, help="write the result JSON here")
    pp.add_argument(
        "--simulate",
        action="store_true",
        help="verify the plan in MuJoCo right away (exit 1 if it fails)",
    )
    pp.add_argument(
        "--feedback",
        choices=["none", "pd"],
        default=None,
        help="with --simulate only: joint PD feedback (default none)",
    )
    pp.add_argument(
        "--no-refine",
        action="store_true",
        help="plan on the uniform grid only: no refinement where the continuous-time "
        "check finds a limit exceeded between grid points (the check still runs)",
    )
    pp.set_defaults(func=_cmd_plan)

    pm = sub.add_parser("simulate", help="replay a plan in MuJoCo and judge it")
    pm.add_argument("result", help="a result JSON written by `colift plan --output`")
    pm.add_argument("--feedback", choices=["none", "pd"], default="none")
    pm.add_argument("--output", "-o", default=None, help="write the verdict and time series")
    pm.add_argument(
        "--time-scale",
        type=_positive("time scale"),
        default=1.0,
        help="replay the same torques this many times faster (negative control)",
    )
    pm.set_defaults(func=_cmd_simulate)

    pc = sub.add_parser("compare", help="one table row per strategy")
    pc.add_argument("scenario")
    pc.add_argument("--grid", type=_grid, default=None)
    pc.add_argument("--output", "-o", default=None, help="write the table as JSON")
    pc.add_argument(
        "--no-refine",
        action="store_true",
        help="plan on the uniform grid only: no refinement where the continuous-time "
        "check finds a limit exceeded between grid points (the check still runs)",
    )
    pc.add_argument(
        "--plots", default=None, help="write the strategies-on-one-axes figures to this directory"
    )
    pc.set_defaults(func=_cmd_compare)

    pt = sub.add_parser("tradeoff", help="traversal time against the internal-force limit")
    pt.add_argument("scenario")
    pt.add_argument(
        "--internal-force",
        type=_floats,
        default=[0, 25, 50, 100, 200, math.inf],
        help="comma-separated limits [N] (default 0,25,50,100,200,inf)",
    )
    pt.add_argument("--grid", type=_grid, default=None)
    pt.add_argument(
        "--output",
        "-o",
        default=None,
        help="basename of the .csv and .json written (default SCENARIO-tradeoff)",
    )
    pt.add_argument(
        "--no-refine",
        action="store_true",
        help="plan on the uniform grid only: no refinement where the continuous-time "
        "check finds a limit exceeded between grid points (the check still runs)",
    )
    pt.set_defaults(func=_cmd_tradeoff)

    pl = sub.add_parser("plot", help="figures of a result (PNG and SVG)")
    pl.add_argument("result")
    pl.add_argument("--out", required=True, help="output directory")
    pl.set_defaults(func=_cmd_plot)

    pa = sub.add_parser("animate", help="a real-time GIF of the motion")
    pa.add_argument("result")
    pa.add_argument("--out", default="motion.gif")
    pa.add_argument("--fps", type=_fps, default=20.0, help=f"frame rate: {_FPS_HELP} (default 20)")
    pa.add_argument(
        "--slow",
        type=_positive("slow"),
        default=1.0,
        help="slow-motion factor: 4 plays the motion 4 times slower (default 1, real time)",
    )
    pa.set_defaults(func=_cmd_animate)

    pr = sub.add_parser("report", help="one self-contained HTML page for a scenario")
    pr.add_argument("scenario")
    pr.add_argument("--out", default="report.html")
    pr.add_argument("--grid", type=_grid, default=None)
    pr.add_argument(
        "--fps", type=_fps, default=20.0, help=f"animation frame rate: {_FPS_HELP} (default 20)"
    )
    pr.add_argument(
        "--no-refine",
        action="store_true",
        help="plan on the uniform grid only: no refinement where the continuous-time "
        "check finds a limit exceeded between grid points (the check still runs)",
    )
    pr.set_defaults(func=_cmd_report)

    pe = sub.add_parser("export", help="sample a plan at a controller rate (.csv/.npz/.json)")
    pe.add_argument("result", help="a result JSON written by `colift plan --output`")
    pe.add_argument("--rate", default="500", help="samples per second [Hz] (default 500)")
    pe.add_argument(
        "--out", required=True, help="output file; .csv, .npz or .json chooses the format"
    )
    pe.add_argument(
        "--format",
        choices=["csv", "npz", "json"],
        default=None,
        help="the format, whatever the extension of --out (e.g. --out /dev/stdout)",
    )
    pe.set_defaults(func=_cmd_export)

    ps = sub.add_parser("scenario", help="inspect scenarios")
    ssub = ps.add_subparsers(dest="scenario_command", required=True, parser_class=_ArgumentParser)
    show = ssub.add_parser("show", help="print the resolved scenario as TOML")
    show.add_argument("scenario")
    show.set_defaults(func=_cmd_scenario_show)
    return p


def _check_destinations(args: argparse.Namespace) -> None:
    """Reject an unwritable output path before planning or rendering anything."""
    output = getattr(args, "output", None)
    if output is not None:
        if args.command == "tradeoff":  # a base name: BASE.csv and BASE.json
            if output == "":
                check_writable(output, "--output")
            for ext in ("csv", "json"):
                check_writable(f"{output}.{ext}", "--output")
        else:
            check_writable(output, "--output")
    if args.command in ("animate", "report"):
        check_writable(args.out, "--out")
    if args.command == "plot":
        check_writable_dir(args.out, "--out")


def main(argv: Sequence[str] | None = None) -> int:
    """Run the CLI; returns the exit status (0 ok, 1 plan failed, 2 bad input)."""
    try:
        args = build_parser().parse_args(argv)
        logging.basicConfig(
            level=logging.INFO if args.verbose else logging.WARNING, format="colift: %(message)s"
        )
        _check_destinations(args)
        func: Callable[[argparse.Namespace], int] = args.func
        code = func(args)
        sys.stdout.flush()  # a closed pipe shows here, inside the handlers below
        return code
    except ColiftError as exc:
        print(f"colift: error: {exc}", file=sys.stderr)
        return EXIT_ERROR
    except KeyboardInterrupt:
        print("colift: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:
        # the reader went away (`colift plan paper | head`): stop quietly, as Unix tools
        # do; point stdout at /dev/null so that the interpreter's final flush is silent
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        return 141  # 128 + SIGPIPE


if __name__ == "__main__":
    sys.exit(main())
