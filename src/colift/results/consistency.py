"""Whether a result file is what its own scenario plans: a file edited by hand would
otherwise replay or export torques nobody checked.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ..errors import ResultFileError
from .document import scenario_of

__all__ = [
    "check_plan_consistency",
]

#: relative tolerances of :func:`check_plan_consistency`
CONSISTENCY_RTOL = 1e-6


def _status_agrees(doc: dict[str, Any], cc: Any) -> bool:
    """Refuse a status the file's own check contradicts; whether the plan is ``ok`` (and
    so to be checked further)."""
    if doc.get("status") != "ok":
        return False
    if cc is None:
        raise ResultFileError(
            "result.continuous_check: null: the plan was not checked between grid points "
            "(planned with check=False?); replay and export need a checked plan"
        )
    if not isinstance(cc, dict) or cc.get("passed") is not True:
        raise ResultFileError(
            "result.status: 'ok' but continuous_check.passed is not true (an edited file?)"
        )
    return True


def check_plan_consistency(doc: dict[str, Any]) -> None:
    """Refuse a feasible result whose motion does not follow from its own scenario.

    A result file can be valid in shape and still be edited (a changed mass, a profile
    scaled by hand, a status set to ``ok``): replaying or exporting it would send
    torques the plan never checked. Recomputed here, independently of the file's own
    numbers: ``t`` from ``s`` and ``ṡ`` (exact for constant ``s̈``; for a smooth plan's
``sddot_nodes``, :func:`~colift.topp.smooth.smooth_times`), ``ṡ²`` from ``s̈``
    (``x_{k+1} = x_k + 2Δu_k``), the joint torques at every grid point from eq. (21)
    of the embedded scenario with the file's internal wrench, and ``status = "ok"`` only
    with a passed ``continuous_check`` (when the file has one).

    Raises
    ------
    ResultFileError
        Naming the first key that disagrees and by how much.
    """
    from ..problem.problem import build_problem
    from ..problem.torques import recompute_torques
    from ..topp.profile import traversal_times
    from ..topp.smooth import smooth_times

    cc = doc.get("continuous_check")
    if not _status_agrees(doc, cc):
        return
    s = np.asarray(doc["s"], dtype=float)
    sd = np.asarray(doc["sdot"], dtype=float)
    u = np.asarray(doc["sddot"], dtype=float)
    x = sd * sd
    t = np.asarray(doc["t"], dtype=float)
    T = float(t[-1])
    un = doc.get("sddot_nodes")  # a smooth plan (issue 20): s̈ linear between nodes
    un = None if un is None else np.asarray(un, dtype=float)
    t_own = traversal_times(s, x) if un is None else smooth_times(s, x, un)
    T_doc = doc.get("traversal_time")
    if not (isinstance(T_doc, int | float) and abs(T_doc - T) <= CONSISTENCY_RTOL * T):
        raise ResultFileError(
            f"result.traversal_time: {T_doc!r} s but the plan's t ends at {T:.6g} s (an "
            "edited file?)"
        )
    if not np.allclose(t_own, t, rtol=CONSISTENCY_RTOL, atol=CONSISTENCY_RTOL * T):
        k = int(np.argmax(np.abs(t_own - t)))
        raise ResultFileError(
            f"result.t: does not follow from s and sdot (at s={s[k]:.6g}: {t[k]:.6g} s in "
            f"the file, {t_own[k]:.6g} s from the profile; an edited file?)"
        )
    x_own = x[:-1] + 2.0 * np.diff(s) * u
    scale = max(float(x.max()), 1e-12)
    if not np.allclose(x_own, x[1:], rtol=1e-6, atol=1e-9 * scale):
        k = int(np.argmax(np.abs(x_own - x[1:])))
        raise ResultFileError(
            f"result.sddot: does not match sdot (interval at s={s[k]:.6g}; an edited file?)"
        )
    sc = scenario_of(doc)
    names = [r.name for r in sc.robots]
    pb = build_problem(sc, s)
    u_full = np.append(u, float(doc.get("sddot_end", u[-1]))) if un is None else un
    try:
        eta = np.asarray(doc.get("eta", np.zeros((s.size, pb.d.shape[-1]))), dtype=float)
    except (TypeError, ValueError):
        raise ResultFileError("result.eta: must be an array of numbers") from None
    if eta.shape != (s.size, pb.d.shape[-1]):
        raise ResultFileError(f"result.eta: expected shape {(s.size, pb.d.shape[-1])}")
    tau, _ = recompute_torques(pb, u_full, x, eta)
    filed = np.concatenate([np.asarray(doc["torques"][n], dtype=float) for n in names], axis=1)
    err = np.abs(tau - filed) / pb.limits[None, :]
    if err.max() > CONSISTENCY_RTOL:
        p, j = (int(v) for v in np.unravel_index(int(np.argmax(err)), err.shape))
        raise ResultFileError(
            f"result.torques: {pb.index.labels[j]} at s={s[p]:.6g} is {filed[p, j]:.6g} N·m "
            f"in the file but {tau[p, j]:.6g} N·m by the scenario's own dynamics (an "
            "edited file?)"
        )
    if isinstance(cc, dict) and un is not None:
        _recheck_smooth(doc, pb, un, x, eta)
    elif isinstance(cc, dict) and "internal_wrenches" in doc and "internal_wrenches_end" in doc:
        _recheck(doc, cc, pb, u, x, names)


def _recheck(
    doc: dict[str, Any], cc: dict[str, Any], pb: Any, u: np.ndarray, x: np.ndarray, names: list
) -> None:
    """The file's continuous-time check, run again on its motion: a ``passed`` that the
    motion does not earn (an edited ``max_ratio``) is refused."""
    from ..planning.continuous import check_rows

    sc = pb.scenario
    try:
        F_int = np.concatenate(
            [np.asarray(doc["internal_wrenches"][n], dtype=float) for n in names], axis=1
        )
        F_end = np.concatenate(
            [np.asarray(doc["internal_wrenches_end"][n], dtype=float) for n in names], axis=1
        )
        torques = np.stack([np.asarray(doc["torques"][n], dtype=float) for n in names])
        wrenches = np.stack([np.asarray(doc["wrenches"][n], dtype=float) for n in names])
    except (KeyError, TypeError, ValueError) as exc:
        raise ResultFileError(f"result.internal_wrenches: unreadable ({exc})") from None
    if F_int.shape != (pb.N, pb.index.nw) or F_end.shape != (pb.N - 1, pb.index.nw):
        raise ResultFileError("result.internal_wrenches: wrong shape for the grid")
    limits = doc.get("limits")
    enforced = isinstance(limits, dict) and any(
        isinstance(v, dict) and v.get("enforced") for v in limits.values()
    )
    tol = sc.planner.tolerance
    worst, _ = check_rows(
        pb, u, x, torques, wrenches, F_int, F_end, sc.planner.check_samples, tol, None, enforced
    )
    ratio = float(worst.max(initial=0.0))
    if ratio > 1.0 + tol + 1e-6:
        raise ResultFileError(
            f"result.continuous_check: passed, but the motion needs {ratio:.6g} x a limit "
            f"between grid points (tolerance {tol:g}; an edited file?)"
        )


def _recheck_smooth(doc: dict[str, Any], pb: Any, un: np.ndarray, x: np.ndarray, eta) -> None:
    """A smooth plan's continuous-time check (jerk and torque rate too), run again."""
    from ..planning.continuous_smooth import check_smooth

    limits = doc.get("limits")
    enforced = isinstance(limits, dict) and any(
        isinstance(v, dict) and v.get("enforced") for v in limits.values()
    )
    pl = pb.scenario.planner
    worst, _ = check_smooth(pb, x, un, eta, pl.check_samples, enforced)
    ratio = float(worst.max(initial=0.0))
    if ratio > 1.0 + pl.tolerance + 1e-6:
        raise ResultFileError(
            f"result.continuous_check: passed, but the motion needs {ratio:.6g} x a limit "
            f"(tolerance {pl.tolerance:g}; an edited file?)"
        )
