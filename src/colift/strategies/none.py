"""Strategy ``none``: the pseudo-inverse split ``F = W⁺F₀`` (ζ = 0)."""

from __future__ import annotations

from ..problem.problem import Problem
from .base import Distribution, FixedEta, Reference, Strategy

__all__ = ["NoneStrategy"]


class NoneStrategy(Strategy):
    """No internal wrench: each robot carries its Moore–Penrose share of ``F₀``."""

    name = "none"

    def distribute(self, pb: Problem, ref: Reference | None = None) -> Distribution:
        return FixedEta(strategy=self.name, values=None)
