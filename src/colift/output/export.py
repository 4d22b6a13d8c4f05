"""A feasible plan sampled in time at a controller rate, and the files it is written to.

:func:`sample_plan` follows the plan exactly (:mod:`colift.continuous`): on interval
``k = [s_k, s_{k+1}]``, entered at ``t_k`` with ``ṡ_k``, the path acceleration is the
plan's constant ``s̈ = u_k``, so

``ṡ(t) = ṡ_k + u_k (t − t_k)``,  ``s(t) = s_k + ṡ_k (t − t_k) + u_k (t − t_k)²/2``;

``q`` is the exact inverse kinematics at ``s(t)``, ``q̇ = q′ṡ``, ``q̈ = q′s̈ + q″ṡ²``, and
the torques are Pinocchio's inverse dynamics at that ``s`` with the plan's load
distribution between grid points, ``F_int(s) = P(s)[(1 − f)F_k + f F_end_k]``. A sample
that falls on a grid point belongs to the interval that starts there (``s̈`` steps at
grid points); the last sample, at ``t = T`` and ``s = 1``, belongs to the last interval.

Sample times (the rule the tests check): ``t_i = i / rate`` for ``i = 0 … ⌊T·rate⌋``,
then ``T`` itself, so there are ``⌊T·rate⌋ + 2`` samples; when ``T`` lies within
``MERGE_S`` (1 ns) of the last ``i / rate`` (``T·rate`` is an integer), that sample is
moved to ``T`` exactly instead and there are ``⌊T·rate⌋ + 1``. Either way the first
sample is ``t = 0, s = 0`` and the last ``t = T, s = 1``.

Writers: :func:`to_csv` (one row per sample), :func:`to_npz_bytes` (the same arrays)
and :func:`to_joint_trajectory` (one ROS 2 ``trajectory_msgs/JointTrajectory``-shaped
document per robot); :func:`write_export` picks one by the file's extension.
"""

from __future__ import annotations

import io
import json
import logging
import math
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np

from ..core.payload import Payload
from ..errors import ColiftError, ResultFileError
from ..files import atomic_write_bytes
from ..planning.continuous import motion_at
from ..planning.continuous_smooth import EDGE, smooth_motion
from ..planning.result import PlanResult
from ..problem.points import points_of
from ..problem.problem import build_problem
from ..results.consistency import check_plan_consistency
from ..results.document import scenario_of, validate_result
from ..scenario import Scenario
from ..topp.smooth import smooth_at, smooth_fractions

log = logging.getLogger(__name__)

__all__ = [
    "DEFAULT_RATE",
    "FORMATS",
    "MAX_RATE",
    "MAX_SAMPLES",
    "ExportError",
    "PlanNotFeasibleError",
    "Trajectory",
    "check_rate",
    "csv_columns",
    "encode",
    "export_format",
    "sample_at",
    "sample_plan",
    "sample_times",
    "to_csv",
    "to_joint_trajectory",
    "to_npz_bytes",
    "write_export",
]

#: the default controller rate [Hz]
DEFAULT_RATE = 500.0
#: the highest rate accepted [Hz]
MAX_RATE = 100_000.0
#: ``⌊T·rate⌋`` above this is refused (memory and file size)
MAX_SAMPLES = 2_000_000
#: ``T`` this close to the last ``i / rate`` replaces that sample instead of adding one [s]
MERGE_S = 1e-9
#: samples evaluated per batch of kinematics and dynamics (bounds the memory)
CHUNK = 20_000
#: extensions of ``--out`` and the format each selects
FORMATS = {".csv": "csv", ".npz": "npz", ".json": "json"}


class ExportError(ColiftError, ValueError):
    """An export request is malformed (rate, sample count, file extension)."""


class PlanNotFeasibleError(ResultFileError):
    """The result is not a feasible plan (``status`` other than ``"ok"``): nothing to export."""


@dataclass(frozen=True)
class Trajectory:
    """A plan sampled in time. ``M`` samples, ``n`` robots, ``nj`` joints each, ``w``
    wrench components.

    ``t``, ``s``, ``sdot``, ``sddot`` (M,) [s, -, 1/s, 1/s²]; ``q``, ``qd``, ``qdd``
    (n, M, nj) [rad, rad/s, rad/s²]; ``tau`` (n, M, nj) [N·m]; ``wrench`` and
    ``internal`` (n, M, w): the wrench each robot applies to the panel and its internal
    part, world axes [N, N·m]; ``panel`` (M, k): the panel pose, its columns named by
    ``panel_columns`` (the robots' kind: e.g. ``panel.x, panel.y, panel.theta`` [m, m,
    rad]). ``robots`` are the robot names and ``joint_names[i]`` robot ``i``'s joints
    (``NAME.joint1`` …).
    """

    rate: float
    traversal_time: float
    scenario: str
    strategy: str
    robots: tuple[str, ...]
    joint_names: tuple[tuple[str, ...], ...]
    t: np.ndarray
    s: np.ndarray
    sdot: np.ndarray
    sddot: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray
    tau: np.ndarray
    wrench: np.ndarray
    internal: np.ndarray
    panel: np.ndarray
    #: the names of ``panel``'s columns (``panel.x`` …), as the robots' kind gives them
    panel_columns: tuple[str, ...] = ()
    #: a smooth plan's joint jerk [rad/s³] and torque rate [N·m/s] (n, M, nj), within
    #: 10⁻³ of an interval of each sample (issue 20); ``None`` for a time-optimal plan
    qddd: np.ndarray | None = None
    tau_dot: np.ndarray | None = None

    @property
    def samples(self) -> int:
        return int(self.t.shape[0])


def check_rate(rate: Any, T: float | None = None, field: str = "rate") -> float:
    """``rate`` as a float in ``(0, MAX_RATE]``, and (with ``T``) a bounded sample count.

    Raises
    ------
    ExportError
        Naming ``field``, the value and the limit.
    """
    try:
        r = float(rate)
    except (TypeError, ValueError):
        raise ExportError(f"{field}: must be a number in Hz, got {rate!r}") from None
    if not (math.isfinite(r) and 0.0 < r <= MAX_RATE):
        raise ExportError(
            f"{field}: must be a finite rate > 0 and <= {MAX_RATE:g} Hz, got {rate!r}"
        )
    if T is not None and math.floor(T * r) > MAX_SAMPLES:
        raise ExportError(
            f"{field}: {r:g} Hz over T = {T:.6g} s gives {math.floor(T * r)} samples, more "
            f"than the limit {MAX_SAMPLES}"
        )
    return r


def sample_times(T: float, rate: float) -> np.ndarray:
    """The sample times of the module's rule: ``i / rate`` for ``i = 0 … ⌊T·rate⌋``, and ``T``."""
    m = math.floor(T * rate)
    t = np.arange(m + 1, dtype=float) / rate
    if T - t[-1] <= MERGE_S:
        t[-1] = T
        return t
    return np.append(t, T)


@dataclass(frozen=True)
class _Plan:
    """What the sampling needs from a result document or a :class:`PlanResult`."""

    scenario: Scenario
    strategy: str
    s: np.ndarray
    sdot: np.ndarray
    u: np.ndarray
    t: np.ndarray
    F_lo: np.ndarray  # (N − 1, 3n)
    F_hi: np.ndarray  # (N − 1, 3n)
    u_nodes: np.ndarray | None = None  # a smooth plan's s̈ at the nodes (issue 20)


def _not_ok(status: Any, message: Any) -> PlanNotFeasibleError:
    return PlanNotFeasibleError(
        f"result.status: only feasible plans can be exported, got {status!r}"
        + (f" ({' '.join(str(message).split())})" if message else "")
    )


def _from_result(res: PlanResult) -> _Plan:
    if res.status != "ok":
        raise _not_ok(res.status, res.message)
    nw = res.scenario.index.nw
    N = res.s.shape[0]
    F = res.internal.transpose(1, 0, 2).reshape(N, nw)
    return _Plan(
        scenario=res.scenario,
        strategy=res.strategy,
        s=np.asarray(res.s, dtype=float),
        sdot=np.asarray(res.sdot, dtype=float),
        u=np.asarray(res.sddot, dtype=float),
        t=np.asarray(res.t, dtype=float),
        F_lo=F[:-1],
        F_hi=res.internal_end.transpose(1, 0, 2).reshape(N - 1, nw),
        u_nodes=res.sddot_nodes,
    )


def _from_doc(doc: dict[str, Any]) -> _Plan:
    if not isinstance(doc, dict):
        raise ResultFileError("result: not a colift result object")
    if doc.get("status") != "ok":
        raise _not_ok(doc.get("status"), doc.get("message"))
    validate_result(doc)
    check_plan_consistency(doc)
    sc = scenario_of(doc)
    names = [r.name for r in sc.robots]
    N = int(doc["grid"])

    def stack(key: str, rows: int) -> np.ndarray:  # (rows, w·n), robot-major
        a = np.array([doc[key][nm] for nm in names], dtype=float)  # (n, rows, w)
        return a.transpose(1, 0, 2).reshape(rows, sc.index.nw)

    F = stack("internal_wrenches", N)
    if doc.get("internal_wrenches_end") is not None:
        F_hi = stack("internal_wrenches_end", N - 1)
    elif doc["strategy"] in ("none", "fuzzy"):
        F_hi = F[1:]  # their internal wrench depends on s only: the next node's
    else:
        raise ResultFileError(
            "result.internal_wrenches_end: missing (a schema-1 result); plan it again to "
            f"export a {doc['strategy']!r} plan"
        )
    return _Plan(
        scenario=sc,
        strategy=str(doc["strategy"]),
        s=np.asarray(doc["s"], dtype=float),
        sdot=np.asarray(doc["sdot"], dtype=float),
        u=np.asarray(doc["sddot"], dtype=float),
        t=np.asarray(doc["t"], dtype=float),
        F_lo=F[:-1],
        F_hi=F_hi,
        u_nodes=None if doc.get("sddot_nodes") is None else np.asarray(doc["sddot_nodes"], float),
    )


def _path_state(p: _Plan, ts: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Interval ``k``, fraction ``f`` and ``s`` at each time: the plan's constant ``s̈``
    (a smooth plan's: :func:`~colift.topp.smooth.smooth_fractions`)."""
    s, t = p.s, p.t
    N = s.shape[0]
    if p.u_nodes is not None:
        k, f = smooth_fractions(s, p.sdot**2, p.u_nodes, t, ts)
        return k, f, np.maximum.accumulate(s[k] + f * (s[k + 1] - s[k]))
    k = np.clip(np.searchsorted(t, ts, side="right") - 1, 0, N - 2)
    tau = np.maximum(ts - t[k], 0.0)
    sq = s[k] + p.sdot[k] * tau + 0.5 * p.u[k] * tau * tau
    sq = np.clip(sq, s[k], s[k + 1])  # rounding only: the profile ends each interval at s_{k+1}
    sq[ts >= t[-1]] = s[-1]  # at t = T, s = 1 exactly
    sq = np.maximum.accumulate(sq)
    f = (sq - s[k]) / (s[k + 1] - s[k])
    return k, f, sq


def sample_plan(plan: dict[str, Any] | PlanResult, rate: float = DEFAULT_RATE) -> Trajectory:
    """Sample a feasible plan (a result document as :func:`~colift.result_io.read_result`
    returns, or a :class:`~colift.plan.PlanResult`) at ``rate`` Hz.

    The sample times follow the module's rule (``⌊T·rate⌋ + 1`` samples at ``i/rate``
    plus the end point ``T`` unless ``T·rate`` is an integer); the motion at each is
    the plan's own (:func:`colift.continuous.motion_at`).

    Raises
    ------
    PlanNotFeasibleError
        If the plan's status is not ``"ok"``.
    ExportError
        If ``rate`` is not in ``(0, MAX_RATE]`` or gives more than ``MAX_SAMPLES`` samples.
    ResultFileError
        If the document is malformed.
    """
    p = _from_result(plan) if isinstance(plan, PlanResult) else _from_doc(plan)
    T = float(p.t[-1])
    r = check_rate(rate, T)
    return _sample(p, sample_times(T, r), r)


def sample_at(
    plan: dict[str, Any] | PlanResult, ts: np.ndarray, payload: Payload | None = None
) -> Trajectory:
    """The plan's motion at the times ``ts`` [s] (non-decreasing, clipped to ``[0, T]``).

    The same motion as :func:`sample_plan`; ``rate`` of the result is NaN. MuJoCo's
    replay (:func:`colift.simulate.simulate`) uses it at every simulation step.

    ``payload`` (default: the scenario's own panel): the same motion ``s(t)`` and
    internal wrench ``F_int`` with that panel carried, so the torques and wrenches are
    its own, ``τ = ID + Jᵀ(W⁺F₀(payload) + F_int)`` (issue 19).
    """
    p = _from_result(plan) if isinstance(plan, PlanResult) else _from_doc(plan)
    if payload is not None:
        p = replace(p, scenario=p.scenario.carrying(payload))
    ts = np.clip(np.asarray(ts, dtype=float), 0.0, float(p.t[-1]))
    if ts.ndim != 1 or ts.size == 0 or np.any(np.diff(ts) < 0):
        raise ExportError("times: must be a non-empty, non-decreasing 1-D array")
    return _sample(p, ts, math.nan)


def _sample(p: _Plan, ts: np.ndarray, r: float) -> Trajectory:
    T = float(p.t[-1])
    k, f, sq = _path_state(p, ts)
    log.info("export: sampling %d times", ts.shape[0])
    x = p.sdot**2
    parts = []
    rates = []
    for lo in range(0, ts.shape[0], CHUNK):
        sl = slice(lo, lo + CHUNK)
        pts = points_of(build_problem(p.scenario, sq[sl]))
        if p.u_nodes is None:
            parts.append(motion_at(pts, k[sl], f[sl], p.s, p.u, x, p.F_lo, p.F_hi))
            continue
        xq, uq, _ = smooth_at(p.s, x, p.u_nodes, k[sl], f[sl])
        F = np.concatenate([p.F_lo, p.F_hi[-1:]])
        z = np.zeros(p.s.shape[0] - 1)
        parts.append(motion_at(pts, k[sl], f[sl], p.s, z, x, F[:-1], F[1:], state=(uq, xq)))
        rates.append(_smooth_rates(p, x, k[sl], f[sl]))

    def cat(name: str, axis: int) -> np.ndarray:
        return np.concatenate([getattr(m, name) for m in parts], axis=axis)

    robots = tuple(rob.name for rob in p.scenario.robots)
    traj = Trajectory(
        rate=r,
        traversal_time=T,
        scenario=p.scenario.name,
        strategy=p.strategy,
        robots=robots,
        joint_names=tuple(
            tuple(p.scenario.index.labels[sl]) for sl in p.scenario.index.joint_slices
        ),
        t=ts,
        s=sq,
        sdot=cat("sdot", 0),
        sddot=cat("sddot", 0),
        q=cat("q", 1),
        qd=cat("qd", 1),
        qdd=cat("qdd", 1),
        tau=cat("torques", 1),
        wrench=cat("wrenches", 1),
        internal=cat("internal", 1),
        panel=panel_poses(p.scenario, sq),
        panel_columns=panel_columns(p.scenario),
        qddd=np.concatenate([r[0] for r in rates], axis=1) if rates else None,
        tau_dot=np.concatenate([r[1] for r in rates], axis=1) if rates else None,
    )
    for name in ("sdot", "q", "qd", "qdd", "tau", "wrench"):
        if not np.all(np.isfinite(getattr(traj, name))):
            raise ExportError(f"{name}: the sampled motion is not finite (a malformed plan?)")
    return traj


def _smooth_rates(p: _Plan, x: np.ndarray, k: np.ndarray, f: np.ndarray) -> tuple[Any, Any]:
    """A smooth plan's joint jerk and torque rate (n, M, nj) at the samples, by the
    check's own evaluation (:func:`~colift.planning.continuous_smooth.smooth_motion`)
    within ``EDGE`` of the interval (the differences stay inside it)."""
    pb = build_problem(p.scenario, p.s)
    F = np.concatenate([p.F_lo, p.F_hi[-1:]])
    fe = np.clip(f, EDGE, 1.0 - EDGE)
    sm = smooth_motion(pb, x, np.asarray(p.u_nodes), F, k, fe)
    ix = p.scenario.index
    return ix.robot_major(sm.qddd), ix.robot_major(sm.tau_dot)


def panel_poses(sc: Scenario, s: np.ndarray) -> np.ndarray:
    """The panel frame's pose at ``s`` in its kind's columns (:func:`panel_columns`)."""
    return sc.kind.panel_pose(sc, np.asarray(s, dtype=float))


def panel_columns(sc: Scenario) -> tuple[str, ...]:
    """The CSV columns of the panel pose: ``panel.x, panel.y, …`` as the kind names them."""
    return tuple(f"panel.{c}" for c in sc.kind.pose_columns)


_QUANTITIES = (("q", "q"), ("qd", "qd"), ("qdd", "qdd"), ("tau", "tau"))


def _quantities(traj: Trajectory) -> tuple[tuple[str, str], ...]:
    """Per joint: ``q qd qdd tau``, and a smooth plan's ``qddd tau_dot`` (issue 20)."""
    smooth = (("qddd", "qddd"), ("tau_dot", "tau_dot")) if traj.qddd is not None else ()
    return _QUANTITIES + smooth


def csv_columns(traj: Trajectory) -> list[str]:
    """The CSV header: ``t, s, sdot``, per robot and joint ``.q .qd .qdd .tau`` (and a
    smooth plan's ``.qddd .tau_dot``), the panel."""
    cols = ["t", "s", "sdot"]
    for names in traj.joint_names:
        for jn in names:
            cols.extend(f"{jn}.{suffix}" for _, suffix in _quantities(traj))
    return cols + list(traj.panel_columns)


def _table(traj: Trajectory) -> np.ndarray:
    cols = [traj.t, traj.s, traj.sdot]
    for i in range(len(traj.robots)):
        for j in range(len(traj.joint_names[i])):
            cols.extend(getattr(traj, attr)[i, :, j] for attr, _ in _quantities(traj))
    cols.extend(traj.panel.T)
    return np.column_stack(cols)


def to_csv(traj: Trajectory) -> str:
    """One header line and one row per sample; numbers with 17 significant digits."""
    buf = io.StringIO()
    np.savetxt(
        buf,
        _table(traj),
        fmt="%.17g",
        delimiter=",",
        comments="",
        header=",".join(csv_columns(traj)),
    )
    return buf.getvalue()


def to_npz_bytes(traj: Trajectory) -> bytes:
    """An ``.npz`` archive of the arrays (no pickles; load with ``np.load``).

    Keys: ``t, s, sdot, sddot`` (M,); ``q, qd, qdd, tau`` (n, M, nj); ``wrench,
    internal`` (n, M, w); ``panel`` (M, k); ``robots`` (n,) and ``joint_names`` (n, nj)
    strings; ``rate_hz`` and ``traversal_time`` scalars.
    """
    buf = io.BytesIO()
    np.savez_compressed(
        buf,
        t=traj.t,
        s=traj.s,
        sdot=traj.sdot,
        sddot=traj.sddot,
        q=traj.q,
        qd=traj.qd,
        qdd=traj.qdd,
        tau=traj.tau,
        wrench=traj.wrench,
        internal=traj.internal,
        panel=traj.panel,
        robots=np.array(traj.robots, dtype=str),
        joint_names=np.array(traj.joint_names, dtype=str),
        rate_hz=np.float64(traj.rate),
        traversal_time=np.float64(traj.traversal_time),
        **({} if traj.qddd is None else {"qddd": traj.qddd, "tau_dot": traj.tau_dot}),
    )
    return buf.getvalue()


def _duration(t: float) -> dict[str, int]:
    """``builtin_interfaces/Duration``: whole seconds and ``0 ≤ nanosec < 10⁹``."""
    sec, nanosec = divmod(int(round(t * 1e9)), 1_000_000_000)
    return {"sec": int(sec), "nanosec": int(nanosec)}


def to_joint_trajectory(traj: Trajectory) -> dict[str, Any]:
    """One ``trajectory_msgs/JointTrajectory``-shaped document per robot.

    ``{"format": "colift JointTrajectory", "rate_hz", "traversal_time", "scenario",
    "strategy", "trajectories": [{"robot", "joint_names", "points": [{"positions",
    "velocities", "accelerations", "effort", "time_from_start": {"sec", "nanosec"}}]}]}``.
    Apart from ``robot``, each entry has the message's own field names.
    """
    stamps = [_duration(float(v)) for v in traj.t]
    out = []
    for i, name in enumerate(traj.robots):
        q, qd, qdd, tau = (getattr(traj, a)[i].tolist() for a in ("q", "qd", "qdd", "tau"))
        out.append(
            {
                "robot": name,
                "joint_names": list(traj.joint_names[i]),
                "points": [
                    {
                        "positions": q[m],
                        "velocities": qd[m],
                        "accelerations": qdd[m],
                        "effort": tau[m],
                        "time_from_start": stamps[m],
                    }
                    for m in range(traj.samples)
                ],
            }
        )
    return _jt_meta(traj) | {"trajectories": out}


def _jt_meta(traj: Trajectory) -> dict[str, Any]:
    return {
        "format": "colift JointTrajectory",
        "rate_hz": traj.rate,
        "traversal_time": traj.traversal_time,
        "scenario": traj.scenario,
        "strategy": traj.strategy,
    }


def _point_format(nj: int) -> str:
    """The JSON of one trajectory point with ``nj`` joints (``str.format`` template)."""
    arr = "[" + ",".join(["{!r}"] * nj) + "]"
    return (
        f'{{{{"positions":{arr},"velocities":{arr},"accelerations":{arr},"effort":{arr},'
        '"time_from_start":{{"sec":{:d},"nanosec":{:d}}}}}'
    )


def _joint_trajectory_json(traj: Trajectory) -> bytes:
    """``json.dumps(to_joint_trajectory(traj))`` (compact) without the per-point dicts."""
    head = json.dumps(_jt_meta(traj), separators=(",", ":"))[:-1]
    stamps = [_duration(float(v)) for v in traj.t]
    parts = [head, ',"trajectories":[']
    for i, name in enumerate(traj.robots):
        meta = json.dumps(
            {"robot": name, "joint_names": list(traj.joint_names[i])}, separators=(",", ":")
        )
        parts.append(("," if i else "") + meta[:-1] + ',"points":[')
        rows = np.concatenate([traj.q[i], traj.qd[i], traj.qdd[i], traj.tau[i]], axis=1)
        point = _point_format(traj.q.shape[2])
        parts.append(
            ",".join(
                point.format(*row, st["sec"], st["nanosec"])
                for row, st in zip(rows.tolist(), stamps, strict=True)
            )
        )
        parts.append("]}")
    parts.append("]}\n")
    return "".join(parts).encode("utf-8")


def export_format(path: str | Path, field: str = "out", fmt: str | None = None) -> str:
    """The format: ``fmt`` if given (``csv``, ``npz`` or ``json``), else the one selected
    by the extension of ``path``; never a directory."""
    if Path(path).is_dir():
        raise ExportError(
            f"{field}: {str(path)!r} is a directory; give a file name, e.g. "
            f"{str(Path(path) / 'plan.csv')!r}"
        )
    if fmt is not None:
        if fmt not in FORMATS.values():
            raise ExportError(f"format: must be one of {', '.join(FORMATS.values())}, got {fmt!r}")
        return fmt
    ext = Path(path).suffix.lower()
    if ext not in FORMATS:
        raise ExportError(
            f"{field}: {str(path)!r} must end in {', '.join(FORMATS)} (the extension "
            f"chooses the format; --format csv|npz|json chooses it for any path, e.g. "
            f"/dev/stdout), got {ext or 'no extension'!r}"
        )
    return FORMATS[ext]


def encode(traj: Trajectory, fmt: str) -> bytes:
    """The file contents of ``traj`` in format ``fmt`` (``csv``, ``npz``, ``json``)."""
    if fmt == "csv":
        return to_csv(traj).encode("utf-8")
    if fmt == "npz":
        return to_npz_bytes(traj)
    if fmt == "json":
        return _joint_trajectory_json(traj)
    raise ExportError(f"format: must be one of {', '.join(FORMATS.values())}, got {fmt!r}")


def write_export(
    path: str | Path, traj: Trajectory, field: str = "out", fmt: str | None = None
) -> str:
    """Write ``traj`` atomically in ``fmt`` (default: by ``path``'s extension); returns
    the format."""
    fmt = export_format(path, field, fmt)
    atomic_write_bytes(path, encode(traj, fmt))
    return fmt
