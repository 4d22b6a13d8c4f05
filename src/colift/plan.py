"""From a scenario to a time-optimal plan: the front door of the library."""

from __future__ import annotations

import time
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np

from .constraints import (
    BoxRows,
    eliminate_eta,
    fix_eta,
    rate_box,
    torque_box,
)
from .continuous import ContinuousCheck, check_rows, refine_grid, row_ratios
from .diagnostics import step_warnings
from .errors import EliminationError, InfeasibleProblemError
from .mvc import mvc_of, robot_mvcs
from .problem import Points, Problem, build_problem
from .scenario import MAX_GRID_POINTS, Scenario
from .stages import solver_for
from .strategies import Strategy, get_strategy
from .strategies.base import Distribution, Reference
from .topp import Profile, SwitchingPoint, switching_points, traversal_times

__all__ = [
    "PlanResult",
    "check_holdable",
    "distribution_for",
    "mvc_of",
    "plan",
    "recompute_torques",
    "reference_of",
    "robot_mvcs",
]

#: a joint whose |τ|/U reaches this along the plan is reported as binding
BINDING = 1.0 - 1e-6


@dataclass(frozen=True)
class PlanResult:
    """A plan and everything measured along it.

    Arrays over the grid have ``N`` rows; ``sddot`` has ``N − 1`` (one per interval);
    ``sddot_end`` is the admissible ``s̈`` used for the torques at the last point.
    Per-robot arrays are stacked robot-first: ``torques[i]`` is robot ``i``'s (N, nj)
    (nj = 3 planar, 6 spatial); wrenches are (n, N, w), w = 3 planar, 6 spatial.
    """

    scenario: Scenario
    strategy: str
    status: str
    message: str
    s_fail: float | None
    s: np.ndarray
    sdot: np.ndarray
    sddot: np.ndarray
    sddot_end: float
    t: np.ndarray
    traversal_time: float | None
    mvc_common: np.ndarray
    mvc_robots: dict[str, np.ndarray]
    mvc_capped: np.ndarray
    #: joint angles along the plan, (n, N, 3) [rad]
    q: np.ndarray
    torques: np.ndarray
    wrenches: np.ndarray
    internal: np.ndarray
    eta: np.ndarray
    #: internal wrench at each interval's right end, with that interval's s̈, (n, N − 1, 3)
    internal_end: np.ndarray
    switching: tuple[SwitchingPoint, ...]
    limit_checks: dict[str, dict[str, Any]]
    timings: dict[str, float]
    extras: dict[str, Any] = field(default_factory=dict)
    #: plain-language warnings about a feasible plan (e.g. it nearly stops mid-path)
    warnings: tuple[str, ...] = ()
    #: the continuous-time check (None when it was not run)
    continuous_check: ContinuousCheck | None = None
    #: TOPP-RA controllable sets ``[lo, hi]`` of ``ṡ²`` (N,) each; NaN where lost
    controllable: tuple[np.ndarray, np.ndarray] | None = None
    #: admissible ``s̈`` ``[min, max]`` at the planned ``ṡ`` by the stage rows, (N, 2)
    sddot_range: np.ndarray | None = None
    #: joint velocities ``q̇ = q′ṡ`` [rad/s] and accelerations ``q̈ = q′s̈ + q″ṡ²``
    #: [rad/s²] at the grid points, (n, N, 3); at the last point ``s̈ = sddot_end``;
    #: zeros for an infeasible plan
    qd: np.ndarray | None = None
    qdd: np.ndarray | None = None

    @property
    def ok(self) -> bool:
        return self.status == "ok"

    def torque_use(self) -> np.ndarray:
        """``|τ| / U`` along the plan, (n, N, 3)."""
        U = np.array([r.torque_limits for r in self.scenario.robots])
        return np.abs(self.torques) / U[:, None, :]

    def rate_use(self) -> tuple[np.ndarray, np.ndarray]:
        """``|q̇| / v`` and ``|q̈| / a`` along the plan, (n, N, 3) each; 0 where unlimited."""
        out = []
        for arr, key in ((self.qd, "velocity_limits"), (self.qdd, "acceleration_limits")):
            lim = np.array(
                [
                    getattr(r, key) or (np.inf,) * n
                    for r, n in zip(self.scenario.robots, self.scenario.index.dofs, strict=True)
                ]
            )
            out.append(
                np.zeros_like(self.torques) if arr is None else np.abs(arr) / lim[:, None, :]
            )
        return out[0], out[1]

    def binding_joints(self) -> list[str]:
        """Joints that reach their torque limit somewhere on the plan, then those that
        reach a velocity or acceleration limit (``left.joint1 (velocity)``)."""
        if self.traversal_time is None:  # no motion (infeasible)
            return []
        labels = self.scenario.index.labels
        out = []
        for use, tag in zip(
            (self.torque_use(), *self.rate_use()),
            ("", " (velocity)", " (acceleration)"),
            strict=True,
        ):
            peak = np.concatenate(list(use.max(axis=1)))  # flat over joints
            out += [f"{lab}{tag}" for lab, p in zip(labels, peak, strict=True) if p >= BINDING]
        return out


#: an interior ṡ below this fraction of the speeds on both sides of it is reported as
#: "nearly stops"
CRAWL = 1e-3


#: a profile that never exceeds this ṡ [1/s] crawls along the whole path (T > 10⁴ s)
CRAWL_PEAK = 1e-4


def _crawl_warning(s: np.ndarray, x: np.ndarray) -> tuple[str, ...]:
    """A warning for a feasible profile that (almost) comes to rest inside the path.

    A near-stop is a deep valley: an interior ``ṡ`` below ``CRAWL`` times the peak
    ``ṡ`` reached before it *and* the peak reached after it. The approach to a
    boundary at rest is no valley (``ṡ`` only rises away from it), so the first grid
    point after the start, slow on a fine grid (``ṡ ≈ √(2 s̈ Δs)``), is not reported.
    A profile whose peak ``ṡ`` is below ``CRAWL_PEAK`` (more than hours for the path)
    has no valley to speak of and is reported as a whole.
    """
    sd = np.sqrt(np.maximum(x, 0.0))
    if sd.size < 3 or sd.max() <= 0:
        return ()
    if sd.max() < CRAWL_PEAK:
        return (
            f"the profile nearly stops everywhere (ṡ ≤ {sd.max():.3g} 1/s along the whole "
            "path), which makes the motion very slow",
        )
    before = np.maximum.accumulate(sd)[:-2]  # peak over sd[:i], i = 1 … N−2
    after = np.maximum.accumulate(sd[::-1])[::-1][2:]  # peak over sd[i+1:]
    inner = sd[1:-1]
    valley = inner < CRAWL * np.minimum(before, after)
    if not np.any(valley):
        return ()
    i = 1 + int(np.argmin(np.where(valley, inner, np.inf)))
    return (
        f"the profile nearly stops at s={s[i]:.4g} (ṡ = {sd[i]:.3g} 1/s, peak "
        f"{sd.max():.3g} 1/s), which makes the motion very slow",
    )


def check_holdable(pb: Problem, box: BoxRows) -> None:
    """Raise if no load distribution at all holds the panel at rest somewhere.

    Static holding is ``|G + Jᵀ(W⁺C₀ + Bη)| ≤ U`` for some ``η``; with ``η`` eliminated
    this is ``g0 ≤ 0`` of the projected rows at ``(s̈, ṡ²) = (0, 0)``.
    """
    tol = 1e-9 * float(np.max(pb.limits))
    if np.all(fix_eta(box, None).g0 <= tol):
        return  # the pseudo-inverse split already holds it everywhere
    try:
        viol = eliminate_eta(box).g0.max(axis=1)
        bad = np.flatnonzero(viol > tol)
    except EliminationError:
        # η-coefficients of rank below k somewhere: one feasibility LP in η per point
        # where the pseudo-inverse split fails (the only candidates)
        bad = _not_holdable_by_lp(box, tol)
    if bad.size:
        i = int(bad[0])
        raise InfeasibleProblemError(
            f"scenario: the robots cannot hold the panel at rest at s={pb.s[i]:.6g} with any "
            "load distribution (gravity torques exceed torque_limits)"
        )


def _not_holdable_by_lp(box: BoxRows, tol: float) -> np.ndarray:
    """The points where no ``η`` satisfies every row at rest, ``lo ≤ C + Dη ≤ hi`` at
    ``(s̈, ṡ²) = (0, 0)``, by HiGHS; only points where ``η = 0`` fails are tried."""
    from scipy.optimize import linprog

    N = box.D.shape[0]
    zero = np.zeros(N)
    y0 = box.value(zero, zero, None)
    lo, hi = box.bounds(zero)
    cand = np.flatnonzero(np.any((y0 < lo - tol) | (y0 > hi + tol), axis=1))
    bad = []
    for i in cand.tolist():
        D = box.D[i]
        fin_hi, fin_lo = np.isfinite(hi[i]), np.isfinite(lo[i])
        A_ub = np.vstack([D[fin_hi], -D[fin_lo]])
        b_ub = np.concatenate([hi[i][fin_hi] - y0[i][fin_hi], y0[i][fin_lo] - lo[i][fin_lo]])
        res = linprog(np.zeros(D.shape[1]), A_ub=A_ub, b_ub=b_ub + tol, bounds=(None, None))
        if res.status == 2:  # infeasible
            bad.append(i)
    return np.array(bad, dtype=int)


def recompute_torques(
    pb: Problem, u: np.ndarray, x: np.ndarray, eta: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Joint torques at the grid points from eq. (21), and the grasp wrenches.

    ``τ = a s̈ + b ṡ² + c + r ṡ + d η`` (the rows the planner used), ``F = W⁺F₀ + Bη``.
    The continuous-time check evaluates the torques between the nodes by fresh inverse
    dynamics instead (:func:`colift.continuous.motion_at`), so a mistake in these
    coefficients cannot hide there. Returns ``(torques (N, nq) flat over joints
    (``pb.index``), F (N, w·n))``.
    """
    sd = np.sqrt(np.maximum(x, 0.0))
    F0 = pb.wrench.at(u, x)
    F = np.einsum("nij,nj->ni", pb.grasp.Wpinv, F0) + np.einsum("nij,nj->ni", pb.grasp.B, eta)
    tau = pb.a * u[:, None] + pb.b * x[:, None] + pb.c + pb.r * sd[:, None]
    tau += np.einsum("njk,nk->nj", pb.d, eta)
    return tau, F


def _limit_checks(
    pb: Problem, F: np.ndarray, F_int: np.ndarray, enforced: bool
) -> dict[str, dict[str, Any]]:
    lim = pb.scenario.limits
    out: dict[str, dict[str, Any]] = {}
    fc, mc = pb.index.force_components, pb.index.moment_components
    spec = [
        ("internal_force", F_int, fc),
        ("internal_moment", F_int, mc),
        ("grasp_force", F, fc),
        ("grasp_moment", F, mc),
    ]
    ix = pb.index
    for name, arr, comps in spec:
        v = getattr(lim, name)
        a = arr.reshape(arr.shape[0], ix.n, ix.w)[:, :, list(comps)]
        peak = float(np.max(np.abs(a))) if a.size else 0.0
        ok = bool(peak <= v * (1 + 1e-6) + 1e-9)
        out[name] = {
            "limit": v if np.isfinite(v) else None,
            "peak": peak,
            "enforced": enforced and bool(np.isfinite(v)),
            "satisfied": ok,
        }
    return out


def reference_of(res: PlanResult) -> Reference:
    """What a strategy that needs the ``none`` plan is given of it."""
    return Reference(
        mvc_common=res.mvc_common,
        mvc_robots=res.mvc_robots,
        traversal_time=res.traversal_time,
    )


def distribution_for(strat: Strategy, pb: Problem) -> Distribution:
    """``strat``'s decision on ``pb``; the ``none`` plan is made first if it needs one."""
    ref = None
    if strat.needs_reference:
        ref = reference_of(_plan_once(pb.scenario, get_strategy("none"), pb)[0])
    return strat.distribute(pb, ref)


def _plan_once(
    sc: Scenario, strat: Strategy, pb: Problem, tighten: np.ndarray | None = None
) -> tuple[PlanResult, dict[str, Any]]:
    """One plan on the grid of ``pb``, with no continuous-time check.

    ``tighten`` (N,) scales every limit per grid point for the planning rows
    (refinement by tightening); the check always uses the true limits. Returns the
    result and what the check needs: ``x`` (N,), ``F_int`` (N, w·n), ``F_int_end``
    (N − 1, w·n).
    """
    t_start = time.perf_counter()
    timings = dict(pb.timings)
    cap = sc.planner.mvc_cap

    t0 = time.perf_counter()
    true = pb if pb.row_scale is None else replace(pb, row_scale=None)
    check_holdable(true, torque_box(true))  # with the true limits, also when tightened
    if tighten is not None:
        pb = replace(pb, row_scale=tighten)
    box = torque_box(pb)
    dist = distribution_for(strat, pb)
    extras = dict(dist.extras)
    timings["strategy"] = time.perf_counter() - t0

    t0 = time.perf_counter()
    # the stage LPs through one StageSolver (colift.stages): eliminated or LP rows
    method = sc.planner.optimal_method
    rates = rate_box(pb)  # joint velocity/acceleration rows (η-free), or None
    disc = sc.planner.discretization
    stages, info = solver_for(dist, box, method, rates=rates, discretization=disc, grid=pb.s)
    if pb.has_friction:
        # conservative friction: linearise on [0, X] with X = frictionless MVC²
        _, xmax0 = stages.interval(cap * cap)
        X = np.minimum(xmax0, cap * cap)
        box = torque_box(pb, np.maximum(X, 1e-12))
        stages, info = solver_for(
            dist, box, method, x_max=X, rates=rates, discretization=disc, grid=pb.s
        )
    extras |= info
    interval = stages.interval(cap * cap)
    timings["mvc"] = time.perf_counter() - t0

    t0 = time.perf_counter()
    prof: Profile = stages.reachability(
        pb.s,
        x_start=sc.planner.start_speed**2,
        x_end=sc.planner.end_speed**2,
        x_cap=cap * cap,
        interval=interval,
    )
    timings["topp"] = time.perf_counter() - t0

    t0 = time.perf_counter()
    mvc_common = np.sqrt(np.clip(prof.xmax, 0.0, None))
    mvc_common = np.where(prof.xmin > prof.xmax, 0.0, mvc_common)
    N = pb.N
    ix = pb.index
    k = pb.d.shape[-1]
    if prof.status == "ok":
        u_full = np.append(prof.u, stages.last_u(float(prof.x[-1]), float(prof.u[-1])))
        eta, info = dist.eta(box, u_full, prof.x)
        extras |= info
        torques, F = recompute_torques(pb, u_full, prof.x, eta)
        F_int = np.einsum("nij,nj->ni", pb.grasp.B, eta)
        eta_end, info = dist.eta_end(box, prof.u, prof.x)
        extras |= info
        F_int_end = np.einsum("nij,nj->ni", pb.grasp.B[1:], eta_end)
        t = traversal_times(pb.s, prof.x)
        T: float | None = float(t[-1])
    else:
        u_full = np.zeros(N)
        eta = np.zeros((N, k))
        torques = np.zeros((N, ix.nq))
        F = np.zeros((N, ix.nw))
        F_int = np.zeros((N, ix.nw))
        F_int_end = np.zeros((N - 1, ix.nw))
        t = np.zeros(N)  # no motion: never NaN (traversal_time is None)
        T = None
    # per-robot MVCs under the internal wrench the plan uses; the common MVC is a
    # feasible speed for each robot's rows only when η is fixed in advance
    eta_r = dist.eta(box, u_full, prof.x)[0] if dist.fixed else eta
    common_r = mvc_common if dist.fixed else None
    mvc_robots = dict(zip(ix.names, robot_mvcs(pb, eta_r, cap, common_r, rates), strict=True))
    checks = _limit_checks(pb, F, F_int, dist.enforces_limits) if prof.status == "ok" else {}
    sd = np.sqrt(np.maximum(prof.x, 0.0))
    if prof.status == "ok":
        qd = [jp.dq * sd[:, None] for jp in pb.joints]
        qdd = [jp.dq * u_full[:, None] + jp.ddq * prof.x[:, None] for jp in pb.joints]
    else:
        qd = qdd = [np.zeros_like(jp.q) for jp in pb.joints]
    res = PlanResult(
        scenario=sc,
        strategy=strat.name,
        status=prof.status,
        message=prof.message,
        warnings=_crawl_warning(pb.s, prof.x) if prof.status == "ok" else (),
        s_fail=prof.s_fail,
        s=pb.s,
        sdot=sd,
        sddot=prof.u.copy(),
        sddot_end=float(u_full[-1]),
        t=t,
        traversal_time=T,
        mvc_common=mvc_common,
        mvc_robots=mvc_robots,
        mvc_capped=prof.capped,
        q=np.stack([jp.q for jp in pb.joints]),
        qd=np.stack(qd),
        qdd=np.stack(qdd),
        torques=ix.robot_major(torques),
        wrenches=ix.wrench_robot_major(F),
        internal=ix.wrench_robot_major(F_int),
        internal_end=ix.wrench_robot_major(F_int_end),
        eta=eta,
        switching=tuple(switching_points(pb.s, prof)),
        limit_checks=checks,
        timings=timings,
        extras=extras,
        controllable=(prof.K_lo, prof.K_hi),
        sddot_range=stages.u_range(prof.x),
    )
    res = replace(res, warnings=res.warnings + step_warnings(res))
    # (the result's own LPs, the s̈ ranges, count: they cost as much as the TOPP at fine
    # grids of the stage LPs)
    timings["evaluate"] = time.perf_counter() - t0
    timings["total"] = time.perf_counter() - t_start
    aux = {"x": prof.x, "F_int": F_int, "F_int_end": F_int_end, "limits": dist.enforces_limits}
    return res, aux


def _verdict_at_nodes(pb: Problem, res: PlanResult, limits: bool, tol: float) -> PlanResult:
    """Without the continuous-time check: ``res`` marked ``limits_exceeded`` if a row
    (joint torque, joint rate, or an enforced ``[limits]`` row) exceeds its limit by
    more than ``tol`` at a grid point, which the stage solvers should never allow (a
    last guard: a stage LP once took a feasible edge for infeasible and left the box
    unchecked there)."""
    rr = row_ratios(pb, res.s, res.torques, res.wrenches, res.internal, res.qd, res.qdd, limits)
    if not rr.ratio.size:
        return res
    k, j = np.unravel_index(int(np.argmax(rr.ratio)), rr.ratio.shape)
    worst = float(rr.ratio[k, j])
    if worst <= 1.0 + tol:
        return res
    return replace(
        res,
        status="limits_exceeded",
        message=(
            f"{rr.labels[j]} reaches {worst:.6g} of its limit at the grid point "
            f"s={res.s[k]:.6g} (check=False: no refinement)"
        ),
    )


#: a refined grid may grow to at most this many times the scenario's grid points
REFINE_GROWTH = 4
#: at most this many parts per offending interval and round
MAX_SPLIT = 16


def plan(
    sc: Scenario,
    strategy: str | Strategy = "none",
    *,
    problem: Problem | None = None,
    check: bool = True,
    refine: bool | None = None,
) -> PlanResult:
    """Plan the time-optimal rest-to-rest motion of ``sc`` with a load-distribution strategy.

    After planning on the grid, every row is checked between grid points too
    (:mod:`colift.continuous`, ``[planner] check_samples``). Where a limit is exceeded
    there by more than ``[planner] tolerance`` and ``refine`` is on (default: the
    scenario's ``[planner] refine``), the offending intervals are halved and the plan is
    made again on the refined grid, for at most ``[planner] max_refinements`` rounds and
    ``REFINE_GROWTH`` times the scenario's grid points (at most ``MAX_GRID_POINTS``).
    ``status`` is ``"ok"`` only if the check passes; ``"limits_exceeded"`` otherwise
    (the message says where and by how much). ``check=False`` skips the check
    (``continuous_check`` is then ``None``) and verifies the rows at the grid points
    only (``limits_exceeded`` where one exceeds its limit by more than the tolerance).

    Never raises for an infeasible profile: the result has ``status="infeasible"``
    and ``s_fail``. Raises :class:`InfeasibleProblemError` when no load distribution
    can hold the panel at rest, and kinematics errors for unreachable poses.
    """
    t_start = time.perf_counter()
    strat = get_strategy(strategy) if isinstance(strategy, str) else strategy
    pb = problem if problem is not None else build_problem(sc)
    res, aux = _plan_once(sc, strat, pb)
    if not check and res.status == "ok":
        return _verdict_at_nodes(pb, res, aux["limits"], sc.planner.tolerance)
    if not check or res.status != "ok":
        return res
    pl = sc.planner
    do_refine = pl.refine if refine is None else refine
    grid0 = pb.N
    rounds = 0
    factor: np.ndarray | None = None
    method = used = pl.refine_method
    t_check = 0.0
    t_refine = 0.0
    cache: dict[bytes, Points] = {}  # the check's sample points, reused while the grid stays
    while True:
        t0 = time.perf_counter()
        worst, every = check_rows(
            pb,
            res.sddot,
            aux["x"],
            res.torques,
            res.wrenches,
            aux["F_int"],
            aux["F_int_end"],
            pl.check_samples,
            pl.tolerance,
            cache,
            aux["limits"],
        )
        t_check += time.perf_counter() - t0
        bad = np.flatnonzero(worst > 1.0 + pl.tolerance)
        # the excess at an interval's end shrinks about in proportion to its length:
        # insertion cuts each offending interval into as many parts as its excess asks for
        parts = np.ceil(1.5 * (worst[bad] - 1.0) / max(pl.tolerance, 1e-6))
        parts = np.clip(parts, 2, MAX_SPLIT).astype(int)
        growth = int(np.sum(parts - 1)) if method == "insert" else 0
        capped = pb.N + growth > min(REFINE_GROWTH * grid0, MAX_GRID_POINTS)
        if bad.size == 0 or not do_refine or rounds >= pl.max_refinements or capped:
            break
        t0 = time.perf_counter()
        if method == "tighten":
            # plan again on the same grid with the limits at both nodes of each offending
            # interval scaled down by the excess measured on it (the left node's rows set
            # the interval's s̈, the right node's its end; tightening only one of them
            # was measured to oscillate on `curve`)
            factor = np.ones(pb.N) if factor is None else factor
            factor[bad] /= worst[bad]
            factor[bad + 1] /= worst[bad]
            pb_new = pb
        else:
            pb_new = build_problem(sc, refine_grid(pb.s, bad, parts), arms=pb.arms)
        res_new, aux_new = _plan_once(sc, strat, pb_new, factor)
        t_refine += time.perf_counter() - t0
        rounds += 1
        if res_new.status != "ok":
            if method == "tighten":
                # tightened limits can leave no feasible profile (e.g. where the panel
                # must be held near a limit at rest): refine the grid from here instead
                method, used, factor = "insert", f"{used}+insert", None
                continue
            return replace(
                res_new,
                message=f"{res_new.message} (after {rounds} refinement(s) of the grid)",
            )
        pb, res, aux = pb_new, res_new, aux_new
    i, j = divmod(int(np.argmax(every.ratio)), every.ratio.shape[1])
    max_ratio = float(every.ratio[i, j])
    chk = ContinuousCheck(
        samples=pl.check_samples,
        tolerance=pl.tolerance,
        max_ratio=max_ratio,
        where_s=float(every.s[i]),
        joint=every.labels[j],
        refinements=rounds,
        grid_initial=grid0,
        grid_final=pb.N,
        passed=bool(max_ratio <= 1.0 + pl.tolerance),
        method=used if do_refine else "none",
    )
    timings = dict(res.timings)
    timings["check"] = t_check
    timings["refine"] = t_refine
    timings["total"] = time.perf_counter() - t_start
    if chk.passed:
        return replace(res, continuous_check=chk, timings=timings)
    if not do_refine:
        why = "refinement is off"
    elif rounds >= pl.max_refinements:
        why = f"the refinement cap was reached ({rounds} round(s), grid {grid0} -> {pb.N})"
    else:
        why = (
            f"refining further would grow the grid beyond {REFINE_GROWTH}x its "
            f"{grid0} points (or {MAX_GRID_POINTS}) after {rounds} round(s)"
        )
    # every.ratio holds the nodes (N rows), then the interval ends (N − 1), then the rest
    if i < pb.N:
        where = "at the grid point"
    elif i < 2 * pb.N - 1:
        where = "at the end of the interval (with its s̈) that ends at"
    else:
        where = "between grid points, at"
    return replace(
        res,
        status="limits_exceeded",
        message=(
            f"{every.labels[j]} needs {max_ratio:.6g} x its limit {where} "
            f"s={every.s[i]:.6g} (tolerance {pl.tolerance:g}); {why}"
        ),
        continuous_check=chk,
        timings=timings,
    )
