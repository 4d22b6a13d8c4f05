"""The figures' common look and helpers: each robot's colour and line style, each
strategy's, and the small pieces several figure families share."""

from __future__ import annotations

import io
from typing import Any

import matplotlib

matplotlib.use("Agg")  # no display: figures are files

import numpy as np  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402

from ..layout import RobotIndex  # noqa: E402

__all__ = [
    "COMMON_COLOR",
    "ROBOT_COLORS",
    "ROBOT_STYLES",
    "ROBOT_WIDTHS",
    "STEP_COLOR",
    "STRATEGY_STYLES",
    "TERM_COLORS",
    "figure_bytes",
    "robot_color",
    "robot_style",
]

ROBOT_COLORS = ("#1f77b4", "#d62728", "#2ca02c", "#9467bd")
#: colours of robots 5, 6, … (after :data:`ROBOT_COLORS`), then repeated
_MORE_COLORS = ("#ff7f0e", "#8c564b", "#e377c2", "#17becf", "#bcbd22", "#7f7f7f")
#: line styles of the robots: a solid line and a dashed one, so coincident curves
#: of two robots remain two visible curves (the dashes show the one beneath)
ROBOT_STYLES = ("-", (0, (5, 3)), "-.", ":")
ROBOT_WIDTHS = (2.6, 1.5, 1.5, 1.5)

COMMON_COLOR = "#222222"
TERM_COLORS = {"NB": "#2166ac", "NS": "#92c5de", "ZE": "#f7f7f7", "PS": "#f4a582", "PB": "#b2182b"}
#: the marks of steps between neighbouring grid points
STEP_COLOR = "#e7298a"

#: one colour and line style per strategy in every comparison figure
STRATEGY_STYLES = {
    "none": ("#555555", "-"),
    "optimal": ("#1b9e77", (0, (6, 2))),
    "fuzzy": ("#d95f02", (0, (2, 1.5))),
}
_MORE = ("#7570b3", "#e7298a", "#66a61e")


def robot_color(i: int) -> str:
    """Robot ``i``'s colour in every figure and animation, for any number of robots."""
    palette = ROBOT_COLORS + _MORE_COLORS
    return palette[i % len(palette)]


def robot_style(i: int) -> Any:
    """Robot ``i``'s line style (with its colour, two cues per robot)."""
    return ROBOT_STYLES[i % len(ROBOT_STYLES)]


def _sstyle(name: str, k: int) -> tuple[str, Any]:
    return STRATEGY_STYLES.get(name, (_MORE[k % len(_MORE)], "-."))


def _names(doc: dict[str, Any]) -> list[str]:
    return list(doc["torques"])


def _joint_title(jn: str) -> str:
    """``joint2`` → ``joint 2`` (colift's own joint names); named joints (a URDF's) as
    they are."""
    return f"joint {jn[5:]}" if jn.startswith("joint") and jn[5:].isdigit() else jn


def _index(doc: dict[str, Any]) -> RobotIndex:
    """The joint and wrench layout of the scenario the document embeds; without a
    readable scenario, the layout of the joint and wrench counts the document shows
    (with the default joint names ``joint1 …``)."""
    try:
        from ..results.document import scenario_of

        return scenario_of(doc).index
    except Exception:  # noqa: BLE001 - a document without a readable scenario
        names = _names(doc)
        dofs = tuple(np.asarray(doc["torques"][n]).shape[1] for n in names)
        w = np.asarray(doc["wrenches"][names[0]]).shape[1] if "wrenches" in doc else 3
        return RobotIndex(tuple(names), dofs, w)


def _joint_names(doc: dict[str, Any]) -> dict[str, list[str]]:
    """Each robot's joint names (:attr:`RobotIndex.labels` of :func:`_index`)."""
    ix = _index(doc)
    return {
        n: [lab.split(".", 1)[1] for lab in ix.labels[ix.joints(i)]] for i, n in enumerate(ix.names)
    }


def _halo(ax: Any, x: Any, y: Any, label: str, lw: float = 7.0) -> None:
    """The common MVC as a wide light band under the robots' thinner curves, so a
    robot curve that coincides with it stays visible on top of it."""
    ax.plot(
        x, y, color=COMMON_COLOR, lw=lw, alpha=0.22, solid_capstyle="butt", zorder=1, label=label
    )
    ax.plot(x, y, color=COMMON_COLOR, lw=1.0, zorder=1.5)


def _eta_free(doc: dict[str, Any]) -> bool:
    """True when the common MVC lies above the robots' lower envelope somewhere: then it
    chose η anew at each ṡ (``optimal``) and the robots' curves, with η frozen to the
    plan's, are no bounds of it."""
    robots = np.array([doc["mvc"]["robots"][n] for n in _names(doc)], dtype=float)
    common = np.asarray(doc["mvc"]["common"], dtype=float)
    return bool(np.any(common > robots.min(axis=0) * (1 + 1e-6) + 1e-9))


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


def _nan(v: Any) -> np.ndarray:
    return np.array([np.nan if x is None else x for x in v], dtype=float)


def _step_label(done: list[bool], of: str) -> str:
    if done and done[0]:
        return "_nolegend_"
    done[:] = [True]
    from ..planning.diagnostics import STEP_FRACTION

    return f"step > {100 * STEP_FRACTION:.0f} % of {of} between two grid points (see warnings)"


def _area(d: dict[str, Any]) -> float:
    s = np.asarray(d["s"], dtype=float)
    m = np.asarray(d["mvc"]["common"], dtype=float)
    return float(np.sum(0.5 * (m[1:] + m[:-1]) * np.diff(s)))


def figure_bytes(fig: Figure, fmt: str = "png") -> bytes:
    """The figure saved in ``fmt`` (``png``, ``svg``) at 110 dpi."""
    buf = io.BytesIO()
    fig.savefig(buf, format=fmt, dpi=110)
    return buf.getvalue()
