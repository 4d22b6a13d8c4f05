"""The TOPP-RA driver, one for every stage solver.

Collocation on the grid: the rows of stage ``i`` act on ``(u_i, x_i)`` and
``x_{i+1} = x_i + 2Δ_i u_i`` with ``Δ_i = s_{i+1} − s_i`` (the grid need not be uniform).
Backward pass: controllable sets ``K_i = [lo_i, hi_i]`` from ``K_{N−1} = {x_end}``.
Forward pass: at each stage the greedy (largest) ``u_i`` that keeps ``x_{i+1}`` in
``K_{i+1}``, from ``x_start``.

:func:`run_reachability` checks the boundaries, runs the two passes of a
:class:`Passes` (the half-line passes of :mod:`colift.topp.passes`, compiled or in
Python; the stage LPs of :mod:`colift.topp.stage_lp`) and says where and why a profile
fails. The passes do the per-stage work; the driver only what is once per grid.
"""

from __future__ import annotations

import functools
import gc
from collections.abc import Callable
from typing import ParamSpec, Protocol, TypeVar

import numpy as np

from .profile import Profile, traversal_times

__all__ = ["Passes", "gc_paused", "rel_tol", "run_reachability"]

P = ParamSpec("P")
R = TypeVar("R")


def rel_tol(v: float) -> float:
    """The room round-off is given around ``v``: ``1e-9`` of it, at least ``1e-9``."""
    return 1e-9 * max(1.0, abs(v))


def gc_paused(fn: Callable[P, R]) -> Callable[P, R]:
    """Run ``fn`` with the cyclic garbage collector paused.

    The reachability loops build many small lists that the collector would otherwise
    scan over and over, which costs more than the work.
    """

    @functools.wraps(fn)
    def wrapper(*args: P.args, **kwargs: P.kwargs) -> R:
        was = gc.isenabled()
        gc.disable()
        try:
            return fn(*args, **kwargs)
        finally:
            if was:
                gc.enable()

    return wrapper


class Passes(Protocol):
    """The two sequential passes of TOPP-RA on one grid, with the stage LPs of one
    stage solver."""

    def backward(
        self, xmin: np.ndarray, xmax: np.ndarray, x_end: float
    ) -> tuple[np.ndarray, np.ndarray, int]:
        """``(K_lo, K_hi, lost)``: the controllable sets (N,) inside the admissible
        ``[xmin, xmax]`` (capped), ending at ``x_end``, and the stage where
        controllability was lost (no admissible ``s̈`` reaches ``K_{i+1}``), or −1."""
        ...

    def forward(
        self, K_lo: np.ndarray, K_hi: np.ndarray, x0: float, xmax: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray]:
        """``(x (N,), u (N − 1,))``: the greedy pass from ``x0 ∈ K_0`` through the
        controllable sets of :meth:`backward` (``xmax`` as there)."""
        ...


def run_reachability(
    passes: Passes,
    s: np.ndarray,
    interval: tuple[np.ndarray, np.ndarray],
    *,
    x_start: float,
    x_end: float,
    x_cap: float,
) -> Profile:
    """TOPP-RA on the grid ``s`` (N,) from ``ṡ² = x_start`` to ``ṡ² = x_end``.

    ``interval`` is ``(xmin, xmax)`` of admissible ``ṡ²`` per point (``xmax`` uncapped:
    ``x_cap`` caps it here and marks where it alone bounds ``ṡ``). Infeasible profiles
    name the first point that fails: no admissible speed, the end speed not
    admissible, controllability lost, the start speed not controllable, or a panel
    that cannot leave rest.
    """
    xmin, xmax_raw = interval
    capped = xmax_raw >= x_cap
    xmax = np.minimum(xmax_raw, x_cap)
    limits = (xmin, xmax, capped)
    bad = _inadmissible(s, xmin, xmax, x_end)
    if bad is not None:
        return Profile.infeasible(*bad, *limits)
    K_lo, K_hi, lost = passes.backward(xmin, xmax, x_end)
    if lost >= 0:
        return Profile.infeasible(
            f"controllability lost at s={s[lost]:.6g}: no admissible s̈ reaches the "
            "controllable set ahead",
            float(s[lost]),
            *limits,
            K_lo,
            K_hi,
        )
    if not (K_lo[0] - rel_tol(x_start) <= x_start <= K_hi[0] + rel_tol(x_start)):
        return Profile.infeasible(
            f"start speed ṡ={np.sqrt(x_start):.6g} is not controllable "
            f"(controllable ṡ at s=0 is [{np.sqrt(K_lo[0]):.6g}, "
            f"{np.sqrt(K_hi[0]):.6g}])",
            float(s[0]),
            *limits,
            K_lo,
            K_hi,
        )
    x0 = min(max(x_start, float(K_lo[0])), float(K_hi[0]))
    x, u = passes.forward(K_lo, K_hi, x0, xmax)
    t = traversal_times(s, x)
    if not np.isfinite(t[-1]):
        k = int(np.flatnonzero(~np.isfinite(t))[0]) - 1
        return Profile.infeasible(
            f"the panel cannot leave rest near s={s[k]:.6g} (ṡ = 0 on consecutive grid points)",
            float(s[k]),
            *limits,
            K_lo,
            K_hi,
        )
    return Profile("ok", "time-optimal profile found", None, x, u, K_lo, K_hi, xmin, xmax, capped)


def _inadmissible(
    s: np.ndarray, xmin: np.ndarray, xmax: np.ndarray, x_end: float
) -> tuple[str, float] | None:
    """``(message, s)`` of the first point with no admissible speed, or of the end
    point if ``x_end`` is not admissible there; ``None`` if neither."""
    empty = np.flatnonzero(xmin > xmax + 1e-9 * np.maximum(1.0, np.abs(xmax)))
    if empty.size:
        i = int(empty[0])
        return (
            f"no admissible speed at s={s[i]:.6g}: the torque limits cannot be met at any ṡ",
            float(s[i]),
        )
    lo, hi = float(xmin[-1]), float(xmax[-1])
    if not (lo - rel_tol(x_end) <= x_end <= hi + rel_tol(x_end)):
        return (
            f"end speed ṡ={np.sqrt(x_end):.6g} is not admissible at s=1 "
            f"(admissible ṡ there is [{np.sqrt(max(lo, 0.0)):.6g}, {np.sqrt(hi):.6g}])",
            float(s[-1]),
        )
    return None
