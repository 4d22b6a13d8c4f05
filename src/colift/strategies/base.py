"""The interface every load-distribution strategy implements: one pure call.

``Strategy.distribute(pb, ref)`` returns a frozen :class:`Distribution`: either a
fixed internal wrench ``η(s)`` (``none``, ``fuzzy``), or ``η`` left free, to be chosen
jointly with the profile (``optimal``). The planner turns a distribution into stage
rows and, after the profile is fixed, into ``η`` along it, by calling the
distribution's methods: each is a pure function of its arguments (nothing is stored,
there is no call order to respect). Run-time facts a method finds (e.g. how many rows
the projection produced) are returned beside its value, and the planner adds them to
the strategy's ``extras`` in the result.

A strategy that needs the ``none`` plan (fuzzy: its MVCs are the "before" curves) sets
``needs_reference``; the planner plans ``none`` on the same problem and passes a
:class:`Reference`.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, ClassVar

import numpy as np

from ..problem.problem import Problem
from ..topp.rows import BoxRows, Rows, fix_eta

__all__ = ["Distribution", "FixedEta", "Reference", "Strategy"]


@dataclass(frozen=True)
class Reference:
    """What the reference ``none`` plan tells another strategy.

    ``mvc_common`` (N,) and ``mvc_robots`` {name: (N,)} [1/s]; ``traversal_time`` [s]
    (``None`` if ``none`` is infeasible).
    """

    mvc_common: np.ndarray
    mvc_robots: dict[str, np.ndarray]
    traversal_time: float | None


@dataclass(frozen=True)
class Distribution:
    """A strategy's decision about ``η``; subclasses say how rows and ``η`` follow.

    Attributes
    ----------
    strategy
        The strategy's name.
    limits
        The ``[limits]`` rows that are planning rows (``None``: only checked).
    extras
        Strategy-specific output for the result JSON.
    """

    strategy: str
    limits: BoxRows | None = None
    extras: dict[str, Any] = field(default_factory=dict)
    #: whether ``η`` depends on ``s`` alone (fixed before the profile is planned)
    fixed: ClassVar[bool] = False

    @property
    def enforces_limits(self) -> bool:
        return self.limits is not None

    def full_box(self, box: BoxRows) -> BoxRows:
        """The torque rows plus the enforced ``[limits]`` rows."""
        return box if self.limits is None else BoxRows.stack(box, self.limits)

    def stage_rows(self, box: BoxRows) -> tuple[Rows, dict[str, Any]]:
        """One-sided rows in ``(s̈, ṡ²)`` the profile must satisfy, and facts for extras."""
        raise NotImplementedError

    def eta(self, box: BoxRows, u: np.ndarray, x: np.ndarray) -> tuple[np.ndarray, dict[str, Any]]:
        """``η`` (N, k) at every grid point for the profile ``(u, x)`` (N,) each."""
        raise NotImplementedError

    def eta_end(
        self, box: BoxRows, u: np.ndarray, x: np.ndarray
    ) -> tuple[np.ndarray, dict[str, Any]]:
        """``η`` at each interval's right end ``s_{k+1}`` for its own ``s̈ = u_k``, (N − 1, k).

        ``u`` is (N − 1,), ``x`` (N,).
        """
        raise NotImplementedError


@dataclass(frozen=True)
class FixedEta(Distribution):
    """``η(s)`` fixed in advance (shape (N, k)); ``None`` means zero (``none``)."""

    values: np.ndarray | None = None
    fixed: ClassVar[bool] = True

    def _eta(self, box: BoxRows) -> np.ndarray:
        return np.zeros(box.D.shape[::2]) if self.values is None else self.values

    def stage_rows(self, box: BoxRows) -> tuple[Rows, dict[str, Any]]:
        return fix_eta(self.full_box(box), self.values), {}

    def eta(self, box: BoxRows, u: np.ndarray, x: np.ndarray) -> tuple[np.ndarray, dict[str, Any]]:
        return self._eta(box), {}

    def eta_end(
        self, box: BoxRows, u: np.ndarray, x: np.ndarray
    ) -> tuple[np.ndarray, dict[str, Any]]:
        return self._eta(box)[1:], {}  # η depends on s only: the next node's


class Strategy:
    """How ``η`` (internal-wrench coordinates, ``F_int = B η``) is chosen.

    Subclasses set :attr:`name` and implement :meth:`distribute`. Instances hold only
    their construction parameters.
    """

    name: ClassVar[str] = ""
    #: whether :meth:`distribute` needs the reference ``none`` plan
    needs_reference: ClassVar[bool] = False

    @classmethod
    def supports(cls, n_robots: int) -> bool:
        """Whether the strategy applies to ``n_robots`` robots (default: any number)."""
        return True

    def distribute(self, pb: Problem, ref: Reference | None = None) -> Distribution:
        """The strategy's decision for problem ``pb`` (``ref``: the ``none`` plan's MVCs)."""
        raise NotImplementedError
