"""Exact elimination of the internal-wrench coordinates ``η`` from a box.

``∃η: y₀ + Dη ∈ [lo, hi]`` holds iff ``y₀`` lies in the zonotope ``[lo, hi] + range(D)``,
whose facets are, for each set ``T`` of ``k + 1`` rows, the combination ``ν_T`` of those
rows that cancels ``D`` (a generalised cross product). :func:`eliminate_eta` writes them
as one-sided rows in ``(s̈, ṡ²)`` (strategy ``optimal``, ``optimal_method =
"eliminate"``), after :func:`dedup` drops the rows that repeat another.
"""

from __future__ import annotations

import weakref
from itertools import combinations

import numpy as np

from ..errors import EliminationError
from .rows import BoxRows, Rows, box_to_rows

__all__ = ["NULL_SPACE_MAX_R", "RANK_TOL", "dedup", "eliminate_eta", "facet_normals"]


def _det(M: np.ndarray) -> np.ndarray:
    """Determinants of stacked square matrices; explicit for sizes up to 3."""
    n = M.shape[-1]
    if n == 1:
        return M[..., 0, 0]
    if n == 2:
        return M[..., 0, 0] * M[..., 1, 1] - M[..., 0, 1] * M[..., 1, 0]
    if n == 3:
        a, b, c = M[..., 0, 0], M[..., 0, 1], M[..., 0, 2]
        d, e, f = M[..., 1, 0], M[..., 1, 1], M[..., 1, 2]
        g, h, i = M[..., 2, 0], M[..., 2, 1], M[..., 2, 2]
        return a * (e * i - f * h) - b * (d * i - f * g) + c * (d * h - e * g)
    return np.linalg.det(M)


def dedup(box: BoxRows) -> BoxRows:
    """Drop rows that repeat another row (up to sign) at every grid point.

    Two robots' internal forces are equal and opposite, so ``|f1x| ≤ F`` and
    ``|f2x| ≤ F`` are one constraint; keeping both would only multiply the facets.
    A box this returned is returned at once (the planner asks several times).
    """
    if _DEDUPED.get(id(box)) is box:
        return box
    N, m, k = box.D.shape
    sig = np.concatenate(
        [
            box.A[..., None],
            box.Bx[..., None],
            box.C[..., None],
            box.D,
            box.mid0[..., None],
            box.mid1[..., None],
        ],
        axis=2,
    )  # (N, m, k+5)
    rad = np.stack([box.rad0, box.rad1], axis=2)

    def close(a: np.ndarray, b: np.ndarray) -> np.ndarray:
        """``np.allclose`` (rtol = atol = 1e-12) of ``a`` (n, F) against each ``b[:, i]``."""
        tol = 1e-12 + 1e-12 * np.abs(b)
        return np.all(np.abs(a[:, None, :] - b) <= tol, axis=(0, 2))

    # screen on a few points first: rows that differ there are not repeats
    probe = np.unique(np.linspace(0, N - 1, min(N, 8)).astype(int))
    keep: list[int] = []
    for j in range(m):
        if keep:
            kept = np.array(keep)
            for pts in (probe, slice(None)):  # candidates on the probe, then everywhere
                sj, sk = sig[pts, j], sig[pts][:, kept]
                dup = close(rad[pts, j], rad[pts][:, kept]) & (close(sj, sk) | close(sj, -sk))
                if not dup.any():
                    break
                kept = kept[dup]
            if dup.any():
                continue
        keep.append(j)
    out = box if len(keep) == m else box.select(np.array(keep))
    _DEDUPED[id(out)] = out
    return out


#: the boxes :func:`dedup` returned that are still alive, by identity (they are frozen)
_DEDUPED: weakref.WeakValueDictionary[int, BoxRows] = weakref.WeakValueDictionary()


#: :func:`eliminate_eta` takes ``ν`` from the left null space of ``D`` (for ``k > 3``)
#: while its dimension ``m − k`` is at most this (measured on ``trio``, m = 9, k = 6:
#: 2.8x faster than the LAPACK k-minors)
NULL_SPACE_MAX_R = 4


def _nu_by_null_space(Z: np.ndarray, inside: np.ndarray, outside: np.ndarray) -> np.ndarray:
    """``ν_T`` of every set ``T`` of ``k + 1`` rows, from an orthonormal basis ``Z``
    (n, m, r), ``r = m − k``, of the left null space of ``D``.

    A ``ν`` supported on ``T`` with ``νᵀD = 0`` is ``Z c`` with ``c`` orthogonal to the
    ``r − 1`` rows of ``Z`` outside ``T``: their generalised cross product (signed
    ``(r − 1)``-minors). By Jacobi's complementary-minor identity this ``ν`` equals
    the signed ``k``-minors of an orthonormal basis of ``range(D)``, up to one sign per
    point. ``inside`` (S, m) marks each set's rows, ``outside`` (S, r − 1) lists the
    others. Returns ``ν`` over all ``m`` rows, zero outside ``T``, (n, S, m).
    """
    r = Z.shape[2]
    ZC = Z[:, outside, :]  # (n, S, r − 1, r)
    c = np.empty(ZC.shape[:2] + (r,))
    for col in range(r):
        keep = [j for j in range(r) if j != col]
        c[:, :, col] = (-1.0) ** col * (_det(ZC[:, :, :, keep]) if r > 1 else 1.0)
    return (c @ np.ascontiguousarray(np.swapaxes(Z, 1, 2))) * inside  # zero off T


#: :func:`eliminate_eta` drops a set of rows whose ``ν`` (from orthonormal bases, so at
#: most 1) is below this: its ``D_T`` has rank below ``k`` up to round-off
RANK_TOL = 1e-9


def _normalised(D: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``D`` (n, m, k) with its rows, then its columns, scaled to unit norm (the rows'
    units, then η's), and the row norms (n, m) that map ``ν`` back to ``D``'s rows."""
    rn = np.linalg.norm(D, axis=2)
    rn = np.where(rn > 0, rn, 1.0)
    Dh = D / rn[..., None]
    cn = np.linalg.norm(Dh, axis=1, keepdims=True)
    return Dh / np.where(cn > 0, cn, 1.0), rn


def eliminate_eta(box: BoxRows, chunk: int = 128) -> Rows:
    """Exact projection of ``{(u, x, η): box}`` onto ``(u, x)``.

    For every set ``T`` of ``k + 1`` rows, ``ν_T`` with ``ν_Tᵀ D_T = 0`` (signed
    ``k × k`` minors) gives the facet pair ``|ν_Tᵀ(y₀ − mid)_T| ≤ Σ |ν_T| rad_T``.
    Sets whose ``D_T`` has rank below ``k`` carry no facet and are dropped. Repeated
    rows are removed first (:func:`dedup`); the number of rows is ``2·C(m, k + 1)``.

    Raises
    ------
    EliminationError
        Where ``D`` itself has rank below ``k`` (every facet would vanish there and
        the rows be silently lost); the stage LPs solve such cells.
    """
    box = dedup(box)
    N, m, k = box.D.shape
    subsets = np.array(list(combinations(range(m), k + 1)))  # (S, k+1)
    S = subsets.shape[0]
    signed = np.stack([box.A, box.Bx, box.C, box.mid0, box.mid1], axis=2)  # (N, m, 5)
    radius = np.stack([box.rad0, box.rad1], axis=2)  # (N, m, 2)
    cs = np.empty((N, S, 5))
    cr = np.empty((N, S, 2))
    srange = np.arange(S)[:, None]
    # at most ~2·10⁶ minors' entries per chunk (memory; three robots with limits have
    # thousands of subsets per point)
    chunk = max(1, min(chunk, 2_000_000 // max(S * (k + 1) * k, 1)))
    # k > 3 (LAPACK minors) with a left null space of dimension r = m − k ≤ 4: ν from
    # that null space instead (closed-form (r − 1)-minors, :func:`_nu_by_null_space`)
    by_null = k > 3 and 1 <= m - k <= NULL_SPACE_MAX_R
    inside = np.zeros((S, m))
    inside[srange, subsets] = 1.0
    outside = None
    if by_null:
        outside = np.nonzero(inside == 0)[1].reshape(S, m - k - 1)
        chunk = max(1, 2_000_000 // max(S * m, 1))
    ranked = np.ones(N, dtype=bool)  # D has rank k at the point
    faceted = np.zeros(N, dtype=bool)  # some facet survives the rank test there
    for lo in range(0, N, chunk):
        sl = slice(lo, lo + chunk)
        # ν of the row- and column-normalised D: the rank test is then free of the
        # rows' units and of η's; ν is mapped back to D's own rows after
        Dh, rn = _normalised(box.D[sl])
        Wt, vol, size = _subset_weights(Dh, subsets, inside, outside)
        # ν of an orthonormal basis of range(D): at most 1, ~0 only for a rank-deficient
        # D_T; vol (the volume of Dh's unit columns, at most 1) ~0 only for D's own rank
        ranked[sl] = vol > RANK_TOL
        kept = size > RANK_TOL  # (n, S)
        # ν of D's own rows is ν_i = ν̂_i / ‖D_i‖, to unit norm: the row norms go into
        # the (smaller) row data, the unit norm into the products
        inv = 1.0 / rn
        norm = np.sqrt(np.einsum("nsm,nsm,nm->ns", Wt, Wt, inv * inv))
        f = np.where(kept, 1.0 / np.where(kept, norm, 1.0), 0.0)[..., None]
        faceted[sl] = kept.any(axis=1)
        # combine the rows of each subset by one batched product with a (S × m) weight
        # matrix: signed weights for the values and the centre, |weights| for the radius
        cs[sl] = (Wt @ (signed[sl] * inv[..., None])) * f
        cr[sl] = (np.abs(Wt) @ (radius[sl] * inv[..., None])) * f
    if S and not (ranked.all() and faceted.all()):
        i = int(np.flatnonzero(~(ranked & faceted))[0])
        raise EliminationError(
            f"strategy: the exact elimination of η does not apply at grid point {i}: the "
            f"rows' η-coefficients (D, {m}×{k}) have rank below {k} there (up to "
            'round-off); use the stage LPs ([planner] optimal_method = "lp")'
        )
    rows = box_to_rows(
        cs[..., 0], cs[..., 1], cs[..., 2], cs[..., 3], cs[..., 4], cr[..., 0], cr[..., 1]
    )
    if not np.any(box.rad1):
        return rows
    # a radius that shrinks with x (friction) empties the box where it turns negative
    nonneg = Rows(gu=np.zeros((N, m)), gx=-box.rad1, g0=-box.rad0)
    return Rows.stack(rows, nonneg)


def facet_normals(D: np.ndarray) -> np.ndarray:
    """The facet normals of :func:`eliminate_eta` for the η-coefficients ``D`` (N, m, k)
    alone: for every set ``T`` of ``k + 1`` rows the unit ``ν_T`` over all ``m`` rows
    (zero off ``T``) with ``ν_Tᵀ D = 0``, (N, S, m), ``S = C(m, k + 1)``; the same
    numbers as there, by the same steps (no :func:`dedup`: the caller's rows differ).

    Raises
    ------
    EliminationError
        Where ``D`` has rank below ``k`` (as :func:`eliminate_eta`).
    """
    N, m, k = D.shape
    subsets = np.array(list(combinations(range(m), k + 1)), dtype=int).reshape(-1, k + 1)
    S = subsets.shape[0]
    out = np.zeros((N, S, m))
    if not S:
        return out
    inside = np.zeros((S, m))
    inside[np.arange(S)[:, None], subsets] = 1.0
    outside = None
    if k > 3 and 1 <= m - k <= NULL_SPACE_MAX_R:
        outside = np.nonzero(inside == 0)[1].reshape(S, m - k - 1)
    chunk = max(1, 2_000_000 // max(S * max(m, (k + 1) * k), 1))
    good = np.ones(N, dtype=bool)
    for lo in range(0, N, chunk):
        sl = slice(lo, lo + chunk)
        Dh, rn = _normalised(D[sl])
        Wt, vol, size = _subset_weights(Dh, subsets, inside, outside)
        kept = size > RANK_TOL
        inv = 1.0 / rn
        norm = np.sqrt(np.einsum("nsm,nsm,nm->ns", Wt, Wt, inv * inv))
        f = np.where(kept, 1.0 / np.where(kept, norm, 1.0), 0.0)
        good[sl] = (vol > RANK_TOL) & kept.any(axis=1)
        out[sl] = Wt * inv[:, None, :] * f[..., None]
    if not good.all():
        i = int(np.flatnonzero(~good)[0])
        raise EliminationError(
            f"strategy: the exact elimination of η does not apply at grid point {i}: the "
            f"rows' η-coefficients (D, {m}×{k}) have rank below {k} there (up to "
            'round-off); use the stage LPs ([planner] optimal_method = "lp")'
        )
    return out


def _subset_weights(
    Dh: np.ndarray, subsets: np.ndarray, inside: np.ndarray, outside: np.ndarray | None
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``ν_T`` of every set ``T`` of ``k + 1`` rows (``subsets`` (S, k + 1), marked in
    ``inside`` (S, m)) of the normalised ``Dh`` (n, m, k), as weights over all ``m``
    rows (n, S, m); the volume of ``Dh``'s columns (n,); and each ``ν_T``'s size
    relative to that volume (n, S).

    ``ν`` by the signed ``k``-minors of ``Dh``, or, given ``outside`` (the rows not in
    each set), from an orthonormal basis of ``Dh``'s left null space
    (:func:`_nu_by_null_space`), which is ``ν`` of the minors divided by the volume.
    """
    n, m, k = Dh.shape
    S = subsets.shape[0]
    if outside is not None:
        Q, R = np.linalg.qr(Dh, mode="complete")
        vol = np.abs(np.prod(np.diagonal(R, axis1=1, axis2=2), axis=1))  # √det(DhᵀDh)
        Wt = _nu_by_null_space(Q[:, :, k:], inside, outside)  # = ν of Dh's minors / vol
        return Wt, vol, np.sqrt(np.einsum("nsm,nsm->ns", Wt, Wt))
    vol = np.sqrt(np.maximum(_det(np.swapaxes(Dh, 1, 2) @ Dh), 0.0))
    DT = Dh[:, subsets, :]  # (n, S, k+1, k)
    nu = np.empty(DT.shape[:3])
    for col in range(k + 1):
        keep = [j for j in range(k + 1) if j != col]
        nu[:, :, col] = (-1.0) ** col * _det(DT[:, :, keep, :])
    Wt = np.zeros((n, S, m))
    Wt[:, np.arange(S)[:, None], subsets] = nu
    size = np.sqrt(np.einsum("nsm,nsm->ns", Wt, Wt)) / np.maximum(vol, 1e-300)[:, None]
    return Wt, vol, size
