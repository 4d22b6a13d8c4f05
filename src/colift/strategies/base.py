"""The interface every load-distribution strategy implements."""

from __future__ import annotations

from typing import Any, ClassVar

import numpy as np

from ..constraints import BoxRows, Rows
from ..problem import Problem

__all__ = ["Strategy"]


class Strategy:
    """How ``η`` (internal-wrench coordinates, ``F_int = B η``) is chosen.

    Subclasses set :attr:`name` and implement :meth:`stage_rows` and :meth:`internal`.
    :meth:`prepare` runs once before planning and may store per-scenario state.
    """

    name: ClassVar[str] = ""
    #: whether the scenario's ``[limits]`` become planning rows (else only checked)
    enforces_limits: ClassVar[bool] = False

    def prepare(self, pb: Problem) -> None:  # noqa: B027 - optional hook
        """Per-scenario precomputation (default: nothing)."""

    def stage_rows(self, pb: Problem, box: BoxRows) -> Rows:
        """One-sided rows in ``(s̈, ṡ²)`` that the profile must satisfy."""
        raise NotImplementedError

    def internal(self, pb: Problem, box: BoxRows, u: np.ndarray, x: np.ndarray) -> np.ndarray:
        """``η`` at every grid point for the final profile, (N, k)."""
        raise NotImplementedError

    def interval_end_eta(
        self, pb: Problem, box: BoxRows, u: np.ndarray, x: np.ndarray
    ) -> np.ndarray:
        """``η`` at each interval's right end ``s_{k+1}`` for its own ``s̈ = u_k``, (N − 1, k).

        ``u`` is (N − 1,). The default suits strategies whose ``η`` depends on ``s``
        only: it is :meth:`internal` at the next node.
        """
        return self.internal(pb, box, np.append(u[:1], u), x)[1:]

    def plan_eta(self, pb: Problem) -> np.ndarray | None:
        """A fixed ``η(s)`` if the strategy has one, for the per-robot MVCs."""
        return None

    def extras(self) -> dict[str, Any]:
        """Strategy-specific output for the result JSON."""
        return {}
