"""Smooth plans (issue 20): joint jerk and torque-rate limits, ``s̈ = 0`` at both ends.

A scenario with a finite ``jerk_limits`` or ``torque_rate_limits`` entry, or with
``[planner] smooth_ends``, is planned in two steps: the time-optimal plan of the same
strategy (TOPP-RA) is the seed and the upper bound of ``ṡ²``, then the sequential LP
of :mod:`colift.topp.smooth_lp` finds the smooth profile (``η`` a variable with
``optimal``). The continuous-time check of :mod:`colift.planning.continuous_smooth`
judges it; where it finds an excess, the limits of the offending intervals are
tightened by it and the LP solved again (as refinement by tightening does for the
time-optimal plan). ``fuzzy`` does not plan smooth motions (it is refused).
"""

from __future__ import annotations

import time
from dataclasses import replace

import numpy as np

from ..errors import ScenarioError
from ..problem.boxes import rate_box, torque_box
from ..problem.problem import Problem, build_problem
from ..problem.smooth_rows import jerk_family, torque_rate_family
from ..problem.torques import recompute_torques
from ..scenario import Scenario
from ..strategies import Strategy
from ..strategies.base import Distribution
from ..topp.rows import BoxRows
from ..topp.smooth import smooth_at, smooth_times
from ..topp.smooth_lp import SmoothLP, SmoothSolution, solve_smooth
from .continuous import ContinuousCheck
from .continuous_smooth import EDGE, check_smooth, smooth_motion
from .diagnostics import limit_checks
from .result import PlanResult

__all__ = ["COARSE", "COARSE_TRUST", "needs_smooth", "plan_smooth", "refuse_smooth"]

#: grid continuation: a plan of 2·(COARSE − 1) + 1 points or more first solves its
#: sequential LP on about COARSE of its points and starts from that profile (measured on
#: `paper`, smooth `optimal` at 1001 points: 5 LPs at 1001 points, or 5 at 126 and 2 at
#: 1001, to the same T within 3e-9 s; docs/methods.md "Smooth plans")
COARSE = 126
#: the first trust factor of the fine sequential LP from the coarse profile (measured
#: there: 0.03, 0.1 and 0.3 all take 2 LPs; 0.3 leaves room where the fine grid's profile
#: lies above the coarse one's)
COARSE_TRUST = 0.3


def needs_smooth(sc: Scenario) -> bool:
    """Whether ``sc`` asks for a smooth plan (a finite jerk or torque-rate limit, or
    ``[planner] smooth_ends``)."""
    if sc.planner.smooth_ends:
        return True
    for r in sc.robots:
        for key in ("jerk_limits", "torque_rate_limits"):
            lims = getattr(r, key, None)
            if lims is not None and any(np.isfinite(v) for v in lims):
                return True
    return False


def refuse_smooth(strat: Strategy, pb: Problem) -> None:
    """A one-line error where a smooth plan cannot be made: ``fuzzy``, a payload set."""
    if strat.name not in ("none", "optimal"):
        raise ScenarioError(
            "strategy",
            f"{strat.name!r} does not plan smooth motions (jerk_limits, torque_rate_limits, "
            "planner.smooth_ends): use 'none' or 'optimal'",
        )
    if pb.others:
        raise ScenarioError(
            "object.uncertainty",
            "a smooth plan (jerk_limits, torque_rate_limits, planner.smooth_ends) holds the "
            "nominal panel only; remove [object.uncertainty] and [[object.cases]]",
        )


def _lp(
    pb: Problem, dist: Distribution, x_topp: np.ndarray, factor: np.ndarray | None, jerk
) -> SmoothLP:
    """The sequential LP of ``pb`` with the limits scaled by ``factor`` (N,) per node."""
    pbt = pb if factor is None else replace(pb, row_scale=factor)
    box = torque_box(pbt, np.maximum(x_topp, 1e-12)) if pb.has_friction else torque_box(pbt)
    full = dist.full_box(box)
    if factor is not None and dist.limits is not None:  # tighten the [limits] rows too
        lim = dist.limits
        f = factor[:, None]
        full = BoxRows.stack(box, replace(lim, rad0=lim.rad0 * f, rad1=lim.rad1 * f))
    rates = rate_box(pbt)
    if rates is not None:
        full = BoxRows.stack(full, rates)
    eta = dist.eta(box, np.zeros(pb.N), x_topp)[0] if dist.fixed else None
    fams = []
    if jerk is not None:
        fams.append(jerk if factor is None else replace(jerk, lim=jerk.lim * factor[:, None]))
    rate = torque_rate_family(pb, eta, factor)
    if rate is not None:
        fams.append(rate)
    pl = pb.scenario.planner
    return SmoothLP(
        s=pb.s,
        x_start=pl.start_speed**2,
        x_end=pl.end_speed**2,
        smooth_ends=pl.smooth_ends,
        x_topp=x_topp,
        box=full,
        eta=eta,
        families=tuple(fams),
    )


def _coarse_start(
    sc: Scenario, strat: Strategy, pb: Problem, x_topp: np.ndarray
) -> tuple[np.ndarray, SmoothSolution] | None:
    """Grid continuation: the smooth plan of every k-th grid point (``k = ⌊(N − 1) /
    (COARSE − 1)⌋``, the last point kept), its ``ṡ²`` at the fine nodes by the motion's
    own model (quadratic ``ṡ²``, the constant-jerk ends), and that solution; ``None``
    where ``k < 2`` or the coarse sequential LP fails."""
    k = (pb.N - 1) // (COARSE - 1)
    if k < 2:
        return None
    idx = np.unique(np.append(np.arange(0, pb.N, k), pb.N - 1))
    pbc = build_problem(sc, pb.s[idx])
    sol = solve_smooth(
        _lp(pbc, strat.distribute(pbc, None), x_topp[idx], None, jerk_family(pbc))
    )
    if sol.status != "ok":
        return None
    j = np.clip(np.searchsorted(pbc.s, pb.s, side="right") - 1, 0, idx.size - 2)
    f = (pb.s - pbc.s[j]) / np.diff(pbc.s)[j]
    return np.maximum(smooth_at(pbc.s, sol.x, sol.u, j, f)[0], 0.0), sol


def _at_nodes(pb: Problem, x: np.ndarray, u: np.ndarray, F_int: np.ndarray):
    """Joint jerk and torque rate just after each node (just before the last), (N, nq)."""
    N = pb.N
    k = np.append(np.arange(N - 1), N - 2)
    f = np.append(np.full(N - 1, EDGE), 1.0 - EDGE)
    sm = smooth_motion(pb, x, u, F_int, k, f)
    return sm.qddd, sm.tau_dot


def _result(
    pb: Problem, dist: Distribution, seed: PlanResult, sol: SmoothSolution, info: dict
) -> PlanResult:
    """The :class:`PlanResult` of the smooth solution ``sol``."""
    ix = pb.index
    if sol.status != "ok":
        return replace(
            seed,
            status="infeasible",
            message=f"no smooth profile: {sol.message}",
            traversal_time=None,
            extras=seed.extras | {"smooth": info},
        )
    x, u, eta = sol.x, sol.u, sol.eta
    t = smooth_times(pb.s, x, u)
    tau, F = recompute_torques(pb, u, x, eta)
    F_int = np.einsum("nij,nj->ni", pb.grasp.B, eta)
    sd = np.sqrt(np.maximum(x, 0.0))
    qddd, tau_dot = _at_nodes(pb, x, u, F_int)
    return replace(
        seed,
        status="ok",
        message="",
        sdot=sd,
        sddot=np.diff(x) / (2.0 * np.diff(pb.s)),
        sddot_end=float(u[-1]),
        sddot_nodes=u.copy(),
        t=t,
        traversal_time=float(t[-1]),
        torques=ix.robot_major(tau),
        wrenches=ix.wrench_robot_major(F),
        internal=ix.wrench_robot_major(F_int),
        internal_end=ix.wrench_robot_major(F_int[1:]),
        eta=eta,
        switching=(),
        limit_checks=limit_checks(pb, F, F_int, dist.enforces_limits),
        sddot_range=None,
        qd=np.stack([jp.dq * sd[:, None] for jp in pb.joints]),
        qdd=np.stack([jp.dq * u[:, None] + jp.ddq * x[:, None] for jp in pb.joints]),
        qddd=ix.robot_major(qddd),
        tau_dot=ix.robot_major(tau_dot),
        extras=seed.extras | {"smooth": info},
        warnings=(),
    )


def _info(
    sol: SmoothSolution, seed: PlanResult, rounds: int, every: list, coarse: int | None
) -> dict:
    """The plan's ``extras["smooth"]``; ``every`` is each sequential LP's solution (the
    coarse one, the first and those of the tightenings), for the LP solvers' account;
    ``coarse`` the points of the grid continuation's coarse plan (``None``: none)."""
    ipm = [n for s in every for n in s.ipm_iterations]
    fell = sum(s.fallbacks for s in every)
    by = "banded interior point"
    if fell:
        by += f", HiGHS for {fell} of {len(ipm)} LPs"
    if coarse is not None:
        by += f"; from a plan on {coarse} of the points"
    return {
        "method": f"sequential LP ({by}), seeded by TOPP-RA",
        "coarse_points": coarse,
        "iterations": sol.iterations,
        "ipm_iterations": ipm,
        "lp_fallbacks": fell,
        "T_history": list(sol.history),
        "T_time_optimal": seed.traversal_time,
        "tightenings": rounds,
    }


def plan_smooth(
    sc: Scenario,
    strat: Strategy,
    pb: Problem,
    seed: PlanResult,
    x_topp: np.ndarray,
    check: bool,
    do_refine: bool,
) -> PlanResult:
    """The smooth plan of ``sc`` (module docstring) from the time-optimal ``seed`` (its
    ``ṡ²`` ``x_topp`` on the grid of ``pb``)."""
    if seed.status != "ok":
        return replace(seed, message=f"{seed.message} (no time-optimal seed for a smooth plan)")
    t0 = time.perf_counter()
    dist = strat.distribute(pb, None)
    jerk = jerk_family(pb)
    lp0 = _lp(pb, dist, x_topp, None, jerk)
    start = _coarse_start(sc, strat, pb, x_topp)
    sol = solve_smooth(lp0) if start is None else solve_smooth(lp0, None, start[0], COARSE_TRUST)
    solved = [sol] if start is None else [start[1], sol]
    coarse = None if start is None else start[1].x.size
    if start is not None and sol.status != "ok":  # the coarse profile led nowhere
        sol = solve_smooth(lp0)
        solved.append(sol)
    t_lp = time.perf_counter() - t0
    pl = sc.planner
    if sol.status != "ok" or not check:
        res = _result(pb, dist, seed, sol, _info(sol, seed, 0, solved, coarse))
        total = res.timings.get("total", 0.0) + t_lp
        return replace(res, timings=res.timings | {"smooth": t_lp, "total": total})
    factor = np.ones(pb.N)
    rounds = 0
    cache: dict = {}
    t_check = 0.0
    while True:
        t1 = time.perf_counter()
        worst, every = check_smooth(
            pb, sol.x, sol.u, sol.eta, pl.check_samples, dist.enforces_limits, cache
        )
        t_check += time.perf_counter() - t1
        bad = np.flatnonzero(worst > 1.0 + pl.tolerance)
        if not bad.size or not do_refine or rounds >= pl.max_refinements:
            break
        factor[bad] /= worst[bad]
        factor[bad + 1] /= worst[bad]
        t1 = time.perf_counter()
        new = solve_smooth(_lp(pb, dist, x_topp, factor, jerk), sol.warm, sol.x)
        solved.append(new)
        t_lp += time.perf_counter() - t1
        rounds += 1
        if new.status != "ok":
            break
        sol = new
    res = _result(pb, dist, seed, sol, _info(sol, seed, rounds, solved, coarse))
    return _verdict(res, every, rounds, do_refine, pb.N, {"smooth": t_lp, "check": t_check})


def _verdict(res: PlanResult, every, rounds: int, do_refine: bool, N: int, t: dict) -> PlanResult:
    pl = res.scenario.planner
    method = "tighten" if do_refine else "none"
    chk, _, _ = ContinuousCheck.of(every, pl, rounds, (N, N), method)
    worst = chk.max_ratio
    timings = res.timings | t
    timings["total"] = res.timings.get("total", 0.0) + sum(t.values())
    res = replace(res, continuous_check=chk, timings=timings)
    if chk.passed and pl.check_samples == 0:
        return replace(
            res,
            status="unchecked",
            message="not checked inside the grid intervals (planner.check_samples = 0)",
        )
    if chk.passed:
        return res
    why = "refinement is off" if not do_refine else f"after {rounds} tightening(s) of the limits"
    return replace(
        res,
        status="limits_exceeded",
        message=(
            f"{chk.joint} needs {worst:.6g} x its limit at s={chk.where_s:.6g} "
            f"(tolerance {pl.tolerance:g}); {why}"
        ),
    )
