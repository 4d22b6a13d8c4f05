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

import numbers
import time
from dataclasses import dataclass
from functools import cached_property
from typing import Any

import numpy as np
import pinocchio as pin
from scipy.linalg import lapack

from ... import native
from ...core.path import PoseSamples
from ...errors import JointLimitError, UnreachablePoseError
from ...fields import toml_value
from .chain import _chain, _seeded_batch, _spread, _take
from .robot import SpatialArm
from .singular import _EYE6, _TOL2, IK_TOL, SINGULAR_TOL, _check_singular, _sigma_min

__all__ = [
    "IK_TOL",
    "SINGULAR_TOL",
    "JointPath3D",
    "check_joint_limits",
    "joint_path_spatial",
    "solve_ik",
]

#: Damping of the least-squares steps while the error is large.
DLS_DAMPING = 1e-4
#: Largest joint step of one DLS iteration [rad].
MAX_STEP = 0.5
_NEWTON_BELOW = 1e-4  # plain Newton steps once ‖err‖ is below this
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

    tool: PoseSamples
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


def joint_path_spatial(
    arm: SpatialArm,
    tool: PoseSamples,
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
        Target tool-frame kinematics, (N, ...); see :func:`colift.core.path.attached`.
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
    seeds = _checked_seeds(singular_tol, seeds, tool)
    chain = _chain(arm) if seeds is not None and vectorised else None
    if chain is not None and seeds is not None:
        batch = _seeded_batch(arm, chain, tool, seeds, backend, singular_tol)
        if batch is not None:
            return _from_batch(arm, tool, seeds, batch, singular_tol, backend, t0)
    return _newton_path(arm, tool, seeds, singular_tol, backend, t0)


def _checked_seeds(
    singular_tol: float, seeds: np.ndarray | None, tool: PoseSamples
) -> np.ndarray | None:
    """``seeds`` as (N, 6) floats; ``ValueError`` for them or ``singular_tol`` malformed."""
    if isinstance(singular_tol, bool) or not (
        isinstance(singular_tol, numbers.Real) and singular_tol >= 0
    ):
        raise ValueError(
            f"joint_path_spatial: singular_tol must be a number >= 0; got {singular_tol!r}"
        )
    if seeds is None:
        return None
    seeds = np.asarray(seeds, dtype=float)
    want = (tool.s.shape[0], 6)
    if seeds.shape != want or not np.all(np.isfinite(seeds)):
        raise ValueError(
            f"joint_path_spatial: seeds must be {want} finite joint angles (one row per "
            f"point of tool); got shape {seeds.shape}"
            + ("" if seeds.shape != want else " with non-finite values")
        )
    return seeds


def _finish(
    arm: SpatialArm,
    tool: PoseSamples,
    q: tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray],
    iters: np.ndarray,
    seconds: float,
    singular: tuple[float, native.Backend | None] | None,
) -> JointPath3D:
    """The :class:`JointPath3D` of ``q = (q, q′, q″, J)``, after the singularity test
    (``singular = (tol, backend)``; ``None``: already done) and the joint limits."""
    Q, DQ, DDQ, JJ = q
    if singular is not None:
        _check_singular(arm, JJ, tool.s, *singular)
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


def _from_batch(
    arm: SpatialArm,
    tool: PoseSamples,
    seeds: np.ndarray,
    batch: tuple[Any, ...],
    singular_tol: float,
    backend: native.Backend | None,
    t0: float,
) -> JointPath3D:
    """The joint path from the vectorised seed test: the seeds that converged as they
    are, the others through the Pinocchio loop from their seed."""
    ok, Q, DQ, DDQ, JJ, clear = batch
    iters = np.zeros(tool.s.shape[0], dtype=int)
    rest = np.flatnonzero(~ok)
    if rest.size:  # the Pinocchio loop for the seeds that need Newton steps
        Q, DQ, DDQ, JJ = (_spread(a, ok) for a in (Q, DQ, DDQ, JJ))
        jr = joint_path_spatial(
            arm,
            _take(tool, rest),
            singular_tol,
            seeds=seeds[rest],
            vectorised=False,
            backend=backend,
        )
        Q[rest], DQ[rest], DDQ[rest], JJ[rest] = jr.q, jr.dq, jr.ddq, jr.J
        iters[rest] = jr.iterations
    seconds = time.perf_counter() - t0
    # (the kernel tested every seed's J already where it was clear)
    singular = (singular_tol, backend) if rest.size or not clear else None
    return _finish(arm, tool, (Q, DQ, DDQ, JJ), iters, seconds, singular)


#: below this σ_min(J) at the IK's last iterate [m or rad per rad], a failure is told
#: as one near a singular pose (ten times :data:`SINGULAR_TOL`)
NEAR_SINGULAR = 10 * SINGULAR_TOL
#: the seeds tried around ``q_init`` where the IK fails at ``s = 0``: how many, and their
#: spread [rad] (one normal draw per joint, fixed generator: the message is reproducible)
NEARBY_SEEDS, NEARBY_SPREAD = 12, 0.5


def _reach(arm: SpatialArm) -> float | None:
    """An upper bound of the distance of the tool origin from the base [m]: the links'
    lengths summed (``None`` for an arm with a prismatic joint)."""
    m = arm.model
    if any("Prismatic" in m.joints[j].shortname() for j in range(1, m.njoints)):
        return None
    base = arm.spec.base.translation
    r = float(np.linalg.norm(m.jointPlacements[1].translation - base))
    r += sum(float(np.linalg.norm(m.jointPlacements[j].translation)) for j in range(2, m.njoints))
    return r + float(np.linalg.norm(m.frames[arm.tool_frame_id].placement.translation))


def _nearby_seed(arm: SpatialArm, target: pin.SE3) -> np.ndarray | None:
    """A seed near ``q_init`` (within the joint limits) from which the IK reaches
    ``target``, or ``None`` if none of :data:`NEARBY_SEEDS` does."""
    data = arm.model.createData()
    rng = np.random.default_rng(0)
    for _ in range(NEARBY_SEEDS):
        q0 = arm.q_init + rng.normal(0.0, NEARBY_SPREAD, arm.q_init.shape)
        q0 = np.clip(q0, arm.q_lower, arm.q_upper)
        q, _, res = solve_ik(arm, data, target, q0, max_iter=100)
        if res < IK_TOL and np.all((q >= arm.q_lower) & (q <= arm.q_upper)):
            return q
    return None


def _unreachable(
    arm: SpatialArm,
    data: pin.Data,
    s: float | np.floating,
    target: pin.SE3,
    fit: tuple[float, int],
    how: str,
    before: tuple[np.ndarray, np.ndarray] | None,
) -> UnreachablePoseError:
    """The error of a pose the IK does not reach (``fit``: residual and iterations):
    the pose's distance from the base against the links' length, ``σ_min(J)`` at the
    last iterate (``data`` holds its Jacobians) and along the points reached
    (``before``: their ``s`` and ``J``; ``None`` at the first point, where it tells
    whether a seed near ``q_init`` reaches the pose). Near a singular pose: ``σ_min``
    below :data:`NEAR_SINGULAR`, or fallen to a quarter of its value at the start."""
    res, it = fit
    dist = float(np.linalg.norm(target.translation - arm.spec.base.translation))
    J = pin.getFrameJacobian(arm.model, data, arm.tool_frame_id, pin.LOCAL_WORLD_ALIGNED)
    smin = near = float(_sigma_min(J[None])[0])
    sigmas = f"σ_min(J) = {smin:.3g} at the last iterate"
    if before is not None:
        s_ok, sig = before[0], _sigma_min(before[1])
        near = min(near, float(sig[-1]))
        if near < sig[0] / 4:
            near = 0.0
        sigmas = (
            f"σ_min(J) = {sig[0]:.3g} at s={s_ok[0]:.6g}, {sig[-1]:.3g} at s={s_ok[-1]:.6g} (the "
            f"last point reached), {smin:.3g} at the last iterate"
        )
    reach = _reach(arm)
    beyond = reach is not None and dist > reach
    where = f"{dist:.3g} m from the base"
    if reach is not None:
        where += f", {'beyond' if beyond else 'within'} the links' total length {reach:.3g} m"
    if beyond:
        why = "the pose is out of reach"
    else:
        why = f"near a singular pose: {sigmas}" if near < NEAR_SINGULAR else sigmas
    text = (
        f"the IK does not reach the grasp pose ({where}): residual {res:.3g} after {it} "
        f"iterations{how}; {why}"
    )
    if before is None and how == " from q_init" and not beyond:
        text += _seed_hint(arm, target)
    return UnreachablePoseError(arm.name, float(s), text)


def _seed_hint(arm: SpatialArm, target: pin.SE3) -> str:
    """Whether a seed near ``q_init`` reaches ``target``, as the message says it."""
    q = _nearby_seed(arm, target)
    if q is None:
        return (
            f"; none of {NEARBY_SEEDS} seeds around q_init (±{NEARBY_SPREAD:g} rad) reaches "
            "it either (choose q_init near the pose: colift ik, docs/scenarios.md)"
        )
    return (
        f"; a seed near q_init reaches it: q_init = {toml_value([round(v, 4) for v in q.tolist()])}"
    )


def _how(k: int, continued: bool) -> str:
    """Where the IK started from, as an unreachable pose's message says it."""
    if not continued:
        return " from its seed"
    return " from q_init" if k == 0 else " (continued from the previous point)"


def _newton_path(
    arm: SpatialArm,
    tool: PoseSamples,
    seeds: np.ndarray | None,
    singular_tol: float,
    backend: native.Backend | None,
    t0: float,
) -> JointPath3D:
    """The Pinocchio loop: from ``q_init`` (or each point's seed), the predictor and one
    Newton step at each further point, ``q′`` and ``q″`` from ``J``."""
    model, fid = arm.model, arm.tool_frame_id
    data = model.createData()
    s = tool.s
    N = s.shape[0]
    # Y[k] = (q, q′, q″) at point k: the predictor is one product (1, h, ½h²) · Y[k − 1]
    Y = np.empty((N, 3, 6))
    JJ = np.empty((N, 6, 6))
    iters = np.ones(N, dtype=int)
    h = np.diff(s, prepend=s[0])
    taylor = list(np.stack([np.ones(N), h, 0.5 * h * h], axis=1))
    start = None if seeds is None else list(seeds)
    zero = np.zeros(6)
    dXl, ddXl = list(tool.twist1), list(tool.twist2)
    Rs, ps = list(tool.R), list(tool.p)
    local, lwa = pin.LOCAL, pin.LOCAL_WORLD_ALIGNED
    jacobians, placement = pin.computeJointJacobians, pin.updateFramePlacement
    frame_jacobian, log6, SE3, dot = pin.getFrameJacobian, pin.log6, pin.SE3, np.dot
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
            done = (s[:k], JJ[:k]) if k and start is None else None
            raise _unreachable(arm, data, s[k], target, (res, it), _how(k, start is None), done)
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
    rates = (Y[:, 0].copy(), Y[:, 1].copy(), Y[:, 2].copy(), JJ)
    return _finish(arm, tool, rates, iters, seconds, (singular_tol, backend))
