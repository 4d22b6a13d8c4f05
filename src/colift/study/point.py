"""What a worker runs: a batch of a sweep's points planned, one row per point and strategy.

:func:`plan_batch` is pure (its rows depend on its arguments alone) and takes only
plain, picklable values, so that a Dask worker on another machine runs it as the
client would. Points whose geometry fields are equal share one problem: a point that
changes only the panel's mass or inertia reuses its geometry
(:meth:`~colift.problem.problem.Problem.with_payload`), one that changes only
``[limits]``, ``[planner]`` or ``[fuzzy]`` its whole problem. A point that fails is a
row with its status and message, never an exception.
"""

from __future__ import annotations

import dataclasses
import math
import time
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..errors import InfeasibleProblemError, KinematicsError, ScenarioError
from ..planning.analysis import compare_row
from ..planning.plan import plan
from ..planning.resources import check_memory
from ..planning.result import PlanResult
from ..problem.problem import Problem, build_problem
from ..scenario import Scenario
from .paths import field_kind, scenario_of, with_values

__all__ = ["RESULT_COLUMNS", "SweepSpec", "failure_status", "plan_batch", "result_row"]

#: the columns of a row after the varied fields, ``point`` and ``strategy``
RESULT_COLUMNS = (
    "traversal_time",
    "status",
    "message",
    "binding_joint",
    "peak_torque_use",
    "peak_velocity_use",
    "max_internal_force",
    "min_clearance",
    "plan_time",
)


@dataclass(frozen=True, eq=False)
class SweepSpec:
    """A sweep as a worker needs it: the base scenario's document, the varied fields
    (in column order) and the strategies, each point planned with every one."""

    document: dict[str, Any]
    fields: tuple[str, ...]
    strategies: tuple[str, ...]


def failure_status(exc: BaseException) -> str:
    """The status of a point whose scenario or problem could not be made."""
    if isinstance(exc, KinematicsError):
        return "unreachable"
    if isinstance(exc, InfeasibleProblemError):
        return "infeasible"
    if isinstance(exc, ScenarioError):
        return "invalid"
    return "error"


def _velocity_use(res: PlanResult) -> float | None:
    """``max |q̇| / v`` [%] over the plan; ``None`` where no joint has a velocity limit."""
    limited = any(
        getattr(r, "velocity_limits", None) and any(math.isfinite(v) for v in r.velocity_limits)
        for r in res.scenario.robots
    )
    return 100.0 * float(res.rate_use()[0].max()) if limited else None


def result_row(res: PlanResult, seconds: float) -> dict[str, Any]:
    """The result columns of one plan (the peaks, as ``colift compare`` computes them,
    only for a plan that is ``ok``)."""
    r = compare_row(res, None, seconds)
    return {
        "traversal_time": res.traversal_time,
        "status": res.status,
        "message": res.message,
        "binding_joint": ", ".join(res.binding_joints()) if res.ok else None,
        "peak_torque_use": r.peak_torque_use,
        "peak_velocity_use": _velocity_use(res) if res.ok else None,
        "max_internal_force": r.peak_internal_force,
        # the smallest distance of the clearance check; null where it did not run
        "min_clearance": res.clearance.min if res.clearance is not None else None,
        "plan_time": seconds,
    }


def _failed(exc: BaseException) -> dict[str, Any]:
    row: dict[str, Any] = dict.fromkeys(RESULT_COLUMNS)
    row["status"] = failure_status(exc)
    row["message"] = f"{type(exc).__name__}: {exc}".splitlines()[0]
    return row


class _Problems:
    """The problem last built, reused by the next point where its geometry fields agree."""

    def __init__(self, spec: SweepSpec) -> None:
        self.geometry = [i for i, f in enumerate(spec.fields) if field_kind(f) == "geometry"]
        self.payload = any(field_kind(f) == "payload" for f in spec.fields)
        self.key: tuple[float, ...] | None = None
        self.problem: Problem | Exception | None = None

    def for_point(
        self, sc: Scenario, values: Sequence[float], strategies: Sequence[str]
    ) -> Problem:
        key = tuple(values[i] for i in self.geometry)
        if key != self.key or self.problem is None:
            self.key = key
            try:
                check_memory(sc, list(strategies))
                self.problem = build_problem(sc)
            except Exception as exc:  # the next point of the same geometry fails alike
                self.problem = exc
        if isinstance(self.problem, Exception):
            raise self.problem
        pb = self.problem
        if self.payload and (sc.mass, sc.inertia) != (pb.scenario.mass, pb.scenario.inertia):
            pb = pb.with_payload(sc.mass, sc.inertia)
        return dataclasses.replace(pb, scenario=sc)


def _point_rows(
    spec: SweepSpec, problems: _Problems, values: Sequence[float]
) -> list[dict[str, Any]]:
    """The result columns of one point, one dict per strategy."""
    t0 = time.perf_counter()
    try:
        sc = scenario_of(with_values(spec.document, dict(zip(spec.fields, values, strict=True))))
        pb = problems.for_point(sc, values, spec.strategies)
    except Exception as exc:  # a failing point is a row (its status names the failure)
        failed = _failed(exc)
        failed["plan_time"] = time.perf_counter() - t0
        return [dict(failed) for _ in spec.strategies]
    rows = []
    for name in spec.strategies:
        t1 = time.perf_counter()
        try:
            res = plan(sc, name, problem=pb)
            rows.append(result_row(res, time.perf_counter() - t1))
        except Exception as exc:
            rows.append({**_failed(exc), "plan_time": time.perf_counter() - t1})
    return rows


def plan_batch(
    spec: SweepSpec, batch: Sequence[tuple[int, Sequence[float]]]
) -> list[dict[str, Any]]:
    """Plan every point of ``batch`` (its index and its values, in :attr:`SweepSpec.fields`
    order) with every strategy: one row per point and strategy, the varied fields,
    ``point`` and ``strategy`` first, then :data:`RESULT_COLUMNS`.

    ``plan_time`` is the seconds of the strategy's plan (plus, for a point that fails
    before planning, of its scenario and problem); a geometry built once for several
    points is counted in none of them.
    """
    problems = _Problems(spec)
    out = []
    for index, values in batch:
        vals = [v.item() if isinstance(v, np.generic) else v for v in values]
        head = dict(zip(spec.fields, vals, strict=True))
        for name, row in zip(spec.strategies, _point_rows(spec, problems, vals), strict=True):
            out.append({**head, "point": int(index), "strategy": name, **row})
    return out
