"""Path-parametric arm dynamics through Pinocchio, for any robot kind (eqs. 13–14).

``τ = M(s) s̈ + Q(s) ṡ² + R(s) ṡ + G(s)`` with (design.md §3)

- ``M = D(q) q′ = ID(q, 0, q′) − G``,
- ``Q = ID(q, q′, q″) − G``  (``= D q″ + C(q, q′) q′``),
- ``G = ID(q, 0, 0)``,
- ``R = R_visc q′``.

No Lagrangian is written by hand: every term comes from Pinocchio's RNEA,
evaluated over the whole grid in one batched call.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

import numpy as np
import pinocchio as pin

__all__ = [
    "ArmDynamics",
    "PathDynamics",
    "inverse_dynamics",
    "path_dynamics",
]


@dataclass(frozen=True)
class PathDynamics:
    """Coefficients of eq. (14) on the grid, each of shape (N, 3) [N·m, N·m·s, N·m·s²]."""

    M: np.ndarray
    Q: np.ndarray
    R: np.ndarray
    G: np.ndarray


@dataclass(frozen=True)
class ArmDynamics:
    """A Pinocchio model of one arm and a pool for batched RNEA."""

    model: pin.Model
    pool: object
    friction: np.ndarray


def inverse_dynamics(arm: ArmDynamics, q: np.ndarray, v: np.ndarray, a: np.ndarray) -> np.ndarray:
    """RNEA ``ID(q, v, a)`` at every row, shape (N, nv) [N·m]. Friction excluded."""
    qT = np.ascontiguousarray(q.T)
    vT = np.ascontiguousarray(v.T)
    aT = np.ascontiguousarray(a.T)
    tau = np.zeros_like(qT)
    pin.rneaInParallel(1, arm.pool, qT, vT, aT, tau)
    return tau.T.copy()


class JointSamples(Protocol):
    """A joint path on a grid: ``q``, ``q′``, ``q″`` (N, n), of any robot kind."""

    @property
    def q(self) -> np.ndarray: ...
    @property
    def dq(self) -> np.ndarray: ...
    @property
    def ddq(self) -> np.ndarray: ...


def path_dynamics(arm: ArmDynamics, jp: JointSamples) -> PathDynamics:
    """The coefficients ``M, Q, R, G`` of eq. (14) over the whole grid: the three RNEA
    evaluations at every point in one batched call (each point's torques are the same
    as from three calls; the call's overhead is paid once)."""
    N = jp.q.shape[0]
    qT = np.ascontiguousarray(np.concatenate([jp.q.T] * 3, axis=1))
    vT = np.zeros_like(qT)
    aT = np.zeros_like(qT)
    vT[:, 2 * N :] = jp.dq.T
    aT[:, N : 2 * N] = jp.dq.T
    aT[:, 2 * N :] = jp.ddq.T
    tau = np.zeros_like(qT)
    pin.rneaInParallel(1, arm.pool, qT, vT, aT, tau)
    G = tau[:, :N].T.copy()
    M = tau[:, N : 2 * N].T - G
    Q = tau[:, 2 * N :].T - G
    R = arm.friction[None, :] * jp.dq
    return PathDynamics(M=M, Q=Q, R=R, G=G)
