"""Studies of a cell over many plans: parameter sweeps and layout search (issue 22).

- :mod:`.paths`: dotted FIELD paths into a scenario's document (``object.mass``,
  ``robots.right.base.0``), read, set and checked;
- :mod:`.specs`: the values of a ``--vary`` (a grid, a list, or quasi-random samples);
- :mod:`.point`: the pure function a worker runs on a batch of points, one row per
  point and strategy;
- :mod:`.table`: the rows' columns and their Parquet file, rewritten atomically;
- :mod:`.run`: the points planned serially or on Dask, written as they come in;
- :mod:`.layout`: the fastest layout over free fields (a space-filling sweep, then a
  local search).
"""

from __future__ import annotations

from .paths import document_of, field_kind, scenario_with
from .point import SweepSpec, plan_batch
from .run import SweepSummary, run_sweep
from .specs import Axis, parse_vary, sweep_points

__all__ = [
    "Axis",
    "SweepSpec",
    "SweepSummary",
    "document_of",
    "field_kind",
    "parse_vary",
    "plan_batch",
    "run_sweep",
    "scenario_with",
    "sweep_points",
]
