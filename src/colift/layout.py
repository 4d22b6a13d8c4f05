"""The one place that knows how joint-space and wrench-space arrays are laid out.

Every array colift keeps over robots and joints is *flat*: joint quantities have a
last axis of ``nq = Σ n_i`` (robot by robot, each robot's joints in order), wrench
quantities a last axis of ``w·N`` (robot by robot, each ``F_i = (f, n)`` with
``w = 3`` components ``(fx, fy, n)`` in the vertical plane or ``w = 6`` ones
``(fx, fy, fz, nx, ny, nz)``). :class:`RobotIndex` maps robot ``i`` to its slices, so
no module writes ``3*i:3*i+3`` or assumes that every robot has three joints.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from functools import cached_property

import numpy as np

__all__ = ["WRENCH_COMPONENTS", "RobotIndex"]

#: component names of one robot's wrench, by wrench dimension ``w``
WRENCH_COMPONENTS: dict[int, tuple[str, ...]] = {
    3: ("fx", "fy", "n"),
    6: ("fx", "fy", "fz", "nx", "ny", "nz"),
}


@dataclass(frozen=True)
class RobotIndex:
    """Joint offsets per robot and the wrench dimension.

    Parameters
    ----------
    names
        Robot names, unique, at least two.
    dofs
        Joint count of each robot (``n_i``).
    w
        Components of one robot's wrench: 3 or 6 (its kind's, ``RobotKind.w``).
    """

    names: tuple[str, ...]
    dofs: tuple[int, ...]
    w: int = 3
    #: per robot, its joints' names (URDF robots); ``None``: ``joint1 … jointN``
    joint_names: tuple[tuple[str, ...], ...] | None = None
    offsets: tuple[int, ...] = field(init=False, repr=False)

    def __post_init__(self) -> None:
        names, dofs = tuple(self.names), tuple(int(d) for d in self.dofs)
        if len(names) != len(dofs):
            raise ValueError(f"RobotIndex: {len(names)} names but {len(dofs)} joint counts")
        if len(set(names)) != len(names):
            raise ValueError(f"RobotIndex: robot names must be unique, got {list(names)!r}")
        if any(d < 1 for d in dofs):
            raise ValueError(f"RobotIndex: every robot needs at least one joint, got {dofs!r}")
        if self.w not in WRENCH_COMPONENTS:
            raise ValueError(f"RobotIndex: w must be 3 or 6, got {self.w!r}")
        if self.joint_names is not None:
            jn = tuple(tuple(str(j) for j in r) for r in self.joint_names)
            if tuple(len(r) for r in jn) != dofs:
                raise ValueError(f"RobotIndex: joint names {jn!r} do not match the joint counts")
            object.__setattr__(self, "joint_names", jn)
        object.__setattr__(self, "names", names)
        object.__setattr__(self, "dofs", dofs)
        object.__setattr__(self, "offsets", tuple(int(v) for v in np.cumsum((0, *dofs))))

    # ------------------------------------------------------------------ sizes
    @property
    def n(self) -> int:
        """Number of robots."""
        return len(self.names)

    @property
    def nq(self) -> int:
        """Joints of all robots together."""
        return self.offsets[-1]

    @property
    def nw(self) -> int:
        """Length of the stacked wrench ``F = (F_1, …, F_N)``: ``w·N``."""
        return self.w * self.n

    @property
    def k(self) -> int:
        """Dimension of ``null(W)``, the internal-wrench coordinates ``η``: ``w(N − 1)``."""
        return self.w * (self.n - 1)

    @property
    def uniform(self) -> bool:
        """Whether every robot has the same number of joints."""
        return len(set(self.dofs)) == 1

    # ------------------------------------------------------------------ slices
    def joints(self, i: int) -> slice:
        """Robot ``i``'s columns in a flat joint array."""
        return slice(self.offsets[i], self.offsets[i + 1])

    def wrench(self, i: int) -> slice:
        """Robot ``i``'s components in a stacked wrench."""
        return slice(self.w * i, self.w * (i + 1))

    @property
    def joint_slices(self) -> tuple[slice, ...]:
        return tuple(self.joints(i) for i in range(self.n))

    @property
    def wrench_slices(self) -> tuple[slice, ...]:
        return tuple(self.wrench(i) for i in range(self.n))

    @property
    def robot_of_joint(self) -> np.ndarray:
        """Robot number of each flat joint column, (nq,) int."""
        return np.repeat(np.arange(self.n), self.dofs)

    # ------------------------------------------------------------------ labels
    @property
    def components(self) -> tuple[str, ...]:
        """Names of one robot's wrench components (``fx, fy, n`` for w = 3)."""
        return WRENCH_COMPONENTS[self.w]

    @property
    def force_components(self) -> tuple[int, ...]:
        """Indices of the force components within one robot's wrench."""
        return (0, 1) if self.w == 3 else (0, 1, 2)

    @property
    def moment_components(self) -> tuple[int, ...]:
        """Indices of the moment components within one robot's wrench."""
        return (2,) if self.w == 3 else (3, 4, 5)

    @cached_property
    def labels(self) -> tuple[str, ...]:
        """``"<robot>.joint<j>"`` for every flat joint column (1-based ``j``); for URDF
        robots ``"<robot>.<joint name>"``."""
        if self.joint_names is not None:
            return tuple(
                f"{nm}.{j}" for nm, js in zip(self.names, self.joint_names, strict=True) for j in js
            )
        pairs = zip(self.names, self.dofs, strict=True)
        return tuple(f"{nm}.joint{j + 1}" for nm, d in pairs for j in range(d))

    # ------------------------------------------------------------------ reshaping
    def split(self, flat: np.ndarray) -> list[np.ndarray]:
        """A flat joint array (…, nq) as one (…, n_i) array per robot."""
        return [flat[..., sl] for sl in self.joint_slices]

    def split_wrench(self, flat: np.ndarray) -> list[np.ndarray]:
        """A stacked wrench array (…, w·N) as one (…, w) array per robot."""
        return [flat[..., sl] for sl in self.wrench_slices]

    def join(self, per_robot: Sequence[np.ndarray]) -> np.ndarray:
        """Per-robot arrays (…, n_i) concatenated into one flat (…, nq) array."""
        return np.concatenate([np.asarray(a) for a in per_robot], axis=-1)

    def robot_major(self, flat: np.ndarray) -> np.ndarray:
        """A flat joint array (M, nq) as (N_robots, M, n) — only for equal joint counts."""
        if not self.uniform:
            raise ValueError(f"robot_major: the robots' joint counts differ {self.dofs!r}")
        return np.stack(self.split(flat))

    def wrench_robot_major(self, flat: np.ndarray) -> np.ndarray:
        """A stacked wrench array (M, w·N) as (N_robots, M, w)."""
        return flat.reshape(flat.shape[0], self.n, self.w).transpose(1, 0, 2)
