"""Figures of a plan (matplotlib). Only the CLI, the report and users import this.

Every function takes a result document (the JSON of ``colift plan``) and returns a
:class:`matplotlib.figure.Figure`; :func:`write_figures` saves them as PNG and SVG.
Each robot keeps one colour in every figure (:data:`ROBOT_COLORS`).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")  # no display: figures are files

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402

from ..strategies.fuzzy_engine import TERMS, RuleTable, memberships  # noqa: E402
from ..strategies.fuzzy_rules import FIG8, VERTICAL  # noqa: E402

__all__ = [
    "ROBOT_COLORS",
    "robot_color",
    "robot_style",
    "compare_figures",
    "fig_tradeoff",
    "figures_for",
    "write_compare_figures",
    "write_figures",
]

ROBOT_COLORS = ("#1f77b4", "#d62728", "#2ca02c", "#9467bd")
#: colours of robots 5, 6, … (after :data:`ROBOT_COLORS`), then repeated
_MORE_COLORS = ("#ff7f0e", "#8c564b", "#e377c2", "#17becf", "#bcbd22", "#7f7f7f")


def robot_color(i: int) -> str:
    """Robot ``i``'s colour in every figure and animation, for any number of robots."""
    palette = ROBOT_COLORS + _MORE_COLORS
    return palette[i % len(palette)]


def robot_style(i: int) -> Any:
    """Robot ``i``'s line style (with its colour, two cues per robot)."""
    return ROBOT_STYLES[i % len(ROBOT_STYLES)]


COMMON_COLOR = "#222222"
TERM_COLORS = {"NB": "#2166ac", "NS": "#92c5de", "ZE": "#f7f7f7", "PS": "#f4a582", "PB": "#b2182b"}


def _names(doc: dict[str, Any]) -> list[str]:
    return list(doc["torques"])


def _joint_title(jn: str) -> str:
    """``joint2`` → ``joint 2`` (planar arms); URDF joint names as they are."""
    return f"joint {jn[5:]}" if jn.startswith("joint") and jn[5:].isdigit() else jn


def _joint_names(doc: dict[str, Any]) -> dict[str, list[str]]:
    """Each robot's joint names: ``joint1 …`` for planar arms, the URDF's joint names
    for spatial ones (from the scenario the document embeds)."""
    names = _names(doc)
    try:
        from ..results.document import scenario_of

        ix = scenario_of(doc).index
        labels = ix.labels
        return {
            n: [lab.split(".", 1)[1] for lab in labels[ix.joints(i)]] for i, n in enumerate(names)
        }
    except Exception:  # noqa: BLE001 - a document without a readable scenario
        return {
            n: [f"joint{j + 1}" for j in range(np.asarray(doc["torques"][n]).shape[1])]
            for n in names
        }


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


def _halo(ax: Any, x: Any, y: Any, label: str, lw: float = 7.0) -> None:
    """The common MVC as a wide light band under the robots' thinner curves, so a
    robot curve that coincides with it stays visible on top of it."""
    ax.plot(
        x, y, color=COMMON_COLOR, lw=lw, alpha=0.22, solid_capstyle="butt", zorder=1, label=label
    )
    ax.plot(x, y, color=COMMON_COLOR, lw=1.0, zorder=1.5)


#: line styles of the robots: a solid line and a dashed one, so coincident curves
#: of two robots remain two visible curves (the dashes show the one beneath)
ROBOT_STYLES = ("-", (0, (5, 3)), "-.", ":")
ROBOT_WIDTHS = (2.6, 1.5, 1.5, 1.5)


def _eta_free(doc: dict[str, Any]) -> bool:
    """True when the common MVC lies above the robots' lower envelope somewhere: then it
    chose η anew at each ṡ (``optimal``) and the robots' curves, with η frozen to the
    plan's, are no bounds of it."""
    robots = np.array([doc["mvc"]["robots"][n] for n in _names(doc)], dtype=float)
    common = np.asarray(doc["mvc"]["common"], dtype=float)
    return bool(np.any(common > robots.min(axis=0) * (1 + 1e-6) + 1e-9))


def fig_mvc(doc: dict[str, Any]) -> Figure:
    """Per-robot and common MVCs (Fig. 3); for other strategies also ``none`` (Fig. 7).

    For ``optimal`` the common MVC chooses the internal wrench η anew at every ṡ; the
    per-robot curves hold η fixed to the plan's η(s), so they are *not* bounds of
    the common curve and are drawn thin and dotted, said so in the legend.
    """
    s = np.asarray(doc["s"])
    fig, ax = plt.subplots(figsize=(8, 5.8), layout="constrained")
    ref = _none_reference(doc)
    strat = doc["strategy"]
    free = _eta_free(doc)
    common = np.asarray(doc["mvc"]["common"])
    who = "both robots" if len(_names(doc)) == 2 else "all robots"
    _halo(
        ax,
        s,
        common,
        f"common MVC, η chosen anew at every ṡ ({who})"
        if free
        else f"common MVC ({strat}): {who} at once",
    )
    if ref is not None:
        ax.plot(
            s, ref["common"], color=COMMON_COLOR, lw=1.6, ls=(0, (2, 2)), label="common MVC (none)"
        )
        ax.fill_between(
            s,
            ref["common"],
            common,
            color="#fdae61",
            alpha=0.3,
            label="change of the common MVC against none",
            zorder=0,
        )
    for i, name in enumerate(_names(doc)):
        c = robot_color(i)
        if free:
            ax.plot(
                s,
                doc["mvc"]["robots"][name],
                color=c,
                lw=1.0,
                alpha=0.75,
                label=f"{name} robot alone, η frozen to the plan's η(s) (no bound)",
            )
        else:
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
    ax.set_xlabel("path parameter s [-]")
    ax.set_ylabel("maximum velocity ṡ_max [1/s]")
    ax.set_title(
        f"Maximum velocity curves — scenario {doc['scenario']!r}, strategy {doc['strategy']!r}"
    )
    if free:
        ax.text(
            0.5,
            0.02,
            "the common MVC is not the lower envelope here: η may differ at each ṡ",
            transform=ax.transAxes,
            ha="center",
            fontsize=8,
            color="#444444",
        )
    ax.set_xlim(0, 1)
    ax.set_ylim(
        0,
        _top(
            doc,
            [common, *(doc["mvc"]["robots"].values())]
            + ([ref["common"], *ref["robots"].values()] if ref else []),
        ),
    )
    ax.grid(alpha=0.3)
    fig.legend(fontsize=8, ncol=2, loc="outside lower center")
    return fig


def _top(doc: dict[str, Any], curves: list[Any]) -> float:
    """An upper y limit showing every curve, except the flat cap where nothing bounds ṡ."""
    cap = float(doc["mvc"].get("cap", np.inf) or np.inf)
    vals = []
    for c in curves:
        a = np.asarray(c, dtype=float)
        a = a[np.isfinite(a) & (a < 0.999 * cap)]
        if a.size:
            vals.append(a.max())
    return 1.08 * max(max(vals, default=1.0), 1e-9)


def fig_phase(doc: dict[str, Any]) -> Figure:
    """Phase plane: the MVCs, the time-optimal ṡ(s) and its switching points."""
    s = np.asarray(doc["s"])
    fig, ax = plt.subplots(figsize=(8, 4.8), layout="constrained")
    free = _eta_free(doc)
    _halo(
        ax,
        s,
        doc["mvc"]["common"],
        "common MVC (η chosen anew at every ṡ)" if free else "common MVC",
    )
    for i, name in enumerate(_names(doc)):
        ax.plot(
            s,
            doc["mvc"]["robots"][name],
            color=robot_color(i),
            lw=1.0 if free else ROBOT_WIDTHS[i % 4] * 0.6,
            ls="-" if free else robot_style(i),
            alpha=0.75 if free else 1.0,
            label=f"{name} robot, η frozen to the plan's (no bound)"
            if free
            else f"{name} robot MVC",
            zorder=2,
        )
    sdot = np.asarray(doc["sdot"])
    ax.plot(s, sdot, color="#ff7f0e", lw=2.4, label="time-optimal ṡ(s)", zorder=3)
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
    T = doc.get("traversal_time")
    title = f"Phase plane — {doc['strategy']!r}"
    title += f", traversal time {T:.4f} s" if T else f" ({doc['status']})"
    ax.set_title(title)
    ax.set_xlabel("path parameter s [-]")
    ax.set_ylabel("path velocity ṡ [1/s]")
    ax.set_ylim(0, _top(doc, [doc["mvc"]["common"], sdot, *doc["mvc"]["robots"].values()]))
    ax.set_xlim(0, 1)
    ax.grid(alpha=0.3)
    fig.legend(fontsize=8, ncol=3, loc="outside lower center")
    return fig


def _nan(v: Any) -> np.ndarray:
    return np.array([np.nan if x is None else x for x in v], dtype=float)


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
    fig, (a1, a2) = plt.subplots(2, 1, figsize=(8, 7.4), sharex=True, layout="constrained")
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
    a1.legend(fontsize=8, loc="upper left")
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
        pad = 0.08 * (fin.max() - fin.min() + 1e-9)
        a2.set_ylim(fin.min() - pad, fin.max() + pad)
    a2.set_ylabel("path acceleration s̈ [1/s²]")
    a2.set_xlabel("path parameter s [-]")
    a2.set_title(
        "Admissible s̈: the planned s̈ on an edge means the motion is bounded by acceleration",
        fontsize=10,
    )
    a2.set_xlim(0, 1)
    a2.grid(alpha=0.3)
    a2.legend(fontsize=8, loc="lower left")
    fig.suptitle(f"What bounds the motion — strategy {doc['strategy']!r}")
    return fig


STEP_COLOR = "#e7298a"


def _step_label(done: list[bool], of: str) -> str:
    if done and done[0]:
        return "_nolegend_"
    done[:] = [True]
    from ..planning.diagnostics import STEP_FRACTION

    return f"step > {100 * STEP_FRACTION:.0f} % of {of} between two grid points (see warnings)"


def fig_torques(doc: dict[str, Any]) -> Figure:
    """Joint torques against time with their limits; each panel shows the peak use
    and marks steps between neighbouring grid points (:mod:`colift.diagnostics`)."""
    from ..results.steps import doc_steps

    names = _names(doc)
    t = np.asarray(doc["t"])
    steps = [st for st in doc_steps(doc) if st.quantity == "torque"]
    jnames = _joint_names(doc)
    nj = max(len(v) for v in jnames.values())
    fig, axes = plt.subplots(
        len(names),
        nj,
        figsize=(11 * nj / 3, 3.3 * len(names) + 0.5),
        sharex=True,
        layout="constrained",
        squeeze=False,
    )
    done: list[bool] = []
    for i, name in enumerate(names):
        tau = np.asarray(doc["torques"][name])
        U = np.asarray(doc["torque_limits"][name])
        for j in range(nj):
            ax = axes[i, j]
            if j >= tau.shape[1]:
                ax.set_visible(False)
                continue
            use = float(np.max(np.abs(tau[:, j])) / U[j]) if tau.size else 0.0
            ax.axhline(U[j], color="#555555", ls="--", lw=1)
            ax.axhline(-U[j], color="#555555", ls="--", lw=1)
            ax.fill_between(t, -U[j], U[j], color="#eeeeee", zorder=0)
            ax.plot(t, tau[:, j], color=robot_color(i), lw=1.8)
            mine = [st for st in steps if st.where == f"{name}.{jnames[name][j]}"]
            for st in mine:
                ax.axvline(
                    0.5 * (t[st.i] + t[st.i + 1]),
                    color=STEP_COLOR,
                    lw=1.4,
                    ls=(0, (2, 1.5)),
                    zorder=0.5,
                    label=_step_label(done, "the joint's torque limit"),
                )
            binding = use >= 1 - 1e-6
            ax.set_title(
                f"{name} {_joint_title(jnames[name][j])}"
                + (" — binding" if binding else "")
                + (f" — {len(mine)} step{'s' * (len(mine) > 1)}" if mine else "")
                + f"\npeak |τ| = {100 * use:.1f} % of {U[j]:g} N·m",
                fontsize=9,
                fontweight="bold" if binding else "normal",
            )
            ax.set_ylabel("torque τ [N·m]")
            ax.set_ylim(-1.15 * U[j], 1.15 * U[j])
            ax.grid(alpha=0.3)
            ax.set_xlabel("time t [s]")
    fig.suptitle(f"Joint torques along the plan — strategy {doc['strategy']!r} (dashed: limits)")
    if done:
        fig.legend(fontsize=8, loc="outside lower center")
    return fig


def fig_wrenches(doc: dict[str, Any]) -> Figure:
    """Total grasp wrenches and their internal parts against s, with any limits.

    Robots differ by colour *and* line style (solid and thick, dashed and thin), so
    coincident curves stay visible; a panel whose data are all zero says so instead
    of showing an axis of rounding noise; internal-wrench steps are marked.
    """
    from ..results.steps import doc_steps

    names = _names(doc)
    s = np.asarray(doc["s"])
    lim = doc.get("limits", {})
    steps = [st for st in doc_steps(doc) if st.quantity != "torque"]
    w = np.asarray(doc["wrenches"][names[0]]).shape[1]
    if w == 3:
        comps: tuple[str, ...] = ("fx [N]", "fy [N]", "n [N·m]")
        layout = [(0, (0, 1, 2)), (1, (0, 1, 2))]  # (wrench kind, components) per row
    else:  # spatial: forces and moments on rows of their own
        comps = ("fx [N]", "fy [N]", "fz [N]", "nx [N·m]", "ny [N·m]", "nz [N·m]")
        layout = [(0, (0, 1, 2)), (0, (3, 4, 5)), (1, (0, 1, 2)), (1, (3, 4, 5))]
    moments = {2} if w == 3 else {3, 4, 5}
    fig, axes = plt.subplots(
        len(layout), 3, figsize=(11, 3.2 * len(layout)), sharex=True, layout="constrained"
    )
    done: list[bool] = []
    kinds = (("wrenches", "grasp wrench"), ("internal_wrenches", "internal wrench"))
    cells = [
        (r, col, kinds[kind], j) for r, (kind, js) in enumerate(layout) for col, j in enumerate(js)
    ]
    for row, col, (key, label), j in cells:
        ax = axes[row, col]
        peak = 0.0
        for i, name in enumerate(names):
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
        lname = f"{kind}_{'moment' if j in moments else 'force'}"
        v = lim.get(lname, {}).get("limit")
        if v is not None:
            ax.axhline(v, color="#555555", ls="--", lw=1, label=f"{lname} limit")
            ax.axhline(-v, color="#555555", ls="--", lw=1)
        if kind == "internal":
            unit = comps[j].split()[0]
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
        ax.set_title(f"{label}: {comps[j].split()[0]}", fontsize=10)
        ax.set_ylabel(f"{comps[j]}")
        ax.grid(alpha=0.3)
        ax.set_xlabel("path parameter s [-]")
    axes[0, 0].legend(fontsize=8)
    fig.suptitle(f"Wrenches the robots exert on the panel — strategy {doc['strategy']!r}")
    if done:
        marks = [
            ln
            for ax in axes[len(layout) // 2 :].ravel()
            for ln in ax.get_lines()
            if ln.get_color() == STEP_COLOR and not ln.get_label().startswith("_")
        ]
        fig.legend(handles=marks, fontsize=8, loc="outside lower center")
    return fig


def fig_fuzzy(doc: dict[str, Any]) -> Figure:
    """For ``fuzzy``: e(s) before and after, and ζ(s)."""
    s = np.asarray(doc["s"])
    data = doc["strategy_data"]
    fig, (a1, a2) = plt.subplots(2, 1, figsize=(8, 6.4), sharex=True, layout="constrained")
    a1.plot(s, data["e_before"], color="#777777", lw=1.6, ls="--", label="before (ζ = 0)")
    a1.plot(s, data["e_after"], color="#ff7f0e", lw=2, label="after the fuzzy iteration")
    tol = data["params"]["tol"] * data["params"]["e_scale_used"]
    a1.axhspan(-tol, tol, color="#2ca02c", alpha=0.2, label="tolerance")
    a1.axhline(0, color="black", lw=0.8)
    a1.set_ylabel("e = ṡ₁max − ṡ₂max [1/s]")
    a1.set_xlabel("path parameter s [-]")
    a1.set_title("MVC difference between the robots")
    a1.grid(alpha=0.3)
    a1.legend(fontsize=8)
    zeta = np.asarray(data["zeta"])
    labels = {
        1: ("ζ1 = f1x", 0, 0, "-"),
        7: ("ζ7 = f2x", 3, 1, "-"),
        2: ("ζ2 = f1y", 1, 0, "--"),
        8: ("ζ8 = f2y", 4, 1, "--"),
    }
    for el in data["zeta_elements_driven"]:
        lab, col, robot, ls = labels[el]
        a2.plot(s, zeta[:, col], color=ROBOT_COLORS[robot], ls=ls, lw=1.8, label=lab)
    a2.set_ylabel("ζ [N]")
    a2.set_xlabel("path parameter s [-]")
    a2.set_title("Fuzzy ζ along the path")
    a2.grid(alpha=0.3)
    a2.legend(fontsize=8)
    return fig


def fig_fuzzy_sets() -> Figure:
    """The five membership functions on the normalised universe."""
    v = np.linspace(-1.2, 1.2, 961)
    mu = memberships(v)
    fig, ax = plt.subplots(figsize=(7, 3.2), layout="constrained")
    for k, term in enumerate(TERMS):
        ax.plot(
            v, mu[:, k], lw=2, label=term, color=TERM_COLORS[term] if term != "ZE" else "#555555"
        )
    ax.axvspan(-1.2, -1, color="#eeeeee")
    ax.axvspan(1, 1.2, color="#eeeeee")
    ax.set_xlabel("normalised input or output [-] (saturates outside [−1, 1])")
    ax.set_ylabel("membership μ [-]")
    ax.set_title("Fuzzy sets NB NS ZE PS PB")
    ax.set_ylim(-0.02, 1.08)
    ax.grid(alpha=0.3)
    fig.legend(ncol=5, fontsize=8, loc="outside lower center")  # never over a peak
    return fig


def fig_rules(
    tables: dict[str, RuleTable] | None = None,
    title: str = "Fuzzy rule tables of Fig. 8 (row AND column → output)",
) -> Figure:
    """Four rule tables (default: the paper's Fig. 8) as labelled grids."""
    tables = FIG8 if tables is None else tables
    fig, axes = plt.subplots(2, 2, figsize=(9, 8.4), layout="constrained")
    val = {t: k for k, t in enumerate(TERMS)}
    from matplotlib.colors import ListedColormap

    cmap = ListedColormap([TERM_COLORS[t] for t in TERMS])
    for ax, (name, tab) in zip(axes.ravel(), tables.items(), strict=True):
        grid = np.array([[val[c] for c in row] for row in tab.table])
        ax.imshow(grid, cmap=cmap, vmin=-0.5, vmax=4.5)
        for r in range(5):
            for c in range(5):
                term = tab.table[r][c]
                ax.text(
                    c,
                    r,
                    term,
                    ha="center",
                    va="center",
                    fontsize=11,
                    color="white" if term in ("NB", "PB") else "black",
                )
        ax.set_xticks(range(5), TERMS)
        ax.set_yticks(range(5), TERMS)
        ax.set_xlabel(tab.col_input)
        ax.set_ylabel(tab.row_input)
        ax.set_title(f"{tab.output} ({name.split('_')[1]} rule)")
    fig.suptitle(title)
    return fig


def figures_for(doc: dict[str, Any]) -> dict[str, Figure]:
    """Every figure that applies to this result, by file stem."""
    figs = {"mvc": fig_mvc(doc), "phase": fig_phase(doc)}
    adm = fig_admissible(doc)
    if adm is not None:
        figs["admissible"] = adm
    if doc["status"] == "ok":
        figs["torques"] = fig_torques(doc)
        figs["wrenches"] = fig_wrenches(doc)
    if doc["strategy"] == "fuzzy" and "strategy_data" in doc:
        figs["fuzzy"] = fig_fuzzy(doc)
        figs["fuzzy_sets"] = fig_fuzzy_sets()
        figs["fuzzy_rules"] = fig_rules()
        if any(el not in (1, 7) for el in doc["strategy_data"]["zeta_elements_driven"]):
            figs["fuzzy_rules_vertical"] = fig_rules(
                VERTICAL,
                "colift's vertical variant tables, not the paper's (row AND column → output)",
            )
    return figs


def write_figures(doc: dict[str, Any], out_dir: str | Path, prefix: str = "") -> list[Path]:
    """Save every figure as PNG and SVG in ``out_dir``; returns the paths written."""
    return _write_all(figures_for(doc), ensure_dir(out_dir), prefix)


def ensure_dir(out_dir: str | Path, field: str = "out") -> Path:
    """Create ``out_dir`` (and parents) or raise :class:`ResultFileError`."""
    from ..errors import ResultFileError

    out = Path(out_dir)
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise ResultFileError(
            f"{field}: cannot create directory {str(out)!r}: {exc.strerror}"
        ) from None
    return out


def write_compare_figures(docs: dict[str, dict[str, Any]], out_dir: str | Path) -> list[Path]:
    """Save :func:`compare_figures` as PNG and SVG in ``out_dir``."""
    return _write_all(compare_figures(docs), ensure_dir(out_dir, "plots"))


def _write_all(figs: dict[str, Figure], out: Path, prefix: str = "") -> list[Path]:
    from ..files import atomic_write_bytes

    paths = []
    for stem, fig in figs.items():
        for ext in ("png", "svg"):
            p = out / f"{prefix}{stem}.{ext}"
            atomic_write_bytes(p, figure_bytes(fig, ext))
            paths.append(p)
        plt.close(fig)
    return paths


def figure_bytes(fig: Figure, fmt: str = "png") -> bytes:
    import io

    buf = io.BytesIO()
    fig.savefig(buf, format=fmt, dpi=110)
    return buf.getvalue()


#: one colour and line style per strategy in every comparison figure
STRATEGY_STYLES = {
    "none": ("#555555", "-"),
    "optimal": ("#1b9e77", (0, (6, 2))),
    "fuzzy": ("#d95f02", (0, (2, 1.5))),
}
_MORE = ("#7570b3", "#e7298a", "#66a61e")


def _sstyle(name: str, k: int) -> tuple[str, Any]:
    return STRATEGY_STYLES.get(name, (_MORE[k % len(_MORE)], "-."))


def compare_figures(docs: dict[str, dict[str, Any]]) -> dict[str, Figure]:
    """Strategies on common axes: ṡ(s), ṡ(t), the common MVCs, and peak torque use.

    ``docs`` maps strategy name → result document (the same scenario and grid).
    Infeasible plans appear only in the MVC figure (they have no profile).
    """
    figs: dict[str, Figure] = {}
    ok = {n: d for n, d in docs.items() if d["status"] == "ok"}
    scen = next(iter(docs.values()))["scenario"] if docs else "?"

    def T(d: dict[str, Any]) -> str:
        return f"T = {d['traversal_time']:.4f} s"

    fig, ax = plt.subplots(figsize=(8, 4.6), layout="constrained")
    for k, (n, d) in enumerate(ok.items()):
        c, ls = _sstyle(n, k)
        ax.plot(d["s"], d["sdot"], color=c, ls=ls, lw=2.2, label=f"{n} ({T(d)})")
    ax.set_xlabel("path parameter s [-]")
    ax.set_ylabel("path velocity ṡ [1/s]")
    ax.set_title(f"Time-optimal ṡ(s) of each strategy — scenario {scen!r}")
    ax.set_xlim(0, 1)
    ax.set_ylim(bottom=0)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="upper left")
    figs["compare_sdot_s"] = fig

    fig, ax = plt.subplots(figsize=(8, 4.6), layout="constrained")
    for k, (n, d) in enumerate(ok.items()):
        c, ls = _sstyle(n, k)
        ax.plot(d["t"], d["sdot"], color=c, ls=ls, lw=2.2, label=f"{n} ({T(d)})")
        ax.plot([d["t"][-1]], [0], "o", color=c, ms=6)
    ax.set_xlabel("time t [s]")
    ax.set_ylabel("path velocity ṡ [1/s]")
    ax.set_title("ṡ(t): the area under each curve is the whole path (s = 1); dots mark T")
    ax.set_ylim(bottom=0)
    ax.set_xlim(left=0)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="upper left")
    figs["compare_sdot_t"] = fig

    fig, ax = plt.subplots(figsize=(8, 4.6), layout="constrained")
    for k, (n, d) in enumerate(docs.items()):
        c, ls = _sstyle(n, k)
        ax.plot(
            d["s"],
            d["mvc"]["common"],
            color=c,
            ls=ls,
            lw=2.2,
            label=f"{n} common MVC (area {_area(d):.3f} 1/s)",
        )
    ax.set_xlabel("path parameter s [-]")
    ax.set_ylabel("maximum velocity ṡ_max [1/s]")
    ax.set_title("Common MVC of each strategy (MVC area = ∫ ṡ_max ds)")
    ax.set_xlim(0, 1)
    ax.set_ylim(0, max((_top(d, [d["mvc"]["common"]]) for d in docs.values()), default=1.0))
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="lower center")
    figs["compare_mvc"] = fig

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
    figs["compare_torque_use"] = fig
    return figs


def _area(d: dict[str, Any]) -> float:
    s = np.asarray(d["s"], dtype=float)
    m = np.asarray(d["mvc"]["common"], dtype=float)
    return float(np.sum(0.5 * (m[1:] + m[:-1]) * np.diff(s)))


def fig_tradeoff(
    points: list[Any],
    references: dict[str, float | None],
    moment_limit: float = float("inf"),
) -> Figure:
    """``T_optimal`` against the internal-force limit, with the other strategies' T.

    ``points`` are :class:`~colift.analysis.TradeoffPoint`; the unlimited one is drawn
    at the internal force it actually uses. ``references``: strategy → T.
    """
    import math

    fig, ax = plt.subplots(figsize=(8, 4.8), layout="constrained")
    fin = [p for p in points if math.isfinite(p.internal_force) and p.traversal_time]
    ax.plot(
        [p.internal_force for p in fin],
        [p.traversal_time for p in fin],
        "o-",
        color=STRATEGY_STYLES["optimal"][0],
        lw=2,
        label="optimal, internal_force limit",
    )
    inf = [p for p in points if not math.isfinite(p.internal_force) and p.traversal_time]
    xmax = max([p.internal_force for p in fin] + [1.0])
    if inf:
        p = inf[0]
        ax.plot(
            [p.peak_internal_force],
            [p.traversal_time],
            "*",
            ms=15,
            color="#111111",
            ls="none",
            label=f"optimal, no limit: {p.traversal_time:.4f} s, "
            f"uses {p.peak_internal_force:.0f} N",
        )
        xmax = max(xmax, p.peak_internal_force)
    for k, (name, T) in enumerate(references.items()):
        if T:
            c, ls = _sstyle(name, k)
            ax.axhline(T, color=c, ls=ls, lw=1.6, label=f"{name}: {T:.4f} s")
    ax.set_xlim(-0.03 * xmax, 1.06 * xmax)
    ax.set_xlabel("internal_force limit [N] (|fx|, |fy| of each robot's internal wrench)")
    ax.set_ylabel("traversal time T [s]")
    mom = (
        "internal moments stay free (internal_moment not limited), even at 0 N"
        if not math.isfinite(moment_limit)
        else f"internal moments limited to {moment_limit:g} N·m"
    )
    ax.set_title(
        f"How hard may the grippers squeeze? Time against internal-force limit\n{mom}", fontsize=10
    )
    ax.grid(alpha=0.3)
    fig.legend(fontsize=8, ncol=2, loc="outside lower center")
    return fig
