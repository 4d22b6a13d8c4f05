"""The TOPP-RA passes over precomputed rows, compiled or in pure Python.

Each stage is a 2-variable LP. Because every row bounds ``u`` by a line in ``x``, the
LP reduces to intersecting half-lines in ``x``: every pair (lower bound on ``u``,
upper bound on ``u``) gives one. The pairs among the rows themselves do not depend
on ``K_{i+1}`` and are computed for the whole grid at once
(:func:`~colift.topp.interval.x_interval`); only the pairs with the two rows of
``x_{i+1} ∈ K_{i+1}`` remain in the sequential loop. The result is the exact LP
optimum at every stage, with no ṡ sampling.

The two sequential passes run compiled (:mod:`colift.native`, ``src/colift/_passes.c``)
wherever the install built them, else in pure Python (the ``_backward_py`` and
``_forward_py`` loops below, on each stage's envelope lines); both give bitwise the
same profile. :class:`RowsPasses` runs either for
:func:`~colift.topp.driver.run_reachability`.
"""

from __future__ import annotations

from functools import cached_property

import numpy as np

from .. import native
from ..native import f64
from .driver import rel_tol
from .rows import ZERO_INERTIA_TOL, Rows, bound_lines

__all__ = ["PACK_ABOVE", "RowsPasses"]

#: rows wider than this are packed by kind before the loops (measured on paper: 12 rows
#: run faster unpacked, the 30 eliminated rows of optimal faster packed)
PACK_ABOVE = 16


class RowsPasses:
    """The backward and forward passes on the rows ``gu u + gx x + g0 ≤ 0`` (N, m) of
    the grid with steps ``delta`` (N − 1,): compiled (``compiled``) or in Python."""

    def __init__(self, rows: Rows, delta: np.ndarray, compiled: bool) -> None:
        self.rows = rows
        self.delta = delta
        self.compiled = compiled
        # 1/(2Δ_i) per stage, as a column for the whole-grid arrays; the last point has
        # no stage ahead of it (its entry only keeps the shapes aligned)
        self.h2 = 1.0 / (2.0 * np.append(delta, delta[-1]))

    @cached_property
    def _lines(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """``(lp, lq, up, uq)`` for the Python loops, which run faster on lines packed
        by kind beyond a few rows."""
        lp, lq, up, uq, _, _ = bound_lines(self.rows, pack=self.rows.m > PACK_ABOVE)
        return lp, lq, up, uq

    def backward(
        self, xmin: np.ndarray, xmax: np.ndarray, x_end: float
    ) -> tuple[np.ndarray, np.ndarray, int]:
        if self.compiled:
            return _backward_c(self.rows, self.h2, xmin, xmax, x_end)
        return _backward_py(*self._lines, self.h2, xmin, xmax, x_end)

    def forward(
        self, K_lo: np.ndarray, K_hi: np.ndarray, x0: float, xmax: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray]:
        if self.compiled:
            return _forward_c(self.rows, self.h2, self.delta, K_lo, K_hi, x0)
        return _forward_py(*self._lines, self.h2, self.delta, K_lo, K_hi, x0)


def _backward_c(
    rows: Rows, h2: np.ndarray, xmin: np.ndarray, xmax: np.ndarray, x_end: float
) -> tuple[np.ndarray, np.ndarray, int]:
    N, m = rows.gu.shape
    K_lo = np.full(N, np.nan)
    K_hi = np.full(N, np.nan)
    K_lo[-1] = K_hi[-1] = x_end
    lost = native.kernels().backward(
        N, m, f64(rows.gu), f64(rows.gx), f64(rows.g0), ZERO_INERTIA_TOL,
        f64(h2), f64(xmin), f64(xmax), float(x_end), K_lo, K_hi,
    )  # fmt: skip
    return K_lo, K_hi, int(lost)


def _forward_c(
    rows: Rows, h2: np.ndarray, delta: np.ndarray, K_lo: np.ndarray, K_hi: np.ndarray, x0: float
) -> tuple[np.ndarray, np.ndarray]:
    N, m = rows.gu.shape
    x = np.empty(N)
    u = np.empty(N - 1)
    native.kernels().forward(
        N, m, f64(rows.gu), f64(rows.gx), f64(rows.g0), ZERO_INERTIA_TOL,
        f64(h2), f64(delta), f64(np.maximum(K_lo, 0.0)), f64(K_hi), float(x0), x, u,
    )  # fmt: skip
    return x, u


def _backward_py(
    lp: np.ndarray,
    lq: np.ndarray,
    up: np.ndarray,
    uq: np.ndarray,
    h2: np.ndarray,
    xmin: np.ndarray,
    xmax: np.ndarray,
    x_end: float,
) -> tuple[np.ndarray, np.ndarray, int]:
    """The backward pass in pure Python: ``(K_lo, K_hi, stage where controllability was
    lost or −1)``; ``K`` is NaN below that stage."""
    N = lp.shape[0]
    h2_l = h2.tolist()
    (uh_c, uh_d, ul_c, ul_d, lh_c, lh_d, ll_c, ll_d), z1, z2 = _stage_lines(
        lp, lq, up, uq, h2, xmax, x_end
    )
    has_zero = bool(z1.any() or z2.any())
    xmin_l = xmin.tolist()
    xmax_l = xmax.tolist()

    K_lo = np.full(N, np.nan)
    K_hi = np.full(N, np.nan)
    K_lo[-1] = K_hi[-1] = x_end
    klo, khi = x_end, x_end
    for i in range(N - 2, -1, -1):
        hi = xmax_l[i]
        for c, d in zip(uh_c[i], uh_d[i]):  # noqa: B905 - equal lengths by construction
            v = c * khi + d
            if v < hi:
                hi = v
        for c, d in zip(ul_c[i], ul_d[i]):  # noqa: B905
            v = c * klo + d
            if v < hi:
                hi = v
        lo = xmin_l[i]
        for c, d in zip(lh_c[i], lh_d[i]):  # noqa: B905
            v = c * khi + d
            if v > lo:
                lo = v
        for c, d in zip(ll_c[i], ll_d[i]):  # noqa: B905
            v = c * klo + d
            if v > lo:
                lo = v
        if has_zero:
            h2i = h2_l[i]
            if np.any(z1[i] & (khi * h2i - lp[i] < 0)) or np.any(z2[i] & (up[i] - klo * h2i < 0)):
                lo, hi = 1.0, 0.0
        if lo > hi + rel_tol(hi):
            return K_lo, K_hi, i
        if lo > hi:
            lo = hi
        klo, khi = max(lo, 0.0), hi
        K_lo[i], K_hi[i] = klo, khi
    return K_lo, K_hi, -1


def _stage_lines(
    lp: np.ndarray,
    lq: np.ndarray,
    up: np.ndarray,
    uq: np.ndarray,
    h2: np.ndarray,
    xmax: np.ndarray,
    x_end: float,
) -> tuple[tuple[list, ...], np.ndarray, np.ndarray]:
    """The backward pass's bounds on ``x_i`` from ``K_{i+1} = [lo, hi]``, per stage.

    Returns the envelope lines (:func:`_envelope`, per-stage lists of slopes and
    offsets) of ``x ≤ c·hi + d``, ``x ≤ c·lo + d``, ``x ≥ c·hi + d``, ``x ≥ c·lo + d``,
    and the masks (N, m) of the lines whose ``x``-coefficient is zero (group 1:
    ``x_{i+1} ≤ hi``, group 2: ``x_{i+1} ≥ lo``), checked against ``K_{i+1}`` itself.
    """
    N = lp.shape[0]
    h2c = h2[:, None]
    # Stage bounds from the pairs with x_{i+1} ≤ hi (group 1, lower lines) and with
    # x_{i+1} ≥ lo (group 2, upper lines): ``x ≤ c·hi + d`` or ``x ≤ c·lo + d`` (and the
    # same with ≥) after dividing by alpha. Inactive entries are ±inf constants.
    with np.errstate(divide="ignore", invalid="ignore"):
        a1 = lq + h2c  # (lq + 1/2Δ) x <= hi/2Δ - lp
        a2 = -h2c - uq  # (-1/2Δ - uq) x <= up - lo/2Δ
        v1 = np.isfinite(lp)
        v2 = np.isfinite(up)
        ch1 = np.where(v1 & (a1 != 0), h2c / np.where(a1 != 0, a1, 1.0), 0.0)
        d1 = np.where(v1 & (a1 != 0), -lp / np.where(a1 != 0, a1, 1.0), 0.0)
        cl2 = np.where(v2 & (a2 != 0), -h2c / np.where(a2 != 0, a2, 1.0), 0.0)
        d2 = np.where(v2 & (a2 != 0), up / np.where(a2 != 0, a2, 1.0), 0.0)
    # alpha == 0 entries: feasible iff beta >= 0; beta depends on hi/lo, checked there
    z1 = v1 & (a1 == 0)
    z2 = v2 & (a2 == 0)

    # K_{i+1} lies in [0, xmax_{i+1}]: on that range each stage's bound is the envelope
    # of at most two of its lines almost everywhere (:func:`_envelope`); the sequential
    # loop evaluates only those, as plain Python floats
    zero_rng = np.zeros(N)
    next_rng = np.append(np.maximum(xmax[1:], x_end), x_end)

    def group(c: np.ndarray, d: np.ndarray, mask: np.ndarray, fill: float, lowest: bool):
        cols = np.flatnonzero(mask.any(axis=0))
        C = np.where(mask, c, 0.0)[:, cols]
        Dm = np.where(mask, d, fill)[:, cols]
        return _envelope(C, Dm, zero_rng, next_rng, lowest=lowest)

    uh_c, uh_d = group(ch1, d1, v1 & (a1 > 0), np.inf, True)  # x ≤ c·hi + d
    ul_c, ul_d = group(cl2, d2, v2 & (a2 > 0), np.inf, True)  # x ≤ c·lo + d
    lh_c, lh_d = group(ch1, d1, v1 & (a1 < 0), -np.inf, False)  # x ≥ c·hi + d
    ll_c, ll_d = group(cl2, d2, v2 & (a2 < 0), -np.inf, False)  # x ≥ c·lo + d
    return (uh_c, uh_d, ul_c, ul_d, lh_c, lh_d, ll_c, ll_d), z1, z2


def _forward_py(
    lp: np.ndarray,
    lq: np.ndarray,
    up: np.ndarray,
    uq: np.ndarray,
    h2: np.ndarray,
    delta: np.ndarray,
    K_lo: np.ndarray,
    K_hi: np.ndarray,
    x0: float,
) -> tuple[np.ndarray, np.ndarray]:
    """The forward greedy pass in pure Python: ``(x (N,), u (N − 1,))``. ``x_i`` lies in
    ``K_i``, so each stage needs the envelope of its lines on ``K_i`` only."""
    N = lp.shape[0]
    h2_l = h2.tolist()
    delta_l = delta.tolist()
    Klo0 = np.maximum(K_lo, 0.0)
    cu = np.flatnonzero(np.isfinite(up).any(axis=0))
    cl = np.flatnonzero(np.isfinite(lp).any(axis=0))
    uq_l, up_l = _envelope(uq[:, cu], up[:, cu], Klo0, K_hi, lowest=True)
    lq_l, lp_l = _envelope(lq[:, cl], lp[:, cl], Klo0, K_hi, lowest=False)
    Kl = Klo0.tolist()
    Kh = K_hi.tolist()
    x = np.empty(N)
    u = np.empty(N - 1)
    xi = x0
    x[0] = xi
    for i in range(N - 1):
        h2i = h2_l[i]
        u_hi = (Kh[i + 1] - xi) * h2i
        for c, d in zip(uq_l[i], up_l[i]):  # noqa: B905
            v = c * xi + d
            if v < u_hi:
                u_hi = v
        u_lo = (Kl[i + 1] - xi) * h2i
        for c, d in zip(lq_l[i], lp_l[i]):  # noqa: B905
            v = c * xi + d
            if v > u_lo:
                u_lo = v
        ui = u_hi if u_hi >= u_lo else u_lo  # equal up to round-off when u_hi < u_lo
        xn = xi + 2.0 * delta_l[i] * ui
        xn = min(max(xn, Kl[i + 1], 0.0), Kh[i + 1])
        u[i] = (xn - xi) * h2i
        x[i + 1] = xn
        xi = xn
    return x, u


def _envelope(
    C: np.ndarray, D: np.ndarray, lo: np.ndarray, hi: np.ndarray, *, lowest: bool = True
) -> tuple[list, list]:
    """Per stage, lines ``C h + D`` (N, m) whose minimum (``lowest``) or maximum equals
    that of all of them for every ``h`` in ``[lo, hi]`` (N,): two where that is exact,
    else all ``m``.

    The lower envelope of lines is concave. If the lines lowest at ``lo`` and at ``hi``
    also reach the envelope at their crossing, the envelope is those two lines on the
    whole range (a concave function that equals a line at both ends of an interval and
    never exceeds it is that line), so the sequential loop needs only them. The upper
    envelope likewise, mirrored. Inactive entries (``D = ±inf``) never count. Returns
    per-stage lists of ``C`` and ``D``.
    """
    N, m = C.shape
    if m <= 2:
        return C.tolist(), D.tolist()
    sg = 1.0 if lowest else -1.0
    Cs, Ds = sg * C, sg * D
    rows = np.arange(N)
    with np.errstate(invalid="ignore"):
        j0 = np.argmin(Cs * lo[:, None] + Ds, axis=1)
        j1 = np.argmin(Cs * hi[:, None] + Ds, axis=1)
        c0, d0, c1, d1 = C[rows, j0], D[rows, j0], C[rows, j1], D[rows, j1]
        dc = c0 - c1
        hc = np.where(dc != 0, (d1 - d0) / np.where(dc != 0, dc, 1.0), lo)
        hc = np.clip(np.nan_to_num(hc, nan=0.0, posinf=0.0, neginf=0.0), lo, hi)
        env = np.minimum(sg * (c0 * hc + d0), sg * (c1 * hc + d1))
        exact = (j0 == j1) | ((Cs * hc[:, None] + Ds).min(axis=1) >= env)
    Cl = np.column_stack([c0, c1]).tolist()
    Dl = np.column_stack([d0, d1]).tolist()
    for i in np.flatnonzero(~exact).tolist():
        Cl[i], Dl[i] = C[i].tolist(), D[i].tolist()
    return Cl, Dl
