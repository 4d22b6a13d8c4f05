"""The report's interactive 3-D view: one plan's page (:mod:`.view3d`) in a frame.

Kept apart from :mod:`.report` so that the report reaches it through one call.
"""

from __future__ import annotations

import html
import logging
from typing import Any

from ..results.document import scenario_of
from .view3d import view_html

log = logging.getLogger(__name__)

__all__ = ["view_section"]

#: the strategy whose plan the view shows, first found first
PREFERENCE = ("optimal", "fuzzy", "none")


def view_section(docs: dict[str, dict[str, Any]]) -> str:
    """A section with the 3-D view of the fastest kind of feasible plan (``optimal``
    if it is, else the first feasible of :data:`PREFERENCE`, else any), inlined as the
    ``srcdoc`` of an ``<iframe>`` (the page stays one offline file); a note when no
    plan is feasible."""
    ok = [n for n in (*PREFERENCE, *docs) if n in docs and docs[n].get("status") == "ok"]
    head = "<section id='view3d'><h2>The cell in 3-D</h2>"
    if not ok:
        return (
            head
            + "<div class='note bad'>No strategy found a feasible plan: nothing to show "
            "in 3-D.</div></section>"
        )
    name = ok[0]
    sc = scenario_of(docs[name])  # the cell's obstacles and floor drawn with it
    page = view_html(docs[name], sc.obstacles, sc.floor)
    log.info("report: 3-D view of %s, %.1f MB", name, len(page) / 1e6)
    return (
        head + f"<p>The plan of strategy <b>{html.escape(name)}</b>: drag to turn the view, "
        "scroll to zoom, the slider or play to move the arms (played slower than real "
        "time when the motion is shorter than 3 s). Yellow spheres are the tool frames, "
        "the small spheres on the panel its grasp points.</p>"
        "<iframe class='view3d' title='3-D view' style='width:100%;height:520px;"
        f'border:1px solid #ddd\' srcdoc="{html.escape(page, quote=True)}"></iframe>'
        "</section>"
    )
