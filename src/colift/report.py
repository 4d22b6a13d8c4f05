"""One self-contained HTML page: scenario, comparison, figures, animations, trade-off."""

from __future__ import annotations

import base64
import html
import math
from typing import Any

import numpy as np

from .analysis import compare, fmt_limit, mvc_area, tradeoff
from .animate import animation_gif
from .plot import figure_bytes, figures_for
from .result_io import result_to_dict
from .scenario import Scenario, scenario_to_toml

__all__ = ["build_report"]

TRADEOFF_LIMITS = (0.0, 25.0, 50.0, 100.0, 200.0, math.inf)

CSS = """
body{font-family:system-ui,-apple-system,'Segoe UI',sans-serif;max-width:1180px;margin:2em auto;
padding:0 1em;color:#222;line-height:1.45}
h1{margin-bottom:.2em} h2{border-bottom:2px solid #ddd;padding-bottom:.2em;margin-top:2em}
table{border-collapse:collapse;margin:1em 0;font-size:.95em}
th,td{border:1px solid #ccc;padding:.3em .7em;text-align:right}
th{background:#f3f3f3} td:first-child,th:first-child{text-align:left}
img{max-width:100%;border:1px solid #eee;margin:.5em 0}
.note{background:#fff8e1;border-left:4px solid #f0b400;padding:.6em 1em;margin:1em 0}
.bad{background:#fdecea;border-left-color:#d62728}
pre{background:#f7f7f7;padding:1em;overflow-x:auto;font-size:.85em}
figure{margin:1em 0} figcaption{color:#555;font-size:.9em}
"""


def _img(data: bytes, mime: str, alt: str) -> str:
    b64 = base64.b64encode(data).decode("ascii")
    return f'<img src="data:{mime};base64,{b64}" alt="{html.escape(alt)}">'


def _tradeoff_png(sc: Scenario) -> tuple[bytes, list[Any]]:
    import matplotlib.pyplot as plt

    pts = tradeoff(sc, TRADEOFF_LIMITS)
    finite = [
        (p.internal_force, p.traversal_time)
        for p in pts
        if math.isfinite(p.internal_force) and p.traversal_time is not None
    ]
    fig, ax = plt.subplots(figsize=(7, 4), layout="constrained")
    ax.plot(
        [f for f, _ in finite],
        [T for _, T in finite],
        "o-",
        color="#1f77b4",
        lw=2,
        label="optimal, internal-force limit",
    )
    inf = [
        p.traversal_time
        for p in pts
        if not math.isfinite(p.internal_force) and p.traversal_time is not None
    ]
    if inf:
        ax.axhline(inf[0], color="#2ca02c", ls="--", label=f"no limit: {inf[0]:.4f} s")
    ax.set_xlabel("internal_force limit [N] (|fx|, |fy| of each robot's internal wrench)")
    ax.set_ylabel("traversal time T [s]")
    ax.set_title("How hard may the grippers squeeze? Time against internal-force limit")
    ax.grid(alpha=0.3)
    ax.legend()
    data = figure_bytes(fig, "png")
    plt.close(fig)
    return data, pts


def _scenario_table(sc: Scenario) -> str:
    rows = [
        ("panel mass", f"{sc.mass:g} kg"),
        ("panel inertia", f"{sc.inertia:g} kg·m²"),
        (
            "path",
            f"{sc.path.kind}: "
            + " → ".join("(" + ", ".join(f"{v:.3g}" for v in w) + ")" for w in sc.path.waypoints),
        ),
        ("grid", f"{sc.grid_points} points"),
        ("gravity", f"{sc.gravity:g} m/s²"),
    ]
    for r in sc.robots:
        rows.append(
            (
                f"robot {r.name}",
                f"base ({r.base[0]:g}, {r.base[1]:g}) m, links "
                f"{'/'.join(f'{v:g}' for v in r.link_lengths)} m, "
                f"{'/'.join(f'{v:g}' for v in r.link_masses)} kg, limits "
                f"{'/'.join(f'{v:g}' for v in r.torque_limits)} N·m, elbow {r.elbow:+d}",
            )
        )
    lim = [f"{k} {fmt_limit(v)}" for k, v in sc.limits.as_dict().items() if math.isfinite(v)]
    rows.append(("limits", ", ".join(lim) or "none"))
    body = "".join(
        f"<tr><td>{html.escape(a)}</td><td style='text-align:left'>{html.escape(b)}</td></tr>"
        for a, b in rows
    )
    return f"<table>{body}</table>"


def build_report(sc: Scenario, fps: float = 20.0) -> str:
    """The HTML text of the report for ``sc`` (every strategy, every figure)."""
    rows, results = compare(sc)
    parts = [
        f"<!DOCTYPE html><html lang='en'><head><meta charset='utf-8'>"
        f"<title>colift report — {html.escape(sc.name)}</title><style>{CSS}</style>"
        f"</head><body><h1>colift report: scenario {html.escape(sc.name)!s}</h1>"
    ]
    parts.append("<h2>Scenario</h2>" + _scenario_table(sc))
    head = (
        "<tr><th>strategy</th><th>status</th><th>T [s]</th><th>speed-up</th>"
        "<th>MVC area [1/s]</th><th>mean |e| [1/s]</th><th>peak ṡ/MVC [%]</th>"
        "<th>peak internal force [N]</th>"
        "<th>peak internal moment [N·m]</th><th>peak torque use [%]</th>"
        "<th>compute [ms]</th></tr>"
    )
    body = ""
    for r in rows:
        T = f"{r.traversal_time:.4f}" if r.traversal_time else "–"
        sp = f"{r.speedup:.3f}×" if r.speedup else "–"
        body += (
            f"<tr><td>{r.strategy}</td><td>{r.status}</td><td>{T}</td><td>{sp}</td>"
            f"<td>{r.mvc_area:.3f}</td><td>{r.mean_abs_e:.3f}</td>"
            f"<td>{r.peak_mvc_use:.1f}</td>"
            f"<td>{r.peak_internal_force:.1f}</td>"
            f"<td>{r.peak_internal_moment:.1f}</td><td>{r.peak_torque_use:.1f}</td>"
            f"<td>{r.compute_time * 1e3:.1f}</td></tr>"
        )
    parts.append("<h2>Strategies compared</h2><table>" + head + body + "</table>")
    for r in rows:
        if r.speedup is not None and r.speedup < 1:
            parts.append(
                f"<div class='note bad'>Strategy <b>{r.strategy}</b> is slower than "
                f"<b>none</b> on this scenario ({r.traversal_time:.4f} s against "
                f"{rows[0].traversal_time:.4f} s).</div>"
            )
        if r.status != "ok":
            parts.append(
                f"<div class='note bad'>Strategy <b>{r.strategy}</b> failed: "
                f"{html.escape(r.message)}</div>"
            )
    png, pts = _tradeoff_png(sc)
    tbody = "".join(
        f"<tr><td>{fmt_limit(p.internal_force)}</td><td>{p.status}</td>"
        f"<td>{p.traversal_time:.4f}</td></tr>"
        if p.traversal_time
        else f"<tr><td>{fmt_limit(p.internal_force)}</td><td>{p.status}</td><td>–</td></tr>"
        for p in pts
    )
    parts.append(
        "<h2>Trade-off: traversal time against internal-force limit</h2>"
        + _img(png, "image/png", "trade-off curve")
        + "<table><tr><th>internal_force [N]</th><th>status</th><th>T [s]</th></tr>"
        + tbody
        + "</table>"
    )
    captions = {
        "mvc": "Maximum velocity curves (the paper's Fig. 3; with the dashed none curves, Fig. 7).",
        "phase": "Phase plane: MVCs, the time-optimal ṡ(s) and its switching points.",
        "torques": "Joint torques against time, limits dashed; binding joints in bold.",
        "wrenches": "Grasp wrenches and their internal parts against s.",
        "fuzzy": "Fuzzy: e(s) before and after, and ζ(s).",
        "fuzzy_sets": "The five fuzzy sets.",
        "fuzzy_rules": "The four rule tables of Fig. 8.",
        "fuzzy_rules_vertical": "colift's vertical-variant tables (not the paper's).",
    }
    for name, res in results.items():
        doc = result_to_dict(res)
        parts.append(f"<h2>Strategy {html.escape(name)}</h2>")
        if name == "fuzzy" and res.ok:
            x = res.extras
            a0 = mvc_area(res.s, np.asarray(x["mvc_before"]["common"]))
            a1 = mvc_area(res.s, res.mvc_common)
            capped = sum(v == "iteration_cap" for v in x["stopped_by"])
            parts.append(
                f"<div class='note'>Mean |e| {x['mean_abs_e_before']:.3f} → "
                f"{x['mean_abs_e_after']:.3f} 1/s; common-MVC area {a0:.3f} → {a1:.3f} 1/s; "
                f"{capped} of {res.s.size} points stopped by the iteration cap rather than "
                "the tolerance.</div>"
            )
        for stem, fig in figures_for(doc).items():
            import matplotlib.pyplot as plt

            data = figure_bytes(fig, "png")
            plt.close(fig)
            parts.append(
                f"<figure>{_img(data, 'image/png', f'{name} {stem}')}"
                f"<figcaption>{html.escape(captions.get(stem, stem))}</figcaption>"
                "</figure>"
            )
        if res.ok:
            gif = animation_gif(doc, fps=fps)
            parts.append(
                f"<figure>{_img(gif, 'image/gif', f'{name} animation')}"
                f"<figcaption>The motion in real time ({fps:g} frames/s).</figcaption>"
                "</figure>"
            )
    parts.append(
        "<h2>Resolved scenario</h2><pre>"
        + html.escape(scenario_to_toml(sc))
        + "</pre></body></html>"
    )
    return "\n".join(parts)
