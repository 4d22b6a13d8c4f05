"""Comparisons across strategies and the time / internal-force trade-off."""

from __future__ import annotations

import dataclasses
import logging
import math
import time
from collections.abc import Sequence
from dataclasses import dataclass, replace

import numpy as np

from ..problem.problem import build_problem
from ..scenario import Scenario
from ..strategies import applicable_strategies
from .plan import plan
from .resources import check_memory
from .result import PlanResult
from .smooth import needs_smooth

__all__ = [
    "TIME_RTOL",
    "CompareRow",
    "TradeoffPoint",
    "compare",
    "compare_row",
    "mean_abs_e",
    "mvc_area",
    "peak_mvc_use",
    "tradeoff",
]

log = logging.getLogger(__name__)


def mvc_area(s: np.ndarray, mvc: np.ndarray) -> float:
    """``∫ MVC ds`` by the trapezoid rule [1/s]."""
    return float(np.sum(0.5 * (mvc[1:] + mvc[:-1]) * np.diff(s)))


def mean_abs_e(res: PlanResult) -> float:
    """Mean over ``s`` of the spread of the per-robot MVCs [1/s]: ``|e| = |ṡ₁max − ṡ₂max|``
    for two robots (the quantity the fuzzy method drives towards zero); for more robots
    the spread ``max − min`` over the robots."""
    mvc = np.array(list(res.mvc_robots.values()))
    return float(np.mean(mvc.max(axis=0) - mvc.min(axis=0)))


def peak_mvc_use(res: PlanResult) -> float:
    """``max_s ṡ / MVC`` [%]: below 100 the profile never reaches the common MVC, so
    raising the MVC alone cannot shorten it (the motion is bounded by s̈ alone)."""
    if not res.ok:
        return 0.0
    mvc = res.mvc_common
    ratio = np.divide(res.sdot, mvc, out=np.zeros_like(mvc), where=mvc > 0)
    return 100.0 * float(ratio.max())


@dataclass(frozen=True)
class CompareRow:
    """One strategy's line in ``colift compare``."""

    strategy: str
    status: str
    traversal_time: float | None
    speedup: float | None  # T_none / T
    mvc_area: float
    mean_abs_e: float  # [1/s] mean |ṡ₁max − ṡ₂max| of the per-robot MVCs the plan reports
    # the peaks of a plan that is not ``ok`` are not computed: None
    peak_mvc_use: float | None  # [%] max over s of ṡ / common MVC: 100 where it touches
    peak_internal_force: float | None  # [N], max |fx|, |fy| over robots
    peak_internal_moment: float | None  # [N·m]
    peak_torque_use: float | None  # [%] of the limit
    compute_time: float  # [s]
    message: str
    warnings: tuple[str, ...] = ()
    #: a plan of a payload set (issue 19): the same strategy's T for the nominal panel
    #: alone [s], and what holding every payload costs, ``100 (T / T_nominal − 1)`` [%]
    t_nominal: float | None = None
    robust_cost: float | None = None
    #: [%] max over joints and s of |q̇| / velocity limit; None without a velocity limit
    #: (or a plan that is not ``ok``)
    peak_velocity_use: float | None = None

    @property
    def comparison(self) -> str:
        """``"slower"``, ``"faster"`` or ``"equal"`` against ``none``: equal within
        :data:`TIME_RTOL` (``""`` without a speed-up)."""
        if self.speedup is None:
            return ""
        if abs(self.speedup - 1.0) <= TIME_RTOL:
            return "equal"
        return "slower" if self.speedup < 1.0 else "faster"


#: two traversal times closer than this, relatively, are equal (0.01 %): the grid's
#: round-off, not a strategy, tells them apart
TIME_RTOL = 1e-4


def compare_row(res: PlanResult, t_none: float | None, compute_time: float) -> CompareRow:
    T = res.traversal_time
    speedup = t_none / T if (T and t_none) else None
    tn = res.t_nominal
    return CompareRow(
        strategy=res.strategy,
        status=res.status,
        traversal_time=T,
        speedup=speedup,
        mvc_area=mvc_area(res.s, res.mvc_common),
        mean_abs_e=mean_abs_e(res),
        peak_mvc_use=peak_mvc_use(res) if res.ok else None,
        peak_internal_force=_peak(res, "force") if res.ok else None,
        peak_internal_moment=_peak(res, "moment") if res.ok else None,
        peak_torque_use=100.0 * float(res.torque_use().max()) if res.ok else None,
        compute_time=compute_time,
        message=res.message,
        warnings=res.warnings,
        t_nominal=tn,
        robust_cost=100.0 * (T / tn - 1.0) if (T and tn) else None,
        peak_velocity_use=_velocity_use(res) if res.ok else None,
    )


def _velocity_use(res: PlanResult) -> float | None:
    """``100 max |q̇| / v`` over the joints with a velocity limit [%]; ``None`` if none has."""
    if not any(r.velocity_limits for r in res.scenario.robots):
        return None
    return 100.0 * float(res.rate_use()[0].max())


def compare(
    sc: Scenario, strategies: Sequence[str] | None = None
) -> tuple[list[CompareRow], dict[str, PlanResult]]:
    """Plan ``sc`` with every strategy (default: all that apply to its number of robots:
    ``fuzzy`` needs exactly two) and tabulate them. A scenario with a payload set also
    plans each strategy for the nominal panel alone (as :func:`with_nominal`: the rows'
    ``t_nominal`` and ``robust_cost``); ``compute_time`` is the robust plan's alone."""
    names = list(strategies) if strategies is not None else applicable_strategies(len(sc.robots))
    if strategies is None and needs_smooth(sc):  # fuzzy plans no smooth motion (issue 20)
        names = [n for n in names if n != "fuzzy"]
    if "none" not in names:
        names = ["none", *names]
    check_memory(sc, names)  # every result is kept while the next one is planned
    results: dict[str, PlanResult] = {}
    times: dict[str, float] = {}
    nominal = sc.carrying(sc.payloads[0]) if len(sc.payloads) > 1 else None
    for name in names:
        t0 = time.perf_counter()
        results[name] = plan(sc, name)
        times[name] = time.perf_counter() - t0
        if nominal is not None:  # even where the robust plan fails
            t_nom = plan(nominal, name).traversal_time
            results[name] = replace(results[name], t_nominal=t_nom)
    t_none = results["none"].traversal_time
    rows = [compare_row(results[n], t_none, times[n]) for n in names]
    return rows, results


@dataclass(frozen=True)
class TradeoffPoint:
    """Traversal time of the ``optimal`` plan under one internal-force limit."""

    internal_force: float  # [N]; inf = unlimited
    status: str
    traversal_time: float | None
    peak_internal_force: float
    peak_internal_moment: float


def _peak(res: PlanResult, kind: str) -> float:
    """Largest |component| of the internal forces (``fx, fy`` or ``fx, fy, fz``) or
    moments (``n`` or ``nx, ny, nz``) over robots and grid points."""
    if not res.ok:
        return 0.0
    ix = res.scenario.index
    comps = ix.force_components if kind == "force" else ix.moment_components
    return float(np.abs(res.internal[:, :, list(comps)]).max())


def tradeoff(sc: Scenario, internal_forces: Sequence[float]) -> list[TradeoffPoint]:
    """``T_optimal`` against the ``internal_force`` limit (other limits as in ``sc``)."""
    check_memory(sc, ["optimal"])
    pb = build_problem(sc)
    out = []
    for i, v in enumerate(internal_forces):
        log.info("trade-off %d of %d: internal_force %s N", i + 1, len(internal_forces), v)
        sc_v = sc.with_limits(internal_force=float(v))
        res = plan(sc_v, "optimal", problem=dataclasses.replace(pb, scenario=sc_v))
        out.append(
            TradeoffPoint(
                internal_force=float(v),
                status=res.status,
                traversal_time=res.traversal_time,
                peak_internal_force=_peak(res, "force"),
                peak_internal_moment=_peak(res, "moment"),
            )
        )
    return out


def fmt_limit(v: float) -> str:
    return "inf" if math.isinf(v) else f"{v:g}"


def with_nominal(res: PlanResult, check: bool = True) -> PlanResult:
    """``res`` with :attr:`~colift.planning.result.PlanResult.t_nominal`: the time of
    the same strategy for the nominal panel alone, what holding the whole payload set
    costs (issue 19). Unchanged for a plan of one payload."""
    if not res.payloads:
        return res
    nominal = res.scenario.carrying(res.scenario.payloads[0])
    return replace(res, t_nominal=plan(nominal, res.strategy, check=check).traversal_time)
