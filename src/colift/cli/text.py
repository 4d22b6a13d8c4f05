"""The text views of the CLI: the plan summary, the scenario line, the verdict table.

Pure functions of a result (or a scenario): they print nothing themselves.
"""

from __future__ import annotations

import numpy as np

from ..planning.analysis import mvc_area
from ..planning.result import PlanResult
from ..scenario import Scenario

__all__ = ["payload_text", "scenario_line", "sim_payloads_report", "sim_report", "summary"]


def _fmt_ms(sec: float) -> str:
    return f"{sec * 1e3:.1f} ms"


def scenario_line(sc: Scenario) -> str:
    """One line saying what the scenario is: the panel, the path, the robots."""
    rest = sc.planner.start_speed == 0 and sc.planner.end_speed == 0
    path, robots = sc.kind.describe(sc)
    return f"{sc.name}: panel {sc.mass:g} kg, {path}{', rest to rest' if rest else ''}, {robots}"


def _clearance_text(res: PlanResult) -> str:
    """The clearance line: the smallest distance, or why there is none."""
    if res.clearance is not None:
        return res.clearance.line()
    if not res.scenario.planner.collision_check:
        return "not checked (planner.collision_check = false, or --no-collision-check)"
    if res.traversal_time is None:
        return "not checked (no motion)"
    return "nothing to check (no pair of bodies)"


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
    lines.append(f"  clearance       {_clearance_text(res)}")
    disc = res.extras.get("discretization") if res.extras else None
    if disc:
        where = "both ends of every interval" if disc == "interpolation" else "the grid points"
        lines.append(f"  discretization  {disc} (every row enforced at {where})")
    lines.extend(f"  WARNING         {w}" for w in res.warnings)
    if res.traversal_time is not None:
        lines.append(f"  traversal time  {res.traversal_time:.4f} s")
    if res.payloads:
        lines.append(f"  {_robust_line(res)}")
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
        if "steps" in c:  # contacts
            extra = f"  (pairs in contact, at {c['steps']} steps)"
        lines.append(f"  {name:<30} {c['value']:>12.6g} {lim:>10}  {verdict}{extra}")
    if sim.contacts is not None:
        lines.append(f"  {sim.contacts.line()}")
        for cls, e in sim.contacts.per_class.items():
            lines.append(
                f"    {cls:<15} {e['min']:>9.4f} m  {e['pair'][0]} – {e['pair'][1]} at "
                f"t={e['t']:.4f} s, s={e['s']:.4f}; {e['steps_in_contact']} steps in contact"
            )
        if not sim.contacts.judged:
            lines.append("  contacts reported, not judged: planner.collision_check = false")
    lines.extend(f"  WARNING (MuJoCo) {w}" for w in sim.warnings)
    f = sim.final_state
    lines.append(
        f"  final state at t={f['t']:.4f} s: position error {f['position_error_mm']:.3f} "
        f"mm, angle error {f['angle_error_deg']:.4f}°, panel speed "
        f"{f['panel_speed_mm_s']:.2f} mm/s, weld residual {f['weld_residual_mm']:.4f} mm"
    )
    lines.append("  verdict: " + ("PASS" if sim.passed else "FAIL"))
    return "\n".join(lines)


def _robust_line(res: PlanResult) -> str:
    """``robust over 9 payloads: T 0.61 s (nominal 0.48 s, +28 %)``, and the payload
    that comes nearest a limit."""
    n = len(res.payloads)
    head = f"robust over {n} payloads"
    if res.traversal_time is not None:
        head += f": T {res.traversal_time:.4g} s"
        if res.t_nominal is not None:
            gain = 100.0 * (res.traversal_time / res.t_nominal - 1.0)
            head += f" (nominal {res.t_nominal:.4g} s, {gain:+.0f} %)"
    worst = max(res.payloads, key=lambda p: p.check if p.check is not None else p.grid)
    peak = worst.check if worst.check is not None else worst.grid
    return f"{head}; nearest a limit: {worst.binding} at {peak:.5g}"


def payload_text(p) -> str:  # noqa: ANN001 - a colift.core.payload.Payload
    """``20 kg, COM (0, 0) m, inertia 4.267 kg·m²``: one payload in words (a 3×3
    inertia by its diagonal)."""
    com = ", ".join(f"{c:g}" for c in p.com)
    if isinstance(p.inertia, tuple):
        inertia = "diag (" + ", ".join(f"{p.inertia[i][i]:.4g}" for i in range(3)) + ")"
    else:
        inertia = f"{p.inertia:.4g}"
    return f"{p.mass:g} kg, COM ({com}) m, inertia {inertia} kg·m²"


def sim_payloads_report(sims) -> str:  # noqa: ANN001 - SimResults, imported lazily
    """``colift simulate --payload all``: one line per payload, then the verdict (a pass
    only if every payload passes)."""
    st = sims[0].settings
    lines = [
        f"colift simulate: MuJoCo {__import__('mujoco').__version__}, feedback "
        f"{st.feedback!r}, timestep {st.timestep * 1e3:g} ms, every payload of the plan "
        f"({len(sims)})",
        f"  {'payload':<7} {'panel':<48} {'position [mm]':>13} {'angle [°]':>9} "
        f"{'max |τ|/U':>9} {'saturated':>9}  verdict",
    ]
    for sim in sims:
        c = sim.checks
        req = c["requested_torque_use"]
        failed = [k for k, v in c.items() if v["limit"] is not None and not v["ok"]]
        verdict = "PASS" if sim.passed else "FAIL (" + ", ".join(failed) + ")"
        lines.append(
            f"  {sim.index!s:<7} {payload_text(sim.payload):<48} "
            f"{c['panel_position_error_mm']['value']:>13.4g} "
            f"{c['panel_angle_error_deg']['value']:>9.4g} {req['value']:>9.6f} "
            f"{req['saturated_steps']:>9d}  {verdict}"
        )
        lines.extend(f"  WARNING (MuJoCo) payload {sim.index}: {w}" for w in sim.warnings)
    ok = sum(sim.passed for sim in sims)
    lines.append(
        f"  verdict: {'PASS' if ok == len(sims) else 'FAIL'} ({ok} of {len(sims)} payloads pass)"
    )
    return "\n".join(lines)
