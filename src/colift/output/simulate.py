"""Independent verification of a plan in MuJoCo (≥ 4.0.1).

The scenario becomes an MJCF model: each arm a chain of hinge joints with the
scenario's link masses, COMs and inertias; the panel a body with slide-x, slide-y and
hinge-z joints; each tool site equality-welded to the panel's grasp site. The plan's
joint torques are replayed as motor commands at every step, sampled from the plan's
continuous motion (:func:`colift.export.sample_at`: the torques at ``s(t)`` with the
interval's constant ``s̈``, exactly what ``colift export`` writes), with optional joint
PD feedback about the planned ``q(t)``, ``q̇(t)``. MuJoCo's own dynamics (not
Pinocchio, not colift's coefficients) then move the closed chain, and colift measures
how far the panel strays from ``X_o(s(t))``.
"""

from __future__ import annotations

import logging
import math
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field
from typing import Any, Literal

import mujoco
import numpy as np

from ..errors import ColiftError, ResultFileError
from ..results.consistency import check_plan_consistency
from ..results.document import scenario_of
from ..robots.planar.grasp import grasp_offsets, internal_part
from ..robots.planar.path import sample_path
from ..scenario import Scenario
from .export import sample_at

__all__ = [
    "MAX_SIM_STEPS",
    "MAX_TIME_SCALE",
    "SimResult",
    "SimSettings",
    "Thresholds",
    "build_mjcf",
    "simulate",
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
    ``refsafe`` allows at a 0.5 ms step) and an impedance near 1.
    """

    timestep: float = 5e-4
    solref: tuple[float, float] = (0.001, 1.0)
    solimp: tuple[float, float, float, float, float] = (0.99, 0.999, 0.0001, 0.5, 2.0)
    feedback: Literal["none", "pd"] = "none"
    kp: tuple[float, float, float] = (8000.0, 6000.0, 600.0)  # [N·m/rad]
    kd: tuple[float, float, float] = (300.0, 200.0, 20.0)  # [N·m·s/rad]
    time_scale: float = 1.0  # >1 replays the same torques faster (a negative control)
    record_every: int = 4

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


def _fmt(v: float) -> str:
    return f"{v:.10g}"


def build_mjcf(sc: Scenario, q0: list[np.ndarray], X0: np.ndarray, settings: SimSettings) -> str:
    """MJCF text for the scenario, starting from joint angles ``q0`` and panel pose ``X0``."""
    g = sc.gravity
    sr = " ".join(_fmt(v) for v in settings.solref)
    si = " ".join(_fmt(v) for v in settings.solimp)
    parts = [
        f'<mujoco model="colift_{sc.name}">',
        '  <compiler angle="radian" autolimits="true"/>',
        f'  <option timestep="{_fmt(settings.timestep)}" gravity="0 {_fmt(-g)} 0" '
        'integrator="implicitfast" jacobian="dense">',
        '    <flag contact="disable"/>',
        "  </option>",
        "  <worldbody>",
    ]
    for rob in sc.robots:
        indent = "    "
        closers = []
        for k in range(3):
            pos = (
                f"{_fmt(rob.base[0])} {_fmt(rob.base[1])} 0"
                if k == 0
                else f"{_fmt(rob.link_lengths[k - 1])} 0 0"
            )
            izz = rob.link_inertia[k]
            L = rob.link_lengths[k]
            parts += [
                f'{indent}<body name="{rob.name}_link{k + 1}" pos="{pos}">',
                f'{indent}  <joint name="{rob.name}_joint{k + 1}" type="hinge" axis="0 0 1" '
                f'damping="{_fmt(rob.friction[k])}"/>',
                f'{indent}  <inertial pos="{_fmt(rob.link_com[k])} 0 0" '
                f'mass="{_fmt(rob.link_masses[k])}" '
                f'diaginertia="{_fmt(1e-3 * izz)} {_fmt(izz)} {_fmt(izz)}"/>',
                f'{indent}  <geom type="capsule" fromto="0 0 0 {_fmt(L)} 0 0" size="0.03" '
                'contype="0" conaffinity="0" mass="0"/>',
            ]
            closers.append(f"{indent}</body>")
            indent += "  "
        tool = _fmt(rob.link_lengths[2])
        parts.append(f'{indent}<site name="{rob.name}_tool" pos="{tool} 0 0"/>')
        parts += list(reversed(closers))
    # the panel's (massless, visual) box spans every grasp point along its x axis
    gx = [r.grasp[0] for r in sc.robots]
    half = 0.5 * (max(gx) - min(gx)) or 0.5
    mid = 0.5 * (max(gx) + min(gx))
    parts += [
        '    <body name="panel" pos="0 0 0">',
        '      <joint name="panel_x" type="slide" axis="1 0 0"/>',
        '      <joint name="panel_y" type="slide" axis="0 1 0"/>',
        '      <joint name="panel_theta" type="hinge" axis="0 0 1"/>',
        f'      <inertial pos="0 0 0" mass="{_fmt(sc.mass)}" '
        f'diaginertia="{_fmt(sc.inertia)} {_fmt(sc.inertia)} {_fmt(sc.inertia)}"/>',
        f'      <geom type="box" pos="{_fmt(mid)} 0 0" size="{_fmt(half)} 0.01 0.01" '
        'contype="0" conaffinity="0" mass="0"/>',
    ]
    for rob in sc.robots:
        c, s = math.cos(rob.grasp_angle / 2), math.sin(rob.grasp_angle / 2)
        parts.append(
            f'      <site name="{rob.name}_grasp" pos="{_fmt(rob.grasp[0])} '
            f'{_fmt(rob.grasp[1])} 0" quat="{_fmt(c)} 0 0 {_fmt(s)}"/>'
        )
    parts += ["    </body>", "  </worldbody>", "  <equality>"]
    for rob in sc.robots:
        parts.append(
            f'    <weld name="{rob.name}_weld" site1="{rob.name}_tool" '
            f'site2="{rob.name}_grasp" solref="{sr}" solimp="{si}"/>'
        )
    parts += ["  </equality>", "  <actuator>"]
    # the motors deliver up to the limit plus the tolerance a plan is accepted with
    # between grid points ([planner] tolerance): beyond it they saturate
    margin = 1.0 + sc.planner.tolerance
    for rob in sc.robots:
        for k in range(3):
            U = rob.torque_limits[k] * margin
            parts.append(
                f'    <motor name="{rob.name}_motor{k + 1}" '
                f'joint="{rob.name}_joint{k + 1}" '
                f'ctrlrange="{_fmt(-U)} {_fmt(U)}" gear="1"/>'
            )
    parts += ["  </actuator>", "</mujoco>"]
    return "\n".join(parts) + "\n"


def _array(doc: dict[str, Any], key: str, names: list[str]) -> np.ndarray:
    try:
        return np.array([doc[key][n] for n in names], dtype=float)
    except (KeyError, TypeError, ValueError) as exc:
        raise ResultFileError(f"result.{key}: missing or malformed ({exc})") from None


def simulate(doc: dict[str, Any], settings: SimSettings | None = None) -> SimResult:
    """Replay a plan (a result document, as written by ``colift plan``) in MuJoCo."""
    st = settings or SimSettings()
    if doc.get("status") != "ok":
        raise ColiftError(
            f"result.status: only feasible plans can be simulated, got "
            f"{doc.get('status')!r} ({doc.get('message', '')})"
        )
    check_plan_consistency(doc)  # an edited file would replay torques nobody checked
    sc = scenario_of(doc)
    if sc.spatial:
        return _simulate_spatial(doc, sc, st)
    names = [r.name for r in sc.robots]
    t_plan = np.asarray(doc["t"], dtype=float) / st.time_scale
    s_grid = np.asarray(doc["s"], dtype=float)
    if not (np.all(np.isfinite(t_plan)) and np.all(np.diff(t_plan) > 0)):
        raise ResultFileError("result.t: must be finite and increasing")
    q_plan = _array(doc, "q", names)
    ps = sample_path(sc.path, s_grid)
    T = float(t_plan[-1])
    steps = int(math.ceil(T / st.timestep))
    if steps > MAX_SIM_STEPS:
        raise ColiftError(
            f"simulate.time_scale: {st.time_scale!r} would simulate "
            f"{T:.6g} s (T = {T * st.time_scale:.6g} s / time_scale), more than the limit of "
            f"{MAX_SIM_STEPS * st.timestep:g} s ({MAX_SIM_STEPS} steps of "
            f"{st.timestep * 1e3:g} ms)"
        )

    with _mujoco_warnings() as mj_warnings:
        model = mujoco.MjModel.from_xml_string(build_mjcf(sc, list(q_plan[:, 0]), ps.X[0], st))
        data = mujoco.MjData(model)
        jq = [[model.joint(f"{n}_joint{k + 1}").qposadr[0] for k in range(3)] for n in names]
        jv = [[model.joint(f"{n}_joint{k + 1}").dofadr[0] for k in range(3)] for n in names]
        pq = [model.joint(j).qposadr[0] for j in ("panel_x", "panel_y", "panel_theta")]
        pv = [model.joint(j).dofadr[0] for j in ("panel_x", "panel_y", "panel_theta")]
        for i in range(len(names)):
            data.qpos[jq[i]] = q_plan[i, 0]
        data.qpos[pq] = ps.X[0]
        mujoco.mj_forward(model, data)
        U = np.array([r.torque_limits for r in sc.robots])
        kp, kd = np.asarray(st.kp), np.asarray(st.kd)
        weld_ids = [model.equality(f"{n}_weld").id for n in names]
        grasp = np.array([r.grasp for r in sc.robots])

        times = np.minimum(np.arange(steps + 1) * st.timestep, T)
        # the plan's own continuous motion at every step (colift.continuous: exact IK and
        # dynamics between grid points, the interval's s̈): what `colift export` writes and
        # the continuous-time check verifies; on a k-times faster clock (time_scale) the
        # same torques act k times sooner
        mo = sample_at(doc, times * st.time_scale)
        # the command held over step [t, t + h] is the plan's mean torque over it
        # (Simpson's rule; the torque at t alone lags by h/2, measured: 4.1 mm instead
        # of 0.6 mm on `curve` at 501 points)
        mid = sample_at(doc, np.minimum(times + 0.5 * st.timestep, T) * st.time_scale)
        end = sample_at(doc, np.minimum(times + st.timestep, T) * st.time_scale)
        tau_ff = ((mo.tau + 4.0 * mid.tau + end.tau) / 6.0).transpose(1, 0, 2)  # (steps+1, n, 3)
        if st.feedback == "pd":
            q_ref = mo.q.transpose(1, 0, 2)
            v_ref = mo.qd.transpose(1, 0, 2) * st.time_scale
        rec_idx = np.flatnonzero(
            (np.arange(steps + 1) % st.record_every == 0) | (np.arange(steps + 1) == steps)
        )
        rec: dict[str, list[Any]] = {k: [] for k in ("panel", "tau_req", "F_sim", "F_int_sim")}
        max_req = 0.0
        sat_steps = 0
        recording = set(rec_idx.tolist())
        for step in range(steps + 1):
            tau = tau_ff[step].copy()
            if st.feedback == "pd":
                for i in range(len(names)):
                    tau[i] += kp * (q_ref[step, i] - data.qpos[jq[i]]) + kd * (
                        v_ref[step, i] - data.qvel[jv[i]]
                    )
            use = np.abs(tau) / U
            max_req = max(max_req, float(use.max()))
            sat_steps += int(np.any(use > 1.0 + 1e-9))
            data.ctrl[:] = tau.ravel()
            if step in recording:
                mujoco.mj_forward(model, data)  # constraint forces under this ctrl
                pose = data.qpos[pq].copy()
                F = _weld_wrenches(model, data, weld_ids, pv, pose, grasp)
                rec["panel"].append(pose)
                rec["tau_req"].append(tau)
                rec["F_sim"].append(F)
                rec["F_int_sim"].append(_internal_part(F, pose, grasp))
            if step < steps:
                mujoco.mj_step(model, data)
        n_mj_warnings = int(sum(w.number for w in data.warning))

    t_rec = times[rec_idx]
    s_ref = mo.s[rec_idx]  # the plan's s(t), exact between grid points
    rec["t"] = list(t_rec)
    rec["s_ref"] = list(s_ref)
    rec["panel_ref"] = list(sample_path(sc.path, s_ref).X)
    # the internal wrench the commanded (midpoint) torques are planned to produce
    rec["F_int_plan"] = list(mid.internal.transpose(1, 0, 2)[rec_idx])

    panel = np.array(rec["panel"])
    ref = np.array(rec["panel_ref"])
    pos_err = np.linalg.norm(panel[:, :2] - ref[:, :2], axis=1) * 1e3
    ang_err = np.degrees(np.abs(np.angle(np.exp(1j * (panel[:, 2] - ref[:, 2])))))
    Fi_sim = np.array(rec["F_int_sim"])
    Fi_plan = np.array(rec["F_int_plan"])
    force_dev = float(np.abs(Fi_sim[..., :2] - Fi_plan[..., :2]).max())
    moment_dev = float(np.abs(Fi_sim[..., 2] - Fi_plan[..., 2]).max())
    checks = _verdict(
        doc, st, pos_err, ang_err, max_req, sat_steps, force_dev, moment_dev, n_mj_warnings
    )
    final = {
        "t": float(rec["t"][-1]),
        "position_error_mm": float(pos_err[-1]),
        "angle_error_deg": float(ang_err[-1]),
        "panel_speed_mm_s": float(np.linalg.norm(data.qvel[pv][:2]) * 1e3),
        "weld_residual_mm": float(_weld_residual(model, data, names) * 1e3),
    }
    series = {k: np.asarray(v) for k, v in rec.items()}
    series["position_error_mm"] = pos_err
    series["angle_error_deg"] = ang_err
    passed = all(c["ok"] for c in checks.values())
    return SimResult(
        passed=passed,
        checks=checks,
        final_state=final,
        series=series,
        settings=st,
        warnings=tuple(mj_warnings),
    )


def _weld_wrenches(
    model: mujoco.MjModel,
    data: mujoco.MjData,
    weld_ids: list[int],
    pv: list[int],
    pose: np.ndarray,
    grasp: np.ndarray,
) -> np.ndarray:
    """Wrench ``(fx, fy, n)`` each weld applies to the panel at its grasp point, (n, 3).

    From ``efc_force``: the weld rows' generalised force on the panel's three joints is
    ``(Fx, Fy, moment about the COM)``; ``n = M_com − r × f``.
    """
    J = data.efc_J.reshape(data.nefc, model.nv)
    out = []
    c, s = math.cos(pose[2]), math.sin(pose[2])
    for k, eid in enumerate(weld_ids):
        rows = np.flatnonzero(
            (data.efc_type == mujoco.mjtConstraint.mjCNSTR_EQUALITY) & (data.efc_id == eid)
        )
        Q = J[rows][:, pv].T @ data.efc_force[rows]
        rx = c * grasp[k, 0] - s * grasp[k, 1]
        ry = s * grasp[k, 0] + c * grasp[k, 1]
        out.append([Q[0], Q[1], Q[2] - (rx * Q[1] - ry * Q[0])])
    return np.array(out)


def _internal_part(F: np.ndarray, pose: np.ndarray, grasp: np.ndarray) -> np.ndarray:
    """``(I − W⁺W) F`` for the stacked wrenches at the panel pose, (n, 3)."""
    r = grasp_offsets(np.asarray(grasp, dtype=float), np.array([pose[2]]))
    return internal_part(F.reshape(1, -1), r).reshape(F.shape)


def _weld_residual(model: mujoco.MjModel, data: mujoco.MjData, names: list[str]) -> float:
    """Largest distance between a tool site and its grasp site [m]."""
    return max(
        float(np.linalg.norm(data.site(f"{n}_tool").xpos - data.site(f"{n}_grasp").xpos))
        for n in names
    )


# ---------------------------------------------------------------- spatial replay

#: PD gains of a spatial replay when ``SimSettings.kp``/``kd`` do not give one per
#: joint: stiff on the three large joints, softer on the wrist [N·m/rad], [N·m·s/rad]
SPATIAL_KP = (4000.0, 4000.0, 2000.0, 300.0, 300.0, 100.0)
SPATIAL_KD = (200.0, 200.0, 100.0, 15.0, 15.0, 5.0)


def _gains(given: tuple[float, ...], default: tuple[float, ...], nj: int) -> np.ndarray:
    g = np.asarray(given if len(given) == nj else default, dtype=float)
    return g if g.shape == (nj,) else np.full(nj, float(g.mean()))


def _simulate_spatial(doc: dict[str, Any], sc: Scenario, st: SimSettings) -> SimResult:
    """The spatial replay (design.md §8): the MuJoCo scene from the same URDFs
    (:func:`colift.spatial.mjcf.build_scene`: the panel a free body with its mass, COM
    and inertia, one weld per grasp, one motor per joint limited to ``±U``), the plan's
    mean torque over each step as the command, the same verdict as the planar replay.
    """
    import pinocchio as pin

    from ..robots.spatial.grasp import grasp_map_spatial
    from ..robots.spatial.mjcf import build_scene
    from ..robots.spatial.path import sample_spatial_path

    names = [r.name for r in sc.robots]
    t_plan = np.asarray(doc["t"], dtype=float) / st.time_scale
    if not (np.all(np.isfinite(t_plan)) and np.all(np.diff(t_plan) > 0)):
        raise ResultFileError("result.t: must be finite and increasing")
    q_plan = _array(doc, "q", names)  # (n, N, 6)
    T = float(t_plan[-1])
    steps = int(math.ceil(T / st.timestep))
    if steps > MAX_SIM_STEPS:
        raise ColiftError(
            f"simulate.time_scale: {st.time_scale!r} would simulate "
            f"{T:.6g} s (T = {T * st.time_scale:.6g} s / time_scale), more than the limit of "
            f"{MAX_SIM_STEPS * st.timestep:g} s ({MAX_SIM_STEPS} steps of "
            f"{st.timestep * 1e3:g} ms)"
        )
    arms = [r.arm(sc.gravity) for r in sc.spatial_robots]
    ps0 = sample_spatial_path(sc.spatial_path, np.array([0.0]))
    nj = q_plan.shape[2]
    with _mujoco_warnings() as mj_warnings:
        scene = build_scene(
            arms,
            sc.panel,
            pin.SE3(ps0.R[0], ps0.p[0]),
            gravity=sc.gravity,
            timestep=st.timestep,
            meshes=False,
        )
        model = scene.model
        model.opt.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
        model.opt.jacobian = mujoco.mjtJacobian.mjJAC_DENSE
        for eid in scene.welds:
            model.eq_solref[eid] = np.asarray(st.solref)
            model.eq_solimp[eid] = np.asarray(st.solimp)
        data = mujoco.MjData(model)
        for i in range(len(names)):
            data.qpos[scene.joint_qpos[i]] = q_plan[i, 0]
        pq = scene.panel_qpos
        pv = int(model.joint("panel/free").dofadr[0])
        mujoco.mj_forward(model, data)
        U = np.array([r.torque_limits for r in sc.robots])
        kp = _gains(tuple(st.kp), SPATIAL_KP, nj)
        kd = _gains(tuple(st.kd), SPATIAL_KD, nj)
        grasp = np.array([r.grasp_xyz for r in sc.spatial_robots])
        com = np.asarray(sc.com)

        times = np.minimum(np.arange(steps + 1) * st.timestep, T)
        # as the planar replay: the plan's continuous motion, the mean torque over each
        # step by Simpson's rule
        mo = sample_at(doc, times * st.time_scale)
        mid = sample_at(doc, np.minimum(times + 0.5 * st.timestep, T) * st.time_scale)
        end = sample_at(doc, np.minimum(times + st.timestep, T) * st.time_scale)
        tau_ff = ((mo.tau + 4.0 * mid.tau + end.tau) / 6.0).transpose(1, 0, 2)
        if st.feedback == "pd":
            q_ref = mo.q.transpose(1, 0, 2)
            v_ref = mo.qd.transpose(1, 0, 2) * st.time_scale
        rec_idx = np.flatnonzero(
            (np.arange(steps + 1) % st.record_every == 0) | (np.arange(steps + 1) == steps)
        )
        recording = set(rec_idx.tolist())
        rec: dict[str, list[Any]] = {k: [] for k in ("panel", "tau_req", "F_sim", "F_int_sim")}
        max_req = 0.0
        sat_steps = 0
        for step in range(steps + 1):
            tau = tau_ff[step].copy()
            if st.feedback == "pd":
                for i in range(len(names)):
                    tau[i] += kp * (q_ref[step, i] - data.qpos[scene.joint_qpos[i]]) + kd * (
                        v_ref[step, i] - data.qvel[scene.joint_dof[i]]
                    )
            use = np.abs(tau) / U
            max_req = max(max_req, float(use.max()))
            sat_steps += int(np.any(use > 1.0 + 1e-9))
            for i in range(len(names)):
                data.ctrl[scene.actuators[i]] = tau[i]
            if step in recording:
                mujoco.mj_forward(model, data)
                pose = data.qpos[pq : pq + 7].copy()
                F = _weld_wrenches_3d(model, data, scene.welds, pv, pose, grasp)
                rec["panel"].append(pose)
                rec["tau_req"].append(tau)
                rec["F_sim"].append(F)
                R = _quat_matrix(pose[3:])
                r = (R @ (grasp - com).T).T[None]  # (1, n, 3)
                P = grasp_map_spatial(r).P[0]
                rec["F_int_sim"].append((P @ F.ravel()).reshape(F.shape))
            if step < steps:
                mujoco.mj_step(model, data)
        n_mj_warnings = int(sum(w.number for w in data.warning))
        residual = max(
            float(
                np.linalg.norm(
                    data.site(f"{n}/grasp_tool").xpos - data.site(f"panel/grasp_{n}").xpos
                )
            )
            for n in names
        )

    t_rec = times[rec_idx]
    s_ref = mo.s[rec_idx]
    ref = sample_spatial_path(sc.spatial_path, s_ref)
    panel = np.array(rec["panel"])
    rec["t"] = list(t_rec)
    rec["s_ref"] = list(s_ref)
    rec["panel_ref"] = list(np.concatenate([ref.p, _matrix_quat(ref.R)], axis=1))
    rec["F_int_plan"] = list(mid.internal.transpose(1, 0, 2)[rec_idx])
    pos_err = np.linalg.norm(panel[:, :3] - ref.p, axis=1) * 1e3
    Rsim = np.array([_quat_matrix(qq) for qq in panel[:, 3:]])
    rel = np.einsum("nji,njk->nik", ref.R, Rsim)  # R_refᵀ R_sim
    ang_err = np.degrees(np.arccos(np.clip((np.trace(rel, axis1=1, axis2=2) - 1) / 2, -1, 1)))
    Fi_sim = np.array(rec["F_int_sim"])
    Fi_plan = np.array(rec["F_int_plan"])
    force_dev = float(np.abs(Fi_sim[..., :3] - Fi_plan[..., :3]).max())
    moment_dev = float(np.abs(Fi_sim[..., 3:] - Fi_plan[..., 3:]).max())
    checks = _verdict(
        doc, st, pos_err, ang_err, max_req, sat_steps, force_dev, moment_dev, n_mj_warnings
    )
    final = {
        "t": float(t_rec[-1]),
        "position_error_mm": float(pos_err[-1]),
        "angle_error_deg": float(ang_err[-1]),
        "panel_speed_mm_s": float(np.linalg.norm(data.qvel[pv : pv + 3]) * 1e3),
        "weld_residual_mm": residual * 1e3,
    }
    series = {k: np.asarray(v) for k, v in rec.items()}
    series["position_error_mm"] = pos_err
    series["angle_error_deg"] = ang_err
    return SimResult(
        passed=all(c["ok"] for c in checks.values()),
        checks=checks,
        final_state=final,
        series=series,
        settings=st,
        warnings=tuple(mj_warnings),
    )


def _quat_matrix(q: np.ndarray) -> np.ndarray:
    """Rotation matrix of a MuJoCo quaternion ``(w, x, y, z)``."""
    R = np.zeros(9)
    mujoco.mju_quat2Mat(R, np.asarray(q, dtype=float) / np.linalg.norm(q))
    return R.reshape(3, 3)


def _matrix_quat(R: np.ndarray) -> np.ndarray:
    """``(w, x, y, z)`` of rotation matrices (M, 3, 3) → (M, 4)."""
    out = np.zeros((R.shape[0], 4))
    for k in range(R.shape[0]):
        mujoco.mju_mat2Quat(out[k], np.ascontiguousarray(R[k]).ravel())
    return out


def _weld_wrenches_3d(
    model: mujoco.MjModel,
    data: mujoco.MjData,
    weld_ids: tuple[int, ...],
    pv: int,
    pose: np.ndarray,
    grasp: np.ndarray,
) -> np.ndarray:
    """Wrench ``(f, n)`` each weld applies to the panel at its grasp point, world axes,
    (n, 6). The weld rows' generalised force on the panel's free joint is the force at
    the body origin (world) and the moment about it in body axes."""
    J = data.efc_J.reshape(data.nefc, model.nv)
    R = _quat_matrix(pose[3:])
    out = []
    for k, eid in enumerate(weld_ids):
        rows = np.flatnonzero(
            (data.efc_type == mujoco.mjtConstraint.mjCNSTR_EQUALITY) & (data.efc_id == eid)
        )
        Q = J[rows][:, pv : pv + 6].T @ data.efc_force[rows]
        f = Q[:3]
        m_origin = R @ Q[3:]
        r = R @ grasp[k]  # grasp point minus the panel origin, world
        out.append(np.concatenate([f, m_origin - np.cross(r, f)]))
    return np.array(out)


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
    """The checks of a replay (planar or spatial), each judged by its own limit.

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
