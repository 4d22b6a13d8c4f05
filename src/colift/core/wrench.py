"""The panel wrench, the grasp map and its null space, for any robot kind (eqs. 15–20).

``F = (F_1, …, F_n)``, ``F_i`` the wrench robot *i* exerts on the panel at its grasp
point, in world axes, robot by robot; ``W F = F₀``. :class:`GraspMap` holds ``W``,
``W⁺`` and a smooth orthonormal basis ``B`` of ``null(W)`` on a grid;
:class:`GraspAction` applies ``W`` and ``W⁺`` at any points without ``B``. Each kind
builds its ``W`` (``RobotKind.grasp_map``); the pseudo-inverse and the null basis are
computed here, once for every kind.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

import numpy as np

from .arrays import inv3

__all__ = [
    "GraspAction",
    "GraspMap",
    "MatrixGraspAction",
    "PanelWrench",
    "grasp_pinv",
    "null_basis",
    "pinv_and_projector",
    "projector",
]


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
    projector
        ``P`` where it was formed to find ``B`` (w = 3 robots), else ``None``.
    """

    r: np.ndarray
    W: np.ndarray
    Wpinv: np.ndarray
    B: np.ndarray
    projector: np.ndarray | None = None

    @property
    def P(self) -> np.ndarray:
        """Projector ``I − W⁺W`` onto ``null(W)`` (eq. 19), (N, 3n, 3n) (formed when
        asked for unless ``projector`` holds it)."""
        return self.projector if self.projector is not None else projector(self.W, self.Wpinv)


class GraspAction(Protocol):
    """``W`` and ``W⁺`` as maps on wrenches at M points, without forming them where a
    closed form is cheaper (the continuous-time check between grid points)."""

    def times(self, F: np.ndarray) -> np.ndarray:
        """``W F``: the robots' wrenches ``F`` (M, w·n) → the net wrench (M, w)."""
        ...

    def pinv_times(self, v: np.ndarray) -> np.ndarray:
        """``W⁺ v``: a net wrench ``v`` (M, w) → the least-norm robots' wrenches (M, w·n)."""
        ...

    @property
    def W(self) -> np.ndarray:
        """The matrix ``W`` (M, w, w·n)."""
        ...

    @property
    def Wpinv(self) -> np.ndarray:
        """The matrix ``W⁺`` (M, w·n, w)."""
        ...


@dataclass(frozen=True)
class MatrixGraspAction:
    """:class:`GraspAction` by the matrices ``W`` (M, w, w·n) and ``W⁺`` (M, w·n, w)."""

    W: np.ndarray
    Wpinv: np.ndarray

    def times(self, F: np.ndarray) -> np.ndarray:
        return np.einsum("mij,mj->mi", self.W, F)

    def pinv_times(self, v: np.ndarray) -> np.ndarray:
        return np.einsum("mij,mj->mi", self.Wpinv, v)


def _gram(Y: np.ndarray) -> np.ndarray:
    """``YᵀY`` of every ``Y`` (N, n, k): a batched matmul on a transposed view is about 3x
    dearer than on a contiguous copy."""
    return np.ascontiguousarray(np.swapaxes(Y, 1, 2)) @ Y


def _polar_newton_schulz(M: np.ndarray, max_iter: int = 40) -> np.ndarray | None:
    """The polar factor ``M (MᵀM)^{-1/2}`` of every ``M`` (N, n, k) by the Newton–Schulz
    iteration ``Y ← Y (3I − YᵀY)/2``, or ``None`` where it is not certain to converge.

    With ``‖I − MᵀM‖_F < 3/4`` every singular value of ``M`` lies in ``(1/2, √(7/4))``
    (so the eigenvalues of ``MᵀM`` exceed 1/4, the test of the eigen-decomposition route)
    and the iteration converges quadratically to the same factor; it stops when
    ``‖I − YᵀY‖`` is at round-off. Batched matrix products only: several times cheaper
    than a batched ``eigh`` for ``k = 6``.
    """
    k = M.shape[2]
    eye = np.eye(k)
    Y = M
    G = _gram(Y)
    D = G - eye
    if not np.all(np.einsum("nij,nij->n", D, D) < 0.75**2):
        return None
    for _ in range(max_iter):
        Y = Y @ (1.5 * eye - 0.5 * G)
        G = _gram(Y)
        if np.max(np.abs(G - eye)) < 1e-14:
            return Y
    return None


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

    fast = _polar_newton_schulz(P @ ref)
    if fast is not None:
        return fast
    B, wmin = polar(P, ref)
    if np.all(wmin > 0.25):
        return B
    out = np.empty((P.shape[0], n, k))  # the null space turns a lot: chain point to point
    cur = ref
    for i in range(P.shape[0]):
        cur, _ = polar(P[i], cur)
        out[i] = cur
    return out


def grasp_pinv(W: np.ndarray) -> np.ndarray:
    """``W⁺ = Wᵀ(WWᵀ)⁻¹`` (M, c, r) of full-row-rank ``W`` (M, r, c) (what the
    continuous-time check needs between grid points)."""
    Wt = np.ascontiguousarray(np.swapaxes(W, 1, 2))  # batched matmul on a view: 3x dearer
    WWt = W @ Wt
    return Wt @ (inv3(WWt) if W.shape[1] == 3 else np.linalg.inv(WWt))


def projector(W: np.ndarray, Wpinv: np.ndarray) -> np.ndarray:
    """``P = I − W⁺W`` (M, c, c) for ``W`` (M, r, c) and its ``W⁺`` (M, c, r)."""
    P = Wpinv @ W
    np.negative(P, out=P)  # I − W⁺W in place: a fresh array for the subtraction costs more
    d = np.arange(W.shape[2])
    P[:, d, d] += 1.0
    return P


def pinv_and_projector(W: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``W⁺ = Wᵀ(WWᵀ)⁻¹`` (M, c, r) and ``P = I − W⁺W`` (M, c, c) of full-row-rank ``W``
    (M, r, c): the grasp map without the null basis."""
    Wpinv = grasp_pinv(W)
    return Wpinv, projector(W, Wpinv)


def null_basis(W: np.ndarray, Wpinv: np.ndarray) -> np.ndarray:
    """:func:`_smooth_null_basis` of ``P = I − W⁺W`` without forming ``P`` on the fast
    route: ``P B₀ = B₀ − W⁺(W B₀)``, with ``W B₀`` one matrix product over the stacked
    rows; ``P`` is formed only where the Newton–Schulz route does not apply."""
    N, r, c = W.shape
    P0 = projector(W[:1], Wpinv[:1])[0]
    _, _, vt = np.linalg.svd(P0)
    k = int(round(np.trace(P0)))
    ref = vt[:k].T  # (c, k): the reference of _smooth_null_basis
    WB = (W.reshape(-1, c) @ ref).reshape(N, r, k)
    fast = _polar_newton_schulz(ref[None] - Wpinv @ WB)
    return fast if fast is not None else _smooth_null_basis(projector(W, Wpinv))
