"""Strategy ``optimal``: the exact time optimum over all load distributions.

Every joint torque, and every ``[limits]`` row, is linear in ``(s̈, ṡ², η)``. So each
TOPP-RA stage stays an LP with ``η`` free. colift solves those LPs exactly by
eliminating ``η`` first (:func:`~colift.constraints.eliminate_eta`, a zonotope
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

from ..constraints import BoxRows, Rows, dedup, eliminate_eta, limit_boxes
from ..errors import StrategyError
from ..problem import Problem
from ..stage_lp import LpStages, min_norm_solve
from ..stages import RowsStages, StageSolver, choose_method, with_rates, with_x_max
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


def min_norm_eta(box: BoxRows, u: np.ndarray, x: np.ndarray) -> tuple[np.ndarray, float, int]:
    """``argmin ‖η‖`` subject to every row of ``box`` at each ``(u_i, x_i)``.

    Returns ``(η (N, k), worst relative row violation, fallbacks)``. The violation is 0
    up to round-off when ``(u, x)`` satisfies the projected rows. Where daqp reports
    failure (the feasible set of η can be a single point on the boundary), the point
    falls back to the least-violation LP (HiGHS); ``fallbacks`` counts those points.
    """
    N, m, k = box.D.shape
    y0 = box.value(u, x, None)
    lo, hi = box.bounds(x)
    scale = np.maximum(np.abs(lo), np.abs(hi))
    scale = np.where(np.isfinite(scale), scale, 1.0)
    slack = ETA_SLACK * np.maximum(scale, 1.0)
    bl = np.where(np.isfinite(lo), lo - y0 - slack, -_BIG)
    bu = np.where(np.isfinite(hi), hi - y0 + slack, _BIG)
    # one daqp QP per point, or a certified active set of a point before (stage_lp)
    eta, failed = min_norm_solve(box.D, bl, bu)
    fallbacks = 0
    for i in np.flatnonzero(failed):
        A = np.ascontiguousarray(box.D[i])
        sol = _soft_min_norm(A, bl[i], bu[i], scale[i])
        if sol is None:
            sol = _least_violation(A, bl[i], bu[i])
        fallbacks += 1
        eta[i] = sol
    y = y0 + np.einsum("nmk,nk->nm", box.D, eta)
    viol = np.maximum(lo - y, y - hi) / np.maximum(scale, 1.0)
    worst = float(np.max(viol, initial=0.0))
    return eta, max(worst, 0.0), fallbacks


#: weight of the relative violation against ‖η‖² in :func:`_soft_min_norm`
SOFT_WEIGHT = 1e12


def _soft_min_norm(
    A: np.ndarray, bl: np.ndarray, bu: np.ndarray, scale: np.ndarray
) -> np.ndarray | None:
    """Where no ``η`` satisfies every row: ``min ‖η‖² + w v²`` with every row relaxed by
    ``v`` times its own scale, rows with zero limits kept hard (one daqp QP, variables
    ``(η, v)``). ``None`` if it fails.

    This is the least-violation choice up to the regularisation ``‖η‖²/w``; the
    continuous-time check measures whatever violation remains.
    """
    m, k = A.shape
    sc = np.maximum(scale, 1.0)
    # a row whose limits are zero (e.g. internal_force = 0) stays hard: relaxing it
    # would trade a force the user forbade against a torque excess
    sc = np.where(bu - bl <= 4 * ETA_SLACK * sc, 0.0, sc)
    inf = np.isinf(bl) | (bl <= -_BIG)
    sup = np.isinf(bu) | (bu >= _BIG)
    Ab = np.hstack([A, np.zeros((m, 1))])
    # the lower and upper sides of each row get the slack with opposite signs, so each
    # side is its own one-sided row: A η + v·sc ≥ bl and A η − v·sc ≤ bu
    A2 = np.vstack([Ab, Ab]).copy()
    A2[:m, k] = sc
    A2[m:, k] = -sc
    upper = np.concatenate([np.full(m, _BIG), np.where(sup, _BIG, bu)])
    lower = np.concatenate([np.where(inf, -_BIG, bl), np.full(m, -_BIG)])
    H = np.diag(np.append(np.ones(k), SOFT_WEIGHT))
    sol, _, flag, _ = daqp.solve(
        H,
        np.zeros(k + 1),
        np.ascontiguousarray(A2),
        np.ascontiguousarray(upper),
        np.ascontiguousarray(lower),
        np.zeros(2 * m, dtype=np.int32),
    )
    return None if flag < 1 else np.asarray(sol[:k])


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
#: ``2·C(m, k + 1)`` after :func:`~colift.constraints.dedup` (m box rows, k = w(N − 1)
#: η coordinates). Beyond it the rows (and the memory, ~k² · 8 B per row and point in
#: the elimination) grow combinatorially: two planar robots with every ``[limits]`` row
#: need 2 730, three with no limits 72, three with ``internal_force`` 12 870, three with
#: every limit 1 776 060.
MAX_ELIMINATED_ROWS = 20_000


def eliminated_row_count(box: BoxRows) -> int:
    """Rows :func:`~colift.constraints.eliminate_eta` would produce for ``box``, per point."""
    _, m, k = dedup(box).D.shape
    return 2 * math.comb(m, k + 1)


@dataclass(frozen=True)
class OptimalDistribution(Distribution):
    """``η`` free: eliminated from the stage rows, then chosen per point along the profile."""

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
    ) -> tuple[StageSolver, dict[str, Any]]:
        """Eliminated rows (:class:`RowsStages`) or ``η`` as LP variables (:class:`LpStages`),
        by ``[planner] optimal_method`` (:func:`~colift.stages.choose_method`). The
        η-free ``rates`` rows join the LPs as they are, or the eliminated rows."""
        full = self.full_box(box)
        if choose_method(full, method) == "lp":
            lp_box = full if rates is None else BoxRows.stack(full, rates)
            return LpStages(lp_box, x_max), {
                "optimal_method": "lp",
                "method": "η as variables of every stage LP (daqp, certified; HiGHS fallback)",
                "projected_rows": 0,
            }
        rows, info = self.stage_rows(box)
        rows = with_rates(with_x_max(rows, x_max), rates)
        return RowsStages(rows, name="eliminate"), info | {"optimal_method": "eliminate"}

    def eta(self, box: BoxRows, u: np.ndarray, x: np.ndarray) -> tuple[np.ndarray, dict[str, Any]]:
        eta, viol, fb = min_norm_eta(self.full_box(box), u, x)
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
        eta, viol, fb = min_norm_eta(sub, u, x[1:])
        return eta, {"eta_end_max_relative_violation": viol, "eta_end_lp_fallbacks": fb}


class OptimalStrategy(Strategy):
    """Internal wrenches chosen jointly with the profile: the exact optimum."""

    name = "optimal"

    def distribute(self, pb: Problem, ref: Reference | None = None) -> Distribution:
        return OptimalDistribution(
            strategy=self.name,
            limits=limit_boxes(pb),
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
