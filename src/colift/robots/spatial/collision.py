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
from functools import cached_property
from pathlib import Path
from typing import Any

import coal
import numpy as np
import pinocchio as pin

from ...core.path import sample_pose
from ...core.shapes import Body
from ...errors import RobotModelError
from ..base import Cell
from .panel import PanelSpec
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


def _share() -> Path | None:
    """example-robot-data's ``share/`` (where its ``package://`` paths start), if installed."""
    try:
        return robots_share_dir().parent.parent
    except RobotModelError:
        return None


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
    """Pinocchio's collision model of the URDF on the loaded arm (``package://`` found
    in example-robot-data's ``share/`` or beside the URDF); a mesh it cannot read is
    an error naming the robot (the check would otherwise pass a link it never saw)."""
    here = Path(urdf).resolve().parent
    dirs = [str(d) for d in (_share(), here, here.parent, here.parent.parent) if d is not None]
    field = arm.spec.f("model" if arm.spec.model is not None else "urdf")
    try:
        gm = pin.buildGeomFromUrdf(arm.model, urdf, pin.COLLISION, package_dirs=dirs)
    except (ValueError, RuntimeError) as exc:
        first = (str(exc).strip().splitlines() or [type(exc).__name__])[0]
        raise RobotModelError(
            field,
            f"cannot read the collision geometry of {urdf!r} for the clearance check: {first} "
            "(fix the mesh paths, or set [planner] collision_check = false)",
        ) from None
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
    #: each body's robot (B,): its index, ``-1`` for the panel, obstacles and floor
    robot: np.ndarray
    #: the bounds are bounds (coal computes the distances)
    exact: bool = False

    @cached_property
    def R(self) -> np.ndarray:
        """The bodies' axes (M, B, 3, 3), contiguous (what coal's transforms take)."""
        return np.ascontiguousarray(self.T[..., :3, :3])

    @cached_property
    def p(self) -> np.ndarray:
        """The bodies' origins (M, B, 3), contiguous."""
        return np.ascontiguousarray(self.T[..., :3, 3])

    def bounds(self, m: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        """The largest gap between the two bounding boxes along any of their six face
        normals, (K,): a lower bound of the distance (along any axis, the gap between
        the projections is one). The floor: the lowest corner's height above it."""
        Ra, Rb = self.R[m, a], self.R[m, b]  # (K, 3, 3)
        ha, hb = self.half[a], self.half[b]  # (K, 3)
        D = (self.centre[m, b] - self.centre[m, a])[..., None]  # (K, 3, 1)
        RaT = np.swapaxes(Ra, -1, -2)
        C = np.abs(RaT @ Rb)  # |Ra^T Rb|
        gap_a = np.abs(RaT @ D)[..., 0] - ha - (C @ hb[..., None])[..., 0]
        gap_b = np.abs(np.swapaxes(Rb, -1, -2) @ D)[..., 0] - hb
        gap_b -= (np.swapaxes(C, -1, -2) @ ha[..., None])[..., 0]
        out = np.maximum(gap_a.max(axis=-1), gap_b.max(axis=-1))
        for mine, other in ((a, b), (b, a)):
            f = np.flatnonzero(mine == self.floor_index)
            if f.size:
                o, mf = other[f], m[f]
                reach = np.einsum("kj,kj->k", np.abs(self.R[mf, o, 2, :]), self.half[o])
                out[f] = self.centre[mf, o, 2] - reach - self.floor
        return out

    def grid(self, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        """:meth:`bounds` of the pairs ``(a[p], b[p])`` at every point, (M, P)."""
        M, P = self.T.shape[0], a.size
        m = np.repeat(np.arange(M), P)
        return self.bounds(m, np.tile(a, M), np.tile(b, M)).reshape(M, P)

    def sweep(self, m0: np.ndarray, m1: np.ndarray) -> np.ndarray:
        """``|Δc| + ρ ‖R1 − R0‖₂`` (K, B): the box centre's move plus its half diagonal
        ``ρ`` times the change of the body's axes (a point ``y`` of the box moves by
        ``(R1 − R0)(y − c) + Δc``); ``‖R1 − R0‖₂ = 2 sin(θ/2) = √(3 − tr R0ᵀR1)`` for
        the angle ``θ`` between the two orientations."""
        dc = np.linalg.norm(self.centre[m1] - self.centre[m0], axis=-1)
        tr = np.einsum("kbij,kbij->kb", self.R[m1], self.R[m0])
        return dc + np.linalg.norm(self.half, axis=-1) * np.sqrt(np.maximum(3.0 - tr, 0.0))

    def pair_steps(self, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        """How far the distance of each pair ``(a[p], b[p])`` may change from each
        point to the next, (M − 1, P), for two links of one robot (``inf`` elsewhere):
        how far the box of the one with the smaller half diagonal moves in the other's
        axes, ``|Δc| + ρ ‖ΔQ‖₂`` as in :meth:`sweep` with its axes ``Q = R_xᵀ R_y`` and
        box centre ``c = R_xᵀ (centre_y − p_x)`` there (a distance is the same seen
        from either body, and the joints between two links of one arm often move much
        less than the arm)."""
        M = self.T.shape[0]
        out = np.full((max(M - 1, 0), a.size), np.inf)
        own = np.flatnonzero((self.robot[a] >= 0) & (self.robot[a] == self.robot[b]))
        if not own.size or M < 2:
            return out
        rho = np.linalg.norm(self.half, axis=-1)
        x, y = a[own], b[own]
        x, y = np.where(rho[x] < rho[y], y, x), np.where(rho[x] < rho[y], x, y)  # y: smaller
        RxT = np.swapaxes(self.R[:, x], -1, -2)  # (M, n, 3, 3)
        Q = RxT @ self.R[:, y]
        c = (RxT @ (self.centre[:, y] - self.p[:, x])[..., None])[..., 0]
        tr = (Q[1:] * Q[:-1]).sum(axis=(-1, -2))
        turn = np.sqrt(np.maximum(3.0 - tr, 0.0))
        out[:, own] = np.linalg.norm(c[1:] - c[:-1], axis=-1) + rho[y] * turn
        return out

    def witness(self, m: int, a: int, b: int) -> np.ndarray:
        """coal's nearest points (2, 3) of bodies ``a`` and ``b`` at point ``m``, in
        world (in penetration: the deepest points)."""
        req, res = coal.DistanceRequest(), coal.DistanceResult()
        ta, tb = coal.Transform3s(), coal.Transform3s()
        for tf, k in ((ta, a), (tb, b)):
            tf.setRotation(self.R[m, k])
            tf.setTranslation(self.p[m, k])
        coal.distance(self.geometry[a], ta, self.geometry[b], tb, req, res)
        return np.array([res.getNearestPoint1(), res.getNearestPoint2()], dtype=float)

    def distance(self, m: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        """coal's distance of each pair ``(a[k], b[k])`` at point ``m[k]``, (K,)."""
        req, res = coal.DistanceRequest(), coal.DistanceResult()
        out = np.empty(m.shape[0])
        geo, R, p = self.geometry, self.R, self.p
        ta, tb = coal.Transform3s(), coal.Transform3s()  # set anew for each pair
        for k, (mk, ak, bk) in enumerate(zip(m.tolist(), a.tolist(), b.tolist(), strict=True)):
            ta.setRotation(R[mk, ak])
            ta.setTranslation(p[mk, ak])
            tb.setRotation(R[mk, bk])
            tb.setTranslation(p[mk, bk])
            res.clear()
            out[k] = coal.distance(geo[ak], ta, geo[bk], tb, req, res)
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
        self._robot = np.array([-1 if b.robot is None else b.robot for b in bodies])
        self._half = np.array([h for _, h in boxes])

    def part(self, k: int) -> tuple[str, int, int, Any, np.ndarray]:
        """Body ``k`` as the replay's scene builds it: what carries it (``"link"``
        with its robot and Pinocchio joint, ``"panel"``, ``"fixed"``: the world), its
        coal geometry and its pose (4, 4) in the carrier's frame (a link's in its
        joint's, the panel's box on the COM in the panel frame, a fixture's in world)."""
        for b, i, j, P in self._links:
            if b == k:
                return "link", i, j, self._geometry[k], P
        if k == self._panel[0]:
            T = np.eye(4)
            T[:3, 3] = self._panel[1]
            return "panel", -1, -1, self._geometry[k], T
        pose = next(T for b, T in self._fixed if b == k)
        return "fixed", -1, -1, self._geometry[k], pose

    def place(self, s: np.ndarray, joints: tuple[Any, ...]) -> SpatialPlaced:
        """Every body at the points ``s`` (M,): Pinocchio's joint placements along the
        joint paths, the panel frame's pose along the path."""
        s = np.asarray(s, dtype=float)
        M, B = s.shape[0], len(self.bodies)
        T = np.empty((M, B, 4, 4))
        for i, (arm, jp) in enumerate(zip(self._arms, joints, strict=True)):
            oMi = joint_placements(arm.model, np.asarray(jp.q))  # (M, nj + 1, 4, 4)
            for k, r, j, P in self._links:
                if r == i:
                    T[:, k] = oMi[:, j] @ P
        ps = sample_pose(self._path, s)
        k, com = self._panel
        T[:, k] = 0.0
        T[:, k, :3, :3] = ps.R
        T[:, k, :3, 3] = ps.p + np.einsum("mij,j->mi", ps.R, com)
        T[:, k, 3, 3] = 1.0
        for k, pose in self._fixed:
            T[:, k] = pose
        centre = (T[..., :3, :3] @ self._centre[..., None])[..., 0] + T[..., :3, 3]
        return SpatialPlaced(
            T, centre, self._half, self._geometry, self.floor_index, self.floor, self._robot
        )


#: a revolute joint about its own axis: Pinocchio's short name → the axis
_AXES = {"JointModelRX": 0, "JointModelRY": 1, "JointModelRZ": 2}


def joint_placements(model: Any, q: np.ndarray) -> np.ndarray:
    """Every joint's placement in world at the configurations ``q`` (M, nq): (M, nj, 4,
    4) (Pinocchio's ``oMi``), for all points at once where every joint is a revolute
    joint about one of its axes (else point by point through Pinocchio)."""
    M, nj = q.shape[0], model.njoints
    out = np.empty((M, nj, 4, 4))
    out[:, 0] = np.eye(4)
    names = [model.joints[j].shortname() for j in range(1, nj)]
    if not all(n in _AXES for n in names):
        data = model.createData()
        for m in range(M):
            pin.forwardKinematics(model, data, q[m])
            for j in range(1, nj):
                out[m, j] = data.oMi[j].homogeneous
        return out
    for j in range(1, nj):
        jm, ax = model.joints[j], _AXES[names[j - 1]]
        c, s = np.cos(q[:, jm.idx_q]), np.sin(q[:, jm.idx_q])
        rot = np.zeros((M, 4, 4))
        i1, i2 = [k for k in range(3) if k != ax]
        rot[:, ax, ax] = rot[:, 3, 3] = 1.0
        rot[:, i1, i1], rot[:, i2, i2] = c, c
        sign = 1.0 if ax != 1 else -1.0  # Ry: [[c, 0, s], [0, 1, 0], [-s, 0, c]]
        rot[:, i1, i2], rot[:, i2, i1] = -sign * s, sign * s
        out[:, j] = out[:, model.parents[j]] @ model.jointPlacements[j].homogeneous @ rot
    return out


def _obstacle_geometry(ob: Any) -> Any:
    if ob.shape == "box":
        return coal.Box(*ob.size)
    if ob.shape == "sphere":
        return coal.Sphere(float(ob.radius))
    return coal.Cylinder(float(ob.radius), float(ob.length))
