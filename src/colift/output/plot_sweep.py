"""Figures of a sweep (``colift sweep-plot``): T against one field, a heat map over two,
and the Pareto front of T against the largest internal force.

Each takes the rows of a sweep file (:func:`colift.study.table.read_rows`). Where the
sweep varies more fields than a figure shows, each shown value holds the best ok T
over the others (the axis label says so). A value where no plan is ok is marked, by
status: never drawn as a time.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")  # no display: figures are files

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402

from ..study.aggregate import best_over, failures, pareto_front  # noqa: E402
from .plot_style import STRATEGY_STYLES  # noqa: E402

__all__ = ["fig_sweep_heatmap", "fig_sweep_line", "fig_sweep_pareto", "sweep_figures"]

#: a marker per failure status
_FAIL_MARKS = {"infeasible": "x", "limits_exceeded": "^", "unreachable": "s", "invalid": "D"}
_MORE_COLORS = ("#7570b3", "#e7298a", "#66a61e", "#e6ab02")


def _strategies(rows: Sequence[dict[str, Any]]) -> list[str]:
    return list(dict.fromkeys(r["strategy"] for r in rows))


def _color(name: str, k: int) -> str:
    return STRATEGY_STYLES[name][0] if name in STRATEGY_STYLES else _MORE_COLORS[k % 4]


def _over(fields: Sequence[str], shown: Sequence[str]) -> str:
    others = [f for f in fields if f not in shown]
    return f" (best over {', '.join(others)})" if others else ""


def fig_sweep_line(rows: Sequence[dict[str, Any]], fields: Sequence[str], field: str) -> Figure:
    """T against ``field``, a line per strategy; where no plan is ok, a mark at the
    bottom of the axes per status (the legend counts them)."""
    fig, ax = plt.subplots(figsize=(7.5, 4.5), layout="constrained")
    fails: list[tuple[str, str, list[float]]] = []
    for k, name in enumerate(_strategies(rows)):
        best = best_over(rows, [field], name)
        xs = sorted(best)
        ax.plot(
            [x[0] for x in xs], [best[x] for x in xs], "o-", ms=3, color=_color(name, k), label=name
        )
        for status, where in failures(rows, [field], name).items():
            fails.append((name, status, [w[0] for w in where]))
    bottom = ax.get_ylim()[0]
    for k, (name, status, at) in enumerate(fails):
        ax.plot(
            at,
            [bottom] * len(at),
            _FAIL_MARKS.get(status, "o"),
            ls="none",
            ms=7,
            color=_color(name, _strategies(rows).index(name)),
            alpha=0.8,
            label=f"{name}: {status} ({len(at)})",
            clip_on=False,
            zorder=3 + k,
        )
    ax.set_xlabel(field)
    ax.set_ylabel(f"traversal time T [s]{_over(fields, [field])}")
    ax.set_title("T against " + field + ("; marks: no ok plan, by status" if fails else ""))
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    return fig


def fig_sweep_heatmap(
    rows: Sequence[dict[str, Any]], fields: Sequence[str], pair: Sequence[str]
) -> Figure:
    """T over two fields, one panel per strategy; no ok plan: a grey cross."""
    names = _strategies(rows)
    fig, axes = plt.subplots(
        1, len(names), figsize=(5.2 * len(names), 4.3), layout="constrained", squeeze=False
    )
    every = [best_over(rows, pair, n) for n in names]
    ts = [t for b in every for t in b.values()]
    lo, hi = (min(ts), max(ts)) if ts else (0.0, 1.0)
    sc = None
    for ax, name, best in zip(axes[0], names, every, strict=True):
        pts = np.array(list(best), dtype=float).reshape(-1, 2)
        sc = ax.scatter(
            pts[:, 0],
            pts[:, 1],
            c=list(best.values()),
            cmap="viridis",
            vmin=lo,
            vmax=hi,
            s=_size(rows, pair),
            marker="s",
        )
        for status, where in failures(rows, pair, name).items():
            w = np.array(where, dtype=float).reshape(-1, 2)
            ax.plot(
                w[:, 0],
                w[:, 1],
                _FAIL_MARKS.get(status, "o"),
                ls="none",
                color="0.5",
                label=f"{status} ({len(w)})",
            )
        ax.set_title(name)
        ax.set_xlabel(pair[0])
        ax.set_ylabel(pair[1])
        if ax.get_legend_handles_labels()[0]:
            ax.legend(fontsize=8, loc="upper right")
    if sc is not None:
        fig.colorbar(sc, ax=axes[0].tolist(), label=f"T [s]{_over(fields, pair)}")
    return fig


def _size(rows: Sequence[dict[str, Any]], pair: Sequence[str]) -> float:
    """Marker area that tiles a grid of the points (fewer points: larger squares)."""
    n = max(len({r[pair[0]] for r in rows}), len({r[pair[1]] for r in rows}), 1)
    return float(np.clip(9000.0 / n**2, 6.0, 400.0))


def fig_sweep_pareto(rows: Sequence[dict[str, Any]]) -> Figure:
    """Every ok plan's T against its largest internal force, the Pareto front of each
    strategy joined (no plan is both faster and gentler to the panel)."""
    fig, ax = plt.subplots(figsize=(7.5, 4.5), layout="constrained")
    for k, name in enumerate(_strategies(rows)):
        ok = [r for r in rows if r["strategy"] == name and r["status"] == "ok"]
        if not ok:
            continue
        x = np.array([r["max_internal_force"] for r in ok], dtype=float)
        y = np.array([r["traversal_time"] for r in ok], dtype=float)
        c = _color(name, k)
        ax.plot(x, y, "o", ms=3, alpha=0.35, color=c)
        front = pareto_front(x, y)
        ax.plot(
            x[front],
            y[front],
            "o-",
            ms=5,
            color=c,
            drawstyle="steps-post",
            label=f"{name}: front of {len(front)} of {len(ok)} ok plans",
        )
    ax.set_xlabel("largest internal force component over the plan and robots [N]")
    ax.set_ylabel("traversal time T [s]")
    ax.set_title("T against internal force: the Pareto front")
    ax.grid(alpha=0.3)
    if ax.get_legend_handles_labels()[0]:
        ax.legend(fontsize=8)
    return fig


def sweep_figures(rows: Sequence[dict[str, Any]], fields: Sequence[str]) -> dict[str, Figure]:
    """Every figure of a sweep, by file stem: T against each field, the heat map over
    the first two fields, and the Pareto front (where some plan is ok)."""
    figs = {f"T_vs_{f}": fig_sweep_line(rows, fields, f) for f in fields}
    if len(fields) >= 2:
        figs[f"T_over_{fields[0]}_{fields[1]}"] = fig_sweep_heatmap(rows, fields, fields[:2])
    if any(r["status"] == "ok" for r in rows):
        figs["pareto_T_internal_force"] = fig_sweep_pareto(rows)
    return figs


def write_sweep_figures(
    rows: Sequence[dict[str, Any]], fields: Sequence[str], out_dir: str | Path
) -> list[Path]:
    """Save :func:`sweep_figures` as PNG and SVG in ``out_dir``; the paths written."""
    from .plot import _write_all, ensure_dir

    return _write_all(sweep_figures(rows, fields), ensure_dir(out_dir, "--out"))
