"""The stage LPs of strategy ``optimal`` with ``η`` as variables (issue 10 §3).

The stage LPs are solved in the variables ``v = (u, x, η)``, ``2 + k`` of them, on the
box rows themselves (``m`` two-sided rows, or ``2m`` one-sided ones when a bound is
affine in ``x``), instead of on the zonotope facets of
:func:`~colift.topp.eliminate.eliminate_eta` (``2·C(m, k + 1)`` rows). This is the
formulation toppra had in v0.1. Nothing here assumes two robots or ``k ≤ 3``.

Per grid point ``i`` the LPs are:

- MVC (eq. 24): ``max x`` and ``min x`` subject to the box rows at ``i``;
- backward pass: ``max x_i`` and ``min x_i`` subject to the box rows at ``i`` and
  ``x_i + 2Δ_i u_i ∈ K_{i+1}`` (the ``K`` row, :mod:`colift.topp.stage_lp`);
- forward pass: ``max u_i`` at the ``x_i`` reached, subject to the same rows;
- the admissible ``s̈`` at the planned ``ṡ``: ``min u`` and ``max u`` at ``x_i``.

Solver: daqp (dual active set) in its proximal mode for LPs, one call per LP on
rows scaled to unit norm. The proximal-point iteration of an LP ends on an optimal
vertex of the active set it identified, so the optimum is exact up to round-off
(measured against the elimination: T agrees to about 1e-12, see
``tests/test_stage_lp.py``), not merely regularised. Each call's answer is certified
(:mod:`colift.topp.lp_certify`); a failure other than infeasibility falls back to
HiGHS (``scipy``). Known working sets are tried at the next points in batches
(:class:`Window`), so most points cost no LP.
"""

from __future__ import annotations

import logging
from typing import Any

import daqp
import numpy as np
from scipy.optimize import linprog

from .eliminate import dedup
from .lp_certify import DAQP_SETTINGS, INF, Basis, Certificates
from .rows import BoxRows

__all__ = ["BATCH_WINDOW", "DAQP_SETTINGS", "BoxLps", "Window"]

log = logging.getLogger(__name__)


#: points a basis is first tried on, batched, after the LP it came from (doubling)
BATCH_WINDOW = 8

#: daqp exit flags that mean "optimal" (1) and "infeasible" (-1)
_OPTIMAL = 1
_INFEASIBLE = -1


class Window:
    """How many points a known basis is tried on next, batched: :data:`BATCH_WINDOW`
    at first, doubling (up to ``limit``) while every point of a batch is certified,
    back to :data:`BATCH_WINDOW` at the first batch that is not."""

    def __init__(self, limit: int) -> None:
        self.limit = limit
        self.size = BATCH_WINDOW

    def update(self, whole: bool) -> bool:
        """After a batch: ``whole`` if every point of it was certified; returns it."""
        self.size = min(2 * self.size, self.limit) if whole else BATCH_WINDOW
        return whole


class BoxLps(Certificates):
    """The stage LPs of one box, ready to be solved point by point or batched.

    Parameters
    ----------
    box
        Every row of the plan (torques and ``[limits]``), ``D`` of shape (N, m, k).
    x_max
        An extra upper bound on ``x = ṡ²`` per point, (N,), e.g. the friction
        linearisation point; ``None`` for none.
    """

    #: certify known working sets at other points in batches, and skip stage LPs the
    #: interval LPs already answer (False: one daqp call per LP, the reference route)
    batch: bool = True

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
        r = Gu.shape[1]
        # every row daqp sees, simple bounds first, then the box rows, then the row
        # x + 2Δu ∈ K (its coefficients are set per stage); _A is the general rows' view
        self._full = np.zeros((N, d + r + 1, d))
        self._full[:, :d] = np.eye(d)
        self._A = self._full[:, d:]
        G = self._A[:, :r]
        G[..., 0], G[..., 1], G[..., 2:] = Gu, Gx, GD
        # unit-norm rows: daqp's tolerances are absolute
        nrm = np.sqrt(np.einsum("nrd,nrd->nr", G, G))
        nrm = np.where(nrm > 0, nrm, 1.0)
        G /= nrm[..., None]
        lo, hi = lo / nrm, hi / nrm
        self._A[:, r, 1] = 1.0
        self._lo = np.empty((N, d + r + 1))
        self._hi = np.empty((N, d + r + 1))
        self._lo[:, :d], self._hi[:, :d] = -INF, INF
        self._lo[:, 1] = 0.0
        self._lo[:, d : d + r] = np.clip(np.nan_to_num(lo, neginf=-INF), -INF, INF)
        self._hi[:, d : d + r] = np.clip(np.nan_to_num(hi, posinf=INF), -INF, INF)
        self._lo[:, -1], self._hi[:, -1] = -INF, INF
        self._sense = np.zeros(d + r + 1, dtype=np.int32)
        self._H = np.zeros((d, d))
        self._c = {}
        for key, (j, sgn) in {"max_x": (1, -1.0), "min_x": (1, 1.0), "max_u": (0, -1.0)}.items():
            c = np.zeros(d)
            c[j] = sgn
            self._c[key] = c
        self._c["min_u"] = -self._c["max_u"]
        self.lps = 0
        self.fallbacks = 0
        #: LPs daqp found infeasible, put to HiGHS (:meth:`_confirm_infeasible`)
        self.confirmed = 0
        self.tie_broken = 0  # degenerate optima certified by a tilted objective
        #: LPs answered by a basis certified in a batch (:meth:`_try_basis`), no solve
        self.batched = 0
        #: backward-pass LPs not solved: the interval LP's optimum satisfied the K row
        self.skipped = 0
        self._vertices: tuple[Any, ...] | None = None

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
        return self._solve_point(i, key, lo, hi)[0]

    def _solve_point(
        self, i: int, key: str, lo: np.ndarray, hi: np.ndarray
    ) -> tuple[float | None, Basis | None]:
        """:meth:`_solve`, and the optimal vertex's basis and point when one is known
        (``(rows, upper, v)``, for :meth:`_try_basis` at other points)."""
        self.lps += 1
        j = 0 if key in ("max_u", "min_u") else 1
        c = self._c[key]
        v, _, flag, info = daqp.solve(self._H, c, self._A[i], hi, lo, self._sense, **DAQP_SETTINGS)
        if flag == _INFEASIBLE:
            # not trusted alone: at an edge of the feasible set (x_i on the MVC) daqp's
            # tolerance can refuse an LP that is feasible (measured: curve with all four
            # [limits] at 101 points, where the forward pass then left the box unchecked
            # and the plan broke an enforced limit by 4.7 %); HiGHS decides
            return self._confirm_infeasible(i, key, lo, hi), None
        if flag == _OPTIMAL:
            lam = info["lam"]
            act = np.flatnonzero(lam)
            na = act.size
            if na == self.d:
                # a full working set: daqp's point is its vertex, whatever the proximal
                # term (measured exact to round-off on every LP of the test cells)
                return float(v[j]), (act, lam[act] > 0, v)
            if na == 1 and lam[j] != 0:
                # only the objective's own bound is active (e.g. min x = 0)
                return float(hi[j] if lam[j] > 0 else lo[j]), (act, lam[act] > 0, v)
            exact = self._certify(i, c, lo, hi, v, lam)
            if exact is not None:
                return float(exact[2][j]), exact
            value = self._dual_value(i, c, lo, hi, v, lam)
            if value is not None:
                return value, (act, lam[act] > 0, v)
            tied = self._tie_broken(i, c, lo, hi)
            if tied is not None:
                self.tie_broken += 1
                return float(tied[2][j]), tied
        return self._fallback(i, key, lo, hi), None

    def _solve_all(
        self, key: str, lo: np.ndarray, hi: np.ndarray, pts: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray]:
        """The LP ``key`` at every point of ``pts`` (n,), bounds ``lo``, ``hi`` (n, D);
        values (n,), NaN where infeasible, and the optimal vertices (n, d), NaN where
        none is known.

        Points are solved in order; the basis of each vertex found is tried, batched,
        on the next ``window`` unsolved points (:meth:`_try_basis`), and the window
        doubles while every point of it is certified: along a path the optimal basis
        changes rarely, so most points cost no LP.
        """
        n = pts.shape[0]
        val = np.full(n, np.nan)
        vert = np.full((n, self.d), np.nan)
        todo = np.ones(n, dtype=bool)
        window = Window(n)
        nxt = 0
        while True:
            while nxt < n and not todo[nxt]:
                nxt += 1
            if nxt == n:
                break
            i = nxt
            todo[i] = False
            value, basis = self._solve_point(int(pts[i]), key, lo[i], hi[i])
            if value is None:
                continue
            val[i] = value
            if basis is None or not self.batch:
                continue
            vert[i] = basis[2]
            cand = np.flatnonzero(todo[i + 1 :])[: window.size] + i + 1
            if not cand.size:
                continue
            ok, vals, verts = self._try_basis(pts[cand], key, lo[cand], hi[cand], basis)
            hit = cand[ok]
            val[hit], vert[hit] = vals, verts
            todo[hit] = False
            self.batched += hit.size
            window.update(bool(ok.all()))
        return val, vert

    def _confirm_infeasible(self, i: int, key: str, lo: np.ndarray, hi: np.ndarray) -> float | None:
        """An LP daqp found infeasible, by HiGHS: ``None`` if it agrees, else the optimum."""
        self.confirmed += 1
        return self._highs(i, key, lo, hi)

    def _fallback(self, i: int, key: str, lo: np.ndarray, hi: np.ndarray) -> float | None:
        """The same LP by HiGHS (scipy), for a daqp answer that could not be certified."""
        self.fallbacks += 1
        return self._highs(i, key, lo, hi)

    def _highs(self, i: int, key: str, lo: np.ndarray, hi: np.ndarray) -> float | None:
        """The LP ``key`` at point ``i`` by scipy's HiGHS; ``None`` if infeasible."""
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

    # ------------------------------------------------------------------ whole grid

    def interval(self, x_cap: float, lower: bool = True) -> tuple[np.ndarray, np.ndarray]:
        """``(xmin, xmax)`` of admissible ``ṡ²`` per point, as
        :func:`~colift.topp.interval.x_interval`.

        The LPs of all points at once (:meth:`_solve_all`); the optimal vertices are kept
        (:meth:`interval_optima`) for the backward pass, which skips a stage LP where
        they already satisfy the ``K`` row.
        """
        N = self.N
        lo, hi = self._lo.copy(), self._hi.copy()
        hi[:, 1] = x_cap if self.x_max is None else np.minimum(x_cap, self.x_max)
        pts = np.arange(N)
        top, v_top = self._solve_all("max_x", lo, hi, pts)
        xmax = np.where(np.isnan(top), 0.0, top)
        xmin = np.where(np.isnan(top), np.inf, 0.0)
        v_bot = np.full_like(v_top, np.nan)
        if lower:
            feas = np.flatnonzero(~np.isnan(top))
            bottom, v_bot[feas] = self._solve_all("min_x", lo[feas], hi[feas], feas)
            xmin[feas] = np.where(np.isnan(bottom), np.inf, np.maximum(bottom, 0.0))
        self._vertices = (x_cap, lower, xmin, xmax, v_top, v_bot)
        return xmin, xmax

    def interval_optima(
        self, x_cap: float, interval: tuple[np.ndarray, np.ndarray]
    ) -> tuple[np.ndarray, np.ndarray]:
        """The optimal points (N, d) of the LPs ``max x`` and ``min x`` if ``interval``
        is what :meth:`interval` last returned for ``x_cap`` (and :attr:`batch` is on);
        else NaN, no known optimum."""
        known = self._vertices
        xmin, xmax = interval
        if (
            not self.batch
            or known is None
            or known[0] != x_cap
            or known[2] is not xmin
            or known[3] is not xmax
        ):
            unknown = np.full((self.N, self.d), np.nan)
            return unknown, unknown
        return known[4], known[5]

    def u_range(self, x: np.ndarray, x_cap: float = INF) -> np.ndarray:
        """Admissible ``s̈`` ``[min, max]`` at ``ṡ² = x`` per point, (N, 2).

        ``min > max`` (``[inf, −inf]``) where ``x`` is not admissible, as
        :func:`~colift.topp.rows.sddot_bounds`.
        """
        lo, hi = self._lo.copy(), self._hi.copy()
        lo[:, 1] = hi[:, 1] = np.asarray(x, dtype=float)
        lo[:, -1], hi[:, -1] = -INF, INF  # the K row is free
        pts = np.arange(self.N)
        out = np.empty((self.N, 2))
        out[:] = np.inf, -np.inf
        top, _ = self._solve_all("max_u", lo, hi, pts)
        feas = np.flatnonzero(~np.isnan(top))
        bottom, _ = self._solve_all("min_u", lo[feas], hi[feas], feas)
        both = feas[~np.isnan(bottom)]
        out[both, 0] = bottom[~np.isnan(bottom)]
        out[both, 1] = top[both]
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
