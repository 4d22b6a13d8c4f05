"""A spatial scenario's robot (:class:`SpatialRobot`), validated and resolved against
its URDF on construction, and the cache of loaded arms (:func:`_load_arm_cached`)
that every scenario, problem and replay of the same robot shares.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path
from typing import Any

from ...errors import ColiftError

__all__ = ["SpatialRobot"]


@dataclass(frozen=True)
class SpatialRobot:
    """One spatial arm from a URDF (design.md §8), validated and resolved on construction.

    The fields are those of :class:`~colift.robots.spatial.robot.SpatialRobotSpec`.
    Construction loads the URDF (cached) and checks the tool frame, the locked joints,
    the number of free joints and ``q_init``; ``torque_limits`` and ``velocity_limits``
    left ``None`` become the URDF's effort and velocity limits, ``friction`` ``None``
    becomes zeros, so that a resolved robot reads the same as one that gave every value
    (a joint's velocity or acceleration limit ``inf`` leaves that joint unlimited).
    ``urdf`` is kept as given (absolute once read from a file:
    :func:`~colift.robots.spatial.schema.parse_robot` resolves it against the scenario
    file's directory). ``joint_names`` are the free joints, in ``q`` order.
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
    joint_names: tuple[str, ...] = field(default=(), compare=False)

    def __post_init__(self) -> None:
        spec = self.spec  # validates every field (one line naming the robot and field)
        arm = _load_arm_cached(spec, 9.81)
        put = lambda k, v: object.__setattr__(self, k, v)  # noqa: E731
        for k in ("base_xyz", "base_rpy", "grasp_xyz", "grasp_rpy", "q_init", "locked_joints"):
            put(k, getattr(spec, k))
        put("torque_limits", tuple(float(v) for v in arm.torque_limits))
        put("velocity_limits", tuple(float(v) for v in arm.velocity_limits))
        put("acceleration_limits", spec.acceleration_limits)
        put("jerk_limits", _none_if_unlimited(spec.jerk_limits))
        put("torque_rate_limits", _none_if_unlimited(spec.torque_rate_limits))
        put("friction", tuple(float(v) for v in arm.friction))
        put("joint_names", tuple(arm.joint_names))

    @property
    def spec(self) -> Any:
        """The :class:`~colift.robots.spatial.robot.SpatialRobotSpec` of this robot."""
        from .robot import SpatialRobotSpec

        return SpatialRobotSpec(
            name=self.name,
            tool_frame=self.tool_frame,
            base_xyz=self.base_xyz,
            base_rpy=self.base_rpy,
            grasp_xyz=self.grasp_xyz,
            grasp_rpy=self.grasp_rpy,
            q_init=self.q_init,
            model=self.model,
            urdf=self.urdf,
            locked_joints=tuple(tuple(x) for x in self.locked_joints),  # type: ignore[misc]
            torque_limits=self.torque_limits,
            velocity_limits=self.velocity_limits,
            acceleration_limits=self.acceleration_limits,
            jerk_limits=self.jerk_limits,
            torque_rate_limits=self.torque_rate_limits,
            friction=self.friction,
        )

    def arm(self, gravity: float) -> Any:
        """The loaded :class:`~colift.robots.spatial.robot.SpatialArm` (cached)."""
        return _load_arm_cached(self._resolved_spec, float(gravity))

    @cached_property
    def _resolved_spec(self) -> Any:
        """:attr:`spec` of the resolved robot, built once (it validates every field)."""
        return self.spec

    @property
    def dofs(self) -> int:
        return len(self.q_init)


def _none_if_unlimited(lims: tuple[float, ...] | None) -> tuple[float, ...] | None:
    """``None`` for no limits or every joint ``inf`` (no rows at all, as the planar kind)."""
    if lims is None or all(v == float("inf") for v in lims):
        return None
    return lims


_ARM_CACHE: dict[Any, Any] = {}
#: the URDF file of each named model already resolved (see :func:`_load_arm_cached`)
_MODEL_FILES: dict[str, Path] = {}


def _load_arm_cached(spec: Any, gravity: float) -> Any:
    """:func:`colift.robots.spatial.robot.load_arm`, memoised on the (hashable) spec, the
    gravity and the URDF file's modification time."""
    from .robot import load_arm, model_path

    try:
        if spec.model is None:
            src = Path(str(spec.urdf))
        else:
            # model_path asks importlib.metadata, ~17 ms a call: resolved once per model
            src = _MODEL_FILES.get(spec.model) or model_path(spec.model)
        mtime = src.stat().st_mtime_ns
        if spec.model is not None:
            _MODEL_FILES[spec.model] = src
    except (OSError, ColiftError):
        if spec.model is not None:
            _MODEL_FILES.pop(spec.model, None)
        mtime = None  # load_arm reports it
    key = (spec, gravity, mtime)
    arm = _ARM_CACHE.get(key)
    if arm is None:
        arm = load_arm(spec, gravity)
        if len(_ARM_CACHE) > 64:
            _ARM_CACHE.clear()
        _ARM_CACHE[key] = arm
    return arm
