"""Figures of the fuzzy strategy: e(s) and ζ(s), the fuzzy sets, the rule tables."""

from __future__ import annotations

from typing import Any

import matplotlib

matplotlib.use("Agg")  # no display: figures are files

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402

from ..layout import WRENCH_COMPONENTS, RobotIndex  # noqa: E402
from ..strategies.fuzzy_engine import TERMS, RuleTable, memberships  # noqa: E402
from ..strategies.fuzzy_rules import FIG8  # noqa: E402
from .plot_style import ROBOT_COLORS, TERM_COLORS, _index  # noqa: E402

__all__ = ["fig_fuzzy", "fig_fuzzy_sets", "fig_rules", "zeta_column"]

#: the paper numbers ζ over two robots' full wrenches ``(f1, n1, f2, n2)``: element
#: ``e`` is component ``(e − 1) mod 6`` of robot ``(e − 1) // 6``
_PAPER_COMPONENTS = WRENCH_COMPONENTS[6]


def zeta_column(index: RobotIndex, element: int) -> tuple[int, int, str]:
    """``(column, robot, component)`` of the paper's ζ element ``element`` in a stacked
    wrench laid out by ``index`` (e.g. ζ7 = f2x: robot 1's ``fx``)."""
    robot, k = divmod(element - 1, len(_PAPER_COMPONENTS))
    comp = _PAPER_COMPONENTS[k]
    return index.wrench(robot).start + index.components.index(comp), robot, comp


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
    _same_note(a1, doc)  # after the title: it extends it
    zeta = np.asarray(data["zeta"])
    index = _index(doc)
    for el in data["zeta_elements_driven"]:
        col, robot, comp = zeta_column(index, el)
        lab = f"ζ{el} = {comp[0]}{robot + 1}{comp[1:]}"
        ls = "-" if comp.endswith("x") else "--"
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


def _same_note(ax: Any, doc: dict[str, Any]) -> None:
    """Say so on the figure where e after the iteration equals e before it at half the
    points or more: ζ did not change the robots' MVCs there (with ζ ≠ 0 and joint
    velocity limits set: they are bound by rows ζ does not enter)."""
    data = doc["strategy_data"]
    before = np.asarray(data["e_before"], dtype=float)
    after = np.asarray(data["e_after"], dtype=float)
    same = np.isclose(after, before, rtol=1e-9, atol=1e-12)
    if same.mean() < 0.5:  # a few points (e.g. the ends) where ζ happens not to act
        return
    try:
        from ..results.document import scenario_of

        rates = any(r.velocity_limits for r in scenario_of(doc).robots)
    except Exception:  # noqa: BLE001 - a document without a readable scenario
        rates = False
    where = "at every s" if same.all() else f"at {int(same.sum())} of {same.size} points"
    text = f"e after = e before {where}: ζ did not change the robots' MVCs there"
    moved = np.abs(np.asarray(data["zeta"], dtype=float)).max(axis=1) > 0
    if rates and np.any(moved & same):  # ζ moved, e did not: rows ζ does not enter bound
        text += "\nalthough ζ ≠ 0: the MVCs are bound by rows ζ does not enter (joint velocities)"
    ax.set_title(f"{ax.get_title()}\n{text}", fontsize=9, color="#7a5200")
