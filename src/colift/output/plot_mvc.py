"""Figures of the velocity limits: the MVCs (the paper's Fig. 3 and 7), the phase
plane, and what bounds the motion (controllable sets, admissible s̈)."""

from __future__ import annotations

from typing import Any

import matplotlib

matplotlib.use("Agg")  # no display: figures are files

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402

from .plot_binding import draw_binding_map, label_edge, on_curve  # noqa: E402
from .plot_style import (  # noqa: E402
    COMMON_COLOR,
    ROBOT_WIDTHS,
    _eta_free,
    _halo,
    _names,
    _nan,
    _top,
    robot_color,
    robot_style,
)

__all__ = ["fig_admissible", "fig_mvc", "fig_phase"]


def _none_reference(doc: dict[str, Any]) -> dict[str, Any] | None:
    """MVCs of the ``none`` strategy for the same scenario (the paper's Fig. 3)."""
    if doc["strategy"] == "none":
        return None
    data = doc.get("strategy_data", {})
    if "mvc_before" in data:
        return data["mvc_before"]
    from ..planning.plan import plan
    from ..results.document import scenario_of

    sc = scenario_of(doc)
    if sc.grid_points != doc["grid"]:
        sc = sc.with_grid(int(doc["grid"]))
    ref = plan(sc, "none")
    return {
        "common": ref.mvc_common.tolist(),
        "robots": {k: v.tolist() for k, v in ref.mvc_robots.items()},
    }


def fig_mvc(doc: dict[str, Any]) -> Figure:
    """Per-robot and common MVCs (Fig. 3); for other strategies also ``none`` (Fig. 7).

    For ``optimal`` the common MVC chooses the internal wrench η anew at every ṡ; the
    per-robot curves hold η fixed to the plan's η(s), so they are *not* bounds of
    anything: they go to a panel of their own, grey, with what they mean.
    """
    s = np.asarray(doc["s"])
    free = _eta_free(doc)
    fig, axes = plt.subplots(
        2 if free else 1,
        1,
        figsize=(8, 9.0 if free else 5.8),
        sharex=True,
        layout="constrained",
        squeeze=False,
        height_ratios=(3, 2) if free else None,
    )
    ax = axes[0, 0]
    ref = _none_reference(doc)
    strat = doc["strategy"]
    common = np.asarray(doc["mvc"]["common"], dtype=float)
    who = "both robots" if len(_names(doc)) == 2 else "all robots"
    _halo(
        ax,
        s,
        common,
        f"common MVC ({strat}), η chosen anew at every ṡ ({who})"
        if free
        else f"common MVC ({strat}): {who} at once",
    )
    curves = [common]
    if ref is not None:
        ax.plot(
            s, ref["common"], color=COMMON_COLOR, lw=1.6, ls=(0, (2, 2)), label="common MVC (none)"
        )
        _change_bands(ax, s, np.asarray(ref["common"], dtype=float), common)
        curves += [ref["common"], *ref["robots"].values()]
    if not free:
        curves += list(doc["mvc"]["robots"].values())
    _robot_mvcs(ax, doc, ref, free)
    ax.set_ylabel("maximum velocity ṡ_max [1/s]")
    ax.set_title(f"Maximum velocity curves — scenario {doc['scenario']!r}, strategy {strat!r}")
    ax.set_xlim(0, 1)
    ax.set_ylim(0, _top(doc, curves))
    ax.grid(alpha=0.3)
    ax.set_xlabel("path parameter s [-]")
    if free:
        _frozen_panel(axes[1, 0], doc)
    fig.legend(fontsize=8, ncol=2, loc="outside lower center")
    return fig


def _change_bands(ax: Any, s: np.ndarray, ref: np.ndarray, common: np.ndarray) -> None:
    """The change of the common MVC against none: green where raised, red where
    lowered; a band that is empty is neither drawn nor listed."""
    for where, color, word in (
        (common > ref * (1 + 1e-9) + 1e-12, "#74c476", "raised"),
        (common < ref * (1 - 1e-9) - 1e-12, "#fb6a4a", "lowered"),
    ):
        if where.any():
            ax.fill_between(
                s,
                ref,
                common,
                where=where,
                interpolate=True,
                color=color,
                alpha=0.35,
                label=f"common MVC {word} against none",
                zorder=0,
            )


def _frozen_panel(ax: Any, doc: dict[str, Any]) -> None:
    """``optimal``'s robots alone with η frozen to the plan's η(s): grey, a diagnostic."""
    s = np.asarray(doc["s"])
    for i, name in enumerate(_names(doc)):
        ax.plot(
            s,
            doc["mvc"]["robots"][name],
            color="#777777",
            lw=1.2,
            ls=robot_style(i),
            label=f"{name} robot alone, η frozen (no bound)",
        )
    ax.set_title(
        "Diagnostic, not a limit: each robot's MVC with η frozen to the plan's η(s).\n"
        "The plan chooses η anew at every ṡ, so its ṡ(s) may run above these curves.",
        fontsize=9,
    )
    ax.set_ylabel("ṡ_max, η frozen [1/s]")
    ax.set_xlabel("path parameter s [-]")
    ax.set_ylim(0, _top(doc, list(doc["mvc"]["robots"].values())))
    ax.grid(alpha=0.3)


def _robot_mvcs(ax: Any, doc: dict[str, Any], ref: dict[str, Any] | None, free: bool) -> None:
    """Each robot's MVC (unless η is chosen anew at every ṡ: then they bound nothing),
    and its MVC under ``none`` dotted."""
    s = np.asarray(doc["s"])
    strat = doc["strategy"]
    for i, name in enumerate(_names(doc)):
        c = robot_color(i)
        if not free:
            ax.plot(
                s,
                doc["mvc"]["robots"][name],
                color=c,
                lw=ROBOT_WIDTHS[i % 4],
                ls=robot_style(i),
                label=f"{name} robot MVC ({strat})",
                zorder=2,
            )
        if ref is not None:
            ax.plot(
                s,
                ref["robots"][name],
                color=c,
                lw=1.0,
                ls=(0, (1, 1.5)),
                alpha=0.9,
                label=f"{name} robot MVC (none)",
            )


def fig_phase(doc: dict[str, Any]) -> Figure:
    """Phase plane: the common MVC labelled by the rows that make it where the plan
    runs on it, the time-optimal ṡ(s) and its switching points; below it the binding
    map (:func:`~colift.output.plot_binding.draw_binding_map`).

    The robots' own MVCs are drawn where they bound the plan (a fixed internal wrench:
    ``none``, ``fuzzy``); for ``optimal`` they hold η frozen to the plan's and bound
    nothing, so they are left to the MVC figure's diagnostic panel.
    """
    from ..results.binding import row_use

    s = np.asarray(doc["s"])
    free = _eta_free(doc)
    ok = doc["status"] == "ok"
    use = row_use(doc) if ok else None
    strips = int(use.binds.any(axis=0).sum()) if use is not None else 0
    fig, (ax, bx) = plt.subplots(
        2,
        1,
        figsize=(8, 5.6 + 0.16 * strips),
        sharex=True,
        layout="constrained",
        height_ratios=(4.2, 0.6 + 0.16 * max(strips, 1)),
    )
    common = np.asarray(doc["mvc"]["common"], dtype=float)
    _halo(ax, s, common, "common MVC (η chosen anew at every ṡ)" if free else "common MVC")
    if not free:
        for i, name in enumerate(_names(doc)):
            ax.plot(
                s,
                doc["mvc"]["robots"][name],
                color=robot_color(i),
                lw=ROBOT_WIDTHS[i % 4] * 0.6,
                ls=robot_style(i),
                label=f"{name} robot MVC",
                zorder=2,
            )
    sdot = np.asarray(doc["sdot"])
    ax.plot(s, sdot, color="#ff7f0e", lw=2.4, label="time-optimal ṡ(s)", zorder=3)
    _switches(ax, doc, s, sdot)
    T = doc.get("traversal_time")
    title = f"Phase plane — {doc['strategy']!r}"
    title += f", traversal time {T:.4f} s" if T else f" ({doc['status']})"
    ax.set_title(title)
    ax.set_xlabel("path parameter s [-]")
    ax.set_ylabel("path velocity ṡ [1/s]")
    robots = [] if free else list(doc["mvc"]["robots"].values())
    ax.set_ylim(0, 1.1 * _top(doc, [common, sdot, *robots]))
    ax.set_xlim(0, 1)
    if use is not None:  # after the limits: the labels stay inside them
        label_edge(ax, use, on_curve(sdot, common, common), common, COMMON_COLOR)
        draw_binding_map(bx, use)
    else:
        bx.set_visible(False)
    ax.grid(alpha=0.3)
    fig.legend(fontsize=8, ncol=3, loc="outside lower center")
    return fig


def _switches(ax: Any, doc: dict[str, Any], s: np.ndarray, sdot: np.ndarray) -> None:
    """The switching points of the profile, one marker per kind."""
    marks = {
        "accel_to_brake": ("v", "accelerate → brake"),
        "brake_to_accel": ("^", "brake → accelerate"),
        "mvc_touch": ("o", "touches the MVC"),
    }
    for kind, (m, label) in marks.items():
        pts = [p["s"] for p in doc["switching_points"] if p["kind"] == kind]
        if pts:
            ax.plot(
                pts,
                np.interp(pts, s, sdot),
                m,
                ms=9,
                color="#111111",
                ls="none",
                label=label,
                zorder=4,
            )


def fig_admissible(doc: dict[str, Any]) -> Figure | None:
    """What bounds the motion: the controllable sets and the admissible s̈ along the plan.

    Top: the phase plane with the TOPP-RA controllable set (the ṡ from which the end
    can still be reached at rest) shaded under the common MVC. Bottom: the planned s̈
    inside the admissible range [s̈_min, s̈_max] at the planned ṡ: where it sits on an
    edge, the motion is bounded by acceleration (not by the MVC).
    """
    if "controllable_sets" not in doc or "sddot_range" not in doc:
        return None  # an older result file
    s = np.asarray(doc["s"], dtype=float)
    sdot = np.asarray(doc["sdot"], dtype=float)
    lo = np.sqrt(np.clip(_nan(doc["controllable_sets"]["lo"]), 0, None))
    hi = np.sqrt(np.clip(_nan(doc["controllable_sets"]["hi"]), 0, None))
    umin = _nan(doc["sddot_range"]["min"])
    umax = _nan(doc["sddot_range"]["max"])
    u = np.append(np.asarray(doc["sddot"], dtype=float), doc.get("sddot_end", np.nan) or np.nan)
    fig, (a1, a2) = plt.subplots(2, 1, figsize=(10, 7.4), sharex=True, layout="constrained")
    _halo(a1, s, doc["mvc"]["common"], "common MVC")
    a1.fill_between(s, lo, hi, color="#9ecae1", alpha=0.55, label="controllable set K(s)", zorder=0)
    a1.plot(s, sdot, color="#ff7f0e", lw=2.4, label="time-optimal ṡ(s)", zorder=3)
    a1.set_ylabel("path velocity ṡ [1/s]")
    a1.set_xlabel("path parameter s [-]")
    a1.set_ylim(0, _top(doc, [doc["mvc"]["common"], hi, sdot]))
    a1.set_title(
        "Controllable sets: from ṡ inside K(s) the path can still end at rest", fontsize=10
    )
    a1.grid(alpha=0.3)
    a1.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0)
    ok = doc["status"] == "ok"
    a2.fill_between(
        s, umin, umax, color="#c7e9c0", alpha=0.8, label="admissible s̈ at the planned ṡ", zorder=0
    )
    a2.plot(s, umin, color="#238b45", lw=1.0, zorder=1)
    a2.plot(s, umax, color="#238b45", lw=1.0, zorder=1)
    if ok:
        a2.plot(s, u, color="#ff7f0e", lw=2.0, label="planned s̈", zorder=3)
    a2.axhline(0, color="black", lw=0.7)
    fin = np.concatenate([v[np.isfinite(v)] for v in (umin, umax, u if ok else umin)])
    if fin.size:
        pad = 0.2 * (fin.max() - fin.min() + 1e-9)  # room for the edge labels
        a2.set_ylim(fin.min() - pad, fin.max() + pad)
    if ok:
        _label_band(a2, doc, u, umin, umax)
    a2.set_ylabel("path acceleration s̈ [1/s²]")
    a2.set_xlabel("path parameter s [-]")
    a2.set_title(
        "Admissible s̈: the planned s̈ on an edge means the motion is bounded by acceleration",
        fontsize=10,
    )
    a2.set_xlim(0, 1)
    a2.grid(alpha=0.3)
    a2.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0)
    fig.suptitle(f"What bounds the motion — strategy {doc['strategy']!r}")
    return fig


def _label_band(
    ax: Any, doc: dict[str, Any], u: np.ndarray, umin: np.ndarray, umax: np.ndarray
) -> None:
    """Each edge of the s̈ band labelled by the row that makes it where the plan runs
    along it (the upper edge above it, the lower one below)."""
    from ..results.binding import row_use

    use = row_use(doc)
    width = np.nan_to_num(umax - umin, nan=0.0) + np.abs(np.nan_to_num(u))
    label_edge(ax, use, on_curve(u, umax, width), umax, "#005a32")
    label_edge(ax, use, on_curve(u, umin, width), umin, "#005a32", below=True)
