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
from typing import Any

import daqp
import numpy as np
from scipy.linalg import lapack
from scipy.optimize import linprog

from .reachability import Profile, _gc_paused, _tol, traversal_times
from .rows import BoxRows, dedup

__all__ = ["LpStages"]

log = logging.getLogger(__name__)

# LAPACK directly: np.linalg.solve costs ~4 µs of Python overhead per small system
_gesv, _getrs = lapack.dgesv, lapack.dgetrs


def _lstsq(A: np.ndarray, b: np.ndarray) -> np.ndarray:
    """The least-squares solution of ``A x = b`` (SVD, LAPACK's dgelss), as
    ``np.linalg.lstsq`` at a third of its cost for these small systems."""
    m, n = A.shape
    k = min(m, n)
    lwork = 4 * (3 * k + max(2 * k, m, n, 1))
    return lapack.dgelss(A, b, cond=np.finfo(float).eps * max(m, n), lwork=lwork)[1][:n]


#: daqp's infinity
INF = 1e30
#: daqp settings: proximal LP mode and a feasibility tolerance on unit-norm rows
DAQP_SETTINGS = {"eps_prox": 1e-6, "primal_tol": 1e-9}
#: tolerance of the optimality certificate of a daqp answer (unit-norm rows)
CERT_TOL = 1e-9
#: stationarity ``‖c + Mᵀμ‖∞`` taken as exact: on a full working set relative to
#: ``1 + Σ|μ|`` (unit-norm rows: the round-off of ``Mᵀμ`` grows with the multipliers), on
#: a degenerate face absolute; above it a face's residual must be harmless over the
#: whole feasible set (:meth:`LpStages._reach`)
STAT_TOL = 1e-12
#: rows tried, closest to active first, to complete a short working set
COMPLETE_TRIES = 3
#: a completed working set's vertex must lie within this much (relative to daqp's point,
#: infinity norm) of daqp's point to be accepted
NEAR = 0.1
#: relative room given to the ``x_{i+1} ∈ K_{i+1}`` row, as the elimination's ``_tol``
K_ROOM = 1e-9

#: points a basis is first tried on, batched, after the LP it came from (doubling)
BATCH_WINDOW = 8

#: a batched basis is tried only where its rows (unit norm) have ``|det| >`` this
DET_MIN = 1e-9

#: an optimal vertex: its working set (row indices into the bounds of daqp's problem,
#: simple bounds first), which side of each is active, and the vertex
_Basis = tuple[np.ndarray, np.ndarray, np.ndarray]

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
    ) -> tuple[float | None, _Basis | None]:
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
        return self._fallback(i, key, lo, hi), None

    def _affine(
        self,
        pts: np.ndarray,
        key: str,
        lo: np.ndarray,
        hi: np.ndarray,
        basis: _Basis,
        prow: int | None = None,
        eq_param: bool = False,
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """The optimum of the LP ``key`` on one working set at the points ``pts`` (n,),
        bounds ``lo``, ``hi`` (n, D), batched; optionally as an affine function of the
        bound ``t`` of the working set's row ``prow`` (daqp's scaled units).

        A full working set (``2 + k`` rows): its vertex ``v = w0 + w1 t`` and the value
        ``v_j``; multipliers ``μ`` with ``Mᵀμ = −c`` must have the signs of optimality
        (as :meth:`_certify`). A smaller one (a degenerate optimal face, as
        :meth:`_dual_value`): least-squares ``μ`` that must solve ``c + Mᵀμ = 0`` exactly
        and have those signs; the value is the dual bound ``−μᵀb`` (times ``c_j``), and
        ``v`` the basis' point projected onto the working set's rows here. Either sign
        is allowed on a row whose bounds are equal (``eq_param`` for ``prow``). Returns
        ``(ok, w0, w1, alpha, beta, err)``: value ``alpha + beta t`` where ``ok``, within
        ``err`` of the optimum (a degenerate face's stationarity residual over the
        feasible set; with ``prow`` the caller compares it with the value at its ``t``);
        whether the point is feasible and attains the value is :meth:`_verify`'s to say.
        """
        rows, upper, vref = basis
        n, d = pts.shape[0], self.d
        c = self._c[key]
        j = 0 if key in ("max_u", "min_u") else 1
        M = self._full[pts[:, None], rows]  # (n, a, d)
        lo_a, hi_a = lo[:, rows], hi[:, rows]
        b = np.where(upper, hi_a, lo_a)
        a = rows.size
        unit = np.zeros(a)
        eq = lo_a == hi_a
        if prow is not None:
            pos = np.flatnonzero(rows == prow)
            if not pos.size:
                return np.zeros(n, dtype=bool), *(np.empty((0,)),) * 5
            b[:, pos] = 0.0
            unit[pos] = 1.0
            eq[:, pos] = eq_param
        ok = np.all(np.abs(b) < INF / 10, axis=1)
        full = a == d
        if full:
            try:
                Minv = np.linalg.inv(M)
            except np.linalg.LinAlgError:  # some exactly singular: leave those out
                ok &= np.abs(np.linalg.det(M)) > DET_MIN
                Minv = None
        else:
            ok &= np.abs(np.linalg.det(M @ np.swapaxes(M, 1, 2))) > DET_MIN
        sel = np.flatnonzero(ok)
        w0 = np.zeros((sel.size, d))
        w1 = np.zeros((sel.size, d))
        if not sel.size:
            return ok, w0, w1, np.empty(0), np.empty(0), np.empty(0)
        M, b, eq = M[sel], b[sel], eq[sel]
        rhs = np.stack([b, np.broadcast_to(unit, b.shape)], axis=2)  # (n, a, 2)
        if full:
            Minv = np.linalg.inv(M) if Minv is None else Minv[sel]
            sol = Minv @ rhs
            w0, w1 = sol[..., 0], sol[..., 1]
            mu = -(np.swapaxes(Minv, 1, 2) @ c)
            # the inverse is checked, not trusted: both systems solved to round-off
            res_v = np.abs(np.einsum("nad,nd->na", M, w0) - b).max(axis=1)
            res_mu = np.abs(np.einsum("nad,na->nd", M, mu) + c).max(axis=1)
            good = res_v <= 1e-12 * (1.0 + np.abs(b).max(axis=1))
            good &= res_mu <= STAT_TOL * (1.0 + np.abs(mu).sum(axis=1))
            alpha, beta = w0[:, j], w1[:, j]
            err = np.zeros(sel.size)  # a vertex: stationary up to round-off
        else:
            # the pseudo-inverse (SVD): the rows can be nearly parallel (x ≤ X and the K
            # row x + 2Δu ≤ K at a small Δ), too ill-conditioned for normal equations
            P = np.linalg.pinv(M)  # (n, d, a)
            mu = -np.einsum("nda,d->na", P, c)
            res = np.abs(np.einsum("nad,na->nd", M, mu) + c)
            stat = res.max(axis=1)
            rhs[..., 0] -= M @ vref
            sol = P @ rhs
            w0, w1 = vref + sol[..., 0], sol[..., 1]
            alpha = -np.einsum("na,na->n", mu, b) * c[j]
            beta = -(mu @ unit) * c[j]
            # stationarity as in _dual_value: the residual moves the bound by at most
            # err = Σ|r_j| max|v′_j| over the feasible set (bounds that do not move with
            # t); it must stay within CERT_TOL of the value, which the caller knows
            # once t is (here where there is no parameter)
            err = np.zeros(sel.size)  # (≤ 1e-12: stationary as colift always took it)
            loose = np.flatnonzero(stat > STAT_TOL)
            if loose.size:
                reach = self._reach(pts[sel[loose]], lo[sel[loose]], hi[sel[loose]])
                with np.errstate(invalid="ignore"):  # 0 · inf: NaN, refused
                    e = np.einsum("nd,nd->n", res[loose], reach)
                err[loose] = np.where(np.isnan(e), np.inf, e)
            good = np.ones(sel.size, dtype=bool)
            if prow is None:
                good = err <= CERT_TOL * (1.0 + np.abs(alpha))
        good &= np.all((np.where(upper, mu, -mu) >= -CERT_TOL) | eq, axis=1)
        ok[sel[~good]] = False
        return ok, w0[good], w1[good], alpha[good], beta[good], err[good]

    def _verify(
        self,
        pts: np.ndarray,
        key: str,
        lo: np.ndarray,
        hi: np.ndarray,
        v: np.ndarray,
        value: np.ndarray,
        face: bool,
    ) -> np.ndarray:
        """Whether the points ``v`` (n, d) satisfy every row at ``pts`` (within
        ``CERT_TOL``) and, for a degenerate face (``face``), attain ``value`` (n,)."""
        g = (self._full[pts] @ v[..., None])[..., 0]
        room = CERT_TOL * (1.0 + np.abs(v).max(axis=1))[:, None]
        good = np.all((g <= hi + room) & (g >= lo - room), axis=1)
        if face:
            c = self._c[key]
            j = 0 if key in ("max_u", "min_u") else 1
            bound = value * c[j]
            good &= np.abs(v @ c - bound) <= CERT_TOL * (1.0 + np.abs(bound))
        return good

    def _try_basis(
        self, pts: np.ndarray, key: str, lo: np.ndarray, hi: np.ndarray, basis: _Basis
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The LP ``key`` at the points ``pts`` (n,) with bounds ``lo``, ``hi`` (n, D),
        certified on the optimal working set of another point, batched
        (:meth:`_affine`, :meth:`_verify`). Returns the certified mask (n,), the values
        and the optimal points of the certified points.
        """
        ok, v, _, value, _, _ = self._affine(pts, key, lo, hi, basis)
        sel = np.flatnonzero(ok)
        good = self._verify(pts[sel], key, lo[sel], hi[sel], v, value, basis[0].size < self.d)
        ok[sel[~good]] = False
        return ok, value[good], v[good]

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
        window = BATCH_WINDOW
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
            cand = np.flatnonzero(todo[i + 1 :])[:window] + i + 1
            if not cand.size:
                continue
            ok, vals, verts = self._try_basis(pts[cand], key, lo[cand], hi[cand], basis)
            hit = cand[ok]
            val[hit], vert[hit] = vals, verts
            todo[hit] = False
            self.batched += hit.size
            window = min(2 * window, n) if ok.all() else BATCH_WINDOW
        return val, vert

    def _dual_value(
        self, i: int, c: np.ndarray, lo: np.ndarray, hi: np.ndarray, v: np.ndarray, lam: np.ndarray
    ) -> float | None:
        """The optimal value by LP duality when the optimum is not a vertex of daqp's
        working set (a degenerate optimal face: e.g. ``max x`` bound by rows free of
        ``η``, with ``η`` free in a polytope, as the velocity rows of spatial arms leave).

        Least-squares multipliers ``μ`` of daqp's active rows, with the signs of
        optimality and residual ``r = c + Aᵀμ``, give the bound
        ``cᵀv' ≥ −Σ μ_a b_a − Σ_j |r_j| |v'_j|`` for every feasible ``v'``; each
        ``|v'_j|`` is bounded by the rows bounded on both sides (:meth:`_reach`), and the
        residual's share must stay within ``CERT_TOL``. daqp's point, checked feasible,
        attains the bound up to ``CERT_TOL``: then the bound is the optimum. Otherwise
        ``None`` (HiGHS decides).
        """
        full = self._full[i]
        act = np.flatnonzero(lam)
        if act.size == 0:
            return None
        upper = lam[act] > 0
        M = full[act]
        mu = _lstsq(M.T, -c)
        if np.any(np.where(upper, mu, -mu) < -CERT_TOL):
            return None
        b = np.where(upper, hi[act], lo[act])
        bound = -float(mu @ b)  # ≤ cᵀv' − rᵀv' for every feasible v', r = c + Aᵀμ
        # stationarity: the residual moves the bound by |rᵀv'| ≤ Σ|r_j| |v'_j| at most,
        # over the whole feasible set (measured: |r| ~ 1e-11 on the degenerate faces of
        # ur5-pair, harmless there; a bound by the size of daqp's point alone, tried
        # once, accepted a face 1e-10 from optimal whose feasible set reached 1e6
        # further: an optimum 1e-4 too low, found by a hostile test)
        r = np.abs(M.T @ mu + c)
        if r.max() > STAT_TOL:  # (≤ 1e-12: stationary as colift always took it)
            with np.errstate(invalid="ignore"):  # 0 · inf where nothing bounds a variable
                err = float(r @ self._reach(np.array([i]), lo[None], hi[None])[0])
            if not err <= CERT_TOL * (1.0 + abs(bound)):
                return None  # not stationary on this working set (NaN: not known)
        g = full @ v
        room = CERT_TOL * (1.0 + np.abs(v).max())
        if np.any(g > hi + room) or np.any(g < lo - room):
            return None
        primal = float(c @ v)
        if abs(primal - bound) > CERT_TOL * (1.0 + abs(bound)):
            return None
        j = int(np.flatnonzero(c)[0])
        return bound * float(c[j])  # c = ±e_j: the objective is ±v_j

    def _reach(self, pts: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
        """Bounds on ``|v′_j|`` over the feasible points of the LPs at ``pts`` (n,) with
        bounds ``lo``, ``hi`` (n, D), (n, d): the rows bounded on both sides give
        ``|A_f v′| ≤ b``, and ``v′ = A_f⁺ A_f v′``, so ``|v′| ≤ |A_f⁺| b``; ``inf`` where
        they do not bound every direction."""
        fin = (np.abs(lo) < INF / 10) & (np.abs(hi) < INF / 10)
        A = self._full[pts] * fin[..., None]
        b = np.where(fin, np.maximum(np.abs(lo), np.abs(hi)), 0.0)
        U, sv, Vt = np.linalg.svd(A, full_matrices=False)  # A⁺ = V Σ⁻¹ Uᵀ
        ok = sv[:, -1] > 1e-12 * np.maximum(sv[:, 0], 1.0)
        inv = np.where(ok[:, None], 1.0 / np.where(sv > 0, sv, 1.0), 0.0)
        pinv = np.einsum("nji,nj,nrj->nir", Vt, inv, U)
        out = np.einsum("nir,nr->ni", np.abs(pinv), b)
        out[~ok] = np.inf
        return out

    def _certify(
        self, i: int, c: np.ndarray, lo: np.ndarray, hi: np.ndarray, v: np.ndarray, lam: np.ndarray
    ) -> _Basis | None:
        """The exact optimum near daqp's answer, or ``None`` if none is certified.

        For a working set smaller than ``2 + k`` rows, where the proximal iteration may
        stop short of the optimum (measured: up to 1e-5 relative in ``x``): the working
        set is completed by the rows closest to active at daqp's point, one try each,
        and a vertex is accepted only if it satisfies every row and its multipliers
        have the signs of optimality.
        """
        d = self.d
        full = self._full[i]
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
            if np.any(np.abs(b) >= INF / 10):
                continue  # an infinite bound (free η): no vertex there
            lu, piv, vs, info = _gesv(M, b)
            if info != 0:
                continue  # singular
            if np.abs(vs - v).max() > NEAR * (1.0 + np.abs(v).max()):
                # not near daqp's point: a nearly singular working set (η-coefficients
                # of rank < k) puts its "vertex" at ~1e14, where round-off hides any
                # violation of the rows
                continue
            mu = _getrs(lu, piv, -c, trans=1)[0]
            # optimality: upper-side multipliers ≥ 0, lower-side ≤ 0 (daqp's convention)
            if np.any(np.where(upper, mu, -mu) < -CERT_TOL):
                continue
            gs = full @ vs
            room = CERT_TOL * (1.0 + np.abs(vs).max())
            if np.any(gs > hi + room) or np.any(gs < lo - room):
                continue
            return rows, upper, vs
        return None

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

    # ------------------------------------------------------------------ passes

    def interval(self, x_cap: float, lower: bool = True) -> tuple[np.ndarray, np.ndarray]:
        """``(xmin, xmax)`` of admissible ``ṡ²`` per point, as :func:`x_interval`.

        The LPs of all points at once (:meth:`_solve_all`); the optimal vertices are kept
        for :meth:`reachability`, which skips a stage LP where they already satisfy the
        ``K`` row.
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

    def u_range(self, x: np.ndarray, x_cap: float = INF) -> np.ndarray:
        """Admissible ``s̈`` ``[min, max]`` at ``ṡ² = x`` per point, (N, 2).

        ``min > max`` (``[inf, −inf]``) where ``x`` is not admissible, as
        :func:`~colift.diagnostics.sddot_bounds`.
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
        # the interval LPs' optimal points, if they are of these bounds: a stage whose
        # K row they already satisfy has the interval's optimum, no LP needed
        known = self._vertices
        if (
            not self.batch
            or known is None
            or known[0] != x_cap
            or known[2] is not xmin
            or known[3] is not xmax_raw
        ):
            v_top = v_bot = np.full((N, self.d), np.nan)
        else:
            v_top, v_bot = known[4], known[5]
        ut, xt = v_top[:, 0].tolist(), v_top[:, 1].tolist()
        ub, xb = v_bot[:, 0].tolist(), v_bot[:, 1].tolist()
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
        # the K row's coefficients depend on Δ only: every stage's, for the batched LPs
        dl = np.diff(s)
        kn = np.hypot(1.0, 2.0 * dl)
        self._A[: N - 1, -1, 0] = 2.0 * dl / kn
        self._A[: N - 1, -1, 1] = 1.0 / kn
        kscale = (1.0 / kn).tolist()
        K = self._A.shape[1] + self.d - 1  # the K row's index among daqp's bounds
        LO, HI = self._lo.copy(), self._hi.copy()
        HI[:, 1] = x_cap if self.x_max is None else np.minimum(x_cap, self.x_max)
        basis: _Basis | None = None
        window = BATCH_WINDOW
        i = N - 2
        while i >= 0:
            if basis is not None:
                # speculation: the last stage's working set at the next stages, its
                # optimum affine in the K row's bound; verified, batched, after the
                # recursion, and cut at the first stage it fails
                blk = np.arange(i, max(i - window, -1), -1)
                ok, w0, w1, alpha, beta, err = self._affine(
                    blk, "max_x", LO[blk], HI[blk], basis, K
                )
                upper_k = bool(basis[1][basis[0] == K][0]) if ok.any() else True
                q_of = np.cumsum(ok) - 1
                rec: list[tuple[int, int, float, float, float, float]] = []
                done = 0
                for p_, st in enumerate(blk.tolist()):
                    d2 = 2.0 * delta[st]
                    if klo <= xt[st] + d2 * ut[st] <= khi:
                        top = xmax_l[st]
                        self.skipped += 1
                    elif ok[p_]:
                        q_ = int(q_of[p_])
                        par = (khi if upper_k else klo) * kscale[st]
                        top = float(alpha[q_] + beta[q_] * par)
                        if not err[q_] <= CERT_TOL * (1.0 + abs(top)):
                            break  # not stationary enough for this value: the LP decides
                        rec.append((p_, q_, par, klo, khi, top))
                    else:
                        break
                    if klo <= xb[st] + d2 * ub[st] <= khi:
                        bottom: float | None = xmin_l[st]
                        self.skipped += 1
                    else:
                        lo, hi = self._bounds(st, x_cap)
                        self._k_row(st, delta[st], lo, hi, klo, khi)
                        bottom = self._solve(st, "min_x", lo, hi)
                        if bottom is None:
                            break  # the scalar stage decides
                    top = min(top, xmax_l[st])
                    bottom = min(max(bottom, xmin_l[st]), top)
                    klo, khi = max(bottom, 0.0), top
                    K_lo[st], K_hi[st] = klo, khi
                    done = p_ + 1
                if rec:
                    R = np.array(rec)
                    pp, qq = R[:, 0].astype(int), R[:, 1].astype(int)
                    sts = blk[pp]
                    lo_r, hi_r = LO[sts], HI[sts]
                    sc_ = np.array([kscale[st] for st in sts.tolist()])
                    lo_r[:, -1], hi_r[:, -1] = R[:, 3] * sc_, R[:, 4] * sc_
                    v = w0[qq] + w1[qq] * R[:, 2:3]
                    face = basis[0].size < self.d
                    good = self._verify(sts, "max_x", lo_r, hi_r, v, R[:, 5], face)
                    if not good.all():
                        done = min(done, int(pp[np.argmin(good)]))
                    self.batched += int(np.count_nonzero(pp < done))
                i -= done
                klo, khi = float(K_lo[i + 1]), float(K_hi[i + 1])
                if done == blk.size:
                    window = min(2 * window, N)
                else:
                    window, basis = BATCH_WINDOW, None
                continue
            d2 = 2.0 * delta[i]
            lo, hi = self._bounds(i, x_cap)
            self._k_row(i, delta[i], lo, hi, klo, khi)
            # the interval LP's optimum satisfies the K row: it is this LP's optimum too
            # (NaN, no known optimum, fails the comparison)
            if klo <= xt[i] + d2 * ut[i] <= khi:
                top_: float | None = xmax_l[i]
                self.skipped += 1
            else:
                top_, basis = self._solve_point(i, "max_x", lo, hi)
                if top_ is None:
                    # K_{i+1} missed by round-off only? the elimination's pass allows _tol
                    self._k_row(i, delta[i], lo, hi, klo, khi, K_ROOM)
                    top_, basis = self._solve_point(i, "max_x", lo, hi)
            if top_ is None:
                bottom = None
            elif klo <= xb[i] + d2 * ub[i] <= khi:
                bottom = xmin_l[i]
                self.skipped += 1
            else:
                bottom = self._solve(i, "min_x", lo, hi)
            if not self.batch:
                basis = None
            if top_ is None or bottom is None:
                return fail(
                    f"controllability lost at s={s[i]:.6g}: no admissible s̈ reaches the "
                    "controllable set ahead",
                    i,
                    K_lo,
                    K_hi,
                )
            top_ = min(top_, xmax_l[i])
            bottom = min(max(bottom, xmin_l[i]), top_)
            klo, khi = max(bottom, 0.0), top_
            K_lo[i], K_hi[i] = klo, khi
            i -= 1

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
        LO, HI = self._lo.copy(), self._hi.copy()
        LO[: N - 1, -1] = K_lo[1:] / kn
        HI[: N - 1, -1] = K_hi[1:] / kn
        basis, window = None, BATCH_WINDOW
        i = 0
        while i < N - 1:
            if basis is not None:
                # speculation as in the backward pass, the optimum affine in x_i
                blk = np.arange(i, min(i + window, N - 1))
                ok, w0, w1, alpha, beta, err = self._affine(
                    blk, "max_u", LO[blk], HI[blk], basis, 1, eq_param=True
                )
                q_of = np.cumsum(ok) - 1
                frec: list[tuple[int, int, float, float]] = []
                for p_, st in enumerate(blk.tolist()):
                    if not ok[p_]:
                        break
                    q_ = int(q_of[p_])
                    ui = float(alpha[q_] + beta[q_] * xi)
                    if not err[q_] <= CERT_TOL * (1.0 + abs(ui)):
                        break  # not stationary enough for this value: the LP decides
                    frec.append((p_, q_, xi, ui))
                    xn = xi + 2.0 * delta[st] * ui
                    xn = min(max(xn, Kl[st + 1], 0.0), Kh[st + 1])
                    u[st] = (xn - xi) * (0.5 / delta[st])
                    x[st + 1] = xn
                    xi = xn
                done = len(frec)
                if frec:
                    R = np.array(frec)
                    sts = blk[: len(frec)]
                    lo_r, hi_r = LO[sts], HI[sts]
                    lo_r[:, 1] = hi_r[:, 1] = R[:, 2]
                    qq = R[:, 1].astype(int)
                    v = w0[qq] + w1[qq] * R[:, 2:3]
                    face = basis[0].size < self.d
                    good = self._verify(sts, "max_u", lo_r, hi_r, v, R[:, 3], face)
                    if not good.all():
                        done = int(np.argmin(good))
                    self.batched += done
                i += done
                xi = float(x[i])
                if done == blk.size:
                    window = min(2 * window, N)
                else:
                    window, basis = BATCH_WINDOW, None
                continue
            h2 = 0.5 / delta[i]
            lo, hi = self._lo[i].copy(), self._hi[i].copy()
            lo[1] = hi[1] = xi
            self._k_row(i, delta[i], lo, hi, Kl[i + 1], Kh[i + 1])
            ui_, basis = self._solve_point(i, "max_u", lo, hi)
            if not self.batch:
                basis = None
            if ui_ is None:
                ui_ = self._forward_fallback(i, xi, h2, Kl[i + 1], Kh[i + 1], xmax_l[i])
            xn = xi + 2.0 * delta[i] * ui_
            xn = min(max(xn, Kl[i + 1], 0.0), Kh[i + 1])
            u[i] = (xn - xi) * h2
            x[i + 1] = xn
            xi = xn
            i += 1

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
