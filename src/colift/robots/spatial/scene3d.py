"""The 3-D scene of URDF arms carrying the panel (a :class:`~colift.robots.scene3d.Scene3D`).

Each arm is drawn with its URDF's visual meshes (loaded by Pinocchio and coal, simplified
by vertex clustering to keep a page small), placed by Pinocchio's forward kinematics of
the full URDF model (locked joints at their values) behind the arm's base; a URDF whose
meshes cannot be read is drawn as cylinders between its joint origins. The panel is its
box at ``T_o(s)``; markers show the tool frames, the grasp points and the bases.
"""

from __future__ import annotations

import logging
from collections.abc import Sequence
from functools import lru_cache
from pathlib import Path
from typing import Any

import numpy as np

from ...core.path import sample_pose
from ..base import Cell
from ..scene3d import Mesh3D, Part3D, Scene3D, decimate, homogeneous, static, translated
from .views import _box_corners, panel_of

__all__ = ["MESH_CELLS", "scene3d"]

log = logging.getLogger(__name__)

#: a visual mesh is simplified on a grid of its largest extent / MESH_CELLS
MESH_CELLS = 40
#: grey of the panel and of the arms' meshes where no robot colour applies
PANEL_COLOR = "#4a6078"


@lru_cache(maxsize=16)
def _visual(urdf: str, mtime: int) -> tuple[Any, Any, tuple[Mesh3D | None, ...], tuple[Any, ...]]:
    """The full URDF model, its visual geometry model, each geometry's simplified mesh
    (``None`` for a primitive) and its primitive ``(shape, size)`` (``None`` for a mesh)."""
    import pinocchio as pin

    model = pin.buildModelFromUrdf(urdf)
    dirs = [str(p) for p in Path(urdf).resolve().parents[:4]]
    try:
        from .robot import robots_share_dir

        dirs.insert(0, str(robots_share_dir().parents[1]))
    except Exception:  # noqa: BLE001 — example-robot-data absent: the URDF's own dirs
        pass
    geom = pin.buildGeomFromUrdf(model, urdf, pin.VISUAL, package_dirs=dirs)
    meshes, prims = [], []
    for go in geom.geometryObjects:
        mesh, prim = _shape_of(go.geometry)
        meshes.append(mesh)
        prims.append(prim)
    return model, geom, tuple(meshes), tuple(prims)


def _shape_of(geo: Any) -> tuple[Mesh3D | None, Any]:
    """A coal geometry as a simplified mesh, or a primitive ``(shape, size)``."""
    name = type(geo).__name__
    if name.startswith("BVHModel"):
        v = np.asarray(geo.vertices(), dtype=float)
        tri = geo.tri_indices
        t = np.array([[tri(i)[k] for k in range(3)] for i in range(geo.num_tris)], dtype=np.int64)
        extent = float(np.max(np.ptp(v, axis=0))) if v.size else 0.0
        return decimate(v, t.reshape(-1, 3), extent / MESH_CELLS), None
    if name == "Box":
        return None, ("box", tuple(2.0 * np.asarray(geo.halfSide, dtype=float)))
    if name == "Sphere":
        return None, ("sphere", (float(geo.radius),))
    if name in ("Cylinder", "Capsule"):
        return None, ("cylinder", (float(geo.radius), 2.0 * float(geo.halfLength)))
    log.warning("3-D view: a visual geometry of type %s is not drawn", name)
    return None, None


def _full_q(full: Any, arm: Any, q: np.ndarray) -> np.ndarray:
    """The full model's configurations (F, nq) of the free joints ``q`` (F, 6), the
    locked joints at their values."""
    import pinocchio as pin

    q0 = pin.neutral(full)
    for name, value in arm.spec.locked_joints:
        q0[full.joints[full.getJointId(name)].idx_q] = value
    out = np.tile(q0, (q.shape[0], 1))
    for k, name in enumerate(arm.joint_names):
        out[:, full.joints[full.getJointId(name)].idx_q] = q[:, k]
    return out


def _arm_parts(arm: Any, q: np.ndarray, color: str, meshes: list[Mesh3D]) -> list[Part3D]:
    """Robot ``arm``'s links (their meshes appended to ``meshes``) and its tool marker
    at the joints ``q`` (F, 6)."""
    import pinocchio as pin

    name = arm.spec.name
    base = np.asarray(arm.spec.base.homogeneous)
    try:
        path = Path(arm.urdf)
        full, geom, gmeshes, prims = _visual(str(path), path.stat().st_mtime_ns)
    except Exception as exc:  # noqa: BLE001 — meshes unreadable: sticks instead
        log.warning("robot %r: its visual meshes are not drawn (%s)", name, exc)
        return _stick_parts(arm, q, color)
    data, gdata = full.createData(), geom.createData()
    qf = _full_q(full, arm, q)
    G = np.empty((len(gmeshes), q.shape[0], 4, 4))
    tool = np.empty((q.shape[0], 4, 4))
    fid = full.getFrameId(arm.spec.tool_frame)
    for f in range(q.shape[0]):
        pin.forwardKinematics(full, data, qf[f])
        pin.updateGeometryPlacements(full, data, geom, gdata)
        pin.updateFramePlacement(full, data, fid)
        for g in range(len(gmeshes)):
            G[g, f] = base @ gdata.oMg[g].homogeneous
        tool[f] = base @ data.oMf[fid].homogeneous
    parts = []
    for g, go in enumerate(geom.geometryObjects):
        label = f"{name}/{go.name}"
        if gmeshes[g] is not None:
            # arms of one model share its meshes (the cache returns the same objects)
            same = [k for k, m in enumerate(meshes) if m is gmeshes[g]]
            if not same:
                meshes.append(gmeshes[g])
            index = same[0] if same else len(meshes) - 1
            parts.append(Part3D(label, "mesh", G[g], color, mesh=index))
        elif prims[g] is not None:
            parts.append(Part3D(label, prims[g][0], G[g], color, size=prims[g][1]))
    parts.append(Part3D(f"{name}/tool", "sphere", tool, "#ffd400", size=(0.025,)))
    return parts


def _stick_parts(arm: Any, q: np.ndarray, color: str) -> list[Part3D]:
    """The arm as cylinders between its joint origins and its tool frame (no meshes)."""
    import pinocchio as pin

    model, data, name = arm.model, arm.model.createData(), arm.spec.name
    pts = np.empty((q.shape[0], model.njoints + 1, 3))
    tool = np.empty((q.shape[0], 4, 4))
    for f in range(q.shape[0]):
        pin.forwardKinematics(model, data, q[f])
        pin.updateFramePlacement(model, data, arm.tool_frame_id)
        pts[f, 0] = np.asarray(arm.spec.base.translation)
        pts[f, 1:-1] = [data.oMi[j].translation for j in range(1, model.njoints)]
        pts[f, -1] = data.oMf[arm.tool_frame_id].translation
        tool[f] = data.oMf[arm.tool_frame_id].homogeneous
    parts = [
        _segment(f"{name}/link{k}", pts[:, k], pts[:, k + 1], 0.04, color)
        for k in range(pts.shape[1] - 1)
    ]
    return [*parts, Part3D(f"{name}/tool", "sphere", tool, "#ffd400", size=(0.025,))]


def _segment(name: str, a: np.ndarray, b: np.ndarray, r: float, color: str) -> Part3D:
    """A cylinder of radius ``r`` from ``a`` to ``b`` (F, 3) (its length the first
    frame's: the links are rigid)."""
    d = b - a
    length = np.linalg.norm(d, axis=1)
    z = d / np.maximum(length, 1e-12)[:, None]
    helper = np.where(np.abs(z[:, :1]) < 0.9, [[1.0, 0.0, 0.0]], [[0.0, 1.0, 0.0]])
    x = np.cross(helper, z)
    x /= np.linalg.norm(x, axis=1)[:, None]
    R = np.stack([x, np.cross(z, x), z], axis=2)
    return Part3D(
        name, "cylinder", homogeneous(R, 0.5 * (a + b)), color, size=(r, float(length[0]))
    )


def scene3d(cell: Cell, s: np.ndarray, q: Sequence[np.ndarray], colors: Sequence[str]) -> Scene3D:
    """The cell at frames ``s`` (F,) with joints ``q`` (one (F, 6) per robot): the
    arms, the panel box at ``T_o(s)``, a disc at each grasp point on the panel and at
    each base, the panel frame's path on ``path_s``."""
    ps = sample_pose(cell.path, np.asarray(s, dtype=float))
    To = homogeneous(ps.R, ps.p)
    panel = panel_of(cell)
    centre = _box_corners(panel).mean(axis=0)
    meshes: list[Mesh3D] = []
    parts: list[Part3D] = [
        Part3D(
            "panel/box",
            "box",
            To @ translated(centre),
            PANEL_COLOR,
            size=tuple(float(v) for v in panel.box_size()),
            opacity=0.85,
        )
    ]
    for i, r in enumerate(cell.robots):
        arm = r.arm(cell.gravity)
        parts += _arm_parts(arm, np.asarray(q[i], dtype=float), colors[i], meshes)
        grasp = To @ translated(np.asarray(r.grasp_xyz, dtype=float))
        parts.append(Part3D(f"panel/grasp_{r.name}", "sphere", grasp, colors[i], size=(0.018,)))
        bxyz = np.asarray(r.base_xyz, dtype=float)
        parts.append(
            Part3D(
                f"bases/{r.name}",
                "cylinder",
                static(translated(bxyz)[0]),
                colors[i],
                size=(0.1, 0.01),
            )
        )
    path = sample_pose(cell.path, np.linspace(0.0, 1.0, 101)).p
    return Scene3D(tuple(meshes), tuple(parts), path)
