"""What the output layer shows of URDF arms: the exported panel pose, the MuJoCo
replay's scene (:func:`.mjcf.build_scene`), the 3-D animation and the report's rows.

MuJoCo is imported only when a scene is built or a quaternion converted; no
matplotlib is imported at all (the animation draws on the figure it is handed).
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from typing import Any

import numpy as np

from ...core.path import sample_pose
from ..base import Cell, PlannedCell, SceneSettings
from .grasp import grasp_map_spatial
from .panel import PanelSpec

__all__ = [
    "PD_GAINS",
    "POSE_COLUMNS",
    "SpatialReplay",
    "SpatialStage",
    "panel_pose",
    "scenario_rows",
]

#: the exported panel pose: position [m] and unit quaternion, scalar first, ``qw ≥ 0``
POSE_COLUMNS: tuple[str, ...] = ("x", "y", "z", "qw", "qx", "qy", "qz")
#: joint PD gains of a replay: stiff on the three large joints, softer on the wrist
#: [N·m/rad], [N·m·s/rad] (other joint counts: their mean on every joint)
PD_GAINS: tuple[tuple[float, ...], tuple[float, ...]] = (
    (4000.0, 4000.0, 2000.0, 300.0, 300.0, 100.0),
    (200.0, 200.0, 100.0, 15.0, 15.0, 5.0),
)


def panel_of(cell: Cell) -> PanelSpec:
    """The cell's panel mass properties."""
    return PanelSpec(mass=cell.mass, com=cell.com, inertia=cell.inertia, size=cell.size)


def panel_pose(cell: Cell, s: np.ndarray) -> np.ndarray:
    """The panel frame's pose ``(x, y, z, qw, qx, qy, qz)`` at ``s``, (M, 7)."""
    from scipy.spatial.transform import Rotation

    ps = sample_pose(cell.path, np.asarray(s, dtype=float))
    xyzw = Rotation.from_matrix(ps.R).as_quat()
    wxyz = np.roll(xyzw, 1, axis=1)
    wxyz *= np.where(wxyz[:, :1] < 0, -1.0, 1.0)  # qw ≥ 0
    return np.concatenate([ps.p, wxyz], axis=1)


def _quat_matrix(q: np.ndarray) -> np.ndarray:
    """Rotation matrix of a MuJoCo quaternion ``(w, x, y, z)``."""
    import mujoco

    R = np.zeros(9)
    mujoco.mju_quat2Mat(R, np.asarray(q, dtype=float) / np.linalg.norm(q))
    return R.reshape(3, 3)


def _matrix_quat(R: np.ndarray) -> np.ndarray:
    """``(w, x, y, z)`` of rotation matrices (M, 3, 3) → (M, 4)."""
    import mujoco

    out = np.zeros((R.shape[0], 4))
    for k in range(R.shape[0]):
        mujoco.mju_mat2Quat(out[k], np.ascontiguousarray(R[k]).ravel())
    return out


class SpatialReplay:
    """The scene of :func:`~.mjcf.build_scene` from the same URDFs (no meshes; with
    ``contacts``, the clearance check's collision world as detection-only geoms), the
    panel a free body at ``T_o(0)``, stiff welds, the arms at ``q0``, forwarded once (a
    :class:`~colift.robots.base.Replay`)."""

    def __init__(
        self,
        cell: PlannedCell,
        q0: Sequence[np.ndarray],
        settings: SceneSettings,
        contacts: bool = False,
    ):
        import mujoco
        import pinocchio as pin

        from .collision import SpatialWorld
        from .mjcf import build_scene

        self.cell = cell
        self.names = [r.name for r in cell.robots]
        ps0 = sample_pose(cell.path, np.array([0.0]))
        scene = build_scene(
            [r.arm(cell.gravity) for r in cell.robots],
            panel_of(cell),
            pin.SE3(ps0.R[0], ps0.p[0]),
            gravity=cell.gravity,
            timestep=settings.timestep,
            meshes=False,
            world=SpatialWorld(cell) if contacts else None,
        )
        model = scene.model
        model.opt.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
        model.opt.jacobian = mujoco.mjtJacobian.mjJAC_DENSE
        for eid in scene.welds:
            model.eq_solref[eid] = np.asarray(settings.solref)
            model.eq_solimp[eid] = np.asarray(settings.solimp)
        self.model, self.data = model, mujoco.MjData(model)
        self.qpos, self.dofs, self.actuators = scene.joint_qpos, scene.joint_dof, scene.actuators
        self.contact_geoms = scene.contact_geoms
        self._welds = scene.welds
        self._pq = scene.panel_qpos
        self._pv = int(model.joint("panel/free").dofadr[0])
        self.grasp = np.array([r.grasp_xyz for r in cell.robots])
        self.com = np.asarray(cell.com)
        for i, q in enumerate(q0):
            self.data.qpos[self.qpos[i]] = q
        mujoco.mj_forward(model, self.data)

    def panel_pose(self) -> np.ndarray:
        return self.data.qpos[self._pq : self._pq + 7].copy()

    def weld_wrenches(self, pose: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """``(f, n)`` of each weld on the panel at its grasp point, world axes, and its
        internal part, (n, 6) each. The weld rows' generalised force on the panel's free
        joint is the force at the body origin (world) and the moment about it in body
        axes."""
        import mujoco

        model, data = self.model, self.data
        J = data.efc_J.reshape(data.nefc, model.nv)
        R = _quat_matrix(pose[3:])
        out = []
        for k, eid in enumerate(self._welds):
            rows = np.flatnonzero(
                (data.efc_type == mujoco.mjtConstraint.mjCNSTR_EQUALITY) & (data.efc_id == eid)
            )
            Q = J[rows][:, self._pv : self._pv + 6].T @ data.efc_force[rows]
            f = Q[:3]
            m_origin = R @ Q[3:]
            r = R @ self.grasp[k]  # grasp point minus the panel origin, world
            out.append(np.concatenate([f, m_origin - np.cross(r, f)]))
        F = np.array(out)
        r = (R @ (self.grasp - self.com).T).T[None]  # (1, n, 3)
        P = grasp_map_spatial(r).P[0]
        return F, (P @ F.ravel()).reshape(F.shape)

    def track(self, panel: np.ndarray, s: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The path's ``(p, quaternion wxyz)`` at ``s``; the frame origin's distance [mm]
        and the angle of the relative rotation [deg]."""
        ref = sample_pose(self.cell.path, s)
        pos_err = np.linalg.norm(panel[:, :3] - ref.p, axis=1) * 1e3
        Rsim = np.array([_quat_matrix(qq) for qq in panel[:, 3:]])
        rel = np.einsum("nji,njk->nik", ref.R, Rsim)  # R_refᵀ R_sim
        ang_err = np.degrees(np.arccos(np.clip((np.trace(rel, axis1=1, axis2=2) - 1) / 2, -1, 1)))
        return np.concatenate([ref.p, _matrix_quat(ref.R)], axis=1), pos_err, ang_err

    def panel_speed(self) -> float:
        return float(np.linalg.norm(self.data.qvel[self._pv : self._pv + 3]))

    def weld_residual(self) -> float:
        site = self.data.site
        return max(
            float(np.linalg.norm(site(f"{n}/grasp_tool").xpos - site(f"panel/grasp_{n}").xpos))
            for n in self.names
        )


#: the twelve edges of a box whose corners are numbered as :func:`_box_corners`'
_EDGES = (
    (0, 1),
    (1, 2),
    (2, 3),
    (3, 0),
    (4, 5),
    (5, 6),
    (6, 7),
    (7, 4),
    (0, 4),
    (1, 5),
    (2, 6),
    (3, 7),
)


def _box_corners(panel: PanelSpec) -> np.ndarray:
    """The panel box's corners in the panel frame, bottom face then top face, (8, 3)."""
    hx, hy, hz = 0.5 * panel.box_size()
    corners = np.array(
        [
            [sx * hx, sy * hy, sz * hz]
            for sz in (-1, 1)
            for sx, sy in ((-1, -1), (1, -1), (1, 1), (-1, 1))
        ]
    )
    return corners + np.asarray(panel.com)


#: the colour of the closest pair drawn in the animation
NEAR_COLOR = "#e6007e"


class SpatialStage:
    """The cell in 3-D (a :class:`~colift.robots.base.Stage`): each arm as the polyline
    through its joint origins (Pinocchio's placements of the URDF model) up to the tool
    frame (a yellow dot), the panel as its box (``[object] size``, or the box of its
    inertia) at ``T_o(s)`` with a ring in the robot's colour at each grasp point, the
    panel frame's path dashed, a floor at ``z = 0`` with the arms' and the panel's
    shadows from straight above."""

    blit = True

    def __init__(
        self, cell: Cell, s: np.ndarray, q: Sequence[np.ndarray], colors: Sequence[str]
    ) -> None:
        self.cell, self.s, self.q, self.colors = cell, s, q, colors
        self.arms = [r.arm(cell.gravity) for r in cell.robots]
        self.datas = [a.model.createData() for a in self.arms]
        self.corners = _box_corners(panel_of(cell))

    def chain(self, i: int, qk: np.ndarray) -> np.ndarray:
        """Robot ``i``'s base, joint origins and tool origin at joints ``qk``, (·, 3)."""
        import pinocchio as pin

        a, dat = self.arms[i], self.datas[i]
        pin.forwardKinematics(a.model, dat, qk)
        pin.updateFramePlacement(a.model, dat, a.tool_frame_id)
        pts = [np.asarray(self.cell.robots[i].spec.base.translation)]
        pts += [np.asarray(dat.oMi[j].translation) for j in range(1, a.model.njoints)]
        pts.append(np.asarray(dat.oMf[a.tool_frame_id].translation))
        return np.array(pts)

    def box(self, sk: float) -> np.ndarray:
        """The panel box's corners at ``s = sk``, world, (8, 3)."""
        ps = sample_pose(self.cell.path, np.array([sk]))
        return (ps.R[0] @ self.corners.T).T + ps.p[0]

    def setup(self, fig: Any, title: str) -> Any:
        s, cell = self.s, self.cell
        path = sample_pose(cell.path, s)
        allp = [path.p] + [
            self.chain(i, qi[k]) for i, qi in enumerate(self.q) for k in (0, len(s) // 2, -1)
        ]
        allp += [self.box(0.0), self.box(1.0)]
        P = np.concatenate(allp)
        lo, hi = P.min(axis=0) - 0.1, P.max(axis=0) + 0.1
        lo[2] = min(lo[2], 0.0)
        half = 0.5 * float(np.max(hi - lo))
        mid = 0.5 * (lo + hi)
        ax = fig.add_subplot(projection="3d")
        ax.set_xlim(mid[0] - half, mid[0] + half)
        ax.set_ylim(mid[1] - half, mid[1] + half)
        ax.set_zlim(max(0.0, mid[2] - half) if lo[2] >= 0 else mid[2] - half, mid[2] + half)
        ax.set_box_aspect((1, 1, 1))
        ax.set_xlabel("x [m]")
        ax.set_ylabel("y [m]")
        ax.set_zlabel("z [m] (up)")
        ax.view_init(elev=25, azim=-60)
        ax.plot(*path.p.T, color="#999999", ls="--", lw=1, label="panel frame path")
        self._floor(ax, lo, hi, mid, half)
        # the arms' and the panel's shadows on the floor (light from straight above)
        self.shadows = [
            ax.plot([], [], [], "-", color="#b0b0b0", lw=3, solid_capstyle="round")[0]
            for _ in cell.robots
        ]
        self.panel_shadow = ax.plot([], [], [], "-", color="#c4c4c4", lw=2)[0]
        self.grasps = [
            ax.plot([], [], [], "o", mfc="none", mec=self.colors[i], mew=2, ms=9)[0]
            for i in range(len(cell.robots))
        ]
        self.tools = ax.plot([], [], [], "o", color="#ffd400", mec="black", ms=5)[0]
        self.lines = [
            ax.plot([], [], [], "-o", color=self.colors[i], lw=3, ms=3, label=r.name)[0]
            for i, r in enumerate(cell.robots)
        ]
        for i, r in enumerate(cell.robots):
            ax.plot(*[[v] for v in r.spec.base.translation], "s", color=self.colors[i], ms=8)
        self.panel = [ax.plot([], [], [], color="#444444", lw=2)[0] for _ in _EDGES]
        self.panel[0].set_label("panel")
        self.clock = ax.text2D(
            0.02, 0.97, "", transform=ax.transAxes, va="top", fontsize=11, family="monospace"
        )
        # the closest pair of the clearance check, at its frame (:meth:`mark`)
        self.near = ax.plot([], [], [], "-o", color=NEAR_COLOR, lw=3, ms=6)[0]
        self.near_label = ax.text(0, 0, 0, "", color=NEAR_COLOR, fontsize=9, fontweight="bold")
        ax.set_title(title, fontsize=10)
        ax.legend(loc="upper right", fontsize=8)
        return ax

    def mark(self, points: np.ndarray | None, label: str) -> list[Any]:
        P = np.zeros((0, 3)) if points is None else np.asarray(points, dtype=float)
        self.near.set_data_3d(P[:, 0], P[:, 1], P[:, 2])
        self.near_label.set_text("" if points is None else label)
        if points is not None:
            self.near_label.set_position_3d(tuple(float(v) for v in P.mean(axis=0)))
        return [self.near, self.near_label]

    def _floor(self, ax: Any, lo: np.ndarray, hi: np.ndarray, mid: np.ndarray, half: float) -> None:
        """A grey floor at ``z = 0`` under the whole cell."""
        from mpl_toolkits.mplot3d.art3d import Poly3DCollection

        x0, x1, y0, y1 = mid[0] - half, mid[0] + half, mid[1] - half, mid[1] + half
        floor = [[(x0, y0, 0.0), (x1, y0, 0.0), (x1, y1, 0.0), (x0, y1, 0.0)]]
        ax.add_collection3d(
            Poly3DCollection(floor, facecolor="#e6e6e6", edgecolor="#cccccc", zorder=0)
        )
        # drawn in zorder, not depth-sorted: the floor polygon would otherwise cover the
        # arms and shadows in a full redraw (as the blitted frames never do)
        ax.computed_zorder = False

    def pose(self, s: float, q: Sequence[np.ndarray], clock: str) -> list[Any]:
        tools = []
        for i, qk in enumerate(q):
            p = self.chain(i, qk)
            self.lines[i].set_data_3d(p[:, 0], p[:, 1], p[:, 2])
            self.shadows[i].set_data_3d(p[:, 0], p[:, 1], np.zeros(len(p)))
            tools.append(p[-1])
        T = np.array(tools)
        self.tools.set_data_3d(T[:, 0], T[:, 1], T[:, 2])
        c = self.box(s)
        for ln, (a, b) in zip(self.panel, _EDGES, strict=True):
            ln.set_data_3d(c[[a, b], 0], c[[a, b], 1], c[[a, b], 2])
        ring = c[[0, 1, 2, 3, 0]]
        self.panel_shadow.set_data_3d(ring[:, 0], ring[:, 1], np.zeros(5))
        ps = sample_pose(self.cell.path, np.array([s]))
        for i, r in enumerate(self.cell.robots):
            g = ps.R[0] @ np.asarray(r.grasp_xyz, dtype=float) + ps.p[0]
            self.grasps[i].set_data_3d([g[0]], [g[1]], [g[2]])
        self.clock.set_text(clock)
        moved = [*self.lines, *self.panel, *self.shadows, self.panel_shadow, *self.grasps]
        return [*moved, self.tools, self.clock]


def _f3(v: Iterable[float]) -> str:
    return "(" + ", ".join(f"{float(x):.3g}" for x in v) + ")"


def _slash(v: Iterable[float] | None) -> str:
    return "/".join(f"{x:g}" for x in v or ())


def scenario_rows(cell: Cell, grid: int) -> list[tuple[str, str]]:
    """The report's rows: panel mass, COM and inertia, the path's poses, the grid,
    gravity along ``−z``, and each arm's model, tool frame, base and limits."""
    I = np.asarray(cell.inertia)  # noqa: E741
    inertia = (
        "diag " + _f3(np.diag(I))
        if np.allclose(I, np.diag(np.diag(I)))
        else str(I.round(6).tolist())
    )
    path = cell.path
    rows = [
        ("panel mass", f"{cell.mass:g} kg, COM {_f3(cell.com)} m in the panel frame"),
        ("panel inertia", f"{inertia} kg·m² about the COM, panel axes"),
        (
            "path",
            f"{path.kind}: "
            + " → ".join(
                f"{_f3(x)} m | rpy {_f3(r)} rad" for x, r in zip(path.xyz, path.rpy, strict=True)
            ),
        ),
        ("grid", f"{grid} points"),
        ("gravity", f"(0, 0, −{cell.gravity:g}) m/s²"),
    ]
    for r in cell.robots:
        rows.append(
            (
                f"robot {r.name}",
                f"{r.model or r.urdf}, tool frame {r.tool_frame}, base {_f3(r.base_xyz)} m | rpy "
                f"{_f3(r.base_rpy)}, torque limits {_slash(r.torque_limits)} N·m, velocity "
                f"limits {_slash(r.velocity_limits)} rad/s",
            )
        )
    return rows
