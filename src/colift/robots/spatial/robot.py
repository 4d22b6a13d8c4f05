"""A spatial arm from a URDF: specification, loading, limits (design.md §8).

A :class:`SpatialRobotSpec` names a URDF (a file, or a ``model`` of the optional
``example-robot-data`` package: ``pip install 'colift[robots]'``), the tool frame that
holds the panel, the pose of the URDF's root link in world (``base``), the grasp pose
of the tool frame in the panel frame (``grasp``), the IK seed ``q_init`` at ``s = 0``
and the joints to lock. :func:`load_arm` turns it into a :class:`SpatialArm`: a
Pinocchio model with exactly 6 free joints whose root sits at ``base``, gravity
``(0, 0, −g)`` in world whatever the base's orientation.
"""

from __future__ import annotations

import importlib.metadata
import logging
import math
import os
import sys
import tempfile
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path
from typing import Literal

import numpy as np
import pinocchio as pin

from ...core.pose import check_vector, pose_from_xyz_rpy
from ...errors import RobotModelError, ScenarioError
from ...fields import given, limit_vector

__all__ = [
    "KNOWN_MODELS",
    "NFREE",
    "SUSPECT_LIMITS",
    "SpatialArm",
    "SpatialRobotSpec",
    "load_arm",
    "model_path",
    "robots_share_dir",
]

log = logging.getLogger(__name__)

#: Every robot holds the panel rigidly (a 6-D constraint) with exactly this many joints.
NFREE = 6

#: ``model`` name → URDF path inside example-robot-data's ``robots/`` directory.
KNOWN_MODELS: dict[str, str] = {
    "panda": "panda_description/urdf/panda.urdf",
    "ur10": "ur_description/urdf/ur10_robot.urdf",
    "ur3": "ur_description/urdf/ur3_robot.urdf",
    "ur5": "ur_description/urdf/ur5_robot.urdf",
}

#: Limits of example-robot-data 6.0.0's URDFs that do not match the real robot.
SUSPECT_LIMITS: dict[str, str] = {
    "ur3": (
        "example-robot-data's UR3 URDF carries the UR10's limits (effort 330, 330, 150, 54, "
        "54, 54 N·m; velocity 2.16, 2.16, 3.15, 3.2, 3.2, 3.2 rad/s); a real UR3 has about "
        "56, 56, 28, 12, 12, 12 N·m and 3.14 (base, shoulder, elbow) / 6.28 (wrists) rad/s: "
        "give torque_limits and velocity_limits explicitly"
    ),
}

_INSTALL = "pip install 'colift[robots]' (or pip install example-robot-data)"


def robots_share_dir() -> Path:
    """example-robot-data's ``share/example-robot-data/robots`` directory.

    Raises
    ------
    RobotModelError
        If the optional package is not installed (the message says how to install it).
    """
    try:
        files = importlib.metadata.files("example-robot-data") or []
    except importlib.metadata.PackageNotFoundError:
        raise RobotModelError(
            "model", f"the named models need the optional package example-robot-data: {_INSTALL}"
        ) from None
    for f in files:
        parts = Path(str(f)).parts
        if "example-robot-data" in parts and "robots" in parts:
            i = parts.index("robots")
            if i > 0 and parts[i - 1] == "example-robot-data":
                return Path(str(f.locate())).parents[len(parts) - i - 2]
    raise RobotModelError(
        "model", f"example-robot-data is installed but has no robots/: {_INSTALL}"
    )


def model_path(model: str, field_name: str = "model") -> Path:
    """The URDF file of a named model (one of :data:`KNOWN_MODELS`)."""
    if model not in KNOWN_MODELS:
        raise RobotModelError(
            field_name, f"unknown model {model!r}; known models: {', '.join(sorted(KNOWN_MODELS))}"
        )
    return robots_share_dir() / KNOWN_MODELS[model]


def _opt_vector(value: object, n: int, fld: str) -> tuple[float, ...] | None:
    if value is None:
        return None
    return tuple(float(v) for v in check_vector(value, n, fld))


@dataclass(frozen=True)
class SpatialRobotSpec:
    """One robot of a spatial scenario, validated on construction.

    Attributes
    ----------
    name
        Names the robot in every message.
    model, urdf
        Exactly one: a name from :data:`KNOWN_MODELS`, or a URDF file path.
    tool_frame
        The URDF frame (link) that holds the panel; its origin is the grasp point.
    base_xyz, base_rpy
        Pose of the URDF's root link in world [m], [rad] (URDF rpy).
    grasp_xyz, grasp_rpy
        Pose ``G`` of the tool frame in the panel frame: ``T_tool(s) = T_o(s) G``.
    q_init
        IK seed at ``s = 0`` for the free joints, (6,) [rad or m]; within the limits.
    locked_joints
        ``(joint name, value)`` pairs removed from the model (fingers, a Panda's 7th
        DoF) [rad or m].
    torque_limits, velocity_limits, acceleration_limits
        Per free joint, (6,) [N·m], [rad/s], [rad/s²]: positive, at most 1e9 N·m and
        1e6 for rates, ``inf`` for a joint without a rate limit
        (:func:`colift.fields.limit_vector`, as for every kind); ``None``: the URDF's
        effort and velocity limits, and no acceleration limit.
    jerk_limits, torque_rate_limits
        Per free joint, (6,) [rad/s³], [N·m/s] (issue 20), checked as the rate limits
        are; ``None``: none.
    friction
        Viscous friction per free joint, (6,) [N·m·s/rad]; default zero.
    """

    name: str
    tool_frame: str
    base_xyz: tuple[float, ...]
    base_rpy: tuple[float, ...]
    grasp_xyz: tuple[float, ...]
    grasp_rpy: tuple[float, ...]
    q_init: tuple[float, ...]
    model: str | None = None
    urdf: str | None = None
    locked_joints: tuple[tuple[str, float], ...] = ()
    torque_limits: tuple[float, ...] | None = None
    velocity_limits: tuple[float, ...] | None = None
    acceleration_limits: tuple[float, ...] | None = None
    jerk_limits: tuple[float, ...] | None = None
    torque_rate_limits: tuple[float, ...] | None = None
    friction: tuple[float, ...] | None = None

    def f(self, what: str) -> str:
        """The dotted field name ``robots['name'].what`` used in errors."""
        return f"robots[{self.name!r}].{what}"

    def __post_init__(self) -> None:
        if not isinstance(self.name, str) or not self.name:
            raise ScenarioError("robots[].name", f"must be a non-empty string, got {self.name!r}")
        if (self.model is None) == (self.urdf is None):
            raise ScenarioError(
                self.f("model"),
                f"give exactly one of model and urdf, got {self.model!r}, {self.urdf!r}",
            )
        if self.model is not None and self.model not in KNOWN_MODELS:
            raise RobotModelError(
                self.f("model"),
                f"unknown model {self.model!r}; known models: {', '.join(sorted(KNOWN_MODELS))}",
            )
        if not isinstance(self.tool_frame, str) or not self.tool_frame:
            raise ScenarioError(
                self.f("tool_frame"), f"must be a frame name, got {self.tool_frame!r}"
            )
        set_ = lambda k, v: object.__setattr__(self, k, v)  # noqa: E731
        for key, n in (("base_xyz", 3), ("base_rpy", 3), ("grasp_xyz", 3), ("grasp_rpy", 3)):
            fld = self.f(key.replace("_", "."))
            set_(key, tuple(float(v) for v in check_vector(getattr(self, key), n, fld)))
        try:
            q = np.asarray(self.q_init, dtype=float)
        except (TypeError, ValueError):
            raise ScenarioError(
                self.f("q_init"), f"expected numbers, got {given(self.q_init)}"
            ) from None
        if q.ndim != 1 or not np.all(np.isfinite(q)):
            raise ScenarioError(
                self.f("q_init"), f"must be finite numbers, got {given(self.q_init)}"
            )
        set_("q_init", tuple(float(v) for v in q))  # its length is checked against the model
        locked = []
        for item in self.locked_joints:
            if not (isinstance(item, tuple | list) and len(item) == 2 and isinstance(item[0], str)):
                raise ScenarioError(
                    self.f("locked_joints"), f"expected (name, value), got {item!r}"
                )
            v = float(item[1])
            if not math.isfinite(v):
                raise ScenarioError(
                    self.f(f"locked_joints.{item[0]}"), f"must be finite, got {v!r}"
                )
            locked.append((item[0], v))
        set_("locked_joints", tuple(locked))
        limits: tuple[tuple[str, Literal["torque", "rate"]], ...] = (
            ("torque_limits", "torque"),
            ("velocity_limits", "rate"),
            ("acceleration_limits", "rate"),
            ("jerk_limits", "rate"),
            ("torque_rate_limits", "rate"),
        )
        for key, limit in limits:
            value = getattr(self, key)
            if value is not None:
                set_(key, limit_vector(value, self.f(key), NFREE, limit=limit, whole=True))
        fr = _opt_vector(self.friction, NFREE, self.f("friction"))
        if fr is not None and not all(v >= 0 for v in fr):
            raise ScenarioError(self.f("friction"), f"must be non-negative, got {self.friction!r}")
        set_("friction", fr)

    @property
    def base(self) -> pin.SE3:
        return pose_from_xyz_rpy(self.base_xyz, self.base_rpy, self.f("base"))

    @property
    def grasp(self) -> pin.SE3:
        return pose_from_xyz_rpy(self.grasp_xyz, self.grasp_rpy, self.f("grasp"))


@dataclass(frozen=True)
class SpatialArm:
    """A loaded arm: a Pinocchio model with 6 free joints, root at ``base``.

    Attributes
    ----------
    spec
        What it was loaded from.
    urdf
        The URDF file used.
    model
        Reduced model, root joints placed at ``base``, gravity ``(0, 0, −g)``.
    tool_frame_id
        Index of ``spec.tool_frame`` in ``model.frames``.
    joint_names
        The free joints, in ``q`` order, (6,).
    q_lower, q_upper
        Joint position limits from the URDF, (6,).
    torque_limits, velocity_limits
        Effective limits (scenario if given, else URDF), (6,) [N·m], [rad/s].
    acceleration_limits
        (6,) [rad/s²] or ``None``.
    friction
        Viscous friction, (6,) [N·m·s/rad].
    urdf_torque_limits, urdf_velocity_limits
        What the URDF says, (6,), for reports.
    """

    spec: SpatialRobotSpec
    urdf: Path
    model: pin.Model
    tool_frame_id: int
    joint_names: tuple[str, ...]
    q_lower: np.ndarray
    q_upper: np.ndarray
    torque_limits: np.ndarray
    velocity_limits: np.ndarray
    acceleration_limits: np.ndarray | None
    friction: np.ndarray
    urdf_torque_limits: np.ndarray
    urdf_velocity_limits: np.ndarray
    gravity: float = field(default=9.81)

    @property
    def name(self) -> str:
        return self.spec.name

    @property
    def nv(self) -> int:
        return int(self.model.nv)

    @property
    def q_init(self) -> np.ndarray:
        return np.asarray(self.spec.q_init, dtype=float)


def _parse_urdf(spec: SpatialRobotSpec) -> tuple[Path, pin.Model]:
    if spec.model is not None:
        path = model_path(spec.model, spec.f("model"))
        fld = spec.f("model")
    else:
        path = Path(os.path.expanduser(str(spec.urdf)))
        fld = spec.f("urdf")
    if not path.is_file():
        raise RobotModelError(fld, f"URDF file {str(path)!r} does not exist")
    with _stderr_captured() as said:
        try:
            model = pin.buildModelFromUrdf(str(path))
        except Exception as exc:  # Pinocchio raises ValueError/RuntimeError with a long text
            text = str(exc).strip()
            first = text.splitlines()[0] if text else type(exc).__name__
            raise RobotModelError(fld, f"URDF {str(path)!r} does not parse: {first}") from None
    errors = [ln.strip() for ln in said() if ln.strip().startswith("Error:")]
    if errors:
        # urdfdom reports a malformed element (a mass of "nan") on stderr and drops it:
        # the link would plan massless
        what = errors[0].removeprefix("Error:").strip()
        raise RobotModelError(fld, f"URDF {str(path)!r} does not parse: {what}")
    _check_model(model, fld, path)
    return path, model


@contextmanager
def _stderr_captured() -> Iterator[Callable[[], list[str]]]:
    """What the C++ parser writes to file descriptor 2, kept off the user's terminal;
    the caller reads its lines after the block."""
    lines: list[str] = []
    try:
        saved = os.dup(2)
    except OSError:  # no stderr to redirect
        yield lambda: lines
        return
    with tempfile.TemporaryFile() as tmp:
        sys.stderr.flush()
        os.dup2(tmp.fileno(), 2)
        try:
            yield lambda: lines
        finally:
            os.dup2(saved, 2)
            os.close(saved)
            tmp.seek(0)
            lines.extend(tmp.read().decode("utf-8", "replace").splitlines())


def _check_model(model: pin.Model, fld: str, path: Path) -> None:
    """The loaded model's physics: finite non-negative masses, symmetric positive
    semi-definite inertias, finite joint limits (a URDF may read as numbers that no
    arm has)."""
    where = f"URDF {str(path)!r}"
    for j in range(1, model.njoints):
        Y = model.inertias[j]
        m, inertia = float(Y.mass), np.asarray(Y.inertia, dtype=float)
        name = model.names[j]
        if not (np.isfinite(m) and m >= 0):
            raise RobotModelError(fld, f"{where}: the body of joint {name!r} has mass {m!r}")
        ev = (
            np.linalg.eigvalsh(0.5 * (inertia + inertia.T))
            if np.all(np.isfinite(inertia))
            else [np.nan]
        )
        if not (np.all(np.isfinite(ev)) and min(ev) >= -1e-12 * max(1.0, max(abs(e) for e in ev))):
            raise RobotModelError(
                fld,
                f"{where}: the body of joint {name!r} has an inertia that is not "
                f"positive semi-definite ({inertia.tolist()!r})",
            )
    for key in ("lowerPositionLimit", "upperPositionLimit", "effortLimit", "velocityLimit"):
        v = np.asarray(getattr(model, key), dtype=float)
        if np.any(np.isnan(v)):
            raise RobotModelError(fld, f"{where}: {key} holds NaN ({v.tolist()!r})")


def _place_root(model: pin.Model, base: pin.SE3) -> None:
    """Move everything attached to the universe by ``base`` (in place)."""
    for j in range(1, model.njoints):
        if model.parents[j] == 0:
            model.jointPlacements[j] = base * model.jointPlacements[j]
    for i in range(1, len(model.frames)):
        fr = model.frames[i]
        if fr.parentJoint == 0:
            fr.placement = base * fr.placement
            model.frames[i] = fr


def _limits(spec: SpatialRobotSpec, key: str, urdf: np.ndarray, names: Sequence[str]) -> np.ndarray:
    given = getattr(spec, key)
    if given is not None:
        return np.asarray(given, dtype=float)
    bad = [n for n, v in zip(names, urdf, strict=True) if not (np.isfinite(v) and v > 0)]
    if bad:
        what = "effort" if key == "torque_limits" else "velocity"
        raise RobotModelError(
            spec.f(key),
            f"the URDF gives no (zero) {what} limit for {', '.join(bad)}: set {key} "
            "explicitly in the scenario",
        )
    return np.asarray(urdf, dtype=float).copy()


def _locked(full: pin.Model, spec: SpatialRobotSpec) -> pin.Model:
    """The model with ``spec.locked_joints`` fixed at their values (checked)."""
    names = [full.names[j] for j in range(1, full.njoints)]
    lock_ids = []
    qref = pin.neutral(full)
    for jname, value in spec.locked_joints:
        if not full.existJointName(jname):
            raise RobotModelError(
                spec.f("locked_joints"), f"unknown joint {jname!r}; joints: {', '.join(names)}"
            )
        jid = full.getJointId(jname)
        jm = full.joints[jid]
        if jm.nq != 1:
            raise RobotModelError(
                spec.f("locked_joints"), f"joint {jname!r} has {jm.nq} coordinates"
            )
        lo, hi = full.lowerPositionLimit[jm.idx_q], full.upperPositionLimit[jm.idx_q]
        if not lo <= value <= hi:
            raise ScenarioError(
                spec.f(f"locked_joints.{jname}"),
                f"{value!r} is outside the limits [{lo:g}, {hi:g}]",
            )
        qref[jm.idx_q] = value
        lock_ids.append(jid)
    return pin.buildReducedModel(full, lock_ids, qref) if lock_ids else full


def _free_joints(model: pin.Model, spec: SpatialRobotSpec) -> list[str]:
    """The names of the free joints: exactly ``NFREE`` 1-DoF ones, and the tool frame."""
    free = [model.names[j] for j in range(1, model.njoints)]
    multi = [
        model.names[j]
        for j in range(1, model.njoints)
        if model.joints[j].nv != 1 or model.joints[j].nq != 1
    ]
    if multi:
        raise RobotModelError(
            spec.f("model" if spec.model else "urdf"),
            f"joints {', '.join(multi)} are not 1-DoF revolute/prismatic joints (continuous "
            "or multi-DoF joints are not supported)",
        )
    if model.nv != NFREE:
        hint = (
            f"lock {model.nv - NFREE} of them with locked_joints (a redundant arm with a "
            "redundancy resolution is a later step)"
            if model.nv > NFREE
            else "a rigid grasp needs 6"
        )
        raise RobotModelError(
            spec.f("locked_joints"),
            f"{model.nv} free joints after locked_joints ({', '.join(free)}), expected "
            f"exactly {NFREE}: {hint}",
        )
    if not model.existFrame(spec.tool_frame):
        frames = sorted({fr.name for fr in model.frames} - {"universe"})
        raise RobotModelError(
            spec.f("tool_frame"), f"unknown frame {spec.tool_frame!r}; frames: {', '.join(frames)}"
        )
    _check_tool_moves(model, spec, free)
    return free


def _check_tool_moves(model: pin.Model, spec: SpatialRobotSpec, free: list[str]) -> None:
    """Every free joint must move the tool frame: a frame on the base or on a link
    before the wrist cannot follow a 6-DoF grasp pose (its Jacobian is singular)."""
    j = int(model.frames[model.getFrameId(spec.tool_frame)].parentJoint)
    moving = set()
    while j > 0:
        moving.add(model.names[j])
        j = int(model.parents[j])
    still = [n for n in free if n not in moving]
    if not moving:
        raise RobotModelError(
            spec.f("tool_frame"),
            f"no joint moves frame {spec.tool_frame!r} (it is fixed to the base): the "
            "tool frame must be on the last link",
        )
    if still:
        raise RobotModelError(
            spec.f("tool_frame"),
            f"frame {spec.tool_frame!r} is not moved by {', '.join(still)}: the tool "
            "frame must be on the last link (all 6 free joints move it)",
        )


def _checked_q_init(
    model: pin.Model, spec: SpatialRobotSpec, free: list[str]
) -> tuple[np.ndarray, np.ndarray]:
    """The joints' position limits (lower, upper), with ``q_init`` checked inside them."""
    q0 = np.asarray(spec.q_init)
    if q0.shape != (NFREE,):
        raise ScenarioError(
            spec.f("q_init"),
            f"expected {NFREE} values (joints {', '.join(free)}), got {given(spec.q_init)}",
        )
    lo = np.array(model.lowerPositionLimit, dtype=float)
    hi = np.array(model.upperPositionLimit, dtype=float)
    out = np.flatnonzero((q0 < lo) | (q0 > hi))
    if out.size:
        j = int(out[0])
        raise ScenarioError(
            spec.f("q_init"),
            f"{free[j]} = {float(q0[j])!r} is outside its limits [{lo[j]:g}, {hi[j]:g}]",
        )
    return lo, hi


def load_arm(spec: SpatialRobotSpec, gravity: float = 9.81) -> SpatialArm:
    """Load, reduce and place the robot's model; check frames, joints, seed and limits.

    Raises
    ------
    RobotModelError
        Missing or malformed URDF, unknown model, unknown ``tool_frame`` (the message
        lists the frames), unknown locked joint (lists the joints), not exactly 6 free
        1-DoF joints, zero URDF limits without explicit ones.
    ScenarioError
        ``q_init`` of the wrong length or outside the joint limits; a locked value
        outside its joint's limits.
    """
    path, full = _parse_urdf(spec)
    model = _locked(full, spec)
    free = _free_joints(model, spec)
    lo, hi = _checked_q_init(model, spec, free)
    _place_root(model, spec.base)
    model.gravity.linear = np.array([0.0, 0.0, -float(gravity)])
    u_eff = np.array(model.effortLimit, dtype=float)
    u_vel = np.array(model.velocityLimit, dtype=float)
    if spec.model in SUSPECT_LIMITS and (
        spec.torque_limits is None or spec.velocity_limits is None
    ):
        log.warning("robot %r: %s", spec.name, SUSPECT_LIMITS[spec.model])
    return SpatialArm(
        spec=spec,
        urdf=path,
        model=model,
        tool_frame_id=int(model.getFrameId(spec.tool_frame)),
        joint_names=tuple(free),
        q_lower=lo,
        q_upper=hi,
        torque_limits=_limits(spec, "torque_limits", u_eff, free),
        velocity_limits=_limits(spec, "velocity_limits", u_vel, free),
        acceleration_limits=None
        if spec.acceleration_limits is None
        else np.asarray(spec.acceleration_limits, dtype=float),
        friction=np.zeros(NFREE)
        if spec.friction is None
        else np.asarray(spec.friction, dtype=float),
        urdf_torque_limits=u_eff,
        urdf_velocity_limits=u_vel,
        gravity=float(gravity),
    )
