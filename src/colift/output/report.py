"""One self-contained HTML page: scenario, comparison, figures, animations, trade-off."""

from __future__ import annotations

import base64
import html
import logging
import math
import time
from typing import Any

import numpy as np

from ..planning.analysis import compare, fmt_limit, mvc_area, tradeoff
from ..planning.resources import check_memory
from ..results.document import result_to_dict
from ..scenario import Scenario, scenario_to_toml
from ..strategies import applicable_strategies
from .animate import DEFAULT_FPS, animation_gif
from .plot import compare_figures, figure_bytes, figures_for
from .plot_compare import scenario_tradeoff, tradeoff_with_own

log = logging.getLogger(__name__)

__all__ = ["build_report"]

TRADEOFF_LIMITS = (0.0, 25.0, 50.0, 100.0, 200.0, math.inf)

#: figures with a grid of panels: on a narrow screen they keep a readable width and
#: scroll sideways inside their own box (the page itself never scrolls sideways)
WIDE = {"torques", "wrenches", "fuzzy_rules", "fuzzy_rules_vertical", "mvc", "admissible"}

CSS = """
*{box-sizing:border-box}
body{font-family:system-ui,-apple-system,'Segoe UI',sans-serif;max-width:1180px;margin:2em auto;
padding:0 1em;color:#222;line-height:1.45;overflow-wrap:anywhere}
h1{margin-bottom:.2em} h2{border-bottom:2px solid #ddd;padding-bottom:.2em;margin-top:2em}
.scroll{overflow-x:auto;max-width:100%}
table{border-collapse:collapse;margin:1em 0;font-size:.95em}
th,td{border:1px solid #ccc;padding:.3em .7em;text-align:right;overflow-wrap:normal}
th{background:#f3f3f3} td:first-child,th:first-child{text-align:left}
img{max-width:100%;height:auto;border:1px solid #eee;margin:.5em 0}
.note{background:#fff8e1;border-left:4px solid #f0b400;padding:.6em 1em;margin:1em 0}
.bad{background:#fdecea;border-left-color:#d62728}
.good{background:#e8f5e9;border-left-color:#2ca02c}
pre{background:#f7f7f7;padding:1em;overflow-x:auto;font-size:.85em;overflow-wrap:normal}
figure{margin:1em 0} figcaption{color:#555;font-size:.9em}
.fig{overflow-x:auto;max-width:100%}
dl.defs dt{font-weight:600;margin-top:.4em} dl.defs dd{margin-left:1.2em}
nav.toc ul{columns:2;padding-left:1.2em}
@media (max-width:1000px){table{font-size:.8em} th,td{padding:.25em .35em}}
@media (max-width:640px){
body{margin:1em auto;font-size:15px} nav.toc ul{columns:1}
.fig.wide img{width:720px;max-width:none}
}
"""


def _img(data: bytes, mime: str, alt: str) -> str:
    b64 = base64.b64encode(data).decode("ascii")
    return f'<img src="data:{mime};base64,{b64}" alt="{html.escape(alt)}">'


def _png(fig: Any) -> bytes:
    import matplotlib.pyplot as plt

    data = figure_bytes(fig, "png")
    plt.close(fig)
    return data


def tradeoff_limits(peak: float) -> tuple[float, ...]:
    """The report's internal-force limits: the defaults, then every 100 N up to the
    internal force the unlimited optimum uses (so the curve reaches it), then inf."""
    top = 100.0 * math.ceil(max(peak, 0.0) / 100.0)
    extra = tuple(float(v) for v in np.arange(300.0, top + 1.0, 100.0))
    return (*TRADEOFF_LIMITS[:-1], *extra, math.inf)


def _tradeoff(sc: Scenario, refs: dict[str, float | None]) -> tuple[bytes, list[Any]]:
    """The trade-off figure and points: the default limits, the scenario's own one, every
    100 N up to what the unlimited optimum uses, and no limit."""
    unlimited = tradeoff(sc, [math.inf])[0]
    limits = tradeoff_with_own(
        tradeoff_limits(unlimited.peak_internal_force)[:-1], sc.limits.internal_force
    )
    pts = tradeoff(sc, limits) + [unlimited]
    return _png(scenario_tradeoff(sc, pts, refs)), pts


def _figure(data: bytes, mime: str, alt: str, caption: str, wide: bool = False) -> str:
    cls = "fig wide" if wide else "fig"
    return (
        f"<figure><div class='{cls}'>{_img(data, mime, alt)}</div>"
        f"<figcaption>{html.escape(caption)}</figcaption></figure>"
    )


def _caption(stem: str, name: str, doc: dict[str, Any], res: Any) -> str:
    """Each figure's caption for this strategy (what is drawn, not what might be)."""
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
                " The thin solid robot curves hold the internal wrench η fixed to the one "
                "the plan uses at each s; they are not bounds of the common MVC, which "
                "chooses η anew at every ṡ and so lies above them."
            )
        return text
    if stem == "phase":
        return (
            f"Phase plane of {name}: the MVCs, the time-optimal ṡ(s) and its switching "
            "points (every curve in the legend lies inside the axes)."
        )
    if stem == "admissible":
        return (
            f"What bounds {name}: the TOPP-RA controllable sets K(s) (top) and the planned "
            "s̈ inside the admissible range at the planned ṡ (bottom). Where the planned "
            "s̈ runs along an edge of the band, acceleration — not the MVC — limits the "
            "motion."
        )
    if stem == "torques":
        text = f"Joint torques of {name} against time, limits dashed; binding joints in bold."
        if steps:
            text += " Pink dashed lines mark steps between neighbouring grid points."
        return text
    if stem == "wrenches":
        text = (
            f"Grasp wrenches of {name} and their internal parts against s (one colour "
            "and line style per robot, so coincident curves all show)."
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


def _mujoco(doc: dict[str, Any]) -> tuple[str, str]:
    """(verdict word, detail) of a feed-forward MuJoCo replay of one plan."""
    if doc["status"] != "ok":
        return "not run", "no feasible plan to replay"
    try:
        from .simulate import simulate

        sim = simulate(doc)
    except Exception as exc:  # noqa: BLE001 - e.g. MuJoCo missing: say so, keep the page
        return "not run", f"{type(exc).__name__}: {exc}"
    f = sim.final_state
    failed = [k for k, c in sim.checks.items() if c["limit"] is not None and not c["ok"]]
    detail = (
        f"final position error {f['position_error_mm']:.3f} mm, angle error "
        f"{f['angle_error_deg']:.4f}°, weld residual {f['weld_residual_mm']:.4f} mm"
        + (f"; failed: {', '.join(failed)}" if failed else "")
    )
    return ("PASS" if sim.passed else "FAIL"), detail


def _scenario_table(sc: Scenario) -> str:
    """The scenario as a table: the kind's rows (panel, path, grid, gravity, robots),
    then the limits set."""
    rows = sc.kind.scenario_rows(sc, sc.grid_points)
    lim = [f"{k} {fmt_limit(v)}" for k, v in sc.limits.as_dict().items() if math.isfinite(v)]
    rows.append(("limits", ", ".join(lim) or "none"))
    body = "".join(
        f"<tr><td>{html.escape(a)}</td><td style='text-align:left'>{html.escape(b)}</td></tr>"
        for a, b in rows
    )
    return f"<table>{body}</table>"


DEFINITIONS = (
    ("T", "traversal time of the time-optimal rest-to-rest motion [s]."),
    ("speed-up", "T of none divided by T of the strategy (above 1: faster than none)."),
    (
        "MVC area",
        "∫₀¹ ṡ_max(s) ds of the common maximum velocity curve, by the trapezoid rule "
        "[1/s]; larger means more room for speed, but the motion may be bounded by s̈ "
        "long before the MVC (see peak ṡ/MVC).",
    ),
    (
        "mean |e|",
        "the mean over s of |ṡ₁max − ṡ₂max|, the gap between the two robots' own MVCs "
        "[1/s] (the quantity the fuzzy rules drive towards zero). For optimal the robots' "
        "MVCs hold η fixed to the plan's, so this gap says little there.",
    ),
    ("peak ṡ/MVC", "max over s of ṡ / common MVC [%]; below 100 the MVC never binds."),
    (
        "peak internal force / moment",
        "max |fx|, |fy| (and |n|) of the robots' internal wrenches along the plan.",
    ),
    ("peak torque use", "max over joints and s of |τ| / limit [%]."),
    ("MuJoCo", "feed-forward replay of the planned torques in MuJoCo (colift simulate)."),
)


def build_report(sc: Scenario, fps: float = DEFAULT_FPS) -> str:
    """The HTML text of the report for ``sc`` (every strategy, every figure)."""
    t0 = time.perf_counter()
    check_memory(sc, applicable_strategies(len(sc.robots)), together=True)
    rows, results = compare(sc)
    docs = {name: result_to_dict(res) for name, res in results.items()}
    log.info("report: %d strategies planned, %.1f s", len(results), time.perf_counter() - t0)
    verdicts = {name: _mujoco(doc) for name, doc in docs.items()}
    log.info("report: MuJoCo replays done, %.1f s", time.perf_counter() - t0)
    refs = {n: r.traversal_time for n, r in results.items() if n != "optimal"}
    tpng, pts = _tradeoff(sc, refs)
    log.info("report: trade-off done, %.1f s", time.perf_counter() - t0)
    parts = [
        _head(sc),
        _summary(rows, verdicts),
        _contents(list(results)),
        "<section id='scenario'><h2>Scenario</h2><div class='scroll'>"
        + _scenario_table(sc)
        + "</div></section>",
        *_strategies(rows, verdicts, len(sc.payloads) > 1),
        _overlays(docs),
        _tradeoff_section(sc, tpng, pts),
    ]
    for name, res in results.items():
        parts += _strategy_section(name, res, docs[name], verdicts[name], fps)
        log.info("report: figures and animation of %s, %.1f s", name, time.perf_counter() - t0)
    parts.append(
        "<section id='resolved'><h2>Resolved scenario</h2><pre>"
        + html.escape(scenario_to_toml(sc))
        + "</pre></section></body></html>"
    )
    return "\n".join(parts)


def _head(sc: Scenario) -> str:
    return (
        "<!DOCTYPE html><html lang='en'><head><meta charset='utf-8'>"
        "<meta name='viewport' content='width=device-width, initial-scale=1'>"
        f"<title>colift report — {html.escape(sc.name)}</title><style>{CSS}</style>"
        f"</head><body><h1>colift report: scenario {html.escape(sc.name)}</h1>"
    )


def _summary(rows: list[Any], verdicts: dict[str, tuple[str, str]]) -> str:
    """The fastest strategy, then each one's T, MuJoCo verdict and warnings."""
    ok = [r for r in rows if r.status == "ok" and r.traversal_time]
    items = []
    if ok:
        best = min(ok, key=lambda r: r.traversal_time or math.inf)
        items.append(
            f"Fastest: <b>{html.escape(best.strategy)}</b>, T = {best.traversal_time:.4f} s"
            + (f" ({best.speedup:.3f}× none)" if best.speedup else "")
            + "."
        )
    for r in rows:
        v, _ = verdicts[r.strategy]
        T = f"T = {r.traversal_time:.4f} s" if r.traversal_time else f"{r.status}"
        nw = len(r.warnings)
        items.append(
            f"<b>{html.escape(r.strategy)}</b>: {T}; MuJoCo replay <b>{v}</b>"
            + (f"; {nw} warning{'s' * (nw > 1)}" if nw else "")
            + "."
        )
    return (
        "<section id='summary'><h2>Summary</h2><ul>"
        + "".join(f"<li>{i}</li>" for i in items)
        + "</ul></section>"
    )


def _contents(strategies: list[str]) -> str:
    sections = [
        ("summary", "Summary"),
        ("scenario", "Scenario"),
        ("strategies", "Strategies compared"),
        ("overlays", "Strategies on one axes"),
        ("tradeoff", "Trade-off: time against internal-force limit"),
    ]
    sections += [(f"strategy-{n}", f"Strategy {n}") for n in strategies]
    sections.append(("resolved", "Resolved scenario"))
    return (
        "<nav class='toc'><h2>Contents</h2><ul>"
        + "".join(f"<li><a href='#{i}'>{html.escape(tt)}</a></li>" for i, tt in sections)
        + "</ul></nav>"
    )


#: the columns a scenario with a payload set adds after T (issue 19)
ROBUST_DEFINITIONS = (
    (
        "T nominal",
        "T of the same strategy for the nominal panel alone [s]; T itself holds every "
        "payload of the scenario's set.",
    ),
    ("robust cost", "T / T nominal − 1 [%]: what holding every payload costs."),
)


def _nominal_cells(r: Any) -> str:
    """A payload set's ``T nominal`` and ``robust cost`` cells of one row."""
    tn = f"{r.t_nominal:.4f}" if r.t_nominal is not None else "–"
    cost = f"{r.robust_cost:+.1f}" if r.robust_cost is not None else "–"
    return f"<td>{tn}</td><td>{cost}</td>"


def _strategies(
    rows: list[Any], verdicts: dict[str, tuple[str, str]], robust: bool = False
) -> list[str]:
    """The comparison table, its definitions, and a note per slow or failed strategy;
    with a payload set (``robust``) each row's nominal T and robust cost follow its T."""
    extra = "<th>T nominal [s]</th><th>robust cost [%]</th>" if robust else ""
    head = (
        f"<tr><th>strategy</th><th>status</th><th>T [s]</th>{extra}<th>speed-up</th>"
        "<th>MVC area [1/s]</th><th>mean |e| [1/s]</th><th>peak ṡ/MVC [%]</th>"
        "<th>peak internal force [N]</th>"
        "<th>peak internal moment [N·m]</th><th>peak torque use [%]</th>"
        "<th>MuJoCo</th><th>compute [ms]</th></tr>"
    )
    body = ""
    for r in rows:
        T = f"{r.traversal_time:.4f}" if r.traversal_time else "–"
        sp = f"{r.speedup:.3f}×" if r.speedup else "–"
        body += (
            f"<tr><td>{r.strategy}</td><td>{r.status}</td><td>{T}</td>"
            f"{_nominal_cells(r) if robust else ''}<td>{sp}</td>"
            f"<td>{r.mvc_area:.3f}</td><td>{r.mean_abs_e:.3f}</td>"
            + "".join(
                f"<td>{'–' if v is None else f'{v:.1f}'}</td>"
                for v in (
                    r.peak_mvc_use,
                    r.peak_internal_force,
                    r.peak_internal_moment,
                    r.peak_torque_use,
                )
            )
            + f"<td>{verdicts[r.strategy][0]}</td>"
            f"<td>{r.compute_time * 1e3:.1f}</td></tr>"
        )
    terms = DEFINITIONS[:1] + (ROBUST_DEFINITIONS if robust else ()) + DEFINITIONS[1:]
    defs = "".join(f"<dt>{html.escape(a)}</dt><dd>{html.escape(b)}</dd>" for a, b in terms)
    parts = [
        "<section id='strategies'><h2>Strategies compared</h2><div class='scroll'>"
        "<table id='strategies-table'>"
        + head
        + body
        + "</table></div><dl class='defs'>"
        + defs
        + "</dl>"
    ]
    for r in rows:
        if r.comparison == "slower":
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
    parts.append("</section>")
    return parts


#: the captions of :func:`~colift.output.plot.compare_figures`, in its order
OVERLAY_CAPTIONS = (
    "ṡ(s) of every strategy on one axes.",
    "ṡ(t) of every strategy: each curve ends at its own traversal time T.",
    "The common MVC of every strategy (what each strategy lets both robots reach).",
    "Peak |τ|/limit of every joint, one bar per strategy.",
)


def _overlays(docs: dict[str, dict[str, Any]]) -> str:
    over = "".join(
        _figure(_png(fig), "image/png", f"comparison {stem}", cap)
        for (stem, fig), cap in zip(compare_figures(docs).items(), OVERLAY_CAPTIONS, strict=True)
    )
    return f"<section id='overlays'><h2>Strategies on one axes</h2>{over}</section>"


def _tradeoff_section(sc: Scenario, tpng: bytes, pts: list[Any]) -> str:
    tbody = "".join(
        f"<tr><td>{fmt_limit(p.internal_force)}</td><td>{p.status}</td>"
        + (f"<td>{p.traversal_time:.4f}</td>" if p.traversal_time else "<td>–</td>")
        + f"<td>{p.peak_internal_force:.1f}</td><td>{p.peak_internal_moment:.1f}</td></tr>"
        for p in pts
    )
    mom = (
        "Only |fx| and |fy| of the internal wrench are limited: the internal moments stay "
        "free (internal_moment is not limited), so even at 0 N the robots still squeeze "
        "the panel through moments."
        if not math.isfinite(sc.limits.internal_moment)
        else f"Internal moments are limited to {sc.limits.internal_moment:g} N·m throughout."
    )
    return (
        "<section id='tradeoff'><h2>Trade-off: traversal time against internal-force limit</h2>"
        + _figure(
            tpng,
            "image/png",
            "trade-off curve",
            "T of optimal under each internal_force limit, with none and fuzzy as "
            "reference lines; the star is the unlimited optimum at the force it uses.",
        )
        + f"<p>{html.escape(mom)}</p>"
        + "<div class='scroll'><table><tr><th>internal_force [N]</th><th>status</th>"
        "<th>T [s]</th><th>peak internal force [N]</th><th>peak internal moment [N·m]</th></tr>"
        + tbody
        + "</table></div></section>"
    )


def _strategy_section(
    name: str, res: Any, doc: dict[str, Any], verdict: tuple[str, str], fps: float
) -> list[str]:
    """One strategy: its MuJoCo verdict, warnings, fuzzy note, figures and animation."""
    parts = [f"<section id='strategy-{html.escape(name)}'><h2>Strategy {html.escape(name)}</h2>"]
    v, detail = verdict
    cls = "good" if v == "PASS" else "bad"
    parts.append(
        f"<div class='note {cls}'>MuJoCo feed-forward replay: <b>{v}</b> "
        f"({html.escape(detail)}).</div>"
    )
    for w in res.warnings:
        parts.append(f"<div class='note'>Warning: {html.escape(w)}</div>")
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
        parts.append(
            _figure(
                _png(fig),
                "image/png",
                f"{name} {stem}",
                _caption(stem, name, doc, res),
                wide=stem in WIDE,
            )
        )
    if res.ok:
        gif = animation_gif(doc, fps=fps)
        parts.append(
            _figure(
                gif,
                "image/gif",
                f"{name} animation",
                f"The motion of {name} in real time ({fps:g} frames/s); the clock "
                "stops at T while the final pose is held.",
            )
        )
    parts.append("</section>")
    return parts
