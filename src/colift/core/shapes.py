"""The fixed shapes of a cell (``[[obstacles]]``) and the bodies a clearance check
measures (docs/scenarios.md, "Obstacles"; issue 21).

An :class:`Obstacle` is plain, frozen data a view can draw: its ``shape``, its size and
its pose as ``xyz`` plus ``rpy`` (URDF's convention, ``R = Rz(yaw) Ry(pitch) Rx(roll)``)
or as the 4×4 :attr:`Obstacle.transform`. A cell moving in a plane stores its pose
``[x, y, θ]`` as ``xyz = (x, y, 0)``, ``rpy = (0, 0, θ)``; its box is then a rectangle
of ``size = (x, y)`` and its sphere or cylinder a disc of ``radius``.

A :class:`Body` is one thing a robot kind's collision world holds (a link's geometry,
the panel, an obstacle, the floor): what the check needs to name it, to sort its pairs
into classes and to leave out the pairs that may touch.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["OBSTACLE_SHAPES", "Body", "Obstacle", "rpy_matrix"]

#: the shapes an ``[[obstacles]]`` table may name
OBSTACLE_SHAPES = ("box", "cylinder", "sphere")


def rpy_matrix(rpy: tuple[float, float, float] | np.ndarray) -> np.ndarray:
    """``Rz(yaw) Ry(pitch) Rx(roll)`` (3, 3) of ``rpy = (roll, pitch, yaw)`` [rad]."""
    r, p, y = (float(v) for v in rpy)
    cr, sr, cp, sp, cy, sy = np.cos(r), np.sin(r), np.cos(p), np.sin(p), np.cos(y), np.sin(y)
    return np.array(
        [
            [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
            [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
            [-sp, cp * sr, cp * cr],
        ]
    )


@dataclass(frozen=True)
class Obstacle:
    """A fixed obstacle of the cell, checked (by the scenario) on construction.

    Attributes
    ----------
    name
        Unique among the obstacles; not ``panel`` or ``floor`` nor a robot's name.
    shape
        ``"box"``, ``"cylinder"`` (along its own ``z``) or ``"sphere"``.
    size
        A box's edge lengths [m] (3 in space, 2 in a plane); ``()`` otherwise.
    radius, length
        A sphere's or cylinder's radius [m] and a cylinder's length [m] (``None``
        where the shape has none; a disc in a plane has no length).
    xyz, rpy
        The pose of its centre in world [m, rad].
    """

    name: str
    shape: str
    size: tuple[float, ...] = ()
    radius: float | None = None
    length: float | None = None
    xyz: tuple[float, float, float] = (0.0, 0.0, 0.0)
    rpy: tuple[float, float, float] = (0.0, 0.0, 0.0)

    @property
    def transform(self) -> np.ndarray:
        """The pose as a homogeneous 4×4 matrix (world from obstacle)."""
        T = np.eye(4)
        T[:3, :3] = rpy_matrix(self.rpy)
        T[:3, 3] = self.xyz
        return T


@dataclass(frozen=True)
class Body:
    """One body of a collision world.

    ``name`` is how a pair is reported and how ``allowed_contacts`` names it:
    ``robot.link`` for a robot's link, ``panel``, an obstacle's name, ``floor``.
    ``robot`` is the index of the robot it belongs to (``None``: panel, obstacle or
    floor); ``link`` its link's name; ``joint`` and ``parent`` the index of the joint
    that moves it and of that joint's parent in its robot's chain (adjacent links:
    one's joint is the other's, or its parent); ``holds`` whether it holds the panel
    (its link carries the grasp point); ``root`` whether it is fixed to the robot's base.
    """

    name: str
    kind: str  # "arm", "panel", "obstacle"
    robot: int | None = None
    link: str = ""
    joint: int = -1
    parent: int = -1
    holds: bool = False
    root: bool = False

    def adjacent(self, other: Body) -> bool:
        """Whether both are links of one arm that are the same or neighbours."""
        if self.robot is None or self.robot != other.robot:
            return False
        return self.joint == other.joint or self.parent == other.joint or other.parent == self.joint
