"""Strategy ``optimal``: the exact time optimum over all load distributions.

Every joint torque, and every ``[limits]`` row, is linear in ``(s̈, ṡ², η)``. So each
TOPP-RA stage stays an LP with ``η`` free. colift solves those LPs exactly by
eliminating ``η`` first (:func:`~colift.topp.eliminate.eliminate_eta`, a zonotope
projection): the projected rows in ``(s̈, ṡ²)`` hold iff some ``η`` satisfies the
original ones. The backward controllable sets, the forward greedy pass and the MVC
are then those of the LPs with ``η`` free, with no approximation.

Along the final profile ``(s̈_i, ṡ²_i)`` is fixed and ``η_i`` is chosen by a second,
tiny QP per point: the smallest internal wrench ``‖Bη‖ = ‖η‖`` among the ``η`` that
satisfy every row. That choice cannot change the traversal time (the profile is
already fixed) and makes ``η(s)`` continuous instead of jumping between LP vertices.
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass
from typing import Any

import daqp
import numpy as np
from scipy.optimize import linprog

from ..errors import EliminationError, StrategyError
from ..problem.boxes import limit_boxes
from ..problem.problem import Problem
from ..topp.eliminate import dedup, eliminate_eta
from ..topp.envelope import CutStages, row_groups, shared_rows
from ..topp.rows import BoxRows, Rows
from ..topp.stage_lp import LpStages
from ..topp.stages import RowsStages, StageSolver, choose_method, with_rates, with_x_max
from .base import Distribution, Reference, Strategy

__all__ = [
    "MAX_ELIMINATED_ROWS",
    "OptimalDistribution",
    "OptimalStrategy",
    "eliminated_row_count",
    "min_norm_eta",
]

log = logging.getLogger(__name__)

#: relative slack on each row while recovering η, absorbing LP round-off
ETA_SLACK = 1e-10
_BIG = 1e30


def full_box(pb: Problem, box: BoxRows) -> BoxRows:
    """Torque rows plus the scenario's finite ``[limits]`` rows."""
    lim = limit_boxes(pb)
    return box if lim is None else BoxRows.stack(box, lim)


#: :func:`min_norm_eta` solves the QP exactly at every this many points; the working
#: sets found there are certified at the points between them for all at once (the
#: active set changes a handful of times along a profile: 5 times on ``paper``)
PROBE_STRIDE = 16


def min_norm_eta(
    box: BoxRows, u: np.ndarray, x: np.ndarray, shared: bool = False
) -> tuple[np.ndarray, float, int]:
    """``argmin ‖η‖`` subject to every row of ``box`` at each ``(u_i, x_i)``.

    Returns ``(η (N, k), worst relative row violation, fallbacks)``. The violation is 0
    up to round-off when ``(u, x)`` satisfies the projected rows. Where daqp reports
    failure (the feasible set of η can be a single point on the boundary), the point
    falls back to the least-violation LP (HiGHS); ``fallbacks`` counts those points.

    daqp solves the QP at every :data:`PROBE_STRIDE`-th point. At the other points the
    working set of a neighbouring probe (the rows daqp found active, with their sides)
    is tried first, for all points at once: the min-norm point of those rows as
    equalities is the QP's optimum iff it satisfies every row and its multipliers have
    the active sides' signs (the KKT conditions of a strictly convex QP). Points where
    that certificate fails get daqp of their own.

    With ``shared`` (a payload set) the rows that share their η-coefficients are merged
    into one each first, with the tightest of their bounds: the same QP in fewer rows.
    """
    y0 = box.value(u, x, None)
    lo, hi = box.bounds(x)
    scale = np.maximum(np.abs(lo), np.abs(hi))
    scale = np.where(np.isfinite(scale), scale, 1.0)
    slack = ETA_SLACK * np.maximum(scale, 1.0)
    bl = np.where(np.isfinite(lo), lo - y0 - slack, -_BIG)
    bu = np.where(np.isfinite(hi), hi - y0 + slack, _BIG)
    if shared:
        eta, fallbacks = _min_norm(*_grouped(box, bl, bu, scale))
    else:
        eta, fallbacks = _min_norm(box.D, bl, bu, scale)
    y = y0 + np.einsum("nmk,nk->nm", box.D, eta)
    viol = np.maximum(lo - y, y - hi) / np.maximum(scale, 1.0)
    worst = float(np.max(viol, initial=0.0))
    return eta, max(worst, 0.0), fallbacks


def _grouped(
    box: BoxRows, bl: np.ndarray, bu: np.ndarray, scale: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The rows of ``box`` that share their η-coefficients (up to sign) merged into one
    row each, bounds ``bl ≤ Dη ≤ bu`` the tightest of theirs: the same set of ``η``, in
    fewer rows (a payload set's, :func:`~colift.topp.envelope.row_groups`)."""
    groups = row_groups(box)
    P = max(len(g) for g in groups)
    rows = np.array([[r for r, _ in g] + [g[0][0]] * (P - len(g)) for g in groups])
    flip = np.array([[s < 0 for _, s in g] + [False] * (P - len(g)) for g in groups])
    lo = np.where(flip, -bu[:, rows], bl[:, rows]).max(axis=2)
    hi = np.where(flip, -bl[:, rows], bu[:, rows]).min(axis=2)
    D = np.ascontiguousarray(box.D[:, rows[:, 0], :])
    return D, lo, hi, scale[:, rows].max(axis=2)


def _min_norm(
    D: np.ndarray, bl: np.ndarray, bu: np.ndarray, scale: np.ndarray
) -> tuple[np.ndarray, int]:
    """``argmin ‖η‖`` subject to ``bl ≤ Dη ≤ bu`` per point (D (N, m, k)): η (N, k) and
    the points that fell back to the least-violation choice (:func:`min_norm_eta`)."""
    N, m, k = D.shape
    H = np.eye(k)
    f = np.zeros(k)
    sense = np.zeros(m, dtype=np.int32)
    eta = np.zeros((N, k))
    side = np.zeros((N, m), dtype=np.int8)  # +1 upper / −1 lower bound active
    known = np.zeros(N, dtype=bool)  # side is a certified working set
    done = np.zeros(N, dtype=bool)
    failed: list[int] = []  # where daqp finds no η: the soft QP's, after the loops

    def exact(i: int) -> None:
        A = np.ascontiguousarray(D[i])
        sol, _, flag, info = daqp.solve(
            H, f, A, np.ascontiguousarray(bu[i]), np.ascontiguousarray(bl[i]), sense
        )
        if flag < 1:
            failed.append(i)
        else:
            lam = np.asarray(info["lam"])
            side[i] = np.sign(lam) * (np.abs(lam) > 0)
            known[i] = True
            eta[i] = sol
        done[i] = True

    probes = np.unique(np.r_[np.arange(0, N, PROBE_STRIDE), N - 1]) if N else np.array([], int)
    for i in probes.tolist():
        exact(i)
    if N > probes.size:
        pos = np.searchsorted(probes, np.arange(N))
        for guess in (probes[np.maximum(pos - 1, 0)], probes[np.minimum(pos, probes.size - 1)]):
            todo = np.flatnonzero(~done & known[guess])
            if todo.size:
                ok, sol = _certify(D[todo], bl[todo], bu[todo], side[guess[todo]], scale[todo])
                hit = todo[ok]
                eta[hit], side[hit], known[hit], done[hit] = sol[ok], side[guess[hit]], True, True
        for i in np.flatnonzero(~done).tolist():
            exact(i)
    if failed:
        bad = np.array(failed)
        for i, sol in zip(bad, _soft_min_norm(D[bad], bl[bad], bu[bad], scale[bad]), strict=True):
            eta[i] = _least_violation(D[i], bl[i], bu[i]) if sol is None else sol
    return eta, len(failed)


#: relative tolerance of :func:`_certify` on the rows and on the multipliers' signs
CERTIFY_TOL = 1e-12


def _certify(
    D: np.ndarray, bl: np.ndarray, bu: np.ndarray, side: np.ndarray, scale: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """For each point (D (n, m, k), bounds (n, m)), whether the working set ``side``
    (n, m) gives the optimum of ``min ‖η‖ s.t. bl ≤ Dη ≤ bu``, and that ``η`` (n, k).

    With ``S`` the active rows and ``b_S`` their active bounds, ``η = D_Sᵀν`` where
    ``D_S D_Sᵀ ν = b_S``; ``η`` is optimal iff it satisfies every row and ``ν_j ≤ 0`` on
    upper, ``≥ 0`` on lower bounds (``η = −D_Sᵀμ``, ``μ`` the multipliers). Points are
    grouped by working set and solved together.
    """
    n, m, k = D.shape
    ok = np.zeros(n, dtype=bool)
    eta = np.zeros((n, k))
    if m <= 39:  # one base-3 digit per row fits an int64
        code = (side.astype(np.int64) + 1) @ (3 ** np.arange(m, dtype=np.int64))
    else:
        code = np.unique(side, axis=0, return_inverse=True)[1].reshape(-1)
    tol = CERTIFY_TOL * np.maximum(scale, 1.0)
    for c in np.unique(code).tolist():
        g = np.flatnonzero(code == c)
        sg = side[g[0]]
        S = np.flatnonzero(sg)
        if S.size > k:
            continue
        if S.size:
            DS = D[g][:, S, :]
            b = np.where(sg[S] > 0, bu[g][:, S], bl[g][:, S])
            G = DS @ np.swapaxes(DS, 1, 2)
            with np.errstate(all="ignore"):
                try:
                    nu = np.linalg.solve(G, b[..., None])[..., 0]
                except np.linalg.LinAlgError:
                    continue
            e = np.einsum("grk,gr->gk", DS, nu)
            nu_tol = CERTIFY_TOL * np.maximum(np.abs(nu).max(axis=1, initial=0.0), 1.0)
            dual = np.all(sg[S] * nu <= nu_tol[:, None], axis=1)
        else:
            e = np.zeros((g.size, k))
            dual = np.ones(g.size, dtype=bool)
        y = np.einsum("gmk,gk->gm", D[g], e)
        t = tol[g]
        primal = np.all((y >= bl[g] - t) & (y <= bu[g] + t), axis=1)
        good = dual & primal & np.all(np.isfinite(e), axis=1)
        ok[g] = good
        eta[g] = e
    return ok, eta


#: weight of the relative violation against ‖η‖² in :func:`_soft_min_norm`
SOFT_WEIGHT = 1e12


def _soft_min_norm(
    A: np.ndarray, bl: np.ndarray, bu: np.ndarray, scale: np.ndarray
) -> list[np.ndarray | None]:
    """Where no ``η`` satisfies every row: ``min ‖η‖² + w v²`` with every row relaxed by
    ``v`` times its own scale, rows with zero limits kept hard (one daqp QP per point,
    variables ``(η, v)``); ``None`` where it fails. ``A`` (n, m, k), the rest (n, m):
    the QPs' data are made for all the points at once.

    This is the least-violation choice up to the regularisation ``‖η‖²/w``; the
    continuous-time check measures whatever violation remains.
    """
    n, m, k = A.shape
    sc = np.maximum(scale, 1.0)
    # a row whose limits are zero (e.g. internal_force = 0) stays hard: relaxing it
    # would trade a force the user forbade against a torque excess
    sc = np.where(bu - bl <= 4 * ETA_SLACK * sc, 0.0, sc)
    inf = np.isinf(bl) | (bl <= -_BIG)
    sup = np.isinf(bu) | (bu >= _BIG)
    # the lower and upper sides of each row get the slack with opposite signs, so each
    # side is its own one-sided row: A η + v·sc ≥ bl and A η − v·sc ≤ bu
    A2 = np.zeros((n, 2 * m, k + 1))
    A2[:, :m, :k] = A
    A2[:, m:, :k] = A
    A2[:, :m, k] = sc
    A2[:, m:, k] = -sc
    upper = np.concatenate([np.full((n, m), _BIG), np.where(sup, _BIG, bu)], axis=1)
    lower = np.concatenate([np.where(inf, -_BIG, bl), np.full((n, m), -_BIG)], axis=1)
    H = np.diag(np.append(np.ones(k), SOFT_WEIGHT))
    f, sense = np.zeros(k + 1), np.zeros(2 * m, dtype=np.int32)
    out: list[np.ndarray | None] = []
    for j in range(n):
        sol, _, flag, _ = daqp.solve(H, f, A2[j], upper[j], lower[j], sense)
        out.append(None if flag < 1 else np.asarray(sol[:k]))
    return out


def _least_violation(A: np.ndarray, bl: np.ndarray, bu: np.ndarray) -> np.ndarray:
    """``η`` minimising the largest row violation (LP), for the rare QP failure."""
    m, k = A.shape
    c = np.zeros(k + 1)
    c[-1] = 1.0
    ones = np.ones((m, 1))
    A_ub = np.vstack([np.hstack([A, -ones]), np.hstack([-A, -ones])])
    b_ub = np.concatenate([bu, -bl])
    res = linprog(c, A_ub=A_ub, b_ub=b_ub, bounds=[(None, None)] * k + [(0, None)], method="highs")
    log.debug(
        "η recovery fell back to least violation (%.3g)", res.x[-1] if res.success else float("nan")
    )
    return res.x[:k] if res.success else np.zeros(k)


#: the most projected rows per grid point the exact elimination may produce,
#: ``2·C(m, k + 1)`` after :func:`~colift.topp.eliminate.dedup` (m box rows, k = w(N − 1)
#: η coordinates). Beyond it the rows (and the memory, ~k² · 8 B per row and point in
#: the elimination) grow combinatorially: two w = 3 robots with every ``[limits]`` row
#: need 2 730, three with no limits 72, three with ``internal_force`` 12 870, three with
#: every limit 1 776 060.
MAX_ELIMINATED_ROWS = 20_000

#: the most facets (both signs) per point of a payload set's groups for the
#: cutting-plane stage solver (it starts from all of them); beyond, the stage LPs
#: (``paper``: 30, with force [limits] 420; ``trio``: 72; ``ur5-pair``: 1 584)
MAX_SHARED_FACETS = 500


def eliminated_row_count(box: BoxRows) -> int:
    """Rows :func:`~colift.topp.eliminate.eliminate_eta` would produce for ``box``, per point."""
    _, m, k = dedup(box).D.shape
    return 2 * math.comb(m, k + 1)


@dataclass(frozen=True)
class OptimalDistribution(Distribution):
    """``η`` free: eliminated from the stage rows, then chosen per point along the profile.

    ``shared``: the rows hold a set of payloads, each joint's rows sharing one
    η-coefficient (the cutting-plane stage solver, :class:`~colift.topp.envelope.CutStages`,
    applies where ``auto`` would take the stage LPs).
    """

    shared: bool = False

    def stage_rows(self, box: BoxRows) -> tuple[Rows, dict[str, Any]]:
        full = self.full_box(box)
        count = eliminated_row_count(full)
        if count > MAX_ELIMINATED_ROWS:
            m, k = full.D.shape[1:]
            raise StrategyError(
                f"strategy: optimal by exact elimination of η needs {count} rows per grid "
                f"point here ({m} constraint rows, {k} internal-wrench coordinates), more "
                f"than {MAX_ELIMINATED_ROWS}; this needs the stage-LP solver "
                '([planner] optimal_method = "lp")'
            )
        rows = eliminate_eta(full)
        return rows, {"projected_rows": rows.m}

    def stage_solver(
        self,
        box: BoxRows,
        method: str,
        x_max: np.ndarray | None,
        rates: BoxRows | None = None,
        discretization: str = "auto",
        grid: np.ndarray | None = None,
    ) -> tuple[StageSolver, dict[str, Any]]:
        """Eliminated rows (:class:`RowsStages`) or ``η`` as LP variables (:class:`LpStages`),
        by ``[planner] optimal_method`` (:func:`~colift.topp.stages.choose_method`). The
        η-free ``rates`` rows join the LPs as they are, or the eliminated rows.

        ``discretization`` ``"auto"`` is interpolation with the eliminated rows (each
        stage's s̈ is then feasible at both of its ends for some ``η``, so the
        end-of-interval ``η`` of the plan's motion exists) and collocation with the LPs,
        which have one ``η`` per stage; ``"interpolation"`` with the LPs is refused.
        Without the ``grid`` it is collocation.
        """
        full = self.full_box(box)
        if choose_method(full, method) == "lp":
            lp_box = full if rates is None else BoxRows.stack(full, rates)
            # the cuts eliminate η exactly, as the facets do: `auto` is interpolation
            ahead = discretization != "collocation" and grid is not None
            cuts = self._cut_stages(full, lp_box, method, x_max, rates, grid if ahead else None)
            if cuts is not None:
                return cuts, {
                    "optimal_method": "cuts",
                    "method": "η eliminated per payload set: zonotope facets over each "
                    "joint's payload envelope, the binding rows by cutting planes",
                    "projected_rows": 0,
                    "discretization": "interpolation" if ahead else "collocation",
                }
            if discretization == "interpolation":
                why = (
                    "this payload set's rows are beyond the cutting planes (more than "
                    f"{MAX_SHARED_FACETS} facets, or no shared η-coefficients)"
                    if self.shared and method == "auto"
                    else "this scenario uses the stage LPs"
                )
                raise StrategyError(
                    "planner.discretization: 'interpolation' needs optimal_method = "
                    "'eliminate' or, for a payload set, 'auto' (the stage LPs have one η "
                    f"per stage); {why}: use discretization = 'collocation'"
                )
            return LpStages(lp_box, x_max), {
                "optimal_method": "lp",
                "method": "η as variables of every stage LP (daqp, certified; HiGHS fallback)",
                "projected_rows": 0,
                "discretization": "collocation",
            }
        try:
            rows, info = self.stage_rows(box)
        except EliminationError as exc:
            if method != "auto":
                raise
            if discretization == "interpolation":
                raise StrategyError(
                    f"{exc}; and 'interpolation' ([planner] discretization) needs the "
                    "elimination: use discretization = 'collocation'"
                ) from None
            # rank-deficient η-coefficients somewhere: the LPs need no facets
            log.info("η elimination does not apply here; using the stage LPs")
            return self.stage_solver(box, "lp", x_max, rates, discretization, grid)
        except StrategyError as exc:
            if discretization != "interpolation":
                raise
            raise StrategyError(
                f"{exc}; and 'interpolation' ([planner] discretization) needs the "
                "elimination: use discretization = 'collocation' with the stage LPs"
            ) from None
        rows = with_rates(with_x_max(rows, x_max), rates)
        ahead = discretization != "collocation" and grid is not None
        return RowsStages(rows, name="eliminate", grid=grid if ahead else None), info | {
            "optimal_method": "eliminate",
            "discretization": "interpolation" if ahead else "collocation",
        }

    def _cut_stages(
        self,
        full: BoxRows,
        lp_box: BoxRows,
        method: str,
        x_max: np.ndarray | None,
        rates: BoxRows | None,
        grid: np.ndarray | None = None,
    ) -> CutStages | None:
        """The cutting-plane stage solver where ``auto`` chose the LPs for a payload set
        whose facets are few enough (:data:`MAX_SHARED_FACETS`); else ``None``."""
        if not (self.shared and method == "auto"):
            return None
        try:
            sh = shared_rows(full, MAX_SHARED_FACETS)
        except EliminationError:
            return None
        if sh is None:
            return None
        N = full.D.shape[0]
        empty = Rows(gu=np.zeros((N, 0)), gx=np.zeros((N, 0)), g0=np.zeros((N, 0)))
        fixed = with_rates(with_x_max(empty, x_max), rates)
        fallback = lambda: LpStages(lp_box, x_max)  # noqa: E731
        return CutStages(sh, fixed if fixed.m else None, fallback, grid)

    def eta(self, box: BoxRows, u: np.ndarray, x: np.ndarray) -> tuple[np.ndarray, dict[str, Any]]:
        eta, viol, fb = min_norm_eta(self.full_box(box), u, x, self.shared)
        return eta, {"eta_max_relative_violation": viol, "eta_lp_fallbacks": fb}

    def eta_end(
        self, box: BoxRows, u: np.ndarray, x: np.ndarray
    ) -> tuple[np.ndarray, dict[str, Any]]:
        """The same min-norm choice at ``(s_{k+1}, u_k, x_{k+1})``: the interval's own ``s̈``."""
        full = self.full_box(box)
        sub = BoxRows(
            **{
                f: getattr(full, f)[1:]
                for f in ("A", "Bx", "C", "D", "mid0", "mid1", "rad0", "rad1")
            },
            labels=full.labels,
        )
        eta, viol, fb = min_norm_eta(sub, u, x[1:], self.shared)
        return eta, {"eta_end_max_relative_violation": viol, "eta_end_lp_fallbacks": fb}


class OptimalStrategy(Strategy):
    """Internal wrenches chosen jointly with the profile: the exact optimum."""

    name = "optimal"

    def distribute(self, pb: Problem, ref: Reference | None = None) -> Distribution:
        return OptimalDistribution(
            strategy=self.name,
            limits=limit_boxes(pb),
            shared=bool(pb.others),
            extras={
                "method": "exact elimination of η (zonotope facets), then TOPP-RA on (s̈, ṡ²)",
                "eta_choice": "per point, min ‖η‖ (= smallest internal wrench) subject to all "
                "rows, by QP (daqp); the profile is fixed first, so the time is "
                "unchanged",
            },
        )

    def stage_rows(self, pb: Problem, box: BoxRows) -> Rows:
        """The projected stage rows of ``pb`` for the torque box ``box`` (pure)."""
        return self.distribute(pb).stage_rows(box)[0]
