"""The payload-free part of a problem: :class:`Geometry` (:func:`build_geometry`).

The path samples, each robot's joint path, its payload-free arm dynamics (eq. 14) and
the grasp map (``W``, ``W⁺``, ``B``), all mapped to joint space, from the robots' kind
(``RobotKind.sample``, ``arms``, ``grasp_map``). Nothing in it depends on the panel's
mass or inertia, so sweeps over the payload reuse it.
"""

from __future__ import annotations

import dataclasses
import time
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..core.arrays import _cut, grid
from ..core.dynamics import ArmDynamics, PathDynamics, path_dynamics
from ..core.wrench import GraspMap
from ..layout import RobotIndex
from ..robots.base import KindSamples
from ..scenario import Scenario

__all__ = [
    "Geometry",
    "build_geometry",
]


@dataclass(frozen=True)
class Geometry:
    """The payload-free part of a problem on a grid of ``N`` points.

    Attributes
    ----------
    index
        Joint and wrench layout of the robots.
    s
        The grid, (N,).
    joints, dynamics, arms
        Per robot: joint path, eq. (14) coefficients without the panel, Pinocchio model.
    grasp
        ``W``, ``W⁺``, ``B``, ``P`` on the grid.
    m0, q0, g0, r0
        Arm-only torque coefficients ``M, Q, G, R`` (eq. 14), flat, (N, nq).
    jt_wpinv
        ``J_iᵀ W⁺_i`` stacked over robots, (N, nq, w): a panel wrench to joint torques.
    d
        ``J_iᵀ B_i`` stacked over robots, (N, nq, k): ``η`` to joint torques.
    """

    index: RobotIndex
    s: np.ndarray
    path: Any
    joints: tuple[KindSamples, ...]
    dynamics: tuple[PathDynamics, ...]
    arms: tuple[ArmDynamics, ...]
    grasp: GraspMap
    m0: np.ndarray
    q0: np.ndarray
    g0: np.ndarray
    r0: np.ndarray
    jt_wpinv: np.ndarray
    d: np.ndarray
    timings: dict[str, float] = field(default_factory=dict)

    @property
    def N(self) -> int:
        return int(self.s.shape[0])

    def take(self, idx: np.ndarray) -> Geometry:
        """The same geometry at a subset of its grid points ``idx``."""
        N = self.N
        return dataclasses.replace(
            self,
            **{
                f.name: _cut(getattr(self, f.name), idx, N)
                for f in dataclasses.fields(self)
                if f.name not in ("index", "arms", "timings")
            },
        )


def build_geometry(
    sc: Scenario,
    s: np.ndarray | None = None,
    arms: tuple[ArmDynamics, ...] | None = None,
    near: Geometry | None = None,
) -> Geometry:
    """Kinematics (eqs. 1–12), arm dynamics (13–14) and grasp map (16–20) on the grid.

    Uses the robots, the path and gravity of ``sc``; never its payload (``mass``,
    ``inertia``). ``s``, ``arms`` and ``near`` as in :func:`build_problem`.
    """
    timings: dict[str, float] = {}
    t0 = time.perf_counter()
    s = grid(sc.grid_points) if s is None else np.asarray(s, dtype=float)
    kind = sc.kind
    s, ps, joints = kind.sample(sc, s, near)
    t1 = time.perf_counter()
    timings["kinematics"] = t1 - t0
    if arms is None:
        arms = kind.arms(sc)
    gm = kind.grasp_map(sc, ps)
    return _assemble_geometry(sc.index, s, ps, joints, arms, gm, timings, t1)


def _assemble_geometry(
    idx: RobotIndex,
    s: np.ndarray,
    ps: Any,
    joints: tuple[Any, ...],
    arms: tuple[ArmDynamics, ...],
    gm: GraspMap,
    timings: dict[str, float],
    t1: float,
) -> Geometry:
    """Path dynamics and the joint-space maps ``J_iᵀ W⁺_i`` and ``d = J_iᵀ B_i`` of each
    robot (of any kind), and the :class:`Geometry` they make."""
    dyn = tuple(path_dynamics(arm, jp) for arm, jp in zip(arms, joints, strict=True))
    N = s.shape[0]
    jt_wpinv = np.empty((N, idx.nq, idx.w))
    d = np.empty((N, idx.nq, idx.k))
    for i, jp in enumerate(joints):
        JT = np.ascontiguousarray(np.swapaxes(jp.J, 1, 2))  # (N, n_i, w), contiguous for @
        jt_wpinv[:, idx.joints(i)] = JT @ gm.Wpinv[:, idx.wrench(i), :]
        d[:, idx.joints(i)] = JT @ gm.B[:, idx.wrench(i), :]
    timings["dynamics"] = time.perf_counter() - t1
    return Geometry(
        index=idx,
        s=s,
        path=ps,
        joints=tuple(joints),
        dynamics=dyn,
        arms=arms,
        grasp=gm,
        m0=idx.join([dy.M for dy in dyn]),
        q0=idx.join([dy.Q for dy in dyn]),
        g0=idx.join([dy.G for dy in dyn]),
        r0=idx.join([dy.R for dy in dyn]),
        jt_wpinv=jt_wpinv,
        d=d,
        timings=timings,
    )
