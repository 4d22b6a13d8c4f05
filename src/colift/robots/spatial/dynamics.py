"""Path-parametric dynamics of a spatial arm by Pinocchio's RNEA (design.md §3, §8).

``τ = M(s) s̈ + Q(s) ṡ² + R(s) ṡ + G(s)`` with, exactly as the planar
:func:`colift.core.dynamics.path_dynamics`:

- ``M = D(q) q′ = ID(q, 0, q′) − G``,
- ``Q = ID(q, q′, q″) − G``  (``= D q″ + C(q, q′) q′``),
- ``G = ID(q, 0, 0)``,
- ``R = R_visc q′``.

Gravity is the model's, ``(0, 0, −g)`` in world (:func:`colift.robots.spatial.robot.load_arm`).
"""

from __future__ import annotations

import time

import numpy as np
import pinocchio as pin

from ...core.dynamics import ArmDynamics, PathDynamics, path_dynamics
from .ik import JointPath3D
from .robot import SpatialArm

__all__ = [
    "PathDynamics",
    "inverse_dynamics_batch",
    "path_dynamics_spatial",
    "timed_path_dynamics",
]


def inverse_dynamics_batch(
    arm: SpatialArm, q: np.ndarray, v: np.ndarray, a: np.ndarray, pool: object | None = None
) -> np.ndarray:
    """RNEA ``ID(q, v, a)`` at every row of (N, nv) arrays, shape (N, nv) [N·m].

    Friction excluded. ``pool``: a ``pinocchio.ModelPool`` of ``arm.model`` to reuse.
    """
    qT = np.ascontiguousarray(q.T)
    vT = np.ascontiguousarray(v.T)
    aT = np.ascontiguousarray(a.T)
    tau = np.zeros_like(qT)
    pin.rneaInParallel(1, pool or pin.ModelPool(arm.model, 1), qT, vT, aT, tau)
    return tau.T.copy()


def path_dynamics_spatial(arm: SpatialArm, jp: JointPath3D) -> PathDynamics:
    """The coefficients ``M, Q, R, G`` on the grid, each (N, 6) (planar ``PathDynamics``):
    :func:`colift.core.dynamics.path_dynamics` on the arm's model."""
    pool = pin.ModelPool(arm.model, 1)
    return path_dynamics(ArmDynamics(model=arm.model, pool=pool, friction=arm.friction), jp)


def timed_path_dynamics(arm: SpatialArm, jp: JointPath3D) -> tuple[PathDynamics, float]:
    """:func:`path_dynamics_spatial` and its wall time [s]."""
    t0 = time.perf_counter()
    dy = path_dynamics_spatial(arm, jp)
    return dy, time.perf_counter() - t0
