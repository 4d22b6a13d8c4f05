"""Figures of the loads along a plan: the grasp wrenches and their internal parts
(the joint torques are in :mod:`.plot_joints`)."""

from __future__ import annotations

from typing import Any

import matplotlib

matplotlib.use("Agg")  # no display: figures are files

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402

from ..layout import WRENCH_COMPONENTS  # noqa: E402
from .plot_style import (  # noqa: E402
    ROBOT_WIDTHS,
    STEP_COLOR,
    _names,
    _step_label,
    robot_color,
    robot_style,
)

__all__ = ["fig_wrenches"]


def _wrench_layout(w: int) -> tuple[tuple[str, ...], list[tuple[int, tuple[int, ...]]], set[int]]:
    """A wrench figure's axes for ``w`` components (:data:`~colift.layout.WRENCH_COMPONENTS`):
    each component's label with its unit, the rows ``(wrench kind, components)`` of
    three panels each (grasp wrenches above internal ones), and the moment components."""
    names = WRENCH_COMPONENTS[w]
    moments = {j for j, c in enumerate(names) if c.startswith("n")}
    comps = tuple(f"{c} [N·m]" if j in moments else f"{c} [N]" for j, c in enumerate(names))
    rows = [tuple(range(k, min(k + 3, w))) for k in range(0, w, 3)]
    return comps, [(kind, js) for kind in (0, 1) for js in rows], moments


def fig_wrenches(doc: dict[str, Any]) -> Figure:
    """Total grasp wrenches and their internal parts against s, with any limits.

    Robots differ by colour *and* line style (solid and thick, dashed and thin), so
    coincident curves stay visible; a panel whose data are all zero says so instead
    of showing an axis of rounding noise; internal-wrench steps are marked.
    """
    from ..results.steps import doc_steps

    names = _names(doc)
    steps = [st for st in doc_steps(doc) if st.quantity != "torque"]
    comps, layout, moments = _wrench_layout(np.asarray(doc["wrenches"][names[0]]).shape[1])
    fig, axes = plt.subplots(
        len(layout), 3, figsize=(11, 3.2 * len(layout)), sharex=True, layout="constrained"
    )
    done: list[bool] = []
    kinds = (("wrenches", "grasp wrench"), ("internal_wrenches", "internal wrench"))
    for row, (kind, js) in enumerate(layout):
        for col, j in enumerate(js):
            key, label = kinds[kind]
            title = f"{label}: {comps[j].split()[0]}"
            _wrench_panel(axes[row, col], doc, key, j, comps[j], title, j in moments, steps, done)
    axes[0, 0].legend(fontsize=8)
    fig.suptitle(
        "Wrenches the robots exert on the panel, at each grasp point in world axes — "
        f"strategy {doc['strategy']!r}"
    )
    if done:
        marks = [
            ln
            for ax in axes[len(layout) // 2 :].ravel()
            for ln in ax.get_lines()
            if ln.get_color() == STEP_COLOR and not ln.get_label().startswith("_")
        ]
        fig.legend(handles=marks, fontsize=8, loc="outside lower center")
    return fig


def _wrench_panel(
    ax: Any,
    doc: dict[str, Any],
    key: str,
    j: int,
    comp: str,
    title: str,
    moment: bool,
    steps: list[Any],
    done: list[bool],
) -> None:
    """Component ``j`` (labelled ``comp``) of every robot's ``key`` wrench against s, its
    limit, the steps of the internal wrench, or a note that it is zero throughout;
    ``done`` says whether the steps' legend entry is taken."""
    s = np.asarray(doc["s"])
    peak = 0.0
    for i, name in enumerate(_names(doc)):
        w = np.asarray(doc[key][name])
        peak = max(peak, float(np.max(np.abs(w[:, j]), initial=0.0)))
        ax.plot(
            s,
            w[:, j],
            color=robot_color(i),
            lw=ROBOT_WIDTHS[i % 4],
            ls=robot_style(i),
            label=name,
            zorder=2 + i,
        )
    kind = "grasp" if key == "wrenches" else "internal"
    lname = f"{kind}_{'moment' if moment else 'force'}"
    v = doc.get("limits", {}).get(lname, {}).get("limit")
    if v is not None:
        ax.axhline(v, color="#555555", ls="--", lw=1, label=f"{lname} limit")
        ax.axhline(-v, color="#555555", ls="--", lw=1)
    if kind == "internal":
        unit = comp.split()[0]
        for st in steps:
            if st.where.endswith(f" {unit}"):
                ax.axvline(
                    0.5 * (st.s0 + st.s1),
                    color=STEP_COLOR,
                    lw=1.4,
                    ls=(0, (2, 1.5)),
                    zorder=0.5,
                    label=_step_label(done, "the limit (unset: m·g, m·g·ℓ)"),
                )
    if peak <= 1e-9 and v is None:
        ax.set_ylim(-1, 1)
        ax.text(
            0.5,
            0.62,
            "≡ 0 along the whole path",
            transform=ax.transAxes,
            ha="center",
            fontsize=10,
            color="#333333",
            bbox={"fc": "white", "ec": "#bbbbbb"},
        )
    ax.set_title(title, fontsize=10)
    ax.set_ylabel(comp)
    ax.grid(alpha=0.3)
    ax.set_xlabel("path parameter s [-]")
