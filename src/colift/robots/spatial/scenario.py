"""A spatial scenario from a TOML-like dictionary (the schema of ``ur5-demo.toml``).

This is a small reader so that the spatial blocks can be run end to end before the
core's N-robot schema lands; the core may replace it by its own parser and keep the
validated types (:class:`SpatialPath`, :class:`PanelSpec`, :class:`SpatialRobotSpec`).
"""

from __future__ import annotations

import tomllib
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path

from ...errors import ScenarioError
from .panel import PanelSpec
from .path import SpatialPath
from .robot import SpatialRobotSpec

__all__ = ["SpatialScenario", "load_spatial_scenario", "spatial_scenario_from_dict"]


@dataclass(frozen=True)
class SpatialScenario:
    """``name``, ``gravity`` [m/s²], ``grid_points``, the panel, its path and the robots."""

    name: str
    gravity: float
    grid_points: int
    panel: PanelSpec
    path: SpatialPath
    robots: tuple[SpatialRobotSpec, ...]


def spatial_scenario_from_dict(d: Mapping[str, object]) -> SpatialScenario:
    """Validate and convert a parsed TOML document (keys as in ``ur5-demo.toml``)."""
    obj = d.get("object")
    if not isinstance(obj, Mapping):
        raise ScenarioError("object", f"expected a table, got {obj!r}")
    panel = PanelSpec(
        mass=obj.get("mass"),  # type: ignore[arg-type]
        com=obj.get("com", (0.0, 0.0, 0.0)),  # type: ignore[arg-type]
        inertia=obj.get("inertia"),  # type: ignore[arg-type]
        size=obj.get("size"),  # type: ignore[arg-type]
    )
    p = d.get("path")
    if not isinstance(p, Mapping):
        raise ScenarioError("path", f"expected a table, got {p!r}")
    if p.get("kind") == "line":
        wps = [p.get("start"), p.get("end")]
    else:
        wps = p.get("waypoints")  # type: ignore[assignment]
    if not isinstance(wps, list):
        raise ScenarioError("path.waypoints", f"expected a list of {{xyz, rpy}}, got {wps!r}")
    path = SpatialPath.from_waypoints(p.get("kind"), wps)  # type: ignore[arg-type]
    robots = d.get("robots")
    if not isinstance(robots, list) or not robots:
        raise ScenarioError("robots", f"expected at least one [[robots]] table, got {robots!r}")
    specs = tuple(SpatialRobotSpec.from_dict(t) for t in robots)
    names = [r.name for r in specs]
    if len(set(names)) != len(names):
        raise ScenarioError("robots", f"robot names must be unique, got {names!r}")
    grid = d.get("grid", {})
    points = grid.get("points", 201) if isinstance(grid, Mapping) else None
    if not isinstance(points, int) or isinstance(points, bool) or points < 2:
        raise ScenarioError("grid.points", f"must be an integer ≥ 2, got {points!r}")
    g = d.get("gravity", 9.81)
    if not isinstance(g, int | float) or isinstance(g, bool) or not g >= 0:
        raise ScenarioError("gravity", f"must be a non-negative number, got {g!r}")
    return SpatialScenario(
        name=str(d.get("name", "")),
        gravity=float(g),
        grid_points=points,
        panel=panel,
        path=path,
        robots=specs,
    )


def load_spatial_scenario(path: str | Path) -> SpatialScenario:
    """Read a TOML file and validate it with :func:`spatial_scenario_from_dict`."""
    try:
        with open(path, "rb") as fh:
            d = tomllib.load(fh)
    except OSError as exc:
        raise ScenarioError("file", f"cannot read {str(path)!r}: {exc.strerror}") from None
    except tomllib.TOMLDecodeError as exc:
        raise ScenarioError("file", f"{str(path)!r} is not valid TOML: {exc}") from None
    return spatial_scenario_from_dict(d)
