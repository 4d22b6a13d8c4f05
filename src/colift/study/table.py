"""A sweep's rows as a Parquet file (pyarrow): its columns, writing and reading back.

The file is rewritten whole, atomically (:func:`colift.files.atomic_write_bytes`), each
time a chunk of rows comes in: at every moment it is a complete, valid file of the rows
so far, which Ctrl-C, a crash or ``--resume`` can rely on. Its schema metadata holds the
scenario's name and the varied fields (key ``colift.sweep``, JSON).
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from ..errors import ResultFileError
from ..files import atomic_write_bytes
from .point import RESULT_COLUMNS

__all__ = [
    "META_KEY",
    "columns",
    "in_order",
    "read_rows",
    "read_table",
    "rows_table",
    "write_table",
]

#: the schema metadata key of a sweep file
META_KEY = b"colift.sweep"

_TYPES = {
    "point": "int64",
    "strategy": "string",
    "traversal_time": "float64",
    "status": "string",
    "message": "string",
    "binding_joint": "string",
    "peak_torque_use": "float64",
    "peak_velocity_use": "float64",
    "max_internal_force": "float64",
    "min_clearance": "float64",
    "plan_time": "float64",
}


def columns(fields: Sequence[str]) -> list[str]:
    """Every column, in order: the varied fields (named by their paths), ``point``,
    ``strategy``, then :data:`~colift.study.point.RESULT_COLUMNS`."""
    return [*fields, "point", "strategy", *RESULT_COLUMNS]


def _schema(fields: Sequence[str], integer: Sequence[bool], meta: dict[str, Any]) -> Any:
    import pyarrow as pa

    kinds = [pa.int64() if i else pa.float64() for i in integer]
    cols = [pa.field(f, k) for f, k in zip(fields, kinds, strict=True)]
    cols += [pa.field(c, getattr(pa, _TYPES[c])()) for c in ("point", "strategy", *RESULT_COLUMNS)]
    return pa.schema(cols, metadata={META_KEY: json.dumps(meta).encode()})


def rows_table(
    rows: Sequence[dict[str, Any]],
    fields: Sequence[str],
    integer: Sequence[bool],
    meta: dict[str, Any],
) -> Any:
    """The rows as a :class:`pyarrow.Table` of :func:`columns` (missing values null)."""
    import pyarrow as pa

    schema = _schema(fields, integer, meta)
    data = {c: [r.get(c) for r in rows] for c in schema.names}
    return pa.Table.from_pydict(data, schema=schema)


def write_table(path: str | Path, table: Any, field: str = "--out") -> None:
    """Write ``table`` to ``path`` as Parquet, atomically (never half a file)."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    sink = pa.BufferOutputStream()
    pq.write_table(table, sink)
    atomic_write_bytes(path, sink.getvalue().to_pybytes(), field)


def in_order(table: Any, strategies: Sequence[str]) -> Any:
    """``table``'s rows by point, then in the order of ``strategies`` (others last)."""
    import numpy as np

    order = {s: i for i, s in enumerate(strategies)}
    strat = [order.get(s, len(order)) for s in table.column("strategy").to_pylist()]
    point = table.column("point").to_numpy(zero_copy_only=False)
    return table.take(np.lexsort((np.array(strat, dtype=np.int64), point)))


def read_table(path: str | Path, field: str = "--out") -> tuple[Any, dict]:
    """A sweep file as a :class:`pyarrow.Table`, and its metadata.

    Raises
    ------
    ResultFileError
        If the file cannot be read, is no Parquet file, or is no sweep's.
    """
    import pyarrow as pa
    import pyarrow.parquet as pq

    try:
        table = pq.read_table(path)
    except (OSError, pa.ArrowException) as exc:
        why = (str(exc).strip().splitlines() or [type(exc).__name__])[0]
        raise ResultFileError(f"{field}: cannot read {str(path)!r}: {why}") from None
    raw = (table.schema.metadata or {}).get(META_KEY)
    if raw is None:
        raise ResultFileError(f"{field}: {str(path)!r} is not a colift sweep file")
    try:
        meta = json.loads(raw)
    except ValueError:
        raise ResultFileError(f"{field}: {str(path)!r} has unreadable sweep metadata") from None
    if not isinstance(meta, dict) or not isinstance(meta.get("fields"), list):
        raise ResultFileError(f"{field}: {str(path)!r} has no list of fields in its metadata")
    missing = [c for c in columns(meta["fields"]) if c not in table.column_names]
    if missing:
        raise ResultFileError(f"{field}: {str(path)!r} lacks the columns {missing}")
    return table, meta


def read_rows(
    path: str | Path, field: str = "--out", max_rows: int | None = None
) -> tuple[list[dict[str, Any]], dict]:
    """The rows of a sweep file as dicts, and its metadata; a file of more than
    ``max_rows`` rows is refused (dicts take about 1 kB a row)."""
    table, meta = read_table(path, field)
    if max_rows is not None and table.num_rows > max_rows:
        raise ResultFileError(
            f"{field}: {str(path)!r} has {table.num_rows} rows, more than the {max_rows} "
            "this reads at once; select the rows first (pyarrow, DuckDB)"
        )
    return table.to_pylist(), meta
