"""Joint torques and grasp wrenches along a profile, from the rows of eq. (21)."""

from __future__ import annotations

import numpy as np

from .problem import Problem

__all__ = [
    "recompute_torques",
    "recompute_torques_many",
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
    return recompute_torques_many((pb,), u, x, eta)[0]


def recompute_torques_many(
    problems: tuple[Problem, ...] | list[Problem], u: np.ndarray, x: np.ndarray, eta: np.ndarray
) -> list[tuple[np.ndarray, np.ndarray]]:
    """:func:`recompute_torques` of each problem (a payload set's,
    :meth:`~colift.problem.Problem.payload_problems`: one grid and internal wrench), with
    what no payload changes (``ṡ``, ``Bη``, ``dη``) formed once where the problems share
    their grasp map and ``d``."""
    first = problems[0]
    sd = np.sqrt(np.maximum(x, 0.0))
    B_eta = np.einsum("nij,nj->ni", first.grasp.B, eta)
    d_eta = np.einsum("njk,nk->nj", first.d, eta)
    out = []
    for pb in problems:
        if pb.grasp is not first.grasp or pb.d is not first.d:
            out.append(recompute_torques(pb, u, x, eta))
            continue
        F0 = pb.wrench.at(u, x)
        F = np.einsum("nij,nj->ni", pb.grasp.Wpinv, F0) + B_eta
        tau = pb.a * u[:, None] + pb.b * x[:, None] + pb.c + pb.r * sd[:, None]
        tau += d_eta
        out.append((tau, F))
    return out
