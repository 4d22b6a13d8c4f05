"""A MuJoCo model of the scene, built from the same URDFs by MuJoCo's own URDF import.

Per robot: the URDF text with its ``<visual>`` elements dropped (example-robot-data's are
DAE, which MuJoCo does not read) and the ``package://`` paths of its STL collision meshes
resolved (or all meshes dropped, ``meshes=False``: they do not enter the dynamics), parsed
by :meth:`mujoco.MjSpec.from_string` with ``fusestatic="false"`` so that the tool link
stays a body. Joint damping is the scenario's viscous ``friction`` (what the planner
uses), not the URDF's ``<dynamics damping>``; no armature, no dry friction. The robot's
bodies are attached at its ``base`` under the prefix
``"<name>/"``; locked joints are removed and their value folded into the child body's
pose. The panel is a free body with its mass, COM and inertia and a box geom; one weld
per grasp ties the site ``"<name>/grasp_tool"`` (the tool frame) to the panel site
``"panel/grasp_<name>"`` (the grasp pose ``G``); one motor per free joint with
``ctrlrange = ±torque_limit``. Contacts are disabled; gravity ``(0, 0, −g)``.

With a collision ``world`` (:class:`.collision.SpatialWorld`, the clearance check's),
its bodies join as detection-only geoms named ``contact/<body>`` (``contype =
conaffinity = 0``, no mass, no density; the dynamics do not change): each link's coal
geometry on the MuJoCo body of its Pinocchio joint at the same placement (a mesh's
convex hull as a MuJoCo mesh of the hull's vertices: MuJoCo measures a mesh by its
convex hull, the same one), the panel's box on its COM, the obstacles' boxes,
cylinders and spheres, the floor a plane.
"""

from __future__ import annotations

import re
from collections.abc import Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import mujoco
import numpy as np
import pinocchio as pin

from ...errors import RobotModelError
from .panel import PanelSpec
from .robot import SpatialArm

__all__ = ["SceneModel", "build_scene", "quat_wxyz", "urdf_for_mujoco"]

_PKG = re.compile(r'filename="package://([^/"]+)/([^"]*)"')


def quat_wxyz(R: np.ndarray) -> np.ndarray:
    """MuJoCo's ``(w, x, y, z)`` quaternion of a rotation matrix (3, 3) → (4,)."""
    q = np.zeros(4)
    mujoco.mju_mat2Quat(q, np.ascontiguousarray(R, dtype=float).ravel())
    return q


def urdf_for_mujoco(urdf: Path, meshes: bool = True) -> str:
    """The URDF text ready for MuJoCo: visuals dropped, ``package://`` resolved against the
    directory that holds the package (example-robot-data: ``share/``), non-STL meshes
    dropped, and ``fusestatic="false"``; ``meshes=False`` drops every collision too."""
    text = urdf.read_text()
    text = re.sub(r"<visual\b.*?</visual>", "", text, flags=re.S)

    def collision(m: re.Match[str]) -> str:
        block = m.group(0)
        if not meshes:
            return ""
        fm = re.search(r'filename="([^"]+)"', block)
        if fm is None:
            return block
        name = fm.group(1)
        pm = _PKG.match(f'filename="{name}"')
        if pm:
            root = _package_root(urdf, pm.group(1))
            path = root / pm.group(2) if root is not None else None
        else:
            path = (urdf.parent / name) if not Path(name).is_absolute() else Path(name)
        if path is None or path.suffix.lower() != ".stl" or not path.is_file():
            return ""
        return block.replace(f'filename="{name}"', f'filename="{path}"')

    text = re.sub(r"<collision\b.*?</collision>", collision, text, flags=re.S)
    return re.sub(
        r"(<robot\b[^>]*>)",
        r'\1<mujoco><compiler fusestatic="false" discardvisual="false" strippath="false"/>'
        r"</mujoco>",
        text,
        count=1,
    )


def _package_root(urdf: Path, package: str) -> Path | None:
    """The directory ``d`` such that ``package://<package>/x`` is ``d/x``: the nearest
    ancestor of the URDF named ``package``."""
    for parent in urdf.parents:
        if parent.name == package:
            return parent
    return None


def _lock(spec: mujoco.MjSpec, jname: str, value: float, robot: str) -> None:
    """Remove joint ``jname`` and fold its value into its body's pose."""
    joint = spec.joint(jname)
    if joint is None:
        raise RobotModelError(f"robots[{robot!r}].locked_joints", f"MuJoCo has no joint {jname!r}")
    body = joint.parent
    T0 = pin.XYZQUATToSE3(np.r_[body.pos, body.quat[1:], body.quat[0]])
    axis = np.asarray(joint.axis, dtype=float)
    axis = axis / np.linalg.norm(axis)
    p = np.asarray(joint.pos, dtype=float)
    if joint.type == mujoco.mjtJoint.mjJNT_HINGE:
        Rj = pin.exp3(axis * (value - joint.ref))
        Tj = pin.SE3(Rj, p - Rj @ p)
    elif joint.type == mujoco.mjtJoint.mjJNT_SLIDE:
        Tj = pin.SE3(np.eye(3), axis * (value - joint.ref))
    else:  # pragma: no cover - load_arm admits only 1-DoF joints
        raise RobotModelError(f"robots[{robot!r}].locked_joints", f"cannot lock {jname!r}")
    T = T0 * Tj
    body.pos = T.translation
    body.quat = quat_wxyz(T.rotation)
    spec.delete(joint)


@dataclass(frozen=True)
class SceneModel:
    """The compiled scene and the names that index it.

    Attributes
    ----------
    model
        The :class:`mujoco.MjModel`.
    joint_qpos
        Per robot, the ``qpos`` addresses of its 6 free joints in ``q`` order, (n, 6).
    joint_dof
        Per robot, the ``qvel`` addresses, (n, 6).
    panel_qpos
        ``qpos`` address of the panel's free joint (7 values: position, quaternion wxyz).
    actuators
        Per robot, the actuator ids in joint order, (n, 6).
    welds
        Equality ids, one per robot.
    """

    model: mujoco.MjModel
    joint_qpos: np.ndarray
    joint_dof: np.ndarray
    panel_qpos: int
    actuators: np.ndarray
    welds: tuple[int, ...]
    xml: str
    #: the geom of each of the collision world's bodies (empty: built without)
    contact_geoms: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=int))


def build_scene(
    arms: Sequence[SpatialArm],
    panel: PanelSpec,
    panel_pose: pin.SE3,
    gravity: float = 9.81,
    timestep: float = 1e-3,
    meshes: bool = True,
    world: Any = None,
) -> SceneModel:
    """Compile the scene; ``panel_pose`` is the panel frame's initial pose ``T_o(0)``;
    ``world``: a collision world whose bodies join as detection-only geoms."""
    top = mujoco.MjSpec()
    top.modelname = "colift"
    top.option.gravity = np.array([0.0, 0.0, -gravity])
    top.option.timestep = timestep
    top.option.disableflags |= int(mujoco.mjtDisableBit.mjDSBL_CONTACT)
    top.compiler.autolimits = True
    for arm in arms:
        _attach_arm(top, arm, meshes)
    pb = _add_panel(top, panel, panel_pose)
    for arm in arms:
        g = arm.spec.grasp
        pb.add_site(name=f"panel/grasp_{arm.name}", pos=g.translation, quat=quat_wxyz(g.rotation))
        top.add_equality(
            type=mujoco.mjtEq.mjEQ_WELD,
            objtype=mujoco.mjtObj.mjOBJ_SITE,
            name1=f"{arm.name}/grasp_tool",
            name2=f"panel/grasp_{arm.name}",
            name=f"weld_{arm.name}",
        )
        for jname, lim in zip(arm.joint_names, arm.torque_limits, strict=True):
            top.add_actuator(
                name=f"{arm.name}/{jname}",
                trntype=mujoco.mjtTrn.mjTRN_JOINT,
                target=f"{arm.name}/{jname}",
                ctrlrange=[-lim, lim],
                ctrllimited=1,
                gainprm=[1.0] + [0.0] * 9,
            )
    if world is not None:
        _add_contact_geoms(top, arms, pb, world)
    try:
        model = top.compile()
    except Exception as exc:
        raise RobotModelError("simulation", f"MuJoCo cannot compile the scene: {exc}") from None
    scene = _indexed(model, arms, top.to_xml())
    if world is None:
        return scene
    ids = np.array([model.geom(f"contact/{b.name}").id for b in world.bodies], dtype=int)
    return replace(scene, contact_geoms=ids)


def _attach_arm(top: mujoco.MjSpec, arm: SpatialArm, meshes: bool) -> None:
    """The arm's URDF read by MuJoCo (locked joints folded in, the planning model's
    friction as damping, a site on the tool frame), attached at its base as ``<name>/``."""
    name = arm.name
    try:
        child = mujoco.MjSpec.from_string(urdf_for_mujoco(arm.urdf, meshes))
    except Exception as exc:
        first = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
        raise RobotModelError(f"robots[{name!r}].urdf", f"MuJoCo cannot read it: {first}") from None
    for jname, value in arm.spec.locked_joints:
        _lock(child, jname, value, name)
    for jname, b in zip(arm.joint_names, arm.friction, strict=True):
        joint = child.joint(jname)  # the planning model's friction, not the URDF's
        joint.damping = np.array([float(b), 0.0, 0.0])  # linear term only
        joint.frictionloss = 0.0
        joint.armature = 0.0
    tool = child.body(arm.spec.tool_frame)
    if tool is None:
        raise RobotModelError(
            f"robots[{name!r}].tool_frame",
            f"{arm.spec.tool_frame!r} is not a link, MuJoCo has no body for it",
        )
    tool.add_site(name="grasp_tool", size=[0.01, 0.01, 0.01])
    base = arm.spec.base
    frame = top.worldbody.add_frame(pos=base.translation, quat=quat_wxyz(base.rotation))
    roots = list(child.worldbody.bodies)
    for body in roots:
        frame.attach_body(body, f"{name}/", "")


def _add_panel(top: mujoco.MjSpec, panel: PanelSpec, pose: pin.SE3) -> mujoco.MjsBody:
    """The panel: a free body at ``pose`` with its mass, COM, inertia and box geom."""
    pb = top.worldbody.add_body(name="panel", pos=pose.translation, quat=quat_wxyz(pose.rotation))
    pb.add_freejoint(name="panel/free")
    I = panel.inertia  # noqa: E741
    pb.explicitinertial = True
    pb.mass = panel.mass
    pb.ipos = np.asarray(panel.com)
    pb.fullinertia = np.array([I[0, 0], I[1, 1], I[2, 2], I[0, 1], I[0, 2], I[1, 2]])
    pb.add_geom(
        type=mujoco.mjtGeom.mjGEOM_BOX,
        size=0.5 * panel.box_size(),
        pos=np.asarray(panel.com),
        mass=0.0,
        density=0.0,
        contype=0,
        conaffinity=0,
        rgba=[0.6, 0.8, 0.9, 0.5],
    )
    return pb


def _indexed(model: mujoco.MjModel, arms: Sequence[SpatialArm], xml: str) -> SceneModel:
    """The compiled scene with the addresses of its joints, actuators and welds."""
    jq = np.array(
        [[model.joint(f"{a.name}/{j}").qposadr[0] for j in a.joint_names] for a in arms], dtype=int
    )
    jd = np.array(
        [[model.joint(f"{a.name}/{j}").dofadr[0] for j in a.joint_names] for a in arms], dtype=int
    )
    act = np.array([[model.actuator(f"{a.name}/{j}").id for j in a.joint_names] for a in arms])
    return SceneModel(
        model=model,
        joint_qpos=jq,
        joint_dof=jd,
        panel_qpos=int(model.joint("panel/free").qposadr[0]),
        actuators=act,
        welds=tuple(int(model.equality(f"weld_{a.name}").id) for a in arms),
        xml=xml,
    )


def _add_contact_geoms(
    top: mujoco.MjSpec, arms: Sequence[SpatialArm], panel: mujoco.MjsBody, world: Any
) -> None:
    """Each body of the collision ``world`` as a detection-only geom ``contact/<name>``
    on its carrier: a link on the body of its joint (the world for the base's), the
    panel's box on the panel, the fixtures on the world."""
    for k, body in enumerate(world.bodies):
        what, i, j, geometry, T = world.part(k)
        parent = top.worldbody if what == "fixed" else panel
        if what == "link" and j > 0:
            arm = arms[i]
            parent = top.joint(f"{arm.name}/{arm.model.names[j]}").parent
        elif what == "link":
            parent = top.worldbody  # a base link: the model's root sits at the base
        name = f"contact/{body.name}"
        kw: dict[str, Any] = {"name": name, "pos": T[:3, 3], "quat": quat_wxyz(T[:3, :3])}
        kw.update(_geom_shape(top, name, geometry))
        parent.add_geom(contype=0, conaffinity=0, mass=0.0, density=0.0, group=3, **kw)


def _geom_shape(top: mujoco.MjSpec, name: str, geometry: Any) -> dict[str, Any]:
    """MuJoCo's ``type`` and ``size`` (or mesh) of a coal geometry; a halfspace (the
    floor) a plane through its offset along its normal."""
    import coal

    if isinstance(geometry, coal.ConvexBase):
        top.add_mesh(name=name, uservert=np.asarray(geometry.points(), dtype=float).ravel())
        return {"type": mujoco.mjtGeom.mjGEOM_MESH, "meshname": name}
    if isinstance(geometry, coal.Box):
        return {"type": mujoco.mjtGeom.mjGEOM_BOX, "size": np.asarray(geometry.halfSide)}
    if isinstance(geometry, coal.Sphere):
        return {"type": mujoco.mjtGeom.mjGEOM_SPHERE, "size": [float(geometry.radius), 0, 0]}
    if isinstance(geometry, coal.Cylinder | coal.Capsule):
        kind = "CYLINDER" if isinstance(geometry, coal.Cylinder) else "CAPSULE"
        size = [float(geometry.radius), float(geometry.halfLength), 0.0]
        return {"type": getattr(mujoco.mjtGeom, f"mjGEOM_{kind}"), "size": size}
    if isinstance(geometry, coal.Halfspace):
        n = np.asarray(geometry.n, dtype=float)
        z = np.array([0.0, 0.0, 1.0])
        R = np.eye(3) if np.allclose(n, z) else pin.Quaternion.FromTwoVectors(z, n).matrix()
        out = {"type": mujoco.mjtGeom.mjGEOM_PLANE, "size": [0.0, 0.0, 1.0]}
        return out | {"pos": n * float(geometry.d), "quat": quat_wxyz(R)}
    raise RobotModelError(
        "simulation", f"no MuJoCo geom for the collision geometry {type(geometry).__name__}"
    )
