"""The planar kind's part of a scenario file (docs/scenarios.md, "Schema"): its
``[[robots]]`` tables, its ``[path]``, its panel's scalar inertia, and the TOML that
writes them back.

A robot's fields are checked by :func:`robot_fields` whether they come from a table
(:func:`parse_robot`) or from a :class:`Robot` built in code (:func:`check_robot`);
both name a field relative to the robot and leave the ``robots[i].`` to
:func:`~colift.fields.prefixed`.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import fields
from typing import Any

from ...core.path import PanelPath
from ...core.payload import Payload
from ...errors import ScenarioError
from ...fields import (
    check_keys,
    limit_vector,
    number,
    path_waypoints,
    prefixed,
    robot_name,
    shown,
    table,
    toml_value,
    vector,
)
from ..base import Cell
from .spec import N_LINKS, Robot

__all__ = [
    "check_cell",
    "check_robot",
    "panel_to_toml",
    "parse_path",
    "parse_robot",
    "path_to_toml",
    "robot_fields",
    "robot_to_toml",
]

_REQUIRED = {
    "name",
    "base",
    "link_lengths",
    "link_masses",
    "torque_limits",
    "grasp",
    "grasp_angle",
    "elbow",
}
_OPTIONAL = {
    "link_com",
    "link_inertia",
    "friction",
    "velocity_limits",
    "acceleration_limits",
    "link_radius",
    "jerk_limits",
    "torque_rate_limits",
}
#: a link's radius where none is given: this fraction of its length (issue 21)
LINK_RADIUS_FRACTION = 0.05
#: the order a robot's fields are written in
_TOML_ORDER = (
    "name",
    "base",
    "link_lengths",
    "link_masses",
    "link_com",
    "link_inertia",
    "torque_limits",
    "friction",
    "grasp",
    "grasp_angle",
    "elbow",
    "velocity_limits",
    "acceleration_limits",
    "link_radius",
    "jerk_limits",
    "torque_rate_limits",
)


def _rate_limits(value: Any, name: str) -> tuple[float, ...] | None:
    """Joint velocity, acceleration, jerk or torque-rate limits; ``None`` (absent, or every joint
    unlimited) means no rows at all."""
    if value is None:
        return None
    lims = limit_vector(value, name, N_LINKS, limit="rate")
    return None if all(math.isinf(v) for v in lims) else lims


def robot_fields(v: Mapping[str, Any]) -> Robot:
    """The checked :class:`Robot` of the field values ``v`` (those of a ``[[robots]]``
    table, optional ones absent), defaults filled in."""
    robot_name(v["name"], "name")
    lengths = vector(v["link_lengths"], "link_lengths", N_LINKS, positive=True)
    masses = vector(v["link_masses"], "link_masses", N_LINKS, positive=True)
    if "link_com" in v:
        com = vector(v["link_com"], "link_com", N_LINKS)
    else:
        com = tuple(0.5 * L for L in lengths)
    if "link_inertia" in v:
        inertia = vector(v["link_inertia"], "link_inertia", N_LINKS, positive=True)
    else:
        inertia = tuple(m * L * L / 12.0 for m, L in zip(masses, lengths, strict=True))
    if "friction" in v:
        friction = vector(v["friction"], "friction", N_LINKS, nonneg=True)
    else:
        friction = (0.0,) * N_LINKS
    elbow = v["elbow"]
    if isinstance(elbow, bool) or elbow not in (1, -1):
        raise ScenarioError("elbow", f"must be 1 or -1, got {elbow!r}")
    if v.get("link_radius") is not None:
        radius = vector(v["link_radius"], "link_radius", N_LINKS, nonneg=True)
    else:
        radius = tuple(LINK_RADIUS_FRACTION * L for L in lengths)
    base = vector(v["base"], "base", 2)
    grasp = vector(v["grasp"], "grasp", 2)
    return Robot(
        name=v["name"],
        base=(base[0], base[1]),
        link_lengths=lengths,
        link_masses=masses,
        link_com=com,
        link_inertia=inertia,
        torque_limits=limit_vector(v["torque_limits"], "torque_limits", N_LINKS, limit="torque"),
        friction=friction,
        grasp=(grasp[0], grasp[1]),
        grasp_angle=number(v["grasp_angle"], "grasp_angle"),
        elbow=int(elbow),
        velocity_limits=_rate_limits(v.get("velocity_limits"), "velocity_limits"),
        acceleration_limits=_rate_limits(v.get("acceleration_limits"), "acceleration_limits"),
        link_radius=radius,
        jerk_limits=_rate_limits(v.get("jerk_limits"), "jerk_limits"),
        torque_rate_limits=_rate_limits(v.get("torque_rate_limits"), "torque_rate_limits"),
    )


def parse_robot(raw: Any, where: str) -> Robot:
    """A ``[[robots]]`` table ``where`` (``robots[i]``) as a checked :class:`Robot`."""
    t = table(raw, where)
    check_keys(t, where, _REQUIRED | _OPTIONAL, _REQUIRED)
    with prefixed(where):
        return robot_fields(t)


def check_robot(robot: Any, where: str) -> Robot:
    """``robot`` checked like the table it would be (its values as the table gives
    them), defaults filled in."""
    if not isinstance(robot, Robot):
        raise ScenarioError(where, f"expected a Robot, got {robot!r}")
    with prefixed(where):
        return robot_fields({f.name: shown(getattr(robot, f.name)) for f in fields(Robot)})


def parse_path(raw: Any) -> PanelPath:
    """The ``[path]`` table: poses ``[x, y, θ]``."""
    kind, waypoints = path_waypoints(raw)
    return PanelPath.from_plane(kind, waypoints)


#: the COM a scenario gives when its file has none (the scenario's default, 3 zeros)
_UNSET_COM = (0.0, 0.0, 0.0)


def check_cell(cell: Cell) -> dict[str, Any]:
    """The checked path, panel inertia and COM ``(x, y)`` in the panel frame of
    ``cell`` (its robots checked already)."""
    inertia = number(cell.inertia, "object.inertia", positive=True)
    if not isinstance(cell.path, PanelPath) or not cell.path.in_plane:
        raise ScenarioError(
            "path", f"the planar arms need an in-plane PanelPath (x, y, θ), got {cell.path!r}"
        )
    com = cell.com
    com = (0.0, 0.0) if tuple(com) == _UNSET_COM else vector(shown(com), "object.com", 2)
    size = None if cell.size is None else vector(shown(cell.size), "object.size", 2, positive=True)
    return {"inertia": inertia, "com": com, "size": size}


def check_payload(mass: Any, com: Any, inertia: Any, where: str) -> Payload:
    """One payload of the set (issue 19): mass, COM ``(x, y)`` [m], inertia [kg·m²]."""
    return Payload(
        number(mass, f"{where}.mass", positive=True),
        vector(shown(com), f"{where}.com", 2),
        number(inertia, f"{where}.inertia", positive=True),
    )


def robot_to_toml(robot: Robot) -> list[str]:
    """The lines of ``robot``'s ``[[robots]]`` table (after its header)."""
    return [
        f"{k} = {toml_value(getattr(robot, k))}"
        for k in _TOML_ORDER
        if getattr(robot, k) is not None
    ]


def path_to_toml(path: PanelPath) -> list[str]:
    """The lines of the ``[path]`` table after its ``kind``."""
    if path.kind == "line":
        start, end = path.waypoints
        return [f"start = {toml_value(start)}", f"end = {toml_value(end)}"]
    return ["waypoints = " + toml_value(path.waypoints)]


def panel_to_toml(cell: Cell) -> list[str]:
    """The lines of the ``[object]`` table after its ``mass`` (the COM where it is not
    the path's point)."""
    lines = [f"inertia = {toml_value(cell.inertia)}"]
    if any(cell.com):
        lines.append(f"com = {toml_value(list(cell.com))}")
    if cell.size is not None:
        lines.append(f"size = {toml_value(list(cell.size))}")
    return lines
