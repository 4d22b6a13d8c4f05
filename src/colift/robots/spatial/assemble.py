"""Joint-torque coefficients of a spatial scenario, exactly as the planar
:func:`colift.problem.build_problem` assembles them (eq. 21):

``τ_ij = a_ij s̈ + b_ij ṡ² + c_ij + r_ij ṡ + d_ijᵀ η``

with ``a = M + J_iᵀW⁺_i A₀``, ``b = Q + J_iᵀW⁺_i B₀``, ``c = G + J_iᵀW⁺_i C₀``, ``r = R``
and ``d = J_iᵀ B_i``; ``W⁺_i`` and ``B_i`` are robot *i*'s 6 rows of ``W⁺`` and ``B``.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from ...core.dynamics import PathDynamics
from ...core.wrench import GraspMap, PanelWrench
from .dynamics import path_dynamics_spatial
from .grasp import grasp_map_spatial, grasp_offsets
from .ik import JointPath3D, joint_path_spatial
from .panel import panel_wrench_spatial
from .path import PathSamples3D, attached, sample_spatial_path
from .robot import SpatialArm, load_arm
from .scenario import SpatialScenario

__all__ = ["SpatialProblemData", "TorqueCoefficients", "build_spatial", "torque_coefficients"]


@dataclass(frozen=True)
class TorqueCoefficients:
    """One robot's ``a, b, c, r`` (N, 6) and ``d`` (N, 6, k), ``k = 6(n − 1)``."""

    a: np.ndarray
    b: np.ndarray
    c: np.ndarray
    r: np.ndarray
    d: np.ndarray


def torque_coefficients(
    jp: JointPath3D, dy: PathDynamics, gm: GraspMap, fw: PanelWrench, i: int
) -> TorqueCoefficients:
    """Robot ``i``'s torque coefficients with the pseudo-inverse share ``J_iᵀW⁺_i F₀``."""
    JT = np.swapaxes(jp.J, 1, 2)  # (N, 6, 6)
    JTW = JT @ gm.Wpinv[:, 6 * i : 6 * i + 6, :]  # (N, 6, 6)
    return TorqueCoefficients(
        a=dy.M + np.einsum("njk,nk->nj", JTW, fw.A0),
        b=dy.Q + np.einsum("njk,nk->nj", JTW, fw.B0),
        c=dy.G + np.einsum("njk,nk->nj", JTW, fw.C0),
        r=dy.R,
        d=JT @ gm.B[:, 6 * i : 6 * i + 6, :],
    )


@dataclass(frozen=True)
class SpatialProblemData:
    """The load-distribution-independent arrays of a spatial scenario.

    Shapes: ``N`` grid points, ``n`` robots, 6 joints each, ``k = 6(n − 1)``.

    Attributes
    ----------
    a, b, c, r
        Torque coefficients with ``η = 0``, (N, n, 6).
    d
        Internal-wrench map, (N, n, 6, k).
    dq, ddq
        ``q′``, ``q″`` per robot, (N, n, 6) (velocity and acceleration rows).
    torque_limits, velocity_limits
        (n, 6) [N·m], [rad/s]; ``acceleration_limits`` (n, 6) or ``None``.
    timings
        ``"ik.<robot>"``, ``"dynamics.<robot>"``, ``"grasp"`` [s].
    """

    s: np.ndarray
    path: PathSamples3D
    arms: tuple[SpatialArm, ...]
    joints: tuple[JointPath3D, ...]
    dynamics: tuple[PathDynamics, ...]
    grasp: GraspMap
    wrench: PanelWrench
    a: np.ndarray
    b: np.ndarray
    c: np.ndarray
    r: np.ndarray
    d: np.ndarray
    dq: np.ndarray
    ddq: np.ndarray
    torque_limits: np.ndarray
    velocity_limits: np.ndarray
    acceleration_limits: np.ndarray | None
    timings: dict[str, float] = field(default_factory=dict)


def build_spatial(sc: SpatialScenario, s: np.ndarray | None = None) -> SpatialProblemData:
    """Load the arms, run IK, RNEA, the panel wrench and the grasp map on the grid."""
    timings: dict[str, float] = {}
    s = np.linspace(0.0, 1.0, sc.grid_points) if s is None else np.asarray(s, dtype=float)
    ps = sample_spatial_path(sc.path, s)
    arms = tuple(load_arm(spec, sc.gravity) for spec in sc.robots)
    joints = []
    dyn = []
    for arm in arms:
        t0 = time.perf_counter()
        g = arm.spec.grasp
        joints.append(joint_path_spatial(arm, attached(ps, g.translation, g.rotation)))
        t1 = time.perf_counter()
        dyn.append(path_dynamics_spatial(arm, joints[-1]))
        timings[f"ik.{arm.name}"] = t1 - t0
        timings[f"dynamics.{arm.name}"] = time.perf_counter() - t1
    t0 = time.perf_counter()
    r = grasp_offsets(ps, sc.panel.com, [spec.grasp_xyz for spec in sc.robots])
    gm = grasp_map_spatial(r)
    fw = panel_wrench_spatial(sc.panel, ps, sc.gravity)
    coef = [
        torque_coefficients(jp, dy, gm, fw, i)
        for i, (jp, dy) in enumerate(zip(joints, dyn, strict=True))
    ]
    timings["grasp"] = time.perf_counter() - t0
    stack = lambda key: np.stack([getattr(c, key) for c in coef], axis=1)  # noqa: E731
    acc = [a.acceleration_limits for a in arms]
    return SpatialProblemData(
        s=s,
        path=ps,
        arms=arms,
        joints=tuple(joints),
        dynamics=tuple(dyn),
        grasp=gm,
        wrench=fw,
        a=stack("a"),
        b=stack("b"),
        c=stack("c"),
        r=stack("r"),
        d=stack("d"),
        dq=np.stack([jp.dq for jp in joints], axis=1),
        ddq=np.stack([jp.ddq for jp in joints], axis=1),
        torque_limits=np.stack([a.torque_limits for a in arms]),
        velocity_limits=np.stack([a.velocity_limits for a in arms]),
        acceleration_limits=None if any(x is None for x in acc) else np.stack(acc),  # type: ignore[arg-type]
        timings=timings,
    )
