"""The joint-torque, joint-rate and ``[limits]`` rows of a problem (eq. 21), as
:class:`~colift.topp.rows.BoxRows`: ``lo(x) ≤ A u + Bx x + C + D η ≤ hi(x)``.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from ..topp.rows import BoxRows
from .problem import Problem

__all__ = [
    "limit_boxes",
    "payload_label",
    "rate_box",
    "rate_limits",
    "torque_box",
]


def payload_label(label: str, k: int) -> str:
    """A row's label for the ``k``-th payload of the set (0: the nominal, unchanged)."""
    return label if k == 0 else f"{label} [payload {k}]"


def torque_box(
    pb: Problem, x_lin: np.ndarray | None = None, like: BoxRows | None = None
) -> BoxRows:
    """Joint-torque rows of every robot, ``|τ| ≤ U`` (eq. 22), for every payload the
    problem holds (:attr:`Problem.others`: one row per joint and payload, issue 19).

    With viscous friction ``r ṡ`` the rows are not linear in ``x = ṡ²``. colift
    treats them conservatively: on ``[0, X]`` (``X = x_lin``, per grid point) the
    chord ``x/√X`` bounds ``√x`` from below and the tangent at ``X``,
    ``(X + x)/(2√X)``, from above; each side of the torque limit uses the bound
    that is worse for it. Both bounds are exact at ``x = X``. The caller adds the
    row ``x ≤ X``.

    ``like``: the rows of the same problem with other limits (``row_scale``), without
    ``x_lin``: only the limits ``rad0`` are formed again, the rest taken over.
    """
    if like is not None and x_lin is None:
        return _rescaled(pb, like)
    if pb.others:
        parts = [_torque_box(p, x_lin, k) for k, p in enumerate(pb.payload_problems())]
        return BoxRows.stack(*parts)
    return _torque_box(pb, x_lin, 0)


def _rescaled(pb: Problem, like: BoxRows) -> BoxRows:
    """:func:`torque_box` of ``pb`` (no ``x_lin``) from ``like``, the same problem's rows
    under other limits: every payload's limits ``U`` (times ``row_scale``) as ``rad0``."""
    U = _limits(pb)
    P = len(pb.payload_problems())
    rad0 = np.concatenate([U] * P, axis=1) if pb.others else U.copy()
    if rad0.shape != like.rad0.shape:
        raise ValueError(f"torque_box: like has rows {like.rad0.shape}, the problem {rad0.shape}")
    return replace(like, rad0=rad0)


def _limits(pb: Problem) -> np.ndarray:
    """Each joint's torque limit at every point, times ``row_scale`` if any, (N, nq)."""
    N, m = pb.a.shape
    U = np.broadcast_to(pb.limits.reshape(1, m), (N, m))
    if pb.row_scale is not None:
        U = U * pb.row_scale[:, None]
    return U


def _torque_box(pb: Problem, x_lin: np.ndarray | None, k: int) -> BoxRows:
    """The torque rows of ``pb``'s own payload, labelled as the ``k``-th."""
    N, m = pb.a.shape
    U = _limits(pb)
    labels = tuple(payload_label(lab, k) for lab in pb.index.labels)
    A = pb.a
    Bx = pb.b
    C = pb.c
    D = pb.d
    zeros = np.zeros((N, m))
    if x_lin is None or not pb.has_friction:
        return BoxRows(A, Bx, C, D, zeros, zeros.copy(), U.copy(), zeros.copy(), labels)
    r = pb.r
    rX = np.sqrt(np.maximum(x_lin, 1e-12))[:, None]
    rp, rm = np.maximum(r, 0.0), np.minimum(r, 0.0)
    hi0 = U - rp * rX / 2
    hi1 = -(rp / (2 * rX) + rm / rX)
    lo0 = -U - rm * rX / 2
    lo1 = -(rp / rX + rm / (2 * rX))
    return BoxRows(
        A, Bx, C, D, (hi0 + lo0) / 2, (hi1 + lo1) / 2, (hi0 - lo0) / 2, (hi1 - lo1) / 2, labels
    )


def rate_limits(pb: Problem) -> tuple[np.ndarray, np.ndarray]:
    """Joint velocity and acceleration limits, flat over every robot's joints, (nq,) each
    [rad/s], [rad/s²]; ``inf`` where a joint (or a robot) has none."""
    vel: list[float] = []
    acc: list[float] = []
    for rob, n in zip(pb.scenario.robots, pb.index.dofs, strict=True):
        vel.extend(rob.velocity_limits or (np.inf,) * n)
        acc.extend(rob.acceleration_limits or (np.inf,) * n)
    return np.asarray(vel, dtype=float), np.asarray(acc, dtype=float)


def rate_box(pb: Problem) -> BoxRows | None:
    """Joint velocity and acceleration rows, or ``None`` if no joint has either limit.

    - velocity ``|q′_j| ṡ ≤ v_j``, i.e. ``|q′_j² ṡ²| ≤ v_j²``: a bound on ``ṡ²`` alone
      (a zero-inertia row);
    - acceleration ``|q′_j s̈ + q″_j ṡ²| ≤ a_j``.

    Neither involves ``η`` (``D = 0``, with ``k`` columns so that the rows stack with
    the internal-wrench box). Labels: ``robot.jointJ.velocity`` / ``.acceleration``.
    """
    vel, acc = rate_limits(pb)
    if not (np.isfinite(vel).any() or np.isfinite(acc).any()):
        return None
    N, k = pb.N, pb.d.shape[-1]
    dq = np.concatenate([jp.dq for jp in pb.joints], axis=1)  # (N, nq)
    ddq = np.concatenate([jp.ddq for jp in pb.joints], axis=1)
    scale = np.ones(N) if pb.row_scale is None else pb.row_scale
    parts = []
    for lim, A, Bx, kind, power in (
        (vel, np.zeros_like(dq), dq * dq, "velocity", 2),
        (acc, dq, ddq, "acceleration", 1),
    ):
        cols = np.flatnonzero(np.isfinite(lim))
        if not cols.size:
            continue
        z = np.zeros((N, cols.size))
        rad = (lim[cols][None, :] * scale[:, None]) ** power
        parts.append(
            BoxRows(
                A[:, cols],
                Bx[:, cols],
                z,
                np.zeros((N, cols.size, k)),
                z,
                z.copy(),
                rad,
                z.copy(),
                tuple(f"{pb.index.labels[c]}.{kind}" for c in cols),
            )
        )
    return parts[0] if len(parts) == 1 else BoxRows.stack(*parts)


def limit_boxes(pb: Problem) -> BoxRows | None:
    """Rows of the scenario's finite ``[limits]``, or ``None`` if it sets none.

    - ``internal_force``/``internal_moment`` bound ``|fx|, |fy|`` / ``|n|`` of each
      robot's internal wrench ``B_i η`` (one set: it does not depend on the payload);
    - ``grasp_force``/``grasp_moment`` bound the total grasp wrench
      ``W⁺_i F₀ + B_i η``, for every payload the problem holds.
    """
    parts = []
    for k, p in enumerate(pb.payload_problems()):
        parts += _limit_rows(p, ("internal", "grasp") if k == 0 else ("grasp",), k)
    return BoxRows.stack(*parts) if parts else None


def _limit_rows(pb: Problem, kinds: tuple[str, ...], k: int) -> list[BoxRows]:
    """The ``[limits]`` rows of ``kinds`` (``internal``, ``grasp``) for ``pb``'s own
    payload, labelled as the ``k``-th."""
    lim = pb.scenario.limits
    gm, fw, ix = pb.grasp, pb.wrench, pb.index
    N = pb.N
    parts = []
    for i, name in enumerate(ix.names):
        Wp = gm.Wpinv[:, ix.wrench(i), :]
        Bi = gm.B[:, ix.wrench(i), :]
        for comp, cname in enumerate(ix.components):
            is_force = comp in ix.force_components
            internal_v = lim.internal_force if is_force else lim.internal_moment
            grasp_v = lim.grasp_force if is_force else lim.grasp_moment
            for kind, v in (("internal", internal_v), ("grasp", grasp_v)):
                if kind not in kinds or not np.isfinite(v):
                    continue
                if kind == "internal":
                    A = np.zeros((N, 1))
                    Bx = np.zeros((N, 1))
                    C = np.zeros((N, 1))
                else:
                    A = np.einsum("nk,nk->n", Wp[:, comp], fw.A0)[:, None]
                    Bx = np.einsum("nk,nk->n", Wp[:, comp], fw.B0)[:, None]
                    C = np.einsum("nk,nk->n", Wp[:, comp], fw.C0)[:, None]
                z = np.zeros((N, 1))
                bound: float | np.ndarray = v
                if pb.row_scale is not None:
                    bound = v * pb.row_scale[:, None]
                label = payload_label(f"{name}.{kind}_{cname}", k)
                parts.append(
                    BoxRows(A, Bx, C, Bi[:, comp][:, None, :], z, z, z + bound, z, (label,))
                )
    return parts
