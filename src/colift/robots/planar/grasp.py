"""The planar grasp matrix and panel wrench (eqs. 15–17, design.md §2).

``F_i = (fx, fy, n)``; ``W = [W_1 … W_n]``, ``W_i = [[I₂, 0], [−r_iy, r_ix, 1]]``;
``null(W)`` has dimension ``3(n − 1)``. :func:`grasp_matrix` builds ``W`` from the grasp
offsets ``r_i`` for any number of robots. The grasp map depends on the grasp geometry
only; the panel's mass and inertia enter through :func:`panel_wrench` alone.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from ...core.path import InPlaneSamples
from ...core.wrench import GraspMap, PanelWrench, _smooth_null_basis, pinv_and_projector
from .spec import Robot

__all__ = [
    "grasp_map",
    "grasp_matrix",
    "grasp_offsets",
    "internal_part",
    "panel_wrench",
]


def panel_wrench(
    mass: float,
    inertia: float,
    gravity: float,
    ps: InPlaneSamples,
    com: Sequence[float] = (0.0, 0.0),
    ref: Sequence[float] = (0.0, 0.0),
) -> PanelWrench:
    """The wrench the robots must apply to the panel: ``(m(a_c + g e_y), I θ̈)``, its
    moment about the point ``ref`` of the panel frame (eq. 15).

    ``mass`` [kg], ``inertia`` about the COM [kg·m²], ``gravity`` [m/s²]; ``com`` and
    ``ref`` in the panel frame [m] (the path is the panel frame's). With the COM at
    ``c_w = R(θ)c`` from the frame's origin, ``a_c = p_c′ s̈ + p_c″ ṡ²`` where
    ``p_c′ = p′ + θ′ J c_w`` and ``p_c″ = p″ + θ″ J c_w − θ′² c_w`` (``J`` the rotation
    by +90°); the moment about ``ref`` adds ``(c_w − R(θ)ref) × f``.
    """
    scale = np.array([mass, mass, inertia])
    if not (np.any(com) or np.any(ref)):  # the COM is the path's point (the paper's case)
        A0 = ps.dX * scale
        B0 = ps.ddX * scale
        C0 = np.zeros_like(A0)
        C0[:, 1] = mass * gravity
        return PanelWrench(A0=A0, B0=B0, C0=C0)
    dth, ddth = ps.dX[:, 2], ps.ddX[:, 2]
    trig = _trig(ps)
    cw = _rotate_by(trig, np.asarray(com, dtype=float))
    jc = np.stack([-cw[:, 1], cw[:, 0]], axis=1)
    A0 = np.empty_like(ps.dX)
    B0 = np.empty_like(ps.ddX)
    A0[:, :2] = mass * (ps.dX[:, :2] + dth[:, None] * jc)
    B0[:, :2] = mass * (ps.ddX[:, :2] + ddth[:, None] * jc - (dth * dth)[:, None] * cw)
    A0[:, 2] = inertia * dth
    B0[:, 2] = inertia * ddth
    C0 = np.zeros_like(A0)
    C0[:, 1] = mass * gravity
    d = cw - _rotate_by(trig, np.asarray(ref, dtype=float))
    for M in (A0, B0, C0):
        M[:, 2] += d[:, 0] * M[:, 1] - d[:, 1] * M[:, 0]
    return PanelWrench(A0=A0, B0=B0, C0=C0)


def _rotate_by(trig: tuple[np.ndarray, np.ndarray], v: np.ndarray) -> np.ndarray:
    """``R(θ) v`` for a panel-frame vector ``v`` (2,) with ``trig = (cos θ, sin θ)``,
    (N, 2)."""
    c, s = trig
    return np.stack([c * v[0] - s * v[1], s * v[0] + c * v[1]], axis=1)


def _trig(ps: InPlaneSamples) -> tuple[np.ndarray, np.ndarray]:
    """``cos θ``, ``sin θ`` of the path's samples, kept with them (every payload's panel
    wrench at the same samples needs them)."""
    got = ps.__dict__.get("_trig")
    if got is None:
        th = ps.X[:, 2]
        got = (np.cos(th), np.sin(th))
        object.__setattr__(ps, "_trig", got)
    return got  # type: ignore[no-any-return]


def grasp_offsets(grasps: np.ndarray, theta: np.ndarray) -> np.ndarray:
    """``r_i = R(θ) p_i``: grasp point minus COM in world axes, (M, N, 2) [m].

    ``grasps`` (N, 2) are the panel-frame offsets ``p_i``, ``theta`` (M,) the angles.
    """
    c, s = np.cos(theta)[:, None], np.sin(theta)[:, None]
    px, py = grasps[None, :, 0], grasps[None, :, 1]
    return np.stack([c * px - s * py, s * px + c * py], axis=-1)


def grasp_matrix(r: np.ndarray) -> np.ndarray:
    """``W = [W_1 … W_N]``, ``W_i = [[I₂, 0], [−r_iy, r_ix, 1]]``, (M, 3, 3N).

    ``r`` (M, N, 2): each robot's grasp offset ``r_i`` in world axes.
    """
    M, n, _ = r.shape
    W = np.zeros((M, 3, 3 * n))
    for i in range(n):
        W[:, 0, 3 * i] = 1.0
        W[:, 1, 3 * i + 1] = 1.0
        W[:, 2, 3 * i] = -r[:, i, 1]
        W[:, 2, 3 * i + 1] = r[:, i, 0]
        W[:, 2, 3 * i + 2] = 1.0
    return W


def internal_part(F: np.ndarray, r: np.ndarray) -> np.ndarray:
    """``(I − W⁺W) F``: the internal part of stacked wrenches ``F`` (M, 3N) at offsets
    ``r`` (M, N, 2); (M, 3N)."""
    W = grasp_matrix(r)
    return F - np.einsum("mij,mj->mi", np.linalg.pinv(W), np.einsum("mij,mj->mi", W, F))


def grasp_map(
    robots: Sequence[Robot], ps: InPlaneSamples, com: Sequence[float] = (0.0, 0.0)
) -> GraspMap:
    """``W``, ``W⁺``, ``B`` and ``I − W⁺W`` at every grid point, for any number of robots,
    about the COM ``com`` (panel frame [m])."""
    grasps = np.array([rob.grasp for rob in robots], dtype=float) - np.asarray(com, float)
    r = grasp_offsets(grasps, ps.X[:, 2])
    W = grasp_matrix(r)
    Wpinv, P = pinv_and_projector(W)
    return GraspMap(r=r, W=W, Wpinv=Wpinv, B=_smooth_null_basis(P), projector=P)
