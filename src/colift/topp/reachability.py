"""Time-optimal path parameterisation by reachability analysis (TOPP-RA).

Collocation on the grid: the rows of stage ``i`` act on ``(u_i, x_i)`` and
``x_{i+1} = x_i + 2Δ_i u_i`` with ``Δ_i = s_{i+1} − s_i`` (the grid need not be uniform:
a refined plan inserts points where the continuous-time check asks for them).
Backward pass: controllable sets ``K_i = [lo_i, hi_i]``.
Forward pass: at each stage the greedy (largest) ``u_i`` that keeps ``x_{i+1}`` in
``K_{i+1}``.

Each stage is a 2-variable LP. Because every row bounds ``u`` by a line in ``x``, the
LP reduces to intersecting half-lines in ``x``: every pair (lower bound on ``u``,
upper bound on ``u``) gives one. The pairs among the rows themselves do not depend
on ``K_{i+1}`` and are computed for the whole grid at once (:func:`x_interval`); only
the pairs with the two rows of ``x_{i+1} ∈ K_{i+1}`` remain in the sequential loop.
The result is the exact LP optimum at every stage, with no ṡ sampling.

The two sequential passes run compiled (:mod:`colift.native`, ``src/colift/_passes.c``)
wherever the install built them, else in pure Python (the ``_backward_py`` and
``_forward_py`` loops below, on each stage's envelope lines); both give bitwise the
same profile.
"""

from __future__ import annotations

import functools
import gc
from collections.abc import Callable
from dataclasses import dataclass
from typing import Literal, ParamSpec, TypeVar

import numpy as np

from .. import native
from ..native import f64
from .rows import (
    ZERO_INERTIA_TOL,
    Rows,
    _lines,
    checked_cap,
    checked_number,
    checked_rows,
    x_interval,
)

__all__ = [
    "Profile",
    "SwitchingPoint",
    "reachability",
    "switching_points",
    "traversal_times",
    "with_rows_ahead",
]

Status = Literal["ok", "infeasible"]
P = ParamSpec("P")
R = TypeVar("R")


@dataclass(frozen=True)
class SwitchingPoint:
    s: float
    kind: str  # "accel_to_brake" | "brake_to_accel" | "mvc_touch"


@dataclass(frozen=True)
class Profile:
    """A time-optimal profile (or the reason there is none).

    Attributes
    ----------
    x
        ``ṡ²`` at the grid points, (N,) [1/s²]; zeros when infeasible.
    u
        ``s̈`` on each interval, (N − 1,) [1/s²].
    K_lo, K_hi
        Controllable sets, (N,); NaN below the point where controllability was lost.
    xmin, xmax
        Admissible ``ṡ²`` at each point (the MVC squared is ``xmax``), capped.
    capped
        Points where nothing but the cap bounds ``ṡ``, (N,) bool.
    """

    status: Status
    message: str
    s_fail: float | None
    x: np.ndarray
    u: np.ndarray
    K_lo: np.ndarray
    K_hi: np.ndarray
    xmin: np.ndarray
    xmax: np.ndarray
    capped: np.ndarray


def traversal_times(s: np.ndarray, x: np.ndarray) -> np.ndarray:
    """``t(s)`` from ``ṡ² = x`` with the trapezoid-in-ṡ rule ``Δt = 2Δs/(ṡ_i + ṡ_{i+1})``."""
    sd = np.sqrt(np.maximum(x, 0.0))
    ds = np.diff(s)
    den = sd[:-1] + sd[1:]
    with np.errstate(divide="ignore"):
        dt = np.where(den > 0, 2.0 * ds / np.where(den > 0, den, 1.0), np.inf)
    return np.concatenate([[0.0], np.cumsum(dt)])


#: rows wider than this are packed by kind before the loops (measured on paper: 12 rows
#: run faster unpacked, the 30 eliminated rows of optimal faster packed)
PACK_ABOVE = 16


def with_rows_ahead(rows: Rows, delta: np.ndarray) -> Rows:
    """``rows`` and, at each stage ``i < N − 1``, the rows of point ``i + 1`` written in
    stage ``i``'s variables: ``gu_{i+1} u + gx_{i+1}(x + 2Δ_i u) + g0_{i+1} ≤ 0``. The
    last point has no stage ahead: its extra rows are the trivial ``−1 ≤ 0``."""
    d2 = 2.0 * delta[:, None]

    def ahead(a: np.ndarray, fill: float) -> np.ndarray:
        return np.concatenate([a, np.full((1, a.shape[1]), fill)], axis=0)

    nxt = Rows(
        gu=ahead(rows.gu[1:] + d2 * rows.gx[1:], 0.0),
        gx=ahead(rows.gx[1:], 0.0),
        g0=ahead(rows.g0[1:], -1.0),
    )
    return Rows.stack(rows, nxt)


def _tol(v: float) -> float:
    return 1e-9 * max(1.0, abs(v))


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


def _gc_paused(fn: Callable[P, R]) -> Callable[P, R]:
    """Run ``fn`` with the cyclic garbage collector paused.

    The reachability loops build many small lists that the collector would otherwise
    scan over and over, which costs more than the work.
    """

    @functools.wraps(fn)
    def wrapper(*args: P.args, **kwargs: P.kwargs) -> R:
        was = gc.isenabled()
        gc.disable()
        try:
            return fn(*args, **kwargs)
        finally:
            if was:
                gc.enable()

    return wrapper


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
    h2c = h2[:, None]
    h2_l = h2.tolist()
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
    # alpha == 0 entries: feasible iff beta >= 0; beta depends on hi/lo, checked below
    z1 = v1 & (a1 == 0)
    z2 = v2 & (a2 == 0)
    has_zero = bool(z1.any() or z2.any())

    # K_{i+1} lies in [0, xmax_{i+1}]: on that range each stage's bound is the envelope
    # of at most two of its lines almost everywhere (:func:`_envelope`); the sequential
    # loop below evaluates only those, as plain Python floats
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
        if lo > hi + _tol(hi):
            return K_lo, K_hi, i
        if lo > hi:
            lo = hi
        klo, khi = max(lo, 0.0), hi
        K_lo[i], K_hi[i] = klo, khi
    return K_lo, K_hi, -1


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


@_gc_paused
def reachability(
    rows: Rows,
    s: np.ndarray,
    *,
    x_start: float = 0.0,
    x_end: float = 0.0,
    x_cap: float = 1e4,
    interval: tuple[np.ndarray, np.ndarray] | None = None,
    ahead: bool = False,
    backend: native.Backend | None = None,
) -> Profile:
    """Rest-to-rest (or given boundary speeds) TOPP-RA on one-sided stage rows.

    Parameters
    ----------
    rows
        ``gu u + gx x + g0 ≤ 0`` at each grid point, (N, m).
    s
        The grid, strictly increasing, (N,); uniform or not.
    x_start, x_end
        ``ṡ²`` at ``s = 0`` and ``s = 1`` [1/s²].
    x_cap
        Upper bound on ``ṡ²`` where nothing else bounds it [1/s²].
    interval
        ``x_interval`` of the stage rows if the caller has it already (with ``ahead``:
        of ``with_rows_ahead(rows, Δ)``, whose x-only rows it alone enforces).
    ahead
        Stage ``i`` also enforces the rows of point ``i + 1`` with its own ``s̈``:
        ``rows_{i+1}(u_i, x_i + 2Δ_i u_i) ≤ 0`` (toppra's *interpolation*
        discretisation), so every row holds at both ends of every interval. Default:
        *collocation*, the rows of point ``i`` only.
    backend
        ``"c"``: the compiled passes (:mod:`colift.native`); ``"python"``: the same
        passes in pure Python, bitwise the same result; default (``None``): the
        compiled ones where they were built at install, else Python.
    """
    rows = checked_rows(rows, "reachability")
    x_cap = checked_cap(x_cap, "reachability")
    s = np.asarray(s, dtype=np.float64)
    N = s.shape[0] if s.ndim == 1 else -1
    if N < 2 or N != rows.gu.shape[0]:
        raise ValueError(
            f"reachability: s must have one point per point of the rows ({rows.gu.shape[0]}), "
            f"at least 2; got shape {s.shape}"
        )
    if not np.all(np.isfinite(s)):
        raise ValueError(f"reachability: s must be finite; got {float(s[~np.isfinite(s)][0])!r}")
    delta = np.diff(s)
    if not np.all(delta > 0):
        i = int(np.flatnonzero(~(delta > 0))[0])
        raise ValueError(
            f"reachability: s must be strictly increasing; s[{i}] = {float(s[i])!r}, "
            f"s[{i + 1}] = {float(s[i + 1])!r}"
        )
    x_start = checked_number(x_start, "x_start (ṡ²)", "reachability", positive=False)
    x_end = checked_number(x_end, "x_end (ṡ²)", "reachability", positive=False)
    if ahead:
        rows = with_rows_ahead(rows, delta)
    if interval is None:
        interval = x_interval(rows, x_cap, backend=backend)
    # 1/(2Δ_i) per stage, as a column for the whole-grid arrays; the last point has no
    # stage ahead of it (its entry only keeps the shapes aligned)
    h2 = 1.0 / (2.0 * np.append(delta, delta[-1]))
    xmin, xmax_raw = interval
    capped = xmax_raw >= x_cap
    xmax = np.minimum(xmax_raw, x_cap)
    compiled = native.backend(backend, "reachability") == "c"
    nan = np.full(N, np.nan)

    def fail(msg: str, i: int, K_lo: np.ndarray, K_hi: np.ndarray) -> Profile:
        return Profile(
            "infeasible",
            msg,
            float(s[i]),
            np.zeros(N),
            np.zeros(N - 1),
            K_lo,
            K_hi,
            xmin,
            xmax,
            capped,
        )

    empty = np.flatnonzero(xmin > xmax + 1e-9 * np.maximum(1.0, np.abs(xmax)))
    if empty.size:
        i = int(empty[0])
        return fail(
            f"no admissible speed at s={s[i]:.6g}: the torque limits cannot be met at any ṡ",
            i,
            nan.copy(),
            nan.copy(),
        )

    xmin_l = xmin.tolist()
    xmax_l = xmax.tolist()
    if not (xmin_l[-1] - _tol(x_end) <= x_end <= xmax_l[-1] + _tol(x_end)):
        return fail(
            f"end speed ṡ={np.sqrt(x_end):.6g} is not admissible at s=1 "
            f"(admissible ṡ there is [{np.sqrt(max(xmin_l[-1], 0.0)):.6g}, "
            f"{np.sqrt(xmax_l[-1]):.6g}])",
            N - 1,
            nan.copy(),
            nan.copy(),
        )
    if compiled:
        K_lo, K_hi, lost = _backward_c(rows, h2, xmin, xmax, x_end)
    else:
        # the Python loops run faster on lines packed by kind, beyond a few rows
        lp, lq, up, uq, _, _ = _lines(rows, pack=rows.m > PACK_ABOVE)
        K_lo, K_hi, lost = _backward_py(lp, lq, up, uq, h2, xmin, xmax, x_end)
    if lost >= 0:
        return fail(
            f"controllability lost at s={s[lost]:.6g}: no admissible s̈ reaches the "
            "controllable set ahead",
            lost,
            K_lo,
            K_hi,
        )

    if not (K_lo[0] - _tol(x_start) <= x_start <= K_hi[0] + _tol(x_start)):
        return fail(
            f"start speed ṡ={np.sqrt(x_start):.6g} is not controllable "
            f"(controllable ṡ at s=0 is [{np.sqrt(K_lo[0]):.6g}, "
            f"{np.sqrt(K_hi[0]):.6g}])",
            0,
            K_lo,
            K_hi,
        )
    x0 = min(max(x_start, float(K_lo[0])), float(K_hi[0]))
    if compiled:
        x, u = _forward_c(rows, h2, delta, K_lo, K_hi, x0)
    else:
        x, u = _forward_py(lp, lq, up, uq, h2, delta, K_lo, K_hi, x0)

    t = traversal_times(s, x)
    if not np.isfinite(t[-1]):
        k = int(np.flatnonzero(~np.isfinite(t))[0]) - 1
        return fail(
            f"the panel cannot leave rest near s={s[k]:.6g} (ṡ = 0 on consecutive grid points)",
            k,
            K_lo,
            K_hi,
        )
    return Profile("ok", "time-optimal profile found", None, x, u, K_lo, K_hi, xmin, xmax, capped)


def switching_points(s: np.ndarray, prof: Profile, rel: float = 1e-6) -> list[SwitchingPoint]:
    """Where ``s̈`` changes sign and where ``ṡ²`` touches the MVC (one entry per contact)."""
    out: list[SwitchingPoint] = []
    if prof.status != "ok":
        return out
    u = prof.u
    thr = rel * max(1.0, float(np.max(np.abs(u))))
    sign = np.where(u > thr, 1, np.where(u < -thr, -1, 0))
    nz = np.flatnonzero(sign)
    for a, b in zip(nz[:-1], nz[1:], strict=True):
        if sign[a] != sign[b]:
            kind = "accel_to_brake" if sign[a] > 0 else "brake_to_accel"
            out.append(SwitchingPoint(float(s[b]), kind))
    touch = (prof.x >= (1.0 - rel) * prof.xmax) & (prof.xmax > 0) & ~prof.capped
    idx = np.flatnonzero(touch)
    if idx.size:
        starts = idx[np.concatenate([[True], np.diff(idx) > 1])]
        out.extend(SwitchingPoint(float(s[i]), "mvc_touch") for i in starts)
    return sorted(out, key=lambda p: p.s)
