"""The paper's planar 3R arm as a :class:`~colift.robots.base.RobotKind` (design.md §2).

Closed-form IK, Pinocchio RZ chains for the dynamics, ``w = 3`` wrenches
``(fx, fy, n)`` in the vertical plane.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from ...core.dynamics import ArmDynamics
from ...core.path import InPlaneSamples, PanelPath, sample_in_plane
from ...core.payload import Payload
from ...core.shapes import Obstacle
from ...core.wrench import GraspMap, MatrixGraspAction, PanelWrench, grasp_pinv
from ...fields import shown, toml_value, vector
from ...layout import RobotIndex
from ..base import Cell, PlannedCell, SceneSettings
from ..scene3d import Scene3D
from . import schema, views
from .collision import PlanarWorld
from .grasp import grasp_map, grasp_matrix, grasp_offsets, panel_wrench
from .kinematics import JointPath, joint_path
from .model import make_arm
from .spec import Robot
from .text import describe

__all__ = ["PLANAR", "PlanarKind", "ZETA_COLUMNS"]

#: the paper's ζ numbering (12 elements, ``(f1x f1y f1z n1x n1y n1z f2x … n2z)``) → the
#: column of the planar wrench vector ``(f1x, f1y, n1, f2x, f2y, n2)`` (design.md §2)
ZETA_COLUMNS = {1: 0, 2: 1, 6: 2, 7: 3, 8: 4, 12: 5}


class PlanarKind:
    """Planar 3R arms in the vertical ``x–y`` plane."""

    name = "planar"
    w = 3
    spec_type = Robot
    pointwise = True  # closed-form IK point by point

    def index(self, robots: Sequence[Robot]) -> RobotIndex:
        return RobotIndex(
            tuple(r.name for r in robots), tuple(len(r.link_lengths) for r in robots), 3
        )

    def arms(self, cell: Cell) -> tuple[ArmDynamics, ...]:
        return tuple(make_arm(rob, cell.gravity) for rob in cell.robots)

    def sample(
        self, cell: Cell, s: np.ndarray, near: Any = None
    ) -> tuple[np.ndarray, InPlaneSamples, tuple[JointPath, ...]]:
        """Closed-form IK at ``s`` (``near`` is not needed)."""
        ps = sample_in_plane(cell.path, s)
        return s, ps, tuple(joint_path(rob, ps) for rob in cell.robots)

    def grasp_map(self, cell: Cell, ps: InPlaneSamples) -> GraspMap:
        return grasp_map(cell.robots, ps, cell.com)

    def grasp_action(self, cell: Cell, ps: InPlaneSamples) -> MatrixGraspAction:
        grasps = np.array([rob.grasp for rob in cell.robots], dtype=float)
        r = grasp_offsets(grasps - np.asarray(cell.com, dtype=float), ps.X[:, 2])
        W = grasp_matrix(r)
        return MatrixGraspAction(W, grasp_pinv(W))

    def panel_wrench(
        self, cell: Cell, ps: InPlaneSamples, payload: Payload | None = None
    ) -> PanelWrench:
        p = payload or self.nominal(cell)
        return panel_wrench(p.mass, p.inertia, cell.gravity, ps, p.com, cell.com)

    # ---- payloads (issue 19)
    com_axes = 2

    def nominal(self, cell: Cell) -> Payload:
        return Payload(cell.mass, tuple(cell.com), cell.inertia)

    def check_payload(self, mass: Any, com: Any, inertia: Any, where: str) -> Payload:
        return schema.check_payload(mass, com, inertia, where)

    # ---- strategies, diagnostics
    def fuzzy_columns(self, elements: Sequence[int]) -> tuple[int, ...]:
        return tuple(ZETA_COLUMNS[e] for e in elements)

    def grasp_separation(self, cell: Cell) -> float:
        g = np.asarray(cell.robots[0].grasp) - np.asarray(cell.robots[1].grasp)
        return float(np.hypot(*g))

    def altitude(self, joints: JointPath) -> np.ndarray:
        return joints.X[:, 1]

    def grasp_lever(self, cell: Cell) -> float:
        c = np.asarray(cell.com, dtype=float)
        return max(float(np.hypot(*(np.asarray(r.grasp) - c))) for r in cell.robots)

    # ------------------------------------------------------------ text (cli)
    def describe(self, cell: Cell) -> tuple[str, str]:
        return describe(cell)

    # ---- schema (scenario)
    table_keys = ("link_lengths",)
    object_keys = frozenset({"mass", "inertia", "com", "size", "uncertainty", "cases"})

    def owns(self, table: Mapping[str, Any]) -> bool:
        return any(k in table for k in self.table_keys)

    def parse_robot(self, table: Any, where: str, base_dir: Path | None) -> Robot:
        return schema.parse_robot(table, where)

    def check_robot(self, robot: Any, where: str) -> Robot:
        return schema.check_robot(robot, where)

    def parse_path(self, table: Any) -> PanelPath:
        return schema.parse_path(table)

    def check_cell(self, cell: Cell) -> dict[str, Any]:
        return schema.check_cell(cell)

    def robot_to_toml(self, robot: Robot) -> list[str]:
        return schema.robot_to_toml(robot)

    def path_to_toml(self, path: PanelPath) -> list[str]:
        return schema.path_to_toml(path)

    def panel_to_toml(self, cell: Cell) -> list[str]:
        return schema.panel_to_toml(cell)

    # ---- obstacles and clearance (issue 21)
    obstacle_axes = 2

    def obstacle_pose(self, value: Any, where: str) -> tuple[tuple[float, ...], tuple[float, ...]]:
        x, y, th = vector(shown(value), where, 3)
        return (x, y, 0.0), (0.0, 0.0, th)

    def obstacle_pose_value(self, ob: Obstacle) -> Any:
        return [ob.xyz[0], ob.xyz[1], ob.rpy[2]]

    def pose_to_toml(self, ob: Obstacle) -> str:
        return toml_value([float(v) for v in self.obstacle_pose_value(ob)])

    def collision_world(self, cell: Cell) -> PlanarWorld:
        return PlanarWorld(cell)

    # ---- views (output)
    pose_columns: tuple[str, ...] = views.POSE_COLUMNS
    pd_gains: tuple[tuple[float, ...], tuple[float, ...]] = views.PD_GAINS

    def panel_pose(self, cell: Cell, s: np.ndarray) -> np.ndarray:
        return views.panel_pose(cell, s)

    def replay(
        self,
        cell: PlannedCell,
        q0: Sequence[np.ndarray],
        settings: SceneSettings,
        contacts: bool = False,
    ) -> views.PlanarReplay:
        return views.PlanarReplay(cell, q0, settings, contacts)

    def stage(
        self, cell: Cell, s: np.ndarray, q: Sequence[np.ndarray], colors: Sequence[str]
    ) -> views.PlanarStage:
        return views.PlanarStage(cell, s, q, colors)

    def scene3d(
        self, cell: Cell, s: np.ndarray, q: Sequence[np.ndarray], colors: Sequence[str]
    ) -> Scene3D:
        from .scene3d import scene3d

        return scene3d(cell, s, q, colors)

    def scenario_rows(self, cell: Cell, grid: int) -> list[tuple[str, str]]:
        return views.scenario_rows(cell, grid)


PLANAR = PlanarKind()
