"""The figure of a plan that holds a set of payloads (issue 19): each joint's torque use
as the envelope over the payloads, ``max_p |τ_p(s)|/U``, with the nominal payload's.

Each payload's torques are its own rows of eq. (21) with the plan's motion and its one
internal wrench (:func:`colift.planning.robust.payload_torque_use`), rebuilt from the
scenario the result embeds.
"""

from __future__ import annotations

from typing import Any

import matplotlib

matplotlib.use("Agg")  # no display: figures are files

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402

from ..errors import ResultFileError  # noqa: E402
from ..planning.robust import payload_torque_use  # noqa: E402
from ..problem.problem import build_problem  # noqa: E402
from ..results.document import scenario_of  # noqa: E402
from .plot_style import _joint_title, robot_color  # noqa: E402

__all__ = ["fig_payload_torques", "payload_torque_data"]

#: the nominal payload's curve
NOMINAL_COLOR = "#000000"


def payload_torque_data(doc: dict[str, Any]) -> tuple[np.ndarray, np.ndarray]:
    """``(s (N,), |τ_p|/U (payloads, N, nq))`` along a feasible plan of a payload set."""
    sc = scenario_of(doc)
    s = np.asarray(doc["s"], dtype=float)
    u = np.append(np.asarray(doc["sddot"], dtype=float), float(doc["sddot_end"]))
    x = np.asarray(doc["sdot"], dtype=float) ** 2
    pb = build_problem(sc, s)
    shape = (s.size, pb.d.shape[-1])
    try:
        eta = np.asarray(doc["eta"], dtype=float)  # every file with payloads has it
    except (KeyError, TypeError, ValueError):
        eta = None
    if eta is None or eta.shape != shape or not np.all(np.isfinite(eta)):
        raise ResultFileError(f"result.eta: expected {shape[0]} × {shape[1]} finite numbers")
    return s, payload_torque_use(pb, u, x, eta)


def fig_payload_torques(doc: dict[str, Any]) -> Figure:
    """Per joint against s: the largest torque use over every payload (the robot's
    colour), the nominal payload's (grey, dashed) and the limit 1; each panel names
    its peak and the payload that reaches it."""
    s, use = payload_torque_data(doc)
    ix = scenario_of(doc).index
    n, nj = len(ix.names), max(ix.dofs)
    fig, axes = plt.subplots(
        n,
        nj,
        figsize=(11 * nj / 3, 3.1 * n + 0.6),
        sharex=True,
        layout="constrained",
        squeeze=False,
    )
    env = use.max(axis=0)  # (N, nq)
    for i, name in enumerate(ix.names):
        for j in range(nj):
            ax = axes[i, j]
            if j >= ix.dofs[i]:
                ax.set_visible(False)
                continue
            c = ix.offsets[i] + j
            k = int(np.unravel_index(int(np.argmax(use[:, :, c])), use.shape[:2])[0])
            ax.axhline(1.0, color="#555555", ls="--", lw=1)
            ax.fill_between(s, 0.0, 1.0, color="#eeeeee", zorder=0)
            ax.plot(
                s,
                env[:, c],
                color=robot_color(i),
                lw=1.8,
                label=f"max over the {use.shape[0]} payloads",
            )
            ax.plot(
                s,
                use[0, :, c],
                color=NOMINAL_COLOR,
                lw=1.3,
                ls=":",
                label="nominal payload",
            )
            jn = ix.labels[c].split(".", 1)[1]
            ax.set_title(
                f"{name} {_joint_title(jn)}\npeak {100 * env[:, c].max():.1f} % "
                f"(payload {k}), nominal {100 * use[0, :, c].max():.1f} %",
                fontsize=9,
            )
            ax.set_ylim(0.0, 1.12 * max(1.0, float(env[:, c].max())))
            ax.set_ylabel("|τ| / limit")
            ax.set_xlabel("path parameter s")
            ax.grid(alpha=0.3)
    axes[0, 0].legend(fontsize=8, loc="lower left")
    fig.suptitle(
        f"Joint torque use over the {use.shape[0]} payloads the plan holds — strategy "
        f"{doc['strategy']!r} (dashed: the limit)"
    )
    return fig
