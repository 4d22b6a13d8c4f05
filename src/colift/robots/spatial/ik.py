"""Numeric inverse kinematics along the path, and ``q′``, ``q″`` (design.md §8).

For each robot the tool frame must follow ``T_tool(s) = T_o(s) G``. At ``s = 0`` the
IK starts from ``q_init`` (damped least squares on the SE(3) error
``log₆(T(q)⁻¹ T_tool)``, Newton steps once the error is small); at every further grid
point it starts from the predictor ``q + q′Δs + ½q″Δs²`` of the previous point, which
leaves one Newton step. Converged means ``‖log₆‖ < IK_TOL``. Joint angles are never
wrapped.

Then, with ``J`` the tool frame's Jacobian in world-aligned axes at the tool origin
(rows ``(v, ω)``): ``q′ = J⁻¹X′`` and ``q″ = J⁻¹(X″ − J̇q′)``, where ``J̇q′`` is the
classical acceleration of the tool origin at ``(q, q̇ = q′, q̈ = 0)``.
"""

from __future__ import annotations

import dataclasses
import numbers
import time
from dataclasses import dataclass
from functools import cached_property
from typing import Any, cast

import numpy as np
import pinocchio as pin
from scipy.linalg import lapack

from ... import native
from ...errors import JointLimitError, SingularPoseError, UnreachablePoseError
from ...native import f64
from .path import PathSamples3D
from .pose import cross_rows
from .robot import SpatialArm

__all__ = [
    "IK_TOL",
    "SINGULAR_TOL",
    "JointPath3D",
    "check_joint_limits",
    "hermite_seeds",
    "joint_path_spatial",
    "solve_ik",
]

#: Convergence of the IK: ``‖log₆(T(q)⁻¹ T_des)‖`` below this [m and rad mixed].
IK_TOL = 1e-10
#: The pose is singular when the smallest singular value of the 6×6 world-aligned tool
#: Jacobian (rows m/rad and rad/rad) falls below this. For arms of about 1 m reach,
#: ``q′`` grows like ``1/σ_min``: at 1e-3 a unit ``X′`` needs ~1000 rad per unit ``s``.
SINGULAR_TOL = 1e-3
#: Damping of the least-squares steps while the error is large.
DLS_DAMPING = 1e-4
#: Largest joint step of one DLS iteration [rad].
MAX_STEP = 0.5
_NEWTON_BELOW = 1e-4  # plain Newton steps once ‖err‖ is below this
_EYE6 = np.eye(6)
_TOL2 = IK_TOL * IK_TOL
_NEWTON2 = _NEWTON_BELOW * _NEWTON_BELOW
# LAPACK directly: np.linalg.solve costs ~4 µs of Python overhead per 6×6 system here
_gesv, _getrs = lapack.dgesv, lapack.dgetrs


@dataclass(frozen=True)
class JointPath3D:
    """One robot's joint path on the grid (6 free joints).

    Attributes
    ----------
    tool
        The tool frame's target kinematics (pose, ``p′``, ``p″``, ``ω′``, ``ω″``), world.
    q, dq, ddq
        ``q``, ``q′``, ``q″``, shape (N, 6).
    J
        World-aligned tool Jacobian at the tool origin, rows ``(v, ω)``, (N, 6, 6).
    dX, ddX
        ``X′ = (p′, ω′)`` and ``X″ = (p″, ω″)`` of the tool origin, (N, 6).
    iterations
        IK iterations per grid point, (N,).
    seconds
        Wall time of the IK loop (including ``q′``, ``q″``) [s].
    """

    tool: PathSamples3D
    q: np.ndarray
    dq: np.ndarray
    ddq: np.ndarray
    J: np.ndarray
    dX: np.ndarray
    ddX: np.ndarray
    iterations: np.ndarray
    seconds: float

    @cached_property
    def sigma_min(self) -> np.ndarray:
        """Smallest singular value of ``J``, (N,) (computed when first asked for)."""
        return _sigma_min(self.J)


def _lwa(J_local: np.ndarray, R: np.ndarray) -> np.ndarray:
    """LOCAL → LOCAL_WORLD_ALIGNED: rotate both the linear and angular rows by ``R``."""
    out = np.empty_like(J_local)
    out[:3] = R @ J_local[:3]
    out[3:] = R @ J_local[3:]
    return out


def solve_ik(
    arm: SpatialArm,
    data: pin.Data,
    target: pin.SE3,
    q: np.ndarray,
    max_iter: int = 200,
) -> tuple[np.ndarray, int, float]:
    """IK for one pose from seed ``q`` (6,).

    Returns ``(q, iterations, residual)``; on return ``data`` holds the joint Jacobians
    and ``data.oMf[tool]`` at the returned ``q``. ``residual ≥ IK_TOL`` means it did not
    converge within ``max_iter``.
    """
    model, fid = arm.model, arm.tool_frame_id
    for it in range(max_iter + 1):
        pin.computeJointJacobians(model, data, q)  # also the joint placements
        pin.updateFramePlacement(model, data, fid)
        err = pin.log6(data.oMf[fid].actInv(target)).vector
        res2 = err.dot(err)
        if res2 < _TOL2 or it == max_iter:
            return q, it, float(np.sqrt(res2))
        res = float(np.sqrt(res2))
        J = pin.getFrameJacobian(model, data, fid, pin.LOCAL)
        if res < _NEWTON_BELOW:
            *_, dq, info = _gesv(J, err)
            if info == 0:
                q = q + dq
                continue
        dq = J.T @ _gesv(J @ J.T + DLS_DAMPING * _EYE6, err)[2]
        big = float(np.max(np.abs(dq)))
        q = q + (dq * (MAX_STEP / big) if big > MAX_STEP else dq)
    raise AssertionError("unreachable")  # pragma: no cover


def check_joint_limits(arm: SpatialArm, q: np.ndarray, s: np.ndarray) -> None:
    """Raise :class:`JointLimitError` at the first ``s`` where ``q`` (N, 6) leaves the
    URDF's position limits, naming the robot, the joint, the value and the limits."""
    out = (q < arm.q_lower) | (q > arm.q_upper)
    if np.any(out):
        k, j = (int(v) for v in np.argwhere(out)[0])
        raise JointLimitError(
            arm.name,
            float(s[k]),
            f"joint {arm.joint_names[j]} = {q[k, j]:.6g} is outside its limits "
            f"[{arm.q_lower[j]:.6g}, {arm.q_upper[j]:.6g}] (joint angles are not wrapped)",
        )


def _sigma_min(J: np.ndarray) -> np.ndarray:
    """``σ_min(J)`` (N,) from the eigenvalues of ``JᵀJ`` (cheaper than an SVD; accurate to
    ~1e-8 absolute, far below any useful singularity tolerance)."""
    return np.sqrt(np.maximum(np.linalg.eigvalsh(np.swapaxes(J, 1, 2) @ J)[:, 0], 0.0))


#: relative margin of the Cholesky test in :func:`_check_singular` over the round-off of
#: ``JᵀJ`` and of its eigenvalues
_CHOL_MARGIN = 1e-9


def _gram_shift(tol: float) -> float:
    """``t²`` of the Cholesky test of :func:`_check_singular`, ``t`` slightly above ``tol``."""
    return tol * tol * (1.0 + _CHOL_MARGIN) + _CHOL_MARGIN * 1e-12


def _check_singular(
    arm: SpatialArm, J: np.ndarray, s: np.ndarray, tol: float, backend: native.Backend | None = None
) -> None:
    """Raise at the first ``σ_min(J) < tol`` (:func:`_sigma_min`), ``J`` (N, 6, 6).

    First a Cholesky factorisation of every ``JᵀJ − t²I`` with ``t`` slightly above
    ``tol`` (compiled, or batched by numpy with ``backend="python"``): it succeeds only
    if every ``σ_min > t``, and costs a fifth of the eigenvalues. Where it fails the
    eigenvalues decide, as without it.
    """
    if not J.shape[0]:
        return
    if np.isfinite(tol):
        shift = _gram_shift(tol)
        if native.backend(backend, "_check_singular", "chain") == "c" and J.shape[1:] == (6, 6):
            if native.chain_kernels().gram(J.shape[0], f64(J), shift) < 0:
                return
        else:
            try:
                np.linalg.cholesky(np.swapaxes(J, 1, 2) @ J - shift * _EYE6)
                return
            except np.linalg.LinAlgError:
                pass
    smin = _sigma_min(J)
    bad = np.flatnonzero(smin < tol)
    if bad.size:
        k = int(bad[0])
        _, sv, vt = np.linalg.svd(J[k])
        v = vt[-1]
        order = np.argsort(-np.abs(v))[:2]
        who = ", ".join(f"{arm.joint_names[j]} ({v[j]:+.2f})" for j in order)
        raise SingularPoseError(
            arm.name,
            float(s[k]),
            f"singular pose: smallest singular value of the tool Jacobian {sv[-1]:.3g} "
            + (f"< {tol:g}" if np.isfinite(tol) else "(exactly singular)")
            + f"; the joints of its null direction: {who}",
        )


#: Pinocchio's 1-DoF revolute joints about a frame axis, and that axis (x, y, z)
_REVOLUTE_AXES = {"JointModelRX": 0, "JointModelRY": 1, "JointModelRZ": 2}
#: per model (by id; the model is kept with it): the tool frame's kinematic chain
_CHAINS: dict[int, tuple[pin.Model, Any]] = {}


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


#: the first-order residual test of :func:`_seeded_batch`: its bound and the least trace
_SEED_TOL2 = _TOL2 * (1.0 - 1e-3) ** 2
_SEED_TRACE = 2.9


def _seeded_batch(
    arm: SpatialArm,
    chain: _Chain,
    tool: PathSamples3D,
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


def _take(tool: PathSamples3D, idx: np.ndarray) -> PathSamples3D:
    """``tool`` at the points ``idx``."""
    return dataclasses.replace(
        tool, **{f.name: getattr(tool, f.name)[idx] for f in dataclasses.fields(tool)}
    )


def joint_path_spatial(
    arm: SpatialArm,
    tool: PathSamples3D,
    singular_tol: float = SINGULAR_TOL,
    seeds: np.ndarray | None = None,
    vectorised: bool = True,
    backend: native.Backend | None = None,
) -> JointPath3D:
    """The joint path that makes the tool frame follow ``tool`` (on grid ``tool.s``).

    Parameters
    ----------
    arm
        The loaded robot; ``arm.q_init`` seeds the IK at ``tool.s[0]``.
    tool
        Target tool-frame kinematics, (N, ...); see :func:`colift.spatial.path.attached`.
    seeds
        Start of the IK at every point, (N, 6), instead of the continuation from
        ``q_init``: each point is solved from its own seed (e.g. interpolated from a
        joint path already solved on a grid around these points, which fixes the branch).
    vectorised
        With ``seeds``: first test every seed at once by a vectorised forward
        kinematics (arms of 1-DoF revolute joints about frame axes), and compute
        ``J``, ``q′``, ``q″`` of those that converged the same way; only the others go
        through the Pinocchio loop. ``False``: the loop at every point.
    backend
        ``"c"`` (the default where it was built) or ``"python"``: the compiled
        chain kinematics (:mod:`colift.native`) or numpy, for the seeds' test and the
        singularity test.

    Raises
    ------
    UnreachablePoseError
        The IK does not converge at some ``s`` (robot, ``s`` and residual named).
    SingularPoseError
        ``σ_min(J) < singular_tol``; names the joints of the null direction.
    JointLimitError
        ``q`` leaves the URDF's position limits; names the joint.
    """
    t0 = time.perf_counter()
    if isinstance(singular_tol, bool) or not (
        isinstance(singular_tol, numbers.Real) and singular_tol >= 0
    ):
        raise ValueError(
            f"joint_path_spatial: singular_tol must be a number >= 0; got {singular_tol!r}"
        )
    if seeds is not None:
        seeds = np.asarray(seeds, dtype=float)
        want = (tool.s.shape[0], 6)
        if seeds.shape != want or not np.all(np.isfinite(seeds)):
            raise ValueError(
                f"joint_path_spatial: seeds must be {want} finite joint angles (one row per "
                f"point of tool); got shape {seeds.shape}"
                + ("" if seeds.shape != want else " with non-finite values")
            )
    chain = _chain(arm) if seeds is not None and vectorised else None
    batch = (
        None
        if chain is None or seeds is None
        else _seeded_batch(arm, chain, tool, seeds, backend, singular_tol)
    )
    if batch is not None:
        ok, Q, DQ, DDQ, JJ, clear = batch
        N = tool.s.shape[0]
        iters = np.zeros(N, dtype=int)
        rest = np.flatnonzero(~ok)
        if rest.size:  # the Pinocchio loop for the seeds that need Newton steps
            Q, DQ, DDQ, JJ = (_spread(a, ok) for a in (Q, DQ, DDQ, JJ))
            jr = joint_path_spatial(
                arm,
                _take(tool, rest),
                singular_tol,
                seeds=np.asarray(seeds)[rest],
                vectorised=False,
                backend=backend,
            )
            Q[rest], DQ[rest], DDQ[rest], JJ[rest] = jr.q, jr.dq, jr.ddq, jr.J
            iters[rest] = jr.iterations
        seconds = time.perf_counter() - t0
        if rest.size or not clear:  # (the kernel tested every seed's J already)
            _check_singular(arm, JJ, tool.s, singular_tol, backend)
        check_joint_limits(arm, Q, tool.s)
        return JointPath3D(
            tool=tool,
            q=Q,
            dq=DQ,
            ddq=DDQ,
            J=JJ,
            dX=tool.twist1,
            ddX=tool.twist2,
            iterations=iters,
            seconds=seconds,
        )
    model, fid = arm.model, arm.tool_frame_id
    data = model.createData()
    s = tool.s
    N = s.shape[0]
    dX = tool.twist1
    ddX = tool.twist2
    # Y[k] = (q, q′, q″) at point k: the predictor is one product (1, h, ½h²) · Y[k − 1]
    Y = np.empty((N, 3, 6))
    JJ = np.empty((N, 6, 6))
    iters = np.ones(N, dtype=int)
    h = np.diff(s, prepend=s[0])
    taylor = list(np.stack([np.ones(N), h, 0.5 * h * h], axis=1))
    start = None if seeds is None else list(np.asarray(seeds, dtype=float))
    zero = np.zeros(6)
    dXl, ddXl = list(dX), list(ddX)
    Rs, ps = list(tool.R), list(tool.p)
    local, lwa = pin.LOCAL, pin.LOCAL_WORLD_ALIGNED
    jacobians, placement, frame_jacobian = (
        pin.computeJointJacobians,
        pin.updateFramePlacement,
        pin.getFrameJacobian,
    )
    log6, SE3, dot = pin.log6, pin.SE3, np.dot
    q = arm.q_init.copy()
    for k in range(N):
        target = SE3(Rs[k], ps[k])
        if k == 0 and start is None:
            q, it, res = solve_ik(arm, data, target, q, max_iter=200)
            iters[0] = it
        else:
            # the predictor q + q′Δs + ½q″Δs² (or the seed), one Newton step, then the
            # convergence test: solve_ik's first iteration inlined (the common case)
            q = dot(taylor[k], Y[k - 1]) if start is None else start[k]
            jacobians(model, data, q)
            err = log6(placement(model, data, fid).actInv(target)).vector
            res2 = dot(err, err)
            step = None
            if res2 < _TOL2:
                res = float(np.sqrt(res2))
                iters[k] = it = 0
            elif res2 < _NEWTON2:
                step = _gesv(frame_jacobian(model, data, fid, local), err)
                if step[3] != 0:
                    step = None
            if step is not None:
                q = q + step[2]
                jacobians(model, data, q)
                err = log6(placement(model, data, fid).actInv(target)).vector
                res2 = dot(err, err)
                if res2 < _TOL2:
                    res = float(np.sqrt(res2))
                else:  # not there yet: solve_ik goes on from the Newton step
                    q, it, res = solve_ik(arm, data, target, q, max_iter=29)
                    iters[k] = it = it + 1
            elif res2 >= _TOL2:  # far off, or J singular: solve_ik from the start
                q, it, res = solve_ik(arm, data, target, q, max_iter=30)
                iters[k] = it
        if res >= IK_TOL:
            if k and start is None:  # a singularity before this point is the better diagnosis
                _check_singular(arm, JJ[:k], s[:k], singular_tol, backend)
            dist = float(np.linalg.norm(ps[k] - arm.spec.base.translation))
            how = (
                " from q_init"
                if k == 0 and start is None
                else " (continued from the previous point)"
                if start is None
                else " from its seed"
            )
            raise UnreachablePoseError(
                arm.name,
                float(s[k]),
                f"the IK does not reach the grasp pose ({dist:.3g} m from the base): "
                f"residual {res:.3g} after {it} iterations"
                + how
                + " (pose out of reach, or the path passes a singularity)",
            )
        J = frame_jacobian(model, data, fid, lwa)
        lu, piv, dq, info = _gesv(J, dXl[k])
        if info != 0:  # exactly singular: reported with the singular values below
            _check_singular(arm, J[None], s[k : k + 1], np.inf)
        pin.forwardKinematics(model, data, q, dq, zero)
        acc = pin.getFrameClassicalAcceleration(model, data, fid, lwa).vector
        y = Y[k]
        y[0], y[1], y[2] = q, dq, _getrs(lu, piv, ddXl[k] - acc)[0]
        JJ[k] = J
    seconds = time.perf_counter() - t0
    Qarr = Y[:, 0].copy()
    _check_singular(arm, JJ, s, singular_tol, backend)
    check_joint_limits(arm, Qarr, s)
    return JointPath3D(
        tool=tool,
        q=Qarr,
        dq=Y[:, 1].copy(),
        ddq=Y[:, 2].copy(),
        J=JJ,
        dX=dX,
        ddX=ddX,
        iterations=iters,
        seconds=seconds,
    )
