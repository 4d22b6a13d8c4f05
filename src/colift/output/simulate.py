"""Independent verification of a plan in MuJoCo (≥ 4.0.1).

The robot kind builds the scene (:meth:`~colift.robots.base.RobotKind.replay`): its
arms from the scenario's own models, the panel a body with its mass properties, each
tool equality-welded to the panel's grasp, one motor per joint. The plan's joint
torques are replayed as motor commands at every step, sampled from the plan's
continuous motion (:func:`colift.output.export.sample_at`: the torques at ``s(t)`` with
the interval's constant ``s̈``, exactly what ``colift export`` writes), with optional
joint PD feedback about the planned ``q(t)``, ``q̇(t)``. MuJoCo's own dynamics (not
Pinocchio, not colift's coefficients) then move the closed chain, and colift measures
how far the panel strays from the path's pose at ``s(t)``.

A plan that holds a set of payloads (issue 19) is replayed with one of them
(``payload``; default the nominal): the scene's panel body has that payload's mass, COM
and inertia, and the commands are the plan's motion and internal wrench with that
payload's panel wrench, ``τ = ID + Jᵀ(W⁺F₀(payload) + F_int)``: what a controller that
knows the payload would command. :func:`simulate_payloads` replays every one.

The scene also carries the clearance check's own bodies as geoms that take no part in
the physics, and MuJoCo measures the check's pairs at the recorded steps
(:mod:`colift.output.contacts`): the verdict's ``contacts`` row.
"""

from __future__ import annotations

import logging
import math
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field, replace
from typing import Any, Literal

import mujoco
import numpy as np

from ..core.payload import Payload
from ..errors import ColiftError, ResultFileError, RobotModelError
from ..planning.clearance import pairs_of
from ..results.consistency import check_plan_consistency
from ..results.document import scenario_of
from ..robots.base import Replay
from ..scenario import Scenario
from .contacts import Contacts, measure_contacts
from .export import Trajectory, sample_at

__all__ = [
    "MAX_SIM_STEPS",
    "MAX_TIME_SCALE",
    "SimResult",
    "SimSettings",
    "Thresholds",
    "payload_to_replay",
    "simulate",
    "simulate_payloads",
]

log = logging.getLogger(__name__)

#: the most MuJoCo steps one replay may take: 200 000 steps, i.e. a simulated duration
#: ``T / time_scale`` of at most 100 s at the default 0.5 ms step (a few seconds of CPU)
MAX_SIM_STEPS = 200_000
#: the fastest replay accepted (``time_scale``); beyond it the torques act for too
#: short a time to mean anything
MAX_TIME_SCALE = 1000.0


@dataclass(frozen=True)
class SimSettings:
    """Simulation settings (README, "Simulation", gives the reasons).

    ``solref``/``solimp`` make the welds stiff: a time constant of 1 ms (the smallest
    ``refsafe`` allows at a 0.5 ms step) and an impedance near 1. ``kp``/``kd`` are the
    PD gains per joint, shoulder first; where their length is not the arms' joint count,
    the robots' kind's own gains apply (:attr:`~colift.robots.base.RobotKind.pd_gains`).
    ``contacts``: the scene carries the clearance check's bodies as detection-only
    geoms and the replay reports MuJoCo's distances of the check's pairs
    (:mod:`colift.output.contacts`); they change nothing else.
    """

    timestep: float = 5e-4
    solref: tuple[float, float] = (0.001, 1.0)
    solimp: tuple[float, float, float, float, float] = (0.99, 0.999, 0.0001, 0.5, 2.0)
    feedback: Literal["none", "pd"] = "none"
    kp: tuple[float, float, float] = (8000.0, 6000.0, 600.0)  # [N·m/rad]
    kd: tuple[float, float, float] = (300.0, 200.0, 20.0)  # [N·m·s/rad]
    time_scale: float = 1.0  # >1 replays the same torques faster (a negative control)
    record_every: int = 4
    #: measure the clearance check's pairs on the replay (:mod:`colift.output.contacts`)
    contacts: bool = True

    def __post_init__(self) -> None:
        for name in ("timestep", "time_scale"):
            v = getattr(self, name)
            if not (isinstance(v, int | float) and math.isfinite(v) and v > 0):
                raise ColiftError(f"simulate.{name}: must be a positive number, got {v!r}")
        if self.time_scale > MAX_TIME_SCALE:
            raise ColiftError(
                f"simulate.time_scale: must be at most {MAX_TIME_SCALE:g}, got {self.time_scale!r}"
            )
        if self.feedback not in ("none", "pd"):
            raise ColiftError(f"simulate.feedback: must be 'none' or 'pd', got {self.feedback!r}")
        if not (isinstance(self.record_every, int) and self.record_every >= 1):
            raise ColiftError(
                f"simulate.record_every: must be an integer >= 1, got {self.record_every!r}"
            )
        if not isinstance(self.contacts, bool):
            raise ColiftError(f"simulate.contacts: must be true or false, got {self.contacts!r}")


@dataclass(frozen=True)
class Thresholds:
    """Pass/fail limits of the verdict."""

    position_mm: float
    angle_deg: float
    torque_overshoot: float = 1e-6  # requested |τ|/U may exceed 1 by this much

    @staticmethod
    def for_feedback(feedback: str, plan_tolerance: float = 0.0) -> Thresholds:
        """The verdict's limits; feed-forward torques may exceed their limits by the
        tolerance the plan was accepted with (its continuous-time check), plus 1e-6."""
        if feedback == "none":
            return Thresholds(5.0, 0.5, 1e-6 + plan_tolerance)
        return Thresholds(1.0, 0.1, 0.05)


@dataclass(frozen=True)
class SimResult:
    """Verdict and time series of one replay."""

    passed: bool
    checks: dict[str, dict[str, Any]]
    final_state: dict[str, float]
    series: dict[str, Any] = field(repr=False)
    settings: SimSettings = field(default_factory=SimSettings)
    #: MuJoCo's own warnings during the replay (e.g. "the simulation is unstable")
    warnings: tuple[str, ...] = ()
    #: the panel carried (its mass, COM and inertia) and its index in the plan's
    #: payloads (``None``: a payload outside the plan's set)
    payload: Payload | None = None
    index: int | None = None
    #: MuJoCo's distances of the clearance check's pairs (``None``: not measured, or
    #: no pair)
    contacts: Contacts | None = None


@contextmanager
def _mujoco_warnings() -> Iterator[list[str]]:
    """Collect MuJoCo's warnings instead of letting it write ``MUJOCO_LOG.TXT``.

    Without a user handler MuJoCo appends each warning to ``MUJOCO_LOG.TXT`` in the
    current directory and prints it; with one it only calls the handler.
    """
    caught: list[str] = []
    previous = mujoco.get_mju_user_warning()

    def handler(msg: str) -> None:
        caught.append(" ".join(str(msg).split()))
        log.info("MuJoCo: %s", caught[-1])

    mujoco.set_mju_user_warning(handler)
    try:
        yield caught
    finally:
        mujoco.set_mju_user_warning(previous)


def _array(doc: dict[str, Any], key: str, names: list[str]) -> np.ndarray:
    try:
        return np.array([doc[key][n] for n in names], dtype=float)
    except (KeyError, TypeError, ValueError) as exc:
        raise ResultFileError(f"result.{key}: missing or malformed ({exc})") from None


def _gains(given: tuple[float, ...], default: tuple[float, ...], nj: int) -> np.ndarray:
    """``given`` if it has one gain per joint, else the kind's ``default`` (its mean on
    every joint where that does not fit either)."""
    g = np.asarray(given if len(given) == nj else default, dtype=float)
    return g if g.shape == (nj,) else np.full(nj, float(g.mean()))


@dataclass(frozen=True)
class _Drive:
    """What the replay commands at each of its ``steps + 1`` instants ``times``."""

    q0: list[np.ndarray]  # each robot's joints at the start, (nj,)
    times: np.ndarray  # (steps + 1,) [s] on the replay's clock
    motion: Trajectory  # the plan's motion at ``times``
    mid: Trajectory  # … and half a step later
    tau_ff: np.ndarray  # (steps + 1, n, nj): the plan's mean torque over each step
    q_ref: np.ndarray | None  # (steps + 1, n, nj) with PD feedback
    v_ref: np.ndarray | None
    record: np.ndarray  # the steps recorded


def _drive(doc: dict[str, Any], names: list[str], st: SimSettings, payload: Payload) -> _Drive:
    """The replay's clock and commands, from the plan's own continuous motion."""
    t_plan = np.asarray(doc["t"], dtype=float) / st.time_scale
    if not (np.all(np.isfinite(t_plan)) and np.all(np.diff(t_plan) > 0)):
        raise ResultFileError("result.t: must be finite and increasing")
    q_plan = _array(doc, "q", names)  # (n, N, nj)
    T = float(t_plan[-1])
    steps = int(math.ceil(T / st.timestep))
    if steps > MAX_SIM_STEPS:
        raise ColiftError(
            f"simulate.time_scale: {st.time_scale!r} would simulate "
            f"{T:.6g} s (T = {T * st.time_scale:.6g} s / time_scale), more than the limit of "
            f"{MAX_SIM_STEPS * st.timestep:g} s ({MAX_SIM_STEPS} steps of "
            f"{st.timestep * 1e3:g} ms)"
        )
    times = np.minimum(np.arange(steps + 1) * st.timestep, T)
    # the plan's own continuous motion at every step (colift.continuous: exact IK and
    # dynamics between grid points, the interval's s̈): what `colift export` writes and
    # the continuous-time check verifies; on a k-times faster clock (time_scale) the
    # same torques act k times sooner
    mo = sample_at(doc, times * st.time_scale, payload)
    # the command held over step [t, t + h] is the plan's mean torque over it
    # (Simpson's rule; the torque at t alone lags by h/2, measured: 4.1 mm instead
    # of 0.6 mm on `curve` at 501 points)
    mid = sample_at(doc, np.minimum(times + 0.5 * st.timestep, T) * st.time_scale, payload)
    end = sample_at(doc, np.minimum(times + st.timestep, T) * st.time_scale, payload)
    tau_ff = ((mo.tau + 4.0 * mid.tau + end.tau) / 6.0).transpose(1, 0, 2)  # (steps+1, n, nj)
    pd = st.feedback == "pd"
    return _Drive(
        q0=[q_plan[i, 0] for i in range(len(names))],
        times=times,
        motion=mo,
        mid=mid,
        tau_ff=tau_ff,
        q_ref=mo.q.transpose(1, 0, 2) if pd else None,
        v_ref=mo.qd.transpose(1, 0, 2) * st.time_scale if pd else None,
        record=np.flatnonzero(
            (np.arange(steps + 1) % st.record_every == 0) | (np.arange(steps + 1) == steps)
        ),
    )


@dataclass
class _Run:
    """What one replay recorded."""

    rec: dict[str, list[Any]]
    geoms: list[tuple[np.ndarray, np.ndarray]]  # the contact geoms' poses when recorded
    max_req: float = 0.0  # the largest requested |τ|/U
    sat_steps: int = 0  # steps with a request beyond a limit
    mujoco_warnings: int = 0  # MuJoCo's warning count


def _run(rp: Replay, sc: Scenario, st: SimSettings, drive: _Drive) -> _Run:
    """The replay loop: the commands (with PD feedback about the plan) step by step,
    the panel and the welds' wrenches recorded at the steps ``drive.record``."""
    model, data = rp.model, rp.data
    U = np.array([r.torque_limits for r in sc.robots])
    nj = drive.tau_ff.shape[2]
    kp = _gains(tuple(st.kp), sc.kind.pd_gains[0], nj)
    kd = _gains(tuple(st.kd), sc.kind.pd_gains[1], nj)
    run = _Run({k: [] for k in ("panel", "q", "tau_req", "F_sim", "F_int_sim")}, [])
    g = rp.contact_geoms
    recording = set(drive.record.tolist())
    steps = drive.times.shape[0] - 1
    for step in range(steps + 1):
        tau = drive.tau_ff[step].copy()
        if drive.q_ref is not None and drive.v_ref is not None:
            tau += kp * (drive.q_ref[step] - data.qpos[rp.qpos]) + kd * (
                drive.v_ref[step] - data.qvel[rp.dofs]
            )
        use = np.abs(tau) / U
        run.max_req = max(run.max_req, float(use.max()))
        run.sat_steps += int(np.any(use > 1.0 + 1e-9))
        data.ctrl[rp.actuators] = tau
        if step in recording:
            mujoco.mj_forward(model, data)  # constraint forces under this ctrl
            pose = rp.panel_pose()
            F, F_int = rp.weld_wrenches(pose)
            run.rec["panel"].append(pose)
            run.rec["q"].append(data.qpos[rp.qpos])  # (a copy: fancy indexing)
            if g.size:
                run.geoms.append((data.geom_xpos[g], data.geom_xmat[g]))
            run.rec["tau_req"].append(tau)
            run.rec["F_sim"].append(F)
            run.rec["F_int_sim"].append(F_int)
        if step < steps:
            mujoco.mj_step(model, data)
    run.mujoco_warnings = int(sum(w.number for w in data.warning))
    return run


def payload_to_replay(
    sc: Scenario, payload: int | Payload, field: str = "simulate.payload"
) -> tuple[int | None, Payload]:
    """``(index, payload)``: the plan's ``payload``-th payload (0: the nominal), or a
    :class:`~colift.core.payload.Payload` given as it is (its index if the plan holds it).

    Raises
    ------
    ColiftError
        Naming ``field``: an index outside the plan's payloads, or not an integer.
    """
    payloads = sc.payloads
    if isinstance(payload, Payload):
        return (payloads.index(payload) if payload in payloads else None), payload
    if isinstance(payload, bool) or not isinstance(payload, int | np.integer):
        raise ColiftError(f"{field}: expected a payload index or 'all', got {payload!r}")
    n = len(payloads)
    if not 0 <= payload < n:
        held = "only payload 0 (the nominal)" if n == 1 else f"payloads 0 to {n - 1}"
        raise ColiftError(f"{field}: {int(payload)} is out of range: the plan holds {held}")
    return int(payload), payloads[int(payload)]


def simulate(
    doc: dict[str, Any], settings: SimSettings | None = None, payload: int | Payload = 0
) -> SimResult:
    """Replay a plan (a result document, as written by ``colift plan``) in MuJoCo.

    ``payload``: which panel is carried, an index into the plan's payloads (0, the
    default: the nominal) or any :class:`~colift.core.payload.Payload` (e.g. one the
    plan was not made for: a negative control).
    """
    st = settings or SimSettings()
    if doc.get("status") != "ok":
        raise ColiftError(
            f"result.status: only feasible plans can be simulated, got "
            f"{doc.get('status')!r} ({doc.get('message', '')})"
        )
    check_plan_consistency(doc)  # an edited file would replay torques nobody checked
    sc = scenario_of(doc)
    index, carried = payload_to_replay(sc, payload)
    return _replay(doc, sc.carrying(carried), st, carried, index)


def simulate_payloads(
    doc: dict[str, Any], settings: SimSettings | None = None
) -> tuple[SimResult, ...]:
    """Every payload of the plan replayed in turn (:func:`simulate`), the nominal first."""
    sc = scenario_of(doc) if doc.get("status") == "ok" else None
    count = 1 if sc is None else len(sc.payloads)
    return tuple(simulate(doc, settings, k) for k in range(count))


def _replay(
    doc: dict[str, Any], sc: Scenario, st: SimSettings, payload: Payload, index: int | None
) -> SimResult:
    """One replay of ``doc``'s motion with the scene and commands of ``sc`` (the plan's
    scenario carrying ``payload`` alone)."""
    drive = _drive(doc, [r.name for r in sc.robots], st, payload)
    log.info("MuJoCo: replaying the plan of %s (payload %s)", sc.name, index)
    with _mujoco_warnings() as mj_warnings:
        rp = _scene(sc, drive, st)
        run = _run(rp, sc, st, drive)
    res = _result(doc, sc, st, rp, drive, run, tuple(mj_warnings))
    found = _contacts(sc, rp, run, drive) if rp.contact_geoms.size else None
    if found is not None:
        checks = {**res.checks, "contacts": found.row()}
        res = replace(res, checks=checks, passed=all(c["ok"] for c in checks.values()))
    return replace(res, payload=payload, index=index, contacts=found)


def _scene(sc: Scenario, drive: _Drive, st: SimSettings) -> Replay:
    """The kind's replay scene, with the contact geoms where ``st.contacts``; a cell
    that does not check its clearance may have no collision geometry to read (a mesh
    the check could not read is why it was turned off): it is replayed without them."""
    if not st.contacts:
        return sc.kind.replay(sc, drive.q0, st)
    try:
        return sc.kind.replay(sc, drive.q0, st, contacts=True)
    except RobotModelError as exc:
        if sc.planner.collision_check:
            raise
        log.info("no contacts measured: %s", exc)
        return sc.kind.replay(sc, drive.q0, st)


def _contacts(sc: Scenario, rp: Replay, run: _Run, drive: _Drive) -> Contacts | None:
    """MuJoCo's distances of the clearance check's pairs at the recorded steps, judged
    where the plan's scenario checks its clearance."""
    pairs = pairs_of(sc, sc.kind.collision_world(sc).bodies)
    if not run.geoms:
        return None
    xpos = np.array([p for p, _ in run.geoms])
    xmat = np.array([m for _, m in run.geoms])
    t, s = drive.times[drive.record], drive.motion.s[drive.record]
    judged = bool(sc.planner.collision_check)
    return measure_contacts(rp.model, rp.contact_geoms, pairs, xpos, xmat, t, s, judged)


def _result(
    doc: dict[str, Any],
    sc: Scenario,
    st: SimSettings,
    rp: Replay,
    drive: _Drive,
    run: _Run,
    mj_warnings: tuple[str, ...],
) -> SimResult:
    """The verdict, the final state (``rp`` as the replay left it) and the series."""
    rec = run.rec
    t_rec = drive.times[drive.record]
    s_ref = drive.motion.s[drive.record]  # the plan's s(t), exact between grid points
    ref, pos_err, ang_err = rp.track(np.array(rec["panel"]), s_ref)
    rec["t"] = list(t_rec)
    rec["s_ref"] = list(s_ref)
    rec["panel_ref"] = list(ref)
    # the internal wrench the commanded (midpoint) torques are planned to produce
    rec["F_int_plan"] = list(drive.mid.internal.transpose(1, 0, 2)[drive.record])
    Fi_sim = np.array(rec["F_int_sim"])
    Fi_plan = np.array(rec["F_int_plan"])
    forces, moments = list(sc.index.force_components), list(sc.index.moment_components)
    force_dev = float(np.abs(Fi_sim[..., forces] - Fi_plan[..., forces]).max())
    moment_dev = float(np.abs(Fi_sim[..., moments] - Fi_plan[..., moments]).max())
    checks = _verdict(
        doc,
        st,
        pos_err,
        ang_err,
        run.max_req,
        run.sat_steps,
        force_dev,
        moment_dev,
        run.mujoco_warnings,
    )
    series = {k: np.asarray(v) for k, v in rec.items()}
    series["position_error_mm"] = pos_err
    series["angle_error_deg"] = ang_err
    return SimResult(
        passed=all(c["ok"] for c in checks.values()),
        checks=checks,
        final_state={
            "t": float(t_rec[-1]),
            "position_error_mm": float(pos_err[-1]),
            "angle_error_deg": float(ang_err[-1]),
            "panel_speed_mm_s": rp.panel_speed() * 1e3,
            "weld_residual_mm": rp.weld_residual() * 1e3,
        },
        series=series,
        settings=st,
        warnings=mj_warnings,
    )


def _verdict(
    doc: dict[str, Any],
    st: SimSettings,
    pos_err: np.ndarray,
    ang_err: np.ndarray,
    max_req: float,
    sat_steps: int,
    force_dev: float,
    moment_dev: float,
    n_mj_warnings: int,
) -> dict[str, dict[str, Any]]:
    """The checks of a replay, each judged by its own limit.

    Feed-forward torques may exceed their limits by the tolerance the plan passed its
    continuous-time check with (:meth:`Thresholds.for_feedback`).
    """
    cc = doc.get("continuous_check")
    tol = cc.get("tolerance") if isinstance(cc, dict) and cc.get("passed") is True else 0.0
    tol = float(tol) if isinstance(tol, int | float) and 0.0 <= tol <= 0.5 else 0.0
    thr = Thresholds.for_feedback(st.feedback, tol)
    return {
        "panel_position_error_mm": {
            "value": float(pos_err.max()),
            "limit": thr.position_mm,
            "ok": bool(pos_err.max() <= thr.position_mm),
        },
        "panel_angle_error_deg": {
            "value": float(ang_err.max()),
            "limit": thr.angle_deg,
            "ok": bool(ang_err.max() <= thr.angle_deg),
        },
        "requested_torque_use": {
            "value": max_req,
            "limit": 1.0 + thr.torque_overshoot,
            "ok": bool(max_req <= 1.0 + thr.torque_overshoot),
            "saturated_steps": sat_steps,
        },
        "internal_force_deviation_N": {"value": force_dev, "limit": None, "ok": True},
        "internal_moment_deviation_Nm": {"value": moment_dev, "limit": None, "ok": True},
        # MuJoCo resets an unstable simulation (huge or NaN accelerations) and warns:
        # such a replay proves nothing
        "mujoco_warnings": {"value": n_mj_warnings, "limit": 0, "ok": n_mj_warnings == 0},
    }
