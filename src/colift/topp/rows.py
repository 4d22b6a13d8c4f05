"""Linear stage constraints in ``(u, x) = (s̈, ṡ²)``.

Two representations:

- :class:`BoxRows`: ``lo(x) ≤ A u + Bx x + C + D η ≤ hi(x)``, the natural form of
  joint torques (eq. 21) and of the ``[limits]`` of the scenario. The bounds are
  affine in ``x`` (they are constant unless viscous friction is linearised).
- :class:`Rows`: one-sided rows ``gu u + gx x + g0 ≤ 0``, what the MVC and the
  reachability analysis consume.

A box becomes rows either with ``η`` fixed (:func:`fix_eta`, strategies ``none`` and
``fuzzy``) or with ``η`` eliminated exactly (:func:`~colift.topp.eliminate.eliminate_eta`,
strategy ``optimal``). Rows split into bounds on ``u`` affine in ``x`` and ``x``-only
rows (:func:`bound_lines`), the form the half-line stage solvers work on.
"""

from __future__ import annotations

import numbers
from dataclasses import dataclass

import numpy as np

from .. import native

__all__ = [
    "ZERO_INERTIA_TOL",
    "BoxRows",
    "Rows",
    "bound_lines",
    "box_to_rows",
    "checked_cap",
    "checked_number",
    "checked_rows",
    "fix_eta",
    "sddot_bounds",
    "sddot_bounds_at",
    "with_rows_ahead",
]

#: ``|gu|`` below this fraction of the row's scale marks a zero-inertia row.
ZERO_INERTIA_TOL = 1e-10


@dataclass(frozen=True)
class Rows:
    """One-sided rows ``gu·s̈ + gx·ṡ² + g0 ≤ 0``, each of shape (N, m)."""

    gu: np.ndarray
    gx: np.ndarray
    g0: np.ndarray

    @property
    def m(self) -> int:
        return int(self.gu.shape[1])

    @staticmethod
    def stack(*parts: Rows) -> Rows:
        return Rows(
            gu=np.concatenate([p.gu for p in parts], axis=1),
            gx=np.concatenate([p.gx for p in parts], axis=1),
            g0=np.concatenate([p.g0 for p in parts], axis=1),
        )

    def slack(self, u: np.ndarray, x: np.ndarray) -> np.ndarray:
        """``−(gu u + gx x + g0)``: non-negative where satisfied, (N, m)."""
        return -(self.gu * u[:, None] + self.gx * x[:, None] + self.g0)


def checked_rows(rows: Rows, where: str) -> Rows:
    """``rows`` as float64 arrays of one shape (N, m), or ``ValueError`` naming ``where``.

    The compiled and the Python stage solvers must see the same numbers: integer and
    float32 rows are converted once here; complex rows, NaN entries and mismatched
    shapes are refused (``±inf`` is allowed: it makes a row inactive or impossible).
    """
    out = []
    for name in ("gu", "gx", "g0"):
        a = np.asarray(getattr(rows, name))
        if np.iscomplexobj(a) or not (np.issubdtype(a.dtype, np.number) or a.dtype == bool):
            raise ValueError(f"{where}: rows.{name} must be real numbers; got dtype {a.dtype}")
        a = np.ascontiguousarray(a, dtype=np.float64)
        if a.ndim != 2:
            raise ValueError(f"{where}: rows.{name} must be (N, m); got shape {a.shape}")
        if np.isnan(a).any():
            i, j = np.argwhere(np.isnan(a))[0]
            raise ValueError(f"{where}: rows.{name} is NaN at point {i}, row {j}")
        out.append(a)
    if not out[0].shape == out[1].shape == out[2].shape:
        shapes = ", ".join(str(a.shape) for a in out)
        raise ValueError(f"{where}: rows.gu, gx, g0 must have one shape; got {shapes}")
    if all(a is getattr(rows, n) for a, n in zip(out, ("gu", "gx", "g0"), strict=True)):
        return rows
    return Rows(gu=out[0], gx=out[1], g0=out[2])


def checked_number(v: object, name: str, where: str, positive: bool = True) -> float:
    """``v`` as a float if it is a finite real number, ``> 0`` (``positive``) or
    ``≥ 0``; else ``ValueError`` naming ``where`` and ``name``."""
    need = "> 0" if positive else "≥ 0"
    ok = isinstance(v, numbers.Real) and not isinstance(v, bool)
    f = float(v) if ok else np.nan  # type: ignore[arg-type]
    if not (np.isfinite(f) and (f > 0 if positive else f >= 0)):
        raise ValueError(f"{where}: {name} must be a finite number {need}; got {v!r}")
    return f


def checked_cap(x_cap: float, where: str) -> float:
    """``x_cap`` as a float if finite and positive, else ``ValueError`` naming ``where``."""
    return checked_number(x_cap, "x_cap", where)


@dataclass(frozen=True)
class BoxRows:
    """``mid(x) − rad(x) ≤ A u + Bx x + C + D η ≤ mid(x) + rad(x)``.

    ``mid = mid0 + mid1 x`` and ``rad = rad0 + rad1 x``. Arrays are (N, m); ``D`` is
    (N, m, k). ``labels`` names each row (e.g. ``"left.joint2"``).
    """

    A: np.ndarray
    Bx: np.ndarray
    C: np.ndarray
    D: np.ndarray
    mid0: np.ndarray
    mid1: np.ndarray
    rad0: np.ndarray
    rad1: np.ndarray
    labels: tuple[str, ...]

    @staticmethod
    def stack(*parts: BoxRows) -> BoxRows:
        cat = {
            f: np.concatenate([getattr(p, f) for p in parts], axis=1)
            for f in ("A", "Bx", "C", "D", "mid0", "mid1", "rad0", "rad1")
        }
        return BoxRows(**cat, labels=tuple(lab for p in parts for lab in p.labels))

    def select(self, cols: slice | np.ndarray) -> BoxRows:
        """The sub-box of the given rows."""
        labels = tuple(np.asarray(self.labels, dtype=object)[cols].tolist())
        return BoxRows(
            self.A[:, cols],
            self.Bx[:, cols],
            self.C[:, cols],
            self.D[:, cols],
            self.mid0[:, cols],
            self.mid1[:, cols],
            self.rad0[:, cols],
            self.rad1[:, cols],
            labels,
        )

    def value(self, u: np.ndarray, x: np.ndarray, eta: np.ndarray | None) -> np.ndarray:
        """``A u + Bx x + C (+ D η)`` per row, (N, m)."""
        y = self.A * u[:, None] + self.Bx * x[:, None] + self.C
        if eta is not None:
            y = y + np.einsum("nmk,nk->nm", self.D, eta)
        return y

    def bounds(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """``(lo, hi)`` at ``ṡ² = x``, (N, m)."""
        mid = self.mid0 + self.mid1 * x[:, None]
        rad = self.rad0 + self.rad1 * x[:, None]
        return mid - rad, mid + rad


def box_to_rows(
    y_u: np.ndarray,
    y_x: np.ndarray,
    y_0: np.ndarray,
    mid0: np.ndarray,
    mid1: np.ndarray,
    rad0: np.ndarray,
    rad1: np.ndarray,
) -> Rows:
    """``|y − mid| ≤ rad`` with everything affine in (u, x), as two one-sided rows."""
    up = Rows(gu=y_u, gx=y_x - mid1 - rad1, g0=y_0 - mid0 - rad0)
    dn = Rows(gu=-y_u, gx=-(y_x - mid1) - rad1, g0=-(y_0 - mid0) - rad0)
    return Rows.stack(up, dn)


def fix_eta(box: BoxRows, eta: np.ndarray | None) -> Rows:
    """Rows with the internal-wrench coordinates fixed (``None`` = zero), (N, 2m)."""
    C = box.C if eta is None else box.C + np.einsum("nmk,nk->nm", box.D, eta)
    return box_to_rows(box.A, box.Bx, C, box.mid0, box.mid1, box.rad0, box.rad1)


def with_rows_ahead(rows: Rows, delta: np.ndarray) -> Rows:
    """``rows`` and, at each stage ``i < N − 1``, the rows of point ``i + 1`` written in
    stage ``i``'s variables: ``gu_{i+1} u + gx_{i+1}(x + 2Δ_i u) + g0_{i+1} ≤ 0``. The
    last point has no stage ahead: its extra rows are the trivial ``−1 ≤ 0``."""
    d2 = 2.0 * delta[:, None]

    def ahead(a: np.ndarray, fill: float) -> np.ndarray:
        return np.concatenate([a, np.full((1, a.shape[1]), fill)], axis=0)

    nxt = Rows(
        gu=ahead(rows.gu[1:] + d2 * rows.gx[1:], 0.0),
        gx=ahead(rows.gx[1:], 0.0),
        g0=ahead(rows.g0[1:], -1.0),
    )
    return Rows.stack(rows, nxt)


def bound_lines(rows: Rows, pack: bool = True) -> tuple[np.ndarray, ...]:
    """Split rows into bounds on ``u`` that are affine in ``x``, and x-only rows.

    Returns ``(lp, lq, up, uq, zx, z0)``: lower bounds ``u ≥ lp + lq x``, upper bounds
    ``u ≤ up + uq x``, and zero-inertia rows ``zx x + z0 ≤ 0``; unused entries are
    inactive (``∓inf``, zeros). With ``pack`` each kind is packed to as few columns as
    the grid needs (for the sequential TOPP loop); without, every kind keeps all ``m``
    columns, which is cheaper for whole-grid array work.
    """
    gu, gx, g0 = rows.gu, rows.gx, rows.g0
    scale = np.abs(gx) + np.abs(g0) + 1.0
    zero = np.abs(gu) <= ZERO_INERTIA_TOL * scale
    safe = np.where(zero, 1.0, gu)
    p = -g0 / safe
    q = -gx / safe
    upper = (gu > 0) & ~zero
    lower = (gu < 0) & ~zero

    def packed(mask: np.ndarray, *pairs: tuple[np.ndarray, float]) -> list[np.ndarray]:
        if not pack:
            return [np.where(mask, a, fill) for a, fill in pairs]
        # per point, move the rows of this kind to the front; keep as many columns as
        # the point with the most of them needs (the rest are inactive fill values)
        width = int(mask.sum(axis=1).max(initial=0))
        order = np.argsort(~mask, axis=1, kind="stable")[:, :width]
        keep = np.take_along_axis(mask, order, axis=1)
        return [np.where(keep, np.take_along_axis(a, order, axis=1), fill) for a, fill in pairs]

    lp, lq = packed(lower, (p, -np.inf), (q, 0.0))
    up, uq = packed(upper, (p, np.inf), (q, 0.0))
    zx, z0 = packed(zero, (gx, 0.0), (g0, 0.0))
    return lp, lq, up, uq, zx, z0


def sddot_bounds(
    gu: np.ndarray,
    gx: np.ndarray,
    g0: np.ndarray,
    x: np.ndarray,
    backend: native.Backend | None = None,
) -> np.ndarray:
    """Admissible ``s̈`` range at ``ṡ² = x`` of the rows ``gu·s̈ + gx·ṡ² + g0 ≤ 0``.

    ``gu, gx, g0`` are (N, m), ``x`` is (N,). Returns (N, 2): ``[s̈_min, s̈_max]`` at
    each point (``±inf`` where no row bounds that side; ``min > max`` where ``x`` is
    not admissible).
    """
    return sddot_bounds_at(gu, gx, g0, [x], backend)[0]


def sddot_bounds_at(
    gu: np.ndarray,
    gx: np.ndarray,
    g0: np.ndarray,
    xs: list[np.ndarray],
    backend: native.Backend | None = None,
) -> list[np.ndarray]:
    """:func:`sddot_bounds` of the same rows at each ``ṡ²`` of ``xs`` ((N,) each).

    ``backend`` as for :func:`colift.topp.reachability.reachability`: compiled, a
    point at a time in one pass over its rows (:mod:`colift.native`), or in numpy,
    where what depends on the rows alone (the signs of ``gu``, the tolerance of the
    rows without ``s̈``) is formed once; the same arithmetic, bitwise the same bounds
    (up to the sign of a zero bound)."""
    if native.backend(backend, "sddot_bounds_at") == "c" and gu.ndim == 2 and gu.shape[0]:
        N, m = gu.shape
        rows = [native.f64(a) for a in (gu, gx, g0)]
        out = []
        for x in xs:
            b = np.empty((N, 2))
            native.kernels().bounds_at(N, m, *rows, native.f64(x), b)
            out.append(b)
        return out
    up, down = gu > 0, gu < 0
    # rows without s̈ (gu = 0): violated ones empty the range; no other row can be
    flat = np.where(gu == 0, -1e-9 * (1 + np.abs(g0)), -np.inf)
    out = []
    for x in xs:
        rhs = -(gx * x[:, None] + g0)
        with np.errstate(divide="ignore", invalid="ignore"):
            b = rhs / gu
        hi = np.where(up, b, np.inf).min(axis=1, initial=np.inf)
        lo = np.where(down, b, -np.inf).max(axis=1, initial=-np.inf)
        bad = np.any(rhs < flat, axis=1)
        lo = np.where(bad, np.inf, lo)
        hi = np.where(bad, -np.inf, hi)
        out.append(np.stack([lo, hi], axis=1))
    return out
