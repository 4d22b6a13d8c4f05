"""The clearance along a plan (issue 21): the smallest distance of each pair class
against ``s``, with the required clearance.

The result file holds the check's outcome (``clearance``), not the distances at every
point; this figure computes them again from the embedded scenario, at the plan's grid
points and the continuous-time check's samples (the points the check used), exactly at
each point (:func:`colift.planning.clearance.profile_minima`).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import matplotlib

matplotlib.use("Agg")  # no display: figures are files

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402
from matplotlib.ticker import FuncFormatter, LogLocator, NullFormatter  # noqa: E402

__all__ = ["clearance_profile", "fig_clearance"]

#: one colour per pair class, in :data:`colift.planning.clearance.CLASSES` order
CLASS_COLORS = ("#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd")
#: distances spanning more than this factor are drawn on a log axis
LOG_SPAN = 10.0


@dataclass(frozen=True)
class _Angles:
    q: np.ndarray


def clearance_profile(doc: dict[str, Any]) -> tuple[np.ndarray, dict[str, np.ndarray]]:
    """``(s (M,), {class: smallest distance at every point (M,)})`` of a result's plan,
    at its grid points and the check's samples, in increasing ``s``."""
    from ..planning.clearance import CHUNK, CLASSES, pairs_of, profile_minima
    from ..planning.continuous import interval_points
    from ..problem.points import build_points
    from ..problem.problem import build_problem
    from ..results.document import scenario_of

    sc = scenario_of(doc)
    s = np.asarray(doc["s"], dtype=float)
    pb = build_problem(sc, s)
    qs = [jp.q for jp in pb.joints]
    s_all = s
    if sc.planner.check_samples > 0:
        sq = interval_points(s, sc.planner.check_samples)[0]
        pts = build_points(pb, sq)
        s_all = np.concatenate([s, sq])
        qs = [np.concatenate([q, jp.q]) for q, jp in zip(qs, pts.joints, strict=True)]
    order = np.argsort(s_all, kind="stable")
    world = sc.kind.collision_world(sc)
    pairs = pairs_of(sc, world.bodies)
    parts = []
    for lo in range(0, order.size, CHUNK):  # (points, pairs) arrays a chunk at a time
        idx = order[lo : lo + CHUNK]
        placed = world.place(s_all[idx], tuple(_Angles(q[idx]) for q in qs))
        parts.append(profile_minima(placed, pairs)[0])
    best = np.concatenate(parts)
    present = {CLASSES[c] for c in pairs.cls.tolist()}
    return s_all[order], {k: best[:, c] for c, k in enumerate(CLASSES) if k in present}


def fig_clearance(doc: dict[str, Any]) -> Figure:
    """The smallest distance of each pair class against ``s``, the required clearance
    (dashed) and the nearest point of the plan (its pair named); on a log axis where the
    distances span more than :data:`LOG_SPAN` (else a 0.6 m pair flattens the 14 mm one
    that matters onto the 10 mm line)."""
    s, curves = clearance_profile(doc)
    c = doc["clearance"]
    fig, ax = plt.subplots(figsize=(8, 4.2), layout="constrained")
    for (name, d), color in zip(curves.items(), CLASS_COLORS, strict=False):
        ax.plot(s, d, color=color, lw=1.5, label=f"{name} (min {d.min():.4f} m)")
    ax.axhline(c["required"], color="k", ls="--", lw=1.0, label=f"clearance {c['required']:g} m")
    ax.plot([c["s"]], [c["min"]], "o", color="k", ms=5, clip_on=False, zorder=4)
    right = float(c["s"]) > 0.6  # name the pair inward, inside the axes
    ax.annotate(
        f"{c['pair'][0]} – {c['pair'][1]}: {c['min']:.4f} m",
        (c["s"], c["min"]),
        textcoords="offset points",
        xytext=(-6 if right else 6, 8),
        ha="right" if right else "left",
        fontsize=8,
    )
    values = np.concatenate([*curves.values(), [float(c["required"])]])
    if values.size and values.min() > 0 and values.max() > LOG_SPAN * values.min():
        # a far pair (0.6 m) would squash the near ones onto the required clearance
        ax.set_yscale("log")
        ax.yaxis.set_major_locator(LogLocator(base=10.0, subs=(1.0, 2.0, 5.0)))
        ax.yaxis.set_major_formatter(FuncFormatter(lambda v, _: f"{v:g}"))
        ax.yaxis.set_minor_formatter(NullFormatter())
    ax.set_xlabel("path parameter s [-]")
    ax.set_ylabel("smallest distance [m]")
    ax.set_xlim(0.0, 1.0)
    ax.set_title(f"{doc['scenario']}: clearance per pair class")
    # beside the axes: inside them it covered the required-clearance line (`panda-pair`)
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0, fontsize=8)
    ax.grid(alpha=0.3)
    return fig
