"""Certificates of the stage LPs' optima (:class:`~colift.topp.lp.BoxLps`).

daqp's answer to an LP is accepted only with a certificate, and a working set known
at one point is tried, batched, at others:

- a full working set (``2 + k`` rows): its vertex, solved exactly, satisfies every row
  and its multipliers have the signs of optimality (:meth:`Certificates._certify`
  completes a short working set to one);
- a degenerate optimal face (fewer rows): least-squares multipliers with those signs
  give a dual bound that daqp's point attains, their residual harmless over the whole
  feasible set (:meth:`Certificates._dual_value`, :meth:`Certificates._reach`);
- another point's working set (:meth:`Certificates._affine`,
  :meth:`Certificates._verify`): the same tests, at many points in one batched
  product, with the optimum affine in one bound where a pass needs that.
"""

from __future__ import annotations

import daqp
import numpy as np
from scipy.linalg import lapack

__all__ = [
    "CERT_TOL",
    "COMPLETE_TRIES",
    "DET_MIN",
    "INF",
    "NEAR",
    "STAT_TOL",
    "Basis",
    "Certificates",
]

# LAPACK directly: np.linalg.solve costs ~4 µs of Python overhead per small system
_gesv, _getrs = lapack.dgesv, lapack.dgetrs

#: daqp's infinity
INF = 1e30
#: tolerance of the optimality certificate of a daqp answer (unit-norm rows)
CERT_TOL = 1e-9
#: stationarity ``‖c + Mᵀμ‖∞`` taken as exact: on a full working set relative to
#: ``1 + Σ|μ|`` (unit-norm rows: the round-off of ``Mᵀμ`` grows with the multipliers), on
#: a degenerate face absolute; above it a face's residual must be harmless over the
#: whole feasible set (:meth:`Certificates._reach`)
STAT_TOL = 1e-12
#: rows tried, closest to active first, to complete a short working set
COMPLETE_TRIES = 3
#: a completed working set's vertex must lie within this much (relative to daqp's point,
#: infinity norm) of daqp's point to be accepted
NEAR = 0.1
#: a batched basis is tried only where its rows (unit norm) have ``|det| >`` this
DET_MIN = 1e-9

#: an optimal vertex: its working set (row indices into the bounds of daqp's problem,
#: simple bounds first), which side of each is active, and the vertex
Basis = tuple[np.ndarray, np.ndarray, np.ndarray]

#: what :meth:`Certificates._affine` gives of a working set at many points: which are
#: certified, the vertex ``w0 + w1 t``, the value ``alpha + beta t`` and its error bound
Affine = tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]


def _lstsq(A: np.ndarray, b: np.ndarray) -> np.ndarray:
    """The least-squares solution of ``A x = b`` (SVD, LAPACK's dgelss), as
    ``np.linalg.lstsq`` at a third of its cost for these small systems."""
    m, n = A.shape
    k = min(m, n)
    lwork = 4 * (3 * k + max(2 * k, m, n, 1))
    return lapack.dgelss(A, b, cond=np.finfo(float).eps * max(m, n), lwork=lwork)[1][:n]


#: the tilt of :meth:`Certificates._tie_broken`'s objective, relative to its unit
#: coefficient, in a direction with no special relation to any row
TIE = 1e-5
TIE_DIRECTION = np.array(
    [
        0.61,
        0.0,
        0.37,
        -0.29,
        0.53,
        -0.47,
        0.31,
        0.43,
        -0.59,
        0.23,
        0.41,
        -0.33,
        0.27,
        -0.39,
        0.57,
        0.21,
    ]
)


#: daqp settings: proximal LP mode and a feasibility tolerance on unit-norm rows
DAQP_SETTINGS = {"eps_prox": 1e-6, "primal_tol": 1e-9}


def _daqp_solve(*args: np.ndarray) -> tuple[np.ndarray, float, int, dict[str, np.ndarray]]:
    return daqp.solve(*args, **DAQP_SETTINGS)


class Certificates:
    """The certificates of :class:`~colift.topp.lp.BoxLps`, on its rows ``_full``
    (N, d + r + 1, d: the simple bounds, the box rows and the ``K`` row, unit norm) and
    objectives ``_c`` (``±e_j``) in ``d = 2 + k`` variables."""

    d: int
    _full: np.ndarray
    _c: dict[str, np.ndarray]
    _H: np.ndarray
    _A: np.ndarray
    _sense: np.ndarray

    def _affine(
        self,
        pts: np.ndarray,
        key: str,
        lo: np.ndarray,
        hi: np.ndarray,
        basis: Basis,
        prow: int | None = None,
        eq_param: bool = False,
    ) -> Affine:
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
        Minv: np.ndarray | None = None
        if full:
            try:
                Minv = np.linalg.inv(M)
            except np.linalg.LinAlgError:  # some exactly singular: leave those out
                ok &= np.abs(np.linalg.det(M)) > DET_MIN
        else:
            ok &= np.abs(np.linalg.det(M @ np.swapaxes(M, 1, 2))) > DET_MIN
        sel = np.flatnonzero(ok)
        if not sel.size:
            w0 = np.zeros((0, d))
            return ok, w0, w0.copy(), np.empty(0), np.empty(0), np.empty(0)
        M, b, eq = M[sel], b[sel], eq[sel]
        rhs = np.stack([b, np.broadcast_to(unit, b.shape)], axis=2)  # (n, a, 2)
        if full:
            Minv = np.linalg.inv(M) if Minv is None else Minv[sel]
            w0, w1, mu, alpha, beta, err, good = _vertex_optimum(M, Minv, b, rhs, c, j)
        else:
            w0, w1, mu, alpha, beta, err, good = self._face_optimum(
                M, b, rhs, c, j, unit, vref, (pts, lo, hi, sel), prow is None
            )
        good &= np.all((np.where(upper, mu, -mu) >= -CERT_TOL) | eq, axis=1)
        ok[sel[~good]] = False
        return ok, w0[good], w1[good], alpha[good], beta[good], err[good]

    def _face_optimum(
        self,
        M: np.ndarray,
        b: np.ndarray,
        rhs: np.ndarray,
        c: np.ndarray,
        j: int,
        unit: np.ndarray,
        vref: np.ndarray,
        where: tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray],
        fixed: bool,
    ) -> tuple[np.ndarray, ...]:
        """:meth:`_affine` on a degenerate face: ``(w0, w1, μ, alpha, beta, err, good)``
        for the working set's rows ``M`` (n, a, d) and bounds ``b`` (n, a) at the points
        ``pts[sel]`` of ``where = (pts, lo, hi, sel)``; ``good`` tests ``err`` against
        the value only where that is ``fixed`` (no parameter ``t``)."""
        # the pseudo-inverse (SVD): the rows can be nearly parallel (x ≤ X and the K
        # row x + 2Δu ≤ K at a small Δ), too ill-conditioned for normal equations
        pts, lo, hi, sel = where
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
        if fixed:
            good = err <= CERT_TOL * (1.0 + np.abs(alpha))
        return w0, w1, mu, alpha, beta, err, good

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
        self, pts: np.ndarray, key: str, lo: np.ndarray, hi: np.ndarray, basis: Basis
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

    def _certify(
        self, i: int, c: np.ndarray, lo: np.ndarray, hi: np.ndarray, v: np.ndarray, lam: np.ndarray
    ) -> Basis | None:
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
            basis = self._vertex(i, c, lo, hi, rows, upper, v)
            if basis is not None:
                return basis
        return None

    def _vertex(
        self,
        i: int,
        c: np.ndarray,
        lo: np.ndarray,
        hi: np.ndarray,
        rows: np.ndarray,
        upper: np.ndarray,
        v: np.ndarray,
    ) -> Basis | None:
        """The vertex of the working set ``rows`` (``upper``: which side of each is
        active), solved exactly, if it lies near ``v``, satisfies every row and its
        multipliers for the objective ``c`` have the signs of optimality; else ``None``."""
        full = self._full[i]
        M = full[rows]
        b = np.where(upper, hi[rows], lo[rows])
        if np.any(np.abs(b) >= INF / 10):
            return None  # an infinite bound (free η): no vertex there
        lu, piv, vs, info = _gesv(M, b)
        if info != 0:
            return None  # singular
        if np.abs(vs - v).max() > NEAR * (1.0 + np.abs(v).max()):
            # not near daqp's point: a nearly singular working set (η-coefficients of
            # rank < k) puts its "vertex" at ~1e14, where round-off hides any violation
            return None
        mu = _getrs(lu, piv, -c, trans=1)[0]
        # optimality: upper-side multipliers ≥ 0, lower-side ≤ 0 (daqp's convention)
        if np.any(np.where(upper, mu, -mu) < -CERT_TOL):
            return None
        gs = full @ vs
        room = CERT_TOL * (1.0 + np.abs(vs).max())
        if np.any(gs > hi + room) or np.any(gs < lo - room):
            return None
        return rows, upper, vs

    def _tie_broken(self, i: int, c: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> Basis | None:
        """Where the optimum is a whole face (fewer active rows than variables: many
        payloads' rows meet along an edge), the LP with the objective tilted by
        :data:`TIE` has a vertex of that face as its unique optimum; that vertex, solved
        exactly and certified for the true objective ``c`` (:meth:`_vertex`), is an
        optimum of the true LP. ``None`` if the tilted LP gives no full working set."""
        tilt = c + TIE * TIE_DIRECTION[: self.d]
        v, _, flag, info = _daqp_solve(self._H, tilt, self._A[i], hi, lo, self._sense)
        if flag != 1:
            return None
        lam = info["lam"]
        act = np.flatnonzero(lam)
        if act.size != self.d:
            return None
        upper = lam[act] > 0
        basis = self._vertex(i, c, lo, hi, act, upper, v)
        if basis is None:
            return None
        # _vertex allows multipliers of the wrong sign up to CERT_TOL; here that slack is
        # weighed by how far the feasible set reaches (a face 1e-10 from stationary that
        # reaches 1e6 further is an optimum 1e-4 away, the hostile LP of test_stage_lp):
        # along any feasible move each row changes by at most its distance, ≤ 2‖reach‖
        M = self._full[i][act]
        mu = np.linalg.solve(M.T, -c)
        wrong = np.maximum(-np.where(upper, mu, -mu), 0.0).sum()
        if wrong > 0.0:
            reach = self._reach(np.array([i]), lo[None], hi[None])[0]
            if not wrong * 2.0 * np.linalg.norm(reach) <= CERT_TOL * (1.0 + abs(c @ basis[2])):
                return None
        return basis

    def _dual_value(
        self, i: int, c: np.ndarray, lo: np.ndarray, hi: np.ndarray, v: np.ndarray, lam: np.ndarray
    ) -> float | None:
        """The optimal value by LP duality when the optimum is not a vertex of daqp's
        working set (a degenerate optimal face: e.g. ``max x`` bound by rows free of
        ``η``, with ``η`` free in a polytope, as robots whose velocity rows leave η free have).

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


def _vertex_optimum(
    M: np.ndarray, Minv: np.ndarray, b: np.ndarray, rhs: np.ndarray, c: np.ndarray, j: int
) -> tuple[np.ndarray, ...]:
    """:meth:`Certificates._affine` on a full working set: ``(w0, w1, μ, alpha, beta,
    err, good)`` for its rows ``M`` (n, d, d), their inverses, bounds ``b`` (n, d) and
    right-hand sides ``rhs`` (n, d, 2: ``b`` and the parameter's unit vector)."""
    sol = Minv @ rhs
    w0, w1 = sol[..., 0], sol[..., 1]
    mu = -(np.swapaxes(Minv, 1, 2) @ c)
    # the inverse is checked, not trusted: both systems solved to round-off
    res_v = np.abs(np.einsum("nad,nd->na", M, w0) - b).max(axis=1)
    res_mu = np.abs(np.einsum("nad,na->nd", M, mu) + c).max(axis=1)
    good = res_v <= 1e-12 * (1.0 + np.abs(b).max(axis=1))
    good &= res_mu <= STAT_TOL * (1.0 + np.abs(mu).sum(axis=1))
    err = np.zeros(w0.shape[0])  # a vertex: stationary up to round-off
    return w0, w1, mu, w0[:, j], w1[:, j], err, good
