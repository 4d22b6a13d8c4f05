"""From a scenario to a time-optimal plan: the front door of the library."""

from __future__ import annotations

import time
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np

from .constraints import (
    BoxRows,
    Rows,
    eliminate_eta,
    fix_eta,
    torque_box,
    x_interval,
)
from .continuous import ContinuousCheck, check_rows, refine_grid
from .diagnostics import step_warnings
from .dynamics import inverse_dynamics
from .errors import InfeasibleProblemError
from .problem import Problem, build_problem
from .scenario import MAX_GRID_POINTS, Scenario
from .stages import solver_for
from .strategies import Strategy, get_strategy
from .topp import Profile, SwitchingPoint, switching_points, traversal_times

__all__ = ["PlanResult", "check_holdable", "mvc_of", "plan", "recompute_torques", "robot_mvcs"]

#: a joint whose |τ|/U reaches this along the plan is reported as binding
BINDING = 1.0 - 1e-6


@dataclass(frozen=True)
class PlanResult:
    """A plan and everything measured along it.

    Arrays over the grid have ``N`` rows; ``sddot`` has ``N − 1`` (one per interval);
    ``sddot_end`` is the admissible ``s̈`` used for the torques at the last point.
    Per-robot arrays are stacked robot-first: ``torques[i]`` is robot ``i``'s (N, 3).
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

    @property
    def ok(self) -> bool:
        return self.status == "ok"

    def torque_use(self) -> np.ndarray:
        """``|τ| / U`` along the plan, (n, N, 3)."""
        U = np.array([r.torque_limits for r in self.scenario.robots])
        return np.abs(self.torques) / U[:, None, :]

    def binding_joints(self) -> list[str]:
        """Joints that reach their torque limit somewhere on the plan."""
        if not self.ok:
            return []
        peak = self.torque_use().max(axis=1)
        return [
            f"{r.name}.joint{j + 1}"
            for i, r in enumerate(self.scenario.robots)
            for j in range(3)
            if peak[i, j] >= BINDING
        ]


def mvc_of(rows: Rows, cap: float) -> tuple[np.ndarray, np.ndarray]:
    """MVC ``ṡ_max(s)`` of some rows, capped at ``cap`` [1/s]; and where capped."""
    xmin, xmax = x_interval(rows, cap * cap, lower=False)
    capped = xmax >= cap * cap
    mvc = np.sqrt(np.clip(xmax, 0.0, cap * cap))
    return np.where(xmin > xmax, 0.0, mvc), capped


def robot_mvcs(
    pb: Problem, eta: np.ndarray | None, cap: float, common: np.ndarray | None = None
) -> np.ndarray:
    """Each robot's own MVC under the internal wrench ``B η`` (eq. 24), (n, N) [1/s].

    Only robot ``i``'s joint rows count. With viscous friction they are linearised
    conservatively (:func:`~colift.constraints.torque_box`) at that robot's own
    frictionless MVC², so a robot's curve is not capped by the other robot's. Each
    linearisation is exact only at its own point, so where ``common`` (the planner's
    common MVC, itself a conservative bound that all rows satisfy) is larger, it is
    used: both are speeds at which the robot's true rows are feasible.
    """
    n, N = len(pb.scenario.robots), pb.N
    robots = [slice(3 * i, 3 * i + 3) for i in range(n)]

    def mvcs(per_robot: list[Rows]) -> np.ndarray:
        # one x_interval call for all robots: their rows stacked along the point axis
        stacked = Rows(
            *(
                np.concatenate([getattr(r, f) for r in per_robot], axis=0)
                for f in ("gu", "gx", "g0")
            )
        )
        return mvc_of(stacked, cap)[0].reshape(n, N)

    box0 = torque_box(pb)
    out = mvcs([fix_eta(box0.select(c), eta) for c in robots])
    if pb.has_friction:
        X = np.maximum(out * out, 1e-12)  # (n, N): each robot at its own MVC²
        z = np.zeros((N, 1))
        out = mvcs(
            [
                Rows.stack(
                    fix_eta(torque_box(pb, X[i]).select(c), eta),
                    Rows(gu=z, gx=z + 1.0, g0=-X[i][:, None]),
                )
                for i, c in enumerate(robots)
            ]
        )
        if common is not None:
            out = np.maximum(out, common[None, :])
    return out


#: an interior ṡ below this fraction of the speeds on both sides of it is reported as
#: "nearly stops"
CRAWL = 1e-3


def _crawl_warning(s: np.ndarray, x: np.ndarray) -> tuple[str, ...]:
    """A warning for a feasible profile that (almost) comes to rest inside the path.

    A near-stop is a deep valley: an interior ``ṡ`` below ``CRAWL`` times the peak
    ``ṡ`` reached before it *and* the peak reached after it. The approach to a
    boundary at rest is no valley (``ṡ`` only rises away from it), so the first grid
    point after the start, slow on a fine grid (``ṡ ≈ √(2 s̈ Δs)``), is not reported.
    """
    sd = np.sqrt(np.maximum(x, 0.0))
    if sd.size < 3 or sd.max() <= 0:
        return ()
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
    viol = eliminate_eta(box).g0.max(axis=1)
    bad = np.flatnonzero(viol > tol)
    if bad.size:
        i = int(bad[0])
        raise InfeasibleProblemError(
            f"scenario: the robots cannot hold the panel at rest at s={pb.s[i]:.6g} with any "
            "load distribution (gravity torques exceed torque_limits)"
        )


def recompute_torques(
    pb: Problem, u: np.ndarray, x: np.ndarray, eta: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Joint torques from ``(q, q̇, q̈, F)`` by fresh inverse dynamics, and the wrenches.

    ``q̇ = q′ṡ``, ``q̈ = q′s̈ + q″ṡ²``, ``F = W⁺F₀ + Bη``, ``τ = ID(q, q̇, q̈) + R_visc q̇ + JᵀF``.
    Returns ``(torques (n, N, 3), F (N, 3n))``.
    """
    sd = np.sqrt(np.maximum(x, 0.0))
    F0 = pb.wrench.at(u, x)
    F = np.einsum("nij,nj->ni", pb.grasp.Wpinv, F0) + np.einsum("nij,nj->ni", pb.grasp.B, eta)
    out = []
    for i, (jp, arm) in enumerate(zip(pb.joints, pb.arms, strict=True)):
        qd = jp.dq * sd[:, None]
        qdd = jp.dq * u[:, None] + jp.ddq * x[:, None]
        tau = inverse_dynamics(arm, jp.q, qd, qdd) + arm.friction * qd
        tau += np.einsum("nji,nj->ni", jp.J, F[:, 3 * i : 3 * i + 3])
        out.append(tau)
    return np.stack(out), F


def _limit_checks(
    pb: Problem, F: np.ndarray, F_int: np.ndarray, enforced: bool
) -> dict[str, dict[str, Any]]:
    lim = pb.scenario.limits
    out: dict[str, dict[str, Any]] = {}
    spec = [
        ("internal_force", F_int, (0, 1)),
        ("internal_moment", F_int, (2,)),
        ("grasp_force", F, (0, 1)),
        ("grasp_moment", F, (2,)),
    ]
    n = len(pb.scenario.robots)
    for name, arr, comps in spec:
        v = getattr(lim, name)
        a = arr.reshape(arr.shape[0], n, 3)[:, :, list(comps)]
        peak = float(np.max(np.abs(a))) if a.size else 0.0
        ok = bool(peak <= v * (1 + 1e-6) + 1e-9)
        out[name] = {
            "limit": v if np.isfinite(v) else None,
            "peak": peak,
            "enforced": enforced and bool(np.isfinite(v)),
            "satisfied": ok,
        }
    return out


def _plan_once(
    sc: Scenario, strat: Strategy, pb: Problem, tighten: np.ndarray | None = None
) -> tuple[PlanResult, dict[str, Any]]:
    """One plan on the grid of ``pb``, with no continuous-time check.

    ``tighten`` (N,) scales every limit per grid point for the planning rows
    (refinement by tightening); the check always uses the true limits. Returns the
    result and what the check needs: ``x`` (N,), ``F_int`` (N, 3n), ``F_int_end``
    (N − 1, 3n).
    """
    t_start = time.perf_counter()
    timings = dict(pb.timings)
    cap = sc.planner.mvc_cap

    t0 = time.perf_counter()
    check_holdable(pb, torque_box(pb))  # with the true limits
    if tighten is not None:
        pb = replace(pb, row_scale=tighten)
    box = torque_box(pb)
    strat.prepare(pb)
    timings["strategy"] = time.perf_counter() - t0

    t0 = time.perf_counter()
    # --- issue 10 §3: the stage LPs through one StageSolver (colift.stages) ---------
    method = sc.planner.optimal_method
    stages = solver_for(strat, pb, box, method)
    if pb.has_friction:
        # conservative friction: linearise on [0, X] with X = frictionless MVC²
        _, xmax0 = stages.interval(cap * cap)
        X = np.minimum(xmax0, cap * cap)
        box = torque_box(pb, np.maximum(X, 1e-12))
        stages = solver_for(strat, pb, box, method, x_max=X)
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
    n = len(sc.robots)
    k = pb.d.shape[-1]
    if prof.status == "ok":
        u_full = np.append(prof.u, stages.last_u(float(prof.x[-1]), float(prof.u[-1])))
        eta = strat.internal(pb, box, u_full, prof.x)
        torques, F = recompute_torques(pb, u_full, prof.x, eta)
        F_int = np.einsum("nij,nj->ni", pb.grasp.B, eta)
        eta_end = strat.interval_end_eta(pb, box, prof.u, prof.x)
        F_int_end = np.einsum("nij,nj->ni", pb.grasp.B[1:], eta_end)
        t = traversal_times(pb.s, prof.x)
        T: float | None = float(t[-1])
    else:
        u_full = np.zeros(N)
        eta = np.zeros((N, k))
        torques = np.zeros((n, N, 3))
        F = np.zeros((N, 3 * n))
        F_int = np.zeros((N, 3 * n))
        F_int_end = np.zeros((N - 1, 3 * n))
        t = np.zeros(N)  # no motion: never NaN (traversal_time is None)
        T = None
    # per-robot MVCs under the internal wrench the plan uses; the common MVC is a
    # feasible speed for each robot's rows only when η is fixed in advance
    eta_r = strat.plan_eta(pb)
    common_r = mvc_common if eta_r is not None else None
    mvc_robots = dict(
        zip(
            [rob.name for rob in sc.robots],
            robot_mvcs(pb, eta if eta_r is None else eta_r, cap, common_r),
            strict=True,
        )
    )
    checks = _limit_checks(pb, F, F_int, strat.enforces_limits) if prof.status == "ok" else {}
    timings["evaluate"] = time.perf_counter() - t0
    timings["total"] = time.perf_counter() - t_start
    res = PlanResult(
        scenario=sc,
        strategy=strat.name,
        status=prof.status,
        message=prof.message,
        warnings=_crawl_warning(pb.s, prof.x) if prof.status == "ok" else (),
        s_fail=prof.s_fail,
        s=pb.s,
        sdot=np.sqrt(np.maximum(prof.x, 0.0)),
        sddot=prof.u.copy(),
        sddot_end=float(u_full[-1]),
        t=t,
        traversal_time=T,
        mvc_common=mvc_common,
        mvc_robots=mvc_robots,
        mvc_capped=prof.capped,
        q=np.stack([jp.q for jp in pb.joints]),
        torques=torques,
        wrenches=F.reshape(N, n, 3).transpose(1, 0, 2),
        internal=F_int.reshape(N, n, 3).transpose(1, 0, 2),
        internal_end=F_int_end.reshape(N - 1, n, 3).transpose(1, 0, 2),
        eta=eta,
        switching=tuple(switching_points(pb.s, prof)),
        limit_checks=checks,
        timings=timings,
        extras=strat.extras(),
        controllable=(prof.K_lo, prof.K_hi),
        sddot_range=stages.u_range(prof.x),
    )
    res = replace(res, warnings=res.warnings + step_warnings(res))
    return res, {"x": prof.x, "F_int": F_int, "F_int_end": F_int_end}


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
    (``continuous_check`` is then ``None``).

    Never raises for an infeasible profile: the result has ``status="infeasible"``
    and ``s_fail``. Raises :class:`InfeasibleProblemError` when no load distribution
    can hold the panel at rest, and kinematics errors for unreachable poses.
    """
    t_start = time.perf_counter()
    strat = get_strategy(strategy) if isinstance(strategy, str) else strategy
    pb = problem if problem is not None else build_problem(sc)
    res, aux = _plan_once(sc, strat, pb)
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
    cache: dict[bytes, Problem] = {}  # the check's sample points, reused while the grid stays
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
        )
        t_check += time.perf_counter() - t0
        bad = np.flatnonzero(worst > 1.0 + pl.tolerance)
        if (
            bad.size == 0
            or not do_refine
            or rounds >= pl.max_refinements
            or pb.N + bad.size > min(REFINE_GROWTH * grid0, MAX_GRID_POINTS)
        ):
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
            # the excess at an interval's end shrinks about in proportion to its length:
            # cut each offending interval into as many parts as its excess asks for
            parts = np.ceil(1.5 * (worst[bad] - 1.0) / max(pl.tolerance, 1e-6))
            parts = np.clip(parts, 2, MAX_SPLIT).astype(int)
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
    why = (
        "refinement is off"
        if not do_refine
        else f"the refinement cap was reached ({rounds} round(s), grid {grid0} -> {pb.N})"
    )
    return replace(
        res,
        status="limits_exceeded",
        message=(
            f"between grid points {every.labels[j]} needs {max_ratio:.6g} x its limit at "
            f"s={every.s[i]:.6g} (tolerance {pl.tolerance:g}); {why}"
        ),
        continuous_check=chk,
        timings=timings,
    )
