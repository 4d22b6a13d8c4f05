"""The cutting planes found so far, per stage (:class:`CutStore`), for
:class:`~colift.topp.envelope.CutStages`."""

from __future__ import annotations

import numpy as np

from .rows import Rows

__all__ = ["CutStore", "slots"]


def slots(st: np.ndarray) -> np.ndarray:
    """Each entry's rank among the equal entries of ``st`` before it (t,)."""
    if not st.size:
        return np.zeros(0, dtype=int)
    order = np.argsort(st, kind="stable")
    s = st[order]
    start = np.r_[True, s[1:] != s[:-1]]
    rank = np.arange(s.size) - np.maximum.accumulate(np.where(start, np.arange(s.size), 0))
    out = np.empty_like(rank)
    out[order] = rank
    return out


class CutStore:
    """Rows per stage, padded to one width with the trivial row ``−1 ≤ 0``: the
    coefficients of ``u``, ``x`` and ``1``, (N, width) each. An addition makes new
    arrays, so the :class:`Rows` handed out (no copies) never change.

    With ``d2`` (``2Δ_i``, (N − 1,): interpolation) the store also keeps each row
    written in the previous stage's variables, ``gu + 2Δ_{i−1} gx``, ``gx``, ``g0``
    (:meth:`ahead`: the part :func:`~colift.topp.rows.with_rows_ahead` adds, the same
    numbers), kept up with every addition instead of formed again each time."""

    def __init__(self, N: int, d2: np.ndarray | None = None) -> None:
        self.g = tuple(np.zeros((N, 0)) for _ in range(3))
        self.a = self.g
        self.count = np.zeros(N, dtype=int)
        self.d2 = d2

    def _shifted(self, st: np.ndarray, rows: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The stages ``st − 1`` of the rows of stages ``st ≥ 1`` and those rows written
        there."""
        assert self.d2 is not None
        keep = st >= 1
        prev = st[keep] - 1
        r = rows[keep]
        out = np.empty_like(r)
        out[:, 0] = r[:, 0] + self.d2[prev] * r[:, 1]
        out[:, 1], out[:, 2] = r[:, 1], r[:, 2]
        return prev, out

    def seed(self, rows: np.ndarray) -> None:
        """Start with ``rows`` (N, F, 3): ``F`` rows at every stage (no rows yet)."""
        self.g = tuple(np.ascontiguousarray(rows[..., c], dtype=float) for c in range(3))
        self.count[:] = rows.shape[1]
        if self.d2 is not None:
            gu, gx, g0 = self.g
            d2 = self.d2[:, None]
            last = np.zeros((1, gu.shape[1]))
            self.a = (
                np.concatenate([gu[1:] + d2 * gx[1:], last]),
                np.concatenate([gx[1:], last]),
                np.concatenate([g0[1:], last - 1.0]),
            )

    def add(self, st: np.ndarray, rows: np.ndarray) -> int:
        """Add ``rows[t]`` (coefficients of ``(u, x, 1)``) to stage ``st[t]``; returns
        how many."""
        if not st.size:
            return 0
        slot = self.count[st] + slots(st)
        N, w = self.g[0].shape
        width = max(int(slot.max()) + 1, w)
        self.g = _widened(self.g, width, st, slot, rows)
        if self.d2 is not None:
            prev, shifted = self._shifted(st, rows)
            self.a = _widened(self.a, width, prev, slot[st >= 1], shifted)
        np.add.at(self.count, st, 1)
        return int(st.size)

    def rows(self) -> Rows:
        return Rows(gu=self.g[0], gx=self.g[1], g0=self.g[2])

    def ahead(self) -> Rows:
        """Each stage's next point's rows in its own variables (the last: trivial)."""
        return Rows(gu=self.a[0], gx=self.a[1], g0=self.a[2])


def _widened(
    g: tuple[np.ndarray, ...], width: int, st: np.ndarray, slot: np.ndarray, rows: np.ndarray
) -> tuple[np.ndarray, ...]:
    """New arrays of ``width`` columns holding ``g`` and ``rows[t]`` at ``(st[t],
    slot[t])``, the rest padded with the trivial row."""
    N, w = g[0].shape
    out = []
    for c, old in enumerate(g):
        new = np.full((N, width), -1.0 if c == 2 else 0.0)
        new[:, :w] = old
        new[st, slot] = rows[:, c]
        out.append(new)
    return tuple(out)
