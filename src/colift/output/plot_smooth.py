"""The figure of a smooth plan (issue 20): ``s̈(s)`` and the use of each joint's jerk
and torque-rate limits along the path."""

from __future__ import annotations

from typing import Any

import matplotlib

matplotlib.use("Agg")  # no display: figures are files

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402

from .plot_style import _joint_names, _names, robot_color  # noqa: E402

__all__ = ["fig_smooth"]


def _use_axes(ax: Any, doc: dict[str, Any], key: str, lim_key: str, what: str, unit: str) -> None:
    """``|key|/limit`` per joint along ``s`` (``|key|`` itself where no joint is limited)."""
    s = np.asarray(doc["s"], dtype=float)
    jn = _joint_names(doc)
    limited = any(doc.get(lim_key, {}).get(n) for n in _names(doc))
    styles = ("-", "--", ":", "-.", (0, (1, 1)), (0, (5, 1)))
    for i, name in enumerate(_names(doc)):
        arr = np.abs(np.asarray(doc[key][name], dtype=float))
        lim = doc.get(lim_key, {}).get(name)
        for j in range(arr.shape[1]):
            y = arr[:, j] / lim[j] if (limited and lim and lim[j]) else arr[:, j]
            ax.plot(
                s,
                y,
                color=robot_color(i),
                ls=styles[j % len(styles)],
                lw=1.2,
                label=f"{name}.{jn[name][j]}",
            )
    if limited:
        ax.axhline(1.0, color="#555555", ls="--", lw=1)
        ax.set_ylabel(f"|{what}| / limit [-]")
    else:
        ax.set_ylabel(f"|{what}| [{unit}]")
    ax.set_xlabel("path parameter s [-]")
    ax.legend(fontsize=7, ncol=2)


def fig_smooth(doc: dict[str, Any]) -> Figure:
    """``s̈(s)`` (the nodes' values, linear between them) over the interval means the
    time-optimal form would step through, and the jerk and torque-rate use per joint."""
    fig, axes = plt.subplots(3, 1, figsize=(9, 9.5), sharex=True, layout="constrained")
    s = np.asarray(doc["s"], dtype=float)
    u = np.asarray(doc["sddot_nodes"], dtype=float)
    axes[0].plot(s, u, color="#1f77b4", lw=1.5, label="s̈ at the grid points (linear between)")
    axes[0].axhline(0.0, color="#999999", lw=0.8)
    axes[0].set_ylabel("path acceleration s̈ [1/s²]")
    axes[0].set_xlabel("path parameter s [-]")
    axes[0].set_title(
        f"{doc.get('scenario', '')} {doc['strategy']}: smooth plan, T = "
        f"{doc['traversal_time']:.4f} s, s̈ = {u[0]:g} and {u[-1]:g} at the ends"
    )
    axes[0].legend(fontsize=8)
    _use_axes(axes[1], doc, "qddd", "jerk_limits", "joint jerk", "rad/s³")
    _use_axes(axes[2], doc, "tau_dot", "torque_rate_limits", "torque rate", "N·m/s")
    return fig
