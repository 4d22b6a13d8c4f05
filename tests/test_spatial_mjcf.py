"""The MuJoCo scene from the URDFs: it compiles for two UR5s and two reduced Pandas, the
welds close at the IK configuration of s = 0, and MuJoCo's inverse dynamics of its own
URDF import agrees with Pinocchio's RNEA (base placement, gravity, inertials)."""

from __future__ import annotations

import dataclasses
import re
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

mujoco = pytest.importorskip("mujoco")

from colift.core.path import PanelPath, attached, sample_pose  # noqa: E402
from colift.core.pose import xyz_rpy_from_pose  # noqa: E402
from colift.robots.spatial.ik import joint_path_spatial  # noqa: E402
from colift.robots.spatial.mjcf import build_scene, urdf_for_mujoco  # noqa: E402
from colift.robots.spatial.panel import PanelSpec  # noqa: E402
from colift.robots.spatial.robot import SpatialRobotSpec, load_arm, model_path  # noqa: E402

UR5_PATH = PanelPath(
    "spline",
    ((0.55, 0.0, 0.12), (0.53, 0.03, 0.22), (0.50, 0.02, 0.32)),
    ((0.0, 0.0, 0.0), (0.05, 0.04, 0.15), (0.0, 0.10, 0.25)),
)
PANEL = PanelSpec(mass=4.0, com=(0.0, 0.0, 0.0), inertia=(0.213338667, 0.083338667, 0.296666667))


def ur5_pair():
    common = dict(model="ur5", tool_frame="tool0", grasp_rpy=(np.pi, 0.0, 0.0))
    left = SpatialRobotSpec(
        name="left",
        base_xyz=(0.12, -0.62, 0.0),
        base_rpy=(0, 0, 0.5),
        grasp_xyz=(0, -0.35, 0.002),
        q_init=(-0.16, -1.25, 2.07, -2.40, -1.57, -1.23),
        **common,
    )
    right = SpatialRobotSpec(
        name="right",
        base_xyz=(0.18, 0.66, 0.0),
        base_rpy=(0, 0, -0.7),
        grasp_xyz=(0, 0.35, 0.002),
        q_init=(-0.23, -1.30, 2.14, -2.42, -1.57, -2.50),
        **common,
    )
    return [left, right], UR5_PATH


def panda_pair():
    """Two 6-DoF Pandas (fingers and joint 7 locked). The panel pose at s = 0 is where the
    left arm's q_init holds it; the right base is the left one turned by π about the
    vertical through the panel origin, so that the same q holds the other edge."""
    lock = (("panda_finger_joint1", 0.0), ("panda_finger_joint2", 0.0), ("panda_joint7", 0.785))
    q0 = (0.0, -0.3, 0.0, -2.2, 0.0, 1.9)
    common = dict(model="panda", tool_frame="panda_hand_tcp", locked_joints=lock, q_init=q0)
    left = SpatialRobotSpec(
        name="pl",
        base_xyz=(0, -0.75, 0),
        base_rpy=(0, 0, np.pi / 2),
        grasp_xyz=(0, -0.25, 0),
        grasp_rpy=(np.pi, 0, 0),
        **common,
    )
    arm = load_arm(left)
    d = arm.model.createData()
    pin.framesForwardKinematics(arm.model, d, np.array(q0))
    TL = d.oMf[arm.tool_frame_id]
    T0 = TL * left.grasp.inverse()
    GR = pin.SE3(pin.rpy.rpyToMatrix(0, 0, np.pi), np.zeros(3)) * left.grasp
    base_r = T0 * GR * (left.base.inverse() * TL).inverse()
    xyz_b, rpy_b = xyz_rpy_from_pose(base_r)
    xyz_g, rpy_g = xyz_rpy_from_pose(GR)
    right = SpatialRobotSpec(
        name="pr",
        base_xyz=tuple(xyz_b),
        base_rpy=tuple(rpy_b),
        grasp_xyz=tuple(xyz_g),
        grasp_rpy=tuple(rpy_g),
        **common,
    )
    xyz0, rpy0 = xyz_rpy_from_pose(T0)
    path = PanelPath(
        "line",
        (tuple(xyz0), tuple(xyz0 + [0.02, 0.0, 0.05])),
        (tuple(rpy0), tuple(rpy0 + [0, 0.05, 0.1])),
    )
    return [left, right], path


def _scene_at_s0(specs, path):
    arms = [load_arm(sp) for sp in specs]
    ps = sample_pose(path, np.linspace(0, 1, 11))
    q0 = []
    for arm in arms:
        g = arm.spec.grasp
        q0.append(joint_path_spatial(arm, attached(ps, g.translation, g.rotation)).q[0])
    scene = build_scene(arms, PANEL, pin.SE3(ps.R[0], ps.p[0]), meshes=False)
    return arms, scene, q0


def _weld_residual(scene, arms, q0):
    m = scene.model
    d = mujoco.MjData(m)
    for i, q in enumerate(q0):
        d.qpos[scene.joint_qpos[i]] = q
    mujoco.mj_forward(m, d)
    eq = d.efc_type == mujoco.mjtConstraint.mjCNSTR_EQUALITY
    assert eq.sum() == 6 * len(arms)
    return float(np.abs(d.efc_pos[eq]).max())


@pytest.mark.parametrize("pair", [ur5_pair, panda_pair], ids=["ur5", "panda"])
def test_scene_compiles_and_welds_close_at_s0(pair):
    specs, path = pair()
    arms, scene, q0 = _scene_at_s0(specs, path)
    m = scene.model
    assert m.nu == 12 and m.neq == 2 and m.nq == 12 + 7
    assert m.opt.disableflags & mujoco.mjtDisableBit.mjDSBL_CONTACT
    assert np.allclose(m.opt.gravity, [0, 0, -9.81])
    assert abs(m.body("panel").mass[0] - PANEL.mass) < 1e-12
    for arm, ids in zip(arms, scene.actuators, strict=True):
        assert np.allclose(m.actuator_ctrlrange[ids, 1], arm.torque_limits)
    assert _weld_residual(scene, arms, q0) < 1e-9
    # negative control: a wrong configuration leaves the welds open
    assert _weld_residual(scene, arms, [q + 1e-3 for q in q0]) > 1e-5


def test_ur5_with_meshes_compiles():
    specs, path = ur5_pair()
    arms = [load_arm(sp) for sp in specs]
    text = urdf_for_mujoco(arms[0].urdf)
    assert ".dae" not in text and "package://" not in text and ".stl" in text
    scene = build_scene(arms, PANEL, pin.SE3.Identity(), meshes=True)
    assert scene.model.nmesh > 0


@pytest.mark.parametrize("pair", [ur5_pair, panda_pair], ids=["ur5", "panda"])
def test_mujoco_inverse_dynamics_matches_pinocchio(pair):
    """The Panda's URDF has joint damping 0.003: the scene must use the scenario's friction."""
    specs, _ = pair()
    fr = (0.4, 0.3, 0.2, 0.1, 0.05, 0.02)
    specs[1] = dataclasses.replace(specs[1], friction=fr)
    arms = [load_arm(sp) for sp in specs]
    scene = build_scene(arms, PANEL, pin.SE3.Identity(), meshes=False)
    m = scene.model
    m.opt.disableflags |= int(mujoco.mjtDisableBit.mjDSBL_EQUALITY)
    d = mujoco.MjData(m)
    rng = np.random.default_rng(7)
    for arm_i, arm in enumerate(arms):
        q = np.clip(arm.q_init + rng.uniform(-0.3, 0.3, 6), arm.q_lower, arm.q_upper)
        v, a = rng.normal(size=6), rng.normal(size=6)
        d.qpos[scene.joint_qpos[arm_i]] = q
        d.qvel[scene.joint_dof[arm_i]] = v
        d.qacc[scene.joint_dof[arm_i]] = a
        mujoco.mj_inverse(m, d)
        tau_mj = d.qfrc_inverse[scene.joint_dof[arm_i]]
        tau_pin = pin.rnea(arm.model, arm.model.createData(), q, v, a) + arm.friction * v
        assert np.allclose(tau_mj, tau_pin, atol=1e-8, rtol=1e-8)


def test_package_paths_resolve_inside_the_wheel():
    text = urdf_for_mujoco(model_path("ur5"))
    meshes = re.findall(r'<mesh filename="([^"]+)"', text)
    assert len(meshes) == 7  # the UR5's collision STLs; its DAE visuals are gone
    assert all(m.endswith(".stl") and Path(m).is_file() for m in meshes)
