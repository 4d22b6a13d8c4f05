"""Strategy ``none``: the pseudo-inverse split ``F = W⁺F₀`` (ζ = 0)."""

from __future__ import annotations

import numpy as np

from ..constraints import BoxRows, Rows, fix_eta
from ..problem import Problem
from .base import Strategy

__all__ = ["NoneStrategy"]


class NoneStrategy(Strategy):
    """No internal wrench: each robot carries its Moore–Penrose share of ``F₀``."""

    name = "none"

    def stage_rows(self, pb: Problem, box: BoxRows) -> Rows:
        return fix_eta(box, None)

    def internal(self, pb: Problem, box: BoxRows, u: np.ndarray, x: np.ndarray) -> np.ndarray:
        return np.zeros((pb.N, pb.d.shape[-1]))

    def plan_eta(self, pb: Problem) -> np.ndarray:
        return np.zeros((pb.N, pb.d.shape[-1]))
