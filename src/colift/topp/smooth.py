"""The motion of a smooth plan (issue 20): ``s̈`` continuous along the path.

A time-optimal profile has ``s̈`` constant on each grid interval, so ``s̈`` steps at the
grid points and the joint jerk there is unbounded. A smooth plan gives ``ṡ² = x_k`` and
``s̈ = u_k`` at every grid point (N each) and on interval ``k = [s_k, s_{k+1}]``
(``Δ = s_{k+1} − s_k``, ``σ = s − s_k``, ``f = σ/Δ``) takes

- ``s̈`` linear in ``s``: ``u(s) = u_k + (u_{k+1} − u_k) f``, so ``ṡ²`` is the quadratic
  ``x(s) = x_k + 2u_k σ + (u_{k+1} − u_k) σ²/Δ`` (``dx/ds = 2u``) and
  ``x_{k+1} = x_k + (u_k + u_{k+1}) Δ``; the path jerk is ``s⃛ = ṡ u′``,
  ``u′ = (u_{k+1} − u_k)/Δ``;
- at an end at rest with ``s̈ = 0`` there (``x = u = 0``: ``[planner] smooth_ends``) the
  linear ``s̈`` would never leave the end (``ṡ ∝ σ``). There the interval is a constant
  path jerk in time, ``s = s_0 + j t³/6`` (the rest singularity: ``u′ → ∞`` while
  ``ṡ u′ = j`` stays finite), so ``x(s) = x_1 f^{4/3}``, ``u(s) = u_1 f^{1/3}``,
  ``x_1 = 1.5 u_1 Δ`` and ``s⃛ = u_1 √x_1 / (3Δ)`` on the first interval; mirrored
  (``1 − f``, ``x_{N−2} = −1.5 u_{N−2} Δ``) on the last.

Which model an interval follows is read from the numbers alone (an end with
``x = u = 0`` is a cubic start or stop), so a result file needs nothing else.
"""

from __future__ import annotations

import numpy as np

__all__ = ["cubic_ends", "smooth_at", "smooth_fractions", "smooth_times"]

#: Gauss–Legendre points of the interval times (measured: 16 points and 64 agree to
#: 1e-13 relative on `paper` at 201 points)
_GL = np.polynomial.legendre.leggauss(16)


def cubic_ends(x: np.ndarray, u: np.ndarray) -> tuple[bool, bool]:
    """Whether the first and the last interval are constant-jerk starts from or stops at
    rest (``x = u = 0`` at that end)."""
    return bool(x[0] == 0.0 and u[0] == 0.0), bool(x[-1] == 0.0 and u[-1] == 0.0)


def smooth_at(
    s: np.ndarray, x: np.ndarray, u: np.ndarray, k: np.ndarray, f: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(ṡ², s̈, s⃛)`` of the smooth plan ``(x, u)`` (N,) each on the grid ``s`` at the
    points ``s_k + f (s_{k+1} − s_k)`` (``k``, ``f`` (M,)): [1/s², 1/s², 1/s³]."""
    d = s[k + 1] - s[k]
    du = u[k + 1] - u[k]
    xq = x[k] + (2.0 * u[k] + du * f) * f * d
    uq = u[k] + du * f
    jq = np.sqrt(np.maximum(xq, 0.0)) * du / d
    first, last = cubic_ends(x, u)
    N = s.shape[0]
    for on, kk, g in ((first, 0, f), (last, N - 2, 1.0 - f)):
        if not on:
            continue
        m = k == kk
        p = 1 if kk == 0 else N - 2  # the interval's node off the rest
        gm = np.maximum(g[m], 0.0)
        xq[m] = x[p] * gm ** (4.0 / 3.0)
        uq[m] = u[p] * np.cbrt(gm)
        sign = 1.0 if kk == 0 else -1.0
        jq[m] = sign * u[p] * np.sqrt(max(x[p], 0.0)) / (3.0 * d[m])
    return xq, uq, jq


def smooth_times(s: np.ndarray, x: np.ndarray, u: np.ndarray) -> np.ndarray:
    """The time at every grid point (N,) [s] of the smooth plan ``(x, u)``: ``∫ ds/ṡ``
    on each interval by Gauss–Legendre quadrature, with ``σ = Δw²`` (or ``Δ(1 − w²)``)
    so that a slow end of the interval is no singularity; ``3Δ/√x`` on a cubic end
    interval (its ``τ = √(6Δ/|u|)``). ``inf`` from the first interval where ``ṡ²``
    reaches 0 inside (the plan does not reach the end)."""
    N = s.shape[0]
    d = np.diff(s)
    w, wt = _GL
    w = 0.5 * (w + 1.0)  # on [0, 1]
    wt = 0.5 * wt
    left = x[:-1] <= x[1:]  # the slower end: substitute there
    # f(w) and df/dw for each interval (N − 1, P)
    f = np.where(left[:, None], w[None, :] ** 2, 1.0 - w[None, :] ** 2)
    dfdw = np.where(left[:, None], 2.0 * w[None, :], 2.0 * w[None, :])
    k = np.repeat(np.arange(N - 1), w.size)
    xq = smooth_at(s, x, u, k, f.ravel())[0].reshape(N - 1, w.size)
    with np.errstate(divide="ignore", invalid="ignore"):
        integrand = np.where(xq > 0.0, dfdw / np.sqrt(np.where(xq > 0, xq, 1.0)), np.inf)
    dt = d * (integrand * wt[None, :]).sum(axis=1)
    dt = np.where(_dips(x, u, d), np.inf, dt)
    first, last = cubic_ends(x, u)
    if first:
        dt[0] = 3.0 * d[0] / np.sqrt(x[1]) if x[1] > 0 else np.inf
    if last:
        dt[-1] = 3.0 * d[-1] / np.sqrt(x[-2]) if x[-2] > 0 else np.inf
    return np.concatenate([[0.0], np.cumsum(dt)])


def _dips(x: np.ndarray, u: np.ndarray, d: np.ndarray) -> np.ndarray:
    """Intervals (N − 1,) whose quadratic ``ṡ²`` reaches 0 strictly inside (``s̈``
    crosses 0 upwards there while ``ṡ² ≤ 0``)."""
    du = u[1:] - u[:-1]
    with np.errstate(divide="ignore", invalid="ignore"):
        fs = np.where(du > 0, -u[:-1] / du, -1.0)
    inside = (fs > 0) & (fs < 1)
    xmin = x[:-1] + (2.0 * u[:-1] + du * fs) * fs * d
    return inside & (xmin <= 0.0)


def smooth_fractions(
    s: np.ndarray, x: np.ndarray, u: np.ndarray, t: np.ndarray, ts: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Interval ``k`` and fraction ``f`` (M,) each where the smooth plan ``(x, u)`` with
    node times ``t`` (:func:`smooth_times`) is at the times ``ts``: ``f`` solves
    ``t_k + ∫ ds/ṡ = ts`` by bisection (60 halvings: to the last bit of ``f``) with the
    quadrature of :func:`smooth_times` on ``[0, f]``; in closed form on a cubic end."""
    N = s.shape[0]
    ts = np.clip(np.asarray(ts, dtype=float), 0.0, t[-1])
    k = np.clip(np.searchsorted(t, ts, side="right") - 1, 0, N - 2)
    d = (s[k + 1] - s[k])[:, None]
    w, wt = _GL
    w = 0.5 * (w + 1.0)
    wt = 0.5 * wt
    target = ts - t[k]

    def elapsed(f: np.ndarray) -> np.ndarray:  # ∫_0^f of the interval, σ = f w²
        ff = f[:, None] * w[None, :] ** 2
        kk = np.repeat(k, w.size)
        xq = smooth_at(s, x, u, kk, ff.ravel())[0].reshape(ff.shape)
        with np.errstate(divide="ignore", invalid="ignore"):
            g = 2.0 * f[:, None] * w[None, :] / np.sqrt(np.where(xq > 0, xq, np.nan))
        return (d * np.nan_to_num(g, nan=np.inf) * wt[None, :]).sum(axis=1)

    lo, hi = np.zeros(ts.shape), np.ones(ts.shape)
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        ahead = elapsed(mid) < target
        lo, hi = np.where(ahead, mid, lo), np.where(ahead, hi, mid)
    f = 0.5 * (lo + hi)
    first, last = cubic_ends(x, u)
    if first:
        m = k == 0
        f[m] = np.minimum(target[m] / (t[1] - t[0]), 1.0) ** 3
    if last:
        m = k == N - 2
        f[m] = 1.0 - np.maximum(1.0 - target[m] / (t[-1] - t[-2]), 0.0) ** 3
    f[ts >= t[-1]] = 1.0
    return k, f
