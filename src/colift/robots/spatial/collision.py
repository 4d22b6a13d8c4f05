"""The spatial cell's collision world (issue 21): the URDFs' collision geometry through
Pinocchio's ``GeometryModel``, distances by ``coal``.

Each robot's collision meshes are read by ``pinocchio.buildGeomFromUrdf`` onto its
loaded (reduced, placed) model; a mesh is checked as its convex hull
(``coal.Convex.convexHull``: it contains the mesh, so a distance is never larger than
the mesh's own), the URDF's primitives as they are. The panel is the box of its
``[object] size`` on its COM, the obstacles coal's ``Box``, ``Cylinder`` and ``Sphere``,
the floor a ``Halfspace``.

Broad phase: every body has a bounding sphere (centre and radius in its own frame);
``|c_a − c_b| − r_a − r_b`` (the floor: the centre's height less the radius) bounds a
pair's distance from below, for every pair at every point at once, and coal is asked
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


def _local_sphere(geometry: Any) -> tuple[np.ndarray, float]:
    """A sphere around a coal geometry in its own frame: ``(centre (3,), radius)``."""
    if isinstance(geometry, coal.ConvexBase):
        V = np.asarray(geometry.points(), dtype=float)
        c = 0.5 * (V.min(axis=0) + V.max(axis=0))
        return c, float(np.linalg.norm(V - c, axis=1).max())
    if isinstance(geometry, coal.Box):
        return np.zeros(3), float(np.linalg.norm(geometry.halfSide))
    if isinstance(geometry, coal.Sphere):
        return np.zeros(3), float(geometry.radius)
    if isinstance(geometry, coal.Cylinder | coal.Capsule | coal.Cone):
        r, h = float(geometry.radius), float(geometry.halfLength)
        return np.zeros(3), float(np.hypot(r, h) + (r if isinstance(geometry, coal.Capsule) else 0))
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


def _transform(T: np.ndarray) -> Any:
    return coal.Transform3s(np.ascontiguousarray(T[:3, :3]), np.ascontiguousarray(T[:3, 3]))


@dataclass(frozen=True)
class SpatialPlaced:
    """The bodies at M points: poses ``T`` (M, B, 4, 4), their bounding spheres' world
    centres (M, B, 3) and radii (B,); the floor's index and height (``-1``: none)."""

    T: np.ndarray
    centre: np.ndarray
    radius: np.ndarray
    geometry: tuple[Any, ...]
    floor_index: int
    floor: float

    def bounds(self, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        """``|c_a − c_b| − r_a − r_b`` (M, P); the floor: height of the centre less
        the radius."""
        out = np.linalg.norm(self.centre[:, a] - self.centre[:, b], axis=-1)
        out -= self.radius[a] + self.radius[b]
        for mine, other in ((a, b), (b, a)):
            f = np.flatnonzero(mine == self.floor_index)
            if f.size:
                out[:, f] = self.centre[:, other[f], 2] - self.floor - self.radius[other[f]]
        return out

    def distance(self, m: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        """coal's distance of each pair ``(a[k], b[k])`` at point ``m[k]``, (K,)."""
        req, res = coal.DistanceRequest(), coal.DistanceResult()
        out = np.empty(m.shape[0])
        geo = self.geometry
        for k, (mk, ak, bk) in enumerate(zip(m.tolist(), a.tolist(), b.tolist(), strict=True)):
            res.clear()
            out[k] = coal.distance(
                geo[ak], _transform(self.T[mk, ak]), geo[bk], _transform(self.T[mk, bk]), req, res
            )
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
        spheres = [
            _local_sphere(g) if k != self.floor_index else (np.zeros(3), 0.0)
            for k, g in enumerate(geos)
        ]
        self._centre = np.array([c for c, _ in spheres])
        self._radius = np.array([r for _, r in spheres])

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
        return SpatialPlaced(T, centre, self._radius, self._geometry, self.floor_index, self.floor)


def _obstacle_geometry(ob: Any) -> Any:
    if ob.shape == "box":
        return coal.Box(*ob.size)
    if ob.shape == "sphere":
        return coal.Sphere(float(ob.radius))
    return coal.Cylinder(float(ob.radius), float(ob.length))
