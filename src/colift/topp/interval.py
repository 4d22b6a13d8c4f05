"""The admissible ``ṡ²`` of each grid point (the MVC, eq. 24), and the rows that can
bind inside it.

:func:`x_interval` solves the stage LP ``max x`` (and ``min x``) of one-sided rows
exactly, by Newton's method on a concave piecewise-linear gap, compiled
(:mod:`colift.native`) or vectorised in numpy with bitwise the same result;
:func:`prune` keeps only the rows on the envelope over that interval.
"""

from __future__ import annotations

import numpy as np

from .. import native
from .rows import ZERO_INERTIA_TOL, Rows, bound_lines, checked_cap, checked_rows

__all__ = ["prune", "x_interval"]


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
    ``backend`` as for :func:`colift.topp.reachability.reachability`: the same Newton
    steps compiled point by point (:mod:`colift.native`), or vectorised numpy.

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
    lp, lq, up, uq, zx, z0 = bound_lines(rows, pack=False)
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


def _envelope_mask(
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
    lp, lq, up, uq, _, _ = bound_lines(rows)
    kl = _envelope_mask(lp, lq, a, b, upper=True) | ~ok[:, None]
    ku = _envelope_mask(up, uq, a, b, upper=False) | ~ok[:, None]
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
