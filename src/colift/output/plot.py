"""Figures of a plan (matplotlib). Only the CLI, the report and users import this.

Every function takes a result document (the JSON of ``colift plan``) and returns a
:class:`matplotlib.figure.Figure`; :func:`write_figures` saves them as PNG and SVG.
Each robot keeps one colour in every figure (:data:`ROBOT_COLORS`). The figures live
by family in :mod:`.plot_mvc` (velocity limits), :mod:`.plot_loads` (torques and
wrenches), :mod:`.plot_payloads` (a payload set's torque use), :mod:`.plot_fuzzy` and
:mod:`.plot_compare`; this module gathers them.
"""

from __future__ import annotations

from collections.abc import Callable
from functools import partial
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")  # no display: figures are files

import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402

from ..strategies.fuzzy_rules import VERTICAL  # noqa: E402
from .plot_compare import compare_figures, fig_tradeoff  # noqa: E402
from .plot_fuzzy import fig_fuzzy, fig_fuzzy_sets, fig_rules  # noqa: E402
from .plot_joints import fig_accelerations, fig_torques, fig_velocities  # noqa: E402
from .plot_loads import fig_wrenches  # noqa: E402
from .plot_mvc import fig_admissible, fig_mvc, fig_phase  # noqa: E402
from .plot_payloads import fig_payload_torques  # noqa: E402
from .plot_smooth import fig_smooth  # noqa: E402
from .plot_style import (  # noqa: E402
    ROBOT_COLORS,
    STEP_COLOR,
    STRATEGY_STYLES,
    figure_bytes,
    robot_color,
    robot_style,
)

__all__ = [
    "ROBOT_COLORS",
    "STEP_COLOR",
    "STRATEGY_STYLES",
    "compare_figures",
    "ensure_dir",
    "fig_accelerations",
    "fig_admissible",
    "fig_fuzzy",
    "fig_fuzzy_sets",
    "fig_mvc",
    "fig_payload_torques",
    "fig_phase",
    "fig_rules",
    "fig_torques",
    "fig_tradeoff",
    "fig_velocities",
    "fig_wrenches",
    "figure_bytes",
    "figure_makers",
    "figures_for",
    "robot_color",
    "robot_style",
    "write_compare_figures",
    "write_figures",
]


def figures_for(doc: dict[str, Any]) -> dict[str, Figure]:
    """Every figure that applies to this result, by file stem."""
    figs = {stem: make() for stem, make in figure_makers(doc).items()}
    return {stem: fig for stem, fig in figs.items() if fig is not None}


def figure_makers(doc: dict[str, Any]) -> dict[str, Callable[[], Figure]]:
    """:func:`figures_for` not yet drawn: by file stem, a function that makes the figure
    (the report draws the joint figures one robot at a time and never calls those)."""
    figs: dict[str, Callable[[], Figure]] = {
        "mvc": partial(fig_mvc, doc),
        "phase": partial(fig_phase, doc),
    }
    if "controllable_sets" in doc and "sddot_range" in doc:  # else an older result file
        figs["admissible"] = partial(fig_admissible, doc)
    if doc["status"] == "ok":
        figs["torques"] = partial(fig_torques, doc)
        figs["velocities"] = partial(fig_velocities, doc)
        if any(v is not None for v in (doc.get("acceleration_limits") or {}).values()):
            figs["accelerations"] = partial(fig_accelerations, doc)
        figs["wrenches"] = partial(fig_wrenches, doc)
        if doc.get("payloads"):  # a plan of a payload set (issue 19)
            figs["payload_torques"] = partial(fig_payload_torques, doc)
        if doc.get("sddot_nodes") is not None:  # a smooth plan (issue 20)
            figs["smooth"] = partial(fig_smooth, doc)
    if doc["strategy"] == "fuzzy" and "strategy_data" in doc:
        figs["fuzzy"] = partial(fig_fuzzy, doc)
        figs["fuzzy_sets"] = fig_fuzzy_sets
        figs["fuzzy_rules"] = fig_rules
        if any(el not in (1, 7) for el in doc["strategy_data"]["zeta_elements_driven"]):
            figs["fuzzy_rules_vertical"] = partial(
                fig_rules,
                VERTICAL,
                "colift's vertical variant tables, not the paper's (row AND column → output)",
            )
    return figs


def write_figures(doc: dict[str, Any], out_dir: str | Path, prefix: str = "") -> list[Path]:
    """Save every figure as PNG and SVG in ``out_dir``, and the clearance along the plan
    where the result has one (:func:`~colift.output.plot_clearance.fig_clearance`,
    which computes the distances again); returns the paths written."""
    figs = figures_for(doc)
    if doc.get("clearance") is not None:
        from .plot_clearance import fig_clearance

        figs["clearance"] = fig_clearance(doc)
    return _write_all(figs, ensure_dir(out_dir), prefix)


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
