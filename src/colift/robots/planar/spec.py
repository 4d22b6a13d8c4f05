"""What a planar scenario gives: its robots (:class:`Robot`) and its panel path
(:class:`PanelPath`), with the units and defaults of docs/scenarios.md.

A :class:`PanelPath` validates itself on construction. A :class:`Robot` is plain data:
the scenario checks every robot it holds (:func:`colift.robots.planar.schema.check_robot`),
so that one built or replaced in code fails with the field a file would name
(``robots[2].torque_limits[1]``).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

from ...errors import ScenarioError
from ...fields import given, shown, vector

__all__ = ["MIN_PATH_MOVE", "N_LINKS", "PanelPath", "Robot"]

#: joints (and links) of every planar arm
N_LINKS = 3
#: a path whose poses all lie within this of the first one does not move [m] / [rad]
MIN_PATH_MOVE = 1e-9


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
    #: ``|q⃛_j| ≤ j_j`` [rad/s³] per joint (``inf``: unlimited); ``None``: none (issue 20)
    jerk_limits: tuple[float, ...] | None = None
    #: ``|τ̇_j| ≤ r_j`` [N·m/s] per joint (``inf``: unlimited); ``None``: none (issue 20)
    torque_rate_limits: tuple[float, ...] | None = None


@dataclass(frozen=True)
class PanelPath:
    """The panel COM path ``X_o(s) = (x, y, θ)``, ``s ∈ [0, 1]``, validated on
    construction: poses ``(x, y, θ)`` [m, m, rad], a ``line`` from its first to its
    second, a ``spline`` through two or more; they must not all be the same."""

    kind: Literal["line", "spline"]
    waypoints: tuple[tuple[float, float, float], ...]

    def __post_init__(self) -> None:
        wps = shown(self.waypoints)  # as a file gives them, for the messages
        if self.kind == "line":
            if not isinstance(wps, list) or len(wps) != 2:
                raise ScenarioError("path.waypoints", f"a line has a start and an end, got {wps!r}")
            names = ["path.start", "path.end"]
        elif self.kind == "spline":
            if not isinstance(wps, list) or len(wps) < 2:
                raise ScenarioError("path.waypoints", f"expected at least 2 waypoints, got {wps!r}")
            names = [f"path.waypoints[{i}]" for i in range(len(wps))]
        else:
            raise ScenarioError("path.kind", f"must be 'line' or 'spline', got {self.kind!r}")
        pts = tuple(vector(w, n, 3) for w, n in zip(wps, names, strict=True))
        move = max(abs(a - b) for p in pts[1:] for a, b in zip(p, pts[0], strict=True))
        if not move > MIN_PATH_MOVE:
            what = "start and end are" if self.kind == "line" else "all waypoints are"
            raise ScenarioError(
                "path",
                f"{what} the same pose {given(pts[0])} (they must differ by more than "
                f"{MIN_PATH_MOVE:g} m or rad): a path must move",
            )
        object.__setattr__(self, "waypoints", tuple((p[0], p[1], p[2]) for p in pts))
