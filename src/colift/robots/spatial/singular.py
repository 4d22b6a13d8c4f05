"""The IK's tolerances and the singularity test of a joint path (design.md §8).

A pose is singular where ``σ_min(J) < singular_tol``; the test is a Cholesky
factorisation of ``JᵀJ − tol²I`` (compiled where :mod:`colift.native` has the chain
kernels), with the singular values and the joints of the null direction named where it
fails.
"""

from __future__ import annotations

import numpy as np

from ... import native
from ...errors import SingularPoseError
from ...native import f64
from .robot import SpatialArm

#: Convergence of the IK: ``‖log₆(T(q)⁻¹ T_des)‖`` below this [m and rad mixed].
IK_TOL = 1e-10
_TOL2 = IK_TOL * IK_TOL


#: The pose is singular when the smallest singular value of the 6×6 world-aligned tool
#: Jacobian (rows m/rad and rad/rad) falls below this. For arms of about 1 m reach,
#: ``q′`` grows like ``1/σ_min``: at 1e-3 a unit ``X′`` needs ~1000 rad per unit ``s``.
SINGULAR_TOL = 1e-3


_EYE6 = np.eye(6)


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
