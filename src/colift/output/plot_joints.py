"""Figures of the joints along a plan: torques, velocities and accelerations against
their limits, one panel per joint, against time (below) and the path parameter (above).

Each panel's title gives the peak use and the share of the motion's time the joint is
at its limit (within :data:`~colift.results.binding.BIND_TOL`); ``robot`` draws one
robot alone (the report: one figure per robot keeps every panel readable).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import matplotlib

matplotlib.use("Agg")  # no display: figures are files

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402

from ..results.binding import BIND_TOL, time_share  # noqa: E402
from .plot_style import (  # noqa: E402
    STEP_COLOR,
    _joint_names,
    _joint_title,
    _names,
    _step_label,
    robot_color,
)

__all__ = ["COLUMNS", "fig_accelerations", "fig_torques", "fig_velocities", "locked_joints"]

#: panels per row: a six-joint arm takes two rows of three
COLUMNS = 3
#: a joint at its limit for at least this share of the motion's time is titled in bold
BOLD_SHARE = 0.1


@dataclass(frozen=True)
class _Quantity:
    key: str  # the document's array
    limits: str  # the document's limits
    word: str  # "torque"
    symbol: str  # "τ"
    unit: str  # "N·m"
    plural: str  # "torques"


TORQUE = _Quantity("torques", "torque_limits", "torque", "τ", "N·m", "torques")
VELOCITY = _Quantity("qd", "velocity_limits", "velocity", "q̇", "rad/s", "velocities")
ACCELERATION = _Quantity(
    "qdd", "acceleration_limits", "acceleration", "q̈", "rad/s²", "accelerations"
)


def fig_torques(doc: dict[str, Any], robot: str | None = None) -> Figure:
    """Joint torques with their limits; steps between neighbouring grid points are
    marked (:mod:`colift.planning.diagnostics`); locked joints are named as unchecked."""
    return _joint_figure(doc, TORQUE, robot)


def fig_velocities(doc: dict[str, Any], robot: str | None = None) -> Figure:
    """Joint velocities ``q̇ = q′ṡ`` with their limits (where the scenario sets them)."""
    return _joint_figure(doc, VELOCITY, robot)


def fig_accelerations(doc: dict[str, Any], robot: str | None = None) -> Figure:
    """Joint accelerations ``q̈ = q′s̈ + q″ṡ²`` with their limits (where set)."""
    return _joint_figure(doc, ACCELERATION, robot)


def locked_joints(doc: dict[str, Any]) -> dict[str, tuple[str, ...]]:
    """Each robot's joints held at fixed angles (a URDF's ``locked_joints``), by robot."""
    try:
        from ..results.document import scenario_of

        robots = scenario_of(doc).robots
    except Exception:  # noqa: BLE001 - a document without a readable scenario
        return {}
    out = {}
    for r in robots:
        names = tuple(name for name, _ in getattr(r, "locked_joints", ()) or ())
        if names:
            out[r.name] = names
    return out


def _joint_figure(doc: dict[str, Any], qty: _Quantity, robot: str | None) -> Figure:
    names = [robot] if robot is not None else _names(doc)
    jn = _joint_names(doc)
    nj = max(len(jn[n]) for n in names)
    cols = min(COLUMNS, nj)
    per = -(-nj // cols)  # rows of panels per robot
    fig, axes = plt.subplots(
        len(names) * per,
        cols,
        figsize=(3.6 * cols + 0.6, 2.9 * len(names) * per + 0.9),
        sharex=True,
        layout="constrained",
        squeeze=False,
    )
    done: list[bool] = []
    steps: list[Any] = []
    if qty is TORQUE:
        from ..results.steps import doc_steps

        steps = [st for st in doc_steps(doc) if st.quantity == "torque"]
    for k, name in enumerate(names):
        i = _names(doc).index(name)
        for j in range(per * cols):
            ax = axes[k * per + j // cols, j % cols]
            if j >= len(jn[name]):
                ax.set_visible(False)
                continue
            mine = [st for st in steps if st.where == f"{name}.{jn[name][j]}"]
            _panel(ax, doc, qty, (i, name, j, jn[name][j]), mine, done, k * per + j // cols == 0)
    who = f"robot {robot!r}" if robot is not None else "every robot"
    title = (
        f"Joint {qty.plural} of {who} along the plan — strategy {doc['strategy']!r} "
        "(dashed: limits; below: time, above: path parameter)"
    )
    held = {n: v for n, v in locked_joints(doc).items() if n in names}
    if held and qty is TORQUE:
        title += (
            "\nLocked joints (held at fixed angles): "
            + "; ".join(f"{n}: {', '.join(v)}" for n, v in held.items())
            + ".\nTheir holding torque is not computed and NOT checked against any limit."
        )
    fig.suptitle(title, fontsize=10)
    if done:
        fig.legend(fontsize=8, loc="outside lower center")
    return fig


def _panel(
    ax: Any,
    doc: dict[str, Any],
    qty: _Quantity,
    joint: tuple[int, str, int, str],
    steps: list[Any],
    done: list[bool],
    top: bool,
) -> None:
    """``joint = (i, robot, j, name)``, robot ``i``'s joint ``j``: the curve against t, its
    limits, the peak use and the share at the limit in the title, s on a top axis, its
    torque ``steps`` marked."""
    i, name, j, jname = joint
    t = np.asarray(doc["t"], dtype=float)
    s = np.asarray(doc["s"], dtype=float)
    y = np.asarray(doc[qty.key][name], dtype=float)[:, j]
    lim = (doc.get(qty.limits) or {}).get(name)
    U = float(lim[j]) if lim is not None and lim[j] is not None else None
    peak = float(np.max(np.abs(y))) if y.size else 0.0
    if U is not None and np.isfinite(U) and U > 0:
        ax.axhline(U, color="#555555", ls="--", lw=1)
        ax.axhline(-U, color="#555555", ls="--", lw=1)
        ax.fill_between(t, -U, U, color="#eeeeee", zorder=0)
        at = np.abs(y) >= (1 - BIND_TOL) * U
        share = time_share(at, t)
        head = f"peak |{qty.symbol}| = {100 * peak / U:.1f} % of {U:g} {qty.unit}"
        state = (
            f"at the limit {100 * share:.0f} % of T ({share * (t[-1] - t[0]):.3f} s)"
            if at.any()
            else "never at the limit"
        )
        ax.set_ylim(-1.15 * U, 1.15 * U)
    else:
        share, head, state = 0.0, f"peak |{qty.symbol}| = {peak:.3g} {qty.unit}", "no limit set"
    ax.plot(t, y, color=robot_color(i), lw=1.8)
    _mark_steps(ax, t, steps, done)
    ax.set_title(
        f"{name} {_joint_title(jname)}:\n{state}\n{head}",
        fontsize=9,
        fontweight="bold" if share >= BOLD_SHARE else "normal",
    )
    ax.set_ylabel(f"{qty.word} {qty.symbol} [{qty.unit}]")
    ax.set_xlabel("time t [s]")
    ax.grid(alpha=0.3)
    if t[-1] > t[0]:
        # the top axis maps t to s through the plan's own s(t), which is flat beyond the
        # motion: the axes span exactly [0, T] so that its ticks sit over their times
        ax.set_xlim(t[0], t[-1])
        sec = ax.secondary_xaxis(
            "top",
            functions=(lambda v: np.interp(v, t, s), lambda v: np.interp(v, s, t)),
        )
        sec.tick_params(labelsize=7)
        if top:
            sec.set_xlabel("path parameter s [-]", fontsize=8)


def _mark_steps(ax: Any, t: np.ndarray, steps: list[Any], done: list[bool]) -> None:
    """Pink dashed lines where the torque steps between neighbouring grid points."""
    for st in steps:
        ax.axvline(
            0.5 * (t[st.i] + t[st.i + 1]),
            color=STEP_COLOR,
            lw=1.4,
            ls=(0, (2, 1.5)),
            zorder=0.5,
            label=_step_label(done, "the joint's torque limit"),
        )
