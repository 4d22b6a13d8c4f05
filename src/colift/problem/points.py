"""What the motion needs at path points between grid nodes (:class:`Points`): the
continuous-time check and an export at controller rate evaluate the torques there by
inverse dynamics of the actual motion.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..core.arrays import _cut
from ..core.dynamics import ArmDynamics
from ..core.wrench import GraspAction, MatrixGraspAction, PanelWrench
from ..layout import RobotIndex
from .problem import Problem

__all__ = [
    "Points",
    "build_points",
    "points_for",
    "points_of",
    "points_subset",
]


@dataclass(frozen=True)
class Points:
    """What the motion needs at path points that need not be grid nodes (shapes: M points).

    The exact kinematics of every robot (``joints``), the grasp map as an action on
    wrenches (``grasp``: ``W F`` and ``W⁺ v``, from the robots' kind:
    ``RobotKind.grasp_action``) and the panel
    wrench; no dynamics coefficients and no null basis: the torques are found there by
    inverse dynamics of the actual motion (:func:`colift.planning.continuous.motion_at`).
    """

    index: RobotIndex
    s: np.ndarray
    joints: tuple[Any, ...]
    arms: tuple[ArmDynamics, ...]
    grasp: GraspAction
    wrench: PanelWrench
    #: the path samples at ``s`` (what another payload's wrench is computed from) and
    #: the payload ``wrench`` is for (``None``: the nominal)
    path: Any = None
    payload: Any = None

    @property
    def W(self) -> np.ndarray:
        """``W`` (M, w, w·n)."""
        return self.grasp.W

    @property
    def Wpinv(self) -> np.ndarray:
        """``W⁺`` (M, w·n, w)."""
        return self.grasp.Wpinv


def points_of(pb: Problem, idx: np.ndarray | None = None) -> Points:
    """The :class:`Points` of a problem's grid nodes (all, or ``idx``)."""
    pts = Points(
        index=pb.index,
        s=pb.s,
        joints=pb.joints,
        arms=pb.arms,
        grasp=MatrixGraspAction(pb.grasp.W, pb.grasp.Wpinv),
        wrench=pb.wrench,
        path=pb.path,
        payload=pb.payload,
    )
    if idx is None:
        return pts
    N = pb.N
    return dataclasses.replace(
        pts,
        **{
            f.name: _cut(getattr(pts, f.name), idx, N)
            for f in dataclasses.fields(pts)
            if f.name not in ("index", "arms", "payload")
        },
    )


def build_points(pb: Problem, s: np.ndarray) -> Points:
    """:class:`Points` of the scenario of ``pb`` at path points ``s`` (M,), between its
    grid nodes (the continuous-time check, an export at controller rate).

    The kind's IK at ``s`` (``RobotKind.sample``), seeded from the grid's joint path
    where its IK is numeric.
    """
    sc = pb.scenario
    s = np.asarray(s, dtype=float)
    kind = sc.kind
    s, ps, joints = kind.sample(sc, s, near=pb.geometry)
    return Points(
        index=pb.index,
        s=s,
        joints=joints,
        arms=pb.arms,
        grasp=kind.grasp_action(sc, ps),
        wrench=kind.panel_wrench(sc, ps, pb.payload),
        path=ps,
        payload=pb.payload,
    )


def points_subset(pts: Points, idx: np.ndarray) -> Points:
    """``pts`` at its points ``idx`` only: every per-point array (first axis of length
    ``M``) of the kinematics, the grasp action, the wrench and the path samples taken
    (each point's numbers are its own: the same as made for those points alone)."""
    M = pts.s.shape[0]
    return dataclasses.replace(
        pts,
        **{
            f.name: _cut(getattr(pts, f.name), idx, M)
            for f in dataclasses.fields(pts)
            if f.name not in ("index", "arms", "payload")
        },
    )


def points_for(pts: Points, pb: Problem) -> Points:
    """``pts`` with the panel wrench of ``pb``'s payload (the kinematics are the same
    for every payload: no IK again)."""
    if pts.payload == pb.payload:
        return pts
    sc = pb.scenario
    wrench = sc.kind.panel_wrench(sc, pts.path, pb.payload)
    return dataclasses.replace(pts, wrench=wrench, payload=pb.payload)
