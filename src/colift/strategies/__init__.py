"""Load-distribution strategies: how the internal wrench ``F_int = B η`` is chosen.

A strategy turns the box rows of the torques (and limits) into one-sided stage
rows in ``(s̈, ṡ²)`` for the reachability analysis, and afterwards picks ``η``
along the profile it allowed. See :class:`Strategy`.
"""

from __future__ import annotations

from ..errors import StrategyError
from .base import Strategy
from .fuzzy import FuzzyStrategy
from .none import NoneStrategy
from .optimal import OptimalStrategy

__all__ = ["STRATEGIES", "Strategy", "applicable_strategies", "get_strategy", "strategy_names"]

STRATEGIES: dict[str, type[Strategy]] = {
    "none": NoneStrategy,
    "optimal": OptimalStrategy,
    "fuzzy": FuzzyStrategy,
}


def strategy_names() -> list[str]:
    return list(STRATEGIES)


def applicable_strategies(n_robots: int) -> list[str]:
    """The strategies that apply to ``n_robots`` robots (``fuzzy``: two only)."""
    return [name for name, cls in STRATEGIES.items() if cls.supports(n_robots)]


def get_strategy(name: str) -> Strategy:
    """The strategy called ``name``.

    Raises
    ------
    StrategyError
        Listing the strategies that exist.
    """
    try:
        return STRATEGIES[name]()
    except KeyError:
        raise StrategyError(
            f"strategy: unknown strategy {name!r} (choose from: {', '.join(STRATEGIES)})"
        ) from None
