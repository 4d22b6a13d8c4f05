"""What the output layer shows of planar 3R arms: the exported panel pose, the MuJoCo
replay's scene (:mod:`.mjcf`), the animation's drawing and the report's rows.

MuJoCo is imported only when a scene is built; no matplotlib is imported at all (the
animation draws on the figure it is handed).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np

from ...core.path import sample_in_plane
from ..base import Cell, PlannedCell, SceneSettings
from .grasp import grasp_offsets, internal_part
from .kinematics import forward_kinematics
from .spec import Robot

__all__ = ["PD_GAINS", "POSE_COLUMNS", "PlanarReplay", "PlanarStage", "panel_pose", "scenario_rows"]

#: the exported panel pose ``(x, y, θ)`` [m, m, rad]
POSE_COLUMNS: tuple[str, ...] = ("x", "y", "theta")
#: joint PD gains of a replay, shoulder to wrist [N·m/rad], [N·m·s/rad]
PD_GAINS: tuple[tuple[float, ...], tuple[float, ...]] = (
    (8000.0, 6000.0, 600.0),
    (300.0, 200.0, 20.0),
)
#: the panel's joints in the scene, in pose order
_PANEL_JOINTS = ("panel_x", "panel_y", "panel_theta")


def panel_pose(cell: Cell, s: np.ndarray) -> np.ndarray:
    """The panel COM pose ``X_o(s) = (x, y, θ)``, (M, 3)."""
    return sample_in_plane(cell.path, s).X


class PlanarReplay:
    """The MJCF scene of :func:`~.mjcf.build_mjcf` compiled, the arms at ``q0`` and the
    panel at ``X_o(0)``, forwarded once (a :class:`~colift.robots.base.Replay`)."""

    def __init__(
        self,
        cell: PlannedCell,
        q0: Sequence[np.ndarray],
        settings: SceneSettings,
        contacts: bool = False,
    ):
        import mujoco

        from .collision import PlanarWorld
        from .mjcf import build_mjcf

        X0 = sample_in_plane(cell.path, np.array([0.0])).X[0]
        self.cell = cell
        self.names = [r.name for r in cell.robots]
        self.grasp = np.array([r.grasp for r in cell.robots])
        text = build_mjcf(cell, list(q0), X0, settings, contacts)
        model = mujoco.MjModel.from_xml_string(text)
        self.model, self.data = model, mujoco.MjData(model)
        bodies = PlanarWorld(cell).bodies if contacts else ()
        self.contact_geoms = np.array([model.geom(f"contact/{b.name}").id for b in bodies], int)

        self.qpos = _addresses(model, cell.robots, "qposadr")
        self.dofs = _addresses(model, cell.robots, "dofadr")
        self.actuators = np.array(
            [
                [model.actuator(f"{r.name}_motor{k + 1}").id for k in range(len(r.link_lengths))]
                for r in cell.robots
            ],
            dtype=int,
        )
        self._pq = [model.joint(j).qposadr[0] for j in _PANEL_JOINTS]
        self._pv = [model.joint(j).dofadr[0] for j in _PANEL_JOINTS]
        self._welds = [model.equality(f"{n}_weld").id for n in self.names]
        for i, q in enumerate(q0):
            self.data.qpos[self.qpos[i]] = q
        self.data.qpos[self._pq] = X0
        mujoco.mj_forward(model, self.data)

    def panel_pose(self) -> np.ndarray:
        return self.data.qpos[self._pq].copy()

    def weld_wrenches(self, pose: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """``(fx, fy, n)`` of each weld on the panel and its internal part, (n, 3) each.

        From ``efc_force``: the weld rows' generalised force on the panel's three joints
        is ``(Fx, Fy, moment about the COM)``; ``n = M_com − r × f``.
        """
        import mujoco

        model, data = self.model, self.data
        J = data.efc_J.reshape(data.nefc, model.nv)
        out = []
        c, s = math.cos(pose[2]), math.sin(pose[2])
        for k, eid in enumerate(self._welds):
            rows = np.flatnonzero(
                (data.efc_type == mujoco.mjtConstraint.mjCNSTR_EQUALITY) & (data.efc_id == eid)
            )
            Q = J[rows][:, self._pv].T @ data.efc_force[rows]
            rx = c * self.grasp[k, 0] - s * self.grasp[k, 1]
            ry = s * self.grasp[k, 0] + c * self.grasp[k, 1]
            out.append([Q[0], Q[1], Q[2] - (rx * Q[1] - ry * Q[0])])
        F = np.array(out)
        r = grasp_offsets(np.asarray(self.grasp, dtype=float), np.array([pose[2]]))
        return F, internal_part(F.reshape(1, -1), r).reshape(F.shape)

    def track(self, panel: np.ndarray, s: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The path's ``(x, y, θ)`` at ``s``; the COM's distance [mm] and the angle
        between the poses [deg]."""
        ref = sample_in_plane(self.cell.path, s).X
        pos_err = np.linalg.norm(panel[:, :2] - ref[:, :2], axis=1) * 1e3
        ang_err = np.degrees(np.abs(np.angle(np.exp(1j * (panel[:, 2] - ref[:, 2])))))
        return ref, pos_err, ang_err

    def panel_speed(self) -> float:
        return float(np.linalg.norm(self.data.qvel[self._pv][:2]))

    def weld_residual(self) -> float:
        return max(
            float(
                np.linalg.norm(self.data.site(f"{n}_tool").xpos - self.data.site(f"{n}_grasp").xpos)
            )
            for n in self.names
        )


def _addresses(model: Any, robots: Sequence[Robot], attr: str) -> np.ndarray:
    """``qposadr`` or ``dofadr`` of every arm joint, (n, nj)."""
    return np.array(
        [
            [
                getattr(model.joint(f"{r.name}_joint{k + 1}"), attr)[0]
                for k in range(len(r.link_lengths))
            ]
            for r in robots
        ],
        dtype=int,
    )


#: the colour of the closest pair drawn in the animation
NEAR_COLOR = "#e6007e"


class PlanarStage:
    """The arms and the panel in the vertical ``x–y`` plane (a
    :class:`~colift.robots.base.Stage`): each arm as the polyline through its joints,
    the panel as a bar spanning every grasp point with a ring in the robot's colour at
    each grasp point, its COM, the COM path dashed, the floor (altitude 0) shaded."""

    blit = True

    def __init__(
        self, cell: Cell, s: np.ndarray, q: Sequence[np.ndarray], colors: Sequence[str]
    ) -> None:
        self.cell, self.s, self.q, self.colors = cell, s, q, colors
        self.X = sample_in_plane(cell.path, s).X
        # the panel spans every grasp point along its x axis, 0.15 m beyond the outer ones
        gx = [r.grasp[0] for r in cell.robots]
        self.ends = (min(min(gx), -max(gx)) - 0.15, max(max(gx), -min(gx)) + 0.15)

    def setup(self, fig: Any, title: str) -> Any:
        cell, X = self.cell, self.X
        ax = fig.add_subplot()
        pts_all = [forward_kinematics(r, qi) for r, qi in zip(cell.robots, self.q, strict=True)]
        allxy = np.concatenate([p.reshape(-1, 2) for p in pts_all] + [X[:, :2]])
        lo, hi = allxy.min(axis=0) - 0.3, allxy.max(axis=0) + 0.3
        ax.set_xlim(lo[0], hi[0])
        ax.set_ylim(min(lo[1], -0.1), hi[1])
        ax.set_aspect("equal")
        ax.set_xlabel("x [m]")
        ax.set_ylabel("y [m] (altitude)")
        ax.grid(alpha=0.3)
        ax.plot(X[:, 0], X[:, 1], color="#999999", ls="--", lw=1, label="panel COM path")
        self.arms = [
            ax.plot([], [], "-o", color=self.colors[i], lw=4, ms=5, label=r.name, animated=True)[0]
            for i, r in enumerate(cell.robots)
        ]
        for i, r in enumerate(cell.robots):
            ax.plot(*r.base, "s", color=self.colors[i], ms=10)
        (self.panel,) = ax.plot(
            [], [], color="#444444", lw=7, solid_capstyle="butt", label="panel", animated=True
        )
        (self.com,) = ax.plot([], [], "x", color="black", ms=8, animated=True)
        # the floor (altitude 0), and a ring in the robot's colour at each grasp point
        ax.axhspan(min(lo[1], -0.1), 0.0, color="#d9d9d9", zorder=0)
        ax.axhline(0.0, color="#888888", lw=1.5, zorder=1)
        self.grasps = [
            ax.plot([], [], "o", mfc="none", mec=self.colors[i], mew=2, ms=11, animated=True)[0]
            for i in range(len(cell.robots))
        ]
        self.clock = ax.text(
            0.02,
            0.97,
            "",
            transform=ax.transAxes,
            va="top",
            fontsize=11,
            family="monospace",
            animated=True,
        )
        # the closest pair of the clearance check, at its frame (:meth:`mark`)
        (self.near,) = ax.plot([], [], "-o", color=NEAR_COLOR, lw=3, ms=6, animated=True)
        self.near_label = ax.text(
            0, 0, "", color=NEAR_COLOR, fontsize=9, fontweight="bold", animated=True
        )
        ax.set_title(title)
        # under the axes: inside them it hid the base of an arm (trio's right one)
        fig.legend(loc="outside lower center", fontsize=8, ncol=len(cell.robots) + 2)
        return ax

    def mark(self, points: np.ndarray | None, label: str) -> list[Any]:
        P = np.zeros((0, 3)) if points is None else np.asarray(points, dtype=float)
        self.near.set_data(P[:, 0], P[:, 1])
        self.near_label.set_text("" if points is None else label)
        if points is not None:
            self.near_label.set_position((float(P[:, 0].mean()), float(P[:, 1].mean())))
        return [self.near, self.near_label]

    def pose(self, s: float, q: Sequence[np.ndarray], clock: str) -> list[Any]:
        for arm, rob, qk in zip(self.arms, self.cell.robots, q, strict=True):
            p = forward_kinematics(rob, qk)[0]
            arm.set_data(p[:, 0], p[:, 1])
        x, y, th = sample_in_plane(self.cell.path, np.array([s])).X[0]
        d = np.array([np.cos(th), np.sin(th)])
        e = self.ends
        self.panel.set_data([x + e[0] * d[0], x + e[1] * d[0]], [y + e[0] * d[1], y + e[1] * d[1]])
        self.com.set_data([x], [y])
        for ring, rob in zip(self.grasps, self.cell.robots, strict=True):
            gx, gy = rob.grasp
            ring.set_data([x + d[0] * gx - d[1] * gy], [y + d[1] * gx + d[0] * gy])
        self.clock.set_text(clock)
        return [*self.arms, self.panel, self.com, *self.grasps, self.clock]


def _slash(values: Sequence[float]) -> str:
    return "/".join(f"{v:g}" for v in values)


def scenario_rows(cell: Cell, grid: int) -> list[tuple[str, str]]:
    """The report's rows: panel mass and inertia, the path's waypoints, the grid,
    gravity, and each arm's base, links and limits."""
    path = cell.path
    rows = [
        ("panel mass", f"{cell.mass:g} kg"),
        ("panel inertia", f"{cell.inertia:g} kg·m²"),
        (
            "path",
            f"{path.kind}: "
            + " → ".join("(" + ", ".join(f"{v:.3g}" for v in w) + ")" for w in path.waypoints),
        ),
        ("grid", f"{grid} points"),
        ("gravity", f"{cell.gravity:g} m/s²"),
    ]
    for r in cell.robots:
        rows.append(
            (
                f"robot {r.name}",
                f"base ({r.base[0]:g}, {r.base[1]:g}) m, links {_slash(r.link_lengths)} m, "
                f"{_slash(r.link_masses)} kg, limits {_slash(r.torque_limits)} N·m, "
                f"elbow {r.elbow:+d}",
            )
        )
    return rows
