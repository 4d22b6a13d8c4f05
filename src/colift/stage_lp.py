"""TOPP-RA with ``η`` as variables of every stage LP (issue 10 §3).

The stage LPs of strategy ``optimal`` are solved in the variables ``v = (u, x, η)``,
``2 + k`` of them, on the box rows themselves (``m`` two-sided rows, or ``2m``
one-sided ones when a bound is affine in ``x``), instead of on the zonotope facets
of :func:`~colift.constraints.eliminate_eta` (``2·C(m, k + 1)`` rows). This is the
formulation toppra had in v0.1. Nothing here assumes two robots or ``k ≤ 3``.

Per grid point ``i`` the LPs are:

- MVC (eq. 24): ``max x`` and ``min x`` subject to the box rows at ``i``;
- backward pass: ``max x_i`` and ``min x_i`` subject to the box rows at ``i`` and
  ``x_i + 2Δ_i u_i ∈ K_{i+1}``;
- forward pass: ``max u_i`` at the ``x_i`` reached, subject to the same rows;
- the admissible ``s̈`` at the planned ``ṡ``: ``min u`` and ``max u`` at ``x_i``.

Solver: daqp (dual active set) in its proximal mode for LPs, one call per LP on
rows scaled to unit norm. The proximal-point iteration of an LP ends on an optimal
vertex of the active set it identified, so the optimum is exact up to round-off
(measured against the elimination: T agrees to about 1e-12, see
``tests/test_stage_lp.py``), not merely regularised. Each call's exit flag is
checked; a failure other than infeasibility falls back to HiGHS (``scipy``).
"""

from __future__ import annotations

import logging

import daqp
import numpy as np
from scipy.optimize import linprog

from .constraints import BoxRows, dedup
from .topp import Profile, _gc_paused, _tol, traversal_times

__all__ = ["LpStages"]

log = logging.getLogger(__name__)

#: daqp's infinity
INF = 1e30
#: daqp settings: proximal LP mode and a feasibility tolerance on unit-norm rows
DAQP_SETTINGS = {"eps_prox": 1e-6, "primal_tol": 1e-9}
#: tolerance of the optimality certificate of a daqp answer (unit-norm rows)
CERT_TOL = 1e-9
#: rows tried, closest to active first, to complete a short working set
COMPLETE_TRIES = 3
#: relative room given to the ``x_{i+1} ∈ K_{i+1}`` row, as the elimination's ``_tol``
K_ROOM = 1e-9

#: daqp exit flags that mean "optimal" (1) and "infeasible" (-1)
_OPTIMAL = 1
_INFEASIBLE = -1


class LpStages:
    """The stage LPs of one box, ready to be solved point by point.

    Parameters
    ----------
    box
        Every row of the plan (torques and ``[limits]``), ``D`` of shape (N, m, k).
    x_max
        An extra upper bound on ``x = ṡ²`` per point, (N,), e.g. the friction
        linearisation point; ``None`` for none.
    """

    name = "lp"

    def __init__(self, box: BoxRows, x_max: np.ndarray | None = None) -> None:
        box = dedup(box)
        N, m, k = box.D.shape
        d = 2 + k
        self.N, self.k, self.d = N, k, d
        self.box = box
        self.x_max = None if x_max is None else np.asarray(x_max, dtype=float)
        lo0 = box.mid0 - box.rad0 - box.C
        hi0 = box.mid0 + box.rad0 - box.C
        if np.any(box.rad1):
            # bounds affine in x with different slopes: each side is its own row,
            # A u + (Bx − mid1 ∓ rad1) x + D η ≤/≥ mid0 ± rad0 − C
            Gu = np.concatenate([box.A, box.A], axis=1)
            Gx = np.concatenate([box.Bx - box.mid1 - box.rad1, box.Bx - box.mid1 + box.rad1], 1)
            GD = np.concatenate([box.D, box.D], axis=1)
            lo = np.concatenate([np.full((N, m), -np.inf), lo0], axis=1)
            hi = np.concatenate([hi0, np.full((N, m), np.inf)], axis=1)
        else:
            Gu, Gx, GD, lo, hi = box.A, box.Bx - box.mid1, box.D, lo0, hi0
        G = np.concatenate([Gu[..., None], Gx[..., None], GD], axis=2)  # (N, r, d)
        # unit-norm rows: daqp's tolerances are absolute
        nrm = np.linalg.norm(G, axis=2)
        nrm = np.where(nrm > 0, nrm, 1.0)
        G = G / nrm[..., None]
        lo, hi = lo / nrm, hi / nrm
        r = G.shape[1]
        # the row x + 2Δu ∈ K (its coefficients are set per stage), last
        self._A = np.zeros((N, r + 1, d))
        self._A[:, :r] = G
        self._A[:, r, 1] = 1.0
        self._lo = np.empty((N, d + r + 1))
        self._hi = np.empty((N, d + r + 1))
        self._lo[:, :d], self._hi[:, :d] = -INF, INF
        self._lo[:, 1] = 0.0
        self._lo[:, d : d + r] = np.clip(np.nan_to_num(lo, neginf=-INF), -INF, INF)
        self._hi[:, d : d + r] = np.clip(np.nan_to_num(hi, posinf=INF), -INF, INF)
        self._lo[:, -1], self._hi[:, -1] = -INF, INF
        self._sense = np.zeros(d + r + 1, dtype=np.int32)
        # every row daqp sees, simple bounds first (the K row is updated per stage)
        self._full = np.zeros((N, d + r + 1, d))
        self._full[:, :d] = np.eye(d)
        self._H = np.zeros((d, d))
        self._c = {}
        for key, (j, sgn) in {"max_x": (1, -1.0), "min_x": (1, 1.0), "max_u": (0, -1.0)}.items():
            c = np.zeros(d)
            c[j] = sgn
            self._c[key] = c
        self._c["min_u"] = -self._c["max_u"]
        self.lps = 0
        self.fallbacks = 0

    @property
    def rows(self) -> int:
        """One-sided rows per point (the K row not counted)."""
        return int(2 * self.box.D.shape[1])

    # ------------------------------------------------------------------ one LP

    def _solve(self, i: int, key: str, lo: np.ndarray, hi: np.ndarray) -> float | None:
        """The optimal objective variable (``x`` or ``u``) of one LP; ``None`` if infeasible.

        daqp's answer is accepted only with a certificate: the vertex of its working set
        (solved exactly) must satisfy every row, and the multipliers of that working set
        must have the signs of optimality. Otherwise HiGHS solves the LP.
        """
        self.lps += 1
        j = 0 if key in ("max_u", "min_u") else 1
        c = self._c[key]
        v, _, flag, info = daqp.solve(self._H, c, self._A[i], hi, lo, self._sense, **DAQP_SETTINGS)
        if flag == _INFEASIBLE:
            return None
        if flag == _OPTIMAL:
            lam = info["lam"]
            na = np.count_nonzero(lam)
            if na == self.d:
                # a full working set: daqp's point is its vertex, whatever the proximal
                # term (measured exact to round-off on every LP of the test cells)
                return float(v[j])
            if na == 1 and lam[j] != 0:
                # only the objective's own bound is active (e.g. min x = 0)
                return float(hi[j] if lam[j] > 0 else lo[j])
            exact = self._certify(i, c, lo, hi, v, lam)
            if exact is not None:
                return float(exact[j])
            value = self._dual_value(i, c, lo, hi, v, lam)
            if value is not None:
                return value
        return self._fallback(i, key, lo, hi)

    def _dual_value(
        self, i: int, c: np.ndarray, lo: np.ndarray, hi: np.ndarray, v: np.ndarray, lam: np.ndarray
    ) -> float | None:
        """The optimal value by LP duality when the optimum is not a vertex of daqp's
        working set (a degenerate optimal face: e.g. ``max x`` bound by rows free of
        ``η``, with ``η`` free in a polytope, as the velocity rows of spatial arms leave).

        Multipliers ``μ`` of daqp's active rows solving ``c + Aᵀμ = 0`` exactly, with the
        signs of optimality, give the bound ``cᵀv' ≥ −Σ μ_a b_a`` for every feasible
        ``v'``; daqp's point, checked feasible, attains it up to ``CERT_TOL``: then the
        bound is the optimum. Otherwise ``None`` (HiGHS decides).
        """
        d = self.d
        full = self._full[i]
        full[d:] = self._A[i]
        act = np.flatnonzero(lam)
        if act.size == 0:
            return None
        upper = lam[act] > 0
        M = full[act]
        mu, *_ = np.linalg.lstsq(M.T, -c, rcond=None)
        if np.abs(M.T @ mu + c).max() > 1e-12:
            return None  # not stationary on this working set
        if np.any(np.where(upper, mu, -mu) < -CERT_TOL):
            return None
        b = np.where(upper, hi[act], lo[act])
        bound = -float(mu @ b)  # ≤ cᵀv' for every feasible v'
        g = full @ v
        room = CERT_TOL * (1.0 + np.abs(v).max())
        if np.any(g > hi + room) or np.any(g < lo - room):
            return None
        primal = float(c @ v)
        if abs(primal - bound) > CERT_TOL * (1.0 + abs(bound)):
            return None
        j = int(np.flatnonzero(c)[0])
        return bound * float(c[j])  # c = ±e_j: the objective is ±v_j

    def _certify(
        self, i: int, c: np.ndarray, lo: np.ndarray, hi: np.ndarray, v: np.ndarray, lam: np.ndarray
    ) -> np.ndarray | None:
        """The exact optimum near daqp's answer, or ``None`` if none is certified.

        For a working set smaller than ``2 + k`` rows, where the proximal iteration may
        stop short of the optimum (measured: up to 1e-5 relative in ``x``): the working
        set is completed by the rows closest to active at daqp's point, one try each,
        and a vertex is accepted only if it satisfies every row and its multipliers
        have the signs of optimality.
        """
        d = self.d
        full = self._full[i]
        full[d:] = self._A[i]
        act = np.flatnonzero(lam)
        side = lam[act] > 0  # upper side active
        g = full @ v
        slack_hi, slack_lo = hi - g, g - lo
        slack = np.minimum(slack_hi, slack_lo)
        slack[act] = np.inf
        need = d - act.size
        if need <= 0:
            return None
        order = np.argsort(slack)
        tries = [order[:need]] if need > 1 else [order[t : t + 1] for t in range(COMPLETE_TRIES)]
        for extra in tries:
            rows = np.concatenate([act, extra])
            upper = np.concatenate([side, slack_hi[extra] <= slack_lo[extra]])
            M = full[rows]
            b = np.where(upper, hi[rows], lo[rows])
            try:
                vs = np.linalg.solve(M, b)
                mu = np.linalg.solve(M.T, -c)
            except np.linalg.LinAlgError:
                continue
            # optimality: upper-side multipliers ≥ 0, lower-side ≤ 0 (daqp's convention)
            if np.any(np.where(upper, mu, -mu) < -CERT_TOL):
                continue
            gs = full @ vs
            room = CERT_TOL * (1.0 + np.abs(vs).max())
            if np.any(gs > hi + room) or np.any(gs < lo - room):
                continue
            return vs
        return None

    def _fallback(self, i: int, key: str, lo: np.ndarray, hi: np.ndarray) -> float | None:
        """The same LP by HiGHS (scipy), for a daqp exit other than optimal/infeasible."""
        self.fallbacks += 1
        d = self.d
        A = self._A[i]
        big = INF / 10
        bl = np.where(lo[d:] <= -big, -np.inf, lo[d:])
        bu = np.where(hi[d:] >= big, np.inf, hi[d:])
        fin_u, fin_l = np.isfinite(bu), np.isfinite(bl)
        A_ub = np.vstack([A[fin_u], -A[fin_l]])
        b_ub = np.concatenate([bu[fin_u], -bl[fin_l]])
        bounds = [
            (None if a <= -big else a, None if b >= big else b)
            for a, b in zip(lo[:d], hi[:d], strict=True)
        ]
        res = linprog(self._c[key], A_ub=A_ub, b_ub=b_ub, bounds=bounds, method="highs")
        log.debug("stage LP %s at point %d fell back to HiGHS: %s", key, i, res.message)
        if res.status == 2:
            return None
        if res.status == 3:  # unbounded: only u can be
            return -np.inf if key == "min_u" else np.inf
        if res.status != 0:
            raise RuntimeError(f"stage LP at point {i} failed in daqp and HiGHS: {res.message}")
        return float(res.x[0 if key in ("max_u", "min_u") else 1])

    def _bounds(self, i: int, x_cap: float) -> tuple[np.ndarray, np.ndarray]:
        lo, hi = self._lo[i].copy(), self._hi[i].copy()
        cap = x_cap if self.x_max is None else min(x_cap, float(self.x_max[i]))
        hi[1] = cap
        return lo, hi

    def _k_row(
        self,
        i: int,
        delta: float,
        lo: np.ndarray,
        hi: np.ndarray,
        klo: float,
        khi: float,
        room: float = 0.0,
    ) -> None:
        """Set the row ``x + 2Δu ∈ [klo, khi]``, widened by ``room`` (relative)."""
        n = np.hypot(1.0, 2.0 * delta)
        A = self._A[i]
        A[-1, 0], A[-1, 1] = 2.0 * delta / n, 1.0 / n
        lo[-1] = (klo - room * max(1.0, abs(klo))) / n
        hi[-1] = (khi + room * max(1.0, abs(khi))) / n

    # ------------------------------------------------------------------ passes

    def interval(self, x_cap: float, lower: bool = True) -> tuple[np.ndarray, np.ndarray]:
        """``(xmin, xmax)`` of admissible ``ṡ²`` per point, as :func:`x_interval`."""
        N = self.N
        xmin = np.zeros(N)
        xmax = np.zeros(N)
        for i in range(N):
            lo, hi = self._bounds(i, x_cap)
            top = self._solve(i, "max_x", lo, hi)
            if top is None:
                xmin[i], xmax[i] = np.inf, 0.0
                continue
            xmax[i] = top
            bottom = self._solve(i, "min_x", lo, hi) if lower else 0.0
            xmin[i] = np.inf if bottom is None else max(bottom, 0.0)
        return xmin, xmax

    def u_range(self, x: np.ndarray, x_cap: float = INF) -> np.ndarray:
        """Admissible ``s̈`` ``[min, max]`` at ``ṡ² = x`` per point, (N, 2).

        ``min > max`` (``[inf, −inf]``) where ``x`` is not admissible, as
        :func:`~colift.diagnostics.sddot_bounds`.
        """
        out = np.empty((self.N, 2))
        for i in range(self.N):
            out[i] = self._u_at(i, float(x[i]))
        return out

    def _u_at(self, i: int, xi: float) -> tuple[float, float]:
        lo, hi = self._lo[i].copy(), self._hi[i].copy()
        lo[1] = hi[1] = xi
        top = self._solve(i, "max_u", lo, hi)
        if top is None:
            return np.inf, -np.inf
        bottom = self._solve(i, "min_u", lo, hi)
        return (np.inf, -np.inf) if bottom is None else (bottom, top)

    def last_u(self, x_last: float, u_prev: float) -> float:
        """An admissible ``s̈`` at the last point, as close to ``u_prev`` as allowed."""
        lo, hi = self._u_at(self.N - 1, x_last)
        if lo > hi:
            return u_prev
        return float(np.clip(u_prev, lo, hi))

    def _forward_fallback(
        self, i: int, xi: float, h2: float, klo: float, khi: float, xmax: float
    ) -> float:
        """``s̈`` where the forward LP is infeasible by round-off (``x_i`` on an edge).

        As the elimination's pass: ``u_hi = min(K bound, box bound)``, ``u_lo`` likewise,
        and ``u_lo`` where they cross.
        """
        u_lo_box, u_hi_box = self._u_at(i, min(xi, xmax))
        if u_lo_box > u_hi_box:
            u_lo_box, u_hi_box = -np.inf, np.inf
        u_hi = min((khi - xi) * h2, u_hi_box)
        u_lo = max((klo - xi) * h2, u_lo_box)
        return u_hi if u_hi >= u_lo else u_lo

    @_gc_paused
    def reachability(
        self,
        s: np.ndarray,
        *,
        x_start: float = 0.0,
        x_end: float = 0.0,
        x_cap: float = 1e4,
        interval: tuple[np.ndarray, np.ndarray] | None = None,
    ) -> Profile:
        """TOPP-RA with ``η`` free at every stage; the same contract as
        :func:`colift.topp.reachability` (which runs on eliminated rows)."""
        N = self.N
        if s.shape[0] != N:
            raise ValueError(f"{s.shape[0]=} grid points but the box has {N=}")
        delta = np.diff(s).tolist()
        xmin, xmax_raw = self.interval(x_cap) if interval is None else interval
        capped = xmax_raw >= x_cap
        xmax = np.minimum(xmax_raw, x_cap)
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
        xmin_l, xmax_l = xmin.tolist(), xmax.tolist()
        K_lo, K_hi = nan.copy(), nan.copy()
        if not (xmin_l[-1] - _tol(x_end) <= x_end <= xmax_l[-1] + _tol(x_end)):
            return fail(
                f"end speed ṡ={np.sqrt(x_end):.6g} is not admissible at s=1 "
                f"(admissible ṡ there is [{np.sqrt(max(xmin_l[-1], 0.0)):.6g}, "
                f"{np.sqrt(xmax_l[-1]):.6g}])",
                N - 1,
                K_lo,
                K_hi,
            )
        K_lo[-1] = K_hi[-1] = x_end
        klo, khi = x_end, x_end
        for i in range(N - 2, -1, -1):
            lo, hi = self._bounds(i, x_cap)
            self._k_row(i, delta[i], lo, hi, klo, khi)
            top = self._solve(i, "max_x", lo, hi)
            if top is None:
                # K_{i+1} missed by round-off only? the elimination's pass allows _tol
                self._k_row(i, delta[i], lo, hi, klo, khi, K_ROOM)
                top = self._solve(i, "max_x", lo, hi)
            bottom = None if top is None else self._solve(i, "min_x", lo, hi)
            if top is None or bottom is None:
                return fail(
                    f"controllability lost at s={s[i]:.6g}: no admissible s̈ reaches the "
                    "controllable set ahead",
                    i,
                    K_lo,
                    K_hi,
                )
            top = min(top, xmax_l[i])
            bottom = min(max(bottom, xmin_l[i]), top)
            klo, khi = max(bottom, 0.0), top
            K_lo[i], K_hi[i] = klo, khi

        if not (K_lo[0] - _tol(x_start) <= x_start <= K_hi[0] + _tol(x_start)):
            return fail(
                f"start speed ṡ={np.sqrt(x_start):.6g} is not controllable "
                f"(controllable ṡ at s=0 is [{np.sqrt(K_lo[0]):.6g}, "
                f"{np.sqrt(K_hi[0]):.6g}])",
                0,
                K_lo,
                K_hi,
            )

        Kl, Kh = K_lo.tolist(), K_hi.tolist()
        x = np.empty(N)
        u = np.empty(N - 1)
        xi = min(max(x_start, Kl[0]), Kh[0])
        x[0] = xi
        for i in range(N - 1):
            h2 = 0.5 / delta[i]
            lo, hi = self._lo[i].copy(), self._hi[i].copy()
            lo[1] = hi[1] = xi
            self._k_row(i, delta[i], lo, hi, Kl[i + 1], Kh[i + 1])
            ui = self._solve(i, "max_u", lo, hi)
            if ui is None:
                ui = self._forward_fallback(i, xi, h2, Kl[i + 1], Kh[i + 1], xmax_l[i])
            xn = xi + 2.0 * delta[i] * ui
            xn = min(max(xn, Kl[i + 1], 0.0), Kh[i + 1])
            u[i] = (xn - xi) * h2
            x[i + 1] = xn
            xi = xn

        t = traversal_times(s, x)
        if not np.isfinite(t[-1]):
            j = int(np.flatnonzero(~np.isfinite(t))[0]) - 1
            return fail(
                f"the panel cannot leave rest near s={s[j]:.6g} (ṡ = 0 on consecutive grid points)",
                j,
                K_lo,
                K_hi,
            )
        return Profile(
            "ok", "time-optimal profile found", None, x, u, K_lo, K_hi, xmin, xmax, capped
        )
