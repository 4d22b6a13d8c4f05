"""The joint-jerk and torque-rate rows of a problem (issue 20), as
:class:`~colift.topp.smooth_lp.RateFamily`, and ``q‴ = d³q/ds³`` from the kind.

- joint jerk ``q⃛ = ṡ (q′ u′ + 3 q″ u + q‴ x)`` (``x = ṡ²``, ``u = s̈``);
- torque rate ``τ̇ = ṡ dτ/ds`` with ``τ = A u + Bx x + C + D η`` (eq. 21):
  ``dτ/ds = A u′ + (A′ + 2Bx) u + Bx′ x + C′ + D′ η + D η′`` (``x′ = 2u``).

``q‴`` is the central difference of the kind's exact ``q″`` (``RobotKind.sample``) at
``s ± h``, one-sided at the ends of the path; ``A′, Bx′, C′, D′`` are second-order
differences of the grid's coefficients (``numpy.gradient``): the planner's rows, not
the check's (:mod:`colift.planning.continuous_smooth` differentiates the motion itself).
"""

from __future__ import annotations

import numpy as np

from ..topp.smooth_lp import RateFamily
from .points import build_points
from .problem import Problem

__all__ = ["FD_STEP", "jerk_family", "smooth_limits", "third_derivative", "torque_rate_family"]

#: the step of the central difference of ``q″`` in ``s`` (measured, /tmp-free script in
#: docs/methods.md: on `paper` its error against a five-point difference at h = 1e-3 is
#: 4.7e-7 of max |q‴|; on `ur5-pair` h = 1e-4 and 1e-5 agree to 5e-5 of max |q‴|, the
#: largest difference at the spline's knot s = 0.5, where q‴ itself steps)
FD_STEP = 1e-4


def smooth_limits(pb: Problem) -> tuple[np.ndarray, np.ndarray]:
    """Joint jerk [rad/s³] and torque-rate [N·m/s] limits, flat over every robot's joints,
    (nq,) each; ``inf`` where a joint (or a robot) has none."""
    jerk: list[float] = []
    rate: list[float] = []
    for rob, n in zip(pb.scenario.robots, pb.index.dofs, strict=True):
        jerk.extend(getattr(rob, "jerk_limits", None) or (np.inf,) * n)
        rate.extend(getattr(rob, "torque_rate_limits", None) or (np.inf,) * n)
    return np.asarray(jerk, dtype=float), np.asarray(rate, dtype=float)


def _stencil(s: np.ndarray, h: float) -> tuple[np.ndarray, np.ndarray]:
    """Offsets (M, 3) of a three-point difference at ``s`` inside ``[0, 1]`` and the
    weights (M, 3) of the first derivative at the point."""
    off = np.tile(np.array([-h, 0.0, h]), (s.shape[0], 1))
    off[s - h < 0.0] = [0.0, h, 2 * h]
    off[s + h > 1.0] = [-2 * h, -h, 0.0]
    a, b, c = off[:, 0], off[:, 1], off[:, 2]
    w = np.stack(
        [
            -(b + c) / ((a - b) * (a - c)),
            -(a + c) / ((b - a) * (b - c)),
            -(a + b) / ((c - a) * (c - b)),
        ],
        axis=1,
    )
    return off, w


def third_derivative(pb: Problem, s: np.ndarray, h: float = FD_STEP) -> np.ndarray:
    """``q‴`` of every joint at the path points ``s`` (M,), (M, nq)."""
    s = np.asarray(s, dtype=float)
    off, w = _stencil(s, h)
    pts = build_points(pb, (s[:, None] + off).ravel())
    ddq = np.concatenate([jp.ddq for jp in pts.joints], axis=1).reshape(s.shape[0], 3, -1)
    return np.einsum("ms,msj->mj", w, ddq)


def jerk_family(pb: Problem, scale: np.ndarray | None = None) -> RateFamily | None:
    """The joint-jerk rows at the grid nodes (``None``: no joint has a jerk limit);
    ``scale`` (N,) tightens the limits per node."""
    jerk, _ = smooth_limits(pb)
    cols = np.flatnonzero(np.isfinite(jerk))
    if not cols.size:
        return None
    dq = np.concatenate([jp.dq for jp in pb.joints], axis=1)[:, cols]
    ddq = np.concatenate([jp.ddq for jp in pb.joints], axis=1)[:, cols]
    dddq = third_derivative(pb, pb.s)[:, cols]
    sc = np.ones(pb.N) if scale is None else scale
    lim = jerk[None, cols] * sc[:, None]
    labels = tuple(f"{pb.index.labels[c]}.jerk" for c in cols)
    return RateFamily(dq, 3.0 * ddq, dddq, np.zeros_like(dq), lim, labels)


def torque_rate_family(
    pb: Problem, eta: np.ndarray | None, scale: np.ndarray | None = None
) -> RateFamily | None:
    """The torque-rate rows at the grid nodes with ``η`` fixed (``eta`` (N, k)) or free
    (``None``: ``E = D′``, ``F = D``); ``None`` without a torque-rate limit."""
    _, rate = smooth_limits(pb)
    cols = np.flatnonzero(np.isfinite(rate))
    if not cols.size:
        return None
    s = pb.s
    A, Bx, C, D = pb.a[:, cols], pb.b[:, cols], pb.c[:, cols], pb.d[:, cols]
    grad = lambda v: np.gradient(v, s, axis=0, edge_order=2)  # noqa: E731
    sc = np.ones(pb.N) if scale is None else scale
    lim = rate[None, cols] * sc[:, None]
    labels = tuple(f"{pb.index.labels[c]}.torque_rate" for c in cols)
    b = grad(A) + 2.0 * Bx
    if eta is not None:
        C_eff = C + np.einsum("nmk,nk->nm", D, eta)
        return RateFamily(A, b, grad(Bx), grad(C_eff), lim, labels)
    return RateFamily(A, b, grad(Bx), grad(C), lim, labels, E=grad(D), F=D)
