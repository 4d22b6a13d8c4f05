"""The 3-D scene of 3R arms in the vertical plane (a :class:`~colift.robots.scene3d.Scene3D`).

The arms move in the plane ``z = 0`` of their own ``(x, y)`` frame, ``y`` the altitude:
each link is a box between its joints, each joint a cylinder along ``z``, the panel a
slab spanning every grasp point (its depth along ``z`` only for show). The scene's
``display`` turns ``y`` up.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from ...core.path import sample_in_plane
from ..base import Cell
from ..scene3d import Part3D, Scene3D, homogeneous, static, translated
from .kinematics import forward_kinematics

__all__ = ["DISPLAY", "scene3d"]

#: the viewer's frame (``z`` up) from the arms' ``(x, y, z)``, ``y`` up: a quarter
#: turn about ``x``
DISPLAY = np.array(
    [[1.0, 0.0, 0.0, 0.0], [0.0, 0.0, -1.0, 0.0], [0.0, 1.0, 0.0, 0.0], [0.0, 0.0, 0.0, 1.0]]
)
#: link width and depth, joint radius, panel thickness and depth [m]
LINK_W, JOINT_R, PANEL_T, PANEL_D = 0.06, 0.045, 0.03, 0.4
PANEL_COLOR = "#4a6078"


def _rot_z(angle: np.ndarray) -> np.ndarray:
    """Rotations (F, 3, 3) by ``angle`` (F,) about ``z``."""
    c, s = np.cos(angle), np.sin(angle)
    R = np.zeros((angle.size, 3, 3))
    R[:, 0, 0], R[:, 0, 1], R[:, 1, 0], R[:, 1, 1], R[:, 2, 2] = c, -s, s, c, 1.0
    return R


def _xyz(p: np.ndarray) -> np.ndarray:
    """Points (F, 2) of the plane as (F, 3) at ``z = 0``."""
    return np.column_stack([p, np.zeros(p.shape[0])])


def _arm_parts(robot: object, q: np.ndarray, color: str) -> list[Part3D]:
    """One arm at the joints ``q`` (F, 3): its links, its joints and its tool marker."""
    pts = forward_kinematics(robot, q)  # (F, 4, 2): base, joints, tool
    name = robot.name  # type: ignore[attr-defined]
    parts = []
    for k in range(pts.shape[1] - 1):
        a, b = pts[:, k], pts[:, k + 1]
        d = b - a
        length = float(np.linalg.norm(d[0]))
        pose = homogeneous(_rot_z(np.arctan2(d[:, 1], d[:, 0])), _xyz(0.5 * (a + b)))
        parts.append(
            Part3D(f"{name}/link{k + 1}", "box", pose, color, size=(length, LINK_W, LINK_W))
        )
        parts.append(
            Part3D(
                f"{name}/joint{k + 1}",
                "cylinder",
                translated(_xyz(a)),
                "#404040",
                size=(JOINT_R, 1.6 * LINK_W),
            )
        )
    parts.append(
        Part3D(f"{name}/tool", "sphere", translated(_xyz(pts[:, -1])), "#ffd400", size=(0.025,))
    )
    return parts


def scene3d(cell: Cell, s: np.ndarray, q: Sequence[np.ndarray], colors: Sequence[str]) -> Scene3D:
    """The cell at frames ``s`` (F,) with joints ``q`` (one (F, 3) per robot)."""
    X = sample_in_plane(cell.path, np.asarray(s, dtype=float)).X
    To = homogeneous(_rot_z(X[:, 2]), _xyz(X[:, :2]))
    gx = [r.grasp[0] for r in cell.robots]
    ends = (min(min(gx), -max(gx)) - 0.15, max(max(gx), -min(gx)) + 0.15)
    slab = translated(np.array([[0.5 * (ends[0] + ends[1]), 0.0, 0.0]]))
    parts = [
        Part3D(
            "panel/box",
            "box",
            To @ slab,
            PANEL_COLOR,
            size=(ends[1] - ends[0], PANEL_T, PANEL_D),
            opacity=0.85,
        )
    ]
    for i, r in enumerate(cell.robots):
        parts += _arm_parts(r, np.asarray(q[i], dtype=float), colors[i])
        grasp = To @ translated(np.array([[r.grasp[0], r.grasp[1], 0.0]]))
        parts.append(Part3D(f"panel/grasp_{r.name}", "sphere", grasp, colors[i], size=(0.018,)))
        base = np.array([r.base[0], r.base[1] - 0.03, 0.0])
        parts.append(
            Part3D(
                f"bases/{r.name}",
                "box",
                static(translated(base)[0]),
                colors[i],
                size=(0.16, 0.06, 0.16),
            )
        )
    path = _xyz(sample_in_plane(cell.path, np.linspace(0.0, 1.0, 101)).X[:, :2])
    # seen from the front: the plane of the arms faces the camera
    return Scene3D((), tuple(parts), path, DISPLAY, camera=(0.3, -2.0, 0.45))
