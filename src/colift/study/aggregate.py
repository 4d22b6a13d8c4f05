"""What a sweep's figures show, computed on its rows: T against some fields (the best
over the others) and the Pareto front of T against another column."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

__all__ = ["best_over", "failures", "pareto_front"]


def best_over(
    rows: Sequence[dict[str, Any]], keep: Sequence[str], strategy: str
) -> dict[tuple[Any, ...], float]:
    """The smallest ok ``traversal_time`` of ``strategy`` at each value of the ``keep``
    fields (over every value of the other fields); a value where no plan is ok is absent."""
    out: dict[tuple[Any, ...], float] = {}
    for r in rows:
        if r["strategy"] != strategy or r["status"] != "ok" or r["traversal_time"] is None:
            continue
        k = tuple(r[f] for f in keep)
        out[k] = min(out.get(k, np.inf), r["traversal_time"])
    return out


def failures(
    rows: Sequence[dict[str, Any]], keep: Sequence[str], strategy: str
) -> dict[str, list[tuple[Any, ...]]]:
    """By status, the values of the ``keep`` fields where no plan of ``strategy`` is ok."""
    ok = set(best_over(rows, keep, strategy))
    out: dict[str, list[tuple[Any, ...]]] = {}
    for r in rows:
        k = tuple(r[f] for f in keep)
        if r["strategy"] == strategy and r["status"] != "ok" and k not in ok:
            seen = out.setdefault(r["status"], [])
            if k not in seen:
                seen.append(k)
    return out


def pareto_front(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """Indices of the points no other point dominates (smaller or equal in both ``x``
    and ``y``, smaller in one), by increasing ``x``. Shape (K,)."""
    x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
    order = np.lexsort((y, x))  # by x, then y
    front, best = [], np.inf
    for i in order:
        if y[i] < best:
            front.append(i)
            best = y[i]
    return np.array(front, dtype=int)
