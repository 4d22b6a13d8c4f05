"""Linear stage constraints in ``(u, x) = (s̈, ṡ²)``.

Two representations:

- :class:`BoxRows`: ``lo(x) ≤ A u + Bx x + C + D η ≤ hi(x)``, the natural form of
  joint torques (eq. 21) and of the ``[limits]`` of the scenario. The bounds are
  affine in ``x`` (they are constant unless viscous friction is linearised).
- :class:`Rows`: one-sided rows ``gu u + gx x + g0 ≤ 0``, what the MVC and the
  reachability analysis consume.

A box becomes rows either with ``η`` fixed (:func:`fix_eta`, strategies ``none`` and
``fuzzy``) or with ``η`` eliminated exactly (:func:`eliminate_eta`, strategy
``optimal``): ``∃η: y₀ + Dη ∈ [lo, hi]`` holds iff ``y₀`` lies in the zonotope
``[lo, hi] + range(D)``, whose facets are, for each set ``T`` of ``k + 1`` rows, the
combination ``ν_T`` of those rows that cancels ``D`` (a generalised cross product).
"""

from __future__ import annotations

import numbers
import weakref
from dataclasses import dataclass
from itertools import combinations

import numpy as np

from .. import native
from ..errors import EliminationError

__all__ = [
    "BoxRows",
    "Rows",
    "dedup",
    "eliminate_eta",
    "fix_eta",
    "prune",
    "sddot_bounds",
    "x_interval",
]

#: ``|gu|`` below this fraction of the row's scale marks a zero-inertia row.
ZERO_INERTIA_TOL = 1e-10


@dataclass(frozen=True)
class Rows:
    """One-sided rows ``gu·s̈ + gx·ṡ² + g0 ≤ 0``, each of shape (N, m)."""

    gu: np.ndarray
    gx: np.ndarray
    g0: np.ndarray

    @property
    def m(self) -> int:
        return int(self.gu.shape[1])

    @staticmethod
    def stack(*parts: Rows) -> Rows:
        return Rows(
            gu=np.concatenate([p.gu for p in parts], axis=1),
            gx=np.concatenate([p.gx for p in parts], axis=1),
            g0=np.concatenate([p.g0 for p in parts], axis=1),
        )

    def slack(self, u: np.ndarray, x: np.ndarray) -> np.ndarray:
        """``−(gu u + gx x + g0)``: non-negative where satisfied, (N, m)."""
        return -(self.gu * u[:, None] + self.gx * x[:, None] + self.g0)


def checked_rows(rows: Rows, where: str) -> Rows:
    """``rows`` as float64 arrays of one shape (N, m), or ``ValueError`` naming ``where``.

    The compiled and the Python stage solvers must see the same numbers: integer and
    float32 rows are converted once here; complex rows, NaN entries and mismatched
    shapes are refused (``±inf`` is allowed: it makes a row inactive or impossible).
    """
    out = []
    for name in ("gu", "gx", "g0"):
        a = np.asarray(getattr(rows, name))
        if np.iscomplexobj(a) or not (np.issubdtype(a.dtype, np.number) or a.dtype == bool):
            raise ValueError(f"{where}: rows.{name} must be real numbers; got dtype {a.dtype}")
        a = np.ascontiguousarray(a, dtype=np.float64)
        if a.ndim != 2:
            raise ValueError(f"{where}: rows.{name} must be (N, m); got shape {a.shape}")
        if np.isnan(a).any():
            i, j = np.argwhere(np.isnan(a))[0]
            raise ValueError(f"{where}: rows.{name} is NaN at point {i}, row {j}")
        out.append(a)
    if not out[0].shape == out[1].shape == out[2].shape:
        shapes = ", ".join(str(a.shape) for a in out)
        raise ValueError(f"{where}: rows.gu, gx, g0 must have one shape; got {shapes}")
    if all(a is getattr(rows, n) for a, n in zip(out, ("gu", "gx", "g0"), strict=True)):
        return rows
    return Rows(gu=out[0], gx=out[1], g0=out[2])


def checked_number(v: object, name: str, where: str, positive: bool = True) -> float:
    """``v`` as a float if it is a finite real number, ``> 0`` (``positive``) or
    ``≥ 0``; else ``ValueError`` naming ``where`` and ``name``."""
    need = "> 0" if positive else "≥ 0"
    ok = isinstance(v, numbers.Real) and not isinstance(v, bool)
    f = float(v) if ok else np.nan  # type: ignore[arg-type]
    if not (np.isfinite(f) and (f > 0 if positive else f >= 0)):
        raise ValueError(f"{where}: {name} must be a finite number {need}; got {v!r}")
    return f


def checked_cap(x_cap: float, where: str) -> float:
    """``x_cap`` as a float if finite and positive, else ``ValueError`` naming ``where``."""
    return checked_number(x_cap, "x_cap", where)


@dataclass(frozen=True)
class BoxRows:
    """``mid(x) − rad(x) ≤ A u + Bx x + C + D η ≤ mid(x) + rad(x)``.

    ``mid = mid0 + mid1 x`` and ``rad = rad0 + rad1 x``. Arrays are (N, m); ``D`` is
    (N, m, k). ``labels`` names each row (e.g. ``"left.joint2"``).
    """

    A: np.ndarray
    Bx: np.ndarray
    C: np.ndarray
    D: np.ndarray
    mid0: np.ndarray
    mid1: np.ndarray
    rad0: np.ndarray
    rad1: np.ndarray
    labels: tuple[str, ...]

    @staticmethod
    def stack(*parts: BoxRows) -> BoxRows:
        cat = {
            f: np.concatenate([getattr(p, f) for p in parts], axis=1)
            for f in ("A", "Bx", "C", "D", "mid0", "mid1", "rad0", "rad1")
        }
        return BoxRows(**cat, labels=tuple(lab for p in parts for lab in p.labels))

    def select(self, cols: slice | np.ndarray) -> BoxRows:
        """The sub-box of the given rows."""
        labels = tuple(np.asarray(self.labels, dtype=object)[cols].tolist())
        return BoxRows(
            self.A[:, cols],
            self.Bx[:, cols],
            self.C[:, cols],
            self.D[:, cols],
            self.mid0[:, cols],
            self.mid1[:, cols],
            self.rad0[:, cols],
            self.rad1[:, cols],
            labels,
        )

    def value(self, u: np.ndarray, x: np.ndarray, eta: np.ndarray | None) -> np.ndarray:
        """``A u + Bx x + C (+ D η)`` per row, (N, m)."""
        y = self.A * u[:, None] + self.Bx * x[:, None] + self.C
        if eta is not None:
            y = y + np.einsum("nmk,nk->nm", self.D, eta)
        return y

    def bounds(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """``(lo, hi)`` at ``ṡ² = x``, (N, m)."""
        mid = self.mid0 + self.mid1 * x[:, None]
        rad = self.rad0 + self.rad1 * x[:, None]
        return mid - rad, mid + rad


def _box_to_rows(
    y_u: np.ndarray,
    y_x: np.ndarray,
    y_0: np.ndarray,
    mid0: np.ndarray,
    mid1: np.ndarray,
    rad0: np.ndarray,
    rad1: np.ndarray,
) -> Rows:
    """``|y − mid| ≤ rad`` with everything affine in (u, x), as two one-sided rows."""
    up = Rows(gu=y_u, gx=y_x - mid1 - rad1, g0=y_0 - mid0 - rad0)
    dn = Rows(gu=-y_u, gx=-(y_x - mid1) - rad1, g0=-(y_0 - mid0) - rad0)
    return Rows.stack(up, dn)


def fix_eta(box: BoxRows, eta: np.ndarray | None) -> Rows:
    """Rows with the internal-wrench coordinates fixed (``None`` = zero), (N, 2m)."""
    C = box.C if eta is None else box.C + np.einsum("nmk,nk->nm", box.D, eta)
    return _box_to_rows(box.A, box.Bx, C, box.mid0, box.mid1, box.rad0, box.rad1)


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
        if by_null:
            Q, R = np.linalg.qr(Dh, mode="complete")
            vol = np.abs(np.prod(np.diagonal(R, axis1=1, axis2=2), axis=1))  # √det(DhᵀDh)
            Wt = _nu_by_null_space(Q[:, :, k:], inside, outside)  # = ν of Dh's minors / vol
            size = np.sqrt(np.einsum("nsm,nsm->ns", Wt, Wt))
        else:
            vol = np.sqrt(np.maximum(_det(np.swapaxes(Dh, 1, 2) @ Dh), 0.0))
            DT = Dh[:, subsets, :]  # (n, S, k+1, k)
            nu = np.empty(DT.shape[:3])
            for col in range(k + 1):
                keep = [j for j in range(k + 1) if j != col]
                nu[:, :, col] = (-1.0) ** col * _det(DT[:, :, keep, :])
            Wt = np.zeros((DT.shape[0], S, m))
            Wt[:, srange, subsets] = nu
            size = np.sqrt(np.einsum("nsm,nsm->ns", Wt, Wt)) / np.maximum(vol, 1e-300)[:, None]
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
    rows = _box_to_rows(
        cs[..., 0], cs[..., 1], cs[..., 2], cs[..., 3], cs[..., 4], cr[..., 0], cr[..., 1]
    )
    if not np.any(box.rad1):
        return rows
    # a radius that shrinks with x (friction) empties the box where it turns negative
    nonneg = Rows(gu=np.zeros((N, m)), gx=-box.rad1, g0=-box.rad0)
    return Rows.stack(rows, nonneg)


def _envelope(
    p: np.ndarray, q: np.ndarray, a: np.ndarray, b: np.ndarray, upper: bool
) -> np.ndarray:
    """Which lines ``p + q x`` form the max (``upper``) or min envelope on ``[a, b]``.

    A walk along ``x``, vectorised over the grid: start with the extreme line at ``a``,
    then repeatedly jump to the line that overtakes the current one first. Returns a
    mask of the lines met, shape like ``p``.
    """
    sign = 1.0 if upper else -1.0
    P, Q = sign * p, sign * q  # work on the max of (P, Q)
    N, L = P.shape
    keep = np.zeros((N, L), dtype=bool)
    if L == 0:
        return keep
    rows = np.arange(N)
    with np.errstate(invalid="ignore"):
        val = P + Q * a[:, None]
    val = np.where(np.isnan(val), -np.inf, val)
    best = val.max(axis=1, keepdims=True)
    tie = val >= best - 1e-12 * (1.0 + np.abs(best))
    cur = np.argmax(np.where(tie, Q, -np.inf), axis=1)
    live = np.isfinite(best[:, 0])
    keep[rows[live], cur[live]] = True
    x = a.copy()
    for _ in range(L):
        qc = Q[rows, cur][:, None]
        pc = P[rows, cur][:, None]
        steeper = (Q > qc) & np.isfinite(P)
        with np.errstate(divide="ignore", invalid="ignore"):
            cross = np.where(steeper, (pc - P) / (Q - qc), np.inf)
        cross = np.where(cross < x[:, None], x[:, None], cross)  # already above: now
        nxt_x = cross.min(axis=1)
        go = live & (nxt_x <= b) & np.isfinite(nxt_x)
        if not go.any():
            break
        at = cross <= nxt_x[:, None] + 1e-12 * (1.0 + np.abs(nxt_x[:, None]))
        nxt = np.argmax(np.where(at, Q, -np.inf), axis=1)
        keep[rows[go], nxt[go]] = True
        cur = np.where(go, nxt, cur)
        x = np.where(go, nxt_x, x)
        live = go
    return keep


def prune(rows: Rows, interval: tuple[np.ndarray, np.ndarray]) -> Rows:
    """Only the rows that can bind for ``x`` in ``interval`` (and no zero-inertia rows).

    A lower bound on ``s̈`` matters only where it is the highest one, an upper bound only
    where it is the lowest; every other row is implied there. The reachability analysis
    works inside ``[xmin, xmax]`` (which already accounts for the zero-inertia rows), so
    it gives the same result on the pruned rows, at the cost of the envelope rows only.
    """
    xmin, xmax = interval
    ok = xmin <= xmax
    span = np.maximum(np.abs(xmax), 1.0)
    a = np.where(ok, np.maximum(xmin - 1e-9 * span, 0.0), 0.0)
    b = np.where(ok, xmax + 1e-9 * span, 0.0)
    lp, lq, up, uq, _, _ = _lines(rows)
    kl = _envelope(lp, lq, a, b, upper=True) | ~ok[:, None]
    ku = _envelope(up, uq, a, b, upper=False) | ~ok[:, None]
    wl = max(int(kl.sum(axis=1).max(initial=0)), 0)
    wu = max(int(ku.sum(axis=1).max(initial=0)), 0)

    def pack(
        mask: np.ndarray, p: np.ndarray, q: np.ndarray, width: int, lower: bool
    ) -> tuple[np.ndarray, np.ndarray]:
        order = np.argsort(~mask, axis=1, kind="stable")[:, :width]
        m = np.take_along_axis(mask, order, axis=1)
        pp = np.take_along_axis(p, order, axis=1)
        qq = np.take_along_axis(q, order, axis=1)
        fill = -np.inf if lower else np.inf
        return np.where(m & np.isfinite(pp), pp, fill), np.where(m, qq, 0.0)

    lp2, lq2 = pack(kl, lp, lq, wl, True)
    up2, uq2 = pack(ku, up, uq, wu, False)

    # back to one-sided rows: u >= lp + lq x  <=>  -u + lq x + lp <= 0, and so on;
    # inactive entries become the harmless row 0 <= 1
    def rows_of(p: np.ndarray, q: np.ndarray, sgn: float) -> Rows:
        act = np.isfinite(p)
        return Rows(
            gu=np.where(act, sgn, 0.0),
            gx=np.where(act, -sgn * q, 0.0),
            g0=np.where(act, -sgn * p, -1.0),
        )

    return Rows.stack(rows_of(lp2, lq2, -1.0), rows_of(up2, uq2, 1.0))


def _lines(rows: Rows, pack: bool = True) -> tuple[np.ndarray, ...]:
    """Split rows into bounds on ``u`` that are affine in ``x``, and x-only rows.

    Returns ``(lp, lq, up, uq, zx, z0)``: lower bounds ``u ≥ lp + lq x``, upper bounds
    ``u ≤ up + uq x``, and zero-inertia rows ``zx x + z0 ≤ 0``; unused entries are
    inactive (``∓inf``, zeros). With ``pack`` each kind is packed to as few columns as
    the grid needs (for the sequential TOPP loop); without, every kind keeps all ``m``
    columns, which is cheaper for whole-grid array work.
    """
    gu, gx, g0 = rows.gu, rows.gx, rows.g0
    scale = np.abs(gx) + np.abs(g0) + 1.0
    zero = np.abs(gu) <= ZERO_INERTIA_TOL * scale
    safe = np.where(zero, 1.0, gu)
    p = -g0 / safe
    q = -gx / safe
    upper = (gu > 0) & ~zero
    lower = (gu < 0) & ~zero

    def packed(mask: np.ndarray, *pairs: tuple[np.ndarray, float]) -> list[np.ndarray]:
        if not pack:
            return [np.where(mask, a, fill) for a, fill in pairs]
        # per point, move the rows of this kind to the front; keep as many columns as
        # the point with the most of them needs (the rest are inactive fill values)
        width = int(mask.sum(axis=1).max(initial=0))
        order = np.argsort(~mask, axis=1, kind="stable")[:, :width]
        keep = np.take_along_axis(mask, order, axis=1)
        return [np.where(keep, np.take_along_axis(a, order, axis=1), fill) for a, fill in pairs]

    lp, lq = packed(lower, (p, -np.inf), (q, 0.0))
    up, uq = packed(upper, (p, np.inf), (q, 0.0))
    zx, z0 = packed(zero, (gx, 0.0), (g0, 0.0))
    return lp, lq, up, uq, zx, z0


def _halflines(alpha: np.ndarray, beta: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Bounds on x from ``alpha x ≤ beta`` (elementwise). Returns (lower, upper)."""
    with np.errstate(divide="ignore", invalid="ignore"):
        ratio = beta / alpha
    upper = np.where(alpha > 0, ratio, np.inf)
    lower = np.where(alpha < 0, ratio, -np.inf)
    bad = (alpha == 0) & (beta < 0)  # alpha == 0: feasible iff beta >= 0
    lower = np.where(bad, np.inf, lower)
    upper = np.where(np.isnan(upper), np.inf, upper)
    lower = np.where(np.isnan(lower), -np.inf, lower)
    return lower, upper


def _gap(
    lp: np.ndarray, lq: np.ndarray, up: np.ndarray, uq: np.ndarray, x: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """``φ(x) = min_k(up + uq x) − max_j(lp + lq x)`` and the slope of its active piece."""
    U = up + uq * x[:, None]
    L = lp + lq * x[:, None]
    ku = np.argmin(U, axis=1)[:, None] if U.shape[1] else None
    kl = np.argmax(L, axis=1)[:, None] if L.shape[1] else None
    Uv = np.take_along_axis(U, ku, 1)[:, 0] if ku is not None else np.full(x.shape, np.inf)
    Lv = np.take_along_axis(L, kl, 1)[:, 0] if kl is not None else np.full(x.shape, -np.inf)
    su = np.take_along_axis(uq, ku, 1)[:, 0] if ku is not None else np.zeros(x.shape)
    sl = np.take_along_axis(lq, kl, 1)[:, 0] if kl is not None else np.zeros(x.shape)
    with np.errstate(invalid="ignore"):
        phi = Uv - Lv
    return np.where(np.isnan(phi), np.inf, phi), su - sl


def x_interval(
    rows: Rows,
    x_cap: float = 1e8,
    max_iter: int = 200,
    *,
    lower: bool = True,
    backend: native.Backend | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """The exact set of admissible ``x = ṡ² ≥ 0`` at each grid point (eq. 24).

    ``x`` is admissible when some ``u`` satisfies every row, i.e. when
    ``φ(x) = min(upper bounds on u) − max(lower bounds on u) ≥ 0`` and the zero-inertia
    rows hold. ``φ`` is concave and piecewise linear, so Newton's method from the right
    end (and from the left end) lands on its outermost roots exactly after finitely
    many pieces: each step solves the active (lower, upper) pair in closed form, which
    is the LP's optimal vertex. Vectorised over the grid.

    Returns ``(xmin, xmax)``, shape (N,), with ``xmax = x_cap`` where nothing below the
    cap bounds ``ṡ²``, and ``xmin > xmax`` where no speed is admissible. With
    ``lower=False`` only the upper end is solved (half the work, for MVCs): ``xmin`` is
    then just the bound of the zero-inertia rows, and emptiness is still detected.
    ``backend`` as for :func:`colift.topp.reachability`: the same Newton steps compiled
    point by point (:mod:`colift.native`), or vectorised numpy.

    Exact up to round-off relative to ``x_cap``, where Newton starts, and that error
    errs low (a smaller, safe ``xmax``): measured on one cell whose LP optimum is
    44.34, 3e-14 relative from a cap of 1e4, 1.1e-10 from 1e8 (the default and colift's
    largest cap, ``mvc_cap`` ≤ 1e4 1/s squared), 44.0 from 1e16 and 0 from 1e20.
    """
    rows = checked_rows(rows, "x_interval")
    x_cap = checked_cap(x_cap, "x_interval")
    if native.backend(backend, "x_interval") == "c":
        N, m = rows.gu.shape
        xmin_c, xmax_c = np.empty(N), np.empty(N)
        done = native.kernels().interval(
            N, m, native.f64(rows.gu), native.f64(rows.gx), native.f64(rows.g0),
            ZERO_INERTIA_TOL, float(x_cap), lower, max_iter, xmin_c, xmax_c,
        )  # fmt: skip
        if not done:  # pragma: no cover - finite for piecewise-linear φ
            raise RuntimeError("x_interval: Newton iteration did not terminate")
        return xmin_c, xmax_c
    lp, lq, up, uq, zx, z0 = _lines(rows, pack=False)
    N = lp.shape[0]
    zl, zh = _halflines(zx, -z0)
    lo0 = np.maximum(zl.max(axis=1, initial=0.0), 0.0)
    hi0 = np.minimum(zh.min(axis=1, initial=np.inf), x_cap)

    def newton(x: np.ndarray, direction: float) -> np.ndarray:
        x = x.copy()
        dead = np.zeros(N, dtype=bool)
        for _ in range(max_iter):
            phi, slope = _gap(lp, lq, up, uq, x)
            tol = 1e-12 * (1.0 + np.abs(x) * np.abs(slope))
            todo = (phi < -tol) & ~dead
            if not todo.any():
                break
            # moving against the slope's direction cannot help: nothing is admissible
            wrong = todo & (slope * direction <= 0)
            dead |= wrong
            step = todo & ~wrong
            with np.errstate(divide="ignore", invalid="ignore"):
                x = np.where(step, x - phi / np.where(step, slope, 1.0), x)
        else:  # pragma: no cover - finite for piecewise-linear φ
            raise RuntimeError("x_interval: Newton iteration did not terminate")
        return np.where(dead, np.nan, x)

    void = lo0 > hi0  # empty already; Newton need not start from an infinite bound
    xmax = newton(np.where(void, 0.0, hi0), -1.0)
    xmin = newton(np.where(void, 0.0, lo0), +1.0) if lower else lo0
    empty = np.isnan(xmax) | np.isnan(xmin) | void
    xmax = np.where(empty, 0.0, xmax)
    xmin = np.where(empty, np.inf, xmin)
    return xmin, xmax


def sddot_bounds(gu: np.ndarray, gx: np.ndarray, g0: np.ndarray, x: np.ndarray) -> np.ndarray:
    """Admissible ``s̈`` range at ``ṡ² = x`` of the rows ``gu·s̈ + gx·ṡ² + g0 ≤ 0``.

    ``gu, gx, g0`` are (N, m), ``x`` is (N,). Returns (N, 2): ``[s̈_min, s̈_max]`` at
    each point (``±inf`` where no row bounds that side; ``min > max`` where ``x`` is
    not admissible).
    """
    rhs = -(gx * x[:, None] + g0)
    with np.errstate(divide="ignore", invalid="ignore"):
        b = rhs / gu
    hi = np.where(gu > 0, b, np.inf).min(axis=1, initial=np.inf)
    lo = np.where(gu < 0, b, -np.inf).max(axis=1, initial=-np.inf)
    # rows without s̈ (gu = 0): violated ones empty the range
    bad = np.any((gu == 0) & (rhs < -1e-9 * (1 + np.abs(g0))), axis=1)
    lo = np.where(bad, np.inf, lo)
    hi = np.where(bad, -np.inf, hi)
    return np.stack([lo, hi], axis=1)
