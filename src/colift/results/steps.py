"""The steps between grid points of a result document (:func:`doc_steps`): the same
steps as the plan's warnings, for the figures.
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
