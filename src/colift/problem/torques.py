"""Joint torques and grasp wrenches along a profile, from the rows of eq. (21)."""

from __future__ import annotations

import numpy as np

from .problem import Problem

__all__ = [
    "recompute_torques",
]


def recompute_torques(
    pb: Problem, u: np.ndarray, x: np.ndarray, eta: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Joint torques at the grid points from eq. (21), and the grasp wrenches.

    ``τ = a s̈ + b ṡ² + c + r ṡ + d η`` (the rows the planner used), ``F = W⁺F₀ + Bη``.
    The continuous-time check evaluates the torques between the nodes by fresh inverse
    dynamics instead (:func:`colift.planning.continuous.motion_at`), so a mistake in these
    coefficients cannot hide there. Returns ``(torques (N, nq) flat over joints
    (``pb.index``), F (N, w·n))``.
    """
    sd = np.sqrt(np.maximum(x, 0.0))
    F0 = pb.wrench.at(u, x)
    F = np.einsum("nij,nj->ni", pb.grasp.Wpinv, F0) + np.einsum("nij,nj->ni", pb.grasp.B, eta)
    tau = pb.a * u[:, None] + pb.b * x[:, None] + pb.c + pb.r * sd[:, None]
    tau += np.einsum("njk,nk->nj", pb.d, eta)
    return tau, F
