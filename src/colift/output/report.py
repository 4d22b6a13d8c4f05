"""One self-contained HTML page: scenario, comparison, figures, animations, trade-off."""

from __future__ import annotations

import html
import logging
import math
import time
from typing import Any

import numpy as np

from ..planning.analysis import TIME_RTOL, compare, fmt_limit, tradeoff
from ..planning.resources import check_memory
from ..results.document import result_to_dict
from ..scenario import Scenario, scenario_to_toml
from ..strategies import applicable_strategies, strategy_names
from .animate import DEFAULT_FPS, cell_picture
from .findings import finding
from .plot import compare_figures
from .plot_compare import scenario_tradeoff, tradeoff_with_own
from .report_html import CSS, figure_html, img_html, strategy_tabs
from .report_strategy import replay, strategy_section
from .report_view import view_section

log = logging.getLogger(__name__)

__all__ = ["build_report"]

TRADEOFF_LIMITS = (0.0, 25.0, 50.0, 100.0, 200.0, math.inf)

def tradeoff_limits(peak: float) -> tuple[float, ...]:
    """The report's internal-force limits: the defaults, then every 100 N up to the
    internal force the unlimited optimum uses (so the curve reaches it), then inf."""
    top = 100.0 * math.ceil(max(peak, 0.0) / 100.0)
    extra = tuple(float(v) for v in np.arange(300.0, top + 1.0, 100.0))
    return (*TRADEOFF_LIMITS[:-1], *extra, math.inf)


def _tradeoff(sc: Scenario, refs: dict[str, float | None]) -> tuple[Any, list[Any]]:
    """The trade-off figure and points: the default limits, the scenario's own one, every
    100 N up to what the unlimited optimum uses, and no limit."""
    unlimited = tradeoff(sc, [math.inf])[0]
    limits = tradeoff_with_own(
        tradeoff_limits(unlimited.peak_internal_force)[:-1], sc.limits.internal_force
    )
    pts = tradeoff(sc, limits) + [unlimited]
    return scenario_tradeoff(sc, pts, refs), pts


#: the unit of each ``[limits]`` field
LIMIT_UNITS = {
    "internal_force": "N",
    "internal_moment": "N·m",
    "grasp_force": "N",
    "grasp_moment": "N·m",
}


def _scenario_table(sc: Scenario) -> str:
    """The scenario as a table: the kind's rows (panel, path, grid, gravity, robots),
    then the limits set, with their units."""
    rows = sc.kind.scenario_rows(sc, sc.grid_points)
    lim = [
        f"{k} {fmt_limit(v)} {LIMIT_UNITS.get(k, '')}".rstrip()
        for k, v in sc.limits.as_dict().items()
        if math.isfinite(v)
    ]
    rows.append(("limits", ", ".join(lim) or "none"))
    body = "".join(
        f"<tr><td>{html.escape(a)}</td><td style='text-align:left'>{html.escape(b)}</td></tr>"
        for a, b in rows
    )
    return f"<table>{body}</table>"


def definitions(sc: Scenario | None) -> tuple[tuple[str, str], ...]:
    """The terms of the strategies table, for this scenario's robots and wrench (without
    a scenario: two robots, the wrench ``fx, fy, n``)."""
    if sc is None:
        n, forces, moments = 2, "|fx|, |fy|", "|n|"
    else:
        ix = sc.index
        n = len(ix.names)
        forces = ", ".join(f"|{ix.components[c]}|" for c in ix.force_components)
        moments = ", ".join(f"|{ix.components[c]}|" for c in ix.moment_components)
    gap = (
        "|ṡ₁max − ṡ₂max|, the gap between the two robots' own MVCs"
        if n == 2
        else f"max − min over the {n} robots of their own MVCs (their spread)"
    )
    return (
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
            f"the mean over s of {gap} [1/s] (the quantity the fuzzy rules drive towards "
            "zero). For optimal the robots' MVCs hold η fixed to the plan's, so this "
            "gap says little there.",
        ),
        ("peak ṡ/MVC", "max over s of ṡ / common MVC [%]; below 100 the MVC never binds."),
        (
            "peak internal force / moment",
            f"max {forces} (and {moments}) of the {n} robots' internal wrenches along the "
            "plan [N, N·m].",
        ),
        ("peak torque use", "max over joints and s of |τ| / limit [%]."),
        (
            "peak velocity use",
            "max over joints and s of |q̇| / velocity limit [%]; – where no joint has a "
            "velocity limit.",
        ),
        (
            "MuJoCo",
            "feed-forward replay of the planned torques in MuJoCo (colift simulate): the "
            "verdict, the largest panel errors, saturated steps, internal-wrench deviation.",
        ),
    )


def build_report(sc: Scenario, fps: float = DEFAULT_FPS) -> str:
    """The HTML text of the report for ``sc`` (every strategy, every figure)."""
    t0 = time.perf_counter()
    check_memory(sc, applicable_strategies(len(sc.robots)), together=True)
    rows, results = compare(sc)
    docs = {name: result_to_dict(res) for name, res in results.items()}
    log.info("report: %d strategies planned, %.1f s", len(results), time.perf_counter() - t0)
    replays = {name: replay(doc) for name, doc in docs.items()}
    verdicts = {name: (r.verdict, r.detail) for name, r in replays.items()}
    log.info("report: MuJoCo replays done, %.1f s", time.perf_counter() - t0)
    refs = {n: r.traversal_time for n, r in results.items() if n != "optimal"}
    tfig, pts = _tradeoff(sc, refs)
    log.info("report: trade-off done, %.1f s", time.perf_counter() - t0)
    lines = {r.strategy: finding(docs[r.strategy], r.speedup) for r in rows}
    parts = [
        _head(sc),
        _cell(docs),
        _summary(rows, verdicts, lines),
        _contents(list(results)),
        "<section id='scenario'><h2>Scenario</h2><div class='scroll'>"
        + _scenario_table(sc)
        + "</div></section>",
        view_section(docs),
        *_strategies(rows, verdicts, len(sc.payloads) > 1, sc),
        _overlays(docs),
        _tradeoff_section(sc, tfig, pts, refs),
    ]
    sections = {}
    for name, res in results.items():
        sections[name] = strategy_section(name, res, docs[name], replays[name], fps, lines[name])
        log.info("report: figures and animation of %s, %.1f s", name, time.perf_counter() - t0)
    parts.append(strategy_tabs(sections))
    parts.append(
        "<section id='resolved'><h2>Resolved scenario</h2><pre>"
        + html.escape(scenario_to_toml(sc))
        + "</pre></section></body></html>"
    )
    return "\n".join(parts)


def _cell(docs: dict[str, dict[str, Any]]) -> str:
    """A still picture of the cell at the start and the end of the motion (of the first
    feasible plan), or nothing if no plan is feasible."""
    doc = next((d for d in docs.values() if d["status"] == "ok"), None)
    if doc is None:
        return ""
    data, size = cell_picture(doc)
    return (
        "<figure id='cell'><div class='fig'>"
        + img_html(data, "image/png", "the cell", size, min_scale=0.0)  # a picture: may shrink
        + "</div><figcaption>The cell: the robots holding the panel at the start (left) "
        "and at the end (right) of the path.</figcaption></figure>"
    )


def _head(sc: Scenario) -> str:
    return (
        "<!DOCTYPE html><html lang='en'><head><meta charset='utf-8'>"
        "<meta name='viewport' content='width=device-width, initial-scale=1'>"
        f"<title>colift report — {html.escape(sc.name)}</title><style>{CSS}</style>"
        f"</head><body><h1>colift report: scenario {html.escape(sc.name)}</h1>"
    )


def _summary(
    rows: list[Any], verdicts: dict[str, tuple[str, str]], lines: dict[str, str]
) -> str:
    """The fastest strategy, then each one's T, MuJoCo verdict, warnings and its
    findings line (:func:`~colift.output.findings.finding`)."""
    ok = [r for r in rows if r.status == "ok" and r.traversal_time]
    items = []
    if ok:
        best = min(ok, key=lambda r: r.traversal_time or math.inf)
        ties = [r.strategy for r in ok if r is not best and _equal(r.traversal_time, best)]
        items.append(
            f"Fastest: <b>{html.escape(best.strategy)}</b>, T = {best.traversal_time:.4f} s"
            + (f" ({best.speedup:.3f}× none)" if best.speedup else "")
            + (f"; equal within {100 * TIME_RTOL:g} %: {', '.join(ties)}" if ties else "")
            + "."
        )
    for r in rows:
        v, _ = verdicts[r.strategy]
        T = f"T = {r.traversal_time:.4f} s" if r.traversal_time else f"{r.status}"
        nw = len(r.warnings)
        items.append(
            f"<b>{html.escape(r.strategy)}</b>: {T}; MuJoCo replay <b>{v}</b>"
            + (f"; {nw} warning{'s' * (nw > 1)}" if nw else "")
            + f". {html.escape(lines[r.strategy])}"
        )
    return (
        "<section id='summary'><h2>Summary</h2><ul>"
        + "".join(f"<li>{i}</li>" for i in items)
        + "</ul></section>"
    )


def _equal(T: float | None, best: Any) -> bool:
    return bool(T and best.traversal_time and abs(T / best.traversal_time - 1) <= TIME_RTOL)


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


def _table(rows: list[Any], verdicts: dict[str, tuple[str, str]], robust: bool) -> str:
    """The strategies table; with a payload set (``robust``) each row's nominal T and
    robust cost follow its T."""
    extra = "<th>T nominal [s]</th><th>robust cost [%]</th>" if robust else ""
    head = (
        f"<tr><th>strategy</th><th>status</th><th>T [s]</th>{extra}<th>speed-up</th>"
        "<th>MVC area [1/s]</th><th>mean |e| [1/s]</th><th>peak ṡ/MVC [%]</th>"
        "<th>peak internal force [N]</th>"
        "<th>peak internal moment [N·m]</th><th>peak torque use [%]</th>"
        "<th>peak velocity use [%]</th><th>MuJoCo</th><th>compute [ms]</th></tr>"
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
                    r.peak_velocity_use,
                )
            )
            + f"<td>{verdicts[r.strategy][0]}</td>"
            f"<td>{r.compute_time * 1e3:.1f}</td></tr>"
        )
    return f"<table id='strategies-table'>{head}{body}</table>"


def _strategies(
    rows: list[Any],
    verdicts: dict[str, tuple[str, str]],
    robust: bool = False,
    sc: Scenario | None = None,
) -> list[str]:
    """The comparison table, its definitions, a note per slower, equal, failed or
    (given the scenario ``sc``) skipped strategy."""
    terms = definitions(sc)
    terms = terms[:1] + (ROBUST_DEFINITIONS if robust else ()) + terms[1:]
    defs = "".join(f"<dt>{html.escape(a)}</dt><dd>{html.escape(b)}</dd>" for a, b in terms)
    parts = [
        "<section id='strategies'><h2>Strategies compared</h2><div class='scroll'>"
        + _table(rows, verdicts, robust)
        + "</div><dl class='defs'>"
        + defs
        + "</dl>"
    ]
    t_none = rows[0].traversal_time if rows else None
    for r in rows:
        if r.comparison == "slower":
            parts.append(
                f"<div class='note bad'>Strategy <b>{r.strategy}</b> is slower than "
                f"<b>none</b> on this scenario ({r.traversal_time:.6g} s against "
                f"{t_none:.6g} s, {100 * (r.traversal_time / t_none - 1):+.3f} %).</div>"
            )
        elif r.comparison == "equal" and r.strategy != "none":
            parts.append(
                f"<div class='note'>Strategy <b>{r.strategy}</b> takes as long as "
                f"<b>none</b>: equal within {100 * TIME_RTOL:g} % ({r.traversal_time:.6g} s "
                f"against {t_none:.6g} s).</div>"
            )
        if r.status != "ok":
            parts.append(
                f"<div class='note bad'>Strategy <b>{r.strategy}</b> failed: "
                f"{html.escape(r.message)}</div>"
            )
    ran = {r.strategy for r in rows}
    for name in (n for n in strategy_names() if sc is not None and n not in ran):
        why = (
            f"the paper's fuzzy rules compare robot 1's MVC with robot 2's; this scenario "
            f"has {len(sc.robots) if sc is not None else '?'} robots"
            if name == "fuzzy"
            else "it does not apply to this scenario"
        )
        parts.append(f"<div class='note'>Strategy <b>{name}</b> is not run: {why}.</div>")
    parts.append("</section>")
    return parts


#: the captions of :func:`~colift.output.plot.compare_figures`, in its order
OVERLAY_CAPTIONS = (
    "ṡ(s) of every strategy on one axes.",
    "ṡ(t) of every strategy: each curve ends at its own traversal time T.",
    "The common MVC of every strategy (thick) with its own ṡ(s) over it (thin): a larger "
    "MVC area helps only where a profile reaches its MVC (peak ṡ/MVC in the legend).",
    "Peak |τ|/limit of every joint, one bar per strategy.",
)


def _overlays(docs: dict[str, dict[str, Any]]) -> str:
    over = "".join(
        figure_html(fig, f"comparison {stem}", cap)
        for (stem, fig), cap in zip(compare_figures(docs).items(), OVERLAY_CAPTIONS, strict=True)
    )
    return f"<section id='overlays'><h2>Strategies on one axes</h2>{over}</section>"


def _tradeoff_section(
    sc: Scenario, tfig: Any, pts: list[Any], refs: dict[str, float | None]
) -> str:
    tbody = "".join(
        f"<tr><td>{fmt_limit(p.internal_force)}</td><td>{p.status}</td>"
        + (f"<td>{p.traversal_time:.4f}</td>" if p.traversal_time else "<td>–</td>")
        + f"<td>{p.peak_internal_force:.1f}</td><td>{p.peak_internal_moment:.1f}</td></tr>"
        for p in pts
    )
    ix = sc.index
    forces = " and ".join(f"|{ix.components[c]}|" for c in ix.force_components)
    mom = (
        f"Only {forces} of the internal wrench are limited: the internal moments stay "
        "free (internal_moment is not limited), so even at 0 N the robots still squeeze "
        "the panel through moments."
        if not math.isfinite(sc.limits.internal_moment)
        else f"Internal moments are limited to {sc.limits.internal_moment:g} N·m throughout."
    )
    others = [n for n, T in refs.items() if T]
    lim = sc.limits.internal_force
    own = (
        f" The scenario's own limit is {lim:g} N: its plan is the diamond, what exceeds "
        "the limit is grey (the unlimited star included)."
        if math.isfinite(lim)
        else ""
    )
    cap = (
        "T of optimal under each internal_force limit"
        + (
            f", with {' and '.join(others)} as reference line{'s' * (len(others) > 1)}"
            if others
            else ""
        )
        + "; the star is the unlimited optimum at the force it uses; the right axis is "
        "the speed-up against none." + own
    )
    return (
        "<section id='tradeoff'><h2>Trade-off: traversal time against internal-force limit</h2>"
        + figure_html(tfig, "trade-off curve", cap)
        + f"<p>{html.escape(mom)}</p>"
        + "<div class='scroll'><table><tr><th>internal_force [N]</th><th>status</th>"
        "<th>T [s]</th><th>peak internal force [N]</th><th>peak internal moment [N·m]</th></tr>"
        + tbody
        + "</table></div></section>"
    )
