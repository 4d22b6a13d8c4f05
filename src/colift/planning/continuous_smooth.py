"""The continuous-time check of a smooth plan (issue 20), with joint jerk and torque rate.

A smooth plan's motion between grid points is the one of :mod:`colift.topp.smooth`
(``s̈`` continuous); its internal wrench is interpolated between the nodes' and
projected onto ``null(W)`` as for every plan (:mod:`colift.planning.continuous`). Each
interval is sampled at ``f = δ``, at ``samples`` evenly spaced points and at ``1 − δ``
(``δ = EDGE``: the two one-sided values at a node, where ``u′`` steps), and at the grid
points themselves. At each point every row of the plain check is evaluated (torques by
inverse dynamics of the actual motion), and:

- the joint jerk ``q⃛ = q′ s⃛ + 3 q″ ṡ s̈ + q‴ ṡ³`` with ``s⃛`` of the model and ``q‴``
  the central difference of the kind's exact ``q″`` at ``s ± h``;
- the torque rate ``τ̇ = ṡ (τ(s + h) − τ(s − h)) / 2h``, the torques of the actual
  motion at ``s ± h`` (the same interval: ``h = STEP · min(f, 1 − f) Δ``).

Neither uses the planner's rows: the check does not inherit a mistake in them.
"""

from __future__ import annotations

from dataclasses import dataclass, fields

import numpy as np

from ..problem.points import Points, build_points
from ..problem.problem import Problem
from ..problem.smooth_rows import smooth_limits
from ..problem.torques import recompute_torques
from ..topp.smooth import smooth_at
from .continuous import MotionSamples, RowRatios, motion_at, row_ratios

__all__ = ["EDGE", "STEP", "SmoothMotion", "check_smooth", "smooth_motion"]

#: the samples nearest each node, as a fraction of the interval
EDGE = 1e-3
#: the difference step as a fraction of the distance to the nearer node (measured: the
#: relative error of ``τ̇`` on a cubic end interval, ``τ ∝ f^{1/3}``, is ``0.19 STEP²``)
STEP = 0.02


@dataclass(frozen=True)
class SmoothMotion:
    """A smooth plan's motion at points: :class:`~colift.planning.continuous.MotionSamples`
    ``mo`` and the joint jerk ``qddd`` and torque rate ``tau_dot`` (M, nq) each."""

    mo: MotionSamples
    qddd: np.ndarray
    tau_dot: np.ndarray


def _flat(pb: Problem, arr: np.ndarray) -> np.ndarray:
    return pb.index.join(list(arr))


def smooth_motion(
    pb: Problem,
    x: np.ndarray,
    u: np.ndarray,
    F_int: np.ndarray,
    k: np.ndarray,
    f: np.ndarray,
    cache: dict[bytes, Points] | None = None,
) -> SmoothMotion:
    """The smooth plan ``(x, u)`` (N,) with internal wrench ``F_int`` (N, w·n) at the
    points ``s_k + f Δ_k`` (``0 < f < 1``), (M,)."""
    s = pb.s
    d = s[k + 1] - s[k]
    h = STEP * np.minimum(f, 1.0 - f)
    fs = np.concatenate([f, f - h, f + h])
    ks = np.concatenate([k, k, k])
    sq = s[ks] + fs * d[np.concatenate([np.arange(k.size)] * 3)]
    key = sq.tobytes()
    pts = None if cache is None else cache.get(key)
    if pts is None:
        pts = build_points(pb, sq)
        if cache is not None:
            cache[key] = pts
    xq, uq, jq = smooth_at(s, x, u, ks, fs)
    z = np.zeros(s.shape[0] - 1)
    mo = motion_at(pts, ks, fs, s, z, x, F_int[:-1], F_int[1:], None, state=(uq, xq))
    M = k.size
    tau = _flat(pb, mo.torques)
    hs = (h * d)[:, None]
    sd = np.sqrt(np.maximum(xq[:M], 0.0))[:, None]
    tau_dot = sd * (tau[2 * M :] - tau[M : 2 * M]) / (2.0 * hs)
    ddq = np.concatenate([jp.ddq for jp in pts.joints], axis=1)
    dq = np.concatenate([jp.dq[:M] for jp in pts.joints], axis=1)
    dddq = (ddq[2 * M :] - ddq[M : 2 * M]) / (2.0 * hs)
    qddd = dq * jq[:M, None] + 3.0 * ddq[:M] * (sd * uq[:M, None]) + dddq * sd**3
    cut = lambda a: a[:, :M] if a.ndim == 3 else a[:M]  # noqa: E731
    mo_m = MotionSamples(**{f.name: cut(getattr(mo, f.name)) for f in fields(mo)})
    return SmoothMotion(mo_m, qddd, tau_dot)


def _smooth_ratios(pb: Problem, sm: SmoothMotion) -> list[np.ndarray]:
    """``|q⃛|/j`` and ``|τ̇|/r`` of the joints with a limit, (M, ·) each."""
    jerk, rate = smooth_limits(pb)
    out = []
    for arr, lim in ((sm.qddd, jerk), (sm.tau_dot, rate)):
        cols = np.flatnonzero(np.isfinite(lim))
        out.append(np.abs(arr[:, cols]) / lim[None, cols])
    return out


def smooth_labels(pb: Problem) -> tuple[str, ...]:
    jerk, rate = smooth_limits(pb)
    lab = pb.index.labels
    return tuple(
        [f"{lab[c]}.jerk" for c in np.flatnonzero(np.isfinite(jerk))]
        + [f"{lab[c]}.torque_rate" for c in np.flatnonzero(np.isfinite(rate))]
    )


def check_smooth(
    pb: Problem,
    x: np.ndarray,
    u: np.ndarray,
    eta: np.ndarray,
    samples: int,
    limits: bool,
    cache: dict[bytes, Points] | None = None,
) -> tuple[np.ndarray, RowRatios]:
    """Row ratios of the smooth plan at the nodes and inside every interval (module
    docstring); the worst per interval (N − 1,; both nodes count for it) and every row
    at every checked point (the node rows first). The jerk and torque-rate columns are
    0 at the nodes (their one-sided values are the samples at ``δ`` and ``1 − δ``)."""
    N = pb.N
    F_int = np.einsum("nij,nj->ni", pb.grasp.B, eta)
    ix = pb.index
    # nodes: eq. (21) with the node's own s̈
    tau, F = recompute_torques(pb, u, x, eta)
    sd = np.sqrt(np.maximum(x, 0.0))
    qd = np.stack([jp.dq * sd[:, None] for jp in pb.joints])
    qdd = np.stack([jp.dq * u[:, None] + jp.ddq * x[:, None] for jp in pb.joints])
    nodes = row_ratios(
        pb,
        pb.s,
        ix.robot_major(tau),
        ix.wrench_robot_major(F),
        ix.wrench_robot_major(F_int),
        qd,
        qdd,
        limits,
    )
    labels = nodes.labels + smooth_labels(pb)
    extra = len(labels) - len(nodes.labels)
    node_ratio = np.concatenate([nodes.ratio, np.zeros((N, extra))], axis=1)
    f = np.concatenate([[EDGE], np.arange(1, samples + 1) / (samples + 1.0), [1.0 - EDGE]])
    P = f.size
    k = np.repeat(np.arange(N - 1), P)
    ff = np.tile(f, N - 1)
    sm = smooth_motion(pb, x, u, F_int, k, ff, cache)
    mo = sm.mo
    inside = row_ratios(pb, mo.s, mo.torques, mo.wrenches, mo.internal, mo.qd, mo.qdd, limits)
    ratio = np.concatenate([inside.ratio, *_smooth_ratios(pb, sm)], axis=1)
    per = ratio.reshape(N - 1, P, -1).max(axis=(1, 2))
    worst = np.maximum(per, np.maximum(node_ratio[:-1].max(axis=1), node_ratio[1:].max(axis=1)))
    return worst, RowRatios(
        s=np.concatenate([pb.s, mo.s]),
        ratio=np.concatenate([node_ratio, ratio], axis=0),
        labels=labels,
    )
