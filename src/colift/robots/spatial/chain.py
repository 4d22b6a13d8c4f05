"""Vectorised serial-chain kinematics for seeded IK (design.md §8).

Where every joint is revolute about a frame axis (:func:`_chain`), the forward
kinematics, the world-aligned Jacobian, ``q′`` and ``q″`` of many seeds at once
(numpy, or the compiled kernels of :mod:`colift.native`): the seeds that already meet
the IK's tolerance skip the Pinocchio loop (:func:`_seeded_batch`). The seeds
themselves come from a joint path solved on a nearby grid (:func:`hermite_seeds`).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from functools import cached_property
from typing import Any, cast

import numpy as np
import pinocchio as pin

from ... import native
from ...core.path import PoseSamples
from ...core.pose import cross_rows
from ...native import f64
from .robot import SpatialArm
from .singular import _TOL2, SINGULAR_TOL, _gram_shift

#: per model (by id; the model is kept with it): the tool frame's kinematic chain
_CHAINS: dict[int, tuple[pin.Model, Any]] = {}

#: the first-order residual test of :func:`_seeded_batch`: its bound and the least trace
_SEED_TOL2 = _TOL2 * (1.0 - 1e-3) ** 2


#: Pinocchio's 1-DoF revolute joints about a frame axis, and that axis (x, y, z)
_REVOLUTE_AXES = {"JointModelRX": 0, "JointModelRY": 1, "JointModelRZ": 2}


@dataclass(frozen=True)
class _Chain:
    """The joints from the root to the tool frame of a model whose joints are all 1-DoF
    revolute about a frame axis, for :func:`_batch_kinematics`."""

    joints: tuple[tuple[int, int, np.ndarray, np.ndarray, int, int], ...]
    #: (joint, parent joint, placement R, placement p, axis, index in q), root first
    frame: tuple[int, np.ndarray, np.ndarray]  # (parent joint, R, p) of the tool frame
    nq: int

    @cached_property
    def table(self) -> np.ndarray:
        """The joints as the compiled kernel reads them (n, 14): R (9), p, axis, index."""
        return np.array(
            [[*R.ravel(), *p, axis, iq] for _, _, R, p, axis, iq in self.joints], dtype=float
        )

    @cached_property
    def frame_row(self) -> np.ndarray:
        """The tool frame's placement in its joint's frame (12,): R (9), p."""
        return np.concatenate([self.frame[1].ravel(), self.frame[2]]).astype(float)


def _chain(arm: SpatialArm) -> _Chain | None:
    """The tool frame's chain of ``arm``, or ``None`` if a joint is of another kind."""
    model = arm.model
    hit = _CHAINS.get(id(model))
    if hit is not None and hit[0] is model:
        return cast(_Chain | None, hit[1])
    chain: _Chain | None = None
    kinds = [model.joints[j].shortname() for j in range(1, model.njoints)]
    if model.nq == model.nv and all(k in _REVOLUTE_AXES for k in kinds):
        fr = model.frames[arm.tool_frame_id]
        parent = int(fr.parentJoint)
        path: list[int] = []
        j = parent
        while j > 0:
            path.append(j)
            j = int(model.parents[j])
        joints = tuple(
            (
                j,
                int(model.parents[j]),
                np.array(model.jointPlacements[j].rotation),
                np.array(model.jointPlacements[j].translation),
                _REVOLUTE_AXES[model.joints[j].shortname()],
                int(model.joints[j].idx_q),
            )
            for j in reversed(path)
        )
        chain = _Chain(
            joints=joints,
            frame=(parent, np.array(fr.placement.rotation), np.array(fr.placement.translation)),
            nq=int(model.nq),
        )
    if len(_CHAINS) > 64:
        _CHAINS.clear()
    _CHAINS[id(model)] = (model, chain)
    return chain


def _batch_kinematics(
    chain: _Chain, q: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray, list[tuple[int, np.ndarray, np.ndarray]]]:
    """Forward kinematics of the tool frame at every row of ``q`` (M, nq), vectorised:
    its rotation (M, 3, 3), origin (M, 3), world-aligned Jacobian at the origin
    (M, 6, nq), and per chain joint ``(index in q, axis z (M, 3), origin (M, 3))``."""
    M = q.shape[0]
    R: dict[int, np.ndarray] = {0: np.broadcast_to(np.eye(3), (M, 3, 3))}
    p: dict[int, np.ndarray] = {0: np.zeros((M, 3))}
    axes: list[tuple[int, np.ndarray, np.ndarray]] = []

    def times(Ra: np.ndarray, B: np.ndarray) -> np.ndarray:
        """``Ra @ B`` for a stack ``Ra`` (M, 3, 3) and one ``B`` (3, 3) or (3,): one
        matrix product over the stacked rows."""
        return (Ra.reshape(-1, 3) @ B).reshape((M, 3, 3) if B.ndim == 2 else (M, 3))

    for j, parent, Rp, pp, axis, iq in chain.joints:
        Rpl = times(R[parent], Rp)
        p[j] = p[parent] + times(R[parent], pp)
        # Rpl · Rot_axis(q): the axis column stays, the other two turn by q
        a, b = [(1, 2), (2, 0), (0, 1)][axis]
        c, s = np.cos(q[:, iq])[:, None], np.sin(q[:, iq])[:, None]
        Rj = Rpl.copy()
        Rj[:, :, a] = c * Rpl[:, :, a] + s * Rpl[:, :, b]
        Rj[:, :, b] = c * Rpl[:, :, b] - s * Rpl[:, :, a]
        R[j] = Rj
        axes.append((iq, Rpl[:, :, axis], p[j]))
    fj, Rf, pf = chain.frame
    R_tool = times(R[fj], Rf)
    p_tool = p[fj] + times(R[fj], pf)
    J = np.zeros((M, 6, chain.nq))
    for iq, z, pj in axes:
        J[:, :3, iq] = cross_rows(z, p_tool - pj)
        J[:, 3:, iq] = z
    return R_tool, p_tool, J, axes


def _classical_acceleration(
    axes: list[tuple[int, np.ndarray, np.ndarray]], p_tool: np.ndarray, qd: np.ndarray
) -> np.ndarray:
    """``J̇q̇`` of the tool origin, world axes, rows ``(linear, angular)`` (M, 6): its
    classical acceleration at ``(q, q̇, q̈ = 0)`` (Pinocchio's
    ``getFrameClassicalAcceleration``, ``LOCAL_WORLD_ALIGNED``), for the chain's joint
    axes and origins of :func:`_batch_kinematics` and the rates ``qd`` (M, nq)."""
    M = p_tool.shape[0]
    w = np.zeros((M, 3))  # angular velocity of the body before joint k
    zd: list[np.ndarray] = []  # ż_k = ω_{k−1} × z_k
    v_tool = np.zeros((M, 3))
    for iq, z, pj in axes:
        zd.append(cross_rows(w, z))
        w = w + z * qd[:, iq, None]
        v_tool += cross_rows(z, p_tool - pj) * qd[:, iq, None]
    acc = np.zeros((M, 6))
    w = np.zeros((M, 3))
    vk = np.zeros((M, 3))  # velocity of joint k's origin
    p_prev = np.zeros((M, 3))
    for (iq, z, pj), zdk in zip(axes, zd, strict=True):
        vk = vk + cross_rows(w, pj - p_prev)
        qk = qd[:, iq, None]
        acc[:, :3] += (cross_rows(zdk, p_tool - pj) + cross_rows(z, v_tool - vk)) * qk
        acc[:, 3:] += zdk * qk
        w = w + z * qk
        p_prev = pj
    return acc


def hermite_seeds(
    s_grid: np.ndarray, q: np.ndarray, dq: np.ndarray, ddq: np.ndarray, s: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """IK seeds at the points ``s`` (M,) from a joint path solved on ``s_grid`` (N,).

    Inside the grid: the quintic Hermite interpolant of ``q``, ``q′``, ``q″`` (N, 6) at
    the ends of the interval holding each point (error ``O(Δ⁶)``: on a grid of 1001
    points far below the IK's tolerance, so most seeds need no Newton step); outside
    it, the Taylor predictor of the end node. Returns the seeds (M, 6) and each
    point's distance to its nearest grid node (M,).
    """
    s_grid = np.asarray(s_grid, dtype=float)
    s = np.asarray(s, dtype=float)
    N = s_grid.shape[0]
    k = np.clip(np.searchsorted(s_grid, s, side="right") - 1, 0, max(N - 2, 0))
    if N < 2:
        h = (s - s_grid[0])[:, None]
        return q[0] + h * (dq[0] + 0.5 * h * ddq[0]), np.abs(h[:, 0])
    H = s_grid[k + 1] - s_grid[k]
    near = np.minimum(np.abs(s - s_grid[k]), np.abs(s_grid[k + 1] - s))
    t = (s - s_grid[k]) / H
    t2, t3 = t * t, t * t * t
    t4, t5 = t3 * t, t3 * t2
    # the six weights, three per end; (q, q′, q″) of both ends gathered at once
    w = np.empty((s.shape[0], 2, 3))
    w[:, 0, 0] = 1 - 10 * t3 + 15 * t4 - 6 * t5
    w[:, 0, 1] = (t - 6 * t3 + 8 * t4 - 3 * t5) * H
    w[:, 0, 2] = (0.5 * t2 - 1.5 * t3 + 1.5 * t4 - 0.5 * t5) * H * H
    w[:, 1, 0] = 10 * t3 - 15 * t4 + 6 * t5
    w[:, 1, 1] = (-4 * t3 + 7 * t4 - 3 * t5) * H
    w[:, 1, 2] = (0.5 * t3 - t4 + 0.5 * t5) * H * H
    Y = np.stack([q, dq, ddq], axis=1)  # (N, 3, c)
    ends = Y[np.stack([k, k + 1], axis=1)]  # (M, 2, 3, c)
    seeds = np.einsum("mej,mejc->mc", w, ends)
    out = (s < s_grid[0]) | (s > s_grid[-1])
    if np.any(out):  # beyond the grid: the Taylor predictor of the end node
        e = np.where(s < s_grid[0], 0, N - 1)[out]
        h = (s[out] - s_grid[e])[:, None]
        seeds[out] = q[e] + h * (dq[e] + 0.5 * h * ddq[e])
        near[out] = np.abs(h[:, 0])
    return seeds, near


_SEED_TRACE = 2.9


def _seeded_compiled(
    chain: _Chain, tool: PoseSamples, q: np.ndarray, singular_tol: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray, bool] | None:
    """:func:`_seeded_batch` by the compiled kernel (:mod:`colift._chain`)."""
    M = q.shape[0]
    status, J = np.empty(M), np.empty((M, 6, 6))
    dq, ddq = np.empty((M, 6)), np.empty((M, 6))
    shift = _gram_shift(singular_tol) if np.isfinite(singular_tol) else np.inf
    _, clear = native.chain_kernels().seeded(
        M,
        len(chain.joints),
        chain.table,
        chain.frame_row,
        q,
        f64(tool.R),
        f64(tool.p),
        f64(tool.twist1),
        f64(tool.twist2),
        _SEED_TOL2,
        _SEED_TRACE,
        shift,
        status,
        J,
        dq,
        ddq,
    )
    if np.any(status == 2.0):
        return None
    ok = status == 1.0
    if ok.all():
        return ok, q, dq, ddq, J, bool(clear)
    return ok, q[ok], dq[ok], ddq[ok], J[ok], bool(clear)


def _seeded_batch(
    arm: SpatialArm,
    chain: _Chain,
    tool: PoseSamples,
    seeds: np.ndarray,
    backend: native.Backend | None = None,
    singular_tol: float = SINGULAR_TOL,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray, bool] | None:
    """The seeds that already solve the IK, checked all at once (:func:`_batch_kinematics`,
    or compiled, :mod:`colift._chain`): ``(converged mask, q, q′, q″, J, clear)`` for the
    converged points, ``None`` if ``J`` is exactly singular at one of them (the loop
    reports it). ``clear``: the compiled kernel found every seed's ``J`` clear of
    ``singular_tol`` by :func:`_check_singular`'s Cholesky test (``False``: not known).

    The residual is ``‖(Rᵀ(p_t − p), vee(RᵀR_t))‖``, the first-order form of
    ``‖log₆(T⁻¹T_t)‖``: their ratio differs from 1 by about the rotation angle, so a
    residual below ``(1 − 1e-3) IK_TOL`` is a converged point by the loop's test too,
    where the error's rotation angle is below 0.32 rad (``trace(RᵀR_t) > 2.9``: near π
    the skew part is small for a large angle).
    """
    q = np.array(seeds, dtype=float, order="C")  # a copy: returned as the joint path's q
    compiled = native.backend(backend, "_seeded_batch", "chain") == "c"
    if compiled and chain.nq == 6 and 1 <= len(chain.joints) <= 6 and q.shape[0]:
        return _seeded_compiled(chain, tool, q, singular_tol)
    R, p, J, axes = _batch_kinematics(chain, q)
    # RᵀR_t by its trace and skew part only: (RᵀR_t)_ij = col_i(R)·col_j(R_t)
    Rd = tool.R

    def col_dot(i: int, j: int) -> np.ndarray:
        return np.einsum("mk,mk->m", R[:, :, i], Rd[:, :, j])

    trace = np.einsum("mij,mij->m", R, Rd)
    w = 0.5 * np.stack(
        [
            col_dot(2, 1) - col_dot(1, 2),
            col_dot(0, 2) - col_dot(2, 0),
            col_dot(1, 0) - col_dot(0, 1),
        ],
        axis=1,
    )
    prel = np.einsum("mji,mj->mi", R, tool.p - p)
    res2 = np.einsum("mi,mi->m", prel, prel) + np.einsum("mi,mi->m", w, w)
    ok = (res2 < _SEED_TOL2) & (trace > _SEED_TRACE)
    if not ok.any():
        return ok, q[:0], q[:0], q[:0], J[:0], False
    dX, ddX = tool.twist1, tool.twist2
    if not ok.all():
        q, J, p, dX, ddX = q[ok], J[ok], p[ok], dX[ok], ddX[ok]
        axes = [(iq, z[ok], pj[ok]) for iq, z, pj in axes]
    try:
        dq = np.linalg.solve(J, dX[..., None])[..., 0]
        acc = _classical_acceleration(axes, p, dq)
        ddq = np.linalg.solve(J, (ddX - acc)[..., None])[..., 0]
    except np.linalg.LinAlgError:
        return None
    return ok, q, dq, ddq, J, False


def _spread(a: np.ndarray, ok: np.ndarray) -> np.ndarray:
    """The rows ``a`` of the points ``ok`` (M,) placed in an array of M rows."""
    out = np.empty((ok.shape[0],) + a.shape[1:])
    out[ok] = a
    return out


def _take(tool: PoseSamples, idx: np.ndarray) -> PoseSamples:
    """``tool`` at the points ``idx``."""
    return dataclasses.replace(
        tool, **{f.name: getattr(tool, f.name)[idx] for f in dataclasses.fields(tool)}
    )
