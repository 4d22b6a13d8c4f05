"""From a scenario to a time-optimal plan: the front door of the library."""

from __future__ import annotations

import logging
import time
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np

from ..problem.boxes import rate_box, torque_box
from ..problem.mvc import robot_mvcs
from ..problem.points import Points
from ..problem.problem import Problem, build_problem
from ..problem.torques import recompute_torques
from ..scenario import MAX_GRID_POINTS, Scenario
from ..strategies import Strategy, get_strategy
from ..strategies.base import Distribution, Reference
from ..topp.profile import Profile, switching_points, traversal_times
from ..topp.rows import BoxRows
from ..topp.stages import StageSolver, solver_for
from .clearance import with_clearance
from .continuous import ContinuousCheck, refine_grid
from .diagnostics import _crawl_warning, limit_checks, step_warnings
from .holdable import check_holdable
from .resources import check_memory
from .result import PlanResult
from .robust import check_payloads, node_ratios, with_peaks
from .smooth import needs_smooth, plan_smooth, refuse_smooth

__all__ = [
    "distribution_for",
    "plan",
    "reference_of",
]

log = logging.getLogger(__name__)


def _label(sc: Scenario, strat: Strategy) -> str:
    """How the progress log names a plan: ``paper none``."""
    return f"{sc.name} {strat.name}"


def reference_of(res: PlanResult) -> Reference:
    """What a strategy that needs the ``none`` plan is given of it."""
    return Reference(
        mvc_common=res.mvc_common,
        mvc_robots=res.mvc_robots,
        traversal_time=res.traversal_time,
    )


def distribution_for(strat: Strategy, pb: Problem) -> Distribution:
    """``strat``'s decision on ``pb``; the ``none`` plan (of the nominal panel, where
    ``pb`` holds a payload set) is made first if it needs one."""
    ref = None
    if strat.needs_reference:
        nominal = pb.payload_problems()[0]
        ref = reference_of(_plan_once(pb.scenario, get_strategy("none"), nominal)[0])
    return strat.distribute(pb, ref)


@dataclass(frozen=True)
class _Motion:
    """What a profile means for the robots: ``s̈`` at every node (N,), the internal
    wrench's coordinates (N, k), torques (N, nq), grasp wrenches ``F`` and internal
    wrenches (N, w·n) at the nodes and at each interval's end (N − 1, w·n), the times
    (N,) and ``T`` (``None`` without a feasible profile)."""

    u_full: np.ndarray
    eta: np.ndarray
    torques: np.ndarray
    F: np.ndarray
    F_int: np.ndarray
    F_int_end: np.ndarray
    t: np.ndarray
    T: float | None


def _distribution(
    sc: Scenario,
    strat: Strategy,
    pb: Problem,
    tighten: np.ndarray | None,
    prior: BoxRows | None = None,
) -> tuple[Problem, BoxRows, Distribution]:
    """Holdability at rest (with the true limits, also when tightened; not again where
    ``prior``, the torque rows of an earlier plan of the same problem, is given: that
    plan checked it, and its rows that the limits do not change are taken over), the
    tightened problem, its torque rows and the strategy's decision."""
    box = None
    if prior is None:
        true = pb if pb.row_scale is None else replace(pb, row_scale=None)
        box = torque_box(true)
        check_holdable(true, box)
        box = box if true is pb else None
    if tighten is not None:
        pb, box = replace(pb, row_scale=tighten), None
    box = torque_box(pb, like=prior) if box is None else box
    return pb, box, distribution_for(strat, pb)


def _stage_solver(
    sc: Scenario, pb: Problem, dist: Distribution, box: BoxRows, warm: Any = None
) -> tuple[StageSolver, BoxRows, BoxRows | None, dict[str, Any]]:
    """The stage LPs through one :class:`~colift.topp.stages.StageSolver` (eliminated or
    LP rows), with viscous friction linearised conservatively on ``[0, X]``, ``X`` the
    frictionless MVC². Returns the solver, the torque rows it uses, the rate rows and
    what it reports. ``warm``: the solver of a plan of the same rows with other limits
    (the refinement by tightening), whose cutting planes a solver of cuts starts from."""
    cap = sc.planner.mvc_cap
    method = sc.planner.optimal_method
    rates = rate_box(pb)  # joint velocity/acceleration rows (η-free), or None
    disc = sc.planner.discretization
    stages, info = solver_for(dist, box, method, rates=rates, discretization=disc, grid=pb.s)
    if pb.has_friction:
        _, xmax0 = stages.interval(cap * cap)
        X = np.minimum(xmax0, cap * cap)
        box = torque_box(pb, np.maximum(X, 1e-12))
        stages, info = solver_for(
            dist, box, method, x_max=X, rates=rates, discretization=disc, grid=pb.s
        )
    if warm is not None and hasattr(stages, "warm") and type(warm) is type(stages):
        stages.warm(warm)
    return stages, box, rates, info


def _motion(
    pb: Problem,
    dist: Distribution,
    box: BoxRows,
    stages: StageSolver,
    prof: Profile,
    extras: dict[str, Any],
) -> _Motion:
    """The motion of a profile: the strategy's ``η`` at the nodes and interval ends,
    torques from the rows of eq. (21); zeros (and ``T = None``) without a profile."""
    N, ix, k = pb.N, pb.index, pb.d.shape[-1]
    if prof.status != "ok":
        zw = np.zeros((N, ix.nw))
        return _Motion(
            np.zeros(N),
            np.zeros((N, k)),
            np.zeros((N, ix.nq)),
            zw,
            zw.copy(),
            np.zeros((N - 1, ix.nw)),
            np.zeros(N),
            None,  # no motion: t never NaN
        )
    u_full = np.append(prof.u, stages.last_u(float(prof.x[-1]), float(prof.u[-1])))
    eta, info = dist.eta(box, u_full, prof.x)
    extras |= info
    torques, F = recompute_torques(pb, u_full, prof.x, eta)
    F_int = np.einsum("nij,nj->ni", pb.grasp.B, eta)
    eta_end, info = dist.eta_end(box, prof.u, prof.x)
    extras |= info
    F_int_end = np.einsum("nij,nj->ni", pb.grasp.B[1:], eta_end)
    t = traversal_times(pb.s, prof.x)
    return _Motion(u_full, eta, torques, F, F_int, F_int_end, t, float(t[-1]))


def _joint_rates(
    pb: Problem, prof: Profile, sd: np.ndarray, u_full: np.ndarray
) -> tuple[list[np.ndarray], list[np.ndarray]]:
    """Each robot's ``q̇ = q′ṡ`` and ``q̈ = q′s̈ + q″ṡ²`` (eqs. 9–12) at the nodes."""
    if prof.status != "ok":
        zero = [np.zeros_like(jp.q) for jp in pb.joints]
        return zero, zero
    qd = [jp.dq * sd[:, None] for jp in pb.joints]
    qdd = [jp.dq * u_full[:, None] + jp.ddq * prof.x[:, None] for jp in pb.joints]
    return qd, qdd


def _result(
    sc: Scenario,
    strat: Strategy,
    pb: Problem,
    dist: Distribution,
    box: BoxRows,
    stages: StageSolver,
    rates: BoxRows | None,
    prof: Profile,
    mo: _Motion,
    timings: dict[str, float],
    extras: dict[str, Any],
) -> PlanResult:
    """The :class:`PlanResult` of one plan on the grid of ``pb``."""
    cap = sc.planner.mvc_cap
    ix = pb.index
    mvc_common = np.sqrt(np.clip(prof.xmax, 0.0, None))
    mvc_common = np.where(prof.xmin > prof.xmax, 0.0, mvc_common)
    # per-robot MVCs under the internal wrench the plan uses; the common MVC is a
    # feasible speed for each robot's rows only when η is fixed in advance
    eta_r = dist.eta(box, mo.u_full, prof.x)[0] if dist.fixed else mo.eta
    common_r = mvc_common if dist.fixed else None
    own = None if pb.has_friction else box  # (then the stage rows are pb's torque rows)
    mvc_robots = dict(zip(ix.names, robot_mvcs(pb, eta_r, cap, common_r, rates, own), strict=True))
    ok = prof.status == "ok"
    checks = limit_checks(pb, mo.F, mo.F_int, dist.enforces_limits) if ok else {}
    sd = np.sqrt(np.maximum(prof.x, 0.0))
    qd, qdd = _joint_rates(pb, prof, sd, mo.u_full)
    res = PlanResult(
        scenario=sc,
        strategy=strat.name,
        status=prof.status,
        message=prof.message,
        warnings=_crawl_warning(pb.s, prof.x) if ok else (),
        s_fail=prof.s_fail,
        s=pb.s,
        sdot=sd,
        sddot=prof.u.copy(),
        sddot_end=float(mo.u_full[-1]),
        t=mo.t,
        traversal_time=mo.T,
        mvc_common=mvc_common,
        mvc_robots=mvc_robots,
        mvc_capped=prof.capped,
        q=np.stack([jp.q for jp in pb.joints]),
        qd=np.stack(qd),
        qdd=np.stack(qdd),
        torques=ix.robot_major(mo.torques),
        wrenches=ix.wrench_robot_major(mo.F),
        internal=ix.wrench_robot_major(mo.F_int),
        internal_end=ix.wrench_robot_major(mo.F_int_end),
        eta=mo.eta,
        switching=tuple(switching_points(pb.s, prof)),
        limit_checks=checks,
        timings=timings,
        extras=extras,
        controllable=(prof.K_lo, prof.K_hi),
        sddot_range=stages.u_range(prof.x),
    )
    extras, notes = _fallback_notes(stages, extras)
    return replace(res, extras=extras, warnings=res.warnings + notes + step_warnings(res))


def _fallback_notes(
    stages: StageSolver, extras: dict[str, Any]
) -> tuple[dict[str, Any], tuple[str, ...]]:
    """What the cut solver reports: ``cut_fallbacks``, the questions its fallback (the
    stage LPs, collocation only) answered; where any was under interpolation, the plan's
    ``discretization`` is ``collocation`` (what then holds of every stage: its rows at
    the grid points; the check covers the rest) and it says so in a warning."""
    if getattr(stages, "name", None) != "cuts":
        return extras, ()
    n = int(getattr(stages, "fallbacks", 0))
    extras = extras | {"cut_fallbacks": n}
    if not n or extras.get("discretization") != "interpolation":
        return extras, ()
    note = (
        f"the cutting planes did not settle {n} question(s) of the stages: the stage LPs "
        "answered them, with collocation (every row at the grid points only)"
    )
    return extras | {"discretization": "collocation"}, (note,)


def _plan_once(
    sc: Scenario,
    strat: Strategy,
    pb: Problem,
    tighten: np.ndarray | None = None,
    warm: Any = None,
    prior: BoxRows | None = None,
) -> tuple[PlanResult, dict[str, Any]]:
    """One plan on the grid of ``pb``, with no continuous-time check.

    ``tighten`` (N,) scales every limit per grid point for the planning rows
    (refinement by tightening); the check always uses the true limits. Returns the
    result and what the check needs: ``x`` (N,), ``F_int`` (N, w·n), ``F_int_end``
    (N − 1, w·n); and the stage solver (``warm`` for a replan of the same grid).
    ``prior``: the torque rows (``torque_rows`` of that plan's ``aux``) of an earlier
    plan of ``pb`` (it found ``pb`` holdable at rest).
    """
    t_start = time.perf_counter()
    timings = dict(pb.timings)
    cap = sc.planner.mvc_cap
    t0 = time.perf_counter()
    pb, box, dist = _distribution(sc, strat, pb, tighten, prior)
    rows = box
    extras = dict(dist.extras)
    timings["strategy"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    stages, box, rates, info = _stage_solver(sc, pb, dist, box, warm)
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
    mo = _motion(pb, dist, box, stages, prof, extras)
    res = _result(sc, strat, pb, dist, box, stages, rates, prof, mo, timings, extras)
    # (the result's own LPs, the s̈ ranges, count: they cost as much as the TOPP at fine
    # grids of the stage LPs)
    timings["evaluate"] = time.perf_counter() - t0
    timings["total"] = time.perf_counter() - t_start
    log.info(
        "%s: %d points: strategy %.2f s, MVC %.2f s, TOPP-RA %.2f s, evaluation %.2f s: %s",
        _label(sc, strat),
        pb.N,
        timings["strategy"],
        timings["mvc"],
        timings["topp"],
        timings["evaluate"],
        prof.status,
    )
    aux = {
        "x": prof.x,
        "F_int": mo.F_int,
        "F_int_end": mo.F_int_end,
        "limits": dist.enforces_limits,
        "stages": stages,
        "torque_rows": rows,
    }
    return res, aux


def _verdict_at_nodes(pb: Problem, res: PlanResult, limits: bool, tol: float) -> PlanResult:
    """Without the continuous-time check: ``res`` marked ``limits_exceeded`` if a row
    (joint torque, joint rate, or an enforced ``[limits]`` row) exceeds its limit by
    more than ``tol`` at a grid point, which the stage solvers should never allow (a
    last guard: a stage LP once took a feasible edge for infeasible and left the box
    unchecked there)."""
    rr = max(node_ratios(pb, res, limits), key=lambda r: float(r.ratio.max(initial=0.0)))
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


@dataclass
class _Refinement:
    """The state of the check-and-refine loop of :func:`plan`."""

    pb: Problem
    res: PlanResult
    aux: dict[str, Any]
    method: str  # the refinement in use ("tighten" or "insert")
    used: str  # what the result reports ("tighten", "insert", "tighten+insert")
    factor: np.ndarray | None = None  # tightening per node
    rounds: int = 0
    t_check: float = 0.0
    t_refine: float = 0.0
    every: list[Any] | None = None  # each payload's rows at the last check
    #: the check's sample points, reused while the grid stays (and by the clearance)
    cache: dict[bytes, Points] = field(default_factory=dict)


def _check(st: _Refinement, cache: dict[bytes, Points], label: str) -> tuple[np.ndarray, Any]:
    """The continuous-time check of the current plan for every payload it holds: the
    worst ratio per interval (N − 1,) and every row's ratio at every sample (of the
    payload that comes nearest a limit)."""
    pl = st.pb.scenario.planner
    t0 = time.perf_counter()
    worst, top, st.every = check_payloads(
        st.pb, st.res, st.aux, pl.check_samples, pl.tolerance, cache
    )
    st.t_check += time.perf_counter() - t0
    log.info(
        "%s: continuous-time check of %d intervals: worst %.6g of a limit, %.2f s",
        label,
        st.pb.N - 1,
        float(worst.max(initial=0.0)),
        time.perf_counter() - t0,
    )
    return worst, top


def _parts(worst: np.ndarray, tol: float) -> np.ndarray:
    """How many parts insertion cuts each offending interval into: the excess at an
    interval's end shrinks about in proportion to its length."""
    parts = np.ceil(1.5 * (worst - 1.0) / max(tol, 1e-6))
    return np.clip(parts, 2, MAX_SPLIT).astype(int)


def _refine_once(
    st: _Refinement,
    sc: Scenario,
    strat: Strategy,
    bad: np.ndarray,
    worst: np.ndarray,
    parts: np.ndarray,
) -> PlanResult | None:
    """One round of refinement; the failed plan if it ends the loop, else ``None``."""
    t0 = time.perf_counter()
    if st.method == "tighten":
        # plan again on the same grid with the limits at both nodes of each offending
        # interval scaled down by the excess measured on it (the left node's rows set
        # the interval's s̈, the right node's its end; tightening only one of them
        # was measured to oscillate on `curve`)
        st.factor = np.ones(st.pb.N) if st.factor is None else st.factor
        st.factor[bad] /= worst[bad]
        st.factor[bad + 1] /= worst[bad]
        pb_new, warm, prior = st.pb, st.aux.get("stages"), st.aux.get("torque_rows")
    else:
        warm, prior = None, None
        pb_new = build_problem(sc, refine_grid(st.pb.s, bad, parts), arms=st.pb.arms)
    log.info(
        "%s: refinement %d (%s) of %d intervals: %d -> %d points",
        _label(sc, strat),
        st.rounds + 1,
        st.method,
        bad.size,
        st.pb.N,
        pb_new.N,
    )
    res_new, aux_new = _plan_once(sc, strat, pb_new, st.factor, warm, prior)
    st.t_refine += time.perf_counter() - t0
    st.rounds += 1
    if res_new.status == "ok":
        st.pb, st.res, st.aux = pb_new, res_new, aux_new
        return None
    if st.method == "tighten":
        # tightened limits can leave no feasible profile (e.g. where the panel must be
        # held near a limit at rest): refine the grid from here instead
        st.method, st.used, st.factor = "insert", f"{st.used}+insert", None
        return None
    return replace(
        res_new,
        message=f"{res_new.message} (after {st.rounds} refinement(s) of the grid)",
    )


def _refine(
    st: _Refinement, sc: Scenario, strat: Strategy, do_refine: bool
) -> tuple[Any, PlanResult | None]:
    """Check, and refine while a limit is exceeded between grid points and refinement
    may go on. Returns the last check's rows and a failed refinement's plan, if any."""
    pl = sc.planner
    grid0 = st.pb.N
    while True:
        worst, every = _check(st, st.cache, _label(sc, strat))
        bad = np.flatnonzero(worst > 1.0 + pl.tolerance)
        parts = _parts(worst[bad], pl.tolerance)
        growth = int(np.sum(parts - 1)) if st.method == "insert" else 0
        capped = st.pb.N + growth > min(REFINE_GROWTH * grid0, MAX_GRID_POINTS)
        if bad.size == 0 or not do_refine or st.rounds >= pl.max_refinements or capped:
            return every, None
        failed = _refine_once(st, sc, strat, bad, worst, parts)
        if failed is not None:
            return every, failed


def _why_not_refined(st: _Refinement, do_refine: bool, grid0: int) -> str:
    pl = st.pb.scenario.planner
    if not do_refine:
        return "refinement is off"
    if st.rounds >= pl.max_refinements:
        return f"the refinement cap was reached ({st.rounds} round(s), grid {grid0} -> {st.pb.N})"
    return (
        f"refining further would grow the grid beyond {REFINE_GROWTH}x its "
        f"{grid0} points (or {MAX_GRID_POINTS}) after {st.rounds} round(s)"
    )


def _verdict(
    st: _Refinement, every: Any, do_refine: bool, grid0: int, t_start: float
) -> PlanResult:
    """The checked plan: ``ok`` with its :class:`ContinuousCheck`, or
    ``limits_exceeded`` saying where, by how much and why refinement stopped."""
    pl = st.pb.scenario.planner
    method = st.used if do_refine else "none"
    chk, i, j = ContinuousCheck.of(every, pl, st.rounds, (grid0, st.pb.N), method)
    max_ratio = chk.max_ratio
    timings = dict(st.res.timings)
    timings["check"] = st.t_check
    timings["refine"] = st.t_refine
    timings["total"] = time.perf_counter() - t_start
    if chk.passed and pl.check_samples == 0:
        return replace(
            st.res,
            status="unchecked",
            message="not checked inside the grid intervals (planner.check_samples = 0)",
            continuous_check=chk,
            timings=timings,
        )
    if chk.passed:
        return replace(st.res, continuous_check=chk, timings=timings)
    why = _why_not_refined(st, do_refine, grid0)
    # every.ratio holds the nodes (N rows), then the interval ends (N − 1), then the rest
    if i < st.pb.N:
        where = "at the grid point"
    elif i < 2 * st.pb.N - 1:
        where = "at the end of the interval (with its s̈) that ends at"
    else:
        where = "between grid points, at"
    return replace(
        st.res,
        status="limits_exceeded",
        message=(
            f"{every.labels[j]} needs {max_ratio:.6g} x its limit {where} "
            f"s={every.s[i]:.6g} (tolerance {pl.tolerance:g}); {why}"
        ),
        continuous_check=chk,
        timings=timings,
    )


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
    (:mod:`colift.planning.continuous`, ``[planner] check_samples``). Where a limit is
    exceeded there by more than ``[planner] tolerance`` and ``refine`` is on (default:
    the scenario's ``[planner] refine``), the offending intervals are halved and the plan
    is made again on the refined grid, for at most ``[planner] max_refinements`` rounds
    and ``REFINE_GROWTH`` times the scenario's grid points (at most ``MAX_GRID_POINTS``).
    ``status`` is ``"ok"`` only if the check passes; ``"limits_exceeded"`` otherwise
    (the message says where and by how much). ``check=False`` skips the check
    (``continuous_check`` is then ``None``) and verifies the rows at the grid points
    only (``limits_exceeded`` where one exceeds its limit by more than the tolerance).

    Never raises for an infeasible profile: the result has ``status="infeasible"``
    and ``s_fail``. Raises :class:`InfeasibleProblemError` when no load distribution
    can hold the panel at rest, kinematics errors for unreachable poses, and (before
    any work, without ``problem``) :class:`ScenarioError` for a grid whose plan would
    exceed the memory budget (:mod:`colift.planning.resources`).
    """
    t_start = time.perf_counter()
    strat = get_strategy(strategy) if isinstance(strategy, str) else strategy
    if sc.planner.collision_check:
        sc.kind.collision_world(sc)  # unreadable collision geometry: refused before any work
    pb = problem if problem is not None else _problem(sc, strat)
    smooth = needs_smooth(sc)
    if smooth:
        refuse_smooth(strat, pb)
    res, aux = _plan_once(sc, strat, pb)
    st = None
    if smooth:
        do_refine = sc.planner.refine if refine is None else refine
        res = plan_smooth(sc, strat, pb, res, aux["x"], check, do_refine)
    elif not check and res.status == "ok":
        res = with_peaks(pb, _verdict_at_nodes(pb, res, aux["limits"], sc.planner.tolerance), None)
    elif check and res.status == "ok":
        do_refine = sc.planner.refine if refine is None else refine
        st = _Refinement(pb, res, aux, sc.planner.refine_method, sc.planner.refine_method)
        every, failed = _refine(st, sc, strat, do_refine)
        res = failed or with_peaks(st.pb, _verdict(st, every, do_refine, pb.N, t_start), st.every)
    if sc.planner.collision_check and res.traversal_time is not None:
        res = with_clearance(res, st.pb if st else pb, st.cache if st else {}, check)
    T = "-" if res.traversal_time is None else f"{res.traversal_time:.6g} s"
    log.info(
        "%s: %s, T = %s, %.2f s in all",
        _label(sc, strat),
        res.status,
        T,
        time.perf_counter() - t_start,
    )
    return res


def _problem(sc: Scenario, strat: Strategy) -> Problem:
    """:func:`build_problem` on the scenario's grid, logged, once the plan is known to
    fit the memory budget (:func:`~colift.planning.resources.check_memory`)."""
    check_memory(sc, [strat.name])
    t0 = time.perf_counter()
    log.info("%s: planning on %d points", _label(sc, strat), sc.grid_points)
    pb = build_problem(sc)
    log.info(
        "%s: kinematics and dynamics on %d points, %.2f s",
        _label(sc, strat),
        pb.N,
        time.perf_counter() - t0,
    )
    return pb
