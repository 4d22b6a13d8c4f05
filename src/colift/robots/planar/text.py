"""The planar cell in words: its path and its robots (``colift plan``'s first line)."""

from __future__ import annotations

from ..base import Cell

__all__ = ["describe"]


def describe(cell: Cell) -> tuple[str, str]:
    """``("line path from (x, y, θ) = (…) to (…) [m, m, rad]", "2 robots (a, b)")``."""
    path = cell.path
    wp = path.waypoints
    pose = [f"({', '.join(f'{v:g}' for v in p)})" for p in (wp[0], wp[-1])]
    via = f" through {len(wp)} waypoints" if path.kind == "spline" else ""
    names = ", ".join(r.name for r in cell.robots)
    return (
        f"{path.kind} path{via} from (x, y, θ) = {pose[0]} to {pose[1]} [m, m, rad]",
        f"{len(cell.robots)} robots ({names})",
    )
