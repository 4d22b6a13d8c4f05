"""Holdability at rest (design.md §5): whether any internal wrench holds the panel
still at every grid point within the torque limits.
"""

from __future__ import annotations

import numpy as np

from ..errors import EliminationError, InfeasibleProblemError
from ..problem.problem import Problem
from ..topp.eliminate import eliminate_eta
from ..topp.rows import BoxRows, fix_eta
from ..topp.stages import choose_method

__all__ = [
    "check_holdable",
]


def check_holdable(pb: Problem, box: BoxRows) -> None:
    """Raise if no load distribution at all holds the panel at rest somewhere.

    Static holding is ``|G + Jᵀ(W⁺C₀ + Bη)| ≤ U`` for some ``η``; with ``η`` eliminated
    this is ``g0 ≤ 0`` of the projected rows at ``(s̈, ṡ²) = (0, 0)``. Where the
    elimination would be large (:func:`~colift.topp.stages.choose_method` takes the
    LPs: a payload set's many rows; ``trio``'s three payloads took 88 s under load), one
    feasibility LP in ``η`` per point instead.
    """
    tol = 1e-9 * float(np.max(pb.limits))
    if np.all(fix_eta(box, None).g0 <= tol):
        return  # the pseudo-inverse split already holds it everywhere
    bad = None
    if choose_method(box) == "eliminate":
        try:
            bad = np.flatnonzero(eliminate_eta(box).g0.max(axis=1) > tol)
        except EliminationError:
            pass  # η-coefficients of rank below k somewhere
    if bad is None:
        # one feasibility LP in η per point where the pseudo-inverse split fails (the
        # only candidates)
        bad = _not_holdable_by_lp(box, tol)
    if bad.size:
        i = int(bad[0])
        raise InfeasibleProblemError(
            f"scenario: the robots cannot hold the panel at rest at s={pb.s[i]:.6g} with any "
            "load distribution (gravity torques exceed torque_limits)"
        )


def _not_holdable_by_lp(box: BoxRows, tol: float) -> np.ndarray:
    """The points where no ``η`` satisfies every row at rest, ``lo ≤ C + Dη ≤ hi`` at
    ``(s̈, ṡ²) = (0, 0)``, by HiGHS; only points where ``η = 0`` fails are tried."""
    from scipy.optimize import linprog

    N = box.D.shape[0]
    zero = np.zeros(N)
    y0 = box.value(zero, zero, None)
    lo, hi = box.bounds(zero)
    cand = np.flatnonzero(np.any((y0 < lo - tol) | (y0 > hi + tol), axis=1))
    bad = []
    for i in cand.tolist():
        D = box.D[i]
        fin_hi, fin_lo = np.isfinite(hi[i]), np.isfinite(lo[i])
        A_ub = np.vstack([D[fin_hi], -D[fin_lo]])
        b_ub = np.concatenate([hi[i][fin_hi] - y0[i][fin_hi], y0[i][fin_lo] - lo[i][fin_lo]])
        res = linprog(np.zeros(D.shape[1]), A_ub=A_ub, b_ub=b_ub + tol, bounds=(None, None))
        if res.status == 2:  # infeasible
            bad.append(i)
    return np.array(bad, dtype=int)
