"""The fastest layout over free fields: a space-filling sweep, then a local search.

The free fields (``robots.right.base.0=1.8:3.0``…) span a box. A scrambled Sobol' set
of points over it is planned as a sweep (on Dask where asked); from the fastest
points whose plans are ``ok``, a bounded local search (:func:`scipy.optimize.minimize`,
Powell or Nelder–Mead, in the box scaled to the unit cube) minimises the traversal
time, each start a task of its own. A point whose plan is not ok costs
:data:`PENALTY` times the slowest ok time of the samples, so the search stays where
the plans are ok; only an ok plan is ever reported as the best.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..errors import ScenarioError
from ..scenario import Scenario
from .cluster import dask_client, dask_map
from .paths import document_of, field_value, scenario_of, with_values
from .point import SweepSpec, plan_batch
from .run import prepare, sweep_rows
from .specs import Axis

__all__ = [
    "LOCAL_METHODS",
    "PENALTY",
    "LayoutResult",
    "LocalOutcome",
    "local_search",
    "search_layout",
]

#: the local search methods (:func:`scipy.optimize.minimize`'s, bounded)
LOCAL_METHODS = ("powell", "nelder-mead")
#: a plan that is not ok costs this many times the slowest ok sample's time
PENALTY = 2.0


@dataclass(frozen=True)
class LocalJob:
    """A local search as a worker needs it (picklable)."""

    spec: SweepSpec
    lo: tuple[float, ...]
    hi: tuple[float, ...]
    integer: tuple[bool, ...]
    method: str
    penalty: float
    max_plans: int


@dataclass(frozen=True)
class LocalOutcome:
    """One start's search: its best ok point (``None`` if it met none) and its plans."""

    start: tuple[float, ...]
    values: tuple[float, ...] | None
    traversal_time: float | None
    plans: int


@dataclass(frozen=True)
class LayoutResult:
    """The best layout found, against the scenario as given and the samples alone."""

    fields: tuple[str, ...]
    values: tuple[float, ...]
    traversal_time: float
    scenario: Scenario
    #: the scenario as given: its values of the fields, its plan's T and status
    given_values: tuple[float, ...]
    given_time: float | None
    given_status: str
    sampled: int
    sampled_ok: int
    sampled_best: float
    local_plans: int
    method: str
    starts: int

    @property
    def improvement(self) -> float | None:
        """``1 − T / T_given`` [fraction]; ``None`` where the given plan is not ok."""
        return None if self.given_time is None else 1.0 - self.traversal_time / self.given_time


def _values(job: LocalJob, u: np.ndarray) -> tuple[float, ...]:
    """Unit-cube coordinates as field values (integer fields rounded)."""
    lo, hi = np.array(job.lo), np.array(job.hi)
    x = lo + np.clip(u, 0.0, 1.0) * (hi - lo)
    return tuple(float(round(v)) if i else float(v) for v, i in zip(x, job.integer, strict=True))


def local_search(job: LocalJob, start: Sequence[float]) -> LocalOutcome:
    """Minimise T from ``start`` (field values) inside the box; pure, for a worker."""
    from scipy.optimize import minimize

    lo, hi = np.array(job.lo), np.array(job.hi)
    seen: dict[tuple[float, ...], float] = {}
    best: list[Any] = [None, None]

    def cost(u: np.ndarray) -> float:
        vals = _values(job, u)
        if vals not in seen:
            [row] = plan_batch(job.spec, [(0, vals)])
            ok = row["status"] == "ok"
            seen[vals] = row["traversal_time"] if ok else job.penalty
            if ok and (best[1] is None or row["traversal_time"] < best[1]):
                best[:] = [vals, row["traversal_time"]]
        return seen[vals]

    u0 = (np.asarray(start, dtype=float) - lo) / (hi - lo)
    bounds = [(0.0, 1.0)] * len(u0)
    opts: dict[str, Any] = {"maxfev": job.max_plans}
    if job.method == "powell":
        opts |= {"xtol": 1e-3, "ftol": 1e-6}
    else:
        step = np.where(u0 > 0.5, -0.1, 0.1)  # a simplex of 10 % of each range, inside
        opts |= {
            "xatol": 1e-3,
            "fatol": 1e-6,
            "initial_simplex": np.vstack([u0, u0 + np.diag(step)]),
        }
    minimize(cost, u0, method=job.method, bounds=bounds, options=opts)
    return LocalOutcome(tuple(float(v) for v in start), best[0], best[1], len(seen))


def _default_samples(d: int) -> int:
    """A power of 2 (what Sobol' balances), 8 points per free field."""
    return 2 ** math.ceil(math.log2(8 * d))


def _given(sc: Scenario, fields: Sequence[str], strategy: str) -> tuple[tuple, float | None, str]:
    """The scenario as given: its values of the fields and its plan's T and status."""
    doc = document_of(sc)
    vals = tuple(float(field_value(doc, f)) for f in fields)
    [row] = plan_batch(SweepSpec(doc, tuple(fields), (strategy,)), [(0, vals)])
    ok = row["status"] == "ok"
    return vals, row["traversal_time"] if ok else None, row["status"]


def _starts(rows: list[dict[str, Any]], fields: Sequence[str], k: int) -> list[tuple]:
    ok = sorted((r for r in rows if r["status"] == "ok"), key=lambda r: r["traversal_time"])
    return [tuple(r[f] for f in fields) for r in ok[:k]]


def search_layout(
    sc: Scenario,
    axes: Sequence[Axis],
    strategy: str = "optimal",
    *,
    samples: int | None = None,
    method: str = "nelder-mead",
    starts: int = 3,
    max_plans: int = 60,
    workers: int = 0,
    scheduler: str | None = None,
    seed: int = 0,
) -> LayoutResult:
    """The fastest ok layout of ``sc`` over the ranges of ``axes`` (module docstring).

    ``samples`` Sobol' points first (default 8 per field, rounded up to a power of 2),
    then ``starts`` local searches of at most ``max_plans`` plans each, from the
    fastest ok samples. ``workers``/``scheduler`` as :func:`~colift.study.run.run_sweep`.

    Raises
    ------
    ScenarioError
        For a bad field or range (before any plan), an unknown ``method``, or when no
        sample's plan is ok (the message counts their statuses).
    """
    if method not in LOCAL_METHODS:
        raise ScenarioError(
            "--local", f"expected one of {', '.join(LOCAL_METHODS)}, got {method!r}"
        )
    for a in axes:
        if not a.is_range:
            raise ScenarioError(a.field, "a free field takes a range lo:hi")
    n = samples if samples is not None else _default_samples(len(axes))
    prep = prepare(sc, axes, [strategy], samples=n, method="sobol", seed=seed)
    fields = prep.spec.fields
    given = _given(sc, fields, strategy)
    if workers == 0 and scheduler is None:
        rows = sweep_rows(prep)
        outcomes = None
    else:
        with dask_client(workers, scheduler) as client:
            rows = sweep_rows(prep, scheduler=client.scheduler.address)
            job = _job(prep, axes, rows, method, max_plans)
            outcomes = list(dask_map(client, local_search, job, _starts(rows, fields, starts)))
    if outcomes is None:
        job = _job(prep, axes, rows, method, max_plans)
        outcomes = [local_search(job, x0) for x0 in _starts(rows, fields, starts)]
    return _result(sc, prep.spec, rows, outcomes, given, method)


def _job(prep: Any, axes: Sequence[Axis], rows: list, method: str, max_plans: int) -> LocalJob:
    ok = [r["traversal_time"] for r in rows if r["status"] == "ok"]
    if not ok:
        counts: dict[str, int] = {}
        for r in rows:
            counts[r["status"]] = counts.get(r["status"], 0) + 1
        shown = ", ".join(f"{v} {k}" for k, v in sorted(counts.items()))
        first = rows[0]["message"] if rows else ""
        raise ScenarioError(
            "--free",
            f"no sampled layout gives an ok plan ({shown}; the first: {first}); "
            "narrow the ranges or move them",
        )
    lo = tuple(a.bounds[0] for a in axes if a.bounds is not None)
    hi = tuple(a.bounds[1] for a in axes if a.bounds is not None)
    return LocalJob(prep.spec, lo, hi, prep.integer, method, PENALTY * max(ok), max_plans)


def _result(
    sc: Scenario,
    spec: SweepSpec,
    rows: list,
    outcomes: list[LocalOutcome],
    given: tuple,
    method: str,
) -> LayoutResult:
    ok = [r for r in rows if r["status"] == "ok"]
    best_row = min(ok, key=lambda r: r["traversal_time"])
    values = tuple(best_row[f] for f in spec.fields)
    T = best_row["traversal_time"]
    for o in outcomes:
        if o.values is not None and o.traversal_time is not None and o.traversal_time < T:
            values, T = o.values, o.traversal_time
    best = scenario_of(with_values(spec.document, dict(zip(spec.fields, values, strict=True))))
    return LayoutResult(
        fields=spec.fields,
        values=tuple(values),
        traversal_time=T,
        scenario=best,
        given_values=given[0],
        given_time=given[1],
        given_status=given[2],
        sampled=len(rows),
        sampled_ok=len(ok),
        sampled_best=best_row["traversal_time"],
        local_plans=sum(o.plans for o in outcomes),
        method=method,
        starts=len(outcomes),
    )
