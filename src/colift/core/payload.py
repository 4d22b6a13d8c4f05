"""One panel a plan must hold (issue 19): its mass, centre of mass and inertia.

A plan holds for a *set* of payloads (:attr:`colift.scenario.Scenario.payloads`): the
nominal panel first, then the explicit cases and the corners of the uncertainty box.
Each robot kind reads ``com`` and ``inertia`` in its own form (its ``check_payload``):
a COM ``(x, y)`` in the panel frame and a moment about the panel's normal for arms in
the vertical plane, a COM ``(x, y, z)`` and a 3×3 matrix in panel axes for URDF chains.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

__all__ = ["Payload"]


@dataclass(frozen=True)
class Payload:
    """Mass [kg], COM in the panel frame [m] and inertia about the COM [kg·m²]."""

    mass: float
    com: tuple[float, ...]
    inertia: Any

    def as_dict(self) -> dict[str, Any]:
        """The payload as a result file writes it."""
        inertia = self.inertia
        if isinstance(inertia, tuple):
            inertia = [list(r) for r in inertia]
        return {"mass": self.mass, "com": list(self.com), "inertia": inertia}
