"""What a plan's arrays say about themselves: admissible s̈ and steps between grid points.

Pure numpy on arrays (no matplotlib, no planning): :func:`sddot_bounds` is called by
:func:`colift.plan` to store the admissible ``s̈`` along the profile, :func:`find_steps`
by ``plan()`` (via :func:`step_warnings`) and by the figures (via :func:`doc_steps`),
so the warnings and the marks in the figures are the same steps.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ..planning.diagnostics import Step, _steps_of

__all__ = [
    "doc_steps",
]


def doc_steps(doc: dict[str, Any]) -> list[Step]:
    """The steps of a result document (what the figures mark)."""
    if doc.get("status") != "ok":
        return []
    from .document import scenario_of

    sc = scenario_of(doc)
    names = [r.name for r in sc.robots]
    tau = np.stack([np.asarray(doc["torques"][n], dtype=float) for n in names])
    internal = np.stack([np.asarray(doc["internal_wrenches"][n], dtype=float) for n in names])
    return _steps_of(sc, np.asarray(doc["s"], dtype=float), tau, internal)
