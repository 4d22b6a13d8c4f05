"""The one exception tree of colift.

Every error a user can cause derives from :class:`ColiftError`. Messages name
the offending field (or robot and path parameter) and the value, so that the
CLI can print them as one line.
"""

from __future__ import annotations

__all__ = [
    "ColiftError",
    "InfeasibleProblemError",
    "JointLimitError",
    "KinematicsError",
    "ResultFileError",
    "RobotModelError",
    "ScenarioError",
    "SingularPoseError",
    "StrategyError",
    "UnreachablePoseError",
]


class ColiftError(Exception):
    """Base class of every error colift raises on purpose."""


class ScenarioError(ColiftError, ValueError):
    """A scenario file or dictionary is malformed.

    Parameters
    ----------
    field
        Dotted path of the offending field, e.g. ``robots[1].link_lengths``.
    message
        What is wrong, including the value.
    """

    def __init__(self, field: str, message: str) -> None:
        self.field = field
        super().__init__(f"{field}: {message}")


class KinematicsError(ColiftError, ValueError):
    """A grasp pose on the path cannot be realised by a robot."""

    def __init__(self, robot: str, s: float, message: str) -> None:
        self.robot = robot
        self.s = s
        super().__init__(f"robot {robot!r} at s={s:.6g}: {message}")


class UnreachablePoseError(KinematicsError):
    """The grasp point lies outside the robot's workspace."""


class SingularPoseError(KinematicsError):
    """The robot's Jacobian is singular (or nearly so) on the path."""


class JointLimitError(KinematicsError):
    """The joint path leaves a joint's position limits (from the URDF)."""


class RobotModelError(ScenarioError):
    """A robot model cannot be loaded: missing or malformed URDF, unknown ``model``,
    unknown frame or joint, wrong number of free joints, missing optional package."""


class InfeasibleProblemError(ColiftError, ValueError):
    """The robots cannot even hold the panel at rest somewhere on the path."""


class StrategyError(ColiftError, ValueError):
    """An unknown load-distribution strategy was requested."""


class ResultFileError(ColiftError, ValueError):
    """A result JSON file cannot be read or lacks a field."""


class EliminationError(StrategyError):
    """The exact elimination of η does not apply: the rows' η-coefficients are rank
    deficient at some point (their facets would all vanish and the rows be lost)."""
