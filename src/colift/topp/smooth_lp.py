"""The smooth plan's sequential LP (issue 20): ``ṡ²``, ``s̈`` (and ``η``) at every grid
point, jerk and torque-rate rows made convex conservatively.

Variables ``z = [x (N), u (N), η (N·k)]`` (``η`` only where it is free). The model of
:mod:`colift.topp.smooth` ties them: ``x_{k+1} = x_k + (u_k + u_{k+1}) Δ_k`` (a cubic
end: ``x_1 = 1.5 u_1 Δ_0``). The torque, ``[limits]`` and joint-rate rows hold at every
node with its own ``s̈`` (linear). A rate row (joint jerk, torque rate) at node ``p`` of
interval ``k`` reads ``ṡ_p · L`` with ``L = a g_k + b u_p + c x_p + d + E η_p + F η′_k``
linear (``g_k = (u_{k+1} − u_k)/Δ_k`` is ``u′``, ``η′_k = (η_{k+1} − η_k)/Δ_k``); it is
not convex in ``(x, u)``: it is the set ``|L| ≤ lim/√x_p``, below a convex function of
``x_p``. The LP takes the tangent at the last iterate ``x̄``,
``|L| ≤ (lim/√x̄_p)(3/2 − x_p/(2x̄_p))``, which lies below ``lim/√x_p`` for every
``x_p > 0``: every point the LP admits satisfies the true rows at the nodes, and at
``x = x̄`` the tangent is exact. The first ``x̄`` is the time-optimal profile ``x_topp``,
and ``x ≤ x_topp`` (nearly implied: the smooth plan has the time-optimal plan's rows and
more; measured, IPOPT's smooth optimum of ``paper`` at 101 points exceeds it by 0.3 %
at most); then ``x ≤ (1 + δ) x̄`` keeps each step near the point where the objective,
the traversal time linearised there (``T`` is convex in ``x``), is exact; ``δ`` shrinks
where a step improves little or not at all (a trust region). Every LP is solved by the
banded interior point method of :mod:`colift.topp.banded_lp` (its rows read at most two
neighbouring grid points, so its work per iteration is linear in N); where that does not
converge, by HiGHS (highspy: the interior point method and crossover, or the dual
simplex from its last basis). The best iterate by the true ``T`` is kept.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import highspy
import numpy as np
import scipy.sparse as sp

from .banded_lp import BandedLP
from .rows import BoxRows
from .smooth import smooth_times

__all__ = ["RateFamily", "SmoothLP", "SmoothSolution", "Warm", "solve_smooth"]

#: the trust factor ``δ`` of the steps: it starts here, is divided by 3 after a step that
#: improves ``T`` by less than ``T_RTOL`` (relative) or not at all (the next step is
#: taken from the best iterate), and the iterations stop once it is below ``TRUST_END``
#: (measured on `paper`, smooth `optimal` at 1001 points: from 0.3, 7 LPs; from 1.0, 5 LPs
#: to the same T within 3e-9 s: the early steps were held by the trust region)
TRUST_START = 1.0
#: the first trust factor of a re-solve from an earlier solution (tightened limits)
TRUST_AGAIN = 0.03
TRUST_END = 1e-3
T_RTOL = 2e-4


@dataclass(frozen=True)
class RateFamily:
    """Rows ``|ṡ_p (a g + b u_p + c x_p + d + E η_p + F η′)| ≤ lim`` (N, r) each;
    ``E``, ``F`` (N, r, k) or ``None``; ``labels`` (r,)."""

    a: np.ndarray
    b: np.ndarray
    c: np.ndarray
    d: np.ndarray
    lim: np.ndarray
    labels: tuple[str, ...]
    E: np.ndarray | None = None
    F: np.ndarray | None = None


@dataclass(frozen=True)
class SmoothLP:
    """What the sequential LP is given: the grid ``s``, the boundary ``ṡ²``, whether
    ``s̈ = 0`` at both ends, the time-optimal ``x_topp`` (N,), the node rows ``box``
    with ``eta`` fixed (N, k) or free (``None``), and the rate families."""

    s: np.ndarray
    x_start: float
    x_end: float
    smooth_ends: bool
    x_topp: np.ndarray
    box: BoxRows
    eta: np.ndarray | None
    families: tuple[RateFamily, ...]
    max_iter: int = 30


@dataclass(frozen=True)
class SmoothSolution:
    """The best iterate: ``x``, ``u`` (N,), ``eta`` (N, k), its ``T``, the iterations,
    ``status`` ``"ok"`` or ``"infeasible"`` and a message."""

    x: np.ndarray
    u: np.ndarray
    eta: np.ndarray
    T: float
    iterations: int
    status: str
    message: str
    history: tuple[float, ...]
    #: the LP solvers' state, to warm-start another sequence of the same structure
    #: (tightened limits): the banded solver's structure and HiGHS's last basis
    warm: Warm | None = field(default=None, compare=False, repr=False)
    #: the interior point iterations of each LP, and how many LPs HiGHS solved instead
    ipm_iterations: tuple[int, ...] = ()
    fallbacks: int = 0


@dataclass
class Warm:
    """What one sequence of LPs hands the next of the same structure: the banded
    solver (it keeps the structure of the last pattern) and HiGHS's last basis."""

    ipm: BandedLP = field(default_factory=BandedLP)
    basis: Any = None


def _cols(N: int, k: int, free: bool) -> tuple[int, int, int]:
    """Offsets of ``x``, ``u``, ``η`` in ``z`` and its length."""
    return 0, N, (2 * N + N * k if free else 2 * N)


def _box_rows(lp: SmoothLP) -> tuple[sp.csr_matrix, np.ndarray]:
    """``G z ≤ h`` of the node rows, both sides of each box row."""
    N = lp.s.shape[0]
    bx = lp.box
    m, k = bx.A.shape[1], bx.D.shape[2]
    free = lp.eta is None
    C = bx.C if free else bx.C + np.einsum("nmk,nk->nm", bx.D, lp.eta)
    p = np.repeat(np.arange(N), m)
    blocks, rhs = [], []
    for sign, rad1, bound in (
        (1.0, bx.rad1, bx.rad0 + bx.mid0 - C),
        (-1.0, -bx.rad1, bx.rad0 - bx.mid0 + C),
    ):
        keep = np.isfinite(bound).ravel()
        r = np.arange(N * m)
        rows = [r, r]
        cols = [p, N + p]
        vals = [(sign * (bx.Bx - bx.mid1) - rad1).ravel(), sign * bx.A.ravel()]
        if free and k:
            rows.append(np.repeat(r, k))
            cols.append(2 * N + (p[:, None] * k + np.arange(k)[None, :]).ravel())
            vals.append(sign * bx.D.reshape(N * m, k).ravel())
        G = sp.csr_matrix(
            (np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))),
            shape=(N * m, _cols(N, k, free)[2]),
        )
        blocks.append(G[keep])
        rhs.append(bound.ravel()[keep])
    return sp.vstack(blocks).tocsr(), np.concatenate(rhs)


def _family_rows(
    lp: SmoothLP, fam: RateFamily, first: bool, last: bool
) -> tuple[sp.csr_matrix, np.ndarray, np.ndarray, np.ndarray]:
    """``L z + d`` of each row of ``fam`` at both ends of every interval, its limit and
    the node ``p*`` whose ``X̄`` scales it (rows at a node at rest drop out)."""
    s = lp.s
    N, r = fam.a.shape
    k = 0 if lp.eta is not None or fam.E is None else fam.E.shape[2]
    nz = _cols(N, lp.box.D.shape[2], lp.eta is None)[2]
    d = np.diff(s)
    K = np.repeat(np.arange(N - 1), 2 * r)
    e = np.tile(np.repeat([0, 1], r), N - 1)
    j = np.tile(np.arange(r), 2 * (N - 1))
    p = K + e
    R = np.arange(K.size)
    a, b, c = fam.a[p, j], fam.b[p, j], fam.c[p, j]
    ga = a / d[K]
    lo_u, hi_u = ga * -1.0, ga
    full = np.ones(K.size, dtype=bool)  # rows with every term (ṡ_p > 0 possible)
    pstar = p.copy()
    if first:
        m0 = K == 0
        lo_u[m0] = 0.0
        hi_u[m0] = a[m0] / (3.0 * d[0])
        full[m0 & (e == 0)] = False
        pstar[m0] = 1
    if last:
        m1 = K == N - 2
        hi_u[m1] = 0.0
        lo_u[m1] = -a[m1] / (3.0 * d[-1])
        full[m1 & (e == 1)] = False
        pstar[m1] = N - 2
    rows = [R, R, R[full], R[full]]
    cols = [N + K, N + K + 1, N + p[full], p[full]]
    vals = [lo_u, hi_u, b[full], c[full]]
    if k:
        rk = np.repeat(R[full], k)
        kk = np.tile(np.arange(k), int(full.sum()))
        pf, Kf = np.repeat(p[full], k), np.repeat(K[full], k)
        E = fam.E[p[full], j[full]].ravel()
        F = (fam.F[p[full], j[full]] / d[K[full]][:, None]).ravel()
        rows += [rk, rk, rk]
        cols += [2 * N + pf * k + kk, 2 * N + (Kf + 1) * k + kk, 2 * N + Kf * k + kk]
        vals += [E, F, -F]
    L = sp.csr_matrix(
        (np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))), shape=(K.size, nz)
    )
    const = np.where(full, fam.d[p, j], 0.0)
    lim = fam.lim[p, j]
    keep = np.isfinite(lim)
    return L[keep], const[keep], lim[keep], pstar[keep]


def _equalities(lp: SmoothLP, first: bool, last: bool, nz: int) -> sp.csr_matrix:
    """Continuity of the model: ``x_{k+1} − x_k − (u_k + u_{k+1}) Δ_k = 0``."""
    N = lp.s.shape[0]
    d = np.diff(lp.s)
    K = np.arange(N - 1)
    cu0, cu1 = -d.copy(), -d.copy()
    cx0 = -np.ones(N - 1)
    cx1 = np.ones(N - 1)
    if first:  # x_1 = 1.5 u_1 Δ_0
        cx0[0], cu0[0], cu1[0] = 0.0, 0.0, -1.5 * d[0]
    if last:  # x_{N−2} = −1.5 u_{N−2} Δ
        cx1[-1], cx0[-1], cu0[-1], cu1[-1] = 0.0, 1.0, 1.5 * d[-1], 0.0
    rows = np.concatenate([K, K, K, K])
    cols = np.concatenate([K, K + 1, N + K, N + K + 1])
    vals = np.concatenate([cx0, cx1, cu0, cu1])
    return sp.csr_matrix((vals, (rows, cols)), shape=(N - 1, nz))


def _weights(s: np.ndarray, x: np.ndarray, first: bool, last: bool) -> np.ndarray:
    """``∂T/∂x`` of the surrogate ``T = Σ 2Δ/(√x_k + √x_{k+1})`` (``3Δ/√x`` on a cubic
    end interval) at ``x``, (N,); ``x`` clipped away from 0."""
    r = np.sqrt(np.maximum(x, 1e-12 * max(float(x.max()), 1e-12)))
    d = np.diff(s)
    gi = -d / (r[:-1] + r[1:]) ** 2
    w = np.zeros_like(x)
    w[:-1] += gi / r[:-1]
    w[1:] += gi / r[1:]
    if first:
        w[0], w[1] = 0.0, w[1] - gi[0] / r[1] - 1.5 * d[0] / r[1] ** 3
    if last:
        w[-1], w[-2] = 0.0, w[-2] - gi[-1] / r[-2] - 1.5 * d[-1] / r[-2] ** 3
    return w


class _Model:
    """The LP of every iteration, warm-started in one HiGHS instance. Rows ``G z ≤ h``;
    ``±(√x̄_{p*}/lim)(L z + d) + x_{p*}/(2x̄_{p*}) ≤ 3/2`` (the tangent at ``x̄`` of
    ``lim/√x``, which lies below it: ``1/√x`` is convex; scaled by ``√x̄`` so that the
    coefficients stay of order one near the ends); ``Aeq z = 0``. An iteration passes
    the model with new tangents, bounds and costs and the last basis."""

    def __init__(self, G, h: np.ndarray, L, d: np.ndarray, lim: np.ndarray, pstar, Aeq) -> None:
        self.N, self.nz = Aeq.shape[0] + 1, G.shape[1]
        self.G, self.h_ub, self.Aeq = G, h, Aeq
        self.L = (sp.diags(1.0 / lim) @ L).tocsr()
        self.dl, self.pstar = d / lim, pstar
        self.tan = sp.csr_matrix(
            (np.ones(pstar.size), (np.arange(pstar.size), pstar)), shape=(pstar.size, self.nz)
        )
        self.h = highspy.Highs()
        self.h.setOptionValue("output_flag", False)
        N, nz = self.N, self.nz
        k = (nz - 2 * N) // N
        self.block = np.concatenate([np.arange(N), np.arange(N), np.repeat(np.arange(N), k)])
        self.warm = Warm()
        self.ipm_iterations: list[int] = []
        self.fallbacks = 0

    def _arrays(self, c, lo, hi, xbar: np.ndarray):
        """The LP with the tangents at ``xbar``: ``(c, A, rl, ru, lo, hi)``, ``A`` CSC."""
        on = xbar[self.pstar] > 0.0
        xb = np.where(on, xbar[self.pstar], 1.0)
        sc = np.where(on, np.sqrt(xb), 0.0)
        tan = sp.diags(np.where(on, 0.5 / xb, 0.0)) @ self.tan
        SL = sp.diags(sc) @ self.L
        A = sp.vstack([self.G, SL + tan, -SL + tan, self.Aeq]).tocsc()
        up = np.where(on, 1.5, np.inf)
        ne = self.Aeq.shape[0]
        rl = np.concatenate([np.full(A.shape[0] - ne, -np.inf), np.zeros(ne)])
        ru = np.concatenate([self.h_ub, up - sc * self.dl, up + sc * self.dl, np.zeros(ne)])
        return c, A, rl, ru, lo, hi

    def solve(
        self, c: np.ndarray, lo: np.ndarray, hi: np.ndarray, xbar: np.ndarray
    ) -> tuple[np.ndarray | None, str]:
        """The LP with the tangents at ``xbar`` (N,) (none where it is 0): by the banded
        interior point method, or by HiGHS where that does not converge."""
        args = self._arrays(c, lo, hi, xbar)
        res = self.warm.ipm.solve(*args, self.block)
        self.ipm_iterations.append(res.iterations)
        if res.status == "optimal":
            return res.z, ""
        self.fallbacks += 1
        return self._highs(*args)

    def _highs(self, c, A, rl, ru, lo, hi) -> tuple[np.ndarray | None, str]:
        """The LP by HiGHS (the interior point method and crossover, cold; or the dual
        simplex from the basis of its last solve)."""
        big = highspy.kHighsInf
        lp = highspy.HighsLp()
        lp.num_col_, lp.num_row_ = self.nz, A.shape[0]
        lp.col_cost_ = c
        lp.col_lower_ = np.clip(lo, -big, big)
        lp.col_upper_ = np.clip(hi, -big, big)
        lp.row_lower_ = np.clip(rl, -big, big)
        lp.row_upper_ = np.clip(ru, -big, big)
        lp.a_matrix_.format_ = highspy.MatrixFormat.kColwise
        lp.a_matrix_.start_ = A.indptr
        lp.a_matrix_.index_ = A.indices
        lp.a_matrix_.value_ = A.data
        h = self.h
        h.passModel(lp)
        if self.warm.basis is None:
            # cold: the interior point method and crossover (measured on `paper` optimal
            # at 501 points, under load: 5.9 s against 33 s by dual simplex)
            h.setOptionValue("solver", "ipm")
        else:  # warm start: the structure is the same
            h.setOptionValue("solver", "simplex")
            # presolve would discard the basis, and the steepest-edge weights of a warm
            # basis cost seconds to set up (measured on `paper` at 1001 points, under
            # load: 3.5 s against 0.3 s with Devex pricing for an LP of 12 iterations)
            h.setOptionValue("presolve", "off")
            h.setOptionValue("simplex_dual_edge_weight_strategy", 1)
            h.setBasis(self.warm.basis)
        h.run()
        status = h.getModelStatus()
        if status != highspy.HighsModelStatus.kOptimal:
            return None, h.modelStatusToString(status)
        self.warm.basis = h.getBasis()
        return np.asarray(h.getSolution().col_value, dtype=float), ""


def _assemble(lp: SmoothLP, first: bool, last: bool) -> _Model:
    """The :class:`_Model` of ``lp``."""
    N = lp.s.shape[0]
    nz = _cols(N, lp.box.D.shape[2], lp.eta is None)[2]
    G, h = _box_rows(lp)
    fams = [_family_rows(lp, f, first, last) for f in lp.families]
    L = sp.vstack([f[0] for f in fams] + [sp.csr_matrix((0, nz))]).tocsr()
    const = np.concatenate([f[1] for f in fams] + [np.zeros(0)])
    lim = np.concatenate([f[2] for f in fams] + [np.zeros(0)])
    pstar = np.concatenate([f[3] for f in fams] + [np.zeros(0, dtype=int)]).astype(int)
    return _Model(G, h, L, const, lim, pstar, _equalities(lp, first, last, nz))


def _bounds(lp: SmoothLP, Xbar: np.ndarray, nz: int) -> tuple[np.ndarray, np.ndarray]:
    """Column bounds: ``0 ≤ x ≤ X̄`` (the ends fixed), ``s̈`` free but ``0`` at a smooth
    end and ``≥ 0`` (``≤ 0``) at a start from (a stop at) rest, ``η`` free."""
    N = lp.s.shape[0]
    lo, hi = np.full(nz, -np.inf), np.full(nz, np.inf)
    lo[:N], hi[:N] = 0.0, Xbar
    lo[0] = hi[0] = lp.x_start
    lo[N - 1] = hi[N - 1] = lp.x_end
    if lp.smooth_ends:
        lo[N] = hi[N] = lo[2 * N - 1] = hi[2 * N - 1] = 0.0
    else:
        lo[N] = 0.0 if lp.x_start == 0.0 else -np.inf
        hi[2 * N - 1] = 0.0 if lp.x_end == 0.0 else np.inf
    return lo, hi


def solve_smooth(
    lp: SmoothLP,
    warm: Warm | None = None,
    x0: np.ndarray | None = None,
    trust: float = TRUST_AGAIN,
) -> SmoothSolution:
    """The sequential LP of the module docstring, from ``X̄ = x_topp``; ``warm`` (of an
    earlier solution of the same structure) warm-starts its LPs, and ``x0`` (that
    solution's ``ṡ²``) is its first linearisation point, with a small trust region.

    The iterations stop when the trust factor falls below ``TRUST_END`` or when the LP
    linearised at the best iterate ``x̄`` predicts a gain below ``T_RTOL``: the
    predicted gain ``∇T(x̄)·(x̄ − x)/T`` of a smaller trust region cannot be larger (its
    LP is the same one with tighter bounds on ``x``, and ``x̄`` is feasible in both, the
    tangents being exact there), so no smaller step of the linear model gains more."""
    N = lp.s.shape[0]
    kb = lp.box.D.shape[2]
    free = lp.eta is None
    nz = _cols(N, kb, free)[2]
    first = lp.smooth_ends and lp.x_start == 0.0
    last = lp.smooth_ends and lp.x_end == 0.0
    model = _assemble(lp, first, last)
    if warm is not None:
        model.warm = warm
    x_cap = np.maximum(lp.x_topp, 0.0)
    x_prev = x_cap.copy() if x0 is None else np.minimum(x0, x_cap)
    delta = TRUST_START if x0 is None else trust
    Xbar = x_cap.copy() if x0 is None else np.minimum(x_cap, (1.0 + delta) * x_prev)
    best: SmoothSolution | None = None
    hist: list[float] = []
    msg = ""
    for it in range(lp.max_iter):
        grad = _weights(lp.s, x_prev, first, last)
        c = np.zeros(nz)
        c[:N] = grad / max(float(np.abs(grad).max()), 1e-300)
        z, why = model.solve(c, *_bounds(lp, Xbar, nz), x_prev)
        if z is None:
            msg = f"the LP of iteration {it + 1} failed: {why}"
            break
        x = np.maximum(z[:N], 0.0)
        u = z[N : 2 * N].copy()
        eta = z[2 * N :].reshape(N, kb) if free else lp.eta
        T = float(smooth_times(lp.s, x, u)[-1])
        hist.append(T)
        at_best = best is not None and x_prev is best.x
        predicted = float(grad @ (x_prev - x)) / best.T if at_best else np.inf
        gain = np.inf if best is None else (best.T - T) / T
        if gain > 0:  # accepted: linearise at it next
            best = SmoothSolution(x, u, eta, T, it + 1, "ok", "", ())
            x_prev = x
        if predicted <= T_RTOL:  # converged (docstring)
            break
        if gain <= T_RTOL:  # a poor or no improvement: a smaller step from the best
            delta /= 3.0
        if delta < TRUST_END:
            break
        Xbar = np.minimum(x_cap, (1.0 + delta) * x_prev)
        Xbar[0], Xbar[-1] = lp.x_start, lp.x_end
    if best is None or not np.isfinite(best.T):
        z0 = np.zeros(N)
        why = msg or "no iterate reaches the end"
        return SmoothSolution(
            z0, z0.copy(), np.zeros((N, kb)), np.inf, len(hist), "infeasible", why, tuple(hist),
            model.warm, tuple(model.ipm_iterations), model.fallbacks,
        )
    return SmoothSolution(
        best.x, best.u, best.eta, best.T, len(hist), "ok", msg, tuple(hist),
        model.warm, tuple(model.ipm_iterations), model.fallbacks,
    )
