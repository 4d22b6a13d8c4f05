"""Time-optimal path parameterisation by reachability analysis (TOPP-RA) on rows.

The stage rows ``gu u + gx x + g0 ≤ 0`` of every grid point are given; their stage LPs
are solved exactly by half-line intersection (:mod:`colift.topp.passes`, compiled or in
pure Python, bitwise the same), inside the admissible interval of
:func:`~colift.topp.interval.x_interval`, by the one TOPP-RA driver
(:func:`~colift.topp.driver.run_reachability`). A refined plan's grid need not be
uniform: it inserts points where the continuous-time check asks for them.
"""

from __future__ import annotations

import numpy as np

from .. import native
from .driver import gc_paused, run_reachability
from .interval import x_interval
from .passes import RowsPasses
from .profile import Profile
from .rows import Rows, checked_cap, checked_number, checked_rows, with_rows_ahead

__all__ = ["reachability"]


@gc_paused
def reachability(
    rows: Rows,
    s: np.ndarray,
    *,
    x_start: float = 0.0,
    x_end: float = 0.0,
    x_cap: float = 1e4,
    interval: tuple[np.ndarray, np.ndarray] | None = None,
    ahead: bool = False,
    backend: native.Backend | None = None,
) -> Profile:
    """Rest-to-rest (or given boundary speeds) TOPP-RA on one-sided stage rows.

    Parameters
    ----------
    rows
        ``gu u + gx x + g0 ≤ 0`` at each grid point, (N, m).
    s
        The grid, strictly increasing, (N,); uniform or not.
    x_start, x_end
        ``ṡ²`` at ``s = 0`` and ``s = 1`` [1/s²].
    x_cap
        Upper bound on ``ṡ²`` where nothing else bounds it [1/s²].
    interval
        ``x_interval`` of the stage rows if the caller has it already (with ``ahead``:
        of ``with_rows_ahead(rows, Δ)``, whose x-only rows it alone enforces).
    ahead
        Stage ``i`` also enforces the rows of point ``i + 1`` with its own ``s̈``:
        ``rows_{i+1}(u_i, x_i + 2Δ_i u_i) ≤ 0`` (toppra's *interpolation*
        discretisation), so every row holds at both ends of every interval. Default:
        *collocation*, the rows of point ``i`` only.
    backend
        ``"c"``: the compiled passes (:mod:`colift.native`); ``"python"``: the same
        passes in pure Python, bitwise the same result; default (``None``): the
        compiled ones where they were built at install, else Python.
    """
    rows = checked_rows(rows, "reachability")
    x_cap = checked_cap(x_cap, "reachability")
    s = _checked_grid(s, rows.gu.shape[0])
    delta = np.diff(s)
    x_start = checked_number(x_start, "x_start (ṡ²)", "reachability", positive=False)
    x_end = checked_number(x_end, "x_end (ṡ²)", "reachability", positive=False)
    if ahead:
        rows = with_rows_ahead(rows, delta)
    if interval is None:
        interval = x_interval(rows, x_cap, backend=backend)
    compiled = native.backend(backend, "reachability") == "c"
    passes = RowsPasses(rows, delta, compiled)
    return run_reachability(passes, s, interval, x_start=x_start, x_end=x_end, x_cap=x_cap)


def _checked_grid(s: np.ndarray, points: int) -> np.ndarray:
    """``s`` as float64 if it is a finite, strictly increasing grid of ``points ≥ 2``
    points (one per point of the rows), else ``ValueError``."""
    s = np.asarray(s, dtype=np.float64)
    N = s.shape[0] if s.ndim == 1 else -1
    if N < 2 or N != points:
        raise ValueError(
            f"reachability: s must have one point per point of the rows ({points}), "
            f"at least 2; got shape {s.shape}"
        )
    if not np.all(np.isfinite(s)):
        raise ValueError(f"reachability: s must be finite; got {float(s[~np.isfinite(s)][0])!r}")
    delta = np.diff(s)
    if not np.all(delta > 0):
        i = int(np.flatnonzero(~(delta > 0))[0])
        raise ValueError(
            f"reachability: s must be strictly increasing; s[{i}] = {float(s[i])!r}, "
            f"s[{i + 1}] = {float(s[i + 1])!r}"
        )
    return s
