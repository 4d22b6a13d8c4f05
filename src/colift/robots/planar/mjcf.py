"""The MuJoCo model of a cell of planar 3R arms, as MJCF text (no MuJoCo import).

Each arm a chain of hinge joints about ``z`` with the scenario's link masses, COMs
and inertias and its viscous friction as joint damping; the panel a body with
slide-x, slide-y and hinge-z joints at the panel frame's origin (``qpos`` = the path's
pose ``(x, y, θ)``), its mass and inertia at its COM (``[object] com``, panel frame)
and a massless box spanning the grasp points; each tool site equality-welded to the
panel's grasp site with the settings' ``solref``/``solimp``; one motor per joint,
saturating at the torque limit plus the tolerance the plan was accepted with. Gravity
``(0, −g, 0)``, contacts disabled, the implicit-fast integrator.

With ``contacts``, the collision world's bodies (:class:`.collision.PlanarWorld`, the
clearance check's) join as detection-only geoms named ``contact/<body>`` (``contype =
conaffinity = 0``, massless, in bodies whose inertia is given, so the dynamics do not
change): a link the capsule of its ``link_radius`` between its joints, the panel its
box (or the segment through the grasp points: a capsule of 1 nm), a rectangle a box
and a disc a sphere of its radius, all centred on the plane ``z = 0`` (a box 2 m deep),
the floor a plane facing ``+y``. A body symmetric about that plane meets another there,
so each pair's distance is the planar one; overlapping, MuJoCo's penetration depth
and the check's overlap (polygons at 0, less the radii) differ.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from ..base import PlannedCell, SceneSettings
from .collision import PlanarWorld
from .spec import Robot

__all__ = ["build_mjcf", "contact_geoms"]


def _fmt(v: float) -> str:
    return f"{v:.10g}"


def build_mjcf(
    sc: PlannedCell,
    q0: Sequence[np.ndarray],
    X0: np.ndarray,
    settings: SceneSettings,
    contacts: bool = False,
) -> str:
    """MJCF text for the cell (its arms, panel, welds and motors; with ``contacts``
    the collision world's bodies as detection-only geoms); the start, joint angles
    ``q0`` and panel pose ``X0``, is set on the data
    (:class:`~colift.robots.planar.views.PlanarReplay`), not in the model."""
    extra = contact_geoms(sc) if contacts else {}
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
        parts += _arm(rob, extra)
    parts += [f"    {g}" for g in extra.get("world", [])]
    parts += _panel(sc) + [f"      {g}" for g in extra.get("panel", [])]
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


def _arm(rob: Robot, extra: dict[str, list[str]]) -> list[str]:
    """One arm's nested link bodies, from its base to the tool site (each with its
    ``extra`` geoms)."""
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
        parts += [f"{indent}  {g}" for g in extra.get(f"{rob.name}_link{k + 1}", [])]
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


#: a detection geom's flags: no contact in the physics, no mass, drawn in group 3
_DETECT = 'contype="0" conaffinity="0" mass="0" group="3"'
#: the depth [m] of a rectangle's box across the plane (any positive value measures
#: the same distances in the plane; a deep box keeps MuJoCo's overlaps in the plane)
_DEPTH = 1.0
#: the radius [m] of a body the check treats as a segment (a panel without a size, a
#: link of ``link_radius`` 0): MuJoCo's capsules need one
_THIN = 1e-9


def contact_geoms(sc: PlannedCell) -> dict[str, list[str]]:
    """The collision world's bodies as detection-only geoms, by the MJCF body that
    carries them (``"world"`` for the fixtures), each named ``contact/<body name>``
    (:data:`_DETECT`)."""
    world = PlanarWorld(sc)
    out: dict[str, list[str]] = {}
    for k, body in enumerate(world.bodies):
        what, idx, V, n, r = world.part(k)
        name = f'name="contact/{body.name}"'
        if what == "link":
            rob = sc.robots[idx // 3]
            L = rob.link_lengths[idx % 3]
            where, geom = f"{rob.name}_link{idx % 3 + 1}", _capsule(0.0, L, r)
        elif what == "floor":  # a plane through y = floor, its normal (local z) along +y
            c = math.sqrt(0.5)
            where = "world"
            geom = f'type="plane" pos="0 {_fmt(world.floor)} 0" quat="{_fmt(c)} {_fmt(-c)} 0 0"'
            geom += ' size="0 0 1"'
        else:
            where = "panel" if what == "panel" else "world"
            geom = _polygon(V, n, r)
        out.setdefault(where, []).append(f"<geom {name} {geom} {_DETECT}/>")
    return out


def _capsule(a: float, b: float, r: float) -> str:
    """A capsule along the local ``x`` from ``a`` to ``b`` of radius ``r``."""
    return f'type="capsule" fromto="{_fmt(a)} 0 0 {_fmt(b)} 0 0" size="{_fmt(max(r, _THIN))}"'


def _polygon(V: np.ndarray, n: int, r: float) -> str:
    """The geom of a polygon of ``n`` vertices ``V`` swept by ``r``: a disc (one
    vertex) a sphere, a segment a capsule, a rectangle a box (its centre and the
    direction of its first edge)."""
    if n == 1:
        return f'type="sphere" pos="{_fmt(V[0, 0])} {_fmt(V[0, 1])} 0" size="{_fmt(r)}"'
    if n == 2:  # the segment through the panel's grasp points, along its x
        return _capsule(float(V[0, 0]), float(V[1, 0]), r)
    c = V[:4].mean(axis=0)
    e1, e2 = V[1] - V[0], V[3] - V[0]
    th = math.atan2(e1[1], e1[0])
    half = (0.5 * float(np.hypot(*e1)), 0.5 * float(np.hypot(*e2)), 0.5 * _DEPTH)
    return (
        f'type="box" pos="{_fmt(c[0])} {_fmt(c[1])} 0" '
        f'quat="{_fmt(math.cos(th / 2))} 0 0 {_fmt(math.sin(th / 2))}" '
        f'size="{" ".join(_fmt(h) for h in half)}"'
    )
