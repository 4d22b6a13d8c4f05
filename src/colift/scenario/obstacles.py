"""The cell's fixtures: ``[[obstacles]]`` and ``[cell] floor`` (docs/scenarios.md,
"Obstacles"), read, checked and written back.

The shape fields are the same for every robot kind; the pose is the kind's
(``RobotKind.obstacle_pose``: ``{xyz, rpy}`` in space, ``[x, y, θ]`` in a plane), and
so is the number of a box's edges (``RobotKind.obstacle_axes``).
"""

from __future__ import annotations

from typing import Any

from ..core.shapes import OBSTACLE_SHAPES, Obstacle
from ..errors import ScenarioError
from ..fields import check_keys, given, number, robot_name, shown, table, toml_value, vector
from ..robots.base import RobotKind

__all__ = [
    "RESERVED_NAMES",
    "check_obstacles",
    "obstacles_to_toml",
    "parse_cell",
    "parse_obstacles",
]

#: names the check gives bodies of its own: an obstacle may not take them
RESERVED_NAMES = ("panel", "floor")
#: the most obstacles a scenario may have (every one is checked against every link)
MAX_OBSTACLES = 64
_KEYS = {"name", "shape", "size", "radius", "length", "pose"}


def _shape_fields(t: dict[str, Any], where: str, axes: int) -> dict[str, Any]:
    """``size``, ``radius``, ``length`` of an obstacle table ``t``, checked for its shape."""
    shape = t.get("shape")
    if shape not in OBSTACLE_SHAPES:
        raise ScenarioError(
            f"{where}.shape", f"must be one of {', '.join(OBSTACLE_SHAPES)}, got {given(shape)}"
        )
    need = {"box": {"size"}, "sphere": {"radius"}, "cylinder": {"radius", "length"}}[shape]
    if shape == "cylinder" and axes == 2:
        need = {"radius"}  # a disc in the plane
    for key in ("size", "radius", "length"):
        if key in need and key not in t:
            raise ScenarioError(f"{where}.{key}", f"missing: a {shape} needs {' and '.join(need)}")
        if key not in need and key in t:
            raise ScenarioError(
                f"{where}.{key}", f"a {shape} here has no {key}, got {given(t[key])}"
            )
    out: dict[str, Any] = {"shape": shape}
    if "size" in need:
        out["size"] = vector(shown(t["size"]), f"{where}.size", axes, positive=True)
    if "radius" in need:
        out["radius"] = number(t["radius"], f"{where}.radius", positive=True)
    if "length" in need:
        out["length"] = number(t["length"], f"{where}.length", positive=True)
    return out


def _one(t: dict[str, Any], where: str, kind: RobotKind, xyz: Any, rpy: Any) -> Obstacle:
    name = robot_name(t.get("name"), f"{where}.name")
    if name in RESERVED_NAMES:
        raise ScenarioError(f"{where}.name", f"{name!r} names the check's own body")
    return Obstacle(name=name, xyz=xyz, rpy=rpy, **_shape_fields(t, where, kind.obstacle_axes))


def parse_obstacles(raw: Any, kind: RobotKind) -> tuple[Obstacle, ...]:
    """The ``[[obstacles]]`` array of tables as checked obstacles."""
    if not isinstance(raw, list):
        raise ScenarioError("obstacles", f"expected an array of tables, got {given(raw)}")
    out = []
    for i, raw_t in enumerate(raw):
        where = f"obstacles[{i}]"
        t = table(raw_t, where)
        check_keys(t, where, _KEYS, {"name", "shape", "pose"})
        xyz, rpy = kind.obstacle_pose(t["pose"], f"{where}.pose")
        out.append(_one(t, where, kind, xyz, rpy))
    return tuple(out)


def check_obstacles(
    obstacles: Any, kind: RobotKind, robots: tuple[str, ...]
) -> tuple[Obstacle, ...]:
    """``obstacles`` (built in code or parsed) checked as the tables would be: each an
    :class:`Obstacle` of a shape the kind has, names unique and not a robot's."""
    if not isinstance(obstacles, list | tuple):
        raise ScenarioError(
            "obstacles", f"expected a sequence of obstacles, got {given(obstacles)}"
        )
    if len(obstacles) > MAX_OBSTACLES:
        raise ScenarioError("obstacles", f"at most {MAX_OBSTACLES}, got {len(obstacles)}")
    out = []
    for i, ob in enumerate(obstacles):
        where = f"obstacles[{i}]"
        if not isinstance(ob, Obstacle):
            raise ScenarioError(where, f"expected an Obstacle, got {given(ob)}")
        t = {"name": ob.name, "shape": ob.shape}
        t |= {"size": list(ob.size)} if ob.size else {}
        t |= {k: getattr(ob, k) for k in ("radius", "length") if getattr(ob, k) is not None}
        xyz, rpy = kind.obstacle_pose(kind.obstacle_pose_value(ob), f"{where}.pose")
        if not _same(xyz, ob.xyz) or not _same(rpy, ob.rpy):
            raise ScenarioError(
                f"{where}.pose",
                f"the robots' kind places obstacles at {given(xyz)} {given(rpy)} (xyz, rpy), "
                f"not {given(ob.xyz)} {given(ob.rpy)}: give a pose it can hold",
            )
        out.append(_one(t, where, kind, xyz, rpy))
    names = [o.name for o in out]
    for n in names:
        if names.count(n) > 1 or n in robots:
            what = "another obstacle's" if names.count(n) > 1 else "a robot's"
            raise ScenarioError("obstacles.name", f"{n!r} is already {what} name")
    return tuple(out)


def _same(a: Any, b: Any) -> bool:
    """Whether two poses' parts are the same numbers (the kind dropped none)."""
    try:
        return len(a) == len(b) and all(float(x) == float(y) for x, y in zip(a, b, strict=True))
    except (TypeError, ValueError):
        return False


def parse_cell(raw: Any) -> float | None:
    """The ``[cell]`` table's ``floor`` [m] (``None``: no floor)."""
    t = table(raw, "cell")
    check_keys(t, "cell", {"floor"}, set())
    return None if "floor" not in t else number(t["floor"], "cell.floor")


def obstacles_to_toml(
    obstacles: tuple[Obstacle, ...], floor: float | None, kind: RobotKind
) -> list[str]:
    """The ``[cell]`` table (where there is a floor) and the ``[[obstacles]]`` tables."""
    lines: list[str] = []
    if floor is not None:
        lines += ["", "[cell]", f"floor = {toml_value(floor)}"]
    for ob in obstacles:
        lines += ["", "[[obstacles]]", f"name = {toml_value(ob.name)}"]
        lines.append(f"shape = {toml_value(ob.shape)}")
        if ob.size:
            lines.append(f"size = {toml_value(list(ob.size))}")
        for key in ("radius", "length"):
            if getattr(ob, key) is not None:
                lines.append(f"{key} = {toml_value(getattr(ob, key))}")
        lines.append(f"pose = {kind.pose_to_toml(ob)}")
    return lines
