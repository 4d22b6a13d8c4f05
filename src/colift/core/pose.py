"""SE(3) helpers: poses, rotations, cross products (design.md §8).

Poses are ``xyz`` plus ``rpy`` in URDF's convention, ``R = Rz(yaw) Ry(pitch) Rx(roll)``
(``pinocchio.rpy.rpyToMatrix``). Vectors are world axes unless a name says otherwise.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import pinocchio as pin

from ..errors import ScenarioError
from ..fields import given

__all__ = [
    "check_vector",
    "pose_from_xyz_rpy",
    "rotation_from_rpy",
    "skew",
    "xyz_rpy_from_pose",
]


def check_vector(value: object, length: int, field: str) -> np.ndarray:
    """``value`` as a finite float64 array of shape (length,).

    Raises
    ------
    ScenarioError
        Naming ``field`` and the value if the length is wrong or an element is not a
        finite number.
    """
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise ScenarioError(field, f"expected {length} numbers, got {given(value)}") from None
    if arr.shape != (length,):
        raise ScenarioError(field, f"expected {length} numbers, got {given(value)}")
    if not np.all(np.isfinite(arr)):
        raise ScenarioError(field, f"must be finite numbers, got {given(value)}")
    return arr


def rotation_from_rpy(rpy: Sequence[float] | np.ndarray) -> np.ndarray:
    """``Rz(yaw) Ry(pitch) Rx(roll)`` for ``rpy = (roll, pitch, yaw)`` [rad], shape (3, 3)."""
    r, p, y = (float(v) for v in rpy)
    return np.asarray(pin.rpy.rpyToMatrix(r, p, y))


def pose_from_xyz_rpy(
    xyz: Sequence[float] | np.ndarray, rpy: Sequence[float] | np.ndarray, field: str = "pose"
) -> pin.SE3:
    """The pose ``(R(rpy), xyz)`` as a :class:`pinocchio.SE3`; ``field`` names it in errors."""
    p = check_vector(xyz, 3, f"{field}.xyz")
    a = check_vector(rpy, 3, f"{field}.rpy")
    return pin.SE3(rotation_from_rpy(a), p)


def xyz_rpy_from_pose(T: pin.SE3) -> tuple[np.ndarray, np.ndarray]:
    """Inverse of :func:`pose_from_xyz_rpy`: ``(xyz (3,), rpy (3,))``."""
    return np.array(T.translation), np.asarray(pin.rpy.matrixToRpy(T.rotation))


def cross_rows(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """``a × b`` row by row, (M, 3), either side broadcast (``np.cross`` costs several
    times more at the sizes of a path's samples)."""
    out = np.empty(np.broadcast_shapes(a.shape, b.shape))
    out[:, 0] = a[:, 1] * b[:, 2] - a[:, 2] * b[:, 1]
    out[:, 1] = a[:, 2] * b[:, 0] - a[:, 0] * b[:, 2]
    out[:, 2] = a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0]
    return out


def skew(v: np.ndarray) -> np.ndarray:
    """``[v]×`` such that ``[v]× w = v × w``; ``v`` (..., 3) → (..., 3, 3)."""
    v = np.asarray(v, dtype=float)
    out = np.zeros(v.shape[:-1] + (3, 3))
    out[..., 0, 1] = -v[..., 2]
    out[..., 0, 2] = v[..., 1]
    out[..., 1, 0] = v[..., 2]
    out[..., 1, 2] = -v[..., 0]
    out[..., 2, 0] = -v[..., 1]
    out[..., 2, 1] = v[..., 0]
    return out
