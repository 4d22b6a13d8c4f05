"""Stage solvers: one interface to the MVC and the reachability analysis (issue 10 §3).

The planner asks a :class:`StageSolver` for the admissible ``ṡ²`` at each point (the
MVC), for the TOPP-RA profile, and for the admissible ``s̈`` at the planned ``ṡ``.
Two implementations:

- :class:`RowsStages` works on one-sided rows in ``(s̈, ṡ²)``: the rows of a fixed
  ``η`` (strategies ``none``, ``fuzzy``) or the zonotope facets of
  :func:`~colift.topp.eliminate.eliminate_eta` (``optimal_method = "eliminate"``);
- :class:`~colift.topp.stage_lp.LpStages` keeps ``η`` as variables of every stage LP
  (``optimal_method = "lp"``).

Both are exact, so they give the same profile (tested to 1e-6 relative in T; measured
about 1e-15). ``"auto"`` picks by the size of the elimination, see :func:`choose_method`.
"""

from __future__ import annotations

from math import comb
from typing import Any, Literal, Protocol

import numpy as np

from .. import native
from .eliminate import NULL_SPACE_MAX_R, dedup
from .interval import prune, x_interval
from .profile import Profile
from .reachability import reachability
from .rows import BoxRows, Rows, fix_eta, sddot_bounds, with_rows_ahead

__all__ = [
    "AUTO_MAX_K",
    "AUTO_MAX_ROWS",
    "AUTO_MAX_ROWS_BIG_K",
    "METHODS",
    "Method",
    "RowsStages",
    "StageSolver",
    "choose_method",
    "eliminated_rows",
    "solver_for",
    "with_x_max",
]

Method = Literal["auto", "eliminate", "lp"]
#: the values of ``[planner] optimal_method``
METHODS: tuple[str, ...] = ("auto", "eliminate", "lp")
#: ``auto`` eliminates ``η`` while the projection has at most this many rows per point,
#: for ``k ≤ 3`` (closed-form minors) and for ``4 ≤ k ≤ AUTO_MAX_K`` where ``ν`` comes
#: from a left null space of dimension ``m' − k ≤``
#: :data:`~colift.topp.eliminate.NULL_SPACE_MAX_R` (closed-form minors again); with a
#: larger null space (LAPACK minors, 10x dearer per row) the LPs always win. Crossovers
#: measured at N = 1001 with the compiled passes (bench_stage_solvers.py, table 2):
#: k = 3 between 252 and 420 rows, k = 6 above 240 rows (the next case, 660 rows, needs
#: LAPACK minors and is 10x slower than the LPs).
AUTO_MAX_ROWS = 300
AUTO_MAX_ROWS_BIG_K = 250
#: ``auto`` eliminates only up to this many internal-wrench coordinates: the ones the
#: elimination is tested at against the LPs (k ≤ 12: three robots with w = 6, five
#: with w = 3; ``tests/test_stage_lp.py``). Before this session's scale-free rank test it
#: was 10: the old test (``‖ν‖ > 1e-9‖D‖^k``) dropped genuine facets at k = 11, 12
AUTO_MAX_K = 12
#: stage rows beyond this many are pruned to the envelope before the Python reachability
#: pass (the compiled one needs no pruning)
PRUNE_ABOVE = 64


class StageSolver(Protocol):
    """What the planner needs from the stage LPs of one set of rows on one grid."""

    #: ``"rows"``, ``"eliminate"`` or ``"lp"``
    name: str

    @property
    def rows(self) -> int:
        """One-sided rows per point the solver works on (a size, for the result)."""
        ...

    def interval(self, x_cap: float, lower: bool = True) -> tuple[np.ndarray, np.ndarray]:
        """``(xmin, xmax)`` of admissible ``ṡ²`` per point, (N,) each (eq. 24).

        ``xmax = x_cap`` where nothing else bounds it; ``xmin > xmax`` where nothing is
        admissible. With ``lower=False`` ``xmin`` need only be a lower bound.
        """
        ...

    def reachability(
        self,
        s: np.ndarray,
        *,
        x_start: float = 0.0,
        x_end: float = 0.0,
        x_cap: float = 1e4,
        interval: tuple[np.ndarray, np.ndarray] | None = None,
    ) -> Profile:
        """The TOPP-RA profile on the grid ``s`` (N,), uniform or not."""
        ...

    def u_range(self, x: np.ndarray) -> np.ndarray:
        """Admissible ``s̈`` ``[min, max]`` at ``ṡ² = x`` per point, (N, 2)."""
        ...

    def last_u(self, x_last: float, u_prev: float) -> float:
        """An admissible ``s̈`` at the last point, as close to ``u_prev`` as allowed."""
        ...


def with_x_max(rows: Rows, x_max: np.ndarray | None) -> Rows:
    """``rows`` and the row ``x ≤ x_max`` (per point, (N,)) if given."""
    if x_max is None:
        return rows
    z = np.zeros((rows.gu.shape[0], 1))
    return Rows.stack(rows, Rows(gu=z, gx=z + 1.0, g0=-np.asarray(x_max, float)[:, None]))


class RowsStages:
    """The stage LPs of one-sided rows, solved by half-line intersection (exact).

    With ``grid`` (the plan's ``s``) every stage also enforces the next point's rows
    with its own ``s̈`` (``[planner] discretization = "interpolation"``,
    :func:`~colift.topp.rows.with_rows_ahead`); the MVC is then that of the stage rows.
    ``u_range`` and ``last_u`` are always of the rows at the points themselves.
    """

    def __init__(self, rows: Rows, name: str = "rows", grid: np.ndarray | None = None) -> None:
        self.stage_rows = rows
        self.name = name
        self.ahead = grid is not None
        self._rows = rows if grid is None else with_rows_ahead(rows, np.diff(grid))

    @property
    def rows(self) -> int:
        return self._rows.m

    def interval(self, x_cap: float, lower: bool = True) -> tuple[np.ndarray, np.ndarray]:
        return x_interval(self._rows, x_cap, lower=lower)

    def reachability(
        self,
        s: np.ndarray,
        *,
        x_start: float = 0.0,
        x_end: float = 0.0,
        x_cap: float = 1e4,
        interval: tuple[np.ndarray, np.ndarray] | None = None,
    ) -> Profile:
        rows = self._rows
        if interval is None:
            interval = x_interval(rows, x_cap)
        # many rows (optimal with [limits]): the Python loops keep only those that can
        # bind in [xmin, xmax]; the compiled ones are faster on all of them than pruning
        slow = native.backend(None, "reachability") == "python"
        stage = prune(rows, interval) if slow and rows.m > PRUNE_ABOVE else rows
        return reachability(stage, s, x_start=x_start, x_end=x_end, x_cap=x_cap, interval=interval)

    def u_range(self, x: np.ndarray) -> np.ndarray:
        r = self.stage_rows
        return sddot_bounds(r.gu, r.gx, r.g0, x)

    def last_u(self, x_last: float, u_prev: float) -> float:
        r = self.stage_rows  # the last point's rows only
        lo, hi = sddot_bounds(r.gu[-1:], r.gx[-1:], r.g0[-1:], np.array([x_last]))[0]
        if lo > hi:
            return u_prev
        return float(np.clip(u_prev, lo, hi))


def eliminated_rows(box: BoxRows) -> int:
    """Rows per point :func:`~colift.topp.eliminate.eliminate_eta` would make of ``box``.

    ``2·C(m', k + 1)`` with ``m'`` the rows left by :func:`~colift.topp.eliminate.dedup`,
    plus ``m'`` non-negativity rows of the radius when a bound is affine in ``x``.
    """
    m, k = dedup(box).D.shape[1:]
    return 2 * comb(m, k + 1) + (m if np.any(box.rad1) else 0)


def _kept_rows_lower_bound(box: BoxRows, probes: int = 8) -> int:
    """At most the rows :func:`~colift.topp.eliminate.dedup` keeps: those that differ, at
    ``probes`` probe points and by far more than its tolerance, from every earlier row
    and its negative (such a row is never dropped; fewer probes find fewer, a lower
    bound still). Costs a few vectorised operations on the probe points where the full
    dedup loops over the rows."""
    N, m, _ = box.D.shape
    probe = np.unique(np.linspace(0, N - 1, min(N, probes)).astype(int))
    sig = np.concatenate(
        [
            box.A[probe, :, None],
            box.Bx[probe, :, None],
            box.C[probe, :, None],
            box.D[probe],
            box.mid0[probe, :, None],
            box.mid1[probe, :, None],
        ],
        axis=2,
    )  # (P, m, F)
    rad = np.stack([box.rad0[probe], box.rad1[probe]], axis=2)
    scale = 1e-6 * (1.0 + np.abs(sig).max())
    rscale = 1e-6 * (1.0 + np.abs(rad).max())

    def far(a: np.ndarray, tol: float) -> np.ndarray:
        """(m, m): rows i and j of ``a`` (P, m, F) differ by more than ``tol`` somewhere."""
        return np.any(np.abs(a[:, :, None, :] - a[:, None, :, :]) > tol, axis=(0, 3))

    neg = np.any(np.abs(sig[:, :, None, :] + sig[:, None, :, :]) > scale, axis=(0, 3))
    distinct = far(rad, rscale) | (far(sig, scale) & neg)
    earlier = np.tril(np.ones((m, m), dtype=bool), -1)  # [j, i]: i < j
    return int(np.count_nonzero(np.all(distinct | ~earlier, axis=1)))


def choose_method(box: BoxRows, method: str = "auto") -> Literal["eliminate", "lp"]:
    """The stage solver for ``η`` free: ``"eliminate"`` or ``"lp"``.

    ``"auto"`` eliminates while :func:`eliminated_rows` is at most
    :data:`AUTO_MAX_ROWS` (``k ≤ 3``) or :data:`AUTO_MAX_ROWS_BIG_K` (``3 < k ≤``
    :data:`AUTO_MAX_K`), else solves LPs: the elimination's cost grows
    with that count, the LPs' (about seven LPs of ``2 + k`` variables per point)
    hardly with ``m`` and ``k``.

    Raises
    ------
    ValueError
        For a method not in :data:`METHODS`.
    """
    if method == "eliminate":
        return "eliminate"
    if method == "lp":
        return "lp"
    if method != "auto":
        raise ValueError(f"optimal_method must be one of {', '.join(METHODS)}; got {method!r}")
    k = box.D.shape[2]
    budget = AUTO_MAX_ROWS if k <= 3 else AUTO_MAX_ROWS_BIG_K
    if k > AUTO_MAX_K:
        return "lp"
    # the facet count grows with the rows kept: a lower bound of them may decide already
    # (one of two probe points first: a payload set's many rows decide there)
    for probes in (2, 8):
        lb = _kept_rows_lower_bound(box, probes)
        if 2 * comb(lb, k + 1) + (lb if np.any(box.rad1) else 0) > budget:
            return "lp"
    if k > 3 and dedup(box).D.shape[1] - k > NULL_SPACE_MAX_R:
        return "lp"
    small = eliminated_rows(box) <= budget
    return "eliminate" if small else "lp"


def solver_for(
    dist: object,
    box: BoxRows,
    method: str = "auto",
    x_max: np.ndarray | None = None,
    rates: BoxRows | None = None,
    discretization: str = "collocation",
    grid: np.ndarray | None = None,
) -> tuple[StageSolver, dict[str, Any]]:
    """The stage solver of a strategy's distribution for the torque rows ``box``.

    A distribution with a ``stage_solver(box, method, x_max, rates, discretization,
    grid)`` method (``optimal``) chooses its own; any other gets :class:`RowsStages` on
    its ``stage_rows``. ``x_max`` (N,) is the extra row ``x ≤ x_max`` of the friction
    linearisation; ``rates`` the joint velocity and acceleration rows
    (:func:`~colift.problem.boxes.rate_box`), which never involve ``η``;
    ``discretization`` is ``[planner] discretization`` (``"auto"`` is collocation for
    fixed ``η``; interpolation needs the ``grid``). Returns the solver and facts for the
    result's ``strategy_data``.
    """
    make = getattr(dist, "stage_solver", None)
    if make is not None:
        return make(box, method, x_max, rates, discretization, grid)  # type: ignore[no-any-return]
    rows, info = dist.stage_rows(box)  # type: ignore[attr-defined]
    ahead = discretization == "interpolation"
    if ahead and grid is None:
        raise ValueError("solver_for: discretization 'interpolation' needs the grid")
    stages = RowsStages(with_rates(with_x_max(rows, x_max), rates), grid=grid if ahead else None)
    return stages, info | {"discretization": "interpolation" if ahead else "collocation"}


def with_rates(rows: Rows, rates: BoxRows | None) -> Rows:
    """``rows`` and the η-free joint velocity/acceleration rows, if any."""
    return rows if rates is None else Rows.stack(rows, fix_eta(rates, None))
