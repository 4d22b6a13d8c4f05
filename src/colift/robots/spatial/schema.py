"""The spatial kind's part of a scenario file (docs/scenarios.md, "Spatial scenarios"):
its ``[[robots]]`` tables (``model`` or ``urdf``), its ``[path]`` of ``{xyz, rpy}``
poses, its panel's COM, 3×3 inertia and size, and the TOML that writes them back.

A robot's messages name it by its name (``robots['left'].torque_limits``) once the
name is known, by its place (``robots[0]``) before.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from ...core.path import PanelPath
from ...core.payload import Payload
from ...errors import ScenarioError
from ...fields import (
    check_keys,
    given,
    number,
    path_waypoints,
    robot_name,
    shown,
    table,
    toml_key,
    toml_value,
    vector,
)
from ..base import Cell
from .panel import PanelSpec
from .spec import SpatialRobot

__all__ = [
    "check_cell",
    "check_robot",
    "panel_to_toml",
    "parse_path",
    "parse_robot",
    "path_to_toml",
    "robot_to_toml",
]

#: ``[[robots]]`` keys of a spatial (URDF) robot
_KEYS = {
    "name",
    "model",
    "urdf",
    "tool_frame",
    "base",
    "grasp",
    "q_init",
    "locked_joints",
    "torque_limits",
    "velocity_limits",
    "acceleration_limits",
    "jerk_limits",
    "torque_rate_limits",
    "friction",
}
_REQUIRED = {"name", "tool_frame", "base", "grasp", "q_init"}
#: the per-joint vectors a robot may give
_JOINT_VECTORS = (
    "torque_limits",
    "velocity_limits",
    "acceleration_limits",
    "jerk_limits",
    "torque_rate_limits",
    "friction",
)


def _numbers(v: Any) -> bool:
    return isinstance(v, list) and all(
        isinstance(x, int | float) and not isinstance(x, bool) for x in v
    )


def _pose(t: dict[str, Any], key: str, label: str) -> tuple[Any, Any]:
    v = t[key]
    if not isinstance(v, dict) or set(v) != {"xyz", "rpy"}:
        raise ScenarioError(f"{label}.{key}", f"expected {{xyz = [..], rpy = [..]}}, got {v!r}")
    return v["xyz"], v["rpy"]


def _locked(t: dict[str, Any], label: str) -> tuple[tuple[str, Any], ...]:
    """``locked_joints``: a table ``{joint = value}``, or a list of joints locked at 0."""
    lj = t.get("locked_joints", {})
    if isinstance(lj, dict):
        locked = tuple((str(k), v) for k, v in lj.items())
    elif isinstance(lj, list) and all(isinstance(k, str) for k in lj):
        locked = tuple((k, 0.0) for k in lj)
    else:
        raise ScenarioError(
            f"{label}.locked_joints", f"expected a table {{joint = value}}, got {lj!r}"
        )
    for jn, v in locked:
        if isinstance(v, bool) or not isinstance(v, int | float):
            raise ScenarioError(f"{label}.locked_joints.{jn}", f"expected a number, got {v!r}")
    return locked


def _urdf(t: dict[str, Any], base_dir: Path | None) -> str | None:
    """``urdf`` made absolute: relative to ``base_dir`` (default: the current directory)."""
    urdf = t.get("urdf")
    if urdf is None:
        return None
    p = Path(urdf).expanduser()
    if not p.is_absolute():
        p = (base_dir or Path.cwd()) / p
    return str(p.resolve())


def parse_robot(raw: Any, where: str, base_dir: Path | None) -> SpatialRobot:
    """A ``[[robots]]`` table ``where`` (``robots[i]``) as a loaded :class:`SpatialRobot`;
    a relative ``urdf`` is read from ``base_dir``."""
    t = table(raw, where)
    check_keys(t, where, _KEYS, _REQUIRED)
    name = robot_name(t["name"], f"{where}.name")
    label = f"robots[{name!r}]"
    for key in ("model", "urdf", "tool_frame"):
        if key in t and not isinstance(t[key], str):
            raise ScenarioError(f"{label}.{key}", f"expected a string, got {t[key]!r}")
    urdf = _urdf(t, base_dir)
    locked = _locked(t, label)
    q0 = t["q_init"]
    if not _numbers(q0):
        raise ScenarioError(f"{label}.q_init", f"expected a list of numbers, got {given(q0)}")
    for key in _JOINT_VECTORS:
        v = t.get(key)
        if v is not None and not _numbers(v):
            raise ScenarioError(f"{label}.{key}", f"expected a list of numbers, got {given(v)}")
    (bx, br), (gx, gr) = _pose(t, "base", label), _pose(t, "grasp", label)
    return SpatialRobot(
        name=name,
        model=t.get("model"),
        urdf=urdf,
        tool_frame=t["tool_frame"],
        base_xyz=bx,
        base_rpy=br,
        grasp_xyz=gx,
        grasp_rpy=gr,
        q_init=tuple(q0),
        locked_joints=locked,
        torque_limits=t.get("torque_limits"),
        velocity_limits=t.get("velocity_limits"),
        acceleration_limits=t.get("acceleration_limits"),
        jerk_limits=t.get("jerk_limits"),
        torque_rate_limits=t.get("torque_rate_limits"),
        friction=t.get("friction"),
    )


def check_robot(robot: Any, where: str) -> SpatialRobot:
    """``robot`` (checked on construction)."""
    if not isinstance(robot, SpatialRobot):
        raise ScenarioError(where, f"expected a SpatialRobot, got {robot!r}")
    return robot


def parse_path(raw: Any) -> PanelPath:
    """The ``[path]`` table: ``{xyz, rpy}`` poses."""
    kind, waypoints = path_waypoints(raw)
    return PanelPath.from_waypoints(kind, waypoints)


def check_cell(cell: Cell) -> dict[str, Any]:
    """The checked path and canonical panel fields (COM, inertia rows, size) of
    ``cell`` (its robots checked already)."""
    if not isinstance(cell.path, PanelPath):
        raise ScenarioError(
            "path", f"expected a spatial path ({{xyz, rpy}} poses), got {cell.path!r}"
        )
    panel = PanelSpec(mass=cell.mass, com=cell.com, inertia=cell.inertia, size=cell.size)
    return {
        "com": tuple(float(v) for v in panel.com),
        "inertia": tuple(tuple(float(v) for v in row) for row in panel.inertia),
        "size": None if panel.size is None else tuple(float(v) for v in panel.size),
    }


def check_payload(mass: Any, com: Any, inertia: Any, where: str) -> Payload:
    """One payload of the set (issue 19): mass, COM (3,) [m], inertia (3 diagonal
    values or 3×3) about the COM in panel axes [kg·m²], checked as ``[object]`` is."""
    mass = number(mass, f"{where}.mass", positive=True)
    try:
        panel = PanelSpec(mass=mass, com=com, inertia=inertia)
    except (TypeError, ValueError):
        raise ScenarioError(
            f"{where}.inertia", f"expected 3 diagonal values or a 3×3 matrix, got {inertia!r}"
        ) from None
    except ScenarioError as exc:
        message = str(exc)[len(exc.field) + 2 :]
        raise ScenarioError(exc.field.replace("object.", f"{where}.", 1), message) from None
    rows = tuple(tuple(float(v) for v in row) for row in panel.inertia)
    return Payload(panel.mass, tuple(float(v) for v in panel.com), rows)


def obstacle_pose(value: Any, where: str) -> tuple[tuple[float, ...], tuple[float, ...]]:
    """An obstacle's ``pose = {xyz, rpy}`` (``where`` names it), checked."""
    if not isinstance(value, dict) or set(value) != {"xyz", "rpy"}:
        raise ScenarioError(where, f"expected {{xyz = [..], rpy = [..]}}, got {value!r}")
    xyz = vector(shown(value["xyz"]), f"{where}.xyz", 3)
    rpy = vector(shown(value["rpy"]), f"{where}.rpy", 3)
    return xyz, rpy


def pose_toml(xyz: Any, rpy: Any) -> str:
    """A pose as the TOML inline table ``{ xyz = [..], rpy = [..] }``."""
    return _pose_toml(xyz, rpy)


def _pose_toml(xyz: Any, rpy: Any) -> str:
    xyz, rpy = [float(v) for v in xyz], [float(v) for v in rpy]
    return f"{{ xyz = {toml_value(xyz)}, rpy = {toml_value(rpy)} }}"


def robot_to_toml(robot: SpatialRobot) -> list[str]:
    """The lines of ``robot``'s ``[[robots]]`` table (after its header): its resolved
    limits, and its ``model`` or absolute ``urdf``."""
    r = robot
    lines = [f"name = {toml_value(r.name)}"]
    if r.model is not None:
        lines.append(f"model = {toml_value(r.model)}")
    else:
        lines.append(f"urdf = {toml_value(r.urdf)}")
    lines += [
        f"tool_frame = {toml_value(r.tool_frame)}",
        f"base = {_pose_toml(r.base_xyz, r.base_rpy)}",
        f"grasp = {_pose_toml(r.grasp_xyz, r.grasp_rpy)}",
        f"q_init = {toml_value(list(r.q_init))}",
    ]
    if r.locked_joints:
        inner = ", ".join(f"{toml_key(k)} = {toml_value(v)}" for k, v in r.locked_joints)
        lines.append(f"locked_joints = {{ {inner} }}")
    for k in _JOINT_VECTORS:
        if getattr(r, k) is not None:
            lines.append(f"{k} = {toml_value(list(getattr(r, k)))}")
    return lines


def path_to_toml(path: PanelPath) -> list[str]:
    """The lines of the ``[path]`` table after its ``kind``."""
    poses = [_pose_toml(x, r) for x, r in zip(path.xyz, path.rpy, strict=True)]
    if path.kind == "line":
        return [f"start = {poses[0]}", f"end = {poses[1]}"]
    return ["waypoints = [", *(f"  {p}," for p in poses), "]"]


def panel_to_toml(cell: Cell) -> list[str]:
    """The lines of the ``[object]`` table after its ``mass``."""
    lines = [
        f"com = {toml_value(list(cell.com))}",
        f"inertia = {toml_value([list(r) for r in cell.inertia])}",
    ]
    if cell.size is not None:
        lines.append(f"size = {toml_value(list(cell.size))}")
    return lines
