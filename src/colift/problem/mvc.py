"""Maximum velocity curves (eq. 24): of some rows, and of each robot on its own.

Pure functions of a :class:`~colift.problem.Problem` and an internal wrench; used by
the planner and by the fuzzy strategy (which iterates on the per-robot curves), so
neither imports the other.
"""

from __future__ import annotations

import numpy as np

from ..topp.interval import x_interval
from ..topp.rows import BoxRows, Rows, fix_eta
from .boxes import rate_box, torque_box
from .problem import Problem

__all__ = ["mvc_of", "robot_mvcs"]


def mvc_of(rows: Rows, cap: float) -> tuple[np.ndarray, np.ndarray]:
    """MVC ``ṡ_max(s)`` of some rows, capped at ``cap`` [1/s]; and where capped."""
    xmin, xmax = x_interval(rows, cap * cap, lower=False)
    capped = xmax >= cap * cap
    mvc = np.sqrt(np.clip(xmax, 0.0, cap * cap))
    return np.where(xmin > xmax, 0.0, mvc), capped


def _cols(rows: Rows, cols: np.ndarray) -> Rows:
    """The rows ``cols`` of ``rows``."""
    return Rows(rows.gu[:, cols], rows.gx[:, cols], rows.g0[:, cols])


def robot_mvcs(
    pb: Problem,
    eta: np.ndarray | None,
    cap: float,
    common: np.ndarray | None = None,
    rates: BoxRows | None | bool = True,
    box: BoxRows | None = None,
) -> np.ndarray:
    """Each robot's own MVC under the internal wrench ``B η`` (eq. 24), (n, N) [1/s].

    Only robot ``i``'s joint rows count. With viscous friction they are linearised
    conservatively (:func:`~colift.problem.boxes.torque_box`) at that robot's own
    frictionless MVC², so a robot's curve is not capped by another robot's. Each
    linearisation is exact only at its own point, so where ``common`` (the planner's
    common MVC, itself a conservative bound that all rows satisfy) is larger, it is
    used: both are speeds at which the robot's true rows are feasible. ``rates``: the
    problem's :func:`~colift.problem.boxes.rate_box` if the caller has it (``True``:
    build it here). ``box``: ``pb``'s :func:`~colift.problem.boxes.torque_box` (no
    friction linearisation) if the caller has it.
    """
    n, N = pb.index.n, pb.N
    robots = pb.index.joint_slices

    def mvcs(per_robot: list[Rows]) -> np.ndarray:
        # one x_interval call for all robots: their rows stacked along the point axis
        # (padded with the harmless row 0 <= 1 where robots have fewer joints)
        width = max(r.m for r in per_robot)
        stacked = Rows(
            np.zeros((n * N, width)), np.zeros((n * N, width)), np.full((n * N, width), -1.0)
        )
        for i, r in enumerate(per_robot):
            for name in ("gu", "gx", "g0"):
                getattr(stacked, name)[i * N : (i + 1) * N, : r.m] = getattr(r, name)
        return mvc_of(stacked, cap)[0].reshape(n, N)

    box0 = torque_box(pb) if box is None else box
    rbox = rate_box(pb) if rates is True else rates
    # the rows of all robots once, each robot's picked from them: a box's rows are its
    # upper sides then its lower sides (fix_eta), so joint j is rows j and m + j
    rate_rows = None if rbox is None or rbox is False else fix_eta(rbox, None)

    def both(j: np.ndarray, m: int) -> np.ndarray:
        return np.concatenate([j, m + j])

    def own_rates(i: int) -> list[Rows]:
        """Robot ``i``'s joint velocity/acceleration rows (η-free), if it has any."""
        if rate_rows is None or rbox is None or rbox is False:
            return []
        prefix = f"{pb.index.names[i]}."
        mine = np.array([j for j, lab in enumerate(rbox.labels) if lab.startswith(prefix)])
        return [_cols(rate_rows, both(mine, len(rbox.labels)))] if mine.size else []

    m = pb.index.nq  # the problem's own joint rows (a payload set's first payload's)
    if box0.A.shape[1] > m:
        box0 = box0.select(slice(0, m))
    joints = [np.arange(m)[c] for c in robots]
    full = fix_eta(box0, eta)
    out = mvcs([Rows.stack(_cols(full, both(j, m)), *own_rates(i)) for i, j in enumerate(joints)])
    if pb.has_friction:
        X = np.maximum(out * out, 1e-12)  # (n, N): each robot at its own MVC²
        z = np.zeros((N, 1))
        out = mvcs(
            [
                Rows.stack(
                    fix_eta(torque_box(pb, X[i]).select(c), eta),
                    Rows(gu=z, gx=z + 1.0, g0=-X[i][:, None]),
                    *own_rates(i),
                )
                for i, c in enumerate(robots)
            ]
        )
        if common is not None:
            out = np.maximum(out, common[None, :])
    return out
