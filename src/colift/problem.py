"""Everything about a scenario that does not depend on the load distribution.

:func:`build_problem` runs kinematics, dynamics and the grasp map over the whole
grid and assembles the joint-torque coefficients of eq. (21):

``τ_ij = a_ij s̈ + b_ij ṡ² + c_ij + r_ij ṡ + d_ijᵀ η``

where ``a, b, c`` include the robot's pseudo-inverse share ``J_iᵀ W⁺_i F₀`` and
``d_ij = (J_iᵀ B_i)_j`` maps the null-space coordinates ``η`` of the internal
wrench ``F_int = B η`` to the joint.
"""

from __future__ import annotations

import dataclasses
import time
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .dynamics import ArmDynamics, PathDynamics, make_arm, path_dynamics
from .grasp import GraspMap, PanelWrench, grasp_map, panel_wrench
from .kinematics import JointPath, joint_path
from .path import PathSamples, grid, sample_path
from .scenario import Scenario

__all__ = ["Problem", "build_problem"]


@dataclass(frozen=True)
class Problem:
    """The load-distribution-independent data of a scenario on its grid.

    Shapes: ``N`` grid points, ``n`` robots, 3 joints each, ``k = 3n − 3`` internal
    wrench coordinates.

    Attributes
    ----------
    a, b, c, r
        Torque coefficients with ``η = 0``, (N, n, 3).
    d
        Internal-wrench map, (N, n, 3, k).
    limits
        Torque limits, (n, 3) [N·m].
    """

    scenario: Scenario
    s: np.ndarray
    path: PathSamples
    joints: tuple[JointPath, ...]
    dynamics: tuple[PathDynamics, ...]
    arms: tuple[ArmDynamics, ...]
    grasp: GraspMap
    wrench: PanelWrench
    a: np.ndarray
    b: np.ndarray
    c: np.ndarray
    r: np.ndarray
    d: np.ndarray
    limits: np.ndarray
    timings: dict[str, float] = field(default_factory=dict)
    #: per grid point, a factor ≤ 1 on every limit the planning rows use (refinement by
    #: tightening); ``None`` = the true limits
    row_scale: np.ndarray | None = None

    @property
    def N(self) -> int:
        return int(self.s.shape[0])

    @property
    def delta(self) -> np.ndarray:
        """Grid spacings ``Δ_k = s_{k+1} − s_k``, (N − 1,) [-]."""
        return np.diff(self.s)

    @property
    def has_friction(self) -> bool:
        return bool(np.any(self.r != 0.0))

    def take(self, idx: np.ndarray) -> Problem:
        """The same problem at a subset of its grid points ``idx`` (every array sliced)."""
        N = self.N

        def cut(obj: Any) -> Any:
            if isinstance(obj, np.ndarray):
                return obj[idx] if obj.ndim and obj.shape[0] == N else obj
            if dataclasses.is_dataclass(obj) and not isinstance(obj, type):
                return dataclasses.replace(
                    obj, **{f.name: cut(getattr(obj, f.name)) for f in dataclasses.fields(obj)}
                )
            if isinstance(obj, tuple):
                return tuple(cut(o) for o in obj)
            return obj

        return dataclasses.replace(
            self,
            row_scale=None if self.row_scale is None else self.row_scale[idx],
            **{
                f.name: cut(getattr(self, f.name))
                for f in dataclasses.fields(self)
                if f.name not in ("scenario", "arms", "limits", "timings", "row_scale")
            },
        )


def build_problem(
    sc: Scenario, s: np.ndarray | None = None, arms: tuple[ArmDynamics, ...] | None = None
) -> Problem:
    """Kinematics (eqs. 1–12), dynamics (13–14) and grasp map (15–20) on the grid.

    ``s`` is the grid, strictly increasing from 0 to 1 (default: the scenario's
    uniform grid of ``grid_points``). A refined plan passes its non-uniform grid; the
    continuous-time check passes points between grid points. ``arms`` reuses the
    Pinocchio models of a problem of the same scenario (building them costs about 4 ms).

    Raises
    ------
    UnreachablePoseError, SingularPoseError
        If a grasp pose cannot be realised.
    """
    timings: dict[str, float] = {}
    t0 = time.perf_counter()
    s = grid(sc.grid_points) if s is None else np.asarray(s, dtype=float)
    ps = sample_path(sc.path, s)
    joints = tuple(joint_path(rob, ps) for rob in sc.robots)
    t1 = time.perf_counter()
    timings["kinematics"] = t1 - t0

    if arms is None:
        arms = tuple(make_arm(rob, sc.gravity) for rob in sc.robots)
    dyn = tuple(path_dynamics(arm, jp) for arm, jp in zip(arms, joints, strict=True))
    gm = grasp_map(sc, ps)
    fw = panel_wrench(sc, ps)
    n = len(sc.robots)
    N = s.shape[0]
    k = gm.B.shape[2]
    a = np.empty((N, n, 3))
    b = np.empty((N, n, 3))
    c = np.empty((N, n, 3))
    r = np.empty((N, n, 3))
    d = np.empty((N, n, 3, k))
    for i, (jp, dy) in enumerate(zip(joints, dyn, strict=True)):
        JT = np.swapaxes(jp.J, 1, 2)  # (N, 3, 3)
        JTW = JT @ gm.Wpinv[:, 3 * i : 3 * i + 3, :]  # (N, 3, 3): J_iᵀ W⁺_i
        a[:, i] = dy.M + np.einsum("njk,nk->nj", JTW, fw.A0)
        b[:, i] = dy.Q + np.einsum("njk,nk->nj", JTW, fw.B0)
        c[:, i] = dy.G + np.einsum("njk,nk->nj", JTW, fw.C0)
        r[:, i] = dy.R
        d[:, i] = JT @ gm.B[:, 3 * i : 3 * i + 3, :]
    timings["dynamics"] = time.perf_counter() - t1
    limits = np.array([rob.torque_limits for rob in sc.robots], dtype=float)
    return Problem(
        scenario=sc,
        s=s,
        path=ps,
        joints=joints,
        dynamics=dyn,
        arms=arms,
        grasp=gm,
        wrench=fw,
        a=a,
        b=b,
        c=c,
        r=r,
        d=d,
        limits=limits,
        timings=timings,
    )
