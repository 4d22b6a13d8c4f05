"""Rows that share their η-coefficients: a payload set's (issue 19), each joint's rows one
group of one coefficient, up to sign (:func:`row_groups`). The cut solver of
:mod:`colift.topp.envelope` and the min-norm η of a payload set work on the groups.
"""

from __future__ import annotations

import threading
from typing import Any

import numpy as np

from .rows import BoxRows

__all__ = ["row_groups"]


def row_groups(box: BoxRows) -> list[list[tuple[int, int]]]:
    """The rows of ``box`` with the same η-coefficients at every point, up to sign:
    groups of ``(row, ±1)`` in the order of their first rows (equal as numbers, so
    ``−0.0`` equals ``0.0``; a row joins the group whose first row it equals, else the
    one whose first row it negates, else starts one).

    Each new group's first row is compared with the rows not yet placed, at a few
    points first and at every point only where those agree. The groups of the last few
    coefficient arrays are remembered by identity (a plan's stage solver and its η
    share one; a tightening replan keeps it)."""
    D = box.D
    key = (id(D), D.shape, D.strides, D.__array_interface__["data"][0])
    with _GROUPS_LOCK:
        got = _GROUPS.get(key)
    if got is not None and got[0] is D:
        return [list(g) for g in got[1]]
    groups = _row_groups(D, box)
    with _GROUPS_LOCK:
        while len(_GROUPS) >= 4:
            _GROUPS.pop(next(iter(_GROUPS)))
        _GROUPS[key] = (D, tuple(tuple(g) for g in groups))  # (D kept: its id stays its own)
    return groups


#: the groups of the last few η-coefficient arrays (:func:`row_groups`), by identity
_GROUPS: dict[tuple[Any, ...], tuple[np.ndarray, tuple[tuple[tuple[int, int], ...], ...]]] = {}
_GROUPS_LOCK = threading.Lock()


def _row_groups(D: np.ndarray, box: BoxRows) -> list[list[tuple[int, int]]]:
    """:func:`row_groups` of ``box`` (its ``D``), formed."""
    N, m, k = D.shape
    if np.isnan(D).any():  # NaN is not equal to itself: as bytes, as written first
        return _row_groups_by_bytes(box)
    probe = D[np.unique(np.linspace(0, N - 1, min(N, 4)).astype(int))]  # (p, m, k)
    free = np.ones(m, dtype=bool)
    groups: list[list[tuple[int, int]]] = []
    for r in range(m):
        if not free[r]:
            continue
        free[r] = False
        members = [(r, 1)]
        for sign in (1, -1):
            ref = sign * probe[:, r : r + 1, :]
            cand = np.flatnonzero(free & np.all(probe == ref, axis=(0, 2)))
            if cand.size:
                same = np.all(D[:, cand, :] == sign * D[:, r : r + 1, :], axis=(0, 2))
                members += [(int(c), sign) for c in cand[same]]
                free[cand[same]] = False
        groups.append(sorted(members))
    return groups


def _row_groups_by_bytes(box: BoxRows) -> list[list[tuple[int, int]]]:
    """:func:`row_groups` by the rows' bytes (``−0.0`` made ``0.0``)."""
    N, m, k = box.D.shape
    flat = np.ascontiguousarray(np.swapaxes(box.D, 0, 1)).reshape(m, N * k) + 0.0
    seen: dict[bytes, int] = {}
    groups: list[list[tuple[int, int]]] = []
    for r in range(m):
        g = seen.get(flat[r].tobytes())
        sign = 1
        if g is None:
            g, sign = seen.get((0.0 - flat[r]).tobytes()), -1
        if g is None:
            seen[flat[r].tobytes()] = len(groups)
            groups.append([(r, 1)])
        else:
            groups[g].append((r, sign))
    return groups
