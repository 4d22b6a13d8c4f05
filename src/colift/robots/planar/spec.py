"""What a planar scenario gives: its robots (:class:`Robot`), with the units and defaults
of docs/scenarios.md. Its panel path is the in-plane restriction of the one path type
(:meth:`colift.core.path.PanelPath.from_plane`).

A :class:`Robot` is plain data:
the scenario checks every robot it holds (:func:`colift.robots.planar.schema.check_robot`),
so that one built or replaced in code fails with the field a file would name
(``robots[2].torque_limits[1]``).
"""

from __future__ import annotations

from dataclasses import dataclass

__all__ = ["N_LINKS", "Robot"]

#: joints (and links) of every planar arm
N_LINKS = 3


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
    #: each link's radius [m]: the link is a capsule of this radius around the segment
    #: between its joints (the clearance check, issue 21); ``None``: 0.05 of its length
    #: (:data:`~colift.robots.planar.collision.LINK_RADIUS_FRACTION`)
    link_radius: tuple[float, ...] | None = None
    #: ``|q⃛_j| ≤ j_j`` [rad/s³] per joint (``inf``: unlimited); ``None``: none (issue 20)
    jerk_limits: tuple[float, ...] | None = None
    #: ``|τ̇_j| ≤ r_j`` [N·m/s] per joint (``inf``: unlimited); ``None``: none (issue 20)
    torque_rate_limits: tuple[float, ...] | None = None

