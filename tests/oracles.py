"""Independent solvers used as test oracles only (never imported by colift)."""

from __future__ import annotations

import numpy as np


def toppra_time(rows, s: np.ndarray, x_start: float = 0.0, x_end: float = 0.0) -> float | None:
    """toppra 0.6.10 (seidel) on the same one-sided rows ``gu u + gx x + g0 ≤ 0``."""
    import toppra as ta
    import toppra.constraint as tc

    class RowsConstraint(tc.LinearConstraint):
        def __init__(self) -> None:
            super().__init__()
            self.identical = True
            self.discretization_type = tc.DiscretizationType.Collocation
            self._format_string = "colift rows"

        def compute_constraint_params(self, path, gridpoints, *args, **kwargs):
            m = rows.m
            return rows.gu, rows.gx, rows.g0, np.eye(m), np.zeros(m), None, None

    path = ta.SplineInterpolator(s, np.column_stack([s, s]))
    algo = ta.algorithm.TOPPRA([RowsConstraint()], path, gridpoints=s, solver_wrapper="seidel")
    sdd, sd, _ = algo.compute_parameterization(np.sqrt(x_start), np.sqrt(x_end))
    if sd is None:
        return None
    return float(np.sum(2 * np.diff(s) / (sd[:-1] + sd[1:])))
