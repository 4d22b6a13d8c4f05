"""TOPP-RA with ``η`` as variables of every stage LP (issue 10 §3).

The passes of :func:`~colift.topp.driver.run_reachability` on the stage LPs of
:class:`~colift.topp.lp.BoxLps`: backward, ``max x_i`` and ``min x_i`` subject to the box
rows at ``i`` and the ``K`` row ``x_i + 2Δ_i u_i ∈ K_{i+1}``; forward, ``max u_i`` at the
``x_i`` reached, subject to the same rows.

Two shortcuts, each exact: a stage whose ``K`` row the interval LPs' optimum already
satisfies has that optimum (no LP); and the working set of one stage's LP is tried at
the next stages, its optimum affine in the ``K`` row's bound (backward) or in ``x_i``
(forward), taken stage by stage, verified for all of them at once after the recursion
and cut at the first stage it fails (:class:`~colift.topp.lp.Window`).
"""

from __future__ import annotations

import numpy as np

from .driver import gc_paused, run_reachability
from .lp import BoxLps, Window
from .lp_certify import CERT_TOL, Basis
from .profile import Profile

__all__ = ["K_ROOM", "LpPasses", "LpStages"]

#: relative room given to the ``x_{i+1} ∈ K_{i+1}`` row, as the elimination's
#: :func:`~colift.topp.driver.rel_tol`
K_ROOM = 1e-9


class LpPasses:
    """The backward and forward passes of TOPP-RA on the stage LPs ``lps``, on the grid
    ``s``, for the ``x_cap`` and admissible ``interval`` of one
    :meth:`LpStages.reachability` call (:class:`~colift.topp.driver.Passes`)."""

    def __init__(
        self, lps: BoxLps, s: np.ndarray, x_cap: float, interval: tuple[np.ndarray, np.ndarray]
    ) -> None:
        self.lps = lps
        self.x_cap = x_cap
        self.dl = np.diff(s)
        self.delta: list[float] = self.dl.tolist()
        # the K row x + 2Δu, scaled to unit norm
        self.kn = np.hypot(1.0, 2.0 * self.dl)
        self.kscale: list[float] = (1.0 / self.kn).tolist()
        self.k_index = lps._A.shape[1] + lps.d - 1  # the K row's index among daqp's bounds
        # the interval LPs' optimal points: a stage whose K row they already satisfy has
        # the interval's optimum, no LP needed (NaN, no known optimum, fails the test)
        v_top, v_bot = lps.interval_optima(x_cap, interval)
        self.ut, self.xt = v_top[:, 0].tolist(), v_top[:, 1].tolist()
        self.ub, self.xb = v_bot[:, 0].tolist(), v_bot[:, 1].tolist()
        # daqp's bounds of every stage for the batched LPs, and the pass's own lists of
        # the admissible and controllable sets (set by each pass)
        self.LO, self.HI = np.empty((0, 0)), np.empty((0, 0))
        self.xmin_l: list[float] = []
        self.xmax_l: list[float] = []
        self.Kl: list[float] = []
        self.Kh: list[float] = []

    # ------------------------------------------------------------------ backward

    def backward(
        self, xmin: np.ndarray, xmax: np.ndarray, x_end: float
    ) -> tuple[np.ndarray, np.ndarray, int]:
        lps, N = self.lps, self.lps.N
        self.xmin_l, self.xmax_l = xmin.tolist(), xmax.tolist()
        K_lo, K_hi = np.full(N, np.nan), np.full(N, np.nan)
        K_lo[-1] = K_hi[-1] = x_end
        klo, khi = x_end, x_end
        # the K row's coefficients depend on Δ only: every stage's, for the batched LPs
        lps._A[: N - 1, -1, 0] = 2.0 * self.dl / self.kn
        lps._A[: N - 1, -1, 1] = 1.0 / self.kn
        self.LO, self.HI = lps._lo.copy(), lps._hi.copy()
        self.HI[:, 1] = self.x_cap if lps.x_max is None else np.minimum(self.x_cap, lps.x_max)
        basis: Basis | None = None
        window = Window(N)
        i = N - 2
        while i >= 0:
            if basis is not None:
                blk = np.arange(i, max(i - window.size, -1), -1)
                done = self._backward_batch(blk, basis, klo, khi, K_lo, K_hi)
                i -= done
                klo, khi = float(K_lo[i + 1]), float(K_hi[i + 1])
                if not window.update(done == blk.size):
                    basis = None
                continue
            stage = self._backward_stage(i, klo, khi)
            if stage is None:
                return K_lo, K_hi, i
            klo, khi, basis = stage
            K_lo[i], K_hi[i] = klo, khi
            i -= 1
        return K_lo, K_hi, -1

    def _backward_stage(
        self, i: int, klo: float, khi: float
    ) -> tuple[float, float, Basis | None] | None:
        """The LPs ``max x_i`` and ``min x_i`` of stage ``i`` with ``x_{i+1}`` in
        ``[klo, khi]``: ``(lo, hi)`` of ``K_i`` and the working set of the maximum, for
        the next stages (``None``: not known, or not batching); ``None`` where no
        admissible ``s̈`` reaches ``K_{i+1}``."""
        lps = self.lps
        delta = self.delta[i]
        d2 = 2.0 * delta
        lo, hi = lps._bounds(i, self.x_cap)
        lps._k_row(i, delta, lo, hi, klo, khi)
        basis: Basis | None = None
        top: float | None
        # the interval LP's optimum satisfies the K row: it is this LP's optimum too
        if klo <= self.xt[i] + d2 * self.ut[i] <= khi:
            top = self.xmax_l[i]
            lps.skipped += 1
        else:
            top, basis = lps._solve_point(i, "max_x", lo, hi)
            if top is None:
                # K_{i+1} missed by round-off only? the elimination's pass allows rel_tol
                lps._k_row(i, delta, lo, hi, klo, khi, K_ROOM)
                top, basis = lps._solve_point(i, "max_x", lo, hi)
        if top is None:
            return None
        bottom: float | None
        if klo <= self.xb[i] + d2 * self.ub[i] <= khi:
            bottom = self.xmin_l[i]
            lps.skipped += 1
        else:
            bottom = lps._solve(i, "min_x", lo, hi)
            if bottom is None:
                return None
        top = min(top, self.xmax_l[i])
        bottom = min(max(bottom, self.xmin_l[i]), top)
        return max(bottom, 0.0), top, basis if lps.batch else None

    def _backward_batch(
        self,
        blk: np.ndarray,
        basis: Basis,
        klo: float,
        khi: float,
        K_lo: np.ndarray,
        K_hi: np.ndarray,
    ) -> int:
        """Speculation: the working set ``basis`` of the last stage's ``max x`` at the
        stages ``blk`` (descending from the next one, ``x_{i+1}`` in ``[klo, khi]``),
        its optimum affine in the ``K`` row's bound. Writes ``K`` of every stage it
        reaches; returns how many of them hold after :meth:`_verify_backward`."""
        lps = self.lps
        ok, w0, w1, alpha, beta, err = lps._affine(
            blk, "max_x", self.LO[blk], self.HI[blk], basis, self.k_index
        )
        upper_k = bool(basis[1][basis[0] == self.k_index][0]) if ok.any() else True
        q_of = np.cumsum(ok) - 1
        # the stages that took the basis' value: their place in blk and among the
        # certified, the K row's bound (scaled), K_{i+1} and the value
        taken: list[tuple[int, int, float, float, float, float]] = []
        done = 0
        for pos, st in enumerate(blk.tolist()):
            d2 = 2.0 * self.delta[st]
            if klo <= self.xt[st] + d2 * self.ut[st] <= khi:
                top = self.xmax_l[st]
                lps.skipped += 1
            elif ok[pos]:
                q = int(q_of[pos])
                bound = (khi if upper_k else klo) * self.kscale[st]
                top = float(alpha[q] + beta[q] * bound)
                if not err[q] <= CERT_TOL * (1.0 + abs(top)):
                    break  # not stationary enough for this value: the LP decides
                taken.append((pos, q, bound, klo, khi, top))
            else:
                break
            if klo <= self.xb[st] + d2 * self.ub[st] <= khi:
                bottom = self.xmin_l[st]
                lps.skipped += 1
            else:
                lo, hi = lps._bounds(st, self.x_cap)
                lps._k_row(st, self.delta[st], lo, hi, klo, khi)
                solved = lps._solve(st, "min_x", lo, hi)
                if solved is None:
                    break  # the scalar stage decides
                bottom = solved
            top = min(top, self.xmax_l[st])
            bottom = min(max(bottom, self.xmin_l[st]), top)
            klo, khi = max(bottom, 0.0), top
            K_lo[st], K_hi[st] = klo, khi
            done = pos + 1
        if taken:
            done = self._verify_backward(blk, basis, taken, w0, w1, done)
        return done

    def _verify_backward(
        self,
        blk: np.ndarray,
        basis: Basis,
        taken: list[tuple[int, int, float, float, float, float]],
        w0: np.ndarray,
        w1: np.ndarray,
        done: int,
    ) -> int:
        """The stages of a backward batch that took the basis' value, verified at once
        (feasible, and attaining the value on a degenerate face): the batch holds up to
        the first that fails, at most ``done`` stages."""
        lps = self.lps
        R = np.array(taken)
        pos, q = R[:, 0].astype(int), R[:, 1].astype(int)
        sts = blk[pos]
        lo, hi = self.LO[sts], self.HI[sts]
        scale = np.array([self.kscale[st] for st in sts.tolist()])
        lo[:, -1], hi[:, -1] = R[:, 3] * scale, R[:, 4] * scale
        v = w0[q] + w1[q] * R[:, 2:3]
        face = basis[0].size < lps.d
        good = lps._verify(sts, "max_x", lo, hi, v, R[:, 5], face)
        if not good.all():
            done = min(done, int(pos[np.argmin(good)]))
        lps.batched += int(np.count_nonzero(pos < done))
        return done

    # ------------------------------------------------------------------ forward

    def forward(
        self, K_lo: np.ndarray, K_hi: np.ndarray, x0: float, xmax: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray]:
        lps, N = self.lps, self.lps.N
        self.Kl, self.Kh = K_lo.tolist(), K_hi.tolist()
        xmax_l = xmax.tolist()
        x = np.empty(N)
        u = np.empty(N - 1)
        xi = x0
        x[0] = xi
        self.LO, self.HI = lps._lo.copy(), lps._hi.copy()
        self.LO[: N - 1, -1] = K_lo[1:] / self.kn
        self.HI[: N - 1, -1] = K_hi[1:] / self.kn
        basis: Basis | None = None
        window = Window(N)
        i = 0
        while i < N - 1:
            if basis is not None:
                # speculation as in the backward pass, the optimum affine in x_i
                blk = np.arange(i, min(i + window.size, N - 1))
                done = self._forward_batch(blk, basis, xi, x, u)
                i += done
                xi = float(x[i])
                if not window.update(done == blk.size):
                    basis = None
                continue
            xi, basis = self._forward_stage(i, xi, x, u, xmax_l[i])
            i += 1
        return x, u

    def _forward_stage(
        self, i: int, xi: float, x: np.ndarray, u: np.ndarray, xmax: float
    ) -> tuple[float, Basis | None]:
        """The LP ``max u_i`` at ``x_i = xi``: writes ``u_i`` and ``x_{i+1}``, returns
        ``x_{i+1}`` and the working set for the next stages (``None``: not known, or
        not batching)."""
        lps = self.lps
        delta = self.delta[i]
        h2 = 0.5 / delta
        klo, khi = self.Kl[i + 1], self.Kh[i + 1]
        lo, hi = lps._lo[i].copy(), lps._hi[i].copy()
        lo[1] = hi[1] = xi
        lps._k_row(i, delta, lo, hi, klo, khi)
        ui, basis = lps._solve_point(i, "max_u", lo, hi)
        if ui is None:
            ui = self._fallback_u(i, xi, h2, klo, khi, xmax)
        xn = xi + 2.0 * delta * ui
        xn = min(max(xn, klo, 0.0), khi)
        u[i] = (xn - xi) * h2
        x[i + 1] = xn
        return xn, basis if lps.batch else None

    def _forward_batch(
        self, blk: np.ndarray, basis: Basis, xi: float, x: np.ndarray, u: np.ndarray
    ) -> int:
        """Speculation: the working set ``basis`` of the last stage's ``max u`` at the
        stages ``blk`` (from ``x_i = xi``), its optimum affine in ``x_i``. Writes ``u``
        and ``x`` of every stage it reaches; returns how many of them hold, verified
        for all of them at once."""
        lps = self.lps
        ok, w0, w1, alpha, beta, err = lps._affine(
            blk, "max_u", self.LO[blk], self.HI[blk], basis, 1, eq_param=True
        )
        q_of = np.cumsum(ok) - 1
        # the stages that took the basis' value: their place among the certified, x, u
        taken: list[tuple[int, float, float]] = []
        for pos, st in enumerate(blk.tolist()):
            if not ok[pos]:
                break
            q = int(q_of[pos])
            ui = float(alpha[q] + beta[q] * xi)
            if not err[q] <= CERT_TOL * (1.0 + abs(ui)):
                break  # not stationary enough for this value: the LP decides
            taken.append((q, xi, ui))
            xn = xi + 2.0 * self.delta[st] * ui
            xn = min(max(xn, self.Kl[st + 1], 0.0), self.Kh[st + 1])
            u[st] = (xn - xi) * (0.5 / self.delta[st])
            x[st + 1] = xn
            xi = xn
        if not taken:
            return 0
        R = np.array(taken)
        sts = blk[: len(taken)]
        lo, hi = self.LO[sts], self.HI[sts]
        lo[:, 1] = hi[:, 1] = R[:, 1]
        q_taken = R[:, 0].astype(int)
        v = w0[q_taken] + w1[q_taken] * R[:, 1:2]
        face = basis[0].size < lps.d
        good = lps._verify(sts, "max_u", lo, hi, v, R[:, 2], face)
        done = len(taken) if good.all() else int(np.argmin(good))
        lps.batched += done
        return done

    def _fallback_u(
        self, i: int, xi: float, h2: float, klo: float, khi: float, xmax: float
    ) -> float:
        """``s̈`` where the forward LP is infeasible by round-off (``x_i`` on an edge).

        As the elimination's pass: ``u_hi = min(K bound, box bound)``, ``u_lo`` likewise,
        and ``u_lo`` where they cross.
        """
        u_lo_box, u_hi_box = self.lps._u_at(i, min(xi, xmax))
        if u_lo_box > u_hi_box:
            u_lo_box, u_hi_box = -np.inf, np.inf
        u_hi = min((khi - xi) * h2, u_hi_box)
        u_lo = max((klo - xi) * h2, u_lo_box)
        return u_hi if u_hi >= u_lo else u_lo


class LpStages(BoxLps):
    """The stage solver with ``η`` as variables of every stage LP
    (``optimal_method = "lp"``, :class:`~colift.topp.stages.StageSolver`).

    Parameters
    ----------
    box
        Every row of the plan (torques and ``[limits]``), ``D`` of shape (N, m, k).
    x_max
        An extra upper bound on ``x = ṡ²`` per point, (N,), e.g. the friction
        linearisation point; ``None`` for none.
    """

    name = "lp"

    @gc_paused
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
        :func:`colift.topp.reachability.reachability` (which runs on eliminated rows)."""
        N = self.N
        if s.shape[0] != N:
            raise ValueError(f"{s.shape[0]=} grid points but the box has {N=}")
        if interval is None:
            interval = self.interval(x_cap)
        passes = LpPasses(self, s, x_cap, interval)
        return run_reachability(passes, s, interval, x_start=x_start, x_end=x_end, x_cap=x_cap)
