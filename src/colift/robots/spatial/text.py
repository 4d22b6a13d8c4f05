"""The spatial cell in words: its path and its robots (``colift plan``'s first line)."""

from __future__ import annotations

from pathlib import Path

from ..base import Cell

__all__ = ["describe"]


def describe(cell: Cell) -> tuple[str, str]:
    """``("line path from (xyz | rpy) = (… | …) to (… | …) [m | rad]",
    "2 spatial robots (a: ur5, b: arm.urdf)")``: each robot's named model, else its
    URDF file's name."""
    path = cell.path
    xyz, rpy = path.xyz, path.rpy
    pose = [
        f"({', '.join(f'{float(v):g}' for v in xyz[k])} | "
        f"{', '.join(f'{float(v):g}' for v in rpy[k])})"
        for k in (0, -1)
    ]
    via = f" through {len(xyz)} waypoints" if path.kind == "spline" else ""
    models = ", ".join(f"{r.name}: {r.model or Path(str(r.urdf)).name}" for r in cell.robots)
    return (
        f"{path.kind} path{via} from (xyz | rpy) = {pose[0]} to {pose[1]} [m | rad]",
        f"{len(cell.robots)} spatial robots ({models})",
    )
