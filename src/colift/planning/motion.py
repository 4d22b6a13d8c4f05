"""The planned motion at points off the grid (:mod:`colift.planning.continuous` checks
every row there): inside intervals by inverse dynamics of the actual motion, and at each
interval's right end with the interval's own ``s̈``.

What no payload changes (the arms' own motion and torques, the internal wrench's share)
is computed once per point set and motion where a ``memo`` is given: the check of a
payload set evaluates the same motion for every payload.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from ..core.dynamics import inverse_dynamics
from ..problem.points import Points
from ..problem.problem import Problem

__all__ = ["MotionSamples", "ends_motion", "motion_at", "node_rates"]


@dataclass(frozen=True)
class MotionSamples:
    """The planned motion at arbitrary path points (shapes: M points, n robots).

    ``s``, ``sdot``, ``sddot`` (M,); ``q``, ``qd``, ``qdd``, ``torques`` (n, M, 3)
    (robot-major, equal joint counts);
    ``wrenches``, ``internal`` (n, M, 3) in world axes [N, N·m].
    """

    s: np.ndarray
    sdot: np.ndarray
    sddot: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray
    torques: np.ndarray
    wrenches: np.ndarray
    internal: np.ndarray


def motion_at(
    pts: Points,
    k_q: np.ndarray,
    f_q: np.ndarray,
    s: np.ndarray,
    u: np.ndarray,
    x: np.ndarray,
    F_int_lo: np.ndarray,
    F_int_hi: np.ndarray,
    arm_memo: dict[Any, Any] | None = None,
    state: tuple[np.ndarray, np.ndarray] | None = None,
) -> MotionSamples:
    """The motion at the points ``pts`` (:class:`~colift.problem.Points`), inside intervals.

    The torques come from inverse dynamics of the actual motion there,
    ``τ_i = ID_i(q, q′ṡ, q′s̈ + q″ṡ²) + R_visc q̇ + J_iᵀF_i`` with
    ``F = W⁺F₀(s̈, ṡ²) + F_int``: no coefficient of eq. (21) is used, so the check does
    not inherit a mistake in them.

    Parameters
    ----------
    pts
        Kinematics, ``W``, ``W⁺`` and panel wrench at the query points, (M,).
    k_q, f_q
        Interval index and fraction of each query point, (M,).
    s, u, x
        The plan's grid (N,), ``s̈`` per interval (N − 1,) and ``ṡ²`` at the nodes (N,).
    F_int_lo, F_int_hi
        Internal wrench at the left end of each interval (the node's) and at its right
        end for the interval's ``s̈``, stacked ``(N − 1, 3n)`` [N, N·m].
    arm_memo
        What no payload changes (``s̈``, ``ṡ²``, ``ṡ`` there and :func:`_arm_part`: the
        arms' own torques ``ID + R_visc q̇`` per robot, the projected internal wrench,
        ``q``, ``q̇``, ``q̈``), kept across calls for the same points and motion: the
        check of several payloads computes them once.
    state
        ``(s̈, ṡ²)`` (M,) each of a smooth plan (:mod:`colift.topp.smooth`), not ``u``, ``x``.
    """
    key = (id(pts.joints), pts.s.tobytes())
    got = None if arm_memo is None else arm_memo.get(key)
    if got is None:
        uq = u[k_q] if state is None else state[0]
        xq = x[k_q] + 2.0 * uq * (pts.s - s[k_q]) if state is None else state[1]
        xq = np.maximum(xq, 0.0)
        sd = np.sqrt(xq)
        part = _arm_part(pts, k_q, f_q, uq, xq, sd, F_int_lo, F_int_hi)
        got = (uq, xq, sd, part, pts.index.wrench_robot_major(part[1]))
        if arm_memo is not None:
            arm_memo[key] = got
    uq, xq, sd, (own, F_int, q, qd, qdd, moving), internal = got
    F = pts.grasp.pinv_times(pts.wrench.at(uq, xq))
    if moving:
        F = F + F_int
    ix = pts.index
    tau = np.empty((pts.s.shape[0], ix.nq))
    for i, jp in enumerate(pts.joints):
        tau[:, ix.joints(i)] = own[i] + np.einsum("mji,mj->mi", jp.J, F[:, ix.wrench(i)])
    return MotionSamples(
        s=pts.s,
        sdot=sd,
        sddot=uq,
        q=q,
        qd=qd,
        qdd=qdd,
        torques=ix.robot_major(tau),
        wrenches=ix.wrench_robot_major(F),
        internal=internal,
    )


def _arm_part(
    pts: Points, k_q: np.ndarray, f_q: np.ndarray, uq: np.ndarray, xq: np.ndarray,
    sd: np.ndarray, F_int_lo: np.ndarray, F_int_hi: np.ndarray,
) -> tuple[list[np.ndarray], np.ndarray, np.ndarray, np.ndarray, np.ndarray, bool]:
    """What :func:`motion_at` computes that no payload changes: the arms' own torques
    ``ID + R_visc q̇`` per robot, the internal wrench (projected onto null(W)), ``q``,
    ``q̇``, ``q̈`` (n, M, ·), and whether there is an internal wrench at all."""
    moving = bool(F_int_lo.any() or F_int_hi.any())
    g = pts.grasp
    if moving:
        lerp = (1.0 - f_q)[:, None] * F_int_lo[k_q] + f_q[:, None] * F_int_hi[k_q]
        # the interpolated internal wrench projected onto null(W): (I − W⁺W) v = v − W⁺(Wv)
        F_int = lerp - g.pinv_times(g.times(lerp))
    else:  # no internal wrench (none)
        F_int = np.zeros((pts.s.shape[0], pts.index.nw))
    own, qd, qdd = [], [], []
    for jp, arm in zip(pts.joints, pts.arms, strict=True):
        v = jp.dq * sd[:, None]
        a = jp.dq * uq[:, None] + jp.ddq * xq[:, None]
        own.append(inverse_dynamics(arm, jp.q, v, a) + arm.friction * v)
        qd.append(v)
        qdd.append(a)
    q = np.stack([jp.q for jp in pts.joints])
    return own, F_int, q, np.stack(qd), np.stack(qdd), moving


def ends_motion(
    pb: Problem,
    u: np.ndarray,
    x: np.ndarray,
    F_int_end: np.ndarray,
    memo: dict[Any, Any] | None = None,
) -> MotionSamples:
    """The motion at every interval's right end, node ``k + 1`` with the interval's
    ``s̈ = u_k``: eq. (21) at that node (the nodes' own rows), and the internal wrench
    chosen there for ``(u_k, x_{k+1})``. ``memo``: as :func:`motion_at`'s (the same
    motion), for what no payload changes (``ṡ``, ``q``, ``q̇``, ``q̈``, the internal
    wrench's torques ``Jᵀ F_int``)."""
    ix = pb.index
    xe = x[1:]
    key = ("ends", id(pb.joints))
    part = None if memo is None else memo.get(key)
    if part is None:
        part = _ends_part(pb, u, xe, F_int_end)
        if memo is not None:
            memo[key] = part
    sd, q, qd, qdd, internal, J_F_int = part
    w = pb.wrench
    F0 = w.A0[1:] * u[:, None] + w.B0[1:] * xe[:, None] + w.C0[1:]
    F = np.einsum("mij,mj->mi", pb.grasp.Wpinv[1:], F0) + F_int_end
    tau = pb.a[1:] * u[:, None] + pb.b[1:] * xe[:, None] + pb.c[1:] + pb.r[1:] * sd[:, None]
    for i, t in enumerate(J_F_int):
        tau[:, ix.joints(i)] += t
    return MotionSamples(
        s=pb.s[1:],
        sdot=sd,
        sddot=u,
        q=q,
        qd=qd,
        qdd=qdd,
        torques=ix.robot_major(tau),
        wrenches=ix.wrench_robot_major(F),
        internal=internal,
    )


def _ends_part(
    pb: Problem, u: np.ndarray, xe: np.ndarray, F_int_end: np.ndarray
) -> tuple[np.ndarray, ...]:
    """What :func:`ends_motion` computes that no payload changes: ``ṡ`` (N − 1,), ``q``,
    ``q̇``, ``q̈`` and the internal wrench (n, N − 1, ·), and each robot's ``Jᵀ F_int``
    (none where there is no internal wrench)."""
    ix = pb.index
    sd = np.sqrt(np.maximum(xe, 0.0))
    J_F_int = [
        np.einsum("mji,mj->mi", jp.J[1:], F_int_end[:, ix.wrench(i)])
        for i, jp in enumerate(pb.joints if F_int_end.any() else ())
    ]
    return (
        sd,
        np.stack([jp.q[1:] for jp in pb.joints]),
        np.stack([jp.dq[1:] * sd[:, None] for jp in pb.joints]),
        np.stack([jp.dq[1:] * u[:, None] + jp.ddq[1:] * xe[:, None] for jp in pb.joints]),
        ix.wrench_robot_major(F_int_end),
        J_F_int,
    )


def node_rates(
    pb: Problem,
    u: np.ndarray,
    x: np.ndarray,
    F_int: np.ndarray,
    memo: dict[Any, Any] | None = None,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``q̇``, ``q̈`` and the internal wrench at the nodes (n, N, ·; the last node with
    the last interval's ``s̈``), of ``s̈`` ``u`` (N − 1,), ``ṡ²`` ``x`` (N,) and
    ``F_int`` (N, w·n); ``memo`` as :func:`motion_at`'s (no payload changes them)."""
    key = ("nodes", id(pb.joints))
    got = None if memo is None else memo.get(key)
    if got is None:
        u_nodes = np.append(u, u[-1])  # the last node: the last interval's s̈
        sd = np.sqrt(np.maximum(x, 0.0))
        qd = np.stack([jp.dq * sd[:, None] for jp in pb.joints])
        qdd = np.stack([jp.dq * u_nodes[:, None] + jp.ddq * x[:, None] for jp in pb.joints])
        got = (qd, qdd, pb.index.wrench_robot_major(F_int))
        if memo is not None:
            memo[key] = got
    return got
