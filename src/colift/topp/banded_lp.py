"""A primal-dual interior point method for LPs whose rows each touch a few neighbouring
blocks of columns (the smooth plan's LP, issue 20: every row of it reads the variables of
at most two adjacent grid points).

``min cᵀz  s.t.  rl ≤ A z ≤ ru,  lo ≤ z ≤ hi``, each column in a block (``block``, (n,)
ints, e.g. the grid point whose ``ṡ²``, ``s̈`` or ``η`` it is). With the columns ordered
by block and each equality row's multiplier placed after the last column it reads, the
Newton system of every iteration,

    [AᵀDA + ρI   Eᵀ ] [dz]
    [E          −δI ] [dλ]

(``D`` the diagonal of the inequality rows' duals over their slacks, ``E`` the equality
rows), is banded, its half-bandwidth that of the rows (about twice a block), so LAPACK's
banded LU (``gbtrf``, partial pivoting) factors it in O(n·bw²): the work per iteration is
linear in the number of grid points, where a general sparse LP solver's is not (measured
on ``paper`` at 1001 points, docs/results.md "Smooth plans").

Mehrotra's predictor-corrector (Nocedal & Wright, *Numerical Optimization*, 2nd ed.,
§14.2, Algorithm 14.3) with separate primal and dual steps, from an infeasible start, on
a Ruiz-equilibrated copy of the LP (rows and columns scaled to unit infinity norm).
Fixed columns (``lo = hi``) are substituted out. It stops when the scaled primal and dual
residuals and the duality gap are below ``tol`` (relative), or reports why not: the
caller falls back to a simplex solver then.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
from scipy.linalg import lapack

__all__ = ["BandedLP", "BandedLPResult", "solve_banded_lp"]

#: the step taken towards the boundary of the positive orthant (fraction of the longest)
STEP = 0.995
#: Ruiz equilibration passes (measured: 2 and 8 take the same iterations within ±10 % on
#: the LPs of `paper`, `trio`, `ur5-pair-smooth` and `ur10-trio`; a pass costs ~4 ms at
#: 1001 points)
RUIZ_PASSES = 2
#: the primal and dual regularisation of the Newton matrix (of the scaled LP)
RHO = 1e-13
#: the widest half-bandwidth solved (measured on the smooth plans' LPs: 12 on `paper`, 11 on
#: `ur5-pair-smooth`, 18 on `trio`, 30 on `ur10-trio` with η free);
#: a wider pattern is refused with status ``"too_wide"`` before any memory is taken
MAX_BAND = 64
#: Gondzio's centrality correctors per iteration, at most (measured on the LPs of `paper`
#: at 1001 points: 0 / 1 / 2 / 3 correctors take 425 / 329 / 308 / 302 iterations in
#: all, and the fewest seconds with 1)
CORRECTORS = 1


@dataclass(frozen=True)
class BandedLPResult:
    """``z`` (n,) the primal solution (``None`` unless ``status == "optimal"``), the
    iterations, ``status`` (``"optimal"``, ``"iteration_limit"``, ``"singular"``,
    ``"infeasible"`` (a row of fixed columns only that cannot hold, or bounds no real
    value meets: ``rl > ru``, ``rl = +∞``, ``ru = −∞``, likewise ``lo``, ``hi``),
    ``"invalid"`` (a NaN anywhere, an infinite cost or coefficient, a size that does
    not match ``A``'s), ``"too_wide"``
    (half-bandwidth over ``MAX_BAND``)) and the final scaled residuals
    ``(primal, dual, gap)``."""

    z: np.ndarray | None
    iterations: int
    status: str
    residuals: tuple[float, float, float]



def _ranks(mask: np.ndarray) -> np.ndarray:
    """The rank of each ``True`` of ``mask`` among them (−1 elsewhere)."""
    r = np.cumsum(mask) - 1
    return np.where(mask, r, -1)


def _compress(rows: np.ndarray, m: int):
    """A CSR pattern of the entries' rows ``rows`` (sorted) among ``m`` rows, its empty
    rows dropped (their right-hand sides are only checked): the live and the dead rows,
    each entry's new row, the row pointers."""
    counts = np.bincount(rows, minlength=m)
    live, dead = np.flatnonzero(counts > 0), np.flatnonzero(counts == 0)
    new = np.full(m, -1)
    new[live] = np.arange(live.size)
    return live, dead, new[rows], np.concatenate([[0], np.cumsum(counts[live])])


class _Structure:
    """Everything about one sparsity pattern of the LP (which entries of ``A``, which
    rows equalities or one- or two-sided, which bounds finite, which columns fixed, the
    blocks): the one-sided rows ``G`` and equality rows ``E`` of the kept columns in band
    order, where each entry's value comes from, and the Newton matrix's band layout.
    Built once and reused while the pattern does not change (the sequential LP)."""

    def __init__(self, key: tuple) -> None:
        indptr, indices, eq, up, dn, bu, bl, fixed, block = key
        self.key = key
        n = fixed.size
        keep = np.flatnonzero(~fixed)
        order = keep[np.lexsort((keep, block[keep]))]
        colpos = np.full(n, -1)
        colpos[order] = np.arange(order.size)
        self.order, self.fixed, self.nk = order, fixed, order.size
        row_of = np.repeat(np.arange(eq.size), np.diff(indptr))
        ok = ~fixed[indices]
        ent = np.arange(indices.size)
        g_parts = []  # (row id within its part, entry of A or −1, column, sign)
        for sel_rows, sign in ((up, 1.0), (dn, -1.0)):
            e = ent[ok & sel_rows[row_of]]
            g_parts.append((_ranks(sel_rows)[row_of[e]], e, colpos[indices[e]], sign))
        for sel_cols, sign in ((bu & ~fixed, 1.0), (bl & ~fixed, -1.0)):
            cc = np.flatnonzero(sel_cols)
            g_parts.append((np.arange(cc.size), np.full(cc.size, -1), colpos[cc], sign))
        sizes = [int(up.sum()), int(dn.sum()), int((bu & ~fixed).sum()), int((bl & ~fixed).sum())]
        offs = np.concatenate([[0], np.cumsum(sizes)])
        rows = np.concatenate([p[0] + o for p, o in zip(g_parts, offs[:-1], strict=True)])
        self.g_src = np.concatenate([p[1] for p in g_parts])
        self.g_sign = np.concatenate([np.full(p[1].size, p[3]) for p in g_parts])
        g_cols = np.concatenate([p[2] for p in g_parts])
        self.g_up, self.g_dn = np.flatnonzero(up), np.flatnonzero(dn)
        self.g_bu, self.g_bl = np.flatnonzero(bu & ~fixed), np.flatnonzero(bl & ~fixed)
        self.g_rows_all = int(offs[-1])
        self.g_live, self.g_dead, self.g_row, self.g_indptr = _compress(rows, self.g_rows_all)
        self.g_col = g_cols
        e = ent[ok & eq[row_of]]
        self.e_rows_all = np.flatnonzero(eq)
        self.e_live, self.e_dead, self.e_row, self.e_indptr = _compress(
            _ranks(eq)[row_of[e]], self.e_rows_all.size
        )
        self.e_src, self.e_col = e, colpos[indices[e]]
        self._layout()

    def _layout(self) -> None:
        """The Newton matrix's band: each column's and multiplier's place (a multiplier
        right after the last column its row reads), the half-bandwidth, the pairs of
        ``G`` entries whose products ``M`` sums with the weights ``d``, and where ``E``
        goes."""
        self.pz, self.pl, self.n = self._place()
        p = self.pz[self.g_col]
        starts = self.g_indptr[:-1]
        span = np.maximum.reduceat(p, starts) - np.minimum.reduceat(p, starts) if p.size else p
        ei, ej = self.pl[self.e_row], self.pz[self.e_col]
        self.bw = bw = int(max(span.max(initial=0), np.abs(ei - ej).max(initial=0), 1))
        self.too_wide = bw > MAX_BAND
        if self.too_wide:
            return
        ia, ib = self._pairs()
        pi, pj = self.pz[self.g_col[ia]], self.pz[self.g_col[ib]]
        n = self.n
        self.h = 3 * bw + 1

        def flat(i, j):
            return (2 * bw + i - j) * n + j

        lower = flat(pi, pj)
        mark = np.zeros(self.h * n, dtype=bool)
        mark[lower] = True
        U = np.flatnonzero(mark)
        inv = (np.cumsum(mark) - 1)[lower]
        M = sp.csr_matrix(
            (np.arange(ia.size, dtype=float), (inv, self.g_row[ia])),
            shape=(U.size, self.g_live.size),
        )
        perm = M.data.astype(np.int64)
        self.M, self.m_a, self.m_b = M, ia[perm], ib[perm]
        self.U = U
        uj = U % n  # the column and row of each lower place
        ui = U // n - 2 * bw + uj
        off = ui != uj
        self.U_off, self.U_mirror = np.flatnonzero(off), flat(uj[off], ui[off])
        self.e_flat, self.e_mirror = flat(ei, ej), flat(ej, ei)
        self.z_diag, self.l_diag = flat(self.pz, self.pz), flat(self.pl, self.pl)
        allc = np.concatenate([self.g_col, self.e_col])
        self.c_order = np.argsort(allc, kind="stable")
        self.c_starts = np.flatnonzero(np.diff(np.concatenate([[-1], allc[self.c_order]])))
        self.c_ids = allc[self.c_order][self.c_starts]

    def _place(self) -> tuple[np.ndarray, np.ndarray, int]:
        """Places of the columns and of the multipliers in the Newton matrix, each
        multiplier right after the last column its row reads."""
        nz, ne = self.nk, self.e_live.size
        last = np.full(ne, -1, dtype=np.int64)
        np.maximum.at(last, self.e_row, self.e_col)
        key = np.concatenate([2 * np.arange(nz), 2 * last + 1])
        pos = np.empty(nz + ne, dtype=np.int64)
        pos[np.argsort(key, kind="stable")] = np.arange(nz + ne)
        return pos[:nz], pos[nz:], nz + ne

    def _pairs(self) -> tuple[np.ndarray, np.ndarray]:
        """Every pair ``(a, b)`` of entries of one row of ``G`` with ``b`` at or before
        ``a`` in band order (each unordered pair once, and each entry with itself)."""
        counts = np.diff(self.g_indptr)
        A_, B_ = [np.zeros(0, dtype=np.int64)], [np.zeros(0, dtype=np.int64)]  # no rows
        for k in np.unique(counts):
            r = np.flatnonzero(counts == k)
            idx = self.g_indptr[r][:, None] + np.arange(k)[None, :]
            o = np.argsort(self.pz[self.g_col[idx]], axis=1, kind="stable")
            idx = np.take_along_axis(idx, o, axis=1)
            ti, tj = np.tril_indices(k)
            A_.append(idx[:, ti].ravel())
            B_.append(idx[:, tj].ravel())
        return np.concatenate(A_), np.concatenate(B_)


@dataclass(frozen=True)
class _Scaled:
    """One LP on a :class:`_Structure`, Ruiz-scaled: ``min cᵀz, G z ≤ g, E z = f``,
    ``z = col ∘ z_caller[order]``; ``M`` sums ``AᵀDA``, ``base`` the constant part of the
    Newton matrix; ``feasible`` is ``False`` if an empty row cannot hold."""

    c: np.ndarray
    G: sp.csr_matrix
    GT: sp.csr_matrix
    g: np.ndarray
    E: sp.csr_matrix
    f: np.ndarray
    col: np.ndarray
    M: sp.csr_matrix
    base: np.ndarray
    feasible: bool


def _root(v: np.ndarray) -> np.ndarray:
    """``√v``, and 1 where ``v`` is 0 (a row or column of explicit zeros keeps its scale)."""
    return np.sqrt(np.where(v > 0, v, 1.0))


def _ruiz(st: _Structure, gd: np.ndarray, ed: np.ndarray):
    """Row scales of ``G``, ``E`` and column scales bringing every row and column of
    ``[G; E]`` near unit infinity norm."""
    mg, me = st.g_live.size, st.e_live.size
    rg, re, col = np.ones(mg), np.ones(me), np.ones(st.nk)
    ag, ae = np.abs(gd), np.abs(ed)
    for _ in range(RUIZ_PASSES):
        sg = ag * rg[st.g_row] * col[st.g_col]
        se = ae * re[st.e_row] * col[st.e_col]
        if mg:
            rg /= _root(np.maximum.reduceat(sg, st.g_indptr[:-1]))
        if me:
            re /= _root(np.maximum.reduceat(se, st.e_indptr[:-1]))
        cm = np.maximum.reduceat(np.concatenate([sg, se])[st.c_order], st.c_starts)
        col[st.c_ids] /= _root(cm)
    return rg, re, col


def _zero_rows(v: np.ndarray, indptr: np.ndarray) -> np.ndarray:
    """The rows of a CSR matrix (``v`` its values, every row non-empty) of zeros only."""
    if indptr.size < 2:
        return np.zeros(0, dtype=np.int64)
    return np.flatnonzero(np.maximum.reduceat(np.abs(v), indptr[:-1]) == 0.0)


def _scaled(st: _Structure, c, A: sp.csr_matrix, rl, ru, lo, hi) -> _Scaled:
    """The LP's values on the structure ``st``."""
    zf = np.where(st.fixed, lo, 0.0)
    shift = A @ zf
    g_all = np.concatenate(
        [ru[st.g_up] - shift[st.g_up], shift[st.g_dn] - rl[st.g_dn], hi[st.g_bu], -lo[st.g_bl]]
    )
    f_all = ru[st.e_rows_all] - shift[st.e_rows_all]
    gd = st.g_sign * np.append(A.data, 1.0)[st.g_src]  # a bound's entry (−1) is 1
    ed = A.data[st.e_src]
    # rows that read no kept column, or read them with explicit zeros only: checked
    g_zero = np.concatenate([st.g_dead, st.g_live[_zero_rows(gd, st.g_indptr)]])
    e_zero = np.concatenate([st.e_dead, st.e_live[_zero_rows(ed, st.e_indptr)]])
    feasible = bool(np.all(g_all[g_zero] >= -1e-9) and np.all(np.abs(f_all[e_zero]) <= 1e-9))
    rg, re, col = _ruiz(st, gd, ed)
    gd = gd * rg[st.g_row] * col[st.g_col]
    ed = ed * re[st.e_row] * col[st.e_col]
    G = sp.csr_matrix((gd, st.g_col, st.g_indptr), shape=(st.g_live.size, st.nk))
    E = sp.csr_matrix((ed, st.e_col, st.e_indptr), shape=(st.e_live.size, st.nk))
    M = sp.csr_matrix((gd[st.m_a] * gd[st.m_b], st.M.indices, st.M.indptr), shape=st.M.shape)
    base = np.zeros(st.h * st.n)
    base[st.e_flat] += ed
    base[st.e_mirror] += ed
    base[st.z_diag] += RHO
    base[st.l_diag] -= RHO
    ck = np.asarray(c, float)[st.order] * col
    ck = ck / max(float(np.abs(ck).max(initial=0.0)), 1e-300)
    g, f = g_all[st.g_live] * rg, f_all[st.e_live] * re
    return _Scaled(ck, G, G.T.tocsr(), g, E, f, col, M, base, feasible)


def newton_band(st: _Structure, lp: _Scaled, d: np.ndarray) -> np.ndarray:
    """The Newton matrix for the weights ``d`` in LAPACK's band storage for ``gbtrf``
    (``(3 bw + 1, n)``; entry ``(i, j)`` at row ``2 bw + i − j``)."""
    band = lp.base.copy()
    v = lp.M @ d
    band[st.U] += v
    band[st.U_mirror] += v[st.U_off]
    return band.reshape(st.h, st.n)


class _Newton:
    """The Newton system at one iterate (module docstring), factored once and solved
    for the predictor and the corrector."""

    def __init__(self, st: _Structure, lp: _Scaled, d: np.ndarray) -> None:
        ab = newton_band(st, lp, d)
        self.lu, self.piv, info = lapack.dgbtrf(ab, st.bw, st.bw, overwrite_ab=1)
        self.ok = info == 0
        self.st, self.lp, self.d = st, lp, d

    def step(self, rd, rp, re, q):
        """``(dz, dw, dy, dλ)`` for the complementarity target ``rc = q ∘ w``
        (``q = rc/w``); ``rd, rp, re = None`` for a corrector (zero residuals)."""
        st, lp, d = self.st, self.lp, self.d
        rhs = np.empty(st.n)
        if rp is None:
            rhs[st.pz] = -(lp.GT @ q)
            rhs[st.pl] = 0.0
        else:
            rhs[st.pz] = -rd - lp.GT @ (d * rp + q)
            rhs[st.pl] = -re
        sol, _ = lapack.dgbtrs(self.lu, st.bw, st.bw, rhs, self.piv)
        dz, dl = sol[st.pz], sol[st.pl]
        dw = lp.G @ dz
        if rp is not None:
            dw += rp
        np.negative(dw, out=dw)  # dw = −rp − G dz
        return dz, dw, q - d * dw, dl


def _dot(a: np.ndarray, b: np.ndarray) -> float:
    """``a · b`` without BLAS: a threaded ``ddot`` on a 62 000-long vector took 3 ms
    (against 0.03) on this 2-core machine with another process running."""
    return float(np.einsum("i,i->", a, b))


def _longest(v: np.ndarray, dv: np.ndarray) -> float:
    """The largest ``α ≤ 1`` with ``v + α dv ≥ 0`` (``v > 0``)."""
    return 1.0 / max(1.0, -float(np.min(dv / v, initial=0.0)))


def _inf_norm(v: np.ndarray) -> float:
    return max(float(v.max(initial=0.0)), -float(v.min(initial=0.0)))


def _measure(lp: _Scaled, z, Gz, w, y, lam, scales: tuple[float, float]):
    """The residuals and their scaled norms: primal, dual, relative gap (``Gz`` is
    ``G z``; ``scales`` are ``1 + ‖(g, f)‖∞`` and ``1 + ‖c‖∞``)."""
    rd = lp.GT @ y
    rd += lp.c
    rd += lp.E.T @ lam
    rp = Gz + w
    rp -= lp.g
    re = lp.E @ z - lp.f
    pri = max(_inf_norm(rp), _inf_norm(re)) / scales[0]
    dua = _inf_norm(rd) / scales[1]
    pobj = _dot(lp.c, z)
    gap = abs(pobj + _dot(lp.g, y) + _dot(lp.f, lam)) / (1.0 + abs(pobj))
    return (rd, rp, re), (pri, dua, gap)


def _iterate(st: _Structure, lp: _Scaled, tol: float, max_iter: int):
    """Mehrotra's predictor-corrector from ``z = 0``; ``(z, iterations, status, res)``."""
    m = lp.G.shape[0]
    z, Gz = np.zeros(st.nk), np.zeros(m)
    w = np.maximum(lp.g, 1.0)
    y = np.ones(m)
    lam = np.zeros(lp.E.shape[0])
    res = (np.inf, np.inf, np.inf)
    scales = (1.0 + max(_inf_norm(lp.g), _inf_norm(lp.f)), 1.0 + _inf_norm(lp.c))
    for it in range(max_iter):
        (rd, rp, re), res = _measure(lp, z, Gz, w, y, lam, scales)
        if all(r <= tol for r in res):  # G z is carried along the steps: confirm it
            Gz = lp.G @ z  # afresh (all(), not max(): max() skips a NaN after the first)
            (rd, rp, re), res = _measure(lp, z, Gz, w, y, lam, scales)
            if all(r <= tol for r in res):
                return z, it, "optimal", res
        wy = w * y
        mu = float(wy.sum()) / max(m, 1)
        nt = _Newton(st, lp, y / w)
        if not nt.ok:
            return z, it, "singular", res
        dz, dw, dy, dl = nt.step(rd, rp, re, -y)  # rc = −w y
        ap, ad = _longest(w, dw), _longest(y, dy)
        sigma = (_dot(w + ap * dw, y + ad * dy) / m / mu) ** 3 if mu > 0 else 0.0
        rc = sigma * mu - wy - dw * dy
        dz, dw, dy, dl = nt.step(rd, rp, re, rc / w)
        (dz, dw, dy, dl), ap, ad = _gondzio(nt, (dz, dw, dy, dl), w, y, sigma * mu)
        ap, ad = STEP * ap, STEP * ad
        Gz -= ap * (rp + dw)  # G dz = −rp − dw for every direction
        z += ap * dz
        w += ap * dw
        y += ad * dy
        lam += ad * dl
    return z, max_iter, "iteration_limit", res


def _gondzio(nt: _Newton, d0: tuple, w, y, mu_t: float) -> tuple:
    """Gondzio's centrality correctors (Gondzio 1996, *Comput. Optim. Appl.* 6): each
    aims the complementarity products of a longer trial step at ``[β_min μ, β_max μ]``
    and is kept while it lengthens the step. The direction kept and its longest primal
    and dual steps."""
    best = d0
    ap, ad = _longest(w, d0[1]), _longest(y, d0[2])
    for _ in range(CORRECTORS):
        a_best = min(ap, ad)
        a_try = min(1.0, 1.5 * a_best + 0.1)
        v = (w + a_try * best[1]) * (y + a_try * best[2])
        t = np.clip(v, 0.1 * mu_t, 10.0 * mu_t)
        t -= v
        np.maximum(t, -10.0 * mu_t, out=t)
        c = nt.step(None, None, None, t / w)
        cand = tuple(a + b for a, b in zip(best, c, strict=True))
        ap_new, ad_new = _longest(w, cand[1]), _longest(y, cand[2])
        if min(ap_new, ad_new) < 1.01 * a_best:
            break
        best, ap, ad = cand, ap_new, ad_new
    return best, ap, ad


def _refused(c, A: sp.csr_matrix, rl, ru, lo, hi, block) -> str | None:
    """``"invalid"`` or ``"infeasible"`` where the data alone says so (see
    :class:`BandedLPResult`), before any structure is built; else ``None``."""
    m, n = A.shape
    sizes = (c.shape, lo.shape, hi.shape, np.shape(block), rl.shape, ru.shape)
    if sizes != ((n,),) * 4 + ((m,),) * 2:
        return "invalid"
    if not (np.isfinite(c).all() and np.isfinite(A.data).all()):
        return "invalid"
    if any(np.isnan(v).any() for v in (rl, ru, lo, hi)):
        return "invalid"
    for low, up in ((rl, ru), (lo, hi)):
        if np.any(low > up) or np.any(low == np.inf) or np.any(up == -np.inf):
            return "infeasible"
    return None


def _key(A: sp.csr_matrix, rl, ru, lo, hi, block) -> tuple:
    eq = rl == ru
    fixed = lo == hi
    return (
        A.indptr, A.indices, eq, np.isfinite(ru) & ~eq, np.isfinite(rl) & ~eq,
        np.isfinite(hi), np.isfinite(lo), fixed, np.asarray(block),
    )


class BandedLP:
    """Solves LPs ``min cᵀz, rl ≤ A z ≤ ru, lo ≤ z ≤ hi`` whose columns fall in
    ``block`` s (module docstring); keeps the structure of the last pattern it saw, so
    that a sequence of LPs of one pattern (the sequential LP) builds it once."""

    def __init__(self, tol: float = 1e-9, max_iter: int = 100) -> None:
        self.tol, self.max_iter = tol, max_iter
        self._st: _Structure | None = None

    def _structure(self, key: tuple) -> _Structure:
        old = self._st
        same = old is not None and all(
            np.array_equal(a, b) for a, b in zip(old.key, key, strict=True)
        )
        if not same:
            self._st = _Structure(tuple(np.array(k, copy=True) for k in key))
        return self._st

    def solve(self, c, A, rl, ru, lo, hi, block) -> BandedLPResult:
        """The LP; ``z`` in the caller's columns, or why not (``status``)."""
        A = sp.csr_matrix(A, dtype=float, copy=True)
        A.sum_duplicates()
        c, rl, ru, lo, hi = (np.asarray(v, dtype=float) for v in (c, rl, ru, lo, hi))
        refused = _refused(c, A, rl, ru, lo, hi, block)
        if refused is not None:
            return BandedLPResult(None, 0, refused, (np.inf, np.inf, np.inf))
        st = self._structure(_key(A, rl, ru, lo, hi, block))
        if st.too_wide:  # the band would not pay (nor, wide enough, fit in memory)
            return BandedLPResult(None, 0, "too_wide", (np.inf, np.inf, np.inf))
        lp = _scaled(st, c, A, rl, ru, lo, hi)
        if not lp.feasible:
            return BandedLPResult(None, 0, "infeasible", (np.inf, np.inf, np.inf))
        zb, it, status, res = _iterate(st, lp, self.tol, self.max_iter)
        if status != "optimal":
            return BandedLPResult(None, it, status, res)
        z = np.empty(lo.size)
        z[st.order] = zb * lp.col
        z[st.fixed] = lo[st.fixed]
        return BandedLPResult(z, it, status, res)


def solve_banded_lp(c, A, rl, ru, lo, hi, block, tol: float = 1e-9) -> BandedLPResult:
    """One LP by :class:`BandedLP`."""
    return BandedLP(tol).solve(c, A, rl, ru, lo, hi, block)
