"""From a scenario to a time-optimal plan: the front door of the library."""

from __future__ import annotations

import time
from dataclasses import replace
from typing import Any

import numpy as np

from ..problem.boxes import rate_box, torque_box
from ..problem.mvc import robot_mvcs
from ..problem.points import Points
from ..problem.problem import Problem, build_problem
from ..problem.torques import recompute_torques
from ..scenario.model import MAX_GRID_POINTS, Scenario
from ..strategies import Strategy, get_strategy
from ..strategies.base import Distribution, Reference
from ..topp.profile import Profile, switching_points, traversal_times
from ..topp.stages import solver_for
from .continuous import ContinuousCheck, check_rows, refine_grid, row_ratios
from .diagnostics import _crawl_warning, step_warnings
from .holdable import check_holdable
from .result import PlanResult

__all__ = [
    "distribution_for",
    "plan",
    "reference_of",
]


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
