"""Scenario files: the immutable, validated :class:`Scenario`, its settings tables,
and reading and writing TOML (docs/scenarios.md).

- :mod:`.model`: :class:`Scenario` and its caps;
- :mod:`.settings`: ``[limits]``, ``[planner]``, ``[fuzzy]`` (:class:`Limits`,
  :class:`Planner`, :class:`FuzzyParams`);
- :mod:`.parse`: :func:`scenario_from_dict`; :mod:`.load`: :func:`load_scenario`,
  :func:`embedded_names`; :mod:`.toml`: :func:`scenario_to_toml`.

What belongs to the robots' kind (their tables, the path, the panel's inertia) is read,
checked and written by the kind (:mod:`colift.robots.registry`).
"""

from __future__ import annotations

from ..fields import MAX_RATE_LIMIT, MAX_TORQUE_LIMIT
from .load import EMBEDDED, embedded_names, load_scenario
from .model import MAX_GRID_POINTS, MIN_ROBOTS, Scenario
from .parse import scenario_from_dict
from .payloads import MAX_PAYLOADS, Uncertainty
from .settings import FuzzyParams, Limits, Planner
from .toml import scenario_to_toml

__all__ = [
    "EMBEDDED",
    "MAX_GRID_POINTS",
    "MAX_PAYLOADS",
    "MAX_RATE_LIMIT",
    "MAX_TORQUE_LIMIT",
    "MIN_ROBOTS",
    "FuzzyParams",
    "Limits",
    "Planner",
    "Scenario",
    "Uncertainty",
    "embedded_names",
    "load_scenario",
    "scenario_from_dict",
    "scenario_to_toml",
]
