"""A parsed TOML document as a :class:`~colift.scenario.model.Scenario`
(docs/scenarios.md).

Unknown fields are an error, not a warning: a misspelt optional field would otherwise
be silently replaced by its default. The ``[[robots]]`` tables, the ``[path]`` and the
panel's own ``[object]`` fields are read by the robots' kind
(:func:`colift.robots.registry.kind_of_tables`); the rest here.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from ..errors import ScenarioError
from ..fields import check_keys, table
from ..robots.registry import kind_of_tables
from .model import MIN_ROBOTS, Scenario
from .obstacles import parse_cell, parse_obstacles
from .payloads import parse_cases, parse_uncertainty
from .settings import FUZZY_KEYS, LIMIT_KEYS, PLANNER_KEYS, FuzzyParams, Limits, Planner

__all__ = ["scenario_from_dict"]

_TOP = {
    "name",
    "gravity",
    "grid",
    "object",
    "path",
    "robots",
    "limits",
    "planner",
    "fuzzy",
    "obstacles",
    "cell",
}


def _settings(data: dict[str, Any]) -> dict[str, Any]:
    """The ``[limits]``, ``[planner]`` and ``[fuzzy]`` tables of ``data`` (each optional)."""
    out: dict[str, Any] = {}
    for name, cls, keys in (
        ("limits", Limits, LIMIT_KEYS),
        ("planner", Planner, PLANNER_KEYS),
        ("fuzzy", FuzzyParams, FUZZY_KEYS),
    ):
        t = table(data.get(name, {}), name)
        check_keys(t, name, set(keys), set())
        out[name] = cls(**t)
    return out


def scenario_from_dict(
    data: dict[str, Any], default_name: str = "scenario", base_dir: str | Path | None = None
) -> Scenario:
    """Validate a parsed TOML document into a :class:`Scenario`.

    The robots' kind is that of their ``[[robots]]`` tables (docs/scenarios.md); a
    relative file name in a table (a URDF) is read from ``base_dir`` (the scenario
    file's directory; default: the current directory) and stored absolute.

    Raises
    ------
    ScenarioError
        Naming the first offending field and its value.
    """
    data = table(data, "scenario")
    check_keys(data, "", _TOP, {"object", "path", "robots"})
    name = data.get("name", default_name)
    if not isinstance(name, str) or not name:
        raise ScenarioError("name", f"expected a non-empty string, got {name!r}")
    grid = table(data.get("grid", {}), "grid")
    check_keys(grid, "grid", {"points"}, set())
    # the robots' kind names the [object] fields (an array that is not one: the default's)
    tables = data["robots"]
    kind = kind_of_tables(tables if isinstance(tables, list) else [])
    obj = table(data["object"], "object")
    check_keys(obj, "object", set(kind.object_keys), {"mass", "inertia"})
    if not isinstance(tables, list):
        raise ScenarioError("robots", f"expected an array of tables, got {tables!r}")
    if len(tables) < MIN_ROBOTS:
        raise ScenarioError("robots", f"at least {MIN_ROBOTS} robots are needed, got {len(tables)}")
    base = None if base_dir is None else Path(base_dir)
    robots = tuple(kind.parse_robot(t, f"robots[{i}]", base) for i, t in enumerate(tables))
    obj = dict(obj)  # (the caller's document stays as it is)
    if "uncertainty" in obj:
        obj["uncertainty"] = parse_uncertainty(obj["uncertainty"])
    if "cases" in obj:
        obj["cases"] = parse_cases(obj["cases"])
    return Scenario(
        name=name,
        gravity=data.get("gravity", 9.81),
        grid_points=grid.get("points", 1001),
        path=kind.parse_path(data["path"]),
        robots=robots,
        obstacles=parse_obstacles(data.get("obstacles", []), kind),
        floor=parse_cell(data.get("cell", {})),
        **obj,
        **_settings(data),
    )
