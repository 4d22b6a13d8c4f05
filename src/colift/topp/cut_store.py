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
    coefficients of ``u``, ``x`` and ``1``, (N, width) each (:meth:`rows`: views, valid
    until the next addition; the solver hands out copies). The columns are kept in
    buffers that grow by doubling, so an addition writes its rows only.

    With ``d2`` (``2Δ_i``, (N − 1,): interpolation) the store also keeps each row
    written in the previous stage's variables, ``gu + 2Δ_{i−1} gx``, ``gx``, ``g0``
    (:meth:`ahead`: the part :func:`~colift.topp.rows.with_rows_ahead` adds, the same
    numbers), kept up with every addition instead of formed again each time."""

    def __init__(self, N: int, d2: np.ndarray | None = None) -> None:
        self._g = _trivial(N, 0)
        self._a = _trivial(N, 0)  # (interpolation only)
        self.width = 0
        self.count = np.zeros(N, dtype=int)
        #: how many rows were added (seed included): the version of the rows
        self.added = 0
        self.d2 = d2

    @property
    def g(self) -> tuple[np.ndarray, ...]:
        """The coefficients of ``u``, ``x``, ``1`` of the rows, (N, width) views."""
        return tuple(b[:, : self.width] for b in self._g)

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
        N, F = rows.shape[:2]
        self._g = _trivial(N, 2 * F)
        for c in range(3):
            self._g[c][:, :F] = rows[..., c]
        self.width = F
        self.count[:] = F
        self.added += N * F
        if self.d2 is not None:
            gu, gx, g0 = (b[:, :F] for b in self._g)
            d2 = self.d2[:, None]
            self._a = _trivial(N, 2 * F)
            self._a[0][:-1, :F] = gu[1:] + d2 * gx[1:]
            self._a[1][:-1, :F] = gx[1:]
            self._a[2][:-1, :F] = g0[1:]

    def add(self, st: np.ndarray, rows: np.ndarray) -> int:
        """Add ``rows[t]`` (coefficients of ``(u, x, 1)``) to stage ``st[t]``; returns
        how many."""
        if not st.size:
            return 0
        slot = self.count[st] + slots(st)
        width = max(int(slot.max()) + 1, self.width)
        if width > self._g[0].shape[1]:
            cap = max(width, 2 * self._g[0].shape[1])
            self._g = _grown(self._g, cap, self.width)
            if self.d2 is not None:
                self._a = _grown(self._a, cap, self.width)
        for c in range(3):
            self._g[c][st, slot] = rows[:, c]
        if self.d2 is not None:
            prev, shifted = self._shifted(st, rows)
            for c in range(3):
                self._a[c][prev, slot[st >= 1]] = shifted[:, c]
        self.width = width
        self.count += np.bincount(st, minlength=self.count.size)
        self.added += int(st.size)
        return int(st.size)

    def rows(self) -> Rows:
        gu, gx, g0 = self.g
        return Rows(gu=gu, gx=gx, g0=g0)

    def ahead(self) -> Rows:
        """Each stage's next point's rows in its own variables (the last: trivial)."""
        gu, gx, g0 = (b[:, : self.width] for b in self._a)
        return Rows(gu=gu, gx=gx, g0=g0)


def _trivial(N: int, cap: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Buffers of ``cap`` trivial rows ``0 u + 0 x − 1 ≤ 0`` per stage."""
    return np.zeros((N, cap)), np.zeros((N, cap)), np.full((N, cap), -1.0)


def _grown(
    g: tuple[np.ndarray, ...], cap: int, width: int
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Buffers of ``cap`` columns holding the first ``width`` of ``g``, the rest trivial."""
    out = _trivial(g[0].shape[0], cap)
    for new, old in zip(out, g, strict=True):
        new[:, :width] = old[:, :width]
    return out
