"""Figures that compare strategies: ṡ(s), ṡ(t), the common MVCs and the peak torque
use on common axes, and the time against the internal-force limit."""

from __future__ import annotations

import math
from typing import Any

import matplotlib

matplotlib.use("Agg")  # no display: figures are files

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402

from .plot_style import STRATEGY_STYLES, _area, _joint_names, _names, _sstyle, _top  # noqa: E402

__all__ = ["compare_figures", "fig_tradeoff", "scenario_tradeoff", "tradeoff_with_own"]


def compare_figures(docs: dict[str, dict[str, Any]]) -> dict[str, Figure]:
    """Strategies on common axes: ṡ(s), ṡ(t), the common MVCs, and peak torque use.

    ``docs`` maps strategy name → result document (the same scenario and grid).
    Infeasible plans appear only in the MVC figure (they have no profile).
    """
    ok = {n: d for n, d in docs.items() if d["status"] == "ok"}
    scen = next(iter(docs.values()))["scenario"] if docs else "?"
    return {
        "compare_sdot_s": _sdot_s(ok, scen),
        "compare_sdot_t": _sdot_t(ok),
        "compare_mvc": _mvcs(docs),
        "compare_torque_use": _torque_use(ok),
    }


def _T(d: dict[str, Any]) -> str:
    return f"T = {d['traversal_time']:.4f} s"


def _sdot_s(ok: dict[str, dict[str, Any]], scen: str) -> Figure:
    fig, ax = plt.subplots(figsize=(8, 4.6), layout="constrained")
    for k, (n, d) in enumerate(ok.items()):
        c, ls = _sstyle(n, k)
        ax.plot(d["s"], d["sdot"], color=c, ls=ls, lw=2.2, label=f"{n} ({_T(d)})")
    ax.set_xlabel("path parameter s [-]")
    ax.set_ylabel("path velocity ṡ [1/s]")
    ax.set_title(f"Time-optimal ṡ(s) of each strategy — scenario {scen!r}")
    ax.set_xlim(0, 1)
    ax.set_ylim(bottom=0)
    ax.grid(alpha=0.3)
    # beside the axes, not over them: a profile that rises at once (`panda-pair` reaches
    # its MVC by s = 0.02) peaks in the upper left corner
    fig.legend(fontsize=8, ncol=max(len(ok), 1), loc="outside lower center")
    return fig


def _sdot_t(ok: dict[str, dict[str, Any]]) -> Figure:
    fig, ax = plt.subplots(figsize=(8, 4.6), layout="constrained")
    for k, (n, d) in enumerate(ok.items()):
        c, ls = _sstyle(n, k)
        ax.plot(d["t"], d["sdot"], color=c, ls=ls, lw=2.2, label=f"{n} ({_T(d)})")
        ax.plot([d["t"][-1]], [0], "o", color=c, ms=6, clip_on=False, zorder=4)
    ax.set_xlabel("time t [s]")
    ax.set_ylabel("path velocity ṡ [1/s]")
    ax.set_title("ṡ(t): the area under each curve is the whole path (s = 1); dots mark T")
    ax.set_ylim(bottom=0)
    ax.set_xlim(left=0)
    ax.grid(alpha=0.3)
    fig.legend(fontsize=8, ncol=max(len(ok), 1), loc="outside lower center")
    return fig


def _mvcs(docs: dict[str, dict[str, Any]]) -> Figure:
    """Each strategy's common MVC (thick, light) with its own ṡ(s) over it (thin, same
    colour): the area tells how much room a strategy has, ṡ/MVC how much it uses."""
    fig, ax = plt.subplots(figsize=(8, 5.0), layout="constrained")
    for k, (n, d) in enumerate(docs.items()):
        c, ls = _sstyle(n, k)
        mvc = np.asarray(d["mvc"]["common"], dtype=float)
        ax.plot(
            d["s"],
            mvc,
            color=c,
            ls=ls,
            lw=3.0,
            alpha=0.45,
            label=f"{n} common MVC (area {_area(d):.3f} 1/s)",
        )
        if d["status"] == "ok":
            sdot = np.asarray(d["sdot"], dtype=float)
            use = np.divide(sdot, mvc, out=np.zeros_like(mvc), where=mvc > 0).max()
            ax.plot(
                d["s"], sdot, color=c, lw=1.6, label=f"{n} ṡ(s): peak ṡ/MVC {100 * use:.0f} %"
            )
    ax.set_xlabel("path parameter s [-]")
    ax.set_ylabel("ṡ_max (thick) and ṡ (thin) [1/s]")
    ax.set_title(
        "Common MVC of each strategy and its profile (MVC area = ∫ ṡ_max ds):\n"
        "a larger MVC helps only where the profile reaches it",
        fontsize=10,
    )
    ax.set_xlim(0, 1)
    ax.set_ylim(0, max((_top(d, [d["mvc"]["common"]]) for d in docs.values()), default=1.0))
    ax.grid(alpha=0.3)
    fig.legend(fontsize=8, ncol=2, loc="outside lower center")
    return fig


def _torque_use(ok: dict[str, dict[str, Any]]) -> Figure:
    """One bar per strategy and joint: its peak |τ| over its limit."""
    fig, ax = plt.subplots(figsize=(8, 4.6), layout="constrained")
    first = next(iter(ok.values())) if ok else None
    jn = _joint_names(first) if first is not None else {}
    joints = [
        (r, j) for r in (_names(first) if first is not None else []) for j in range(len(jn[r]))
    ]
    width = 0.8 / max(len(ok), 1)
    for k, (n, d) in enumerate(ok.items()):
        c, _ = _sstyle(n, k)
        use = [
            100
            * float(np.max(np.abs(np.asarray(d["torques"][r])[:, j])))
            / float(d["torque_limits"][r][j])
            for r, j in joints
        ]
        x = np.arange(len(joints)) + (k - (len(ok) - 1) / 2) * width
        ax.bar(x, use, width=width * 0.92, color=c, label=n, edgecolor="white")
    ax.axhline(100, color="black", ls="--", lw=1, label="limit")
    ax.set_xticks(
        range(len(joints)),
        [f"{r}\n{jn[r][j]}" for r, j in joints],
        rotation=90 if len(joints) > 9 else 0,
        fontsize=8 if len(joints) > 9 else None,
    )
    ax.set_xlabel("joint [-]")
    ax.set_ylabel("peak |τ| / limit [%]")
    ax.set_ylim(0, 118)
    ax.set_title("Peak joint-torque use of each strategy (100 % = at the limit)")
    ax.grid(alpha=0.3, axis="y")
    fig.legend(fontsize=8, ncol=len(ok) + 1, loc="outside lower center")
    return fig


def fig_tradeoff(
    points: list[Any],
    references: dict[str, float | None],
    moment_limit: float = float("inf"),
    scenario_limit: float = float("inf"),
    own: Any = None,
    force_names: str = "|fx|, |fy|",
) -> Figure:
    """``T_optimal`` against the internal-force limit, with the other strategies' T.

    ``points`` are :class:`~colift.analysis.TradeoffPoint`; the unlimited one is drawn
    at the internal force it actually uses. ``references``: strategy → T. With a finite
    ``scenario_limit`` (the scenario's own ``internal_force``) that limit is drawn, what
    exceeds it is grey, and ``own`` (the plan at that limit) is marked. The right axis
    is the speed-up against ``none``; the y axis spans at least 10 % of the largest T,
    so that a 1 % gain looks like one.
    """
    fig, ax = plt.subplots(figsize=(8.6, 5.0), layout="constrained")
    t_none = references.get("none")
    fin = [p for p in points if math.isfinite(p.internal_force) and p.traversal_time]
    inside = [p for p in fin if p.internal_force <= scenario_limit * (1 + 1e-12)]
    beyond = [p for p in fin if p.internal_force > scenario_limit * (1 + 1e-12)]
    color = STRATEGY_STYLES["optimal"][0]
    ax.plot(
        [p.internal_force for p in inside],
        [p.traversal_time for p in inside],
        "o-",
        color=color,
        lw=2,
        label="optimal, internal_force limit",
    )
    if beyond:
        edge = inside[-1:] + beyond
        ax.plot(
            [p.internal_force for p in edge],
            [p.traversal_time for p in edge],
            "o-",
            color=GREY,
            lw=1.5,
            label=f"optimal, limit above the scenario's {scenario_limit:g} N (not allowed)",
        )
    xmax = max([p.internal_force for p in fin] + [1.0])
    times = [p.traversal_time for p in fin]
    xmax = _marks(ax, points, scenario_limit, own, t_none, xmax, times)
    for k, (name, T) in enumerate(references.items()):
        if T:
            c, ls = _sstyle(name, k)
            ax.axhline(T, color=c, ls=ls, lw=1.6, label=f"{name}: {T:.4f} s")
            times.append(T)
    _tradeoff_axes(ax, times, t_none, xmax)
    ax.set_xlabel(f"internal_force limit [N] ({force_names} of each robot's internal wrench)")
    mom = (
        "internal moments stay free (internal_moment not limited), even at 0 N"
        if not math.isfinite(moment_limit)
        else f"internal moments limited to {moment_limit:g} N·m"
    )
    ax.set_title(
        f"How hard may the grippers squeeze? Time against internal-force limit\n{mom}", fontsize=10
    )
    fig.legend(fontsize=8, ncol=2, loc="outside lower center")
    return fig


def _marks(
    ax: Any,
    points: list[Any],
    scenario_limit: float,
    own: Any,
    t_none: float | None,
    xmax: float,
    times: list[float],
) -> float:
    """The unlimited optimum (a star, grey where the scenario sets a limit), the
    scenario's limit and its own plan; extends ``times``, returns the x extent."""
    unl = [p for p in points if not math.isfinite(p.internal_force) and p.traversal_time]
    if unl:
        p = unl[0]
        over = math.isfinite(scenario_limit)
        ax.plot(
            [p.peak_internal_force],
            [p.traversal_time],
            "*",
            ms=15,
            color=GREY if over else "#111111",
            ls="none",
            label=f"optimal, no limit{' (not allowed here)' if over else ''}: "
            f"{p.traversal_time:.4f} s{_speedup(t_none, p.traversal_time)}, "
            f"uses {p.peak_internal_force:.0f} N",
        )
        xmax = max(xmax, p.peak_internal_force)
        times.append(p.traversal_time)
    if math.isfinite(scenario_limit):
        ax.axvline(scenario_limit, color="#111111", lw=1.0, ls=":", zorder=0)
    if own is not None and own.traversal_time:
        ax.plot(
            [scenario_limit],
            [own.traversal_time],
            "D",
            ms=10,
            mfc="white",
            mec="#111111",
            mew=2,
            ls="none",
            zorder=5,
            label=f"the scenario's own plan: {own.traversal_time:.4f} s at "
            f"{scenario_limit:g} N{_speedup(t_none, own.traversal_time)}",
        )
        times.append(own.traversal_time)
    return xmax


#: what exceeds the scenario's own limit
GREY = "#aaaaaa"


def _speedup(t_none: float | None, T: float | None) -> str:
    return f" ({t_none / T:.3f}× none)" if (t_none and T) else ""


def _tradeoff_axes(ax: Any, times: list[float], t_none: float | None, xmax: float) -> None:
    """x from 0 to the largest force; y spanning at least 10 % of the largest T; the
    speed-up against none on the right."""
    ax.set_xlim(-0.03 * xmax, 1.06 * xmax)
    if times:
        hi, lo = max(times), min(times)
        bottom = min(lo, 0.9 * hi)
        pad = 0.03 * (hi - bottom)
        ax.set_ylim(bottom - pad, hi + pad)
    ax.set_ylabel("traversal time T [s]")
    ax.grid(alpha=0.3)
    if t_none:
        def ratio(v: Any) -> Any:  # its own inverse; never a division by zero
            return t_none / np.clip(v, 1e-12, None)

        sec = ax.secondary_yaxis("right", functions=(ratio, ratio))
        sec.set_ylabel("speed-up against none [×]")


def scenario_tradeoff(sc: Any, points: list[Any], references: dict[str, float | None]) -> Figure:
    """:func:`fig_tradeoff` of the points of :func:`~colift.planning.analysis.tradeoff`
    on scenario ``sc``: its own internal-force and moment limits, its plan at its own
    limit (among ``points``, if there), its wrench's force components."""
    lim = sc.limits
    mine = [p for p in points if math.isfinite(p.internal_force)]
    own = next((p for p in mine if p.internal_force == lim.internal_force), None)
    ix = sc.index
    names = ", ".join(f"|{ix.components[c]}|" for c in ix.force_components)
    return fig_tradeoff(points, references, lim.internal_moment, lim.internal_force, own, names)


def tradeoff_with_own(limits: Any, own_limit: float) -> tuple[float, ...]:
    """``limits`` with the scenario's own finite limit added, in increasing order (the
    infinite one last)."""
    finite = {float(v) for v in limits if math.isfinite(v)}
    if math.isfinite(own_limit):
        finite.add(float(own_limit))
    unlimited = [math.inf] if any(not math.isfinite(v) for v in limits) else []
    return (*sorted(finite), *unlimited)
