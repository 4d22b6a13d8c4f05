"""The frozen result of a plan (:class:`PlanResult`)."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..scenario import Scenario
from ..topp.profile import SwitchingPoint
from .continuous import ContinuousCheck

__all__ = [
    "PlanResult",
]

#: a joint whose |τ|/U reaches this along the plan is reported as binding
BINDING = 1.0 - 1e-6


@dataclass(frozen=True)
class PlanResult:
    """A plan and everything measured along it.

    Arrays over the grid have ``N`` rows; ``sddot`` has ``N − 1`` (one per interval);
    ``sddot_end`` is the admissible ``s̈`` used for the torques at the last point.
    Per-robot arrays are stacked robot-first: ``torques[i]`` is robot ``i``'s (N, nj)
    (nj per robot); wrenches are (n, N, w), w = 3 ``(fx, fy, n)`` or 6.
    """

    scenario: Scenario
    strategy: str
    status: str
    message: str
    s_fail: float | None
    s: np.ndarray
    sdot: np.ndarray
    sddot: np.ndarray
    sddot_end: float
    t: np.ndarray
    traversal_time: float | None
    mvc_common: np.ndarray
    mvc_robots: dict[str, np.ndarray]
    mvc_capped: np.ndarray
    #: joint angles along the plan, (n, N, 3) [rad]
    q: np.ndarray
    torques: np.ndarray
    wrenches: np.ndarray
    internal: np.ndarray
    eta: np.ndarray
    #: internal wrench at each interval's right end, with that interval's s̈, (n, N − 1, 3)
    internal_end: np.ndarray
    switching: tuple[SwitchingPoint, ...]
    limit_checks: dict[str, dict[str, Any]]
    timings: dict[str, float]
    extras: dict[str, Any] = field(default_factory=dict)
    #: plain-language warnings about a feasible plan (e.g. it nearly stops mid-path)
    warnings: tuple[str, ...] = ()
    #: the continuous-time check (None when it was not run)
    continuous_check: ContinuousCheck | None = None
    #: TOPP-RA controllable sets ``[lo, hi]`` of ``ṡ²`` (N,) each; NaN where lost
    controllable: tuple[np.ndarray, np.ndarray] | None = None
    #: admissible ``s̈`` ``[min, max]`` at the planned ``ṡ`` by the stage rows, (N, 2)
    sddot_range: np.ndarray | None = None
    #: how near each payload the plan holds comes to the limits
    #: (:class:`~colift.planning.robust.PayloadPeak`, the nominal first); empty for a
    #: plan of the nominal panel alone (issue 19)
    payloads: tuple[Any, ...] = ()
    #: T of the same strategy for the nominal panel alone, where a plan holds a set of
    #: payloads and it was asked for (:func:`colift.planning.analysis.with_nominal`) [s]
    t_nominal: float | None = None
    #: joint velocities ``q̇ = q′ṡ`` [rad/s] and accelerations ``q̈ = q′s̈ + q″ṡ²``
    #: [rad/s²] at the grid points, (n, N, 3); at the last point ``s̈ = sddot_end``;
    #: zeros for an infeasible plan
    qd: np.ndarray | None = None
    qdd: np.ndarray | None = None
    #: the clearance check (:class:`~colift.planning.clearance.Clearance`, issue 21);
    #: ``None`` when it was not run (``collision_check`` off, or no motion)
    clearance: Any = None
    #: a smooth plan's (issue 20) ``s̈`` at the grid points (N,): linear in ``s`` between
    #: them (:mod:`colift.topp.smooth`); ``sddot`` then holds each interval's mean
    #: ``(ṡ²_{k+1} − ṡ²_k)/2Δ``. ``None``: a time-optimal plan (constant ``s̈`` per interval)
    sddot_nodes: np.ndarray | None = None
    #: a smooth plan's joint jerk [rad/s³] and torque rate [N·m/s] just after each grid
    #: point (the last: just before it), (n, N, nj) each; ``None`` otherwise
    qddd: np.ndarray | None = None
    tau_dot: np.ndarray | None = None

    @property
    def ok(self) -> bool:
        return self.status == "ok"

    def torque_use(self) -> np.ndarray:
        """``|τ| / U`` along the plan, (n, N, 3)."""
        U = np.array([r.torque_limits for r in self.scenario.robots])
        return np.abs(self.torques) / U[:, None, :]

    def rate_use(self) -> tuple[np.ndarray, np.ndarray]:
        """``|q̇| / v`` and ``|q̈| / a`` along the plan, (n, N, 3) each; 0 where unlimited."""
        out = []
        for arr, key in ((self.qd, "velocity_limits"), (self.qdd, "acceleration_limits")):
            lim = np.array(
                [
                    getattr(r, key) or (np.inf,) * n
                    for r, n in zip(self.scenario.robots, self.scenario.index.dofs, strict=True)
                ]
            )
            out.append(
                np.zeros_like(self.torques) if arr is None else np.abs(arr) / lim[:, None, :]
            )
        return out[0], out[1]

    def binding_joints(self) -> list[str]:
        """Joints that reach their torque limit somewhere on the plan, then those that
        reach a velocity or acceleration limit (``left.joint1 (velocity)``)."""
        if self.traversal_time is None:  # no motion (infeasible)
            return []
        labels = self.scenario.index.labels
        out = []
        for use, tag in zip(
            (self.torque_use(), *self.rate_use()),
            ("", " (velocity)", " (acceleration)"),
            strict=True,
        ):
            peak = np.concatenate(list(use.max(axis=1)))  # flat over joints
            out += [f"{lab}{tag}" for lab, p in zip(labels, peak, strict=True) if p >= BINDING]
        return out
