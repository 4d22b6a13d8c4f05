"""Kinematic relations between the panel and each planar 3R arm (eqs. 1–12).

Conventions (design.md §2): ``q1`` from ``+x``, ``q2``, ``q3`` relative and
counter-clockwise; the tool point is the far end of link 3; the Jacobian is
world-aligned with rows ``(vx, vy, ω)``. ``′`` is ``d/ds``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ...core.arrays import inv3
from ...core.path import InPlaneSamples
from ...errors import SingularPoseError, UnreachablePoseError
from .spec import Robot

__all__ = [
    "JointPath",
    "forward_kinematics",
    "grasp_path",
    "inverse_kinematics",
    "joint_path",
    "tool_jacobian",
]

#: ``|sin q2|`` below this is treated as a singular pose (det J = L1 L2 sin q2).
SINGULAR_TOL = 1e-3
_REACH_TOL = 1e-12


@dataclass(frozen=True)
class JointPath:
    """One robot's joint path on the grid.

    Attributes
    ----------
    X, dX, ddX
        Tool pose ``(x, y, φ)`` and its s-derivatives, shape (N, 3) (eqs. 2–6).
    q, dq, ddq
        ``q``, ``q′ = J⁻¹X′`` and ``q″ = J⁻¹(X″ − J′q′)`` (eqs. 9–12, corrected), (N, 3).
    J
        World-aligned tool Jacobian, shape (N, 3, 3).
    """

    X: np.ndarray
    dX: np.ndarray
    ddX: np.ndarray
    q: np.ndarray
    dq: np.ndarray
    ddq: np.ndarray
    J: np.ndarray


def _rot(theta: np.ndarray, p: np.ndarray) -> np.ndarray:
    """``R(θ) p`` for every θ; shape (N, 2)."""
    c, s = np.cos(theta), np.sin(theta)
    return np.stack([c * p[0] - s * p[1], s * p[0] + c * p[1]], axis=-1)


def grasp_path(robot: Robot, ps: InPlaneSamples) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Tool pose of ``robot`` and its s-derivatives along the panel path (eq. 3).

    ``P_i = P_o + R(θ) p_i`` and ``φ_i = θ + grasp_angle_i``. Returns three (N, 3)
    arrays ``X, X′, X″``.
    """
    theta, dth, ddth = ps.X[:, 2], ps.dX[:, 2], ps.ddX[:, 2]
    r = _rot(theta, np.asarray(robot.grasp))  # R p, world
    sr = np.stack([-r[:, 1], r[:, 0]], axis=-1)  # S R p, S = [[0,-1],[1,0]]
    X = np.column_stack([ps.X[:, :2] + r, theta + robot.grasp_angle])
    dX = np.column_stack([ps.dX[:, :2] + dth[:, None] * sr, dth])
    ddX = np.column_stack([ps.ddX[:, :2] + ddth[:, None] * sr - (dth**2)[:, None] * r, ddth])
    return X, dX, ddX


def _distinct(value: float, lo: float, hi: float) -> tuple[str, str, str]:
    """``value``, ``lo``, ``hi`` with the fewest digits (at least 4) that show
    ``value`` outside ``[lo, hi]``: the message cannot contradict itself."""
    for digits in range(4, 18):
        v, a, b = (f"{x:.{digits}g}" for x in (value, lo, hi))
        if not float(a) <= float(v) <= float(b):
            break
    return v, a, b


def inverse_kinematics(robot: Robot, X: np.ndarray, s: np.ndarray) -> np.ndarray:
    """Closed-form IK of the planar 3R arm on its ``elbow`` branch.

    Parameters
    ----------
    X
        Tool poses ``(x, y, φ)``, shape (N, 3) [m, m, rad].
    s
        Path parameter of each pose, shape (N,); used only in error messages.

    Raises
    ------
    UnreachablePoseError, SingularPoseError
        Naming the robot and the first offending ``s``.
    """
    L1, L2, L3 = robot.link_lengths
    wx = X[:, 0] - L3 * np.cos(X[:, 2]) - robot.base[0]
    wy = X[:, 1] - L3 * np.sin(X[:, 2]) - robot.base[1]
    c2 = (wx**2 + wy**2 - L1**2 - L2**2) / (2.0 * L1 * L2)
    unreach = np.abs(c2) > 1.0 + _REACH_TOL
    s2 = robot.elbow * np.sqrt(1.0 - np.clip(c2, -1.0, 1.0) ** 2)
    sing = np.abs(s2) < SINGULAR_TOL
    bad = np.flatnonzero(unreach | sing)
    if bad.size:  # report the first offending point along the path
        k = bad[0]
        if unreach[k]:
            dist = float(np.hypot(wx[k], wy[k]))
            d, lo, hi = _distinct(dist, abs(L1 - L2), L1 + L2)
            raise UnreachablePoseError(
                robot.name,
                float(s[k]),
                f"wrist point at distance {d} m from the base is outside the reachable "
                f"annulus [{lo}, {hi}] m",
            )
        raise SingularPoseError(
            robot.name,
            float(s[k]),
            f"singular pose, |sin q2| = {abs(float(s2[k])):.3g} < {SINGULAR_TOL} "
            "(arm fully stretched or folded)",
        )
    c2 = np.clip(c2, -1.0, 1.0)
    q2 = np.arctan2(s2, c2)
    q1 = np.arctan2(wy, wx) - np.arctan2(L2 * s2, L1 + L2 * c2)
    q3 = X[:, 2] - q1 - q2
    return np.column_stack([q1, q2, q3])


def forward_kinematics(robot: Robot, q: np.ndarray) -> np.ndarray:
    """Joint and tool positions, shape (N, 4, 2): base, elbow 1, elbow 2, tool."""
    q = np.atleast_2d(q)
    phi = np.cumsum(q, axis=1)
    L = np.asarray(robot.link_lengths)
    seg = L[None, :, None] * np.stack([np.cos(phi), np.sin(phi)], axis=-1)
    pts = np.concatenate([np.zeros((q.shape[0], 1, 2)), np.cumsum(seg, axis=1)], axis=1)
    return pts + np.asarray(robot.base)


def tool_jacobian(robot: Robot, q: np.ndarray) -> np.ndarray:
    """World-aligned tool Jacobian, rows ``(vx, vy, ω)``, shape (N, 3, 3)."""
    phi = np.cumsum(q, axis=1)
    L = np.asarray(robot.link_lengths)
    lx = L * np.cos(phi)
    ly = L * np.sin(phi)
    # tool minus joint j = sum over links k >= j
    rx = np.cumsum(lx[:, ::-1], axis=1)[:, ::-1]
    ry = np.cumsum(ly[:, ::-1], axis=1)[:, ::-1]
    J = np.empty((q.shape[0], 3, 3))
    J[:, 0, :] = -ry
    J[:, 1, :] = rx
    J[:, 2, :] = 1.0
    return J


def _dJ_times_dq(robot: Robot, q: np.ndarray, dq: np.ndarray) -> np.ndarray:
    """``J′ q′ = J̇(q, q̇ = q′) q′``: the tool acceleration at zero joint acceleration."""
    phi = np.cumsum(q, axis=1)
    w = np.cumsum(dq, axis=1) ** 2
    L = np.asarray(robot.link_lengths)
    out = np.zeros_like(q)
    out[:, 0] = -np.sum(L * np.cos(phi) * w, axis=1)
    out[:, 1] = -np.sum(L * np.sin(phi) * w, axis=1)
    return out


def joint_path(robot: Robot, ps: InPlaneSamples) -> JointPath:
    """The robot's joint path and its s-derivatives over the whole grid (eqs. 3–12)."""
    X, dX, ddX = grasp_path(robot, ps)
    q = inverse_kinematics(robot, X, ps.s)
    J = tool_jacobian(robot, q)
    Jinv = inv3(J)
    dq = np.einsum("nij,nj->ni", Jinv, dX)
    ddq = np.einsum("nij,nj->ni", Jinv, ddX - _dJ_times_dq(robot, q, dq))
    return JointPath(X=X, dX=dX, ddX=ddX, q=q, dq=dq, ddq=ddq, J=J)
