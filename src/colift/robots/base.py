"""The one interface every robot kind implements (docs/architecture.md).

A *kind* is a family of arms with one scenario schema, one joint-path method and one
wrench space (``w`` components per robot: 3 for the paper's 3R arms in the vertical
plane, 6 for URDF chains); :mod:`colift.robots.registry` lists them. Everything above
``colift.robots`` reaches a kind only through :class:`RobotKind`, found by the
registry (:mod:`colift.robots.registry`); no other module names one.

The methods take the scenario's parts (its robots, path, panel and gravity, read
structurally through :class:`Cell`) and arrays; they never import the scenario, the
problem or anything above them. Grids are ``(N,)``; ``nj`` is a robot's joint count,
``w`` the wrench components per robot.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any, Protocol

import numpy as np

from ..core.dynamics import ArmDynamics
from ..core.path import PanelPath
from ..core.payload import Payload
from ..core.wrench import GraspAction, GraspMap, PanelWrench
from ..layout import RobotIndex
from .scene3d import Scene3D

__all__ = [
    "Cell",
    "CollisionWorld",
    "JointSeeds",
    "PlacedBodies",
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
    def path(self) -> PanelPath: ...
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
    @property
    def obstacles(self) -> tuple[Any, ...]:
        """:class:`~colift.core.shapes.Obstacle` each."""
        ...
    @property
    def floor(self) -> float | None: ...


class PlacedBodies(Protocol):
    """A collision world's bodies at M path points (issue 21). Pairs at points are
    given as three aligned (K,) arrays: point ``m``, body indices ``a`` and ``b``.
    ``exact``: whether :meth:`bounds` are the distances themselves (then the check
    computes every pair at every point in one call)."""

    exact: bool

    def bounds(self, m: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        """A lower bound of the distance of the pairs ``(a[k], b[k])`` at the points
        ``m[k]``, (K,) [m] (the distance itself where that costs no more)."""
        ...

    def distance(self, m: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        """The distance of the pairs ``(a[k], b[k])`` at the points ``m[k]``, (K,) [m]:
        negative where they overlap."""
        ...

    def grid(self, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        """:meth:`bounds` of the pairs ``(a[p], b[p])`` at every point, (M, P)."""
        ...

    def witness(self, m: int, a: int, b: int) -> np.ndarray:
        """The nearest points (2, 3) of bodies ``a`` and ``b`` at point ``m`` [m], on
        ``a`` then on ``b``, in the kind's world frame (a plane's ``z`` is 0)."""
        ...

    def sweep(self, m0: np.ndarray, m1: np.ndarray) -> np.ndarray:
        """How far any point of each body moves at most between the points ``m0[k]``
        and ``m1[k]``, (K, B) [m]."""
        ...

    def pair_steps(self, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        """How far the distance of each pair ``(a[p], b[p])`` may change at most from
        each point to the next, (M − 1, P) [m], where the kind knows a bound tighter
        than the two bodies' :meth:`sweep` (``inf`` elsewhere)."""
        ...


class CollisionWorld(Protocol):
    """A cell's bodies (:class:`~colift.core.shapes.Body`: links, panel, obstacles,
    floor) and their placement along the path."""

    bodies: tuple[Any, ...]

    def place(self, s: np.ndarray, joints: tuple[Any, ...]) -> PlacedBodies:
        """Every body at the points ``s`` (M,), the robots at their joint paths there
        (:class:`KindSamples` each)."""
        ...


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
    the plan's joint order. ``contact_geoms`` (B,) int are the geoms of the kind's
    collision world's bodies (:meth:`RobotKind.collision_world`, in its order) where
    the scene was built with them (``contacts=True``; else empty): the same shapes,
    detection only (``contype = conaffinity = 0``, massless), so they change nothing
    the replay computes.
    """

    model: Any
    data: Any
    qpos: np.ndarray
    dofs: np.ndarray
    actuators: np.ndarray
    contact_geoms: np.ndarray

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

    def mark(self, points: np.ndarray | None, label: str) -> list[Any]:
        """Draw a line between the two ``points`` (2, 3) (the kind's world frame; a
        plane's ``z`` ignored) with ``label`` at its middle, or (``None``) nothing;
        returns its artists."""
        ...


class RobotKind(Protocol):
    """A robot kind: its schema, its kinematics and dynamics, its wrench space.

    Attributes
    ----------
    name
        The registry key (also what result files and messages call the kind).
    w
        Wrench components per robot: 3 ``(fx, fy, n)`` or 6 ``(fx, fy, fz, nx, ny, nz)``.
    spec_type
        The class of its robots' specs (what ``Scenario.robots`` holds).
    table_keys
        The ``[[robots]]`` keys that mark a table as this kind's (any one of them).
    object_keys
        The ``[object]`` fields its panel reads (``mass`` and ``inertia`` required).
    pointwise
        Whether :meth:`sample` gives each path point the same numbers whatever other
        points it is asked with (closed-form IK: the check may take the points of some
        intervals from those of more; a numeric IK seeded along the path may not).
    """

    name: str
    w: int
    spec_type: type
    pointwise: bool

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

    def panel_wrench(self, cell: Cell, ps: Any, payload: Payload | None = None) -> PanelWrench:
        """``F₀ = A₀ s̈ + B₀ ṡ² + C₀`` of ``payload`` (default: the cell's own panel), its
        moment about the cell's COM, the point the grasp map takes moments about (eq. 15)."""
        ...

    # ------------------------------------------------------------ payloads (issue 19)
    #: coordinates of a COM in the panel frame (2 in the vertical plane, 3 in space)
    com_axes: int

    def nominal(self, cell: Cell) -> Payload:
        """The cell's own panel as a payload."""
        ...

    def check_payload(self, mass: Any, com: Any, inertia: Any, where: str) -> Payload:
        """One payload of the set, checked as ``[object]`` is (``where`` names it)."""
        ...

    # ------------------------------------------------------------ strategies, diagnostics
    def fuzzy_columns(self, elements: Sequence[int]) -> tuple[int, ...]:
        """The columns of the wrench vector ``F = (F_1, F_2)`` that the paper's ζ
        elements ``elements`` (its 1-based numbering, design.md §2) drive; raises
        :class:`~colift.errors.StrategyError` for an element this kind has no rule
        table for."""
        ...

    def grasp_separation(self, cell: Cell) -> float:
        """``|p_1 − p_2|``: the distance between the first two grasp points [m]."""
        ...

    def altitude(self, joints: KindSamples) -> np.ndarray:
        """The height of a robot's grasp point against gravity along the path (N,) [m]."""
        ...

    def grasp_lever(self, cell: Cell) -> float:
        """The largest distance of a grasp point from the panel's COM [m]."""
        ...

    # ------------------------------------------------------------ text (cli)
    def describe(self, cell: Cell) -> tuple[str, str]:
        """The cell's path and its robots in words, as ``colift plan``'s first line
        says them: ``(path, robots)``, e.g. ``("line path from (x, y, θ) = (0, 0, 0) to
        (1, 0, 0) [m, m, rad]", "2 robots (left, right)")``."""
        ...

    # ---- schema (scenario)
    table_keys: tuple[str, ...]
    object_keys: frozenset[str]

    def owns(self, table: Mapping[str, Any]) -> bool:
        """Whether a ``[[robots]]`` table describes a robot of this kind."""
        ...

    def parse_robot(self, table: Any, where: str, base_dir: Path | None) -> Any:
        """The checked spec of the ``[[robots]]`` table ``where`` (``robots[i]``): a
        :class:`~colift.errors.ScenarioError` names the field as the file does; a
        relative file name in it is read from ``base_dir`` (default: the current
        directory)."""
        ...

    def check_robot(self, robot: Any, where: str) -> Any:
        """``robot`` (a spec built in code, ``where`` = ``robots[i]``) checked like the
        table it would be, canonical (defaults filled in)."""
        ...

    def parse_path(self, table: Any) -> PanelPath:
        """The checked panel path of the ``[path]`` table (the in-plane restriction
        where the kind's arms move in a plane)."""
        ...

    def check_cell(self, cell: Cell) -> dict[str, Any]:
        """The canonical values of the cell's own fields (its robots checked already):
        ``inertia`` and, where the kind reads them, ``com`` and ``size``, after
        checking them and the type of ``cell.path``."""
        ...

    def robot_to_toml(self, robot: Any) -> list[str]:
        """The lines of ``robot``'s ``[[robots]]`` table, after its header."""
        ...

    def path_to_toml(self, path: PanelPath) -> list[str]:
        """The lines of the ``[path]`` table, after its ``kind``."""
        ...

    def panel_to_toml(self, cell: Cell) -> list[str]:
        """The lines of the ``[object]`` table, after its ``mass``."""
        ...

    # ---- obstacles and clearance (issue 21)
    #: a box obstacle's edges (3 in space, 2 in a plane: a rectangle)
    obstacle_axes: int

    def obstacle_pose(self, value: Any, where: str) -> tuple[tuple[float, ...], tuple[float, ...]]:
        """An ``[[obstacles]]`` table's ``pose`` as ``(xyz, rpy)`` (checked; ``where``
        names it)."""
        ...

    def obstacle_pose_value(self, ob: Any) -> Any:
        """An :class:`~colift.core.shapes.Obstacle`'s pose as the table gives it."""
        ...

    def pose_to_toml(self, ob: Any) -> str:
        """An obstacle's ``pose`` as a TOML value."""
        ...

    def collision_world(self, cell: Cell) -> CollisionWorld:
        """The cell's bodies: each robot's links, the panel, its obstacles and floor."""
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
        self,
        cell: PlannedCell,
        q0: Sequence[np.ndarray],
        settings: SceneSettings,
        contacts: bool = False,
    ) -> Replay:
        """The cell's MuJoCo scene with the arms at ``q0`` (one (nj,) per robot) and the
        panel at the path's start (imports MuJoCo); ``contacts``: with the collision
        world's bodies as detection-only geoms (:attr:`Replay.contact_geoms`)."""
        ...

    def stage(
        self, cell: Cell, s: np.ndarray, q: Sequence[np.ndarray], colors: Sequence[str]
    ) -> Stage:
        """The animation's drawing of a plan with grid ``s`` (N,) and joint paths ``q``
        (one (N, nj) per robot), robot ``i`` in ``colors[i]``."""
        ...

    def scene3d(
        self, cell: Cell, s: np.ndarray, q: Sequence[np.ndarray], colors: Sequence[str]
    ) -> Scene3D:
        """The interactive 3-D view's scene at frames ``s`` (F,) with joints ``q`` (one
        (F, nj) per robot), robot ``i`` in ``colors[i]``: its arms (a part
        ``NAME/tool`` at each tool frame), the panel (``panel/box``, a marker
        ``panel/grasp_NAME`` at each grasp point), the bases and the panel's path."""
        ...

    def scenario_rows(self, cell: Cell, grid: int) -> list[tuple[str, str]]:
        """The report's scenario table: ``(label, text)`` rows for the panel, the path,
        the ``grid`` points, gravity and each robot (the limits follow)."""
        ...
