"""The Pinocchio model of a planar 3R arm: revolute-z joints in the vertical plane.

Links lie along their local ``x``, each a uniform rod unless ``link_com`` and
``link_inertia`` say otherwise (design.md §2); the tool frame is the far end of link 3.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from ...core.dynamics import ArmDynamics
from .spec import Robot

__all__ = [
    "build_model",
]

TOOL_FRAME = "tool"


def build_model(robot: Robot, gravity: float) -> pin.Model:
    """A Pinocchio model of the planar 3R arm: revolute-z joints, gravity ``(0, −g, 0)``.

    Joint 1 sits at the base; joint k+1 at ``(L_k, 0, 0)`` in link k's frame. Link k's
    COM is at ``(link_com_k, 0, 0)``; its inertia about the COM has ``Izz = link_inertia_k``.
    A frame ``"tool"`` marks the tool point at ``(L3, 0, 0)`` in link 3.
    """
    model = pin.Model()
    model.name = robot.name
    model.gravity.linear = np.array([0.0, -gravity, 0.0])
    parent = 0
    offsets = [np.array([robot.base[0], robot.base[1], 0.0])] + [
        np.array([L, 0.0, 0.0]) for L in robot.link_lengths[:-1]
    ]
    for k in range(len(robot.link_lengths)):
        jid = model.addJoint(
            parent, pin.JointModelRZ(), pin.SE3(np.eye(3), offsets[k]), f"{robot.name}_joint{k + 1}"
        )
        izz = robot.link_inertia[k]
        inertia = pin.Inertia(
            robot.link_masses[k],
            np.array([robot.link_com[k], 0.0, 0.0]),
            np.diag([1e-9 + 1e-3 * izz, izz, izz]),  # only Izz acts in the plane
        )
        model.appendBodyToJoint(jid, inertia, pin.SE3.Identity())
        model.addJointFrame(jid)
        parent = jid
    tool = pin.SE3(np.eye(3), np.array([robot.link_lengths[-1], 0.0, 0.0]))
    model.addFrame(pin.Frame(TOOL_FRAME, parent, tool, pin.FrameType.OP_FRAME))
    return model


def make_arm(robot: Robot, gravity: float) -> ArmDynamics:
    model = build_model(robot, gravity)
    return ArmDynamics(
        model=model, pool=pin.ModelPool(model, 1), friction=np.asarray(robot.friction, dtype=float)
    )
