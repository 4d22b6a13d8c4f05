"""Independent solvers used as test oracles only (never imported by colift)."""

from __future__ import annotations

import numpy as np


def _rows_constraint(rows, interpolation: bool = False):
    """toppra 0.6.10 constraint holding colift's one-sided rows ``gu u + gx x + g0 ≤ 0``
    as they are (collocation), or with toppra's own interpolation discretisation."""
    import toppra.constraint as tc

    types = tc.DiscretizationType
    kind = types.Interpolation if interpolation else types.Collocation

    class RowsConstraint(tc.LinearConstraint):
        def __init__(self) -> None:
            super().__init__()
            self.identical = True
            self.discretization_type = kind
            self._format_string = "colift rows"

        def compute_constraint_params(self, path, gridpoints, *args, **kwargs):
            m = rows.m
            params = (rows.gu, rows.gx, rows.g0, np.eye(m), np.zeros(m), None, None)
            if interpolation:  # toppra's own conversion, as its built-in constraints do
                from toppra.constraint.linear_constraint import canlinear_colloc_to_interpolate

                return canlinear_colloc_to_interpolate(*params, gridpoints, identical=True)
            return params

    return RowsConstraint()


def toppra_time(
    rows, s: np.ndarray, x_start: float = 0.0, x_end: float = 0.0, interpolation: bool = False
) -> float | None:
    """toppra 0.6.10 (seidel) on the same one-sided rows ``gu u + gx x + g0 ≤ 0``; with
    ``interpolation`` toppra itself writes each stage's rows at both of its grid points."""
    import toppra as ta

    path = ta.SplineInterpolator(s, np.column_stack([s, s]))
    algo = ta.algorithm.TOPPRA(
        [_rows_constraint(rows, interpolation)], path, gridpoints=s, solver_wrapper="seidel"
    )
    sdd, sd, _ = algo.compute_parameterization(np.sqrt(x_start), np.sqrt(x_end))
    if sd is None:
        return None
    return float(np.sum(2 * np.diff(s) / (sd[:-1] + sd[1:])))


def verscheure_time(
    box,
    s: np.ndarray,
    x_start: float = 0.0,
    x_end: float = 0.0,
    eta_free: bool = True,
    interpolation: bool = False,
) -> float | None:
    """Convex time-optimal solve (Verscheure et al. 2009) with cvxpy + Clarabel.

    minimise Σ 2Δ/(√x_k + √x_{k+1}) subject to the same box rows at every grid point
    (collocation, ``x_{k+1} = x_k + 2Δ u_k``), with ``η`` a free variable per point.
    With ``interpolation`` the rows of point ``k + 1`` also hold with ``u_k`` and
    ``x_{k+1}``, each with a free ``η`` of its own (toppra's interpolation scheme).
    """
    import cvxpy as cp

    N, m, k = box.D.shape
    delta = float(s[1] - s[0])
    x = cp.Variable(N, nonneg=True)
    u = cp.Variable(N)
    cons = [x[1:] == x[:-1] + 2 * delta * u[:-1], x[0] == x_start, x[-1] == x_end]
    eta = cp.Variable((N, k)) if eta_free else None
    eta_end = cp.Variable((N - 1, k)) if eta_free and interpolation else None
    seen: list[int] = []
    for j in range(m):
        stack = np.column_stack([box.A[:, j], box.Bx[:, j], box.C[:, j], box.D[:, j, :]])
        if any(
            np.allclose(
                stack,
                sg * np.column_stack([box.A[:, i], box.Bx[:, i], box.C[:, i], box.D[:, i, :]]),
                atol=1e-12,
            )
            and np.allclose(box.rad0[:, j], box.rad0[:, i])
            for i in seen
            for sg in (1, -1)
        ):
            continue  # the same row twice (equal and opposite internal forces)
        seen.append(j)
        if not np.all(np.isfinite(box.rad0[:, j])):
            continue
        at = [(slice(None), u, x, eta)]
        if interpolation:
            at.append((slice(1, None), u[:-1], x[1:], eta_end))
        for sl, uu, xx, ee in at:
            y = cp.multiply(box.A[sl, j], uu) + cp.multiply(box.Bx[sl, j], xx) + box.C[sl, j]
            if ee is not None:
                y = y + cp.sum(cp.multiply(box.D[sl, j, :], ee), axis=1)
            mid = box.mid0[sl, j] + cp.multiply(box.mid1[sl, j], xx)
            rad0, rad1 = box.rad0[sl, j], box.rad1[sl, j]
            rad = rad0 + cp.multiply(rad1, xx)
            if not np.any(rad0) and not np.any(rad1):
                # a zero limit: Clarabel fails on the equality (or on ±0 pairs); give it
                # 1 µN of room, far below the 0.5 % time tolerance of the comparison
                rad = 1e-6
            cons += [y - mid <= rad, mid - y <= rad]
    obj = cp.sum(2 * delta * cp.inv_pos(cp.sqrt(x[:-1]) + cp.sqrt(x[1:])))
    prob = cp.Problem(cp.Minimize(obj), cons)
    prob.solve(solver=cp.CLARABEL)
    if prob.status not in ("optimal", "optimal_inaccurate"):
        return None
    return float(prob.value)


def mvc_lp(box, i: int, x_cap: float = 1e4) -> tuple[float, np.ndarray]:
    """Largest ``ṡ²`` over ``(s̈, η)`` at grid point ``i`` by scipy's HiGHS, and its η.

    Variables ``(u, x, η)``: maximise ``x`` subject to ``lo ≤ A u + Bx x + C + D η ≤ hi``
    (frictionless boxes: constant bounds).
    """
    from scipy.optimize import linprog

    k = box.D.shape[2]
    M = np.hstack([box.A[i][:, None], box.Bx[i][:, None], box.D[i]])
    lo, hi = box.mid0[i] - box.rad0[i], box.mid0[i] + box.rad0[i]
    c = np.zeros(2 + k)
    c[1] = -1.0
    res = linprog(
        c,
        A_ub=np.vstack([M, -M]),
        b_ub=np.concatenate([hi - box.C[i], box.C[i] - lo]),
        bounds=[(None, None), (0, x_cap)] + [(None, None)] * k,
        method="highs",
    )
    assert res.status == 0, res.message
    return float(res.x[1]), res.x[2:]


def sddot_range_lp(box, i: int, x: float) -> tuple[float, float]:
    """The admissible ``s̈`` at ``ṡ² = x`` at grid point ``i`` by scipy's HiGHS: min and
    max of ``u`` over ``(u, η)`` subject to ``mid − rad ≤ A u + Bx x + C + D η ≤ mid + rad``
    with ``mid = mid0 + mid1 x``, ``rad = rad0 + rad1 x``."""
    from scipy.optimize import linprog

    k = box.D.shape[2]
    M = np.hstack([box.A[i][:, None], box.D[i]])
    y0 = box.Bx[i] * x + box.C[i]
    mid = box.mid0[i] + box.mid1[i] * x
    rad = box.rad0[i] + box.rad1[i] * x
    A_ub = np.vstack([M, -M])
    b_ub = np.concatenate([mid + rad - y0, y0 - mid + rad])
    out = []
    for sign in (1.0, -1.0):
        c = np.zeros(1 + k)
        c[0] = sign
        res = linprog(c, A_ub=A_ub, b_ub=b_ub, bounds=[(None, None)] * (1 + k), method="highs")
        assert res.status == 0, res.message
        out.append(float(res.x[0]))
    return out[0], out[1]


def panel_wrench_line(sc, u: np.ndarray, x: np.ndarray) -> np.ndarray:
    """``F₀ = (m ẍ, m(ÿ + g), I θ̈)`` derived by hand for a straight path, (N, 3).

    ``X(s) = start + s (end − start)``, so the panel's acceleration is
    ``(end − start) s̈`` (``X″ = 0``: ``ṡ² = x`` does not enter). Independent of
    :func:`colift.grasp.panel_wrench`.
    """
    assert sc.path.kind == "line", "derived for a straight path only"
    d = np.asarray(sc.path.waypoints[1], dtype=float) - np.asarray(sc.path.waypoints[0])
    u = np.asarray(u, dtype=float)
    return np.column_stack(
        [sc.mass * d[0] * u, sc.mass * (d[1] * u + sc.gravity), sc.inertia * d[2] * u]
    )


def toppra_time_with_rates(rows, s, dq, ddq, vlim, alim) -> float | None:
    """toppra 0.6.10 (seidel): the same torque rows plus toppra's own
    ``JointVelocityConstraint`` and ``JointAccelerationConstraint`` (collocation) on a
    path whose derivatives at the grid points are ``dq``, ``ddq`` (N, dof).

    ``vlim``, ``alim`` (dof,) [rad/s], [rad/s²]; ``inf`` joints are given a limit no
    motion reaches (toppra needs finite bounds). toppra builds its own rows from them.
    """
    import toppra as ta
    import toppra.constraint as tc

    class GridPath(ta.interpolator.AbstractGeometricPath):
        """Exact ``q′``, ``q″`` at the grid points, nothing in between."""

        def __call__(self, ss, order=0):
            idx = np.searchsorted(s, np.atleast_1d(ss))
            assert np.allclose(s[idx], np.atleast_1d(ss), rtol=0, atol=1e-12)
            out = (np.zeros_like(dq), dq, ddq)[order][idx]
            return out if np.ndim(ss) else out[0]

        @property
        def dof(self):
            return dq.shape[1]

        @property
        def path_interval(self):
            return np.array([s[0], s[-1]])

    big = 1e9
    v = np.where(np.isfinite(vlim), vlim, big)
    a = np.where(np.isfinite(alim), alim, big)
    cons = [
        _rows_constraint(rows),
        tc.JointVelocityConstraint(np.column_stack([-v, v])),
        tc.JointAccelerationConstraint(
            np.column_stack([-a, a]), discretization_scheme=tc.DiscretizationType.Collocation
        ),
    ]
    algo = ta.algorithm.TOPPRA(cons, GridPath(), gridpoints=s, solver_wrapper="seidel")
    sdd, sd, _ = algo.compute_parameterization(0.0, 0.0)
    if sd is None:
        return None
    return float(np.sum(2 * np.diff(s) / (sd[:-1] + sd[1:])))


def smooth_time_ipopt(s, A, B, C, U, dq, ddq, J, R, guess, K: int = 60, full: bool = False):
    """The least ``T`` of a rest-to-rest motion with ``s̈ = 0`` at both ends, by a direct
    collocation in time (casadi + IPOPT): states ``s, ṡ, s̈`` at ``K + 1`` times, the
    path jerk constant on each of the ``K`` steps (integrated exactly), ``T`` free.

    At every time node: ``|A s̈ + B ṡ² + C| ≤ U`` (eq. 21 with ``η`` fixed, (N, m) on the
    grid ``s``), ``|q′ s⃛ + 3 q″ ṡ s̈ + q‴ ṡ³| ≤ J`` with the step's jerk on both sides,
    and ``|A′ ṡ s̈ + A s⃛ + B′ ṡ³ + 2B ṡ s̈ + C′ ṡ| ≤ R``. ``q‴``, ``A′``, ``B′``, ``C′``
    are casadi's derivatives of B-spline interpolants of ``q″``, ``A``, ``B``, ``C``
    (not colift's differences). ``guess``: ``(t, s, ṡ, s̈)`` arrays of a plan, the
    starting point. Returns ``T`` [s]; raises if IPOPT does not converge.
    """
    import casadi as ca

    grid = [np.asarray(s, dtype=float).tolist()]
    sym = ca.MX.sym("s")

    def spline(name, arr):
        f = ca.interpolant(name, "bspline", grid, np.asarray(arr, dtype=float).ravel().tolist())
        val = f(sym)
        return ca.Function(name, [sym], [val, ca.jacobian(val, sym)])

    fA, fB, fC = spline("A", A), spline("B", B), spline("C", C)
    fdq, fddq = spline("dq", dq), spline("ddq", ddq)
    opti = ca.Opti()
    T = opti.variable()
    S, V, Acc = opti.variable(K + 1), opti.variable(K + 1), opti.variable(K + 1)
    Jk = opti.variable(K)
    h = T / K
    opti.subject_to(S[1:] == S[:-1] + V[:-1] * h + Acc[:-1] * h**2 / 2 + Jk * h**3 / 6)
    opti.subject_to(V[1:] == V[:-1] + Acc[:-1] * h + Jk * h**2 / 2)
    opti.subject_to(Acc[1:] == Acc[:-1] + Jk * h)
    for var, a, b in ((S, 0.0, 1.0), (V, 0.0, 0.0), (Acc, 0.0, 0.0)):
        opti.subject_to(var[0] == a)
        opti.subject_to(var[K] == b)
    opti.subject_to(opti.bounded(0, S, 1))
    opti.subject_to(V >= 0)
    opti.subject_to(T >= 1e-3)
    U, J = np.asarray(U, dtype=float), np.asarray(J, dtype=float)
    R = None if R is None else np.asarray(R, dtype=float)
    for i in range(K + 1):
        si, vi, ai = S[i], V[i], Acc[i]
        a_, da = fA(si)
        b_, db = fB(si)
        c_, dc = fC(si)
        opti.subject_to(opti.bounded(-U, a_ * ai + b_ * vi**2 + c_, U))
        q1, _ = fdq(si)
        q2, q3 = fddq(si)
        for j in {max(i - 1, 0), min(i, K - 1)}:
            jerk = q1 * Jk[j] + 3 * q2 * vi * ai + q3 * vi**3
            opti.subject_to(opti.bounded(-J, jerk, J))
            if R is not None:
                rate = da * vi * ai + a_ * Jk[j] + db * vi**3 + 2 * b_ * vi * ai + dc * vi
                opti.subject_to(opti.bounded(-R, rate, R))
    t0, s0, v0, a0 = (np.asarray(g, dtype=float) for g in guess)
    tg = np.linspace(0.0, t0[-1], K + 1)
    opti.set_initial(T, t0[-1])
    opti.set_initial(S, np.interp(tg, t0, s0))
    opti.set_initial(V, np.interp(tg, t0, v0))
    opti.set_initial(Acc, np.interp(tg, t0, a0))
    opti.set_initial(Jk, np.diff(np.interp(tg, t0, a0)) / (t0[-1] / K))
    opti.minimize(T)
    ipopt = {"print_level": 0, "max_iter": 3000, "tol": 1e-9, "sb": "yes"}
    ipopt["mu_strategy"] = "adaptive"
    opti.solver("ipopt", {"print_time": False}, ipopt)
    sol = opti.solve()
    if full:
        return float(sol.value(T)), sol.value(S), sol.value(V), sol.value(Acc), sol.value(Jk)
    return float(sol.value(T))
