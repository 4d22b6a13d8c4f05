"""The MuJoCo model of a cell of planar 3R arms, as MJCF text (no MuJoCo import).

Each arm a chain of hinge joints about ``z`` with the scenario's link masses, COMs
and inertias and its viscous friction as joint damping; the panel a body with
slide-x, slide-y and hinge-z joints at the panel frame's origin (``qpos`` = the path's
pose ``(x, y, θ)``), its mass and inertia at its COM (``[object] com``, panel frame)
and a massless box spanning the grasp points; each tool site equality-welded to the
panel's grasp site with the settings' ``solref``/``solimp``; one motor per joint,
saturating at the torque limit plus the tolerance the plan was accepted with. Gravity
``(0, −g, 0)``, contacts disabled, the implicit-fast integrator.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from ..base import PlannedCell, SceneSettings
from .spec import Robot

__all__ = ["build_mjcf"]


def _fmt(v: float) -> str:
    return f"{v:.10g}"


def build_mjcf(
    sc: PlannedCell, q0: Sequence[np.ndarray], X0: np.ndarray, settings: SceneSettings
) -> str:
    """MJCF text for the cell (its arms, panel, welds and motors); the start, joint
    angles ``q0`` and panel pose ``X0``, is set on the data
    (:class:`~colift.robots.planar.views.PlanarReplay`), not in the model."""
    parts = [
        f'<mujoco model="colift_{sc.name}">',
        '  <compiler angle="radian" autolimits="true"/>',
        f'  <option timestep="{_fmt(settings.timestep)}" gravity="0 {_fmt(-sc.gravity)} 0" '
        'integrator="implicitfast" jacobian="dense">',
        '    <flag contact="disable"/>',
        "  </option>",
        "  <worldbody>",
    ]
    for rob in sc.robots:
        parts += _arm(rob)
    parts += _panel(sc)
    parts += ["    </body>", "  </worldbody>", "  <equality>"]
    sr = " ".join(_fmt(v) for v in settings.solref)
    si = " ".join(_fmt(v) for v in settings.solimp)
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
        for k in range(len(rob.link_lengths)):
            U = rob.torque_limits[k] * margin
            parts.append(
                f'    <motor name="{rob.name}_motor{k + 1}" '
                f'joint="{rob.name}_joint{k + 1}" '
                f'ctrlrange="{_fmt(-U)} {_fmt(U)}" gear="1"/>'
            )
    parts += ["  </actuator>", "</mujoco>"]
    return "\n".join(parts) + "\n"


def _arm(rob: Robot) -> list[str]:
    """One arm's nested link bodies, from its base to the tool site."""
    parts = []
    indent = "    "
    closers = []
    for k, L in enumerate(rob.link_lengths):
        pos = (
            f"{_fmt(rob.base[0])} {_fmt(rob.base[1])} 0"
            if k == 0
            else f"{_fmt(rob.link_lengths[k - 1])} 0 0"
        )
        izz = rob.link_inertia[k]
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
    tool = _fmt(rob.link_lengths[-1])
    parts.append(f'{indent}<site name="{rob.name}_tool" pos="{tool} 0 0"/>')
    return parts + list(reversed(closers))


def _panel(sc: PlannedCell) -> list[str]:
    """The panel body (left open): its three joints at the panel frame's origin (the
    path's point), its mass and inertia at the COM, its box and grasp sites."""
    # the panel's (massless, visual) box spans every grasp point along its x axis
    gx = [r.grasp[0] for r in sc.robots]
    half = 0.5 * (max(gx) - min(gx)) or 0.5
    mid = 0.5 * (max(gx) + min(gx))
    cx, cy = sc.com  # the COM in the panel frame: the body's frame is the path's
    parts = [
        '    <body name="panel" pos="0 0 0">',
        '      <joint name="panel_x" type="slide" axis="1 0 0"/>',
        '      <joint name="panel_y" type="slide" axis="0 1 0"/>',
        '      <joint name="panel_theta" type="hinge" axis="0 0 1"/>',
        f'      <inertial pos="{_fmt(cx)} {_fmt(cy)} 0" mass="{_fmt(sc.mass)}" '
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
    return parts
