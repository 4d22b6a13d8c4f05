"""Serial chains from URDF through Pinocchio as a :class:`~colift.robots.base.RobotKind`
(design.md §8): numeric IK continued along the path, RNEA, ``w = 6`` wrenches
``(fx, fy, fz, nx, ny, nz)`` in world axes.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
import pinocchio as pin

from ...core.arrays import _cut
from ...core.dynamics import ArmDynamics
from ...core.path import PanelPath, PoseSamples, attached, sample_pose
from ...core.payload import Payload
from ...core.shapes import Obstacle
from ...core.wrench import GraspMap, PanelWrench
from ...errors import StrategyError, UnreachablePoseError
from ...layout import RobotIndex
from ..base import Cell, JointSeeds, PlannedCell, SceneSettings
from ..scene3d import Scene3D
from . import schema, views
from .chain import hermite_seeds
from .collision import SpatialWorld
from .grasp import SpatialGraspAction, grasp_map_spatial, grasp_offsets
from .ik import JointPath3D, joint_path_spatial
from .panel import PanelSpec, panel_wrench_spatial, shifted
from .spec import SpatialRobot
from .text import describe

__all__ = ["FUZZY_ELEMENTS", "IK_MAX_STEP", "SPATIAL", "SpatialKind"]

#: the paper's ζ elements the fuzzy rules may drive for these arms
FUZZY_ELEMENTS = (1, 7)

#: the IK is continued from ``q_init`` at ``s = 0`` in steps of at most this much
#: ``s``: points asked for anywhere (the continuous-time check, an export) are reached
#: along the path, so they lie on the same IK branch as the plan's grid
IK_MAX_STEP = 0.01

_QS = ("q", "dq", "ddq")


def _continuation_grid(s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The sorted points ``aux`` from 0 that cover ``s`` in steps ≤ ``IK_MAX_STEP``, and
    the index in ``aux`` of every ``s``."""
    u = np.unique(np.concatenate([[0.0], s]))
    gaps = np.diff(u)
    fill = [
        u[k] + np.arange(1, m) / m * gaps[k]
        for k, m in enumerate(np.ceil(gaps / IK_MAX_STEP).astype(int))
        if m > 1
    ]
    aux = np.union1d(u, np.concatenate(fill)) if fill else u
    return aux, np.searchsorted(aux, s)


def _seeded(
    cell: Cell, s: np.ndarray, near: JointSeeds, arms: tuple[Any, ...]
) -> tuple[PoseSamples, list[JointPath3D]] | None:
    """The joint paths at ``s`` from seeds interpolated along ``near``'s joint path: on
    its branch, as the continuation would be, provided no point is farther from
    ``near``'s grid than a continuation step (all robots at once: the interpolation
    weights depend on the points only). ``None`` where that does not hold or the seeded
    IK fails: the continuation from ``q_init`` then decides (and explains)."""
    q, dq, ddq = (np.concatenate([getattr(jp, f) for jp in near.joints], axis=1) for f in _QS)
    q_all, dist = hermite_seeds(near.s, q, dq, ddq, s)
    if dist.max() > IK_MAX_STEP:
        return None
    bounds = np.cumsum([0] + [jp.q.shape[1] for jp in near.joints])
    seeds = [q_all[:, a:b] for a, b in zip(bounds[:-1], bounds[1:], strict=True)]
    ps = sample_pose(cell.path, s)
    try:
        joints = [
            joint_path_spatial(
                arm, attached(ps, rob.spec.grasp.translation, rob.spec.grasp.rotation), seeds=q0
            )
            for rob, arm, q0 in zip(cell.robots, arms, seeds, strict=True)
        ]
    except UnreachablePoseError:
        return None
    return ps, joints


def _continued(
    cell: Cell, s: np.ndarray, arms: tuple[Any, ...]
) -> tuple[PoseSamples, list[JointPath3D]]:
    """The joint paths at ``s`` by the IK continued from ``q_init`` at ``s = 0``."""
    aux, pick = _continuation_grid(s)
    whole = aux.shape[0] == s.shape[0] and np.array_equal(aux, s)
    ps_aux = sample_pose(cell.path, aux)
    joints = []
    for rob, arm in zip(cell.robots, arms, strict=True):
        g = rob.spec.grasp
        jp = joint_path_spatial(arm, attached(ps_aux, g.translation, g.rotation))
        joints.append(jp if whole else _cut(jp, pick, aux.shape[0]))
    return (ps_aux if whole else _cut(ps_aux, pick, aux.shape[0])), joints


class SpatialKind:
    """Spatial arms from URDF (UR3/UR5/UR10/Panda from example-robot-data, any URDF)."""

    name = "spatial"
    w = 6
    spec_type = SpatialRobot
    # a numeric IK seeded from the grid and iterated for a batch at once: a point's
    # last digits depend on the others asked with it
    pointwise = False

    def index(self, robots: Sequence[SpatialRobot]) -> RobotIndex:
        return RobotIndex(
            tuple(r.name for r in robots),
            tuple(r.dofs for r in robots),
            6,
            tuple(r.joint_names for r in robots),
        )

    def arms(self, cell: Cell) -> tuple[ArmDynamics, ...]:
        return tuple(
            ArmDynamics(model=a.model, pool=pin.ModelPool(a.model, 1), friction=a.friction.copy())
            for a in (r.arm(cell.gravity) for r in cell.robots)
        )

    def sample(
        self, cell: Cell, s: np.ndarray, near: JointSeeds | None = None
    ) -> tuple[np.ndarray, PoseSamples, tuple[JointPath3D, ...]]:
        """The numeric IK at ``s``, seeded from ``near`` where it is close enough, else
        continued along the path from ``q_init``."""
        if s.ndim != 1 or s.size == 0 or not np.all(np.isfinite(s)):
            raise ValueError("build_geometry: s must be a non-empty 1-D array of finite values")
        arms = tuple(r.arm(cell.gravity) for r in cell.robots)
        got = None
        if near is not None and len(near.joints) == len(cell.robots):
            got = _seeded(cell, s, near, arms)
        ps, joints = got if got is not None else _continued(cell, s, arms)
        return s, ps, tuple(joints)

    def _offsets(self, cell: Cell, ps: PoseSamples) -> np.ndarray:
        return grasp_offsets(ps, cell.com, [r.grasp_xyz for r in cell.robots])

    def grasp_map(self, cell: Cell, ps: PoseSamples) -> GraspMap:
        return grasp_map_spatial(self._offsets(cell, ps))

    def grasp_action(self, cell: Cell, ps: PoseSamples) -> SpatialGraspAction:
        return SpatialGraspAction(self._offsets(cell, ps))

    def panel_wrench(
        self, cell: Cell, ps: PoseSamples, payload: Payload | None = None
    ) -> PanelWrench:
        """``F₀`` of ``payload`` (default: the cell's panel), its moment about the
        cell's own COM (the point the grasp map takes moments about)."""
        p = payload or self.nominal(cell)
        panel = PanelSpec(mass=p.mass, com=p.com, inertia=p.inertia, size=cell.size)
        fw = panel_wrench_spatial(panel, ps, cell.gravity)
        if tuple(p.com) == tuple(cell.com):
            return fw
        return shifted(fw, ps, np.asarray(p.com) - np.asarray(cell.com))

    # ---- payloads (issue 19)
    com_axes = 3

    def nominal(self, cell: Cell) -> Payload:
        return Payload(cell.mass, tuple(cell.com), cell.inertia)

    def check_payload(self, mass: Any, com: Any, inertia: Any, where: str) -> Payload:
        return schema.check_payload(mass, com, inertia, where)

    # ---- strategies, diagnostics
    def fuzzy_columns(self, elements: Sequence[int]) -> tuple[int, ...]:
        """ζ = (f1, n1, f2, n2): element ``e`` is column ``e − 1``; only the paper's ζ1 and
        ζ7 (world x) have tables here (colift's vertical variant is for the x–y plane)."""
        if not set(elements) <= set(FUZZY_ELEMENTS):
            raise StrategyError(
                f"fuzzy.elements: spatial robots drive the paper's ζ1 = f1x and ζ7 = f2x "
                f"(world x) only; colift's vertical variant (ζ2/ζ8) is planar, got "
                f"{list(elements)}"
            )
        return tuple(e - 1 for e in elements)

    def grasp_separation(self, cell: Cell) -> float:
        g = np.asarray(cell.robots[0].grasp_xyz) - np.asarray(cell.robots[1].grasp_xyz)
        return float(np.linalg.norm(g))

    def altitude(self, joints: JointPath3D) -> np.ndarray:
        return joints.tool.p[:, 2]  # world z (design.md §8); the grasp point is the tool origin

    def grasp_lever(self, cell: Cell) -> float:
        com = np.asarray(cell.com)
        return max(float(np.linalg.norm(np.asarray(r.grasp_xyz) - com)) for r in cell.robots)

    # ------------------------------------------------------------ text (cli)
    def describe(self, cell: Cell) -> tuple[str, str]:
        return describe(cell)

    # ---- schema (scenario)
    table_keys = ("model", "urdf")
    object_keys = frozenset({"mass", "com", "inertia", "size", "uncertainty", "cases"})

    def owns(self, table: Mapping[str, Any]) -> bool:
        return any(k in table for k in self.table_keys)

    def parse_robot(self, table: Any, where: str, base_dir: Path | None) -> SpatialRobot:
        return schema.parse_robot(table, where, base_dir)

    def check_robot(self, robot: Any, where: str) -> SpatialRobot:
        return schema.check_robot(robot, where)

    def parse_path(self, table: Any) -> PanelPath:
        return schema.parse_path(table)

    def check_cell(self, cell: Cell) -> dict[str, Any]:
        return schema.check_cell(cell)

    def robot_to_toml(self, robot: SpatialRobot) -> list[str]:
        return schema.robot_to_toml(robot)

    def path_to_toml(self, path: PanelPath) -> list[str]:
        return schema.path_to_toml(path)

    def panel_to_toml(self, cell: Cell) -> list[str]:
        return schema.panel_to_toml(cell)

    # ---- obstacles and clearance (issue 21)
    obstacle_axes = 3

    def obstacle_pose(self, value: Any, where: str) -> tuple[tuple[float, ...], tuple[float, ...]]:
        return schema.obstacle_pose(value, where)

    def obstacle_pose_value(self, ob: Obstacle) -> Any:
        return {"xyz": list(ob.xyz), "rpy": list(ob.rpy)}

    def pose_to_toml(self, ob: Obstacle) -> str:
        return schema.pose_toml(ob.xyz, ob.rpy)

    def collision_world(self, cell: Cell) -> SpatialWorld:
        return SpatialWorld(cell)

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
    ) -> views.SpatialReplay:
        return views.SpatialReplay(cell, q0, settings, contacts)

    def stage(
        self, cell: Cell, s: np.ndarray, q: Sequence[np.ndarray], colors: Sequence[str]
    ) -> views.SpatialStage:
        return views.SpatialStage(cell, s, q, colors)

    def scene3d(
        self, cell: Cell, s: np.ndarray, q: Sequence[np.ndarray], colors: Sequence[str]
    ) -> Scene3D:
        from .scene3d import scene3d

        return scene3d(cell, s, q, colors)

    def scenario_rows(self, cell: Cell, grid: int) -> list[tuple[str, str]]:
        return views.scenario_rows(cell, grid)


SPATIAL = SpatialKind()
