"""The spatial cell's collision world (issue 21): the URDFs' collision geometry through
Pinocchio's ``GeometryModel``, distances by ``coal``.

Each robot's collision meshes are read by ``pinocchio.buildGeomFromUrdf`` onto its
loaded (reduced, placed) model; a mesh is checked as its convex hull
(``coal.Convex.convexHull``: it contains the mesh, so a distance is never larger than
the mesh's own), the URDF's primitives as they are. The panel is the box of its
``[object] size`` on its COM, the obstacles coal's ``Box``, ``Cylinder`` and ``Sphere``,
the floor a ``Halfspace``.

Broad phase: every body has a bounding box in its own axes; the largest gap between two
such boxes along their six face normals (the floor: the lowest corner's height) bounds
a pair's distance from below, for every pair at every point at once, and coal is asked
only where that bound could be the smallest distance (:mod:`colift.planning.clearance`).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import coal
import numpy as np
import pinocchio as pin

from ...core.shapes import Body
from ...errors import RobotModelError
from ..base import Cell
from .panel import PanelSpec
from .path import sample_spatial_path
from .robot import robots_share_dir

__all__ = ["SpatialPlaced", "SpatialWorld", "hull", "robot_geometry"]


def hull(geometry: Any) -> Any:
    """A coal geometry to check: the convex hull of a mesh, a primitive as it is."""
    if isinstance(geometry, coal.BVHModelBase):
        V = np.asarray(geometry.vertices(), dtype=float)
        return coal.Convex.convexHull(list(V), False, "")
    return geometry


def _local_box(geometry: Any) -> tuple[np.ndarray, np.ndarray]:
    """A box around a coal geometry, in its own axes: ``(centre (3,), half edges (3,))``."""
    if isinstance(geometry, coal.ConvexBase):
        V = np.asarray(geometry.points(), dtype=float)
        lo, hi = V.min(axis=0), V.max(axis=0)
        return 0.5 * (lo + hi), 0.5 * (hi - lo)
    if isinstance(geometry, coal.Box):
        return np.zeros(3), np.asarray(geometry.halfSide, dtype=float)
    if isinstance(geometry, coal.Sphere):
        return np.zeros(3), np.full(3, float(geometry.radius))
    if isinstance(geometry, coal.Cylinder | coal.Capsule | coal.Cone):
        r, h = float(geometry.radius), float(geometry.halfLength)
        return np.zeros(3), np.array([r, r, h + (r if isinstance(geometry, coal.Capsule) else 0)])
    raise RobotModelError("collision", f"unsupported collision geometry {type(geometry).__name__}")


_GEOMETRY: dict[Any, tuple[tuple[str, int, Any, np.ndarray], ...]] = {}


def robot_geometry(arm: Any) -> tuple[tuple[str, int, Any, np.ndarray], ...]:
    """The collision geometry of a loaded arm: ``(link, joint, geometry, placement
    in its joint's frame (4, 4))`` each (cached per arm's spec and URDF)."""
    key = (arm.spec, str(arm.urdf))
    if key not in _GEOMETRY:
        if len(_GEOMETRY) > 32:
            _GEOMETRY.clear()
        _GEOMETRY[key] = _read_geometry(arm, str(arm.urdf))
    return _GEOMETRY[key]


def _read_geometry(arm: Any, urdf: str) -> tuple[tuple[str, int, Any, np.ndarray], ...]:
    share = robots_share_dir().parent.parent
    try:
        gm = pin.buildGeomFromUrdf(arm.model, urdf, pin.COLLISION, package_dirs=[str(share)])
    except ValueError as exc:
        raise RobotModelError("urdf", f"collision geometry of {urdf!r}: {exc}") from None
    out = []
    for g in gm.geometryObjects:
        link = arm.model.frames[g.parentFrame].name
        out.append((link, int(g.parentJoint), hull(g.geometry), g.placement.homogeneous.copy()))
    return tuple(out)


@dataclass(frozen=True)
class SpatialPlaced:
    """The bodies at M points: poses ``T`` (M, B, 4, 4), their bounding boxes' world
    centres (M, B, 3) and half edges (B, 3) (in the body's axes); the floor's index
    and height (``-1``: none)."""

    T: np.ndarray
    centre: np.ndarray
    half: np.ndarray
    geometry: tuple[Any, ...]
    floor_index: int
    floor: float

    def bounds(self, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        """The largest gap between the two bounding boxes along any of their six face
        normals, (M, P): a lower bound of the distance (along any axis, the gap between
        the projections is one). The floor: the lowest corner's height above it."""
        Ra, Rb = self.T[:, a, :3, :3], self.T[:, b, :3, :3]
        ha, hb = self.half[a], self.half[b]  # (P, 3)
        D = self.centre[:, b] - self.centre[:, a]  # (M, P, 3)
        C = np.abs(np.einsum("mpji,mpjk->mpik", Ra, Rb))  # |Ra^T Rb|
        gap_a = np.abs(np.einsum("mpji,mpj->mpi", Ra, D)) - ha - np.einsum("mpik,pk->mpi", C, hb)
        gap_b = np.abs(np.einsum("mpjk,mpj->mpk", Rb, D)) - hb - np.einsum("mpik,pi->mpk", C, ha)
        out = np.maximum(gap_a.max(axis=-1), gap_b.max(axis=-1))
        for mine, other in ((a, b), (b, a)):
            f = np.flatnonzero(mine == self.floor_index)
            if f.size:
                o = other[f]
                low = self.centre[:, o, 2] - np.einsum(
                    "mpk,pk->mp", np.abs(self.T[:, o, 2, :3]), self.half[o]
                )
                out[:, f] = low - self.floor
        return out

    def distance(self, m: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        """coal's distance of each pair ``(a[k], b[k])`` at point ``m[k]``, (K,)."""
        req, res = coal.DistanceRequest(), coal.DistanceResult()
        out = np.empty(m.shape[0])
        geo = self.geometry
        R = np.ascontiguousarray(self.T[..., :3, :3])
        p = np.ascontiguousarray(self.T[..., :3, 3])
        made: dict[tuple[int, int], Any] = {}

        def placed(mk: int, k: int) -> Any:
            tf = made.get((mk, k))
            if tf is None:
                tf = made[(mk, k)] = coal.Transform3s(R[mk, k], p[mk, k])
            return tf

        for k, (mk, ak, bk) in enumerate(zip(m.tolist(), a.tolist(), b.tolist(), strict=True)):
            res.clear()
            out[k] = coal.distance(geo[ak], placed(mk, ak), geo[bk], placed(mk, bk), req, res)
        return out


class SpatialWorld:
    """The bodies of a spatial cell and their placement along the path."""

    def __init__(self, cell: Cell) -> None:
        bodies: list[Body] = []
        geos: list[Any] = []
        self._fixed: list[tuple[int, np.ndarray]] = []  # (body, world pose)
        self._links: list[tuple[int, int, int, np.ndarray]] = []  # (body, robot, joint, M_j)
        self._arms = [r.arm(cell.gravity) for r in cell.robots]
        for i, (rob, arm) in enumerate(zip(cell.robots, self._arms, strict=True)):
            tool_joint = int(arm.model.frames[arm.tool_frame_id].parentJoint)
            seen: dict[str, int] = {}
            for link, joint, geo, place in robot_geometry(arm):
                seen[link] = seen.get(link, 0) + 1
                name = f"{rob.name}.{link}" + ("" if seen[link] == 1 else f"#{seen[link]}")
                parent = int(arm.model.parents[joint]) if joint > 0 else -1
                body = Body(name, "arm", i, link, joint, parent, joint == tool_joint, joint == 0)
                self._links.append((len(bodies), i, joint, place))
                bodies.append(body)
                geos.append(geo)
        panel = PanelSpec(mass=cell.mass, com=cell.com, inertia=cell.inertia, size=cell.size)
        self._panel = (len(bodies), np.asarray(panel.com, dtype=float))
        bodies.append(Body("panel", "panel"))
        geos.append(coal.Box(*panel.box_size()))
        for ob in cell.obstacles:
            self._fixed.append((len(bodies), ob.transform))
            bodies.append(Body(ob.name, "obstacle"))
            geos.append(_obstacle_geometry(ob))
        self.floor_index, self.floor = -1, 0.0 if cell.floor is None else float(cell.floor)
        if cell.floor is not None:
            self.floor_index = len(bodies)
            self._fixed.append((len(bodies), np.eye(4)))
            bodies.append(Body("floor", "obstacle"))
            geos.append(coal.Halfspace(np.array([0.0, 0.0, 1.0]), self.floor))
        self.bodies, self._geometry, self._path = tuple(bodies), tuple(geos), cell.path
        boxes = [
            _local_box(g) if k != self.floor_index else (np.zeros(3), np.zeros(3))
            for k, g in enumerate(geos)
        ]
        self._centre = np.array([c for c, _ in boxes])
        self._half = np.array([h for _, h in boxes])

    def place(self, s: np.ndarray, joints: tuple[Any, ...]) -> SpatialPlaced:
        """Every body at the points ``s`` (M,): Pinocchio's joint placements along the
        joint paths, the panel frame's pose along the path."""
        s = np.asarray(s, dtype=float)
        M, B = s.shape[0], len(self.bodies)
        T = np.empty((M, B, 4, 4))
        for i, (arm, jp) in enumerate(zip(self._arms, joints, strict=True)):
            data = arm.model.createData()
            mine = [(k, j, P) for k, r, j, P in self._links if r == i]
            for m in range(M):
                pin.forwardKinematics(arm.model, data, jp.q[m])
                for k, j, P in mine:
                    T[m, k] = data.oMi[j].homogeneous @ P
        ps = sample_spatial_path(self._path, s)
        k, com = self._panel
        T[:, k] = 0.0
        T[:, k, :3, :3] = ps.R
        T[:, k, :3, 3] = ps.p + np.einsum("mij,j->mi", ps.R, com)
        T[:, k, 3, 3] = 1.0
        for k, pose in self._fixed:
            T[:, k] = pose
        centre = np.einsum("mbij,bj->mbi", T[..., :3, :3], self._centre) + T[..., :3, 3]
        return SpatialPlaced(T, centre, self._half, self._geometry, self.floor_index, self.floor)


def _obstacle_geometry(ob: Any) -> Any:
    if ob.shape == "box":
        return coal.Box(*ob.size)
    if ob.shape == "sphere":
        return coal.Sphere(float(ob.radius))
    return coal.Cylinder(float(ob.radius), float(ob.length))
