"""Spatial grasp matrix, its pseudo-inverse and a smooth null-space basis (design.md §8).

``F = (F_1, …, F_n)``, ``F_i = (f_i, n_i)`` the wrench robot *i* exerts on the panel at
its grasp point, world axes, force first. ``W F = F₀`` (about the COM) with
``W = [W_1 … W_n]``, ``W_i = [[I₃, 0], [[r_i]×, I₃]]`` and ``r_i`` the grasp point minus
the COM (world). ``none``: ``F = W⁺F₀``; internal wrench ``F_int = Bη``,
``η ∈ ℝ^{6(n−1)}``.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from ..grasp import GraspMap, _smooth_null_basis
from ..kinematics import inv3
from .path import PathSamples3D
from .pose import skew

__all__ = [
    "GraspMap",
    "grasp_map_spatial",
    "grasp_matrix_spatial",
    "grasp_offsets",
    "grasp_pinv_spatial",
]


def grasp_offsets(
    ps: PathSamples3D, com: Sequence[float] | np.ndarray, grasp_xyz: Sequence[Sequence[float]]
) -> np.ndarray:
    """``r_i(s) = R(s)(g_i − com)``: grasp points minus COM in world, (N, n, 3) [m].

    ``grasp_xyz`` holds each robot's grasp position in the panel frame, (n, 3).
    """
    g = np.asarray(grasp_xyz, dtype=float) - np.asarray(com, dtype=float)  # (n, 3)
    return np.einsum("nij,kj->nki", ps.R, g)


def grasp_matrix_spatial(r: np.ndarray) -> np.ndarray:
    """``W = [W_1 … W_n]`` (N, 6, 6n), ``W_i = [[I₃, 0], [[r_i]×, I₃]]``, for ``r`` (N, n, 3)."""
    r = np.asarray(r, dtype=float)
    N, n, _ = r.shape
    W = np.zeros((N, 6, 6 * n))
    eye = np.eye(3)
    for i in range(n):
        W[:, :3, 6 * i : 6 * i + 3] = eye
        W[:, 3:, 6 * i : 6 * i + 3] = skew(r[:, i])
        W[:, 3:, 6 * i + 3 : 6 * i + 6] = eye
    return W


def grasp_pinv_spatial(r: np.ndarray) -> np.ndarray:
    """``W⁺ = Wᵀ(WWᵀ)⁻¹`` (N, 6n, 6) for ``r`` (N, n, 3), in closed form.

    ``WWᵀ = [[nI, −A], [A, C]]`` with ``A = [c]×``, ``c = Σ r_i`` and
    ``C = nI + Σ(|r_i|²I − r_i r_iᵀ)``; its inverse by the Schur complement
    ``Σ = C + A²/n`` (3×3, positive definite, inverted by its adjugate):
    ``[[I/n − AΣ⁻¹A/n², AΣ⁻¹/n], [−Σ⁻¹A/n, Σ⁻¹]]``. Then ``W_iᵀ(WWᵀ)⁻¹`` is
    ``[[G_t − [r_i]× G_b], [G_b]]`` for the top and bottom row blocks ``G_t``, ``G_b``.
    About a sixth of the cost of LAPACK inverses and products (tested against
    ``numpy.linalg.pinv``).
    """
    r = np.asarray(r, dtype=float)
    N, n, _ = r.shape
    c = r.sum(axis=1)
    A = skew(c)
    eye = np.eye(3)
    rr = np.einsum("nki,nkj->nij", r, r)  # Σ r_i r_iᵀ
    C = (n + np.einsum("nkk->n", rr))[:, None, None] * eye - rr
    Sig = C + (A @ A) / n
    Si = inv3(Sig)
    G = np.empty((N, 6, 6))
    SiA = Si @ A
    G[:, :3, :3] = eye / n - (A @ SiA) / (n * n)
    G[:, :3, 3:] = (A @ Si) / n
    G[:, 3:, :3] = -SiA / n
    G[:, 3:, 3:] = Si
    out = np.empty((N, 6 * n, 6))
    Gt, Gb = G[:, :3], G[:, 3:]
    for i in range(n):
        out[:, 6 * i : 6 * i + 3] = Gt - skew(r[:, i]) @ Gb
        out[:, 6 * i + 3 : 6 * i + 6] = Gb
    return out


def grasp_map_spatial(r: np.ndarray, null_basis: bool = True) -> GraspMap:
    """``W`` (N, 6, 6n), ``W⁺ = Wᵀ(WWᵀ)⁻¹`` (N, 6n, 6), ``B`` (N, 6n, 6(n−1)) orthonormal
    and smooth along the grid, ``P = I − W⁺W`` (N, 6n, 6n), for ``r`` (N, n, 3).

    ``null_basis=False`` leaves ``B`` NaN (a third of the cost): for points where only
    given internal wrenches are evaluated (through ``P``), never chosen.
    """
    r = np.asarray(r, dtype=float)
    N, n, _ = r.shape
    W = grasp_matrix_spatial(r)
    Wpinv = grasp_pinv_spatial(r)
    P = np.eye(6 * n)[None] - Wpinv @ W
    if n == 1:
        B = np.zeros((N, 6, 0))
    else:
        B = _smooth_null_basis(P) if null_basis else np.full((N, 6 * n, 6 * (n - 1)), np.nan)
    return GraspMap(r=r, W=W, Wpinv=Wpinv, B=B, P=P)
