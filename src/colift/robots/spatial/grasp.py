"""Spatial grasp matrix, its pseudo-inverse and a smooth null-space basis (design.md §8).

``F = (F_1, …, F_n)``, ``F_i = (f_i, n_i)`` the wrench robot *i* exerts on the panel at
its grasp point, world axes, force first. ``W F = F₀`` (about the COM) with
``W = [W_1 … W_n]``, ``W_i = [[I₃, 0], [[r_i]×, I₃]]`` and ``r_i`` the grasp point minus
the COM (world). ``none``: ``F = W⁺F₀``; internal wrench ``F_int = Bη``,
``η ∈ ℝ^{6(n−1)}``.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from functools import cached_property

import numpy as np

from ...core.arrays import inv3
from ...core.path import PoseSamples
from ...core.pose import cross_rows, skew
from ...core.wrench import GraspMap
from ...core.wrench import null_basis as smooth_null_basis

__all__ = [
    "GraspMap",
    "SpatialGraspAction",
    "grasp_map_spatial",
    "grasp_matrix_spatial",
    "grasp_offsets",
    "grasp_pinv_spatial",
]


def grasp_offsets(
    ps: PoseSamples, com: Sequence[float] | np.ndarray, grasp_xyz: Sequence[Sequence[float]]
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
    and smooth along the grid (:func:`colift.core.wrench.null_basis`), for ``r`` (N, n, 3);
    ``P = I − W⁺W`` (N, 6n, 6n) is formed when asked for.

    ``null_basis=False`` leaves ``B`` NaN: for points where only given internal wrenches
    are evaluated (through ``P``), never chosen.
    """
    r = np.asarray(r, dtype=float)
    N, n, _ = r.shape
    W = grasp_matrix_spatial(r)
    Wpinv = grasp_pinv_spatial(r)
    if n == 1:
        B = np.zeros((N, 6, 0))
    elif null_basis:
        B = smooth_null_basis(W, Wpinv)
    else:
        B = np.full((N, 6 * n, 6 * (n - 1)), np.nan)
    return GraspMap(r=r, W=W, Wpinv=Wpinv, B=B)


@dataclass(frozen=True)
class SpatialGraspAction:
    """``W F`` and ``W⁺ v`` of the spatial grasp map in closed form, from ``r`` (M, n, 3)
    alone (:class:`colift.core.wrench.GraspAction`): no 6 × 6n matrix is formed.

    ``W F = (Σ f_i, Σ (r_i × f_i + n_i))``. ``W⁺ v = Wᵀ y`` with ``(WWᵀ) y = v`` solved
    by the Schur complement of :func:`grasp_pinv_spatial`: for ``v = (a, b)``,
    ``Σ y_b = b − c × a / n``, ``y_t = (a + c × y_b) / n``, and
    ``W_iᵀ y = (y_t − r_i × y_b, y_b)``, where ``c = Σ r_i`` and
    ``Σ = (n + Σ|r_i|² − |c|²/n) I − Σ r_i r_iᵀ + c cᵀ/n`` (symmetric positive definite,
    solved by its adjugate).
    """

    r: np.ndarray

    @cached_property
    def _schur(self) -> tuple[np.ndarray, tuple[np.ndarray, ...]]:
        """``c`` (M, 3) and the adjugate of ``Σ`` over its determinant, by its six
        entries ``xx, xy, xz, yy, yz, zz`` (each (M,)), component by component (the
        (M, 3, 3) products cost several times more at this size)."""
        r = self.r
        n = r.shape[1]
        c = r[:, 0].copy()
        for k in range(1, n):
            c += r[:, k]
        diag = n - np.einsum("mi,mi->m", c, c) / n
        for k in range(n):
            diag += np.einsum("mi,mi->m", r[:, k], r[:, k])

        def entry(i: int, j: int) -> np.ndarray:
            e = c[:, i] * c[:, j] / n
            for k in range(n):
                e -= r[:, k, i] * r[:, k, j]
            return e + diag if i == j else e

        xx, xy, xz, yy, yz, zz = (
            entry(i, j) for i, j in ((0, 0), (0, 1), (0, 2), (1, 1), (1, 2), (2, 2))
        )
        a, b, cc = yy * zz - yz * yz, xz * yz - xy * zz, xy * yz - xz * yy
        d, e, f = xx * zz - xz * xz, xy * xz - xx * yz, xx * yy - xy * xy
        det = xx * a + xy * b + xz * cc
        return c, tuple(v / det for v in (a, b, cc, d, e, f))

    def times(self, F: np.ndarray) -> np.ndarray:
        n = self.r.shape[1]
        out = np.zeros((F.shape[0], 6))
        for i in range(n):
            f = F[:, 6 * i : 6 * i + 3]
            out[:, :3] += f
            out[:, 3:] += cross_rows(self.r[:, i], f) + F[:, 6 * i + 3 : 6 * i + 6]
        return out

    def pinv_times(self, v: np.ndarray) -> np.ndarray:
        M, n, _ = self.r.shape
        c, (ixx, ixy, ixz, iyy, iyz, izz) = self._schur
        a = v[:, :3]
        w = v[:, 3:] - cross_rows(c, a) / n
        wx, wy, wz = w[:, 0], w[:, 1], w[:, 2]
        yb = np.empty((M, 3))
        yb[:, 0] = ixx * wx + ixy * wy + ixz * wz
        yb[:, 1] = ixy * wx + iyy * wy + iyz * wz
        yb[:, 2] = ixz * wx + iyz * wy + izz * wz
        yt = (a + cross_rows(c, yb)) / n
        out = np.empty((M, 6 * n))
        for i in range(n):
            out[:, 6 * i : 6 * i + 3] = yt - cross_rows(self.r[:, i], yb)
            out[:, 6 * i + 3 : 6 * i + 6] = yb
        return out

    @property
    def W(self) -> np.ndarray:
        """The matrix ``W`` (M, 6, 6n) (formed when asked for)."""
        return grasp_matrix_spatial(self.r)

    @property
    def Wpinv(self) -> np.ndarray:
        """The matrix ``W⁺`` (M, 6n, 6) (formed when asked for)."""
        return grasp_pinv_spatial(self.r)
