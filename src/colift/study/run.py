"""A sweep run: its points checked, planned serially or on Dask, and written as they come in.

:func:`prepare` checks everything before any plan (each field's path, each value's
type, each field's extreme values in the scenario alone); :func:`run_sweep` skips the
points a file already holds (``resume``), batches the rest into tasks
(:func:`batch_size`), runs them in this process (``workers=0``) or on a Dask cluster
(:mod:`.cluster`), rewrites the file each :data:`FLUSH_SECONDS` and logs its progress
(rate and time left) at most each :data:`PROGRESS_SECONDS`.
"""

from __future__ import annotations

import hashlib
import json
import logging
import math
import time
from collections.abc import Iterable, Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import ResultFileError, ScenarioError
from ..planning.resources import check_memory
from ..scenario import Scenario
from ..strategies import applicable_strategies, strategy_names
from ..version import __version__
from .cluster import dask_batches
from .paths import check_field, document_of, field_kind, scenario_of, with_values
from .point import SweepSpec, plan_batch
from .specs import Axis, sweep_points
from .table import in_order, read_table, rows_table, write_table

__all__ = [
    "FLUSH_SECONDS",
    "MAX_ROWS",
    "PROGRESS_SECONDS",
    "TASK_SECONDS",
    "PreparedSweep",
    "SweepSummary",
    "batch_size",
    "prepare",
    "run_sweep",
    "sweep_rows",
]

log = logging.getLogger(__name__)

#: the file is rewritten with the rows so far at most this often [s]
FLUSH_SECONDS = 2.0
#: progress is logged at most this often [s]
PROGRESS_SECONDS = 1.0
#: the most rows (points x strategies) a sweep may have: its rows are kept in memory,
#: about 190 bytes each (columnar), and the file is rewritten whole
MAX_ROWS = 2_000_000
#: the work a task should hold [s]: a Dask task costs about 1–10 ms to schedule and
#: ship, so a task of this length spends well under 10 % of it on scheduling
TASK_SECONDS = 0.5


@dataclass(frozen=True, eq=False)
class PreparedSweep:
    """A checked sweep: the worker's spec, its points (P, fields) and the file's metadata."""

    spec: SweepSpec
    points: np.ndarray
    #: per field, whether it holds an integer (``grid.points``…)
    integer: tuple[bool, ...]
    meta: dict[str, Any]


@dataclass(frozen=True)
class SweepSummary:
    """What a sweep did."""

    points: int  # in the sweep
    planned: int  # planned by this run
    skipped: int  # already in the file (``resume``)
    rows: int  # in the file
    failed: int  # rows of the file whose status is not ok
    seconds: float  # planning, from the first task to the last row
    workers: int  # 0: in this process
    batch: int  # points per task
    tasks: int


def _strategies(sc: Scenario, strategies: Sequence[str]) -> tuple[str, ...]:
    known, fits = strategy_names(), applicable_strategies(len(sc.robots))
    for s in strategies:
        if s not in known:
            raise ScenarioError(
                "--strategy", f"unknown strategy {s!r} (choose from: {', '.join(known)})"
            )
        if s not in fits:
            raise ScenarioError("--strategy", f"{s!r} does not apply to {len(sc.robots)} robots")
    if not strategies or len(set(strategies)) != len(strategies):
        raise ScenarioError("--strategy", f"expected distinct strategies, got {list(strategies)!r}")
    return tuple(strategies)


def _integral(
    points: np.ndarray, axes: Sequence[Axis], integer: Sequence[bool], sampled: bool
) -> np.ndarray:
    """Integer fields' values: rounded where sampled, else refused if not integral."""
    out = points.copy()
    for j, (a, is_int) in enumerate(zip(axes, integer, strict=True)):
        if not is_int:
            continue
        if sampled:
            out[:, j] = np.round(out[:, j])
        elif not np.all(out[:, j] == np.round(out[:, j])):
            bad = next(v for v in out[:, j] if v != round(v))
            raise ScenarioError(a.field, f"holds an integer; the value {bad:g} is not one")
    return out


def prepare(
    sc: Scenario,
    axes: Sequence[Axis],
    strategies: Sequence[str] = ("none",),
    samples: int | None = None,
    method: str = "sobol",
    seed: int = 0,
) -> PreparedSweep:
    """Check a sweep before anything runs and make its points.

    Raises
    ------
    ScenarioError
        Naming the field (or the option) and the value: a path that names no number of
        the scenario, a bad SPEC, a non-integral value of an integer field, an extreme
        value the scenario refuses on its own (``object.mass=-1:5:3``) or whose plan
        would exceed the memory budget (``grid.points``), an unknown strategy or one
        that does not apply.
    """
    doc = document_of(sc)
    strategies = _strategies(sc, strategies)
    integer = tuple(check_field(doc, a.field) for a in axes)
    points = sweep_points(list(axes), samples, method, seed)  # type: ignore[arg-type]
    points = _integral(points, axes, integer, samples is not None)
    if len(points) * len(strategies) > MAX_ROWS:
        raise ScenarioError(
            "--vary",
            f"{len(points)} points x {len(strategies)} strategies = "
            f"{len(points) * len(strategies)} rows, more than the {MAX_ROWS} a sweep may "
            "have (split it into several files)",
        )
    for j, a in enumerate(axes):  # each field's extremes alone: values, then memory
        for v in (points[:, j].min(), points[:, j].max()):
            check_memory(scenario_of(with_values(doc, {a.field: v.item()})), list(strategies))
    fields = tuple(a.field for a in axes)
    digest = hashlib.sha256(json.dumps(doc, sort_keys=True).encode()).hexdigest()
    meta = {
        "scenario": sc.name,
        "document_sha256": digest,
        "fields": list(fields),
        "strategies": list(strategies),
        "colift": __version__,
    }
    return PreparedSweep(SweepSpec(doc, fields, strategies), points, integer, meta)


def batch_size(seconds_per_point: float, remaining: int, workers: int) -> int:
    """Points per task: :data:`TASK_SECONDS` of work, yet at least four tasks per
    worker (so that the last ones balance and the progress moves)."""
    if remaining <= 0:
        return 1
    want = math.ceil(TASK_SECONDS / max(seconds_per_point, 1e-6))
    return max(1, min(want, math.ceil(remaining / (4 * max(workers, 1)))))


def _resumed(prep: PreparedSweep, out: str | Path) -> Any:
    """The rows of ``out`` as a table (``--resume``), if it is of this sweep."""
    table, meta = read_table(out)
    for key in ("fields", "document_sha256"):
        if meta.get(key) != prep.meta[key]:
            what = (
                f"varies {meta.get('fields')}, this sweep {prep.meta['fields']}"
                if key == "fields"
                else f"was planned on another scenario than {prep.meta['scenario']!r}"
            )
            raise ResultFileError(f"--resume: {str(out)!r} {what}")
    return table


class _Writer:
    """The rows so far (columnar), rewritten to the file at most each
    :data:`FLUSH_SECONDS`, and never more often than five times the last write took
    (a large file's rewrites stay a small part of the work)."""

    def __init__(self, prep: PreparedSweep, out: str | Path, kept: Any) -> None:
        self.prep, self.out = prep, out
        self.tables: list[Any] = [kept]
        self.pending: list[dict[str, Any]] = []
        self.last, self.every = time.monotonic(), FLUSH_SECONDS

    def add(self, rows: Iterable[dict[str, Any]]) -> None:
        self.pending.extend(rows)
        if time.monotonic() - self.last >= self.every:
            self.flush()

    @property
    def table(self) -> Any:
        """Every row so far, by point and strategy."""
        import pyarrow as pa

        p = self.prep
        if self.pending:
            self.tables.append(rows_table(self.pending, p.spec.fields, p.integer, p.meta))
            self.pending = []
        if len(self.tables) > 1:
            self.tables = [in_order(pa.concat_tables(self.tables), p.spec.strategies)]
        return self.tables[0]

    def flush(self) -> None:
        t0 = time.monotonic()
        write_table(self.out, self.table)
        self.last = time.monotonic()
        self.every = max(FLUSH_SECONDS, 5.0 * (self.last - t0))


class _Progress:
    """Logs ``sweep: [####------] 120/1000 points, 35.2 points/s, 25 s left``."""

    def __init__(self, total: int) -> None:
        self.total, self.done = total, 0
        self.start = self.last = time.monotonic()
        self.first: tuple[float, int] | None = None

    def add(self, points: int) -> None:
        now = time.monotonic()
        self.done += points
        if self.first is None:  # the rate counts from the first result (not the start-up)
            self.first = (now, self.done)
        if now - self.last < PROGRESS_SECONDS and self.done < self.total:
            return
        self.last = now
        t1, n1 = self.first
        rate = (
            (self.done - n1) / (now - t1)
            if now > t1 and self.done > n1
            else self.done / max(now - self.start, 1e-9)
        )
        left = (self.total - self.done) / rate if rate > 0 else math.inf
        filled = int(20 * self.done / max(self.total, 1))
        bar = "#" * filled + "-" * (20 - filled)
        log.info(
            "sweep: [%s] %d/%d points, %.3g points/s, %s left",
            bar,
            self.done,
            self.total,
            rate,
            f"{left:.0f} s" if math.isfinite(left) else "?",
        )


def _todo(prep: PreparedSweep, table: Any) -> tuple[list, Any]:
    """The points still to plan, and the rows of ``table`` to keep (a point missing a
    strategy is planned again, its partial rows dropped)."""
    import pyarrow as pa

    spec = prep.spec
    keys = list(zip(*(table.column(f).to_pylist() for f in spec.fields), strict=True))
    have: dict[tuple[Any, ...], set[str]] = {}
    for k, strat in zip(keys, table.column("strategy").to_pylist(), strict=True):
        have.setdefault(k, set()).add(strat)
    want = set(spec.strategies)
    todo, again = [], set()
    for i, p in enumerate(prep.points):
        vals = tuple(
            int(v) if isint else float(v) for v, isint in zip(p, prep.integer, strict=True)
        )
        got = have.get(vals, set())
        if not want <= got:
            todo.append((i, vals))
            if got:
                again.add(vals)
    if again:
        table = table.filter(pa.array([k not in again for k in keys], type=pa.bool_()))
    geometry = [j for j, f in enumerate(spec.fields) if field_kind(f) == "geometry"]
    todo.sort(key=lambda t: tuple(t[1][j] for j in geometry))  # a geometry's points together
    return todo, table


def _empty(prep: PreparedSweep) -> Any:
    return rows_table([], prep.spec.fields, prep.integer, prep.meta)


def _batches(todo: list, size: int) -> list[list]:
    return [todo[i : i + size] for i in range(0, len(todo), size)]


def _results(
    prep: PreparedSweep, todo: list, workers: int, scheduler: str | None, size: int
) -> Iterator[list[dict[str, Any]]]:
    """The rows of each batch as it completes: in this process or on Dask."""
    batches = _batches(todo, size)
    if workers == 0 and scheduler is None:
        for b in batches:
            yield plan_batch(prep.spec, b)
    else:
        yield from dask_batches(prep.spec, batches, workers, scheduler)


#: the loggers of one plan's phases, quiet while a sweep plans in this process (its
#: progress line is what a sweep logs)
_PLAN_LOGGERS = ("colift.planning", "colift.strategies", "colift.topp")


@contextmanager
def _plans_quiet() -> Iterator[None]:
    loggers = [logging.getLogger(n) for n in _PLAN_LOGGERS]
    saved = [lg.level for lg in loggers]
    for lg in loggers:
        lg.setLevel(logging.WARNING)
    try:
        yield
    finally:
        for lg, level in zip(loggers, saved, strict=True):
            lg.setLevel(level)


def _execute(
    prep: PreparedSweep, todo: list, workers: int, scheduler: str | None, batch: int | None
) -> Iterator[tuple[list[dict[str, Any]], int]]:
    """The rows of each task as it completes, with the points per task; without
    ``batch``, the first point is planned here first and its time sets the batch."""
    with _plans_quiet():
        yield from _tasks(prep, todo, workers, scheduler, batch)


def _tasks(
    prep: PreparedSweep, todo: list, workers: int, scheduler: str | None, batch: int | None
) -> Iterator[tuple[list[dict[str, Any]], int]]:
    size = batch or 1
    if todo and batch is None:  # the first point, here: how long a point takes
        t0 = time.perf_counter()
        first = plan_batch(prep.spec, todo[:1])
        todo = todo[1:]
        size = batch_size(time.perf_counter() - t0, len(todo), workers)
        yield first, size
    for got in _results(prep, todo, workers, scheduler, size):
        yield got, size


def sweep_rows(
    prep: PreparedSweep,
    *,
    workers: int = 0,
    scheduler: str | None = None,
    batch: int | None = None,
) -> list[dict[str, Any]]:
    """Every row of ``prep``, in point then strategy order, kept in memory (no file):
    planned as :func:`run_sweep` plans them."""
    todo, _ = _todo(prep, _empty(prep))
    progress, rows = _Progress(len(todo)), []
    for got, _size in _execute(prep, todo, workers, scheduler, batch):
        rows.extend(got)
        progress.add(len(got) // len(prep.spec.strategies))
    order = {s: i for i, s in enumerate(prep.spec.strategies)}
    return sorted(rows, key=lambda r: (r["point"], order[r["strategy"]]))


def run_sweep(
    prep: PreparedSweep,
    out: str | Path,
    *,
    resume: bool = False,
    workers: int = 0,
    scheduler: str | None = None,
    batch: int | None = None,
) -> SweepSummary:
    """Plan every point of ``prep`` not yet in ``out`` and write the rows to ``out``.

    ``workers=0`` (and no ``scheduler``) plans in this process; otherwise a Dask
    :class:`~distributed.LocalCluster` of ``workers`` processes (one thread each), or
    the cluster at ``scheduler``, plans the batches. ``batch`` points per task; default
    :func:`batch_size` of the time of the first point (planned here, its rows kept).
    ``out`` is a valid file of the rows so far at every moment; on Ctrl-C (or any
    exception) the rows that came in are written before it propagates.
    """
    old = _resumed(prep, out) if resume and Path(out).exists() else _empty(prep)
    # the kept rows in this sweep's schema (its metadata: strategies, version)
    todo, kept = _todo(prep, old.select(_empty(prep).schema.names).cast(_empty(prep).schema))
    skipped = len(prep.points) - len(todo)
    writer, progress = _Writer(prep, out, kept), _Progress(len(todo))
    t0 = time.perf_counter()
    size, tasks = batch or 1, 0
    try:
        for got, size in _execute(prep, todo, workers, scheduler, batch):  # noqa: B007
            writer.add(got)
            progress.add(len(got) // len(prep.spec.strategies))
            tasks += 1
    finally:
        writer.flush()
    seconds = time.perf_counter() - t0
    status = writer.table.column("status").to_pylist()
    failed = sum(s != "ok" for s in status)
    planned = len(prep.points) - skipped
    return SweepSummary(
        len(prep.points), planned, skipped, len(status), failed, seconds, workers, size, tasks
    )
