"""The report's section of one strategy: its findings, MuJoCo replay with a
tracking-error figure, every figure (one per robot for the joints) with a caption that
opens with what it shows, and the animation."""

from __future__ import annotations

import html
from typing import Any

import matplotlib

matplotlib.use("Agg")  # no display: figures are files

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402

from ..planning.analysis import mvc_area  # noqa: E402
from .animate import animation_gif  # noqa: E402
from .findings import caption_finding  # noqa: E402
from .plot import figure_makers  # noqa: E402
from .plot_joints import fig_accelerations, fig_torques, fig_velocities  # noqa: E402
from .report_html import figure_html, img_html  # noqa: E402
from .view3d import motion_slowdown  # noqa: E402

__all__ = ["Replayed", "fig_tracking", "replay", "strategy_section"]

#: the joint figures drawn one robot per figure in the report
PER_ROBOT = {
    "torques": fig_torques,
    "velocities": fig_velocities,
    "accelerations": fig_accelerations,
}


class Replayed:
    """A MuJoCo replay's verdict word, its one-line detail, and the result (or None)."""

    def __init__(self, verdict: str, detail: str, sim: Any = None) -> None:
        self.verdict, self.detail, self.sim = verdict, detail, sim


def replay(doc: dict[str, Any]) -> Replayed:
    """A feed-forward MuJoCo replay of one plan, summarised: the largest and the final
    position error, the largest angle error, the saturated steps and the deviations of
    the internal wrench from the plan's."""
    if doc["status"] != "ok":
        return Replayed("not run", "no feasible plan to replay")
    try:
        from .simulate import simulate

        sim = simulate(doc)
    except Exception as exc:  # noqa: BLE001 - e.g. MuJoCo missing: say so, keep the page
        return Replayed("not run", f"{type(exc).__name__}: {exc}")
    f, c = sim.final_state, sim.checks
    failed = [k for k, v in c.items() if v["limit"] is not None and not v["ok"]]
    pos, ang, req = (
        c["panel_position_error_mm"],
        c["panel_angle_error_deg"],
        c["requested_torque_use"],
    )
    detail = (
        f"position error max {pos['value']:.3f} mm (limit {pos['limit']:g} mm), final "
        f"{f['position_error_mm']:.3f} mm; angle error max {ang['value']:.4f}° (limit "
        f"{ang['limit']:g}°); {req.get('saturated_steps', 0)} saturated steps (requested "
        f"|τ|/limit up to {req['value']:.5f}); internal force deviates from the plan's by "
        f"up to {c['internal_force_deviation_N']['value']:.1f} N, internal moment by "
        f"{c['internal_moment_deviation_Nm']['value']:.2f} N·m; weld residual "
        f"{f['weld_residual_mm']:.4f} mm"
        + _contacts_text(sim.contacts)
        + (f"; failed: {', '.join(failed)}" if failed else "")
    )
    return Replayed("PASS" if sim.passed else "FAIL", detail, sim)


def _contacts_text(c: Any) -> str:
    """MuJoCo's smallest distance of the clearance check's pairs, and any contacts."""
    if c is None:
        return ""
    touching = f", {len(c.touching)} pairs in contact" if c.touching else ", no contact"
    return f"; MuJoCo's smallest distance {c.min:.4f} m ({c.pair[0]} – {c.pair[1]}){touching}"


def fig_tracking(sim: Any, name: str) -> Figure:
    """The replay's panel position and angle error against time, with their limits."""
    t = np.asarray(sim.series["t"], dtype=float)
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(9, 2.8), layout="constrained")
    for ax, key, check, unit in (
        (a1, "position_error_mm", "panel_position_error_mm", "mm"),
        (a2, "angle_error_deg", "panel_angle_error_deg", "°"),
    ):
        err = np.asarray(sim.series[key], dtype=float)
        ax.plot(t, err, color="#3182bd", lw=1.6)
        lim = sim.checks[check]["limit"]
        ax.axhline(lim, color="#555555", ls="--", lw=1)
        ax.set_title(
            f"{key.split('_')[0]} error: max {err.max():.3g} {unit} (limit {lim:g})", fontsize=9
        )
        ax.set_xlabel("time t [s]")
        ax.set_ylabel(f"{key.split('_')[0]} error [{unit}]")
        ax.set_ylim(0, max(1.1 * err.max(), 0.05 * lim))
        ax.grid(alpha=0.3)
    fig.suptitle(f"MuJoCo replay of {name}: the panel against the plan", fontsize=10)
    return fig


def _what(stem: str, name: str, doc: dict[str, Any], res: Any) -> str:
    """What a figure draws for this strategy (what is drawn, not what might be)."""
    from .plot_style import _eta_free

    free = _eta_free(doc)
    steps = [w for w in res.warnings if "steps between" in w]
    if stem == "mvc":
        if name == "none":
            return (
                "Maximum velocity curves (the paper's Fig. 3): each robot's MVC under the "
                "pseudo-inverse load split, and the common MVC that both reach at once "
                "(never above either)."
            )
        text = (
            f"Maximum velocity curves of {name} against none (dotted and dashed: the none "
            "curves, the paper's Fig. 7; shaded: the change of the common MVC)."
        )
        if free:
            text += (
                " The grey robot curves of the lower panel hold the internal wrench η fixed "
                "to the one the plan uses at each s; they are not bounds of the common MVC, "
                "which chooses η anew at every ṡ and so lies above them."
            )
        return text
    if stem == "phase":
        return (
            f"Phase plane of {name}: the common MVC labelled by the row that makes it "
            "where the plan runs on it, the time-optimal ṡ(s) and its switching points; "
            "below, the binding map: where each row is within 0.1 % of its limit."
        )
    if stem == "admissible":
        return (
            f"What bounds {name}: the TOPP-RA controllable sets K(s) (top) and the planned "
            "s̈ inside the admissible range at the planned ṡ (bottom). Where the planned "
            "s̈ runs along an edge of the band, acceleration — not the MVC — limits the "
            "motion."
        )
    if stem == "torques":
        text = (
            f"Joint torques of {name} against time (s on the top axis), limits dashed; "
            "joints at their limit for at least 10 % of T in bold."
        )
        if steps:
            text += " Pink dashed lines mark steps between neighbouring grid points."
        return text
    if stem in ("velocities", "accelerations"):
        return (
            f"Joint {stem} of {name} against time (s on the top axis), limits dashed "
            "where the scenario sets them, with each joint's peak use."
        )
    if stem == "tracking":
        return (
            f"MuJoCo feed-forward replay of {name}: the panel's position and angle error "
            "against the plan along the motion."
        )
    if stem == "wrenches":
        text = (
            f"Grasp wrenches of {name} and their internal parts against s, in the world "
            "frame about each grasp point (one colour and line style per robot, so "
            "coincident curves all show)."
        )
        if name == "none":
            text += " The pseudo-inverse split has no internal wrench: the lower row is zero."
        elif steps:
            text += " Pink dashed lines mark steps of the internal wrench."
        return text
    return {
        "payload_torques": (
            f"Joint torque use |τ|/limit of {name} against s over every payload the plan "
            "holds: the largest over the payloads (solid) and the nominal panel's (dotted)."
        ),
        "fuzzy": "Fuzzy: e(s) before and after the fuzzy iteration, and ζ(s).",
        "fuzzy_sets": "The five fuzzy sets on the normalised universe.",
        "fuzzy_rules": "The four rule tables of the paper's Fig. 8.",
        "fuzzy_rules_vertical": "colift's vertical-variant tables (not the paper's).",
    }.get(stem, stem)


def caption(stem: str, name: str, doc: dict[str, Any], res: Any) -> str:
    """A figure's caption: the finding it shows first, then what it draws."""
    first = caption_finding(stem, doc)
    return f"{first} {_what(stem, name, doc, res)}" if first else _what(stem, name, doc, res)


def strategy_section(
    name: str, res: Any, doc: dict[str, Any], rep: Replayed, fps: float, line: str
) -> str:
    """One strategy: its findings ``line``, MuJoCo replay (with a tracking-error
    figure), warnings, fuzzy note, figures and animation, as a tab of the strategies."""
    parts = [
        f"<section id='strategy-{html.escape(name)}' class='tab'>"
        f"<h2>Strategy {html.escape(name)}</h2>",
        f"<div class='finding'><b>Finding:</b> {html.escape(line)}</div>",
    ]
    cls = "good" if rep.verdict == "PASS" else "bad"
    parts.append(
        f"<div class='note {cls}'>MuJoCo feed-forward replay: <b>{rep.verdict}</b> "
        f"({html.escape(rep.detail)}).</div>"
    )
    if rep.sim is not None:
        parts.append(
            figure_html(
                fig_tracking(rep.sim, name), f"{name} tracking", caption("tracking", name, doc, res)
            )
        )
    parts += [f"<div class='note'>Warning: {html.escape(w)}</div>" for w in res.warnings]
    if name == "fuzzy" and res.ok:
        parts.append(_fuzzy_note(res))
    for stem, make in figure_makers(doc).items():
        if stem not in PER_ROBOT:
            fig = make()
            if fig is not None:
                parts.append(figure_html(fig, f"{name} {stem}", caption(stem, name, doc, res)))
            continue
        for robot in doc["torques"]:  # the report draws one figure per robot
            parts.append(
                figure_html(
                    PER_ROBOT[stem](doc, robot),
                    f"{name} {stem} {robot}",
                    caption(stem, name, doc, res),
                )
            )
    if res.ok:
        gif = animation_gif(doc, fps=fps)
        parts.append(
            f"<figure><div class='fig'>{img_html(gif, 'image/gif', f'{name} animation')}</div>"
            f"<figcaption>The motion of {html.escape(name)} {_pace(doc)} ({fps:g} frames/s); "
            "the clock stops at T while the final pose is held.</figcaption></figure>"
        )
    parts.append("</section>")
    return "".join(parts)


def _pace(doc: dict[str, Any]) -> str:
    """How fast the GIF plays the motion (slowed down to last 3 s if shorter)."""
    slow = motion_slowdown(float(doc["traversal_time"]))
    return "in real time" if slow == 1 else f"{slow:.3g}× slower than real time (3 s)"


def _fuzzy_note(res: Any) -> str:
    x = res.extras
    a0 = mvc_area(res.s, np.asarray(x["mvc_before"]["common"]))
    a1 = mvc_area(res.s, res.mvc_common)
    capped = sum(v == "iteration_cap" for v in x["stopped_by"])
    return (
        f"<div class='note'>Mean |e| {x['mean_abs_e_before']:.3f} → "
        f"{x['mean_abs_e_after']:.3f} 1/s; common-MVC area {a0:.3f} → {a1:.3f} 1/s; "
        f"{capped} of {res.s.size} points stopped by the iteration cap rather than "
        "the tolerance.</div>"
    )
