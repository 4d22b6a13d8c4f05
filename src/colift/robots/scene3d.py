"""A kind-neutral 3-D scene of a plan's motion: shapes, their poses per frame, the path.

A kind describes what it draws (:meth:`~colift.robots.base.RobotKind.scene3d`) as a
:class:`Scene3D`; the output layer (:mod:`colift.output.view3d`) turns it into an
interactive page. Poses are homogeneous 4×4 matrices in the kind's world frame; the
scene's ``display`` matrix takes that frame to the viewer's, whose ``z`` is up.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Literal

import numpy as np

from ..errors import ColiftError

__all__ = [
    "SHAPES",
    "Mesh3D",
    "Part3D",
    "Scene3D",
    "decimate",
    "homogeneous",
    "static",
    "translated",
]

#: the shapes a part may have: a triangle mesh, a box ``(x, y, z)``, a sphere ``(r,)``
#: and a cylinder ``(r, h)`` along its own ``z`` axis [m]
SHAPES = ("mesh", "box", "sphere", "cylinder")
Shape = Literal["mesh", "box", "sphere", "cylinder"]


@dataclass(frozen=True)
class Mesh3D:
    """A triangle mesh in its part's frame: ``vertices`` (V, 3) float32 [m] and
    ``triangles`` (T, 3) uint32 indices into them."""

    vertices: np.ndarray
    triangles: np.ndarray

    def __post_init__(self) -> None:
        v = np.ascontiguousarray(self.vertices, dtype=np.float32)
        t = np.ascontiguousarray(self.triangles, dtype=np.uint32)
        if v.ndim != 2 or v.shape[1] != 3 or t.ndim != 2 or t.shape[1] != 3:
            raise ColiftError(f"mesh: vertices {v.shape} and triangles {t.shape} must be (·, 3)")
        if t.size and int(t.max()) >= v.shape[0]:
            raise ColiftError(f"mesh: triangle index {int(t.max())} >= {v.shape[0]} vertices")
        object.__setattr__(self, "vertices", v)
        object.__setattr__(self, "triangles", t)


@dataclass(frozen=True)
class Part3D:
    """One drawn shape: ``name`` a ``/``-separated path unique in its scene (e.g.
    ``left/tool``), its ``shape`` and ``size`` (:data:`SHAPES`), colour ``#rrggbb``, and
    ``poses`` (F, 4, 4): one per frame, or (1, 4, 4) for a part that does not move.
    ``mesh`` indexes :attr:`Scene3D.meshes` for a ``mesh`` part."""

    name: str
    shape: Shape
    poses: np.ndarray
    color: str
    size: tuple[float, ...] = ()
    mesh: int = -1
    opacity: float = 1.0

    def __post_init__(self) -> None:
        if self.shape not in SHAPES:
            raise ColiftError(
                f"part {self.name!r}: shape must be one of {SHAPES}, got {self.shape!r}"
            )
        P = np.asarray(self.poses, dtype=float)
        if P.ndim != 3 or P.shape[1:] != (4, 4):
            raise ColiftError(f"part {self.name!r}: poses must be (F, 4, 4), got {P.shape}")
        object.__setattr__(self, "poses", P)


@dataclass(frozen=True)
class Scene3D:
    """What a kind draws of a plan at ``F`` frames: the meshes its parts share, the
    parts, the panel frame's path (N, 3) [m], ``display`` (4, 4), the viewer's frame
    (``z`` up) from the kind's world frame, and ``camera``, the direction (viewer's
    frame) from the cell's centre to the camera at first."""

    meshes: tuple[Mesh3D, ...]
    parts: tuple[Part3D, ...]
    path: np.ndarray
    display: np.ndarray = field(default_factory=lambda: np.eye(4))
    camera: tuple[float, float, float] = (1.2, -1.6, 0.9)


def homogeneous(R: np.ndarray, p: np.ndarray) -> np.ndarray:
    """Poses (F, 4, 4) of rotations ``R`` (F, 3, 3) and translations ``p`` (F, 3)."""
    R, p = np.asarray(R, dtype=float), np.asarray(p, dtype=float)
    out = np.zeros((R.shape[0], 4, 4))
    out[:, :3, :3] = R
    out[:, :3, 3] = p
    out[:, 3, 3] = 1.0
    return out


def translated(p: np.ndarray) -> np.ndarray:
    """Poses (F, 4, 4) without rotation at points ``p`` (F, 3)."""
    p = np.atleast_2d(np.asarray(p, dtype=float))
    return homogeneous(np.broadcast_to(np.eye(3), (p.shape[0], 3, 3)), p)


def static(pose: np.ndarray) -> np.ndarray:
    """One pose (4, 4) as the (1, 4, 4) poses of a part that does not move."""
    return np.asarray(pose, dtype=float).reshape(1, 4, 4)


def decimate(vertices: np.ndarray, triangles: np.ndarray, cell: float) -> Mesh3D:
    """The mesh simplified by vertex clustering on a grid of ``cell`` [m]: the vertices
    in one cell merge into their mean, triangles that collapse are dropped, duplicate
    triangles kept once. The shape stays within about ``cell`` of the original."""
    v = np.asarray(vertices, dtype=float)
    t = np.asarray(triangles, dtype=np.int64)
    if cell <= 0 or v.shape[0] == 0:
        return Mesh3D(v, t)
    key = np.floor((v - v.min(axis=0)) / cell).astype(np.int64)
    _, cluster, counts = np.unique(key, axis=0, return_inverse=True, return_counts=True)
    cluster = cluster.ravel()
    merged = np.zeros((counts.size, 3))
    np.add.at(merged, cluster, v)
    merged /= counts[:, None]
    tc = cluster[t]
    keep = (tc[:, 0] != tc[:, 1]) & (tc[:, 1] != tc[:, 2]) & (tc[:, 0] != tc[:, 2])
    tc = tc[keep]
    _, first = np.unique(np.sort(tc, axis=1), axis=0, return_index=True)
    tc = tc[np.sort(first)]
    used, remap = np.unique(tc, return_inverse=True)
    return Mesh3D(merged[used], remap.reshape(-1, 3))
