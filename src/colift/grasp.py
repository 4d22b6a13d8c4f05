"""Panel wrench, grasp matrix, its pseudo-inverse and null space (eqs. 15–20).

``F = (F_1, …, F_n)``, ``F_i = (fx, fy, n)`` is the wrench robot *i* exerts on the
panel at its grasp point, in world axes. ``W F = F₀`` with
``W = [[I₂, 0, I₂, 0, …], [−r1y, r1x, 1, −r2y, r2x, 1, …]]``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .path import PathSamples
from .scenario import Scenario

__all__ = ["GraspMap", "PanelWrench", "grasp_map", "panel_wrench"]


@dataclass(frozen=True)
class PanelWrench:
    """``F₀ = A₀ s̈ + B₀ ṡ² + C₀`` (eq. 15, from Newton–Euler), each (N, 3) [N, N, N·m]."""

    A0: np.ndarray
    B0: np.ndarray
    C0: np.ndarray

    def at(self, sddot: np.ndarray, x: np.ndarray) -> np.ndarray:
        """``F₀`` for per-point ``s̈`` and ``ṡ²``, shape (N, 3)."""
        return self.A0 * sddot[:, None] + self.B0 * x[:, None] + self.C0


@dataclass(frozen=True)
class GraspMap:
    """Grasp matrix and friends on the grid.

    Attributes
    ----------
    r
        Grasp point minus panel COM, world axes, shape (N, n, 2) [m].
    W
        Grasp matrix, (N, 3, 3n).
    Wpinv
        Moore–Penrose inverse ``Wᵀ(WWᵀ)⁻¹`` (eq. 17 corrected), (N, 3n, 3).
    B
        Orthonormal basis of ``null(W)``, (N, 3n, 3n − 3); smooth in s.
    P
        Projector ``I − W⁺W`` onto ``null(W)`` (eq. 19), (N, 3n, 3n).
    """

    r: np.ndarray
    W: np.ndarray
    Wpinv: np.ndarray
    B: np.ndarray
    P: np.ndarray


def panel_wrench(sc: Scenario, ps: PathSamples) -> PanelWrench:
    """The wrench the robots must apply to the panel: ``(m(a_c + g e_y), I θ̈)``."""
    scale = np.array([sc.mass, sc.mass, sc.inertia])
    A0 = ps.dX * scale
    B0 = ps.ddX * scale
    C0 = np.zeros_like(A0)
    C0[:, 1] = sc.mass * sc.gravity
    return PanelWrench(A0=A0, B0=B0, C0=C0)


def _smooth_null_basis(P: np.ndarray) -> np.ndarray:
    """Orthonormal bases of ``range(P)`` that vary smoothly along the grid.

    Polar projection of the previous basis: ``B_k = P_k B (Bᵀ P_k B)^{-1/2}``, with a
    fixed reference (the SVD basis at s = 0) where that is well-conditioned.
    """
    n = P.shape[1]
    _, _, vt = np.linalg.svd(P[0])
    k = int(round(np.trace(P[0])))
    ref = vt[:k].T  # (n, k)

    def polar(Pk: np.ndarray, R: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        M = Pk @ R
        gram = np.swapaxes(M, -1, -2) @ M
        w, V = np.linalg.eigh(gram)
        inv_sqrt = (V / np.sqrt(np.maximum(w, 1e-300))[..., None, :]) @ np.swapaxes(V, -1, -2)
        return M @ inv_sqrt, w.min(axis=-1)

    B, wmin = polar(P, ref)
    if np.all(wmin > 0.25):
        return B
    out = np.empty((P.shape[0], n, k))  # the null space turns a lot: chain point to point
    cur = ref
    for i in range(P.shape[0]):
        cur, _ = polar(P[i], cur)
        out[i] = cur
    return out


def grasp_map(sc: Scenario, ps: PathSamples) -> GraspMap:
    """``W``, ``W⁺``, ``B`` and ``I − W⁺W`` at every grid point."""
    theta = ps.X[:, 2]
    c, s = np.cos(theta), np.sin(theta)
    n = len(sc.robots)
    N = theta.shape[0]
    r = np.empty((N, n, 2))
    W = np.zeros((N, 3, 3 * n))
    for i, rob in enumerate(sc.robots):
        px, py = rob.grasp
        r[:, i, 0] = c * px - s * py
        r[:, i, 1] = s * px + c * py
        W[:, 0, 3 * i] = 1.0
        W[:, 1, 3 * i + 1] = 1.0
        W[:, 2, 3 * i] = -r[:, i, 1]
        W[:, 2, 3 * i + 1] = r[:, i, 0]
        W[:, 2, 3 * i + 2] = 1.0
    Wt = np.swapaxes(W, 1, 2)
    Wpinv = Wt @ np.linalg.inv(W @ Wt)
    P = np.eye(3 * n)[None] - Wpinv @ W
    return GraspMap(r=r, W=W, Wpinv=Wpinv, B=_smooth_null_basis(P), P=P)
