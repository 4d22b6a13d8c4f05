"""Scenario files: schema, validation and the immutable :class:`Scenario`.

A scenario is a TOML file (schema in the README). :func:`load_scenario` accepts
the name of an embedded scenario (``"paper"``) or a path. Unknown fields are an
error, not a warning: a misspelt optional field would otherwise be silently
replaced by its default.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    pass

__all__ = [
    "PanelPath",
    "Robot",
]


@dataclass(frozen=True)
class Robot:
    """One planar 3R arm. Lengths [m], masses [kg], inertias [kg·m²], torques [N·m]."""

    name: str
    base: tuple[float, float]
    link_lengths: tuple[float, ...]
    link_masses: tuple[float, ...]
    link_com: tuple[float, ...]
    link_inertia: tuple[float, ...]
    torque_limits: tuple[float, ...]
    friction: tuple[float, ...]
    grasp: tuple[float, float]
    grasp_angle: float
    elbow: int
    #: ``|q̇_j| ≤ v_j`` [rad/s] per joint (``inf``: unlimited); ``None``: no velocity rows
    velocity_limits: tuple[float, ...] | None = None
    #: ``|q̈_j| ≤ a_j`` [rad/s²] per joint (``inf``: unlimited); ``None``: none
    acceleration_limits: tuple[float, ...] | None = None


@dataclass(frozen=True)
class PanelPath:
    """The panel COM path ``X_o(s) = (x, y, θ)``, ``s ∈ [0, 1]``."""

    kind: str  # "line" | "spline"
    waypoints: tuple[tuple[float, float, float], ...]
