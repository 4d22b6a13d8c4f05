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
from ..core.wrench import GraspAction, GraspMap, PanelWrench
from ..layout import RobotIndex

__all__ = ["Cell", "JointSeeds", "KindSamples", "RobotKind"]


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
    """

    name: str
    w: int
    spec_type: type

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

    def parse_path(self, table: Any) -> Any:
        """The checked panel path of the ``[path]`` table."""
        ...

    def check_cell(self, cell: Cell) -> dict[str, Any]:
        """The canonical values of the cell's own fields (its robots checked already):
        ``inertia`` and, where the kind reads them, ``com`` and ``size``, after
        checking them and the type of ``cell.path``."""
        ...

    def robot_to_toml(self, robot: Any) -> list[str]:
        """The lines of ``robot``'s ``[[robots]]`` table, after its header."""
        ...

    def path_to_toml(self, path: Any) -> list[str]:
        """The lines of the ``[path]`` table, after its ``kind``."""
        ...

    def panel_to_toml(self, cell: Cell) -> list[str]:
        """The lines of the ``[object]`` table, after its ``mass``."""
        ...
