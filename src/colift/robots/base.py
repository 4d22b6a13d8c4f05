"""The one interface every robot kind implements (docs/architecture.md).

A *kind* is a family of arms with one scenario schema, one joint-path method and one
wrench space: the paper's planar 3R arm (``w = 3``: ``fx, fy, n`` in the vertical
plane) and a URDF chain through Pinocchio (``w = 6``). Everything above
``colift.robots`` reaches a kind only through :class:`RobotKind`, found by the
registry (:mod:`colift.robots.registry`); no other module names one.

The methods take the scenario's parts (its robots, path, panel and gravity, read
structurally through :class:`Cell`) and arrays; they never import the scenario, the
problem or anything above them. Grids are ``(N,)``; ``nj`` is a robot's joint count,
``w`` the wrench components per robot.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any, Protocol

import numpy as np

from ..core.dynamics import ArmDynamics
from ..core.wrench import GraspAction, GraspMap, PanelWrench
from ..layout import RobotIndex

__all__ = [
    "Cell",
    "JointSeeds",
    "KindSamples",
    "PlannedCell",
    "Replay",
    "RobotKind",
    "SceneSettings",
    "Stage",
]


class Cell(Protocol):
    """What a kind reads of a scenario (a :class:`~colift.scenario.Scenario` is one)."""

    @property
    def robots(self) -> tuple[Any, ...]: ...
    @property
    def path(self) -> Any: ...
    @property
    def gravity(self) -> float: ...
    @property
    def mass(self) -> float: ...
    @property
    def inertia(self) -> Any: ...
    @property
    def com(self) -> tuple[float, ...]: ...
    @property
    def size(self) -> tuple[float, ...] | None: ...


class PlannedCell(Cell, Protocol):
    """A cell with its name and planner settings (what a MuJoCo scene reads besides;
    a :class:`~colift.scenario.Scenario` is one)."""

    @property
    def name(self) -> str: ...
    @property
    def planner(self) -> Any:
        """Has ``tolerance``: the relative excess a plan is accepted with."""
        ...


class JointSeeds(Protocol):
    """A joint path already solved on a grid around the points asked for (a plan's
    geometry): kinds with a numeric IK start there instead of continuing from
    ``q_init``."""

    @property
    def s(self) -> np.ndarray: ...
    @property
    def joints(self) -> tuple[Any, ...]: ...


class KindSamples(Protocol):
    """A kind's joint path on points ``s``: ``q``, ``dq`` (= q′), ``ddq`` (= q″) each
    (N, nj) and the world-aligned tool Jacobian ``J`` (N, w, nj)."""

    q: np.ndarray
    dq: np.ndarray
    ddq: np.ndarray
    J: np.ndarray


class SceneSettings(Protocol):
    """What a MuJoCo scene reads of a replay's settings (the output layer's
    ``SimSettings`` is one): the step [s] and the welds' ``solref``/``solimp``."""

    @property
    def timestep(self) -> float: ...
    @property
    def solref(self) -> tuple[float, ...]: ...
    @property
    def solimp(self) -> tuple[float, ...]: ...


class Replay(Protocol):
    """A kind's MuJoCo scene of a cell, compiled and started at the plan's first pose:
    what one generic replay loop steps (``n`` robots of ``nj`` joints, ``w`` wrench
    components, panel poses of ``k`` values).

    ``model``/``data`` are MuJoCo's ``MjModel``/``MjData``; ``qpos``, ``dofs`` and
    ``actuators`` (n, nj) int index ``data.qpos``, ``data.qvel`` and ``data.ctrl`` in
    the plan's joint order.
    """

    model: Any
    data: Any
    qpos: np.ndarray
    dofs: np.ndarray
    actuators: np.ndarray

    def panel_pose(self) -> np.ndarray:
        """The panel's pose now, (k,) (a copy)."""
        ...

    def weld_wrenches(self, pose: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The wrench each weld applies to the panel at its grasp point, world axes, and
        its internal part ``(I − W⁺W) F`` at ``pose``: two (n, w) arrays (after
        ``mj_forward``)."""
        ...

    def track(self, panel: np.ndarray, s: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(reference poses (M, k), position error (M,) [mm], angle error (M,) [deg])``
        of recorded poses ``panel`` (M, k) against the path's at ``s`` (M,)."""
        ...

    def panel_speed(self) -> float:
        """The panel's linear speed now [m/s]."""
        ...

    def weld_residual(self) -> float:
        """The largest distance between a tool site and its grasp site now [m]."""
        ...


class Stage(Protocol):
    """A kind's drawing of a plan's motion on a matplotlib figure it is handed (the
    kind imports no matplotlib): the static scene once, then the moving parts per frame.

    ``blit``: whether the moving artists can be redrawn alone over a copy of the static
    scene (else the whole figure is drawn for each frame).
    """

    blit: bool

    def setup(self, fig: Any, title: str) -> Any:
        """Draw the static scene on ``fig`` with ``title``; returns the axes."""
        ...

    def pose(self, s: float, q: Sequence[np.ndarray], clock: str) -> list[Any]:
        """Move the arms to joints ``q`` (one (nj,) per robot), the panel to ``s`` and
        show ``clock``; returns the artists moved."""
        ...


class RobotKind(Protocol):
    """A robot kind: its schema, its kinematics and dynamics, its wrench space.

    Attributes
    ----------
    name
        The registry key (also what result files and messages call the kind).
    w
        Wrench components per robot: 3 ``(fx, fy, n)`` or 6 ``(fx, fy, fz, nx, ny, nz)``.
    """

    name: str
    w: int
    spec_type: type

    # ------------------------------------------------------------ scenario schema
    def owns(self, table: Mapping[str, Any]) -> bool:
        """Whether a ``[[robots]]`` table describes a robot of this kind."""
        ...

    # ------------------------------------------------------------ layout and models
    def index(self, robots: Sequence[Any]) -> RobotIndex:
        """Joint offsets, joint names and the wrench layout of ``robots``."""
        ...

    def arms(self, cell: Cell) -> tuple[ArmDynamics, ...]:
        """Each robot's Pinocchio model and RNEA pool, with gravity applied."""
        ...

    # ------------------------------------------------------------ along the path
    def sample(
        self, cell: Cell, s: np.ndarray, near: JointSeeds | None = None
    ) -> tuple[np.ndarray, Any, tuple[KindSamples, ...]]:
        """``(s, path samples, joint paths)`` at the path points ``s`` (eqs. 1–12)."""
        ...

    def grasp_map(self, cell: Cell, ps: Any) -> GraspMap:
        """``W``, ``W⁺``, the smooth null basis ``B`` on a grid (eqs. 16–20)."""
        ...

    def grasp_action(self, cell: Cell, ps: Any) -> GraspAction:
        """``W F`` and ``W⁺ v`` at any points, without the null basis."""
        ...

    def panel_wrench(self, cell: Cell, ps: Any) -> PanelWrench:
        """``F₀ = A₀ s̈ + B₀ ṡ² + C₀`` of the cell's panel (eq. 15)."""
        ...

    # ---- views (output)
    #: names of the panel pose's values in exported files (each after ``panel.``)
    pose_columns: tuple[str, ...]
    #: a replay's joint PD gains ``(kp, kd)`` per joint [N·m/rad, N·m·s/rad] where the
    #: settings give none that fit the joint count
    pd_gains: tuple[tuple[float, ...], tuple[float, ...]]

    def panel_pose(self, cell: Cell, s: np.ndarray) -> np.ndarray:
        """The panel frame's pose at ``s`` (M,) as exported, (M, len(pose_columns))."""
        ...

    def replay(
        self, cell: PlannedCell, q0: Sequence[np.ndarray], settings: SceneSettings
    ) -> Replay:
        """The cell's MuJoCo scene with the arms at ``q0`` (one (nj,) per robot) and the
        panel at the path's start (imports MuJoCo)."""
        ...

    def stage(
        self, cell: Cell, s: np.ndarray, q: Sequence[np.ndarray], colors: Sequence[str]
    ) -> Stage:
        """The animation's drawing of a plan with grid ``s`` (N,) and joint paths ``q``
        (one (N, nj) per robot), robot ``i`` in ``colors[i]``."""
        ...

    def scenario_rows(self, cell: Cell, grid: int) -> list[tuple[str, str]]:
        """The report's scenario table: ``(label, text)`` rows for the panel, the path,
        the ``grid`` points, gravity and each robot (the limits follow)."""
        ...
