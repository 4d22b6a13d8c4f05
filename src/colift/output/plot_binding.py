"""What binds where, drawn: the binding map (one strip per limit row, filled where the
row is within 0.1 % of its limit) and the labels of the curves those rows make
(:mod:`colift.results.binding`)."""

from __future__ import annotations

from typing import Any

import matplotlib

matplotlib.use("Agg")  # no display: figures are files

import numpy as np  # noqa: E402

from ..results.binding import BIND_TOL, RowUse, edge_labels, segments, time_share  # noqa: E402

__all__ = ["KIND_COLORS", "draw_binding_map", "label_edge", "on_curve"]

#: one colour per kind of row in the binding map
KIND_COLORS = {
    "torque": "#3182bd",
    "velocity": "#e6550d",
    "acceleration": "#31a354",
    "force": "#756bb1",
    "moment": "#8c6d31",
}


def _kind(label: str) -> str:
    return label.rsplit(" ", 1)[-1]


def draw_binding_map(ax: Any, use: RowUse) -> list[str]:
    """One strip per row that binds somewhere, filled where it does; each strip's label
    gives the share of the motion's time at the limit. Returns the rows drawn."""
    binds = use.binds
    drawn = [r for r in range(len(use.labels)) if binds[:, r].any()]
    for k, r in enumerate(drawn):
        spans = [(a, b - a) for a, b in segments(binds[:, r], use.s)]
        ax.broken_barh(
            spans, (k - 0.4, 0.8), color=KIND_COLORS.get(_kind(use.labels[r]), "#555555")
        )
    ax.set_yticks(
        range(len(drawn)),
        [
            f"{use.labels[r]} ({100 * time_share(binds[:, r], use.t):.0f} % of T)"
            for r in drawn
        ],
        fontsize=7,
    )
    ax.set_ylim(len(drawn) - 0.5 if drawn else 0.5, -0.5)
    ax.set_xlim(0, 1)
    ax.grid(alpha=0.3, axis="x")
    ax.set_xlabel("path parameter s [-]")
    ax.set_ylabel("row at its limit [-]", fontsize=8)
    quiet = len(use.labels) - len(drawn)
    ax.set_title(
        f"Binding map: where each row is within {100 * BIND_TOL:g} % of its limit"
        + (f" ({quiet} other row{'s never are' if quiet > 1 else ' never is'})" if quiet else ""),
        fontsize=9,
    )
    if not drawn:
        ax.text(
            0.5,
            0.5,
            f"no row comes within {100 * BIND_TOL:g} % of its limit",
            transform=ax.transAxes,
            ha="center",
            va="center",
            fontsize=9,
        )
        ax.set_yticks([])
    return [use.labels[r] for r in drawn]


def on_curve(value: np.ndarray, curve: np.ndarray, scale: np.ndarray) -> np.ndarray:
    """Grid points where ``value`` meets ``curve`` within :data:`BIND_TOL` of ``scale``."""
    with np.errstate(invalid="ignore"):
        return np.isfinite(curve) & (np.abs(value - curve) <= BIND_TOL * np.abs(scale) + 1e-12)


def label_edge(
    ax: Any, use: RowUse, on_edge: np.ndarray, curve: np.ndarray, color: str, below: bool = False
) -> list[tuple[float, float, str]]:
    """Write, along ``curve``, the row that makes it on each run where the plan meets it
    (runs shorter than 2 % of the path are left to the binding map); returns every run.

    The axes' limits must be set: a label is placed beside the curve (above it, or below
    with ``below``) unless it would leave the axes there, then on the other side, and a
    run near either end of the s axis is labelled from that end inward."""
    runs = edge_labels(use, on_edge)
    x0, x1 = ax.get_xlim()
    y0, y1 = ax.get_ylim()
    fig = ax.get_figure()
    height = ax.get_position().height * fig.get_figheight() * 72.0  # [pt], before layout
    for a, b, lab, gaps in sorted(_merged(runs) + _nearest_rows(use, on_edge, runs)):
        if b - a < 0.02:
            continue
        mid = 0.5 * (a + b)
        y = float(np.interp(mid, use.s, np.nan_to_num(curve)))
        fy = (y - y0) / (y1 - y0) if y1 > y0 else 0.5
        # two 7-pt lines with their box, plus the gap to the curve
        need = (LABEL_GAP + LABEL_HEIGHT) / max(height, 1.0)
        down = fy - need >= 0.0 if below else fy + need > 1.0
        fx = (mid - x0) / (x1 - x0) if x1 > x0 else 0.5
        x, ha = (
            (max(a, x0), "left")
            if fx < EDGE_FRACTION
            else ((min(b, x1), "right") if fx > 1.0 - EDGE_FRACTION else (mid, "center"))
        )
        ax.annotate(
            f"{lab}\ns {a:.2f}–{b:.2f}" + (" (with gaps)" if gaps else ""),
            (x, y),
            xytext=(0, -LABEL_GAP if down else LABEL_GAP),
            textcoords="offset points",
            ha=ha,
            va="top" if down else "bottom",
            fontsize=7,
            color=color,
            bbox={"fc": "white", "ec": "none", "alpha": 0.75, "pad": 0.5},
            zorder=6,
        )
    return runs


def _nearest_rows(
    use: RowUse, on_edge: np.ndarray, runs: list[tuple[float, float, str]]
) -> list[tuple[float, float, str, bool]]:
    """Runs on the curve where no row is within :data:`BIND_TOL` of its limit at the grid
    points (a coarse grid's braking run, held by the controllable set: `paper` at 101
    points brakes with `left.joint2` at 99.6 %), named by the row nearest its limit
    there, with its largest use."""
    out = []
    for a, b in segments(on_edge, use.s):
        if any(ra < b and a < rb for ra, rb, _ in runs) or not use.labels:
            continue
        inside = (use.s >= a) & (use.s <= b) & on_edge
        peak = use.ratio[inside].max(axis=0)
        r = int(np.argmax(peak))
        out.append((a, b, f"{use.labels[r]} at {100 * float(peak[r]):.1f} %", False))
    return out


#: [pt] between a label and the curve it names; the height of a two-line label
LABEL_GAP, LABEL_HEIGHT = 8.0, 24.0
#: a run whose middle lies this near an end of the s axis is labelled from that end
EDGE_FRACTION = 0.15


def _merged(runs: list[tuple[float, float, str]]) -> list[tuple[float, float, str, bool]]:
    """Runs of one row less than :data:`GAP` apart as one (and whether it has gaps),
    with the largest ``+k`` of its pieces."""
    out: list[list[Any]] = []
    for a, b, lab in sorted(runs):
        row, _, k = lab.partition(" +")
        last = out[-1] if out else None
        if last is not None and last[2] == row and a - last[1] < GAP:
            last[1] = max(last[1], b)
            last[3] = max(last[3], int(k or 0))
            last[4] = True  # two runs of one row always have a gap between them
        else:
            out.append([a, b, row, int(k or 0), False])
    return [(a, b, row + (f" +{k}" if k else ""), gaps) for a, b, row, k, gaps in out]


#: runs of one row closer than this (in s) are labelled as one
GAP = 0.05
